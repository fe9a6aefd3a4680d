#include "engine/sessionrecorder.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace evlm {

namespace {

nlohmann::json stepJson(const StepProposal& p) {
    return {{"index", p.index},       {"step", p.step},
            {"text", toText(p.step)}, {"stage", std::string(nameOf(p.stage))},
            {"sub_goal", p.subGoal},  {"findings", p.findings}};
}

} // namespace

SessionRecorder::SessionRecorder(std::string folder)
    : m_folder(std::move(folder))
    , m_started(std::chrono::steady_clock::now()) {
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(m_folder) / "frames", ec);
    m_events.open(std::filesystem::path(m_folder) / "events.jsonl", std::ios::app);
    if (ec || !m_events) {
        throw std::runtime_error("cannot write the session folder " + m_folder +
                                 (ec ? ": " + ec.message() : std::string()) +
                                 "; choose a folder you can write to");
    }
}

void SessionRecorder::record(const std::string& type, nlohmann::json payload) {
    payload["t"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - m_started).count();
    payload["event"] = type;
    m_events << payload.dump() << '\n' << std::flush;
}

void SessionRecorder::onStarted(const std::string& goal, const LoopConfig& config) {
    record("started",
           {{"goal", goal},
            {"max_steps", config.maxSteps},
            {"time_limit_s", config.timeLimitSeconds},
            {"approval", config.approval == ApprovalMode::Autonomous  ? "autonomous"
                         : config.approval == ApprovalMode::EveryStep ? "every_step"
                                                                      : "marked_objects"},
            {"replan", config.replan == ReplanPolicy::EveryStep ? "every_step" : "on_change"},
            {"self_reflection", config.selfReflection},
            {"validator", config.useValidator}});
}

void SessionRecorder::onFrame(const Frame& frame, const std::vector<Detection>& detections) {
    char name[32];
    std::snprintf(name, sizeof name, "frames/%06lld.png", static_cast<long long>(frame.sequence));
    cv::Mat bgr;
    if (!frame.rgb.empty()) {
        cv::cvtColor(frame.rgb, bgr, cv::COLOR_RGB2BGR);
        cv::imwrite((std::filesystem::path(m_folder) / name).string(), bgr);
    }
    nlohmann::json list = nlohmann::json::array();
    for (const auto& d : detections) {
        list.push_back({{"label", d.label},
                        {"score", d.score},
                        {"box", {d.box.x, d.box.y, d.box.width, d.box.height}}});
    }
    record("frame", {{"sequence", frame.sequence}, {"file", name}, {"detections", list}});
}

void SessionRecorder::onGraph(const SceneGraph& graph) {
    record("graph", {{"graph", graph}});
}

void SessionRecorder::onPlan(const PlannerOutput& plan, const std::vector<PlanFinding>& findings) {
    record("plan", {{"plan", plan.plan},
                    {"impossible", plan.impossible},
                    {"impossible_reason", plan.impossibleReason},
                    {"findings", findings}});
}

void SessionRecorder::onProposal(const StepProposal& proposal) {
    record("proposal", stepJson(proposal));
}

void SessionRecorder::onDecision(const StepProposal& proposal, const Decision& decision) {
    nlohmann::json j = stepJson(proposal);
    j["decision"] = std::string(nameOf(decision.kind));
    j["note"] = decision.note;
    j["automatic"] = decision.automatic;
    if (decision.kind == Decision::Kind::Edit || decision.kind == Decision::Kind::Replace ||
        decision.kind == Decision::Kind::Insert) {
        j["action"] = decision.action;
    }
    record("decision", j);
}

void SessionRecorder::onExecuted(const StepRecord& r) {
    nlohmann::json feedback = nullptr;
    if (r.feedback) {
        feedback = *r.feedback;
    }
    record("executed", {{"index", r.index},
                        {"feedback", feedback},
                        {"step", r.step},
                        {"text", toText(r.step)},
                        {"stage", std::string(nameOf(r.stage))},
                        {"decision", r.decision},
                        {"outcome", std::string(nameOf(r.result.outcome))},
                        {"message", r.result.message},
                        {"seconds", r.result.seconds},
                        {"injected_failure", r.result.injectedFailure}});
}

void SessionRecorder::onFeedback(const Feedback& feedback) {
    record("feedback", {{"feedback", feedback}});
}

void SessionRecorder::onFinished(const RunResult& result) {
    record("finished", {{"outcome", std::string(nameOf(result.outcome))},
                        {"message", result.message},
                        {"steps", result.steps},
                        {"planner_calls", result.plannerCalls},
                        {"validator_calls", result.validatorCalls},
                        {"seconds", result.seconds}});
}

std::vector<nlohmann::json> SessionRecorder::readEvents(const std::string& folder) {
    std::vector<nlohmann::json> out;
    std::ifstream in(std::filesystem::path(folder) / "events.jsonl");
    std::string line;
    while (std::getline(in, line)) {
        auto j = nlohmann::json::parse(line, nullptr, false);
        if (j.is_discarded()) {
            break; // the line a crash cut short
        }
        out.push_back(std::move(j));
    }
    return out;
}

void SessionRecorder::onCorrections(const std::vector<GraphCorrection>& corrections) {
    record("corrections", {{"corrections", corrections}});
}

} // namespace evlm
