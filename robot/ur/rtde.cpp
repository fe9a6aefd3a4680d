#include "robot/ur/rtde.h"

#include <charconv>
#include <cmath>
#include <map>

namespace evlm::ur::rtde {

namespace {

std::string describeType(std::uint8_t type) {
    if (type >= 32 && type < 127)
        return std::string("'") + static_cast<char>(type) + "'";
    return std::to_string(type);
}

// Registers 0..47 are named with a number suffix; the tables list the fixed names.
std::optional<int> registerIndex(std::string_view name, std::string_view prefix, int first,
                                 int last) {
    if (!name.starts_with(prefix))
        return std::nullopt;
    const std::string_view digits = name.substr(prefix.size());
    if (digits.empty() || digits.size() > 3 || (digits.size() > 1 && digits[0] == '0'))
        return std::nullopt;
    int index = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
    if (ec != std::errc() || end != digits.data() + digits.size() || index < first || index > last)
        return std::nullopt;
    return index;
}

std::optional<FieldType> registerType(std::string_view name, std::string_view direction) {
    const std::string d(direction);
    if (registerIndex(name, d + "_int_register_", 0, 47))
        return FieldType::Int32;
    if (registerIndex(name, d + "_double_register_", 0, 47))
        return FieldType::Double;
    if (registerIndex(name, d + "_bit_register_", 64, 127))
        return FieldType::Bool;
    if (name == d + "_bit_registers0_to_31" || name == d + "_bit_registers32_to_63")
        return FieldType::Uint32;
    return std::nullopt;
}

} // namespace

std::string encode(Type type, std::string_view payload) {
    if (payload.size() + 3 > kMaxPacket)
        throw ProtocolError("RTDE packet " + describeType(static_cast<std::uint8_t>(type)) + ": " +
                            std::to_string(payload.size() + 3) +
                            " bytes is over the 4095 a controller accepts");
    ByteWriter w;
    w.u16(static_cast<std::uint16_t>(payload.size() + 3));
    w.u8(static_cast<std::uint8_t>(type));
    w.bytes(payload);
    return w.take();
}

std::optional<Packet> Framer::next() {
    if (m_buffer.size() < 3)
        return std::nullopt;
    ByteReader r(m_buffer, "RTDE header");
    const std::uint16_t size = r.u16("size");
    if (size < 3 || size > kMaxPacket)
        throw ProtocolError("RTDE header: a packet size of " + std::to_string(size) +
                            " bytes (a packet is 3 to 4095 bytes); the stream is out of step");
    if (m_buffer.size() < size)
        return std::nullopt;
    Packet p;
    p.type = static_cast<std::uint8_t>(m_buffer[2]);
    p.payload = m_buffer.substr(3, size - 3u);
    m_buffer.erase(0, size);
    return p;
}

std::string_view nameOf(FieldType type) {
    switch (type) {
    case FieldType::Bool:
        return "BOOL";
    case FieldType::Uint8:
        return "UINT8";
    case FieldType::Int32:
        return "INT32";
    case FieldType::Uint32:
        return "UINT32";
    case FieldType::Uint64:
        return "UINT64";
    case FieldType::Double:
        return "DOUBLE";
    case FieldType::Vector3d:
        return "VECTOR3D";
    case FieldType::Vector6d:
        return "VECTOR6D";
    case FieldType::Vector6Int32:
        return "VECTOR6INT32";
    case FieldType::Vector6Uint32:
        return "VECTOR6UINT32";
    }
    return "?";
}

std::optional<FieldType> fieldTypeNamed(std::string_view name) {
    for (const FieldType t :
         {FieldType::Bool, FieldType::Uint8, FieldType::Int32, FieldType::Uint32, FieldType::Uint64,
          FieldType::Double, FieldType::Vector3d, FieldType::Vector6d, FieldType::Vector6Int32,
          FieldType::Vector6Uint32})
        if (nameOf(t) == name)
            return t;
    return std::nullopt;
}

std::size_t sizeOf(FieldType type) {
    switch (type) {
    case FieldType::Bool:
    case FieldType::Uint8:
        return 1;
    case FieldType::Int32:
    case FieldType::Uint32:
        return 4;
    case FieldType::Uint64:
    case FieldType::Double:
        return 8;
    case FieldType::Vector3d:
        return 24;
    case FieldType::Vector6d:
        return 48;
    case FieldType::Vector6Int32:
    case FieldType::Vector6Uint32:
        return 24;
    }
    return 0;
}

std::optional<FieldType> outputType(std::string_view name) {
    using F = FieldType;
    // The controller's output table (RTDE guide), as the official client types each field.
    static const std::map<std::string_view, FieldType, std::less<>> table = {
        {"timestamp", F::Double},
        {"target_q", F::Vector6d},
        {"target_qd", F::Vector6d},
        {"target_qdd", F::Vector6d},
        {"target_current", F::Vector6d},
        {"target_moment", F::Vector6d},
        {"actual_q", F::Vector6d},
        {"actual_qd", F::Vector6d},
        {"actual_current", F::Vector6d},
        {"joint_control_output", F::Vector6d},
        {"actual_TCP_pose", F::Vector6d},
        {"actual_TCP_speed", F::Vector6d},
        {"actual_TCP_force", F::Vector6d},
        {"target_TCP_pose", F::Vector6d},
        {"target_TCP_speed", F::Vector6d},
        {"actual_digital_input_bits", F::Uint64},
        {"joint_temperatures", F::Vector6d},
        {"actual_execution_time", F::Double},
        {"robot_mode", F::Int32},
        {"joint_mode", F::Vector6Int32},
        {"safety_mode", F::Int32},
        {"safety_status", F::Int32},
        {"actual_tool_accelerometer", F::Vector3d},
        {"speed_scaling", F::Double},
        {"target_speed_fraction", F::Double},
        {"actual_momentum", F::Double},
        {"actual_main_voltage", F::Double},
        {"actual_robot_voltage", F::Double},
        {"actual_robot_current", F::Double},
        {"actual_joint_voltage", F::Vector6d},
        {"actual_digital_output_bits", F::Uint64},
        {"runtime_state", F::Uint32},
        {"elbow_position", F::Vector3d},
        {"elbow_velocity", F::Vector3d},
        {"robot_status_bits", F::Uint32},
        {"safety_status_bits", F::Uint32},
        {"analog_io_types", F::Uint32},
        {"standard_analog_input0", F::Double},
        {"standard_analog_input1", F::Double},
        {"standard_analog_output0", F::Double},
        {"standard_analog_output1", F::Double},
        {"io_current", F::Double},
        {"tool_mode", F::Uint32},
        {"tool_analog_input_types", F::Uint32},
        {"tool_analog_input0", F::Double},
        {"tool_analog_input1", F::Double},
        {"tool_output_voltage", F::Int32},
        {"tool_output_current", F::Double},
        {"tool_temperature", F::Double},
        {"tcp_force_scalar", F::Double},
        {"payload", F::Double},
        {"payload_cog", F::Vector3d},
        {"tcp_offset", F::Vector6d},
        {"script_control_line", F::Uint32},
        {"ft_raw_wrench", F::Vector6d},
    };
    if (const auto it = table.find(name); it != table.end())
        return it->second;
    if (auto t = registerType(name, "output"))
        return t;
    return registerType(name, "input"); // the inputs echo as outputs
}

std::optional<FieldType> inputType(std::string_view name) {
    using F = FieldType;
    static const std::map<std::string_view, FieldType, std::less<>> table = {
        {"speed_slider_mask", F::Uint32},
        {"speed_slider_fraction", F::Double},
        {"standard_digital_output_mask", F::Uint8},
        {"standard_digital_output", F::Uint8},
        {"configurable_digital_output_mask", F::Uint8},
        {"configurable_digital_output", F::Uint8},
        {"tool_digital_output_mask", F::Uint8},
        {"tool_digital_output", F::Uint8},
        {"standard_analog_output_mask", F::Uint8},
        {"standard_analog_output_type", F::Uint8},
        {"standard_analog_output_0", F::Double},
        {"standard_analog_output_1", F::Double},
        {"external_force_torque", F::Vector6d},
    };
    if (const auto it = table.find(name); it != table.end())
        return it->second;
    return registerType(name, "input");
}

FieldType typeOf(const Value& value) {
    static constexpr FieldType order[] = {
        FieldType::Bool,         FieldType::Uint8,        FieldType::Int32,    FieldType::Uint32,
        FieldType::Uint64,       FieldType::Double,       FieldType::Vector3d, FieldType::Vector6d,
        FieldType::Vector6Int32, FieldType::Vector6Uint32};
    return order[value.index()];
}

Value zeroOf(FieldType type) {
    switch (type) {
    case FieldType::Bool:
        return false;
    case FieldType::Uint8:
        return std::uint8_t{0};
    case FieldType::Int32:
        return std::int32_t{0};
    case FieldType::Uint32:
        return std::uint32_t{0};
    case FieldType::Uint64:
        return std::uint64_t{0};
    case FieldType::Double:
        return 0.0;
    case FieldType::Vector3d:
        return std::array<double, 3>{};
    case FieldType::Vector6d:
        return std::array<double, 6>{};
    case FieldType::Vector6Int32:
        return std::array<std::int32_t, 6>{};
    case FieldType::Vector6Uint32:
        return std::array<std::uint32_t, 6>{};
    }
    return 0.0;
}

std::string encodeData(const Recipe& recipe, const std::vector<Value>& values) {
    if (values.size() != recipe.types.size())
        throw ProtocolError("RTDE data package: " + std::to_string(values.size()) +
                            " values for a recipe of " + std::to_string(recipe.types.size()));
    ByteWriter w;
    w.u8(recipe.id);
    for (std::size_t i = 0; i < values.size(); ++i) {
        if (typeOf(values[i]) != recipe.types[i])
            throw ProtocolError("RTDE data package: field '" +
                                (i < recipe.names.size() ? recipe.names[i] : std::to_string(i)) +
                                "' is " + std::string(nameOf(recipe.types[i])) + ", the value " +
                                std::string(nameOf(typeOf(values[i]))));
        std::visit(
            [&w](const auto& v) {
                using T = std::decay_t<decltype(v)>;
                if constexpr (std::is_same_v<T, bool>)
                    w.u8(v ? 1 : 0);
                else if constexpr (std::is_same_v<T, std::uint8_t>)
                    w.u8(v);
                else if constexpr (std::is_same_v<T, std::int32_t>)
                    w.i32(v);
                else if constexpr (std::is_same_v<T, std::uint32_t>)
                    w.u32(v);
                else if constexpr (std::is_same_v<T, std::uint64_t>)
                    w.u64(v);
                else if constexpr (std::is_same_v<T, double>)
                    w.f64(v);
                else
                    for (const auto e : v) {
                        if constexpr (std::is_same_v<std::decay_t<decltype(e)>, double>)
                            w.f64(e);
                        else if constexpr (std::is_same_v<std::decay_t<decltype(e)>, std::int32_t>)
                            w.i32(e);
                        else
                            w.u32(e);
                    }
            },
            values[i]);
    }
    return w.take();
}

std::vector<Value> decodeData(const Recipe& recipe, std::string_view payload) {
    ByteReader r(payload, "RTDE data package");
    const std::uint8_t id = r.u8("recipe id");
    if (id != recipe.id)
        throw ProtocolError("RTDE data package: recipe " + std::to_string(id) + " where recipe " +
                            std::to_string(recipe.id) + " was set up");
    std::vector<Value> values;
    values.reserve(recipe.types.size());
    for (std::size_t i = 0; i < recipe.types.size(); ++i) {
        const std::string field = i < recipe.names.size() ? recipe.names[i] : std::to_string(i);
        switch (recipe.types[i]) {
        case FieldType::Bool:
            values.emplace_back(r.u8(field) != 0);
            break;
        case FieldType::Uint8:
            values.emplace_back(r.u8(field));
            break;
        case FieldType::Int32:
            values.emplace_back(r.i32(field));
            break;
        case FieldType::Uint32:
            values.emplace_back(r.u32(field));
            break;
        case FieldType::Uint64:
            values.emplace_back(r.u64(field));
            break;
        case FieldType::Double:
            values.emplace_back(r.f64(field));
            break;
        case FieldType::Vector3d: {
            std::array<double, 3> v{};
            for (double& e : v)
                e = r.f64(field);
            values.emplace_back(v);
            break;
        }
        case FieldType::Vector6d: {
            std::array<double, 6> v{};
            for (double& e : v)
                e = r.f64(field);
            values.emplace_back(v);
            break;
        }
        case FieldType::Vector6Int32: {
            std::array<std::int32_t, 6> v{};
            for (auto& e : v)
                e = r.i32(field);
            values.emplace_back(v);
            break;
        }
        case FieldType::Vector6Uint32: {
            std::array<std::uint32_t, 6> v{};
            for (auto& e : v)
                e = r.u32(field);
            values.emplace_back(v);
            break;
        }
        }
    }
    r.expectEnd();
    return values;
}

std::string requestProtocolVersion(std::uint16_t version) {
    ByteWriter w;
    w.u16(version);
    return w.take();
}

std::uint16_t parseRequestProtocolVersion(std::string_view payload) {
    ByteReader r(payload, "RTDE request protocol version");
    const std::uint16_t v = r.u16("protocol version");
    r.expectEnd();
    return v;
}

std::string acceptedReply(bool accepted) {
    return std::string(1, accepted ? '\1' : '\0');
}

bool parseAcceptedReply(std::string_view payload, std::string_view what) {
    ByteReader r(payload, what);
    const std::uint8_t v = r.u8("accepted");
    r.expectEnd();
    return v != 0;
}

std::string ControllerVersion::text() const {
    return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(bugfix) +
           "." + std::to_string(build);
}

std::string controllerVersionReply(const ControllerVersion& v) {
    ByteWriter w;
    w.u32(v.major);
    w.u32(v.minor);
    w.u32(v.bugfix);
    w.u32(v.build);
    return w.take();
}

ControllerVersion parseControllerVersionReply(std::string_view payload) {
    ByteReader r(payload, "RTDE controller version");
    ControllerVersion v;
    v.major = r.u32("major");
    v.minor = r.u32("minor");
    v.bugfix = r.u32("bugfix");
    v.build = r.u32("build");
    r.expectEnd();
    return v;
}

std::vector<std::string> splitNames(std::string_view text) {
    std::vector<std::string> out;
    if (text.empty())
        return out;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = text.find(',', start);
        out.emplace_back(
            text.substr(start, comma == std::string_view::npos ? comma : comma - start));
        if (comma == std::string_view::npos)
            break;
        start = comma + 1;
    }
    return out;
}

namespace {
std::string joinNames(const std::vector<std::string>& names) {
    std::string s;
    for (const std::string& n : names) {
        if (!s.empty())
            s += ',';
        s += n;
    }
    return s;
}
} // namespace

std::string setupOutputs(int protocol, double frequency, const std::vector<std::string>& names) {
    ByteWriter w;
    if (protocol >= 2)
        w.f64(frequency);
    w.bytes(joinNames(names));
    return w.take();
}

OutputSetup parseSetupOutputs(int protocol, std::string_view payload) {
    ByteReader r(payload, "RTDE setup outputs");
    OutputSetup s;
    if (protocol >= 2) {
        s.frequency = r.f64("output frequency");
        if (!std::isfinite(s.frequency) || s.frequency <= 0.0)
            throw ProtocolError("RTDE setup outputs: an output frequency of " +
                                std::to_string(s.frequency) + " Hz");
    }
    s.names = splitNames(r.rest());
    if (s.names.empty())
        throw ProtocolError("RTDE setup outputs: no field names");
    return s;
}

std::string setupInputs(const std::vector<std::string>& names) {
    return joinNames(names);
}

std::vector<std::string> parseSetupInputs(std::string_view payload) {
    std::vector<std::string> names = splitNames(payload);
    if (names.empty())
        throw ProtocolError("RTDE setup inputs: no field names");
    return names;
}

std::string setupReply(int protocol, const SetupReply& reply) {
    ByteWriter w;
    if (protocol >= 2)
        w.u8(reply.recipeId);
    w.bytes(joinNames(reply.types));
    return w.take();
}

SetupReply parseSetupReply(int protocol, std::string_view payload) {
    ByteReader r(payload, "RTDE setup reply");
    SetupReply s;
    if (protocol >= 2)
        s.recipeId = r.u8("recipe id");
    s.types = splitNames(r.rest());
    return s;
}

std::string textMessage(const TextMessage& m) {
    ByteWriter w;
    w.shortString(m.message);
    w.shortString(m.source);
    w.u8(m.level);
    return w.take();
}

TextMessage parseTextMessage(std::string_view payload) {
    ByteReader r(payload, "RTDE text message");
    TextMessage m;
    m.message = std::string(r.shortString("message"));
    m.source = std::string(r.shortString("source"));
    m.level = r.u8("warning level");
    r.expectEnd();
    return m;
}

} // namespace evlm::ur::rtde
