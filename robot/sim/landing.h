#pragma once

// Where an object that falls lands: straight down from where it left the fingers onto what lies
// below. Into an open container whose opening is under it (an open drawer, a basket); onto a
// surface or a top wide enough to hold it, at the free place nearest below; off a top too small
// or too crowded, beside it on what lies lower; off the table's edge, onto the floor, out of
// the arm's reach. The simulated arm and the emulated UR's world both drop through this, so
// the same mishap leaves the same aftermath in either.

#include "robot/sim/world.h"

#include <Eigen/Core>
#include <string>
#include <string_view>

namespace evlm::sim {

/// The floor's height in the base frame (the table top is at 0): what falls off the table
/// lies there, below the arm's reach.
constexpr double kFloorZ = -0.75;

struct Landing {
    Placement placement; ///< On or In its parent at an offset, or Fixed on the floor
    bool onFloor = false;
    /// In words: "on table at (0.41, -0.18)", "in drawer_red", "on the floor, off the table".
    std::string where;
};

/// Where `id` lands when it falls from `fromZ` (the bottom of the object) at `xy` in the base
/// frame. Nothing in the world changes.
Landing landingOf(const World& world, std::string_view id, const Eigen::Vector2d& xy, double fromZ);

/// Drops `id` (held or not): it comes to rest where landingOf says. Returns the landing.
Landing drop(World& world, std::string_view id, const Eigen::Vector2d& xy, double fromZ);

/// Whether `id` lies on the floor (fallen off the table).
bool onFloor(const World& world, std::string_view id);

} // namespace evlm::sim
