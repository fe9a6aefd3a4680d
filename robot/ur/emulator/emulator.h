#pragma once

// A UR controller on 127.0.0.1, for rehearsing without a robot (URSim without Docker): RTDE
// (30004), primary and secondary (30001 / 30002), the dashboard (29999) and the Robotiq URCap's
// gripper socket (63352), all in front of one Controller model, each connection on its own
// thread. Programs sent to 30001 / 30002 run in the URScript interpreter; a new one aborts the
// running one, as on the robot. Faults are injected at chosen moments, and writes can be split
// into small pieces or merged, so that clients' framing is tested.

#include "robot/ur/emulator/controller.h"
#include "robot/ur/emulator/programstore.h"
#include "robot/ur/emulator/urscript.h"
#include "robot/ur/emulator/worldmover.h"
#include "robot/ur/tcp.h"

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace evlm::ur::emulator {

/// A fault at a moment of the emulator's clock: "protective-stop@2.5".
struct FaultPlan {
    enum class Kind { ProtectiveStop, EmergencyStop, Disconnect, Stall };
    Kind kind = Kind::ProtectiveStop;
    double atSeconds = 0.0;  ///< controller time since start
    double forSeconds = 1.0; ///< a stall's length
};
/// Parses "protective-stop@T", "estop@T", "disconnect@T", "stall@T" (T in seconds); nullopt
/// with `problem` naming what is wrong.
std::optional<FaultPlan> parseFault(std::string_view text, std::string& problem);

enum class WriteShaping {
    Whole, ///< every packet in one write
    Split, ///< every packet in pieces of a few bytes
    Merge, ///< several packets in one write
};

struct EmulatorOptions {
    std::string host = "127.0.0.1";
    /// Added to every real port (30004 + K, ...); with `anyPorts` the system picks free ones.
    int portOffset = 0;
    bool anyPorts = false;
    ControllerConfig controller;
    std::vector<FaultPlan> faults;
    WriteShaping shaping = WriteShaping::Whole;
    /// The scene the arm acts on; without one the gripper closes on nothing.
    std::shared_ptr<WorldMover> world;
    /// What the dashboard's `load` finds (programstore.h).
    ProgramStore programs = ProgramStore::builtIn();
};

struct EmulatorPorts {
    int rtde = 0, primary = 0, secondary = 0, dashboard = 0, gripper = 0;
    int scene = 0; ///< the scene port (30900), only with a scene
};

class Emulator {
public:
    explicit Emulator(EmulatorOptions options = {});
    ~Emulator();
    Emulator(const Emulator&) = delete;
    Emulator& operator=(const Emulator&) = delete;

    /// Listens on every port and starts the clock. Throws NetworkError naming a port that is
    /// taken.
    void start();
    void stop();

    EmulatorPorts ports() const { return m_ports; }
    Controller& controller() { return *m_controller; }
    /// The scene's mover; null without a scene.
    WorldMover* world() { return m_options.world.get(); }

    /// What a program arriving on 30001 / 30002 does: parse, abort the running program, run.
    /// A program that does not parse is a runtime exception message and runs nothing.
    void submitProgram(const std::string& text);

    /// Closes every client connection now (the "disconnect" fault; a test's cable pull).
    void dropConnections();
    /// Every port goes silent for `seconds` (the "stall" fault).
    void stall(double seconds);

    /// How many client connections each port has accepted so far (tests).
    int connectionsAccepted() const { return m_accepted.load(); }

    /// Called on the connection's thread with every program (or single line) as it arrives on
    /// 30001 / 30002, before it is parsed: what bench-ur times a stop by. Set before start().
    void setProgramObserver(std::function<void(const std::string&)> observer) {
        m_programObserver = std::move(observer);
    }

private:
    struct Port;
    void acceptLoop(Port& port);
    void serve(Port& port, TcpSocket socket, int client);
    void serveRtde(TcpSocket& socket, int client);
    void servePrimary(TcpSocket& socket);
    void serveDashboard(TcpSocket& socket);
    void serveGripper(TcpSocket& socket);
    void serveScene(TcpSocket& socket);
    void clockLoop();
    /// Controller time per clock step (s).
    double clockStep() const;
    void send(TcpSocket& socket, std::string_view bytes, std::string& pending);
    bool stalled() const;
    void runProgram(std::shared_ptr<const urscript::Program> program, std::string name);

    EmulatorOptions m_options;
    std::unique_ptr<Controller> m_controller;
    std::unique_ptr<Polyscope> m_polyscope; // the dashboard's program store, on its thread
    EmulatorPorts m_ports;
    std::vector<std::unique_ptr<Port>> m_listeners;
    std::thread m_clock;
    std::atomic<bool> m_quit{false};
    std::atomic<int> m_accepted{0};
    std::atomic<int> m_generation{0}; ///< bumped by dropConnections()
    std::atomic<double> m_stallUntil{0.0};

    std::mutex m_connectionsMutex;
    std::vector<std::thread> m_connections;

    std::function<void(const std::string&)> m_programObserver;
    std::mutex m_programMutex; // one program at a time
    std::thread m_program;
};

} // namespace evlm::ur::emulator
