#pragma once

// The primary / secondary interface (ports 30001 / 30002): the stream of robot state and robot
// messages the controller sends every client, and the URScript programs it accepts. Only what
// the driver reads and the emulator writes: the VERSION, KEY, TEXT and RUNTIME_EXCEPTION robot
// messages here, and ROBOT_STATE with its sub-packages in robotstate.h.

#include "robot/ur/bytes.h"
#include "robot/ur/robotstate.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace evlm::ur::primary {

inline constexpr int kPrimaryPort = 30001;
inline constexpr int kSecondaryPort = 30002;
/// A packet larger than this is not the controller speaking.
inline constexpr std::size_t kMaxPacket = 1u << 20;

enum PacketType : std::uint8_t { RobotState = 16, RobotMessage = 20, ProgramState = 25 };
enum MessageType : std::uint8_t {
    Text = 0,
    Version = 3,
    SafetyMode = 5,
    ErrorCode = 6,
    Key = 7,
    RuntimeException = 10,
};

struct Packet {
    std::uint8_t type = 0;
    std::string payload;
};

/// int32 size (header included) + uint8 type + payload.
std::string encode(std::uint8_t type, std::string_view payload);

/// Splits the stream into packets however the network cut it (see rtde::Framer).
class Framer {
public:
    void feed(std::string_view bytes) { m_buffer.append(bytes); }
    std::optional<Packet> next(); ///< throws ProtocolError on an impossible size
private:
    std::string m_buffer;
};

struct VersionMessage {
    std::string projectName = "URControl";
    std::uint8_t major = 0, minor = 0;
    std::int32_t bugfix = 0, build = 0;
    std::string buildDate;
};
struct KeyMessage {
    std::int32_t code = 0, argument = 0;
    std::string title; ///< "PROGRAM_XXX_STARTED"
    std::string text;  ///< the program's name
};
struct TextMessage {
    std::string text;
};
struct RuntimeExceptionMessage {
    std::int32_t line = 0, column = 0;
    std::string text;
};
/// The safety system changed mode (a protective stop, an emergency stop, back to normal).
struct SafetyModeMessage {
    std::int32_t code = 0, argument = 0;
    std::uint8_t mode = 1; ///< the safety mode now (controllerstate.h SafetyMode)
    std::uint32_t reportDataType = 0, reportData = 0;
};
/// An error code as the log shows it, "C<code>A<argument>", with its report level and text.
struct ErrorCodeMessage {
    std::int32_t code = 0, argument = 0;
    std::int32_t reportLevel = 0; ///< 0 debug, 1 info, 2 warning, 3 violation, 4 fault
    std::uint8_t dataType = 0;
    std::uint32_t data = 0;
    std::string text;
};
struct OtherMessage {
    std::uint8_t type = 0;
};

struct RobotMessageHeader {
    std::uint64_t timestamp = 0;
    std::int8_t source = -2;
};
using Message = std::variant<VersionMessage, KeyMessage, TextMessage, RuntimeExceptionMessage,
                             SafetyModeMessage, ErrorCodeMessage, OtherMessage>;

std::string encodeMessage(const RobotMessageHeader& header, const Message& message);
/// The payload of a RobotMessage packet; throws ProtocolError on a malformed one.
Message parseMessage(std::string_view payload);

/// A URScript program as the controller takes it: "def name():" ... "end" and a newline;
/// nullopt with `problem` set when the text is not one.
std::optional<std::string> programName(std::string_view program, std::string* problem = nullptr);

} // namespace evlm::ur::primary
