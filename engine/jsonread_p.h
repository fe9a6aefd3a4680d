#pragma once

// Private to engine/: readers of nested engine types that carry the path.

#include "engine/jsonreader.h"

namespace evlm {
struct SceneNode;
struct SceneEdge;
struct SceneGraph;
struct ObjectRef;
struct Action;
struct StagePlan;
struct PlaceSpot;
} // namespace evlm

namespace evlm::detail {
// Readers that carry the path, so nested values report "explore.steps[1].target".
SceneNode readSceneNode(const JsonReader& in);
SceneEdge readSceneEdge(const JsonReader& in);
SceneGraph readSceneGraph(const JsonReader& in);
ObjectRef readObjectRef(const JsonReader& in);
Action readAction(const JsonReader& in);
PlaceSpot readPlaceSpot(const JsonReader& in);
StagePlan readStagePlan(const JsonReader& in);
} // namespace evlm::detail
