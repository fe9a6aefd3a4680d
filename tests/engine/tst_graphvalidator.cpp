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
        {"banana", "banana", "yellow", {}, {}, {}, {}, Position3{0.4, -0.3, 0.02}}};
    g.edges = {{"cup", Relation::On, "table"},
               {"banana", Relation::On, "table"},
               {"cup", Relation::Front, "drawer_blue"}};
    return g;
}

Feedback judge(const SceneGraph& after, const char* step, std::vector<Action> remaining = {}) {
    GraphValidator v(KnowledgeBase::builtIn());
    return v.validate({before(), after, parseAction(step), "the sub-goal", StageKind::Complete,
                       std::move(remaining)});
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
};

void TestGraphValidator::graspSucceeded() {
    SceneGraph after = before();
    after.edges.erase(after.edges.begin() + 1); // banana no longer on the table
    after.node("banana")->position = Position3{0.3, 0.1, 0.4};
    const Feedback f = judge(after, "GRASP banana");
    QCOMPARE(f.verdict, Verdict::Yes);
    QVERIFY(f.primitiveSucceeded);
    QVERIFY(QString::fromStdString(f.text).contains("banana left table"));
    // Lifted out of the camera's view counts as gone from its place.
    SceneGraph gone = before();
    gone.nodes.pop_back();
    gone.edges.erase(gone.edges.begin() + 1);
    QCOMPARE(judge(gone, "GRASP banana").verdict, Verdict::Yes);
}

void TestGraphValidator::graspFailed() {
    const Feedback f = judge(before(), "GRASP banana");
    QCOMPARE(f.verdict, Verdict::No);
    QCOMPARE(f.reason, std::optional(ReasonCategory::PrimitiveFailed));
    QVERIFY(!f.primitiveSucceeded && !f.subGoalReached);
    QVERIFY(QString::fromStdString(f.text).contains("banana is still on or in table"));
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
    after.nodes.push_back({"apple", "apple", "red", {}, {}, {}, {}, Position3{0.5, 0, 0.05}});
    after.edges.push_back({"apple", Relation::Inside, "drawer_blue"});
    const Feedback f = judge(after, "OPEN drawer_blue");
    QCOMPARE(f.verdict, Verdict::Yes);
    QVERIFY(QString::fromStdString(f.text).contains("now seen: apple"));
    SceneGraph closed = after;
    closed.node("drawer_blue")->state = PartState::Closed;
    QCOMPARE(judge(closed, "CLOSE drawer_blue").verdict, Verdict::Yes);
    QCOMPARE(judge(after, "CLOSE drawer_blue").verdict, Verdict::No);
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
