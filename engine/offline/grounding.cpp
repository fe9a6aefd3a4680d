#include "engine/offline/grounding.h"

#include "engine/knowledgebase.h"
#include "engine/offline/believedstate.h"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace evlm {

namespace {

/// Plans a description may stay ambiguous (a twin missed, a phantom beside it) before the goal
/// is refused as ambiguous: the frames between them may show what tells the candidates apart.
constexpr int kAmbiguousPlans = 3;

} // namespace

DescriptionGrounding::DescriptionGrounding(const KnowledgeBase& kb)
    : m_kb(kb) {}

void DescriptionGrounding::reset() {
    m_first = {};
    m_grounded.clear();
    m_ambiguous.clear();
    m_changes.clear();
}

void DescriptionGrounding::observe(const SceneGraph& believed) {
    std::set<std::string> added;
    for (const auto& n : believed.nodes) {
        if (!m_first.contains(n.id)) {
            m_first.nodes.push_back(n);
            added.insert(n.id);
        }
    }
    // The relations of the first sight: where it stood then ("the bowl in the top drawer").
    for (const auto& e : believed.edges) {
        if ((added.count(e.from) || added.count(e.to)) &&
            !m_first.hasRelation(e.from, e.relation, e.to)) {
            m_first.edges.push_back(e);
        }
    }
}

SceneGraph DescriptionGrounding::firstSight(const SceneGraph& believed) const {
    SceneGraph start;
    for (const auto& n : believed.nodes) {
        const SceneNode* first = m_first.node(n.id);
        start.nodes.push_back(first ? *first : n);
    }
    for (const auto& e : m_first.edges) {
        if (believed.contains(e.from) && believed.contains(e.to)) {
            start.edges.push_back(e);
        }
    }
    return start;
}

std::optional<std::string> DescriptionGrounding::ground(const std::string& d,
                                                        const GoalState& start,
                                                        const SceneGraph& believed,
                                                        bool hiddenPlaces) {
    const auto before = m_grounded.find(d);
    const bool had = before != m_grounded.end() && believed.contains(before->second);
    if (hiddenPlaces && describesByPlace(d, m_kb)) {
        // "The bowl at the front" of those seen may not be the one meant.
        return had ? std::optional(before->second) : std::nullopt;
    }
    try {
        const std::string id = resolveDescription(d, start, m_kb);
        m_ambiguous.erase(d);
        if (had && before->second != id) {
            m_changes.push_back({d, before->second, id});
        }
        m_grounded[d] = id;
        return id;
    } catch (const DescriptionError& e) {
        if (had) {
            return before->second; // an object that looked like it turned up since
        }
        if (e.ambiguous() && ++m_ambiguous[d] >= kAmbiguousPlans) {
            throw std::invalid_argument(std::string("the goal is ambiguous: ") + e.what());
        }
        return std::nullopt; // looked for like a named object not seen yet
    }
}

FormalGoal DescriptionGrounding::bind(const FormalGoal& goal, const SceneGraph& believed,
                                      bool hiddenPlaces) {
    m_changes.clear();
    const SceneGraph start = firstSight(believed);
    const BelievedState state(start, "");
    return goal.bind(
        [&](const std::string& d) { return ground(d, state, believed, hiddenPlaces); });
}

bool DescriptionGrounding::groundsByPlace() const {
    return std::any_of(m_grounded.begin(), m_grounded.end(),
                       [&](const auto& g) { return describesByPlace(g.first, m_kb); });
}

} // namespace evlm
