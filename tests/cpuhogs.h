#pragma once

// Busy threads on every core, and one more, while it lives: a loaded machine for a test that
// must give the same result whatever else the machine does.

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace evlm::test {

class CpuHogs {
public:
    CpuHogs() {
        const unsigned n = std::max(2u, std::thread::hardware_concurrency()) + 1;
        for (unsigned i = 0; i < n; ++i)
            m_threads.emplace_back([this] {
                volatile double x = 1.0;
                while (!m_quit.load(std::memory_order_relaxed))
                    x = x * 1.0000001 + 1e-9;
            });
    }
    ~CpuHogs() {
        m_quit = true;
        for (auto& t : m_threads)
            t.join();
    }
    CpuHogs(const CpuHogs&) = delete;
    CpuHogs& operator=(const CpuHogs&) = delete;

private:
    std::atomic<bool> m_quit{false};
    std::vector<std::thread> m_threads;
};

} // namespace evlm::test
