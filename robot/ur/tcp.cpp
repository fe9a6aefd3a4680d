#include "robot/ur/tcp.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace evlm::ur {

namespace {

std::string errnoText(int e) {
    return std::strerror(e);
}

// poll() for one event, retrying on EINTR until the deadline.
bool waitFor(int fd, short events, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        pollfd p{fd, events, 0};
        const int n = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, left.count())));
        if (n > 0)
            return true;
        if (n == 0)
            return false;
        if (errno != EINTR)
            return true; // let the following call report the error
    }
}

} // namespace

TcpSocket::~TcpSocket() {
    close();
}

TcpSocket::TcpSocket(TcpSocket&& other) noexcept
    : m_fd(other.m_fd)
    , m_peer(std::move(other.m_peer))
    , m_lineBuffer(std::move(other.m_lineBuffer)) {
    other.m_fd = -1;
}

TcpSocket& TcpSocket::operator=(TcpSocket&& other) noexcept {
    if (this != &other) {
        close();
        m_fd = other.m_fd;
        m_peer = std::move(other.m_peer);
        m_lineBuffer = std::move(other.m_lineBuffer);
        other.m_fd = -1;
    }
    return *this;
}

TcpSocket TcpSocket::connect(const std::string& host, int port, std::chrono::milliseconds timeout) {
    const std::string where = host + ":" + std::to_string(port);
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* found = nullptr;
    if (const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found);
        rc != 0)
        throw NetworkError("cannot resolve " + host + ": " + ::gai_strerror(rc));
    std::string lastError = "no address";
    for (addrinfo* a = found; a; a = a->ai_next) {
        const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) {
            lastError = errnoText(errno);
            continue;
        }
        const int flags = ::fcntl(fd, F_GETFL, 0);
        ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
        int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
        if (rc != 0 && errno == EINPROGRESS) {
            if (!waitFor(fd, POLLOUT, timeout)) {
                ::close(fd);
                lastError = "no answer within " + std::to_string(timeout.count()) + " ms";
                continue;
            }
            int err = 0;
            socklen_t len = sizeof err;
            ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
            rc = err == 0 ? 0 : -1;
            errno = err;
        }
        if (rc != 0) {
            lastError = errnoText(errno);
            ::close(fd);
            continue;
        }
        ::fcntl(fd, F_SETFL, flags);
        const int one = 1;
        ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one); // small packets, at once
        ::freeaddrinfo(found);
        return TcpSocket(fd, where);
    }
    ::freeaddrinfo(found);
    throw NetworkError("cannot connect to " + where + ": " + lastError);
}

void TcpSocket::sendAll(std::string_view bytes) {
    while (!bytes.empty()) {
        if (m_fd < 0)
            throw NetworkError("the connection to " + m_peer + " is closed");
        const ssize_t n = ::send(m_fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            throw NetworkError("sending to " + m_peer + " failed: " + errnoText(errno));
        }
        bytes.remove_prefix(static_cast<std::size_t>(n));
    }
}

std::string TcpSocket::receiveSome(std::chrono::milliseconds timeout, std::size_t max) {
    if (m_fd < 0)
        throw NetworkError("the connection to " + m_peer + " is closed");
    if (!waitFor(m_fd, POLLIN, timeout))
        return {};
    std::string buffer(max, '\0');
    while (true) {
        const ssize_t n = ::recv(m_fd, buffer.data(), buffer.size(), 0);
        if (n > 0) {
            buffer.resize(static_cast<std::size_t>(n));
            return buffer;
        }
        if (n == 0)
            throw NetworkError(m_peer + " closed the connection");
        if (errno == EINTR)
            continue;
        throw NetworkError("reading from " + m_peer + " failed: " + errnoText(errno));
    }
}

std::optional<std::string> TcpSocket::receiveLine(std::chrono::milliseconds timeout,
                                                  std::size_t maxLine) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
        if (const std::size_t nl = m_lineBuffer.find('\n'); nl != std::string::npos) {
            std::string line = m_lineBuffer.substr(0, nl);
            m_lineBuffer.erase(0, nl + 1);
            if (!line.empty() && line.back() == '\r')
                line.pop_back();
            return line;
        }
        if (m_lineBuffer.size() > maxLine)
            throw NetworkError(m_peer + " sent a line of more than " + std::to_string(maxLine) +
                               " bytes: it does not speak this protocol");
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0)
            return std::nullopt;
        const std::string more = receiveSome(left, 4096);
        if (more.empty())
            return std::nullopt;
        m_lineBuffer += more;
    }
}

void TcpSocket::shutdown() {
    if (m_fd >= 0)
        ::shutdown(m_fd, SHUT_RDWR);
}

void TcpSocket::close() {
    if (m_fd >= 0) {
        ::close(m_fd);
        m_fd = -1;
    }
}

TcpListener::~TcpListener() {
    if (m_fd >= 0)
        ::close(m_fd);
}

TcpListener::TcpListener(TcpListener&& other) noexcept
    : m_fd(other.m_fd)
    , m_port(other.m_port) {
    other.m_fd = -1;
}

TcpListener& TcpListener::operator=(TcpListener&& other) noexcept {
    if (this != &other) {
        if (m_fd >= 0)
            ::close(m_fd);
        m_fd = other.m_fd;
        m_port = other.m_port;
        other.m_fd = -1;
    }
    return *this;
}

TcpListener TcpListener::listen(const std::string& host, int port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0)
        throw NetworkError("cannot open a socket: " + errnoText(errno));
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    if (::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
        ::close(fd);
        throw NetworkError("'" + host + "' is not an IPv4 address to listen on");
    }
    if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 8) != 0) {
        const std::string why = errnoText(errno);
        ::close(fd);
        throw NetworkError("cannot listen on " + host + ":" + std::to_string(port) + ": " + why +
                           (port < 1024 ? " (ports below 1024 need root)" : ""));
    }
    socklen_t len = sizeof addr;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    TcpListener l;
    l.m_fd = fd;
    l.m_port = ntohs(addr.sin_port);
    return l;
}

std::optional<TcpSocket> TcpListener::accept(std::chrono::milliseconds timeout) {
    if (m_fd < 0 || !waitFor(m_fd, POLLIN, timeout))
        return std::nullopt;
    sockaddr_in peer{};
    socklen_t len = sizeof peer;
    const int fd = ::accept4(m_fd, reinterpret_cast<sockaddr*>(&peer), &len, SOCK_CLOEXEC);
    if (fd < 0)
        return std::nullopt;
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    char text[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &peer.sin_addr, text, sizeof text);
    return TcpSocket(fd, std::string(text) + ":" + std::to_string(ntohs(peer.sin_port)));
}

void TcpListener::shutdown() {
    if (m_fd >= 0)
        ::shutdown(m_fd, SHUT_RDWR);
}

} // namespace evlm::ur
