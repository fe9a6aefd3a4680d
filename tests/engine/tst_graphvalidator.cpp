#include "engine/knowledgebase.h"
#include "engine/offline/graphvalidator.h"
#include "tests/testsupport.h"

#include <QTest>

using namespace evlm;

namespace {

SceneGraph before() {
    SceneGraph g;
    g.nodes = {
        {"table", "table", "", {}, {}, {}, {}, Position3{0.55, 0, 0}},
        {"drawer_blue", "drawer", "blue", {}, PartState::Closed, {}, {}, Position3{0.56, 0, 0.08}},
        {"cup", "cup", "green", {}, {}, {}, {}, Position3{0.46, 0, 0.05}},
        {.id = "banana",
         .category = "banana",
         .color = "yellow",
         .position = Position3{0.4, -0.3, 0.02}}};
    g.edges = {{"cup", Relation::On, "table"},
               {"banana", Relation::On, "table"},
               {"cup", Relation::Front, "drawer_blue"}};
    return g;
}

Feedback judge(const SceneGraph& after, const char* step, std::vector<Action> remaining = {},
               std::optional<bool> holdingAfter = std::nullopt, int look = 1) {
    GraphValidator v(KnowledgeBase::builtIn());
    return v.validate({before(), after, parseAction(step), "the sub-goal", StageKind::Complete,
                       std::move(remaining), holdingAfter, look});
}

} // namespace

class TestGraphValidator : public QObject {
    Q_OBJECT

private slots:
    void graspSucceeded();
    void graspFailed();
    void placeSucceeded();
    void placeFailed();
    void openBlockedByAnObstacle();
    void openSucceededShowsWhatAppeared();
    void subGoalReachedOnlyAtTheStageEnd();
    void feedbackIsConsistent();
    void notVisibleIsNotNotThere();
    void placeAtASpot();
};

void TestGraphValidator::notVisibleIsNotNotThere() {
    // The banana let go of in the drawer, which the camera cannot see into from here (a
    // drawer above it is open): not seen, yet placed, for the gripper holds nothing now.
    SceneGraph hidden = before();
    hidden.nodes.pop_back();
    hidden.edges.erase(hidden.edges.begin() + 1);
    // One frame may only have missed it: the first look cannot tell, the second agrees.
    QCOMPARE(judge(hidden, "PLACE banana in drawer_blue", {}, false).verdict, Verdict::CannotTell);
    // Unless the robot itself says the PLACE failed (the gripper lost it on the way): then
    // out of sight is not in the drawer.
    GraphValidator v(KnowledgeBase::builtIn());
    ValidationInput lost{before(),
                         hidden,
                         parseAction("PLACE banana in drawer_blue"),
                         "the sub-goal",
                         StageKind::Complete,
                         {},
                         false,
                         2};
    lost.robotSucceeded = false;
    lost.robotReport = "the gripper lost banana on the way (the fingers closed on nothing)";
    const Feedback no = v.validate(lost);
    QCOMPARE(no.verdict, Verdict::No);
    QVERIFY2(no.text.find("the robot reports: the gripper lost banana") != std::string::npos,
             no.text.c_str());
    const Feedback placed = judge(hidden, "PLACE banana in drawer_blue", {}, false, 2);
    QCOMPARE(placed.verdict, Verdict::Yes);
    QVERIFY(placed.primitiveSucceeded);
    QVERIFY2(placed.text.find("out of the camera's sight") != std::string::npos,
             placed.text.c_str());
    QVERIFY(placed.problems().empty());
    // Still in the gripper, or no sensor to say: not seen is not placed.
    const Feedback held = judge(hidden, "PLACE banana in drawer_blue", {}, true);
    QCOMPARE(held.verdict, Verdict::No);
    QVERIFY2(held.text.find("still holds it") != std::string::npos, held.text.c_str());
    QCOMPARE(judge(hidden, "PLACE banana in drawer_blue").verdict, Verdict::No);
    // A target nobody has seen is no place to have let go of it.
    QCOMPARE(judge(hidden, "PLACE banana in fridge", {}, false).verdict, Verdict::No);
    // A GRASP whose gripper closed on nothing failed, though the banana is out of view.
    const Feedback missed = judge(hidden, "GRASP banana", {}, false);
    QCOMPARE(missed.verdict, Verdict::No);
    QVERIFY2(missed.text.find("closed on nothing") != std::string::npos, missed.text.c_str());
    QCOMPARE(judge(hidden, "GRASP banana", {}, true).verdict, Verdict::Yes);
    // What the belief only remembers is no sight: the banana kept where it was is not seen.
    SceneGraph remembered = before();
    remembered.node("banana")->attributes["seen"] = "remembered";
    QCOMPARE(judge(remembered, "GRASP banana", {}, true).verdict, Verdict::Yes);
    QCOMPARE(judge(remembered, "GRASP banana", {}, false).verdict, Verdict::No);
    // A part not seen after OPEN: cannot tell, then (seen nowhere again) no.
    SceneGraph noDrawer = before();
    std::erase_if(noDrawer.nodes, [](const SceneNode& n) { return n.id == "drawer_blue"; });
    std::erase_if(noDrawer.edges, [](const SceneEdge& e) {
        return e.from == "drawer_blue" || e.to == "drawer_blue";
    });
    QCOMPARE(judge(noDrawer, "OPEN drawer_blue").verdict, Verdict::CannotTell);
    QCOMPARE(judge(noDrawer, "OPEN drawer_blue", {}, std::nullopt, 2).verdict, Verdict::No);
}

// A PLACE at a spot is a yes only when the object stands there: on the table is not enough.
void TestGraphValidator::placeAtASpot() {
    SceneGraph after = before();
    after.node("banana")->position = Position3{0.40, -0.15, 0.02}; // right of the cup (-y)
    QCOMPARE(judge(after, "PLACE banana on table right of cup").verdict, Verdict::Yes);
    const Feedback wrongSide = judge(after, "PLACE banana on table left of cup");
    QCOMPARE(wrongSide.verdict, Verdict::No);
    QCOMPARE(wrongSide.reason, ReasonCategory::PrimitiveFailed);
    QVERIFY2(wrongSide.text.find("banana is on table but not left of cup") != std::string::npos,
             wrongSide.text.c_str());
    QVERIFY(wrongSide.problems().empty());
    // A region needs the surface's extent; without it the validator cannot tell, and says no.
    const Feedback unknown = judge(after, "PLACE banana on table at the front");
    QCOMPARE(unknown.verdict, Verdict::No);
    QVERIFY2(unknown.text.find("cannot tell") != std::string::npos, unknown.text.c_str());
    after.node("table")->size = sizeFromText("0.800 1.200 0.040");
    QCOMPARE(judge(after, "PLACE banana on table at the front").verdict, Verdict::Yes);
    QCOMPARE(judge(after, "PLACE banana on table at the back").verdict, Verdict::No);
}

void TestGraphValidator::graspSucceeded() {
    SceneGraph after = before();
    after.edges.erase(after.edges.begin() + 1); // banana no longer on the table
    after.node("banana")->position = Position3{0.3, 0.1, 0.4};
    const Feedback f = judge(after, "GRASP banana");
    QCOMPARE(f.verdict, Verdict::Yes);
    QVERIFY(f.primitiveSucceeded);
    QVERIFY(QString::fromStdString(f.text).contains("banana left table"));
    // Lifted out of the camera's view, with no gripper sensor to say: one frame cannot tell
    // (the detector may only have missed it); a second look that agrees counts it as gone.
    SceneGraph gone = before();
    gone.nodes.pop_back();
    gone.edges.erase(gone.edges.begin() + 1);
    const Feedback first = judge(gone, "GRASP banana");
    QCOMPARE(first.verdict, Verdict::CannotTell);
    QVERIFY(first.problems().empty());
    QCOMPARE(judge(gone, "GRASP banana", {}, std::nullopt, 2).verdict, Verdict::Yes);
    QCOMPARE(judge(gone, "GRASP banana", {}, true).verdict, Verdict::Yes);
    // Unless the gripper says it holds nothing: the detector missed an object that never moved
    // (a false success on task 4 under d435 noise took the missed milk for lifted).
    const Feedback missed = judge(gone, "GRASP banana", {}, false);
    QCOMPARE(missed.verdict, Verdict::No);
    QVERIFY(QString::fromStdString(missed.text).contains("closed on nothing"));
    // Moved but not held: pushed, not picked up.
    QCOMPARE(judge(after, "GRASP banana", {}, false).verdict, Verdict::No);
    QCOMPARE(judge(after, "GRASP banana", {}, true).verdict, Verdict::Yes);
}

void TestGraphValidator::graspFailed() {
    const Feedback f = judge(before(), "GRASP banana");
    QCOMPARE(f.verdict, Verdict::No);
    QCOMPARE(f.reason, std::optional(ReasonCategory::PrimitiveFailed));
    QVERIFY(!f.primitiveSucceeded && !f.subGoalReached);
    QVERIFY(QString::fromStdString(f.text).contains("banana is still on or in table"));
    // The gripper holds something: a cup 35 cm away that left its place is not what the
    // fingers took from beside the banana...
    SceneGraph far = before();
    far.nodes.erase(far.nodes.begin() + 2);
    far.edges = {{"banana", Relation::On, "table"}};
    const Feedback took = judge(far, "GRASP banana", {}, true);
    QCOMPARE(took.verdict, Verdict::No);
    QVERIFY2(took.text.find("the gripper holds") == std::string::npos, took.text.c_str());
    // ...one 8 cm from it is: the feedback says what they hold.
    SceneGraph near = before();
    near.node("cup")->position = Position3{0.42, -0.22, 0.05};
    SceneGraph gone = near;
    gone.nodes.erase(gone.nodes.begin() + 2);
    gone.edges = {{"banana", Relation::On, "table"}};
    GraphValidator v(KnowledgeBase::builtIn());
    const Feedback instead = v.validate({near,
                                         gone,
                                         parseAction("GRASP banana"),
                                         "the sub-goal",
                                         StageKind::Complete,
                                         {},
                                         true,
                                         1});
    QCOMPARE(instead.verdict, Verdict::No);
    QVERIFY2(instead.text.find("the gripper holds cup instead") != std::string::npos,
             instead.text.c_str());
    // A wide box whose corner lies a centimetre from the shoe box asked for, its middle 36 cm
    // away (the lab sweep's s14_box_stack_hidden, seed 8: the cardboard box was taken
    // instead): near by its edge, not by its middle.
    SceneGraph wide;
    wide.nodes = {{"table", "table", "", {}, {}, {}, {}, Position3{0.55, 0, 0}},
                  {"shoe_box", "shoe_box", "white", {}, {}, {}, {}, Position3{0.42, -0.02, 0.05}},
                  {.id = "cardboard_box",
                   .category = "cardboard_box",
                   .color = "brown",
                   .position = Position3{0.64, 0.27, 0.06}}};
    wide.node("shoe_box")->size = sizeFromText("0.20 0.26 0.10");
    wide.node("cardboard_box")->size = sizeFromText("0.28 0.30 0.12");
    wide.edges = {{"cardboard_box", Relation::On, "table"}, {"shoe_box", Relation::On, "table"}};
    SceneGraph lifted = wide;
    lifted.nodes.pop_back();
    lifted.edges = {{"shoe_box", Relation::On, "table"}};
    const Feedback box_ = v.validate({wide,
                                      lifted,
                                      parseAction("GRASP shoe_box"),
                                      "the sub-goal",
                                      StageKind::Complete,
                                      {},
                                      true,
                                      1});
    QVERIFY2(box_.text.find("the gripper holds cardboard_box instead") != std::string::npos,
             box_.text.c_str());
}

void TestGraphValidator::placeSucceeded() {
    SceneGraph after = before();
    after.node("drawer_blue")->state = PartState::Open;
    after.edges[1] = {"banana", Relation::Inside, "drawer_blue"};
    QCOMPARE(judge(after, "PLACE banana in drawer_blue").verdict, Verdict::Yes);
    after.edges[1] = {"banana", Relation::On, "table"};
    QCOMPARE(judge(after, "PLACE banana on table").verdict, Verdict::Yes);
}

void TestGraphValidator::placeFailed() {
    SceneGraph after = before();
    after.edges.erase(after.edges.begin() + 1); // the banana hangs in the gripper, on nothing
    const Feedback f = judge(after, "PLACE banana in drawer_blue");
    QCOMPARE(f.verdict, Verdict::No);
    // Placed into a closed drawer: a flaw of the plan, not of the gripper.
    QCOMPARE(f.reason, std::optional(ReasonCategory::PlanLogic));
    QVERIFY(QString::fromStdString(f.text).contains("drawer_blue was closed"));
}

void TestGraphValidator::openBlockedByAnObstacle() {
    const Feedback f = judge(before(), "OPEN drawer_blue");
    QCOMPARE(f.verdict, Verdict::No);
    QCOMPARE(f.reason, std::optional(ReasonCategory::Obstacle));
    QVERIFY(QString::fromStdString(f.text).contains("cup stands in front of it"));
}

void TestGraphValidator::openSucceededShowsWhatAppeared() {
    SceneGraph after = before();
    after.node("drawer_blue")->state = PartState::Open;
    after.nodes.push_back(
        {.id = "apple", .category = "apple", .color = "red", .position = Position3{0.5, 0, 0.05}});
    after.edges.push_back({"apple", Relation::Inside, "drawer_blue"});
    const Feedback f = judge(after, "OPEN drawer_blue");
    QCOMPARE(f.verdict, Verdict::Yes);
    QVERIFY(QString::fromStdString(f.text).contains("now seen: apple"));
    SceneGraph closed = after;
    closed.node("drawer_blue")->state = PartState::Closed;
    QCOMPARE(judge(closed, "CLOSE drawer_blue").verdict, Verdict::Yes);
    QCOMPARE(judge(after, "CLOSE drawer_blue").verdict, Verdict::No);
    // Pulled out 6 cm (perception's "opening"), it stuck part way: no, and what to do; out
    // 19 cm it is open.
    after.node("drawer_blue")->attributes["opening"] = "0.06";
    const Feedback stuck = judge(after, "OPEN drawer_blue");
    QCOMPARE(stuck.verdict, Verdict::No);
    QVERIFY2(QString::fromStdString(stuck.text).contains("came out only 6 cm: it stuck part way"),
             stuck.text.c_str());
    after.node("drawer_blue")->attributes["opening"] = "0.19";
    QCOMPARE(judge(after, "OPEN drawer_blue").verdict, Verdict::Yes);
}

void TestGraphValidator::subGoalReachedOnlyAtTheStageEnd() {
    SceneGraph after = before();
    after.node("drawer_blue")->state = PartState::Open;
    const Feedback more = judge(after, "OPEN drawer_blue", {parseAction("OPEN drawer_red")});
    QCOMPARE(more.verdict, Verdict::Yes);
    QVERIFY(!more.subGoalReached);
    QVERIFY(QString::fromStdString(more.text).contains("1 more step in this stage"));
    const Feedback last = judge(after, "OPEN drawer_blue");
    QVERIFY(last.subGoalReached);
    QVERIFY(QString::fromStdString(last.text).contains("the sub-goal \"the sub-goal\" is reached"));
}

void TestGraphValidator::feedbackIsConsistent() {
    SceneGraph after = before();
    after.node("drawer_blue")->state = PartState::Open;
    for (const char* step : {"GRASP banana", "GRASP cup", "OPEN drawer_blue", "CLOSE drawer_blue",
                             "PLACE cup on table", "PLACE banana in drawer_blue"}) {
        for (const SceneGraph& g : {before(), after}) {
            const Feedback f = judge(g, step);
            QVERIFY2(f.problems().empty(), step);
            QVERIFY(QString::fromStdString(f.text).startsWith(QString::fromUtf8(step) + ": "));
        }
    }
}

QTEST_GUILESS_MAIN(TestGraphValidator)
#include "tst_graphvalidator.moc"
