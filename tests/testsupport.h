#pragma once

// Shared by the engine's tests: how QCOMPARE prints the engine's value types (as their JSON,
// found by argument-dependent lookup), and the check that malformed JSON is refused with an
// error naming the field and the problem.

#include "engine/action.h"
#include "engine/feedback.h"
#include "engine/jsontext.h"
#include "engine/plan.h"
#include "engine/planverifier.h"
#include "engine/scenegraph.h"

#include <QByteArray>
#include <QString>
#include <QTest>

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

/// Parsing `text` as T must throw a JsonError at `path` whose problem contains `problem`.
/// Use as the whole body of a data-driven test; it returns early on failure like QCOMPARE.
template <typename T>
void expectJsonError(const QString& text, const QString& path, const QString& problem) {
    try {
        fromJsonText<T>(text.toStdString());
        QFAIL("malformed JSON was accepted");
    } catch (const JsonError& e) {
        QCOMPARE(QString::fromStdString(e.path()), path);
        QVERIFY2(QString::fromStdString(e.problem()).contains(problem), e.what());
        if (!path.isEmpty()) {
            QVERIFY(QString::fromUtf8(e.what()).startsWith(path + QStringLiteral(": ")));
        }
    }
}

} // namespace evlm
