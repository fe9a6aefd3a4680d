#pragma once

// Polls a condition that another thread (an emulator, a driver) makes true: true as soon as it
// holds, false when `within` passes first. And how soon a unit test demands that a stop or a
// cancel take effect.

#include <chrono>
#include <functional>
#include <thread>

/// A stop must end the action far sooner than the action would have ended (each test's action
/// takes seconds), on a loaded CI machine under a sanitizer too. What a stop takes on an idle
/// machine is a benchmark's figure: `explorevlm-cli bench-sim` (stops) and `bench-ur`.
inline constexpr double kStopWithinMs = 1000.0;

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
