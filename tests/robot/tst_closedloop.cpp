// The whole loop on the simulated world: outcomes, the approval gate, stop, the session record,
// and the rule that keeps results honest (modules see only the camera and the detector).

#include "engine/belief.h"
#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "engine/offline/graphvalidator.h"
#include "engine/offline/symbolicplanner.h"
#include "engine/operatorgate.h"
#include "engine/session/sessionreader.h"
#include "engine/session/sessionwriter.h"
#include "engine/taskloop.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "tests/robot/looprig.h"
#include "tests/simsupport.h"

#include <QTemporaryDir>
#include <QTest>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <deque>
#include <fstream>
#include <mutex>
#include <thread>

using namespace evlm;
using namespace evlm::sim;

namespace {

using test::armModel;
using test::RecordingPlanner;
using test::Rig;

/// A robot that faults on its n-th primitive: the simulated arm otherwise.
class FaultingRobot : public test::ForwardingRobot {
public:
    FaultingRobot(Robot& inner, int faultAt)
        : ForwardingRobot(inner)
        , m_faultAt(faultAt) {}
    std::string description() const override { return "faulting " + m_inner.description(); }
    PrimitiveResult execute(const PrimitiveRequest& r) override {
        if (++m_count == m_faultAt) {
            return {PrimitiveOutcome::Fault, "protective stop: joint 3 over its torque limit", 0,
                    false};
        }
        return m_inner.execute(r);
    }

private:
    int m_faultAt;
    int m_count = 0;
};

/// The operator, scripted: a queue of decisions; when empty it waits until stopped. The loop
/// calls it on its own thread while the test reads what it saw: both under one mutex.
class ScriptedGate : public ApprovalGate {
public:
    std::deque<Decision> script; ///< set before the run starts
    std::vector<StepProposal> seen() const {
        std::lock_guard lock(m_mutex);
        return m_seen;
    }
    Decision decide(const StepProposal& p, const std::atomic<bool>& stop) override {
        {
            std::lock_guard lock(m_mutex);
            m_seen.push_back(p);
        }
        while (script.empty()) {
            if (stop.load()) {
                return {Decision::Kind::Stop, {}, {}, false};
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        Decision d = script.front();
        script.pop_front();
        return d;
    }
    ApprovalMode mode() const override { return ApprovalMode::EveryStep; }

private:
    mutable std::mutex m_mutex;
    std::vector<StepProposal> m_seen;
};

/// A detector that finds one object in the first frame after it is put inside a container, and
/// never again: the apple half hidden by the carton's walls, as GroundedSAM2 misses it in the
/// lab once the validator has seen it arrive.
class MissesWhatIsPutAway : public Detector {
public:
    MissesWhatIsPutAway(Detector& inner, const World& world, std::string id)
        : m_inner(inner)
        , m_world(world)
        , m_id(std::move(id)) {}
    std::vector<Detection> detect(const Frame& frame) override {
        std::vector<Detection> out = m_inner.detect(frame);
        const Object* o = m_world.find(m_id);
        if (o && o->placement.kind == Placement::Kind::In && ++m_framesInside > 1) {
            const std::string label = detectorLabel(o->category);
            std::erase_if(out, [&](const Detection& d) { return d.label == label; });
            ++missed;
        }
        return out;
    }
    int missed = 0;

private:
    Detector& m_inner;
    const World& m_world;
    std::string m_id;
    int m_framesInside = 0;
};

/// A detector that never finds one kind of object: the milk in the cabinet's shadow, which
/// GroundedSAM2 may miss in every view.
class NeverFinds : public Detector {
public:
    NeverFinds(Detector& inner, std::string label)
        : m_inner(inner)
        , m_label(std::move(label)) {}
    std::vector<Detection> detect(const Frame& frame) override {
        std::vector<Detection> out = m_inner.detect(frame);
        std::erase_if(out, [&](const Detection& d) { return d.label == m_label; });
        return out;
    }

private:
    Detector& m_inner;
    std::string m_label;
};

/// A validator that never can tell (a VLM that keeps saying the view is blocked).
class NeverSure : public ExecutionValidator {
public:
    Feedback validate(const ValidationInput& in) override {
        looks.push_back(in.look);
        return Feedback::cannotTell(toText(in.step) + ": the arm is in the way");
    }
    std::vector<int> looks;
};

/// An operator who answers every question the same way, and approves every step.
class AnsweringGate : public ApprovalGate {
public:
    explicit AnsweringGate(OperatorVerdict answer)
        : m_answer(answer) {}
    Decision decide(const StepProposal&, const std::atomic<bool>&) override {
        return {Decision::Kind::Approve, {}, {}, false};
    }
    ApprovalMode mode() const override { return ApprovalMode::EveryStep; }
    std::optional<OperatorVerdict> askVerdict(const VerdictQuestion& q,
                                              const std::atomic<bool>&) override {
        asked.push_back(q);
        return m_answer;
    }
    std::vector<VerdictQuestion> asked;

private:
    OperatorVerdict m_answer;
};

} // namespace

class TestClosedLoop : public QObject {
    Q_OBJECT

private slots:
    void successOnTask5();
    void hiddenObjectsDoNotReachThePlanner();
    void stopMidStep();
    void stepLimit();
    void robotFault();
    void asksBeforeGivingUp();
    void timeLimit();
    void insertAndReplace();
    void nothingMovesWithoutApproval();
    void operatorDecisionsReachThePlanner();
    void markedObjectsNeedApproval();
    void replanOnChangeCallsThePlannerLess();
    void sessionRecord();
    void operatorCorrectionsReachThePlanner();
    void aKeptPlanStillPassesTheVerifierBeforeEachStep();
    void anOperatorsUnsafeStepIsRefused();
    void whatItPutAwayIsNotForgottenWhenTheDetectorMissesIt();
    void whatNoDetectionNamesIsNeverClaimedAway();
    void aVerdictThatStaysCannotTellEndsUncertain();
    void theOperatorAnswersWhatTheValidatorCannotTell();
    void aClaimedGoalIsLookedAtTwice();
    void anImpossibleGoalIsLookedAtThrice();
};

void TestClosedLoop::successOnTask5() {
    Rig rig("task5_fruit_drawer");
    TaskLoop loop = rig.loop();
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(rig.scene.goalReached());
    QCOMPARE(r.steps, 8);
    // Algorithm 1: a plan after every step, and one more on a second look at the goal.
    QCOMPARE(r.plannerCalls, r.steps + 2);
    QCOMPARE(r.validatorCalls, r.steps);
    QCOMPARE(toText(r.history.front().step), std::string("GRASP cup"));
    QCOMPARE(r.history.front().stage, StageKind::Explore);
    for (const auto& h : r.history) {
        QVERIFY(h.feedback && h.feedback->verdict == Verdict::Yes);
    }
}

// Renaming a hidden object in the true state, and changing what it is, changes nothing the
// planner sees until the camera sees it.
void TestClosedLoop::hiddenObjectsDoNotReachThePlanner() {
    Rig original("task3_pepsi_fridge");
    Rig renamed("task3_pepsi_fridge");
    Object* pepsi = renamed.scene.world.find("pepsi_can");
    pepsi->id = "mystery_item";
    pepsi->category = "coke_can";
    pepsi->rgb = {0.8f, 0.1f, 0.1f};
    original.config.maxSteps = renamed.config.maxSteps = 1; // plan, open the cabinet, stop
    TaskLoop a = original.loop();
    TaskLoop b = renamed.loop();
    a.run(original.scene.goal);
    b.run(renamed.scene.goal);
    QVERIFY(!original.recording.inputs.empty() && !renamed.recording.inputs.empty());
    QCOMPARE(nlohmann::json(original.recording.inputs[0].graph).dump(),
             nlohmann::json(renamed.recording.inputs[0].graph).dump());
    QCOMPARE(nlohmann::json(original.recording.outputs[0].plan).dump(),
             nlohmann::json(renamed.recording.outputs[0].plan).dump());
    // Once the fridge is open the camera sees a Coke where the Pepsi was: now they differ.
    Rig seen("task3_pepsi_fridge");
    seen.scene.world.find("pepsi_can")->category = "coke_can";
    seen.scene.world.setOpen("fridge", true);
    Rig seenOriginal("task3_pepsi_fridge");
    seenOriginal.scene.world.setOpen("fridge", true);
    seen.config.maxSteps = seenOriginal.config.maxSteps = 1;
    TaskLoop c = seen.loop();
    TaskLoop d = seenOriginal.loop();
    c.run(seen.scene.goal);
    d.run(seenOriginal.scene.goal);
    QVERIFY(nlohmann::json(seen.recording.inputs.empty() ? SceneGraph{}
                                                         : seen.recording.inputs[0].graph)
                .dump() != nlohmann::json(seenOriginal.recording.inputs.empty()
                                              ? SceneGraph{}
                                              : seenOriginal.recording.inputs[0].graph)
                               .dump());
}

void TestClosedLoop::stopMidStep() {
    SimulatedArmOptions slow;
    slow.timeScale = 1.0; // real time: every primitive takes seconds
    Rig rig("task5_fruit_drawer", slow);
    TaskLoop loop = rig.loop();
    RunResult r;
    std::thread runner([&] { r = loop.run(rig.scene.goal); });
    std::this_thread::sleep_for(std::chrono::milliseconds(1500)); // inside GRASP cup
    const auto stoppedAt = std::chrono::steady_clock::now();
    loop.stop();
    runner.join();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - stoppedAt)
            .count();
    qInfo("the loop ended %.1f ms after stop()", ms);
    QCOMPARE(r.outcome, RunOutcome::Stopped);
    QVERIFY(QString::fromStdString(r.message).contains("during GRASP cup"));
    QVERIFY(rig.scene.world.held().empty()); // stopped before the gripper closed
}

void TestClosedLoop::stepLimit() {
    LoopConfig config;
    config.maxSteps = 3;
    Rig rig("task5_fruit_drawer", {}, config);
    TaskLoop loop = rig.loop();
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::StepLimit);
    QCOMPARE(r.steps, 3);
    QVERIFY(!rig.scene.goalReached());
}

/// The operator at the gate: approves every step, and answers the planner's wish to give up
/// with `retries` approvals, then a skip.
class GiveUpGate : public ApprovalGate {
public:
    explicit GiveUpGate(int retries, bool automatic = false)
        : m_retries(retries)
        , m_automatic(automatic) {}
    std::vector<StepProposal> asked;
    Decision decide(const StepProposal& p, const std::atomic<bool>&) override {
        if (p.subGoal.rfind("The planner would give up", 0) == 0) {
            asked.push_back(p);
            if (static_cast<int>(asked.size()) > m_retries) {
                return {Decision::Kind::Skip, {}, "enough", false};
            }
        }
        return {Decision::Kind::Approve, {}, {}, m_automatic};
    }
    ApprovalMode mode() const override {
        return m_automatic ? ApprovalMode::MarkedObjects : ApprovalMode::EveryStep;
    }

private:
    int m_retries;
    bool m_automatic; ///< approves without the operator, as for steps no mark covers
};

// In approval mode a planner that would give up after repeated failures asks the operator:
// the failing step is proposed again; approving retries it, skipping ends the run as gave_up.
// Without an operator (autonomous) it ends at once.
void TestClosedLoop::asksBeforeGivingUp() {
    SimulatedArmOptions failing;
    failing.graspFailureRate = 1.0; // every GRASP slips
    for (const int retries : {0, 2}) {
        Rig rig("task5_fruit_drawer", failing);
        GiveUpGate gate(retries);
        TaskLoop loop = rig.loop(nullptr, &gate);
        const RunResult r = loop.run(rig.scene.goal);
        QCOMPARE(r.outcome, RunOutcome::GaveUp);
        QVERIFY2(r.message.find("(the operator agreed)") != std::string::npos, r.message.c_str());
        QCOMPARE(gate.asked.size(), std::size_t(retries + 1));
        QCOMPARE(toText(gate.asked.front().step), std::string("GRASP cup"));
        QVERIFY2(gate.asked.front().subGoal.find("GRASP cup failed") != std::string::npos,
                 gate.asked.front().subGoal.c_str());
        // Each approval ran the step once more; the skip ran nothing.
        QCOMPARE(r.steps, kDefaultMaxRepeatedFailures + retries);
    }
    Rig alone("task5_fruit_drawer", failing);
    TaskLoop loop = alone.loop();
    const RunResult r = loop.run(alone.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::GaveUp);
    QCOMPARE(r.steps, kDefaultMaxRepeatedFailures);
    // A gate that lets the step through without the operator (no mark covers it) is nobody
    // agreeing to go on: the run gives up as it would have, and does not retry forever.
    Rig unmarked("task5_fruit_drawer", failing);
    GiveUpGate automatic(0, true);
    TaskLoop marked = unmarked.loop(nullptr, &automatic);
    const RunResult m = marked.run(unmarked.scene.goal);
    QCOMPARE(m.outcome, RunOutcome::GaveUp);
    QCOMPARE(m.steps, kDefaultMaxRepeatedFailures);
}

void TestClosedLoop::robotFault() {
    Rig rig("task5_fruit_drawer");
    FaultingRobot faulty(rig.robot, 2);
    TaskLoop loop = rig.loop(&faulty);
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::RobotFault);
    QCOMPARE(r.steps, 2);
    QVERIFY(QString::fromStdString(r.message).contains("protective stop"));
}

void TestClosedLoop::timeLimit() {
    LoopConfig config;
    config.timeLimitSeconds = 0.0;
    Rig rig("task5_fruit_drawer", {}, config);
    TaskLoop loop = rig.loop();
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::TimeLimit);
    QCOMPARE(r.steps, 0);
}

void TestClosedLoop::insertAndReplace() {
    LoopConfig config;
    config.maxSteps = 2;
    Rig rig("task5_fruit_drawer", {}, config);
    ScriptedGate gate;
    gate.script = {
        {Decision::Kind::Insert, parseAction("OPEN drawer_red"), "look in red first", false},
        {Decision::Kind::Replace, parseAction("GRASP banana"), "", false}};
    TaskLoop loop = rig.loop(nullptr, &gate);
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::StepLimit);
    QCOMPARE(toText(r.history[0].step), std::string("OPEN drawer_red"));
    QCOMPARE(r.history[0].decision, StepDecision::Insert);
    QVERIFY(rig.scene.world.isOpen("drawer_red"));
    // After the inserted step the planner plans again: the cup step comes back.
    QCOMPARE(toText(gate.seen()[1].step), std::string("GRASP cup"));
    QCOMPARE(toText(r.history[1].step), std::string("GRASP banana"));
    QCOMPARE(rig.scene.world.held(), std::string("banana"));
}

void TestClosedLoop::nothingMovesWithoutApproval() {
    LoopConfig config;
    Rig rig("task5_fruit_drawer", {}, config);
    ScriptedGate gate; // decides nothing
    TaskLoop loop = rig.loop(nullptr, &gate);
    const auto joints = rig.robot.state().joints;
    RunResult r;
    std::thread runner([&] { r = loop.run(rig.scene.goal); });
    // The first proposal reaches the gate (however slow the machine), and then nothing moves
    // however long the operator waits.
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (gate.seen().empty() && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    const bool still = rig.robot.state().joints == joints;
    const std::vector<StepProposal> seen = gate.seen();
    loop.stop();
    runner.join();
    QVERIFY(still);
    QCOMPARE(seen.size(), std::size_t(1));
    QCOMPARE(toText(seen[0].step), std::string("GRASP cup"));
    QCOMPARE(r.outcome, RunOutcome::Stopped);
    QCOMPARE(r.steps, 0);
    QVERIFY(rig.robot.state().joints == joints);
}

void TestClosedLoop::operatorDecisionsReachThePlanner() {
    LoopConfig config;
    config.maxSteps = 3;
    Rig rig("task5_fruit_drawer", {}, config);
    ScriptedGate gate;
    gate.script = {{Decision::Kind::Skip, {}, "not the cup yet", false},
                   {Decision::Kind::Edit, parseAction("GRASP banana"), "banana first", false},
                   {Decision::Kind::Approve, {}, {}, false},
                   {Decision::Kind::Stop, {}, {}, false}};
    TaskLoop loop = rig.loop(nullptr, &gate);
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.history.size(), std::size_t(3));
    QCOMPARE(r.history[0].decision, StepDecision::Skip);
    QCOMPARE(r.history[0].result.message, std::string("skipped by the operator"));
    QCOMPARE(r.history[1].decision, StepDecision::Edit);
    QCOMPARE(toText(r.history[1].step), std::string("GRASP banana"));
    QCOMPARE(r.history[1].result.outcome, PrimitiveOutcome::Succeeded);
    QVERIFY(r.history[1].result.message.find("holding banana") != std::string::npos);
    // Holding the banana, the planner's next step deals with it first.
    QVERIFY2(r.history[2].step.object.id == "banana", toText(r.history[2].step).c_str());
    bool noteSeen = false;
    for (const auto& in : rig.recording.inputs) {
        noteSeen = noteSeen || in.operatorNote.find("edit for step GRASP cup; ran GRASP banana: "
                                                    "banana first") != std::string::npos;
    }
    QVERIFY(noteSeen);
}

void TestClosedLoop::markedObjectsNeedApproval() {
    // The approval rule is the gate's alone: the loop passes every step through it, and the
    // operator gate asks only about steps that touch a marked object.
    Rig rig("task5_fruit_drawer");
    OperatorGate gate;
    gate.setMode(ApprovalMode::MarkedObjects);
    gate.setMarkedObjects({"banana"});
    std::vector<StepProposal> asked;
    gate.setWaitObserver([&](const StepProposal& p, bool approval) {
        if (approval) {
            asked.push_back(p);
            gate.submit(p.serial, {Decision::Kind::Approve, {}, {}, false});
        }
    });
    TaskLoop loop = rig.loop(nullptr, &gate);
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::Success);
    QCOMPARE(asked.size(), std::size_t(2)); // GRASP banana and PLACE banana, nothing else
    for (const auto& p : asked) {
        QVERIFY(p.step.object.id == "banana");
    }
    int approved = 0;
    for (const auto& h : r.history) {
        approved += h.decision == StepDecision::Approve ? 1 : 0;
        QVERIFY(h.decision == StepDecision::Approve || h.decision == StepDecision::Autonomous);
    }
    QCOMPARE(approved, 2);
}

void TestClosedLoop::replanOnChangeCallsThePlannerLess() {
    LoopConfig onChange;
    onChange.replan = ReplanPolicy::OnChange;
    Rig every("task5_fruit_drawer");
    Rig lazy("task5_fruit_drawer", {}, onChange);
    TaskLoop a = every.loop();
    TaskLoop b = lazy.loop();
    const RunResult ra = a.run(every.scene.goal);
    const RunResult rb = b.run(lazy.scene.goal);
    QCOMPARE(rb.outcome, RunOutcome::Success);
    QVERIFY(lazy.scene.goalReached());
    QVERIFY2(rb.plannerCalls < ra.plannerCalls,
             qPrintable(QString("%1 vs %2").arg(rb.plannerCalls).arg(ra.plannerCalls)));
}

void TestClosedLoop::sessionRecord() {
    QTemporaryDir dir;
    Rig rig("task2_bread_plate");
    TaskLoop loop = rig.loop();
    session::SessionWriter writer(dir.filePath("session").toStdString());
    loop.addObserver(&writer);
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::Success);
    const session::Session read = session::SessionReader::read(writer.folder());
    const auto& events = read.events;
    QVERIFY(events.size() > 10);
    QCOMPARE(read.version, session::kFormatVersion);
    QCOMPARE(events.front().type(), std::string_view("session"));
    QCOMPARE(events[1].type(), std::string_view("started"));
    QCOMPARE(events.back().type(), std::string_view("finished"));
    QCOMPARE(events.back().as<session::FinishedEvent>()->result.outcome, RunOutcome::Success);
    int frames = 0, executed = 0, feedback = 0, masks = 0;
    for (const auto& e : events) {
        feedback += e.as<session::FeedbackEvent>() ? 1 : 0;
        if (const auto* x = e.as<session::ExecutedEvent>()) {
            ++executed;
            QCOMPARE(x->record.step, r.history[static_cast<std::size_t>(executed - 1)].step);
            QVERIFY(x->record.feedback.has_value());
        }
        if (const auto* f = e.as<session::FrameEvent>()) {
            ++frames;
            QVERIFY(QFile::exists(QString::fromStdString(writer.folder() + "/" + f->file)));
            QVERIFY(!f->detections.empty());
            for (const auto& d : f->detections) {
                QVERIFY(!d.maskFile.empty());
                const cv::Mat mask =
                    cv::imread(writer.folder() + "/" + d.maskFile, cv::IMREAD_GRAYSCALE);
                QCOMPARE(mask.cols, 640);
                QCOMPARE(mask.rows, 480);
                QVERIFY(cv::countNonZero(mask) > 0);
                masks += 1;
            }
        }
    }
    QCOMPARE(executed, r.steps);
    QCOMPARE(feedback, r.steps);
    QCOMPARE(frames, r.perceptionCalls);
    QVERIFY(masks > frames);
    QVERIFY(!read.cutShort);
    // The log of the run, by module, beside the events.
    std::ifstream logFile(writer.folder() + "/log.txt");
    const std::string log((std::istreambuf_iterator<char>(logFile)),
                          std::istreambuf_iterator<char>());
    QVERIFY2(log.find("info evlm.engine.loop: run started: \"Give me only bread") !=
                 std::string::npos,
             log.c_str());
    QVERIFY2(log.find("evlm.engine.loop: run finished: success") != std::string::npos, log.c_str());
    QVERIFY(log.find("evlm.engine.loop: step 1: ") != std::string::npos);
    // A crash mid-write leaves a cut line: everything before it still reads.
    {
        std::ofstream cut(writer.folder() + "/events.jsonl", std::ios::app);
        cut << "{\"event\": \"executed\", \"text\": \"GRASP br";
    }
    const session::Session again = session::SessionReader::read(writer.folder());
    QCOMPARE(again.events.size(), events.size());
    QVERIFY(again.cutShort);
}

// The operator marks the banana as ripe before the run and, at the third step's approval,
// removes the relation that makes the cup an obstacle: the planner's next input has both, every
// later graph too, and the session records each change.
void TestClosedLoop::operatorCorrectionsReachThePlanner() {
    LoopConfig config;
    Rig rig("task5_fruit_drawer", {}, config);
    CorrectionList corrections;
    SceneNode banana{
        .id = "banana", .category = "banana", .color = "yellow", .attributes = {{"ripe", "yes"}}};
    corrections.set({{GraphCorrection::Kind::SetNode, banana, {}}});
    class CorrectingGate : public ApprovalGate {
    public:
        explicit CorrectingGate(CorrectionList& list)
            : m_list(list) {}
        Decision decide(const StepProposal& p, const std::atomic<bool>&) override {
            if (p.index == 3) {
                auto [version, l] = m_list.get();
                l.push_back({GraphCorrection::Kind::AddNode,
                             {"spoon", "spoon", "silver", {}, {}, {}, {}, {}},
                             {}});
                m_list.set(l);
            }
            return {Decision::Kind::Approve, {}, {}, false};
        }
        ApprovalMode mode() const override { return ApprovalMode::EveryStep; }

    private:
        CorrectionList& m_list;
    } gate(corrections);
    TaskLoop loop({&rig.camera, &rig.detector, &rig.perception, &rig.recording, &rig.validator,
                   &rig.robot, &gate, [&rig] { return rig.planner.believedGraph(); }, &corrections},
                  config);
    QTemporaryDir dir;
    session::SessionWriter writer(dir.filePath("s").toStdString());
    loop.addObserver(&writer);
    const RunResult r = loop.run(rig.scene.goal);
    QVERIFY2(r.outcome == RunOutcome::Success, r.message.c_str());
    const auto& inputs = rig.recording.inputs;
    QVERIFY(inputs.size() > 4);
    for (const auto& in : inputs) {
        QVERIFY(in.graph.node("banana") == nullptr ||
                in.graph.node("banana")->attributes.count("ripe") == 1);
    }
    QVERIFY(!inputs[2].graph.contains("spoon")); // planned before the third step's approval
    QVERIFY(inputs[3].graph.contains("spoon"));
    QVERIFY(inputs.back().graph.contains("spoon"));
    int recorded = 0;
    for (const auto& e : session::SessionReader::read(writer.folder()).events) {
        recorded += e.as<session::CorrectionsEvent>() ? 1 : 0;
    }
    QCOMPARE(recorded, 2);
}

// Under on-change replanning the plan is kept between steps: its next step must still pass the
// plan verifier against the scene as it is then (a second GRASP while the first object is held
// breaks a rule and must never reach the robot).
void TestClosedLoop::aKeptPlanStillPassesTheVerifierBeforeEachStep() {
    class FixedPlanner : public TaskPlanner {
    public:
        PlannerOutput plan(const PlannerInput&) override {
            ++calls;
            PlannerOutput out;
            out.plan.complete = StagePlan{"two things at once",
                                          {parseAction("GRASP cup"), parseAction("GRASP banana")}};
            return out;
        }
        int calls = 0;
    } planner;
    LoopConfig config;
    config.replan = ReplanPolicy::OnChange;
    SimulatedArmOptions noFailures;
    noFailures.graspFailureRate = 0;
    noFailures.openFailureRate = 0;
    Rig rig("task5_fruit_drawer", noFailures, config);
    std::vector<std::string> executed;
    class Tap : public test::ForwardingRobot {
    public:
        Tap(Robot& inner, std::vector<std::string>& log)
            : ForwardingRobot(inner)
            , m_log(log) {}
        PrimitiveResult execute(const PrimitiveRequest& r) override {
            m_log.push_back(toText(r.action));
            return m_inner.execute(r);
        }

    private:
        std::vector<std::string>& m_log;
    } tap(rig.robot, executed);
    TaskLoop loop({&rig.camera,
                   &rig.detector,
                   &rig.perception,
                   &planner,
                   &rig.validator,
                   &tap,
                   nullptr,
                   {},
                   nullptr},
                  config);
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(executed, (std::vector<std::string>{"GRASP cup"}));
    QCOMPARE(r.outcome, RunOutcome::PlannerError);
    QVERIFY2(r.message.find("was not executed") != std::string::npos, r.message.c_str());
    QCOMPARE(planner.calls, 2); // asked again before giving up
}

QTEST_GUILESS_MAIN(TestClosedLoop)
void TestClosedLoop::anOperatorsUnsafeStepIsRefused() {
    // The operator edits the first step into what no arm should try; the plan verifier checks
    // the step that is about to run, whoever wrote it, and the robot never sees it.
    Rig rig("task5_fruit_drawer");
    ScriptedGate gate;
    gate.script = {{Decision::Kind::Edit, parseAction("GRASP table"), "move it", false},
                   {Decision::Kind::Edit, parseAction("CLOSE drawer_blue"), "", false},
                   {Decision::Kind::Stop, {}, {}, false}};
    const auto joints = rig.robot.state().joints;
    TaskLoop loop = rig.loop(nullptr, &gate);
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::Stopped);
    QCOMPARE(r.steps, 0);
    QVERIFY(rig.robot.state().joints == joints);
    QCOMPARE(r.history.size(), std::size_t(2));
    QCOMPARE(r.history[0].decision, StepDecision::Refused);
    QVERIFY2(r.history[0].result.message.find("table is a table, which the gripper cannot pick "
                                              "up") != std::string::npos,
             r.history[0].result.message.c_str());
    QVERIFY2(r.history[1].result.message.find("drawer_blue is already closed") != std::string::npos,
             r.history[1].result.message.c_str());
    // The planner heard why, as a "no" about the refused step.
    QVERIFY(rig.recording.inputs.size() >= 2);
    const PlannerInput& after = rig.recording.inputs[1];
    QVERIFY(after.feedback && after.feedback->verdict == Verdict::No);
    QVERIFY(after.feedback->text.find("refused before it ran") != std::string::npos);
    QCOMPARE(toText(*after.lastStep), std::string("GRASP table"));
}

void TestClosedLoop::whatItPutAwayIsNotForgottenWhenTheDetectorMissesIt() {
    // Task 1: once the apple is in the carton the detector never finds it again. The belief
    // keeps it there (the depth still shows something where it lies), so the planner does not
    // end the run as "the goal names apple, which is nowhere to be seen".
    SimulatedArmOptions arm;
    arm.graspFailureRate = arm.openFailureRate = 0.0;
    Rig rig("task1_carton_towel", arm);
    MissesWhatIsPutAway detector(rig.detector, rig.scene.world, "apple");
    TaskLoop loop({&rig.camera, &detector, &rig.perception, &rig.recording, &rig.validator,
                   &rig.robot, nullptr,
                   [&rig] {
                       return rig.planner.believedGraph();
                   }},
                  rig.config);
    const RunResult r = loop.run(rig.scene.goal);
    QVERIFY2(r.outcome == RunOutcome::Success, r.message.c_str());
    QVERIFY(rig.scene.goalReached());
    QVERIFY(detector.missed > 0);
    // The planner was told of the apple, as remembered, after it went out of sight.
    bool remembered = false;
    for (const auto& in : rig.recording.inputs) {
        const SceneNode* apple = in.graph.node("apple");
        remembered = remembered || (apple && Belief::isRemembered(*apple) &&
                                    in.graph.hasRelation("apple", Relation::Inside, "carton"));
    }
    QVERIFY(remembered);
}

void TestClosedLoop::whatNoDetectionNamesIsNeverClaimedAway() {
    // Task 4 with a detector that never finds the milk: "everything that needs refrigeration is
    // in the fridge" holds as seen (a false success before). The depth inside the open cabinet
    // shows something nothing seen explains: the cabinet is looked into again, and the run ends
    // without claiming the goal, naming the cabinet and what the operator can do.
    SimulatedArmOptions arm;
    arm.graspFailureRate = arm.openFailureRate = 0.0;
    Rig rig("task4_refrigerate", arm);
    NeverFinds detector(rig.detector, detectorLabel("milk"));
    TaskLoop loop({&rig.camera, &detector, &rig.perception, &rig.recording, &rig.validator,
                   &rig.robot, nullptr,
                   [&rig] {
                       return rig.planner.believedGraph();
                   }},
                  rig.config);
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::Impossible);
    QVERIFY2(r.message.find("something inside cabinet that the detector does not name") !=
                 std::string::npos,
             r.message.c_str());
    QVERIFY(!rig.scene.goalReached());
    // The detector's own label for the milk was never seen: the planner saw no milk at all.
    for (const auto& in : rig.recording.inputs) {
        QVERIFY(!in.graph.contains("milk"));
    }
}

void TestClosedLoop::aVerdictThatStaysCannotTellEndsUncertain() {
    Rig rig("task2_bread_plate");
    NeverSure unsure;
    TaskLoop loop({&rig.camera, &rig.detector, &rig.perception, &rig.recording, &unsure, &rig.robot,
                   nullptr,
                   [&rig] {
                       return rig.planner.believedGraph();
                   }},
                  rig.config);
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::Uncertain);
    QCOMPARE(std::string(nameOf(r.outcome)), std::string("uncertain"));
    QVERIFY2(r.message.find("after 3 looks") != std::string::npos, r.message.c_str());
    // Three looks at the scene after the one step, each a new frame; nothing moved after it.
    QCOMPARE(unsure.looks, (std::vector<int>{1, 2, 3}));
    QCOMPARE(r.steps, 1);
    QCOMPARE(r.perceptionCalls, 1 + 3);
    QCOMPARE(r.history.size(), std::size_t(1));
    QVERIFY(r.history.front().feedback &&
            r.history.front().feedback->verdict == Verdict::CannotTell);
}

void TestClosedLoop::theOperatorAnswersWhatTheValidatorCannotTell() {
    Rig rig("task2_bread_plate");
    rig.config.maxSteps = 2;
    NeverSure unsure;
    AnsweringGate gate(OperatorVerdict::Yes);
    TaskLoop loop({&rig.camera, &rig.detector, &rig.perception, &rig.recording, &unsure, &rig.robot,
                   &gate,
                   [&rig] {
                       return rig.planner.believedGraph();
                   }},
                  rig.config);
    const RunResult r = loop.run(rig.scene.goal);
    // Asked after each step's third look; the operator's yes reached the planner.
    QCOMPARE(r.outcome, RunOutcome::StepLimit);
    QCOMPARE(gate.asked.size(), std::size_t(2));
    QCOMPARE(gate.asked.front().looks, 3);
    QVERIFY2(gate.asked.front().question.find("Did ") == 0, gate.asked.front().question.c_str());
    QVERIFY(!gate.asked.front().objects.empty());
    QVERIFY(r.history.front().feedback->verdict == Verdict::Yes);
    QVERIFY(r.history.front().feedback->text.find("the operator saw it work") != std::string::npos);
    QVERIFY(rig.recording.inputs.size() >= 2);
    QVERIFY(rig.recording.inputs[1].feedback->verdict == Verdict::Yes);
    // "No" is feedback too: the planner hears that the step failed.
    Rig again("task2_bread_plate");
    again.config.maxSteps = 1;
    AnsweringGate no(OperatorVerdict::No);
    TaskLoop other({&again.camera, &again.detector, &again.perception, &again.recording, &unsure,
                    &again.robot, &no,
                    [&again] {
                        return again.planner.believedGraph();
                    }},
                   again.config);
    const RunResult n = other.run(again.scene.goal);
    QVERIFY(n.history.front().feedback->verdict == Verdict::No);
}

void TestClosedLoop::anImpossibleGoalIsLookedAtThrice() {
    // "Nowhere to be seen" may be a detector's miss in two frames running (a plate missed in
    // both under a poor day's noise ended the run at once): two more looks before the run ends.
    Rig rig("task2_bread_plate");
    TaskLoop loop = rig.loop();
    const RunResult r = loop.run("(On pineapple plate)");
    QCOMPARE(r.outcome, RunOutcome::Impossible);
    QVERIFY2(r.message.find("2 more looks agree") != std::string::npos, r.message.c_str());
    QCOMPARE(r.steps, 0);
    QCOMPARE(r.perceptionCalls, 3);
    QCOMPARE(r.plannerCalls, 3);
}

void TestClosedLoop::aClaimedGoalIsLookedAtTwice() {
    Rig rig("task2_bread_plate");
    TaskLoop loop = rig.loop();
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY2(r.message.find("a second look agrees") != std::string::npos, r.message.c_str());
    // After the last step: a plan that claims the goal, a second frame, a plan that agrees.
    QCOMPARE(r.perceptionCalls, r.steps + 2);
    QCOMPARE(r.plannerCalls, r.steps + 2);
    QVERIFY(rig.recording.outputs.back().plan.isDone());
    QVERIFY(rig.recording.outputs[rig.recording.outputs.size() - 2].plan.isDone());
}

#include "tst_closedloop.moc"
