#include "robot/ur/emulator/statereport.h"

#include "robot/ur/emulator/controller.h"

namespace evlm::ur::emulator {

namespace {

/// How a motor reports itself in the robot's mode.
std::uint8_t jointModeOf(RobotMode mode) {
    switch (mode) {
    case RobotMode::Running:
    case RobotMode::Backdrive:
        return primary::JointRunning;
    case RobotMode::Idle:
    case RobotMode::PowerOn:
        return primary::JointIdle;
    case RobotMode::Booting:
        return primary::JointBooting;
    default:
        return primary::JointPowerOff;
    }
}

/// x y z and the rotation as an axis times its angle, as URScript writes a pose.
std::array<double, 6> poseVector(const Eigen::Isometry3d& p) {
    const Eigen::AngleAxisd r(p.rotation());
    const Eigen::Vector3d v = r.axis() * r.angle();
    return {p.translation().x(), p.translation().y(), p.translation().z(), v.x(), v.y(), v.z()};
}

primary::RobotModeData modeOf(const ControllerSnapshot& s) {
    primary::RobotModeData m;
    m.timestamp = static_cast<std::uint64_t>(s.timestamp * 1e6);
    m.realRobotConnected = true;
    m.robotEnabled = s.robotMode == RobotMode::Running;
    m.powerOn = s.robotStatusBits & robot_status::PowerOn;
    m.emergencyStopped = s.safetyMode == SafetyMode::RobotEmergencyStop ||
                         s.safetyMode == SafetyMode::SystemEmergencyStop;
    m.protectiveStopped = s.safetyMode == SafetyMode::ProtectiveStop;
    m.programRunning = s.programRunning;
    m.programPaused = s.runtimeState == RuntimeState::Paused;
    m.robotMode = static_cast<std::int8_t>(s.robotMode);
    m.targetSpeedFraction = s.targetSpeedFraction;
    m.speedScaling = s.speedScaling;
    return m;
}

primary::ConfigurationData configurationOf(const ControllerConfig& c) {
    primary::ConfigurationData d;
    for (std::size_t j = 0; j < 6; ++j) {
        d.jointMinLimit[j] = -c.jointLimits[j];
        d.jointMaxLimit[j] = c.jointLimits[j];
        d.jointMaxSpeed[j] = c.maxJointSpeed;
        d.jointMaxAcceleration[j] = c.maxJointAcceleration;
    }
    d.dhA = c.dh.a;
    d.dhD = c.dh.d;
    d.dhAlpha = c.dh.alpha;
    // The boards and the arm: a UR5e's as URSim 5 reports them; a CB3's UR5 on a CB3.1 box.
    d.masterboardVersion = c.isESeries() ? 6 : 3;
    d.controllerBoxType = c.isESeries() ? 4 : 1;
    d.robotType = 1; // UR5
    d.robotSubType = c.isESeries() ? 3 : 1;
    return d;
}

} // namespace

primary::RobotStateData stateReport(const ControllerSnapshot& s, const ControllerConfig& config,
                                    const Eigen::Isometry3d& tcpOffset, bool onConnect) {
    const bool powered = (s.robotStatusBits & robot_status::PowerOn) != 0;
    const std::uint8_t jointMode = jointModeOf(s.robotMode);
    primary::RobotStateData state;
    state.mode = modeOf(s);
    primary::JointData joints;
    for (std::size_t j = 0; j < 6; ++j) {
        primary::JointState& js = joints.joints[j];
        js.q = s.q[j];
        js.qTarget = s.q[j];
        js.qd = s.qd[j];
        js.current = powered ? 0.2f : 0.0f;
        js.voltage = powered ? 48.0f : 0.0f;
        js.motorTemperature = 32.0f;
        js.mode = jointMode;
    }
    state.joints = joints;
    primary::ToolData tool;
    tool.voltage48V = powered ? 48.0f : 0.0f;
    tool.outputVoltage = powered ? 24 : 0; // the gripper's supply
    tool.current = powered ? 0.05f : 0.0f;
    tool.temperature = 30.0f;
    tool.mode = jointMode;
    state.tool = tool;
    primary::MasterboardData board;
    board.temperature = 36.0f;
    board.robotVoltage48V = powered ? 48.0f : 0.0f;
    board.robotCurrent = powered ? 0.6f : 0.0f;
    board.ioCurrent = 0.08f;
    board.safetyMode = static_cast<std::uint8_t>(s.safetyMode);
    board.reducedMode = s.safetyMode == SafetyMode::Reduced;
    state.masterboard = board;
    state.cartesian = primary::CartesianInfo{s.tcpPose, poseVector(tcpOffset)};
    if (onConnect) {
        primary::KinematicsInfoData k;
        k.dhA = config.dh.a;
        k.dhD = config.dh.d;
        k.dhAlpha = config.dh.alpha;
        state.kinematics = k;
        state.configuration = configurationOf(config);
    }
    primary::ForceModeData force;
    force.wrench = s.tcpForce;
    state.forceMode = force;
    state.additional = primary::AdditionalInfo{};
    state.calibration = primary::CalibrationData{};
    state.safety = primary::SafetyData{};
    state.toolCommunication = primary::ToolCommunicationInfo{};
    state.toolMode = primary::ToolModeInfo{};
    return state;
}

} // namespace evlm::ur::emulator
