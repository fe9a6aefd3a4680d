#include "robot/ur/controllerstate.h"

#include <array>
#include <utility>

namespace evlm::ur {

namespace {

constexpr std::array<std::pair<RobotMode, std::string_view>, 10> kRobotModes = {{
    {RobotMode::NoController, "NO_CONTROLLER"},
    {RobotMode::Disconnected, "DISCONNECTED"},
    {RobotMode::ConfirmSafety, "CONFIRM_SAFETY"},
    {RobotMode::Booting, "BOOTING"},
    {RobotMode::PowerOff, "POWER_OFF"},
    {RobotMode::PowerOn, "POWER_ON"},
    {RobotMode::Idle, "IDLE"},
    {RobotMode::Backdrive, "BACKDRIVE"},
    {RobotMode::Running, "RUNNING"},
    {RobotMode::UpdatingFirmware, "UPDATING_FIRMWARE"},
}};

constexpr std::array<std::pair<SafetyMode, std::string_view>, 13> kSafetyModes = {{
    {SafetyMode::Normal, "NORMAL"},
    {SafetyMode::Reduced, "REDUCED"},
    {SafetyMode::ProtectiveStop, "PROTECTIVE_STOP"},
    {SafetyMode::Recovery, "RECOVERY"},
    {SafetyMode::SafeguardStop, "SAFEGUARD_STOP"},
    {SafetyMode::SystemEmergencyStop, "SYSTEM_EMERGENCY_STOP"},
    {SafetyMode::RobotEmergencyStop, "ROBOT_EMERGENCY_STOP"},
    {SafetyMode::Violation, "VIOLATION"},
    {SafetyMode::Fault, "FAULT"},
    {SafetyMode::ValidateJointId, "VALIDATE_JOINT_ID"},
    {SafetyMode::Undefined, "UNDEFINED_SAFETY_MODE"},
    {SafetyMode::AutomaticModeSafeguardStop, "AUTOMATIC_MODE_SAFEGUARD_STOP"},
    {SafetyMode::ThreePositionEnablingStop, "SYSTEM_THREE_POSITION_ENABLING_STOP"},
}};

template <typename Enum, std::size_t N>
std::string lookUp(const std::array<std::pair<Enum, std::string_view>, N>& table, Enum value) {
    for (const auto& [v, name] : table)
        if (v == value)
            return std::string(name);
    return "UNKNOWN(" + std::to_string(static_cast<long long>(value)) + ")";
}

template <typename Enum, std::size_t N>
std::optional<Enum> find(const std::array<std::pair<Enum, std::string_view>, N>& table,
                         std::string_view name) {
    for (const auto& [v, n] : table)
        if (n == name)
            return v;
    return std::nullopt;
}

std::vector<std::string> bitNames(std::uint32_t bits,
                                  std::initializer_list<std::string_view> names) {
    std::vector<std::string> out;
    std::uint32_t bit = 1;
    for (const std::string_view n : names) {
        if (bits & bit)
            out.emplace_back(n);
        bit <<= 1;
    }
    return out;
}

} // namespace

std::string nameOf(RobotMode mode) {
    return lookUp(kRobotModes, mode);
}
std::string nameOf(SafetyMode mode) {
    return lookUp(kSafetyModes, mode);
}

std::string nameOf(RuntimeState state) {
    constexpr std::array<std::string_view, 6> names = {"STOPPING", "STOPPED", "PLAYING",
                                                       "PAUSING",  "PAUSED",  "RESUMING"};
    const auto i = static_cast<std::uint32_t>(state);
    return i < names.size() ? std::string(names[i]) : "UNKNOWN(" + std::to_string(i) + ")";
}

std::optional<RobotMode> robotModeNamed(std::string_view name) {
    return find(kRobotModes, name);
}
std::optional<SafetyMode> safetyModeNamed(std::string_view name) {
    return find(kSafetyModes, name);
}

std::vector<std::string> robotStatusNames(std::uint32_t bits) {
    return bitNames(bits, {"power on", "program running", "teach button", "power button"});
}

std::vector<std::string> safetyStatusNames(std::uint32_t bits) {
    return bitNames(bits, {"normal", "reduced", "protective stopped", "recovery",
                           "safeguard stopped", "system e-stopped", "robot e-stopped", "e-stopped",
                           "violation", "fault", "stopped due to safety"});
}

bool safeToMove(RobotMode robot, SafetyMode safety) {
    return robot == RobotMode::Running &&
           (safety == SafetyMode::Normal || safety == SafetyMode::Reduced);
}

std::uint32_t safetyStatusBitsFor(SafetyMode mode) {
    using namespace safety_status;
    switch (mode) {
    case SafetyMode::Normal:
        return Normal;
    case SafetyMode::Reduced:
        return Reduced;
    case SafetyMode::ProtectiveStop:
        return ProtectiveStopped | StoppedDueToSafety;
    case SafetyMode::Recovery:
        return Recovery;
    case SafetyMode::SafeguardStop:
    case SafetyMode::AutomaticModeSafeguardStop:
    case SafetyMode::ThreePositionEnablingStop:
        return SafeguardStopped | StoppedDueToSafety;
    case SafetyMode::SystemEmergencyStop:
        return SystemEmergencyStopped | EmergencyStopped | StoppedDueToSafety;
    case SafetyMode::RobotEmergencyStop:
        return RobotEmergencyStopped | EmergencyStopped | StoppedDueToSafety;
    case SafetyMode::Violation:
        return Violation | StoppedDueToSafety;
    case SafetyMode::Fault:
        return Fault | StoppedDueToSafety;
    default:
        return StoppedDueToSafety;
    }
}

} // namespace evlm::ur
