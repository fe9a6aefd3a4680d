#include "engine/knowledgebase.h"

#include "engine/jsonread_p.h"
#include "engine/jsontext.h"
#include "engine/scenegraph.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace evlm {

std::string installedDataDir() {
    static const std::string dir = [] {
        namespace fs = std::filesystem;
        std::error_code ec;
        const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
        if (ec || exe.parent_path().filename() != "bin") {
            return std::string();
        }
        const fs::path data = exe.parent_path().parent_path() / "share" / "explorevlm";
        return fs::is_directory(data, ec) ? data.string() : std::string();
    }();
    return dir;
}

std::string resourceDir() {
    if (const char* dir = std::getenv("EVLM_RESOURCE_DIR"); dir && *dir) {
        return dir;
    }
    if (const std::string installed = installedDataDir(); !installed.empty()) {
        return installed + "/resources";
    }
    return EVLM_DEFAULT_RESOURCE_DIR;
}

KnowledgeBase KnowledgeBase::load(const std::string& path) {
    return readJsonFileAs<KnowledgeBase>(path);
}

const KnowledgeBase& KnowledgeBase::builtIn() {
    static const KnowledgeBase kb = load(resourceDir() + "/knowledge/categories.json");
    return kb;
}

bool KnowledgeBase::hasCategory(std::string_view category) const {
    return m_entries.find(category) != m_entries.end();
}

bool KnowledgeBase::isA(std::string_view category, std::string_view kind) const {
    if (category == kind) {
        return true;
    }
    auto it = m_closure.find(category);
    if (it == m_closure.end()) {
        // What a detector names and the knowledge base does not know is taken for a generic
        // graspable object (perception notes it on the node), not nothing at all.
        return kind == "graspable" && !category.empty() && !knowsTerm(category);
    }
    return it->second.find(kind) != it->second.end();
}

void KnowledgeBase::collect(const std::string& category, std::set<std::string, std::less<>>& out,
                            int depth) const {
    auto it = m_entries.find(category);
    if (it == m_entries.end() || depth > 16) { // kinds may refer to each other; stop cycles
        return;
    }
    for (const auto& p : it->second.properties) {
        out.insert(p);
    }
    for (const auto& k : it->second.kinds) {
        if (out.insert(k).second || depth == 0) {
            collect(k, out, depth + 1);
        }
    }
}

bool KnowledgeBase::knowsTerm(std::string_view name) const {
    return m_terms.find(name) != m_terms.end();
}

std::vector<std::string> KnowledgeBase::categories() const {
    std::vector<std::string> out;
    for (const auto& [name, info] : m_entries) {
        out.push_back(name);
    }
    return out;
}

void KnowledgeBase::add(std::string category, CategoryInfo info) {
    m_terms.insert(category);
    for (const auto& k : info.kinds) {
        m_terms.insert(k);
    }
    for (const auto& p : info.properties) {
        m_terms.insert(p);
    }
    m_entries[std::move(category)] = std::move(info);
    // A new entry may be another's kind: recompute every closure (a few dozen entries).
    m_closure.clear();
    for (const auto& [name, entry] : m_entries) {
        collect(name, m_closure[name], 0);
    }
}

using nlohmann::json;

void to_json(json& j, const KnowledgeBase& kb) {
    json categories = json::object();
    for (const auto& [name, info] : kb.entries()) {
        categories[name] = {{"kinds", info.kinds}, {"properties", info.properties}};
    }
    j = {{"categories", categories}};
}

void from_json(const json& j, KnowledgeBase& kb) {
    using namespace detail;
    const JsonReader in(j, "");
    in.expectObject({"description", "categories"});
    const JsonReader categories = in.field("categories");
    categories.expectMap();
    KnowledgeBase out;
    for (const auto& item : categories.value().items()) {
        const JsonReader entry(item.value(), "categories." + item.key());
        if (!isValidObjectId(item.key())) {
            entry.fail("a category is one word such as pepsi_can");
        }
        entry.expectObject({"kinds", "properties"});
        CategoryInfo info;
        for (auto [key, list] :
             {std::pair{"kinds", &info.kinds}, std::pair{"properties", &info.properties}}) {
            if (auto f = entry.optionalField(key)) {
                f->expectArray();
                for (std::size_t i = 0; i < f->size(); ++i) {
                    const JsonReader term = f->element(i);
                    list->push_back(term.string());
                    if (!isValidObjectId(list->back())) {
                        term.fail("a kind or property is one word such as needs_refrigeration");
                    }
                }
            }
        }
        out.add(item.key(), std::move(info));
    }
    kb = std::move(out);
}

} // namespace evlm
