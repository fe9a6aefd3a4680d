#pragma once

// What the fingers took when a GRASP closed on something other than the object it was for: the
// gripper feels an object between its fingers, not which one. The camera tells: the object
// asked for still stands where it stood, and a graspable neighbour has left its place.

#include "engine/scenegraph.h"

#include <optional>
#include <string>

namespace evlm {

class KnowledgeBase;

/// After a GRASP of `object` that left the gripper holding something while `after` still shows
/// `object` where `before` had it: the graspable object within 20 cm of it in `before` that is
/// gone from view in `after` (or seen only as a memory, or moved more than 5 cm), the nearest
/// such; nullopt when `object` itself left or no neighbour did.
std::optional<std::string> takenInstead(const SceneGraph& before, const SceneGraph& after,
                                        const std::string& object, const KnowledgeBase& kb);

} // namespace evlm
