#pragma once

// The Robotiq 2F-85 through the Robotiq URCap's socket (port 63352): "SET VAR val ..." answered
// "ack", "GET VAR" answered "VAR val". A controller under e-stop answers "?": the gripper is
// unreachable, which the client reports as a fault, never as a missed grasp.

#include "robot/ur/tcp.h"

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace evlm::ur::robotiq {

inline constexpr int kPort = 63352;

/// gOBJ
enum class ObjectStatus : int {
    Moving = 0,
    ContactOpening = 1,
    ContactClosing = 2, ///< stopped on an object while closing: it holds something
    AtRequested = 3,    ///< reached the requested position: nothing in between (or lost)
};

/// The gripper's fault code (FLT) as a sentence; empty for 0.
std::string faultText(int code);

/// "SET POS 255 SPE 100 FOR 50 GTO 1"
std::string setCommand(const std::vector<std::pair<std::string, int>>& values);
/// "OBJ 2" for "OBJ" -> 2; throws ProtocolError naming the reply otherwise (and for "?").
int parseGetReply(std::string_view variable, std::string_view reply);
/// true for "ack"; throws ProtocolError for "?" and anything else.
void expectAck(std::string_view command, std::string_view reply);

/// Thrown when the gripper cannot be reached or faults (FLT set, "?" answers).
class GripperFault : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct MoveResult {
    ObjectStatus object = ObjectStatus::Moving;
    int position = 0; ///< POS, 0 open .. 255 closed
};

class Client {
public:
    void connect(const std::string& host, int port = kPort);
    void disconnect();
    bool isConnected() const;

    void set(const std::vector<std::pair<std::string, int>>& values);
    int get(std::string_view variable);

    /// Reset until ACT 0 and STA 0, activate, wait for STA 3. Throws GripperFault on timeout
    /// or a fault code.
    void activate(std::chrono::milliseconds within = std::chrono::seconds(5));
    bool isActive() { return get("STA") == 3; }

    /// Moves to `position` (0 open .. 255 closed) and waits until the gripper reports where
    /// it stopped; `stop` is polled between polls and ends the wait early (nullopt).
    std::optional<MoveResult> move(int position, int speed, int force,
                                   std::chrono::milliseconds within,
                                   const std::function<bool()>& stop);

private:
    std::string exchange(const std::string& line);
    mutable std::mutex m_mutex;
    TcpSocket m_socket;
};

} // namespace evlm::ur::robotiq
