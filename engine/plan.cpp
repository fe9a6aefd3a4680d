#include "engine/plan.h"

#include "engine/jsonread_p.h"

#include <algorithm>

namespace evlm {

std::string_view nameOf(StageKind stage) {
    return stage == StageKind::Explore ? "explore" : "complete";
}

bool StagePlan::hasPlaceholder() const {
    return std::any_of(steps.begin(), steps.end(),
                       [](const Action& a) { return a.hasPlaceholder(); });
}

std::optional<StageKind> DualStagePlan::activeStage() const {
    if (explore) {
        return StageKind::Explore;
    }
    if (complete) {
        return StageKind::Complete;
    }
    return std::nullopt;
}

const StagePlan* DualStagePlan::stage(StageKind kind) const {
    const auto& s = kind == StageKind::Explore ? explore : complete;
    return s ? &*s : nullptr;
}

const Action* DualStagePlan::nextStep() const {
    const auto kind = activeStage();
    if (!kind) {
        return nullptr;
    }
    const StagePlan* s = stage(*kind);
    return s->steps.empty() ? nullptr : &s->steps.front();
}

const std::string* DualStagePlan::nextSubGoal() const {
    const auto kind = activeStage();
    return kind ? &stage(*kind)->subGoal : nullptr;
}

using nlohmann::json;

void to_json(json& j, const StagePlan& s) {
    j = {{"sub_goal", s.subGoal}, {"steps", s.steps}};
}

void to_json(json& j, const DualStagePlan& p) {
    j = json::object();
    j["reasoning"] = p.reasoning;
    j["explore"] = p.explore ? json(*p.explore) : json(nullptr);
    j["complete"] = p.complete ? json(*p.complete) : json(nullptr);
}

namespace detail {

StagePlan readStagePlan(const JsonReader& in) {
    in.expectObject({"sub_goal", "steps"});
    StagePlan s;
    s.subGoal = in.requiredString("sub_goal");
    if (s.subGoal.find_first_not_of(" \t\r\n") == std::string::npos) {
        in.failAt("sub_goal", "is empty; say what this stage achieves");
    }
    const JsonReader steps = in.field("steps");
    steps.expectArray();
    if (steps.size() == 0) {
        steps.fail("a stage needs at least one step; leave the stage out when there is nothing "
                   "to do in it");
    }
    for (std::size_t i = 0; i < steps.size(); ++i) {
        s.steps.push_back(readAction(steps.element(i)));
    }
    return s;
}

} // namespace detail

void from_json(const json& j, StagePlan& s) {
    s = detail::readStagePlan(detail::JsonReader(j, ""));
}

void from_json(const json& j, DualStagePlan& p) {
    using namespace detail;
    const JsonReader in(j, "");
    in.expectObject({"reasoning", "explore", "complete"});
    DualStagePlan out;
    out.reasoning = in.optionalString("reasoning");
    if (auto e = in.optionalField("explore")) {
        out.explore = readStagePlan(*e);
    }
    if (auto c = in.optionalField("complete")) {
        out.complete = readStagePlan(*c);
    }
    p = std::move(out);
}

} // namespace evlm
