#include "robot/ur/emulator/scriptsockets.h"

#include <algorithm>
#include <chrono>

namespace evlm::ur::emulator {

using namespace std::chrono_literals;

namespace {
constexpr auto kConnectTimeout = 2s;
} // namespace

bool ScriptSockets::open(const std::string& host, int port, const std::string& name) {
    close(name);
    auto entry = std::make_shared<Entry>();
    try {
        entry->socket = TcpSocket::connect(host, port, kConnectTimeout);
    } catch (const NetworkError&) {
        return false; // the controller's socket_open answers False
    }
    std::lock_guard lock(m_mutex);
    m_sockets[name] = std::move(entry);
    return true;
}

void ScriptSockets::close(const std::string& name) {
    std::shared_ptr<Entry> entry;
    {
        std::lock_guard lock(m_mutex);
        const auto it = m_sockets.find(name);
        if (it == m_sockets.end())
            return;
        entry = std::move(it->second);
        m_sockets.erase(it);
    }
    entry->socket.shutdown(); // wakes a read blocked on it in another thread
}

void ScriptSockets::closeAll() {
    std::map<std::string, std::shared_ptr<Entry>> all;
    {
        std::lock_guard lock(m_mutex);
        all.swap(m_sockets);
    }
    for (auto& [name, entry] : all)
        entry->socket.shutdown();
}

std::shared_ptr<ScriptSockets::Entry> ScriptSockets::find(const std::string& name) {
    std::lock_guard lock(m_mutex);
    const auto it = m_sockets.find(name);
    return it == m_sockets.end() ? nullptr : it->second;
}

std::optional<std::vector<std::int32_t>>
ScriptSockets::readIntegers(int count, const std::string& name, double timeout, double period,
                            const std::function<bool()>& nextPeriod) {
    const std::shared_ptr<Entry> entry = find(name);
    if (!entry || count <= 0)
        return std::nullopt;
    std::lock_guard reading(entry->reading);
    const std::size_t need = 4u * static_cast<std::size_t>(count);
    double waited = 0.0;
    for (;;) {
        try {
            entry->buffer += entry->socket.receiveSome(0ms);
        } catch (const NetworkError&) {
            return std::nullopt; // closed by the peer, or broken
        }
        if (entry->buffer.size() >= need)
            break;
        if (timeout > 0 && waited >= timeout - 1e-9)
            return std::nullopt;
        if (!nextPeriod())
            return std::nullopt;
        waited += period;
    }
    std::vector<std::int32_t> out;
    for (int i = 0; i < count; ++i) {
        std::uint32_t v = 0;
        for (int b = 0; b < 4; ++b)
            v = (v << 8) |
                static_cast<unsigned char>(entry->buffer[static_cast<std::size_t>(4 * i + b)]);
        out.push_back(static_cast<std::int32_t>(v));
    }
    entry->buffer.erase(0, need);
    return out;
}

bool ScriptSockets::send(const std::string& name, std::string_view bytes) {
    const std::shared_ptr<Entry> entry = find(name);
    if (!entry)
        return false;
    try {
        entry->socket.sendAll(bytes);
        return true;
    } catch (const NetworkError&) {
        return false;
    }
}

} // namespace evlm::ur::emulator
