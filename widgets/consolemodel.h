#pragma once

// The console's one model, on the GUI thread: everything the panels show of a run (the frame,
// the scene graph, the plan, the step at hand and whether it waits for the operator, the
// executed steps with their feedback, the run's state, the arm, the VLM's activity) and what
// the operator keeps across frames (the scene graph corrections with their undo stack, the
// marked objects). The loop's snapshots, the approval gate, the VLM session and the arm feed
// it (the composition root queues their calls onto the GUI thread); a recorded session feeds
// it the same way, so a recorded run and a live one look the same by construction. The panels
// bind to its signals; it holds no loop logic and never waits on anything.

#include "engine/corrections.h"
#include "engine/loopworker.h"

#include <QObject>

#include <optional>
#include <set>
#include <vector>

class QTimer;
class QUndoStack;

namespace evlm::widgets {

class ConsoleModel : public QObject {
    Q_OBJECT

public:
    enum class RunState { Idle, Running, Finished };

    explicit ConsoleModel(QObject* parent = nullptr);
    ~ConsoleModel() override;

    // What the panels read.
    const FrameSnapshot& frame() const { return m_frame; }
    bool hasFrame() const { return m_hasFrame; }
    /// The scene graph as the views show it: the perceived one with the operator's corrections
    /// (a recorded session's graph as it was recorded).
    const SceneGraph& graph() const { return m_graph; }
    bool hasGraph() const { return m_hasGraph; }
    const std::optional<PlanSnapshot>& plan() const { return m_plan; }
    const std::optional<StepProposal>& proposal() const { return m_proposal; }
    /// The proposal waiting for the operator's decision, if one is.
    const std::optional<StepProposal>& awaiting() const { return m_awaiting; }
    /// The question put to the operator (the validator could not tell), while it waits.
    const std::optional<VerdictQuestion>& question() const { return m_question; }
    /// The step held by pause, if one is (and none waits for approval).
    const std::optional<StepProposal>& heldByPause() const { return m_held; }
    /// Proposals that have waited for approval since the model was made.
    int approvalRequests() const { return m_approvalRequests; }
    const std::vector<StepRecord>& history() const { return m_history; }
    /// Primitives run (skipped and refused steps do not count).
    int stepsRun() const;
    RunState runState() const { return m_runState; }
    const std::optional<RunResult>& result() const { return m_result; }
    const ArmState& armState() const { return m_arm; }
    const QString& heldObject() const { return m_heldObject; }
    /// The module of the VLM call in flight; empty when none is.
    const QString& vlmInFlight() const { return m_vlmModule; }
    long vlmCalls() const { return m_vlmCalls; }
    long promptTokens() const { return m_promptTokens; }
    long completionTokens() const { return m_completionTokens; }
    double vlmCost() const { return m_vlmCost; }
    /// True while the model shows a recorded session rather than a live run.
    bool showsRecording() const { return m_recording; }

    // The operator's own.
    const std::vector<GraphCorrection>& corrections() const { return m_corrections; }
    QUndoStack* undoStack() const { return m_undo; }
    const std::set<std::string>& markedObjects() const { return m_marked; }

public slots:
    // Fed by the loop (through the composition root), in the order things happen.
    void beginRun();
    void setFrame(const evlm::FrameSnapshot& frame);
    /// The graph as perception made it; the model shows it with the corrections.
    void setPerceived(const evlm::SceneGraph& graph);
    void setPlan(const evlm::PlanSnapshot& plan);
    void setProposal(const evlm::StepProposal& proposal);
    void setAwaitingApproval(const evlm::StepProposal& proposal);
    void setHeldByPause(const evlm::StepProposal& proposal);
    void clearAwaiting();
    void setQuestion(const evlm::VerdictQuestion& question);
    void clearQuestion();
    void addExecuted(const evlm::StepRecord& record);
    void finish(const evlm::RunResult& result);
    /// No run, and no result to show (a window just made).
    void setIdle();
    /// Coalesced: the newest state wins, and the panels hear of it at most about 30 times a
    /// second (and at once after a quiet spell).
    void setArmState(const evlm::ArmState& state, const QString& held);
    void setVlmInFlight(const QString& module);
    void setVlmIdle();
    void setVlmUsage(long calls, long promptTokens, long completionTokens, double cost);

    /// A recorded session at one position: everything replaced at once, as recorded.
    void showRecorded(const evlm::FrameSnapshot& frame, bool hasFrame,
                      const std::optional<evlm::SceneGraph>& graph,
                      const std::optional<evlm::PlanSnapshot>& plan,
                      const std::vector<evlm::StepRecord>& history);

    // The operator's corrections (through the undo stack) and marks.
    void correct(const evlm::GraphCorrection& correction);
    void toggleMark(const QString& id);
    void setMarkedObjects(const std::set<std::string>& ids);

signals:
    void frameChanged();
    /// `newStep`: a new frame's graph (the views outline what changed since the last one);
    /// otherwise the same frame's graph, corrected again.
    void graphChanged(bool newStep);
    void planChanged();
    void proposalChanged();
    /// The proposal waiting for approval or held by pause appeared or went.
    void approvalChanged();
    /// A question for the operator appeared or went.
    void questionChanged();
    void historyReset();
    void stepAdded(const evlm::StepRecord& record);
    void runStateChanged();
    void armStateChanged();
    void vlmChanged();
    void correctionsChanged(const std::vector<evlm::GraphCorrection>& corrections);
    void markedObjectsChanged(const std::set<std::string>& ids);

private:
    friend class CorrectionCommand;
    void setCorrections(std::vector<GraphCorrection> list);
    void updateGraph(bool newStep);

    FrameSnapshot m_frame;
    bool m_hasFrame = false;
    std::optional<VerdictQuestion> m_question;
    SceneGraph m_perceived;
    SceneGraph m_graph;
    bool m_hasGraph = false;
    bool m_recording = false;
    std::optional<PlanSnapshot> m_plan;
    std::optional<StepProposal> m_proposal;
    std::optional<StepProposal> m_awaiting;
    std::optional<StepProposal> m_held;
    int m_approvalRequests = 0;
    std::vector<StepRecord> m_history;
    RunState m_runState = RunState::Idle;
    std::optional<RunResult> m_result;
    ArmState m_arm;
    QString m_heldObject;
    QTimer* m_armTimer;
    bool m_armPending = false;
    QString m_vlmModule;
    long m_vlmCalls = 0;
    long m_promptTokens = 0;
    long m_completionTokens = 0;
    double m_vlmCost = 0.0;
    std::vector<GraphCorrection> m_corrections;
    QUndoStack* m_undo;
    std::set<std::string> m_marked;
};

} // namespace evlm::widgets
