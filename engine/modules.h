#pragma once

// The three modules of ExploreVLM (paper, section III) as interfaces. Each has an offline
// backend (engine/offline/) and a VLM backend; the loop cannot tell them apart.

#include "engine/camera.h"
#include "engine/feedback.h"
#include "engine/plan.h"
#include "engine/scenegraph.h"

#include <optional>
#include <string>
#include <vector>

namespace evlm {

/// G_t = ScenePerception(I_t, g): the camera frame and the detector's instances become the
/// object-centric spatial relation graph.
class ScenePerception {
public:
    virtual ~ScenePerception() = default;
    virtual SceneGraph perceive(const Frame& frame, const std::vector<Detection>& detections,
                                const std::string& goal) = 0;
    /// Forgets what earlier frames taught it (node ids), for a new run.
    virtual void reset() {}
};

/// Everything the planner is told at one call.
struct PlannerInput {
    SceneGraph graph;
    std::string goal;                 ///< as the operator typed it
    std::string held;                 ///< the id of what the gripper holds; empty when empty
    std::optional<Feedback> feedback; ///< F_t of the last step, none at the first call
    std::optional<Action> lastStep;   ///< the step that feedback is about
    std::string operatorNote; ///< what the operator decided at the approval gate, if anything
    /// The frame and detections the graph was made from: the baselines plan from the image.
    Frame frame;
    std::vector<Detection> detections;
};

/// The planner's answer: a dual-stage plan, or the judgement that the goal cannot be reached.
struct PlannerOutput {
    DualStagePlan plan;
    bool impossible = false;
    std::string impossibleReason;
    /// Not a judgement of the goal: the planner stops retrying a step that keeps failing
    /// (impossibleReason says which and how often); the run ends as gave_up.
    bool gaveUp = false;
};

/// (P_E, g_E, P_C, g_C) = TaskPlanner(G_t, g, F_t).
class TaskPlanner {
public:
    virtual ~TaskPlanner() = default;
    /// Throws std::invalid_argument with an operator-facing message for a goal it cannot use.
    virtual PlannerOutput plan(const PlannerInput& input) = 0;
    virtual void reset() {}
};

/// Everything the validator is told about one step.
struct ValidationInput {
    SceneGraph before;
    SceneGraph after;
    Action step;
    std::string subGoal;
    StageKind stage = StageKind::Complete;
    /// Steps of the same stage still to come after this one; none means the sub-goal should
    /// be reached now.
    std::vector<Action> remaining;
    /// What the gripper's own sensor says after the step (the 2F-85's object detection): it
    /// tells an object let go where the camera cannot see from one still held. Unknown when
    /// the robot cannot say.
    std::optional<bool> holdingAfter;
    /// Which look at the scene after the step `after` is: 1, then 2... when the validator could
    /// not tell and the loop looked again (a new frame, a new detection).
    int look = 1;
    /// The robot's own word on the step: it ran to its end, or it failed and says why ("the
    /// gripper lost banana on the way": the 2F-85 felt its fingers close). Unknown when the
    /// loop did not say (a replayed session, a test).
    std::optional<bool> robotSucceeded{};
    std::string robotReport{};
    /// The robot made a protective stop: it met something on the way (robotReport says what,
    /// by the scene graph) and backed off.
    bool protectiveStop = false;
};

/// F_t = ExecutionValidator(G_t, G_t+1, p_t, g_t).
class ExecutionValidator {
public:
    virtual ~ExecutionValidator() = default;
    /// Throws std::runtime_error when it cannot judge (an endpoint that fails, answers that
    /// cannot be read): an error is never a verdict, and the loop ends the run before the next
    /// motion.
    virtual Feedback validate(const ValidationInput& input) = 0;
};

} // namespace evlm
