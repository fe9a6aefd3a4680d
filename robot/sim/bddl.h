#pragma once

// BDDL problem files, the dialect robot-learning benchmarks (LIBERO, robosuite tasks) publish
// their tasks in, imported as simulated scenes: (:objects ...) and (:fixtures ...) become the
// simulator's objects and furniture through a type table (resources/bddl/types.json), (:regions
// ...) say where on the table they start and which drawer or inside of a fixture a name means,
// (:init ...) places them and (:goal ...) becomes the scene's formal goal, its objects named by
// descriptions ("the black bowl", "the top drawer of the dresser") so the planner, which sees
// only perception's ids, can ground them. Placement is deterministic, keeps objects apart and
// where the simulated arm reaches them (each is checked with the arm's own inverse kinematics),
// and whatever the simulator cannot express is refused by name: nothing is faked.
// The format is described in resources/bddl/README.md.

#include <nlohmann/json.hpp>

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace evlm {
class KnowledgeBase;
}

namespace evlm::robot {
struct ArmModel;
}

namespace evlm::sim {

/// What an import refuses: "<file>:<line>: <problem>; <what to do>".
class BddlError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// How BDDL types become simulated objects: categories, colours, shapes, sizes, drawers and
/// what a fixture's regions mean.
class BddlTypes {
public:
    /// JsonError naming the field for a malformed table, an unknown category or kind.
    static BddlTypes read(const nlohmann::json& j, const KnowledgeBase& kb);
    static BddlTypes load(const std::string& path, const KnowledgeBase& kb);
    /// resources/bddl/types.json with the built-in knowledge base.
    static const BddlTypes& shipped();

    struct Table;
    std::shared_ptr<const Table> table;
};

struct BddlOptions {
    /// Hide the object the goal moves inside a closed container (another drawer of a cabinet,
    /// a closed fixture, or a cabinet added for it), so the planner must explore to find it.
    bool explore = false;
    /// The scene's name; empty: "bddl_" and the file's stem.
    std::string name;
};

struct BddlImport {
    nlohmann::json scene;           ///< a scene file (resources/scenes/README.md); it loads
    std::vector<std::string> notes; ///< what was approximated, one sentence each
};

/// Imports one problem. `file` names it in messages. Throws BddlError only.
BddlImport importBddl(std::string_view text, const std::string& file, const BddlTypes& types,
                      const KnowledgeBase& kb, const robot::ArmModel& arm,
                      const BddlOptions& options = {});

} // namespace evlm::sim
