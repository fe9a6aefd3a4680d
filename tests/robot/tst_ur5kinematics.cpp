#include "robot/ur5kinematics.h"

#include <QTest>

#include <cmath>
#include <numbers>
#include <random>

using namespace evlm::robot;

class TestUr5Kinematics : public QObject {
    Q_OBJECT

private slots:
    void zeroPose();
    void uprightPose();
    void baseJointRotatesAboutZ();
    void inverseOfForward();
    void outOfReach();
    void nearestRespectsLimits();
};

// With every joint at zero the UR5 lies stretched along -x: x = a2 + a3, y = -(d4 + d6),
// z = d1 - d5 (the convention of ur_kinematics and the UR controller).
void TestUr5Kinematics::zeroPose() {
    const auto t = forwardKinematics(DhParameters::ur5(), {0, 0, 0, 0, 0, 0});
    QVERIFY(std::abs(t.translation().x() - (-0.81725)) < 1e-9);
    QVERIFY(std::abs(t.translation().y() - (-0.19145)) < 1e-9);
    QVERIFY(std::abs(t.translation().z() - (0.089159 - 0.09465)) < 1e-9);
    // The tool's z axis points along -y of the base in this pose.
    QVERIFY((t.rotation().col(2) - Eigen::Vector3d(0, -1, 0)).norm() < 1e-9);
}

// Shoulder and wrist 1 at -90 degrees: the upper arm and forearm point straight up.
void TestUr5Kinematics::uprightPose() {
    const double h = std::numbers::pi / 2;
    const auto dh = DhParameters::ur5();
    const auto t = forwardKinematics(dh, {0, -h, 0, -h, 0, 0});
    const double z = dh.d[0] - dh.a[1] - dh.a[2] + dh.d[4];
    QVERIFY2(std::abs(t.translation().z() - z) < 1e-9,
             qPrintable(QString::number(t.translation().z())));
    QVERIFY(std::abs(t.translation().x()) < 1e-9);
    QVERIFY(std::abs(t.translation().y() - (-(dh.d[3] + dh.d[5]))) < 1e-9);
}

void TestUr5Kinematics::baseJointRotatesAboutZ() {
    const auto dh = DhParameters::ur5e();
    const JointVector q{0.0, -1.0, 1.2, -0.4, 0.3, 0.1};
    JointVector turned = q;
    turned[0] += 0.7;
    const Eigen::Vector3d a = forwardKinematics(dh, q).translation();
    const Eigen::Vector3d b = forwardKinematics(dh, turned).translation();
    const Eigen::Vector3d expected = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * a;
    QVERIFY((b - expected).norm() < 1e-9);
    const auto frames = jointFrames(dh, q);
    QVERIFY((frames[5].translation() - a).norm() < 1e-12);
    QVERIFY(std::abs(frames[0].translation().z() - dh.d[0]) < 1e-12);
}

// FK(IK(pose)) returns the pose for random reachable poses, for every solution found, and one
// solution is the configuration the pose came from.
void TestUr5Kinematics::inverseOfForward() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
    for (const auto& dh : {DhParameters::ur5(), DhParameters::ur5e()}) {
        for (int trial = 0; trial < 500; ++trial) {
            JointVector q;
            for (auto& v : q) {
                v = angle(rng);
            }
            const Eigen::Isometry3d pose = forwardKinematics(dh, q);
            const auto solutions = inverseKinematics(dh, pose);
            QVERIFY2(!solutions.empty(), qPrintable(QString::number(trial)));
            bool original = false;
            for (const auto& s : solutions) {
                const Eigen::Isometry3d back = forwardKinematics(dh, s);
                QVERIFY((back.translation() - pose.translation()).norm() < 1e-6);
                const Eigen::AngleAxisd error(back.linear().transpose() * pose.linear());
                QVERIFY(std::abs(error.angle()) < 1e-6);
                double d = 0;
                for (std::size_t i = 0; i < 6; ++i) {
                    d += std::abs(std::remainder(s[i] - q[i], 2 * std::numbers::pi));
                }
                original = original || d < 1e-5;
            }
            QVERIFY2(
                original || std::abs(std::sin(q[4])) < 1e-3,
                qPrintable(QString("trial %1: the original configuration is missing").arg(trial)));
        }
    }
}

void TestUr5Kinematics::outOfReach() {
    Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
    far.translation() = Eigen::Vector3d(1.5, 0.0, 0.2);
    QVERIFY(inverseKinematics(DhParameters::ur5(), far).empty());
}

void TestUr5Kinematics::nearestRespectsLimits() {
    const auto dh = DhParameters::ur5();
    const JointVector q{0.3, -1.2, 1.4, -1.6, -1.57, 0.2};
    const auto solutions = inverseKinematics(dh, forwardKinematics(dh, q));
    const auto best = nearestSolution(solutions, q, ur5JointLimits());
    QVERIFY(best.has_value());
    for (std::size_t i = 0; i < 6; ++i) {
        QVERIFY(std::abs((*best)[i] - q[i]) < 1e-6);
    }
    JointVector tight{0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
    QVERIFY(!nearestSolution(solutions, q, tight).has_value());
}

QTEST_GUILESS_MAIN(TestUr5Kinematics)
#include "tst_ur5kinematics.moc"
