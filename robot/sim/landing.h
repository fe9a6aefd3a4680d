#pragma once

// The physics of the lab's mishaps (robot/sim/failureprofile.h), shared by the simulated arm
// and the emulated UR's world so that the same mishap leaves the same aftermath in either.
//
// Where an object that falls lands: straight down from where it left the fingers onto what lies
// below. Into an open container whose opening is under it (an open drawer, a basket); onto a
// surface or a top wide enough to hold it, at the free place nearest below; off a top too small
// or too crowded, beside it on what lies lower; off the table's edge, onto the floor, out of
// the arm's reach. The simulated arm and the emulated UR's world both drop through this, so
// the same mishap leaves the same aftermath in either.

#include "robot/sim/world.h"

#include <Eigen/Core>
#include <optional>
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

/// Drops `id` (held or not): it comes to rest where landingOf says; what topples and fell
/// farther than kFallTopples or a third of its height lands on its side, its length `way` (or
/// away from the robot's base when `way` is zero). Returns the landing.
Landing drop(World& world, std::string_view id, const Eigen::Vector2d& xy, double fromZ,
             const Eigen::Vector2d& way = Eigen::Vector2d::Zero());
inline constexpr double kFallTopples = 0.05;

/// Whether `id` lies on the floor (fallen off the table).
bool onFloor(const World& world, std::string_view id);

/// The graspable neighbour the fingers may close on instead of `id`: the nearest within
/// `reach` (box to box) whose top is near `id`'s height, free to take (not covered, not in a
/// closed container, not on the floor, carrying nothing, not under or on `id`); nullopt when
/// none is.
std::optional<std::string> neighbourOf(const World& world, std::string_view id, double reach);

/// Lets go of the held `id` `offset` off the spot `spot` (an offset from the centre of the
/// target's top, or of its inside): in a container its walls keep it in, at the free place
/// nearest; on a support what overhangs it falls off onto what lies below. Returns the
/// aftermath in words ("banana was let go 5 cm off its spot and landed on table at (...)").
std::string letGoOff(World& world, std::string_view id, Placement::Kind kind,
                     std::string_view target, const Eigen::Vector2d& spot,
                     const Eigen::Vector2d& offset);

/// How far the arm pushes what stands free when it runs into it (m).
constexpr double kPushedBy = 0.03;

/// The arm ran into `id` going `way` (on the table; its length does not matter): what stands
/// free (graspable, not held, not fixed, not a drawer or door) is pushed kPushedBy that way, in
/// a container along inside its walls, on a support to where it then falls; furniture takes
/// the blow. Returns the aftermath in words (" and pushed it: it came to rest on table at
/// (...)"), empty when nothing moved.
std::string pushedBy(World& world, std::string_view id, const Eigen::Vector2d& way);

/// Whether `id` falls over when struck or dropped: a kind that stands on its base (knowledge
/// base property "stands": a bottle, a can, a glass), upright, and taller than
/// kTopplesAbove times the narrower side of its base. A bowl, a box or a mug does not.
bool topples(const World& world, const Object& o);
inline constexpr double kTopplesAbove = 1.5;

/// Knocks `id` over `way` (on the table): it falls about its bottom edge and comes to lie with
/// its length that way, on what it stood on (at the free place nearest), or inside the
/// container that held it; what does not topple, or finds no room to lie, stays as it was.
/// Returns the aftermath in words (" and knocked it over: it lies on table at (...)"), empty
/// when nothing moved.
std::string knockedOver(World& world, std::string_view id, const Eigen::Vector2d& way);

/// The free-standing neighbour of `id` that toppling would knock over: the nearest within
/// `reach` (box to box) that topples, not held, covered or shut in; nullopt when none is.
std::optional<std::string> topplingNeighbourOf(const World& world, std::string_view id,
                                               double reach);

} // namespace evlm::sim
