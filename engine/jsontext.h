#pragma once

// Reading JSON text and files with errors that say where the text is broken.

#include "engine/jsonerror.h"

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace evlm {

/// Parses JSON text; a syntax error becomes a JsonError whose problem gives line and column.
nlohmann::json parseJsonText(std::string_view text);

/// Reads and parses a file. Errors name the file: "scene.json: line 3, column 7: ...".
nlohmann::json readJsonFile(const std::string& path);

/// Parses and converts in one go.
template <typename T>
T fromJsonText(std::string_view text) {
    return parseJsonText(text).get<T>();
}

/// Reads and parses a file and hands it to `read` (a reader of the document); every error
/// starts with the file's name, then the field: "noise.json: depth.quantum: a number ...".
template <typename Read>
auto readJsonFileWith(const std::string& path, Read read) {
    const nlohmann::json j = readJsonFile(path);
    try {
        return read(j);
    } catch (const JsonError& e) {
        throw JsonError(e.path().empty() ? path : path + ": " + e.path(), e.problem());
    }
}

/// Reads, parses and converts a file; every error starts with the file's name, then the field:
/// "graph.json: edges[1].relation: unknown relation \"near\"; use above, ...".
template <typename T>
T readJsonFileAs(const std::string& path) {
    return readJsonFileWith(path, [](const nlohmann::json& j) { return j.get<T>(); });
}

} // namespace evlm
