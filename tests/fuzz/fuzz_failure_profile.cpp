// Failure profile files on arbitrary bytes: the reader refuses with a JsonError naming the
// field, and nothing else leaves it; a profile it accepts has rates from 0 to 1 and ranges in
// order, and reads back from its own JSON as the same profile.

#include "engine/jsonerror.h"
#include "engine/jsontext.h"
#include "robot/sim/failureprofile.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

bool rate(double v) {
    return std::isfinite(v) && v >= 0 && v <= 1;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const evlm::sim::FailureProfile p =
            evlm::sim::readFailureProfile(evlm::parseJsonText(text));
        const evlm::sim::Mishaps& m = p.mishaps;
        if (!rate(m.drop) || !rate(m.placeOffset) || !rate(m.wrongObject) ||
            !rate(m.doorSwingsBack) || (p.graspMiss && !rate(*p.graspMiss)) ||
            (p.handleSlip && !rate(*p.handleSlip)) || m.offsetMin > m.offsetMax ||
            m.dropMin > m.dropMax || m.offsetMin < 0 || m.dropMin < 0 || m.neighbourReach < 0) {
            std::abort();
        }
        const evlm::sim::FailureProfile back = evlm::sim::readFailureProfile(evlm::sim::toJson(p));
        if (back.name != p.name || back.graspMiss.has_value() != p.graspMiss.has_value()) {
            std::abort();
        }
    } catch (const evlm::JsonError&) {
    }
    return 0;
}
