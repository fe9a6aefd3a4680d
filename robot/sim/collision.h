#pragma once

// The arm's collision model, one for every world it moves through: the digital twin's (built
// from the scene graph the robot believes), the simulated arm's and the emulated UR's (the
// simulator's true state). The UR5's links are capsules between its joint frames, the 2F-85's
// body a capsule from the flange to its palm, the held object its box at the TCP; each is
// checked against every other object's box (shrunk by a centimetre: boxes touch their supports
// and neighbours by design) and against the panels of open doors. What a step is about may be
// touched: the hand closes on the object, reaches into the container it takes from or puts
// into, pulls the drawer it opens.

#include "engine/action.h"
#include "robot/armmodel.h"
#include "robot/sim/world.h"

#include <Eigen/Geometry>
#include <array>
#include <set>
#include <string>
#include <vector>

namespace evlm::sim {

/// An open door's panel: it stands out toward the robot at its hinge's edge. The twin takes
/// it from what the camera saw; the true world's from the door's hinge and width.
struct DoorPanel {
    std::string object;
    Eigen::AlignedBox3d box;
};

/// The panels of the world's open doors.
std::vector<DoorPanel> panelsOf(const World& world);

/// What each part of the arm may touch during a motion.
struct Clearance {
    std::set<std::string> gripperMay; ///< the wrists and the gripper
    std::set<std::string> heldMay;    ///< the held object
    std::set<std::string> reachInto;  ///< the hand and the forearm, reaching in
    bool heldIsSoft = false;          ///< a towel brushes past what it meets
};

/// What a step may touch, judged on the world before it: the object, what it rests on or in,
/// what it touches as it lies (a GRASP); the target (a PLACE); the part, its whole and its
/// contents (an OPEN or a CLOSE).
Clearance clearanceFor(const World& before, const Action& step);

/// What a motion whose step is not known may touch (the emulated UR runs programs, not steps):
/// what the TCP is at (within a few centimetres of its box, a handle's reach) and what that
/// rests on or in, what a drawer or door it is at holds, and what the gripper holds. Not what
/// a table it is at holds: a sweep low over the table meets what stands on it.
Clearance clearanceAt(const World& world, const Eigen::Vector3d& tcp);

/// Adds what `more` allows to what `to` allows.
void allow(Clearance& to, const Clearance& more);

struct Contact {
    std::string part;   ///< "wrist", "forearm", "held cup"
    std::string object; ///< the id of what it touches ("drawer_upper", "fridge's door")
};

/// The world as the collision check sees it, built once for many checks (a motion's samples:
/// the world changes only where the gripper acts): every object's box but the held one's,
/// shrunk, then the open doors' panels.
struct CollisionScene {
    struct Obstacle {
        std::string id;   ///< the object (a panel's: its door)
        std::string name; ///< as a contact names it ("fridge's door" for a panel)
        Eigen::AlignedBox3d box;
        bool exemptHeld = true; ///< whether Clearance::heldMay applies (not to a panel)
    };
    std::vector<Obstacle> obstacles;
    std::string held;
    Eigen::Vector3d heldSize{0, 0, 0};
    Eigen::Vector2d heldOffset{0, 0}; ///< its centre off the TCP (held at its rim)

    static CollisionScene of(const World& world, const std::vector<DoorPanel>& panels);
};

/// What the arm at joints `q` touches in `scene`, as the overload below.
std::vector<Contact> contactsAt(const robot::ArmModel& model, const CollisionScene& scene,
                                const robot::JointVector& q, const Clearance& clearance,
                                bool firstOnly = false, double margin = 0.0);
/// The same for the arm's frames `poses` (robot::ArmModel::linkPoses), when they are at hand.
/// `grown`: the links and the held object grown by this much more (a check that stands for
/// every pose within that distance of these: Router's coarse pass).
std::vector<Contact> contactsAt(const std::array<Eigen::Isometry3d, 8>& poses,
                                const CollisionScene& scene, const Clearance& clearance,
                                bool firstOnly = false, double margin = 0.0, double grown = 0.0);

/// How far (m) the arm's frames may move between two collision checks of a motion: the
/// thinnest obstacle (a door's 2 cm panel) grows by the links' radii, at least 3 cm, on each
/// side, and a held object is at least 2 cm across, so nothing lies between two checks this
/// close.
constexpr double kCheckSpacing = 0.02;
/// Whether the arm at `poses` has moved kCheckSpacing or more from `checked` (any frame).
bool movedSince(const std::array<Eigen::Isometry3d, 8>& poses,
                const std::array<Eigen::Isometry3d, 8>& checked);

/// What the arm at joints `q` touches in `world` (the held object at the TCP), first contact
/// per part and object; with `firstOnly`, at most one. With a `margin`, what comes that close
/// to the arm's links counts too.
std::vector<Contact> contactsAt(const robot::ArmModel& model, const World& world,
                                const robot::JointVector& q, const Clearance& clearance,
                                const std::vector<DoorPanel>& panels, bool firstOnly = false,
                                double margin = 0.0);

} // namespace evlm::sim
