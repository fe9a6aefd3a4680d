// The arm's way through a primitive's poses (robot/sim/route.h): planned around the scene graph
// the step was planned on, a swing goes round what the graph shows and a pose that would rest a
// link on the table is taken by another of the arm's solutions; what the graph does not show
// the arm still meets (tst_collision).

#include "engine/knowledgebase.h"
#include "robot/sim/collision.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/simulatedarm.h"
#include "tests/robot/swingsupport.h"
#include "tests/simsupport.h"

#include <QTest>

using namespace evlm;
using namespace evlm::sim;
using evlm::test::armModel;
using evlm::test::shippedScene;
using evlm::test::trueGraph;

namespace {

PrimitiveRequest seenAs(const char* step, const SceneGraph& graph) {
    PrimitiveRequest r{parseAction(step), {}, {}, {}, {}};
    r.scene = std::make_shared<const SceneGraph>(graph);
    return r;
}

/// The first contact of the last primitive's motion with the true world, or empty.
std::string firstContact(const SimulatedArm& arm, const World& world, const Action& step) {
    const Clearance c = clearanceFor(world, step);
    for (const TrajectoryPoint& p : arm.lastTrajectory()) {
        const auto met = contactsAt(armModel(), world, p.joints, c, panelsOf(world), true);
        if (!met.empty()) {
            return met.front().part + " touched " + met.front().object;
        }
    }
    return {};
}

} // namespace

class TestRoute : public QObject {
    Q_OBJECT

private slots:
    void aSwingGoesRoundWhatTheGraphShows();
    void aDrawerAtTheTableBackIsOpenedClearOfTheTable();
    void aTableSeenAsItsTopHasABodyInTheTwin();
    void aLowShelfIsReachedWithTheFingersTilted();
    void whatWasMetIsGoneWiderOfTheNextTime();
    void aDoorSeenInPartIsAsTallAsItsFront();
};

void TestRoute::aSwingGoesRoundWhatTheGraphShows() {
    // A tall paper towel roll where the arm's swing toward the bread passes (tst_collision's,
    // where the camera had not seen it): seen, it is gone round, and nothing is touched.
    Scene s = shippedScene("task2_bread_plate");
    World& w = s.world;
    QVERIFY(evlm::test::standRollInTheSwing(w, "roll"));
    const Eigen::Vector3d before = w.box("roll").center();
    SimulatedArm arm(w, armModel(), {});
    const PrimitiveResult r = arm.execute(seenAs("GRASP bread", trueGraph(w)));
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    QVERIFY(!r.stoppedAt);
    QCOMPARE(w.held(), std::string("bread"));
    QVERIFY((w.box("roll").center() - before).norm() < 1e-9);
    // Its way back with the bread passes the roll too.
    QVERIFY2(arm.execute(seenAs("PLACE bread on plate", trueGraph(w))).outcome ==
                 PrimitiveOutcome::Succeeded,
             "PLACE bread on plate");
    QVERIFY((w.box("roll").center() - before).norm() < 1e-9);
}

void TestRoute::aDrawerAtTheTableBackIsOpenedClearOfTheTable() {
    // The drawer of a small dresser at the back left corner: pulled with the tool level at its
    // handle, the arm's first choice of solution lays the forearm on the table (it stopped
    // there before the route). Another solution for the same pose keeps it clear, at the
    // handle and all the way out.
    Scene s = shippedScene("s14_region_described_hidden");
    SimulatedArm arm(s.world, armModel(), {});
    const PrimitiveResult r = arm.execute(seenAs("OPEN drawer", trueGraph(s.world)));
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    QVERIFY(s.world.isOpen("drawer"));
    QCOMPARE(firstContact(arm, s.world, parseAction("OPEN drawer")), std::string());
    const PrimitiveResult shut = arm.execute(seenAs("CLOSE drawer", trueGraph(s.world)));
    QVERIFY2(shut.outcome == PrimitiveOutcome::Succeeded, shut.message.c_str());
    QVERIFY(s.world.isClosed("drawer"));
}

void TestRoute::aTableSeenAsItsTopHasABodyInTheTwin() {
    // The camera measures a table's top and not its thickness (a slab of no height): the twin
    // gives it a table's body below that top, so that the arm's links meet it there; not a
    // point at its middle, as a box thinner than the contact slack once became.
    SceneGraph g;
    SceneNode table;
    table.id = "table";
    table.category = "table";
    table.position = Position3{0.56, -0.04, 0.0};
    table.size = sizeFromText("0.731 1.135 0.000");
    g.nodes.push_back(table);
    const World w = worldFromGraph(g, KnowledgeBase::builtIn(), "", nullptr, nullptr);
    const Eigen::AlignedBox3d box = w.box("table");
    QVERIFY2(std::abs(box.max().z()) < 0.005, std::to_string(box.max().z()).c_str());
    QVERIFY(box.sizes().z() > 0.03);
    const CollisionScene scene = CollisionScene::of(w, {});
    QCOMPARE(scene.obstacles.size(), std::size_t(1));
    QVERIFY(scene.obstacles.front().box.sizes().x() > 0.7);
    QVERIFY(scene.obstacles.front().box.sizes().y() > 1.1);
}

void TestRoute::aLowShelfIsReachedWithTheFingersTilted() {
    // The marker lies on the cabinet's floor, at the table's height: taken level from the
    // front, the wrist would rest on the table and the forearm meet the open door (a protective
    // stop before the route). The fingers come down at a slant instead, the wrist above them.
    Scene s = shippedScene("s14_marker_lower_to_upper_hidden");
    SimulatedArm arm(s.world, armModel(), {});
    QCOMPARE(arm.execute(seenAs("OPEN cabinet", trueGraph(s.world))).outcome,
             PrimitiveOutcome::Succeeded);
    const PrimitiveResult r = arm.execute(seenAs("GRASP marker", trueGraph(s.world)));
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    QCOMPARE(s.world.held(), std::string("marker"));
    // At the grasp the tool points forward and down, not level.
    double lowest = 1.0;
    for (const TrajectoryPoint& p : arm.lastTrajectory()) {
        const Eigen::Isometry3d tcp = armModel().tcpPose(p.joints);
        if (tcp.translation().z() < lowest) {
            lowest = tcp.translation().z();
            QVERIFY(tcp.linear().col(2).z() < 0.0 || tcp.translation().z() > 0.1);
        }
    }
}

void TestRoute::whatWasMetIsGoneWiderOfTheNextTime() {
    // A planning scene's obstacle grown by widen: a pose that passed it by 3 cm is now unclear,
    // and only that obstacle grows.
    Scene s = shippedScene("task2_bread_plate");
    PlanningScene scene = planningSceneOf(s.world, {}, parseAction("GRASP bread"));
    const auto plate = std::find_if(scene.before.obstacles.begin(), scene.before.obstacles.end(),
                                    [](const auto& o) { return o.id == "plate"; });
    QVERIFY(plate != scene.before.obstacles.end());
    const Eigen::AlignedBox3d was = plate->box;
    const Eigen::AlignedBox3d table = scene.before.obstacles.front().box;
    widen(scene, "plate", 0.05);
    QVERIFY((plate->box.sizes() - was.sizes() - Eigen::Vector3d::Constant(0.1)).norm() < 1e-9);
    QVERIFY(scene.before.obstacles.front().box.isApprox(table));
    const auto after = std::find_if(scene.after.obstacles.begin(), scene.after.obstacles.end(),
                                    [](const auto& o) { return o.id == "plate"; });
    QVERIFY(after != scene.after.obstacles.end());
    QVERIFY(after->box.sizes().x() > was.sizes().x() + 0.09);
}

void TestRoute::aDoorSeenInPartIsAsTallAsItsFront() {
    // The camera saw the open fridge door's lower half only (scene9_dairy_fridge: its top out
    // of view, 17 of 36 cm): the twin's panel spans the body's whole height, so the arm's way
    // back over the door's top edge is planned around it and a stop there is named.
    SceneGraph g;
    SceneNode fridge;
    fridge.id = "fridge";
    fridge.category = "fridge";
    fridge.state = PartState::Open;
    fridge.position = Position3{0.77, 0.37, 0.19};
    fridge.size = sizeFromText("0.305 0.306 0.345");
    fridge.door = Corners3{{0.426, 0.54, 0.0}, {0.616, 0.54, 0.173}};
    g.nodes.push_back(fridge);
    std::vector<DoorPanel> panels;
    worldFromGraph(g, KnowledgeBase::builtIn(), "", nullptr, &panels);
    QCOMPARE(panels.size(), std::size_t(1));
    QVERIFY2(panels.front().box.max().z() > 0.35,
             std::to_string(panels.front().box.max().z()).c_str());
    QVERIFY(panels.front().box.min().z() < 0.02);
    QCOMPARE(panels.front().box.min().x(), 0.426);
    QCOMPARE(panels.front().box.max().x(), 0.616);
}

QTEST_GUILESS_MAIN(TestRoute)
#include "tst_route.moc"
