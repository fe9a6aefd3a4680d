#include "robot/ur/robotiq.h"

#include "robot/ur/bytes.h"

#include <charconv>
#include <thread>

namespace evlm::ur::robotiq {

namespace {
std::string quoted(std::string_view s) {
    return "'" + std::string(s.substr(0, 80)) + (s.size() > 80 ? "...'" : "'");
}
} // namespace

std::string faultText(int code) {
    switch (code) {
    case 0x00:
        return {};
    case 0x05:
        return "action delayed: the gripper must be activated first";
    case 0x07:
        return "the activation bit is not set";
    case 0x08:
        return "the maximum operating temperature is exceeded; let it cool";
    case 0x09:
        return "no communication for at least a second";
    case 0x0A:
        return "under minimum operating voltage";
    case 0x0B:
        return "automatic release in progress";
    case 0x0C:
        return "internal fault; contact Robotiq";
    case 0x0D:
        return "activation fault: check that nothing blocks the fingers";
    case 0x0E:
        return "overcurrent triggered";
    case 0x0F:
        return "automatic release completed";
    default:
        return "fault code " + std::to_string(code);
    }
}

std::string setCommand(const std::vector<std::pair<std::string, int>>& values) {
    std::string line = "SET";
    for (const auto& [name, value] : values)
        line += " " + name + " " + std::to_string(value);
    return line;
}

int parseGetReply(std::string_view variable, std::string_view reply) {
    if (reply == "?")
        throw GripperFault("the gripper answered '?' to GET " + std::string(variable) +
                           ": it is unreachable (an e-stop, or the URCap is not running)");
    if (!reply.starts_with(variable) || reply.size() < variable.size() + 2 ||
        reply[variable.size()] != ' ')
        throw ProtocolError("the gripper answered " + quoted(reply) + " to GET " +
                            std::string(variable));
    const std::string_view digits = reply.substr(variable.size() + 1);
    int value = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec != std::errc() || end != digits.data() + digits.size() || value < 0 || value > 255)
        throw ProtocolError("the gripper answered " + quoted(reply) + " to GET " +
                            std::string(variable) + " (a number 0..255 expected)");
    return value;
}

void expectAck(std::string_view command, std::string_view reply) {
    if (reply == "ack")
        return;
    if (reply == "?")
        throw GripperFault("the gripper answered '?' to " + std::string(command) +
                           ": it is unreachable (an e-stop, or the URCap is not running)");
    throw ProtocolError("the gripper answered " + quoted(reply) + " to " + std::string(command));
}

void Client::connect(const std::string& host, int port) {
    std::lock_guard lock(m_mutex);
    m_socket = TcpSocket::connect(host, port, std::chrono::seconds(3));
}

void Client::disconnect() {
    std::lock_guard lock(m_mutex);
    m_socket.close();
}

bool Client::isConnected() const {
    std::lock_guard lock(m_mutex);
    return m_socket.isOpen();
}

std::string Client::exchange(const std::string& line) {
    std::lock_guard lock(m_mutex);
    if (!m_socket.isOpen())
        throw GripperFault("the gripper is not connected");
    try {
        m_socket.sendAll(line + "\n");
        const auto reply = m_socket.receiveLine(std::chrono::seconds(1), 256);
        if (!reply)
            throw GripperFault("the gripper did not answer '" + line + "' within 1 s");
        return *reply;
    } catch (const NetworkError& e) {
        m_socket.close();
        throw GripperFault(std::string("the gripper's connection broke: ") + e.what());
    }
}

void Client::set(const std::vector<std::pair<std::string, int>>& values) {
    const std::string line = setCommand(values);
    expectAck(line, exchange(line));
}

int Client::get(std::string_view variable) {
    return parseGetReply(variable, exchange("GET " + std::string(variable)));
}

void Client::activate(std::chrono::milliseconds within) {
    const auto deadline = std::chrono::steady_clock::now() + within;
    auto waitUntil = [&](auto done, const char* what) {
        while (!done()) {
            if (std::chrono::steady_clock::now() > deadline)
                throw GripperFault(std::string("the gripper did not ") + what + " within " +
                                   std::to_string(within.count() / 1000) + " s");
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
    };
    set({{"ACT", 0}, {"ATR", 0}});
    waitUntil([&] { return get("ACT") == 0 && get("STA") == 0; }, "reset");
    set({{"ACT", 1}});
    waitUntil(
        [&] {
            if (const int flt = get("FLT"); flt != 0 && flt != 0x05 && flt != 0x07)
                throw GripperFault("the gripper faulted while activating: " + faultText(flt));
            return get("STA") == 3;
        },
        "activate");
}

std::optional<MoveResult> Client::move(int position, int speed, int force,
                                       std::chrono::milliseconds within,
                                       const std::function<bool()>& stop) {
    set({{"POS", position}, {"SPE", speed}, {"FOR", force}, {"GTO", 1}});
    const auto deadline = std::chrono::steady_clock::now() + within;
    // The request is taken once PRE echoes it; only then does OBJ describe this move.
    while (get("PRE") != position) {
        if (stop && stop())
            return std::nullopt;
        if (std::chrono::steady_clock::now() > deadline)
            throw GripperFault("the gripper did not take the request to move to " +
                               std::to_string(position));
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    while (true) {
        if (stop && stop())
            return std::nullopt;
        const int obj = get("OBJ");
        if (obj != 0)
            return MoveResult{static_cast<ObjectStatus>(obj), get("POS")};
        if (const int flt = get("FLT"); flt != 0)
            throw GripperFault("the gripper faulted: " + faultText(flt));
        if (std::chrono::steady_clock::now() > deadline)
            throw GripperFault("the gripper was still moving after " +
                               std::to_string(within.count()) + " ms");
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

} // namespace evlm::ur::robotiq
