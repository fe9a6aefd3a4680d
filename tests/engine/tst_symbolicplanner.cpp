#include "engine/knowledgebase.h"
#include "engine/offline/symbolicplanner.h"
#include "tests/testsupport.h"

#include <QTest>

using namespace evlm;

namespace {

const char* kFruitDrawer = "(Exists (?d drawer) (And (Forall (?f fruit) (In ?f ?d)) "
                           "(Forall (?x) (Imply (In ?x ?d) (fruit ?x)))))";
const char* kOnlyBread = "(And (On plate handover_zone) (Exists (?b bread) (On ?b plate)) "
                         "(Forall (?x) (Imply (On ?x plate) (bread ?x))))";
const char* kPepsi = "(Exists (?p pepsi) (On ?p handover_zone))";

SceneNode node(std::string id, std::string category, std::optional<PartState> state = {}) {
    return {.id = std::move(id), .category = std::move(category), .state = state};
}

/// A node standing at (x, y, z).
SceneNode nodeAt(std::string id, std::string category, double x, double y, double z) {
    SceneNode n = node(std::move(id), std::move(category));
    n.position = Position3{x, y, z};
    return n;
}

// Task 5 as perception sees it at the start: two closed drawers, a cup before the blue one.
SceneGraph drawers() {
    SceneGraph g;
    g.nodes = {node("table", "table"), node("drawer_blue", "drawer", PartState::Closed),
               node("drawer_red", "drawer", PartState::Closed), node("cup", "cup"),
               node("banana", "banana")};
    g.edges = {{"cup", Relation::On, "table"},
               {"banana", Relation::On, "table"},
               {"cup", Relation::Front, "drawer_blue"},
               {"drawer_red", Relation::Left, "drawer_blue"}};
    return g;
}

/// Task 4's furniture, both closed, nothing seen inside.
SceneGraph closedCabinetAndFridge() {
    SceneGraph g;
    g.nodes = {node("table", "table"), node("cabinet", "cabinet", PartState::Closed),
               node("fridge", "fridge", PartState::Closed)};
    return g;
}

/// An object seen once inside the cabinet and not since.
Doubt doubtInTheCabinet(std::string id, std::string category) {
    Doubt d;
    d.node = node(std::move(id), std::move(category));
    d.support = "cabinet";
    d.relation = Relation::Inside;
    return d;
}

FormalGoal everythingColdInTheFridge() {
    return FormalGoal::parse("(Forall (?x needs_refrigeration) (In ?x fridge))",
                             &KnowledgeBase::builtIn());
}

SymbolicPlanner planner(const char* goal, SymbolicPlannerOptions options = {}) {
    return SymbolicPlanner(KnowledgeBase::builtIn(),
                           {{"the scene goal", FormalGoal::parse(goal, &KnowledgeBase::builtIn())}},
                           options);
}

QStringList texts(const std::optional<StagePlan>& stage) {
    QStringList out;
    if (stage) {
        for (const auto& s : stage->steps) {
            out << QString::fromStdString(toText(s));
        }
    }
    return out;
}

PlannerOutput ask(SymbolicPlanner& p, const SceneGraph& g, std::string held = {},
                  std::optional<Feedback> feedback = {}, std::optional<Action> last = {}) {
    PlannerOutput out = p.plan({g, "the scene goal", held, feedback, last, {}, {}, {}});
    // The offline planner's plans pass the plan verifier like any other planner's.
    const auto findings = verifyPlan(p.believedGraph(), held, out.plan);
    if (!findings.empty()) {
        qWarning("%s", describeFindings(findings).c_str());
    }
    return out;
}

} // namespace

class TestSymbolicPlanner : public QObject {
    Q_OBJECT

private slots:
    void aDrawerOpenTooLittleIsOpenedFurther();
    void aDrawerStuckPartWayIsNotYetLookedInto();
    void aDrawerStuckPartWayDoesNotHoldAnOpenGoal();
    void aGraspThatFailsInADrawerPartWayOutPullsItFurther();
    void explorationNeeded();
    void placeholderResolvedByExploration();
    void explorationNotNeeded();
    void obstacleClearedFirst();
    void theDoorOfItsOwnContainerIsNotShutToClearTheWay();
    void whatLiesInADrawerIsNotInFrontOfIt();
    void retryAfterInjectedFailure();
    void impossibleWhenTheObjectIsNowhere();
    void goalAlreadyTrue();
    void closesWhatItOpened();
    void liftsCoversToFindNamedObjects();
    void remembersWhatClosedContainersHold();
    void givesUpOnAStepThatKeepsFailing();
    void englishGoalItCannotMap();
    void everyPlanPassesTheVerifier();
    void conjunctionsInAnyOrder();
    void aMissedDrawerIsStillThere();
    void aTwinFoundLaterTakesTheDescriptionOver();
    void aBottomDrawerMissedIsLookedForBeforeGrounding();
    void twoPlacesNamingOneObjectWaitForTheOther();
    void whatStandsBeforeACoverIsMovedBeforeItIsLifted();
    void aGoalByPlaceThatHoldsIsCheckedWhereATwinMayHide();
    void aNamedCategoryIsTheOneObjectOfItUnderAnotherId();
    void aDoubtIsLookedForUnderAnyLabel();
    void anUnnamedDoubtIsLookedAtTwiceThenLeftToTheOperator();
    void anObjectLostOnTheWayKeepsAGoalOverItsKindOpen();
    void aFailedGraspLeavesTheObjectWhereItWas();
    void givesUpOnACycle();
    void remembersWhatItCannotSee();
};

void TestSymbolicPlanner::aFailedGraspLeavesTheObjectWhereItWas() {
    // The GRASP of the banana fails and the next frame's detector misses the banana: it is
    // still on the table (the gripper holds nothing), so the goal is not judged reached.
    SymbolicPlanner p = planner("(In banana drawer_red)");
    SceneGraph g = drawers();
    g.node("banana")->position = Position3{0.4, -0.3, 0.02};
    ask(p, g);
    SceneGraph missed = g;
    missed.nodes.pop_back();
    missed.edges.erase(missed.edges.begin() + 1);
    Feedback no;
    no.verdict = Verdict::No;
    no.primitiveSucceeded = false;
    const PlannerOutput out = ask(p, missed, {}, no, parseAction("GRASP banana"));
    QVERIFY(!out.impossible);
    QVERIFY(out.plan.complete || out.plan.explore);
    QVERIFY2(texts(out.plan.complete).join(";").contains("GRASP banana") ||
                 texts(out.plan.explore).join(";").contains("banana"),
             qPrintable(texts(out.plan.complete).join("; ") + " | " +
                        texts(out.plan.explore).join("; ")));
}

void TestSymbolicPlanner::aMissedDrawerIsStillThere() {
    // Three drawers one above the other; the next frame's detector misses the middle one.
    // Furniture does not walk away: "the middle drawer" still means it, not "the middle of
    // two" (ambiguous) or whichever is left.
    auto at = [](std::string id, double z) {
        SceneNode n = node(std::move(id), "drawer", PartState::Closed);
        n.position = Position3{0.6, -0.2, z};
        n.attributes["part_of"] = "dresser";
        return n;
    };
    SceneGraph g;
    g.nodes = {node("table", "table"), node("dresser", "dresser"), at("drawer_a", 0.26),
               at("drawer_b", 0.16), at("drawer_c", 0.06)};
    g.nodes[1].position = Position3{0.61, -0.2, 0.16};
    g.edges = {{"dresser", Relation::On, "table"}};
    SymbolicPlanner p = planner("(Open \"the middle drawer\")");
    QCOMPARE(texts(ask(p, g).plan.complete), QStringList{"OPEN drawer_b"});
    SceneGraph missed = g;
    missed.nodes.erase(missed.nodes.begin() + 3);
    QCOMPARE(texts(ask(p, missed).plan.complete), QStringList{"OPEN drawer_b"});
}

void TestSymbolicPlanner::aBottomDrawerMissedIsLookedForBeforeGrounding() {
    // A dresser of three drawers standing on the table; the detector misses the bottom one on
    // the first frame. The lower of the two seen is not "the bottom drawer": the dresser's
    // front shows a drawer's height of nothing between it and the table. The planner looks
    // (explores) before it binds; the next frame shows the third drawer, the one meant.
    auto at = [](std::string id, double z) {
        SceneNode n = node(std::move(id), "drawer", PartState::Closed);
        n.position = Position3{0.55, -0.2, z};
        n.attributes["part_of"] = "dresser";
        n.size = sizeFromText("0.02 0.24 0.08");
        return n;
    };
    SceneGraph g;
    g.nodes = {node("table", "table"), node("dresser", "dresser"), at("drawer_a", 0.26),
               at("drawer_b", 0.16), node("cup", "cup")};
    g.nodes[0].position = Position3{0.55, 0.0, -0.005};
    g.nodes[0].size = sizeFromText("0.7 1.2 0.01");
    g.nodes[1].position = Position3{0.7, -0.2, 0.22};
    g.nodes[1].size = sizeFromText("0.28 0.25 0.2"); // what shows of it: not its foot
    g.nodes[4].position = Position3{0.35, 0.2, 0.03};
    g.edges = {{"dresser", Relation::On, "table"}, {"cup", Relation::On, "table"}};
    SymbolicPlanner p = planner("(In cup \"the bottom drawer\")");
    const PlannerOutput first = ask(p, g);
    QVERIFY2(!texts(first.plan.complete).contains("PLACE cup in drawer_b"),
             qPrintable(texts(first.plan.complete).join("; ")));
    SceneGraph all = g;
    all.nodes.push_back(at("drawer_c", 0.06));
    const PlannerOutput second = ask(p, all);
    QVERIFY2(texts(second.plan.complete).contains("PLACE cup in drawer_c"),
             qPrintable(texts(second.plan.complete).join("; ") + " | " +
                        QString::fromStdString(second.plan.reasoning)));
}

void TestSymbolicPlanner::twoPlacesNamingOneObjectWaitForTheOther() {
    // "The banana on the left plate and the apple on the right plate", and the detector finds
    // one plate: both descriptions name it, so the other is missed. Nothing goes onto the
    // plate before the next frame shows both.
    auto at = [](std::string id, std::string category, double x, double y) {
        return nodeAt(std::move(id), std::move(category), x, y, 0.02);
    };
    SceneGraph g;
    g.nodes = {node("table", "table"), at("plate", "plate", 0.54, 0.22),
               at("banana", "banana", 0.32, 0.05), at("apple", "apple", 0.3, -0.3)};
    g.edges = {{"plate", Relation::On, "table"},
               {"banana", Relation::On, "table"},
               {"apple", Relation::On, "table"}};
    SymbolicPlanner p =
        planner("(And (On banana \"the left plate\") (On apple \"the right plate\"))");
    const PlannerOutput first = ask(p, g);
    QVERIFY2(!texts(first.plan.complete).join(";").contains("on plate"),
             qPrintable(texts(first.plan.complete).join("; ")));
    SceneGraph both = g;
    both.nodes.push_back(at("plate_2", "plate", 0.54, -0.12));
    both.edges.push_back({"plate_2", Relation::On, "table"});
    const QString plan = texts(ask(p, both).plan.complete).join("; ");
    QVERIFY2(plan.contains("PLACE banana on plate;") && plan.contains("PLACE apple on plate_2"),
             qPrintable(plan));
}

void TestSymbolicPlanner::whatStandsBeforeACoverIsMovedBeforeItIsLifted() {
    // The apple is not seen; a towel lies on the table, a sponge in front of it. Lifting the
    // towel to look under it is a GRASP like any other: the arm reaches from the front, so the
    // sponge goes aside first (the plan verifier refused the plan that lifted the towel at once,
    // and the run ended there).
    SceneGraph g;
    g.nodes = {node("table", "table"), node("towel", "towel"), node("sponge", "sponge"),
               node("carton", "carton", PartState::Open)};
    g.edges = {{"towel", Relation::On, "table"},
               {"sponge", Relation::On, "table"},
               {"carton", Relation::On, "table"},
               {"sponge", Relation::Front, "towel"}};
    SymbolicPlanner p = planner("(In apple carton)");
    const PlannerOutput out = ask(p, g);
    const QStringList explore = texts(out.plan.explore);
    QVERIFY2(explore.indexOf("GRASP sponge") >= 0 &&
                 explore.indexOf("GRASP sponge") < explore.indexOf("GRASP towel"),
             qPrintable(explore.join("; ")));
    QVERIFY(verifyPlan(p.believedGraph(), "", out.plan).empty());
}

void TestSymbolicPlanner::aGoalByPlaceThatHoldsIsCheckedWhereATwinMayHide() {
    // "The front bowl" was grounded on the two bowls seen and put on the plate. Then a drawer
    // turns up that no frame showed before (a sliver under an open drawer seen whole at last):
    // the bowl meant may be in it, so the goal is not yet a success; but it is no dead end
    // either: the drawer is opened and looked into (the run ended "impossible: no step brings
    // the goal closer" with the goal met in the true state).
    auto at = [](std::string id, std::string category, double x, double y) {
        return nodeAt(std::move(id), std::move(category), x, y, 0.03);
    };
    SceneGraph g;
    g.nodes = {node("table", "table"), at("plate", "plate", 0.5, 0.2),
               at("bowl_a", "bowl", 0.3, 0.0), at("bowl_b", "bowl", 0.5, -0.1)};
    g.edges = {{"plate", Relation::On, "table"},
               {"bowl_a", Relation::On, "table"},
               {"bowl_b", Relation::On, "table"}};
    SymbolicPlanner p = planner("(On \"the front bowl\" plate)");
    QCOMPARE(texts(ask(p, g).plan.complete),
             (QStringList{"GRASP bowl_a", "PLACE bowl_a on plate"}));
    SceneGraph after = g;
    after.nodes[2].position = Position3{0.5, 0.2, 0.06};
    after.edges[1] = {"bowl_a", Relation::On, "plate"};
    after.nodes.push_back(node("dresser", "dresser"));
    after.nodes.push_back(node("drawer", "drawer", PartState::Closed));
    after.nodes.back().attributes["part_of"] = "dresser";
    after.edges.push_back({"dresser", Relation::On, "table"});
    Feedback yes;
    yes.verdict = Verdict::Yes;
    yes.primitiveSucceeded = true;
    const PlannerOutput out =
        ask(p, after, {}, yes,
            Action::place(ObjectRef::node("bowl_a"), PlaceRelation::On, ObjectRef::node("plate")));
    QVERIFY2(!out.impossible, out.impossibleReason.c_str());
    QVERIFY2(texts(out.plan.explore).contains("OPEN drawer"),
             qPrintable(texts(out.plan.explore).join("; ") + " | " +
                        QString::fromStdString(out.plan.reasoning)));
}

void TestSymbolicPlanner::aDoubtIsLookedForUnderAnyLabel() {
    // The milk in the cabinet labelled "cereal box" once (a detector's confusion) and missed by
    // every view since: "everything that needs refrigeration is in the fridge" holds as seen,
    // but not if that once-seen object was the milk it looked like to no one. The cabinet is
    // looked into again, whatever the label was; a goal no object inside could undo is not.
    const KnowledgeBase& kb = KnowledgeBase::builtIn();
    SceneGraph g = closedCabinetAndFridge();
    Doubt d = doubtInTheCabinet("cereal_box_brown", "cereal_box");
    const FormalGoal cold = everythingColdInTheFridge();
    QCOMPARE(lookAgainInto({d}, cold, g, "", kb), std::vector<std::string>{"cabinet"});
    d.node.category = "milk";
    QCOMPARE(lookAgainInto({d}, cold, g, "", kb), std::vector<std::string>{"cabinet"});
    // Open, the cabinet shows what is there: nothing to look into again.
    g.node("cabinet")->state = PartState::Open;
    QVERIFY(lookAgainInto({d}, cold, g, "", kb).empty());
    g.node("cabinet")->state = PartState::Closed;
    // A goal about one named object that holds: no object in the cabinet can undo it.
    g.nodes.push_back(node("apple", "apple"));
    g.edges.push_back({"apple", Relation::Inside, "fridge"});
    QVERIFY(lookAgainInto({d}, FormalGoal::parse("(In apple fridge)", &kb), g, "", kb).empty());
}

void TestSymbolicPlanner::anObjectLostOnTheWayKeepsAGoalOverItsKindOpen() {
    // The milk slipped from the gripper on its way to the fridge and no view has shown it
    // since: "everything that needs refrigeration is in the fridge" holds as seen, not with
    // the milk lying somewhere. A goal about another object does not wait for it, and the milk
    // seen again (in the graph) is no longer lost.
    const KnowledgeBase& kb = KnowledgeBase::builtIn();
    SceneGraph g = closedCabinetAndFridge();
    Doubt d;
    d.node = node("milk", "milk");
    d.lost = true;
    const FormalGoal cold = everythingColdInTheFridge();
    QCOMPARE(lostThatDecides({d}, cold, g, "", kb), std::optional<std::string>("milk"));
    d.node.category = "apple"; // an apple lying anywhere undoes nothing of it
    QVERIFY(!lostThatDecides({d}, cold, g, "", kb));
    d.node.category = "milk";
    g.nodes.push_back(node("milk", "milk"));
    g.edges.push_back({"milk", Relation::Inside, "fridge"});
    QVERIFY(!lostThatDecides({d}, cold, g, "", kb));
}

void TestSymbolicPlanner::anUnnamedDoubtIsLookedAtTwiceThenLeftToTheOperator() {
    // The milk the detector never named, shown only by the depth inside the cabinet: the
    // cabinet is opened again to look, and after two more views that still show it unnamed the
    // goal is neither claimed nor looked at again: the operator must say what it is.
    const KnowledgeBase& kb = KnowledgeBase::builtIn();
    SceneGraph g = closedCabinetAndFridge();
    Doubt d = doubtInTheCabinet("unnamed_in_cabinet_4_1", "unknown");
    d.unnamed = true;
    const FormalGoal cold = everythingColdInTheFridge();
    QCOMPARE(lookAgainInto({d}, cold, g, "", kb), std::vector<std::string>{"cabinet"});
    QVERIFY(!unnamedThatDecides({d}, cold, g, "", kb));
    d.looks = kUnnamedLooks;
    QVERIFY(lookAgainInto({d}, cold, g, "", kb).empty());
    QCOMPARE(unnamedThatDecides({d}, cold, g, "", kb), std::optional<std::string>("cabinet"));
    // Open or closed: the views have told all they can.
    g.node("cabinet")->state = PartState::Open;
    QCOMPARE(unnamedThatDecides({d}, cold, g, "", kb), std::optional<std::string>("cabinet"));
    // A goal nothing in the cabinet could undo does not wait for it.
    g.nodes.push_back(node("apple", "apple"));
    g.edges.push_back({"apple", Relation::Inside, "fridge"});
    QVERIFY(!unnamedThatDecides({d}, FormalGoal::parse("(In apple fridge)", &kb), g, "", kb));
}

void TestSymbolicPlanner::aNamedCategoryIsTheOneObjectOfItUnderAnotherId() {
    // The goal names "plate"; perception, which saw a phantom second plate when it first named
    // them, calls the one plate "plate_white". That is the plate meant (the run ended at once:
    // "the goal names plate, which is nowhere to be seen").
    SceneGraph g;
    g.nodes = {node("table", "table"), node("plate_white", "plate"),
               node("handover_zone", "handover_zone")};
    g.edges = {{"plate_white", Relation::On, "table"}, {"handover_zone", Relation::On, "table"}};
    SymbolicPlanner p = planner("(On plate handover_zone)");
    const PlannerOutput out = ask(p, g);
    QVERIFY2(!out.impossible, out.impossibleReason.c_str());
    QCOMPARE(texts(out.plan.complete),
             (QStringList{"GRASP plate_white", "PLACE plate_white on handover_zone"}));
    // Two plates: which one is not for the planner to guess.
    SceneGraph two = g;
    two.nodes.push_back(node("plate_beige", "plate"));
    SymbolicPlanner q = planner("(On plate handover_zone)");
    QVERIFY(!texts(ask(q, two).plan.complete).join(";").contains("PLACE plate_"));
}

void TestSymbolicPlanner::aTwinFoundLaterTakesTheDescriptionOver() {
    // "The left plate": the detector misses the leftmost of three plates at first, so the
    // banana goes onto the left one of the two seen. The next frames show the third plate
    // where it stood all along: the description meant it. The goal bound to the first
    // grounding holds now, but that is no success: the banana is moved onto the plate meant.
    auto plate = [](std::string id, double y) {
        SceneNode n = node(std::move(id), "plate");
        n.position = Position3{0.5, y, 0.01};
        return n;
    };
    SceneGraph g;
    g.nodes = {node("table", "table"), plate("plate_b", 0.1), plate("plate_c", -0.15),
               node("banana", "banana")};
    g.nodes[3].position = Position3{0.35, 0.0, 0.02};
    g.edges = {{"plate_b", Relation::On, "table"},
               {"plate_c", Relation::On, "table"},
               {"banana", Relation::On, "table"}};
    SymbolicPlanner p = planner("(On banana \"the left plate\")");
    QCOMPARE(texts(ask(p, g).plan.complete),
             (QStringList{"GRASP banana", "PLACE banana on plate_b"}));

    SceneGraph after = g;
    after.nodes.push_back(plate("plate_a", 0.35));
    after.nodes[3].position = Position3{0.5, 0.1, 0.03};
    after.edges = {{"plate_a", Relation::On, "table"},
                   {"plate_b", Relation::On, "table"},
                   {"plate_c", Relation::On, "table"},
                   {"banana", Relation::On, "plate_b"}};
    const Action placed =
        Action::place(ObjectRef::node("banana"), PlaceRelation::On, ObjectRef::node("plate_b"));
    Feedback yes;
    yes.verdict = Verdict::Yes;
    yes.primitiveSucceeded = true;
    const PlannerOutput out = ask(p, after, {}, yes, placed);
    QVERIFY2(!out.plan.complete || !out.plan.complete->steps.empty(), out.plan.reasoning.c_str());
    QCOMPARE(texts(out.plan.complete), (QStringList{"GRASP banana", "PLACE banana on plate_a"}));
    QVERIFY2(out.plan.reasoning.find("plate_a, not plate_b") != std::string::npos,
             out.plan.reasoning.c_str());
}

void TestSymbolicPlanner::conjunctionsInAnyOrder() {
    // The PLACE opens the drawer the goal wants closed: whatever order the goal is written in,
    // the plan moves the banana first and closes the drawer last.
    SceneGraph g = drawers();
    g.edges.erase(g.edges.begin() + 2); // the cup is out of the way
    const QStringList expected{"OPEN drawer_blue", "GRASP banana", "PLACE banana in drawer_blue",
                               "CLOSE drawer_blue"};
    for (const char* goal :
         {"(And (Closed drawer_blue) (In banana drawer_blue))",
          "(And (In banana drawer_blue) (Closed drawer_blue))",
          "(And (Closed drawer_blue) (Closed drawer_red) (In banana drawer_blue))"}) {
        SymbolicPlanner p = planner(goal);
        QCOMPARE(texts(ask(p, g).plan.complete), expected);
    }
    // After the OPEN, the next plan does not close the drawer it is about to fill.
    SceneGraph open = g;
    open.node("drawer_blue")->state = PartState::Open;
    SymbolicPlanner p = planner("(And (Closed drawer_blue) (In banana drawer_blue))");
    ask(p, g);
    const auto next = ask(p, open, "", Feedback::yes(false, "drawer_blue is open"),
                          parseAction("OPEN drawer_blue"));
    QCOMPARE(texts(next.plan.complete),
             (QStringList{"GRASP banana", "PLACE banana in drawer_blue", "CLOSE drawer_blue"}));
    // A part wanted open stays open, put before or after the move.
    for (const char* goal : {"(And (Open drawer_blue) (In banana drawer_blue))",
                             "(And (In banana drawer_blue) (Open drawer_blue))"}) {
        SymbolicPlanner q = planner(goal);
        QCOMPARE(texts(ask(q, g).plan.complete), expected.mid(0, 3));
    }
}

void TestSymbolicPlanner::givesUpOnACycle() {
    // A goal no state meets: each plan undoes the last step. The planner notices that it keeps
    // taking the same step from the same state and stops, long before any step limit.
    SymbolicPlanner p = planner("(And (Open drawer_red) (Closed drawer_red))");
    SceneGraph closed = drawers();
    SceneGraph open = closed;
    open.node("drawer_red")->state = PartState::Open;
    PlannerOutput out = ask(p, closed);
    int calls = 1;
    while (!out.impossible && calls < 40) {
        const Action step = *out.plan.nextStep();
        const bool opens = step.primitive == Primitive::Open;
        out = ask(p, opens ? open : closed, "", Feedback::yes(false, "done"), step);
        ++calls;
    }
    QVERIFY2(out.gaveUp, out.impossibleReason.c_str());
    QVERIFY2(out.impossibleReason.find("cycle") != std::string::npos, out.impossibleReason.c_str());
    QVERIFY2(calls <= 2 * (kCycleLimit + 1), qPrintable(QString::number(calls)));
}

void TestSymbolicPlanner::remembersWhatItCannotSee() {
    // A camera at the origin looking along +z (the base frame): the bowl seen 1 m away, then
    // not seen. Behind something nearer (a drawer slid over it) it is still there; with the
    // place in plain view and empty, it has gone.
    SceneGraph g;
    g.nodes = {node("table", "table"), node("bowl", "bowl"), node("plate", "plate")};
    g.nodes[1].position = Position3{0.0, 0.0, 1.0};
    g.edges = {{"bowl", Relation::On, "table"}, {"plate", Relation::On, "table"}};
    Frame frame;
    frame.intrinsics = {640, 480, 600, 600, 320, 240};
    frame.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(1.02f));
    SceneGraph without = g;
    without.nodes.erase(without.nodes.begin() + 1);
    without.edges.erase(without.edges.begin());
    auto look = [&](SymbolicPlanner& p, const SceneGraph& graph, float depth) {
        frame.depth.setTo(cv::Scalar(depth));
        PlannerInput in{graph, "the scene goal", "", {}, {}, {}, frame, {}};
        return p.plan(in);
    };
    SymbolicPlanner hidden = planner("(On bowl plate)");
    look(hidden, g, 1.02f);
    const auto out = look(hidden, without, 0.6f); // something 40 cm nearer hides the place
    QVERIFY(hidden.believedGraph().contains("bowl"));
    QVERIFY(hidden.believedGraph().hasRelation("bowl", Relation::On, "table"));
    QCOMPARE(texts(out.plan.complete).mid(0, 2),
             (QStringList{"GRASP bowl", "PLACE bowl on plate"}));

    SymbolicPlanner gone = planner("(On bowl plate)");
    look(gone, g, 1.02f);
    const auto after = look(gone, without, 1.04f); // the table where the bowl stood, bare
    QVERIFY(!gone.believedGraph().contains("bowl"));
    QVERIFY(after.impossible);
}

void TestSymbolicPlanner::explorationNeeded() {
    SymbolicPlanner p = planner(kFruitDrawer);
    const auto out = ask(p, drawers());
    QVERIFY(!out.impossible);
    QCOMPARE(texts(out.plan.explore), (QStringList{"GRASP cup", "PLACE cup on table",
                                                   "OPEN drawer_blue", "OPEN drawer_red"}));
    QVERIFY(out.plan.complete.has_value());
    QVERIFY(out.plan.complete->hasPlaceholder());
    QVERIFY(texts(out.plan.complete).contains("PLACE banana in <the drawer the goal asks for>"));
    QVERIFY(texts(out.plan.complete).contains("CLOSE drawer_blue"));
    QVERIFY(
        QString::fromStdString(out.plan.reasoning).contains("unexplored: drawer_blue, drawer_red"));
    QVERIFY(verifyPlan(p.believedGraph(), "", out.plan).empty());
}

void TestSymbolicPlanner::placeholderResolvedByExploration() {
    SymbolicPlanner p = planner(kFruitDrawer);
    ask(p, drawers());
    SceneGraph g = drawers();
    g.node("drawer_blue")->state = PartState::Open;
    g.node("drawer_red")->state = PartState::Open;
    g.nodes.push_back(node("apple", "apple"));
    g.nodes.push_back(node("marker", "marker"));
    g.edges = {{"cup", Relation::On, "table"},
               {"banana", Relation::On, "table"},
               {"apple", Relation::Inside, "drawer_blue"},
               {"marker", Relation::Inside, "drawer_red"}};
    const auto out = ask(p, g);
    QVERIFY(!out.plan.explore);
    QCOMPARE(texts(out.plan.complete).mid(0, 2),
             (QStringList{"GRASP banana", "PLACE banana in drawer_blue"}));
    QVERIFY(!out.plan.complete->hasPlaceholder());
}

void TestSymbolicPlanner::explorationNotNeeded() {
    SceneGraph g;
    g.nodes = {node("table", "table"), node("handover_zone", "handover_zone"),
               node("plate", "plate"), node("eggplant", "eggplant"), node("bread", "bread")};
    g.edges = {{"handover_zone", Relation::On, "table"},
               {"plate", Relation::On, "handover_zone"},
               {"eggplant", Relation::On, "plate"},
               {"bread", Relation::On, "table"}};
    SymbolicPlanner p = planner(kOnlyBread);
    const auto out = ask(p, g);
    QVERIFY(!out.plan.explore);
    QCOMPARE(texts(out.plan.complete), (QStringList{"GRASP eggplant", "PLACE eggplant on table",
                                                    "GRASP bread", "PLACE bread on plate"}));
}

void TestSymbolicPlanner::obstacleClearedFirst() {
    SceneGraph g = drawers();
    g.node("drawer_red")->state = PartState::Open; // red explored: only the blue one is left
    SymbolicPlanner p = planner("(Open drawer_blue)");
    const auto out = ask(p, g);
    QCOMPARE(texts(out.plan.complete).mid(0, 3),
             (QStringList{"GRASP cup", "PLACE cup on table", "OPEN drawer_blue"}));
}

void TestSymbolicPlanner::theDoorOfItsOwnContainerIsNotShutToClearTheWay() {
    // The forearm met the fridge's open door reaching in for the eggs (the loop marks the
    // eggs "blocked_by" fridge): shutting the fridge would shut the eggs in, and the plan
    // would then break the verifier's rule; the eggs are taken as they are.
    SceneGraph g;
    g.nodes = {node("table", "table"), node("fridge", "fridge", PartState::Open),
               node("eggs", "eggs"), node("frying_pan", "frying_pan")};
    g.edges = {{"eggs", Relation::Inside, "fridge"}, {"frying_pan", Relation::On, "table"}};
    g.node("eggs")->attributes["blocked_by"] = "fridge";
    SymbolicPlanner p = planner("(In eggs frying_pan)");
    const PlannerOutput out = ask(p, g);
    const QStringList steps = texts(out.plan.explore) + texts(out.plan.complete);
    QVERIFY2(!steps.isEmpty() && steps.front() == "GRASP eggs", qPrintable(steps.join("; ")));
    QVERIFY(verifyPlan(p.believedGraph(), "", out.plan).empty());
}

void TestSymbolicPlanner::whatLiesInADrawerIsNotInFrontOfIt() {
    // The fork was seen in the blue drawer while it was pulled out, in front of the dresser's
    // body: the remembered graph has it inside the drawer and in front of it. Shut, the drawer
    // holds it; nothing needs moving before it is opened (the plan took the fork out of the
    // closed drawer first, which the verifier refused: a planner_error).
    SceneGraph g = drawers();
    g.nodes.push_back(node("fork", "fork"));
    g.edges.push_back({"fork", Relation::Inside, "drawer_blue"});
    g.edges.push_back({"fork", Relation::Front, "drawer_blue"});
    std::erase_if(g.edges, [](const SceneEdge& e) { return e.from == "cup"; });
    g.edges.push_back({"cup", Relation::On, "table"});
    SymbolicPlanner p = planner("(Open drawer_blue)");
    const PlannerOutput out = ask(p, g);
    const QStringList steps = texts(out.plan.explore) + texts(out.plan.complete);
    QVERIFY2(!steps.isEmpty() && steps.front() == "OPEN drawer_blue", qPrintable(steps.join("; ")));
    for (const auto& f : verifyPlan(p.believedGraph(), "", out.plan)) {
        QVERIFY2(f.rule != VerifierRule::Obstacle, f.message.c_str());
    }
}

void TestSymbolicPlanner::retryAfterInjectedFailure() {
    SceneGraph g = drawers();
    SymbolicPlanner p = planner("(On banana drawer_red)");
    p.plan({g, "the scene goal", "", {}, {}, {}, {}, {}});
    // The GRASP failed: the banana is where it was; the planner grasps it again.
    const auto out =
        ask(p, g, "", Feedback::no(ReasonCategory::PrimitiveFailed, "banana is still on table"),
            parseAction("GRASP banana"));
    QVERIFY(!out.impossible);
    const auto steps = texts(out.plan.explore ? out.plan.explore : out.plan.complete);
    QVERIFY2(steps.contains("GRASP banana") || texts(out.plan.complete).contains("GRASP banana"),
             qPrintable(steps.join("; ")));
}

void TestSymbolicPlanner::impossibleWhenTheObjectIsNowhere() {
    SceneGraph g;
    g.nodes = {node("table", "table"),
               node("handover_zone", "handover_zone"),
               node("cabinet", "cabinet", PartState::Open),
               node("fridge", "fridge", PartState::Open),
               node("sprite_can", "sprite_can"),
               node("cookies", "cookies")};
    g.edges = {{"sprite_can", Relation::On, "table"}, {"cookies", Relation::Inside, "cabinet"}};
    SymbolicPlanner p = planner(kPepsi);
    const auto out = ask(p, g);
    QVERIFY(out.impossible);
    QVERIFY2(
        QString::fromStdString(out.impossibleReason).contains("every container has been opened"),
        out.impossibleReason.c_str());
    // While the fridge is still closed, the Pepsi may be in it: explore instead.
    g.node("fridge")->state = PartState::Closed;
    SymbolicPlanner fresh = planner(kPepsi);
    const auto explore = ask(fresh, g);
    QVERIFY(!explore.impossible);
    QCOMPARE(texts(explore.plan.explore), QStringList{"OPEN fridge"});
}

void TestSymbolicPlanner::goalAlreadyTrue() {
    SceneGraph g = drawers();
    SymbolicPlanner p = planner("(On banana table)");
    const auto out = ask(p, g);
    QVERIFY(out.plan.isDone());
    QVERIFY(!out.impossible);
}

void TestSymbolicPlanner::closesWhatItOpened() {
    SceneGraph g = drawers();
    SymbolicPlanner p = planner("(On banana table)");
    g.node("drawer_red")->state = PartState::Open;
    // The planner opened drawer_red at the last step; the goal holds: it closes it, then stops.
    auto out = ask(p, g, "", Feedback::yes(true), parseAction("OPEN drawer_red"));
    QCOMPARE(texts(out.plan.complete), QStringList{"CLOSE drawer_red"});
    g.node("drawer_red")->state = PartState::Closed;
    out = ask(p, g, "", Feedback::yes(true), parseAction("CLOSE drawer_red"));
    QVERIFY(out.plan.isDone());
}

void TestSymbolicPlanner::liftsCoversToFindNamedObjects() {
    SceneGraph g;
    g.nodes = {node("table", "table"), node("carton", "carton"), node("towel", "towel"),
               node("apple", "apple")};
    g.nodes[2].size = sizeFromText("0.11 0.10 0.09"); // draped: it covers something
    g.edges = {{"towel", Relation::On, "table"}, {"apple", Relation::On, "table"}};
    SymbolicPlanner p = planner("(And (In apple carton) (In toy_duck carton))");
    const auto out = ask(p, g);
    QCOMPARE(texts(out.plan.explore), (QStringList{"GRASP towel", "PLACE towel on table"}));
    QVERIFY(texts(out.plan.complete).contains("PLACE <toy_duck, once found> in carton"));
    QVERIFY(QString::fromStdString(out.plan.reasoning).contains("toy_duck is not seen"));
}

void TestSymbolicPlanner::remembersWhatClosedContainersHold() {
    SymbolicPlanner p = planner("(In apple fridge)");
    SceneGraph g;
    g.nodes = {node("table", "table"), node("cabinet", "cabinet", PartState::Open),
               node("fridge", "fridge", PartState::Open), node("apple", "apple")};
    g.edges = {{"apple", Relation::Inside, "cabinet"}};
    ask(p, g);
    // The cabinet is closed again and the apple out of sight: the planner still knows.
    g.node("cabinet")->state = PartState::Closed;
    g.nodes.pop_back();
    g.edges.clear();
    const auto out = ask(p, g);
    QVERIFY(!out.impossible);
    QCOMPARE(texts(out.plan.complete).mid(0, 3),
             (QStringList{"OPEN cabinet", "GRASP apple", "PLACE apple in fridge"}));
    QVERIFY(p.believedGraph().contains("apple"));
}

void TestSymbolicPlanner::givesUpOnAStepThatKeepsFailing() {
    SymbolicPlannerOptions options;
    options.maxRepeatedFailures = 3;
    SymbolicPlanner p = planner("(On banana drawer_red)", options);
    const SceneGraph g = drawers();
    PlannerOutput out;
    for (int i = 0; i < 3; ++i) {
        out = ask(p, g, "", Feedback::no(ReasonCategory::PrimitiveFailed, "still on the table"),
                  parseAction("GRASP banana"));
    }
    QVERIFY(out.impossible);
    QVERIFY(out.gaveUp); // not a verdict on the goal
    QVERIFY2(QString::fromStdString(out.impossibleReason).contains("GRASP banana failed 3 times"),
             out.impossibleReason.c_str());
    // 0: it never gives up.
    options.maxRepeatedFailures = 0;
    SymbolicPlanner patient = planner("(On banana drawer_red)", options);
    for (int i = 0; i < 40; ++i) {
        out =
            ask(patient, g, "", Feedback::no(ReasonCategory::PrimitiveFailed, "still on the table"),
                parseAction("GRASP banana"));
    }
    QVERIFY(!out.impossible && !out.gaveUp);
}

void TestSymbolicPlanner::englishGoalItCannotMap() {
    SymbolicPlanner p = planner(kFruitDrawer);
    try {
        p.plan({drawers(), "tidy up the kitchen", "", {}, {}, {}, {}, {}});
        QFAIL("an English goal was accepted");
    } catch (const std::invalid_argument& e) {
        const QString m = QString::fromUtf8(e.what());
        QVERIFY2(m.contains("formal goals") && m.contains("(In banana drawer_blue)") &&
                     m.contains("VLM planner") && m.contains("\"the scene goal\""),
                 e.what());
    }
    // The scene's own goal text maps, in any case and with a full stop.
    QVERIFY(!p.plan({drawers(), "The Scene Goal.", "", {}, {}, {}, {}, {}}).impossible);
    // A formal goal is read directly; a broken one says where.
    try {
        p.plan({drawers(), "(In banana", "", {}, {}, {}, {}, {}});
        QFAIL("a broken formal goal was accepted");
    } catch (const std::invalid_argument& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains("at character"), e.what());
    }
}

void TestSymbolicPlanner::everyPlanPassesTheVerifier() {
    // (A goal that wants something open is left out: the left_open rule is advice about the
    // plan's end, and the loop does not hold a step back for it.)
    for (const char* goal : {kFruitDrawer, kOnlyBread, kPepsi,
                             "(Forall (?f fruit) (In ?f drawer_red))", "(Holding cup)"}) {
        SymbolicPlanner p = planner(goal);
        for (const std::string held : {"", "banana"}) {
            const auto out = p.plan({drawers(), "the scene goal", held, {}, {}, {}, {}, {}});
            const auto findings = verifyPlan(p.believedGraph(), held, out.plan);
            QVERIFY2(findings.empty(),
                     (std::string(goal) + " holding '" + held + "': " + describeFindings(findings))
                         .c_str());
        }
    }
}

void TestSymbolicPlanner::aDrawerStuckPartWayIsNotYetLookedInto() {
    // The marker the goal names is not seen; the blue drawer was opened and stuck 6 cm out,
    // the red one is open the whole way. What lies in the blue drawer's back is not in view:
    // not "every container has been opened" but an explore stage that pulls it further. Seen
    // the whole way out (and the marker still not in it) it is explored, and the goal is
    // impossible.
    SceneGraph g = drawers();
    g.node("drawer_blue")->state = PartState::Open;
    g.node("drawer_blue")->attributes["opening"] = "0.06";
    g.node("drawer_red")->state = PartState::Open;
    g.node("drawer_red")->attributes["opening"] = "0.19";
    std::erase_if(g.edges, [](const SceneEdge& e) { return e.relation == Relation::Front; });
    SymbolicPlanner p = planner("(In marker drawer_red)");
    const PlannerOutput out = ask(p, g);
    QVERIFY2(!out.impossible, out.impossibleReason.c_str());
    QCOMPARE(texts(out.plan.explore), QStringList{"OPEN drawer_blue"});
    QVERIFY(verifyPlan(p.believedGraph(), "", out.plan).empty());
    g.node("drawer_blue")->attributes["opening"] = "0.19";
    Feedback yes;
    yes.verdict = Verdict::Yes;
    yes.primitiveSucceeded = true;
    const PlannerOutput after = ask(p, g, {}, yes, parseAction("OPEN drawer_blue"));
    QVERIFY(after.impossible);
    QVERIFY2(QString::fromStdString(after.impossibleReason).contains("nowhere to be seen"),
             after.impossibleReason.c_str());
}

void TestSymbolicPlanner::aDrawerStuckPartWayDoesNotHoldAnOpenGoal() {
    // "Leave the red drawer open": the drawer stuck 7 cm out is not open (the simulator's true
    // state holds it neither open nor closed), so the plan pulls it again rather than claim the
    // goal; the whole way out, the goal holds (a false success in the lab sweep, seed 8).
    SceneGraph g = drawers();
    g.node("drawer_red")->state = PartState::Open;
    g.node("drawer_red")->attributes["opening"] = "0.07";
    SymbolicPlanner p = planner("(Open drawer_red)");
    const PlannerOutput out = ask(p, g);
    QVERIFY2(!out.plan.isDone(), out.plan.reasoning.c_str());
    const QStringList steps = texts(out.plan.explore) + texts(out.plan.complete);
    QVERIFY2(steps.contains("OPEN drawer_red"), qPrintable(steps.join("; ")));
    g.node("drawer_red")->attributes["opening"] = "0.19";
    const PlannerOutput after = ask(p, g, {}, Feedback::yes(true), parseAction("OPEN drawer_red"));
    QVERIFY(after.plan.isDone());
    QVERIFY(!after.impossible);
}

void TestSymbolicPlanner::aGraspThatFailsInADrawerPartWayOutPullsItFurther() {
    // The banana lies in the blue drawer, which stuck 9 cm out: seen so, it is reached for as it
    // is (perception under-measures a drawer beneath an open one). When the GRASP fails there,
    // the drawer is pulled the rest of the way first; pulled, the banana is taken even if the
    // drawer still looks part way out, and the drawer is not pulled again and again (the lab
    // sweep's seed 8 gave up after twelve GRASPs of the peach in a drawer stuck 7 cm out).
    SceneGraph g = drawers();
    g.node("drawer_blue")->state = PartState::Open;
    g.node("drawer_blue")->attributes["opening"] = "0.09";
    std::erase_if(g.edges, [](const SceneEdge& e) {
        return e.from == "banana" || e.relation == Relation::Front;
    });
    g.edges.push_back({"banana", Relation::Inside, "drawer_blue"});
    SymbolicPlanner p = planner("(On banana table)");
    auto first = [&](const PlannerOutput& out) {
        const QStringList steps = texts(out.plan.explore) + texts(out.plan.complete);
        return steps.isEmpty() ? QString() : steps.front();
    };
    QCOMPARE(first(ask(p, g)), QStringLiteral("GRASP banana"));
    const Action grasp = parseAction("GRASP banana");
    const Feedback missed = Feedback::no(ReasonCategory::PrimitiveFailed,
                                         "GRASP banana: banana is still on or in drawer_blue");
    QCOMPARE(first(ask(p, g, {}, missed, grasp)), QStringLiteral("OPEN drawer_blue"));
    g.node("drawer_blue")->attributes["opening"] = "0.12"; // out all the way, measured short
    QCOMPARE(first(ask(p, g, {}, Feedback::yes(false), parseAction("OPEN drawer_blue"))),
             QStringLiteral("GRASP banana"));
    // It slips from the fingers this time: tried again as it is, the drawer is pulled once more
    // at most.
    QCOMPARE(first(ask(p, g, {}, missed, grasp)), QStringLiteral("OPEN drawer_blue"));
    QCOMPARE(first(ask(p, g, {}, Feedback::yes(false), parseAction("OPEN drawer_blue"))),
             QStringLiteral("GRASP banana"));
    QCOMPARE(first(ask(p, g, {}, missed, grasp)), QStringLiteral("GRASP banana"));
}

void TestSymbolicPlanner::aDrawerOpenTooLittleIsOpenedFurther() {
    // The blue drawer stuck 6 cm out (perception's "opening"): the banana, 5 cm at its
    // narrowest, does not go through with the fingers beside it; the drawer is pulled again
    // first, the banana put down for it, and the plan passes the verifier. Pulled out 19 cm it
    // is as open as drawers come: the banana goes straight in.
    SceneGraph g = drawers();
    g.node("drawer_blue")->state = PartState::Open;
    g.node("drawer_blue")->attributes["opening"] = "0.06";
    g.node("banana")->size = sizeFromText("0.18 0.05 0.04");
    std::erase_if(g.edges, [](const SceneEdge& e) { return e.from == "cup"; });
    g.edges.push_back({"cup", Relation::On, "table"});
    QVERIFY(openPartWay(*g.node("drawer_blue")));
    QCOMPARE(*drawerOpening(*g.node("drawer_blue")), 0.06);
    SymbolicPlanner p = planner("(In banana drawer_blue)");
    const PlannerOutput out = ask(p, g, "banana");
    QStringList steps = texts(out.plan.explore) + texts(out.plan.complete);
    QVERIFY2(steps.indexOf("OPEN drawer_blue") >= 0 &&
                 steps.indexOf("OPEN drawer_blue") < steps.indexOf("PLACE banana in drawer_blue"),
             qPrintable(steps.join("; ")));
    QVERIFY(verifyPlan(p.believedGraph(), "banana", out.plan).empty());
    g.node("drawer_blue")->attributes["opening"] = "0.19";
    QVERIFY(!openPartWay(*g.node("drawer_blue")));
    SymbolicPlanner q = planner("(In banana drawer_blue)");
    steps = texts(ask(q, g, "banana").plan.complete);
    QCOMPARE(steps.indexOf("OPEN drawer_blue"), -1);
    QVERIFY(steps.contains("PLACE banana in drawer_blue"));
}

QTEST_GUILESS_MAIN(TestSymbolicPlanner)
#include "tst_symbolicplanner.moc"
