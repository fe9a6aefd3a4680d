#pragma once

// The emulated UR's scene, mirrored: the emulator (ur-emulator --scene) publishes every change
// its arm makes to the scene's objects on its scene port (30900), and a rig that pairs the
// emulated UR with the simulated camera replays them on its own copy of the same scene before
// each frame, so the camera sees what the UR did and the true state judges the trial. A real
// UR has no scene port: the simulated camera cannot watch it.
//
// Protocol, one line each way: the server greets "scene NAME"; "reset" puts the scene back as
// the file describes it (answered "reset"); "sync" is answered with every change since the
// last sync ("reset" first when another client started the scene over, "pick ID", "put ID on|in
// PARENT DX DY", "open ID 0|1 [HOW_FAR]"), then where the arm is now ("arm Q1..Q6 GRIPPER 0|1":
// its joints in radians, the gripper 0 open .. 1 closed, whether it holds something) and
// "tcp X Y Z", then "synced". A camera drawn from the copy sees the arm where the UR is.

#include "engine/robot.h"
#include "robot/ur/tcp.h"

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace evlm::sim {
class World;
}

namespace evlm::ur {

inline constexpr int kScenePort = 30900;

struct WorldEvent {
    /// Floor: it fell off the table to the floor at (dx, dy), out of the arm's reach.
    enum class Kind { Pick, Put, Floor, Open, Tcp, Arm } kind = Kind::Pick;
    std::string id;
    bool in = false; ///< Put: in (else on) the parent
    std::string parent;
    double dx = 0.0, dy = 0.0; ///< Put: the offset from the parent's centre; Floor: x, y
    /// Put, Floor: how it rests now ("lying 90": on its side, its length along +y), when sent.
    std::optional<bool> lying;
    double yawDegrees = 0.0;
    bool open = false;              ///< Open
    std::optional<double> fraction; ///< Open: how far (a door left ajar), 0..1, when sent
    Eigen::Vector3d tcp{0, 0, 0};
    ArmState arm; ///< Arm: the joints, the gripper and whether it holds something
};

/// One change line; throws ProtocolError naming what is wrong.
WorldEvent parseWorldEvent(std::string_view line);
/// The arm line the scene port sends for `arm` (parseWorldEvent reads it back).
std::string armLine(const ArmState& arm);
/// Applies a change to a copy of the scene; throws ProtocolError when it names an object the
/// scene does not have (the two sides load different scenes). The arm's line changes no object.
void apply(const WorldEvent& event, sim::World& world);

class WorldLink {
public:
    /// Connects and checks that the emulator runs `sceneName`; with `reset` the emulator's
    /// scene starts over. Throws NetworkError or ProtocolError.
    void connect(const std::string& host, int port, const std::string& sceneName, bool reset);
    /// Replays every change since the last sync on `world`; when another client started the
    /// emulator's scene over meanwhile, `onReset` puts `world` back first (without one that is a
    /// ProtocolError). Throws NetworkError / ProtocolError.
    void sync(sim::World& world, const std::function<void()>& onReset = {});
    bool isConnected() const { return m_socket.isOpen(); }
    /// Where the emulated arm was at the last sync (none before the first, or from an emulator
    /// that does not say).
    std::optional<ArmState> arm() const { return m_arm; }

private:
    TcpSocket m_socket;
    std::optional<ArmState> m_arm;
};

} // namespace evlm::ur
