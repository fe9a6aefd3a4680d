#pragma once

// Algorithm 1 of the paper as plain sequential code: perceive, plan with the last feedback, take
// the first step of the explore stage (else of the complete stage), pass the approval gate,
// execute, perceive again, validate, feed back, until the planner returns no stage. It runs on
// whatever thread calls run(); LoopWorker (engine/loopworker.h) gives it a thread of its own.

#include "engine/corrections.h"
#include "engine/modules.h"
#include "engine/planverifier.h"
#include "engine/robot.h"
#include "engine/twin.h"

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace evlm {

enum class RunOutcome {
    Success,    ///< the planner returned no stage: it judges the goal reached
    Impossible, ///< the planner judged the goal impossible
    StepLimit,
    TimeLimit,
    Stopped, ///< by the operator
    RobotFault,
    PlannerError, ///< the planner could not plan (a goal it cannot read, a plan it cannot repair)
    PerceptionError, ///< no scene graph could be made of a frame (a VLM that answered badly twice)
    ValidatorError,  ///< the validator could not judge a step: nothing moved after it
    GaveUp, ///< the planner stopped retrying a step that kept failing (not a verdict on the goal)
    /// The validator could not tell whether a step worked, however often the loop looked, and
    /// nobody was there to ask: never a success, never a guess.
    Uncertain,
};

std::string_view nameOf(RunOutcome outcome); ///< "success", "impossible", "step_limit", ...

enum class ApprovalMode {
    Autonomous,
    EveryStep,     ///< nothing moves until the operator approves
    MarkedObjects, ///< approve steps that touch an object the operator marked
};

enum class ReplanPolicy {
    EveryStep, ///< Algorithm 1: the planner is asked after every step
    OnChange,  ///< only after a "no", when a stage is used up, or when the plan runs out
};

struct LoopConfig {
    int maxSteps = 40;
    double timeLimitSeconds = 900.0;
    ReplanPolicy replan = ReplanPolicy::EveryStep;
    bool selfReflection = true; ///< run the plan verifier on every plan and refuse broken steps
    bool useValidator = true;   ///< false: the ablation without per-step feedback
    /// Without a validator: look again and ask the planner after every step anyway, rather than
    /// running the plan to its end (the VILA baseline). No effect with a validator.
    bool openLoopReplan = false;
    /// Without a validator, when a plan has run to its end: look again and plan again (true),
    /// or only ask the planner whether the goal now holds and end the run if it does not (the
    /// paper's ablation without the execution validator: what exploration found never reaches
    /// a new plan). No effect with a validator.
    bool planAgainAfterPlan = true;
    /// Steps the plan verifier refuses in a row before the run ends as a planner error (the
    /// planner keeps proposing what may not run).
    int maxRefusalsInARow = 6;
    /// Looks at the scene after a step while the validator cannot tell (the first included);
    /// then the operator is asked, or a headless run ends as uncertain.
    int maxLooks = 3;
    /// Claim the goal, or judge it impossible, only when a second frame agrees: the loop looks
    /// again and asks the planner once more (with a validator; ModuleStack keeps it for the
    /// offline planner, whose second answer costs nothing).
    bool confirmGoal = true;
    /// Preview every step on the parts' twin before the gate (false: the twin is asked only
    /// what stood where a protective stop happened; a benchmark's choice, for speed).
    bool previewSteps = true;
};

/// A step waiting at the approval gate.
struct StepProposal {
    int index = 0; ///< 1 for the first step of the run
    Action step;
    StageKind stage = StageKind::Complete;
    std::string subGoal;
    std::vector<PlanFinding> findings; ///< the plan verifier's, for the operator to weigh
    /// Unique within a run (a skipped step's successor has the same index, not the same
    /// serial): a decision names the proposal it answers by it.
    int serial = 0;
    /// The digital twin's preview of the step, when the loop has a twin.
    std::optional<TwinForecast> twin;
};

struct Decision {
    enum class Kind { Approve, Edit, Replace, Skip, Insert, Stop };
    Kind kind = Kind::Approve;
    Action action;    ///< Edit / Replace: the step to run instead; Insert: the step to run first
    std::string note; ///< the operator's words, passed to the planner
    /// Let through by the gate without the operator (no approval was due): recorded as
    /// "autonomous", and nothing is passed to the planner.
    bool automatic = false;
};

std::string_view nameOf(Decision::Kind kind);

/// A step's outcome the validator could not tell, put to the operator.
struct VerdictQuestion {
    int index = 0; ///< the step's
    Action step;
    std::string subGoal;
    std::string question;             ///< in words: "Did GRASP apple work? ..."
    std::string why;                  ///< the validator's words
    std::vector<std::string> objects; ///< the ids involved (the camera view crops them)
    int looks = 0;                    ///< how often the loop looked
};

/// The operator's answer; Unsure lets the loop look once more.
enum class OperatorVerdict { Yes, No, Unsure };
std::string_view nameOf(OperatorVerdict verdict); ///< "yes", "no", "not_sure"

/// Where the operator decides, and the one place that knows which steps need the operator:
/// the loop passes every step through its gate. decide() blocks until a decision or until
/// `stop` turns true (then it returns Stop); a step let through without the operator comes back
/// as an automatic Approve.
class ApprovalGate {
public:
    virtual ~ApprovalGate() = default;
    virtual Decision decide(const StepProposal& proposal, const std::atomic<bool>& stop) = 0;
    /// The approval rule in force, for the session record.
    virtual ApprovalMode mode() const = 0;
    /// Asks the operator whether a step worked, when the validator cannot tell; blocks until an
    /// answer or until `stop` turns true. Nullopt: nobody to ask (headless, autonomous) or
    /// stopped.
    virtual std::optional<OperatorVerdict> askVerdict(const VerdictQuestion& question,
                                                      const std::atomic<bool>& stop) {
        (void)question, (void)stop;
        return std::nullopt;
    }
};

/// The gate of headless runs: every step goes through at once, as the autonomous mode. The loop
/// uses one when its parts name no gate.
class AutonomousGate : public ApprovalGate {
public:
    Decision decide(const StepProposal& proposal, const std::atomic<bool>& stop) override;
    ApprovalMode mode() const override { return ApprovalMode::Autonomous; }
};

/// How a step came to run (or not): let through with no approval due, the operator's decision
/// at the gate, or refused by the plan verifier.
enum class StepDecision { Autonomous, Approve, Edit, Replace, Skip, Insert, Refused };
/// "autonomous", "approve", "edit", "replace", "skip", "insert", "refused" (the session's word).
std::string_view nameOf(StepDecision decision);
/// The decision of a session's word; nullopt for another.
std::optional<StepDecision> stepDecisionNamed(std::string_view name);
/// A step that reached the robot: neither skipped nor refused.
inline bool ran(StepDecision d) {
    return d != StepDecision::Skip && d != StepDecision::Refused;
}

/// One executed (or skipped) step of a run.
struct StepRecord {
    int index = 0;
    Action step;
    StageKind stage = StageKind::Complete;
    std::string subGoal;
    StepDecision decision = StepDecision::Autonomous;
    PrimitiveResult result;
    std::optional<Feedback> feedback;
    /// The twin's forecast of the step that ran, and whether it foretold what happened.
    std::optional<TwinForecast> twin;
    std::optional<bool> twinMatched;
};

struct RunResult {
    RunOutcome outcome = RunOutcome::Stopped;
    std::string message;
    int steps = 0; ///< primitives executed
    int plannerCalls = 0;
    int validatorCalls = 0;
    int perceptionCalls = 0;
    double seconds = 0.0;
    std::vector<StepRecord> history;
    TwinTally twin; ///< how often the twin foretold what happened (zeros without a twin)
};

/// Sees every intermediate value as the loop produces it, on the loop's thread. Keep each call
/// short; copy what must cross threads.
class LoopObserver {
public:
    virtual ~LoopObserver() = default;
    virtual void onStarted(const std::string& goal, const LoopConfig& config,
                           ApprovalMode approval) {
        (void)goal, (void)config, (void)approval;
    }
    virtual void onFrame(const Frame& frame, const std::vector<Detection>& detections) {
        (void)frame, (void)detections;
    }
    /// The graph as perception made it, before the operator's corrections.
    virtual void onPerceived(const SceneGraph& graph) { (void)graph; }
    /// What the loop believes after that frame (this frame's graph and the objects it
    /// remembers, marked), before the operator's corrections.
    virtual void onBelieved(const SceneGraph& graph) { (void)graph; }
    /// The graph the planner and validator see: the perceived one, corrected.
    virtual void onGraph(const SceneGraph& graph) { (void)graph; }
    virtual void onPlan(const PlannerOutput& plan, const std::vector<PlanFinding>& findings) {
        (void)plan, (void)findings;
    }
    virtual void onProposal(const StepProposal& proposal) { (void)proposal; }
    virtual void onDecision(const StepProposal& proposal, const Decision& decision) {
        (void)proposal, (void)decision;
    }
    virtual void onExecuted(const StepRecord& record) { (void)record; }
    virtual void onFeedback(const Feedback& feedback) { (void)feedback; }
    /// The operator is asked whether a step worked (the validator could not tell).
    virtual void onQuestion(const VerdictQuestion& question) { (void)question; }
    /// And answered.
    virtual void onAnswer(const VerdictQuestion& question, OperatorVerdict answer) {
        (void)question, (void)answer;
    }
    virtual void onFinished(const RunResult& result) { (void)result; }
    /// The operator's corrections changed; from now on they apply to every graph.
    virtual void onCorrections(const std::vector<GraphCorrection>& corrections) {
        (void)corrections;
    }
};

/// The modules and devices one run uses. Pointers, not owned; all must outlive the loop.
struct LoopParts {
    Camera* camera = nullptr;
    Detector* detector = nullptr;
    ScenePerception* perception = nullptr;
    TaskPlanner* planner = nullptr;
    ExecutionValidator* validator = nullptr;
    Robot* robot = nullptr;
    ApprovalGate* gate = nullptr; ///< null: every step goes through (an AutonomousGate)
    /// The graph the planner planned over, when it is more than the perceived one (the offline
    /// planner remembers what closed containers hold). Empty function: the perceived graph.
    std::function<SceneGraph()> believedGraph;
    /// The operator's corrections of the scene graph, applied to every perceived graph; may be
    /// null.
    const CorrectionList* corrections = nullptr;
    /// Ends a module call in flight (a VLM request) from any thread; called by stop(). Empty
    /// when no module calls out.
    std::function<void()> cancelModuleCalls = nullptr;
    /// Lets module calls go out again after a cancel; called as a run starts.
    std::function<void()> resumeModuleCalls = nullptr;
    /// Previews every step before it reaches the gate and the robot; may be null. Its forecast
    /// informs the operator and the run's tally; it never lets a step through or holds one.
    /// After a protective stop it tells what stood where the arm stopped (engine/obstacles.h).
    DigitalTwin* twin = nullptr;
    /// What tells furniture and containers apart for the belief; null: the built-in one.
    const KnowledgeBase* knowledge = nullptr;
};

class TaskLoop {
public:
    TaskLoop(LoopParts parts, LoopConfig config);
    ~TaskLoop();

    void addObserver(LoopObserver* observer) { m_observers.push_back(observer); }

    /// Runs to an outcome. Throws nothing: every problem ends the run with a message.
    RunResult run(const std::string& goal);

    /// From any thread, at any moment: the robot stops within 100 ms, a VLM call in flight is
    /// cancelled, and the loop ends at its next check (it checks between every phase and while
    /// waiting at the gate).
    void stop();
    bool stopRequested() const { return m_stop.load(); }

private:
    struct Run;
    /// How a run ends; returned by a step of Algorithm 1 that ends it.
    struct End {
        RunOutcome outcome;
        std::string message;
    };
    /// What the gate let through: the steps to run (none: skipped), or the end of the run.
    struct GateResult {
        std::vector<Action> toRun;
        StepDecision decision = StepDecision::Autonomous;
        std::optional<End> end;
    };

    // The steps of Algorithm 1, in the order the loop takes them.
    std::optional<End> perceive(Run& run);
    /// After perception: the belief takes in the new graph (and the step just run), and G_t
    /// becomes what it believes, with the operator's corrections.
    void believe(Run& run);
    std::optional<End> planAndVerify(Run& run);
    std::optional<End> refuseStep(Run& run, const StepProposal& proposal, const Action& step,
                                  const std::string& why);
    GateResult passGate(Run& run, const StepProposal& proposal);
    std::optional<End> execute(Run& run, StepRecord& step);
    /// After a protective stop: what the arm met, by the scene graph, marks what the step was
    /// about as blocked (engine/obstacles.h); an obstacle it cannot name, or one met again by a
    /// step that did not clear the way, ends the run.
    std::optional<End> afterProtectiveStop(Run& run, StepRecord& step,
                                           const PrimitiveRequest& request);
    std::optional<End> validate(Run& run, const StepProposal& proposal, StepRecord& step);
    /// F_t while the validator cannot tell: look again (up to maxLooks), then ask the operator;
    /// headless, the run ends as uncertain.
    std::optional<End> lookAgain(Run& run, const StepProposal& proposal, StepRecord& step,
                                 ValidationInput& input, Feedback& f);
    /// Before a claimed (or impossible) goal counts: a second frame, and the planner asked once
    /// more.
    std::optional<End> confirmGoal(Run& run);
    /// One call of the validator; an error ends the run (the step recorded as it ran).
    std::optional<End> judge(Run& run, StepRecord& step, const ValidationInput& input, Feedback& f);
    /// After a GRASP's feedback: what the gripper holds when the fingers took a neighbour.
    void noticeTakenInstead(Run& run, const StepRecord& step, const SceneGraph& before,
                            const Feedback& f);
    std::optional<End> advance(Run& run, const StepProposal& proposal, const Action& step);

    // Helpers of those steps.
    std::optional<End> limitReached(const Run& run) const;
    StepProposal propose(const Run& run) const;
    std::vector<PlanFinding> verify(const Run& run) const;
    SceneGraph safetyGraph(const Run& run) const;
    /// What the robot is sent for `step`: the nodes it acts on and a spot's aim point. `noAim`
    /// says why a spot could not be aimed (the step then must not run).
    PrimitiveRequest requestFor(const Run& run, const Action& step, std::string& noAim) const;
    /// The twin's preview of `step`, or nullopt without a twin; a twin that throws gives a
    /// forecast that did not run.
    std::optional<TwinForecast> forecast(const Run& run, const Action& step) const;
    std::string refusal(const Run& run, const Action& step) const;
    SceneGraph corrected(Run& run);
    void dropFirstStep(Run& run, StageKind stage);
    void record(Run& run, const StepRecord& step);
    RunResult finish(Run& run, End end);
    template <typename F>
    void notify(F&& f) {
        for (auto* o : m_observers) {
            f(*o);
        }
    }

    LoopParts m_parts;
    LoopConfig m_config;
    AutonomousGate m_autonomous; // the gate when the parts name none
    std::vector<LoopObserver*> m_observers;
    std::atomic<bool> m_stop{false}; // set by stop() from any thread; read by the loop
    std::chrono::steady_clock::time_point m_started;
};

} // namespace evlm
