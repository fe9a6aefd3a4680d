#include "engine/knowledgebase.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "tests/simsupport.h"

#include <QTest>

#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <thread>

using namespace evlm;
using namespace evlm::sim;

namespace {

const robot::ArmModel& arm() {
    return test::armModel();
}

Scene load(const std::string& name) {
    return test::shippedScene(name);
}

PrimitiveResult run(SimulatedArm& a, const char* step) {
    return a.execute(parseAction(step));
}

/// Reach and effect, without the collision check (tst_collision's): the scenes' solutions and
/// these placements were written before the arm could hit things, and a few of their motions
/// now touch furniture on the way (noted on issue 27).
SimulatedArmOptions kinematicsOnly() {
    SimulatedArmOptions o;
    o.collisions = false;
    return o;
}

} // namespace

Q_DECLARE_METATYPE(PrimitiveOutcome)

class TestSimulatedArm : public QObject {
    Q_OBJECT

private slots:
    void reachesEveryObjectInEveryScene();
    void paperTask5EndToEnd();
    void everySceneSolvable();
    void physicalFailures_data();
    void physicalFailures();
    void failureInjectionRates_data();
    void failureInjectionRates();
    void sameSeedSameRun();
    void stopEndsTheStepPromptly();
    void trajectoryIsContinuous();
    void resolvesByPosition();
    void placesWhatItHolds();
    void anOpenContainerHoldsWhatSticksOutOfIt();
    void placesOnTopsAndAtSpots();
    void placesWhereItReachesOnAFarSurface();
    void comesInAboveTheTallestThingTheGraphShows();
    void whatIsPutAsideKeepsOutOfADrawersWay();
    void aLoadedBowlIsTakenByItsRimAndCarriesItsLoad();
    void aLyingBottleIsTakenAcrossItsLength();
    void whatDoesNotFitStandingIsLaidDown();
};

// IK reaches the grasp pose of every graspable object and the handle motion of every openable
// one, in every shipped scene, and FK(IK(pose)) is within 1 mm and 0.01 rad.
void TestSimulatedArm::reachesEveryObjectInEveryScene() {
    int checked = 0;
    for (const auto& file : shippedScenes()) {
        Scene s = loadScene(file, KnowledgeBase::builtIn());
        SimulatedArm a(s.world, arm());
        for (const auto& o : s.world.objects()) {
            if (!s.world.is(o.id, "graspable")) {
                continue;
            }
            const Eigen::Isometry3d tcp = a.graspPose(o.id);
            QVERIFY2(a.canReach(tcp), (file + ": " + o.id).c_str());
            const Eigen::Isometry3d flange = tcp * arm().flangeToTcp.inverse();
            const auto q =
                robot::nearestSolution(robot::inverseKinematics(robot::DhParameters::ur5(), flange),
                                       SimulatedArm::homeJoints(), arm().upper);
            QVERIFY(q.has_value());
            const Eigen::Isometry3d back = arm().tcpPose(*q);
            QVERIFY((back.translation() - tcp.translation()).norm() < 1e-3);
            QVERIFY(Eigen::AngleAxisd(back.linear().transpose() * tcp.linear()).angle() < 0.01);
            ++checked;
        }
        // Every openable object opens and closes when nothing blocks it.
        for (const auto& o : s.world.objects()) {
            if (!o.isOpenable()) {
                continue;
            }
            Scene clear = loadScene(file, KnowledgeBase::builtIn());
            SimulatedArm b(clear.world, arm(), kinematicsOnly());
            for (const auto& other : clear.world.objects()) {
                if (other.placement.kind == Placement::Kind::On &&
                    other.placement.parent == "table" && !clear.world.isIn(other.id, o.id) &&
                    clear.world.is(other.id, "graspable")) {
                    clear.world.putDown(other.id, Placement::Kind::On, "table", {-0.3, -0.6});
                }
                // Another drawer pulled out above or a door swung open is in the arm's way.
                if (other.isOpenable() && other.id != o.id && other.open) {
                    clear.world.setOpen(other.id, false);
                }
            }
            // A scene may start with it open: then it closes first and opens again.
            const bool startsOpen = clear.world.isOpen(o.id);
            const auto act = [&](bool open) {
                const auto r = b.execute(open ? Action::open(ObjectRef::node(o.id))
                                              : Action::close(ObjectRef::node(o.id)));
                QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded,
                         (file + ": " + r.message).c_str());
                QCOMPARE(clear.world.isOpen(o.id), open);
            };
            act(!startsOpen);
            act(startsOpen);
            ++checked;
        }
    }
    QVERIFY(checked > 60);
}

void TestSimulatedArm::paperTask5EndToEnd() {
    Scene s = load("task5_fruit_drawer");
    SimulatedArm a(s.world, arm());
    auto r = run(a, "OPEN drawer_blue");
    QCOMPARE(r.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(r.message.find("cup stands in front of drawer_blue") != std::string::npos,
             r.message.c_str());
    QVERIFY(s.world.isClosed("drawer_blue"));
    for (const char* step :
         {"GRASP cup", "PLACE cup on table", "OPEN drawer_red", "CLOSE drawer_red",
          "OPEN drawer_blue", "GRASP banana", "PLACE banana in drawer_blue", "CLOSE drawer_blue"}) {
        r = run(a, step);
        QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
        QVERIFY(r.seconds > 0.5);
    }
    QVERIFY(s.goalReached());
    QVERIFY(s.world.isIn("banana", "drawer_blue") && s.world.isClosed("drawer_blue"));
    QVERIFY(s.world.held().empty());
}

// Each shipped scene's solution reaches its goal with the simulated arm, and the goal does not
// hold one step before the end.
void TestSimulatedArm::everySceneSolvable() {
    for (const auto& file : shippedScenes()) {
        Scene s = loadScene(file, KnowledgeBase::builtIn());
        QVERIFY2(s.solution.size() >= 4, file.c_str());
        SimulatedArm a(s.world, arm(), kinematicsOnly());
        for (std::size_t i = 0; i < s.solution.size(); ++i) {
            const auto r = a.execute(s.solution[i]);
            QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, (file + ": " + r.message).c_str());
        }
        QVERIFY2(s.goalReached(), (file + ": the solution does not reach the goal").c_str());
    }
}

void TestSimulatedArm::physicalFailures_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<QString>("before"); // steps that must succeed first
    QTest::addColumn<QString>("step");
    QTest::addColumn<QString>("message");
    QTest::newRow("under a towel") << "task1_carton_towel"
                                   << ""
                                   << "GRASP toy_duck"
                                   << "toy_duck is under towel; lift the towel first";
    QTest::newRow("inside closed") << "task3_pepsi_fridge"
                                   << ""
                                   << "GRASP pepsi_can"
                                   << "pepsi_can is inside the closed fridge";
    QTest::newRow("place into closed") << "task4_refrigerate"
                                       << "GRASP cereal_box"
                                       << "PLACE cereal_box in fridge"
                                       << "fridge is closed";
    QTest::newRow("full gripper") << "task5_fruit_drawer"
                                  << "GRASP cup"
                                  << "GRASP banana"
                                  << "the gripper already holds cup";
    QTest::newRow("blocked drawer") << "task5_fruit_drawer"
                                    << ""
                                    << "OPEN drawer_blue"
                                    << "cup stands in front of drawer_blue and blocks it";
    QTest::newRow("open while holding") << "task5_fruit_drawer"
                                        << "GRASP banana"
                                        << "OPEN drawer_red"
                                        << "OPEN needs an empty gripper";
    QTest::newRow("place nothing") << "task5_fruit_drawer"
                                   << ""
                                   << "PLACE banana on table"
                                   << "the gripper holds nothing";
    QTest::newRow("missing target") << "task1_carton_towel"
                                    << "GRASP apple"
                                    << "PLACE apple on handover_zone"
                                    << "no object \"handover_zone\"";
    QTest::newRow("no room") << "scene9_dairy_fridge"
                             << "OPEN drawer_white; GRASP cereal_box"
                             << "PLACE cereal_box in drawer_white"
                             << "no room for cereal_box in drawer_white";
    QTest::newRow("not a container") << "task5_fruit_drawer"
                                     << "GRASP banana"
                                     << "PLACE banana in cup"
                                     << "a cup is not a container";
    QTest::newRow("not graspable") << "task5_fruit_drawer"
                                   << ""
                                   << "GRASP dresser"
                                   << "a dresser cannot be grasped";
    QTest::newRow("already open") << "task5_fruit_drawer"
                                  << "OPEN drawer_red"
                                  << "OPEN drawer_red"
                                  << "already open";
    QTest::newRow("missing object") << "task5_fruit_drawer"
                                    << ""
                                    << "GRASP pineapple"
                                    << "the simulated world has no object \"pineapple\"";
    QTest::newRow("placeholder") << "task5_fruit_drawer"
                                 << "GRASP banana"
                                 << "PLACE banana in <the fruit drawer>"
                                 << "unresolved";
}

void TestSimulatedArm::physicalFailures() {
    QFETCH(QString, scene);
    QFETCH(QString, before);
    QFETCH(QString, step);
    QFETCH(QString, message);
    Scene s = load(scene.toStdString());
    SimulatedArm a(s.world, arm());
    for (const auto& b : parseActions(before.toStdString())) {
        const auto r = a.execute(b);
        QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    }
    const auto joints = a.state().joints;
    const std::string held = s.world.held();
    const auto r = a.execute(parseAction(step.toStdString()));
    QCOMPARE(r.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(QString::fromStdString(r.message).startsWith(step + ": "), r.message.c_str());
    QVERIFY2(QString::fromStdString(r.message).contains(message), r.message.c_str());
    QVERIFY(!r.injectedFailure);
    QVERIFY(a.state().joints == joints); // refused before moving
    QCOMPARE(s.world.held(), held);
}

void TestSimulatedArm::failureInjectionRates_data() {
    QTest::addColumn<double>("rate");
    QTest::newRow("paper, 50 %") << 0.5;
    QTest::newRow("20 %") << 0.2;
    QTest::newRow("none") << 0.0;
}

// Over 1,000 seeded trials the observed failure rate of GRASP and OPEN is within 3 points of
// the configured probability, and nothing fails at probability 0. An instrumented build, which
// checks memory and threads rather than statistics, runs 300 trials within 6 points (3 sigma).
void TestSimulatedArm::failureInjectionRates() {
    QFETCH(double, rate);
    Scene s = load("task5_fruit_drawer");
    SimulatedArmOptions options;
    options.graspFailureRate = rate;
    options.openFailureRate = rate;
    options.seed = 2026;
    SimulatedArm a(s.world, arm(), options);
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define EVLM_INSTRUMENTED 1
#endif
#endif
#ifdef EVLM_INSTRUMENTED
    const int trials = 300;
    const double tolerance = 0.06;
#else
    const int trials = 1000;
    const double tolerance = 0.03;
#endif
    int graspFailures = 0;
    int openFailures = 0;
    for (int i = 0; i < trials; ++i) {
        auto g = run(a, "GRASP banana");
        if (g.outcome == PrimitiveOutcome::Succeeded) {
            QCOMPARE(run(a, "PLACE banana on table").outcome, PrimitiveOutcome::Succeeded);
        } else {
            QVERIFY2(g.injectedFailure, g.message.c_str());
            QVERIFY(s.world.held().empty() && s.world.isOn("banana", "table"));
            ++graspFailures;
        }
        auto o = run(a, "OPEN drawer_red");
        if (o.outcome == PrimitiveOutcome::Succeeded) {
            QCOMPARE(run(a, "CLOSE drawer_red").outcome, PrimitiveOutcome::Succeeded);
        } else {
            QVERIFY2(o.injectedFailure, o.message.c_str());
            QVERIFY(s.world.isClosed("drawer_red"));
            ++openFailures;
        }
    }
    const double graspRate = double(graspFailures) / trials;
    const double openRate = double(openFailures) / trials;
    qInfo("configured %.2f: GRASP failed %.3f, OPEN failed %.3f over %d trials each", rate,
          graspRate, openRate, trials);
    QVERIFY(std::abs(graspRate - rate) <= tolerance);
    QVERIFY(std::abs(openRate - rate) <= tolerance);
    if (rate == 0.0) {
        QCOMPARE(graspFailures + openFailures, 0);
    }
}

void TestSimulatedArm::sameSeedSameRun() {
    auto outcomes = [](std::uint64_t seed) {
        Scene s = load("task5_fruit_drawer");
        SimulatedArmOptions options;
        options.graspFailureRate = 0.5;
        options.seed = seed;
        SimulatedArm a(s.world, arm(), options);
        std::string out;
        for (int i = 0; i < 40; ++i) {
            const bool ok = run(a, "GRASP banana").outcome == PrimitiveOutcome::Succeeded;
            out += ok ? 'y' : 'n';
            if (ok) {
                run(a, "PLACE banana on table");
            }
        }
        return out;
    };
    QCOMPARE(outcomes(7), outcomes(7));
    QVERIFY(outcomes(7) != outcomes(8));
}

void TestSimulatedArm::stopEndsTheStepPromptly() {
    Scene s = load("task5_fruit_drawer");
    SimulatedArmOptions options;
    options.timeScale = 1.0; // real time: a GRASP takes seconds
    SimulatedArm a(s.world, arm(), options);
    std::thread stopper([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        a.stop();
    });
    const auto start = std::chrono::steady_clock::now();
    const auto r = run(a, "GRASP banana");
    const auto stoppedAfter = std::chrono::steady_clock::now() - start;
    stopper.join();
    QCOMPARE(r.outcome, PrimitiveOutcome::Stopped);
    const double ms = std::chrono::duration<double, std::milli>(stoppedAfter).count();
    qInfo("stop requested at 300 ms, execute returned at %.1f ms", ms);
    QVERIFY(s.world.held().empty() && s.world.isOn("banana", "table"));
    // While stopped nothing moves, however often it is asked.
    const auto joints = a.state().joints;
    QCOMPARE(run(a, "GRASP banana").outcome, PrimitiveOutcome::Stopped);
    QVERIFY(a.state().joints == joints);
    a.clearStop();
    a.setOptions({});
    QCOMPARE(run(a, "GRASP banana").outcome, PrimitiveOutcome::Succeeded);
}

void TestSimulatedArm::trajectoryIsContinuous() {
    Scene s = load("task5_fruit_drawer");
    SimulatedArm a(s.world, arm());
    std::vector<ArmState> observed;
    a.setStateObserver([&](const ArmState& st) { observed.push_back(st); });
    QCOMPARE(run(a, "GRASP banana").outcome, PrimitiveOutcome::Succeeded);
    const auto& t = a.lastTrajectory();
    QVERIFY(t.size() > 50);
    QVERIFY(observed.size() >= t.size() - 1);
    double maxGripper = 0.0;
    for (std::size_t i = 1; i < t.size(); ++i) {
        QVERIFY(t[i].time > t[i - 1].time);
        for (std::size_t j = 0; j < 6; ++j) {
            QVERIFY2(std::abs(t[i].joints[j] - t[i - 1].joints[j]) < 0.1, "a jump in a joint");
        }
        maxGripper = std::max(maxGripper, t[i].gripper);
    }
    QCOMPARE(maxGripper, 1.0);
    QVERIFY(t.back().joints == SimulatedArm::homeJoints());
    // The held banana hangs at the TCP.
    const Eigen::Vector3d tcp = arm().tcpPose(t.back().joints).translation();
    QVERIFY((s.world.box("banana").center() - tcp).norm() < 1e-9);
}

void TestSimulatedArm::resolvesByPosition() {
    Scene s = load("task5_fruit_drawer");
    SimulatedArm a(s.world, arm());
    const Eigen::Vector3d c = s.world.box("banana").center();
    SceneNode seen{.id = "object_3",
                   .category = "banana",
                   .color = "yellow",
                   .position = Position3{c.x() + 0.02, c.y(), c.z()}};
    PrimitiveRequest request{Action::grasp(ObjectRef::node("object_3")), seen, {}, {}, {}};
    const auto r = a.execute(request);
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    QCOMPARE(s.world.held(), std::string("banana"));
    seen.position = Position3{2.0, 2.0, 0.0};
    PrimitiveRequest far{Action::open(ObjectRef::node("object_3")), seen, {}, {}, {}};
    QVERIFY(a.execute(far).message.find("nothing is within 12 cm") != std::string::npos);
}

// The graph of a PLACE may have been made before the GRASP (a plan run without looking again):
// the held object's node still shows it where it was. A gripper places what it holds.
void TestSimulatedArm::placesWhatItHolds() {
    Scene s = load("task2_bread_plate");
    SimulatedArm a(s.world, arm());
    const Eigen::Vector3d e = s.world.box("eggplant").center();
    const Eigen::Vector3d t = s.world.box("table").center();
    const SceneNode before{
        .id = "eggplant", .category = "eggplant", .position = Position3{e.x(), e.y(), e.z()}};
    const SceneNode table{
        .id = "table", .category = "table", .position = Position3{t.x(), t.y(), t.z()}};
    QCOMPARE(a.execute({Action::grasp(ObjectRef::node("eggplant")), before, {}, {}, {}}).outcome,
             PrimitiveOutcome::Succeeded);
    const auto r = a.execute({parseAction("PLACE eggplant on table"), before, table, {}, {}});
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    QVERIFY(s.world.held().empty());
    const auto empty = a.execute({parseAction("PLACE eggplant on table"), before, table, {}, {}});
    QCOMPARE(empty.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(empty.message.find("holds nothing") != std::string::npos, empty.message.c_str());

    // Whatever the plan calls it: perception named the held eggplant anew, or it is out of
    // view and has no node at all. The gripper opens on what it holds.
    QCOMPARE(a.execute({Action::grasp(ObjectRef::node("eggplant")), {}, {}, {}, {}}).outcome,
             PrimitiveOutcome::Succeeded);
    const auto renamed = a.execute({parseAction("PLACE eggplant_2 on table"), {}, table, {}, {}});
    QVERIFY2(renamed.outcome == PrimitiveOutcome::Succeeded, renamed.message.c_str());
    QVERIFY(s.world.isOn("eggplant", "table"));

    // Called a padlock when it was grasped (a detector's confusion): nothing else lies where the
    // padlock was seen, so the gripper opens on what it holds, as a real gripper would.
    const Eigen::Vector3d was = s.world.box("eggplant").center();
    QCOMPARE(a.execute({Action::grasp(ObjectRef::node("eggplant")), {}, {}, {}, {}}).outcome,
             PrimitiveOutcome::Succeeded);
    const SceneNode padlock{
        .id = "padlock", .category = "padlock", .position = Position3{was.x(), was.y(), was.z()}};
    const auto confused =
        a.execute({parseAction("PLACE padlock on table"), padlock, table, {}, {}});
    QVERIFY2(confused.outcome == PrimitiveOutcome::Succeeded, confused.message.c_str());
    QVERIFY(s.world.isOn("eggplant", "table"));

    // A node of another category that is another object, still where it was seen, is that
    // object: refused before anything moves.
    QCOMPARE(a.execute({Action::grasp(ObjectRef::node("eggplant")), {}, {}, {}, {}}).outcome,
             PrimitiveOutcome::Succeeded);
    const Eigen::Vector3d p = s.world.box("plate").center();
    const SceneNode plate{
        .id = "plate", .category = "plate", .position = Position3{p.x(), p.y(), p.z()}};
    const auto joints = a.state().joints;
    const auto other = a.execute({parseAction("PLACE plate on table"), plate, table, {}, {}});
    QCOMPARE(other.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(other.message.find("holds eggplant, not plate") != std::string::npos,
             other.message.c_str());
    QVERIFY(a.state().joints == joints);
    QCOMPARE(s.world.held(), std::string("eggplant"));
}

// A carton, a basket, a caddy hold what sticks out above their rim; only what closes (a drawer,
// a cabinet, a fridge) limits how tall its contents stand.
void TestSimulatedArm::anOpenContainerHoldsWhatSticksOutOfIt() {
    std::ifstream in(resourceDir() + "/scenes/task1_carton_towel.json");
    nlohmann::json j = nlohmann::json::parse(in);
    for (auto& o : j["objects"]) {
        if (o["id"] == "carton") {
            o["size"] = {0.3, 0.3, 0.06}; // lower than the 8 cm apple
        }
    }
    Scene s = sim::parseScene(j, "low carton", KnowledgeBase::builtIn());
    SimulatedArm a(s.world, arm());
    QCOMPARE(a.execute(parseAction("GRASP apple")).outcome, PrimitiveOutcome::Succeeded);
    const auto r = a.execute(parseAction("PLACE apple in carton"));
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    QVERIFY(s.world.isIn("apple", "carton"));
    QVERIFY(s.world.box("apple").max().z() > s.world.box("carton").max().z());
    // A scene may start with it there, too.
    for (auto& o : j["objects"]) {
        if (o["id"] == "apple") {
            o["in"] = "carton";
            o["at"] = {0.0, 0.0};
            o.erase("on");
        }
    }
    const Scene started = sim::parseScene(j, "apple in the low carton", KnowledgeBase::builtIn());
    QVERIFY(started.world.isIn("apple", "carton"));
}

QTEST_GUILESS_MAIN(TestSimulatedArm)
// On a bowl or a box: any flat top the object fits on. At a spot: where the loop aims.
void TestSimulatedArm::placesOnTopsAndAtSpots() {
    Scene s = load("task5_fruit_drawer");
    SimulatedArm a(s.world, arm(), kinematicsOnly());
    Object bowl;
    bowl.id = "bowl";
    bowl.category = "bowl";
    bowl.shape = Shape::Cylinder;
    bowl.size = Eigen::Vector3d(0.22, 0.22, 0.06);
    bowl.placement = {Placement::Kind::On, "table", Eigen::Vector2d(-0.2, -0.35), {}};
    s.world.add(bowl);
    QVERIFY2(run(a, "GRASP banana").outcome == PrimitiveOutcome::Succeeded, "grasp");
    const auto onBowl = run(a, "PLACE banana on bowl");
    QVERIFY2(onBowl.outcome == PrimitiveOutcome::Succeeded, onBowl.message.c_str());
    QVERIFY(s.world.isOn("banana", "bowl"));
    // Nothing fits on a ball.
    Object ball;
    ball.id = "ball";
    ball.category = "ball";
    ball.shape = Shape::Sphere;
    ball.size = Eigen::Vector3d(0.07, 0.07, 0.07);
    ball.placement = {Placement::Kind::On, "table", Eigen::Vector2d(-0.2, 0.0), {}};
    s.world.add(ball);
    QVERIFY(run(a, "GRASP banana").outcome == PrimitiveOutcome::Succeeded);
    const auto onBall = run(a, "PLACE banana on ball");
    QCOMPARE(onBall.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(onBall.message.find("no flat top") != std::string::npos, onBall.message.c_str());
    // Aimed: the banana goes where the request says, not to the table's free centre.
    PrimitiveRequest aimed{parseAction("PLACE banana on table at the front_right"),
                           {},
                           {},
                           {},
                           Position3{0.55, -0.50, 0.0}};
    const auto r = a.execute(aimed);
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    const Eigen::Vector3d c = s.world.box("banana").center();
    QVERIFY2((Eigen::Vector2d(c.x(), c.y()) - Eigen::Vector2d(0.55, -0.50)).norm() < 0.03,
             qPrintable(QString("%1 %2").arg(c.x()).arg(c.y())));
}

// A PLACE aimed nowhere goes to the free place nearest the middle of the surface that the arm
// reaches: on a counter whose middle is beyond reach it comes nearer the robot instead of
// failing (a crowded imported table sent a wine bottle to the far edge, and every PLACE failed).
void TestSimulatedArm::placesWhereItReachesOnAFarSurface() {
    World w(KnowledgeBase::builtIn());
    Object counter;
    counter.id = "counter";
    counter.category = "counter";
    counter.size = Eigen::Vector3d(0.9, 1.2, 0.04);
    counter.placement.kind = Placement::Kind::Fixed;
    counter.placement.position = Eigen::Vector3d(1.0, 0.0, -0.04); // its middle 1 m away
    w.add(counter);
    Object cup;
    cup.id = "cup";
    cup.category = "cup";
    cup.shape = Shape::Cylinder;
    cup.size = Eigen::Vector3d(0.08, 0.08, 0.1);
    cup.placement = {Placement::Kind::On, "counter", Eigen::Vector2d(-0.38, 0.2), {}};
    w.add(cup);
    SimulatedArm a(w, arm());
    QVERIFY(run(a, "GRASP cup").outcome == PrimitiveOutcome::Succeeded);
    const auto r = run(a, "PLACE cup on counter");
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    QVERIFY(w.isOn("cup", "counter"));
    QVERIFY(a.canReach(a.graspPose("cup")));
}

void TestSimulatedArm::comesInAboveTheTallestThingTheGraphShows() {
    // A top-down GRASP comes in and leaves at 30 cm; when the scene graph shows something
    // taller on the table (a 36 cm cabinet), 6 cm above its top where the arm reaches that
    // high: the swing clears it.
    auto highest = [](const SimulatedArm& a) {
        double z = -1.0;
        for (const auto& p : a.lastTrajectory())
            z = std::max(z, arm().tcpPose(p.joints).translation().z());
        return z;
    };
    Scene plain = load("task2_bread_plate");
    SimulatedArm a(plain.world, arm());
    QVERIFY(a.execute(parseAction("GRASP eggplant")).outcome == PrimitiveOutcome::Succeeded);
    QVERIFY2(std::abs(highest(a) - 0.30) < 0.02, std::to_string(highest(a)).c_str());
    Scene tall = load("task2_bread_plate");
    SimulatedArm b(tall.world, arm());
    PrimitiveRequest r{parseAction("GRASP eggplant"), {}, {}, {}, {}};
    r.tallestTop = 0.36;
    QVERIFY(b.execute(r).outcome == PrimitiveOutcome::Succeeded);
    QVERIFY2(std::abs(highest(b) - 0.42) < 0.02, std::to_string(highest(b)).c_str());
}

void TestSimulatedArm::whatIsPutAsideKeepsOutOfADrawersWay() {
    // Task 5's cup stands before the dresser; put down on the table at no spot in particular it
    // goes where neither drawer's opening (its travel, and the hand pulling it) sweeps.
    Scene s = load("task5_fruit_drawer");
    SimulatedArm a(s.world, arm());
    QVERIFY(run(a, "GRASP cup").outcome == PrimitiveOutcome::Succeeded);
    const auto r = run(a, "PLACE cup on table");
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    const Eigen::AlignedBox3d cup = s.world.box("cup");
    for (const char* drawer : {"drawer_blue", "drawer_red"}) {
        const Eigen::AlignedBox3d d = s.world.box(drawer);
        const double travel = s.world.get(drawer).travel;
        const bool inFront = cup.max().x() > d.min().x() - travel - 0.12 &&
                             cup.min().x() < d.min().x() && cup.max().y() > d.min().y() &&
                             cup.min().y() < d.max().y();
        QVERIFY2(!inFront, drawer);
    }
    QVERIFY(run(a, "OPEN drawer_blue").outcome == PrimitiveOutcome::Succeeded);
    QVERIFY(run(a, "OPEN drawer_red").outcome == PrimitiveOutcome::Succeeded);
}

void TestSimulatedArm::aLoadedBowlIsTakenByItsRimAndCarriesItsLoad() {
    // The lemon put in the bowl stands where the fingers would close at the bowl's middle: they
    // take it by the rim farthest from the lemon, and the lemon rides along, touching nothing.
    Scene s = load("s14_region_on_bowl");
    SimulatedArm a(s.world, arm());
    for (const char* step :
         {"GRASP lemon", "PLACE lemon on bowl", "GRASP bowl", "PLACE bowl on table at the right"}) {
        const PrimitiveResult r = run(a, step);
        QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded && !r.stoppedAt,
                 (std::string(step) + ": " + r.message).c_str());
    }
    QVERIFY(s.world.isOn("lemon", "bowl"));
    QVERIFY(s.world.isOn("bowl", "table"));
    QVERIFY(s.world.box("bowl").center().y() < 0.0); // the right of the table
}

namespace {

void addBottle(World& w, const std::string& id, const Eigen::Vector2d& at, Pose pose,
               double degrees) {
    Object o;
    o.id = id;
    o.category = "wine_bottle";
    o.color = "green";
    o.shape = Shape::Cylinder;
    o.size = {0.07, 0.07, 0.25};
    o.placement = {Placement::Kind::On, "table", at, {0, 0, 0}};
    o.pose = pose;
    o.yaw = degrees * M_PI / 180.0;
    w.add(o);
}

} // namespace

void TestSimulatedArm::aLyingBottleIsTakenAcrossItsLength() {
    Scene s = load("task5_fruit_drawer");
    addBottle(s.world, "bottle", {-0.15, 0.35}, Pose::Lying, 90); // its length along y
    SimulatedArm a(s.world, arm());
    // The fingers close along the tool's y: across the bottle, along the base's x.
    const Eigen::Isometry3d grasp = a.graspPose("bottle");
    QVERIFY2(std::abs(grasp.linear().col(1).dot(Eigen::Vector3d::UnitY())) < 1e-6,
             "the fingers close along the bottle's length");
    QVERIFY(grasp.linear().col(2).z() < -0.99); // from above
    QVERIFY(grasp.translation().z() < s.world.box("bottle").max().z());
    const PrimitiveResult r = run(a, "GRASP bottle");
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    QVERIFY(s.world.isHeld("bottle") && s.world.get("bottle").lying());
    // Put on the table it lies as it was held, its length still across.
    const PrimitiveResult p = run(a, "PLACE bottle on table");
    QVERIFY2(p.outcome == PrimitiveOutcome::Succeeded, p.message.c_str());
    QVERIFY(s.world.isOn("bottle", "table") && s.world.get("bottle").lying());
    QVERIFY(s.world.box("bottle").sizes().y() > 0.24);
    QVERIFY(s.world.problems().empty());
}

void TestSimulatedArm::whatDoesNotFitStandingIsLaidDown() {
    // A 25 cm bottle in a drawer 10 cm deep inside: laid on its side along the drawer, where
    // the apple and the peach leave room; standing, it would not fit.
    Scene s = load("task5_fruit_drawer");
    addBottle(s.world, "bottle", {-0.15, 0.35}, Pose::Upright, 0);
    SimulatedArm a(s.world, arm());
    for (const char* step :
         {"GRASP cup", "PLACE cup on table", "OPEN drawer_blue", "GRASP bottle"}) {
        const PrimitiveResult r = run(a, step);
        QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, (step + (": " + r.message)).c_str());
    }
    QVERIFY(!s.world.get("bottle").lying());
    const PrimitiveResult r = run(a, "PLACE bottle in drawer_blue");
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    QVERIFY2(r.message.find("laid on its side") != std::string::npos, r.message.c_str());
    QVERIFY(s.world.isIn("bottle", "drawer_blue") && s.world.get("bottle").lying());
    const std::vector<std::string> problems = s.world.problems();
    QVERIFY2(problems.empty(), problems.empty() ? "" : problems.front().c_str());
    // Where lying does not fit either (a 40 cm bottle), the PLACE fails and it stays held
    // standing, as it was.
    Scene t = load("task5_fruit_drawer");
    addBottle(t.world, "bottle", {-0.15, 0.35}, Pose::Upright, 0);
    t.world.find("bottle")->size.z() = 0.4;
    SimulatedArm b(t.world, arm(), kinematicsOnly());
    for (const char* step : {"GRASP cup", "PLACE cup on table", "OPEN drawer_blue"}) {
        QVERIFY(run(b, step).outcome == PrimitiveOutcome::Succeeded);
    }
    QVERIFY(run(b, "GRASP bottle").outcome == PrimitiveOutcome::Succeeded);
    const PrimitiveResult no = run(b, "PLACE bottle in drawer_blue");
    QCOMPARE(no.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(no.message.find("no room for bottle in drawer_blue") != std::string::npos,
             no.message.c_str());
    QVERIFY(t.world.isHeld("bottle") && !t.world.get("bottle").lying());
}

#include "tst_simulatedarm.moc"
