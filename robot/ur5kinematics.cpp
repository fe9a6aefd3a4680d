#include "robot/ur5kinematics.h"

#include <cmath>
#include <numbers>

namespace evlm::robot {

namespace {

constexpr double kHalfPi = std::numbers::pi / 2.0;

Eigen::Isometry3d dhTransform(double theta, double d, double a, double alpha) {
    // Standard DH: Rot_z(theta) * Trans_z(d) * Trans_x(a) * Rot_x(alpha)
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
    t.translate(Eigen::Vector3d(a, 0.0, d)); // Trans_z(d) * Trans_x(a) commute
    t.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
    return t;
}

} // namespace

DhParameters DhParameters::ur5() {
    return {{0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823},
            {0.0, -0.42500, -0.39225, 0.0, 0.0, 0.0},
            {kHalfPi, 0.0, 0.0, kHalfPi, -kHalfPi, 0.0}};
}

DhParameters DhParameters::ur5e() {
    return {{0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996},
            {0.0, -0.425, -0.3922, 0.0, 0.0, 0.0},
            {kHalfPi, 0.0, 0.0, kHalfPi, -kHalfPi, 0.0}};
}

std::array<Eigen::Isometry3d, 6> jointFrames(const DhParameters& dh, const JointVector& q) {
    std::array<Eigen::Isometry3d, 6> frames;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (std::size_t i = 0; i < 6; ++i) {
        t = t * dhTransform(q[i], dh.d[i], dh.a[i], dh.alpha[i]);
        frames[i] = t;
    }
    return frames;
}

Eigen::Isometry3d forwardKinematics(const DhParameters& dh, const JointVector& q) {
    return jointFrames(dh, q)[5];
}

} // namespace evlm::robot
