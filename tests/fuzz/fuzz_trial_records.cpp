// `bench tables` trial records on arbitrary bytes, as `bench merge` reads them from other
// machines' folders: the reader answers with figures or a problem, throws nothing, and the
// figures it gives are counts a table can print.

#include "app/cli/trialrecord.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::string problem;
    const auto one = evlm::cli::readTrialRecord(text, problem);
    if (one) {
        if (one->trials != 1 || one->successes < 0 || one->successes > 1 || one->steps < 0 ||
            !std::isfinite(one->wall) || !evlm::cli::isTrialRecord(text)) {
            std::abort();
        }
        evlm::cli::CellFigures cell;
        cell.add(*one);
        if (cell.rate() < 0 || cell.rate() > 1) {
            std::abort();
        }
    } else if (problem.empty()) {
        std::abort(); // a record refused says why
    }
    return 0;
}
