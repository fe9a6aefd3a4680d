// The digital twin on arbitrary scene graphs (what perception or a VLM answer makes of a
// frame): the graph reader refuses with a JsonError naming the field; a graph it accepts is
// played by the twin for GRASP, OPEN and PLACE of its first nodes, and the twin throws nothing
// (a graph it cannot play gives a forecast that did not run).

#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "robot/rig.h"
#include "robot/sim/digitaltwin.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace evlm;
    const std::string text(reinterpret_cast<const char*>(data), size);
    SceneGraph graph;
    try {
        graph = parseJsonText(text).get<SceneGraph>();
    } catch (const JsonError&) {
        return 0;
    }
    static sim::SimulatedTwin twin(KnowledgeBase::builtIn(), robot::ur5ArmModel());
    const std::size_t n = std::min<std::size_t>(graph.nodes.size(), 3);
    for (std::size_t i = 0; i < n; ++i) {
        const SceneNode& a = graph.nodes[i];
        const SceneNode& b = graph.nodes[(i + 1) % graph.nodes.size()];
        for (const std::string& step :
             {"GRASP " + a.id, "OPEN " + a.id, "PLACE " + a.id + " in " + b.id}) {
            Action action;
            try {
                action = parseAction(step);
            } catch (const std::exception&) {
                continue; // an id no plan could name
            }
            PrimitiveRequest r{action, a, b, {}, {}};
            const TwinForecast f = twin.preview(graph, r, i == 1 ? a.id : std::string());
            (void)f.problems();
        }
    }
    return 0;
}
