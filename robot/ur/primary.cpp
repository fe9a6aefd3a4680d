#include "robot/ur/primary.h"

#include <cctype>

namespace evlm::ur::primary {

std::string encode(std::uint8_t type, std::string_view payload) {
    ByteWriter w;
    w.u32(static_cast<std::uint32_t>(payload.size() + 5));
    w.u8(type);
    w.bytes(payload);
    return w.take();
}

std::optional<Packet> Framer::next() {
    if (m_buffer.size() < 5)
        return std::nullopt;
    ByteReader r(m_buffer, "primary header");
    const std::uint32_t size = r.u32("size");
    if (size < 5 || size > kMaxPacket)
        throw ProtocolError("primary header: a packet size of " + std::to_string(size) +
                            " bytes; the stream is out of step");
    if (m_buffer.size() < size)
        return std::nullopt;
    Packet p;
    p.type = static_cast<std::uint8_t>(m_buffer[4]);
    p.payload = m_buffer.substr(5, size - 5u);
    m_buffer.erase(0, size);
    return p;
}

std::string encodeMessage(const RobotMessageHeader& header, const Message& message) {
    ByteWriter w;
    w.u64(header.timestamp);
    w.i8(header.source);
    std::visit(
        [&w](const auto& m) {
            using T = std::decay_t<decltype(m)>;
            if constexpr (std::is_same_v<T, VersionMessage>) {
                w.u8(Version);
                w.shortString(m.projectName);
                w.u8(m.major);
                w.u8(m.minor);
                w.i32(m.bugfix);
                w.i32(m.build);
                w.bytes(m.buildDate);
            } else if constexpr (std::is_same_v<T, KeyMessage>) {
                w.u8(Key);
                w.i32(m.code);
                w.i32(m.argument);
                w.shortString(m.title);
                w.bytes(m.text);
            } else if constexpr (std::is_same_v<T, TextMessage>) {
                w.u8(Text);
                w.bytes(m.text);
            } else if constexpr (std::is_same_v<T, RuntimeExceptionMessage>) {
                w.u8(RuntimeException);
                w.i32(m.line);
                w.i32(m.column);
                w.bytes(m.text);
            } else {
                w.u8(m.type);
            }
        },
        message);
    return w.take();
}

Message parseMessage(std::string_view payload) {
    ByteReader r(payload, "primary robot message");
    r.u64("timestamp");
    r.i8("source");
    const std::uint8_t type = r.u8("message type");
    switch (type) {
    case Version: {
        VersionMessage m;
        m.projectName = std::string(r.shortString("project name"));
        m.major = r.u8("major version");
        m.minor = r.u8("minor version");
        m.bugfix = r.i32("bugfix version");
        m.build = r.i32("build number");
        m.buildDate = std::string(r.rest());
        return m;
    }
    case Key: {
        KeyMessage m;
        m.code = r.i32("code");
        m.argument = r.i32("argument");
        m.title = std::string(r.shortString("title"));
        m.text = std::string(r.rest());
        return m;
    }
    case Text:
        return TextMessage{std::string(r.rest())};
    case RuntimeException: {
        RuntimeExceptionMessage m;
        m.line = r.i32("line");
        m.column = r.i32("column");
        m.text = std::string(r.rest());
        return m;
    }
    default:
        return OtherMessage{type};
    }
}

std::string encodeRobotState(const RobotStateData& state) {
    ByteWriter w;
    if (state.mode) {
        const RobotModeData& m = *state.mode;
        w.u32(46);
        w.u8(static_cast<std::uint8_t>(SubPackage::RobotModeData));
        w.u64(m.timestamp);
        for (const bool b : {m.realRobotConnected, m.robotEnabled, m.powerOn, m.emergencyStopped,
                             m.protectiveStopped, m.programRunning, m.programPaused})
            w.u8(b ? 1 : 0);
        w.i8(m.robotMode);
        w.u8(m.controlMode);
        w.f64(m.targetSpeedFraction);
        w.f64(m.speedScaling);
        w.f64(m.targetSpeedFractionLimit);
    }
    if (state.kinematics) {
        const KinematicsInfoData& k = *state.kinematics;
        w.u32(225);
        w.u8(static_cast<std::uint8_t>(SubPackage::KinematicsInfo));
        for (const auto c : k.checksum)
            w.u32(c);
        for (const auto* column : {&k.dhTheta, &k.dhA, &k.dhD, &k.dhAlpha})
            for (const double v : *column)
                w.f64(v);
        w.u32(k.calibrationStatus);
    }
    return w.take();
}

RobotStateData parseRobotState(std::string_view payload) {
    RobotStateData state;
    ByteReader r(payload, "primary robot state");
    while (!r.atEnd()) {
        const std::uint32_t length = r.u32("sub-package length");
        // What remains holds the type byte and the content: length - 4 bytes.
        if (length < 5 || length - 4 > r.remaining())
            throw ProtocolError("primary robot state: a sub-package of " + std::to_string(length) +
                                " bytes where " + std::to_string(r.remaining() + 4) + " remain");
        const std::uint8_t type = r.u8("sub-package type");
        ByteReader sub(r.bytes(length - 5, "sub-package"), "primary robot state sub-package");
        if (type == static_cast<std::uint8_t>(SubPackage::RobotModeData)) {
            RobotModeData m;
            m.timestamp = sub.u64("timestamp");
            bool* flags[] = {&m.realRobotConnected, &m.robotEnabled,      &m.powerOn,
                             &m.emergencyStopped,   &m.protectiveStopped, &m.programRunning,
                             &m.programPaused};
            for (bool* f : flags)
                *f = sub.u8("robot mode flag") != 0;
            m.robotMode = sub.i8("robot mode");
            m.controlMode = sub.u8("control mode");
            m.targetSpeedFraction = sub.f64("target speed fraction");
            m.speedScaling = sub.f64("speed scaling");
            m.targetSpeedFractionLimit = sub.f64("target speed fraction limit");
            state.mode = m; // newer controllers append fields: the rest is not read
        } else if (type == static_cast<std::uint8_t>(SubPackage::KinematicsInfo)) {
            KinematicsInfoData k;
            for (auto& c : k.checksum)
                c = sub.u32("checksum");
            for (auto* column : {&k.dhTheta, &k.dhA, &k.dhD, &k.dhAlpha})
                for (double& v : *column)
                    v = sub.f64("DH parameter");
            k.calibrationStatus = sub.u32("calibration status");
            state.kinematics = k;
        }
    }
    return state;
}

std::optional<std::string> programName(std::string_view program, std::string* problem) {
    auto fail = [problem](std::string why) -> std::optional<std::string> {
        if (problem)
            *problem = std::move(why);
        return std::nullopt;
    };
    std::size_t i = 0;
    while (i < program.size() && std::isspace(static_cast<unsigned char>(program[i])))
        ++i;
    std::string_view rest = program.substr(i);
    if (!rest.starts_with("def ") && !rest.starts_with("sec "))
        return fail("a program starts with 'def name():' or 'sec name():'");
    rest.remove_prefix(4);
    std::size_t n = 0;
    while (n < rest.size() && (std::isalnum(static_cast<unsigned char>(rest[n])) || rest[n] == '_'))
        ++n;
    if (n == 0 || !rest.substr(n).starts_with("():"))
        return fail("the program's first line is not 'def name():'");
    if (program.empty() || program.back() != '\n')
        return fail("a program must end in a newline");
    return std::string(rest.substr(0, n));
}

} // namespace evlm::ur::primary
