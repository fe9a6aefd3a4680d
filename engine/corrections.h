#pragma once

// The operator's corrections to the scene graph: a wrong category fixed, a missed object added,
// a relation perception got wrong removed. They hold from the moment they are made: every graph
// perceived afterwards is corrected before the planner and the validator see it, until the
// operator undoes them. The loop records every change of the list in the session.

#include "engine/scenegraph.h"

#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace evlm {

struct GraphCorrection {
    enum class Kind {
        AddNode,    ///< `node` joins the graph (if no node has its id)
        RemoveNode, ///< the node `node.id` and its relations leave the graph
        SetNode,    ///< category, colour, state and attributes of `node.id` become `node`'s
        AddEdge,    ///< `edge` is stated (if both ends are in the graph)
        RemoveEdge, ///< `edge`, in either spelling, is no longer stated
    };
    Kind kind = Kind::SetNode;
    SceneNode node;
    SceneEdge edge;

    bool operator==(const GraphCorrection&) const = default;
};

std::string_view nameOf(GraphCorrection::Kind kind); ///< "add_node", "remove_node", ...

/// "set banana_1: category banana, colour yellow", "remove relation cup front drawer"
std::string toText(const GraphCorrection& correction);

/// The graph with the corrections applied in order; a correction about an object the graph
/// does not hold (out of view now) changes nothing.
SceneGraph applyCorrections(const SceneGraph& graph,
                            const std::vector<GraphCorrection>& corrections);

void to_json(nlohmann::json& j, const GraphCorrection& c);
void from_json(const nlohmann::json& j, GraphCorrection& c);

/// The list the operator edits on the GUI thread and the loop reads on its own: each change
/// gets a new version, so the loop knows when to record it.
class CorrectionList {
public:
    void set(std::vector<GraphCorrection> corrections) {
        std::lock_guard lock(m_mutex);
        m_corrections = std::move(corrections);
        ++m_version;
    }
    std::pair<int, std::vector<GraphCorrection>> get() const {
        std::lock_guard lock(m_mutex);
        return {m_version, m_corrections};
    }

private:
    mutable std::mutex m_mutex;
    std::vector<GraphCorrection> m_corrections;
    int m_version = 0;
};

} // namespace evlm
