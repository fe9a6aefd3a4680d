#include "engine/jsonreader.h"

namespace evlm {

JsonError::JsonError(std::string path, std::string problem)
    : std::runtime_error((path.empty() ? std::string("(top level)") : path) + ": " + problem)
    , m_path(std::move(path))
    , m_problem(std::move(problem)) {}

} // namespace evlm

namespace evlm::detail {

JsonReader::JsonReader(const json& value, std::string path)
    : m_value(value)
    , m_path(std::move(path)) {}

void JsonReader::fail(const std::string& problem) const {
    throw JsonError(m_path, problem);
}

void JsonReader::failAt(std::string_view key, const std::string& problem) const {
    throw JsonError(childPath(key), problem);
}

std::string JsonReader::childPath(std::string_view key) const {
    return m_path.empty() ? std::string(key) : m_path + "." + std::string(key);
}

void JsonReader::expectObject(std::initializer_list<std::string_view> known) const {
    if (!m_value.is_object()) {
        fail("expected an object, found " + describeType(m_value));
    }
    for (const auto& item : m_value.items()) {
        bool isKnown = false;
        for (std::string_view k : known) {
            isKnown = isKnown || item.key() == k;
        }
        if (!isKnown) {
            failAt(item.key(), "unknown field; the known fields are " + listChoices(known));
        }
    }
}

void JsonReader::expectMap() const {
    if (!m_value.is_object()) {
        fail("expected an object, found " + describeType(m_value));
    }
}

void JsonReader::expectArray() const {
    if (!m_value.is_array()) {
        fail("expected an array, found " + describeType(m_value));
    }
}

bool JsonReader::has(std::string_view key) const {
    auto it = m_value.find(key);
    return it != m_value.end() && !it->is_null();
}

JsonReader JsonReader::field(std::string_view key) const {
    auto it = m_value.find(key);
    if (it == m_value.end() || it->is_null()) {
        failAt(key, "required field is missing");
    }
    return JsonReader(*it, childPath(key));
}

std::optional<JsonReader> JsonReader::optionalField(std::string_view key) const {
    auto it = m_value.find(key);
    if (it == m_value.end() || it->is_null()) {
        return std::nullopt;
    }
    return JsonReader(*it, childPath(key));
}

JsonReader JsonReader::element(std::size_t index) const {
    return JsonReader(m_value.at(index), m_path + "[" + std::to_string(index) + "]");
}

std::string JsonReader::string() const {
    if (!m_value.is_string()) {
        fail("expected a string, found " + describeType(m_value));
    }
    return m_value.get<std::string>();
}

bool JsonReader::boolean() const {
    if (!m_value.is_boolean()) {
        fail("expected true or false, found " + describeType(m_value));
    }
    return m_value.get<bool>();
}

double JsonReader::number() const {
    if (!m_value.is_number()) {
        fail("expected a number, found " + describeType(m_value));
    }
    return m_value.get<double>();
}

int JsonReader::integer() const {
    if (!m_value.is_number_integer()) {
        fail("expected an integer, found " + describeType(m_value));
    }
    const auto v = m_value.get<long long>();
    if (v < -2147483647LL || v > 2147483647LL) {
        fail("integer " + std::to_string(v) + " is out of range");
    }
    return static_cast<int>(v);
}

std::string JsonReader::requiredString(std::string_view key) const {
    return field(key).string();
}

std::string JsonReader::optionalString(std::string_view key) const {
    auto f = optionalField(key);
    return f ? f->string() : std::string();
}

bool JsonReader::requiredBool(std::string_view key) const {
    return field(key).boolean();
}

std::string listChoices(std::initializer_list<std::string_view> choices) {
    std::string out;
    std::size_t i = 0;
    for (std::string_view c : choices) {
        if (i > 0) {
            out += (i + 1 == choices.size()) ? " or " : ", ";
        }
        out += c;
        ++i;
    }
    return out;
}

std::string describeType(const json& value) {
    switch (value.type()) {
    case json::value_t::null:
        return "null";
    case json::value_t::object:
        return "an object";
    case json::value_t::array:
        return "an array";
    case json::value_t::string: {
        std::string text = value.get<std::string>();
        if (text.size() > 40) {
            text = text.substr(0, 37) + "...";
        }
        return "the string \"" + text + "\"";
    }
    case json::value_t::boolean:
        return value.get<bool>() ? "true" : "false";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
        return "the number " + value.dump();
    default:
        return "a value of another kind";
    }
}

} // namespace evlm::detail
