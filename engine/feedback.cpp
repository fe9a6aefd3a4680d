#include "engine/feedback.h"

#include "engine/jsonread_p.h"
#include "engine/names_p.h"

namespace evlm {

namespace {

constexpr detail::EnumName<ReasonCategory> kReasonNames[] = {
    {ReasonCategory::PrimitiveFailed, "primitive_failed"},
    {ReasonCategory::MoreStepsNeeded, "more_steps_needed"},
    {ReasonCategory::PlanLogic, "plan_logic"},
    {ReasonCategory::Obstacle, "obstacle"},
    {ReasonCategory::Other, "other"},
};

} // namespace

std::string_view nameOf(Verdict verdict) {
    switch (verdict) {
    case Verdict::Yes:
        return "yes";
    case Verdict::No:
        return "no";
    case Verdict::CannotTell:
        return "cannot_tell";
    }
    return "no";
}

std::string_view nameOf(ReasonCategory reason) {
    return detail::nameIn(kReasonNames, reason);
}

std::optional<ReasonCategory> reasonCategoryFromString(std::string_view text) {
    return detail::findIn(kReasonNames, text);
}

Feedback Feedback::yes(bool subGoalReached, std::string text) {
    return {Verdict::Yes, true, subGoalReached, std::nullopt, std::move(text)};
}

Feedback Feedback::no(ReasonCategory reason, std::string text, bool primitiveSucceeded,
                      bool subGoalReached) {
    return {Verdict::No, primitiveSucceeded, subGoalReached, reason, std::move(text)};
}

Feedback Feedback::cannotTell(std::string text) {
    return {Verdict::CannotTell, false, false, std::nullopt, std::move(text)};
}

std::vector<std::string> Feedback::problems() const {
    std::vector<std::string> out;
    if (verdict == Verdict::No && !reason) {
        out.push_back("a no needs a reason: primitive_failed, more_steps_needed, plan_logic, "
                      "obstacle or other");
    }
    if (verdict == Verdict::Yes && reason) {
        out.push_back("a yes carries no reason category; use no with the reason instead");
    }
    if (verdict == Verdict::Yes && !primitiveSucceeded) {
        out.push_back("a yes for a primitive that failed; a failed primitive is a no with "
                      "reason primitive_failed");
    }
    if (verdict == Verdict::CannotTell && (primitiveSucceeded || subGoalReached || reason)) {
        out.push_back("a cannot_tell claims nothing: primitive_succeeded and sub_goal_reached "
                      "false, reason null");
    }
    return out;
}

using nlohmann::json;

void to_json(json& j, const Feedback& f) {
    j = {{"verdict", std::string(nameOf(f.verdict))},
         {"primitive_succeeded", f.primitiveSucceeded},
         {"sub_goal_reached", f.subGoalReached},
         {"reason", f.reason ? json(std::string(nameOf(*f.reason))) : json(nullptr)},
         {"text", f.text}};
}

void from_json(const json& j, Feedback& f) {
    using namespace detail;
    const JsonReader in(j, "");
    in.expectObject({"verdict", "primitive_succeeded", "sub_goal_reached", "reason", "text"});
    Feedback out;
    const JsonReader verdict = in.field("verdict");
    const std::string v = verdict.string();
    if (v == "yes") {
        out.verdict = Verdict::Yes;
    } else if (v == "no") {
        out.verdict = Verdict::No;
    } else if (v == "cannot_tell") {
        out.verdict = Verdict::CannotTell;
    } else {
        verdict.fail("unknown verdict \"" + v + "\"; use yes, no or cannot_tell");
    }
    out.primitiveSucceeded = in.requiredBool("primitive_succeeded");
    out.subGoalReached = in.requiredBool("sub_goal_reached");
    if (auto r = in.optionalField("reason")) {
        const std::string text = r->string();
        out.reason = reasonCategoryFromString(text);
        if (!out.reason) {
            r->fail("unknown reason \"" + text +
                    "\"; use primitive_failed, more_steps_needed, plan_logic, obstacle or other");
        }
    }
    out.text = in.optionalString("text");
    const auto problems = out.problems();
    if (!problems.empty()) {
        in.failAt(out.verdict == Verdict::Yes && !out.primitiveSucceeded ? "primitive_succeeded"
                                                                         : "reason",
                  problems.front());
    }
    f = std::move(out);
}

} // namespace evlm
