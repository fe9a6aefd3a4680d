#pragma once

// The URScript programs the driver sends, one per primitive (or per phase of one: a GRASP is
// "approach and descend", the gripper, then "lift"). Every program caps speed and acceleration,
// sets the TCP, writes its job id to output_int_register_24 when it starts and its result to
// 25 and its id again to 26 when it ends, and runs a heartbeat watchdog thread that stops the
// arm when the console's heartbeat (input_int_register_24) stops for 0.5 s.

#include <Eigen/Geometry>
#include <string>

namespace evlm::ur {

/// The caps written into every motion command.
struct MotionLimits {
    double jointSpeed = 1.05;       ///< rad/s
    double jointAcceleration = 1.4; ///< rad/s^2
    double toolSpeed = 0.25;        ///< m/s
    double toolAcceleration = 1.2;  ///< m/s^2
};

/// What a program reports in output_int_register_25.
namespace job_result {
inline constexpr int Running = 0;
inline constexpr int Done = 1;
inline constexpr int ForceLimit = -1;    ///< a force-mode pull met more resistance than allowed
inline constexpr int Timeout = -2;       ///< a force-mode pull did not reach its displacement
inline constexpr int HeartbeatLost = -9; ///< the watchdog stopped the arm
} // namespace job_result

/// "p[0.400000, -0.100000, 0.200000, 3.141593, 0.000000, 0.000000]"
std::string poseLiteral(const Eigen::Isometry3d& pose);

class ProgramBuilder {
public:
    ProgramBuilder(std::string name, int job, const Eigen::Isometry3d& tcpOffset,
                   MotionLimits limits, double watchdogSeconds = 0.5);

    /// A joint-space move to the TCP pose (the controller's own inverse kinematics, nearest the
    /// current joints).
    void moveJointsTo(const Eigen::Isometry3d& tcp);
    /// A joint-space move to these joint angles (radians, base first).
    void moveJoints(const std::array<double, 6>& q);
    /// A straight-line move of the TCP, at most `speed` m/s when given (below the limits').
    void moveLinearTo(const Eigen::Isometry3d& tcp, double speed = 0.0);
    /// Force mode along `direction` (base frame, unit) until the TCP has moved `distance` m,
    /// at most `speed` m/s, pushing with `force` N; gives up after `timeoutSeconds`.
    void forceMove(const Eigen::Vector3d& direction, double distance, double speed, double force,
                   double timeoutSeconds);
    void sleep(double seconds);

    /// The whole program, ending in a newline.
    std::string finish() const;
    const std::string& name() const { return m_name; }
    int job() const { return m_job; }

private:
    std::string m_name;
    int m_job;
    Eigen::Isometry3d m_tcpOffset;
    MotionLimits m_limits;
    double m_watchdogSeconds;
    std::string m_body;
    int m_forceMoves = 0;
};

} // namespace evlm::ur
