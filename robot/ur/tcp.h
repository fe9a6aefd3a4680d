#pragma once

// Plain POSIX TCP for the UR controller's ports: a client connection with timeouts on every
// call, and a listening socket for the emulator. Blocking calls wait with poll(), so none can
// hang past its timeout, and shutdown() from another thread wakes a reader at once (how a stop
// interrupts a client waiting on the network).

#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace evlm::ur {

/// The largest offset the controller's ports take (63352 + it is still a TCP port).
inline constexpr int kMaxPortOffset = 65535 - 63352;

/// A connection that could not be made, broke, or timed out; the message names the address.
class NetworkError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class TcpSocket {
public:
    TcpSocket() = default;
    explicit TcpSocket(int fd, std::string peer)
        : m_fd(fd)
        , m_peer(std::move(peer)) {}
    ~TcpSocket();
    TcpSocket(TcpSocket&& other) noexcept;
    TcpSocket& operator=(TcpSocket&& other) noexcept;
    TcpSocket(const TcpSocket&) = delete;
    TcpSocket& operator=(const TcpSocket&) = delete;

    /// Connects within `timeout`; throws NetworkError naming host:port and the reason.
    static TcpSocket connect(const std::string& host, int port, std::chrono::milliseconds timeout);

    bool isOpen() const { return m_fd >= 0; }
    const std::string& peer() const { return m_peer; }

    /// Writes every byte or throws NetworkError.
    void sendAll(std::string_view bytes);
    /// Up to `max` bytes as they arrive; an empty string when `timeout` passed with nothing.
    /// Throws NetworkError when the peer closed the connection or it broke.
    std::string receiveSome(std::chrono::milliseconds timeout, std::size_t max = 65536);
    /// Reads one line ending in '\n' (returned without it, '\r' dropped) within `timeout`;
    /// nullopt on timeout. Lines longer than `maxLine` are a NetworkError (a peer that is not
    /// the protocol it should be).
    std::optional<std::string> receiveLine(std::chrono::milliseconds timeout,
                                           std::size_t maxLine = 4096);

    /// Safe from any thread: wakes a blocked receive (which then throws) and refuses writes.
    void shutdown();
    void close();

private:
    int m_fd = -1;
    std::string m_peer;
    std::string m_lineBuffer;
};

class TcpListener {
public:
    TcpListener() = default;
    ~TcpListener();
    TcpListener(TcpListener&& other) noexcept;
    TcpListener& operator=(TcpListener&& other) noexcept;
    TcpListener(const TcpListener&) = delete;
    TcpListener& operator=(const TcpListener&) = delete;

    /// Listens on host:port (port 0: the system picks one, see port()); throws NetworkError
    /// naming the port when it is taken.
    static TcpListener listen(const std::string& host, int port);
    int port() const { return m_port; }
    /// The next connection, or nullopt when `timeout` passed or the listener was shut down.
    std::optional<TcpSocket> accept(std::chrono::milliseconds timeout);
    void shutdown();

private:
    int m_fd = -1;
    int m_port = 0;
};

} // namespace evlm::ur
