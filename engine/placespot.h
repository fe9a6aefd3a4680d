#pragma once

// Places on a surface: where a PLACE puts the held object beyond "on the table". Beside another
// object (left of, right of, in front of, behind it) or in a region of the surface (its front,
// back, left, right or middle, and the four corners). One geometry decides them for the goal's
// judge, the planner, the validator and the robots, so what the planner aims for is what the
// judge checks.
//
// Directions are the robot's and the camera's: +x away from the robot (behind is further away,
// in front is nearer), +y to the robot's left.

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace evlm {

enum class Side { LeftOf, RightOf, InFrontOf, Behind };

std::string_view nameOf(Side side); ///< "left of", "right of", "in front of", "behind"
/// "LeftOf", "RightOf", "InFrontOf", "Behind": the goal predicates.
std::string_view predicateOf(Side side);
std::optional<Side> sideFromPredicate(std::string_view predicate); ///< any letter case

/// The regions of a surface: thirds of its footprint along x (front, back) and y (left, right).
/// "front_left" is the corner; "middle" (or "center", "centre") the central cell.
bool isRegionName(std::string_view region);
std::string canonicalRegion(std::string_view region); ///< "centre" -> "middle"; "" if unknown
inline constexpr std::string_view kRegionNames =
    "front, back, left, right, middle, front_left, front_right, back_left or back_right";

struct PlaceSpot {
    /// Beside `anchor` on `side`; or, with `region` set, in that region of the PLACE's target.
    std::optional<Side> side;
    std::string anchor;
    std::string region;

    static PlaceSpot beside(Side s, std::string anchor) { return {s, std::move(anchor), {}}; }
    static PlaceSpot in(std::string region) { return {std::nullopt, {}, std::move(region)}; }

    /// "left of plate", "at the front".
    std::string text() const;
    bool operator==(const PlaceSpot&) const = default;
};

using Point3 = std::array<double, 3>;

/// An axis-aligned box in the base frame.
struct Extent {
    Point3 min{0, 0, 0};
    Point3 max{0, 0, 0};
};

namespace spot {
inline constexpr double kMinOffset = 0.05;   ///< beside: at least this far to that side (m)
inline constexpr double kMaxDistance = 0.40; ///< beside: centres at most this far apart
inline constexpr double kMaxHeight = 0.15;   ///< beside: centres at most this far up or down
/// How far apart a PLACE aims the two centres when the sizes are unknown.
inline constexpr double kDefaultOffset = 0.14;
/// From the robot's base: a UR5 reaches 0.85 m; a place aimed within this is reached from above.
inline constexpr double kComfortableReach = 0.70;
} // namespace spot

/// Whether an object centred at `a` is on `side` of one centred at `b`: at least kMinOffset
/// that way, more that way than across (a 90° wedge), within kMaxDistance and kMaxHeight.
bool isBeside(Side side, const Point3& a, const Point3& b);

/// Whether a centre at `a` lies over the region of `surface`'s footprint.
bool isInRegion(std::string_view region, const Point3& a, const Extent& surface);

/// Where a PLACE beside `anchor` aims the object's centre (x, y; z is the anchor's): beside it
/// by both half sizes and a gap, or kDefaultOffset when sizes are unknown.
Point3 besidePoint(Side side, const Point3& anchor, const std::optional<Point3>& anchorSize,
                   const std::optional<Point3>& objectSize);
/// Where in a region of a surface a PLACE aims, at its top: the region's centre, drawn toward the
/// robot's base where it lies beyond kComfortableReach, kept `margin` inside the region's edges
/// (its centre when the region is narrower than two margins).
Point3 regionPoint(std::string_view region, const Extent& surface, double margin = 0.05);

struct SceneNode;
struct SceneGraph;

/// Three numbers as the "size" and "handle" attributes hold them: "0.080 0.080 0.050" (metres).
std::string pointText(const Point3& p);
/// A node's extents (SceneNode::size) as a point, when perception measured them.
std::optional<Point3> nodeSize(const SceneNode& node);
/// Where perception saw a drawer's or door's handle (SceneNode::handle, base frame).
std::optional<Point3> nodeHandle(const SceneNode& node);
/// An open door's panel, seen apart from its body (SceneNode::door, base frame).
std::optional<Extent> nodeDoor(const SceneNode& node);
/// Its box: position and size; nullopt without either.
std::optional<Extent> nodeExtent(const SceneNode& node);

/// Where a PLACE of `object` on `target` at `spot` aims the object's centre in this graph (the
/// z is the target's top when its extent is known). Nullopt, with `why` set, when the graph does
/// not say (no position for the anchor, no extent for the surface).
std::optional<Point3> aimPoint(const PlaceSpot& spot, const SceneGraph& graph,
                               std::string_view object, std::string_view target,
                               std::string* why = nullptr);
/// Whether `object` stands at `spot` of `target` in this graph; nullopt when positions are
/// unknown.
std::optional<bool> spotHolds(const PlaceSpot& spot, const SceneGraph& graph,
                              std::string_view object, std::string_view target);

void to_json(nlohmann::json& j, const PlaceSpot& s);
void from_json(const nlohmann::json& j, PlaceSpot& s);

} // namespace evlm
