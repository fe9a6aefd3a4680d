#include "robot/ur/emulator/programstore.h"

#include "robot/ur/emulator/controller.h"
#include "robot/ur/emulator/urscript.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace evlm::ur::emulator {

namespace {

std::string fileNameOf(std::string_view path) {
    const std::size_t slash = path.find_last_of('/');
    return std::string(slash == std::string_view::npos ? path : path.substr(slash + 1));
}

std::string trimmedLine(std::string_view s) {
    const std::size_t b = s.find_first_not_of(" \t\r\n");
    if (b == std::string_view::npos) {
        return {};
    }
    const std::size_t e = s.find_last_not_of(" \t\r\n");
    return std::string(s.substr(b, e - b + 1));
}

// The built-in programs, as PolyScope would generate them from a program tree.
constexpr const char* kEmpty = "def empty():\n  sync()\nend\n";
constexpr const char* kWait = "def wait_program():\n"
                              "  while True:\n"
                              "    sleep(0.1)\n"
                              "  end\n"
                              "end\n";
} // namespace

std::string externalControlProgram(const std::string& host, int port) {
    // The reverse-socket protocol: each message eight big-endian int32s, the next read's
    // timeout in ms, six values times 1,000,000 and the control mode (-2 stop, 0 idle,
    // 1 servoj, 2 speedj). A servo thread sends the latest target every control period.
    return "def external_control():\n"
           "  MULT_jointstate = 1000000\n"
           "  global cmd_q = get_actual_joint_positions()\n"
           "  global cmd_qd = [0, 0, 0, 0, 0, 0]\n"
           "  global control_mode = -1\n"
           "  thread servoThread():\n"
           "    while control_mode == 1:\n"
           "      servoj(cmd_q, t=get_steptime(), lookahead_time=0.03, gain=2000)\n"
           "    end\n"
           "  end\n"
           "  thread speedThread():\n"
           "    while control_mode == 2:\n"
           "      speedj(cmd_qd, 40.0, get_steptime())\n"
           "    end\n"
           "    stopj(4.0)\n"
           "  end\n"
           "  if not socket_open(\"" +
           host + "\", " + std::to_string(port) +
           ", \"reverse_socket\"):\n"
           "    textmsg(\"External Control: cannot connect to the client at " +
           host + ":" + std::to_string(port) +
           "\")\n"
           "    halt\n"
           "  end\n"
           "  textmsg(\"External Control: connected\")\n"
           "  read_timeout = 0.0\n"
           "  mover = 0\n"
           "  while control_mode > -2:\n"
           "    params = socket_read_binary_integer(8, \"reverse_socket\", read_timeout)\n"
           "    if params[0] == 0:\n"
           "      textmsg(\"External Control: no command from the client in time; stopping\")\n"
           "      control_mode = -2\n"
           "    else:\n"
           "      read_timeout = params[1] / 1000.0\n"
           "      mode = params[8]\n"
           "      values = [params[2], params[3], params[4], params[5], params[6], params[7]] / "
           "MULT_jointstate\n"
           "      if mode == 1:\n"
           "        cmd_q = values\n"
           "      elif mode == 2:\n"
           "        cmd_qd = values\n"
           "      end\n"
           "      if mode != control_mode:\n"
           "        control_mode = mode\n"
           "        if mover != 0:\n"
           "          join mover\n"
           "        end\n"
           "        mover = 0\n"
           "        if mode == 1:\n"
           "          mover = run servoThread()\n"
           "        elif mode == 2:\n"
           "          mover = run speedThread()\n"
           "        end\n"
           "      end\n"
           "    end\n"
           "  end\n"
           "  if mover != 0:\n"
           "    join mover\n"
           "  end\n"
           "  stopj(4.0)\n"
           "  socket_close(\"reverse_socket\")\n"
           "  textmsg(\"External Control: stopped\")\n"
           "end\n";
}

ProgramStore ProgramStore::builtIn() {
    ProgramStore store;
    store.add({"empty.urp", kEmpty});
    store.add({"wait_program.urp", kWait});
    store.add({"external_control.urp", externalControlProgram("127.0.0.1", 50001)});
    return store;
}

ProgramStore ProgramStore::fromDirectory(const std::filesystem::path& dir) {
    ProgramStore store = builtIn();
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
        throw std::runtime_error(dir.string() +
                                 ": no such folder of programs (give a folder of .urp files, "
                                 "each a URScript program)");
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
        const std::string ext = entry.path().extension().string();
        if (entry.is_regular_file() && (ext == ".urp" || ext == ".installation")) {
            files.push_back(entry.path());
        }
    }
    if (ec) {
        throw std::runtime_error(dir.string() + ": cannot read the folder: " + ec.message());
    }
    std::sort(files.begin(), files.end());
    for (const auto& path : files) {
        if (path.extension() == ".installation") {
            store.m_installations.push_back(path.filename().string());
            continue;
        }
        std::ifstream in(path, std::ios::binary);
        std::ostringstream text;
        text << in.rdbuf();
        if (!in && !in.eof()) {
            throw std::runtime_error(path.string() + ": cannot be read");
        }
        store.add({path.filename().string(), text.str()});
    }
    return store;
}

void ProgramStore::add(StoredProgram program) {
    const auto same = std::find_if(m_programs.begin(), m_programs.end(),
                                   [&](const StoredProgram& p) { return p.name == program.name; });
    if (same != m_programs.end()) {
        *same = std::move(program);
    } else {
        m_programs.push_back(std::move(program));
    }
}

const StoredProgram* ProgramStore::find(std::string_view path) const {
    const std::string name = fileNameOf(path);
    const auto it = std::find_if(m_programs.begin(), m_programs.end(),
                                 [&](const StoredProgram& p) { return p.name == name; });
    return it == m_programs.end() ? nullptr : &*it;
}

bool ProgramStore::hasInstallation(std::string_view path) const {
    return std::find(m_installations.begin(), m_installations.end(), fileNameOf(path)) !=
           m_installations.end();
}

std::vector<std::string> ProgramStore::names() const {
    std::vector<std::string> out;
    for (const StoredProgram& p : m_programs) {
        out.push_back(p.name);
    }
    return out;
}

Polyscope::Polyscope(Controller& controller, ProgramStore store, Run run)
    : m_controller(controller)
    , m_store(std::move(store))
    , m_run(std::move(run)) {}

std::string Polyscope::answer(std::string_view line) {
    std::lock_guard lock(m_mutex);
    const std::string command = trimmedLine(line);
    if (command.starts_with("load installation ")) {
        const std::string path = command.substr(18);
        if (!m_store.hasInstallation(path)) {
            return "File not found: " + path;
        }
        m_installation = path.starts_with('/') ? path : "/programs/" + path;
        return "Loading installation: " + path;
    }
    if (command.starts_with("load ")) {
        return load(command.substr(5));
    }
    if (command == "play") {
        return play();
    }
    if (command == "pause") {
        return m_controller.pauseProgram() ? "Pausing program" : "Failed to execute: pause";
    }
    if (command == "programState") {
        return programState();
    }
    if (command == "get loaded program") {
        return m_loaded ? "Loaded program: " + *m_loaded : "No program loaded";
    }
    if (command == "isProgramSaved") {
        // The store's programs are files as they were loaded: nothing edits them here.
        return m_loaded ? "true " + m_loadedName : "false <unnamed>";
    }
    if (command.starts_with("popup ")) {
        return "showing popup";
    }
    if (command == "get robot model") {
        return "UR5";
    }
    if (command == "get serial number") {
        return "20205500001";
    }
    if (command.starts_with("generate flight report")) {
        // PolyScope makes one from the controller's own logs, which the emulator does not keep.
        return "Error: Failed to generate flight report: no controller log to report from";
    }
    return m_controller.dashboard(command);
}

std::string Polyscope::load(const std::string& path) {
    const StoredProgram* program = m_store.find(path);
    if (!program) {
        return "File not found: " + path;
    }
    try {
        m_loadedDef = urscript::nameOf(*urscript::parse(program->script));
    } catch (const ScriptError&) {
        return "Error while loading program: " + path;
    }
    m_loaded = path.starts_with('/') ? path : "/programs/" + path;
    m_loadedName = program->name;
    return "Loading program: " + path;
}

std::string Polyscope::play() {
    const ControllerSnapshot s = m_controller.snapshot();
    if (!m_loaded || !safeToMove(s.robotMode, s.safetyMode)) {
        return "Failed to execute: play";
    }
    if (m_controller.resumeProgram()) {
        return "Starting program"; // a paused program goes on where it stopped
    }
    const StoredProgram* program = m_store.find(m_loadedName);
    if (!program) {
        return "Failed to execute: play";
    }
    m_run(program->script);
    return "Starting program";
}

bool Polyscope::playingLoaded() const {
    return m_loaded && m_controller.snapshot().programName == m_loadedDef;
}

std::string Polyscope::programState() const {
    const ControllerSnapshot s = m_controller.snapshot();
    // What runs: the loaded program by its file name, a program from a socket by its own.
    const std::string name = !s.programRunning || playingLoaded()
                                 ? (m_loaded ? m_loadedName : std::string("<unnamed>"))
                                 : s.programName;
    if (!s.programRunning) {
        return "STOPPED " + name;
    }
    return (s.runtimeState == RuntimeState::Paused ? "PAUSED " : "PLAYING ") + name;
}

} // namespace evlm::ur::emulator
