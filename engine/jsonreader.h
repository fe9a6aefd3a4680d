#pragma once

// Reading JSON documents with errors that name the field at fault: each reader carries the
// path from the top ("objects[3].category"), so a JsonError says exactly what to fix.

#include "engine/jsonerror.h"

#include <nlohmann/json.hpp>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

namespace evlm::detail {

using nlohmann::json;

/// A view of one JSON value and the path that leads to it from the document's top.
class JsonReader {
public:
    JsonReader(const json& value, std::string path);

    const json& value() const { return m_value; }
    const std::string& path() const { return m_path; }

    [[noreturn]] void fail(const std::string& problem) const;
    [[noreturn]] void failAt(std::string_view key, const std::string& problem) const;

    /// The value must be an object whose keys are all among `known`.
    void expectObject(std::initializer_list<std::string_view> known) const;
    void expectArray() const;
    /// The value must be an object; any keys (a map from names to values).
    void expectMap() const;

    bool has(std::string_view key) const;                                // present and not null
    JsonReader field(std::string_view key) const;                        // must be present
    std::optional<JsonReader> optionalField(std::string_view key) const; // absent or null: nullopt
    JsonReader element(std::size_t index) const;
    std::size_t size() const { return m_value.size(); }

    std::string string() const;
    bool boolean() const;
    double number() const;
    int integer() const;

    std::string requiredString(std::string_view key) const;
    std::string optionalString(std::string_view key) const; // absent or null: empty
    bool requiredBool(std::string_view key) const;

private:
    std::string childPath(std::string_view key) const;

    const json& m_value;
    std::string m_path;
};

/// Lists choices for an error message: "above, below, left or right".
std::string listChoices(std::initializer_list<std::string_view> choices);

/// What kind of JSON value this is, for error messages ("a string", "an array").
std::string describeType(const json& value);

} // namespace evlm::detail
