#pragma once

#include <stdexcept>
#include <string>

namespace evlm {

/// Thrown when JSON does not describe a valid value. what() reads "<path>: <problem>", where
/// the path names the field ("nodes[2].state") so a person or a VLM can fix exactly that field.
class JsonError : public std::runtime_error {
public:
    JsonError(std::string path, std::string problem);

    const std::string& path() const { return m_path; }
    const std::string& problem() const { return m_problem; }

private:
    std::string m_path;
    std::string m_problem;
};

} // namespace evlm
