#include "robot/ur/dashboard.h"

#include "robot/ur/bytes.h"

#include <algorithm>
#include <charconv>
#include <thread>

namespace evlm::ur::dashboard {

namespace {

std::string quoted(std::string_view reply) {
    return "'" + std::string(reply.substr(0, 120)) + (reply.size() > 120 ? "...'" : "'");
}

std::string_view afterPrefix(std::string_view reply, std::string_view prefix,
                             std::string_view what) {
    if (!reply.starts_with(prefix))
        throw ProtocolError("the dashboard answered " + quoted(reply) + " where " +
                            std::string(what) + " was expected");
    std::string_view rest = reply.substr(prefix.size());
    while (!rest.empty() && rest.front() == ' ')
        rest.remove_prefix(1);
    while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\r'))
        rest.remove_suffix(1);
    return rest;
}

} // namespace

RobotMode parseRobotMode(std::string_view reply) {
    const std::string_view name = afterPrefix(reply, "Robotmode:", "'Robotmode: MODE'");
    if (const auto mode = robotModeNamed(name))
        return *mode;
    throw ProtocolError("the dashboard reported an unknown robot mode " + quoted(name));
}

SafetyMode parseSafetyMode(std::string_view reply) {
    const std::string_view name = afterPrefix(reply, "Safetymode:", "'Safetymode: MODE'");
    if (const auto mode = safetyModeNamed(name))
        return *mode;
    throw ProtocolError("the dashboard reported an unknown safety mode " + quoted(name));
}

PolyscopeVersion parsePolyscopeVersion(std::string_view reply) {
    std::string_view rest = afterPrefix(reply, "URSoftware", "'URSoftware x.y.z.build (date)'");
    PolyscopeVersion v;
    v.text = std::string(reply);
    int* parts[] = {&v.major, &v.minor, &v.bugfix, &v.build};
    for (std::size_t i = 0; i < 4; ++i) {
        const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), *parts[i]);
        if (ec != std::errc() || (i < 2 && (end == rest.data() + rest.size() || *end != '.')))
            throw ProtocolError("the dashboard's version " + quoted(reply) +
                                " is not 'URSoftware x.y.z.build'");
        rest.remove_prefix(static_cast<std::size_t>(end - rest.data()));
        if (rest.empty() || rest.front() != '.')
            break;
        rest.remove_prefix(1);
    }
    return v;
}

bool parseRemoteControl(std::string_view reply) {
    std::string_view r = reply;
    if (const auto colon = r.rfind(':'); colon != std::string_view::npos)
        r = r.substr(colon + 1);
    while (!r.empty() && r.front() == ' ')
        r.remove_prefix(1);
    if (r == "true")
        return true;
    if (r == "false")
        return false;
    throw ProtocolError("the dashboard answered " + quoted(reply) +
                        " to 'is in remote control' (true or false expected; it needs 5.6+)");
}

void Client::connect(const std::string& host, int port, std::chrono::milliseconds greetingTimeout) {
    std::lock_guard lock(m_mutex);
    TcpSocket s = TcpSocket::connect(host, port, std::chrono::seconds(3));
    const auto greeting = s.receiveLine(greetingTimeout);
    if (!greeting)
        throw NetworkError("the dashboard server at " + s.peer() + " sent no greeting within " +
                           std::to_string(greetingTimeout.count() / 1000) + " s");
    if (!greeting->starts_with("Connected: Universal Robots Dashboard Server"))
        throw ProtocolError(s.peer() + " greeted with " + quoted(*greeting) +
                            ": it is not a UR dashboard server (port 29999)");
    m_socket = std::move(s);
}

bool Client::isConnected() const {
    std::lock_guard lock(m_mutex);
    return m_socket.isOpen();
}

void Client::disconnect() {
    std::lock_guard lock(m_mutex);
    m_socket.close();
}

std::string Client::command(std::string_view line, std::chrono::milliseconds timeout) {
    std::lock_guard lock(m_mutex);
    if (!m_socket.isOpen())
        throw NetworkError("the dashboard is not connected");
    try {
        m_socket.sendAll(std::string(line) + "\n");
        const auto reply = m_socket.receiveLine(timeout);
        if (!reply)
            throw NetworkError("the dashboard did not answer '" + std::string(line) + "' within " +
                               std::to_string(timeout.count()) + " ms");
        return *reply;
    } catch (const NetworkError&) {
        m_socket.close(); // a late reply would answer the next command: start over
        throw;
    }
}

void Client::waitForMode(std::initializer_list<RobotMode> wanted, std::chrono::milliseconds within,
                         std::string_view after) {
    const auto deadline = std::chrono::steady_clock::now() + within;
    RobotMode mode = robotMode();
    while (std::find(wanted.begin(), wanted.end(), mode) == wanted.end()) {
        if (std::chrono::steady_clock::now() > deadline)
            throw ProtocolError("after '" + std::string(after) + "' the robot stayed in " +
                                nameOf(mode) + " for " + std::to_string(within.count() / 1000) +
                                " s; check the pendant");
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        mode = robotMode();
    }
}

void Client::powerOn(std::chrono::milliseconds within) {
    const std::string reply = command("power on");
    if (!reply.starts_with("Powering on"))
        throw ProtocolError("the dashboard refused 'power on': " + quoted(reply));
    waitForMode({RobotMode::Idle, RobotMode::Running}, within, "power on");
}

void Client::brakeRelease(std::chrono::milliseconds within) {
    const std::string reply = command("brake release");
    if (!reply.starts_with("Brake releasing"))
        throw ProtocolError("the dashboard refused 'brake release': " + quoted(reply));
    waitForMode({RobotMode::Running}, within, "brake release");
}

} // namespace evlm::ur::dashboard
