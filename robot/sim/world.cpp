#include "robot/sim/world.h"

#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "engine/offline/surfacecolour.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace evlm::sim {

namespace {

constexpr double kEpsilon = 1e-3; // boxes that only touch (a cup on a table) do not overlap
constexpr double kDrapeMargin = 0.012;

bool overlaps(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
    for (int i = 0; i < 3; ++i) {
        if (a.min()[i] + kEpsilon >= b.max()[i] || b.min()[i] + kEpsilon >= a.max()[i]) {
            return false;
        }
    }
    return true;
}

std::string metres(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.3f m", v);
    return buffer;
}

} // namespace

std::string_view nameOf(Shape shape) {
    switch (shape) {
    case Shape::Box:
        return "box";
    case Shape::Cylinder:
        return "cylinder";
    case Shape::Sphere:
        return "sphere";
    }
    return "box";
}

std::string_view nameOf(Pose pose) {
    return pose == Pose::Lying ? "lying" : "upright";
}

std::string_view nameOf(Mechanism mechanism) {
    switch (mechanism) {
    case Mechanism::None:
        return "none";
    case Mechanism::Drawer:
        return "drawer";
    case Mechanism::DoorHingeLeft:
        return "door_hinge_left";
    case Mechanism::DoorHingeRight:
        return "door_hinge_right";
    }
    return "none";
}

World::World(const KnowledgeBase& kb)
    : m_kb(&kb) {}

void World::add(Object object) {
    if (object.placement.kind == Placement::Kind::Held) {
        m_held = object.id;
    }
    object.openFraction = object.open ? 1.0 : 0.0;
    m_objects.push_back(std::move(object));
}

const Object* World::find(std::string_view id) const {
    auto it = std::find_if(m_objects.begin(), m_objects.end(),
                           [&](const Object& o) { return o.id == id; });
    return it == m_objects.end() ? nullptr : &*it;
}

Object* World::find(std::string_view id) {
    auto it = std::find_if(m_objects.begin(), m_objects.end(),
                           [&](const Object& o) { return o.id == id; });
    return it == m_objects.end() ? nullptr : &*it;
}

const Object& World::get(std::string_view id) const {
    if (const Object* o = find(id)) {
        return *o;
    }
    throw std::out_of_range("the world has no object \"" + std::string(id) + "\"");
}

bool World::is(std::string_view id, std::string_view kind) const {
    const Object* o = find(id);
    return o && m_kb->isA(o->category, kind);
}

Eigen::Matrix3d Object::rotation() const {
    Eigen::Matrix3d lay = Eigen::Matrix3d::Identity();
    if (lying()) {
        // Its own z along the table's x; the smaller of its own x and y up.
        if (size.x() <= size.y()) {
            lay.col(0) = Eigen::Vector3d(0, 0, -1);
            lay.col(1) = Eigen::Vector3d(0, 1, 0);
        } else {
            lay.col(0) = Eigen::Vector3d(0, 1, 0);
            lay.col(1) = Eigen::Vector3d(0, 0, 1);
        }
        lay.col(2) = Eigen::Vector3d(1, 0, 0);
    }
    if (yaw == 0.0) {
        return lay;
    }
    return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * lay;
}

Eigen::Vector3d Object::extents() const {
    // Upright, a cylinder or a sphere turned about its axis fills what it did.
    if (!lying() && (yaw == 0.0 || shape != Shape::Box)) {
        return size;
    }
    return rotation().cwiseAbs() * size;
}

Eigen::AlignedBox3d World::boxAt(const Object& o, const Eigen::Vector3d& c) const {
    const Eigen::Vector3d e = o.extents();
    const Eigen::Vector3d half(e.x() / 2, e.y() / 2, 0);
    return {c - half, c + half + Eigen::Vector3d(0, 0, e.z())};
}

Eigen::Vector3d World::bottomCentre(const Object& o, int depth) const {
    if (depth > 32) {
        throw std::logic_error("placement chain of \"" + o.id + "\" loops");
    }
    const Placement& p = o.placement;
    switch (p.kind) {
    case Placement::Kind::Fixed: {
        Eigen::Vector3d c = p.position;
        if (o.mechanism == Mechanism::Drawer) {
            c.x() -= o.travel * o.openFraction;
        }
        return c;
    }
    case Placement::Kind::Held: // the offset: where the fingers hold it, off its centre
        return m_tcp + Eigen::Vector3d(p.offset.x(), p.offset.y(), -o.extents().z() / 2);
    case Placement::Kind::On: {
        const Object& parent = get(p.parent);
        const Eigen::AlignedBox3d base = boxAt(parent, bottomCentre(parent, depth + 1));
        const Eigen::Vector3d centre = base.center();
        return {centre.x() + p.offset.x(), centre.y() + p.offset.y(), base.max().z()};
    }
    case Placement::Kind::In: {
        const Eigen::AlignedBox3d inside = interior(p.parent); // contents stand on its floor
        const Eigen::Vector3d centre = inside.center();
        return {centre.x() + p.offset.x(), centre.y() + p.offset.y(), inside.min().z()};
    }
    }
    return p.position;
}

Eigen::AlignedBox3d World::box(std::string_view id) const {
    const Object& o = get(id);
    // A cover resting on something that is not a surface drapes over it and hides it.
    if (o.placement.kind == Placement::Kind::On && m_kb->isA(o.category, "cover") &&
        !is(o.placement.parent, "surface")) {
        const Eigen::AlignedBox3d under = box(o.placement.parent);
        const Eigen::Vector3d margin(kDrapeMargin, kDrapeMargin, 0);
        Eigen::AlignedBox3d draped(under.min() - margin, under.max() + margin);
        draped.max().z() += o.size.z();
        return draped;
    }
    return boxAt(o, bottomCentre(o, 0));
}

Eigen::AlignedBox3d World::closedBox(const Object& o) const {
    Object closed = o;
    closed.openFraction = 0.0;
    return boxAt(closed, bottomCentre(closed, 0));
}

bool World::limitsHeight(std::string_view id) const {
    const Object& o = get(id);
    return o.isOpenable() || !m_kb->isA(o.category, "open_top");
}

Eigen::AlignedBox3d World::interior(std::string_view id) const {
    const Object& o = get(id);
    const Eigen::AlignedBox3d outer = box(id);
    const double w = o.wall;
    Eigen::AlignedBox3d inside(outer.min() + Eigen::Vector3d(w, w, w),
                               outer.max() - Eigen::Vector3d(w, w, w));
    if (m_kb->isA(o.category, "open_top") || o.mechanism == Mechanism::Drawer) {
        inside.max().z() = outer.max().z(); // a tray or a carton has no lid
    }
    return inside;
}

std::optional<World::Handle> World::handle(std::string_view id) const {
    const Object& o = get(id);
    const Eigen::AlignedBox3d b = box(id);
    Handle h;
    if (o.mechanism == Mechanism::Drawer) {
        h.size = {kHandleDepth, std::min(0.12, 0.5 * b.sizes().y()),
                  std::min(0.02, 0.3 * b.sizes().z())};
        h.centre = {b.min().x() - kHandleDepth / 2, b.center().y(), b.center().z()};
        return h;
    }
    if (o.mechanism != Mechanism::DoorHingeLeft && o.mechanism != Mechanism::DoorHingeRight) {
        return std::nullopt;
    }
    // As the renderer turns the door: about the hinge on its left (+y) or right (-y) edge.
    const bool left = o.mechanism == Mechanism::DoorHingeLeft;
    const Eigen::AlignedBox3d shut = closedBox(o);
    const double width = shut.sizes().y();
    const Eigen::Vector3d hinge(shut.min().x(), left ? shut.max().y() : shut.min().y(),
                                shut.center().z());
    h.rotation =
        Eigen::AngleAxisd((left ? -1.0 : 1.0) * o.openFraction * M_PI / 2, Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    const Eigen::Vector3d local(-o.wall - kHandleDepth / 2, (left ? -1.0 : 1.0) * (width - 0.04),
                                0.0);
    h.centre = hinge + h.rotation * local;
    h.size = {kHandleDepth, 0.02, std::min(0.12, 0.4 * shut.sizes().z())};
    return h;
}

Eigen::AlignedBox3d World::sweptRegion(std::string_view id) const {
    const Object& o = get(id);
    const Eigen::AlignedBox3d shut = closedBox(o);
    Eigen::AlignedBox3d region = shut;
    switch (o.mechanism) {
    case Mechanism::None:
        return {};
    case Mechanism::Drawer:
        region.max().x() = shut.min().x();
        region.min().x() = shut.min().x() - o.travel;
        return region;
    case Mechanism::DoorHingeLeft:
    case Mechanism::DoorHingeRight:
        // The door's width swings out in front of the body: a quarter circle, taken as its box.
        region.max().x() = shut.min().x();
        region.min().x() = shut.min().x() - shut.sizes().y();
        return region;
    }
    return {};
}

std::vector<std::string> World::childrenOf(std::string_view id) const {
    std::vector<std::string> out;
    for (const auto& o : m_objects) {
        if ((o.placement.kind == Placement::Kind::On || o.placement.kind == Placement::Kind::In) &&
            o.placement.parent == id) {
            out.push_back(o.id);
        }
    }
    return out;
}

std::optional<std::string> World::closedContainerAround(std::string_view id) const {
    const Object* cur = find(id);
    for (int depth = 0; cur && depth < 32; ++depth) {
        const Placement& p = cur->placement;
        if (p.kind != Placement::Kind::On && p.kind != Placement::Kind::In) {
            return std::nullopt;
        }
        const Object* parent = find(p.parent);
        if (p.kind == Placement::Kind::In && parent && parent->isOpenable() && !parent->open) {
            return parent->id;
        }
        cur = parent;
    }
    return std::nullopt;
}

std::optional<std::string> World::coverOn(std::string_view id) const {
    for (const auto& child : childrenOf(id)) {
        const Object& c = get(child);
        if (c.placement.kind == Placement::Kind::On && m_kb->isA(c.category, "cover") &&
            !is(id, "surface")) {
            return child;
        }
    }
    return std::nullopt;
}

void World::pickUp(std::string_view id) {
    Object* o = find(id);
    if (!o) {
        throw std::out_of_range("the world has no object \"" + std::string(id) + "\"");
    }
    o->placement = Placement{Placement::Kind::Held, {}, {0, 0}, {0, 0, 0}};
    m_held = o->id;
}

void World::putDown(std::string_view id, Placement::Kind kind, std::string_view parent,
                    const Eigen::Vector2d& offset) {
    Object* o = find(id);
    if (!o) {
        throw std::out_of_range("the world has no object \"" + std::string(id) + "\"");
    }
    o->placement = Placement{kind, std::string(parent), offset, {0, 0, 0}};
    if (m_held == id) {
        m_held.clear();
    }
}

void World::setOpen(std::string_view id, bool open) {
    Object* o = find(id);
    if (!o) {
        throw std::out_of_range("the world has no object \"" + std::string(id) + "\"");
    }
    o->open = open;
    o->openFraction = open ? 1.0 : 0.0;
}

void World::setOpenFraction(std::string_view id, double fraction) {
    Object* o = find(id);
    if (!o) {
        throw std::out_of_range("the world has no object \"" + std::string(id) + "\"");
    }
    o->openFraction = std::clamp(fraction, 0.0, 1.0);
    o->open = o->openFraction > 1.0 - kEpsilon;
}

namespace {

/// True when `id` is `ancestor` or rests, through supports, containers or as a part, on it.
bool restsOn(const World& w, std::string_view id, std::string_view ancestor) {
    const Object* cur = w.find(id);
    for (int depth = 0; cur && depth < 32; ++depth) {
        if (cur->id == ancestor) {
            return true;
        }
        if (!cur->partOf.empty() && cur->partOf == ancestor) {
            return true;
        }
        const auto k = cur->placement.kind;
        if (k != Placement::Kind::On && k != Placement::Kind::In) {
            if (!cur->partOf.empty()) {
                cur = w.find(cur->partOf);
                continue;
            }
            return false;
        }
        cur = w.find(cur->placement.parent);
    }
    return false;
}

bool related(const World& w, std::string_view a, std::string_view b) {
    return restsOn(w, a, b) || restsOn(w, b, a);
}

} // namespace

namespace {

/// The spots of a grid over [-halfX, halfX] x [-halfY, halfY], nearest `aim` first (equally
/// near ones in the grid's order). A heap: the first few spots usually fit, so most of the
/// grid (a table has ten thousand) is never put in order.
class NearestFirst {
public:
    NearestFirst(double halfX, double halfY, double step, const Eigen::Vector2d& aim) {
        int index = 0;
        for (double u = -halfX; u <= halfX + 1e-9; u += step) {
            for (double v = -halfY; v <= halfY + 1e-9; v += step) {
                m_heap.push_back({(Eigen::Vector2d(u, v) - aim).squaredNorm(), index++, u, v});
            }
        }
        std::make_heap(m_heap.begin(), m_heap.end(), later);
    }

    std::optional<Eigen::Vector2d> next() {
        if (m_heap.empty()) {
            return std::nullopt;
        }
        std::pop_heap(m_heap.begin(), m_heap.end(), later);
        const Spot s = m_heap.back();
        m_heap.pop_back();
        return Eigen::Vector2d(s.u, s.v);
    }

private:
    struct Spot {
        double distance;
        int index;
        double u, v;
    };
    static bool later(const Spot& a, const Spot& b) {
        return a.distance != b.distance ? a.distance > b.distance : a.index > b.index;
    }
    std::vector<Spot> m_heap;
};

bool inAny(const Eigen::AlignedBox3d& candidate, const std::vector<Eigen::AlignedBox3d>& regions) {
    return std::any_of(regions.begin(), regions.end(),
                       [&](const auto& region) { return overlaps(candidate, region); });
}

} // namespace

std::vector<Eigen::AlignedBox3d> World::boxesBeside(std::string_view id,
                                                    std::string_view parent) const {
    std::vector<Eigen::AlignedBox3d> out;
    for (const auto& o : m_objects) {
        if (o.id == id || restsOn(*this, o.id, id) || restsOn(*this, parent, o.id) ||
            o.placement.kind == Placement::Kind::Held) {
            continue;
        }
        out.push_back(box(o.id));
    }
    return out;
}

std::vector<Eigen::AlignedBox3d> World::sweepsBeside(std::string_view parent) const {
    std::vector<Eigen::AlignedBox3d> out;
    for (const auto& other : m_objects) {
        if (other.isOpenable() && other.id != parent) {
            // With a margin, so perception, which cannot know the exact sweep, agrees it is clear.
            Eigen::AlignedBox3d region = sweptRegion(other.id);
            region.min() -= Eigen::Vector3d(0.06, 0.03, 0.0);
            region.max() += Eigen::Vector3d(0.0, 0.03, 0.0);
            out.push_back(region);
        }
    }
    return out;
}

std::vector<Eigen::AlignedBox3d> World::lanesOn(std::string_view id, std::string_view parent,
                                                double bottom) const {
    std::vector<Eigen::AlignedBox3d> lanes;
    for (const auto& other : m_objects) {
        if (other.id == id || other.id == parent || restsOn(*this, parent, other.id) ||
            other.placement.kind == Placement::Kind::Held ||
            other.placement.kind == Placement::Kind::In) {
            continue;
        }
        const Eigen::AlignedBox3d b = box(other.id);
        if (b.max().z() < bottom - kEpsilon) {
            continue; // below the surface: not on it
        }
        constexpr double kLane = 0.14;
        Eigen::AlignedBox3d front = b;
        front.max().x() = b.min().x();
        front.min().x() = b.min().x() - kLane;
        Eigen::AlignedBox3d behind = b;
        behind.min().x() = b.max().x();
        behind.max().x() = b.max().x() + kLane;
        for (auto* lane : {&front, &behind}) {
            lane->min().y() -= 0.01;
            lane->max().y() += 0.01;
            lanes.push_back(*lane);
        }
    }
    return lanes;
}

std::optional<Eigen::Vector2d> World::freeSpot(std::string_view id, Placement::Kind kind,
                                               std::string_view parent,
                                               const Eigen::Vector2d& prefer, bool avoidLanes,
                                               bool keepSweepsClear) const {
    const Object& o = get(id);
    Eigen::AlignedBox3d region;
    if (kind == Placement::Kind::In) {
        region = interior(parent);
        if (limitsHeight(parent) && o.extents().z() > region.sizes().z() + kEpsilon) {
            return std::nullopt;
        }
    } else {
        region = box(parent);
        region.min().z() = region.max().z();
    }
    const Eigen::Vector3d centre = region.center();
    const Eigen::Vector3d extent = o.extents();
    const double halfX = (region.sizes().x() - extent.x()) / 2;
    const double halfY = (region.sizes().y() - extent.y()) / 2;
    if (halfX < -kEpsilon || halfY < -kEpsilon) {
        return std::nullopt;
    }
    // Put into a container with no spot asked for: packed against its left side, as a hand
    // would, so that the room left is one piece (a banana still fits beside an apple; in the
    // middle the apple would leave two strips too narrow for it). Midway from front to back:
    // a carton's front wall hides its front, a dresser's top the back of a drawer. Not behind
    // a door: the door swung open stands at one side, and the arm reaching there would hit it.
    Eigen::Vector2d aim = prefer;
    if (kind == Placement::Kind::In && prefer.isZero() && avoidLanes && !is(parent, "hinged")) {
        aim = Eigen::Vector2d(0.0, std::max(halfY, 0.0));
    }
    const double bottom = kind == Placement::Kind::In ? region.min().z() : region.max().z();
    const std::vector<Eigen::AlignedBox3d> taken = boxesBeside(id, parent);
    // Keep clear of where drawers and doors swing, or the next OPEN would be blocked.
    const std::vector<Eigen::AlignedBox3d> keepClear =
        keepSweepsClear ? sweepsBeside(parent) : std::vector<Eigen::AlignedBox3d>{};
    // Better still, not in front of or behind another object (within the reach perception
    // calls "in front of"): a blocker moved off a target and put down before it again, or a
    // cup set down before the bowl the next step fetches, would undo a step or block the next.
    const std::vector<Eigen::AlignedBox3d> lanes = kind == Placement::Kind::On && avoidLanes
                                                       ? lanesOn(id, parent, bottom)
                                                       : std::vector<Eigen::AlignedBox3d>{};
    NearestFirst spots(std::max(halfX, 0.0), std::max(halfY, 0.0), 0.01, aim);
    std::optional<Eigen::Vector2d> inALane; // the nearest free spot, should none avoid the lanes
    while (const std::optional<Eigen::Vector2d> c = spots.next()) {
        const Eigen::Vector3d bc(centre.x() + c->x(), centre.y() + c->y(), bottom);
        const Eigen::AlignedBox3d candidate = boxAt(o, bc);
        if (inAny(candidate, taken) || inAny(candidate, keepClear)) {
            continue;
        }
        if (!inAny(candidate, lanes)) {
            return c;
        }
        if (!inALane) {
            inALane = c;
        }
    }
    return inALane;
}

std::vector<std::string> World::problems() const {
    std::vector<std::string> out;
    for (const auto& o : m_objects) {
        try {
            (void)bottomCentre(o, 0);
        } catch (const std::exception& e) {
            out.push_back(e.what());
            return out;
        }
        const Placement& p = o.placement;
        if (p.kind != Placement::Kind::On && p.kind != Placement::Kind::In) {
            continue;
        }
        if (p.kind == Placement::Kind::On && m_kb->isA(o.category, "cover") &&
            !is(p.parent, "surface")) {
            continue; // a draped towel takes the shape of what it covers
        }
        const Eigen::AlignedBox3d b = box(o.id);
        Eigen::AlignedBox3d region =
            p.kind == Placement::Kind::In ? interior(p.parent) : box(p.parent);
        const char* relation = p.kind == Placement::Kind::In ? "in" : "on";
        if (b.min().x() < region.min().x() - kEpsilon ||
            b.max().x() > region.max().x() + kEpsilon ||
            b.min().y() < region.min().y() - kEpsilon ||
            b.max().y() > region.max().y() + kEpsilon) {
            out.push_back(o.id + " does not fit " + relation + " " + p.parent + ": its footprint " +
                          metres(b.sizes().x()) + " x " + metres(b.sizes().y()) + " at offset [" +
                          metres(p.offset.x()) + ", " + metres(p.offset.y()) +
                          "] reaches past the edge");
        }
        if (p.kind == Placement::Kind::In && limitsHeight(p.parent) &&
            b.max().z() > region.max().z() + kEpsilon) {
            out.push_back(o.id + " does not fit in " + p.parent + ": it is " +
                          metres(b.sizes().z()) + " tall " + (o.lying() ? "lying" : "upright") +
                          " and the inside is " + metres(region.sizes().z()) + " high");
        }
    }
    for (std::size_t i = 0; i < m_objects.size(); ++i) {
        for (std::size_t k = i + 1; k < m_objects.size(); ++k) {
            const auto& a = m_objects[i];
            const auto& b = m_objects[k];
            if (related(*this, a.id, b.id) || a.placement.kind == Placement::Kind::Held ||
                b.placement.kind == Placement::Kind::Held) {
                continue;
            }
            if (overlaps(box(a.id), box(b.id))) {
                out.push_back(a.id + " and " + b.id +
                              " are in the same place; move one of them (change its offset or "
                              "position)");
            }
        }
    }
    return out;
}

std::vector<std::string> World::objectIds() const {
    std::vector<std::string> out;
    for (const auto& o : m_objects) {
        out.push_back(o.id);
    }
    return out;
}

std::string World::categoryOf(std::string_view id) const {
    const Object* o = find(id);
    return o ? o->category : std::string();
}

bool World::isIn(std::string_view object, std::string_view container) const {
    const Object* cur = find(object);
    for (int depth = 0; cur && depth < 32; ++depth) {
        const Placement& p = cur->placement;
        if (!cur->partOf.empty() && cur->partOf == container && depth > 0) {
            return true;
        }
        if (p.kind == Placement::Kind::In && p.parent == container) {
            return true;
        }
        if (p.kind != Placement::Kind::On && p.kind != Placement::Kind::In) {
            return false;
        }
        cur = find(p.parent);
    }
    return false;
}

bool World::isOn(std::string_view object, std::string_view support) const {
    const Object* o = find(object);
    return o && o->placement.kind == Placement::Kind::On && o->placement.parent == support;
}

bool World::isOpen(std::string_view object) const {
    const Object* o = find(object);
    return o && o->isOpenable() && o->open;
}

bool World::isClosed(std::string_view object) const {
    const Object* o = find(object);
    return o && o->isOpenable() && !o->open && o->openFraction < kEpsilon;
}

bool World::isHeld(std::string_view object) const {
    return !m_held.empty() && m_held == object;
}

std::vector<std::string> World::colorsOf(std::string_view object) const {
    const Object* o = find(object);
    if (!o) {
        return {};
    }
    std::vector<std::string> out;
    if (!o->color.empty()) {
        out.push_back(o->color);
    }
    out.push_back(colorName(o->rgb.x() * 255.0, o->rgb.y() * 255.0, o->rgb.z() * 255.0));
    return out;
}

std::optional<std::array<double, 3>> World::positionOf(std::string_view object) const {
    if (!find(object)) {
        return std::nullopt;
    }
    const Eigen::Vector3d c = box(object).center();
    return std::array<double, 3>{c.x(), c.y(), c.z()};
}

std::optional<Extent> World::extentOf(std::string_view object) const {
    if (!find(object)) {
        return std::nullopt;
    }
    const Eigen::AlignedBox3d b = box(object);
    return Extent{{b.min().x(), b.min().y(), b.min().z()}, {b.max().x(), b.max().y(), b.max().z()}};
}

bool World::belongsTo(std::string_view part, std::string_view whole) const {
    const Object* o = find(part);
    if (!o || part == whole) {
        return false;
    }
    if (o->partOf == whole) {
        return true;
    }
    return isIn(part, whole) || restsOn(*this, part, whole);
}

} // namespace evlm::sim
