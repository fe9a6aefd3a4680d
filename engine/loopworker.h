#pragma once

// The loop on a thread of its own, for the console. Every intermediate value is published as a
// snapshot signal (queued to receivers on other threads, so the GUI never waits on the loop);
// stop() reaches the robot directly, not through the event queue.

#include "engine/taskloop.h"

#include <QObject>
#include <QString>
#include <QThread>

#include <memory>
#include <mutex>

namespace evlm {

/// The planner's answer with the plan verifier's findings, as the views show it.
struct PlanSnapshot {
    PlannerOutput output;
    std::vector<PlanFinding> findings;
};

struct FrameSnapshot {
    Frame frame;
    std::vector<Detection> detections;
};

class LoopWorker : public QObject {
    Q_OBJECT

public:
    LoopWorker(LoopParts parts, LoopConfig config, QObject* parent = nullptr);
    /// Stops a running loop and waits for its thread.
    ~LoopWorker() override;

    /// Starts the loop for a goal on the worker's thread; false if one is running already.
    bool start(const QString& goal);
    /// Safe from any thread at any moment: the robot stops and a VLM call in flight is
    /// cancelled at once (both directly, not through the event queue); the run ends with
    /// "stopped" within 100 ms.
    void stop();
    bool isRunning() const;
    /// Blocks until the loop's thread has ended (tests and shutdown).
    bool wait(unsigned long ms = ULONG_MAX);
    /// The configuration of the next start(); the running loop keeps its own.
    void setConfig(LoopConfig config);
    /// Another observer of the next runs, called on the loop's thread (a session recorder).
    /// Not owned; it must outlive the worker's runs.
    void addObserver(LoopObserver* observer);

signals:
    void started(const QString& goal);
    void frameCaptured(const evlm::FrameSnapshot& frame);
    void graphPerceived(const evlm::SceneGraph& graph); ///< before the operator's corrections
    /// What the loop believes (this frame and what it remembers), before the corrections.
    void graphBelieved(const evlm::SceneGraph& graph);
    void graphUpdated(const evlm::SceneGraph& graph);
    void planUpdated(const evlm::PlanSnapshot& plan);
    void stepProposed(const evlm::StepProposal& proposal);
    void stepExecuted(const evlm::StepRecord& record);
    void feedbackReceived(const evlm::Feedback& feedback);
    void finished(const evlm::RunResult& result);

private:
    class Relay;

    LoopParts m_parts;
    LoopConfig m_config;
    std::unique_ptr<Relay> m_relay;
    std::vector<LoopObserver*> m_observers;
    std::unique_ptr<TaskLoop> m_loop;
    QThread* m_thread = nullptr;
    mutable std::mutex m_mutex; // guards m_loop and m_thread between start(), stop() and wait()
};

} // namespace evlm

Q_DECLARE_METATYPE(evlm::FrameSnapshot)
Q_DECLARE_METATYPE(evlm::SceneGraph)
Q_DECLARE_METATYPE(evlm::PlanSnapshot)
Q_DECLARE_METATYPE(evlm::StepProposal)
Q_DECLARE_METATYPE(evlm::StepRecord)
Q_DECLARE_METATYPE(evlm::Feedback)
Q_DECLARE_METATYPE(evlm::RunResult)
