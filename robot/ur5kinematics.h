#pragma once

// UR5 forward kinematics from the Denavit-Hartenberg table (../shared/reference/
// ur5-robotiq-realsense.md). The simulated arm animates with it; the real UR5 is checked
// against it.

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <vector>

namespace evlm::robot {

using JointVector = std::array<double, 6>; ///< radians, base to wrist 3

/// Standard DH parameters of a six-joint UR arm, per joint: d (m), a (m), alpha (rad).
struct DhParameters {
    JointVector d{};
    JointVector a{};
    JointVector alpha{};

    static DhParameters ur5();  ///< CB3 UR5
    static DhParameters ur5e(); ///< e-Series UR5e
};

/// The pose of tool0 (the flange) in the base frame.
Eigen::Isometry3d forwardKinematics(const DhParameters& dh, const JointVector& q);

/// The poses of every joint frame 1..6 in the base frame, for drawing the arm's links.
std::array<Eigen::Isometry3d, 6> jointFrames(const DhParameters& dh, const JointVector& q);

/// Every analytic inverse kinematics solution for a flange pose (up to 8; Hawkins 2013), each
/// joint wrapped into [-pi, pi]. Empty when the pose is out of reach.
std::vector<JointVector> inverseKinematics(const DhParameters& dh, const Eigen::Isometry3d& pose);

/// The solution nearest `current` (in summed joint distance) whose joints lie within
/// `limits` (radians, +-); nullopt when none does.
std::optional<JointVector> nearestSolution(const std::vector<JointVector>& solutions,
                                           const JointVector& current, const JointVector& limits);

/// How high above the base an elbow-up solution keeps the elbow (m).
constexpr double kElbowClearance = 0.15;

/// Of `solutions`, the one nearest `current` whose elbow stays kElbowClearance above the base:
/// an elbow-down solution swings the upper arm through the table the arm stands beside. Failing
/// that, the nearest at all; nullopt when none lies within `limits`. The simulated arm and the
/// UR driver choose their configurations with it, so they move alike.
std::optional<JointVector> elbowUpSolution(const DhParameters& dh,
                                           const std::vector<JointVector>& solutions,
                                           const JointVector& current, const JointVector& limits);

/// The wrist's turn about the vertical (radians) for a parallel gripper, whose fingers close the
/// same way half a turn on, to close across a length along `yaw`: `yaw` brought within a quarter
/// turn either way, (-pi/2, pi/2]. The simulated arm and the UR driver take lying objects so.
double acrossTurn(double yaw);

/// Joint limits of a UR5: +-360 degrees for every joint but the elbow, which stops at +-180.
JointVector ur5JointLimits();

} // namespace evlm::robot
