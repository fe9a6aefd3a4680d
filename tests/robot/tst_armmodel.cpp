#include "engine/knowledgebase.h"
#include "robot/armmodel.h"
#include "robot/rig.h"

#include <QTest>

#include <numbers>
#include <random>

using namespace evlm::robot;

class TestArmModel : public QObject {
    Q_OBJECT

private slots:
    void shippedUrdfMatchesTheDhTable();
    void brokenUrdf_data();
    void brokenUrdf();
};

void TestArmModel::shippedUrdfMatchesTheDhTable() {
    const ArmModel model = ArmModel::load(ur5UrdfPath());
    QCOMPARE(model.jointNames.size(), std::size_t(6));
    QCOMPARE(QString::fromStdString(model.jointNames[2]), QStringLiteral("elbow_joint"));
    QVERIFY(std::abs(model.upper[2] - std::numbers::pi) < 1e-9);
    QVERIFY(std::abs(model.lower[0] + 2 * std::numbers::pi) < 1e-9);
    QVERIFY(std::abs(model.flangeToTcp.translation().z() - 0.15) < 1e-12);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> angle(-3.0, 3.0);
    for (int trial = 0; trial < 200; ++trial) {
        JointVector q;
        for (auto& v : q) {
            v = angle(rng);
        }
        const Eigen::Isometry3d dh = forwardKinematics(DhParameters::ur5(), q);
        const Eigen::Isometry3d urdf = model.flangePose(q);
        QVERIFY((dh.translation() - urdf.translation()).norm() < 1e-9);
        QVERIFY((dh.linear() - urdf.linear()).norm() < 1e-9);
        // Every link's frame (what the collision checks place the arm's capsules by) is the
        // URDF's chain composed joint by joint.
        const auto links = model.linkPoses(q);
        Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
        for (std::size_t i = 0; i < 6; ++i) {
            t = t * model.jointOrigins[i] * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ());
            QVERIFY((links[i].matrix() - t.matrix()).norm() < 1e-9);
        }
        QVERIFY(
            (links[7].matrix() - (t * model.wrist3ToFlange * model.flangeToTcp).matrix()).norm() <
            1e-9);
    }
}

void TestArmModel::brokenUrdf_data() {
    QTest::addColumn<QString>("xml");
    QTest::addColumn<QString>("problem");
    QTest::newRow("not xml") << "<robot"
                             << "not a valid URDF";
    QTest::newRow("no limit") << R"(<robot name="r"><link name="a"/><link name="tcp"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="tcp"/><axis xyz="0 0 1"/></joint></robot>)"
                              << "not a valid URDF";
    QTest::newRow("too few joints") << R"(<robot name="r"><link name="a"/><link name="tcp"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="tcp"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)"
                                    << "1 revolute joints; a UR arm has six";
    QTest::newRow("no tcp") << R"(<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>)"
                            << "has 0 child joints";
    QTest::newRow("wrong axis") << R"(<robot name="r"><link name="a"/><link name="tcp"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="tcp"/><axis xyz="1 0 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)"
                                << "must turn about its z axis";
}

void TestArmModel::brokenUrdf() {
    QFETCH(QString, xml);
    QFETCH(QString, problem);
    try {
        ArmModel::fromXml(xml.toStdString(), "broken.urdf");
        QFAIL("a broken URDF was accepted");
    } catch (const std::runtime_error& e) {
        QVERIFY2(QString::fromUtf8(e.what()).startsWith("broken.urdf: "), e.what());
        QVERIFY2(QString::fromUtf8(e.what()).contains(problem), e.what());
    }
}

QTEST_GUILESS_MAIN(TestArmModel)
#include "tst_armmodel.moc"
