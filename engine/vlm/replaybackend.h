#pragma once

// Replays recorded VLM answers as a backend: the vlm_call events of a session folder, or a JSON
// file of exchanges written by hand to the schemas. Each module's answers come back in the order
// they were recorded, so a recorded lab run becomes a deterministic regression test.

#include "engine/vlm/chatclient.h"

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace evlm::vlm {

class ReplayBackend : public ChatBackend {
public:
    struct Exchange {
        std::string module; ///< "planner", "reflection", "validator": the template's name
        std::string answer; ///< the raw answer text
        TokenUsage usage;   ///< as recorded, so replayed runs count tokens like the original
    };

    explicit ReplayBackend(std::vector<Exchange> exchanges);

    /// Reads `path`: a session folder (its events.jsonl) or a JSON file
    /// {"note": "...", "exchanges": [{"module": ..., "answer": ...}, ...]} (an answer may be an
    /// object, written as JSON). Throws std::runtime_error naming the file and the problem.
    static std::unique_ptr<ReplayBackend> load(const std::string& path);

    /// Answers with the next recorded answer for the request's module (its schema name);
    /// ChatError::Kind::BadResponse when the recording has none left.
    ChatResponse complete(const ChatRequest& request,
                          const std::atomic<bool>* cancel = nullptr) override;

    std::size_t remaining() const;

private:
    std::map<std::string, std::vector<Exchange>> m_answers;
    std::map<std::string, std::size_t> m_next;
    mutable std::mutex m_mutex;
};

} // namespace evlm::vlm
