#pragma once

// The sockets a URScript program opens (socket_open and its kin): TCP connections the
// controller makes as a client, each under a name ("socket_0" when the program gives none),
// all closed when the program ends. A driver's External Control program opens its reverse
// socket so: the driver listens, the robot connects back, and joint targets stream in.

#include "robot/ur/tcp.h"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace evlm::ur::emulator {

class ScriptSockets {
public:
    ScriptSockets() = default;
    ~ScriptSockets() { closeAll(); }
    ScriptSockets(const ScriptSockets&) = delete;
    ScriptSockets& operator=(const ScriptSockets&) = delete;

    /// socket_open: connects to host:port within a few seconds; false when it cannot. A socket
    /// already open under `name` is closed first.
    bool open(const std::string& host, int port, const std::string& name);
    void close(const std::string& name);
    void closeAll();

    /// socket_read_binary_integer: `count` big-endian int32s within `timeout` s of controller
    /// time (0 or less: until they come). The socket is looked at, then `nextPeriod` waits one
    /// control period (`period` s) while they have not come. nullopt on a timeout (what came
    /// so far is kept for the next read), a closed or broken socket, no socket of that name,
    /// or when `nextPeriod` says false (the program must end).
    std::optional<std::vector<std::int32_t>> readIntegers(int count, const std::string& name,
                                                          double timeout, double period,
                                                          const std::function<bool()>& nextPeriod);
    /// socket_send_int, _string, _line: false when no socket of that name is open or the
    /// connection broke.
    bool send(const std::string& name, std::string_view bytes);

private:
    struct Entry {
        TcpSocket socket;
        std::string buffer; ///< bytes read and not yet taken
        std::mutex reading;
    };
    std::shared_ptr<Entry> find(const std::string& name);

    std::mutex m_mutex;
    std::map<std::string, std::shared_ptr<Entry>> m_sockets;
};

} // namespace evlm::ur::emulator
