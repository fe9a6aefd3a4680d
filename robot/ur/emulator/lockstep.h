#pragma once

// The emulator's program threads in step with its clock, so a seeded run gives the same
// events whatever else the machine does. A program thread (a runner) runs only in its turn:
// each control period, after the clock has advanced the model, every runner whose wait is over
// (its motion ended, its sleep or sync ran out) gets one turn, in the order the runners were
// started, as a controller's round-robin gives each thread its slice of the period. A turn
// ends when the runner waits again or ends. So the controller time at which a program's next
// command takes effect depends on the program and the model alone, never on when the
// scheduler of the machine lets a thread run; the clock waits for a turn to end, however long
// it takes in real time.
//
// Every method is called with the controller's mutex held (`lock`); the condition variable
// is the controller's, on which every change is announced.

#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>

namespace evlm::ur::emulator {

class Lockstep {
public:
    /// Off (the default) every wait is a plain wait: a controller driven by hand in a test.
    void enable(bool on) { m_enabled = on; }
    bool enabled() const { return m_enabled; }

    /// A runner queued for its first turn (in the next period); 0 when lockstep is off.
    int add();
    /// On the runner's own thread: blocks until its first turn.
    void begin(std::unique_lock<std::mutex>& lock, std::condition_variable& changed, int id);
    /// The runner is gone (its thread ends); its turn, if it has it, ends.
    void end(std::condition_variable& changed, int id);
    /// Its wait ends at the next turn, whatever it waits for (kill, or the main program's end).
    void cancel(int id);
    /// Whether the calling thread is one of this lockstep's runners.
    bool onRunner() const;

    /// A runner's wait: returns at once when `done` holds; otherwise ends the turn and returns
    /// in the first turn at which `done` holds (evaluated by the clock, under the lock) or the
    /// wait is cancelled.
    void wait(std::unique_lock<std::mutex>& lock, std::condition_variable& changed,
              const std::function<bool()>& done);

    /// The clock, after each period's advance: gives every runner that may go its turn, in
    /// order, and returns when each has had it.
    void runTurns(std::unique_lock<std::mutex>& lock, std::condition_variable& changed);

private:
    struct Runner {
        bool started = false; ///< has had its first turn
        bool cancelled = false;
        const std::function<bool()>* done = nullptr; ///< what it waits for; null while it runs
    };
    bool mayGo(const Runner& r) const;

    bool m_enabled = false;
    std::map<int, Runner> m_runners;
    int m_nextId = 0;
    int m_turn = 0; ///< the runner whose turn it is; 0: the clock's
};

} // namespace evlm::ur::emulator
