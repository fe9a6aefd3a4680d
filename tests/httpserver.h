#pragma once

// A small HTTP/1.1 server for tests, on 127.0.0.1 at a free port: it records every request
// (method, path, headers, body) and answers from a script of responses, each with a status,
// headers, a body, an optional delay, or a dropped connection. One connection at a time,
// "Connection: close" on every answer: enough for a client under test, and nothing more.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace evlm::test {

struct HttpRequest {
    std::string method;
    std::string path;
    std::map<std::string, std::string> headers; ///< names in lower case
    std::string body;
};

struct HttpResponse {
    int status = 200;
    std::string body;
    std::vector<std::pair<std::string, std::string>> headers;
    int delayMs = 0;   ///< wait this long before answering
    bool drop = false; ///< close the connection without a word
};

class HttpServer {
public:
    HttpServer() {
        m_listen = ::socket(AF_INET, SOCK_STREAM, 0);
        int yes = 1;
        ::setsockopt(m_listen, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
        sockaddr_in addr{};
        addr.sin_family = AF_INET;
        addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        addr.sin_port = 0;
        ::bind(m_listen, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
        ::listen(m_listen, 8);
        socklen_t len = sizeof addr;
        ::getsockname(m_listen, reinterpret_cast<sockaddr*>(&addr), &len);
        m_port = ntohs(addr.sin_port);
        m_thread = std::thread([this] { serve(); });
    }

    ~HttpServer() {
        m_stop = true;
        ::shutdown(m_listen, SHUT_RDWR);
        ::close(m_listen);
        m_thread.join();
    }

    int port() const { return m_port; }
    std::string baseUrl() const { return "http://127.0.0.1:" + std::to_string(m_port) + "/v1"; }

    void push(HttpResponse r) {
        std::lock_guard lock(m_mutex);
        m_script.push_back(std::move(r));
    }

    /// Answers a request when the script is empty: a model played by the test, which reads the
    /// request (the template's schema name, the prompt) to answer.
    void setResponder(std::function<HttpResponse(const HttpRequest&)> responder) {
        std::lock_guard lock(m_mutex);
        m_responder = std::move(responder);
    }

    std::vector<HttpRequest> requests() const {
        std::lock_guard lock(m_mutex);
        return m_requests;
    }

private:
    void serve() {
        while (!m_stop) {
            const int c = ::accept(m_listen, nullptr, nullptr);
            if (c < 0) {
                continue;
            }
            handle(c);
            ::close(c);
        }
    }

    void handle(int c) {
        std::string data;
        char buffer[8192];
        std::size_t headerEnd = std::string::npos;
        while ((headerEnd = data.find("\r\n\r\n")) == std::string::npos) {
            const ssize_t n = ::recv(c, buffer, sizeof buffer, 0);
            if (n <= 0) {
                return;
            }
            data.append(buffer, static_cast<std::size_t>(n));
        }
        HttpRequest req;
        const std::string head = data.substr(0, headerEnd);
        std::size_t lineEnd = head.find("\r\n");
        const std::string first = head.substr(0, lineEnd);
        req.method = first.substr(0, first.find(' '));
        req.path = first.substr(first.find(' ') + 1, first.rfind(' ') - first.find(' ') - 1);
        std::size_t pos = lineEnd + 2;
        while (pos < head.size()) {
            std::size_t end = head.find("\r\n", pos);
            if (end == std::string::npos) {
                end = head.size();
            }
            const std::string line = head.substr(pos, end - pos);
            const auto colon = line.find(':');
            if (colon != std::string::npos) {
                std::string name = line.substr(0, colon);
                for (auto& ch : name) {
                    ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
                }
                req.headers[name] = line.substr(line.find_first_not_of(' ', colon + 1));
            }
            pos = end + 2;
        }
        const std::size_t length =
            req.headers.count("content-length") ? std::stoul(req.headers["content-length"]) : 0;
        req.body = data.substr(headerEnd + 4);
        while (req.body.size() < length) {
            const ssize_t n = ::recv(c, buffer, sizeof buffer, 0);
            if (n <= 0) {
                break;
            }
            req.body.append(buffer, static_cast<std::size_t>(n));
        }
        HttpResponse r;
        {
            std::lock_guard lock(m_mutex);
            m_requests.push_back(req);
            if (!m_script.empty()) {
                r = m_script.front();
                m_script.pop_front();
            } else if (m_responder) {
                r = m_responder(req);
            } else {
                r = {500,
                     R"({"error": {"message": "the test server has no answer scripted"}})",
                     {},
                     0,
                     false};
            }
        }
        for (int waited = 0; waited < r.delayMs && !m_stop; waited += 10) {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        if (r.drop) {
            return;
        }
        std::string out = "HTTP/1.1 " + std::to_string(r.status) + " Scripted\r\n";
        out += "Content-Type: application/json\r\nConnection: close\r\n";
        out += "Content-Length: " + std::to_string(r.body.size()) + "\r\n";
        for (const auto& [k, v] : r.headers) {
            out += k + ": " + v + "\r\n";
        }
        out += "\r\n" + r.body;
        ::send(c, out.data(), out.size(), MSG_NOSIGNAL);
    }

    int m_listen = -1;
    int m_port = 0;
    std::atomic<bool> m_stop{false};
    std::thread m_thread;
    mutable std::mutex m_mutex;
    std::deque<HttpResponse> m_script;
    std::function<HttpResponse(const HttpRequest&)> m_responder;
    std::vector<HttpRequest> m_requests;
};

} // namespace evlm::test
