#include "engine/loopworker.h"

namespace evlm {

/// Turns the loop's observer calls into the worker's signals, on the loop's thread.
class LoopWorker::Relay : public LoopObserver {
public:
    explicit Relay(LoopWorker& w)
        : m_w(w) {}
    void onStarted(const std::string& goal, const LoopConfig&, ApprovalMode) override {
        emit m_w.started(QString::fromStdString(goal));
    }
    void onFrame(const Frame& frame, const std::vector<Detection>& detections) override {
        // cv::Mat shares its pixels: the clone makes the snapshot immutable across threads.
        FrameSnapshot s{frame, detections};
        s.frame.rgb = frame.rgb.clone();
        s.frame.depth = frame.depth.clone();
        for (auto& d : s.detections) {
            d.mask = d.mask.clone();
        }
        emit m_w.frameCaptured(s);
    }
    void onPerceived(const SceneGraph& graph) override { emit m_w.graphPerceived(graph); }
    void onBelieved(const SceneGraph& graph) override { emit m_w.graphBelieved(graph); }
    void onGraph(const SceneGraph& graph) override { emit m_w.graphUpdated(graph); }
    void onPlan(const PlannerOutput& plan, const std::vector<PlanFinding>& findings) override {
        emit m_w.planUpdated(PlanSnapshot{plan, findings});
    }
    void onProposal(const StepProposal& proposal) override { emit m_w.stepProposed(proposal); }
    void onExecuted(const StepRecord& record) override { emit m_w.stepExecuted(record); }
    void onFeedback(const Feedback& feedback) override { emit m_w.feedbackReceived(feedback); }
    void onFinished(const RunResult& result) override { emit m_w.finished(result); }

private:
    LoopWorker& m_w;
};

LoopWorker::LoopWorker(LoopParts parts, LoopConfig config, QObject* parent)
    : QObject(parent)
    , m_parts(std::move(parts))
    , m_config(std::move(config))
    , m_relay(std::make_unique<Relay>(*this)) {
    qRegisterMetaType<FrameSnapshot>();
    qRegisterMetaType<SceneGraph>();
    qRegisterMetaType<PlanSnapshot>();
    qRegisterMetaType<StepProposal>();
    qRegisterMetaType<StepRecord>();
    qRegisterMetaType<Feedback>();
    qRegisterMetaType<RunResult>();
}

LoopWorker::~LoopWorker() {
    stop();
    wait();
    delete m_thread; // finished: wait() returned
}

bool LoopWorker::start(const QString& goal) {
    std::lock_guard lock(m_mutex);
    if (m_thread && m_thread->isRunning()) {
        return false;
    }
    if (m_thread) {
        m_thread->wait();
        delete m_thread;
    }
    if (m_parts.robot) {
        m_parts.robot->clearStop();
    }
    m_loop = std::make_unique<TaskLoop>(m_parts, m_config);
    // The other observers (a session writer) first and the relay last: a receiver of the
    // relay's signals on another thread (the console writing "judged" after "finished") then
    // always acts after they have seen the event.
    for (auto* o : m_observers) {
        m_loop->addObserver(o);
    }
    m_loop->addObserver(m_relay.get());
    TaskLoop* loop = m_loop.get();
    const std::string text = goal.toStdString();
    m_thread = QThread::create([loop, text] { loop->run(text); });
    m_thread->setObjectName(QStringLiteral("evlm-loop"));
    m_thread->start();
    return true;
}

void LoopWorker::setConfig(LoopConfig config) {
    std::lock_guard lock(m_mutex);
    m_config = std::move(config);
}

void LoopWorker::addObserver(LoopObserver* observer) {
    std::lock_guard lock(m_mutex);
    m_observers.push_back(observer);
}

void LoopWorker::stop() {
    std::lock_guard lock(m_mutex);
    if (m_loop) {
        m_loop->stop(); // an atomic flag and the robot's own stop: no event queue involved
    }
}

bool LoopWorker::isRunning() const {
    std::lock_guard lock(m_mutex);
    return m_thread && m_thread->isRunning();
}

bool LoopWorker::wait(unsigned long ms) {
    QThread* thread = nullptr;
    {
        std::lock_guard lock(m_mutex);
        thread = m_thread;
    }
    if (!thread) {
        return true;
    }
    return ms == ULONG_MAX ? thread->wait() : thread->wait(QDeadlineTimer(static_cast<qint64>(ms)));
}

} // namespace evlm
