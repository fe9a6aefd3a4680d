// The UR5 driver against the controller emulator over real sockets: the connect report, each
// primitive, the checks that keep a pose from being sent, and every fault the issue names
// (protective stop mid-GRASP, e-stop, a lost heartbeat, a stop from another thread, an unlock
// asked too early). No primitive is sent while the robot is not in normal safety mode.

#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "engine/offline/graphvalidator.h"
#include "engine/offline/symbolicplanner.h"
#include "engine/taskloop.h"
#include "robot/rig.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/scenefile.h"
#include "robot/ur/emulator/emulator.h"
#include "robot/ur/urrobot.h"
#include "robot/ur/worldlink.h"
#include "tests/urloop.h"
#include "tests/waitfor.h"

#include <QElapsedTimer>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QTest>

#include <mutex>
#include <string_view>
#include <thread>

using namespace evlm;
using namespace evlm::ur;
using namespace evlm::ur::emulator;
using namespace std::chrono_literals;

namespace {

const Eigen::Vector3d kBanana(0.45, 0.10, 0.05);

Eigen::Isometry3d tcpOffset() {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = Eigen::Vector3d(0, 0, 0.15);
    return t;
}

/// The emulated UR and the driver. The primitives' own motions are what most tests measure: the
/// arm starts at the ready pose and does not park unless `park` (theArmParksOutOfView).
struct Lab {
    explicit Lab(bool bananaThere = true, std::shared_ptr<WorldMover> world = {},
                 std::optional<Eigen::Vector3d> drawerFront = {}, bool cb3 = false,
                 bool park = false)
        : handle(drawerFront) {
        EmulatorOptions o;
        if (!park)
            o.controller.home = robot::readyJoints();
        if (cb3)
            o.controller.version = {3, 15, 7, 106331};
        o.world = std::move(world);
        o.anyPorts = true;
        o.controller.timeScale = 1.0; // the heartbeat watchdog counts controller time
        if (!o.world) {
            o.controller.objectBetweenFingers =
                [this](const Eigen::Isometry3d& tcp) -> std::optional<std::string> {
                if (banana && (tcp.translation() - kBanana).norm() < 0.03)
                    return "banana";
                if (handle && (tcp.translation() - *handle).norm() < 0.03)
                    return "drawer_blue";
                return std::nullopt;
            };
        }
        banana = bananaThere;
        emulator = std::make_unique<Emulator>(o);
        emulator->start();
        UrRobotOptions r;
        r.host = "127.0.0.1";
        const EmulatorPorts p = emulator->ports();
        r.ports = {p.rtde, p.primary, p.secondary, p.dashboard, p.gripper};
        r.speedSlider = 1.0;
        // The emulator runs in this process: a sanitizer build on a loaded machine stalls its
        // threads past the lab's 100 ms (CI saw it). A stall test stalls it far longer.
        r.rtde.silenceLimit = 500ms;
        r.flangeToTcp = tcpOffset();
        r.limits.jointSpeed = 3.0;
        r.limits.jointAcceleration = 10.0;
        r.limits.toolSpeed = 0.5;
        r.limits.toolAcceleration = 3.0;
        if (!park)
            r.park.reset();
        robot = std::make_unique<UrRobot>(r);
    }
    ConnectReport connectAndPowerUp() {
        ConnectReport report = robot->driver().connect();
        if (report.ok()) {
            robot->driver().powerOn();
            robot->driver().brakeRelease();
        }
        return report;
    }
    std::atomic<bool> banana{true};
    /// A drawer's front the fingers can close on; set before the emulator's threads start.
    const std::optional<Eigen::Vector3d> handle;
    std::unique_ptr<Emulator> emulator;
    std::unique_ptr<UrRobot> robot;
};

/// A node where perception saw `id`, its category its id.
SceneNode node(const std::string& id, const Eigen::Vector3d& at) {
    SceneNode n;
    n.id = id;
    n.category = id;
    n.position = Position3{at.x(), at.y(), at.z()};
    return n;
}

PrimitiveRequest graspAt(const Eigen::Vector3d& p, const std::string& id = "banana") {
    SceneNode n;
    n.id = id;
    n.category = id;
    n.position = Position3{p.x(), p.y(), p.z()};
    return PrimitiveRequest{Action::grasp(ObjectRef::node(id)), n, {}, {}, {}};
}

using test::UrLoop;

std::string stepsOf(const RunResult& r) {
    std::string steps;
    for (const auto& h : r.history)
        steps += toText(h.step) + " (" + std::string(nameOf(h.result.outcome)) + ": " +
                 h.result.message + "); ";
    return steps;
}
} // namespace

class TestUrRobot : public QObject {
    Q_OBJECT

private slots:
    void connectReportsEveryStep();
    void connectNamesWhatIsNotThere();
    void aCb3ConnectsAt125HzAndGrasps();
    void nothingIsSentBeforePowerOnAndBrakeRelease();
    void graspSucceedsOnlyWithSomethingBetweenTheFingers();
    void whatLiesIsTakenAcrossItsLength();
    void posesOutsideTheWorkspaceAreNeverSent_data();
    void posesOutsideTheWorkspaceAreNeverSent();
    void protectiveStopMidGraspIsAFaultAndNothingIsSentAfter();
    void aLostLinkOrABrokenProgramMidGraspIsAFault_data();
    void aLostLinkOrABrokenProgramMidGraspIsAFault();
    void unlockIsRefusedWithoutConfirmationOrWithinFiveSeconds();
    void emergencyStopIsAFault();
    void stopFromAnotherThreadEndsThePrimitive();
    void theWatchdogStopsTheArmWhenTheHeartbeatStops();
    void openPullsTheDrawerInForceMode();
    void primitivesMoveTheEmulatorsScene();
    void whatSlipsOutOnTheWayIsFeltAndLandsWhereItFell();
    void aBottleTheHandKnocksOverLiesInEveryCopyOfTheScene();
    void aDrawerThatSticksRestsPartWayInEveryCopy();
    void theArmParksOutOfViewBetweenPrimitives();
    void theLoopOpensDoorsAndReachesIntoShelves();
    void anOpenDrawerInTheWayIsAProtectiveStopTheLoopNames();
    void theDriverLogsWhatItSendsAndHowItEnded();
};

void TestUrRobot::connectReportsEveryStep() {
    Lab lab;
    const ConnectReport r = lab.robot->driver().connect();
    QVERIFY2(r.ok(), r.text().c_str());
    QCOMPARE(r.steps.size(), 4u);
    QCOMPARE(r.steps[0].what, std::string("dashboard"));
    QVERIFY2(r.steps[0].detail.find("URSoftware 5.11") != std::string::npos, r.text().c_str());
    QVERIFY2(r.steps[0].detail.find("remote control") != std::string::npos, r.text().c_str());
    QVERIFY2(r.steps[1].detail.find("RTDE protocol 2") != std::string::npos, r.text().c_str());
    QVERIFY2(r.steps[3].detail.find("active") != std::string::npos, r.text().c_str());
    QCOMPARE(r.rtde.frequency, 500.0);
    QCOMPARE(lab.robot->driver().controllerState().robotMode, RobotMode::PowerOff);
}

void TestUrRobot::connectNamesWhatIsNotThere() {
    UrRobotOptions o;
    o.host = "127.0.0.1";
    o.ports.dashboard = 1; // nothing listens there
    UrRobot robot(o);
    const ConnectReport r = robot.driver().connect();
    QVERIFY(!r.ok());
    QCOMPARE(r.steps.size(), 1u);
    QVERIFY2(r.steps[0].detail.find("127.0.0.1:1") != std::string::npos, r.text().c_str());
    QVERIFY(!robot.driver().isConnected());
    const PrimitiveResult p = robot.execute(graspAt(kBanana));
    QCOMPARE(p.outcome, PrimitiveOutcome::Fault);
    QVERIFY2(p.message.find("not connected") != std::string::npos, p.message.c_str());
}

// A CB3 (PolyScope 3): no remote-control query (it has none), RTDE at its 125 Hz, and the same
// programs run.
void TestUrRobot::aCb3ConnectsAt125HzAndGrasps() {
    Lab lab(true, {}, {}, true);
    const ConnectReport r = lab.connectAndPowerUp();
    QVERIFY2(r.ok(), r.text().c_str());
    QVERIFY2(r.steps[0].detail.find("CB3") != std::string::npos, r.text().c_str());
    QVERIFY2(r.steps[0].detail.find("remote control") == std::string::npos, r.text().c_str());
    QCOMPARE(r.rtde.frequency, 125.0);
    QVERIFY2(r.steps[1].detail.find("controller 3.15.7") != std::string::npos, r.text().c_str());
    const PrimitiveResult p = lab.robot->execute(graspAt(kBanana));
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QVERIFY(lab.robot->state().holding);
}

void TestUrRobot::whatLiesIsTakenAcrossItsLength() {
    // Perception saw it lying along the base's y (axis 90 degrees): the wrist turns a quarter
    // turn so that the fingers, closing along the tool's y, close across it, and holds that
    // turn to the PLACE; what stands is taken with the wrist as it is.
    Lab lab;
    QVERIFY(lab.connectAndPowerUp().ok());
    PrimitiveRequest lying = graspAt(kBanana);
    lying.object->lyingAxis = 90;
    PrimitiveResult p = lab.robot->execute(lying);
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    const Eigen::Vector3d fingers = lab.emulator->controller().tcpPose().linear().col(1);
    QVERIFY2(std::abs(fingers.x()) > 0.999, "the fingers close along the base's x");
    SceneNode plate;
    plate.id = "plate";
    plate.position = Position3{0.40, -0.20, 0.02};
    p = lab.robot->execute(PrimitiveRequest{
        Action::place(ObjectRef::node("banana"), PlaceRelation::On, ObjectRef::node("plate")),
        lying.object,
        plate,
        {},
        {}});
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QVERIFY(std::abs(lab.emulator->controller().tcpPose().linear().col(1).x()) > 0.999);
    lab.banana = true;
    p = lab.robot->execute(graspAt(kBanana));
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QVERIFY(std::abs(lab.emulator->controller().tcpPose().linear().col(1).y()) > 0.999);
}

void TestUrRobot::nothingIsSentBeforePowerOnAndBrakeRelease() {
    Lab lab;
    QVERIFY(lab.robot->driver().connect().ok());
    const PrimitiveResult p = lab.robot->execute(graspAt(kBanana));
    QCOMPARE(p.outcome, PrimitiveOutcome::Fault);
    QVERIFY2(p.message.find("POWER_OFF") != std::string::npos, p.message.c_str());
    QCOMPARE(lab.robot->driver().programsSent(), 0);
}

void TestUrRobot::graspSucceedsOnlyWithSomethingBetweenTheFingers() {
    Lab lab;
    QVERIFY(lab.connectAndPowerUp().ok());
    PrimitiveResult p = lab.robot->execute(graspAt(kBanana));
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QVERIFY(lab.robot->state().holding);
    QCOMPARE(lab.robot->driver().programsSent(), 2); // reach, then lift
    const Eigen::Vector3d tcp = lab.emulator->controller().tcpPose().translation();
    // Lifted, then up to the transit height (30 cm above the table) for the swing to the next
    // primitive, which clears what stands on the table.
    QVERIFY((tcp - Eigen::Vector3d(kBanana.x(), kBanana.y(), 0.30)).norm() < 0.005);
    // Placing it releases it; a second GRASP where nothing lies is a miss, not a fault.
    SceneNode plate;
    plate.id = "plate";
    plate.position = Position3{0.40, -0.20, 0.02};
    p = lab.robot->execute(PrimitiveRequest{
        Action::place(ObjectRef::node("banana"), PlaceRelation::On, ObjectRef::node("plate")),
        graspAt(kBanana).object,
        plate,
        {},
        {}});
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QVERIFY(!lab.robot->state().holding);
    lab.banana = false;
    p = lab.robot->execute(graspAt(kBanana));
    QCOMPARE(p.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(p.message.find("without an object") != std::string::npos, p.message.c_str());
}

void TestUrRobot::posesOutsideTheWorkspaceAreNeverSent_data() {
    QTest::addColumn<double>("x");
    QTest::addColumn<double>("y");
    QTest::addColumn<double>("z");
    QTest::addColumn<QString>("problem");
    QTest::newRow("below the table") << 0.45 << 0.1 << -0.02 << "below the table";
    QTest::newRow("outside the box") << 1.5 << 0.0 << 0.1 << "outside the workspace box";
    QTest::newRow("out of reach") << 0.85 << 0.85 << 0.1 << "out of the UR5's reach";
}

void TestUrRobot::posesOutsideTheWorkspaceAreNeverSent() {
    QFETCH(double, x);
    QFETCH(double, y);
    QFETCH(double, z);
    QFETCH(QString, problem);
    Lab lab;
    QVERIFY(lab.connectAndPowerUp().ok());
    const PrimitiveResult p = lab.robot->execute(graspAt({x, y, z}));
    QCOMPARE(p.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(QString::fromStdString(p.message).contains(problem), p.message.c_str());
    QVERIFY2(p.message.find("not sent") != std::string::npos, p.message.c_str());
    QCOMPARE(lab.robot->driver().programsSent(), 0);
}

void TestUrRobot::protectiveStopMidGraspIsAFaultAndNothingIsSentAfter() {
    Lab lab;
    QVERIFY(lab.connectAndPowerUp().ok());
    std::thread fault([&] {
        waitFor([&] { return lab.emulator->controller().snapshot().programRunning; });
        std::this_thread::sleep_for(100ms);
        lab.emulator->controller().protectiveStop("joint 3 over its torque limit");
    });
    const PrimitiveResult p = lab.robot->execute(graspAt(kBanana));
    fault.join();
    QCOMPARE(p.outcome, PrimitiveOutcome::Fault);
    QVERIFY2(p.message.find("PROTECTIVE_STOP") != std::string::npos, p.message.c_str());
    const int sent = lab.robot->driver().programsSent();
    const PrimitiveResult again = lab.robot->execute(graspAt(kBanana));
    QCOMPARE(again.outcome, PrimitiveOutcome::Fault);
    QVERIFY2(again.message.find("not sent") != std::string::npos, again.message.c_str());
    QCOMPARE(lab.robot->driver().programsSent(), sent);
    // The controller's log, as the console's robot panel shows it: the error code and its text.
    QVERIFY(waitFor([&] {
        const auto log = lab.robot->driver().controllerMessages();
        return std::any_of(log.begin(), log.end(), [](const std::string& m) {
            return m.rfind("C153A0: Protective stop: joint 3 over its torque limit", 0) == 0;
        });
    }));
}

void TestUrRobot::aLostLinkOrABrokenProgramMidGraspIsAFault_data() {
    QTest::addColumn<QString>("fault");
    QTest::addColumn<QString>("named"); // what the message must say
    QTest::newRow("the cable pulled (every connection dropped)") << "disconnect"
                                                                 << "RTDE";
    QTest::newRow("the controller stalls for a second") << "stall"
                                                        << "RTDE";
    QTest::newRow("a runtime exception ends the program")
        << "exception"
        << "the controller stopped the program: compile error";
}

// Mid-GRASP the link breaks, the controller goes silent, or the program dies of a runtime
// exception: the primitive ends as a fault that names the cause (the loop ends the run on it),
// the driver re-sends nothing on its own, and without a link the next step is refused unsent.
void TestUrRobot::aLostLinkOrABrokenProgramMidGraspIsAFault() {
    QFETCH(QString, fault);
    QFETCH(QString, named);
    Lab lab;
    QVERIFY(lab.connectAndPowerUp().ok());
    lab.robot->driver().setSpeedSlider(0.2); // a motion long enough to break into
    std::thread inject([&] {
        waitFor([&] { return lab.emulator->controller().snapshot().programRunning; });
        std::this_thread::sleep_for(150ms);
        if (fault == QLatin1String("disconnect"))
            lab.emulator->dropConnections();
        else if (fault == QLatin1String("stall"))
            lab.emulator->stall(2.0); // four times the silence the driver allows here
        else // what a program that trips over itself looks like to the driver
            lab.emulator->submitProgram("def evlm_broken():\n  movej(\nend\n");
    });
    const PrimitiveResult p = lab.robot->execute(graspAt(kBanana));
    inject.join();
    QCOMPARE(p.outcome, PrimitiveOutcome::Fault);
    QVERIFY2(QString::fromStdString(p.message).contains(named, Qt::CaseInsensitive),
             p.message.c_str());
    // Nothing is re-sent on the driver's own account.
    const int sent = lab.robot->driver().programsSent();
    std::this_thread::sleep_for(300ms);
    QCOMPARE(lab.robot->driver().programsSent(), sent);
    if (fault == QLatin1String("exception"))
        return; // the robot itself is fine: the next step the loop asks for may go
    // With the link gone, the next step is refused unsent.
    const PrimitiveResult again = lab.robot->execute(graspAt(kBanana));
    QCOMPARE(again.outcome, PrimitiveOutcome::Fault);
    QCOMPARE(lab.robot->driver().programsSent(), sent);
}

void TestUrRobot::unlockIsRefusedWithoutConfirmationOrWithinFiveSeconds() {
    Lab lab;
    QVERIFY(lab.connectAndPowerUp().ok());
    QVERIFY(lab.robot->driver().unlockProtectiveStop(true).find("not in a protective stop") !=
            std::string::npos);
    lab.emulator->controller().protectiveStop("a test");
    QVERIFY(waitFor([&] {
        return lab.robot->driver().controllerState().safetyMode == SafetyMode::ProtectiveStop;
    }));
    QVERIFY(lab.robot->driver().unlockProtectiveStop(false).find("inspected") != std::string::npos);
    const std::string early = lab.robot->driver().unlockProtectiveStop(true);
    QVERIFY2(early.find("5 s") != std::string::npos, early.c_str());
    QCOMPARE(lab.emulator->controller().snapshot().safetyMode, SafetyMode::ProtectiveStop);
}

void TestUrRobot::emergencyStopIsAFault() {
    Lab lab;
    QVERIFY(lab.connectAndPowerUp().ok());
    std::thread fault([&] {
        waitFor([&] { return lab.emulator->controller().snapshot().programRunning; });
        lab.emulator->controller().emergencyStop();
    });
    const PrimitiveResult p = lab.robot->execute(graspAt(kBanana));
    fault.join();
    QCOMPARE(p.outcome, PrimitiveOutcome::Fault);
    QVERIFY2(p.message.find("EMERGENCY_STOP") != std::string::npos, p.message.c_str());
}

void TestUrRobot::stopFromAnotherThreadEndsThePrimitive() {
    Lab lab;
    QVERIFY(lab.connectAndPowerUp().ok());
    lab.robot->driver().setSpeedSlider(0.2); // a slow approach: the stop lands mid-motion
    QElapsedTimer clock;
    std::thread stopper([&] {
        waitFor([&] { return lab.emulator->controller().snapshot().programRunning; });
        std::this_thread::sleep_for(200ms);
        clock.start();
        lab.robot->stop();
    });
    const PrimitiveResult p = lab.robot->execute(graspAt(kBanana));
    const qint64 ms = clock.elapsed();
    stopper.join();
    QCOMPARE(p.outcome, PrimitiveOutcome::Stopped);
    // Promptly, not after the motion (the 100 ms target is measured by bench-ur, not here,
    // where a loaded or instrumented build must not turn the suite red).
    QVERIFY2(ms < 1000, qPrintable(QString::number(ms)));
    QVERIFY(waitFor([&] { return !lab.emulator->controller().snapshot().programRunning; }, 2s));
    // Stopped stays stopped until cleared: nothing is sent.
    const int sent = lab.robot->driver().programsSent();
    QCOMPARE(lab.robot->execute(graspAt(kBanana)).outcome, PrimitiveOutcome::Stopped);
    QCOMPARE(lab.robot->driver().programsSent(), sent);
}

void TestUrRobot::theWatchdogStopsTheArmWhenTheHeartbeatStops() {
    // The driver's own program, on the emulator, with the console's RTDE heartbeat cut
    // mid-motion (what a crashed console or a pulled cable looks like to the controller).
    Lab lab;
    QVERIFY(lab.connectAndPowerUp().ok());
    lab.robot->driver().disconnect();
    RtdeClient rtde;
    rtde.connect("127.0.0.1", lab.emulator->ports().rtde);
    rtde.setSpeedSlider(0.05); // a long, slow motion
    ProgramBuilder program("evlm_watchdog_test", 4242, tcpOffset(), MotionLimits{});
    Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
    far.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    far.translation() = Eigen::Vector3d(0.3, -0.4, 0.3);
    program.moveJointsTo(far);
    TcpSocket secondary = TcpSocket::connect("127.0.0.1", lab.emulator->ports().secondary, 1s);
    secondary.sendAll(program.finish());
    QVERIFY(waitFor([&] { return rtde.latest().registers[0] == 4242; }));
    std::this_thread::sleep_for(200ms);
    QVERIFY(rtde.latest().programRunning());
    QElapsedTimer clock;
    clock.start();
    rtde.setHeartbeatEnabled(false);
    QVERIFY(waitFor([&] { return !rtde.latest().programRunning(); }, 3s));
    const qint64 ms = clock.elapsed();
    QVERIFY2(ms >= 400 && ms < 3000, qPrintable(QString::number(ms))); // after 0.5 s of silence
    QCOMPARE(rtde.latest().registers[1], job_result::HeartbeatLost);
    const auto q = lab.emulator->controller().joints();
    std::this_thread::sleep_for(200ms);
    QVERIFY(lab.emulator->controller().joints() == q); // the arm stands still
}

void TestUrRobot::openPullsTheDrawerInForceMode() {
    Lab lab(false, {}, Eigen::Vector3d(0.75, 0.0, 0.20));
    QVERIFY(lab.connectAndPowerUp().ok());
    SceneNode drawer;
    drawer.id = "drawer_blue";
    drawer.category = "drawer";
    drawer.position = Position3{0.75, 0.0, 0.20};
    const PrimitiveResult p = lab.robot->execute(
        PrimitiveRequest{Action::open(ObjectRef::node("drawer_blue")), drawer, {}, {}, {}});
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QCOMPARE(lab.robot->driver().programsSent(), 3); // reach the handle, pull, back off
    const Eigen::Vector3d tcp = lab.emulator->controller().tcpPose().translation();
    QVERIFY2(tcp.x() < 0.75 - 0.18 + 0.01 && tcp.z() > 0.29, qPrintable(QString::number(tcp.x())));
}

void TestUrRobot::theArmParksOutOfViewBetweenPrimitives() {
    // The lab's camera must see the table between primitives: the arm starts parked beside its
    // base, leaves through the ready pose, and parks again when the primitive is done.
    Lab lab(true, {}, {}, false, true);
    QVERIFY(lab.connectAndPowerUp().ok());
    auto near = [](const robot::JointVector& a, const robot::JointVector& b) {
        double d = 0;
        for (std::size_t j = 0; j < a.size(); ++j)
            d = std::max(d, std::abs(a[j] - b[j]));
        return d < 0.01;
    };
    QVERIFY(near(lab.emulator->controller().snapshot().q, robot::parkJoints()));
    // A pose the workspace refuses moves nothing, the park included.
    const PrimitiveResult refused = lab.robot->execute(graspAt({0.4, 0.0, -0.2}));
    QCOMPARE(refused.outcome, PrimitiveOutcome::Failed);
    QCOMPARE(lab.robot->driver().programsSent(), 0);
    PrimitiveResult p = lab.robot->execute(graspAt(kBanana));
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QVERIFY(lab.robot->state().holding);
    QCOMPARE(lab.robot->driver().programsSent(), 3); // reach (from the ready pose), lift, park
    QVERIFY(near(lab.emulator->controller().snapshot().q, robot::parkJoints()));
}

void TestUrRobot::primitivesMoveTheEmulatorsScene() {
    // Task 5's scene behind the emulator: the arm's programs move its objects as the simulated
    // arm would, so a camera on the same scene sees what the UR did.
    auto world = std::make_shared<WorldMover>(
        sim::loadScene(robot::scenePath("task5_fruit_drawer"), KnowledgeBase::builtIn()), 0.0, 1);
    Lab lab(false, world);
    QVERIFY(lab.connectAndPowerUp().ok());
    const Eigen::Vector3d banana = world->centreOf("banana");
    PrimitiveResult p = lab.robot->execute(PrimitiveRequest{
        Action::grasp(ObjectRef::node("banana")), node("banana", banana), {}, {}, {}});
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QCOMPARE(world->held(), std::string("banana"));
    QVERIFY(world->centreOf("banana").z() > banana.z() + 0.1); // lifted with the gripper
    // The red drawer's front, where perception sees it: pulled open along its travel.
    const Eigen::Vector3d red = world->centreOf("drawer_red");
    const Eigen::Vector3d front(red.x() - 0.14, red.y(), red.z());
    // Its handle needs an empty gripper: put the banana on the table first.
    const Eigen::Vector3d table(0.45, -0.25, -0.02);
    p = lab.robot->execute(PrimitiveRequest{
        Action::place(ObjectRef::node("banana"), PlaceRelation::On, ObjectRef::node("table")),
        node("banana", banana),
        node("table", table),
        {},
        {}});
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QVERIFY(world->held().empty());
    QVERIFY((world->centreOf("banana") - Eigen::Vector3d(0.45, -0.25, 0.02)).head<2>().norm() <
            0.05);
    QVERIFY(!world->isOpen("drawer_red"));
    p = lab.robot->execute(PrimitiveRequest{
        Action::open(ObjectRef::node("drawer_red")), node("drawer_red", front), {}, {}, {}});
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QVERIFY(world->isOpen("drawer_red"));
    QVERIFY(world->eventCount() >= 3); // pick, put, open
    QCOMPARE(world->eventsFrom(0).front(), std::string("pick banana"));
}

void TestUrRobot::whatSlipsOutOnTheWayIsFeltAndLandsWhereItFell() {
    // The lab's drop on the emulator: the banana slips out 10 to 30 cm into its carry and
    // falls onto what is below; the 2F-85's fingers close on through, and the driver, asking
    // the gripper before it opens at the target, reports the PLACE failed.
    sim::Mishaps drop;
    drop.drop = 1.0;
    auto world = std::make_shared<WorldMover>(
        sim::loadScene(robot::scenePath("task5_fruit_drawer"), KnowledgeBase::builtIn()), 0.0, 1,
        drop);
    Lab lab(false, world);
    QVERIFY(lab.connectAndPowerUp().ok());
    const Eigen::Vector3d banana = world->centreOf("banana");
    PrimitiveResult p = lab.robot->execute(PrimitiveRequest{
        Action::grasp(ObjectRef::node("banana")), node("banana", banana), {}, {}, {}});
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    const Eigen::Vector3d table(0.45, 0.25, -0.02);
    p = lab.robot->execute(PrimitiveRequest{
        Action::place(ObjectRef::node("banana"), PlaceRelation::On, ObjectRef::node("table")),
        node("banana", banana),
        node("table", table),
        {},
        {}});
    QCOMPARE(p.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(p.message.find("lost the object on the way") != std::string::npos, p.message.c_str());
    QVERIFY(!lab.robot->state().holding);
    QVERIFY(world->held().empty());
    // It lies where it fell, not where it was to go, and the scene port told its clients.
    QVERIFY((world->centreOf("banana") - Eigen::Vector3d(0.45, 0.25, 0.02)).head<2>().norm() >
            0.02);
    const std::vector<std::string> events = world->eventsFrom(0);
    QCOMPARE(events.front(), std::string("pick banana"));
    QVERIFY(events.size() >= 2);
    QVERIFY2(events[1].rfind("put banana", 0) == 0 || events[1].rfind("floor banana", 0) == 0,
             events[1].c_str());
    sim::Scene copy =
        sim::loadScene(robot::scenePath("task5_fruit_drawer"), KnowledgeBase::builtIn());
    for (const std::string& e : events) {
        if (e.rfind("arm ", 0) != 0)
            apply(parseWorldEvent(e), copy.world);
    }
    QVERIFY((copy.world.box("banana").center() - world->centreOf("banana")).norm() < 1e-3);
}

void TestUrRobot::aBottleTheHandKnocksOverLiesInEveryCopyOfTheScene() {
    // The lab's knock-over on the emulator: the fingers close on the banana, the hand has
    // brushed the bottle beside it over; the scene port's line lays it down in a client's copy.
    auto withBottle = [] {
        sim::Scene s =
            sim::loadScene(robot::scenePath("task5_fruit_drawer"), KnowledgeBase::builtIn());
        sim::Object bottle;
        bottle.id = "bottle";
        bottle.category = "wine_bottle";
        bottle.color = "green";
        bottle.shape = sim::Shape::Cylinder;
        bottle.size = {0.07, 0.07, 0.25};
        const Eigen::Vector3d at = s.world.box("banana").center() - s.world.box("table").center();
        bottle.placement = {sim::Placement::Kind::On, "table", {at.x(), at.y() + 0.12}, {0, 0, 0}};
        s.world.add(bottle);
        return s;
    };
    sim::Mishaps knock;
    knock.knockOver = 1.0;
    auto world = std::make_shared<WorldMover>(withBottle(), 0.0, 1, knock);
    Lab lab(false, world);
    QVERIFY(lab.connectAndPowerUp().ok());
    const Eigen::Vector3d stood = world->centreOf("bottle");
    const PrimitiveResult p =
        lab.robot->execute(PrimitiveRequest{Action::grasp(ObjectRef::node("banana")),
                                            node("banana", world->centreOf("banana")),
                                            {},
                                            {},
                                            {}});
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QCOMPARE(world->held(), std::string("banana"));
    QVERIFY(world->centreOf("bottle").z() < stood.z() - 0.05); // lying, its middle lower
    const std::vector<std::string> events = world->eventsFrom(0);
    sim::Scene copy = withBottle();
    bool laid = false;
    for (const std::string& e : events) {
        laid = laid || (e.rfind("put bottle on table", 0) == 0 && e.find(" lying ") != e.npos);
        if (e.rfind("arm ", 0) != 0)
            apply(parseWorldEvent(e), copy.world);
    }
    QVERIFY(laid);
    QVERIFY(copy.world.get("bottle").lying());
    QVERIFY((copy.world.box("bottle").center() - world->centreOf("bottle")).norm() < 1e-3);
}

void TestUrRobot::aDrawerThatSticksRestsPartWayInEveryCopy() {
    // The lab's drawer_stuck on the emulator: the red drawer catches a third of its travel out
    // however far the arm pulls; let go, it rests there (not run to its end), and the scene
    // port's line puts it there in a client's copy. Pulled again, it comes all the way.
    sim::Mishaps stuck;
    stuck.drawerSticks = 1.0;
    stuck.stuckMin = 0.30;
    stuck.stuckMax = 0.35;
    const std::string path = robot::scenePath("task5_fruit_drawer");
    auto world =
        std::make_shared<WorldMover>(sim::loadScene(path, KnowledgeBase::builtIn()), 0.0, 1, stuck);
    Lab lab(false, world);
    QVERIFY(lab.connectAndPowerUp().ok());
    const Eigen::Vector3d red = world->centreOf("drawer_red");
    const Eigen::Vector3d front(red.x() - 0.14, red.y(), red.z());
    PrimitiveResult p = lab.robot->execute(PrimitiveRequest{
        Action::open(ObjectRef::node("drawer_red")), node("drawer_red", front), {}, {}, {}});
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QVERIFY(!world->isOpen("drawer_red"));
    const double out = red.x() - world->centreOf("drawer_red").x(); // 18 cm of travel
    QVERIFY2(out > 0.05 && out < 0.07, std::to_string(out).c_str());
    sim::Scene copy = sim::loadScene(path, KnowledgeBase::builtIn());
    for (const std::string& e : world->eventsFrom(0)) {
        if (e.rfind("arm ", 0) != 0)
            apply(parseWorldEvent(e), copy.world);
    }
    QVERIFY(!copy.world.isOpen("drawer_red") && !copy.world.isClosed("drawer_red"));
    QVERIFY((copy.world.box("drawer_red").center() - world->centreOf("drawer_red")).norm() < 1e-3);
    // Seen out part way (perception's "opening"), it is pulled the rest of its travel only:
    // a whole travel more would be past the arm's reach.
    SceneNode seen = node("drawer_red", front - Eigen::Vector3d(out, 0, 0));
    seen.state = PartState::Open;
    seen.attributes["opening"] = std::to_string(out + 0.01);
    p = lab.robot->execute(
        PrimitiveRequest{Action::open(ObjectRef::node("drawer_red")), seen, {}, {}, {}});
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QVERIFY(world->isOpen("drawer_red"));
}

// Paper task 4 over real sockets, the whole loop as the runner wires it: perception finds the
// doors' handles, the driver swings each door on an arc about the hinge on the far edge from
// its handle, reaches into the cabinet from the front (it has a roof), puts the milk on the
// fridge's shelf from the front, and shuts both doors on the arcs it opened them on. The
// emulator's true state judges.
void TestUrRobot::theLoopOpensDoorsAndReachesIntoShelves() {
    UrLoop lab(robot::scenePath("task4_refrigerate"), 1600);
    const RunResult r = lab.run();
    Emulator& emulator = *lab.emulator;
    const auto& rig = lab.rig;
    const std::string steps = stepsOf(r);
    QVERIFY2(r.outcome == RunOutcome::Success, (r.message + ": " + steps).c_str());
    QVERIFY2(rig->simulation()->goalReached(), steps.c_str());
    QVERIFY(!emulator.world()->isOpen("cabinet"));
    QVERIFY(!emulator.world()->isOpen("fridge"));
    const std::vector<std::string> events = emulator.world()->eventsFrom(0);
    auto happened = [&](const std::string& e) {
        return std::find(events.begin(), events.end(), e) != events.end();
    };
    // Each door swung about 75 degrees on its arc (5/6 of a quarter turn; the hinge is where
    // perception's handle puts it, within a centimetre or two), then shut.
    std::string all;
    for (const std::string& e : events)
        all += e + "; ";
    auto swung = [&](const std::string& door) {
        return std::any_of(events.begin(), events.end(), [&](const std::string& e) {
            double fraction = 0;
            return e.rfind("open " + door + " 1 ", 0) == 0 &&
                   std::sscanf(e.c_str() + door.size() + 8, "%lf", &fraction) == 1 &&
                   fraction > 0.7 && fraction < 0.9;
        });
    };
    QVERIFY2(swung("cabinet") && swung("fridge"), all.c_str());
    QVERIFY(happened("open cabinet 0 0.000") && happened("open fridge 0 0.000"));
    QVERIFY(happened("pick milk"));
    QVERIFY2(
        std::any_of(events.begin(), events.end(),
                    [](const std::string& e) { return e.rfind("put milk in fridge", 0) == 0; }),
        steps.c_str());
}

namespace {
std::mutex g_logMutex;
std::vector<std::string> g_urLog;
QtMessageHandler g_previousHandler = nullptr;
void collectUrLog(QtMsgType type, const QMessageLogContext& context, const QString& message) {
    if (context.category && std::string_view(context.category) == "evlm.robot.ur") {
        std::lock_guard lock(g_logMutex);
        g_urLog.push_back(message.toStdString());
    }
    if (g_previousHandler)
        g_previousHandler(type, context, message);
}
} // namespace

// The driver's log (evlm.robot.ur): each connect step, the dashboard's actions, every program
// sent and how it ended, the gripper's moves and the stop, as a lab reads them after a fault.
void TestUrRobot::theDriverLogsWhatItSendsAndHowItEnded() {
    {
        std::lock_guard lock(g_logMutex);
        g_urLog.clear();
    }
    g_previousHandler = qInstallMessageHandler(collectUrLog);
    {
        Lab lab;
        QVERIFY(lab.connectAndPowerUp().ok());
        const PrimitiveResult p = lab.robot->execute(graspAt(kBanana));
        QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
        lab.robot->stop();
    }
    qInstallMessageHandler(g_previousHandler);
    std::lock_guard lock(g_logMutex);
    std::string all;
    for (const std::string& line : g_urLog)
        all += line + "\n";
    auto logged = [&](const std::string& start) {
        return std::any_of(g_urLog.begin(), g_urLog.end(),
                           [&](const std::string& l) { return l.rfind(start, 0) == 0; });
    };
    QVERIFY2(logged("connect: dashboard: URSoftware 5.11"), all.c_str());
    QVERIFY2(logged("connect: RTDE: RTDE protocol 2"), all.c_str());
    QVERIFY2(logged("power on") && logged("brake release"), all.c_str());
    QVERIFY2(logged("program evlm_grasp_") &&
                 all.find("(GRASP banana): succeeded in") != std::string::npos,
             all.c_str());
    QVERIFY2(logged("gripper to 255 (GRASP banana): at "), all.c_str());
    QVERIFY2(logged("stop"), all.c_str());
}

QTEST_GUILESS_MAIN(TestUrRobot)
void TestUrRobot::anOpenDrawerInTheWayIsAProtectiveStopTheLoopNames() {
    // The upper drawer pulled out over the lower one, whose handle the arm comes down to from
    // above: the emulated controller stops the arm as it meets the upper drawer, the driver
    // reports a protective stop with the joints it stopped at, and the loop names from the
    // scene graph what stood there. The run ends: on a UR the operator inspects and unlocks.
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("upper_open.json"));
    {
        QFile in(QString::fromStdString(robot::scenePath("s14_spoon_lower_drawer_upper_open")));
        QVERIFY(in.open(QIODevice::ReadOnly));
        QJsonObject scene = QJsonDocument::fromJson(in.readAll()).object();
        QJsonArray objects = scene[QStringLiteral("objects")].toArray();
        for (QJsonValueRef o : objects) {
            QJsonObject object = o.toObject();
            if (object[QStringLiteral("id")].toString() == QStringLiteral("drawer_blue")) {
                object[QStringLiteral("state")] = QStringLiteral("open");
                o = object;
            }
        }
        scene[QStringLiteral("objects")] = objects;
        QFile out(path);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(QJsonDocument(scene).toJson());
    }
    UrLoop lab(path.toStdString(), 1650);
    QVERIFY(lab.emulator->world()->isOpen("drawer_blue"));
    const RunResult r = lab.run();
    const std::string steps = stepsOf(r);
    QCOMPARE(r.outcome, RunOutcome::RobotFault);
    const StepRecord& last = r.history.back();
    QCOMPARE(toText(last.step), std::string("OPEN drawer_red"));
    QVERIFY(last.result.stoppedAt);
    QVERIFY2(last.result.message.find("protective stop") != std::string::npos &&
                 last.result.message.find("met drawer_blue") != std::string::npos,
             steps.c_str());
    QVERIFY2(lab.emulator->world()->lastCollision().find("drawer_blue") != std::string::npos,
             lab.emulator->world()->lastCollision().c_str());
    QCOMPARE(lab.emulator->controller().snapshot().safetyMode, SafetyMode::ProtectiveStop);
    QVERIFY(!lab.emulator->world()->isOpen("drawer_red"));
    QVERIFY(lab.emulator->world()->isOpen("drawer_blue"));
}

#include "tst_urrobot.moc"
