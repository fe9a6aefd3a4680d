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

/// What the arm at joints `q` touches in `world` (the held object at the TCP), first contact
/// per part and object; with `firstOnly`, at most one. With a `margin`, what comes that close
/// to the arm's links counts too.
std::vector<Contact> contactsAt(const robot::ArmModel& model, const World& world,
                                const robot::JointVector& q, const Clearance& clearance,
                                const std::vector<DoorPanel>& panels, bool firstOnly = false,
                                double margin = 0.0);

} // namespace evlm::sim
