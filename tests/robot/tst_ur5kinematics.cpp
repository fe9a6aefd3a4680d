#include "robot/ur5kinematics.h"

#include <QTest>

#include <cmath>
#include <numbers>

using namespace evlm::robot;

class TestUr5Kinematics : public QObject {
    Q_OBJECT

private slots:
    void zeroPose();
    void uprightPose();
    void baseJointRotatesAboutZ();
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

QTEST_GUILESS_MAIN(TestUr5Kinematics)
#include "tst_ur5kinematics.moc"
