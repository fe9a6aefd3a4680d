#include "engine/operatorgate.h"

#include <chrono>

namespace evlm {

void OperatorGate::setMode(ApprovalMode mode) {
    std::lock_guard lock(m_mutex);
    m_mode = mode;
    m_changed.notify_all();
}

ApprovalMode OperatorGate::mode() const {
    std::lock_guard lock(m_mutex);
    return m_mode;
}

void OperatorGate::setMarkedObjects(std::set<std::string> ids) {
    std::lock_guard lock(m_mutex);
    m_marked = std::move(ids);
    m_changed.notify_all();
}

std::set<std::string> OperatorGate::markedObjects() const {
    std::lock_guard lock(m_mutex);
    return m_marked;
}

void OperatorGate::setPaused(bool paused) {
    std::lock_guard lock(m_mutex);
    m_paused = paused;
    m_stepCredit = 0;
    m_changed.notify_all();
}

bool OperatorGate::isPaused() const {
    std::lock_guard lock(m_mutex);
    return m_paused;
}

void OperatorGate::stepOnce() {
    std::lock_guard lock(m_mutex);
    if (m_paused && !m_pending) { // a proposal waiting for approval needs the approval
        m_stepCredit = 1;
        m_changed.notify_all();
    }
}

std::optional<StepProposal> OperatorGate::pending() const {
    std::lock_guard lock(m_mutex);
    return m_pending;
}

bool OperatorGate::submit(int serial, const Decision& decision) {
    std::lock_guard lock(m_mutex);
    if (!m_pending || m_pending->serial != serial || m_decision) {
        return false;
    }
    m_decision = decision;
    m_changed.notify_all();
    return true;
}

void OperatorGate::setWaitObserver(std::function<void(const StepProposal&, bool)> observer) {
    std::lock_guard lock(m_mutex);
    m_observer = std::move(observer);
}

bool OperatorGate::needsApproval(const Action& step) const {
    switch (m_mode) {
    case ApprovalMode::Autonomous:
        return false;
    case ApprovalMode::EveryStep:
        return true;
    case ApprovalMode::MarkedObjects:
        return m_marked.count(step.object.id) > 0 || m_marked.count(step.target.id) > 0;
    }
    return true;
}

Decision OperatorGate::decide(const StepProposal& proposal, const std::atomic<bool>& stop) {
    std::unique_lock lock(m_mutex);
    bool approval = false;
    bool announced = false;
    // Shows the proposal for approval (once), or tells that pause holds it.
    auto announce = [&](bool forApproval) {
        if (forApproval) {
            m_pending = proposal;
            m_decision.reset();
        }
        if (m_observer) {
            auto observer = m_observer;
            lock.unlock();
            observer(proposal, forApproval);
            lock.lock();
        }
    };
    approval = needsApproval(proposal.step);
    if (approval || m_paused) {
        announce(approval);
        announced = true;
    }
    while (true) {
        if (stop.load()) {
            m_pending.reset();
            m_decision.reset();
            return {Decision::Kind::Stop, {}, "stopped while the step waited", false};
        }
        if (!approval && needsApproval(proposal.step)) {
            // Held by pause, then the operator marked its object or chose to approve every
            // step: it now waits for approval like any other.
            approval = true;
            announce(true);
            announced = true;
        }
        if (approval) {
            if (m_decision) {
                Decision d = *m_decision;
                m_pending.reset();
                m_decision.reset();
                m_stepCredit = 0; // a Step pressed meanwhile was not meant for the next one
                return d;
            }
        } else if (!m_paused || m_stepCredit > 0) {
            if (m_paused) {
                --m_stepCredit;
            }
            return {Decision::Kind::Approve, {}, {}, true};
        } else if (!announced) {
            announce(false); // paused after the step arrived
            announced = true;
        }
        // Woken by a decision, a mode, mark or pause change; the timeout notices `stop`.
        m_changed.wait_for(lock, std::chrono::milliseconds(10));
    }
}

std::optional<OperatorVerdict> OperatorGate::askVerdict(const VerdictQuestion& question,
                                                        const std::atomic<bool>& stop) {
    std::unique_lock lock(m_mutex);
    if (m_mode == ApprovalMode::Autonomous) {
        return std::nullopt; // nobody is asked: a headless run would end as uncertain too
    }
    m_question = question;
    m_answer.reset();
    if (m_questionObserver) {
        auto observer = m_questionObserver;
        lock.unlock();
        observer(question);
        lock.lock();
    }
    while (!m_answer) {
        if (stop.load()) {
            m_question.reset();
            return std::nullopt;
        }
        m_changed.wait_for(lock, std::chrono::milliseconds(10));
    }
    const OperatorVerdict v = *m_answer;
    m_question.reset();
    m_answer.reset();
    return v;
}

std::optional<VerdictQuestion> OperatorGate::pendingQuestion() const {
    std::lock_guard lock(m_mutex);
    return m_question;
}

bool OperatorGate::answer(OperatorVerdict verdict) {
    std::lock_guard lock(m_mutex);
    if (!m_question || m_answer) {
        return false;
    }
    m_answer = verdict;
    m_changed.notify_all();
    return true;
}

void OperatorGate::setQuestionObserver(std::function<void(const VerdictQuestion&)> observer) {
    std::lock_guard lock(m_mutex);
    m_questionObserver = std::move(observer);
}

} // namespace evlm
