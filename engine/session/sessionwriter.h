#pragma once

// The one writer of session folders (the format: engine/session/README.md). Every run writes
// one: events.jsonl, one JSON object a line, each line flushed as its event happens, so a crash
// leaves a readable record up to the last event; frames/ with each camera frame and each
// detection's mask as PNG; log.txt with the process's log messages while the session is open
// (engine/logging.h). Safe from any thread: one mutex orders whole lines, so the loop's
// thread and the console's GUI thread (which writes "judged") never interleave. API keys never
// enter it: nothing here sees one.

#include "engine/logging.h"
#include "engine/session/sessionevents.h"
#include "engine/taskloop.h"

#include <chrono>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>

namespace evlm::session {

class SessionWriter : public LoopObserver {
public:
    /// Creates the folder (and frames/) and writes the "session" header line. Throws
    /// std::runtime_error naming the folder when it cannot be written.
    explicit SessionWriter(std::string folder);

    const std::string& folder() const { return m_folder; }

    // Events no loop observer sees: what the run was done on, the VLM exchanges (from the VLM
    // session's observer), and the simulator's judgement after the run.
    void scene(const SceneEvent& scene);
    void vlmCall(const vlm::VlmCall& call);
    void judged(bool goalReached);

    // LoopObserver: called on the loop's thread.
    void onStarted(const std::string& goal, const LoopConfig& config,
                   ApprovalMode approval) override;
    void onFrame(const Frame& frame, const std::vector<Detection>& detections) override;
    void onGraph(const SceneGraph& graph) override;
    void onPlan(const PlannerOutput& plan, const std::vector<PlanFinding>& findings) override;
    void onProposal(const StepProposal& proposal) override;
    void onDecision(const StepProposal& proposal, const Decision& decision) override;
    void onExecuted(const StepRecord& record) override;
    void onFeedback(const Feedback& feedback) override;
    void onQuestion(const VerdictQuestion& question) override;
    void onAnswer(const VerdictQuestion& question, OperatorVerdict answer) override;
    void onFinished(const RunResult& result) override;
    void onCorrections(const std::vector<GraphCorrection>& corrections) override;

    /// Lines written so far (the header included).
    int lines() const;

private:
    void write(const EventData& event);

    std::string m_folder;
    nlohmann::json m_lastCamera; // camera.json as last written (the loop's thread only)
    std::chrono::steady_clock::time_point m_started;
    mutable std::mutex m_mutex; // guards m_events and m_lines: one whole line at a time
    std::ofstream m_events;
    int m_lines = 0;
    /// log.txt: every log message of the process while the session is open.
    std::unique_ptr<LogFile> m_log;
};

} // namespace evlm::session
