#pragma once

// The execution validator's step-level feedback F_t (paper, section III-D): yes or no, and for
// a no the reason, which the dual-stage planner uses to retry, revise or move on.

#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace evlm {

/// Yes or no (the paper's), or cannot tell: the frame after the step does not show what the
/// verdict needs (the object hidden, missed by the detector, the arm in the way). A cannot tell
/// never reaches the planner: the loop looks again, then asks the operator, and headless ends
/// the run as uncertain.
enum class Verdict { Yes, No, CannotTell };

std::string_view nameOf(Verdict verdict); ///< "yes", "no", "cannot_tell"

/// The paper's failure reasons R_t.
enum class ReasonCategory { PrimitiveFailed, MoreStepsNeeded, PlanLogic, Obstacle, Other };

/// "primitive_failed", "more_steps_needed", "plan_logic", "obstacle", "other"
std::string_view nameOf(ReasonCategory reason);
std::optional<ReasonCategory> reasonCategoryFromString(std::string_view text);

struct Feedback {
    Verdict verdict = Verdict::Yes;
    bool primitiveSucceeded = true;       ///< stage (1) of validation: did the step itself work
    bool subGoalReached = false;          ///< stage (2): is the step's sub-goal achieved
    std::optional<ReasonCategory> reason; ///< required with a no, absent with a yes
    std::string text;                     ///< the reason in words

    static Feedback yes(bool subGoalReached, std::string text = {});
    static Feedback no(ReasonCategory reason, std::string text, bool primitiveSucceeded = false,
                       bool subGoalReached = false);
    static Feedback cannotTell(std::string text);

    /// Contradictions, one sentence each: a no without a reason, a yes with one, a yes for a
    /// primitive that failed, a cannot tell that claims anything.
    std::vector<std::string> problems() const;

    bool operator==(const Feedback&) const = default;
};

// JSON: {"verdict": "no", "primitive_succeeded": false, "sub_goal_reached": false,
//        "reason": "primitive_failed", "text": "the banana is still on the table"}
void to_json(nlohmann::json& j, const Feedback& feedback);
void from_json(const nlohmann::json& j, Feedback& feedback);

} // namespace evlm
