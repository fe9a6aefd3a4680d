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
            } else if constexpr (std::is_same_v<T, SafetyModeMessage>) {
                w.u8(SafetyMode);
                w.i32(m.code);
                w.i32(m.argument);
                w.u8(m.mode);
                w.u32(m.reportDataType);
                w.u32(m.reportData);
            } else if constexpr (std::is_same_v<T, ErrorCodeMessage>) {
                w.u8(ErrorCode);
                w.i32(m.code);
                w.i32(m.argument);
                w.i32(m.reportLevel);
                w.u8(m.dataType);
                w.u32(m.data);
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
    case SafetyMode: {
        SafetyModeMessage m;
        m.code = r.i32("message code");
        m.argument = r.i32("message argument");
        m.mode = r.u8("safety mode");
        m.reportDataType = r.u32("report data type");
        m.reportData = r.u32("report data");
        return m;
    }
    case ErrorCode: {
        ErrorCodeMessage m;
        m.code = r.i32("message code");
        m.argument = r.i32("message argument");
        m.reportLevel = r.i32("report level");
        m.dataType = r.u8("data type");
        m.data = r.u32("data");
        m.text = std::string(r.rest());
        return m;
    }
    default:
        return OtherMessage{type};
    }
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
