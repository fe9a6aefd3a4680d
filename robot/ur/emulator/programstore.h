#pragma once

// The controller's program store as the dashboard server sees it (PolyScope's /programs folder)
// and what PolyScope does with it: the loaded program, `load`, `play`, `pause`, `stop`,
// `programState`, the popup, the installation. A real .urp is PolyScope's own format, and what
// runs is the URScript PolyScope makes of it; the emulator's programs are that URScript, so a
// program played from the store runs in the URScript interpreter as any program does.

#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace evlm::ur::emulator {

/// The External Control program a driver's URCap node runs, connecting back to the client at
/// host:port: the client then streams servoj targets or speedj speeds over that reverse socket
/// (eight big-endian int32s a message: the next read's timeout in ms, six values times
/// 1,000,000, the mode: -2 stop, 0 idle, 1 servoj, 2 speedj).
std::string externalControlProgram(const std::string& host, int port);

class Controller;

struct StoredProgram {
    std::string name;   ///< its file name, "wait_program.urp"
    std::string script; ///< the URScript it runs
};

class ProgramStore {
public:
    /// The default set: empty.urp, wait_program.urp (waits until stopped) and
    /// external_control.urp (a driver's External Control node: it hands the arm to a client
    /// streaming joint targets, item 4 of the emulator's URScript), with default.installation.
    static ProgramStore builtIn();
    /// The built-in set with every *.urp file in `dir` (URScript text) beside it, a file of the
    /// same name replacing a built-in one. Throws std::runtime_error naming the folder or file
    /// when it cannot be read.
    static ProgramStore fromDirectory(const std::filesystem::path& dir);

    /// The program at `path` ("wait_program.urp", "/programs/wait_program.urp"), by its file
    /// name; null when the store has none.
    const StoredProgram* find(std::string_view path) const;
    bool hasInstallation(std::string_view path) const;
    std::vector<std::string> names() const;

private:
    void add(StoredProgram program);

    std::vector<StoredProgram> m_programs;
    std::vector<std::string> m_installations{"default.installation"};
};

/// PolyScope's side of the dashboard server: answers the program store's commands and hands
/// every other line to the controller. `play` runs the loaded program through `run` (the
/// emulator's submitProgram: parsed, then run in the interpreter, as a program from a socket).
class Polyscope {
public:
    using Run = std::function<void(const std::string& script)>;
    Polyscope(Controller& controller, ProgramStore store, Run run);

    /// The reply to one dashboard line (from any connection's thread).
    std::string answer(std::string_view line);

private:
    std::string load(const std::string& path);
    std::string play();
    std::string programState() const;
    bool playingLoaded() const;

    std::mutex m_mutex; // every dashboard connection has its own thread
    Controller& m_controller;
    ProgramStore m_store;
    Run m_run;
    std::optional<std::string> m_loaded; ///< the full path, "/programs/wait_program.urp"
    std::string m_loadedName;            ///< its file name
    std::string m_loadedDef;             ///< the name its `def` gives it, as it runs
    std::string m_installation = "/programs/default.installation";
};

} // namespace evlm::ur::emulator
