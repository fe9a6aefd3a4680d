#include "engine/vlm/replaybackend.h"

#include "engine/session/sessionreader.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace evlm::vlm {

ReplayBackend::ReplayBackend(std::vector<Exchange> exchanges) {
    for (auto& e : exchanges) {
        m_answers[e.module].push_back(std::move(e));
    }
}

std::unique_ptr<ReplayBackend> ReplayBackend::load(const std::string& path) {
    std::vector<Exchange> exchanges;
    if (std::filesystem::is_directory(path)) {
        session::Session recorded;
        try {
            recorded = session::SessionReader::read(path);
        } catch (const session::SessionError& e) {
            throw std::runtime_error(e.what());
        }
        for (const auto& e : recorded.events) {
            // Only answers that were used: a refused one was asked again and answered anew.
            if (const auto* call = e.as<session::VlmCallEvent>();
                call && call->call.problem.empty()) {
                exchanges.push_back({call->call.module, call->call.answer, call->call.usage});
            }
        }
        if (exchanges.empty()) {
            throw std::runtime_error(path + ": the session records no VLM answers to replay");
        }
        return std::make_unique<ReplayBackend>(std::move(exchanges));
    }
    if (!std::filesystem::exists(path)) {
        throw std::runtime_error(path + ": no such file or folder; name a session folder or a "
                                        "JSON file of exchanges");
    }
    std::ifstream in(path);
    if (!in) {
        throw std::runtime_error(path + ": cannot open the recorded exchanges");
    }
    std::stringstream text;
    text << in.rdbuf();
    const auto j = nlohmann::json::parse(text.str(), nullptr, false);
    if (j.is_discarded() || !j.contains("exchanges") || !j["exchanges"].is_array()) {
        throw std::runtime_error(
            path + ": expected {\"exchanges\": [{\"module\": ..., \"answer\": ...}]}");
    }
    for (std::size_t i = 0; i < j["exchanges"].size(); ++i) {
        const auto& e = j["exchanges"][i];
        if (!e.is_object() || !e.contains("module") || !e["module"].is_string() ||
            !e.contains("answer")) {
            throw std::runtime_error(path + ": exchanges[" + std::to_string(i) +
                                     "] needs a \"module\" and an \"answer\"");
        }
        exchanges.push_back(
            {e["module"].get<std::string>(),
             e["answer"].is_string() ? e["answer"].get<std::string>() : e["answer"].dump(),
             TokenUsage{}});
    }
    return std::make_unique<ReplayBackend>(std::move(exchanges));
}

ChatResponse ReplayBackend::complete(const ChatRequest& request, const std::atomic<bool>* cancel) {
    if (cancel && cancel->load()) {
        throw ChatError(ChatError::Kind::Cancelled, 0, "the replayed request was cancelled");
    }
    std::lock_guard lock(m_mutex);
    auto& answers = m_answers[request.schemaName];
    std::size_t& next = m_next[request.schemaName];
    if (next >= answers.size()) {
        throw ChatError(ChatError::Kind::BadResponse, 0,
                        "the recording has no more " + request.schemaName + " answers (" +
                            std::to_string(answers.size()) +
                            " used): the run went differently from the recorded one");
    }
    ChatResponse out;
    out.content = answers[next].answer;
    out.usage = answers[next].usage;
    ++next;
    out.model = "replay";
    return out;
}

std::size_t ReplayBackend::remaining() const {
    std::lock_guard lock(m_mutex);
    std::size_t n = 0;
    for (const auto& [module, answers] : m_answers) {
        auto it = m_next.find(module);
        n += answers.size() - (it == m_next.end() ? 0 : it->second);
    }
    return n;
}

} // namespace evlm::vlm
