#include "engine/taskloop.h"

#include <algorithm>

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
    }
    return "stopped";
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

namespace {

/// The camera rarely sees what the gripper holds (it is lifted out of view), yet a plan may
/// name it: the verifier checks plans against the graph plus the held object.
SceneGraph withHeld(SceneGraph g, const std::string& held) {
    if (!held.empty() && !g.contains(held)) {
        g.nodes.push_back({held, "held_object", "", {}, {}, {}, {}, {}});
    }
    return g;
}

} // namespace

TaskLoop::TaskLoop(LoopParts parts, LoopConfig config)
    : m_parts(std::move(parts))
    , m_config(std::move(config)) {}

void TaskLoop::stop() {
    m_stop.store(true);
    if (m_parts.robot) {
        m_parts.robot->stop(); // reaches the driver directly, whatever the loop is doing
    }
}

bool TaskLoop::needsApproval(const Action& step) const {
    switch (m_config.approval) {
    case ApprovalMode::Autonomous:
        return false;
    case ApprovalMode::EveryStep:
        return true;
    case ApprovalMode::MarkedObjects:
        return m_config.markedObjects.count(step.object.id) > 0 ||
               m_config.markedObjects.count(step.target.id) > 0;
    }
    return true;
}

std::optional<RunOutcome> TaskLoop::limitReached(int steps) const {
    if (m_stop.load()) {
        return RunOutcome::Stopped;
    }
    if (steps >= m_config.maxSteps) {
        return RunOutcome::StepLimit;
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - m_started).count();
    if (elapsed > m_config.timeLimitSeconds) {
        return RunOutcome::TimeLimit;
    }
    return std::nullopt;
}

RunResult TaskLoop::run(const std::string& goal) {
    m_started = std::chrono::steady_clock::now();
    RunResult result;
    auto finish = [&](RunOutcome outcome, std::string message) {
        result.outcome = outcome;
        result.message = std::move(message);
        result.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - m_started).count();
        notify([&](LoopObserver& o) { o.onFinished(result); });
        return result;
    };
    if (!m_parts.camera || !m_parts.detector || !m_parts.perception || !m_parts.planner ||
        !m_parts.robot || (m_config.useValidator && !m_parts.validator) ||
        (m_config.approval != ApprovalMode::Autonomous && !m_parts.gate)) {
        return finish(RunOutcome::PlannerError,
                      "the loop is missing a module; this is a bug in the "
                      "program that built it");
    }
    notify([&](LoopObserver& o) { o.onStarted(goal, m_config); });

    Frame frame;
    std::vector<Detection> detections;
    std::string perceptionProblem;
    SceneGraph perceived; // as perception made it, before the operator's corrections
    int correctionsVersion = 0;
    // The perceived graph with the operator's corrections as they stand now.
    auto corrected = [&]() {
        if (!m_parts.corrections) {
            return perceived;
        }
        auto [version, list] = m_parts.corrections->get();
        if (version != correctionsVersion) {
            correctionsVersion = version;
            notify([&](LoopObserver& o) { o.onCorrections(list); });
        }
        return list.empty() ? perceived : applyCorrections(perceived, list);
    };
    // Empty when no graph could be made; perceptionProblem then says why.
    auto perceive = [&]() -> std::optional<SceneGraph> {
        try {
            frame = m_parts.camera->capture();
            detections = m_parts.detector->detect(frame);
            notify([&](LoopObserver& o) { o.onFrame(frame, detections); });
            perceived = m_parts.perception->perceive(frame, detections, goal);
            ++result.perceptionCalls;
            notify([&](LoopObserver& o) { o.onPerceived(perceived); });
            SceneGraph g = corrected();
            notify([&](LoopObserver& o) { o.onGraph(g); });
            return g;
        } catch (const std::exception& e) {
            perceptionProblem = std::string("no scene graph could be made: ") + e.what();
            return std::nullopt;
        }
    };

    auto first = perceive();
    if (!first) {
        return finish(m_stop.load() ? RunOutcome::Stopped : RunOutcome::PerceptionError,
                      m_stop.load() ? "stopped by the operator while perceiving"
                                    : perceptionProblem);
    }
    SceneGraph graph = std::move(*first);
    std::string held;
    std::optional<Feedback> feedback;
    std::optional<Action> lastStep;
    std::string operatorNote;
    std::optional<PlannerOutput> current; // kept between steps under ReplanPolicy::OnChange
    bool replan = true;
    int proposals = 0;

    while (true) {
        if (auto limit = limitReached(result.steps)) {
            return finish(*limit, *limit == RunOutcome::Stopped ? "stopped by the operator"
                                  : *limit == RunOutcome::StepLimit
                                      ? "the step limit (" + std::to_string(m_config.maxSteps) +
                                            ") was reached"
                                      : "the time limit was reached");
        }
        const bool planning = replan || !current;
        if (planning) {
            if (m_parts.corrections && m_parts.corrections->get().first != correctionsVersion) {
                // Corrected since the last frame (at the approval gate): the planner sees it now.
                graph = corrected();
                notify([&](LoopObserver& o) { o.onGraph(graph); });
            }
            try {
                PlannerInput input{graph, goal, held, feedback, lastStep, operatorNote, {}, {}};
                input.frame = frame;
                input.detections = detections;
                current = m_parts.planner->plan(input);
            } catch (const std::exception& e) {
                if (m_stop.load()) { // the stop cancelled the planner's VLM call
                    return finish(RunOutcome::Stopped, "stopped by the operator while planning");
                }
                return finish(RunOutcome::PlannerError, e.what());
            }
            ++result.plannerCalls;
            operatorNote.clear();
            const SceneGraph believed =
                withHeld(m_parts.believedGraph ? m_parts.believedGraph() : graph, held);
            const auto findings = m_config.selfReflection
                                      ? verifyPlan(believed, held, current->plan)
                                      : std::vector<PlanFinding>{};
            notify([&](LoopObserver& o) { o.onPlan(*current, findings); });
            if (current->impossible) {
                return finish(RunOutcome::Impossible, current->impossibleReason);
            }
            if (current->plan.isDone()) {
                return finish(RunOutcome::Success, "the planner judges the goal reached");
            }
            const auto active = current->plan.activeStage();
            for (const auto& f : findings) {
                // left_open is advice about the plan's end (a goal may want something open),
                // not a reason to hold back the step at hand.
                if (f.stage == *active && f.step == 0 && f.rule != VerifierRule::LeftOpen) {
                    // Safety: a step that breaks a rule never reaches the robot.
                    return finish(RunOutcome::PlannerError,
                                  "the next step breaks a rule and was not executed: " + f.message);
                }
            }
        }
        if (auto limit = limitReached(result.steps)) {
            continue; // reported at the top
        }

        const StageKind stage = *current->plan.activeStage();
        const StagePlan& stagePlan = *current->plan.stage(stage);
        StepProposal proposal{
            result.steps + 1, stagePlan.steps.front(), stage, stagePlan.subGoal, {}, ++proposals};
        if (m_config.selfReflection) {
            const SceneGraph believed =
                withHeld(m_parts.believedGraph ? m_parts.believedGraph() : graph, held);
            proposal.findings = verifyPlan(believed, held, current->plan);
            const bool breaks = std::any_of(
                proposal.findings.begin(), proposal.findings.end(), [&](const PlanFinding& f) {
                    return f.stage == stage && f.step == 0 && f.rule != VerifierRule::LeftOpen;
                });
            if (breaks && !planning) {
                // A plan kept from an earlier step no longer fits the scene: the step never
                // reaches the robot. With a validator, plan again (a new plan whose first step
                // still breaks a rule ends the run above). Without one (the ablation runs its
                // plan open-loop), the step is refused and the plan goes on without it.
                if (!m_config.useValidator) {
                    std::string why;
                    for (const auto& f : proposal.findings) {
                        if (f.stage == stage && f.step == 0 && f.rule != VerifierRule::LeftOpen) {
                            why = f.message;
                            break;
                        }
                    }
                    StepRecord refused{
                        proposal.index,
                        proposal.step,
                        stage,
                        proposal.subGoal,
                        "refused",
                        {PrimitiveOutcome::Failed, "refused by the plan verifier: " + why, 0.0, false},
                        std::nullopt};
                    result.history.push_back(refused);
                    notify([&](LoopObserver& o) { o.onExecuted(refused); });
                    StagePlan* s = stage == StageKind::Explore ? &*current->plan.explore
                                                               : &*current->plan.complete;
                    s->steps.erase(s->steps.begin());
                    if (s->steps.empty()) {
                        (stage == StageKind::Explore ? current->plan.explore
                                                     : current->plan.complete)
                            .reset();
                    }
                    --proposals;
                    if (current->plan.isDone()) {
                        auto now = perceive();
                        if (!now) {
                            return finish(m_stop.load() ? RunOutcome::Stopped
                                                        : RunOutcome::PerceptionError,
                                          m_stop.load() ? "stopped by the operator while perceiving"
                                                        : perceptionProblem);
                        }
                        graph = std::move(*now);
                        replan = true;
                    }
                    continue;
                }
                replan = true;
                --proposals;
                continue;
            }
        }
        notify([&](LoopObserver& o) { o.onProposal(proposal); });

        std::vector<Action> toRun{proposal.step};
        std::string decisionName = "autonomous";
        if (needsApproval(proposal.step)) {
            const Decision d = m_parts.gate->decide(proposal, m_stop);
            notify([&](LoopObserver& o) { o.onDecision(proposal, d); });
            decisionName = d.automatic ? "autonomous" : std::string(nameOf(d.kind));
            switch (d.kind) {
            case Decision::Kind::Approve:
                break;
            case Decision::Kind::Edit:
            case Decision::Kind::Replace:
                toRun = {d.action};
                break;
            case Decision::Kind::Insert:
                toRun = {d.action};
                break;
            case Decision::Kind::Skip:
                toRun.clear();
                break;
            case Decision::Kind::Stop:
                m_stop.store(true);
                if (m_parts.robot) {
                    m_parts.robot->stop();
                }
                return finish(RunOutcome::Stopped, "stopped by the operator at the approval gate");
            }
            if (d.kind != Decision::Kind::Approve && !d.automatic) {
                operatorNote = "The operator chose " + decisionName + " for step " +
                               toText(proposal.step) +
                               (toRun.empty() ? std::string() : "; ran " + toText(toRun.front())) +
                               (d.note.empty() ? std::string() : ": " + d.note);
            }
            if (m_stop.load()) {
                continue;
            }
        }
        if (toRun.empty()) {
            StepRecord skipped{
                proposal.index, proposal.step,
                stage,          proposal.subGoal,
                decisionName,   {PrimitiveOutcome::Failed, "skipped by the operator", 0.0, false},
                std::nullopt};
            result.history.push_back(skipped);
            notify([&](LoopObserver& o) { o.onExecuted(skipped); });
            feedback.reset();
            lastStep.reset();
            replan = true;
            continue;
        }

        const Action step = toRun.front();
        if (const auto problems = step.problems(); !problems.empty()) {
            return finish(RunOutcome::PlannerError, "the step \"" + toText(step) +
                                                        "\" was not executed: " + problems.front());
        }
        PrimitiveRequest request{step, {}, {}};
        if (const SceneNode* n = graph.node(step.object.id)) {
            request.object = *n;
        }
        if (const SceneNode* n = graph.node(step.target.id)) {
            request.target = *n;
        }
        const PrimitiveResult executed = m_parts.robot->execute(request);
        ++result.steps;
        if (executed.outcome == PrimitiveOutcome::Succeeded) {
            if (step.primitive == Primitive::Grasp) {
                held = step.object.id;
            } else if (step.primitive == Primitive::Place) {
                held.clear();
            }
        }
        StepRecord record{proposal.index, step,     stage,       proposal.subGoal,
                          decisionName,   executed, std::nullopt};
        if (executed.outcome == PrimitiveOutcome::Stopped) {
            result.history.push_back(record);
            notify([&](LoopObserver& o) { o.onExecuted(record); });
            return finish(RunOutcome::Stopped, "stopped by the operator during " + toText(step));
        }
        if (executed.outcome == PrimitiveOutcome::Fault) {
            result.history.push_back(record);
            notify([&](LoopObserver& o) { o.onExecuted(record); });
            return finish(RunOutcome::RobotFault, executed.message);
        }

        const bool asPlanned = step == proposal.step;
        if (m_config.useValidator) {
            const SceneGraph before = graph;
            auto after = perceive();
            if (!after) {
                result.history.push_back(record);
                notify([&](LoopObserver& o) { o.onExecuted(record); });
                return finish(m_stop.load() ? RunOutcome::Stopped : RunOutcome::PerceptionError,
                              m_stop.load() ? "stopped by the operator while perceiving"
                                            : perceptionProblem);
            }
            graph = std::move(*after);
            std::vector<Action> remaining;
            if (asPlanned) {
                remaining.assign(stagePlan.steps.begin() + 1, stagePlan.steps.end());
            }
            const Feedback f = m_parts.validator->validate(
                ValidationInput{before, graph, step, proposal.subGoal, stage, remaining});
            ++result.validatorCalls;
            record.feedback = f;
            feedback = f;
            notify([&](LoopObserver& o) { o.onFeedback(f); });
        } else {
            feedback.reset();
        }
        lastStep = step;
        result.history.push_back(record);
        notify([&](LoopObserver& o) { o.onExecuted(record); });

        // Without a validator there is no feedback: the plan runs on to its end, and only then
        // is the scene looked at and the planner asked again.
        if (!m_config.useValidator && m_config.openLoopReplan) {
            auto now = perceive();
            if (!now) {
                return finish(m_stop.load() ? RunOutcome::Stopped : RunOutcome::PerceptionError,
                              m_stop.load() ? "stopped by the operator while perceiving"
                                            : perceptionProblem);
            }
            graph = std::move(*now);
            replan = true;
        } else if (!m_config.useValidator || m_config.replan == ReplanPolicy::OnChange) {
            StagePlan* s =
                stage == StageKind::Explore ? &*current->plan.explore : &*current->plan.complete;
            const bool no = feedback && feedback->verdict == Verdict::No;
            if (asPlanned && !s->steps.empty()) {
                s->steps.erase(s->steps.begin());
            }
            const bool stageUsedUp = s->steps.empty();
            if (stageUsedUp) {
                (stage == StageKind::Explore ? current->plan.explore : current->plan.complete)
                    .reset();
            }
            replan = !asPlanned || no || (m_config.useValidator && stageUsedUp) ||
                     current->plan.isDone();
            if (!m_config.useValidator && current->plan.isDone()) {
                auto now = perceive();
                if (!now) {
                    return finish(m_stop.load() ? RunOutcome::Stopped : RunOutcome::PerceptionError,
                                  m_stop.load() ? "stopped by the operator while perceiving"
                                                : perceptionProblem);
                }
                graph = std::move(*now);
            }
        } else {
            replan = true;
        }
    }
}

} // namespace evlm
