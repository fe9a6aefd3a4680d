#include "engine/corrections.h"

#include "engine/jsonread_p.h"
#include "engine/names_p.h"

#include <nlohmann/json.hpp>

#include <algorithm>

namespace evlm {

namespace {

constexpr detail::EnumName<GraphCorrection::Kind> kKinds[] = {
    {GraphCorrection::Kind::AddNode, "add_node"},
    {GraphCorrection::Kind::RemoveNode, "remove_node"},
    {GraphCorrection::Kind::SetNode, "set_node"},
    {GraphCorrection::Kind::AddEdge, "add_edge"},
    {GraphCorrection::Kind::RemoveEdge, "remove_edge"},
};

std::string describeNode(const SceneNode& n) {
    std::string out = "category " + n.category;
    if (!n.color.empty()) {
        out += ", colour " + n.color;
    }
    if (n.state) {
        out += ", " + std::string(nameOf(*n.state));
    }
    for (const auto& [k, v] : attributesAsText(n)) {
        out += ", " + k + " " + v;
    }
    return out;
}

bool sameFact(const SceneEdge& a, const SceneEdge& b) {
    return canonical(a) == canonical(b);
}

} // namespace

std::string_view nameOf(GraphCorrection::Kind kind) {
    return detail::nameIn(kKinds, kind);
}

std::string toText(const GraphCorrection& c) {
    switch (c.kind) {
    case GraphCorrection::Kind::AddNode:
        return "add " + c.node.id + " (" + describeNode(c.node) + ")";
    case GraphCorrection::Kind::RemoveNode:
        return "remove " + c.node.id;
    case GraphCorrection::Kind::SetNode:
        return "set " + c.node.id + ": " + describeNode(c.node);
    case GraphCorrection::Kind::AddEdge:
        return "add relation " + toText(c.edge);
    case GraphCorrection::Kind::RemoveEdge:
        return "remove relation " + toText(c.edge);
    }
    return {};
}

SceneGraph applyCorrections(const SceneGraph& graph,
                            const std::vector<GraphCorrection>& corrections) {
    SceneGraph g = graph;
    for (const auto& c : corrections) {
        switch (c.kind) {
        case GraphCorrection::Kind::AddNode:
            if (!g.contains(c.node.id) && isValidObjectId(c.node.id)) {
                g.nodes.push_back(c.node);
            }
            break;
        case GraphCorrection::Kind::RemoveNode:
            std::erase_if(g.nodes, [&](const SceneNode& n) { return n.id == c.node.id; });
            std::erase_if(g.edges, [&](const SceneEdge& e) {
                return e.from == c.node.id || e.to == c.node.id;
            });
            break;
        case GraphCorrection::Kind::SetNode:
            if (SceneNode* n = g.node(c.node.id)) {
                n->category = c.node.category;
                n->color = c.node.color;
                n->state = c.node.state;
                n->attributes = c.node.attributes;
                n->size = c.node.size;
                n->handle = c.node.handle;
                n->door = c.node.door;
                n->lyingAxis = c.node.lyingAxis;
            }
            break;
        case GraphCorrection::Kind::AddEdge:
            if (g.contains(c.edge.from) && g.contains(c.edge.to) && c.edge.from != c.edge.to &&
                std::none_of(g.edges.begin(), g.edges.end(),
                             [&](const SceneEdge& e) { return sameFact(e, c.edge); })) {
                g.edges.push_back(c.edge);
            }
            break;
        case GraphCorrection::Kind::RemoveEdge:
            std::erase_if(g.edges, [&](const SceneEdge& e) { return sameFact(e, c.edge); });
            break;
        }
    }
    return g;
}

void to_json(nlohmann::json& j, const GraphCorrection& c) {
    j = {{"kind", std::string(nameOf(c.kind))}};
    if (c.kind == GraphCorrection::Kind::AddEdge || c.kind == GraphCorrection::Kind::RemoveEdge) {
        j["edge"] = c.edge;
    } else {
        j["node"] = c.node;
    }
}

void from_json(const nlohmann::json& j, GraphCorrection& c) {
    const detail::JsonReader in(j, "");
    in.expectObject({"kind", "node", "edge"});
    const auto kind = detail::findIn(kKinds, in.requiredString("kind"));
    if (!kind) {
        in.failAt("kind", "unknown correction \"" + in.requiredString("kind") +
                              "\"; use add_node, remove_node, set_node, add_edge or remove_edge");
    }
    c = {};
    c.kind = *kind;
    if (c.kind == GraphCorrection::Kind::AddEdge || c.kind == GraphCorrection::Kind::RemoveEdge) {
        c.edge = detail::readSceneEdge(in.field("edge"));
    } else {
        c.node = detail::readSceneNode(in.field("node"));
    }
}

} // namespace evlm
