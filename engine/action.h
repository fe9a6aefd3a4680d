#pragma once

// A step of a plan: one of the four primitives the robot can execute (paper, section IV-A).

#include "engine/placespot.h"

#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace evlm {

enum class Primitive { Grasp, Place, Open, Close };

std::string_view nameOf(Primitive primitive); ///< "GRASP", "PLACE", "OPEN", "CLOSE"
std::optional<Primitive> primitiveFromString(std::string_view text); ///< any letter case
const std::vector<Primitive>& allPrimitives();

/// How PLACE puts the held object down: into a container or onto a surface.
enum class PlaceRelation { In, On };

std::string_view nameOf(PlaceRelation relation); ///< "in", "on"
std::optional<PlaceRelation> placeRelationFromString(std::string_view text);

/// What a step acts on: a node of the scene graph, or, in a complete stage planned before
/// exploration, a placeholder that waits for exploration ("the drawer containing only fruits").
struct ObjectRef {
    std::string id;          ///< the graph node's id; empty for a placeholder
    std::string placeholder; ///< the description waiting for exploration; empty when resolved

    static ObjectRef node(std::string id) { return {std::move(id), {}}; }
    static ObjectRef waiting(std::string description) { return {{}, std::move(description)}; }

    bool isPlaceholder() const { return id.empty() && !placeholder.empty(); }
    bool isEmpty() const { return id.empty() && placeholder.empty(); }
    /// The id, or the placeholder in angle brackets: "<the drawer containing only fruits>".
    std::string text() const;

    bool operator==(const ObjectRef&) const = default;
};

struct Action {
    Primitive primitive = Primitive::Grasp;
    ObjectRef object; ///< what is grasped, placed (the held object), opened or closed
    ObjectRef target; ///< PLACE only: where the object goes
    std::optional<PlaceRelation> relation; ///< PLACE only: in or on the target
    /// PLACE on only: where on the target, beside an object or in a region of the surface.
    std::optional<PlaceSpot> spot;

    static Action grasp(ObjectRef object) {
        return {.primitive = Primitive::Grasp, .object = std::move(object)};
    }
    static Action open(ObjectRef object) {
        return {.primitive = Primitive::Open, .object = std::move(object)};
    }
    static Action close(ObjectRef object) {
        return {.primitive = Primitive::Close, .object = std::move(object)};
    }
    static Action place(ObjectRef object, PlaceRelation relation, ObjectRef target,
                        std::optional<PlaceSpot> spot = std::nullopt) {
        return {Primitive::Place, std::move(object), std::move(target), relation, std::move(spot)};
    }

    /// Problems of shape, one sentence each: a missing object, a PLACE without target or
    /// relation, a target on a primitive that takes none, an object placed in itself.
    std::vector<std::string> problems() const;
    bool hasPlaceholder() const { return object.isPlaceholder() || target.isPlaceholder(); }

    bool operator==(const Action&) const = default;
};

/// "GRASP banana", "PLACE banana in drawer_blue", "PLACE banana in <the fruit drawer>",
/// "PLACE apple on table right of plate", "PLACE apple on table at the front_left".
std::string toText(const Action& action);

/// Parses the text form above (primitive names in any case). Throws std::invalid_argument with
/// a message that names the problem and shows the expected form.
Action parseAction(std::string_view text);

/// Parses steps separated by ';' or new lines: "OPEN drawer_blue; GRASP banana". Empty parts
/// are ignored; an error names the step's position.
std::vector<Action> parseActions(std::string_view text);

void to_json(nlohmann::json& j, const ObjectRef& ref);
void from_json(const nlohmann::json& j, ObjectRef& ref);
void to_json(nlohmann::json& j, const Action& action);
void from_json(const nlohmann::json& j, Action& action);

} // namespace evlm
