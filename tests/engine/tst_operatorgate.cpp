// The console's approval gate and the operator's graph corrections: what lets a step through,
// what holds it, and what a correction does to every graph after it.

#include "engine/corrections.h"
#include "engine/operatorgate.h"
#include "tests/testsupport.h"

#include <QTest>

#include <future>
#include <thread>

using namespace evlm;

namespace {

StepProposal proposal(int index, const char* step) {
    return {index, parseAction(step), StageKind::Complete, "sub-goal", {}, index, {}};
}

/// Runs decide() on another thread, as the loop does.
std::future<Decision> decideLater(OperatorGate& gate, const StepProposal& p,
                                  const std::atomic<bool>& stop) {
    return std::async(std::launch::async, [&gate, p, &stop] { return gate.decide(p, stop); });
}

/// Stops a decide() still waiting when a check fails: the future's destructor would wait on it.
struct StopOnExit {
    std::atomic<bool>& stop;
    ~StopOnExit() { stop = true; }
};

bool waits(std::future<Decision>& f, int ms = 60) {
    return f.wait_for(std::chrono::milliseconds(ms)) == std::future_status::timeout;
}

SceneGraph scene() {
    SceneGraph g;
    g.nodes = {{"table", "table", "", {}, {}, {}, {}, {}},
               {"tomato", "tomato", "yellow", {}, {}, {}, {}, Position3{0.4, 0.1, 0.02}},
               {"cup", "cup", "green", {}, {}, {}, {}, {}},
               {.id = "drawer", .category = "drawer", .color = "blue", .state = PartState::Closed}};
    g.edges = {{"tomato", Relation::On, "table"},
               {"cup", Relation::On, "table"},
               {"cup", Relation::Front, "drawer"}};
    return g;
}

} // namespace

class TestOperatorGate : public QObject {
    Q_OBJECT

private slots:
    void autonomousLetsStepsThrough();
    void everyStepWaitsForTheDecisionAboutThatProposal();
    void modeChangeDoesNotReleaseAShownProposal();
    void markedObjectsOnly();
    void pauseHoldsAndStepLetsOneThrough();
    void stopEndsTheWait();
    void aStepHeldByPauseNeedsApprovalOnceMarked();
    void stepCreditDoesNotOutliveAnApproval();
    void correctionsApplyToEveryGraph();
    void correctionsRoundTripAsJson();
};

void TestOperatorGate::autonomousLetsStepsThrough() {
    OperatorGate gate;
    std::atomic<bool> stop{false};
    const Decision d = gate.decide(proposal(1, "GRASP cup"), stop);
    QCOMPARE(d.kind, Decision::Kind::Approve);
    QVERIFY(d.automatic);
    QVERIFY(!gate.pending());
}

void TestOperatorGate::everyStepWaitsForTheDecisionAboutThatProposal() {
    OperatorGate gate;
    gate.setMode(ApprovalMode::EveryStep);
    std::atomic<bool> stop{false};
    std::atomic<int> shown = 0; // the observer runs on the deciding thread
    gate.setWaitObserver([&](const StepProposal&, bool approval) { shown += approval ? 1 : 0; });
    auto f = decideLater(gate, proposal(3, "GRASP cup"), stop);
    const StopOnExit guard{stop};
    QVERIFY(waits(f));
    QTRY_VERIFY(gate.pending().has_value());
    QCOMPARE(gate.pending()->index, 3);
    QTRY_COMPARE(shown.load(), 1); // told after the proposal is pending, outside the lock
    gate.stepOnce();               // Step is not an approval
    QVERIFY(waits(f));
    QVERIFY(!gate.submit(2, {Decision::Kind::Approve, {}, {}, false})); // a stale proposal
    QVERIFY(waits(f));
    QVERIFY(gate.submit(3, {Decision::Kind::Edit, parseAction("GRASP banana"), "banana", false}));
    const Decision d = f.get();
    QCOMPARE(d.kind, Decision::Kind::Edit);
    QVERIFY(!d.automatic);
    QCOMPARE(toText(d.action), std::string("GRASP banana"));
    QVERIFY(!gate.pending());
    QVERIFY(!gate.submit(3, {Decision::Kind::Approve, {}, {}, false})); // decided already
}

void TestOperatorGate::modeChangeDoesNotReleaseAShownProposal() {
    OperatorGate gate;
    gate.setMode(ApprovalMode::EveryStep);
    std::atomic<bool> stop{false};
    auto f = decideLater(gate, proposal(1, "OPEN drawer"), stop);
    QTRY_VERIFY(gate.pending().has_value());
    gate.setMode(ApprovalMode::Autonomous);
    QVERIFY(waits(f, 100));
    QVERIFY(gate.submit(1, {Decision::Kind::Skip, {}, {}, false}));
    QCOMPARE(f.get().kind, Decision::Kind::Skip);
    // From the next step on the new mode holds.
    QVERIFY(gate.decide(proposal(2, "GRASP cup"), stop).automatic);
}

void TestOperatorGate::markedObjectsOnly() {
    OperatorGate gate;
    gate.setMode(ApprovalMode::MarkedObjects);
    gate.setMarkedObjects({"drawer"});
    std::atomic<bool> stop{false};
    QVERIFY(gate.decide(proposal(1, "GRASP cup"), stop).automatic);
    auto f = decideLater(gate, proposal(2, "PLACE cup in drawer"), stop);
    QVERIFY(waits(f));
    QVERIFY(gate.submit(2, {Decision::Kind::Approve, {}, {}, false}));
    const Decision d = f.get();
    QVERIFY(!d.automatic);
    QCOMPARE(d.kind, Decision::Kind::Approve);
}

void TestOperatorGate::pauseHoldsAndStepLetsOneThrough() {
    OperatorGate gate;
    gate.setPaused(true);
    std::atomic<bool> stop{false};
    auto f = decideLater(gate, proposal(1, "GRASP cup"), stop);
    QVERIFY(waits(f));
    QVERIFY(!gate.pending()); // held by pause, not waiting for an approval
    QVERIFY(!gate.submit(1, {Decision::Kind::Approve, {}, {}, false}));
    gate.stepOnce();
    QVERIFY(f.get().automatic);
    auto g = decideLater(gate, proposal(2, "PLACE cup on table"), stop);
    QVERIFY(waits(g)); // one step only
    gate.setPaused(false);
    QVERIFY(g.get().automatic);
}

void TestOperatorGate::stopEndsTheWait() {
    OperatorGate gate;
    gate.setMode(ApprovalMode::EveryStep);
    std::atomic<bool> stop{false};
    auto f = decideLater(gate, proposal(1, "GRASP cup"), stop);
    QVERIFY(waits(f));
    const auto t0 = std::chrono::steady_clock::now();
    stop = true;
    QCOMPARE(f.get().kind, Decision::Kind::Stop);
    QVERIFY(std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(100));
    QVERIFY(!gate.pending());
}

// Paused, look, mark the risky object, resume: the held step now waits for approval.
void TestOperatorGate::aStepHeldByPauseNeedsApprovalOnceMarked() {
    OperatorGate gate;
    gate.setMode(ApprovalMode::MarkedObjects);
    gate.setPaused(true);
    std::atomic<bool> stop{false};
    std::atomic<int> approvals = 0; // the observer runs on the deciding thread
    gate.setWaitObserver([&](const StepProposal&, bool approval) { approvals += approval; });
    auto f = decideLater(gate, proposal(1, "GRASP cup"), stop);
    const StopOnExit guard{stop};
    QVERIFY(waits(f));
    QVERIFY(!gate.pending());
    gate.setMarkedObjects({"cup"});
    QTRY_VERIFY(gate.pending().has_value());
    QTRY_COMPARE(approvals.load(), 1);
    gate.setPaused(false);
    gate.stepOnce();
    QVERIFY(waits(f, 100));
    QVERIFY(gate.submit(1, {Decision::Kind::Approve, {}, {}, false}));
    QVERIFY(!f.get().automatic);
    // The same with a switch to approving every step.
    OperatorGate other;
    other.setPaused(true);
    auto g = decideLater(other, proposal(2, "OPEN drawer"), stop);
    QVERIFY(waits(g));
    other.setMode(ApprovalMode::EveryStep);
    other.setPaused(false);
    QVERIFY(waits(g, 100));
    QVERIFY(other.submit(2, {Decision::Kind::Skip, {}, {}, false}));
    QCOMPARE(g.get().kind, Decision::Kind::Skip);
}

// Step pressed while a marked step waits for approval gives no credit to the step after it.
void TestOperatorGate::stepCreditDoesNotOutliveAnApproval() {
    OperatorGate gate;
    gate.setMode(ApprovalMode::MarkedObjects);
    gate.setMarkedObjects({"drawer"});
    gate.setPaused(true);
    std::atomic<bool> stop{false};
    auto f = decideLater(gate, proposal(1, "OPEN drawer"), stop);
    QTRY_VERIFY(gate.pending().has_value());
    gate.stepOnce();
    QVERIFY(gate.submit(1, {Decision::Kind::Approve, {}, {}, false}));
    QVERIFY(!f.get().automatic);
    auto g = decideLater(gate, proposal(2, "GRASP cup"), stop);
    QVERIFY(waits(g, 100)); // still paused: held
    gate.stepOnce();
    QVERIFY(g.get().automatic);
}

void TestOperatorGate::correctionsApplyToEveryGraph() {
    SceneNode apple = *scene().node("tomato");
    apple.category = "apple";
    apple.color = "red";
    SceneNode spoon{.id = "spoon", .category = "spoon", .color = "silver"};
    const std::vector<GraphCorrection> list = {
        {GraphCorrection::Kind::SetNode, apple, {}},
        {GraphCorrection::Kind::AddNode, spoon, {}},
        {GraphCorrection::Kind::AddEdge, {}, {"spoon", Relation::On, "table"}},
        {GraphCorrection::Kind::RemoveEdge, {}, {"drawer", Relation::Behind, "cup"}},
        {GraphCorrection::Kind::RemoveNode, {"drawer", "", "", {}, {}, {}, {}, {}}, {}},
    };
    const SceneGraph g = applyCorrections(scene(), list);
    QVERIFY(g.problems().empty());
    QCOMPARE(g.node("tomato")->category, std::string("apple"));
    QCOMPARE(g.node("tomato")->color, std::string("red"));
    QVERIFY(g.node("tomato")->position.has_value()); // measured fields stay
    QVERIFY(g.hasRelation("spoon", Relation::On, "table"));
    QVERIFY(!g.contains("drawer"));
    QVERIFY(!g.hasRelation("cup", Relation::Front, "drawer"));
    QCOMPARE(toText(list[3]), std::string("remove relation drawer behind cup"));
    QCOMPARE(toText(list[0]), std::string("set tomato: category apple, colour red"));
    // A graph without the objects (out of view) is left as it is, and stays sound.
    SceneGraph small;
    small.nodes = {{.id = "table", .category = "table"}};
    const SceneGraph s = applyCorrections(small, list);
    QVERIFY(s.problems().empty());
    QVERIFY(s.contains("spoon") && s.hasRelation("spoon", Relation::On, "table"));

    CorrectionList shared;
    QCOMPARE(shared.get().first, 0);
    shared.set(list);
    QCOMPARE(shared.get().first, 1);
    QVERIFY(shared.get().second == list);
}

void TestOperatorGate::correctionsRoundTripAsJson() {
    const GraphCorrection c{GraphCorrection::Kind::AddEdge, {}, {"cup", Relation::Front, "drawer"}};
    const nlohmann::json j = c;
    QVERIFY(j.get<GraphCorrection>() == c);
    expectJsonError<GraphCorrection>(R"({"kind": "rename", "node": {"id": "a", "category": "b"}})",
                                     "kind", "unknown correction \"rename\"");
}

QTEST_GUILESS_MAIN(TestOperatorGate)
#include "tst_operatorgate.moc"
