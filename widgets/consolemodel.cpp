#include "widgets/consolemodel.h"

#include <QTimer>
#include <QUndoStack>

#include <algorithm>

namespace evlm::widgets {

/// One correction on the undo stack: redo appends it, undo takes it off again.
class CorrectionCommand : public QUndoCommand {
public:
    CorrectionCommand(ConsoleModel* m, GraphCorrection c)
        : QUndoCommand(QString::fromStdString(toText(c)))
        , m_model(m)
        , m_c(std::move(c)) {}
    void redo() override {
        auto list = m_model->m_corrections;
        list.push_back(m_c);
        m_model->setCorrections(std::move(list));
    }
    void undo() override {
        auto list = m_model->m_corrections;
        if (!list.empty()) {
            list.pop_back();
        }
        m_model->setCorrections(std::move(list));
    }

private:
    ConsoleModel* m_model;
    GraphCorrection m_c;
};

ConsoleModel::ConsoleModel(QObject* parent)
    : QObject(parent)
    , m_armTimer(new QTimer(this))
    , m_undo(new QUndoStack(this)) {
    // About 30 Hz: the newest arm state at most every 33 ms, the last one of a burst always.
    m_armTimer->setSingleShot(true);
    m_armTimer->setInterval(33);
    connect(m_armTimer, &QTimer::timeout, this, [this] {
        if (m_armPending) {
            m_armPending = false;
            emit armStateChanged();
            m_armTimer->start();
        }
    });
}

ConsoleModel::~ConsoleModel() = default;

int ConsoleModel::stepsRun() const {
    return static_cast<int>(std::count_if(m_history.begin(), m_history.end(),
                                          [](const auto& r) { return ran(r.decision); }));
}

void ConsoleModel::beginRun() {
    m_recording = false;
    m_plan.reset();
    m_proposal.reset();
    m_awaiting.reset();
    m_held.reset();
    m_history.clear();
    m_result.reset();
    m_runState = RunState::Running;
    emit planChanged();
    emit proposalChanged();
    emit approvalChanged();
    emit historyReset();
    emit runStateChanged();
}

void ConsoleModel::setFrame(const FrameSnapshot& frame) {
    m_frame = frame;
    m_hasFrame = true;
    emit frameChanged();
}

void ConsoleModel::setPerceived(const SceneGraph& graph) {
    m_recording = false;
    m_perceived = graph;
    m_hasGraph = true;
    updateGraph(true);
}

void ConsoleModel::updateGraph(bool newStep) {
    if (!m_hasGraph) {
        return;
    }
    m_graph = m_recording ? m_perceived : applyCorrections(m_perceived, m_corrections);
    emit graphChanged(newStep);
}

void ConsoleModel::setPlan(const PlanSnapshot& plan) {
    m_plan = plan;
    emit planChanged();
}

void ConsoleModel::setProposal(const StepProposal& proposal) {
    m_proposal = proposal;
    emit proposalChanged();
}

void ConsoleModel::setAwaitingApproval(const StepProposal& proposal) {
    ++m_approvalRequests;
    m_awaiting = proposal;
    m_held.reset();
    emit approvalChanged();
}

void ConsoleModel::setHeldByPause(const StepProposal& proposal) {
    m_held = proposal;
    emit approvalChanged();
}

void ConsoleModel::setQuestion(const VerdictQuestion& question) {
    m_question = question;
    emit questionChanged();
}

void ConsoleModel::clearQuestion() {
    if (m_question) {
        m_question.reset();
        emit questionChanged();
    }
}

void ConsoleModel::clearAwaiting() {
    if (!m_awaiting && !m_held) {
        return;
    }
    m_awaiting.reset();
    m_held.reset();
    emit approvalChanged();
}

void ConsoleModel::addExecuted(const StepRecord& record) {
    m_history.push_back(record);
    m_held.reset();
    emit stepAdded(record);
}

void ConsoleModel::finish(const RunResult& result) {
    m_result = result;
    m_runState = RunState::Finished;
    m_awaiting.reset();
    m_held.reset();
    m_vlmModule.clear();
    if (m_question) {
        m_question.reset();
        emit questionChanged();
    }
    emit approvalChanged();
    emit vlmChanged();
    emit runStateChanged();
}

void ConsoleModel::setIdle() {
    m_runState = RunState::Idle;
    m_awaiting.reset();
    m_held.reset();
    emit approvalChanged();
    emit runStateChanged();
}

void ConsoleModel::setArmState(const ArmState& state, const QString& held) {
    m_arm = state;
    m_heldObject = held;
    if (m_armTimer->isActive()) {
        m_armPending = true; // the timer delivers the newest
        return;
    }
    emit armStateChanged();
    m_armTimer->start();
}

void ConsoleModel::setVlmInFlight(const QString& module) {
    m_vlmModule = module;
    emit vlmChanged();
}

void ConsoleModel::setVlmIdle() {
    m_vlmModule.clear();
    emit vlmChanged();
}

void ConsoleModel::setVlmUsage(long calls, long promptTokens, long completionTokens, double cost) {
    m_vlmCalls = calls;
    m_promptTokens = promptTokens;
    m_completionTokens = completionTokens;
    m_vlmCost = cost;
    emit vlmChanged();
}

void ConsoleModel::showRecorded(const FrameSnapshot& frame, bool hasFrame,
                                const std::optional<SceneGraph>& graph,
                                const std::optional<PlanSnapshot>& plan,
                                const std::vector<StepRecord>& history) {
    m_recording = true;
    m_frame = frame;
    m_hasFrame = hasFrame;
    m_plan = plan;
    m_proposal.reset();
    m_history = history;
    emit historyReset();
    for (const auto& r : m_history) {
        emit stepAdded(r);
    }
    if (hasFrame) {
        emit frameChanged();
    }
    if (graph) {
        m_perceived = *graph;
        m_hasGraph = true;
        updateGraph(true);
    }
    emit planChanged();
    emit proposalChanged();
}

void ConsoleModel::correct(const GraphCorrection& correction) {
    m_undo->push(new CorrectionCommand(this, correction));
}

void ConsoleModel::setCorrections(std::vector<GraphCorrection> list) {
    m_corrections = std::move(list);
    updateGraph(false);
    emit correctionsChanged(m_corrections);
}

void ConsoleModel::toggleMark(const QString& id) {
    const std::string s = id.toStdString();
    if (!m_marked.erase(s)) {
        m_marked.insert(s);
    }
    emit markedObjectsChanged(m_marked);
}

void ConsoleModel::setMarkedObjects(const std::set<std::string>& ids) {
    m_marked = ids;
    emit markedObjectsChanged(m_marked);
}

} // namespace evlm::widgets
