#pragma once

// Every run writes a session folder: events.jsonl, one JSON object a line, flushed as each
// event happens, so a crash leaves a readable record up to the last event; and frames/ with
// each camera frame as PNG. API keys never enter it: nothing here sees one.

#include "engine/taskloop.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <string>

namespace evlm {

class SessionRecorder : public LoopObserver {
public:
    /// Creates the folder (and frames/). Throws std::runtime_error naming the folder when it
    /// cannot be written.
    explicit SessionRecorder(std::string folder);

    const std::string& folder() const { return m_folder; }

    /// Appends one event line {"t": seconds, "event": type, ...payload} and flushes it.
    void record(const std::string& type, nlohmann::json payload = nlohmann::json::object());

    void onStarted(const std::string& goal, const LoopConfig& config) override;
    void onFrame(const Frame& frame, const std::vector<Detection>& detections) override;
    void onGraph(const SceneGraph& graph) override;
    void onPlan(const PlannerOutput& plan, const std::vector<PlanFinding>& findings) override;
    void onProposal(const StepProposal& proposal) override;
    void onDecision(const StepProposal& proposal, const Decision& decision) override;
    void onExecuted(const StepRecord& record) override;
    void onFeedback(const Feedback& feedback) override;
    void onFinished(const RunResult& result) override;
    void onCorrections(const std::vector<GraphCorrection>& corrections) override;

    /// Reads a session's events back, skipping a last line cut short by a crash.
    static std::vector<nlohmann::json> readEvents(const std::string& folder);

private:
    std::string m_folder;
    std::ofstream m_events;
    std::chrono::steady_clock::time_point m_started;
};

} // namespace evlm
