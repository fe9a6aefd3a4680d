#include "engine/jsontext.h"
#include "engine/plan.h"
#include "tests/testsupport.h"

#include <QTest>

using namespace evlm;
using nlohmann::json;

Q_DECLARE_METATYPE(evlm::DualStagePlan)

namespace {

// The paper's figure 4: explore both drawers, then put the banana into the one with fruit.
DualStagePlan drawerPlan() {
    DualStagePlan p;
    p.reasoning = "The banana is a fruit; which drawer holds only fruits is unknown.";
    p.explore = StagePlan{"Find the drawer containing only fruits",
                          parseActions("GRASP cup; PLACE cup on table; OPEN drawer_blue; "
                                       "OPEN drawer_red")};
    p.complete = StagePlan{"Put the banana into the drawer containing only fruits",
                           parseActions("GRASP banana; PLACE banana in <the drawer containing "
                                        "only fruits>; CLOSE drawer_blue; CLOSE drawer_red")};
    return p;
}

} // namespace

class TestPlan : public QObject {
    Q_OBJECT

private slots:
    void roundTrip_data();
    void roundTrip();
    void nextStepFollowsAlgorithm1();
    void malformed_data();
    void malformed();
};

void TestPlan::roundTrip_data() {
    QTest::addColumn<DualStagePlan>("plan");
    QTest::newRow("done") << DualStagePlan{};
    QTest::newRow("explore and complete") << drawerPlan();
    DualStagePlan completeOnly = drawerPlan();
    completeOnly.explore.reset();
    QTest::newRow("complete only") << completeOnly;
    DualStagePlan exploreOnly = drawerPlan();
    exploreOnly.complete.reset();
    exploreOnly.reasoning.clear();
    QTest::newRow("explore only") << exploreOnly;
}

void TestPlan::roundTrip() {
    QFETCH(DualStagePlan, plan);
    const json j = plan;
    QCOMPARE(j.get<DualStagePlan>(), plan);
    QCOMPARE(fromJsonText<DualStagePlan>(j.dump(2)), plan);
}

void TestPlan::nextStepFollowsAlgorithm1() {
    DualStagePlan p = drawerPlan();
    QCOMPARE(p.activeStage(), std::optional<StageKind>(StageKind::Explore));
    QCOMPARE(*p.nextStep(), parseAction("GRASP cup"));
    QCOMPARE(*p.nextSubGoal(), std::string("Find the drawer containing only fruits"));
    QVERIFY(p.complete->hasPlaceholder());
    QVERIFY(!p.explore->hasPlaceholder());

    p.explore.reset();
    QCOMPARE(p.activeStage(), std::optional<StageKind>(StageKind::Complete));
    QCOMPARE(*p.nextStep(), parseAction("GRASP banana"));

    p.complete.reset();
    QVERIFY(p.isDone());
    QVERIFY(!p.activeStage());
    QVERIFY(p.nextStep() == nullptr);
    QVERIFY(p.nextSubGoal() == nullptr);
}

void TestPlan::malformed_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("path");
    QTest::addColumn<QString>("problem");
    QTest::newRow("array") << "[]"
                           << ""
                           << "expected an object";
    QTest::newRow("unknown stage name") << R"({"explore_plan": {}})"
                                        << "explore_plan"
                                        << "unknown field";
    QTest::newRow("stage not object") << R"({"explore": "open drawers"})"
                                      << "explore"
                                      << "expected an object";
    QTest::newRow("no sub-goal")
        << R"({"complete": {"steps": [{"primitive": "GRASP", "object": "a"}]}})"
        << "complete.sub_goal"
        << "required field is missing";
    QTest::newRow("blank sub-goal")
        << R"({"complete": {"sub_goal": " ", "steps": [{"primitive": "GRASP", "object": "a"}]}})"
        << "complete.sub_goal"
        << "is empty";
    QTest::newRow("no steps") << R"({"explore": {"sub_goal": "look", "steps": []}})"
                              << "explore.steps"
                              << "at least one step";
    QTest::newRow("steps not array") << R"({"explore": {"sub_goal": "look", "steps": "OPEN a"}})"
                                     << "explore.steps"
                                     << "expected an array";
    QTest::newRow("bad step")
        << R"({"complete": {"sub_goal": "g", "steps": [{"primitive": "GRASP", "object": "a"},
              {"primitive": "PLACE", "object": "a", "target": {"placeholder": "x"}}]}})"
        << "complete.steps[1].relation"
        << "PLACE needs a relation";
    QTest::newRow("reasoning a number") << R"({"reasoning": 5})"
                                        << "reasoning"
                                        << "expected a string";
}

void TestPlan::malformed() {
    QFETCH(QString, text);
    QFETCH(QString, path);
    QFETCH(QString, problem);
    expectJsonError<DualStagePlan>(text, path, problem);
}

QTEST_GUILESS_MAIN(TestPlan)
#include "tst_plan.moc"
