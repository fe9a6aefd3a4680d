#pragma once

// The RTDE protocol (port 30004) as the UR manuals describe it: packets, the controller's
// field-type table, recipes and data packages. Both sides use it: the driver (RtdeClient) and
// the controller emulator. Pure functions over bytes, so the fuzz target reaches all of it.

#include "robot/ur/bytes.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace evlm::ur::rtde {

inline constexpr int kPort = 30004;
/// Strict clients refuse any packet of 4096 bytes or more.
inline constexpr std::size_t kMaxPacket = 4095;

enum class Type : std::uint8_t {
    RequestProtocolVersion = 'V',
    GetUrControlVersion = 'v',
    TextMessage = 'M',
    DataPackage = 'U',
    SetupOutputs = 'O',
    SetupInputs = 'I',
    Start = 'S',
    Pause = 'P',
};

struct Packet {
    std::uint8_t type = 0;
    std::string payload;
};

/// uint16 size (header included) + uint8 type + payload. Throws ProtocolError when the
/// payload would make the packet longer than kMaxPacket.
std::string encode(Type type, std::string_view payload);

/// Splits a byte stream into packets however the network cut it: feed what a read returned,
/// then take packets until none is whole. Several packets in one read and one packet over
/// several reads both work.
class Framer {
public:
    void feed(std::string_view bytes) { m_buffer.append(bytes); }
    /// The next whole packet; nullopt when more bytes are needed. Throws ProtocolError on a
    /// size below the header or above kMaxPacket (the stream cannot be resynchronised).
    std::optional<Packet> next();
    std::size_t buffered() const { return m_buffer.size(); }

private:
    std::string m_buffer;
};

enum class FieldType {
    Bool,
    Uint8,
    Int32,
    Uint32,
    Uint64,
    Double,
    Vector3d,
    Vector6d,
    Vector6Int32,
    Vector6Uint32,
};

std::string_view nameOf(FieldType type); ///< "DOUBLE", "VECTOR6D"
std::optional<FieldType> fieldTypeNamed(std::string_view name);
std::size_t sizeOf(FieldType type);

/// The controller's type of an output ("actual_q" -> VECTOR6D); nullopt for a name the
/// controller does not know (it answers NOT_FOUND).
std::optional<FieldType> outputType(std::string_view name);
/// The same for inputs ("speed_slider_fraction" -> DOUBLE).
std::optional<FieldType> inputType(std::string_view name);

using Value = std::variant<bool, std::uint8_t, std::int32_t, std::uint32_t, std::uint64_t, double,
                           std::array<double, 3>, std::array<double, 6>,
                           std::array<std::int32_t, 6>, std::array<std::uint32_t, 6>>;

FieldType typeOf(const Value& value);
/// A value of the given type, zero.
Value zeroOf(FieldType type);

struct Recipe {
    std::uint8_t id = 0;
    std::vector<std::string> names;
    std::vector<FieldType> types;
};

/// A data package: uint8 recipe id + the values in recipe order, each as its type.
/// Throws ProtocolError when a value's type is not the recipe's.
std::string encodeData(const Recipe& recipe, const std::vector<Value>& values);
/// Throws ProtocolError when the payload is not exactly the recipe's size or names another
/// recipe.
std::vector<Value> decodeData(const Recipe& recipe, std::string_view payload);

// The handshake, one function per message and side.
std::string requestProtocolVersion(std::uint16_t version);
std::uint16_t parseRequestProtocolVersion(std::string_view payload);
std::string acceptedReply(bool accepted); ///< V, S and P replies
bool parseAcceptedReply(std::string_view payload, std::string_view what);

struct ControllerVersion {
    std::uint32_t major = 0, minor = 0, bugfix = 0, build = 0;
    std::string text() const; ///< "5.11.1.108318"
};
std::string controllerVersionReply(const ControllerVersion& version);
ControllerVersion parseControllerVersionReply(std::string_view payload);

/// Protocol 2: double frequency + comma-separated names. Protocol 1: names only.
std::string setupOutputs(int protocol, double frequency, const std::vector<std::string>& names);
struct OutputSetup {
    double frequency = 0.0;
    std::vector<std::string> names;
};
OutputSetup parseSetupOutputs(int protocol, std::string_view payload);
std::string setupInputs(const std::vector<std::string>& names);
std::vector<std::string> parseSetupInputs(std::string_view payload);

/// Setup replies: recipe id + comma-separated type names, with NOT_FOUND / IN_USE in place of
/// the fields the controller refuses. Protocol 1 has no recipe id (0 stands for it).
struct SetupReply {
    std::uint8_t recipeId = 0;
    std::vector<std::string> types; ///< as sent: "DOUBLE", "NOT_FOUND", "IN_USE"
};
std::string setupReply(int protocol, const SetupReply& reply);
SetupReply parseSetupReply(int protocol, std::string_view payload);

/// Protocol 2 text message: uint8 length + message, uint8 length + source, uint8 level.
struct TextMessage {
    std::string message;
    std::string source;
    std::uint8_t level = 3; ///< 0 exception, 1 error, 2 warning, 3 info
};
std::string textMessage(const TextMessage& message);
TextMessage parseTextMessage(std::string_view payload);

std::vector<std::string> splitNames(std::string_view commaSeparated);

} // namespace evlm::ur::rtde
