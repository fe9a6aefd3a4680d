#pragma once

// A scene graph as the goal checker and the description grounding see it: what rests on or in
// what, what is open, what is held, where each object is. Supports are indexed once: the
// planner asks about them thousands of times per plan with hundreds of objects.

#include "engine/formalgoal.h"
#include "engine/scenegraph.h"

#include <map>
#include <string>

namespace evlm {

class BelievedState : public GoalState {
public:
    /// `g` must outlive the state.
    BelievedState(const SceneGraph& g, std::string held);

    std::vector<std::string> objectIds() const override { return m_graph.ids(); }
    std::string categoryOf(std::string_view id) const override;
    bool isIn(std::string_view x, std::string_view c) const override;
    bool isOn(std::string_view x, std::string_view s) const override;
    bool isOpen(std::string_view x) const override;
    bool isClosed(std::string_view x) const override;
    bool isHeld(std::string_view x) const override { return !m_held.empty() && m_held == x; }
    std::vector<std::string> colorsOf(std::string_view x) const override;
    std::optional<std::array<double, 3>> positionOf(std::string_view x) const override;
    /// A drawer of its dresser (perception's "part_of"; else one standing in front of it), a
    /// cup in a box.
    bool belongsTo(std::string_view part, std::string_view whole) const override;
    std::optional<Extent> extentOf(std::string_view x) const override;

private:
    const SceneNode* node(std::string_view id) const;

    const SceneGraph& m_graph;
    std::string m_held;
    std::multimap<std::string, std::pair<Relation, std::string>, std::less<>> m_support;
    std::map<std::string, const SceneNode*, std::less<>> m_nodes;
};

} // namespace evlm
