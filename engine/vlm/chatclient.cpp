#include "engine/vlm/chatclient.h"

#include "engine/utf8.h"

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
    : m_config(std::move(config)) {
    curlGlobalInit();
}

std::string ChatClient::hideKey(std::string text) const {
    return hideSecret(std::move(text), m_config.apiKey);
}

ChatClient::Reply ChatClient::send(const std::string& body, const std::atomic<bool>* cancel,
                                   double timeoutSeconds) {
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
                     std::max(1L, static_cast<long>(timeoutSeconds * 1000)));
    // Only the web: a base URL such as file:///etc/passwd must never read a local file, here
    // or on a redirect.
    curl_easy_setopt(easy, CURLOPT_PROTOCOLS_STR, "http,https");
    curl_easy_setopt(easy, CURLOPT_REDIR_PROTOCOLS_STR, "http,https");
    // A compressed body (asked for or not) is decoded; an encoding libcurl does not know ends
    // the call with a message.
    curl_easy_setopt(easy, CURLOPT_ACCEPT_ENCODING, "");
    // No body a chat answer needs is larger: a server that streams forever is cut off.
    curl_easy_setopt(easy, CURLOPT_MAXFILESIZE_LARGE, static_cast<curl_off_t>(64) << 20);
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
                            std::to_string(static_cast<int>(std::ceil(timeoutSeconds))) +
                            " s; the server may be overloaded, or raise the timeout");
    }
    if (result == CURLE_UNSUPPORTED_PROTOCOL) {
        throw ChatError(ChatError::Kind::Network, 0,
                        "refused to follow " + url +
                            ": only http and https are used; check the base URL");
    }
    if (result == CURLE_BAD_CONTENT_ENCODING) {
        throw ChatError(ChatError::Kind::BadResponse, static_cast<int>(reply.status),
                        url + " answered in a content encoding that cannot be decoded; "
                              "configure the server to send plain or gzip-encoded JSON");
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
