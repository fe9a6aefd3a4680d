#include "engine/session/sessionwriter.h"

#include "engine/framefiles.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace evlm::session {

SessionWriter::SessionWriter(std::string folder)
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
    m_log = std::make_unique<LogFile>((std::filesystem::path(m_folder) / "log.txt").string());
    write(HeaderEvent{});
    qCInfo(lcSession, "recording the session in %s", m_folder.c_str());
}

void SessionWriter::write(const EventData& event) {
    nlohmann::json j = toJson(event);
    // Text from outside (a VLM's answer, a robot's message) may not be valid UTF-8: replace
    // what is not rather than lose the line.
    std::string line = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    std::lock_guard lock(m_mutex);
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - m_started).count();
    // "t" first, as a reader of the raw file expects: {"t":1.25,"event":"frame",...}
    char prefix[48];
    std::snprintf(prefix, sizeof prefix, "{\"t\":%.6f,", t);
    m_events << prefix << (line.size() > 2 ? line.substr(1) : std::string("}")) << '\n'
             << std::flush;
    ++m_lines;
}

int SessionWriter::lines() const {
    std::lock_guard lock(m_mutex);
    return m_lines;
}

void SessionWriter::scene(const SceneEvent& scene) {
    write(scene);
}

void SessionWriter::vlmCall(const vlm::VlmCall& call) {
    write(VlmCallEvent{call});
}

void SessionWriter::judged(bool goalReached) {
    write(JudgedEvent{goalReached});
}

void SessionWriter::onStarted(const std::string& goal, const LoopConfig& config,
                              ApprovalMode approval) {
    write(StartedEvent{goal, config.maxSteps, config.timeLimitSeconds, approval, config.replan,
                       config.selfReflection, config.useValidator});
}

void SessionWriter::onFrame(const Frame& frame, const std::vector<Detection>& detections) {
    char name[40];
    std::snprintf(name, sizeof name, "frames/%06lld", static_cast<long long>(frame.sequence));
    const std::filesystem::path base = std::filesystem::path(m_folder);
    FrameEvent event{frame.sequence, std::string(name) + ".png", {}};
    if (!frame.rgb.empty()) {
        cv::Mat bgr;
        cv::cvtColor(frame.rgb, bgr, cv::COLOR_RGB2BGR);
        cv::imwrite((base / event.file).string(), bgr);
    }
    // Depth and the camera beside the image: the frames folder is a folder camera's input.
    if (!frame.depth.empty()) {
        writeDepthPng((base / (std::string(name) + "_depth.png")).string(), frame.depth);
    }
    const nlohmann::json camera = cameraJson(frame);
    if (camera != m_lastCamera) {
        std::ofstream((base / "frames/camera.json").string()) << camera.dump(2) << "\n";
        m_lastCamera = camera;
    }
    for (std::size_t i = 0; i < detections.size(); ++i) {
        const Detection& d = detections[i];
        RecordedDetection r{d.label, d.score, d.box, {}};
        if (!d.mask.empty()) {
            char mask[64];
            std::snprintf(mask, sizeof mask, "%s_mask%02zu.png", name, i);
            if (cv::imwrite((base / mask).string(), d.mask)) {
                r.maskFile = mask;
            }
        }
        event.detections.push_back(std::move(r));
    }
    write(event);
}

void SessionWriter::onGraph(const SceneGraph& graph) {
    write(GraphEvent{graph});
}

void SessionWriter::onQuestion(const VerdictQuestion& question) {
    write(QuestionEvent{question, std::nullopt});
}

void SessionWriter::onAnswer(const VerdictQuestion& question, OperatorVerdict answer) {
    write(QuestionEvent{question, answer});
}

void SessionWriter::onPlan(const PlannerOutput& plan, const std::vector<PlanFinding>& findings) {
    write(PlanEvent{plan, findings});
}

void SessionWriter::onProposal(const StepProposal& proposal) {
    write(ProposalEvent{proposal});
}

void SessionWriter::onDecision(const StepProposal& proposal, const Decision& decision) {
    write(DecisionEvent{proposal, decision});
}

void SessionWriter::onExecuted(const StepRecord& record) {
    write(ExecutedEvent{record});
}

void SessionWriter::onFeedback(const Feedback& feedback) {
    write(FeedbackEvent{feedback});
}

void SessionWriter::onFinished(const RunResult& result) {
    RunResult summary = result;
    summary.history.clear(); // in the executed events already
    write(FinishedEvent{std::move(summary)});
}

void SessionWriter::onCorrections(const std::vector<GraphCorrection>& corrections) {
    write(CorrectionsEvent{corrections});
}

} // namespace evlm::session
