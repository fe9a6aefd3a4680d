#pragma once

// The arm's way through a primitive's poses, planned around the scene it believes. A motion is
// a list of joint configurations, each reached from the one before by a joint-space move; the
// first choice (the elbow-up solution nearest the last, robot/ur5kinematics.h) may swing a link
// through an open drawer or rest the forearm on the table. The route checks the choice against
// a planning scene (built from the scene graph the step was planned on, never the true state),
// and, when it meets something, mends it: a swing that sweeps through something goes round by
// way of a pose above, or turns the base before or after the rest; a pose that touches
// something is taken by another of the arm's solutions for the same tool pose. What it cannot
// mend is left as planned: the arm then meets it, stops, and the loop hears of it.

#include "engine/action.h"
#include "robot/armmodel.h"
#include "robot/sim/collision.h"

#include <functional>
#include <optional>
#include <vector>

namespace evlm::sim {

/// What a motion is checked against while it is planned, before the gripper acts and after.
struct PlanningScene {
    CollisionScene before;
    CollisionScene after;
    Clearance clearance;
};

/// The planning scene of `step` (ids as `world` names them) in `world` with its open doors'
/// `panels`: the gripper's act applied for the scene after it (what a GRASP takes is held, a
/// drawer pulled is out, what a PLACE lets go of no longer in the hand).
PlanningScene planningSceneOf(const World& world, const std::vector<DoorPanel>& panels,
                              const Action& step);
/// `scene` with what it names `id` (an object, a door's panel) grown by `by` (m) on every
/// side: what the arm met before, which the graph shows a little off where it is.
void widen(PlanningScene& scene, const std::string& id, double by);

/// A motion's joint configurations, from where the arm is, and what the route may change.
struct Route {
    std::vector<robot::JointVector> configs;
    std::vector<double> gripper; ///< at each configuration; a detour keeps the one before's
    std::vector<bool> via;       ///< passed through on a straight line (a descent): kept as it is
    std::size_t commitAt = 0;    ///< the gripper acts on reaching this one
};

class Router {
public:
    /// With a `margin` (m), what comes that close to a link counts as met: room for a scene
    /// graph a little off the truth (a door's panel seen a few centimetres from where it is).
    Router(const robot::ArmModel& model, const PlanningScene& scene, double margin = 0.0);

    /// Whether the arm at `q` touches nothing, before the gripper acts or after it.
    bool poseClear(const robot::JointVector& q, bool after) const;
    /// Whether the joint-space move from `a` to `b` touches nothing (sampled finely enough
    /// that nothing lies between two samples, collision.h: kCheckSpacing).
    bool moveClear(const robot::JointVector& a, const robot::JointVector& b, bool after) const;
    /// Whether the route from `start` touches nothing, up to its configuration `last` (the
    /// whole route by default).
    bool clear(const robot::JointVector& start, const Route& route,
               std::size_t last = static_cast<std::size_t>(-1)) const;
    /// Mends each move of `route` from `start` that touches something by a pose on the way;
    /// true when the route is then clear. Moves along a line (via) are not mended. False at the
    /// first move that stays unclear, `route` then part mended: not to be taken.
    bool mend(const robot::JointVector& start, Route& route) const;

private:
    /// The arm at `q` grown by `grown` (m) touches nothing it may not.
    bool poseClearGrown(const robot::JointVector& q, bool after, double grown) const;
    /// A pose to pass through on the way from `a` to `b` that keeps both halves clear.
    std::optional<robot::JointVector> detour(const robot::JointVector& a,
                                             const robot::JointVector& b, bool after) const;

    const robot::ArmModel& m_model;
    const PlanningScene& m_scene;
    double m_margin = 0.0;
};

} // namespace evlm::sim
