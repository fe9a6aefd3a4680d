#pragma once

// A gate a test's background work waits at until the test opens it.

#include <condition_variable>
#include <mutex>

namespace evlm::test {

struct Latch {
    std::mutex mutex;
    std::condition_variable cv;
    bool open = false;
    void release() {
        std::lock_guard lock(mutex);
        open = true;
        cv.notify_all();
    }
    void wait() {
        std::unique_lock lock(mutex);
        cv.wait(lock, [this] { return open; });
    }
};

} // namespace evlm::test
