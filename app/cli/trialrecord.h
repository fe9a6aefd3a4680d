#pragma once

// The figures of `bench tables` cells, read back from the trial records under OUT/trials/: what
// `bench merge` and a resumed run read from files other machines wrote. A record that does not
// read (cut short, another shape) counts as not run; nothing thrown leaves the reader.

#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace evlm::cli {

struct CellFigures {
    int trials = 0;
    int successes = 0;
    int falseSuccesses = 0;
    double steps = 0, planner = 0, validator = 0, perception = 0, vlmCalls = 0, tokensIn = 0,
           tokensOut = 0, wall = 0;
    /// The failures injected, by kind (robot/sim/failureprofile.h), and of those how many the
    /// validator caught on the step they happened.
    struct Injected {
        int injected = 0;
        int caught = 0;
        int harmless = 0; ///< the step's effect held all the same: rightly not caught
    };
    std::map<std::string, Injected> injected;
    double rate() const { return trials ? double(successes) / trials : 0.0; }
    void add(const CellFigures& one);
};

/// One trial's record as figures, or nullopt with `problem` saying why it does not read.
std::optional<CellFigures> readTrialRecord(std::string_view text, std::string& problem);

/// Whether a record reads as a finished trial (a rerun skips it).
bool isTrialRecord(std::string_view text);

} // namespace evlm::cli
