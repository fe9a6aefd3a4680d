#include "engine/taskloop.h"

#include "engine/belief.h"
#include "engine/knowledgebase.h"
#include "engine/logging.h"
#include "engine/obstacles.h"
#include "engine/placespot.h"
#include "engine/takeninstead.h"

#include <algorithm>
#include <tuple>
#include <utility>

namespace evlm {

std::string_view nameOf(RunOutcome outcome) {
    switch (outcome) {
    case RunOutcome::Success:
        return "success";
    case RunOutcome::Impossible:
        return "impossible";
    case RunOutcome::StepLimit:
        return "step_limit";
    case RunOutcome::TimeLimit:
        return "time_limit";
    case RunOutcome::Stopped:
        return "stopped";
    case RunOutcome::RobotFault:
        return "robot_fault";
    case RunOutcome::PlannerError:
        return "planner_error";
    case RunOutcome::PerceptionError:
        return "perception_error";
    case RunOutcome::ValidatorError:
        return "validator_error";
    case RunOutcome::GaveUp:
        return "gave_up";
    case RunOutcome::Uncertain:
        return "uncertain";
    }
    return "stopped";
}

std::string_view nameOf(OperatorVerdict verdict) {
    switch (verdict) {
    case OperatorVerdict::Yes:
        return "yes";
    case OperatorVerdict::No:
        return "no";
    case OperatorVerdict::Unsure:
        return "not_sure";
    }
    return "not_sure";
}

namespace {
constexpr std::pair<StepDecision, std::string_view> kStepDecisions[] = {
    {StepDecision::Autonomous, "autonomous"},
    {StepDecision::Approve, "approve"},
    {StepDecision::Edit, "edit"},
    {StepDecision::Replace, "replace"},
    {StepDecision::Skip, "skip"},
    {StepDecision::Insert, "insert"},
    {StepDecision::Refused, "refused"}};

StepDecision stepDecisionOf(Decision::Kind kind) {
    switch (kind) {
    case Decision::Kind::Edit:
        return StepDecision::Edit;
    case Decision::Kind::Replace:
        return StepDecision::Replace;
    case Decision::Kind::Skip:
        return StepDecision::Skip;
    case Decision::Kind::Insert:
        return StepDecision::Insert;
    case Decision::Kind::Approve:
    case Decision::Kind::Stop: // ends the run: no step is recorded with it
        break;
    }
    return StepDecision::Approve;
}
} // namespace

std::string_view nameOf(StepDecision decision) {
    for (const auto& [d, name] : kStepDecisions)
        if (d == decision)
            return name;
    return "autonomous";
}

std::optional<StepDecision> stepDecisionNamed(std::string_view name) {
    for (const auto& [d, word] : kStepDecisions)
        if (word == name)
            return d;
    return std::nullopt;
}

std::string_view nameOf(Decision::Kind kind) {
    switch (kind) {
    case Decision::Kind::Approve:
        return "approve";
    case Decision::Kind::Edit:
        return "edit";
    case Decision::Kind::Replace:
        return "replace";
    case Decision::Kind::Skip:
        return "skip";
    case Decision::Kind::Insert:
        return "insert";
    case Decision::Kind::Stop:
        return "stop";
    }
    return "approve";
}

Decision AutonomousGate::decide(const StepProposal&, const std::atomic<bool>& stop) {
    if (stop.load()) {
        return {Decision::Kind::Stop, {}, "stopped", true};
    }
    return {Decision::Kind::Approve, {}, {}, true};
}

namespace {

/// Frames taken to confirm an "impossible" before the run ends on it (a success takes one).
constexpr int kImpossibleLooks = 2;

/// The verifier checks plans against the graph plus the held object.
SceneGraph withHeld(SceneGraph g, const std::string& held) {
    return withHeldObject(std::move(g), held);
}

/// A finding that holds the step at hand back. left_open is advice about the plan's end (a
/// goal may want something open), not a reason to hold back the step at hand.
const PlanFinding* blockingFinding(const std::vector<PlanFinding>& findings, StageKind stage) {
    for (const auto& f : findings) {
        if (f.stage == stage && f.step == 0 && blocksStep(f)) {
            return &f;
        }
    }
    return nullptr;
}

} // namespace

/// Everything one run knows between the steps of Algorithm 1.
struct TaskLoop::Run {
    explicit Run(const KnowledgeBase& kb)
        : belief(kb) {}
    std::string goal;
    RunResult result;
    Frame frame; ///< I_t
    std::vector<Detection> detections;
    SceneGraph perceived; ///< as perception made it, before the operator's corrections
    /// Every object seen, kept through misses and occlusion (engine/belief.h).
    Belief belief;
    /// The steps run since the last frame, for the belief's next look.
    std::vector<BeliefStep> unobserved;
    SceneGraph graph; ///< G_t: the belief's graph (this frame's and what it remembers), corrected
    int correctionsVersion = 0;
    std::string held;                 ///< what the gripper holds, as the loop's steps tell it
    std::optional<Feedback> feedback; ///< F_t
    std::optional<Action> lastStep;   ///< p_t, the step F_t is about
    std::string operatorNote;
    std::optional<PlannerOutput> plan; ///< kept between steps under ReplanPolicy::OnChange
    bool replan = true;
    bool planRanToEnd = false;   ///< without a validator: the last plan ran to its end
    bool confirmingGoal = false; ///< the planner claimed the goal: a second look is being taken
    int impossibleLooks = 0;     ///< frames taken since the planner judged the goal impossible
    int proposals = 0;
    int refusedInARow = 0; ///< steps the safety check refused since the last that ran
    /// With an operator at the gate, a planner that gives up asks first: its failing step is
    /// proposed again, and a skip of that proposal ends the run as gave_up.
    bool askBeforeGivingUp = false;
    std::string givingUp;     ///< the planner's reason, while the operator is asked
    Obstacles obstacles;      ///< what protective stops showed in the way
    int unexplainedStops = 0; ///< protective stops the scene graph showed no cause of
};

TaskLoop::TaskLoop(LoopParts parts, LoopConfig config)
    : m_parts(std::move(parts))
    , m_config(std::move(config)) {}

TaskLoop::~TaskLoop() = default;

void TaskLoop::stop() {
    m_stop.store(true);
    if (m_parts.robot) {
        m_parts.robot->stop(); // reaches the driver directly, whatever the loop is doing
    }
    if (m_parts.cancelModuleCalls) {
        m_parts.cancelModuleCalls(); // a VLM request in flight ends now, not at its timeout
    }
}

RunResult TaskLoop::run(const std::string& goal) {
    m_started = std::chrono::steady_clock::now();
    Run run(m_parts.knowledge ? *m_parts.knowledge : KnowledgeBase::builtIn());
    run.goal = goal;
    if (!m_parts.camera || !m_parts.detector || !m_parts.perception || !m_parts.planner ||
        !m_parts.robot || (m_config.useValidator && !m_parts.validator)) {
        return finish(run, {RunOutcome::PlannerError, "the loop is missing a module; this is a "
                                                      "bug in the program that built it"});
    }
    ApprovalGate& gate = m_parts.gate ? *m_parts.gate : m_autonomous;
    run.askBeforeGivingUp = gate.mode() != ApprovalMode::Autonomous;
    if (m_parts.resumeModuleCalls) {
        m_parts.resumeModuleCalls(); // a stop of an earlier run cancelled them
    }
    qCInfo(lcLoop, "run started: \"%s\" on %s (at most %d steps)", goal.c_str(),
           m_parts.robot->description().c_str(), m_config.maxSteps);
    notify([&](LoopObserver& o) { o.onStarted(goal, m_config, gate.mode()); });
    m_parts.detector->setGoal(goal);
    m_parts.detector->setCancelFlag(&m_stop);

    // G_0 = ScenePerception(I_0, g)
    if (auto end = perceive(run)) {
        return finish(run, *end);
    }
    while (true) {
        if (auto end = limitReached(run)) {
            return finish(run, *end);
        }
        // (P_E, g_E, P_C, g_C) = TaskPlanner(G_t, g, F_t), checked by self-reflection
        const bool planned = run.replan || !run.plan;
        if (planned) {
            if (auto end = planAndVerify(run)) {
                return finish(run, *end);
            }
        }
        if (auto end = limitReached(run)) {
            return finish(run, *end);
        }
        // p_t: the first step of the explore stage, else of the complete stage
        StepProposal proposal = propose(run);
        if (!planned && blockingFinding(proposal.findings, proposal.stage)) {
            // A plan kept from an earlier step no longer fits the scene: the step never
            // reaches the robot. With a validator, plan again (a new plan whose first step
            // still breaks a rule ends the run). Without one (the ablation runs its plan
            // open-loop), the step is refused and the plan goes on without it.
            if (m_config.useValidator) {
                run.replan = true;
            } else if (auto end = refuseStep(
                           run, proposal, proposal.step,
                           blockingFinding(proposal.findings, proposal.stage)->message)) {
                return finish(run, *end);
            }
            continue;
        }
        ++run.proposals;
        proposal.twin = forecast(run, proposal.step);
        notify([&](LoopObserver& o) { o.onProposal(proposal); });
        // The approval gate: nothing moves that it did not let through.
        GateResult let = passGate(run, proposal);
        if (let.end) {
            return finish(run, *let.end);
        }
        if (m_stop.load()) {
            continue; // reported at the top
        }
        if (!run.givingUp.empty() &&
            (let.toRun.empty() || let.decision == StepDecision::Autonomous)) {
            // Skipped, or let through without the operator (the approval rule did not cover
            // this step): the planner gives up as it would have.
            return finish(run, End{RunOutcome::GaveUp,
                                   "gave up: " + run.givingUp +
                                       (let.toRun.empty() ? " (the operator agreed)" : "")});
        }
        if (let.toRun.empty()) {
            record(run, {.index = proposal.index,
                         .step = proposal.step,
                         .stage = proposal.stage,
                         .subGoal = proposal.subGoal,
                         .decision = let.decision,
                         .result = {PrimitiveOutcome::Failed, "skipped by the operator"}});
            run.feedback.reset();
            run.lastStep.reset();
            run.replan = true;
            continue;
        }
        // Safety, in every mode (no ablation and no backend removes it): the step about to run,
        // the planner's or the operator's, is checked against the scene as the camera shows it
        // now, with what the gripper holds; a step that breaks a rule never reaches the robot.
        if (const std::string why = refusal(run, let.toRun.front()); !why.empty()) {
            if (auto end = refuseStep(run, proposal, let.toRun.front(), why)) {
                return finish(run, *end);
            }
            continue;
        }
        run.refusedInARow = 0;
        // Robot.execute(p_t), then G_t+1 and F_t = ExecutionValidator(G_t, G_t+1, p_t, g_t)
        StepRecord step{proposal.index,   let.toRun.front(), proposal.stage,
                        proposal.subGoal, let.decision,      {},
                        std::nullopt,     std::nullopt,      std::nullopt};
        // The forecast of the step that runs: the proposal's, or a new one for the operator's.
        step.twin = step.step == proposal.step ? proposal.twin : forecast(run, step.step);
        if (auto end = execute(run, step)) {
            return finish(run, *end);
        }
        if (auto end = validate(run, proposal, step)) {
            return finish(run, *end);
        }
        if (auto end = advance(run, proposal, step.step)) {
            return finish(run, *end);
        }
    }
}

std::optional<TaskLoop::End> TaskLoop::limitReached(const Run& run) const {
    if (m_stop.load()) {
        return End{RunOutcome::Stopped, "stopped by the operator"};
    }
    if (run.result.steps >= m_config.maxSteps) {
        return End{RunOutcome::StepLimit,
                   "the step limit (" + std::to_string(m_config.maxSteps) + ") was reached"};
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - m_started).count();
    if (elapsed > m_config.timeLimitSeconds) {
        return End{RunOutcome::TimeLimit, "the time limit was reached"};
    }
    return std::nullopt;
}

SceneGraph TaskLoop::corrected(Run& run) {
    SceneGraph believed = run.belief.graph();
    if (!m_parts.corrections) {
        run.obstacles.annotate(believed);
        return believed;
    }
    // Not a structured binding: clang 14 (the fuzz and sanitizer builds) cannot capture one.
    const auto current = m_parts.corrections->get();
    const int version = current.first;
    const auto& list = current.second;
    if (version != run.correctionsVersion) {
        run.correctionsVersion = version;
        notify([&](LoopObserver& o) { o.onCorrections(list); });
    }
    SceneGraph g = list.empty() ? believed : applyCorrections(believed, list);
    run.obstacles.annotate(g);
    return g;
}

void TaskLoop::believe(Run& run) {
    run.belief.observe(run.perceived, run.frame, run.held, run.unobserved);
    run.unobserved.clear();
    const SceneGraph believed = run.belief.graph();
    notify([&](LoopObserver& o) { o.onBelieved(believed); });
    run.graph = corrected(run);
}

std::optional<TaskLoop::End> TaskLoop::perceive(Run& run) {
    try {
        run.frame = m_parts.camera->capture();
        run.detections = m_parts.detector->detect(run.frame);
        notify([&](LoopObserver& o) { o.onFrame(run.frame, run.detections); });
        run.perceived = m_parts.perception->perceive(run.frame, run.detections, run.goal);
        ++run.result.perceptionCalls;
        notify([&](LoopObserver& o) { o.onPerceived(run.perceived); });
        believe(run);
        notify([&](LoopObserver& o) { o.onGraph(run.graph); });
        return std::nullopt;
    } catch (const std::exception& e) {
        if (m_stop.load()) {
            return End{RunOutcome::Stopped, "stopped by the operator while perceiving"};
        }
        qCWarning(lcLoop, "perception failed: %s", e.what());
        return End{RunOutcome::PerceptionError,
                   std::string("no scene graph could be made: ") + e.what()};
    }
}

std::vector<PlanFinding> TaskLoop::verify(const Run& run) const {
    if (!m_config.selfReflection) {
        return {};
    }
    const SceneGraph believed =
        withHeld(m_parts.believedGraph ? m_parts.believedGraph() : run.graph, run.held);
    return verifyPlan(believed, run.held, run.plan->plan);
}

std::optional<TaskLoop::End> TaskLoop::planAndVerify(Run& run) {
    if (m_parts.corrections && m_parts.corrections->get().first != run.correctionsVersion) {
        // Corrected since the last frame (at the approval gate): the planner sees it now.
        run.graph = corrected(run);
        notify([&](LoopObserver& o) { o.onGraph(run.graph); });
    }
    try {
        PlannerInput input{run.graph,    run.goal,         run.held, run.feedback,
                           run.lastStep, run.operatorNote, {},       {}};
        input.frame = run.frame;
        input.detections = run.detections;
        run.plan = m_parts.planner->plan(input);
    } catch (const std::exception& e) {
        if (m_stop.load()) { // the stop cancelled the planner's VLM call
            return End{RunOutcome::Stopped, "stopped by the operator while planning"};
        }
        qCWarning(lcLoop, "the planner failed: %s", e.what());
        return End{RunOutcome::PlannerError, e.what()};
    }
    ++run.result.plannerCalls;
    run.operatorNote.clear();
    if (run.plan->gaveUp && run.askBeforeGivingUp && run.lastStep && run.feedback &&
        run.feedback->verdict == Verdict::No) {
        // Ask the operator instead of ending: the step that kept failing, once more. Approve
        // (or edit it) to go on trying; skip it to end the run as gave_up. (A plan that goes
        // round in a cycle gives up without asking: there is no failing step to retry.)
        run.givingUp = run.plan->impossibleReason;
        qCInfo(lcLoop, "the planner would give up (%s): asking the operator", run.givingUp.c_str());
        run.plan->gaveUp = false;
        run.plan->impossible = false;
        run.plan->plan.explore.reset();
        run.plan->plan.complete =
            StagePlan{"The planner would give up: " + run.givingUp +
                          ". Approve to try again, edit the step, or skip it to end the run",
                      {*run.lastStep}};
    } else {
        run.givingUp.clear();
    }
    const auto findings = verify(run);
    notify([&](LoopObserver& o) { o.onPlan(*run.plan, findings); });
    if (run.plan->gaveUp) {
        return End{RunOutcome::GaveUp, "gave up: " + run.plan->impossibleReason};
    }
    // The closed loop's own check (with a validator; the baselines judge as they judge): a
    // verdict on the whole goal, reached or impossible, stands only when a second frame agrees
    // (one frame's mistake, a label confused or an object missed, decides neither).
    // "Impossible" because something is nowhere to be seen takes two more looks: a detector may
    // miss a plate in two frames running, and the run would end on it.
    const bool confirming = m_config.confirmGoal && m_config.useValidator;
    if (run.plan->impossible) {
        if (confirming && run.impossibleLooks < kImpossibleLooks) {
            return confirmGoal(run);
        }
        const std::string agreed =
            run.impossibleLooks == 0 ? std::string()
            : run.impossibleLooks == 1
                ? " (a second look agrees)"
                : " (" + std::to_string(run.impossibleLooks) + " more looks agree)";
        return End{RunOutcome::Impossible, run.plan->impossibleReason + agreed};
    }
    if (run.plan->plan.isDone()) {
        if (confirming && !run.confirmingGoal) {
            return confirmGoal(run);
        }
        return End{RunOutcome::Success,
                   "the planner judges the goal reached" +
                       std::string(run.confirmingGoal ? " (a second look agrees)" : "")};
    }
    if (run.planRanToEnd && !m_config.useValidator && !m_config.planAgainAfterPlan) {
        return End{RunOutcome::GaveUp,
                   "the plan ran to its end and the goal does not hold yet; without the "
                   "execution validator the run is not planned again"};
    }
    if (const PlanFinding* f = blockingFinding(findings, *run.plan->plan.activeStage())) {
        // Safety: a step that breaks a rule never reaches the robot.
        return End{RunOutcome::PlannerError,
                   "the next step breaks a rule and was not executed: " + f->message};
    }
    return std::nullopt;
}

StepProposal TaskLoop::propose(const Run& run) const {
    const StageKind stage = *run.plan->plan.activeStage();
    const StagePlan& stagePlan = *run.plan->plan.stage(stage);
    StepProposal proposal{run.result.steps + 1,
                          stagePlan.steps.front(),
                          stage,
                          stagePlan.subGoal,
                          {},
                          run.proposals + 1,
                          std::nullopt};
    proposal.findings = verify(run);
    return proposal;
}

void TaskLoop::dropFirstStep(Run& run, StageKind stage) {
    auto& slot = stage == StageKind::Explore ? run.plan->plan.explore : run.plan->plan.complete;
    if (slot && !slot->steps.empty()) {
        slot->steps.erase(slot->steps.begin());
    }
    if (slot && slot->steps.empty()) {
        slot.reset(); // the stage is used up
    }
}

void TaskLoop::record(Run& run, const StepRecord& step) {
    run.result.history.push_back(step);
    notify([&](LoopObserver& o) { o.onExecuted(step); });
}

RunResult TaskLoop::finish(Run& run, End end) {
    if (m_parts.detector) {
        m_parts.detector->setCancelFlag(nullptr); // the flag is this loop's
    }
    run.result.outcome = end.outcome;
    run.result.message = std::move(end.message);
    run.result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - m_started).count();
    qCInfo(lcLoop, "run finished: %s (%s) after %d steps, %d planner and %d validator calls",
           std::string(nameOf(run.result.outcome)).c_str(), run.result.message.c_str(),
           run.result.steps, run.result.plannerCalls, run.result.validatorCalls);
    notify([&](LoopObserver& o) { o.onFinished(run.result); });
    return run.result;
}

SceneGraph TaskLoop::safetyGraph(const Run& run) const {
    // What the camera shows now (with the operator's corrections), and beyond it what the
    // planner remembers (objects inside closed containers), so that a remembered object is
    // known but cannot be grasped while its container is shut.
    SceneGraph g = run.graph;
    if (m_parts.believedGraph) {
        const SceneGraph believed = m_parts.believedGraph();
        for (const auto& n : believed.nodes) {
            if (!g.contains(n.id)) {
                g.nodes.push_back(n);
            }
        }
        for (const auto& e : believed.edges) {
            if (std::find(g.edges.begin(), g.edges.end(), e) == g.edges.end() &&
                g.contains(e.from) && g.contains(e.to)) {
                g.edges.push_back(e);
            }
        }
    }
    return withHeld(std::move(g), run.held);
}

std::string TaskLoop::refusal(const Run& run, const Action& step) const {
    if (const auto problems = step.problems(); !problems.empty()) {
        return "the step \"" + toText(step) + "\" is malformed: " + problems.front();
    }
    DualStagePlan one;
    one.complete = StagePlan{"", {step}};
    for (const auto& f : verifyPlan(safetyGraph(run), run.held, one)) {
        if (blocksStep(f) && f.step == 0) {
            return f.message;
        }
    }
    return {};
}

std::optional<TaskLoop::End> TaskLoop::refuseStep(Run& run, const StepProposal& proposal,
                                                  const Action& step, const std::string& why) {
    qCInfo(lcLoop, "step %d refused by the plan verifier: %s", proposal.index, why.c_str());
    record(run, {.index = proposal.index,
                 .step = step,
                 .stage = proposal.stage,
                 .subGoal = proposal.subGoal,
                 .decision = StepDecision::Refused,
                 .result = {PrimitiveOutcome::Failed, "refused by the plan verifier: " + why}});
    if (++run.refusedInARow >= m_config.maxRefusalsInARow) {
        return End{RunOutcome::PlannerError,
                   "the plan verifier refused " + std::to_string(run.refusedInARow) +
                       " steps in a row; nothing of them was executed. The last: " + why};
    }
    if (m_config.useValidator) {
        // The planner hears why, as a "no" about the step, and plans again.
        run.feedback = Feedback::no(ReasonCategory::PlanLogic, "refused before it ran: " + why);
        run.lastStep = step;
        run.replan = true;
        return std::nullopt;
    }
    // Open-loop (the ablation without a validator, the baselines): the plan goes on without
    // the step; when it runs out, look again and ask the planner.
    if (run.plan && step == proposal.step) {
        dropFirstStep(run, proposal.stage);
    }
    if (!run.plan || run.plan->plan.isDone()) {
        run.planRanToEnd = true;
        if (auto end = perceive(run)) {
            return end;
        }
        run.replan = true;
    } else if (m_config.openLoopReplan) {
        run.replan = true;
    }
    return std::nullopt;
}

TaskLoop::GateResult TaskLoop::passGate(Run& run, const StepProposal& proposal) {
    GateResult out{{proposal.step}, StepDecision::Autonomous, std::nullopt};
    if (m_stop.load()) { // a stop is no decision of the gate's
        out.end = End{RunOutcome::Stopped, "stopped by the operator"};
        return out;
    }
    ApprovalGate& gate = m_parts.gate ? *m_parts.gate : m_autonomous;
    const Decision d = gate.decide(proposal, m_stop);
    if (!d.automatic) {
        // A decision nobody made (no approval was due) is not an event: the executed step
        // says "autonomous".
        notify([&](LoopObserver& o) { o.onDecision(proposal, d); });
        out.decision = stepDecisionOf(d.kind);
    }
    switch (d.kind) {
    case Decision::Kind::Approve:
        break;
    case Decision::Kind::Edit:
    case Decision::Kind::Replace:
    case Decision::Kind::Insert: // the operator's step runs first; the planner plans again
        out.toRun = {d.action};
        break;
    case Decision::Kind::Skip:
        out.toRun.clear();
        break;
    case Decision::Kind::Stop:
        m_stop.store(true);
        m_parts.robot->stop();
        out.end = End{RunOutcome::Stopped, "stopped by the operator at the approval gate"};
        return out;
    }
    if (d.kind != Decision::Kind::Approve && !d.automatic) {
        run.operatorNote =
            "The operator chose " + std::string(nameOf(d.kind)) + " for step " +
            toText(proposal.step) +
            (out.toRun.empty() ? std::string() : "; ran " + toText(out.toRun.front())) +
            (d.note.empty() ? std::string() : ": " + d.note);
    }
    return out;
}

PrimitiveRequest TaskLoop::requestFor(const Run& run, const Action& step,
                                      std::string& noAim) const {
    // The nodes the robot acts on: what the camera sees now, else where the planner remembers
    // the object (inside a drawer the one above it hides): a robot reaches to where it was seen.
    SceneGraph believed;
    if (m_parts.believedGraph) {
        believed = m_parts.believedGraph();
    }
    auto nodeOf = [&](const std::string& id) -> const SceneNode* {
        const SceneNode* n = run.graph.node(id);
        return n ? n : believed.node(id);
    };
    PrimitiveRequest request{.action = step};
    if (const SceneNode* n = nodeOf(step.object.id)) {
        request.object = *n;
    }
    const bool seen = run.graph.contains(step.object.id);
    for (const SceneEdge& e : (seen ? run.graph : believed).edges) {
        if (e.from == step.object.id && e.relation == Relation::Inside) {
            if (const SceneNode* c = nodeOf(e.to)) {
                request.container = *c;
            }
        }
    }
    if (const SceneNode* n = nodeOf(step.target.id)) {
        request.target = *n;
    }
    for (const SceneNode& n : run.graph.nodes) {
        if (const auto box = nodeExtent(n); box && n.id != run.held) {
            request.tallestTop = std::max(request.tallestTop.value_or(box->max[2]), box->max[2]);
        }
    }
    request.scene = std::make_shared<const SceneGraph>(safetyGraph(run));
    request.keepClearOf = run.obstacles.blockerOf(subjectOf(step));
    if (step.spot) {
        std::string why;
        auto aim = aimPoint(*step.spot, run.graph, step.object.id, step.target.id, &why);
        if (!aim) {
            aim = aimPoint(*step.spot, believed, step.object.id, step.target.id, &why);
        }
        if (aim) {
            request.aim = Position3{(*aim)[0], (*aim)[1], (*aim)[2]};
        } else {
            noAim = "the place " + step.spot->text() + " is not known: " + why + "; nothing moved";
        }
    }
    return request;
}

std::optional<TwinForecast> TaskLoop::forecast(const Run& run, const Action& step) const {
    if (!m_parts.twin || !m_config.previewSteps) {
        return std::nullopt;
    }
    TwinForecast f;
    try {
        std::string noAim;
        const PrimitiveRequest request = requestFor(run, step, noAim);
        if (!noAim.empty()) {
            f.ran = true;
            f.message = noAim;
            return f;
        }
        f = m_parts.twin->preview(safetyGraph(run), request, run.held);
    } catch (const std::exception& e) {
        f = TwinForecast{};
        f.error = e.what();
    }
    return f;
}

std::optional<TaskLoop::End> TaskLoop::execute(Run& run, StepRecord& step) {
    if (const auto problems = step.step.problems(); !problems.empty()) {
        return End{RunOutcome::PlannerError,
                   "the step \"" + toText(step.step) + "\" was not executed: " + problems.front()};
    }
    std::string noAim;
    const PrimitiveRequest request = requestFor(run, step.step, noAim);
    qCInfo(lcLoop, "step %d: %s (%s)", step.index, toText(step.step).c_str(),
           std::string(nameOf(step.decision)).c_str());
    try {
        step.result = noAim.empty() ? m_parts.robot->execute(request)
                                    : PrimitiveResult{PrimitiveOutcome::Failed, noAim, 0.0, false};
    } catch (const std::exception& e) {
        // A driver that throws has lost track of the arm: a fault, and nothing more moves.
        step.result = {PrimitiveOutcome::Fault, std::string("the robot driver failed: ") + e.what(),
                       0.0, false};
    }
    ++run.result.steps;
    if (step.result.stoppedAt) {
        if (auto end = afterProtectiveStop(run, step, request)) {
            return end;
        }
    }
    run.unobserved.push_back(
        BeliefStep{step.step, step.result.outcome == PrimitiveOutcome::Succeeded});
    qCInfo(lcLoop, "step %d %s: %s", step.index, std::string(nameOf(step.result.outcome)).c_str(),
           step.result.message.c_str());
    if (step.result.outcome == PrimitiveOutcome::Succeeded) {
        run.obstacles.cleared(subjectOf(step.step));
        if (step.step.primitive == Primitive::Grasp) {
            run.obstacles.taken(step.step.object.id); // the plan moves it out of the way
            run.held = step.step.object.id;
        } else if (step.step.primitive == Primitive::Place) {
            run.held.clear();
        }
    } else if (step.result.outcome == PrimitiveOutcome::Failed && !run.held.empty() &&
               !m_parts.robot->state().holding) {
        // The gripper's own sensor: a step that failed may still have emptied the gripper (the
        // object slipped out on the way); what it held is wherever the camera shows it now.
        run.held.clear();
    }
    if (step.result.outcome == PrimitiveOutcome::Stopped) {
        record(run, step);
        return End{RunOutcome::Stopped, "stopped by the operator during " + toText(step.step)};
    }
    if (step.result.outcome == PrimitiveOutcome::Fault) {
        record(run, step);
        return End{RunOutcome::RobotFault, step.result.message};
    }
    return std::nullopt;
}

std::optional<TaskLoop::End> TaskLoop::afterProtectiveStop(Run& run, StepRecord& step,
                                                           const PrimitiveRequest& request) {
    // The robot says where it stopped; the scene graph the step was planned on says what stood
    // there. What the step was about is then marked blocked by it, for the planner to clear.
    std::string obstacle =
        Obstacles::at(m_parts.twin, safetyGraph(run), request, run.held, *step.result.stoppedAt);
    if (obstacle.empty()) { // nothing at the joints it stopped at: what the preview foresaw
        obstacle =
            Obstacles::foreseen(step.twin ? &*step.twin : nullptr, safetyGraph(run), run.held);
    }
    const std::string subject = subjectOf(step.step);
    qCWarning(lcLoop, "step %d: protective stop (%s)", step.index,
              obstacle.empty() ? "nothing in the scene graph there" : obstacle.c_str());
    if (!obstacle.empty()) {
        step.result.message += "; by the scene graph, the arm met " + obstacle + " there";
    }
    if (step.result.outcome != PrimitiveOutcome::Failed) {
        return std::nullopt; // a fault ends the run as it is
    }
    if (obstacle.empty()) {
        // Once, with a twin to explain the next: the camera looks again before the next step
        // (what the arm held or met may show now: a neighbour taken instead, a lid knocked).
        if (m_parts.twin && run.unexplainedStops++ == 0) {
            step.result.message += "; the scene graph shows nothing the arm could have met "
                                   "there: the camera looks again before the next step";
            return std::nullopt;
        }
        record(run, step);
        return End{RunOutcome::RobotFault,
                   step.result.message +
                       "; the scene graph shows nothing the arm could have met there" +
                       (run.unexplainedStops > 1 ? ", a second time this run" : "") +
                       ": inspect the arm and the scene before running again"};
    }
    if (!run.obstacles.remember(subject, obstacle, safetyGraph(run))) {
        // The arm is sound (it backed off); the plan could not get it past what it met.
        record(run, step);
        return End{RunOutcome::GaveUp,
                   step.result.message + ", a second time on the way to " + subject +
                       ": the way was not cleared, so the run ends before the arm is sent into " +
                       obstacle + " again"};
    }
    run.graph = corrected(run);
    return std::nullopt;
}

std::optional<TaskLoop::End> TaskLoop::validate(Run& run, const StepProposal& proposal,
                                                StepRecord& step) {
    run.feedback.reset();
    if (m_config.useValidator) {
        const SceneGraph before = run.graph;
        if (auto end = perceive(run)) {
            record(run, step); // it ran: the record says so even when no graph follows
            return end;
        }
        std::vector<Action> remaining;
        if (step.step == proposal.step) {
            const StagePlan& stagePlan = *run.plan->plan.stage(proposal.stage);
            remaining.assign(stagePlan.steps.begin() + 1, stagePlan.steps.end());
        }
        // The gripper's own sensor, after a step that ran, failed or not: an object the camera
        // does not see after a failed GRASP is not thereby lifted.
        const std::optional<bool> holding = step.result.outcome == PrimitiveOutcome::Succeeded ||
                                                    step.result.outcome == PrimitiveOutcome::Failed
                                                ? std::optional(m_parts.robot->state().holding)
                                                : std::nullopt;
        ValidationInput input;
        input.before = before;
        input.after = run.graph;
        input.step = step.step;
        input.subGoal = proposal.subGoal;
        input.stage = proposal.stage;
        input.remaining = remaining;
        input.holdingAfter = holding;
        if (step.result.outcome == PrimitiveOutcome::Succeeded ||
            step.result.outcome == PrimitiveOutcome::Failed) {
            input.robotSucceeded = step.result.outcome == PrimitiveOutcome::Succeeded;
            input.robotReport = step.result.message;
            input.protectiveStop = step.result.stoppedAt.has_value();
        }
        Feedback f;
        if (auto end = judge(run, step, input, f)) {
            return end;
        }
        if (f.verdict == Verdict::CannotTell) {
            if (auto end = lookAgain(run, proposal, step, input, f)) {
                return end;
            }
        }
        noticeTakenInstead(run, step, before, f);
        qCInfo(lcLoop, "feedback on step %d: %s %s", step.index,
               std::string(nameOf(f.verdict)).c_str(), f.text.c_str());
        step.feedback = f;
        run.feedback = f;
        notify([&](LoopObserver& o) { o.onFeedback(f); });
    }
    if (step.twin) {
        // What happened: the primitive succeeded and, with a validator, it said yes.
        const bool happened = step.result.outcome == PrimitiveOutcome::Succeeded &&
                              (!step.feedback || step.feedback->verdict == Verdict::Yes);
        step.twinMatched = tallyTwin(run.result.twin, *step.twin, happened);
    }
    run.lastStep = step.step;
    record(run, step);
    return std::nullopt;
}

void TaskLoop::noticeTakenInstead(Run& run, const StepRecord& step, const SceneGraph& before,
                                  const Feedback& f) {
    // A GRASP the gripper says took something, which the camera says left the object asked
    // for where it was: the fingers took a neighbour, and that is what the gripper holds now.
    if (step.step.primitive != Primitive::Grasp || f.verdict != Verdict::No ||
        step.result.outcome != PrimitiveOutcome::Succeeded || !m_parts.robot->state().holding) {
        return;
    }
    const KnowledgeBase& kb = m_parts.knowledge ? *m_parts.knowledge : KnowledgeBase::builtIn();
    if (const auto taken = takenInstead(before, run.graph, step.step.object.id, kb)) {
        qCInfo(lcLoop, "step %d: the gripper holds %s, not %s", step.index, taken->c_str(),
               step.step.object.id.c_str());
        run.held = *taken;
        if (const SceneNode* n = before.node(*taken)) {
            // Where it was taken from, so that the planner can put it back there.
            SceneNode held = *n;
            for (const SceneEdge& e : before.edges) {
                if (e.from == *taken &&
                    (e.relation == Relation::On || e.relation == Relation::Inside)) {
                    held.attributes["taken_from"] =
                        (e.relation == Relation::Inside ? "in " : "on ") + e.to;
                }
            }
            run.belief.holdsInstead(held);
            run.graph = corrected(run);
        }
    }
}

std::optional<TaskLoop::End> TaskLoop::judge(Run& run, StepRecord& step,
                                             const ValidationInput& input, Feedback& f) {
    try {
        f = m_parts.validator->validate(input);
    } catch (const std::exception& e) {
        // An error is never a verdict: the step is recorded as it ran, and the run ends before
        // the next motion.
        record(run, step);
        if (m_stop.load()) {
            return End{RunOutcome::Stopped, "stopped by the operator while validating"};
        }
        qCWarning(lcLoop, "the validator failed: %s", e.what());
        return End{RunOutcome::ValidatorError, e.what()};
    }
    ++run.result.validatorCalls;
    return std::nullopt;
}

std::optional<TaskLoop::End> TaskLoop::lookAgain(Run& run, const StepProposal& proposal,
                                                 StepRecord& step, ValidationInput& input,
                                                 Feedback& f) {
    ApprovalGate& gate = m_parts.gate ? *m_parts.gate : m_autonomous;
    int looks = 1;
    while (f.verdict == Verdict::CannotTell) {
        notify([&](LoopObserver& o) { o.onFeedback(f); }); // the session records each one
        if (looks >= std::max(1, m_config.maxLooks)) {
            VerdictQuestion q{step.index,
                              step.step,
                              proposal.subGoal,
                              "Did " + toText(step.step) + " work?",
                              f.text,
                              {},
                              looks};
            for (const std::string& id : {step.step.object.id, step.step.target.id}) {
                if (!id.empty()) {
                    q.objects.push_back(id);
                }
            }
            notify([&](LoopObserver& o) { o.onQuestion(q); });
            const std::optional<OperatorVerdict> answer = gate.askVerdict(q, m_stop);
            if (m_stop.load() || !answer) {
                step.feedback = f;
                record(run, step);
                if (m_stop.load()) {
                    return End{RunOutcome::Stopped, "stopped by the operator while asked"};
                }
                return End{RunOutcome::Uncertain, "cannot tell whether " + toText(step.step) +
                                                      " worked after " + std::to_string(looks) +
                                                      " looks (" + f.text +
                                                      "); nobody was there to ask"};
            }
            notify([&](LoopObserver& o) { o.onAnswer(q, *answer); });
            if (*answer == OperatorVerdict::Yes) {
                f = Feedback::yes(input.remaining.empty(),
                                  toText(step.step) + ": the operator saw it work");
                return std::nullopt;
            }
            if (*answer == OperatorVerdict::No) {
                f = Feedback::no(ReasonCategory::PrimitiveFailed,
                                 toText(step.step) + ": the operator saw it fail");
                return std::nullopt;
            }
            // Not sure: one more look, then the question again.
        }
        ++looks;
        qCInfo(lcLoop, "step %d: cannot tell (%s); looking again (look %d)", step.index,
               f.text.c_str(), looks);
        if (auto end = perceive(run)) {
            record(run, step);
            return end;
        }
        input.after = run.graph;
        input.look = looks;
        if (auto end = judge(run, step, input, f)) {
            return end;
        }
    }
    return std::nullopt;
}

std::optional<TaskLoop::End> TaskLoop::confirmGoal(Run& run) {
    // One frame may show a goal that does not hold, or hide what the goal needs (a detector's
    // mistake): a second frame, and the planner asked again, must agree before the run ends.
    qCInfo(lcLoop, "the planner judges the goal %s: looking again before the run ends on it",
           run.plan->impossible ? "impossible" : "reached");
    if (auto end = perceive(run)) {
        return end;
    }
    const bool impossible = run.plan->impossible;
    const auto was = std::pair(run.confirmingGoal, run.impossibleLooks);
    if (impossible) {
        ++run.impossibleLooks;
    } else {
        run.confirmingGoal = true;
    }
    auto end = planAndVerify(run);
    std::tie(run.confirmingGoal, run.impossibleLooks) = was;
    return end;
}

std::optional<TaskLoop::End> TaskLoop::advance(Run& run, const StepProposal& proposal,
                                               const Action& step) {
    if (!m_config.useValidator && m_config.openLoopReplan) {
        // The VILA baseline: no feedback, but a new image and a new plan after every step.
        if (auto end = perceive(run)) {
            return end;
        }
        run.replan = true;
        return std::nullopt;
    }
    if (m_config.useValidator && m_config.replan == ReplanPolicy::EveryStep) {
        run.replan = true; // Algorithm 1: the planner is asked after every step
        return std::nullopt;
    }
    // The plan is kept: without a validator it runs on to its end, and only then is the scene
    // looked at and the planner asked again; under OnChange it is kept until a "no", a step
    // other than planned, or a used-up stage.
    const bool asPlanned = step == proposal.step;
    const bool no = run.feedback && run.feedback->verdict == Verdict::No;
    if (asPlanned) {
        dropFirstStep(run, proposal.stage);
    }
    const bool stageUsedUp = !run.plan->plan.stage(proposal.stage);
    run.replan =
        !asPlanned || no || (m_config.useValidator && stageUsedUp) || run.plan->plan.isDone();
    if (!m_config.useValidator && run.plan->plan.isDone()) {
        run.planRanToEnd = true;
        return perceive(run);
    }
    return std::nullopt;
}

} // namespace evlm
