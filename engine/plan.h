#pragma once

// The dual-stage plan of the paper (section III-C): an optional explore stage that finds the
// missing information, and an optional complete stage that reaches the goal. Both absent means
// the planner judges the task done.

#include "engine/action.h"

#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace evlm {

enum class StageKind { Explore, Complete };

std::string_view nameOf(StageKind stage); ///< "explore", "complete"

/// A sub-goal and the steps that reach it.
struct StagePlan {
    std::string subGoal;
    std::vector<Action> steps;

    bool hasPlaceholder() const;

    bool operator==(const StagePlan&) const = default;
};

struct DualStagePlan {
    std::string reasoning; ///< the planner's chain of thought, shown to the operator
    std::optional<StagePlan> explore;
    std::optional<StagePlan> complete;

    /// Algorithm 1, line 5: no stage left means the task is finished.
    bool isDone() const { return !explore && !complete; }

    /// The stage whose first step executes next: explore when present, else complete.
    std::optional<StageKind> activeStage() const;
    const StagePlan* stage(StageKind kind) const;

    /// The next step and its sub-goal (Algorithm 1, lines 8-12); nullptr when done.
    const Action* nextStep() const;
    const std::string* nextSubGoal() const;

    bool operator==(const DualStagePlan&) const = default;
};

// JSON: {"reasoning": "...", "explore": {"sub_goal": "...", "steps": [...]}, "complete": ...}.
// A stage needs a non-empty sub-goal and at least one step; leave a stage out (or null) when
// there is nothing to do in it.
void to_json(nlohmann::json& j, const StagePlan& stage);
void from_json(const nlohmann::json& j, StagePlan& stage);
void to_json(nlohmann::json& j, const DualStagePlan& plan);
void from_json(const nlohmann::json& j, DualStagePlan& plan);

} // namespace evlm
