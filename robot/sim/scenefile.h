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
    FormalGoal formalGoal;   ///< as written: the planner grounds its descriptions itself
    /// The goal success is judged by, its descriptions grounded in the initial world ("the bowl
    /// at the front" is the one at the front at the start).
    FormalGoal judgedGoal;
    World world;
    /// A sequence of steps that reaches the goal from the initial state when no primitive fails:
    /// proof that the scene can be solved, and the benchmark's workload. May be empty.
    std::vector<Action> solution;

    /// True when the world's true state satisfies the goal judged by.
    bool goalReached() const { return judgedGoal.holds(world, world.knowledge()); }

    /// Judges by `goal` from now on, its descriptions grounded in the world as it is now.
    /// std::invalid_argument names a description that matches no object or several.
    void judgeBy(const FormalGoal& goal);
};

Scene loadScene(const std::string& path, const KnowledgeBase& kb);
Scene parseScene(const nlohmann::json& j, const std::string& file, const KnowledgeBase& kb);

/// An object as a scene file writes it (resources/scenes/README.md): what readObject reads back.
nlohmann::json sceneObjectJson(const Object& object);

/// The scene files shipped in resources/scenes, sorted by name.
std::vector<std::string> shippedScenes();

/// The RGB value of a colour name ("blue", "wood"); nullopt for a name not in the table.
std::optional<Eigen::Vector3f> namedColor(std::string_view name);

} // namespace evlm::sim
