// What a protective stop showed in the way stays in the way until the plan moves it: a bottle
// the arm pushed a few centimetres is still there (the planner must take it aside, and the arm
// is not sent into it a second time); one the plan took, or that stands far off now, is not.
// An open drawer is in the way whenever it is open.

#include "engine/obstacles.h"
#include "engine/twin.h"

#include <QTest>

using namespace evlm;

namespace {

SceneNode node(const std::string& id, double x, double y, double z,
               std::optional<PartState> state = std::nullopt) {
    SceneNode n;
    n.id = id;
    n.category = id;
    n.position = Position3{x, y, z};
    n.state = state;
    return n;
}

SceneGraph scene(double mustardX, std::optional<PartState> drawer = std::nullopt) {
    SceneGraph g;
    g.nodes.push_back(node("fridge", 0.78, 0.35, 0.18));
    g.nodes.push_back(node("mustard", mustardX, 0.12, 0.085));
    g.nodes.push_back(node("drawer", 0.7, -0.2, 0.1, drawer));
    return g;
}

std::string blockedBy(const Obstacles& o, SceneGraph g, const std::string& id) {
    o.annotate(g);
    const auto it = g.node(id)->attributes.find("blocked_by");
    return it == g.node(id)->attributes.end() ? std::string() : it->second;
}

} // namespace

class TestObstacles : public QObject {
    Q_OBJECT

private slots:
    void aPushedBottleIsStillInTheWay();
    void whatThePlanTookIsOutOfTheWay();
    void whatStandsFarOffNowIsOutOfTheWay();
    void anOpenDrawerIsInTheWayWhileOpen();
    void whatWasReachedForAndPushedMayBeReachedAgain();
    void aStopTheTwinForesawIsTakenForWhatItForesaw();
};

void TestObstacles::aPushedBottleIsStillInTheWay() {
    Obstacles o;
    QVERIFY(o.remember("fridge", "mustard", scene(0.38)));
    // The arm pushed it 3 cm on: still where the arm passes.
    QCOMPARE(blockedBy(o, scene(0.41), "fridge"), std::string("mustard"));
    QVERIFY(!o.remember("fridge", "mustard", scene(0.41))); // met again: the way was not cleared
}

void TestObstacles::whatThePlanTookIsOutOfTheWay() {
    Obstacles o;
    QVERIFY(o.remember("fridge", "mustard", scene(0.38)));
    o.taken("mustard");
    QCOMPARE(blockedBy(o, scene(0.40), "fridge"), std::string());
    QVERIFY(o.remember("fridge", "mustard", scene(0.40))); // where it was put down: a new case
}

void TestObstacles::whatStandsFarOffNowIsOutOfTheWay() {
    Obstacles o;
    QVERIFY(o.remember("fridge", "mustard", scene(0.38)));
    QCOMPARE(blockedBy(o, scene(0.55), "fridge"), std::string()); // moved by hand, 17 cm off
}

void TestObstacles::anOpenDrawerIsInTheWayWhileOpen() {
    Obstacles o;
    QVERIFY(o.remember("fridge", "drawer", scene(0.38, PartState::Open)));
    QCOMPARE(blockedBy(o, scene(0.38, PartState::Open), "fridge"), std::string("drawer"));
    o.cleared("fridge"); // the step on the fridge ran
    QCOMPARE(blockedBy(o, scene(0.38, PartState::Open), "fridge"), std::string());
}

void TestObstacles::whatWasReachedForAndPushedMayBeReachedAgain() {
    // The upper arm met the mustard it reached for and pushed it 3 cm: another try may reach
    // it; unmoved, the arm is not sent the same way again.
    Obstacles o;
    QVERIFY(o.remember("mustard", "mustard", scene(0.38)));
    QVERIFY(o.remember("mustard", "mustard", scene(0.41)));
    QVERIFY(!o.remember("mustard", "mustard", scene(0.41)));
}

QTEST_GUILESS_MAIN(TestObstacles)
void TestObstacles::aStopTheTwinForesawIsTakenForWhatItForesaw() {
    // Where the twin sees nothing at the joints the arm stopped at (the open door's panel
    // perceived a little off), the step's preview named what the arm would meet: its first
    // collision with an object of the graph, a door's panel its door's, never the held object.
    TwinForecast f;
    f.ran = true;
    f.collisions = {{"the held mustard", "mustard", 1.0},
                    {"gripper", "shelf", 2.0}, // not in the graph
                    {"gripper", "fridge's door", 4.2}};
    QCOMPARE(Obstacles::foreseen(&f, scene(0.5), "mustard"), std::string("fridge"));
    QCOMPARE(Obstacles::foreseen(&f, scene(0.5), ""), std::string("mustard"));
    QCOMPARE(Obstacles::foreseen(nullptr, scene(0.5), ""), std::string());
    f.collisions.clear();
    QCOMPARE(Obstacles::foreseen(&f, scene(0.5), ""), std::string());
}

#include "tst_obstacles.moc"
