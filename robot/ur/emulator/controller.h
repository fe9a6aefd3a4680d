#pragma once

// The emulator's one robot: every port (RTDE, primary / secondary, dashboard, gripper) reads
// and changes this model, as every port of a real controller shows the same arm. It keeps the
// modes (robot_mode 3 -> 5 -> 7 through the dashboard), the safety mode (a protective stop can
// be unlocked only after 5 s), the joints (trapezoidal motion scaled by the speed slider, the
// TCP from the DH forward kinematics), the registers, the program state and the gripper; a
// clock thread advances it, and the URScript interpreter blocks on it while the arm moves.

#include "robot/armmodel.h"
#include "robot/ur/controllerstate.h"
#include "robot/ur/emulator/lockstep.h"
#include "robot/ur/primary.h"
#include "robot/ur/rtde.h"
#include "robot/ur5kinematics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace evlm::ur::emulator {

struct ControllerConfig {
    rtde::ControllerVersion version{5, 11, 1, 108318};
    robot::DhParameters dh = robot::DhParameters::ur5();
    /// Where the arm is at power-on: parked out of the camera's view, as the UR driver leaves it
    /// between primitives.
    robot::JointVector home = robot::parkJoints();
    robot::JointVector jointLimits = robot::ur5JointLimits();
    double maxJointSpeed = 3.14;        ///< rad/s
    double maxJointAcceleration = 40.0; ///< rad/s^2
    double timeScale = 1.0;             ///< 1 real time; 0.05 twenty times faster
    /// Answers the gripper closing at the TCP: the object in the closing path, if any. Set by
    /// the emulator from its scene; without one the gripper always closes on nothing.
    /// `tcp` is the whole pose: a horizontal tool (z along the table) reaches for a front.
    std::function<std::optional<std::string>(const Eigen::Isometry3d& tcp)> objectBetweenFingers;
    /// Whether the object the fingers hold is still between them (it may slip out on the way);
    /// when not, the fingers close on through (gOBJ 3), as a 2F-85's do. Unset: always.
    std::function<bool(const std::string& held)> stillBetweenFingers;
    bool isESeries() const { return version.major >= 5; }
};

/// How a move ends: `time` > 0 sets how long it takes (acceleration and velocity give way);
/// `blend` > 0 (m) returns once the TCP is that near the target, the arm still moving, so the
/// next move carries on from there at speed (a blend radius).
struct MoveShape {
    double time = 0.0;
    double blend = 0.0;
};

/// Why a blocking motion ended early.
enum class MotionEnd { Reached, Aborted, SafetyStop, Unreachable };

struct GripperRegisters {
    int act = 0, gto = 0, atr = 0, pre = 0, pos = 0, spe = 255, frc = 150, obj = 0, sta = 0,
        flt = 0;
    double position = 0.0; ///< 0..255, continuous
    double activationLeft = 0.0;
    std::string holding; ///< the object between the fingers, if the scene says so
};

/// A consistent copy of everything a port reports.
struct ControllerSnapshot {
    double timestamp = 0.0;
    robot::JointVector q{}, qd{};
    std::array<double, 6> tcpPose{};
    std::array<double, 6> tcpForce{};
    RobotMode robotMode = RobotMode::PowerOff;
    SafetyMode safetyMode = SafetyMode::Normal;
    RuntimeState runtimeState = RuntimeState::Stopped;
    std::uint32_t robotStatusBits = 0;
    std::uint32_t safetyStatusBits = 0;
    double speedScaling = 1.0;
    double targetSpeedFraction = 0.1;
    std::array<std::int32_t, 48> outputInt{};
    std::array<double, 48> outputDouble{};
    std::array<std::int32_t, 48> inputInt{};
    std::array<double, 48> inputDouble{};
    bool programRunning = false;
    std::string programName;
    /// The running motion's ends, where the TCP set out from and where it goes: what the arm
    /// may touch there (the world mover's collision check). Unset while the arm stands still.
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> motionEnds;
};

/// A message for every primary / secondary client (KEY, TEXT, RUNTIME_EXCEPTION).
struct ControllerMessage {
    std::uint64_t sequence = 0;
    primary::Message message;
};

class Controller {
public:
    explicit Controller(ControllerConfig config = {});

    const ControllerConfig& config() const { return m_config; }

    /// Advances the model by `dt` seconds of controller time (the clock thread calls this).
    void tick(double dt);

    ControllerSnapshot snapshot() const;
    /// The value of an RTDE output by name (the RTDE server builds packages from it).
    rtde::Value output(const ControllerSnapshot& s, std::string_view name) const;
    /// Applies an RTDE input by name.
    void setInput(std::string_view name, const rtde::Value& value);

    /// RTDE inputs belong to one client at a time; false when `client` may not have `name`.
    bool claimInput(std::string_view name, int client);
    void releaseInputs(int client);

    /// One dashboard command; its reply line.
    std::string dashboard(std::string_view command);

    // The gripper socket's SET and GET.
    bool setGripper(std::string_view variable, int value);
    std::optional<int> getGripper(std::string_view variable) const;

    // Faults (the --fault option and tests inject them).
    void protectiveStop(std::string reason);
    void emergencyStop();
    void releaseEmergencyStop();

    // What programs do. Each blocking call returns when done or when the program must end.
    MotionEnd moveJoints(const robot::JointVector& target, double acceleration, double velocity,
                         MoveShape shape = {});
    MotionEnd moveLinear(const Eigen::Isometry3d& tcpTarget, double acceleration, double velocity,
                         MoveShape shape = {});
    /// servoj: the joints go to `target` over `time` s of controller time (as fast as the
    /// joint speed limit allows: a target renewed every control period is reached in it), and
    /// the call returns after `time`. The target holds until the next servoj or a stop.
    MotionEnd servoJoints(const robot::JointVector& target, double time);
    /// speedj: the joints speed up (or slow down) to `speeds` rad/s at `acceleration` and keep
    /// them, for `time` s (0: until the next command or a stop), within the joint limits.
    MotionEnd speedJoints(const robot::JointVector& speeds, double acceleration, double time);
    /// The controller's control period (s): 0.002 on an e-Series, 0.008 on a CB3, or the
    /// clock's step when it is longer (a clock faster than the wall clock takes longer steps):
    /// what a sync() waits, so a program counting periods counts controller time.
    double stepTime() const { return std::max(m_config.isESeries() ? 0.002 : 0.008, m_clockStep); }
    /// The step the emulator's clock advances the controller by; set before the clock starts.
    void setClockStep(double seconds) { m_clockStep = seconds; }
    /// Decelerates to standstill (stopj / stopl), a streamed servoj or speedj too.
    void stopMotion(double deceleration);
    /// Waits `seconds` of controller time; false when the program must end.
    bool sleep(double seconds);
    /// Waits until `done` holds (evaluated under the controller's lock at each period) or the
    /// program must end; what `done` says then.
    bool waitFor(const std::function<bool()>& done);

    // Program threads in step with the clock (lockstep.h). The emulator turns it on with its
    // clock; a controller driven by hand in a test leaves it off.
    void setLockstep(bool on);
    /// A program thread to be started: its id (0 with lockstep off). The new thread calls
    /// beginProgramThread(id) first and endProgramThread(id) last; cancelProgramThread ends
    /// the wait it is in at the next period (kill, or the main program's end).
    int addProgramThread();
    void beginProgramThread(int id);
    void endProgramThread(int id);
    void cancelProgramThread(int id);
    Eigen::Isometry3d tcpPose() const;
    robot::JointVector joints() const;
    /// The TCP pose of joints `q` (with the set TCP offset).
    Eigen::Isometry3d forwardKinematicsTcp(const robot::JointVector& q) const;
    /// The joints that put the TCP at `tcp`, nearest `near` (the current joints by default);
    /// nullopt when no solution lies within the joint limits.
    std::optional<robot::JointVector>
    solveInverseKinematics(const Eigen::Isometry3d& tcp,
                           std::optional<robot::JointVector> near) const;
    Eigen::Isometry3d tcpOffset() const;
    void setTcpOffset(const Eigen::Isometry3d& offset);
    void writeOutputInt(int index, std::int32_t value);
    void writeOutputDouble(int index, double value);
    std::int32_t readInputInt(int index) const;
    double readInputDouble(int index) const;
    /// Force mode: the TCP gives way along the selected axes at up to `speedLimit` m/s (the
    /// emulator has no contact model: it moves along `direction` until end_force_mode).
    void forceMode(const Eigen::Vector3d& direction, double speedLimit);
    void endForceMode();

    // The program state the primary port and the interpreter share.
    void programStarted(const std::string& name);
    void programEnded(const std::string& name, bool byException);
    /// Set when a new program, a stop or a safety stop ends the running one.
    bool programMustEnd() const;
    /// The dashboard's pause: the running program holds where it is (its motion and its
    /// sleeps wait) until resumed; false when no program runs. resumeProgram: false when none
    /// is paused.
    bool pauseProgram();
    bool resumeProgram();
    void requestProgramEnd();
    void clearProgramEnd();

    void postMessage(primary::Message message);
    /// Messages after `sequence`, oldest first.
    std::vector<ControllerMessage> messagesAfter(std::uint64_t sequence) const;
    std::uint64_t latestMessageSequence() const;

    /// Called by whoever watches the model change (the world mover): a snapshot each tick.
    using TickObserver = std::function<void(const ControllerSnapshot&, const GripperRegisters&)>;
    void setTickObserver(TickObserver observer);

private:
    void refreshBitsLocked();
    /// tick's phases: the arm along its motion (or its stream, or force mode), the gripper.
    void tickArmLocked(double dt);
    void tickGripperLocked(double dt);
    /// Finite and within every joint's limit: a target a motion may go to.
    bool withinJointLimits(const robot::JointVector& q) const;
    void postMessageLocked(primary::Message message);
    /// The safety mode message (and with `text`, the error code message) of a change.
    void safetyModeChangedLocked(SafetyMode mode, std::int32_t code, const std::string& text);
    double speedFactorLocked() const;
    bool mustStopLocked() const;
    robot::JointVector ikNearestLocked(const Eigen::Isometry3d& tcp, bool& ok) const;
    /// Every wait a program makes: in step with the clock on a program thread.
    template <typename Done>
    void waitLocked(std::unique_lock<std::mutex>& lock, Done done);

    ControllerConfig m_config;
    mutable std::mutex m_mutex;
    std::condition_variable m_changed;
    Lockstep m_lockstep;
    double m_clockStep = 0.0;
    ControllerSnapshot m_s;
    Eigen::Isometry3d m_tcpOffset = Eigen::Isometry3d::Identity();
    double m_powerOnLeft = -1.0, m_brakeReleaseLeft = -1.0;
    double m_protectiveStopAt = -1.0;
    bool m_estop = false;
    bool m_endProgram = false;
    bool m_paused = false;
    double m_programClock = 0.0; ///< controller time that runs while no program is paused
    double m_speedSliderPending = -1.0;
    bool m_speedSliderMask = false;

    // Motion: a joint-space trapezoid, or a Cartesian one along a straight line.
    struct Motion {
        bool active = false;
        bool linear = false;
        robot::JointVector start{}, target{};
        Eigen::Isometry3d startPose = Eigen::Isometry3d::Identity();
        Eigen::Isometry3d targetPose = Eigen::Isometry3d::Identity();
        double length = 0.0, vmax = 0.0, amax = 0.0, travelled = 0.0, speed = 0.0;
        MotionEnd end = MotionEnd::Reached;
        bool stopping = false;
        double decel = 0.0;
        double blend = 0.0; ///< m: the move's caller goes on this near the target
    } m_motion;
    /// Starts `m` (its length set) shaped by `shape`, going on from a move blended into it;
    /// waits until it ends or blends.
    MotionEnd runMotionLocked(std::unique_lock<std::mutex>& lock, Motion m, MoveShape shape);
    // Streamed motion: servoj's target or speedj's speeds, renewed by the program each period.
    struct Stream {
        enum Kind { None, Servo, Speed } kind = None;
        robot::JointVector target{};  ///< servoj: where the joints go
        double until = 0.0;           ///< servoj: by this program-clock time
        robot::JointVector speeds{};  ///< speedj: the speeds asked for
        robot::JointVector current{}; ///< speedj: the speeds now
        double acceleration = 0.0;    ///< speedj, rad/s^2
    } m_stream;
    void streamLocked(double dt);
    MotionEnd waitStreamedLocked(std::unique_lock<std::mutex>& lock, double time);
    bool m_forceMode = false;
    Eigen::Vector3d m_forceDirection{0, 0, 0};
    double m_forceSpeed = 0.0;

    GripperRegisters m_gripper;
    std::map<std::string, int, std::less<>> m_inputOwners;
    std::deque<ControllerMessage> m_messages;
    std::uint64_t m_messageSequence = 0;
    TickObserver m_observer;
};

/// The pose as URScript writes it: p[x, y, z, rx, ry, rz] (axis-angle).
std::array<double, 6> toPoseVector(const Eigen::Isometry3d& pose);
Eigen::Isometry3d fromPoseVector(const std::array<double, 6>& p);

} // namespace evlm::ur::emulator
