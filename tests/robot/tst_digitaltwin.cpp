// The digital twin: built from a scene graph, it plays a step through inverse kinematics and
// names what would be out of reach and what the arm or the held object would hit.

#include "engine/knowledgebase.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "tests/simsupport.h"

#include <QTest>

#include <algorithm>
#include <cstdio>

using namespace evlm;
using namespace evlm::sim;
using evlm::test::trueGraph;

namespace {

/// The graph a perfect perception would make of `w`: true boxes, supports and containers.

PrimitiveRequest requestFor(const SceneGraph& g, const Action& a) {
    PrimitiveRequest r{a, {}, {}, {}, {}};
    if (const SceneNode* n = g.node(a.object.id)) {
        r.object = *n;
    }
    if (const SceneNode* n = g.node(a.target.id)) {
        r.target = *n;
    }
    return r;
}

} // namespace

class TestDigitalTwin : public QObject {
    Q_OBJECT

private slots:
    void agreesWithTheSimulatorOnThePaperTasks_data();
    void agreesWithTheSimulatorOnThePaperTasks();
    void namesAnUnreachableStep();
    void namesACollision();
    void readsThePerceivedGraph();
    void throwsNothingOnOddGraphs();
};

void TestDigitalTwin::agreesWithTheSimulatorOnThePaperTasks_data() {
    QTest::addColumn<QString>("scene");
    for (const char* s : {"task1_carton_towel", "task2_bread_plate", "task3_pepsi_fridge",
                          "task4_refrigerate", "task5_fruit_drawer"}) {
        QTest::newRow(s) << s;
    }
}

// Step by step through each paper scene's solution: the twin of the true graph foresees
// success where the simulated arm succeeds, and no collision on the way.
void TestDigitalTwin::agreesWithTheSimulatorOnThePaperTasks() {
    QFETCH(QString, scene);
    Scene s = test::shippedScene(scene.toStdString());
    SimulatedArm arm(s.world, test::armModel());
    SimulatedTwin twin(KnowledgeBase::builtIn(), test::armModel());
    for (const Action& step : s.solution) {
        const SceneGraph g = trueGraph(s.world);
        const TwinForecast f = twin.preview(g, requestFor(g, step), s.world.held());
        const PrimitiveResult r = arm.execute(requestFor(g, step));
        for (const auto& c : f.collisions) {
            std::printf("%s: %s hits %s at %.2f\n", toText(step).c_str(), c.part.c_str(),
                        c.object.c_str(), c.time);
        }
        QVERIFY2(f.ran, f.error.c_str());
        QVERIFY2(f.succeeds == (r.outcome == PrimitiveOutcome::Succeeded),
                 (toText(step) + ": twin " + f.message + " / arm " + r.message).c_str());
        QVERIFY2(f.collisions.empty(), toText(step).c_str());
        QCOMPARE(f.holdsAfter, s.world.held());
        QVERIFY(!f.path.empty());
    }
}

Scene twinScene(const char* file) {
    return loadScene(std::string(EVLM_SOURCE_DIR "/tests/data/twin/") + file,
                     KnowledgeBase::builtIn());
}

// An apple 1.15 m from the base: the twin finds the grasp out of reach, says so, and the arm
// agrees (it refuses the same step); the near cup stays reachable.
void TestDigitalTwin::namesAnUnreachableStep() {
    Scene s = twinScene("apple_out_of_reach.json");
    SimulatedTwin twin(KnowledgeBase::builtIn(), test::armModel());
    const SceneGraph g = trueGraph(s.world);
    const Action grasp = parseAction("GRASP apple");
    const TwinForecast f = twin.preview(g, requestFor(g, grasp), "");
    QVERIFY(f.ran);
    QVERIFY(!f.succeeds);
    QVERIFY(!f.reachable);
    QVERIFY2(f.message.find("out of the arm's reach") != std::string::npos, f.message.c_str());
    QVERIFY(f.holdsAfter.empty());
    QVERIFY(!f.problems().empty());
    QVERIFY2(f.problems().front().rfind("unreachable: ", 0) == 0, f.problems().front().c_str());
    SimulatedArm arm(s.world, test::armModel());
    QCOMPARE(arm.execute(requestFor(g, grasp)).outcome, PrimitiveOutcome::Failed);
    QVERIFY(s.world.held().empty());

    const TwinForecast bowl = twin.preview(g, requestFor(g, parseAction("GRASP bowl")), "");
    QVERIFY2(bowl.clear(), bowl.message.c_str());
    QCOMPARE(bowl.holdsAfter, std::string("bowl"));
}

// A board 25 cm over the mug: the top-down GRASP succeeds on the simulator (it has no
// collision physics) and the twin names the gripper hitting the shelf before it happens, and
// nothing else; the PLACE that follows, clear of the board, is clear.
void TestDigitalTwin::namesACollision() {
    Scene s = twinScene("mug_under_shelf.json");
    SimulatedTwin twin(KnowledgeBase::builtIn(), test::armModel());
    const SceneGraph g = trueGraph(s.world);
    const TwinForecast f = twin.preview(g, requestFor(g, parseAction("GRASP mug")), "");
    QVERIFY(f.ran);
    QVERIFY(f.succeeds);
    QVERIFY(!f.clear());
    QVERIFY(!f.collisions.empty());
    for (const TwinCollision& c : f.collisions) {
        QCOMPARE(c.object, std::string("shelf"));
        QVERIFY(c.time > 0.0);
    }
    QVERIFY(std::any_of(f.collisions.begin(), f.collisions.end(),
                        [](const TwinCollision& c) { return c.part == "gripper"; }));
    QVERIFY2(f.problems().front().find("would hit shelf") != std::string::npos,
             f.problems().front().c_str());

    // The arm checks the true world with the same model: it stops where the twin foresaw.
    SimulatedArm arm(s.world, test::armModel());
    const PrimitiveResult stopped = arm.execute(requestFor(g, parseAction("GRASP mug")));
    QCOMPARE(stopped.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(stopped.stoppedAt && stopped.contactDetail.find("shelf") != std::string::npos,
             stopped.contactDetail.c_str());
    QVERIFY(s.world.held().empty());
    // Taken all the same (by hand, say), the mug's PLACE on the plate is clear.
    SimulatedArmOptions unchecked;
    unchecked.collisions = false;
    SimulatedArm byHand(s.world, test::armModel(), unchecked);
    QCOMPARE(byHand.execute(requestFor(g, parseAction("GRASP mug"))).outcome,
             PrimitiveOutcome::Succeeded);
    const SceneGraph held = trueGraph(s.world);
    const TwinForecast place =
        twin.preview(held, requestFor(held, parseAction("PLACE mug on plate")), "mug");
    QVERIFY2(place.clear(), place.problems().empty() ? "" : place.problems().front().c_str());
    QVERIFY(place.placedAt);
    QVERIFY(place.holdsAfter.empty());
}

// A graph as perception writes it: a table of no height, a held object out of view, an open
// door seen together with its body. The twin still plays the steps and agrees with the arm.
void TestDigitalTwin::readsThePerceivedGraph() {
    SceneGraph g;
    auto node = [&](const char* id, const char* category, Position3 p, const char* size) {
        SceneNode n;
        n.id = id;
        n.category = category;
        n.position = p;
        n.size = sizeFromText(size);
        g.nodes.push_back(n);
    };
    node("table", "table", {0.56, 0.0, 0.0}, "0.738 1.203 0.000");
    node("plate", "plate", {0.40, -0.30, 0.01}, "0.236 0.234 0.013");
    node("cabinet", "cabinet", {0.69, 0.38, 0.15}, "0.447 0.320 0.293");
    g.nodes.back().state = PartState::Open;
    g.edges = {{"plate", Relation::On, "table"}, {"cabinet", Relation::On, "table"}};
    SimulatedTwin twin(KnowledgeBase::builtIn(), test::armModel());
    // Held and out of view: the twin gives it a box in the gripper.
    const TwinForecast place =
        twin.preview(g, requestFor(g, parseAction("PLACE eggplant on table")), "eggplant");
    QVERIFY2(place.succeeds, place.message.c_str());
    QVERIFY2(place.collisions.empty(),
             place.problems().empty() ? "" : place.problems().front().c_str());
    std::vector<DoorPanel> panels;
    const World w = worldFromGraph(g, KnowledgeBase::builtIn(), "", nullptr, &panels);
    QCOMPARE(panels.size(), std::size_t(1));
    QVERIFY(w.get("cabinet").size.x() < 0.4); // the body, without the door in front
    QVERIFY(w.get("cabinet").open);
    QVERIFY(w.get("table").size.z() > 0.0);

    // The door seen apart from the body: the panel is the one perception saw, the body stays
    // as seen, and the hinge is on the panel's side.
    SceneGraph apart = g;
    SceneNode& c = *apart.node("cabinet");
    c.position = Position3{0.78, 0.38, 0.15};
    c.size = sizeFromText("0.300 0.320 0.293");
    c.door = Corners3{{0.48, 0.52, 0.0}, {0.62, 0.54, 0.293}};
    panels.clear();
    const World split = worldFromGraph(apart, KnowledgeBase::builtIn(), "", nullptr, &panels);
    QCOMPARE(panels.size(), std::size_t(1));
    QVERIFY(std::abs(panels[0].box.min().x() - 0.48) < 1e-9);
    QVERIFY(std::abs(split.get("cabinet").size.x() - 0.3) < 1e-9);
    QCOMPARE(split.get("cabinet").mechanism, Mechanism::DoorHingeLeft);
}

// Whatever the graph, the twin returns a forecast or throws a std::exception the loop turns
// into one that did not run: supports in a loop, unknown ids, no positions.
void TestDigitalTwin::throwsNothingOnOddGraphs() {
    SceneGraph g;
    SceneNode a, b;
    a.id = "a";
    a.category = "cup";
    b.id = "b";
    b.category = "bowl";
    b.position = Position3{0.5, 0.0, 0.05};
    g.nodes = {a, b};
    g.edges = {{"a", Relation::On, "b"}, {"b", Relation::Inside, "a"}};
    SimulatedTwin twin(KnowledgeBase::builtIn(), test::armModel());
    std::vector<std::string> notes;
    const World w = worldFromGraph(g, KnowledgeBase::builtIn(), "", &notes);
    QVERIFY(!notes.empty());
    QCOMPARE(w.objects().size(), std::size_t(2));

    // Geometry no tabletop has (an answer gone wrong): cut to a tabletop's, so placing on it
    // stays a search over a table, not over a field.
    SceneNode field;
    field.id = "field";
    field.category = "table";
    field.position = Position3{0.5, 0.0, 1e300};
    field.size = sizeFromText("90 90 0.01");
    SceneGraph wide;
    wide.nodes = {field};
    const World fw = worldFromGraph(wide, KnowledgeBase::builtIn(), "cup", &notes);
    QVERIFY(fw.get("field").size.x() <= 3.0);
    QVERIFY(std::abs(fw.get("field").placement.position.z()) < 10.0);
    QVERIFY(twin.preview(wide, requestFor(wide, parseAction("PLACE cup on field")), "cup").ran);
    for (const char* step : {"GRASP a", "GRASP b", "GRASP ghost", "PLACE b on a", "OPEN b"}) {
        try {
            const TwinForecast f = twin.preview(g, requestFor(g, parseAction(step)), "");
            QVERIFY(f.ran);
        } catch (const std::exception& e) {
            QVERIFY2(std::string(e.what()).size() > 0, step);
        }
    }
}

QTEST_GUILESS_MAIN(TestDigitalTwin)
#include "tst_digitaltwin.moc"
