#pragma once

// The approval gate the console drives. The loop passes every step through it; the gate lets a
// step through on its own only when no approval is due (autonomous, or a step that touches no
// marked object) and the run is not paused. Otherwise the step waits for the operator's decision
// about that very proposal: changing the mode while it waits applies from the next step, so a
// proposal once shown is never let through without an answer; a step held only by pause that
// comes to need approval (its object marked, the mode switched) waits for one too. Pause holds
// every step; Step lets one through. In approval mode it also puts to the operator what the
// validator cannot tell (did the step work?) and waits for the answer. Everything is safe from
// any thread.

#include "engine/taskloop.h"

#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <set>

namespace evlm {

class OperatorGate : public ApprovalGate {
public:
    void setMode(ApprovalMode mode);
    ApprovalMode mode() const override;
    void setMarkedObjects(std::set<std::string> ids);
    std::set<std::string> markedObjects() const;

    void setPaused(bool paused);
    bool isPaused() const;
    /// While paused without a proposal waiting for approval: let the next step through.
    void stepOnce();

    /// The proposal waiting for the operator's decision, if one is.
    std::optional<StepProposal> pending() const;
    /// The decision about the proposal with this serial; false (and nothing happens) when that
    /// proposal is not the one waiting.
    bool submit(int serial, const Decision& decision);

    /// Called on the loop's thread when a proposal starts to wait for the operator, or a step
    /// is held by pause; keep it short (queue a signal).
    void setWaitObserver(std::function<void(const StepProposal&, bool needsApproval)> observer);

    Decision decide(const StepProposal& proposal, const std::atomic<bool>& stop) override;

    /// In approval mode (every step, or marked objects) the operator is asked whether a step
    /// worked when the validator cannot tell; autonomous, nobody is asked (nullopt).
    std::optional<OperatorVerdict> askVerdict(const VerdictQuestion& question,
                                              const std::atomic<bool>& stop) override;
    /// The question waiting for the operator's answer, if one is.
    std::optional<VerdictQuestion> pendingQuestion() const;
    /// Answers the waiting question; false (and nothing happens) when none waits.
    bool answer(OperatorVerdict verdict);
    /// Called on the loop's thread when a question starts to wait; keep it short.
    void setQuestionObserver(std::function<void(const VerdictQuestion&)> observer);

private:
    bool needsApproval(const Action& step) const; // m_mutex held

    mutable std::mutex m_mutex;
    std::condition_variable m_changed;
    ApprovalMode m_mode = ApprovalMode::Autonomous;
    std::set<std::string> m_marked;
    bool m_paused = false;
    int m_stepCredit = 0;
    std::optional<StepProposal> m_pending;
    std::optional<Decision> m_decision;
    std::function<void(const StepProposal&, bool)> m_observer;
    std::optional<VerdictQuestion> m_question;
    std::optional<OperatorVerdict> m_answer;
    std::function<void(const VerdictQuestion&)> m_questionObserver;
};

} // namespace evlm
