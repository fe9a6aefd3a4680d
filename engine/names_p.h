#pragma once

// Private to engine/: the tables that spell enum values in JSON and in messages.

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace evlm::detail {

template <typename E>
struct EnumName {
    E value;
    std::string_view name;
};

template <typename E, std::size_t N>
std::string_view nameIn(const EnumName<E> (&table)[N], E value) {
    for (const auto& entry : table) {
        if (entry.value == value) {
            return entry.name;
        }
    }
    return table[0].name;
}

/// Finds the value spelled `text`; the table's names are lower case, `text` may be any case.
template <typename E, std::size_t N>
std::optional<E> findIn(const EnumName<E> (&table)[N], std::string_view text) {
    for (const auto& entry : table) {
        if (std::equal(
                entry.name.begin(), entry.name.end(), text.begin(), text.end(),
                [](char a, char b) { return a == std::tolower(static_cast<unsigned char>(b)); })) {
            return entry.value;
        }
    }
    return std::nullopt;
}

template <typename E, std::size_t N>
std::vector<E> valuesIn(const EnumName<E> (&table)[N]) {
    std::vector<E> out;
    for (const auto& entry : table) {
        out.push_back(entry.value);
    }
    return out;
}

} // namespace evlm::detail
