// The session format's one writer and one reader: every event written comes back typed and
// equal, two threads writing at once leave whole lines in order, a cut last line is skipped,
// and every other damage is refused naming the file, the line and the field.

#include "engine/session/sessionreader.h"
#include "engine/session/sessionwriter.h"

#include <QTemporaryDir>
#include <QTest>

#include <fstream>
#include <thread>

using namespace evlm;
using namespace evlm::session;

namespace {

void writeFile(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

StepRecord sampleRecord(int index) {
    StepRecord r;
    r.index = index;
    r.step = parseAction("PLACE banana in drawer_blue");
    r.stage = StageKind::Complete;
    r.subGoal = "the banana in the blue drawer";
    r.decision = StepDecision::Edit;
    r.result = {PrimitiveOutcome::Failed, "the drawer is closed", 1.5, true};
    r.result.injectedKind = "handle_slip";
    r.result.injectedDetail = "drawer_red stays closed";
    r.result.stoppedAt = std::array<double, 6>{0.1, -1.5, 1.2, -1.0, -1.57, 0.0};
    r.result.contactDetail = "wrist touched drawer_blue";
    Feedback f;
    f.verdict = Verdict::No;
    f.primitiveSucceeded = false;
    f.reason = ReasonCategory::PrimitiveFailed;
    f.text = "still held";
    r.feedback = f;
    return r;
}

} // namespace

class TestSession : public QObject {
    Q_OBJECT

private slots:
    void everyEventComesBackTyped();
    void twoThreadsWriteWholeLinesInOrder();
    void aCutLastLineIsSkipped();
    void damageIsRefusedNamingFileLineAndField_data();
    void damageIsRefusedNamingFileLineAndField();
    void aFolderOfTrialsIsNamedNotRead();
    void textThatIsNotUtf8IsKept();
    void sessionsWithoutAHeaderStillRead();
};

void TestSession::everyEventComesBackTyped() {
    QTemporaryDir dir;
    const std::string folder = dir.filePath("s").toStdString();
    {
        SessionWriter w(folder);
        w.scene({"task5_fruit_drawer",
                 "/x/task5.json",
                 7,
                 0.5,
                 "perception offline",
                 "sim",
                 {{"name", "d435"}},
                 {{"name", "lab"}, {"drop", 0.05}}});
        LoopConfig config;
        config.maxSteps = 12;
        config.replan = ReplanPolicy::OnChange;
        w.onStarted("Put the fruits away", config, ApprovalMode::MarkedObjects);
        StepProposal p{3, parseAction("OPEN drawer_red"), StageKind::Explore, "look", {}, 9, {}};
        w.onProposal(p);
        w.onDecision(p, {Decision::Kind::Replace, parseAction("OPEN drawer_blue"), "blue", false});
        w.onExecuted(sampleRecord(3));
        RunResult result;
        result.outcome = RunOutcome::PerceptionError;
        result.message = "no graph";
        result.steps = 3;
        result.perceptionCalls = 4;
        w.onFinished(result);
        vlm::VlmCall call;
        call.module = "planner";
        call.answer = "{\"a\": 1}";
        call.usage.prompt = 120;
        w.vlmCall(call);
        w.judged(true);
        QCOMPARE(w.lines(), 9);
    }
    const Session s = SessionReader::read(folder);
    QCOMPARE(s.version, kFormatVersion);
    QVERIFY(!s.cutShort);
    QCOMPARE(s.events.size(), std::size_t(9));
    QCOMPARE(s.events[0].type(), std::string_view("session"));
    const auto* scene = s.events[1].as<SceneEvent>();
    QVERIFY(scene);
    QCOMPARE(scene->scene, std::string("task5_fruit_drawer"));
    QCOMPARE(*scene->seed, std::uint64_t(7));
    QCOMPARE(scene->rig, std::string("sim"));
    QCOMPARE(scene->perceptionNoise.value("name", std::string()), std::string("d435"));
    QCOMPARE(scene->failureProfile.value("name", std::string()), std::string("lab"));
    const auto* started = s.events[2].as<StartedEvent>();
    QCOMPARE(started->approval, ApprovalMode::MarkedObjects);
    QCOMPARE(started->replan, ReplanPolicy::OnChange);
    QCOMPARE(started->maxSteps, 12);
    QCOMPARE(s.events[3].as<ProposalEvent>()->proposal.step, parseAction("OPEN drawer_red"));
    const auto* decision = s.events[4].as<DecisionEvent>();
    QCOMPARE(decision->decision.kind, Decision::Kind::Replace);
    QCOMPARE(decision->decision.action, parseAction("OPEN drawer_blue"));
    QCOMPARE(decision->decision.note, std::string("blue"));
    const StepRecord& r = s.events[5].as<ExecutedEvent>()->record;
    const StepRecord want = sampleRecord(3);
    QCOMPARE(r.step, want.step);
    QCOMPARE(r.subGoal, want.subGoal);
    QCOMPARE(r.result.outcome, PrimitiveOutcome::Failed);
    QCOMPARE(r.result.message, want.result.message);
    QVERIFY(r.result.injectedFailure);
    QCOMPARE(r.result.injectedKind, std::string("handle_slip"));
    QCOMPARE(r.result.injectedDetail, std::string("drawer_red stays closed"));
    QVERIFY(r.result.stoppedAt);
    QCOMPARE((*r.result.stoppedAt)[1], -1.5);
    QCOMPARE(r.result.contactDetail, std::string("wrist touched drawer_blue"));
    QCOMPARE(r.feedback->verdict, Verdict::No);
    QCOMPARE(s.events[6].as<FinishedEvent>()->result.outcome, RunOutcome::PerceptionError);
    QCOMPARE(s.events[6].as<FinishedEvent>()->result.perceptionCalls, 4);
    QCOMPARE(s.events[7].as<VlmCallEvent>()->call.usage.prompt, 120);
    QCOMPARE(s.events[7].line, 8);
    QVERIFY(s.events[1].t <= s.events[7].t);
    QVERIFY(s.events[8].as<JudgedEvent>()->goalReached);
}

void TestSession::twoThreadsWriteWholeLinesInOrder() {
    // The loop's thread and the GUI thread write into one session: whole lines, each thread's
    // events in its own order.
    QTemporaryDir dir;
    const std::string folder = dir.filePath("s").toStdString();
    const int perThread = 400;
    {
        SessionWriter w(folder);
        auto writer = [&w](int offset) {
            for (int i = 0; i < perThread; ++i) {
                w.onExecuted(sampleRecord(offset + i));
            }
        };
        std::thread a(writer, 0);
        std::thread b(writer, 100000);
        a.join();
        b.join();
        w.judged(false);
    }
    const Session s = SessionReader::read(folder);
    QCOMPARE(s.events.size(), std::size_t(2 * perThread + 2));
    int nextA = 0, nextB = 100000;
    for (const auto& e : s.events) {
        if (const auto* x = e.as<ExecutedEvent>()) {
            int& next = x->record.index < 100000 ? nextA : nextB;
            QCOMPARE(x->record.index, next);
            ++next;
        }
    }
    QCOMPARE(nextA, perThread);
    QCOMPARE(nextB, 100000 + perThread);
    QVERIFY(s.events.back().as<JudgedEvent>());
}

void TestSession::aCutLastLineIsSkipped() {
    QTemporaryDir dir;
    const std::string folder = dir.filePath("s").toStdString();
    {
        SessionWriter w(folder);
        w.onExecuted(sampleRecord(1));
    }
    std::ofstream(folder + "/events.jsonl", std::ios::app) << "{\"t\":1.0,\"event\":\"execu";
    const Session s = SessionReader::read(folder);
    QCOMPARE(s.events.size(), std::size_t(2));
    QVERIFY(s.cutShort);
    QVERIFY(!s.finished());
}

void TestSession::damageIsRefusedNamingFileLineAndField_data() {
    QTest::addColumn<QString>("lines");
    QTest::addColumn<QString>("expected");
    const QString header = QStringLiteral("{\"t\":0,\"event\":\"session\",\"version\":1}\n");
    QTest::newRow("bad line mid-file")
        << header + "{not json\n{\"t\":1,\"event\":\"judged\",\"goal_reached\":true}\n"
        << "events.jsonl:2: not a JSON object";
    QTest::newRow("unknown outcome")
        << header +
               "{\"t\":1,\"event\":\"executed\",\"index\":1,\"stage\":\"explore\","
               "\"step\":{\"primitive\":\"OPEN\",\"object\":\"drawer\"},\"outcome\":\"exploded\"}\n"
        << "events.jsonl:2: outcome: unknown value \"exploded\"; expected one of succeeded, failed";
    QTest::newRow("unknown decision")
        << header +
               "{\"t\":1,\"event\":\"executed\",\"index\":1,\"stage\":\"explore\","
               "\"step\":{\"primitive\":\"OPEN\",\"object\":\"drawer\"},\"decision\":\"maybe\","
               "\"outcome\":\"failed\"}\n"
        << "events.jsonl:2: decision: unknown value \"maybe\"; expected one of autonomous, approve";
    QTest::newRow("bad stopped_at")
        << header +
               "{\"t\":1,\"event\":\"executed\",\"index\":1,\"stage\":\"explore\","
               "\"step\":{\"primitive\":\"OPEN\",\"object\":\"drawer\"},\"outcome\":\"failed\","
               "\"stopped_at\":[0.1,\"x\"]}\n"
        << "events.jsonl:2: stopped_at";
    QTest::newRow("bad step")
        << header + "{\"t\":1,\"event\":\"proposal\",\"index\":1,\"stage\":\"explore\","
                    "\"step\":{\"primitive\":\"FLY\",\"object\":\"drawer\"}}\n"
        << "events.jsonl:2: step.primitive";
    QTest::newRow("unknown event") << header + "{\"t\":1,\"event\":\"teleported\"}\n"
                                   << "unknown event \"teleported\"";
    QTest::newRow("no event field") << header + "{\"t\":1}\n"
                                    << "events.jsonl:2: event: required";
    QTest::newRow("newer version")
        << QStringLiteral("{\"t\":0,\"event\":\"session\",\"version\":7}\n")
        << "format version 7; this build reads up to 1";
    QTest::newRow("number for text") << header + "{\"t\":1,\"event\":\"started\",\"goal\":42}\n"
                                     << "events.jsonl:2: goal";
    QTest::newRow("array line") << header + "[1,2]\n"
                                << "events.jsonl:2: (top level): expected an object";
}

void TestSession::damageIsRefusedNamingFileLineAndField() {
    QFETCH(QString, lines);
    QFETCH(QString, expected);
    QTemporaryDir dir;
    writeFile(dir.filePath("events.jsonl").toStdString(), lines.toStdString());
    try {
        SessionReader::read(dir.path().toStdString());
        QFAIL("read a damaged session");
    } catch (const SessionError& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains(expected), e.what());
    }
}

void TestSession::aFolderOfTrialsIsNamedNotRead() {
    QTemporaryDir dir;
    { SessionWriter a(dir.filePath("trial_1").toStdString()); }
    { SessionWriter b(dir.filePath("trial_2").toStdString()); }
    try {
        SessionReader::read(dir.path().toStdString());
        QFAIL("read a folder of sessions as one");
    } catch (const SessionError& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains("holds 2 sessions, not one (trial_1, ...)"),
                 e.what());
        QVERIFY2(QString::fromUtf8(e.what()).contains("trial_1"), e.what());
    }
    try {
        SessionReader::read(dir.filePath("missing").toStdString());
        QFAIL("read a missing folder");
    } catch (const SessionError& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains("no such folder"), e.what());
    }
}

void TestSession::textThatIsNotUtf8IsKept() {
    // A server's answer with bytes that are not UTF-8: the line is written (with U+FFFD in
    // their place), not lost, and reads back.
    QTemporaryDir dir;
    const std::string folder = dir.filePath("s").toStdString();
    {
        SessionWriter w(folder);
        vlm::VlmCall call;
        call.module = "validator";
        call.answer = std::string("{\"verdict\": \"yes\xff\xfe\"}");
        w.vlmCall(call);
    }
    const Session s = SessionReader::read(folder);
    const auto* call = s.first<VlmCallEvent>();
    QVERIFY(call);
    QVERIFY(call->call.answer.find("\xEF\xBF\xBD") != std::string::npos);
    QVERIFY(call->call.answer.find("verdict") != std::string::npos);
}

void TestSession::sessionsWithoutAHeaderStillRead() {
    QTemporaryDir dir;
    writeFile(dir.filePath("events.jsonl").toStdString(),
              "{\"event\":\"started\",\"goal\":\"g\",\"approval\":\"every_step\",\"t\":0.1}\n"
              "{\"event\":\"judged\",\"goal_reached\":false,\"t\":0.2}\n");
    const Session s = SessionReader::read(dir.path().toStdString());
    QCOMPARE(s.version, 0);
    QCOMPARE(s.events.size(), std::size_t(2));
    QCOMPARE(s.events[0].as<StartedEvent>()->approval, ApprovalMode::EveryStep);
}

QTEST_GUILESS_MAIN(TestSession)
#include "tst_session.moc"
