// The arm's collision model on the simulator's true state (robot/sim/collision.h): every motion
// of the simulated arm is checked, a contact is a protective stop where it happened, and what
// the arm hit, if it stands free, is pushed aside and lands where it falls.

#include "engine/knowledgebase.h"
#include "robot/sim/collision.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/simulatedarm.h"
#include "tests/robot/swingsupport.h"
#include "tests/simsupport.h"

#include <QTest>

#include <numbers>

using namespace evlm;
using namespace evlm::sim;
using evlm::test::armModel;
using evlm::test::shippedScene;
using evlm::test::trueGraph;

namespace {

PrimitiveResult run(SimulatedArm& a, const char* step) {
    return a.execute(parseAction(step));
}

} // namespace

class TestCollision : public QObject {
    Q_OBJECT

private slots:
    void anOpenDrawerAboveStopsTheArm();
    void whatStandsFreeIsPushedAside();
    void theTwinSeesWhatTheArmHits();
    void theTwinNamesWhatTheHeldObjectNearlyMet();
    void theHandReachesIntoTheDrawerForWhatLiesOnItsContents();
    void anOpenDoorIsInTheWay();
};

void TestCollision::anOpenDrawerAboveStopsTheArm() {
    Scene s = shippedScene("s14_marker_lower_to_upper");
    SimulatedArm arm(s.world, armModel(), {});
    QCOMPARE(run(arm, "OPEN drawer_red").outcome, PrimitiveOutcome::Succeeded);
    QCOMPARE(run(arm, "OPEN drawer_blue").outcome, PrimitiveOutcome::Succeeded);
    const PrimitiveResult r = run(arm, "GRASP marker");
    QCOMPARE(r.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(r.message.find("protective stop") != std::string::npos, r.message.c_str());
    QVERIFY(r.stoppedAt);
    QVERIFY2(r.contactDetail.find("drawer_blue") != std::string::npos, r.contactDetail.c_str());
    QVERIFY(s.world.held().empty());
    QVERIFY(s.world.isIn("marker", "drawer_red"));
    // The robot reports where it stopped; the twin of the scene tells what stood there.
    SimulatedTwin twin(KnowledgeBase::builtIn(), armModel());
    const SceneGraph g = trueGraph(s.world);
    const auto met =
        twin.contactsAt(g, {parseAction("GRASP marker"), {}, {}, {}, {}}, "", *r.stoppedAt);
    QVERIFY(!met.empty());
    QCOMPARE(met.front().object, std::string("drawer_blue"));
}

// The perceived scene is a few centimetres off the true one (a door's far edge, a box's top):
// after a stop, what comes that close to the held object is what it met, as for the links.
void TestCollision::theTwinNamesWhatTheHeldObjectNearlyMet() {
    Scene s = shippedScene("task2_bread_plate");
    World& w = s.world;
    SimulatedArmOptions byHand;
    byHand.collisions = false;
    SimulatedArm arm(w, armModel(), byHand);
    QCOMPARE(run(arm, "GRASP bread").outcome, PrimitiveOutcome::Succeeded);
    // The bread held 2 cm above the mug, the arm far above it.
    const Eigen::AlignedBox3d mug = w.box("mug");
    const Eigen::Vector3d offset(w.get("bread").placement.offset.x(),
                                 w.get("bread").placement.offset.y(), 0.0);
    Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
    tcp.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    tcp.translation() = Eigen::Vector3d(mug.center().x(), mug.center().y(),
                                        mug.max().z() + w.get("bread").extents().z() / 2 + 0.02) -
                        offset;
    const PrimitiveResult moved = arm.moveTool(tcp);
    QVERIFY2(moved.outcome == PrimitiveOutcome::Succeeded, moved.message.c_str());
    SimulatedTwin twin(KnowledgeBase::builtIn(), armModel());
    const SceneGraph g = trueGraph(w);
    const auto met = twin.contactsAt(g, {parseAction("PLACE bread on table"), {}, {}, {}, {}},
                                     "bread", arm.state().joints);
    QVERIFY2(!met.empty(), "the twin named nothing near the held bread");
    QVERIFY2(met.front().object == "mug",
             (met.front().part + " met " + met.front().object).c_str());
}

// A can that fell onto another can in an open drawer is in the drawer all the same: the hand
// goes in for it as for the can under it (a dropped can so stopped the arm at the drawer's
// wall, which the twin, seeing the can in the drawer, allowed).
void TestCollision::theHandReachesIntoTheDrawerForWhatLiesOnItsContents() {
    Scene s = shippedScene("s14_three_tuna_cans_drawer_hidden");
    World& w = s.world;
    w.setOpen("drawer_red", true);
    QVERIFY(w.isIn("tuna_can_gray_3", "drawer_red"));
    w.pickUp("tuna_can_gray");
    w.putDown("tuna_can_gray", Placement::Kind::On, "tuna_can_gray_3", Eigen::Vector2d::Zero());
    QVERIFY(w.isOn("tuna_can_gray", "tuna_can_gray_3"));
    SimulatedArm arm(w, armModel(), {});
    const PrimitiveResult r = run(arm, "GRASP tuna_can_gray");
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded,
             (r.message + "; " + r.contactDetail).c_str());
    QCOMPARE(w.held(), std::string("tuna_can_gray"));
}

void TestCollision::whatStandsFreeIsPushedAside() {
    // A tall paper towel roll put where the arm's swing toward the bread passes: the arm stops
    // at it, and the roll, pushed, lands a few centimetres on (a bottle, which stands on a
    // base, would fall over: tst_mishaps).
    Scene s = shippedScene("task2_bread_plate");
    World& w = s.world;
    // The arm plans its way around what the scene graph shows: the graph is the camera's from
    // before the roll was put there (tst_route: the same roll, seen, is gone round).
    PrimitiveRequest request{parseAction("GRASP bread"), {}, {}, {}, {}};
    request.scene = std::make_shared<const SceneGraph>(trueGraph(w));
    QVERIFY(evlm::test::standRollInTheSwing(w, "bottle"));
    const Eigen::Vector3d before = w.box("bottle").center();
    SimulatedArm arm(w, armModel(), {});
    const PrimitiveResult r = arm.execute(request);
    QCOMPARE(r.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(r.stoppedAt.has_value(), r.message.c_str());
    QVERIFY2(r.message.find("protective stop") != std::string::npos, r.message.c_str());
    QVERIFY2(r.contactDetail.find("touched bottle") != std::string::npos, r.contactDetail.c_str());
    QVERIFY2(r.contactDetail.find("pushed") != std::string::npos, r.contactDetail.c_str());
    const double moved = (w.box("bottle").center() - before).head<2>().norm();
    QVERIFY2(moved > 0.02 && moved < 0.05, std::to_string(moved).c_str());
    QVERIFY(w.held().empty()); // the GRASP never closed
    QVERIFY(w.isOn("bread", "table"));
    // The arm backed off to where it started: parked.
    const auto q = arm.state().joints;
    for (std::size_t j = 0; j < 6; ++j) {
        QVERIFY(std::abs(q[j] - SimulatedArm::homeJoints()[j]) < 1e-6);
    }
}

void TestCollision::theTwinSeesWhatTheArmHits() {
    // The same collision model on the twin of the true scene graph: its preview of the GRASP
    // under the open drawer names the drawer, as the true world's check stopped the arm at it.
    Scene s = shippedScene("s14_marker_lower_to_upper");
    SimulatedArm arm(s.world, armModel(), {});
    QCOMPARE(run(arm, "OPEN drawer_red").outcome, PrimitiveOutcome::Succeeded);
    QCOMPARE(run(arm, "OPEN drawer_blue").outcome, PrimitiveOutcome::Succeeded);
    SimulatedTwin twin(KnowledgeBase::builtIn(), armModel());
    const SceneGraph g = trueGraph(s.world);
    const TwinForecast f = twin.preview(g, {parseAction("GRASP marker"), {}, {}, {}, {}}, "");
    QVERIFY(!f.collisions.empty());
    QCOMPARE(f.collisions.front().object, std::string("drawer_blue"));
    // Closed again, the way is clear for both.
    QCOMPARE(run(arm, "CLOSE drawer_blue").outcome, PrimitiveOutcome::Succeeded);
    QVERIFY(twin.preview(trueGraph(s.world), {parseAction("GRASP marker"), {}, {}, {}, {}}, "")
                .collisions.empty());
    QCOMPARE(run(arm, "GRASP marker").outcome, PrimitiveOutcome::Succeeded);
}

void TestCollision::anOpenDoorIsInTheWay() {
    // The true world's open doors have a panel: it stands at the hinge, as deep as the door is
    // wide, in front of the body.
    Scene s = shippedScene("task3_pepsi_fridge");
    std::string door;
    for (const Object& o : s.world.objects()) {
        if (o.mechanism == Mechanism::DoorHingeLeft || o.mechanism == Mechanism::DoorHingeRight) {
            door = o.id;
        }
    }
    QVERIFY(!door.empty());
    QVERIFY(panelsOf(s.world).empty() || s.world.isOpen(door));
    s.world.setOpen(door, true);
    const std::vector<DoorPanel> panels = panelsOf(s.world);
    QCOMPARE(panels.size(), std::size_t(1));
    const Eigen::AlignedBox3d body = s.world.box(door);
    QVERIFY(panels[0].box.max().x() <= body.min().x() + 1e-9);
    QVERIFY(std::abs(panels[0].box.sizes().x() - body.sizes().y()) < 1e-9);
}

QTEST_GUILESS_MAIN(TestCollision)
#include "tst_collision.moc"
