#pragma once

// The UR controller's modes and status bits, named as the controller names them, for the
// driver, the emulator and the console's robot panel (which must show every one decoded).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace evlm::ur {

enum class RobotMode : std::int32_t {
    NoController = -1,
    Disconnected = 0,
    ConfirmSafety = 1,
    Booting = 2,
    PowerOff = 3,
    PowerOn = 4,
    Idle = 5,
    Backdrive = 6,
    Running = 7,
    UpdatingFirmware = 8,
};

enum class SafetyMode : std::int32_t {
    Normal = 1,
    Reduced = 2,
    ProtectiveStop = 3,
    Recovery = 4,
    SafeguardStop = 5,
    SystemEmergencyStop = 6,
    RobotEmergencyStop = 7,
    Violation = 8,
    Fault = 9,
    ValidateJointId = 10,
    Undefined = 11,
    AutomaticModeSafeguardStop = 12,
    ThreePositionEnablingStop = 13,
};

enum class RuntimeState : std::uint32_t {
    Stopping = 0,
    Stopped = 1,
    Playing = 2,
    Pausing = 3,
    Paused = 4,
    Resuming = 5,
};

/// robot_status_bits
namespace robot_status {
inline constexpr std::uint32_t PowerOn = 1u << 0;
inline constexpr std::uint32_t ProgramRunning = 1u << 1;
inline constexpr std::uint32_t TeachButton = 1u << 2;
inline constexpr std::uint32_t PowerButton = 1u << 3;
} // namespace robot_status

/// safety_status_bits
namespace safety_status {
inline constexpr std::uint32_t Normal = 1u << 0;
inline constexpr std::uint32_t Reduced = 1u << 1;
inline constexpr std::uint32_t ProtectiveStopped = 1u << 2;
inline constexpr std::uint32_t Recovery = 1u << 3;
inline constexpr std::uint32_t SafeguardStopped = 1u << 4;
inline constexpr std::uint32_t SystemEmergencyStopped = 1u << 5;
inline constexpr std::uint32_t RobotEmergencyStopped = 1u << 6;
inline constexpr std::uint32_t EmergencyStopped = 1u << 7;
inline constexpr std::uint32_t Violation = 1u << 8;
inline constexpr std::uint32_t Fault = 1u << 9;
inline constexpr std::uint32_t StoppedDueToSafety = 1u << 10;
} // namespace safety_status

/// The dashboard's spelling: "RUNNING", "PROTECTIVE_STOP"; "UNKNOWN(42)" for others.
std::string nameOf(RobotMode mode);
std::string nameOf(SafetyMode mode);
std::string nameOf(RuntimeState state);
std::optional<RobotMode> robotModeNamed(std::string_view name);
std::optional<SafetyMode> safetyModeNamed(std::string_view name);

/// "power on", "program running": the names of the bits set.
std::vector<std::string> robotStatusNames(std::uint32_t bits);
/// "normal", "protective stopped", ...
std::vector<std::string> safetyStatusNames(std::uint32_t bits);

/// Whether the arm may be sent a program: powered, brakes released, normal or reduced safety.
bool safeToMove(RobotMode robot, SafetyMode safety);

/// The safety_status_bits a controller reports in a safety mode.
std::uint32_t safetyStatusBitsFor(SafetyMode mode);

} // namespace evlm::ur
