#include "robot/ur/emulator/controller.h"

#include <algorithm>
#include <cmath>

namespace evlm::ur::emulator {

namespace {

/// The error codes logged with a safety stop (C<code>A<argument>). Universal Robots' service
/// manual lists the real ones; these two are this emulator's own, not checked against it (a
/// client acts on the message's type, the safety mode and the text, not on the number).
constexpr std::int32_t kProtectiveStopCode = 153;
constexpr std::int32_t kEmergencyStopCode = 250;

constexpr double kPowerOnSeconds = 0.4;
constexpr double kBrakeReleaseSeconds = 0.4;
constexpr double kActivationSeconds = 0.3;
constexpr double kGripperFullStrokeSeconds = 0.7; // at SPE 255
constexpr double kUnlockDelay = 5.0;              // seconds after a protective stop
constexpr std::size_t kMessagesKept = 512;

std::string trimmed(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
        s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
        s.remove_suffix(1);
    return std::string(s);
}

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.translation() = a.translation() + s * (b.translation() - a.translation());
    const Eigen::Quaterniond qa(a.rotation()), qb(b.rotation());
    out.linear() = qa.slerp(s, qb).toRotationMatrix();
    return out;
}

} // namespace

std::array<double, 6> toPoseVector(const Eigen::Isometry3d& pose) {
    const Eigen::AngleAxisd aa(pose.rotation());
    const Eigen::Vector3d r = aa.axis() * aa.angle();
    const Eigen::Vector3d t = pose.translation();
    return {t.x(), t.y(), t.z(), r.x(), r.y(), r.z()};
}

Eigen::Isometry3d fromPoseVector(const std::array<double, 6>& p) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
    const Eigen::Vector3d r(p[3], p[4], p[5]);
    const double angle = r.norm();
    if (angle > 1e-12)
        pose.linear() = Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
    return pose;
}

Controller::Controller(ControllerConfig config)
    : m_config(std::move(config)) {
    m_s.q = m_config.home;
    m_s.robotMode = RobotMode::PowerOff;
    m_s.safetyMode = SafetyMode::Normal;
    m_s.targetSpeedFraction = 0.1; // a slider that starts low, as the console's does
    refreshBitsLocked();
}

void Controller::refreshBitsLocked() {
    std::uint32_t bits = 0;
    const bool powered = m_s.robotMode == RobotMode::Idle || m_s.robotMode == RobotMode::Running ||
                         m_s.robotMode == RobotMode::PowerOn ||
                         m_s.robotMode == RobotMode::Backdrive;
    if (powered)
        bits |= robot_status::PowerOn;
    if (m_s.programRunning)
        bits |= robot_status::ProgramRunning;
    m_s.robotStatusBits = bits;
    m_s.safetyStatusBits = safetyStatusBitsFor(m_s.safetyMode);
    m_s.runtimeState = !m_s.programRunning ? RuntimeState::Stopped
                       : m_paused          ? RuntimeState::Paused
                                           : RuntimeState::Playing;
    const Eigen::Isometry3d tcp = robot::forwardKinematics(m_config.dh, m_s.q) * m_tcpOffset;
    m_s.tcpPose = toPoseVector(tcp);
    m_s.speedScaling = safeToMove(m_s.robotMode, m_s.safetyMode) ? 1.0 : 0.0;
}

double Controller::speedFactorLocked() const {
    return std::clamp(m_s.targetSpeedFraction, 0.0, 1.0) * m_s.speedScaling;
}

bool Controller::mustStopLocked() const {
    return !safeToMove(m_s.robotMode, m_s.safetyMode);
}

robot::JointVector Controller::ikNearestLocked(const Eigen::Isometry3d& tcp, bool& ok) const {
    const Eigen::Isometry3d flange = tcp * m_tcpOffset.inverse();
    const auto solution = robot::nearestSolution(robot::inverseKinematics(m_config.dh, flange),
                                                 m_s.q, m_config.jointLimits);
    ok = solution.has_value();
    return solution.value_or(m_s.q);
}

template <typename Done>
void Controller::waitLocked(std::unique_lock<std::mutex>& lock, Done done) {
    if (m_lockstep.onRunner()) {
        const std::function<bool()> f = done;
        m_lockstep.wait(lock, m_changed, f);
    } else {
        m_changed.wait(lock, done);
    }
}

void Controller::setLockstep(bool on) {
    std::lock_guard lock(m_mutex);
    m_lockstep.enable(on);
}

int Controller::addProgramThread() {
    std::lock_guard lock(m_mutex);
    return m_lockstep.add();
}

void Controller::beginProgramThread(int id) {
    std::unique_lock lock(m_mutex);
    m_lockstep.begin(lock, m_changed, id);
}

void Controller::endProgramThread(int id) {
    std::lock_guard lock(m_mutex);
    m_lockstep.end(m_changed, id);
    m_changed.notify_all(); // a join waits for it
}

void Controller::cancelProgramThread(int id) {
    std::lock_guard lock(m_mutex);
    m_lockstep.cancel(id);
}

bool Controller::waitFor(const std::function<bool()>& done) {
    std::unique_lock lock(m_mutex);
    waitLocked(lock, [&] { return done() || m_endProgram; });
    return done();
}

void Controller::tickArmLocked(double dt) {
    const robot::JointVector before = m_s.q;
    if (m_motion.active && !m_paused) {
        if (mustStopLocked()) {
            m_motion.active = false; // a safety stop halts at once (category 1/2 stop)
            m_motion.end = MotionEnd::SafetyStop;
        } else {
            Motion& m = m_motion;
            const double vcap = std::max(1e-4, m.vmax * std::max(speedFactorLocked(), 1e-3));
            const double remaining = m.length - m.travelled;
            if (m.stopping) {
                m.speed -= m.decel * dt;
            } else if (remaining <= m.speed * m.speed / (2 * m.amax)) {
                m.speed = std::max(m.speed - m.amax * dt, std::min(vcap, 0.05 * m.vmax));
            } else {
                m.speed = std::min(m.speed + m.amax * dt, vcap);
            }
            if (m.speed <= 0.0) {
                m.active = false;
                m.end = MotionEnd::Aborted;
            } else {
                m.travelled = std::min(m.length, m.travelled + m.speed * dt);
                const double s = m.length > 0 ? m.travelled / m.length : 1.0;
                if (m.linear) {
                    bool ok = false;
                    const robot::JointVector q =
                        ikNearestLocked(interpolate(m.startPose, m.targetPose, s), ok);
                    if (!ok) {
                        m.active = false;
                        m.end = MotionEnd::Unreachable;
                    } else {
                        m_s.q = q;
                    }
                } else {
                    for (std::size_t i = 0; i < 6; ++i)
                        m_s.q[i] = m.start[i] + s * (m.target[i] - m.start[i]);
                }
                if (m.active && m.travelled >= m.length) {
                    m.active = false;
                    m.end = MotionEnd::Reached;
                }
            }
        }
    } else if (m_stream.kind != Stream::None && !m_paused) {
        streamLocked(dt);
    } else if (m_forceMode && !mustStopLocked()) {
        Eigen::Isometry3d tcp = robot::forwardKinematics(m_config.dh, m_s.q) * m_tcpOffset;
        tcp.translation() += m_forceDirection * m_forceSpeed * speedFactorLocked() * dt;
        bool ok = false;
        const robot::JointVector q = ikNearestLocked(tcp, ok);
        if (ok)
            m_s.q = q;
    }
    for (std::size_t i = 0; i < 6; ++i)
        m_s.qd[i] = dt > 0 ? (m_s.q[i] - before[i]) / dt : 0.0;
}

void Controller::tickGripperLocked(double dt) {
    // The gripper: activation, then motion toward the requested position.
    GripperRegisters& g = m_gripper;
    if (g.act == 0) {
        g.sta = 0;
    } else if (g.sta != 3) {
        g.sta = 1;
        if ((g.activationLeft -= dt) <= 0) {
            g.sta = 3;
            g.flt = 0;
        }
    } else if (g.gto == 1 && g.obj == 2 && !g.holding.empty() && m_config.stillBetweenFingers &&
               !m_config.stillBetweenFingers(g.holding)) {
        g.holding.clear(); // it slipped out: the fingers close on through (gOBJ 3 next)
        g.obj = 0;
    } else if (g.gto == 1 && g.obj == 0 && !m_estop) {
        const double rate = 255.0 / kGripperFullStrokeSeconds * std::max(g.spe, 1) / 255.0;
        const double step = rate * dt;
        const bool closing = g.pre > g.position;
        if (closing && g.holding.empty() && g.position > 100 && m_config.objectBetweenFingers) {
            const Eigen::Isometry3d tcp =
                robot::forwardKinematics(m_config.dh, m_s.q) * m_tcpOffset;
            if (auto object = m_config.objectBetweenFingers(tcp)) {
                g.holding = *object;
                g.obj = 2;
            }
        }
        if (g.obj == 0) {
            if (std::abs(g.pre - g.position) <= step) {
                g.position = g.pre;
                g.obj = 3;
            } else {
                g.position += closing ? step : -step;
            }
            if (!closing)
                g.holding.clear();
        }
        g.pos = static_cast<int>(std::lround(g.position));
    }
}

void Controller::tick(double dt) {
    TickObserver observer;
    ControllerSnapshot snapshot;
    GripperRegisters gripper;
    {
        std::lock_guard lock(m_mutex);
        m_s.timestamp += dt;
        if (!m_paused) {
            m_programClock += dt;
        }
        if (m_powerOnLeft >= 0 && (m_powerOnLeft -= dt) <= 0) {
            m_powerOnLeft = -1;
            if (m_s.robotMode == RobotMode::PowerOn)
                m_s.robotMode = RobotMode::Idle;
        }
        if (m_brakeReleaseLeft >= 0 && (m_brakeReleaseLeft -= dt) <= 0) {
            m_brakeReleaseLeft = -1;
            if (m_s.robotMode == RobotMode::Idle)
                m_s.robotMode = RobotMode::Running;
        }

        tickArmLocked(dt);
        tickGripperLocked(dt);
        refreshBitsLocked();
        m_s.motionEnds.reset();
        if (m_motion.active)
            m_s.motionEnds.emplace(m_motion.startPose.translation(),
                                   m_motion.targetPose.translation());
        observer = m_observer;
        snapshot = m_s;
        gripper = m_gripper;
    }
    m_changed.notify_all();
    if (observer)
        observer(snapshot, gripper);
    std::unique_lock lock(m_mutex);
    if (m_lockstep.enabled())
        m_lockstep.runTurns(lock, m_changed); // the program threads' slices of this period
}

ControllerSnapshot Controller::snapshot() const {
    std::lock_guard lock(m_mutex);
    return m_s;
}

rtde::Value Controller::output(const ControllerSnapshot& s, std::string_view name) const {
    auto six = [](const auto& a) {
        std::array<double, 6> out{};
        std::copy(a.begin(), a.end(), out.begin());
        return out;
    };
    if (name == "timestamp")
        return s.timestamp;
    if (name == "actual_q" || name == "target_q")
        return six(s.q);
    if (name == "actual_qd" || name == "target_qd")
        return six(s.qd);
    if (name == "actual_TCP_pose" || name == "target_TCP_pose")
        return s.tcpPose;
    if (name == "actual_TCP_force")
        return s.tcpForce;
    if (name == "robot_mode")
        return static_cast<std::int32_t>(s.robotMode);
    if (name == "safety_mode" || name == "safety_status")
        return static_cast<std::int32_t>(s.safetyMode);
    if (name == "runtime_state")
        return static_cast<std::uint32_t>(s.runtimeState);
    if (name == "robot_status_bits")
        return s.robotStatusBits;
    if (name == "safety_status_bits")
        return s.safetyStatusBits;
    if (name == "speed_scaling")
        return s.speedScaling;
    if (name == "target_speed_fraction")
        return s.targetSpeedFraction;
    auto registerOf = [&](std::string_view prefix) -> int {
        if (!name.starts_with(prefix))
            return -1;
        const std::string digits(name.substr(prefix.size()));
        return std::clamp(std::atoi(digits.c_str()), 0, 47);
    };
    if (const int i = registerOf("output_int_register_"); i >= 0)
        return s.outputInt[static_cast<std::size_t>(i)];
    if (const int i = registerOf("output_double_register_"); i >= 0)
        return s.outputDouble[static_cast<std::size_t>(i)];
    if (const int i = registerOf("input_int_register_"); i >= 0)
        return s.inputInt[static_cast<std::size_t>(i)];
    if (const int i = registerOf("input_double_register_"); i >= 0)
        return s.inputDouble[static_cast<std::size_t>(i)];
    // Known to the controller but not modelled: zero of its type (I/O, temperatures, ...).
    return rtde::zeroOf(rtde::outputType(name).value_or(rtde::FieldType::Double));
}

void Controller::setInput(std::string_view name, const rtde::Value& value) {
    std::lock_guard lock(m_mutex);
    auto registerOf = [&](std::string_view prefix) -> int {
        if (!name.starts_with(prefix))
            return -1;
        return std::clamp(std::atoi(std::string(name.substr(prefix.size())).c_str()), 0, 47);
    };
    if (name == "speed_slider_fraction") {
        if (const double* v = std::get_if<double>(&value); v && std::isfinite(*v))
            m_speedSliderPending = std::clamp(*v, 0.0, 1.0);
    } else if (name == "speed_slider_mask") {
        if (const std::uint32_t* v = std::get_if<std::uint32_t>(&value))
            m_speedSliderMask = (*v & 1u) != 0;
    } else if (const int i = registerOf("input_int_register_"); i >= 0) {
        if (const std::int32_t* v = std::get_if<std::int32_t>(&value))
            m_s.inputInt[static_cast<std::size_t>(i)] = *v;
    } else if (const int j = registerOf("input_double_register_"); j >= 0) {
        if (const double* v = std::get_if<double>(&value))
            m_s.inputDouble[static_cast<std::size_t>(j)] = *v;
    }
    // The slider applies when the mask says so (the mask comes first in a package).
    if (m_speedSliderMask && m_speedSliderPending >= 0)
        m_s.targetSpeedFraction = m_speedSliderPending;
}

bool Controller::claimInput(std::string_view name, int client) {
    std::lock_guard lock(m_mutex);
    const auto it = m_inputOwners.find(name);
    if (it != m_inputOwners.end() && it->second != client)
        return false;
    m_inputOwners[std::string(name)] = client;
    return true;
}

void Controller::releaseInputs(int client) {
    std::lock_guard lock(m_mutex);
    std::erase_if(m_inputOwners, [client](const auto& kv) { return kv.second == client; });
}

std::string Controller::dashboard(std::string_view line) {
    const std::string command = trimmed(line);
    std::unique_lock lock(m_mutex);
    auto endProgramLocked = [this] {
        m_endProgram = true;
        m_paused = false; // a paused motion decelerates to its end
        if (m_motion.active && !m_motion.stopping) {
            m_motion.stopping = true;
            m_motion.decel = 4.0 * m_motion.vmax;
        }
        m_forceMode = false;
    };
    if (command == "power on") {
        if (m_s.robotMode == RobotMode::PowerOff && !m_estop) {
            m_s.robotMode = RobotMode::PowerOn;
            m_powerOnLeft = kPowerOnSeconds;
        }
        return "Powering on";
    }
    if (command == "power off") {
        endProgramLocked();
        m_s.robotMode = RobotMode::PowerOff;
        refreshBitsLocked();
        return "Powering off";
    }
    if (command == "brake release") {
        if (m_s.robotMode == RobotMode::Idle && m_brakeReleaseLeft < 0)
            m_brakeReleaseLeft = kBrakeReleaseSeconds;
        return "Brake releasing";
    }
    if (command == "stop") {
        if (!m_s.programRunning)
            return "Failed to execute: stop";
        endProgramLocked();
        return "Stopped";
    }
    if (command == "running")
        return std::string("Program running: ") + (m_s.programRunning ? "true" : "false");
    if (command == "robotmode")
        return "Robotmode: " + nameOf(m_s.robotMode);
    if (command == "safetymode")
        return "Safetymode: " + nameOf(m_s.safetyMode);
    if (command == "safetystatus" && m_config.isESeries())
        return "Safetystatus: " + nameOf(m_s.safetyMode);
    if (command == "unlock protective stop") {
        if (m_s.safetyMode != SafetyMode::ProtectiveStop)
            return "Cannot unlock protective stop: the robot is not protective stopped";
        if (m_s.timestamp - m_protectiveStopAt < kUnlockDelay)
            return "Cannot unlock protective stop until 5s after occurrence. Always inspect cause "
                   "of protective stop before unlocking";
        m_s.safetyMode = SafetyMode::Normal;
        refreshBitsLocked();
        safetyModeChangedLocked(SafetyMode::Normal, 0, {});
        return "Protective stop releasing";
    }
    if (command == "close safety popup")
        return "closing safety popup";
    if (command == "close popup")
        return "closing popup";
    if (command == "restart safety") {
        // The safety system starts over with the arm powered off (clients wait for POWER_OFF).
        endProgramLocked();
        if (m_s.safetyMode == SafetyMode::Violation || m_s.safetyMode == SafetyMode::Fault)
            m_s.safetyMode = SafetyMode::Normal;
        m_s.robotMode = RobotMode::PowerOff;
        refreshBitsLocked();
        return "Restarting safety";
    }
    if (command == "is in remote control" && m_config.isESeries())
        return "true";
    if (command == "PolyscopeVersion") {
        const auto& v = m_config.version;
        return "URSoftware " + v.text() + " (Nov 14 2021)";
    }
    if (command == "saveLog")
        return "Log saved to disk";
    if (command == "quit")
        return "Disconnected";
    return "Could not understand: '" + command + "'";
}

bool Controller::setGripper(std::string_view variable, int value) {
    std::lock_guard lock(m_mutex);
    if (m_estop)
        return false;
    GripperRegisters& g = m_gripper;
    value = std::clamp(value, 0, 255);
    if (variable == "ACT") {
        if (value == 1 && g.act == 0)
            g.activationLeft = kActivationSeconds;
        g.act = value ? 1 : 0;
        if (!g.act) {
            g.sta = 0;
            g.gto = 0;
        }
    } else if (variable == "GTO") {
        if (g.sta != 3 && value) {
            g.flt = 0x05; // action delayed: activate first
            return true;
        }
        g.gto = value ? 1 : 0;
    } else if (variable == "POS") {
        if (value != g.pre)
            g.obj = 0;
        g.pre = value;
    } else if (variable == "SPE") {
        g.spe = value;
    } else if (variable == "FOR") {
        g.frc = value;
    } else if (variable == "ATR") {
        g.atr = value ? 1 : 0;
    } else {
        return false;
    }
    return true;
}

std::optional<int> Controller::getGripper(std::string_view variable) const {
    std::lock_guard lock(m_mutex);
    if (m_estop)
        return std::nullopt; // the URCap answers '?' while the robot is e-stopped
    const GripperRegisters& g = m_gripper;
    if (variable == "ACT")
        return g.act;
    if (variable == "GTO")
        return g.gto;
    if (variable == "STA")
        return g.sta;
    if (variable == "PRE")
        return g.pre;
    if (variable == "POS")
        return g.pos;
    if (variable == "OBJ")
        return g.gto ? g.obj : 0;
    if (variable == "FLT")
        return g.flt;
    if (variable == "SPE")
        return g.spe;
    if (variable == "FOR")
        return g.frc;
    if (variable == "ATR")
        return g.atr;
    return std::nullopt;
}

void Controller::protectiveStop(std::string reason) {
    {
        std::lock_guard lock(m_mutex);
        if (m_s.safetyMode == SafetyMode::ProtectiveStop)
            return;
        m_s.safetyMode = SafetyMode::ProtectiveStop;
        m_protectiveStopAt = m_s.timestamp;
        m_endProgram = true;
        m_forceMode = false;
        refreshBitsLocked();
        safetyModeChangedLocked(SafetyMode::ProtectiveStop, kProtectiveStopCode,
                                "Protective stop: " + reason);
    }
    postMessage(primary::TextMessage{"Protective stop: " + reason});
    m_changed.notify_all();
}

void Controller::emergencyStop() {
    {
        std::lock_guard lock(m_mutex);
        m_estop = true;
        m_s.safetyMode = SafetyMode::RobotEmergencyStop;
        m_s.robotMode = RobotMode::PowerOff;
        m_endProgram = true;
        m_forceMode = false;
        refreshBitsLocked();
        safetyModeChangedLocked(SafetyMode::RobotEmergencyStop, kEmergencyStopCode,
                                "Robot emergency stop: the emergency stop button is pressed");
    }
    postMessage(
        primary::TextMessage{"Emergency stop: the robot's emergency stop button is pressed"});
    m_changed.notify_all();
}

void Controller::releaseEmergencyStop() {
    std::lock_guard lock(m_mutex);
    m_estop = false;
    m_s.safetyMode = SafetyMode::Normal;
    refreshBitsLocked();
    safetyModeChangedLocked(SafetyMode::Normal, 0, {});
}

bool Controller::withinJointLimits(const robot::JointVector& q) const {
    for (std::size_t i = 0; i < 6; ++i)
        if (!std::isfinite(q[i]) || std::abs(q[i]) > m_config.jointLimits[i] + 1e-9)
            return false;
    return true;
}

MotionEnd Controller::runMotionLocked(std::unique_lock<std::mutex>& lock, Motion m,
                                      MoveShape shape) {
    if (shape.time > 0.0 && m.length > 0.0) {
        // The trapezoid that takes `time`: at the acceleration given when it can, else a
        // triangle at the acceleration that makes it so.
        const double a = m.amax, t = shape.time, l = m.length;
        if (a * t * t >= 4.0 * l) {
            m.vmax = (a * t - std::sqrt(a * a * t * t - 4.0 * a * l)) / 2.0;
        } else {
            m.amax = 4.0 * l / (t * t);
            m.vmax = 2.0 * l / t;
        }
    }
    if (m_motion.active && m_motion.linear == m.linear && m_motion.vmax > 0)
        m.speed = std::min(1.0, m_motion.speed / m_motion.vmax) * m.vmax; // blended: no stop
    m.blend = std::max(0.0, shape.blend);
    m_motion = m;
    waitLocked(lock, [this] {
        if (!m_motion.active)
            return true;
        if (m_motion.blend <= 0.0)
            return false;
        const Eigen::Vector3d tcp =
            (robot::forwardKinematics(m_config.dh, m_s.q) * m_tcpOffset).translation();
        return (tcp - m_motion.targetPose.translation()).norm() <= m_motion.blend;
    });
    if (m_motion.active) // within the blend radius: the next move takes over at speed
        return m_endProgram ? MotionEnd::Aborted : MotionEnd::Reached;
    if (m_motion.end == MotionEnd::Reached && m_endProgram)
        return MotionEnd::Aborted;
    return m_motion.end;
}

MotionEnd Controller::moveJoints(const robot::JointVector& target, double acceleration,
                                 double velocity, MoveShape shape) {
    std::unique_lock lock(m_mutex);
    if (m_endProgram || mustStopLocked())
        return MotionEnd::SafetyStop;
    if (!withinJointLimits(target))
        return MotionEnd::Unreachable;
    Motion m;
    m.active = true;
    m.start = m_s.q;
    m.target = target;
    m.startPose = robot::forwardKinematics(m_config.dh, m.start) * m_tcpOffset;
    m.targetPose = robot::forwardKinematics(m_config.dh, target) * m_tcpOffset;
    for (std::size_t i = 0; i < 6; ++i)
        m.length = std::max(m.length, std::abs(target[i] - m_s.q[i]));
    m.vmax = std::clamp(velocity, 1e-3, m_config.maxJointSpeed);
    m.amax = std::clamp(acceleration, 1e-2, m_config.maxJointAcceleration);
    return runMotionLocked(lock, m, shape);
}

MotionEnd Controller::moveLinear(const Eigen::Isometry3d& tcpTarget, double acceleration,
                                 double velocity, MoveShape shape) {
    std::unique_lock lock(m_mutex);
    if (m_endProgram || mustStopLocked())
        return MotionEnd::SafetyStop;
    bool ok = false;
    ikNearestLocked(tcpTarget, ok);
    if (!ok)
        return MotionEnd::Unreachable;
    Motion m;
    m.active = true;
    m.linear = true;
    m.startPose = robot::forwardKinematics(m_config.dh, m_s.q) * m_tcpOffset;
    m.targetPose = tcpTarget;
    const double angle =
        Eigen::AngleAxisd(m.startPose.rotation().transpose() * tcpTarget.rotation()).angle();
    m.length = std::max((tcpTarget.translation() - m.startPose.translation()).norm(), 0.1 * angle);
    m.vmax = std::clamp(velocity, 1e-4, 1.0);
    m.amax = std::clamp(acceleration, 1e-3, 5.0);
    return runMotionLocked(lock, m, shape);
}

void Controller::streamLocked(double dt) {
    Stream& st = m_stream;
    if (mustStopLocked()) {
        st.kind = Stream::None; // a safety stop halts at once
        return;
    }
    const double limit = m_config.maxJointSpeed * std::max(speedFactorLocked(), 1e-3);
    if (st.kind == Stream::Servo) {
        // What is left of the way, in the time left; what remains at the end, at once.
        const double left = st.until - m_programClock;
        const double share = left > 1e-9 ? std::min(1.0, dt / (left + dt)) : 1.0;
        for (std::size_t i = 0; i < 6; ++i) {
            const double step = (st.target[i] - m_s.q[i]) * share;
            m_s.q[i] += std::clamp(step, -limit * dt, limit * dt);
        }
        return;
    }
    for (std::size_t i = 0; i < 6; ++i) {
        const double want = std::clamp(st.speeds[i], -limit, limit);
        const double change =
            std::clamp(want - st.current[i], -st.acceleration * dt, st.acceleration * dt);
        st.current[i] += change;
        const double q = m_s.q[i] + st.current[i] * dt;
        if (std::abs(q) > m_config.jointLimits[i]) { // at the limit the joint stops
            st.current[i] = 0.0;
            continue;
        }
        m_s.q[i] = q;
    }
}

MotionEnd Controller::waitStreamedLocked(std::unique_lock<std::mutex>& lock, double time) {
    const double until = m_programClock + std::max(0.0, time);
    waitLocked(lock, [&] {
        return m_programClock >= until - 1e-12 || m_endProgram || m_stream.kind == Stream::None;
    });
    if (m_stream.kind == Stream::None && mustStopLocked())
        return MotionEnd::SafetyStop;
    return m_endProgram ? MotionEnd::Aborted : MotionEnd::Reached;
}

MotionEnd Controller::servoJoints(const robot::JointVector& target, double time) {
    std::unique_lock lock(m_mutex);
    if (m_endProgram || mustStopLocked())
        return MotionEnd::SafetyStop;
    if (!withinJointLimits(target))
        return MotionEnd::Unreachable;
    m_motion.active = false; // a servoj takes over from a move
    m_stream.kind = Stream::Servo;
    m_stream.target = target;
    m_stream.until = m_programClock + std::max(0.0, time);
    return waitStreamedLocked(lock, time);
}

MotionEnd Controller::speedJoints(const robot::JointVector& speeds, double acceleration,
                                  double time) {
    std::unique_lock lock(m_mutex);
    if (m_endProgram || mustStopLocked())
        return MotionEnd::SafetyStop;
    for (const double v : speeds)
        if (!std::isfinite(v))
            return MotionEnd::Unreachable;
    m_motion.active = false;
    if (m_stream.kind != Stream::Speed)
        m_stream.current = m_s.qd;
    m_stream.kind = Stream::Speed;
    m_stream.speeds = speeds;
    m_stream.acceleration = std::clamp(acceleration, 1e-2, m_config.maxJointAcceleration);
    if (time <= 0.0)
        return MotionEnd::Reached;
    return waitStreamedLocked(lock, time);
}

void Controller::stopMotion(double deceleration) {
    std::unique_lock lock(m_mutex);
    m_forceMode = false;
    if (m_stream.kind == Stream::Speed) { // slowed down to standstill at `deceleration`
        m_stream.speeds = {};
        m_stream.acceleration = std::max(deceleration, 0.1);
        waitLocked(lock, [this] {
            return m_stream.kind == Stream::None || m_endProgram ||
                   std::all_of(m_stream.current.begin(), m_stream.current.end(),
                               [](double v) { return std::abs(v) < 1e-9; });
        });
    }
    m_stream.kind = Stream::None;
    if (!m_motion.active)
        return;
    m_motion.stopping = true;
    m_motion.decel = std::max(deceleration, 0.1);
    waitLocked(lock, [this] { return !m_motion.active; });
}

bool Controller::sleep(double seconds) {
    std::unique_lock lock(m_mutex);
    const double until = m_programClock + std::max(0.0, seconds);
    waitLocked(lock, [&] { return m_programClock >= until || m_endProgram; });
    return !m_endProgram;
}

Eigen::Isometry3d Controller::tcpPose() const {
    std::lock_guard lock(m_mutex);
    return robot::forwardKinematics(m_config.dh, m_s.q) * m_tcpOffset;
}

robot::JointVector Controller::joints() const {
    std::lock_guard lock(m_mutex);
    return m_s.q;
}

Eigen::Isometry3d Controller::forwardKinematicsTcp(const robot::JointVector& q) const {
    std::lock_guard lock(m_mutex);
    return robot::forwardKinematics(m_config.dh, q) * m_tcpOffset;
}

std::optional<robot::JointVector>
Controller::solveInverseKinematics(const Eigen::Isometry3d& tcp,
                                   std::optional<robot::JointVector> near) const {
    std::lock_guard lock(m_mutex);
    const Eigen::Isometry3d flange = tcp * m_tcpOffset.inverse();
    return robot::nearestSolution(robot::inverseKinematics(m_config.dh, flange),
                                  near.value_or(m_s.q), m_config.jointLimits);
}

Eigen::Isometry3d Controller::tcpOffset() const {
    std::lock_guard lock(m_mutex);
    return m_tcpOffset;
}

void Controller::setTcpOffset(const Eigen::Isometry3d& offset) {
    std::lock_guard lock(m_mutex);
    m_tcpOffset = offset;
    refreshBitsLocked();
}

void Controller::writeOutputInt(int index, std::int32_t value) {
    std::lock_guard lock(m_mutex);
    if (index >= 0 && index < 48)
        m_s.outputInt[static_cast<std::size_t>(index)] = value;
}

void Controller::writeOutputDouble(int index, double value) {
    std::lock_guard lock(m_mutex);
    if (index >= 0 && index < 48)
        m_s.outputDouble[static_cast<std::size_t>(index)] = value;
}

std::int32_t Controller::readInputInt(int index) const {
    std::lock_guard lock(m_mutex);
    return index >= 0 && index < 48 ? m_s.inputInt[static_cast<std::size_t>(index)] : 0;
}

double Controller::readInputDouble(int index) const {
    std::lock_guard lock(m_mutex);
    return index >= 0 && index < 48 ? m_s.inputDouble[static_cast<std::size_t>(index)] : 0.0;
}

void Controller::forceMode(const Eigen::Vector3d& direction, double speedLimit) {
    std::lock_guard lock(m_mutex);
    m_forceMode = true;
    m_forceDirection = direction.norm() > 1e-9 ? direction.normalized() : Eigen::Vector3d::Zero();
    m_forceSpeed = std::clamp(speedLimit, 0.0, 0.25);
}

void Controller::endForceMode() {
    std::lock_guard lock(m_mutex);
    m_forceMode = false;
}

void Controller::programStarted(const std::string& name) {
    {
        std::lock_guard lock(m_mutex);
        m_s.programRunning = true;
        m_s.programName = name;
        m_endProgram = false;
        m_paused = false;
        refreshBitsLocked();
    }
    postMessage(primary::KeyMessage{0, 0, "PROGRAM_XXX_STARTED", name});
}

void Controller::programEnded(const std::string& name, bool byException) {
    {
        std::lock_guard lock(m_mutex);
        m_s.programRunning = false;
        m_paused = false;
        m_forceMode = false;
        m_motion.active = false;
        m_stream.kind = Stream::None;
        refreshBitsLocked();
    }
    m_changed.notify_all();
    (void)byException;
    postMessage(primary::KeyMessage{0, 0, "PROGRAM_XXX_STOPPED", name});
}

bool Controller::pauseProgram() {
    std::lock_guard lock(m_mutex);
    if (!m_s.programRunning) {
        return false;
    }
    m_paused = true;
    refreshBitsLocked();
    return true;
}

bool Controller::resumeProgram() {
    {
        std::lock_guard lock(m_mutex);
        if (!m_s.programRunning || !m_paused) {
            return false;
        }
        m_paused = false;
        refreshBitsLocked();
    }
    m_changed.notify_all();
    return true;
}

bool Controller::programMustEnd() const {
    std::lock_guard lock(m_mutex);
    return m_endProgram || mustStopLocked();
}

void Controller::requestProgramEnd() {
    {
        std::lock_guard lock(m_mutex);
        m_endProgram = true;
        if (m_motion.active && !m_motion.stopping) {
            m_motion.stopping = true;
            m_motion.decel = 4.0 * m_motion.vmax;
        }
        m_stream.kind = Stream::None; // what a program streams ends with it
        m_forceMode = false;
    }
    m_changed.notify_all();
}

void Controller::clearProgramEnd() {
    std::lock_guard lock(m_mutex);
    m_endProgram = false;
}

void Controller::postMessage(primary::Message message) {
    std::lock_guard lock(m_mutex);
    postMessageLocked(std::move(message));
}

void Controller::postMessageLocked(primary::Message message) {
    m_messages.push_back({++m_messageSequence, std::move(message)});
    while (m_messages.size() > kMessagesKept)
        m_messages.pop_front();
}

void Controller::safetyModeChangedLocked(SafetyMode mode, std::int32_t code,
                                         const std::string& text) {
    // As a controller reports it: the new mode, then the error code with its text.
    primary::SafetyModeMessage m;
    m.code = code;
    m.mode = static_cast<std::uint8_t>(mode);
    postMessageLocked(m);
    if (!text.empty()) {
        primary::ErrorCodeMessage e;
        e.code = code;
        e.reportLevel = 3; // violation
        e.text = text;
        postMessageLocked(e);
    }
}

std::vector<ControllerMessage> Controller::messagesAfter(std::uint64_t sequence) const {
    std::lock_guard lock(m_mutex);
    std::vector<ControllerMessage> out;
    for (const ControllerMessage& m : m_messages)
        if (m.sequence > sequence)
            out.push_back(m);
    return out;
}

std::uint64_t Controller::latestMessageSequence() const {
    std::lock_guard lock(m_mutex);
    return m_messageSequence;
}

void Controller::setTickObserver(TickObserver observer) {
    std::lock_guard lock(m_mutex);
    m_observer = std::move(observer);
}

} // namespace evlm::ur::emulator
