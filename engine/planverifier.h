#pragma once

// The deterministic half of self-reflection (paper, section III-C, criteria b and c): it walks a
// plan step by step from the current scene graph and the gripper's content and reports every
// rule the plan breaks, one sentence each, so a VLM can revise its plan or an operator can fix it.

#include "engine/knowledgebase.h"
#include "engine/plan.h"

#include <nlohmann/json_fwd.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace evlm {

struct SceneGraph;

enum class VerifierRule {
    PlaceWithEmptyGripper,  ///< PLACE while nothing is held
    PlaceNotHeld,           ///< PLACE x while holding y
    GraspWithFullGripper,   ///< GRASP while something is held
    UnknownObject,          ///< a step names an object that is not in the graph
    ManipulateWhileHolding, ///< OPEN or CLOSE while something is held
    PlaceIntoClosed,        ///< PLACE in a container that is closed at that point
    LeftOpen,               ///< the plan opens a container and does not close it by its end
    Obstacle,               ///< GRASP or OPEN a target with an object in front not moved first
    UnresolvedPlaceholder,  ///< a placeholder in the stage that executes next
    NotGraspable,           ///< GRASP of what the knowledge base says cannot be grasped (furniture)
    NotOpenable,            ///< OPEN or CLOSE of what has no open or closed state to change
    AlreadyInState,         ///< OPEN of what is open, CLOSE of what is closed, at that point
    InsideClosed,           ///< GRASP of an object inside a container closed at that point
};

std::string_view nameOf(VerifierRule rule); ///< "place_with_empty_gripper", ...
std::optional<VerifierRule> verifierRuleFromString(std::string_view text);
const std::vector<VerifierRule>& allVerifierRules();

struct PlanFinding {
    VerifierRule rule = VerifierRule::UnknownObject;
    StageKind stage = StageKind::Complete;
    int step = 0;        ///< zero-based index into the stage's steps; messages count from 1
    std::string message; ///< "complete step 2 (PLACE banana in drawer_blue): ..."

    bool operator==(const PlanFinding&) const = default;
};

/// Walks the explore stage and then the complete stage in order. `held` is the id of what the
/// gripper holds now (empty when it is empty). `kb` says what can be grasped and opened (a
/// category it does not know is given the benefit of the doubt: the node's own open or closed
/// state makes it openable). Returns no findings for a valid plan.
std::vector<PlanFinding> verifyPlan(const SceneGraph& graph, std::string_view held,
                                    const DualStagePlan& plan,
                                    const KnowledgeBase& kb = KnowledgeBase::builtIn());

/// Whether a finding keeps the step it is about from the robot: every rule does but left_open,
/// which is advice about the plan's end (a goal may want something left open).
bool blocksStep(const PlanFinding& finding);

/// All findings as a numbered list for a self-reflection prompt or the operator.
std::string describeFindings(const std::vector<PlanFinding>& findings);

void to_json(nlohmann::json& j, const PlanFinding& finding);
void from_json(const nlohmann::json& j, PlanFinding& finding);

} // namespace evlm
