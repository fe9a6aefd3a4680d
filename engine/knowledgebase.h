#pragma once

// What the robot knows about kinds of objects: a banana is a fruit, milk needs refrigeration, a
// drawer is openable. Read from resources/knowledge/categories.json; used by the goal checker,
// the simulated world and the offline planner.

#include <nlohmann/json_fwd.hpp>

#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace evlm {

struct CategoryInfo {
    std::vector<std::string> kinds;      ///< what it is: "fruit", "food" (each may list more)
    std::vector<std::string> properties; ///< what it affords: "graspable", "openable"

    bool operator==(const CategoryInfo&) const = default;
};

class KnowledgeBase {
public:
    KnowledgeBase() = default;

    /// Reads a knowledge base file; a JsonError names the file and the field at fault.
    static KnowledgeBase load(const std::string& path);
    /// The one shipped in resources/knowledge/categories.json.
    static const KnowledgeBase& builtIn();

    bool hasCategory(std::string_view category) const;
    /// True when `category` is `kind`, has it among its kinds (transitively) or properties. A
    /// category the knowledge base does not know at all is a generic graspable object.
    bool isA(std::string_view category, std::string_view kind) const;
    /// True when `name` is a category, a kind or a property anywhere in the knowledge base.
    bool knowsTerm(std::string_view name) const;
    std::vector<std::string> categories() const;

    void add(std::string category, CategoryInfo info);
    const std::map<std::string, CategoryInfo, std::less<>>& entries() const { return m_entries; }

    bool operator==(const KnowledgeBase& other) const { return m_entries == other.m_entries; }

private:
    void collect(const std::string& category, std::set<std::string, std::less<>>& out,
                 int depth) const;

    std::map<std::string, CategoryInfo, std::less<>> m_entries;
    /// Every kind and property of each category, through the kinds' own entries: isA is asked
    /// for every pair of objects in a frame, so it is a lookup, not a walk.
    std::map<std::string, std::set<std::string, std::less<>>, std::less<>> m_closure;
    std::set<std::string, std::less<>> m_terms;
};

void to_json(nlohmann::json& j, const KnowledgeBase& kb);
void from_json(const nlohmann::json& j, KnowledgeBase& kb);

/// The installed data folder, found from the running program's own location: <prefix>/share/
/// explorevlm when the program runs from <prefix>/bin and that folder exists; empty otherwise
/// (a program run from its build tree).
std::string installedDataDir();

/// Where the shipped data lives: $EVLM_RESOURCE_DIR if set, else the installed data folder's
/// resources/, else the source tree's resources/ (a build-tree program).
std::string resourceDir();

} // namespace evlm
