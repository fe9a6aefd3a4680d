#pragma once

// Prompt templates with named placeholders ({{graph}}) and the JSON schema of their answers,
// from prompts/ or, overriding it, a user directory. A template is read again when its file
// changes, so an operator's edit takes effect at the next call; each use carries the template's
// hash for the session record.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace evlm::vlm {

struct PromptTemplate {
    std::string name; ///< "planner"
    std::string text;
    std::string hash;      ///< FNV-1a 64 of the text, hex
    std::string source;    ///< the file it came from
    nlohmann::json schema; ///< the answer's schema; null when the template has none
};

/// The built-in templates: $EVLM_PROMPT_BUILTIN_DIR if set, else the installed data folder's
/// prompts/ (installedDataDir()), else the source tree's prompts/.
std::string builtInPromptDir();

class PromptLibrary {
public:
    /// `builtIn` is prompts/; `user` (may be empty) holds the operator's overrides.
    explicit PromptLibrary(std::string builtIn, std::string user = {});

    /// The current text of a template. Throws std::runtime_error naming the file when it is
    /// missing or its schema is not valid JSON.
    PromptTemplate get(const std::string& name);

    /// Fills every {{name}} with its value; throws std::invalid_argument naming a placeholder
    /// that has no value.
    static std::string render(const std::string& text,
                              const std::map<std::string, std::string>& values);
    static std::vector<std::string> placeholders(const std::string& text);
    static std::string hashOf(const std::string& text);

    const std::string& userDirectory() const { return m_user; }

private:
    struct Cached {
        PromptTemplate prompt;
        std::filesystem::file_time_type textTime;
        std::filesystem::file_time_type schemaTime;
    };

    std::string m_builtIn;
    std::string m_user;
    std::mutex m_mutex; // the GUI saves edits while the engine thread reads
    std::map<std::string, Cached> m_cache;
};

} // namespace evlm::vlm
