#pragma once

// The goal's descriptions ("the black bowl at the front", "the top drawer") grounded on the
// scene as it stood before the robot touched it, as far as the loop has seen it: each object
// where it was first seen. The grounding is made again on every plan, so an object found later
// (a twin the detector missed, one that was hidden in a drawer) takes the description over
// when it is the one meant, and the planner then works toward the goal it really names: a
// grounding that changed meaning is never a success.

#include "engine/formalgoal.h"
#include "engine/scenegraph.h"

#include <map>
#include <string>
#include <vector>

namespace evlm {

class KnowledgeBase;

class DescriptionGrounding {
public:
    explicit DescriptionGrounding(const KnowledgeBase& kb);

    /// Forgets every grounding and first sight, for a new task.
    void reset();

    /// Records the objects of the believed graph seen for the first time, as they are now.
    void observe(const SceneGraph& believed);

    /// A grounding that changed: `from` is what the description named before, `to` now.
    struct Change {
        std::string description;
        std::string from;
        std::string to;
    };

    /// The goal with each description bound to the object it names among the believed ones,
    /// placed where each was first seen. While `hiddenPlaces` (closed containers or covers not
    /// explored yet), a description by place keeps its earlier grounding or stays unbound: the
    /// one meant may be hidden. std::invalid_argument for a goal that stays ambiguous.
    FormalGoal bind(const FormalGoal& goal, const SceneGraph& believed, bool hiddenPlaces);

    /// What the last bind() grounded anew (an earlier grounding that named another object).
    const std::vector<Change>& changes() const { return m_changes; }
    /// Whether a grounded description picks its object by place: the goal is then not reached
    /// while anything is left unexplored, for the one meant may still be hidden there.
    bool groundsByPlace() const;

private:
    /// The believed objects, each where it was first seen, with the relations of that sight.
    SceneGraph firstSight(const SceneGraph& believed) const;
    std::optional<std::string> ground(const std::string& description, const GoalState& start,
                                      const SceneGraph& firstSeen, const SceneGraph& believed,
                                      bool hiddenPlaces);
    /// Whether the part `id` of a piece of furniture, as first seen, may have a sibling the
    /// detector missed: its whole's front shows a gap, along its height or across, as large
    /// as a part, that no part seen fills ("the bottom drawer" of two seen of three).
    bool mayMissASibling(const std::string& id, const SceneGraph& start) const;
    /// Whether a grounding is still doubted: for a few plans, so that the next frames (or
    /// what exploring shows) are looked at before the goal is bound; then it is taken.
    bool doubt(const std::string& description);

    const KnowledgeBase& m_kb;
    SceneGraph m_first; ///< every object as first seen, with the edges of that frame
    std::map<std::string, std::string> m_grounded;
    std::map<std::string, int> m_ambiguous; ///< binds a description has stayed ambiguous
    std::map<std::string, int> m_doubted;   ///< binds a description's grounding was doubted
    std::vector<Change> m_changes;
};

} // namespace evlm
