#pragma once

// How QCOMPARE prints the engine's value types when a comparison fails: as their JSON.
// QTest finds these by argument-dependent lookup.

#include "engine/action.h"
#include "engine/feedback.h"
#include "engine/plan.h"
#include "engine/planverifier.h"
#include "engine/scenegraph.h"

#include <QByteArray>

#include <nlohmann/json.hpp>

namespace evlm {

template <typename T>
char* printAsJson(const T& value) {
    return qstrdup(nlohmann::json(value).dump().c_str());
}

inline char* toString(const SceneNode& v) {
    return printAsJson(v);
}
inline char* toString(const SceneEdge& v) {
    return printAsJson(v);
}
inline char* toString(const SceneGraph& v) {
    return printAsJson(v);
}
inline char* toString(const NodeChange& v) {
    return printAsJson(v);
}
inline char* toString(const GraphDiff& v) {
    return printAsJson(v);
}
inline char* toString(const ObjectRef& v) {
    return printAsJson(v);
}
inline char* toString(const Action& v) {
    return printAsJson(v);
}
inline char* toString(const StagePlan& v) {
    return printAsJson(v);
}
inline char* toString(const DualStagePlan& v) {
    return printAsJson(v);
}
inline char* toString(const Feedback& v) {
    return printAsJson(v);
}
inline char* toString(const PlanFinding& v) {
    return printAsJson(v);
}

} // namespace evlm
