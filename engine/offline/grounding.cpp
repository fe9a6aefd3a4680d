#include "engine/offline/grounding.h"

#include "engine/knowledgebase.h"
#include "engine/offline/believedstate.h"
#include "engine/placespot.h"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace evlm {

namespace {

/// Plans a description may stay ambiguous (a twin missed, a phantom beside it) before the goal
/// is refused as ambiguous: the frames between them may show what tells the candidates apart.
constexpr int kAmbiguousPlans = 3;
/// Plans a grounding may be doubted (a part or a twin seems missed) before it is taken as it
/// is: exploring or a second look usually shows the one missed.
constexpr int kDoubtedPlans = 3;

} // namespace

DescriptionGrounding::DescriptionGrounding(const KnowledgeBase& kb)
    : m_kb(kb) {}

void DescriptionGrounding::reset() {
    m_first = {};
    m_grounded.clear();
    m_ambiguous.clear();
    m_doubted.clear();
    m_changes.clear();
}

bool DescriptionGrounding::doubt(const std::string& description) {
    return ++m_doubted[description] <= kDoubtedPlans;
}

bool DescriptionGrounding::mayMissASibling(const std::string& id, const SceneGraph& start) const {
    const SceneNode* part = start.node(id);
    if (!part || !m_kb.isA(part->category, "furniture_part")) {
        return false;
    }
    const auto of = part->attributes.find("part_of");
    const SceneNode* whole = of == part->attributes.end() ? nullptr : start.node(of->second);
    const auto wholeSize = whole ? nodeSize(*whole) : std::nullopt;
    if (!whole || !whole->position || !wholeSize) {
        return false;
    }
    // The parts' spans along the height (axis 2) and across (axis 1) of the front.
    std::vector<std::pair<double, double>> spans[3];
    double smallest[3] = {1e9, 1e9, 1e9};
    for (const auto& n : start.nodes) {
        const auto it = n.attributes.find("part_of");
        const auto size = nodeSize(n);
        if (it == n.attributes.end() || it->second != whole->id || !n.position || !size) {
            continue;
        }
        const double c[3] = {n.position->x, n.position->y, n.position->z};
        for (int a = 1; a < 3; ++a) {
            spans[a].emplace_back(c[a] - (*size)[a] / 2, c[a] + (*size)[a] / 2);
            smallest[a] = std::min(smallest[a], (*size)[a]);
        }
    }
    const double centre[3] = {whole->position->x, whole->position->y, whole->position->z};
    // Furniture stands on what holds it: a box fitted to what shows of it may stop short of
    // a bottom drawer the detector missed, its support's top does not.
    double bottom = centre[2] - (*wholeSize)[2] / 2;
    for (const auto& e : start.edges) {
        const SceneNode* below =
            e.from == whole->id && e.relation == Relation::On ? start.node(e.to) : nullptr;
        const auto belowSize = below ? nodeSize(*below) : std::nullopt;
        if (below && below->position && belowSize) {
            bottom = std::min(bottom, below->position->z + (*belowSize)[2] / 2);
        }
    }
    for (int a = 1; a < 3; ++a) {
        // Its panels and plinth may show between the parts: a gap counts from 3/5 of a part.
        constexpr double kRim = 0.03;
        double at = (a == 2 ? bottom : centre[a] - (*wholeSize)[a] / 2) + kRim;
        const double end = centre[a] + (*wholeSize)[a] / 2 - kRim;
        std::sort(spans[a].begin(), spans[a].end());
        double gap = 0.0;
        for (const auto& [lo, hi] : spans[a]) {
            gap = std::max(gap, lo - at);
            at = std::max(at, hi);
        }
        gap = std::max(gap, end - at);
        if (!spans[a].empty() && gap >= std::max(0.05, 0.6 * smallest[a])) {
            return true;
        }
    }
    return false;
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
                                                        const SceneGraph& firstSeen,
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
        if (!had && namesAPlace(d, m_kb) && mayMissASibling(id, firstSeen) && doubt(d)) {
            return std::nullopt; // the one meant may be the one missed: look again first
        }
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
    const auto before = m_grounded;
    std::map<std::string, std::optional<std::string>> ids;
    for (const std::string& d : goal.descriptions()) {
        ids[d] = ground(d, state, start, believed, hiddenPlaces);
    }
    // Two descriptions by place that name one object ("the left plate" and "the right plate"
    // both the one plate seen) say that the other is missed: look again before binding.
    std::map<std::string, int> named;
    for (const auto& [d, id] : ids) {
        named[id && namesAPlace(d, m_kb) ? *id : std::string()] += 1;
    }
    for (auto& [d, id] : ids) {
        if (id && namesAPlace(d, m_kb) && named[*id] > 1 && doubt(d)) {
            // Not grounded this time: what it named before still stands.
            const auto was = before.find(d);
            if (was == before.end()) {
                m_grounded.erase(d);
            } else {
                m_grounded[d] = was->second;
            }
            const std::string& description = d; // a lambda may not capture a binding (C++20)
            std::erase_if(m_changes, [&](const Change& c) { return c.description == description; });
            id.reset();
        }
    }
    return goal.bind([&](const std::string& d) {
        const auto it = ids.find(d);
        return it == ids.end() ? ground(d, state, start, believed, hiddenPlaces) : it->second;
    });
}

bool DescriptionGrounding::groundsByPlace() const {
    return std::any_of(m_grounded.begin(), m_grounded.end(),
                       [&](const auto& g) { return describesByPlace(g.first, m_kb); });
}

} // namespace evlm
