#include "robot/ur/emulator/lockstep.h"

namespace evlm::ur::emulator {

namespace {
/// The runner the calling thread is, and whose.
struct Current {
    const Lockstep* owner = nullptr;
    int id = 0;
};
thread_local Current t_current;
} // namespace

int Lockstep::add() {
    if (!m_enabled)
        return 0;
    const int id = ++m_nextId;
    m_runners.emplace(id, Runner{});
    return id;
}

void Lockstep::begin(std::unique_lock<std::mutex>& lock, std::condition_variable& changed, int id) {
    if (id == 0 || m_runners.find(id) == m_runners.end())
        return;
    t_current = {this, id};
    changed.wait(lock, [&] { return m_turn == id; });
    m_runners[id].started = true;
}

void Lockstep::end(std::condition_variable& changed, int id) {
    if (id == 0)
        return;
    m_runners.erase(id);
    if (t_current.owner == this && t_current.id == id)
        t_current = {};
    if (m_turn == id) {
        m_turn = 0;
        changed.notify_all();
    }
}

void Lockstep::cancel(int id) {
    const auto it = m_runners.find(id);
    if (it != m_runners.end())
        it->second.cancelled = true;
}

bool Lockstep::onRunner() const {
    return m_enabled && t_current.owner == this && t_current.id != 0 &&
           m_runners.find(t_current.id) != m_runners.end();
}

bool Lockstep::mayGo(const Runner& r) const {
    return !r.started || r.cancelled || (r.done && (*r.done)());
}

void Lockstep::wait(std::unique_lock<std::mutex>& lock, std::condition_variable& changed,
                    const std::function<bool()>& done) {
    if (done())
        return;
    const int id = t_current.id;
    Runner& r = m_runners.at(id);
    if (r.cancelled)
        return;
    r.done = &done;
    m_turn = 0;
    changed.notify_all();
    changed.wait(lock, [&] { return m_turn == id; });
    r.done = nullptr;
}

void Lockstep::runTurns(std::unique_lock<std::mutex>& lock, std::condition_variable& changed) {
    int last = 0;
    for (;;) {
        auto it = m_runners.upper_bound(last);
        while (it != m_runners.end() && !mayGo(it->second))
            ++it;
        if (it == m_runners.end())
            return;
        last = it->first;
        m_turn = last;
        changed.notify_all();
        changed.wait(lock, [&] { return m_turn != last; });
    }
}

} // namespace evlm::ur::emulator
