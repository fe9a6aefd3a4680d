#include "engine/vlm/chatclient.h"

#include "engine/http.h"
#include "engine/utf8.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <random>
#include <thread>

namespace evlm::vlm {

namespace {

struct KindName {
    ServerKind kind;
    std::string_view name;
};

constexpr KindName kKinds[] = {
    {ServerKind::OpenAI, "openai"},     {ServerKind::Azure, "azure"},
    {ServerKind::VLLM, "vllm"},         {ServerKind::Ollama, "ollama"},
    {ServerKind::LlamaCpp, "llamacpp"}, {ServerKind::LMStudio, "lmstudio"},
};

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

/// Sleeps in short slices; false when cancelled meanwhile.
bool sleepUnlessCancelled(double seconds, const std::atomic<bool>* cancel) {
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                               std::chrono::duration<double>(seconds));
    while (std::chrono::steady_clock::now() < until) {
        if (cancel && cancel->load()) {
            return false;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return !(cancel && cancel->load());
}

std::string hideSecret(std::string text, const std::string& secret) {
    if (secret.size() >= 4) {
        for (auto at = text.find(secret); at != std::string::npos; at = text.find(secret, at)) {
            text.replace(at, secret.size(), "***");
        }
    }
    return text;
}

/// A string field, or empty when it is absent or not a string (servers differ).
std::string textField(const nlohmann::json& j, const char* key) {
    if (j.is_object()) {
        auto it = j.find(key);
        if (it != j.end() && it->is_string()) {
            return validUtf8(it->get_ref<const std::string&>());
        }
    }
    return {};
}

/// A count, or `fallback` when it is absent, not a whole number or out of range.
int countField(const nlohmann::json& j, const char* key, int fallback = 0) {
    if (j.is_object()) {
        auto it = j.find(key);
        if (it != j.end() && (it->is_number_integer() || it->is_number_unsigned())) {
            const auto v = it->get<long long>();
            if (v >= 0 && v <= 1'000'000'000) {
                return static_cast<int>(v);
            }
        }
    }
    return fallback;
}

/// A short, printable quote of a body for an error message.
std::string quote(const std::string& body) {
    std::string s = validUtf8(body.substr(0, 200));
    if (body.size() > 200) {
        s += "…";
    }
    return s;
}

} // namespace

std::string baseUrlProblem(const std::string& baseUrl) {
    const std::string l = lower(baseUrl);
    const bool http = l.rfind("http://", 0) == 0;
    const bool https = l.rfind("https://", 0) == 0;
    if (!http && !https) {
        return "the VLM base URL \"" + validUtf8(baseUrl.substr(0, 80)) +
               "\" must start with http:// or https:// (no other protocol is used)";
    }
    const std::string rest = baseUrl.substr(http ? 7 : 8);
    if (rest.empty() || rest[0] == '/') {
        return "the VLM base URL \"" + validUtf8(baseUrl.substr(0, 80)) + "\" names no host";
    }
    return {};
}

ChatResponse parseCompletion(long status, const std::string& body, const std::string& url,
                             const std::string& secret) {
    nlohmann::json json;
    try {
        // Bytes that are not UTF-8 would make the whole reply unreadable: they become U+FFFD.
        json = nlohmann::json::parse(validUtf8(body), nullptr, false);
    } catch (const std::exception&) {
        json = nlohmann::json::value_t::discarded; // a number beyond a double's range
    }
    const std::string where = validUtf8(url);
    if (status < 200 || status >= 300) {
        std::string message;
        std::string code;
        if (!json.is_discarded() && json.is_object() && json.contains("error")) {
            const auto& error = json["error"];
            if (error.is_object()) {
                message = textField(error, "message");
                if (message.empty() && error.contains("message")) {
                    message = validUtf8(error["message"].dump(
                        -1, ' ', false, nlohmann::json::error_handler_t::replace));
                }
                code = textField(error, "code");
            } else if (error.is_string()) {
                message = validUtf8(error.get_ref<const std::string&>());
            }
        }
        if (message.empty()) {
            message = quote(body);
        }
        const bool quota = code == "insufficient_quota";
        throw ChatError(quota ? ChatError::Kind::Quota : ChatError::Kind::Http,
                        static_cast<int>(std::clamp(status, 0L, 999L)),
                        where + " answered HTTP " + std::to_string(status) + ": " +
                            hideSecret(message, secret) +
                            (quota ? " (the account has no quota left: add credit or use "
                                     "another key; not retried)"
                                   : ""));
    }
    if (json.is_discarded() || !json.is_object() || !json.contains("choices") ||
        !json["choices"].is_array() || json["choices"].empty() || !json["choices"][0].is_object() ||
        !json["choices"][0].contains("message") || !json["choices"][0]["message"].is_object()) {
        throw ChatError(ChatError::Kind::BadResponse, static_cast<int>(status),
                        where + " answered something that is not a chat completion: " +
                            hideSecret(quote(body), secret));
    }
    const auto& message = json["choices"][0]["message"];
    ChatResponse out;
    out.content = textField(message, "content");
    out.refusal = textField(message, "refusal");
    out.model = textField(json, "model");
    out.systemFingerprint = textField(json, "system_fingerprint");
    if (json.contains("usage") && json["usage"].is_object()) {
        const auto& u = json["usage"];
        out.usage.prompt = countField(u, "prompt_tokens");
        out.usage.completion = countField(u, "completion_tokens");
        out.usage.total = countField(u, "total_tokens", out.usage.prompt + out.usage.completion);
        if (u.contains("prompt_tokens_details")) {
            out.usage.cached = countField(u["prompt_tokens_details"], "cached_tokens");
        }
    }
    return out;
}

std::string_view nameOf(ServerKind kind) {
    for (const auto& k : kKinds) {
        if (k.kind == kind) {
            return k.name;
        }
    }
    return "openai";
}

std::optional<ServerKind> serverKindFromString(std::string_view text) {
    for (const auto& k : kKinds) {
        if (k.name == text) {
            return k.kind;
        }
    }
    return std::nullopt;
}

EndpointConfig EndpointConfig::forKind(ServerKind kind) {
    EndpointConfig c;
    c.kind = kind;
    switch (kind) {
    case ServerKind::OpenAI:
        break;
    case ServerKind::Azure:
        c.baseUrl = "https://RESOURCE.openai.azure.com";
        break;
    case ServerKind::VLLM:
        c.baseUrl = "http://127.0.0.1:8000/v1";
        c.tokenLimitField = "max_tokens";
        break;
    case ServerKind::Ollama:
        c.baseUrl = "http://127.0.0.1:11434/v1";
        c.tokenLimitField = "max_tokens";
        break;
    case ServerKind::LlamaCpp:
        c.baseUrl = "http://127.0.0.1:8080/v1";
        c.tokenLimitField = "max_tokens";
        break;
    case ServerKind::LMStudio:
        c.baseUrl = "http://127.0.0.1:1234/v1";
        c.tokenLimitField = "max_tokens";
        break;
    }
    return c;
}

ChatError::ChatError(Kind kind, int status, const std::string& message)
    : std::runtime_error(message)
    , m_kind(kind)
    , m_status(status) {}

bool ChatError::retryable() const {
    switch (m_kind) {
    case Kind::Network:
    case Kind::Timeout:
        return true;
    case Kind::Http:
        return m_status == 408 || m_status == 409 || m_status == 429 || m_status >= 500;
    default:
        return false;
    }
}

std::string endpointUrl(const EndpointConfig& c) {
    std::string base = c.baseUrl;
    while (!base.empty() && base.back() == '/') {
        base.pop_back();
    }
    if (c.kind == ServerKind::Azure) {
        return base + "/openai/deployments/" + c.model +
               "/chat/completions?api-version=" + c.azureApiVersion;
    }
    return base + "/chat/completions";
}

nlohmann::json requestBody(const EndpointConfig& c, const ChatRequest& r) {
    nlohmann::json messages = nlohmann::json::array();
    for (const auto& m : r.messages) {
        if (m.images.empty()) {
            messages.push_back({{"role", m.role}, {"content", m.text}});
            continue;
        }
        nlohmann::json parts = nlohmann::json::array();
        parts.push_back({{"type", "text"}, {"text", m.text}});
        for (const auto& image : m.images) {
            parts.push_back({{"type", "image_url"},
                             {"image_url",
                              {{"url", "data:" + image.mime + ";base64," + image.base64},
                               {"detail", image.detail}}}});
        }
        messages.push_back({{"role", m.role}, {"content", parts}});
    }
    nlohmann::json body = {{"messages", messages}, {"temperature", r.temperature}};
    if (c.kind != ServerKind::Azure) {
        body["model"] = c.model; // Azure names the deployment in the URL
    }
    body[c.tokenLimitField] = r.maxTokens;
    if (r.seed) {
        body["seed"] = *r.seed;
    }
    if (!r.schema.is_null()) {
        if (c.kind == ServerKind::LlamaCpp) {
            body["response_format"] = {{"type", "json_schema"}, {"schema", r.schema}};
        } else {
            body["response_format"] = {
                {"type", "json_schema"},
                {"json_schema", {{"name", r.schemaName}, {"strict", true}, {"schema", r.schema}}}};
        }
    }
    return body;
}

ChatClient::ChatClient(EndpointConfig config)
    : m_config(std::move(config)) {}

std::string ChatClient::hideKey(std::string text) const {
    return hideSecret(std::move(text), m_config.apiKey);
}

ChatClient::Reply ChatClient::send(const std::string& body, const std::atomic<bool>* cancel,
                                   double timeoutSeconds) {
    http::Request request;
    request.url = endpointUrl(m_config);
    if (!m_config.apiKey.empty()) {
        request.headers.push_back(m_config.kind == ServerKind::Azure
                                      ? "api-key: " + m_config.apiKey
                                      : "Authorization: Bearer " + m_config.apiKey);
    }
    request.body = body;
    request.connectTimeoutSeconds = m_config.connectTimeoutSeconds;
    request.timeoutSeconds = timeoutSeconds;
    request.cancel = cancel;
    request.unreachableHint = "check the base URL and that the server runs";
    try {
        const http::Reply r = http::post(request, hideKey(request.url));
        return Reply{r.status, r.body, r.retryAfterSeconds};
    } catch (const http::HttpError& e) {
        using K = http::HttpError::Kind;
        const ChatError::Kind kind = e.kind() == K::Cancelled     ? ChatError::Kind::Cancelled
                                     : e.kind() == K::Timeout     ? ChatError::Kind::Timeout
                                     : e.kind() == K::BadEncoding ? ChatError::Kind::BadResponse
                                                                  : ChatError::Kind::Network;
        throw ChatError(kind, 0, hideKey(e.what()));
    }
}

ChatResponse ChatClient::complete(const ChatRequest& request, const std::atomic<bool>* cancel) {
    const std::string url = hideKey(endpointUrl(m_config));
    if (const std::string problem = baseUrlProblem(m_config.baseUrl); !problem.empty()) {
        throw ChatError(ChatError::Kind::Network, 0, problem);
    }
    const std::string body = requestBody(m_config, request)
                                 .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    const auto started = std::chrono::steady_clock::now();
    const auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    };
    const auto deadlineNote = [&] {
        return " (the call's deadline of " +
               std::to_string(static_cast<int>(m_config.callDeadlineSeconds)) +
               " s is reached; raise it in the VLM settings for a slow server)";
    };
    std::mt19937 jitter(std::random_device{}());
    for (int attempt = 1;; ++attempt) {
        std::optional<double> retryAfter;
        try {
            const double left = m_config.callDeadlineSeconds - elapsed();
            if (left <= 0.05) {
                throw ChatError(ChatError::Kind::Timeout, 0,
                                url + " gave no answer in time" + deadlineNote());
            }
            const Reply reply = send(body, cancel, std::min(m_config.totalTimeoutSeconds, left));
            retryAfter = reply.retryAfterSeconds;
            ChatResponse out = parseCompletion(reply.status, reply.body, url, m_config.apiKey);
            out.attempts = attempt;
            out.seconds = elapsed();
            return out;
        } catch (const ChatError& e) {
            const bool timeLeft = elapsed() < m_config.callDeadlineSeconds - 0.05;
            if (!timeLeft && e.kind() != ChatError::Kind::Cancelled) {
                throw ChatError(ChatError::Kind::Timeout, e.status(),
                                std::string(e.what()) + deadlineNote());
            }
            if (!e.retryable() || attempt >= m_config.maxAttempts) {
                if (attempt > 1 && e.retryable()) {
                    throw ChatError(e.kind(), e.status(),
                                    std::string(e.what()) + " (after " + std::to_string(attempt) +
                                        " attempts)");
                }
                throw;
            }
        }
        // Backoff: the server's Retry-After when it gives one, else exponential with jitter;
        // never past the call's deadline, and never longer than a Retry-After may ask.
        double wait = m_config.backoffBaseSeconds * std::pow(2.0, attempt - 1);
        wait = std::min(wait, m_config.backoffMaxSeconds) *
               std::uniform_real_distribution<double>(0.5, 1.0)(jitter);
        if (retryAfter && std::isfinite(*retryAfter) && *retryAfter >= 0) {
            if (*retryAfter > m_config.maxRetryAfterSeconds) {
                throw ChatError(
                    ChatError::Kind::Http, 429,
                    url + " asks to wait " + std::to_string(static_cast<int>(*retryAfter)) +
                        " s before trying again, longer than the " +
                        std::to_string(static_cast<int>(m_config.maxRetryAfterSeconds)) +
                        " s a call may wait; try again later or raise the limit");
            }
            wait = *retryAfter;
        }
        if (elapsed() + wait >= m_config.callDeadlineSeconds) {
            throw ChatError(ChatError::Kind::Timeout, 0,
                            url + " could not be asked again in time" + deadlineNote());
        }
        if (!sleepUnlessCancelled(wait, cancel)) {
            throw ChatError(ChatError::Kind::Cancelled, 0,
                            "the request to " + url + " was cancelled while waiting to retry");
        }
    }
}

} // namespace evlm::vlm
