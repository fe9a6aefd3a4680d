#pragma once

// A client for OpenAI-compatible chat completions (OpenAI, Azure OpenAI, vLLM, Ollama, llama.cpp's
// server, LM Studio) over libcurl: images as base64 data URLs, structured output through a JSON
// schema placed as each server wants it, connect and total timeouts, retries with backoff and
// jitter that honour Retry-After, cancellation within 100 ms, token usage. The API key goes into
// one request header and nowhere else: not into errors, not into logs.

#include <nlohmann/json.hpp>

#include <atomic>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace evlm::vlm {

enum class ServerKind { OpenAI, Azure, VLLM, Ollama, LlamaCpp, LMStudio };

std::string_view
nameOf(ServerKind kind); ///< "openai", "azure", "vllm", "ollama", "llamacpp", "lmstudio"
std::optional<ServerKind> serverKindFromString(std::string_view text);

struct EndpointConfig {
    ServerKind kind = ServerKind::OpenAI;
    /// "https://api.openai.com/v1", "http://127.0.0.1:8000/v1" (vLLM), "http://127.0.0.1:11434/v1"
    /// (Ollama); for Azure "https://{resource}.openai.azure.com" and the model is the deployment.
    std::string baseUrl = "https://api.openai.com/v1";
    std::string model = "gpt-4o";
    std::string apiKey; ///< never logged, never in an error message
    std::string azureApiVersion = "2024-10-21";
    /// Newer OpenAI models reject "max_tokens"; most local servers only know it.
    std::string tokenLimitField = "max_completion_tokens";
    double connectTimeoutSeconds = 10.0;
    double totalTimeoutSeconds = 120.0;
    int maxAttempts = 4;             ///< the first try and up to three retries
    double backoffBaseSeconds = 0.5; ///< doubled each retry, with jitter
    double backoffMaxSeconds = 20.0;
    /// The whole call, every try and every wait included: a slow or dripping server cannot
    /// hold a module longer than this.
    double callDeadlineSeconds = 180.0;
    /// The longest a server's Retry-After may make a call wait; a longer one ends the call with
    /// a message saying so.
    double maxRetryAfterSeconds = 30.0;

    /// Defaults for a server kind: its usual base URL and token-limit field.
    static EndpointConfig forKind(ServerKind kind);
};

struct ImagePart {
    std::string mime = "image/png";
    std::string base64;
    std::string detail = "low"; ///< "low" (a 512x512 view, cheaper), "high" or "auto"
};

struct ChatMessage {
    std::string role; ///< "system", "user", "assistant"
    std::string text;
    std::vector<ImagePart> images;
};

struct ChatRequest {
    std::vector<ChatMessage> messages;
    nlohmann::json schema; ///< null: free text; else the answer's JSON schema
    std::string schemaName = "answer";
    double temperature = 0.0;
    std::optional<int> seed;
    int maxTokens = 2048;
};

struct TokenUsage {
    int prompt = 0;
    int completion = 0;
    int total = 0;
    int cached = 0;
};

struct ChatResponse {
    std::string content;
    std::string refusal;
    std::string model;
    std::string systemFingerprint;
    TokenUsage usage;
    int attempts = 1;
    double seconds = 0.0;
};

class ChatError : public std::runtime_error {
public:
    enum class Kind { Network, Timeout, Cancelled, Http, Quota, BadResponse };
    ChatError(Kind kind, int status, const std::string& message);
    Kind kind() const { return m_kind; }
    int status() const { return m_status; } ///< the HTTP status, 0 when none came back
    bool retryable() const;

private:
    Kind m_kind;
    int m_status;
};

/// The URL requests go to.
std::string endpointUrl(const EndpointConfig& config);
/// Why the base URL cannot be used (only http and https, with a host), or empty.
std::string baseUrlProblem(const std::string& baseUrl);

/// Reads a server's reply (its HTTP status and body) as a chat completion. Throws ChatError
/// and nothing else, naming what is wrong (`url` in the message); `secret` (the API key) never
/// appears in a message, and text from the server comes back as valid UTF-8.
ChatResponse parseCompletion(long status, const std::string& body, const std::string& url,
                             const std::string& secret = {});
/// The JSON body for a request, shaped for the server kind.
nlohmann::json requestBody(const EndpointConfig& config, const ChatRequest& request);

/// Where the VLM modules send their requests: a live endpoint, or a recorded session replayed.
/// It exists so a lab run can be replayed as a deterministic regression test.
class ChatBackend {
public:
    virtual ~ChatBackend() = default;
    /// Throws ChatError. `cancel` may be set from any thread: the call then ends within 100 ms.
    virtual ChatResponse complete(const ChatRequest& request,
                                  const std::atomic<bool>* cancel = nullptr) = 0;
    /// `text` with every secret the backend holds (an API key) taken out: for anything that
    /// is recorded or printed, including what a server echoes back.
    virtual std::string scrub(std::string text) const { return text; }
};

class ChatClient : public ChatBackend {
public:
    explicit ChatClient(EndpointConfig config);

    /// Sends the request, retrying as the server allows. Throws ChatError. `cancel` may be set
    /// from any thread: the call then ends within 100 ms with Kind::Cancelled.
    ChatResponse complete(const ChatRequest& request,
                          const std::atomic<bool>* cancel = nullptr) override;

    const EndpointConfig& config() const { return m_config; }
    std::string scrub(std::string text) const override { return hideKey(std::move(text)); }

private:
    struct Reply {
        long status = 0;
        std::string body;
        std::optional<double> retryAfterSeconds;
    };
    Reply send(const std::string& body, const std::atomic<bool>* cancel, double timeoutSeconds);
    std::string hideKey(std::string text) const;

    EndpointConfig m_config;
};

} // namespace evlm::vlm
