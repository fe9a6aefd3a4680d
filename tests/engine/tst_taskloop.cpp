// The loop's rules with nothing but fakes: a scripted world behind a camera, perception, planner,
// validator and robot, linking Qt Core alone (no simulator, no renderer). Each test names one
// rule a lab operator relies on: the gate holds every step, a refused step never reaches the
// robot, stop ends the run at any phase, an error is never a verdict, and how each outcome
// comes about.

#include "engine/operatorgate.h"
#include "engine/taskloop.h"

#include <QTest>

#include <functional>
#include <stdexcept>

using namespace evlm;

namespace {

/// The true table: an apple and a plate on it, and what the gripper holds.
struct World {
    SceneGraph graph;
    std::string held;
    int frames = 0;

    World() {
        auto node = [](std::string id, std::string category, double x) {
            SceneNode n;
            n.id = std::move(id);
            n.category = std::move(category);
            n.position = Position3{x, 0.0, 0.05};
            return n;
        };
        graph.nodes = {node("table", "table", 0.0), node("apple", "apple", -0.2),
                       node("plate", "plate", 0.2)};
        graph.edges = {{"apple", Relation::On, "table"}, {"plate", Relation::On, "table"}};
    }
    bool appleOnPlate() const { return graph.hasRelation("apple", Relation::On, "plate"); }
    void removeEdgesOf(const std::string& id) {
        std::erase_if(graph.edges, [&](const SceneEdge& e) { return e.from == id; });
    }
};

class WorldCamera : public Camera {
public:
    explicit WorldCamera(World& w)
        : m_world(w) {}
    std::string description() const override { return "the scripted world's camera"; }
    Frame capture() override {
        Frame f;
        f.sequence = ++m_world.frames;
        return f;
    }

private:
    World& m_world;
};

class NoDetections : public Detector {
public:
    std::vector<Detection> detect(const Frame&) override { return {}; }
};

/// Sees the world exactly; a hook runs first (a test's stop, a throw).
class WorldPerception : public ScenePerception {
public:
    explicit WorldPerception(World& w)
        : m_world(w) {}
    SceneGraph perceive(const Frame&, const std::vector<Detection>&, const std::string&) override {
        ++calls;
        if (before)
            before(calls);
        return m_world.graph;
    }
    std::function<void(int)> before;
    int calls = 0;

private:
    World& m_world;
};

/// GRASP the apple, PLACE it on the plate; no stage once the graph shows it there.
class ScriptedPlanner : public TaskPlanner {
public:
    PlannerOutput plan(const PlannerInput& in) override {
        ++calls;
        inputs.push_back(in);
        if (before)
            before(calls);
        if (script)
            return script(in);
        PlannerOutput out;
        if (in.graph.hasRelation("apple", Relation::On, "plate"))
            return out; // done
        StagePlan complete;
        complete.subGoal = "the apple on the plate";
        if (in.held != "apple")
            complete.steps.push_back(Action::grasp(ObjectRef::node("apple")));
        complete.steps.push_back(
            Action::place(ObjectRef::node("apple"), PlaceRelation::On, ObjectRef::node("plate")));
        out.plan.complete = complete;
        return out;
    }
    std::function<void(int)> before;
    std::function<PlannerOutput(const PlannerInput&)> script;
    std::vector<PlannerInput> inputs;
    int calls = 0;
};

/// Says yes to every step unless a script says otherwise.
class ScriptedValidator : public ExecutionValidator {
public:
    Feedback validate(const ValidationInput& in) override {
        ++calls;
        if (script)
            return script(in);
        return Feedback::yes(in.remaining.empty(), "as planned");
    }
    std::function<Feedback(const ValidationInput&)> script;
    int calls = 0;
};

/// Does to the world what each primitive says; counts what reached it.
class WorldRobot : public Robot {
public:
    explicit WorldRobot(World& w)
        : m_world(w) {}
    std::string description() const override { return "the scripted world's arm"; }
    PrimitiveResult execute(const PrimitiveRequest& r) override {
        executed.push_back(r.action);
        if (before)
            before(static_cast<int>(executed.size()));
        if (outcome != PrimitiveOutcome::Succeeded)
            return {outcome, "the arm says no"};
        if (r.action.primitive == Primitive::Grasp) {
            m_world.removeEdgesOf(r.action.object.id);
            m_world.held = r.action.object.id;
        } else if (r.action.primitive == Primitive::Place) {
            m_world.removeEdgesOf(r.action.object.id);
            m_world.graph.edges.push_back({r.action.object.id, Relation::On, r.action.target.id});
            m_world.held.clear();
        }
        return {PrimitiveOutcome::Succeeded, "done"};
    }
    void stop() override { stops++; }
    void clearStop() override {}
    bool isStopped() const override { return false; }
    ArmState state() const override {
        ArmState s;
        s.holding = !m_world.held.empty();
        return s;
    }
    void setStateObserver(StateObserver) override {}
    std::vector<Action> executed;
    std::function<void(int)> before;
    PrimitiveOutcome outcome = PrimitiveOutcome::Succeeded;
    int stops = 0;

private:
    World& m_world;
};

/// A world and its modules, assembled into a loop.
struct Bench {
    World world;
    WorldCamera camera{world};
    NoDetections detector;
    WorldPerception perception{world};
    ScriptedPlanner planner;
    ScriptedValidator validator;
    WorldRobot robot{world};
    LoopConfig config;

    RunResult run(ApprovalGate* gate = nullptr, std::function<void(TaskLoop&)> ready = {}) {
        LoopParts parts;
        parts.camera = &camera;
        parts.detector = &detector;
        parts.perception = &perception;
        parts.planner = &planner;
        parts.validator = &validator;
        parts.robot = &robot;
        parts.gate = gate;
        TaskLoop loop(parts, config);
        if (ready)
            ready(loop);
        return loop.run("put the apple on the plate");
    }
};

bool anyRan(const RunResult& r) {
    return std::any_of(r.history.begin(), r.history.end(),
                       [](const StepRecord& s) { return ran(s.decision); });
}

} // namespace

class TestTaskLoop : public QObject {
    Q_OBJECT

private slots:
    void theLoopReachesTheGoalAndSaysSo();
    void everyStepWaitsAtTheGateAndASkippedOneNeverMoves();
    void aStepTheVerifierRefusesNeverReachesTheRobot();
    void anEditThatBreaksARuleIsRefusedNotRun();
    void stopEndsTheRunAtEveryPhase_data();
    void stopEndsTheRunAtEveryPhase();
    void aValidatorThatErrsIsNeverAVerdict();
    void aNoReachesThePlannerAsFeedback();
    void aRobotFaultEndsTheRun();
    void cannotTellHeadlessEndsUncertainNotSuccess();
    void aPlannerErrorAndAnImpossibleGoalAreOutcomesOfTheirOwn();
};

void TestTaskLoop::theLoopReachesTheGoalAndSaysSo() {
    Bench b;
    const RunResult r = b.run();
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(b.world.appleOnPlate());
    QCOMPARE(r.steps, 2);
    QCOMPARE(b.robot.executed.size(), std::size_t{2});
    QCOMPARE(b.validator.calls, 2); // every step validated
    QCOMPARE(r.history.size(), std::size_t{2});
    for (const StepRecord& s : r.history) {
        QCOMPARE(s.decision, StepDecision::Autonomous);
        QVERIFY(s.feedback && s.feedback->verdict == Verdict::Yes);
    }
    // The claim is confirmed on a second frame before it counts.
    QVERIFY(b.planner.calls >= 4);
}

namespace {

/// Skips the first step it is shown, approves the rest; records each proposal.
class SkippingGate : public ApprovalGate {
public:
    Decision decide(const StepProposal& p, const std::atomic<bool>&) override {
        proposals.push_back(p);
        executedWhenAsked.push_back(robot->executed.size());
        Decision d;
        d.kind = proposals.size() == 1 ? Decision::Kind::Skip : Decision::Kind::Approve;
        return d;
    }
    ApprovalMode mode() const override { return ApprovalMode::EveryStep; }
    std::vector<StepProposal> proposals;
    std::vector<std::size_t> executedWhenAsked;
    WorldRobot* robot = nullptr;
};

} // namespace

void TestTaskLoop::everyStepWaitsAtTheGateAndASkippedOneNeverMoves() {
    Bench b;
    SkippingGate gate;
    gate.robot = &b.robot;
    const RunResult r = b.run(&gate);
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(gate.proposals.size() >= 3);
    // Each proposal was put to the gate before the step moved anything.
    for (std::size_t i = 0; i < gate.proposals.size(); ++i) {
        QCOMPARE(gate.executedWhenAsked[i], i == 0 ? std::size_t{0} : i - 1);
    }
    QCOMPARE(r.history.front().decision, StepDecision::Skip);
    QCOMPARE(b.robot.executed.size(), gate.proposals.size() - 1);
    QCOMPARE(r.steps, static_cast<int>(b.robot.executed.size()));
}

void TestTaskLoop::aStepTheVerifierRefusesNeverReachesTheRobot() {
    Bench b;
    // A planner that keeps placing what the gripper does not hold.
    b.planner.script = [](const PlannerInput&) {
        PlannerOutput out;
        StagePlan s;
        s.subGoal = "the apple on the plate";
        s.steps = {
            Action::place(ObjectRef::node("apple"), PlaceRelation::On, ObjectRef::node("plate"))};
        out.plan.complete = s;
        return out;
    };
    const RunResult r = b.run();
    QCOMPARE(r.outcome, RunOutcome::PlannerError);
    QVERIFY(b.robot.executed.empty());
    // Self-reflection caught it in the plan: the run names the rule and what to do.
    QVERIFY2(r.message.find("GRASP apple before placing it") != std::string::npos,
             r.message.c_str());
    QVERIFY(!anyRan(r));
}

namespace {

/// The operator edits the first step into a PLACE with an empty gripper, then approves.
class EditingGate : public ApprovalGate {
public:
    Decision decide(const StepProposal&, const std::atomic<bool>&) override {
        Decision d;
        if (++asked == 1) {
            d.kind = Decision::Kind::Edit;
            d.action = Action::place(ObjectRef::node("apple"), PlaceRelation::On,
                                     ObjectRef::node("plate"));
        }
        return d;
    }
    ApprovalMode mode() const override { return ApprovalMode::EveryStep; }
    int asked = 0;
};

} // namespace

void TestTaskLoop::anEditThatBreaksARuleIsRefusedNotRun() {
    Bench b;
    EditingGate gate;
    const RunResult r = b.run(&gate);
    QCOMPARE(r.outcome, RunOutcome::Success);
    QCOMPARE(r.history.front().decision, StepDecision::Refused);
    QVERIFY2(r.history.front().result.message.find("refused by the plan verifier") !=
                 std::string::npos,
             r.history.front().result.message.c_str());
    // The robot saw only the steps that came after, each approved.
    QCOMPARE(b.robot.executed.front().primitive, Primitive::Grasp);
    QCOMPARE(r.steps, static_cast<int>(b.robot.executed.size()));
}

void TestTaskLoop::stopEndsTheRunAtEveryPhase_data() {
    QTest::addColumn<QString>("phase");
    QTest::addColumn<int>("movedAtMost");
    QTest::newRow("perception") << "perception" << 0;
    QTest::newRow("planning") << "planning" << 0;
    QTest::newRow("gate") << "gate" << 0;
    QTest::newRow("execution") << "execution" << 1;
    QTest::newRow("second perception") << "perception2" << 1;
}

namespace {

class StoppingGate : public ApprovalGate {
public:
    Decision decide(const StepProposal&, const std::atomic<bool>& stop) override {
        loop->stop();
        Decision d;
        d.kind = stop ? Decision::Kind::Stop : Decision::Kind::Approve;
        return d;
    }
    ApprovalMode mode() const override { return ApprovalMode::EveryStep; }
    TaskLoop* loop = nullptr;
};

} // namespace

void TestTaskLoop::stopEndsTheRunAtEveryPhase() {
    QFETCH(QString, phase);
    QFETCH(int, movedAtMost);
    Bench b;
    StoppingGate gate;
    TaskLoop* loop = nullptr;
    if (phase == "perception")
        b.perception.before = [&](int) {
            loop->stop();
        };
    if (phase == "perception2")
        b.perception.before = [&](int n) {
            if (n == 2)
                loop->stop();
        };
    if (phase == "planning")
        b.planner.before = [&](int) {
            loop->stop();
        };
    if (phase == "execution")
        b.robot.before = [&](int) {
            loop->stop();
        };
    const RunResult r = b.run(phase == "gate" ? &gate : nullptr, [&](TaskLoop& l) {
        loop = &l;
        gate.loop = &l;
    });
    QCOMPARE(r.outcome, RunOutcome::Stopped);
    QVERIFY2(static_cast<int>(b.robot.executed.size()) <= movedAtMost,
             qPrintable(QString::number(b.robot.executed.size())));
    QVERIFY(b.robot.stops >= 1); // the robot's own stop, not only the loop's flag
    QVERIFY(!b.world.appleOnPlate());
}

void TestTaskLoop::aValidatorThatErrsIsNeverAVerdict() {
    Bench b;
    b.validator.script = [](const ValidationInput&) -> Feedback {
        throw std::runtime_error("the validator's endpoint answered 500");
    };
    const RunResult r = b.run();
    QCOMPARE(r.outcome, RunOutcome::ValidatorError);
    QVERIFY2(QString::fromStdString(r.message).contains("500"), r.message.c_str());
    QCOMPARE(b.robot.executed.size(), std::size_t{1}); // nothing moved after the error
}

void TestTaskLoop::aNoReachesThePlannerAsFeedback() {
    Bench b;
    int judged = 0;
    b.validator.script = [&](const ValidationInput& in) {
        return ++judged == 1 ? Feedback::no(ReasonCategory::PrimitiveFailed,
                                            "the apple is still on the table")
                             : Feedback::yes(in.remaining.empty(), "as planned");
    };
    // The first GRASP "fails": the world keeps the apple where it was.
    b.robot.before = [&](int n) {
        b.robot.outcome = n == 1 ? PrimitiveOutcome::Failed : PrimitiveOutcome::Succeeded;
    };
    const RunResult r = b.run();
    QCOMPARE(r.outcome, RunOutcome::Success);
    const auto told =
        std::find_if(b.planner.inputs.begin(), b.planner.inputs.end(), [](const PlannerInput& in) {
            return in.feedback && in.feedback->verdict == Verdict::No;
        });
    QVERIFY(told != b.planner.inputs.end());
    QCOMPARE(told->feedback->text, std::string("the apple is still on the table"));
    QVERIFY(told->lastStep && told->lastStep->primitive == Primitive::Grasp);
}

void TestTaskLoop::aRobotFaultEndsTheRun() {
    Bench b;
    b.robot.outcome = PrimitiveOutcome::Fault;
    const RunResult r = b.run();
    QCOMPARE(r.outcome, RunOutcome::RobotFault);
    QCOMPARE(b.robot.executed.size(), std::size_t{1});
    QCOMPARE(b.validator.calls, 0);
}

void TestTaskLoop::cannotTellHeadlessEndsUncertainNotSuccess() {
    Bench b;
    b.validator.script = [](const ValidationInput&) {
        return Feedback::cannotTell("the apple is hidden by the arm");
    };
    b.config.maxLooks = 3;
    const RunResult r = b.run();
    QCOMPARE(r.outcome, RunOutcome::Uncertain);
    QCOMPARE(b.robot.executed.size(), std::size_t{1});
    QCOMPARE(b.validator.calls, 3); // looked three times, then gave no guess
    QVERIFY(anyRan(r));
}

void TestTaskLoop::aPlannerErrorAndAnImpossibleGoalAreOutcomesOfTheirOwn() {
    {
        Bench b;
        b.planner.script = [](const PlannerInput&) -> PlannerOutput {
            throw std::invalid_argument("the goal names no object in the scene");
        };
        const RunResult r = b.run();
        QCOMPARE(r.outcome, RunOutcome::PlannerError);
        QVERIFY2(r.message.find("names no object") != std::string::npos, r.message.c_str());
        QVERIFY(b.robot.executed.empty());
    }
    {
        Bench b;
        b.planner.script = [](const PlannerInput&) {
            PlannerOutput out;
            out.impossible = true;
            return out;
        };
        const RunResult r = b.run();
        QCOMPARE(r.outcome, RunOutcome::Impossible);
        QVERIFY(b.robot.executed.empty());
    }
}

QTEST_GUILESS_MAIN(TestTaskLoop)
#include "tst_taskloop.moc"
