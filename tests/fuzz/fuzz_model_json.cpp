// The data model's JSON forms (scene graph, dual-stage plan, feedback, action, correction,
// plan finding) on arbitrary bytes: the first byte picks the type; only JsonError may leave.

#include "engine/action.h"
#include "engine/corrections.h"
#include "engine/feedback.h"
#include "engine/jsontext.h"
#include "engine/plan.h"
#include "engine/planverifier.h"
#include "engine/scenegraph.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) {
        return 0;
    }
    const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
    try {
        switch (data[0] % 6) {
        case 0: {
            const auto g = evlm::fromJsonText<evlm::SceneGraph>(text);
            (void)evlm::compactText(g);
            break;
        }
        case 1: {
            const auto p = evlm::fromJsonText<evlm::DualStagePlan>(text);
            (void)evlm::verifyPlan(evlm::SceneGraph{}, "", p);
            break;
        }
        case 2:
            (void)evlm::fromJsonText<evlm::Feedback>(text);
            break;
        case 3:
            (void)evlm::toText(evlm::fromJsonText<evlm::Action>(text));
            break;
        case 4:
            (void)evlm::fromJsonText<evlm::GraphCorrection>(text);
            break;
        default:
            (void)evlm::fromJsonText<evlm::PlanFinding>(text);
            break;
        }
    } catch (const evlm::JsonError&) {
    }
    return 0;
}
