#include "engine/vlm/chatclient.h"

#include <curl/curl.h>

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

void curlGlobalInit() {
    static std::once_flag once;
    std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

size_t collectBody(char* data, size_t size, size_t count, void* user) {
    static_cast<std::string*>(user)->append(data, size * count);
    return size * count;
}

struct Headers {
    std::optional<double> retryAfterMs;
    std::optional<double> retryAfter;
};

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

size_t collectHeader(char* data, size_t size, size_t count, void* user) {
    auto* h = static_cast<Headers*>(user);
    const std::string line(data, size * count);
    const auto colon = line.find(':');
    if (colon != std::string::npos) {
        const std::string name = lower(line.substr(0, colon));
        std::string value = line.substr(colon + 1);
        value.erase(0, value.find_first_not_of(" \t"));
        value.erase(value.find_last_not_of(" \t\r\n") + 1);
        try {
            if (name == "retry-after-ms") {
                h->retryAfterMs = std::stod(value);
            } else if (name == "retry-after") {
                h->retryAfter = std::stod(value); // seconds; an HTTP date falls back to backoff
            }
        } catch (const std::exception&) {
        }
    }
    return size * count;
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

} // namespace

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
    : m_config(std::move(config)) {
    curlGlobalInit();
}

std::string ChatClient::hideKey(std::string text) const {
    if (m_config.apiKey.size() >= 4) {
        for (auto at = text.find(m_config.apiKey); at != std::string::npos;
             at = text.find(m_config.apiKey, at)) {
            text.replace(at, m_config.apiKey.size(), "***");
        }
    }
    return text;
}

ChatClient::Reply ChatClient::send(const std::string& body, const std::atomic<bool>* cancel) {
    const std::string url = endpointUrl(m_config);
    CURL* easy = curl_easy_init();
    CURLM* multi = curl_multi_init();
    if (!easy || !multi) {
        throw ChatError(ChatError::Kind::Network, 0, "cannot start libcurl");
    }
    curl_slist* headers = nullptr;
    headers = curl_slist_append(headers, "Content-Type: application/json");
    if (!m_config.apiKey.empty()) {
        const std::string auth = m_config.kind == ServerKind::Azure
                                     ? "api-key: " + m_config.apiKey
                                     : "Authorization: Bearer " + m_config.apiKey;
        headers = curl_slist_append(headers, auth.c_str());
    }
    Reply reply;
    Headers seen;
    curl_easy_setopt(easy, CURLOPT_URL, url.c_str());
    curl_easy_setopt(easy, CURLOPT_HTTPHEADER, headers);
    curl_easy_setopt(easy, CURLOPT_POSTFIELDS, body.c_str());
    curl_easy_setopt(easy, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
    curl_easy_setopt(easy, CURLOPT_WRITEFUNCTION, collectBody);
    curl_easy_setopt(easy, CURLOPT_WRITEDATA, &reply.body);
    curl_easy_setopt(easy, CURLOPT_HEADERFUNCTION, collectHeader);
    curl_easy_setopt(easy, CURLOPT_HEADERDATA, &seen);
    curl_easy_setopt(easy, CURLOPT_CONNECTTIMEOUT_MS,
                     static_cast<long>(m_config.connectTimeoutSeconds * 1000));
    curl_easy_setopt(easy, CURLOPT_TIMEOUT_MS,
                     static_cast<long>(m_config.totalTimeoutSeconds * 1000));
    curl_easy_setopt(easy, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(easy, CURLOPT_USERAGENT, "ExploreVLM-Console/0.1");
    curl_multi_add_handle(multi, easy);

    // The multi interface polls in 20 ms slices, so a cancel is seen within 100 ms even while
    // the server sits silent (the easy interface's progress callback may wait a second).
    int running = 1;
    bool cancelled = false;
    while (running) {
        curl_multi_perform(multi, &running);
        if (!running) {
            break;
        }
        if (cancel && cancel->load()) {
            cancelled = true;
            break;
        }
        curl_multi_poll(multi, nullptr, 0, 20, nullptr);
    }
    CURLcode result = CURLE_OK;
    int left = 0;
    while (CURLMsg* msg = curl_multi_info_read(multi, &left)) {
        if (msg->msg == CURLMSG_DONE) {
            result = msg->data.result;
        }
    }
    curl_easy_getinfo(easy, CURLINFO_RESPONSE_CODE, &reply.status);
    curl_multi_remove_handle(multi, easy);
    curl_easy_cleanup(easy);
    curl_multi_cleanup(multi);
    curl_slist_free_all(headers);

    if (cancelled) {
        throw ChatError(ChatError::Kind::Cancelled, 0, "the request to " + url + " was cancelled");
    }
    if (result == CURLE_OPERATION_TIMEDOUT) {
        throw ChatError(ChatError::Kind::Timeout, 0,
                        url + " did not answer within " +
                            std::to_string(static_cast<int>(m_config.totalTimeoutSeconds)) +
                            " s; the server may be overloaded, or raise the total timeout");
    }
    if (result != CURLE_OK) {
        throw ChatError(ChatError::Kind::Network, 0,
                        "cannot reach " + url + ": " + curl_easy_strerror(result) +
                            "; check the base URL and that the server runs");
    }
    if (seen.retryAfterMs) {
        reply.retryAfterSeconds = *seen.retryAfterMs / 1000.0;
    } else if (seen.retryAfter) {
        reply.retryAfterSeconds = *seen.retryAfter;
    }
    return reply;
}

ChatResponse ChatClient::complete(const ChatRequest& request, const std::atomic<bool>* cancel) {
    const std::string body = requestBody(m_config, request).dump();
    const std::string url = endpointUrl(m_config);
    const auto started = std::chrono::steady_clock::now();
    std::mt19937 jitter(std::random_device{}());
    for (int attempt = 1;; ++attempt) {
        std::optional<double> retryAfter;
        try {
            const Reply reply = send(body, cancel);
            retryAfter = reply.retryAfterSeconds;
            const auto json = nlohmann::json::parse(reply.body, nullptr, false);
            if (reply.status < 200 || reply.status >= 300) {
                std::string message;
                std::string code;
                if (!json.is_discarded() && json.contains("error") && json["error"].is_object()) {
                    message = json["error"].value("message", "");
                    if (json["error"].contains("code") && json["error"]["code"].is_string()) {
                        code = json["error"]["code"].get<std::string>();
                    }
                }
                if (message.empty()) {
                    message = reply.body.substr(0, 200);
                }
                const bool quota = code == "insufficient_quota";
                throw ChatError(quota ? ChatError::Kind::Quota : ChatError::Kind::Http,
                                static_cast<int>(reply.status),
                                url + " answered HTTP " + std::to_string(reply.status) + ": " +
                                    hideKey(message) +
                                    (quota ? " (the account has no quota left: add credit or use "
                                             "another key; not retried)"
                                           : ""));
            }
            if (json.is_discarded() || !json.contains("choices") || !json["choices"].is_array() ||
                json["choices"].empty() || !json["choices"][0].contains("message")) {
                throw ChatError(ChatError::Kind::BadResponse, static_cast<int>(reply.status),
                                url + " answered something that is not a chat completion: " +
                                    hideKey(reply.body.substr(0, 200)));
            }
            const auto& message = json["choices"][0]["message"];
            ChatResponse out;
            if (message.contains("content") && message["content"].is_string()) {
                out.content = message["content"].get<std::string>();
            }
            if (message.contains("refusal") && message["refusal"].is_string()) {
                out.refusal = message["refusal"].get<std::string>();
            }
            out.model = json.value("model", "");
            if (json.contains("system_fingerprint") && json["system_fingerprint"].is_string()) {
                out.systemFingerprint = json["system_fingerprint"].get<std::string>();
            }
            if (json.contains("usage") && json["usage"].is_object()) {
                const auto& u = json["usage"];
                out.usage.prompt = u.value("prompt_tokens", 0);
                out.usage.completion = u.value("completion_tokens", 0);
                out.usage.total = u.value("total_tokens", out.usage.prompt + out.usage.completion);
                if (u.contains("prompt_tokens_details") && u["prompt_tokens_details"].is_object()) {
                    out.usage.cached = u["prompt_tokens_details"].value("cached_tokens", 0);
                }
            }
            out.attempts = attempt;
            out.seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
            return out;
        } catch (const ChatError& e) {
            if (!e.retryable() || attempt >= m_config.maxAttempts) {
                if (attempt > 1 && e.retryable()) {
                    throw ChatError(e.kind(), e.status(),
                                    std::string(e.what()) + " (after " + std::to_string(attempt) +
                                        " attempts)");
                }
                throw;
            }
        }
        // Backoff: the server's Retry-After when it gives one, else exponential with jitter.
        double wait = m_config.backoffBaseSeconds * std::pow(2.0, attempt - 1);
        wait = std::min(wait, m_config.backoffMaxSeconds) *
               std::uniform_real_distribution<double>(0.5, 1.0)(jitter);
        if (retryAfter) {
            wait = std::min(*retryAfter, 60.0);
        }
        if (!sleepUnlessCancelled(wait, cancel)) {
            throw ChatError(ChatError::Kind::Cancelled, 0,
                            "the request to " + url + " was cancelled while waiting to retry");
        }
    }
}

} // namespace evlm::vlm
