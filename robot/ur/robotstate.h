#pragma once

// The primary / secondary interface's ROBOT_STATE message (type 16): the sub-packages a UR
// controller sends at 10 Hz, each a uint32 length (its 5-byte header included), a uint8 type and
// its fields, big-endian. Laid out as the Client Interface documentation gives them for an
// e-Series controller (PolyScope 5.x) and a CB3 (3.10 and later); where the two differ the
// `Generation` decides. Lengths, header included:
//
//   type                        e-Series  CB3   sent
//   0 robot mode data             47      47    every message
//   1 joint data                 251     251    every message
//   2 tool data                   37      37    every message
//   3 masterboard data            75      75    every message (91 with a Euromap67 interface)
//   4 cartesian info             101     101    every message
//   5 kinematics info            225     225    first message after connect, and on a change
//   6 configuration data         445     445    first message after connect, and on a change
//   7 force mode data             61      61    every message
//   8 additional info              9       8    every message
//   9 calibration data            53      53    every message
//  10 safety data                 43       -    every message (its fields are not published)
//  11 tool communication info     26       -    every message
//  12 tool mode info               8       -    every message

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace evlm::ur::primary {

enum class SubPackage : std::uint8_t {
    RobotModeData = 0,
    JointData = 1,
    ToolData = 2,
    MasterboardData = 3,
    CartesianInfo = 4,
    KinematicsInfo = 5,
    ConfigurationData = 6,
    ForceModeData = 7,
    AdditionalInfo = 8,
    CalibrationData = 9,
    SafetyData = 10,
    ToolCommunicationInfo = 11,
    ToolModeInfo = 12,
};

/// Whose layouts: they differ between a CB3 and an e-Series controller.
enum class Generation { CB3, ESeries };

/// Joint modes (joint data, tool data): as the controller reports each motor.
enum JointMode : std::uint8_t {
    JointPowerOff = 239,
    JointBooting = 247,
    JointRunning = 253,
    JointIdle = 255,
};

struct RobotModeData {
    std::uint64_t timestamp = 0;
    bool realRobotConnected = false, robotEnabled = false, powerOn = false,
         emergencyStopped = false, protectiveStopped = false, programRunning = false,
         programPaused = false;
    std::int8_t robotMode = 0;
    std::uint8_t controlMode = 0; ///< 0 position, 1 teach, 2 force, 3 torque
    double targetSpeedFraction = 0.0, speedScaling = 0.0, targetSpeedFractionLimit = 1.0;
    std::uint8_t reserved = 0; ///< "for internal use" (CB3 3.5 and later, e-Series)
};

struct JointState {
    double q = 0.0, qTarget = 0.0, qd = 0.0;                       ///< rad, rad, rad/s
    float current = 0.0f, voltage = 0.0f, motorTemperature = 0.0f; ///< A, V, degrees C
    float microTemperature = 0.0f;                                 ///< deprecated: 0
    std::uint8_t mode = JointPowerOff;
};
struct JointData {
    std::array<JointState, 6> joints{};
};

struct ToolData {
    std::array<std::uint8_t, 2> analogInputRange{};
    std::array<double, 2> analogInput{};
    float voltage48V = 0.0f;
    std::uint8_t outputVoltage = 0; ///< V: 0, 12 or 24
    float current = 0.0f, temperature = 0.0f;
    std::uint8_t mode = JointPowerOff;
};

struct MasterboardData {
    std::uint32_t digitalInputBits = 0, digitalOutputBits = 0;
    std::array<std::uint8_t, 2> analogInputRange{};
    std::array<double, 2> analogInput{};
    std::array<std::int8_t, 2> analogOutputDomain{};
    std::array<double, 2> analogOutput{};
    float temperature = 0.0f, robotVoltage48V = 0.0f, robotCurrent = 0.0f, ioCurrent = 0.0f;
    std::uint8_t safetyMode = 1;
    bool reducedMode = false;
    bool euromap67Installed = false;
    /// Only with a Euromap67 interface installed.
    std::uint32_t euromapInputBits = 0, euromapOutputBits = 0;
    float euromapVoltage = 0.0f, euromapCurrent = 0.0f;
    std::uint32_t reserved = 0; ///< "used by Universal Robots software only"
    std::uint8_t operationalModeSelectorInput = 0, threePositionEnablingDeviceInput = 0;
    std::uint8_t reserved2 = 0;
};

struct CartesianInfo {
    std::array<double, 6> pose{};      ///< x y z (m), rx ry rz (axis-angle, rad)
    std::array<double, 6> tcpOffset{}; ///< the TCP in the flange's frame, the same way
};

struct KinematicsInfoData {
    std::array<std::uint32_t, 6> checksum{};
    std::array<double, 6> dhTheta{}, dhA{}, dhD{}, dhAlpha{};
    std::uint32_t calibrationStatus = 2; ///< 2: calibrated
};

struct ConfigurationData {
    std::array<double, 6> jointMinLimit{}, jointMaxLimit{};          ///< rad
    std::array<double, 6> jointMaxSpeed{}, jointMaxAcceleration{};   ///< rad/s, rad/s^2
    double vJointDefault = 1.047, aJointDefault = 1.396;             ///< rad/s, rad/s^2
    double vToolDefault = 0.25, aToolDefault = 1.2, eqRadius = 0.25; ///< m/s, m/s^2, m
    std::array<double, 6> dhA{}, dhD{}, dhAlpha{}, dhTheta{};        ///< m, m, rad, rad
    std::int32_t masterboardVersion = 0, controllerBoxType = 0;
    std::int32_t robotType = 1; ///< 1 UR5, 2 UR10, 3 UR3, 4 UR16
    std::int32_t robotSubType = 0;
};

struct ForceModeData {
    std::array<double, 6> wrench{}; ///< Fx Fy Fz (N), Frx Fry Frz (N m)
    double robotDexterity = 0.0;
};

struct AdditionalInfo {
    bool freedriveButtonPressed = false, freedriveButtonEnabled = false;
    bool ioEnabledFreedrive = false;
    std::uint8_t reserved = 0; ///< e-Series only
};

struct CalibrationData {
    std::array<double, 6> values{}; ///< the force-torque sensor's; for Universal Robots' use
};

/// e-Series only. Universal Robots does not publish its fields; sent with its real length so
/// that a client skipping it by that length stays in step.
struct SafetyData {
    std::uint32_t reserved = 0;
    std::array<std::uint8_t, 2> flags{};
    std::array<double, 4> values{};
};

struct ToolCommunicationInfo { ///< e-Series only
    bool enabled = false;
    std::int32_t baudRate = 115200, parity = 0, stopBits = 1;
    float rxIdleChars = 1.5f, txIdleChars = 3.5f;
};

struct ToolModeInfo { ///< e-Series only
    std::uint8_t outputMode = 0, digitalOutputMode0 = 0, digitalOutputMode1 = 0;
};

struct RobotStateData {
    std::optional<RobotModeData> mode;
    std::optional<JointData> joints;
    std::optional<ToolData> tool;
    std::optional<MasterboardData> masterboard;
    std::optional<CartesianInfo> cartesian;
    std::optional<KinematicsInfoData> kinematics;
    std::optional<ConfigurationData> configuration;
    std::optional<ForceModeData> forceMode;
    std::optional<AdditionalInfo> additional;
    std::optional<CalibrationData> calibration;
    std::optional<SafetyData> safety;
    std::optional<ToolCommunicationInfo> toolCommunication;
    std::optional<ToolModeInfo> toolMode;
};

/// The sub-packages that are set, in the order a controller sends them (0 1 4 5 9 3 2 6 7 8 10
/// 11 12); those `generation` does not send (10-12 on a CB3) are left out.
std::string encodeRobotState(const RobotStateData& state,
                             Generation generation = Generation::ESeries);
/// The payload of a RobotState packet, read with `generation`'s layouts. A sub-package of an
/// unknown type is skipped by its length, and one longer than its fields has the rest skipped
/// (newer controllers append fields); throws ProtocolError when a length does not fit what
/// remains or a sub-package ends before its fields.
RobotStateData parseRobotState(std::string_view payload,
                               Generation generation = Generation::ESeries);

} // namespace evlm::ur::primary
