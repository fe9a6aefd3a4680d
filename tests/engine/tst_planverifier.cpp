#include "engine/jsontext.h"
#include "engine/planverifier.h"
#include "engine/scenegraph.h"
#include "tests/testsupport.h"

#include <QTest>

#include <set>

using namespace evlm;
using nlohmann::json;

namespace {

// Task 5 of the paper, seen from the camera: a banana on the table, two closed drawers, a cup in
// front of the blue one; plus a Pepsi with a Sprite in front of it for obstacles of a GRASP.
SceneGraph scene() {
    SceneGraph g;
    auto add = [&](std::string id, std::string category, std::optional<PartState> state = {}) {
        g.nodes.push_back({.id = std::move(id), .category = std::move(category), .state = state});
    };
    add("banana", "banana");
    add("cup", "cup");
    add("drawer_blue", "drawer", PartState::Closed);
    add("drawer_red", "drawer", PartState::Closed);
    add("table", "table");
    add("pepsi", "pepsi_can");
    add("sprite", "sprite_can");
    add("peach", "peach");
    add("gadget", "flux_capacitor"); // a category the knowledge base does not know
    g.edges = {{"banana", Relation::On, "table"},
               {"cup", Relation::Front, "drawer_blue"},
               {"pepsi", Relation::Behind, "sprite"},
               {"peach", Relation::Inside, "drawer_red"}};
    return g;
}

struct Case {
    const char* name;
    const char* held;
    const char* explore;  // steps in text form; empty: no explore stage
    const char* complete; // empty: no complete stage
    QStringList expected; // "stage:step:rule", zero-based steps
};

const std::vector<Case>& cases() {
    static const std::vector<Case> all = {
        // A valid plan produces no findings.
        {"done", "", "", "", {}},
        {"paper figure 4 after self-reflection",
         "",
         "GRASP cup; PLACE cup on table; OPEN drawer_blue; OPEN drawer_red",
         "GRASP banana; PLACE banana in <the drawer containing only fruits>; CLOSE drawer_blue; "
         "CLOSE drawer_red",
         {}},
        {"paper figure 4 before self-reflection",
         "",
         "OPEN drawer_blue; OPEN drawer_red",
         "PLACE banana in <the drawer containing only fruits>",
         {"explore:0:obstacle", "explore:0:left_open", "explore:1:left_open",
          "complete:0:place_with_empty_gripper"}},

        {"place with empty gripper",
         "",
         "",
         "PLACE banana on table",
         {"complete:0:place_with_empty_gripper"}},
        {"place after grasp", "", "", "GRASP banana; PLACE banana on table", {}},

        {"place what is not held",
         "",
         "",
         "GRASP banana; PLACE cup on table",
         {"complete:1:place_not_held"}},
        {"place what is held already", "cup", "", "PLACE cup on table", {}},

        {"grasp with full gripper",
         "banana",
         "",
         "GRASP cup; PLACE cup on table",
         {"complete:0:grasp_with_full_gripper"}},
        {"grasp after placing",
         "banana",
         "",
         "PLACE banana on table; GRASP cup; PLACE cup on table",
         {}},

        {"unknown object",
         "",
         "",
         "GRASP apple; PLACE apple on table",
         {"complete:0:unknown_object", "complete:1:unknown_object"}},
        {"unknown target",
         "",
         "",
         "GRASP banana; PLACE banana in fridge",
         {"complete:1:unknown_object"}},
        {"known objects", "", "", "GRASP banana; PLACE banana on table", {}},

        {"open while holding",
         "",
         "",
         "GRASP banana; OPEN drawer_red; PLACE banana in drawer_red; CLOSE drawer_red",
         {"complete:1:manipulate_while_holding"}},
        {"close while holding",
         "",
         "",
         "OPEN drawer_red; GRASP banana; CLOSE drawer_red; PLACE banana on table",
         {"complete:2:manipulate_while_holding"}},
        {"open and close with empty gripper",
         "",
         "",
         "OPEN drawer_red; GRASP banana; PLACE banana in drawer_red; CLOSE drawer_red",
         {}},

        {"place into closed container",
         "",
         "",
         "GRASP banana; PLACE banana in drawer_red",
         {"complete:1:place_into_closed"}},
        {"place into closed after closing it",
         "",
         "",
         "OPEN drawer_red; CLOSE drawer_red; GRASP banana; PLACE banana in drawer_red",
         {"complete:3:place_into_closed"}},

        {"left open", "", "", "OPEN drawer_red", {"complete:0:left_open"}},
        {"closed at the end", "", "", "OPEN drawer_red; CLOSE drawer_red", {}},
        {"opened in explore, closed in complete",
         "",
         "OPEN drawer_red",
         "GRASP banana; PLACE banana in drawer_red; CLOSE drawer_red",
         {}},

        {"obstacle before open",
         "",
         "",
         "OPEN drawer_blue; CLOSE drawer_blue",
         {"complete:0:obstacle"}},
        {"obstacle before grasp",
         "",
         "",
         "GRASP pepsi; PLACE pepsi on table",
         {"complete:0:obstacle"}},
        {"obstacle cleared first",
         "",
         "",
         "GRASP cup; PLACE cup on table; OPEN drawer_blue; CLOSE drawer_blue",
         {}},
        {"obstacle cleared in explore",
         "",
         "GRASP sprite; PLACE sprite on table",
         "GRASP pepsi; PLACE pepsi on table",
         {}},
        {"obstacle in hand is not in front",
         "",
         "",
         "GRASP cup; OPEN drawer_blue; PLACE cup on table; CLOSE drawer_blue",
         {"complete:1:manipulate_while_holding"}},

        {"unresolved placeholder in complete stage",
         "",
         "",
         "GRASP banana; PLACE banana in <the drawer containing only fruits>",
         {"complete:1:unresolved_placeholder"}},
        {"unresolved placeholder in explore stage",
         "",
         "OPEN <a drawer with fruit>",
         "",
         {"explore:0:unresolved_placeholder", "explore:0:left_open"}},
        {"placeholder waits behind an explore stage",
         "",
         "OPEN drawer_red; CLOSE drawer_red",
         "GRASP <the fruit>; PLACE <the fruit> on table",
         {}},

        // What no arm should try (issue 11): furniture, opening what does not open, a state
        // already reached, an object shut inside something.
        {"grasp furniture", "", "", "GRASP table", {"complete:0:not_graspable"}},
        {"grasp what the knowledge base does not know",
         "",
         "",
         "GRASP gadget; PLACE gadget on "
         "table",
         {}},
        {"close a banana", "", "", "CLOSE banana", {"complete:0:not_openable"}},
        {"close a closed drawer", "", "", "CLOSE drawer_red", {"complete:0:already_in_state"}},
        {"open an open drawer",
         "",
         "OPEN drawer_red; OPEN drawer_red; CLOSE drawer_red",
         "",
         {"explore:1:already_in_state"}},
        {"grasp inside a closed drawer",
         "",
         "",
         "GRASP peach; PLACE peach on table",
         {"complete:0:inside_closed"}},
        {"grasp inside a drawer opened first",
         "",
         "OPEN drawer_red",
         "GRASP peach; PLACE peach on table; CLOSE drawer_red",
         {}},
    };
    return all;
}

std::optional<StagePlan> stageFrom(const char* steps, const char* subGoal) {
    if (std::string_view(steps).empty()) {
        return std::nullopt;
    }
    return StagePlan{subGoal, parseActions(steps)};
}

DualStagePlan planFrom(const Case& c) {
    DualStagePlan p;
    p.explore = stageFrom(c.explore, "find what the goal needs");
    p.complete = stageFrom(c.complete, "reach the goal");
    return p;
}

} // namespace

class TestPlanVerifier : public QObject {
    Q_OBJECT

private slots:
    void aPlaceOnTheTableIsNotBlockedWhereTheArmOnceStopped();
    void rules_data();
    void rules();
    void everyRuleHasABreakingAndAPassingCase();
    void messagesNameTheStepAndTheFix();
    void findingRoundTrip();
    void malformedFinding_data();
    void malformedFinding();
};

void TestPlanVerifier::rules_data() {
    QTest::addColumn<int>("index");
    for (std::size_t i = 0; i < cases().size(); ++i) {
        QTest::newRow(cases()[i].name) << static_cast<int>(i);
    }
}

void TestPlanVerifier::rules() {
    QFETCH(int, index);
    const Case& c = cases()[static_cast<std::size_t>(index)];
    const auto findings = verifyPlan(scene(), c.held, planFrom(c));
    QStringList got;
    for (const auto& f : findings) {
        got << QStringLiteral("%1:%2:%3")
                   .arg(QString::fromUtf8(nameOf(f.stage).data()))
                   .arg(f.step)
                   .arg(QString::fromUtf8(nameOf(f.rule).data()));
    }
    QCOMPARE(got, c.expected);
}

void TestPlanVerifier::everyRuleHasABreakingAndAPassingCase() {
    std::set<std::string> broken;
    for (const auto& c : cases()) {
        for (const auto& e : c.expected) {
            broken.insert(e.section(':', 2).toStdString());
        }
    }
    for (VerifierRule r : allVerifierRules()) {
        QVERIFY2(broken.count(std::string(nameOf(r))) == 1, nameOf(r).data());
    }
    QCOMPARE(allVerifierRules().size(), std::size_t(13));
}

void TestPlanVerifier::messagesNameTheStepAndTheFix() {
    for (const auto& c : cases()) {
        const DualStagePlan plan = planFrom(c);
        for (const auto& f : verifyPlan(scene(), c.held, plan)) {
            const QString message = QString::fromStdString(f.message);
            const Action& step = plan.stage(f.stage)->steps[static_cast<std::size_t>(f.step)];
            const QString label = QStringLiteral("%1 step %2 (%3): ")
                                      .arg(QString::fromUtf8(nameOf(f.stage).data()))
                                      .arg(f.step + 1)
                                      .arg(QString::fromStdString(toText(step)));
            QVERIFY2(message.startsWith(label), qPrintable(message));
            QVERIFY2(message.endsWith(QLatin1Char('.')) && !message.contains(QLatin1Char('\n')),
                     qPrintable(message));
        }
    }
    const auto findings = verifyPlan(scene(), "", planFrom(cases()[2]));
    QCOMPARE(QString::fromStdString(findings[0].message),
             QStringLiteral("explore step 1 (OPEN drawer_blue): cup is in front of drawer_blue; "
                            "GRASP cup and PLACE it elsewhere before this step."));
    const auto unknown = verifyPlan(scene(), "", planFrom(cases()[9]));
    QVERIFY(QString::fromStdString(unknown[0].message)
                .contains("\"apple\" is not in the scene graph; use one of its ids: banana, cup"));
    const QString list = QString::fromStdString(describeFindings(findings));
    QVERIFY(list.startsWith("1. explore step 1"));
    QCOMPARE(list.count('\n'), 4);
}

void TestPlanVerifier::findingRoundTrip() {
    for (const auto& c : cases()) {
        for (const auto& f : verifyPlan(scene(), c.held, planFrom(c))) {
            QCOMPARE(json(f).get<PlanFinding>(), f);
        }
    }
}

void TestPlanVerifier::malformedFinding_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("path");
    QTest::addColumn<QString>("problem");
    QTest::newRow("unknown rule")
        << R"({"rule": "too_slow", "stage": "explore", "step": 0, "message": "m"})"
        << "rule"
        << "unknown verifier rule";
    QTest::newRow("unknown stage")
        << R"({"rule": "obstacle", "stage": "middle", "step": 0, "message": "m"})"
        << "stage"
        << "unknown stage \"middle\"";
    QTest::newRow("negative step")
        << R"({"rule": "obstacle", "stage": "explore", "step": -1, "message": "m"})"
        << "step"
        << "counts from 0";
    QTest::newRow("no message") << R"({"rule": "obstacle", "stage": "explore", "step": 0})"
                                << "message"
                                << "required field is missing";
}

void TestPlanVerifier::malformedFinding() {
    QFETCH(QString, text);
    QFETCH(QString, path);
    QFETCH(QString, problem);
    expectJsonError<PlanFinding>(text, path, problem);
}

void TestPlanVerifier::aPlaceOnTheTableIsNotBlockedWhereTheArmOnceStopped() {
    // Carrying the banana, the arm met the open blue drawer on its way to the table (the loop
    // marks the table "blocked_by" it). Shutting the drawer needs an empty hand, and a PLACE on
    // the table goes to another spot of it (the arm plans wider of what it met): no obstacle.
    // A drawer the arm met on its way into another is still one to shut first.
    SceneGraph g = scene();
    g.node("drawer_blue")->state = PartState::Open;
    g.node("table")->attributes["blocked_by"] = "drawer_blue";
    Case onTable{"", "banana", "", "PLACE banana on table", {}};
    for (const auto& f : verifyPlan(g, "banana", planFrom(onTable))) {
        QVERIFY2(f.rule != VerifierRule::Obstacle, f.message.c_str());
    }
    g.node("drawer_red")->state = PartState::Open;
    g.node("drawer_red")->attributes["blocked_by"] = "drawer_blue";
    Case inDrawer{"", "banana", "", "PLACE banana in drawer_red", {}};
    const auto findings = verifyPlan(g, "banana", planFrom(inDrawer));
    QVERIFY(std::any_of(findings.begin(), findings.end(),
                        [](const PlanFinding& f) { return f.rule == VerifierRule::Obstacle; }));
}

QTEST_GUILESS_MAIN(TestPlanVerifier)
#include "tst_planverifier.moc"
