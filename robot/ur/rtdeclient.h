#pragma once

// The driver's RTDE connection: the handshake (protocol 2, else 1; the controller's version;
// one output recipe and one input recipe), then a reader thread of its own that decodes every
// data package at the controller's rate and writes the inputs (the speed slider and the
// heartbeat the running program watches). A stream silent for longer than the limit (100 ms)
// is a fault: the state stops being current, and the driver ends the primitive.

#include "robot/ur/controllerstate.h"
#include "robot/ur/rtde.h"
#include "robot/ur/tcp.h"

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace evlm::ur {

/// What the driver reads from the output recipe.
struct RtdeState {
    double timestamp = 0.0; ///< the controller's clock, s
    std::array<double, 6> q{};
    std::array<double, 6> tcpPose{};  ///< x y z (m) + axis-angle, base frame
    std::array<double, 6> tcpForce{}; ///< N, Nm
    RobotMode robotMode = RobotMode::Disconnected;
    SafetyMode safetyMode = SafetyMode::Undefined;
    RuntimeState runtimeState = RuntimeState::Stopped;
    std::uint32_t robotStatusBits = 0;
    std::uint32_t safetyStatusBits = 0;
    double speedScaling = 0.0;
    double targetSpeedFraction = 0.0;
    std::array<std::int32_t, 3> registers{}; ///< output_int_register_24..26
    std::uint64_t sequence = 0;              ///< data packages received so far
    std::chrono::steady_clock::time_point received{};

    bool programRunning() const { return robotStatusBits & robot_status::ProgramRunning; }
    double effectiveSpeed() const { return speedScaling * targetSpeedFraction; }
};

struct RtdeHandshake {
    int protocol = 0;
    rtde::ControllerVersion version;
    double frequency = 0.0;
    std::vector<std::string> outputs;
    std::vector<std::string> outputTypes;
    std::uint8_t outputRecipe = 0;
    std::vector<std::string> inputs;
    std::vector<std::string> inputTypes;
    std::uint8_t inputRecipe = 0;
    std::string summary() const; ///< "RTDE protocol 2, controller 5.11.1.108318, 500 Hz, ..."
};

struct RtdeClientOptions {
    double frequency = 0.0; ///< 0: the controller's rate (500 Hz e-Series, 125 Hz CB3)
    std::chrono::milliseconds silenceLimit{100};
    std::chrono::milliseconds heartbeatPeriod{20};
    std::chrono::milliseconds replyTimeout{1000};
    /// How long an input IN_USE is asked for again before connecting gives up.
    std::chrono::milliseconds inUseGrace{1500};
};

class RtdeClient {
public:
    static const std::vector<std::string>& outputNames();
    static const std::vector<std::string>& inputNames();

    RtdeClient() = default;
    ~RtdeClient();
    RtdeClient(const RtdeClient&) = delete;
    RtdeClient& operator=(const RtdeClient&) = delete;

    /// Connects, negotiates, sets up both recipes and starts the stream and the reader thread.
    /// Throws NetworkError or ProtocolError naming the step that failed (NOT_FOUND names the
    /// fields; IN_USE names the input another client owns).
    RtdeHandshake connect(const std::string& host, int port = rtde::kPort,
                          RtdeClientOptions options = {});
    /// Pauses the stream and closes. Safe to call twice.
    void disconnect();

    /// The newest state; `fault()` says whether it is still current.
    RtdeState latest() const;
    /// Blocks until a package newer than `sequence` arrives; nullopt after `timeout` or a fault.
    std::optional<RtdeState> waitNewer(std::uint64_t sequence, std::chrono::milliseconds timeout);
    /// Why the stream ended (silent, closed, malformed); empty while it runs.
    std::string fault() const;
    bool isRunning() const;

    /// The speed slider, 0..1, written with the next input package.
    void setSpeedSlider(double fraction);
    /// Stops the heartbeat (a test of the program's watchdog does this).
    void setHeartbeatEnabled(bool enabled) { m_heartbeat = enabled; }

    using Observer = std::function<void(const RtdeState&)>;
    /// Called on the reader thread for every package: copy and return.
    void setObserver(Observer observer);

private:
    rtde::Packet awaitReply(rtde::Type type, std::string_view step);
    void readLoop();
    void sendInputs();
    void setFault(std::string why);

    RtdeClientOptions m_options;
    TcpSocket m_socket;
    rtde::Framer m_framer;
    rtde::Recipe m_outputs;
    rtde::Recipe m_inputs;
    std::thread m_reader;
    std::atomic<bool> m_quit{false};
    std::atomic<bool> m_heartbeat{true};
    std::atomic<double> m_speedSlider{0.1};
    std::int32_t m_beat = 0; // reader thread only

    mutable std::mutex m_mutex; // guards what follows
    std::condition_variable m_updated;
    RtdeState m_state;
    std::string m_fault;
    bool m_running = false;
    Observer m_observer;
};

} // namespace evlm::ur
