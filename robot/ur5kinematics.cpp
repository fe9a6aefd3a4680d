#include "robot/ur5kinematics.h"

#include <algorithm>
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

namespace evlm::robot {

namespace {

double wrap(double a) {
    a = std::fmod(a + std::numbers::pi, 2 * std::numbers::pi);
    if (a < 0) {
        a += 2 * std::numbers::pi;
    }
    return a - std::numbers::pi;
}

} // namespace

// The closed form for arms whose last three axes do not intersect but whose shoulder, elbow and
// wrist 1 axes are parallel (every UR): theta1 from the wrist centre, theta5 and theta6 from the
// flange's orientation, then a planar two-link problem for theta2 and theta3, and theta4 closes
// the sum. Each step that offers two branches (a +- in the formula) doubles the solutions.
std::vector<JointVector> inverseKinematics(const DhParameters& dh, const Eigen::Isometry3d& pose) {
    std::vector<JointVector> out;
    const double d1 = dh.d[0], a2 = dh.a[1], a3 = dh.a[2], d4 = dh.d[3], d5 = dh.d[4], d6 = dh.d[5];
    const Eigen::Vector3d p06 = pose.translation();
    const Eigen::Vector3d p05 = p06 - d6 * pose.linear().col(2);
    const double r = std::hypot(p05.x(), p05.y());
    if (r < std::abs(d4) - 1e-12) {
        return out; // the wrist centre lies inside the cylinder the shoulder offset sweeps
    }
    const double phi1 = std::atan2(p05.y(), p05.x());
    const double phi2 = std::acos(std::clamp(d4 / r, -1.0, 1.0));
    const Eigen::Isometry3d poseInverse = pose.inverse();
    for (double s1 : {1.0, -1.0}) {
        const double q1 = phi1 + s1 * phi2 + std::numbers::pi / 2;
        const double c1 = std::cos(q1), sn1 = std::sin(q1);
        const double c5 = (p06.x() * sn1 - p06.y() * c1 - d4) / d6;
        if (std::abs(c5) > 1.0 + 1e-9) {
            continue;
        }
        for (double s5 : {1.0, -1.0}) {
            const double q5 = s5 * std::acos(std::clamp(c5, -1.0, 1.0));
            const double sn5 = std::sin(q5);
            double q6 = 0.0; // any value works at the wrist singularity (sin q5 = 0)
            if (std::abs(sn5) > 1e-9) {
                const Eigen::Matrix3d& m = poseInverse.linear();
                q6 = std::atan2((-m(1, 0) * sn1 + m(1, 1) * c1) / sn5,
                                (m(0, 0) * sn1 - m(0, 1) * c1) / sn5);
            }
            const Eigen::Isometry3d t01 = dhTransform(q1, d1, 0.0, dh.alpha[0]);
            const Eigen::Isometry3d t45 = dhTransform(q5, d5, 0.0, dh.alpha[4]);
            const Eigen::Isometry3d t56 = dhTransform(q6, d6, 0.0, dh.alpha[5]);
            const Eigen::Isometry3d t14 = t01.inverse() * pose * (t45 * t56).inverse();
            const Eigen::Vector3d p14 = t14.translation();
            // Joints 2 to 4 turn about parallel axes: a planar two-link arm in frame 1's x-y
            // plane, with the wrist offset d4 along z.
            const double l = std::hypot(p14.x(), p14.y());
            const double c3 = (l * l - a2 * a2 - a3 * a3) / (2 * a2 * a3);
            if (std::abs(c3) > 1.0 + 1e-9) {
                continue;
            }
            for (double s3 : {1.0, -1.0}) {
                const double q3 = s3 * std::acos(std::clamp(c3, -1.0, 1.0));
                const double q2 = std::atan2(p14.y(), p14.x()) -
                                  std::atan2(a3 * std::sin(q3), a2 + a3 * std::cos(q3));
                const Eigen::Isometry3d t12 = dhTransform(q2, 0.0, a2, dh.alpha[1]);
                const Eigen::Isometry3d t23 = dhTransform(q3, 0.0, a3, dh.alpha[2]);
                const Eigen::Isometry3d t34 = (t12 * t23).inverse() * t14;
                const double q4 = std::atan2(t34.linear()(1, 0), t34.linear()(0, 0));
                out.push_back({wrap(q1), wrap(q2), wrap(q3), wrap(q4), wrap(q5), wrap(q6)});
            }
        }
    }
    return out;
}

std::optional<JointVector> elbowUpSolution(const DhParameters& dh,
                                           const std::vector<JointVector>& solutions,
                                           const JointVector& current, const JointVector& limits) {
    std::vector<JointVector> elbowUp;
    for (const JointVector& q : solutions) {
        // The elbow is frame 1's origin: two of the six transforms.
        const Eigen::Isometry3d elbow = dhTransform(q[0], dh.d[0], dh.a[0], dh.alpha[0]) *
                                        dhTransform(q[1], dh.d[1], dh.a[1], dh.alpha[1]);
        if (elbow.translation().z() >= kElbowClearance) {
            elbowUp.push_back(q);
        }
    }
    if (auto q = nearestSolution(elbowUp, current, limits)) {
        return q;
    }
    return nearestSolution(solutions, current, limits);
}

std::optional<JointVector> nearestSolution(const std::vector<JointVector>& solutions,
                                           const JointVector& current, const JointVector& limits) {
    std::optional<JointVector> best;
    double bestCost = 0.0;
    for (JointVector q : solutions) {
        bool ok = true;
        double cost = 0.0;
        for (std::size_t i = 0; i < 6 && ok; ++i) {
            // Of q and q +- 2 pi, take the turn nearest the current joint that stays in limits.
            double bestTurn = 0.0;
            bool found = false;
            for (double turn : {0.0, 2 * std::numbers::pi, -2 * std::numbers::pi}) {
                const double v = q[i] + turn;
                if (std::abs(v) <= limits[i] + 1e-9 &&
                    (!found || std::abs(v - current[i]) < std::abs(bestTurn - current[i]))) {
                    bestTurn = v;
                    found = true;
                }
            }
            ok = found;
            q[i] = bestTurn;
            cost += std::abs(q[i] - current[i]);
        }
        if (ok && (!best || cost < bestCost)) {
            best = q;
            bestCost = cost;
        }
    }
    return best;
}

JointVector ur5JointLimits() {
    const double full = 2 * std::numbers::pi;
    return {full, full, std::numbers::pi, full, full, full};
}

double acrossTurn(double yaw) {
    double turn = std::remainder(yaw, std::numbers::pi);
    if (turn <= -kHalfPi + 1e-9) {
        turn += std::numbers::pi;
    }
    return turn;
}

} // namespace evlm::robot
