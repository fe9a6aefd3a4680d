#include "robot/ur/emulator/emulator.h"

#include "robot/ur/dashboard.h"
#include "robot/ur/emulator/statereport.h"
#include "robot/ur/robotiq.h"
#include "robot/ur/rtde.h"
#include "robot/ur/worldlink.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace evlm::ur::emulator {

using namespace std::chrono_literals;

struct Emulator::Port {
    enum Kind { Rtde, Primary, Secondary, Dashboard, Gripper, Scene } kind;
    TcpListener listener;
    std::thread thread;
};

namespace {

constexpr double kTick = 0.002; // s of controller time per clock step
std::atomic<int> g_nextClient{0};

double wallSeconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

} // namespace

std::optional<FaultPlan> parseFault(std::string_view text, std::string& problem) {
    const std::size_t at = text.find('@');
    if (at == std::string_view::npos) {
        problem = "'" + std::string(text) + "' is not KIND@SECONDS (protective-stop@2.5)";
        return std::nullopt;
    }
    const std::string_view kind = text.substr(0, at);
    const std::string_view when = text.substr(at + 1);
    FaultPlan f;
    if (kind == "protective-stop")
        f.kind = FaultPlan::Kind::ProtectiveStop;
    else if (kind == "estop")
        f.kind = FaultPlan::Kind::EmergencyStop;
    else if (kind == "disconnect")
        f.kind = FaultPlan::Kind::Disconnect;
    else if (kind == "stall")
        f.kind = FaultPlan::Kind::Stall;
    else {
        problem = "unknown fault '" + std::string(kind) +
                  "'; use protective-stop, estop, disconnect or stall";
        return std::nullopt;
    }
    const auto [end, ec] = std::from_chars(when.data(), when.data() + when.size(), f.atSeconds);
    if (ec != std::errc() || end != when.data() + when.size() || !std::isfinite(f.atSeconds) ||
        f.atSeconds < 0) {
        problem = "the fault's time '" + std::string(when) + "' is not a number of seconds >= 0";
        return std::nullopt;
    }
    return f;
}

Emulator::Emulator(EmulatorOptions options)
    : m_options(std::move(options)) {
    if (m_options.world)
        m_options.world->configure(m_options.controller);
    m_controller = std::make_unique<Controller>(m_options.controller);
    m_polyscope =
        std::make_unique<Polyscope>(*m_controller, m_options.programs,
                                    [this](const std::string& script) { submitProgram(script); });
    if (m_options.world)
        m_options.world->attach(*m_controller);
}

Emulator::~Emulator() {
    stop();
}

void Emulator::start() {
    if (!m_options.anyPorts && (m_options.portOffset < 0 || m_options.portOffset > kMaxPortOffset))
        throw NetworkError("the port offset must be from 0 to " + std::to_string(kMaxPortOffset) +
                           " (the gripper's port 63352 plus it must stay a port), not " +
                           std::to_string(m_options.portOffset));
    std::vector<std::pair<Port::Kind, int>> ports = {{Port::Rtde, rtde::kPort},
                                                     {Port::Primary, primary::kPrimaryPort},
                                                     {Port::Secondary, primary::kSecondaryPort},
                                                     {Port::Dashboard, dashboard::kPort},
                                                     {Port::Gripper, robotiq::kPort}};
    if (m_options.world)
        ports.emplace_back(Port::Scene, kScenePort);
    for (const auto& [kind, number] : ports) {
        auto p = std::make_unique<Port>();
        p->kind = kind;
        p->listener = TcpListener::listen(m_options.host,
                                          m_options.anyPorts ? 0 : number + m_options.portOffset);
        const int actual = p->listener.port();
        switch (kind) {
        case Port::Rtde:
            m_ports.rtde = actual;
            break;
        case Port::Primary:
            m_ports.primary = actual;
            break;
        case Port::Secondary:
            m_ports.secondary = actual;
            break;
        case Port::Dashboard:
            m_ports.dashboard = actual;
            break;
        case Port::Gripper:
            m_ports.gripper = actual;
            break;
        case Port::Scene:
            m_ports.scene = actual;
            break;
        }
        m_listeners.push_back(std::move(p));
    }
    m_quit = false;
    for (auto& p : m_listeners) {
        Port* port = p.get();
        p->thread = std::thread([this, port] { acceptLoop(*port); });
    }
    m_controller->setLockstep(true); // program threads run in the clock's periods
    m_controller->setClockStep(clockStep());
    m_clock = std::thread([this] { clockLoop(); });
}

void Emulator::stop() {
    m_quit = true;
    m_controller->requestProgramEnd();
    for (auto& p : m_listeners) {
        p->listener.shutdown();
        if (p->thread.joinable())
            p->thread.join();
    }
    // Connections refer to their port: they end before the ports are freed.
    std::vector<std::thread> connections;
    {
        std::lock_guard lock(m_connectionsMutex);
        connections.swap(m_connections);
    }
    for (std::thread& t : connections)
        if (t.joinable())
            t.join();
    m_listeners.clear();
    {
        std::lock_guard lock(m_programMutex);
        if (m_program.joinable()) {
            m_controller->requestProgramEnd();
            // The program waits on the clock: keep it ticking until the program has ended.
            while (m_controller->snapshot().programRunning && m_clock.joinable())
                std::this_thread::sleep_for(1ms);
        }
    }
    if (m_clock.joinable())
        m_clock.join();
    std::lock_guard lock(m_programMutex);
    if (m_program.joinable())
        m_program.join();
}

double Emulator::clockStep() const {
    const double scale = m_options.controller.timeScale > 0 ? m_options.controller.timeScale : 1.0;
    // One control cycle (2 ms) per step in real time; a faster clock takes longer steps rather
    // than more of them (at most one a millisecond), so it does not starve the other threads.
    return std::max(kTick, 0.001 / scale);
}

void Emulator::clockLoop() {
    const double scale = m_options.controller.timeScale > 0 ? m_options.controller.timeScale : 1.0;
    const double step = clockStep();
    auto next = std::chrono::steady_clock::now();
    std::vector<bool> fired(m_options.faults.size(), false);
    while (!m_quit || m_controller->snapshot().programRunning) {
        m_controller->tick(step);
        const double now = m_controller->snapshot().timestamp;
        for (std::size_t i = 0; i < m_options.faults.size(); ++i) {
            const FaultPlan& f = m_options.faults[i];
            if (fired[i] || now < f.atSeconds)
                continue;
            fired[i] = true;
            switch (f.kind) {
            case FaultPlan::Kind::ProtectiveStop:
                m_controller->protectiveStop("injected by the emulator (--fault)");
                break;
            case FaultPlan::Kind::EmergencyStop:
                m_controller->emergencyStop();
                break;
            case FaultPlan::Kind::Disconnect:
                dropConnections();
                break;
            case FaultPlan::Kind::Stall:
                stall(f.forSeconds);
                break;
            }
        }
        if (m_quit && !m_controller->snapshot().programRunning)
            break;
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(step * scale));
        std::this_thread::sleep_until(next);
        if (std::chrono::steady_clock::now() - next > 200ms)
            next = std::chrono::steady_clock::now(); // a paused process does not race to catch up
    }
}

void Emulator::acceptLoop(Port& port) {
    while (!m_quit) {
        std::optional<TcpSocket> socket = port.listener.accept(50ms);
        if (!socket)
            continue;
        ++m_accepted;
        const int client = ++g_nextClient;
        std::lock_guard lock(m_connectionsMutex);
        m_connections.emplace_back(
            [this, &port, client, s = std::make_shared<TcpSocket>(std::move(*socket))]() mutable {
                serve(port, std::move(*s), client);
            });
    }
}

void Emulator::serve(Port& port, TcpSocket socket, int client) {
    try {
        switch (port.kind) {
        case Port::Rtde:
            serveRtde(socket, client);
            break;
        case Port::Primary:
        case Port::Secondary:
            servePrimary(socket);
            break;
        case Port::Dashboard:
            serveDashboard(socket);
            break;
        case Port::Gripper:
            serveGripper(socket);
            break;
        case Port::Scene:
            serveScene(socket);
            break;
        }
    } catch (const std::exception&) {
        // The client left or sent what no controller accepts: this connection ends, the
        // emulator goes on (a real controller drops such a client too).
    }
    if (port.kind == Port::Rtde)
        m_controller->releaseInputs(client);
}

bool Emulator::stalled() const {
    return wallSeconds() < m_stallUntil.load();
}

void Emulator::stall(double seconds) {
    m_stallUntil = wallSeconds() + seconds;
}

void Emulator::dropConnections() {
    ++m_generation;
}

void Emulator::send(TcpSocket& socket, std::string_view bytes, std::string& pending) {
    switch (m_options.shaping) {
    case WriteShaping::Whole:
        socket.sendAll(bytes);
        return;
    case WriteShaping::Split:
        for (std::size_t i = 0; i < bytes.size(); i += 3) {
            socket.sendAll(bytes.substr(i, 3));
            if (i % 30 == 0)
                std::this_thread::sleep_for(50us); // let the pieces arrive as separate reads
        }
        return;
    case WriteShaping::Merge:
        pending.append(bytes);
        if (pending.size() >= 3 * bytes.size()) {
            socket.sendAll(pending);
            pending.clear();
        }
        return;
    }
}

namespace {

/// One RTDE client's side of the conversation: its protocol version, its recipes and its
/// stream of outputs.
struct RtdeSession {
    explicit RtdeSession(double controlPeriod)
        : period(controlPeriod) {}

    int protocol = 1;
    std::uint8_t nextRecipe = 1;
    std::optional<rtde::Recipe> outputs;
    std::optional<rtde::Recipe> inputs;
    double period;
    bool streaming = false;
    double lastSent = -1.0;
    std::chrono::steady_clock::time_point nextSend = std::chrono::steady_clock::now();

    /// The reply to a setup of outputs; the recipe is kept when every name is known.
    std::string setupOutputs(const std::string& payload) {
        const rtde::OutputSetup setup = rtde::parseSetupOutputs(protocol, payload);
        rtde::Recipe r;
        rtde::SetupReply answer;
        bool allFound = true;
        for (const std::string& name : setup.names) {
            const auto type = rtde::outputType(name);
            answer.types.emplace_back(type ? std::string(rtde::nameOf(*type)) : "NOT_FOUND");
            allFound = allFound && type.has_value();
            if (type) {
                r.names.push_back(name);
                r.types.push_back(*type);
            }
        }
        answer.recipeId = allFound ? nextRecipe++ : 0;
        r.id = answer.recipeId;
        if (allFound) {
            outputs = r;
            if (protocol >= 2)
                period = 1.0 / std::clamp(setup.frequency, 1.0, 500.0);
        }
        return rtde::setupReply(protocol, answer);
    }

    /// The reply to a setup of inputs; the recipe is kept when every name is known and free
    /// (another client holds none of them).
    std::string setupInputs(const std::string& payload, Controller& controller, int client) {
        const std::vector<std::string> names = rtde::parseSetupInputs(payload);
        rtde::Recipe r;
        rtde::SetupReply answer;
        bool allOk = true;
        for (const std::string& name : names) {
            const auto type = rtde::inputType(name);
            if (!type) {
                answer.types.emplace_back("NOT_FOUND");
                allOk = false;
            } else if (!controller.claimInput(name, client)) {
                answer.types.emplace_back("IN_USE");
                allOk = false;
            } else {
                answer.types.emplace_back(rtde::nameOf(*type));
                r.names.push_back(name);
                r.types.push_back(*type);
            }
        }
        answer.recipeId = allOk ? nextRecipe++ : 0;
        r.id = answer.recipeId;
        if (allOk)
            inputs = r;
        return rtde::setupReply(protocol, answer);
    }

    /// A data package of inputs, written to the controller when it is of the input recipe.
    void takeInputs(const std::string& payload, Controller& controller) const {
        if (inputs && !payload.empty() && static_cast<std::uint8_t>(payload[0]) == inputs->id) {
            const std::vector<rtde::Value> values = rtde::decodeData(*inputs, payload);
            for (std::size_t i = 0; i < values.size(); ++i)
                controller.setInput(inputs->names[i], values[i]);
        }
    }
};

} // namespace

void Emulator::serveRtde(TcpSocket& socket, int client) {
    const int generation = m_generation;
    rtde::Framer framer;
    std::string pending;
    RtdeSession rs(m_options.controller.isESeries() ? 1.0 / 500 : 1.0 / 125);
    auto reply = [&](rtde::Type type, const std::string& payload) {
        send(socket, rtde::encode(type, payload), pending);
        if (!pending.empty()) {
            socket.sendAll(pending); // replies are not held back
            pending.clear();
        }
    };
    while (!m_quit && generation == m_generation) {
        if (stalled()) {
            std::this_thread::sleep_for(2ms);
            continue;
        }
        const auto now = std::chrono::steady_clock::now();
        const auto wait =
            rs.streaming
                ? std::max(0ms,
                           std::chrono::duration_cast<std::chrono::milliseconds>(rs.nextSend - now))
                : 20ms;
        framer.feed(socket.receiveSome(std::min<std::chrono::milliseconds>(wait, 20ms)));
        while (auto p = framer.next()) {
            switch (static_cast<rtde::Type>(p->type)) {
            case rtde::Type::RequestProtocolVersion: {
                const std::uint16_t v = rtde::parseRequestProtocolVersion(p->payload);
                const bool ok = v == 1 || v == 2;
                if (ok)
                    rs.protocol = v;
                reply(rtde::Type::RequestProtocolVersion, rtde::acceptedReply(ok));
                break;
            }
            case rtde::Type::GetUrControlVersion:
                reply(rtde::Type::GetUrControlVersion,
                      rtde::controllerVersionReply(m_options.controller.version));
                break;
            case rtde::Type::SetupOutputs:
                reply(rtde::Type::SetupOutputs, rs.setupOutputs(p->payload));
                break;
            case rtde::Type::SetupInputs:
                reply(rtde::Type::SetupInputs, rs.setupInputs(p->payload, *m_controller, client));
                break;
            case rtde::Type::Start:
                rs.streaming = rs.outputs.has_value();
                rs.nextSend = std::chrono::steady_clock::now();
                reply(rtde::Type::Start, rtde::acceptedReply(rs.streaming));
                break;
            case rtde::Type::Pause:
                rs.streaming = false;
                reply(rtde::Type::Pause, rtde::acceptedReply(true));
                break;
            case rtde::Type::DataPackage:
                rs.takeInputs(p->payload, *m_controller);
                break;
            default:
                break; // the controller ignores what it does not know
            }
        }
        if (rs.streaming && std::chrono::steady_clock::now() >= rs.nextSend) {
            const ControllerSnapshot s = m_controller->snapshot();
            // One package per control cycle, as the controller sends: a cycle not yet ticked
            // is waited for, never sent twice.
            if (s.timestamp <= rs.lastSent) {
                std::this_thread::sleep_for(200us);
                continue;
            }
            rs.lastSent = s.timestamp;
            std::vector<rtde::Value> values;
            values.reserve(rs.outputs->names.size());
            for (const std::string& name : rs.outputs->names)
                values.push_back(m_controller->output(s, name));
            send(socket,
                 rtde::encode(rtde::Type::DataPackage, rtde::encodeData(*rs.outputs, values)),
                 pending);
            rs.nextSend += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                std::chrono::duration<double>(rs.period));
            if (std::chrono::steady_clock::now() - rs.nextSend > 100ms)
                rs.nextSend = std::chrono::steady_clock::now();
        }
    }
}

void Emulator::servePrimary(TcpSocket& socket) {
    const int generation = m_generation;
    std::string pending;
    const auto& v = m_options.controller.version;
    primary::VersionMessage version;
    version.major = static_cast<std::uint8_t>(v.major);
    version.minor = static_cast<std::uint8_t>(v.minor);
    version.bugfix = static_cast<std::int32_t>(v.bugfix);
    version.build = static_cast<std::int32_t>(v.build);
    version.buildDate = "14-11-2021, 10:21:02";
    auto timestamp = [this] {
        return static_cast<std::uint64_t>(m_controller->snapshot().timestamp * 1e6);
    };
    // Messages from now on: a client that has read the version misses none after it.
    std::uint64_t seenMessages = m_controller->latestMessageSequence();
    socket.sendAll(
        primary::encode(primary::RobotMessage, primary::encodeMessage({timestamp(), -2}, version)));
    auto nextState = std::chrono::steady_clock::now();
    bool firstState = true; // carries the configuration a driver waits for
    std::string program;
    while (!m_quit && generation == m_generation) {
        if (stalled()) {
            std::this_thread::sleep_for(2ms);
            continue;
        }
        const std::string bytes = socket.receiveSome(10ms);
        program += bytes;
        if (program.size() > (2u << 20))
            throw ProtocolError("a program of more than 2 MB");
        // A program is whole once a line "end" at the left margin follows its "def"; a line
        // that is not a program (stopj(2)) is run as one.
        while (!program.empty()) {
            std::size_t start = program.find_first_not_of(" \t\r\n");
            if (start == std::string::npos) {
                program.clear();
                break;
            }
            const bool isDef =
                program.compare(start, 4, "def ") == 0 || program.compare(start, 4, "sec ") == 0;
            if (isDef) {
                const std::size_t end = program.find("\nend\n", start);
                if (end == std::string::npos)
                    break;
                submitProgram(program.substr(start, end + 5 - start));
                program.erase(0, end + 5);
            } else {
                const std::size_t nl = program.find('\n', start);
                if (nl == std::string::npos)
                    break;
                submitProgram("def evlm_line():\n" + program.substr(start, nl - start) + "\nend\n");
                program.erase(0, nl + 1);
            }
        }
        for (const ControllerMessage& m : m_controller->messagesAfter(seenMessages)) {
            seenMessages = m.sequence;
            send(socket,
                 primary::encode(primary::RobotMessage,
                                 primary::encodeMessage({timestamp(), -2}, m.message)),
                 pending);
        }
        if (std::chrono::steady_clock::now() >= nextState) {
            const primary::RobotStateData state =
                stateReport(m_controller->snapshot(), m_controller->config(),
                            m_controller->tcpOffset(), firstState);
            firstState = false;
            const auto generation = m_controller->config().isESeries()
                                        ? primary::Generation::ESeries
                                        : primary::Generation::CB3;
            send(socket,
                 primary::encode(primary::RobotState, primary::encodeRobotState(state, generation)),
                 pending);
            nextState += 100ms;
        }
    }
}

void Emulator::serveDashboard(TcpSocket& socket) {
    const int generation = m_generation;
    socket.sendAll(std::string(dashboard::kGreeting) + "\n");
    while (!m_quit && generation == m_generation) {
        if (stalled()) {
            std::this_thread::sleep_for(2ms);
            continue;
        }
        const auto line = socket.receiveLine(20ms);
        if (!line)
            continue;
        const std::string answer = m_polyscope->answer(*line);
        socket.sendAll(answer + "\n");
        if (answer == "Disconnected")
            return;
    }
}

void Emulator::serveGripper(TcpSocket& socket) {
    const int generation = m_generation;
    while (!m_quit && generation == m_generation) {
        if (stalled()) {
            std::this_thread::sleep_for(2ms);
            continue;
        }
        const auto line = socket.receiveLine(20ms, 1024);
        if (!line)
            continue;
        std::istringstream in(*line);
        std::string verb;
        in >> verb;
        std::string answer = "?";
        if (verb == "SET") {
            std::string name;
            int value = 0;
            bool ok = true, any = false;
            while (in >> name) {
                if (!(in >> value)) {
                    ok = false;
                    break;
                }
                any = true;
                ok = m_controller->setGripper(name, value) && ok;
            }
            answer = ok && any ? "ack" : "?";
        } else if (verb == "GET") {
            std::string name;
            in >> name;
            if (const auto v = m_controller->getGripper(name))
                answer = name + " " + std::to_string(*v);
        }
        socket.sendAll(answer + "\n");
    }
}

void Emulator::serveScene(TcpSocket& socket) {
    const int generation = m_generation;
    WorldMover& world = *m_options.world;
    socket.sendAll("scene " + world.sceneName() + "\n");
    std::size_t cursor = 0;
    std::size_t resets = world.resets();
    while (!m_quit && generation == m_generation) {
        const auto line = socket.receiveLine(20ms, 256);
        if (!line)
            continue;
        if (*line == "reset") {
            world.reset();
            cursor = 0;
            resets = world.resets();
            socket.sendAll("reset\n");
        } else if (*line == "sync") {
            std::string answer;
            if (const std::size_t now = world.resets(); now != resets) {
                // Another client started the scene over: so does this one.
                answer = "reset\n";
                cursor = 0;
                resets = now;
            }
            for (const std::string& e : world.eventsFrom(cursor)) {
                answer += e + "\n";
                ++cursor;
            }
            const Eigen::Vector3d t = world.tcp();
            char buf[96];
            std::snprintf(buf, sizeof buf, "tcp %.5f %.5f %.5f\n", t.x(), t.y(), t.z());
            socket.sendAll(answer + armLine(world.arm()) + "\n" + buf + "synced\n");
        } else {
            socket.sendAll("? " + line->substr(0, 60) + "\n");
        }
    }
}

void Emulator::submitProgram(const std::string& text) {
    if (m_programObserver)
        m_programObserver(text);
    std::shared_ptr<const urscript::Program> program;
    try {
        program = urscript::parse(text);
    } catch (const ScriptError& e) {
        m_controller->requestProgramEnd();
        m_controller->postMessage(primary::RuntimeExceptionMessage{
            e.line, e.column, std::string("compile error: ") + e.what()});
        return;
    }
    std::lock_guard lock(m_programMutex);
    if (m_program.joinable()) {
        m_controller->requestProgramEnd(); // a new program aborts the running one
        m_program.join();
    }
    const std::string name = urscript::nameOf(*program);
    m_controller->programStarted(name);
    m_program = std::thread([this, program, name] { runProgram(program, name); });
}

void Emulator::runProgram(std::shared_ptr<const urscript::Program> program, std::string name) {
    bool exception = false;
    try {
        urscript::run(*program, *m_controller);
    } catch (const ScriptError& e) {
        exception = true;
        m_controller->postMessage(primary::RuntimeExceptionMessage{e.line, e.column, e.what()});
    } catch (const std::exception& e) {
        // Whatever else a program trips over ends it as a runtime exception, never the
        // emulator (an exception leaving this thread would end the process).
        exception = true;
        m_controller->postMessage(primary::RuntimeExceptionMessage{0, 0, e.what()});
    }
    m_controller->programEnded(name, exception);
}

} // namespace evlm::ur::emulator
