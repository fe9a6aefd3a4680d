// Every module's VLM answer reader on arbitrary text: a reader names the problem in its return
// value and throws nothing (the first byte picks the reader).

#include "engine/scenegraph.h"
#include "engine/vlm/baselines.h"
#include "engine/vlm/vlmmodules.h"
#include "engine/vlm/vlmperception.h"

#include <cstdint>
#include <string>

namespace {

evlm::SceneGraph measured() {
    evlm::SceneGraph g;
    g.nodes.push_back({.id = "banana", .category = "banana", .color = "yellow"});
    g.nodes.push_back({.id = "drawer_blue",
                       .category = "drawer",
                       .color = "blue",
                       .state = evlm::PartState::Closed});
    g.nodes.push_back({.id = "table", .category = "table", .color = "wood"});
    return g;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) {
        return 0;
    }
    const std::string answer(reinterpret_cast<const char*>(data) + 1, size - 1);
    switch (data[0] % 3) {
    case 0: {
        evlm::PlannerOutput out;
        (void)evlm::vlm::readPlannerAnswer(answer, out);
        break;
    }
    case 1: {
        evlm::PlannerOutput out;
        (void)evlm::vlm::readStepListAnswer(answer, data[0] % 2 ? "done" : "goal_reached",
                                            {"banana", "drawer_blue", "table"}, "the goal", out);
        break;
    }
    default: {
        evlm::SceneGraph graph;
        (void)evlm::vlm::readPerceptionAnswer(answer, measured(), graph);
        break;
    }
    }
    return 0;
}
