#pragma once

// The dashboard server (port 29999): one ASCII command a line, one reply a line. The client
// waits at most a second for each reply (a strict controller answers within one), and the
// reply parsers name what they expected, so "power on" on a controller that is not listening
// says so instead of hanging.

#include "robot/ur/controllerstate.h"
#include "robot/ur/tcp.h"

#include <chrono>
#include <mutex>
#include <string>
#include <string_view>

namespace evlm::ur::dashboard {

inline constexpr int kPort = 29999;
inline constexpr std::string_view kGreeting = "Connected: Universal Robots Dashboard Server";

struct PolyscopeVersion {
    int major = 0, minor = 0, bugfix = 0, build = 0;
    std::string text; ///< as the controller wrote it
    bool isESeries() const { return major >= 5; }
};

// Reply parsers: each throws ProtocolError naming the reply when it is not the expected one.
RobotMode parseRobotMode(std::string_view reply);   ///< "Robotmode: RUNNING"
SafetyMode parseSafetyMode(std::string_view reply); ///< "Safetymode: NORMAL"
/// "URSoftware 5.11.1.108318 (Nov 14 2021)"; CB3 writes "URSoftware 3.15.7.106331 (...)".
PolyscopeVersion parsePolyscopeVersion(std::string_view reply);
/// "true" / "false" (5.6+), also "Robot is in remote control: true"
bool parseRemoteControl(std::string_view reply);

class Client {
public:
    /// Connects and reads the greeting (within `greetingTimeout`); throws NetworkError, or
    /// ProtocolError when what answers is not a dashboard server.
    void connect(const std::string& host, int port = kPort,
                 std::chrono::milliseconds greetingTimeout = std::chrono::seconds(10));
    bool isConnected() const;
    void disconnect();

    /// Sends one command and returns its reply line. Throws NetworkError when the connection
    /// breaks or no reply comes within `timeout`. Safe from any thread (one command at a time).
    std::string command(std::string_view line,
                        std::chrono::milliseconds timeout = std::chrono::seconds(1));

    RobotMode robotMode() { return parseRobotMode(command("robotmode")); }
    SafetyMode safetyMode() { return parseSafetyMode(command("safetymode")); }
    PolyscopeVersion polyscopeVersion() {
        return parsePolyscopeVersion(command("PolyscopeVersion"));
    }

    /// "power on", then robotmode polled until IDLE or RUNNING; throws ProtocolError naming
    /// the last mode when `within` passes.
    void powerOn(std::chrono::milliseconds within = std::chrono::seconds(30));
    /// "brake release", then robotmode polled until RUNNING.
    void brakeRelease(std::chrono::milliseconds within = std::chrono::seconds(30));
    /// The controller's own answer: "Protective stop releasing", or why it refused.
    std::string unlockProtectiveStop() { return command("unlock protective stop"); }

private:
    void waitForMode(std::initializer_list<RobotMode> wanted, std::chrono::milliseconds within,
                     std::string_view after);
    mutable std::mutex m_mutex;
    TcpSocket m_socket;
};

} // namespace evlm::ur::dashboard
