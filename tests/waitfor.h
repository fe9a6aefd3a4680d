#pragma once

// Polls a condition that another thread (an emulator, a driver) makes true: true as soon as it
// holds, false when `within` passes first.

#include <chrono>
#include <functional>
#include <thread>

inline bool waitFor(const std::function<bool()>& done,
                    std::chrono::milliseconds within = std::chrono::seconds(20)) {
    const auto deadline = std::chrono::steady_clock::now() + within;
    while (!done()) {
        if (std::chrono::steady_clock::now() > deadline)
            return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
}
