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
    if (m_paused) {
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
    const bool approval = needsApproval(proposal.step);
    if (approval || m_paused) {
        if (approval) {
            m_pending = proposal;
            m_decision.reset();
        }
        if (m_observer) {
            auto observer = m_observer;
            lock.unlock();
            observer(proposal, approval);
            lock.lock();
        }
    }
    while (true) {
        if (stop.load()) {
            m_pending.reset();
            m_decision.reset();
            return {Decision::Kind::Stop, {}, "stopped while the step waited", false};
        }
        if (approval) {
            if (m_decision) {
                Decision d = *m_decision;
                m_pending.reset();
                m_decision.reset();
                return d;
            }
        } else if (!m_paused || m_stepCredit > 0) {
            if (m_paused) {
                --m_stepCredit;
            }
            return {Decision::Kind::Approve, {}, {}, true};
        }
        // Woken by a decision, a mode or pause change; the timeout notices `stop`.
        m_changed.wait_for(lock, std::chrono::milliseconds(10));
    }
}

} // namespace evlm
