#include "engine/robot.h"

namespace evlm {

std::string_view nameOf(PrimitiveOutcome outcome) {
    switch (outcome) {
    case PrimitiveOutcome::Succeeded:
        return "succeeded";
    case PrimitiveOutcome::Failed:
        return "failed";
    case PrimitiveOutcome::Stopped:
        return "stopped";
    case PrimitiveOutcome::Fault:
        return "fault";
    }
    return "failed";
}

} // namespace evlm
