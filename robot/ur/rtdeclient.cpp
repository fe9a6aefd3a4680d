#include "robot/ur/rtdeclient.h"

#include <algorithm>
#include <cmath>

namespace evlm::ur {

namespace {

template <typename T>
T as(const rtde::Value& v) {
    if (const T* p = std::get_if<T>(&v))
        return *p;
    return T{};
}

} // namespace

const std::vector<std::string>& RtdeClient::outputNames() {
    static const std::vector<std::string> names = {"timestamp",
                                                   "actual_q",
                                                   "actual_TCP_pose",
                                                   "actual_TCP_force",
                                                   "robot_mode",
                                                   "safety_mode",
                                                   "runtime_state",
                                                   "robot_status_bits",
                                                   "safety_status_bits",
                                                   "speed_scaling",
                                                   "target_speed_fraction",
                                                   "output_int_register_24",
                                                   "output_int_register_25",
                                                   "output_int_register_26"};
    return names;
}

const std::vector<std::string>& RtdeClient::inputNames() {
    static const std::vector<std::string> names = {"speed_slider_mask", "speed_slider_fraction",
                                                   "input_int_register_24"};
    return names;
}

std::string RtdeHandshake::summary() const {
    std::string s = "RTDE protocol " + std::to_string(protocol) + ", controller " + version.text() +
                    ", " + std::to_string(static_cast<int>(frequency)) + " Hz, output recipe " +
                    std::to_string(outputRecipe) + " (" + std::to_string(outputs.size()) +
                    " fields), input recipe " + std::to_string(inputRecipe) + " (" +
                    std::to_string(inputs.size()) + " fields)";
    return s;
}

RtdeClient::~RtdeClient() {
    disconnect();
}

rtde::Packet RtdeClient::awaitReply(rtde::Type type, std::string_view step) {
    const auto deadline = std::chrono::steady_clock::now() + m_options.replyTimeout;
    while (true) {
        while (auto p = m_framer.next()) {
            if (p->type == static_cast<std::uint8_t>(type))
                return std::move(*p);
            // Text messages and stray data packages before the reply are not the answer.
        }
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0)
            throw NetworkError("the controller at " + m_socket.peer() + " did not answer " +
                               std::string(step) + " within " +
                               std::to_string(m_options.replyTimeout.count()) + " ms");
        m_framer.feed(m_socket.receiveSome(left));
    }
}

RtdeHandshake RtdeClient::connect(const std::string& host, int port, RtdeClientOptions options) {
    disconnect();
    m_options = options;
    m_framer = {};
    m_socket = TcpSocket::connect(host, port, std::chrono::seconds(3));
    RtdeHandshake h;

    for (const std::uint16_t version : {std::uint16_t{2}, std::uint16_t{1}}) {
        m_socket.sendAll(rtde::encode(rtde::Type::RequestProtocolVersion,
                                      rtde::requestProtocolVersion(version)));
        const rtde::Packet reply =
            awaitReply(rtde::Type::RequestProtocolVersion, "the protocol version request");
        if (rtde::parseAcceptedReply(reply.payload, "RTDE protocol version reply")) {
            h.protocol = version;
            break;
        }
    }
    if (h.protocol == 0)
        throw ProtocolError("the controller at " + m_socket.peer() +
                            " accepts neither RTDE protocol 2 nor 1");

    m_socket.sendAll(rtde::encode(rtde::Type::GetUrControlVersion, {}));
    h.version = rtde::parseControllerVersionReply(
        awaitReply(rtde::Type::GetUrControlVersion, "the controller version request").payload);

    h.frequency = options.frequency > 0 ? options.frequency : (h.version.major >= 5 ? 500 : 125);
    h.outputs = outputNames();
    m_socket.sendAll(rtde::encode(rtde::Type::SetupOutputs,
                                  rtde::setupOutputs(h.protocol, h.frequency, h.outputs)));
    const rtde::SetupReply outputs = rtde::parseSetupReply(
        h.protocol, awaitReply(rtde::Type::SetupOutputs, "the output setup").payload);
    if (outputs.types.size() != h.outputs.size())
        throw ProtocolError("the controller typed " + std::to_string(outputs.types.size()) +
                            " of the " + std::to_string(h.outputs.size()) + " outputs asked for");
    std::string missing;
    for (std::size_t i = 0; i < outputs.types.size(); ++i) {
        if (outputs.types[i] == "NOT_FOUND") {
            missing += (missing.empty() ? "" : ", ") + h.outputs[i];
            continue;
        }
        const auto type = rtde::fieldTypeNamed(outputs.types[i]);
        if (!type || type != rtde::outputType(h.outputs[i]))
            throw ProtocolError("the controller types output '" + h.outputs[i] + "' as '" +
                                outputs.types[i] + "'");
        m_outputs.types.push_back(*type);
    }
    if (!missing.empty())
        throw ProtocolError("the controller does not know the outputs " + missing +
                            " (NOT_FOUND; " +
                            "a controller older than 3.10 / 5.4 lacks some): update PolyScope");
    m_outputs.id = outputs.recipeId;
    m_outputs.names = h.outputs;
    h.outputTypes = outputs.types;
    h.outputRecipe = outputs.recipeId;

    h.inputs = inputNames();
    // An input IN_USE is asked for again for a while, as the official client redoes its setup:
    // the client that owned it may be on its way out (a console reconnecting).
    rtde::SetupReply inputs;
    for (const auto giveUp = std::chrono::steady_clock::now() + options.inUseGrace;;) {
        m_socket.sendAll(rtde::encode(rtde::Type::SetupInputs, rtde::setupInputs(h.inputs)));
        inputs = rtde::parseSetupReply(
            h.protocol, awaitReply(rtde::Type::SetupInputs, "the input setup").payload);
        const bool inUse =
            std::find(inputs.types.begin(), inputs.types.end(), "IN_USE") != inputs.types.end();
        if (!inUse || std::chrono::steady_clock::now() >= giveUp)
            break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (inputs.types.size() != h.inputs.size())
        throw ProtocolError("the controller typed " + std::to_string(inputs.types.size()) +
                            " of the " + std::to_string(h.inputs.size()) + " inputs asked for");
    for (std::size_t i = 0; i < inputs.types.size(); ++i) {
        if (inputs.types[i] == "IN_USE")
            throw ProtocolError("another RTDE client owns the input '" + h.inputs[i] +
                                "' (IN_USE): close it (another console, ur_rtde, the External "
                                "Control URCap) and connect again");
        if (inputs.types[i] == "NOT_FOUND")
            throw ProtocolError("the controller does not know the input '" + h.inputs[i] + "'");
        const auto type = rtde::fieldTypeNamed(inputs.types[i]);
        if (!type || type != rtde::inputType(h.inputs[i]))
            throw ProtocolError("the controller types input '" + h.inputs[i] + "' as '" +
                                inputs.types[i] + "'");
        m_inputs.types.push_back(*type);
    }
    m_inputs.id = inputs.recipeId;
    m_inputs.names = h.inputs;
    h.inputTypes = inputs.types;
    h.inputRecipe = inputs.recipeId;

    m_socket.sendAll(rtde::encode(rtde::Type::Start, {}));
    if (!rtde::parseAcceptedReply(awaitReply(rtde::Type::Start, "the start request").payload,
                                  "RTDE start reply"))
        throw ProtocolError("the controller refused to start the RTDE stream");

    {
        std::lock_guard lock(m_mutex);
        m_fault.clear();
        m_running = true;
        m_state = {};
    }
    m_quit = false;
    m_reader = std::thread([this] { readLoop(); });
    return h;
}

void RtdeClient::disconnect() {
    m_quit = true;
    if (m_reader.joinable())
        m_reader.join();
    if (m_socket.isOpen()) {
        try {
            m_socket.sendAll(rtde::encode(rtde::Type::Pause, {}));
        } catch (const NetworkError&) {
            // closing anyway
        }
        m_socket.close();
    }
    m_outputs = {};
    m_inputs = {};
    std::lock_guard lock(m_mutex);
    m_running = false;
}

void RtdeClient::sendInputs() {
    if (m_heartbeat)
        ++m_beat;
    const double slider = std::clamp(m_speedSlider.load(), 0.0, 1.0);
    m_socket.sendAll(
        rtde::encode(rtde::Type::DataPackage,
                     rtde::encodeData(m_inputs, {std::uint32_t{1}, slider, std::int32_t{m_beat}})));
}

void RtdeClient::readLoop() {
    using clock = std::chrono::steady_clock;
    auto lastPackage = clock::now();
    auto lastInputs = clock::time_point{};
    try {
        while (!m_quit) {
            const auto now = clock::now();
            if (now - lastInputs >= m_options.heartbeatPeriod) {
                sendInputs();
                lastInputs = now;
            }
            const std::string bytes = m_socket.receiveSome(std::chrono::milliseconds(5));
            m_framer.feed(bytes);
            while (auto p = m_framer.next()) {
                if (p->type != static_cast<std::uint8_t>(rtde::Type::DataPackage))
                    continue; // a late reply or a text message
                const std::vector<rtde::Value> v = rtde::decodeData(m_outputs, p->payload);
                RtdeState s;
                s.timestamp = as<double>(v[0]);
                s.q = as<std::array<double, 6>>(v[1]);
                s.tcpPose = as<std::array<double, 6>>(v[2]);
                s.tcpForce = as<std::array<double, 6>>(v[3]);
                s.robotMode = static_cast<RobotMode>(as<std::int32_t>(v[4]));
                s.safetyMode = static_cast<SafetyMode>(as<std::int32_t>(v[5]));
                s.runtimeState = static_cast<RuntimeState>(as<std::uint32_t>(v[6]));
                s.robotStatusBits = as<std::uint32_t>(v[7]);
                s.safetyStatusBits = as<std::uint32_t>(v[8]);
                s.speedScaling = as<double>(v[9]);
                s.targetSpeedFraction = as<double>(v[10]);
                for (int i = 0; i < 3; ++i)
                    s.registers[static_cast<std::size_t>(i)] =
                        as<std::int32_t>(v[static_cast<std::size_t>(11 + i)]);
                s.received = clock::now();
                lastPackage = s.received;
                Observer observer;
                {
                    std::lock_guard lock(m_mutex);
                    s.sequence = m_state.sequence + 1;
                    m_state = s;
                    observer = m_observer;
                }
                m_updated.notify_all();
                if (observer)
                    observer(s);
            }
            if (clock::now() - lastPackage > m_options.silenceLimit) {
                setFault("the RTDE stream from " + m_socket.peer() + " was silent for " +
                         std::to_string(m_options.silenceLimit.count()) +
                         " ms: the controller or the network is down");
                return;
            }
        }
    } catch (const std::exception& e) {
        // NetworkError, ProtocolError: the stream is over either way; nothing leaves the thread.
        setFault(std::string("the RTDE stream ended: ") + e.what());
    }
}

void RtdeClient::setFault(std::string why) {
    {
        std::lock_guard lock(m_mutex);
        m_fault = std::move(why);
        m_running = false;
    }
    m_updated.notify_all();
}

RtdeState RtdeClient::latest() const {
    std::lock_guard lock(m_mutex);
    return m_state;
}

std::optional<RtdeState> RtdeClient::waitNewer(std::uint64_t sequence,
                                               std::chrono::milliseconds timeout) {
    std::unique_lock lock(m_mutex);
    if (!m_updated.wait_for(lock, timeout,
                            [&] { return m_state.sequence > sequence || !m_running; }) ||
        !m_running)
        return std::nullopt;
    return m_state;
}

std::string RtdeClient::fault() const {
    std::lock_guard lock(m_mutex);
    return m_fault;
}

bool RtdeClient::isRunning() const {
    std::lock_guard lock(m_mutex);
    return m_running;
}

void RtdeClient::setSpeedSlider(double fraction) {
    if (std::isfinite(fraction))
        m_speedSlider = std::clamp(fraction, 0.0, 1.0);
}

void RtdeClient::setObserver(Observer observer) {
    std::lock_guard lock(m_mutex);
    m_observer = std::move(observer);
}

} // namespace evlm::ur
