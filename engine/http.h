#pragma once

// One HTTP POST over libcurl, the transfer every network client of the project shares (the VLM
// chat client, the detector clients): connect and total timeouts, only http and https (also on
// redirects), decoded content encodings, a cap on the body, cancellation within 100 ms from any
// thread, and the server's Retry-After. Retries and the meaning of an answer are the caller's.

#include <atomic>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace evlm::http {

struct Request {
    std::string url;
    std::vector<std::string> headers; ///< "Name: value"; Content-Type is application/json
    std::string body;
    double connectTimeoutSeconds = 10.0;
    double timeoutSeconds = 60.0;
    std::size_t maxBodyBytes = std::size_t{64} << 20;
    const std::atomic<bool>* cancel = nullptr; ///< set from any thread: ends the call
    /// What an unreachable server's message tells the user to check.
    std::string unreachableHint = "check the URL and that the server runs";
};

struct Reply {
    long status = 0;
    std::string body;
    std::optional<double> retryAfterSeconds; ///< retry-after-ms, else Retry-After, when sent
};

class HttpError : public std::runtime_error {
public:
    enum class Kind { Network, Timeout, Cancelled, Refused, BadEncoding };
    HttpError(Kind kind, const std::string& message)
        : std::runtime_error(message)
        , m_kind(kind) {}
    Kind kind() const { return m_kind; }

private:
    Kind m_kind;
};

/// Sends the request and returns what came back, whatever its status. Throws HttpError (and
/// nothing else) when no answer came: the message names the URL as `shownUrl` (the URL with
/// any secret taken out) and what to do.
Reply post(const Request& request, const std::string& shownUrl);

/// Why `url` cannot be asked (only http and https, with a host), or empty; `what` names the
/// setting in the message ("the VLM base URL", "the detector URL").
std::string urlProblem(const std::string& url, const std::string& what);

} // namespace evlm::http
