#include "engine/session/sessionevents.h"

#include "engine/names_p.h"

namespace evlm::session {

namespace {

template <typename... Ts>
struct Overloaded : Ts... {
    using Ts::operator()...;
};
template <typename... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

nlohmann::json stepJson(const StepProposal& p) {
    return {{"index", p.index},       {"step", p.step},
            {"text", toText(p.step)}, {"stage", std::string(nameOf(p.stage))},
            {"sub_goal", p.subGoal},  {"findings", p.findings}};
}

constexpr detail::EnumName<ApprovalMode> kApprovalModes[] = {
    {ApprovalMode::EveryStep, "every_step"},
    {ApprovalMode::Autonomous, "autonomous"},
    {ApprovalMode::MarkedObjects, "marked_objects"},
};

constexpr detail::EnumName<ReplanPolicy> kReplanPolicies[] = {
    {ReplanPolicy::EveryStep, "every_step"},
    {ReplanPolicy::OnChange, "on_change"},
};

} // namespace

std::string_view nameOf(ApprovalMode mode) {
    return detail::nameIn(kApprovalModes, mode);
}

std::optional<ApprovalMode> approvalModeFromString(std::string_view text) {
    return detail::findIn(kApprovalModes, text);
}

std::string_view nameOf(ReplanPolicy policy) {
    return detail::nameIn(kReplanPolicies, policy);
}

std::optional<ReplanPolicy> replanPolicyFromString(std::string_view text) {
    return detail::findIn(kReplanPolicies, text);
}

std::string_view typeName(const EventData& data) {
    return std::visit(
        Overloaded{
            [](const HeaderEvent&) { return "session"; },
            [](const SceneEvent&) { return "scene"; },
            [](const StartedEvent&) { return "started"; },
            [](const FrameEvent&) { return "frame"; },
            [](const GraphEvent&) { return "graph"; },
            [](const PlanEvent&) { return "plan"; },
            [](const ProposalEvent&) { return "proposal"; },
            [](const DecisionEvent&) { return "decision"; },
            [](const ExecutedEvent&) { return "executed"; },
            [](const FeedbackEvent&) { return "feedback"; },
            [](const FinishedEvent&) { return "finished"; },
            [](const CorrectionsEvent&) { return "corrections"; },
            [](const VlmCallEvent&) { return "vlm_call"; },
            [](const JudgedEvent&) { return "judged"; },
            [](const QuestionEvent& e) { return e.answer ? "operator_verdict" : "question"; },
        },
        data);
}

std::string_view Event::type() const {
    return typeName(data);
}

namespace {

nlohmann::json eventJson(const HeaderEvent& e) {
    return {{"format", "explorevlm-session"}, {"version", e.version}};
}

nlohmann::json eventJson(const SceneEvent& e) {
    nlohmann::json s = {{"scene", e.scene},
                        {"file", e.file},
                        {"failure_rate", e.failureRate},
                        {"backends", e.backends}};
    if (e.seed) {
        s["seed"] = *e.seed;
    }
    if (!e.rig.empty()) {
        s["rig"] = e.rig;
    }
    if (!e.perceptionNoise.is_null()) {
        s["perception_noise"] = e.perceptionNoise;
    }
    if (!e.failureProfile.is_null()) {
        s["failure_profile"] = e.failureProfile;
    }
    return s;
}

nlohmann::json eventJson(const StartedEvent& e) {
    return {{"goal", e.goal},
            {"max_steps", e.maxSteps},
            {"time_limit_s", e.timeLimitSeconds},
            {"approval", std::string(nameOf(e.approval))},
            {"replan", std::string(nameOf(e.replan))},
            {"self_reflection", e.selfReflection},
            {"validator", e.validator}};
}

nlohmann::json eventJson(const FrameEvent& e) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& d : e.detections) {
        nlohmann::json one = {{"label", d.label},
                              {"score", d.score},
                              {"box", {d.box.x, d.box.y, d.box.width, d.box.height}}};
        if (!d.maskFile.empty()) {
            one["mask"] = d.maskFile;
        }
        list.push_back(std::move(one));
    }
    return {{"sequence", e.sequence}, {"file", e.file}, {"detections", list}};
}

nlohmann::json eventJson(const GraphEvent& e) {
    return {{"graph", e.graph}};
}

nlohmann::json eventJson(const PlanEvent& e) {
    nlohmann::json j = {{"plan", e.output.plan},
                        {"impossible", e.output.impossible},
                        {"impossible_reason", e.output.impossibleReason},
                        {"findings", e.findings}};
    if (e.output.gaveUp) {
        j["gave_up"] = true;
    }
    return j;
}

nlohmann::json eventJson(const ProposalEvent& e) {
    return stepJson(e.proposal);
}

nlohmann::json eventJson(const DecisionEvent& e) {
    nlohmann::json d = stepJson(e.proposal);
    d["decision"] = std::string(nameOf(e.decision.kind));
    d["note"] = e.decision.note;
    d["automatic"] = e.decision.automatic;
    if (e.decision.kind == Decision::Kind::Edit || e.decision.kind == Decision::Kind::Replace ||
        e.decision.kind == Decision::Kind::Insert) {
        d["action"] = e.decision.action;
    }
    return d;
}

nlohmann::json eventJson(const ExecutedEvent& e) {
    const StepRecord& r = e.record;
    nlohmann::json feedback = nullptr;
    if (r.feedback) {
        feedback = *r.feedback;
    }
    nlohmann::json j = {{"index", r.index},
                        {"feedback", feedback},
                        {"step", r.step},
                        {"text", toText(r.step)},
                        {"stage", std::string(nameOf(r.stage))},
                        {"sub_goal", r.subGoal},
                        {"decision", nameOf(r.decision)},
                        {"outcome", std::string(nameOf(r.result.outcome))},
                        {"message", r.result.message},
                        {"seconds", r.result.seconds},
                        {"injected_failure", r.result.injectedFailure}};
    if (!r.result.injectedKind.empty()) {
        j["injected_kind"] = r.result.injectedKind;
        j["injected_detail"] = r.result.injectedDetail;
        j["injected_harmless"] = r.result.injectedHarmless;
    }
    if (r.result.stoppedAt) {
        j["stopped_at"] = *r.result.stoppedAt;
        j["contact_detail"] = r.result.contactDetail;
    }
    return j;
}

nlohmann::json eventJson(const FeedbackEvent& e) {
    return {{"feedback", e.feedback}};
}

nlohmann::json eventJson(const FinishedEvent& e) {
    const RunResult& r = e.result;
    return {{"outcome", std::string(nameOf(r.outcome))},
            {"message", r.message},
            {"steps", r.steps},
            {"planner_calls", r.plannerCalls},
            {"validator_calls", r.validatorCalls},
            {"perception_calls", r.perceptionCalls},
            {"seconds", r.seconds}};
}

nlohmann::json eventJson(const CorrectionsEvent& e) {
    return {{"corrections", e.corrections}};
}

nlohmann::json eventJson(const VlmCallEvent& e) {
    return e.call;
}

nlohmann::json eventJson(const JudgedEvent& e) {
    return {{"goal_reached", e.goalReached}};
}

nlohmann::json eventJson(const QuestionEvent& e) {
    nlohmann::json j = {{"index", e.question.index},      {"step", e.question.step},
                        {"sub_goal", e.question.subGoal}, {"question", e.question.question},
                        {"why", e.question.why},          {"objects", e.question.objects},
                        {"looks", e.question.looks}};
    if (e.answer) {
        j["verdict"] = std::string(nameOf(*e.answer));
    }
    return j;
}
} // namespace

nlohmann::json toJson(const EventData& data) {
    nlohmann::json j = std::visit([](const auto& e) { return eventJson(e); }, data);
    j["event"] = std::string(typeName(data));
    return j;
}

} // namespace evlm::session
