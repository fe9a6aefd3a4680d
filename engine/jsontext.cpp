#include "engine/jsontext.h"

#include <fstream>
#include <sstream>

namespace evlm {

namespace {

/// nlohmann's messages start with "[json.exception.parse_error.101] parse error at "; keep the
/// part a person can act on.
std::string syntaxProblem(const nlohmann::json::parse_error& e) {
    std::string text = e.what();
    const auto bracket = text.find("] ");
    if (bracket != std::string::npos) {
        text = text.substr(bracket + 2);
    }
    const std::string prefix = "parse error at ";
    if (text.rfind(prefix, 0) == 0) {
        text = text.substr(prefix.size());
    }
    return "not valid JSON: " + text;
}

} // namespace

nlohmann::json parseJsonText(std::string_view text) {
    try {
        return nlohmann::json::parse(text.begin(), text.end());
    } catch (const nlohmann::json::parse_error& e) {
        throw JsonError("", syntaxProblem(e));
    } catch (const nlohmann::json::out_of_range&) {
        throw JsonError("", "a number is beyond what a double can hold (such as 1e999); write "
                            "it within about 1e308");
    } catch (const nlohmann::json::exception& e) {
        throw JsonError("", std::string("not valid JSON: ") + e.what());
    }
}

nlohmann::json readJsonFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw JsonError(path, "cannot open the file; check the path and its permissions");
    }
    // Every file read this way is small (scenes, graphs, plans, knowledge): refuse what no
    // such file can be before reading it all.
    constexpr std::streamoff kMaxBytes = 16 << 20;
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(0, std::ios::beg);
    if (size > kMaxBytes) {
        throw JsonError(path, "the file is " + std::to_string(size >> 20) +
                                  " MB; files of this kind are at most 16 MB");
    }
    std::ostringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    if (const auto nul = text.find('\0'); nul != std::string::npos) {
        throw JsonError(path, "a NUL byte at offset " + std::to_string(nul) +
                                  "; this is not a text file (is it cut or binary?)");
    }
    try {
        return parseJsonText(text);
    } catch (const JsonError& e) {
        throw JsonError(path, e.problem());
    }
}

} // namespace evlm
