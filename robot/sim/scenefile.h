#pragma once

// Scene files: a world, its English goal and the formal goal that decides success. The schema
// is documented in resources/scenes/README.md. Errors are JsonError values whose what() reads
// "<file>: objects[3].category: <reason>".

#include "engine/action.h"
#include "engine/formalgoal.h"
#include "robot/sim/world.h"

#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <vector>

namespace evlm::sim {

struct Scene {
    std::string file;
    std::string name;        ///< short and unique: "task5_fruit_drawer"
    std::string title;       ///< for menus: "Task 5: complex exploration and interaction"
    std::string description; ///< what the scene tests
    std::string goal;        ///< the English goal an operator types
    FormalGoal formalGoal;
    World world;
    /// A sequence of steps that reaches the goal from the initial state when no primitive fails:
    /// proof that the scene can be solved, and the benchmark's workload. May be empty.
    std::vector<Action> solution;

    /// True when the world's true state satisfies the formal goal.
    bool goalReached() const { return formalGoal.holds(world, world.knowledge()); }
};

Scene loadScene(const std::string& path, const KnowledgeBase& kb);
Scene parseScene(const nlohmann::json& j, const std::string& file, const KnowledgeBase& kb);

/// The scene files shipped in resources/scenes, sorted by name.
std::vector<std::string> shippedScenes();

/// The RGB value of a colour name ("blue", "wood"); nullopt for a name not in the table.
std::optional<Eigen::Vector3f> namedColor(std::string_view name);

} // namespace evlm::sim
