#include "engine/http.h"

#include "engine/utf8.h"

#include <curl/curl.h>

#include <algorithm>
#include <cmath>
#include <mutex>

namespace evlm::http {

namespace {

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

} // namespace

std::string urlProblem(const std::string& url, const std::string& what) {
    const std::string l = lower(url);
    const bool http = l.rfind("http://", 0) == 0;
    const bool https = l.rfind("https://", 0) == 0;
    if (!http && !https) {
        return what + " \"" + validUtf8(url.substr(0, 80)) +
               "\" must start with http:// or https:// (no other protocol is used)";
    }
    const std::string rest = url.substr(http ? 7 : 8);
    if (rest.empty() || rest[0] == '/') {
        return what + " \"" + validUtf8(url.substr(0, 80)) + "\" names no host";
    }
    return {};
}

Reply post(const Request& request, const std::string& url) {
    curlGlobalInit();
    CURL* easy = curl_easy_init();
    CURLM* multi = curl_multi_init();
    if (!easy || !multi) {
        if (easy)
            curl_easy_cleanup(easy);
        if (multi)
            curl_multi_cleanup(multi);
        throw HttpError(HttpError::Kind::Network, "cannot start libcurl");
    }
    curl_slist* headers = nullptr;
    headers = curl_slist_append(headers, "Content-Type: application/json");
    for (const std::string& h : request.headers) {
        headers = curl_slist_append(headers, h.c_str());
    }
    Reply reply;
    Headers seen;
    curl_easy_setopt(easy, CURLOPT_URL, request.url.c_str());
    curl_easy_setopt(easy, CURLOPT_HTTPHEADER, headers);
    curl_easy_setopt(easy, CURLOPT_POSTFIELDS, request.body.c_str());
    curl_easy_setopt(easy, CURLOPT_POSTFIELDSIZE_LARGE,
                     static_cast<curl_off_t>(request.body.size()));
    curl_easy_setopt(easy, CURLOPT_WRITEFUNCTION, collectBody);
    curl_easy_setopt(easy, CURLOPT_WRITEDATA, &reply.body);
    curl_easy_setopt(easy, CURLOPT_HEADERFUNCTION, collectHeader);
    curl_easy_setopt(easy, CURLOPT_HEADERDATA, &seen);
    curl_easy_setopt(easy, CURLOPT_CONNECTTIMEOUT_MS,
                     std::max(1L, static_cast<long>(request.connectTimeoutSeconds * 1000)));
    curl_easy_setopt(easy, CURLOPT_TIMEOUT_MS,
                     std::max(1L, static_cast<long>(request.timeoutSeconds * 1000)));
    // Only the web: a URL such as file:///etc/passwd must never read a local file, here or on
    // a redirect.
    curl_easy_setopt(easy, CURLOPT_PROTOCOLS_STR, "http,https");
    curl_easy_setopt(easy, CURLOPT_REDIR_PROTOCOLS_STR, "http,https");
    // A compressed body (asked for or not) is decoded; an encoding libcurl does not know ends
    // the call with a message.
    curl_easy_setopt(easy, CURLOPT_ACCEPT_ENCODING, "");
    // A server that streams forever is cut off.
    curl_easy_setopt(easy, CURLOPT_MAXFILESIZE_LARGE,
                     static_cast<curl_off_t>(request.maxBodyBytes));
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
        if (request.cancel && request.cancel->load()) {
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
        throw HttpError(HttpError::Kind::Cancelled, "the request to " + url + " was cancelled");
    }
    if (result == CURLE_OPERATION_TIMEDOUT) {
        throw HttpError(HttpError::Kind::Timeout,
                        url + " did not answer within " +
                            std::to_string(static_cast<int>(std::ceil(request.timeoutSeconds))) +
                            " s; the server may be overloaded, or raise the timeout");
    }
    if (result == CURLE_UNSUPPORTED_PROTOCOL) {
        throw HttpError(HttpError::Kind::Refused,
                        "refused to follow " + url +
                            ": only http and https are used; check the base URL");
    }
    if (result == CURLE_BAD_CONTENT_ENCODING) {
        throw HttpError(HttpError::Kind::BadEncoding,
                        url + " answered in a content encoding that cannot be decoded; "
                              "configure the server to send plain or gzip-encoded JSON");
    }
    if (result == CURLE_FILESIZE_EXCEEDED) {
        throw HttpError(HttpError::Kind::Network, url + " sent more than " +
                                                      std::to_string(request.maxBodyBytes >> 20) +
                                                      " MB; that is no answer this client expects");
    }
    if (result != CURLE_OK) {
        throw HttpError(HttpError::Kind::Network, "cannot reach " + url + ": " +
                                                      curl_easy_strerror(result) + "; " +
                                                      request.unreachableHint);
    }
    if (seen.retryAfterMs) {
        reply.retryAfterSeconds = *seen.retryAfterMs / 1000.0;
    } else if (seen.retryAfter) {
        reply.retryAfterSeconds = *seen.retryAfter;
    }
    return reply;
}

} // namespace evlm::http
