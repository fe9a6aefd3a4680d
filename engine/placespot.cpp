#include "engine/placespot.h"

#include "engine/jsonread_p.h"
#include "engine/scenegraph.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace evlm {

namespace {

struct SideName {
    Side side;
    std::string_view text;
    std::string_view predicate;
};

constexpr SideName kSides[] = {
    {Side::LeftOf, "left of", "LeftOf"},
    {Side::RightOf, "right of", "RightOf"},
    {Side::InFrontOf, "in front of", "InFrontOf"},
    {Side::Behind, "behind", "Behind"},
};

std::string lower(std::string_view text) {
    std::string out(text);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
}

/// The unit direction of a side in the base frame's x and y.
std::array<double, 2> direction(Side side) {
    switch (side) {
    case Side::LeftOf:
        return {0, 1};
    case Side::RightOf:
        return {0, -1};
    case Side::InFrontOf:
        return {-1, 0};
    case Side::Behind:
        return {1, 0};
    }
    return {0, 1};
}

/// Which third of [lo, hi] a region takes along one axis: -1 the low third, +1 the high one,
/// 0 the middle one, 2 any.
struct Cells {
    int x = 2; // -1 front (nearer the robot), +1 back
    int y = 2; // -1 right, +1 left
};

std::optional<Cells> cellsOf(std::string_view region) {
    const std::string r = canonicalRegion(region);
    if (r.empty()) {
        return std::nullopt;
    }
    Cells c;
    if (r == "middle") {
        return Cells{0, 0};
    }
    if (r.find("front") != std::string::npos) {
        c.x = -1;
    } else if (r.find("back") != std::string::npos) {
        c.x = 1;
    }
    if (r.find("left") != std::string::npos) {
        c.y = 1;
    } else if (r.find("right") != std::string::npos) {
        c.y = -1;
    }
    return c;
}

bool inCell(int cell, double v, double lo, double hi) {
    const double third = (hi - lo) / 3.0;
    switch (cell) {
    case -1:
        return v >= lo && v <= lo + third;
    case 0:
        return v >= lo + third && v <= hi - third;
    case 1:
        return v >= hi - third && v <= hi;
    default:
        return v >= lo && v <= hi;
    }
}

} // namespace

std::string_view nameOf(Side side) {
    for (const auto& s : kSides) {
        if (s.side == side) {
            return s.text;
        }
    }
    return "left of";
}

std::string_view predicateOf(Side side) {
    for (const auto& s : kSides) {
        if (s.side == side) {
            return s.predicate;
        }
    }
    return "LeftOf";
}

std::optional<Side> sideFromPredicate(std::string_view predicate) {
    const std::string key = lower(predicate);
    for (const auto& s : kSides) {
        if (lower(s.predicate) == key) {
            return s.side;
        }
    }
    return std::nullopt;
}

std::string canonicalRegion(std::string_view region) {
    std::string r = lower(region);
    std::replace(r.begin(), r.end(), '-', '_');
    if (r == "center" || r == "centre" || r == "middle") {
        return "middle";
    }
    static const char* const names[] = {"front",      "back",        "left",      "right",
                                        "front_left", "front_right", "back_left", "back_right"};
    for (const char* n : names) {
        if (r == n) {
            return r;
        }
    }
    // The corners in either order: "left_front" is "front_left".
    for (const char* fb : {"front", "back"}) {
        for (const char* lr : {"left", "right"}) {
            if (r == std::string(lr) + "_" + fb) {
                return std::string(fb) + "_" + lr;
            }
        }
    }
    return {};
}

bool isRegionName(std::string_view region) {
    return !canonicalRegion(region).empty();
}

std::string PlaceSpot::text() const {
    if (side) {
        return std::string(nameOf(*side)) + " " + anchor;
    }
    const std::string r = canonicalRegion(region);
    std::string words = r.empty() ? region : r;
    std::replace(words.begin(), words.end(), '_', ' ');
    return "at the " + words;
}

bool isBeside(Side side, const Point3& a, const Point3& b) {
    const auto d = direction(side);
    const double dx = a[0] - b[0], dy = a[1] - b[1];
    const double along = dx * d[0] + dy * d[1];
    const double across = std::abs(dx * d[1] - dy * d[0]);
    return along >= spot::kMinOffset && across <= along &&
           std::hypot(dx, dy) <= spot::kMaxDistance && std::abs(a[2] - b[2]) <= spot::kMaxHeight;
}

bool isInRegion(std::string_view region, const Point3& a, const Extent& s) {
    const auto cells = cellsOf(region);
    return cells && inCell(cells->x, a[0], s.min[0], s.max[0]) &&
           inCell(cells->y, a[1], s.min[1], s.max[1]);
}

Point3 besidePoint(Side side, const Point3& anchor, const std::optional<Point3>& anchorSize,
                   const std::optional<Point3>& objectSize) {
    const auto d = direction(side);
    const std::size_t axis = d[0] != 0 ? 0 : 1;
    double offset = spot::kDefaultOffset;
    if (anchorSize && objectSize) {
        // Clear of both by a gap, and far enough out to count as beside from the centres.
        offset = std::max(spot::kMinOffset + 0.03,
                          (*anchorSize)[axis] / 2 + (*objectSize)[axis] / 2 + 0.04);
    }
    offset = std::min(offset, spot::kMaxDistance - 0.05);
    return {anchor[0] + d[0] * offset, anchor[1] + d[1] * offset, anchor[2]};
}

Point3 regionPoint(std::string_view region, const Extent& s, double margin) {
    const Cells c = cellsOf(region).value_or(Cells{0, 0});
    Point3 p{0, 0, s.max[2]};
    const int cells[2] = {c.x, c.y};
    double lows[2], highs[2];
    for (std::size_t i = 0; i < 2; ++i) {
        const double third = (s.max[i] - s.min[i]) / 3.0;
        double lo = s.min[i], hi = s.max[i];
        if (cells[i] == -1) {
            hi = s.min[i] + third;
        } else if (cells[i] == 0) {
            lo = s.min[i] + third;
            hi = s.max[i] - third;
        } else if (cells[i] == 1) {
            lo = s.max[i] - third;
        }
        lows[i] = hi - lo < 2 * margin ? (lo + hi) / 2 : lo + margin;
        highs[i] = hi - lo < 2 * margin ? (lo + hi) / 2 : hi - margin;
        p[i] = (lo + hi) / 2;
    }
    const double r = std::hypot(p[0], p[1]);
    if (r > spot::kComfortableReach) {
        for (std::size_t i = 0; i < 2; ++i) {
            p[i] = std::clamp(p[i] * spot::kComfortableReach / r, lows[i], highs[i]);
        }
    }
    return p;
}

std::string pointText(const Point3& p) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "%.3f %.3f %.3f", p[0], p[1], p[2]);
    return buffer;
}

std::optional<Point3> nodeSize(const SceneNode& node) {
    if (!node.size) {
        return std::nullopt;
    }
    return Point3{node.size->x, node.size->y, node.size->z};
}

std::optional<Point3> nodeHandle(const SceneNode& node) {
    if (!node.handle) {
        return std::nullopt;
    }
    return Point3{node.handle->x, node.handle->y, node.handle->z};
}

std::optional<Extent> nodeDoor(const SceneNode& node) {
    if (!node.door) {
        return std::nullopt;
    }
    const Corners3& d = *node.door;
    return Extent{{d.min.x, d.min.y, d.min.z}, {d.max.x, d.max.y, d.max.z}};
}

std::optional<Extent> nodeExtent(const SceneNode& node) {
    const auto s = nodeSize(node);
    // Positions beyond a kilometre are no tabletop's.
    if (!s || !node.position || !(std::abs(node.position->x) < 1000) ||
        !(std::abs(node.position->y) < 1000) || !(std::abs(node.position->z) < 1000)) {
        return std::nullopt;
    }
    const Point3 c{node.position->x, node.position->y, node.position->z};
    Extent e;
    for (std::size_t i = 0; i < 3; ++i) {
        e.min[i] = c[i] - (*s)[i] / 2;
        e.max[i] = c[i] + (*s)[i] / 2;
    }
    return e;
}

namespace {

/// The footprints (x, y boxes) of what stands on the surface around a PLACE: every node but the
/// object, the target and what lies below the target's top.
std::vector<Extent> obstaclesOn(const SceneGraph& graph, std::string_view object,
                                std::string_view target, double top) {
    std::vector<Extent> out;
    for (const auto& n : graph.nodes) {
        if (n.id == object || n.id == target) {
            continue;
        }
        const auto e = nodeExtent(n);
        if (e && e->max[2] > top + 0.002) {
            out.push_back(*e);
        }
    }
    return out;
}

bool footprintFree(const Point3& c, const Point3& size, const std::vector<Extent>& obstacles) {
    constexpr double kClearance = 0.01;
    for (const auto& o : obstacles) {
        if (c[0] + size[0] / 2 + kClearance > o.min[0] &&
            c[0] - size[0] / 2 - kClearance < o.max[0] &&
            c[1] + size[1] / 2 + kClearance > o.min[1] &&
            c[1] - size[1] / 2 - kClearance < o.max[1]) {
            return false;
        }
    }
    return true;
}

bool onSurface(const Point3& c, const Point3& size, const Extent& s) {
    constexpr double kOverhang = 0.01;
    return c[0] - size[0] / 2 >= s.min[0] - kOverhang &&
           c[0] + size[0] / 2 <= s.max[0] + kOverhang &&
           c[1] - size[1] / 2 >= s.min[1] - kOverhang && c[1] + size[1] / 2 <= s.max[1] + kOverhang;
}

} // namespace

std::optional<Point3> aimPoint(const PlaceSpot& spot, const SceneGraph& graph,
                               std::string_view object, std::string_view target, std::string* why) {
    auto fail = [&](const std::string& text) -> std::optional<Point3> {
        if (why) {
            *why = text;
        }
        return std::nullopt;
    };
    const SceneNode* t = graph.node(target);
    const auto surface = t ? nodeExtent(*t) : std::nullopt;
    const SceneNode* o = graph.node(object);
    const Point3 size = (o ? nodeSize(*o) : std::nullopt).value_or(Point3{0.08, 0.08, 0.08});
    const double top = surface ? surface->max[2] : (t && t->position ? t->position->z : 0.0);
    const auto obstacles = obstaclesOn(graph, object, target, top);
    const std::string noRoom = "there is no room for " + std::string(object) + " " + spot.text() +
                               " on " + std::string(target);
    if (spot.side) {
        const SceneNode* a = graph.node(spot.anchor);
        if (!a || !a->position) {
            return fail("the scene graph gives no position for " + spot.anchor);
        }
        const Point3 anchor{a->position->x, a->position->y, a->position->z};
        const Point3 preferred = besidePoint(*spot.side, anchor, nodeSize(*a), size);
        // Candidates beside the anchor, nearest the preferred point first: out along the side,
        // and across it within the wedge isBeside allows.
        const auto d = direction(*spot.side);
        std::optional<Point3> best;
        double bestCost = 0;
        for (int i = 6; i <= 37; ++i) { // 6 to 37 cm out
            const double along = i / 100.0;
            for (int k = -(i - 1); k <= i - 1; ++k) {
                const double across = k / 100.0;
                const Point3 c{anchor[0] + d[0] * along - d[1] * across,
                               anchor[1] + d[1] * along + d[0] * across, top};
                if ((surface && !onSurface(c, size, *surface)) ||
                    !footprintFree(c, size, obstacles) ||
                    !isBeside(*spot.side, {c[0], c[1], anchor[2]}, anchor)) {
                    continue;
                }
                const double cost = std::hypot(c[0] - preferred[0], c[1] - preferred[1]);
                if (!best || cost < bestCost) {
                    best = c;
                    bestCost = cost;
                }
            }
        }
        if (!best) {
            return fail(noRoom + (surface
                                      ? ": " + std::string(target) + " ends or others stand there"
                                      : ""));
        }
        return best;
    }
    if (!surface) {
        return fail("the scene graph gives no position and size for " + std::string(target));
    }
    // Free spots of the region, the one nearest the point regionPoint prefers first.
    const double margin = std::max(size[0], size[1]) / 2 + 0.02;
    const Point3 preferred = regionPoint(spot.region, *surface, margin);
    std::optional<Point3> best;
    double bestCost = 0;
    auto wellInside = [&](const Point3& c) { // not at its edge, where millimetres decide
        constexpr double kIn = 0.025;
        for (const double dx : {-kIn, kIn}) {
            for (const double dy : {-kIn, kIn}) {
                if (!isInRegion(spot.region, {c[0] + dx, c[1] + dy, c[2]}, *surface)) {
                    return false;
                }
            }
        }
        return true;
    };
    // 2 cm apart, and never more than 120 x 120 candidates (a surface of a bogus size).
    const double stepX = std::max(0.02, (surface->max[0] - surface->min[0]) / 120);
    const double stepY = std::max(0.02, (surface->max[1] - surface->min[1]) / 120);
    const int nx = static_cast<int>((surface->max[0] - surface->min[0]) / stepX + 1e-9);
    const int ny = static_cast<int>((surface->max[1] - surface->min[1]) / stepY + 1e-9);
    for (int ix = 0; ix <= nx; ++ix) {
        for (int iy = 0; iy <= ny; ++iy) {
            const double x = surface->min[0] + ix * stepX;
            const double y = surface->min[1] + iy * stepY;
            const Point3 c{x, y, surface->max[2]};
            if (!wellInside(c) || !onSurface(c, size, *surface) ||
                !footprintFree(c, size, obstacles)) {
                continue;
            }
            const double cost = std::hypot(x - preferred[0], y - preferred[1]);
            if (!best || cost < bestCost) {
                best = c;
                bestCost = cost;
            }
        }
    }
    if (!best) {
        return fail(noRoom + ": others stand there");
    }
    return best;
}

std::optional<bool> spotHolds(const PlaceSpot& spot, const SceneGraph& graph,
                              std::string_view object, std::string_view target) {
    const SceneNode* o = graph.node(object);
    if (!o || !o->position) {
        return std::nullopt;
    }
    const Point3 p{o->position->x, o->position->y, o->position->z};
    if (spot.side) {
        const SceneNode* a = graph.node(spot.anchor);
        if (!a || !a->position) {
            return std::nullopt;
        }
        return isBeside(*spot.side, p, {a->position->x, a->position->y, a->position->z});
    }
    const SceneNode* t = graph.node(target);
    const auto surface = t ? nodeExtent(*t) : std::nullopt;
    if (!surface) {
        return std::nullopt;
    }
    return isInRegion(spot.region, p, *surface);
}

// --- JSON -------------------------------------------------------------------------------------

void to_json(nlohmann::json& j, const PlaceSpot& s) {
    if (s.side) {
        j = {{"side", std::string(predicateOf(*s.side))}, {"of", s.anchor}};
    } else {
        j = {{"region", canonicalRegion(s.region).empty() ? s.region : canonicalRegion(s.region)}};
    }
}

void from_json(const nlohmann::json& j, PlaceSpot& s) {
    s = detail::readPlaceSpot(detail::JsonReader(j, ""));
}

namespace detail {

PlaceSpot readPlaceSpot(const JsonReader& in) {
    in.expectObject({"side", "of", "region"});
    const bool hasSide = in.has("side"), hasRegion = in.has("region");
    if (hasSide == hasRegion) {
        in.fail("a place spot is {\"side\": \"LeftOf\", \"of\": \"plate\"} or {\"region\": "
                "\"front\"}: give one of side or region");
    }
    if (hasRegion) {
        if (in.has("of")) {
            in.failAt("of", "belongs with side, not region");
        }
        const std::string region = in.requiredString("region");
        if (!isRegionName(region)) {
            in.failAt("region", "\"" + region + "\" is not a region of a surface; use " +
                                    std::string(kRegionNames));
        }
        return PlaceSpot::in(canonicalRegion(region));
    }
    const std::string sideText = in.requiredString("side");
    const auto side = sideFromPredicate(sideText);
    if (!side) {
        in.failAt("side",
                  "\"" + sideText + "\" is not a side; use LeftOf, RightOf, InFrontOf or Behind");
    }
    const std::string anchor = in.requiredString("of");
    if (!isValidObjectId(anchor)) {
        in.failAt("of", "\"" + anchor + "\" is not an object id (one word, such as plate)");
    }
    return PlaceSpot::beside(*side, anchor);
}

} // namespace detail

} // namespace evlm
