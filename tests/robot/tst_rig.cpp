// The rig factory: the simulated rig from a description, its simulator part, and a clear error
// for every description it cannot build.

#include "engine/knowledgebase.h"
#include "robot/rig.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/scenenode.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"

#include <QTemporaryDir>
#include <QTest>

#include <cmath>
#include <fstream>

using namespace evlm;
using namespace evlm::robot;

class TestRig : public QObject {
    Q_OBJECT

private slots:
    void buildsTheSimulatedRig();
    void refusesWhatItCannotBuild_data();
    void refusesWhatItCannotBuild();
    void namesABrokenSceneFile();
    void aScenePathOrAName();
};

void TestRig::buildsTheSimulatedRig() {
    RigConfig c;
    c.scene = "task2_bread_plate";
    c.failureRate = 0.25;
    c.seed = 9;
    c.timeScale = 0.5;
    auto rig = makeRig(c);
    QVERIFY(rig->simulation());
    Simulation& sim = *rig->simulation();
    QCOMPARE(sim.scene().name, std::string("task2_bread_plate"));
    QVERIFY(!sim.goalReached());
    QCOMPARE(sim.simulatedArm()->options().graspFailureRate, 0.25);
    QCOMPARE(sim.simulatedArm()->options().openFailureRate, 0.25);
    QCOMPARE(sim.simulatedArm()->options().seed, std::uint64_t(9));
    QCOMPARE(sim.simulatedArm()->options().timeScale, 0.5);
    // The interfaces are the simulator's: a frame, its detections, a primitive.
    const Frame frame = rig->camera().capture();
    QCOMPARE(frame.rgb.cols, 640);
    QVERIFY(!rig->detector().detect(frame).empty());
    QVERIFY(!sim.sceneParts(rig->robot().state()).empty());
    QVERIFY(QString::fromStdString(rig->describe()).contains("simulated UR5"));
    // Two rigs are independent worlds (and share one offscreen renderer).
    RigConfig fast = c;
    fast.timeScale = 0;
    fast.failureRate = 0;
    auto other = makeRig(fast);
    const auto r = other->robot().execute({parseAction("GRASP eggplant"), {}, {}, {}, {}});
    QCOMPARE(r.outcome, PrimitiveOutcome::Succeeded);
    QCOMPARE(other->simulation()->heldInTruth(), std::string("eggplant"));
    QCOMPARE(sim.heldInTruth(), std::string());
    QVERIFY(other->camera().capture().rgb.cols == 640);
}

void TestRig::refusesWhatItCannotBuild_data() {
    QTest::addColumn<QString>("field");
    QTest::addColumn<QString>("value");
    QTest::addColumn<QString>("expected");
    QTest::newRow("ur5")
        << "robot"
        << "ur5"
        << "robot 'ur5' is not a kind this build drives; use sim or ur (the UR5 is 'ur')";
    QTest::newRow("robot") << "robot"
                           << "kuka"
                           << "robot 'kuka' is not a kind";
    QTest::newRow("camera") << "camera"
                            << "kinect"
                            << "camera 'kinect' is not a kind";
    QTest::newRow("d435") << "camera"
                          << "d435"
                          << "(the D435 is 'realsense')";
    QTest::newRow("real camera, simulated detector")
        << "camera"
        << "realsense"
        << "the simulated detector sees only the simulated camera's images";
    QTest::newRow("detector") << "detector"
                              << "gsam2"
                              << "detector 'gsam2' is not a kind";
    QTest::newRow("no scene") << "scene"
                              << ""
                              << "the simulated rig needs a scene";
    QTest::newRow("rate nan") << "failure"
                              << "nan"
                              << "the failure rate must be a probability";
    QTest::newRow("rate 2") << "failure"
                            << "2"
                            << "the failure rate must be a probability";
    QTest::newRow("time -1") << "time"
                             << "-1"
                             << "the time scale must be";
    QTest::newRow("missing scene") << "scene"
                                   << "no_such_scene"
                                   << "no_such_scene";
}

void TestRig::refusesWhatItCannotBuild() {
    QFETCH(QString, field);
    QFETCH(QString, value);
    QFETCH(QString, expected);
    RigConfig c;
    const std::string v = value.toStdString();
    if (field == "robot") {
        c.robot = v;
    } else if (field == "camera") {
        c.camera = v;
    } else if (field == "detector") {
        c.detector = v;
    } else if (field == "scene") {
        c.scene = v;
    } else if (field == "failure") {
        c.failureRate = value == "nan" ? std::nan("") : value.toDouble();
    } else if (field == "time") {
        c.timeScale = value.toDouble();
    }
    try {
        makeRig(c);
        QFAIL("built a rig it should refuse");
    } catch (const RigError& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains(expected), e.what());
    }
}

void TestRig::namesABrokenSceneFile() {
    QTemporaryDir dir;
    const std::string file = dir.filePath("broken.json").toStdString();
    std::ofstream(file) << R"({"name": "broken", "goal": "x", "objects": [{"id": 3}]})";
    RigConfig c;
    c.scene = file;
    try {
        makeRig(c);
        QFAIL("built a rig on a broken scene");
    } catch (const RigError& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains("broken.json"), e.what());
    }
}

void TestRig::aScenePathOrAName() {
    QVERIFY(QString::fromStdString(scenePath("task5_fruit_drawer"))
                .endsWith("resources/scenes/task5_fruit_drawer.json"));
    QCOMPARE(scenePath("/no/such/file.json"), std::string("/no/such/file.json"));
    QCOMPARE(scenePath("../task5_fruit_drawer"), std::string("../task5_fruit_drawer"));
    QVERIFY(QString::fromStdString(ur5UrdfPath()).endsWith("robots/ur5_robotiq.urdf"));
    QCOMPARE(ur5ArmModel().jointNames.size(), std::size_t(6));
}

QTEST_GUILESS_MAIN(TestRig)
#include "tst_rig.moc"
