#include "engine/offline/believedstate.h"

namespace evlm {

BelievedState::BelievedState(const SceneGraph& g, std::string held)
    : m_graph(g)
    , m_held(std::move(held)) {
    for (const auto& e : g.edges) {
        if (e.relation == Relation::Inside || e.relation == Relation::On) {
            m_support.emplace(e.from, std::make_pair(e.relation, e.to));
        }
    }
    for (const auto& n : g.nodes) {
        m_nodes.emplace(n.id, &n);
    }
}

const SceneNode* BelievedState::node(std::string_view id) const {
    auto it = m_nodes.find(id);
    return it == m_nodes.end() ? nullptr : it->second;
}

std::string BelievedState::categoryOf(std::string_view id) const {
    const SceneNode* n = node(id);
    return n ? n->category : std::string();
}

bool BelievedState::isIn(std::string_view x, std::string_view c) const {
    std::string_view cur = x;
    for (int depth = 0; depth < 16; ++depth) {
        auto it = m_support.find(cur);
        if (it == m_support.end()) {
            return false;
        }
        if (it->second.first == Relation::Inside && it->second.second == c) {
            return true;
        }
        cur = it->second.second;
    }
    return false;
}

bool BelievedState::isOn(std::string_view x, std::string_view s) const {
    auto range = m_support.equal_range(x);
    for (auto it = range.first; it != range.second; ++it) {
        if (it->second.first == Relation::On && it->second.second == s) {
            return true;
        }
    }
    return false;
}

bool BelievedState::isOpen(std::string_view x) const {
    // A drawer stuck part way is neither open nor closed, as in the true state.
    const SceneNode* n = node(x);
    return n && n->state == PartState::Open && !openPartWay(*n);
}

bool BelievedState::isClosed(std::string_view x) const {
    const SceneNode* n = node(x);
    return n && n->state == PartState::Closed;
}

std::vector<std::string> BelievedState::colorsOf(std::string_view x) const {
    const SceneNode* n = node(x);
    return n && !n->color.empty() ? std::vector<std::string>{n->color} : std::vector<std::string>{};
}

std::optional<std::array<double, 3>> BelievedState::positionOf(std::string_view x) const {
    const SceneNode* n = node(x);
    if (!n || !n->position) {
        return std::nullopt;
    }
    return std::array<double, 3>{n->position->x, n->position->y, n->position->z};
}

bool BelievedState::belongsTo(std::string_view part, std::string_view whole) const {
    if (const SceneNode* n = node(part)) {
        const auto it = n->attributes.find("part_of");
        if (it != n->attributes.end() && it->second == whole) {
            return true;
        }
    }
    for (const auto& e : m_graph.edges) {
        if (e.from == part && e.to == whole &&
            (e.relation == Relation::Front || e.relation == Relation::Inside ||
             e.relation == Relation::On)) {
            return true;
        }
    }
    return isIn(part, whole);
}

std::optional<Extent> BelievedState::extentOf(std::string_view x) const {
    const SceneNode* n = node(x);
    return n ? nodeExtent(*n) : std::nullopt;
}

} // namespace evlm
