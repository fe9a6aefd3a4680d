#include "engine/vlm/promptlibrary.h"

#include "engine/knowledgebase.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace evlm::vlm {

namespace fs = std::filesystem;

namespace {

std::string readFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

} // namespace

std::string builtInPromptDir() {
    if (const char* dir = std::getenv("EVLM_PROMPT_BUILTIN_DIR"); dir && *dir) {
        return dir;
    }
    if (const std::string installed = installedDataDir(); !installed.empty()) {
        return installed + "/prompts";
    }
    return EVLM_DEFAULT_PROMPT_DIR;
}

PromptLibrary::PromptLibrary(std::string builtIn, std::string user)
    : m_builtIn(std::move(builtIn))
    , m_user(std::move(user)) {}

std::string PromptLibrary::hashOf(const std::string& text) {
    std::uint64_t h = 14695981039346656037ull;
    for (unsigned char c : text) {
        h ^= c;
        h *= 1099511628211ull;
    }
    char buffer[17];
    std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
    return buffer;
}

PromptTemplate PromptLibrary::get(const std::string& name) {
    std::lock_guard lock(m_mutex);
    fs::path text = fs::path(m_builtIn) / (name + ".txt");
    fs::path schema = fs::path(m_builtIn) / (name + ".schema.json");
    std::error_code ec;
    if (!m_user.empty() && fs::exists(fs::path(m_user) / (name + ".txt"), ec)) {
        text = fs::path(m_user) / (name + ".txt");
    }
    if (!m_user.empty() && fs::exists(fs::path(m_user) / (name + ".schema.json"), ec)) {
        schema = fs::path(m_user) / (name + ".schema.json");
    }
    if (!fs::exists(text, ec)) {
        throw std::runtime_error(text.string() + ": the prompt template is missing; restore it "
                                                 "from prompts/ or reset it to the default");
    }
    const auto textTime = fs::last_write_time(text, ec);
    const auto schemaTime =
        fs::exists(schema, ec) ? fs::last_write_time(schema, ec) : fs::file_time_type{};
    auto it = m_cache.find(name);
    if (it != m_cache.end() && it->second.prompt.source == text.string() &&
        it->second.textTime == textTime && it->second.schemaTime == schemaTime) {
        return it->second.prompt;
    }
    PromptTemplate p{name, readFile(text), {}, text.string(), nullptr};
    p.hash = hashOf(p.text);
    if (fs::exists(schema, ec)) {
        p.schema = nlohmann::json::parse(readFile(schema), nullptr, false);
        if (p.schema.is_discarded()) {
            throw std::runtime_error(schema.string() + ": the answer schema is not valid JSON");
        }
    }
    m_cache[name] = {p, textTime, schemaTime};
    return p;
}

std::vector<std::string> PromptLibrary::placeholders(const std::string& text) {
    std::vector<std::string> out;
    std::set<std::string> seen;
    for (auto at = text.find("{{"); at != std::string::npos; at = text.find("{{", at + 2)) {
        const auto end = text.find("}}", at + 2);
        if (end == std::string::npos) {
            break;
        }
        const std::string key = text.substr(at + 2, end - at - 2);
        if (seen.insert(key).second) {
            out.push_back(key);
        }
    }
    return out;
}

std::string PromptLibrary::render(const std::string& text,
                                  const std::map<std::string, std::string>& values) {
    std::string out;
    std::size_t pos = 0;
    for (auto at = text.find("{{"); at != std::string::npos; at = text.find("{{", pos)) {
        const auto end = text.find("}}", at + 2);
        if (end == std::string::npos) {
            break;
        }
        const std::string key = text.substr(at + 2, end - at - 2);
        auto v = values.find(key);
        if (v == values.end()) {
            throw std::invalid_argument("the prompt has a placeholder {{" + key +
                                        "}} that this module does not fill; remove it from the "
                                        "template or use one of the documented placeholders");
        }
        out += text.substr(pos, at - pos) + v->second;
        pos = end + 2;
    }
    return out + text.substr(pos);
}

} // namespace evlm::vlm
