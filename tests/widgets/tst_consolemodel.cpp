// The console's one model: arm states coalesced (the newest wins, about 30 a second), the
// operator's corrections through the undo stack applied to every perceived graph, marks, a
// run's life, and a recorded session shown as recorded.

#include "tests/testsupport.h"
#include "widgets/consolemodel.h"

#include <QSignalSpy>
#include <QTest>
#include <QUndoStack>

using namespace evlm;
using evlm::widgets::ConsoleModel;

namespace {

SceneGraph twoObjects() {
    SceneGraph g;
    g.nodes.push_back({.id = "cup", .category = "cup", .color = "red"});
    g.nodes.push_back({.id = "table", .category = "table", .color = "wood"});
    g.edges.push_back({"cup", Relation::On, "table"});
    return g;
}

} // namespace

class TestConsoleModel : public QObject {
    Q_OBJECT

private slots:
    void armStatesAreCoalescedNewestWins();
    void correctionsApplyToEveryGraphAndUndo();
    void aRunFromStartToFinish();
    void aRecordingIsShownAsRecorded();
};

void TestConsoleModel::armStatesAreCoalescedNewestWins() {
    ConsoleModel m;
    QSignalSpy spy(&m, &ConsoleModel::armStateChanged);
    for (int i = 1; i <= 1000; ++i) {
        ArmState s;
        s.joints[0] = i;
        m.setArmState(s, QStringLiteral("cup"));
    }
    QCOMPARE(spy.count(), 1); // the first at once, the rest wait for the timer
    QTRY_COMPARE(spy.count(), 2);
    QCOMPARE(m.armState().joints[0], 1000.0); // the newest, none dropped at the end
    QCOMPARE(m.heldObject(), QStringLiteral("cup"));
    QTest::qWait(100);
    QCOMPARE(spy.count(), 2); // nothing new: nothing more
}

void TestConsoleModel::correctionsApplyToEveryGraphAndUndo() {
    ConsoleModel m;
    QSignalSpy graphs(&m, &ConsoleModel::graphChanged);
    QSignalSpy corrections(&m, &ConsoleModel::correctionsChanged);
    m.setPerceived(twoObjects());
    QCOMPARE(graphs.count(), 1);
    QVERIFY(graphs.at(0).at(0).toBool()); // a new frame's graph
    SceneNode blue{.id = "cup", .category = "cup", .color = "blue"};
    m.correct({GraphCorrection::Kind::SetNode, blue, {}});
    QCOMPARE(m.graph().node("cup")->color, std::string("blue"));
    QVERIFY(!graphs.last().at(0).toBool()); // the same frame, corrected again
    QCOMPARE(corrections.count(), 1);
    m.setPerceived(twoObjects()); // the next frame: the correction holds
    QCOMPARE(m.graph().node("cup")->color, std::string("blue"));
    m.undoStack()->undo();
    QCOMPARE(m.graph().node("cup")->color, std::string("red"));
    QVERIFY(m.corrections().empty());
    m.undoStack()->redo();
    QCOMPARE(m.corrections().size(), std::size_t(1));
    QSignalSpy marks(&m, &ConsoleModel::markedObjectsChanged);
    m.toggleMark(QStringLiteral("cup"));
    QCOMPARE(m.markedObjects(), std::set<std::string>{"cup"});
    m.toggleMark(QStringLiteral("cup"));
    QVERIFY(m.markedObjects().empty());
    QCOMPARE(marks.count(), 2);
}

void TestConsoleModel::aRunFromStartToFinish() {
    ConsoleModel m;
    QCOMPARE(m.runState(), ConsoleModel::RunState::Idle);
    m.beginRun();
    QCOMPARE(m.runState(), ConsoleModel::RunState::Running);
    StepProposal p{1, parseAction("GRASP cup"), StageKind::Explore, "clear", {}, 1, {}};
    m.setProposal(p);
    m.setAwaitingApproval(p);
    QCOMPARE(m.approvalRequests(), 1);
    QVERIFY(m.awaiting());
    m.clearAwaiting();
    QVERIFY(!m.awaiting());
    StepRecord r{1, p.step, p.stage, p.subGoal, StepDecision::Approve, {}, std::nullopt, {}, {}};
    r.result.outcome = PrimitiveOutcome::Succeeded;
    m.addExecuted(r);
    StepRecord skipped = r;
    skipped.decision = StepDecision::Skip;
    m.addExecuted(skipped);
    QCOMPARE(m.history().size(), std::size_t(2));
    QCOMPARE(m.stepsRun(), 1);
    m.setVlmInFlight(QStringLiteral("planner"));
    QCOMPARE(m.vlmInFlight(), QStringLiteral("planner"));
    RunResult done;
    done.outcome = RunOutcome::Success;
    m.finish(done);
    QCOMPARE(m.runState(), ConsoleModel::RunState::Finished);
    QVERIFY(m.vlmInFlight().isEmpty());
    QCOMPARE(m.result()->outcome, RunOutcome::Success);
    m.beginRun(); // the next run starts with no plan and no steps
    QVERIFY(m.history().empty());
    QVERIFY(!m.plan());
    QVERIFY(!m.result());
}

void TestConsoleModel::aRecordingIsShownAsRecorded() {
    ConsoleModel m;
    SceneNode blue{.id = "cup", .category = "cup", .color = "blue"};
    m.correct({GraphCorrection::Kind::SetNode, blue, {}});
    QSignalSpy reset(&m, &ConsoleModel::historyReset);
    QSignalSpy added(&m, &ConsoleModel::stepAdded);
    StepRecord r{
        1, parseAction("GRASP cup"), StageKind::Explore, "", StepDecision::Autonomous, {}, {}, {},
        {}};
    m.showRecorded({}, false, twoObjects(), std::nullopt, {r, r});
    QVERIFY(m.showsRecording());
    // The recorded graph is what the planner saw, corrections included: not corrected again.
    QCOMPARE(m.graph().node("cup")->color, std::string("red"));
    QCOMPARE(reset.count(), 1);
    QCOMPARE(added.count(), 2);
    m.setPerceived(twoObjects()); // live again
    QVERIFY(!m.showsRecording());
    QCOMPARE(m.graph().node("cup")->color, std::string("blue"));
}

QTEST_MAIN(TestConsoleModel)
#include "tst_consolemodel.moc"
