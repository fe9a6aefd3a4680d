#pragma once

// The arm's kinematic model read from a URDF (resources/robots/ur5_robotiq.urdf): the chain of
// six revolute joints from base_link to the tool centre point, their limits, and the fixed
// transforms to the flange and the TCP. The 3D view draws the arm from it; the simulated arm
// takes its limits and TCP offset from it.

#include "robot/ur5kinematics.h"

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace evlm::robot {

struct ArmModel {
    std::string name;
    std::vector<std::string> jointNames; ///< the six revolute joints, base first
    JointVector lower{};
    JointVector upper{};
    JointVector velocity{};                        ///< rad/s
    std::array<Eigen::Isometry3d, 6> jointOrigins; ///< each joint's origin in its parent link
    Eigen::Isometry3d wrist3ToFlange = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d flangeToTcp = Eigen::Isometry3d::Identity();

    /// Parses a URDF file. Throws std::runtime_error naming the file and what is wrong: not
    /// URDF, no chain to a link named "tcp", not six revolute joints, a joint without limits.
    static ArmModel load(const std::string& path);
    static ArmModel fromXml(const std::string& xml, const std::string& source);

    /// The frames of the six joint links after turning each joint (index i: the link joint i
    /// moves), then the flange and the TCP: eight poses in the base frame.
    std::array<Eigen::Isometry3d, 8> linkPoses(const JointVector& q) const;
    Eigen::Isometry3d flangePose(const JointVector& q) const { return linkPoses(q)[6]; }
    Eigen::Isometry3d tcpPose(const JointVector& q) const { return linkPoses(q)[7]; }
};

/// Where the arm waits between primitives: beside its base, folded, out of the camera's view, so
/// the camera sees the table without the arm (the simulated arm's parking, and the UR driver's).
inline JointVector parkJoints() {
    return {-1.65, -2.2, 2.4, -1.571, -1.571, 0.0};
}
/// Where every primitive starts and ends its motion: elbow up, the tool pointing down, above
/// the near edge of the table.
inline JointVector readyJoints() {
    return {0.0, -1.9, 1.9, -1.571, -1.571, 0.0};
}

} // namespace evlm::robot
