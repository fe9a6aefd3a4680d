#include "robot/sim/landing.h"

#include "engine/knowledgebase.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace evlm::sim {

namespace {

/// Whether `id` rests, through supports and containers, on `below` (what falls carries it).
bool carriedBy(const World& w, std::string_view id, std::string_view below) {
    const Object* cur = w.find(id);
    for (int depth = 0; cur && depth < 32; ++depth) {
        const auto k = cur->placement.kind;
        if (k != Placement::Kind::On && k != Placement::Kind::In) {
            return false;
        }
        if (cur->placement.parent == below) {
            return true;
        }
        cur = w.find(cur->placement.parent);
    }
    return false;
}

bool under(const Eigen::AlignedBox3d& b, const Eigen::Vector2d& xy) {
    return xy.x() >= b.min().x() && xy.x() <= b.max().x() && xy.y() >= b.min().y() &&
           xy.y() <= b.max().y();
}

/// A container whose opening faces up and is open now: a basket, a bowl, an open drawer.
bool openFromAbove(const World& w, const Object& c) {
    if (!w.is(c.id, "container")) {
        return false;
    }
    if (c.isOpenable()) {
        return c.open && c.mechanism == Mechanism::Drawer;
    }
    return w.knowledge().isA(c.category, "open_top");
}

std::string at(const char* how, const std::string& parent, const Eigen::Vector3d& p) {
    char buffer[160];
    std::snprintf(buffer, sizeof buffer, "%s %s at (%.2f, %.2f)", how, parent.c_str(), p.x(),
                  p.y());
    return buffer;
}

} // namespace

Landing landingOf(const World& world, std::string_view id, const Eigen::Vector2d& xy,
                  double fromZ) {
    const Object& o = world.get(id);
    std::vector<std::pair<double, const Object*>> below; // top height, object
    for (const Object& c : world.objects()) {
        if (c.id == id || c.placement.kind == Placement::Kind::Held || carriedBy(world, c.id, id)) {
            continue;
        }
        const Eigen::AlignedBox3d b = world.box(c.id);
        if (under(b, xy) && b.max().z() <= fromZ + 0.02) {
            below.emplace_back(b.max().z(), &c);
        }
    }
    std::stable_sort(below.begin(), below.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    // How far from where it struck an object may come to rest: it rolls or slides off what it
    // hit onto the free place nearest, a container's walls keep it nearer.
    const double size = o.size.maxCoeff();
    for (const auto& [top, c] : below) {
        if (openFromAbove(world, *c)) {
            const Eigen::AlignedBox3d inside = world.interior(c->id);
            if (!under(inside, xy)) {
                continue; // it struck the rim and falls on beside it
            }
            const Eigen::Vector2d prefer = xy - inside.center().head<2>();
            const auto spot = world.freeSpot(id, Placement::Kind::In, c->id, prefer, false, false);
            if (spot && (*spot - prefer).norm() < 0.6 * size + 0.03) {
                const Eigen::Vector3d p(inside.center().x() + spot->x(),
                                        inside.center().y() + spot->y(), inside.min().z());
                return {{Placement::Kind::In, c->id, *spot, {0, 0, 0}}, false, at("in", c->id, p)};
            }
            continue; // full: it rests on what is inside, or bounces out
        }
        if (c->shape == Shape::Sphere && !world.is(c->id, "surface")) {
            continue; // a ball has no top: it rolls off
        }
        const Eigen::AlignedBox3d b = world.box(c->id);
        const Eigen::Vector2d prefer = xy - b.center().head<2>();
        const auto spot = world.freeSpot(id, Placement::Kind::On, c->id, prefer, false, false);
        // A surface, or a sheet lying flat on one (a handover zone, a towel spread out), takes
        // what slides along it; a top stops what overhangs it by half its size.
        const bool flat = world.is(c->id, "surface") || c->size.z() < 0.01;
        const double reach = flat ? 0.15 : 0.5 * size + 0.02;
        if (spot && (*spot - prefer).norm() < reach) {
            const Eigen::Vector3d p(b.center().x() + spot->x(), b.center().y() + spot->y(),
                                    b.max().z());
            return {{Placement::Kind::On, c->id, *spot, {0, 0, 0}}, false, at("on", c->id, p)};
        }
    }
    // Over a surface crowded where it struck: it slides on to the free place nearest there.
    for (auto it = below.rbegin(); it != below.rend(); ++it) {
        const Object& c = *it->second;
        if (!world.is(c.id, "surface")) {
            continue;
        }
        const Eigen::AlignedBox3d b = world.box(c.id);
        const Eigen::Vector2d prefer = xy - b.center().head<2>();
        if (const auto spot = world.freeSpot(id, Placement::Kind::On, c.id, prefer, false, false)) {
            const Eigen::Vector3d p(b.center().x() + spot->x(), b.center().y() + spot->y(),
                                    b.max().z());
            return {{Placement::Kind::On, c.id, *spot, {0, 0, 0}}, false, at("on", c.id, p)};
        }
    }
    Landing floor;
    floor.placement.kind = Placement::Kind::Fixed;
    floor.placement.position = Eigen::Vector3d(xy.x(), xy.y(), kFloorZ);
    floor.onFloor = true;
    floor.where = "on the floor, off the table";
    return floor;
}

Landing drop(World& world, std::string_view id, const Eigen::Vector2d& xy, double fromZ,
             const Eigen::Vector2d& way) {
    Landing l = landingOf(world, id, xy, fromZ);
    if (l.onFloor) {
        world.putDown(id, Placement::Kind::Fixed, "", {0, 0});
        world.find(id)->placement.position = l.placement.position;
        return l;
    }
    world.putDown(id, l.placement.kind, l.placement.parent, l.placement.offset);
    const Object& o = world.get(id);
    const double fell = fromZ - world.box(id).min().z();
    if (fell > std::max(kFallTopples, o.size.z() / 3) && topples(world, o)) {
        const Eigen::Vector2d falls = way.norm() > 1e-6 ? way : xy;
        if (!knockedOver(world, id, falls).empty()) {
            const Placement& p = world.get(id).placement;
            l.placement = p;
            const Eigen::Vector3d c = world.box(id).center();
            l.where = at(p.kind == Placement::Kind::In ? "in" : "on", p.parent, c) +
                      ", fallen over on its side";
        }
    }
    return l;
}

bool onFloor(const World& world, std::string_view id) {
    const Object* o = world.find(id);
    return o && o->placement.kind == Placement::Kind::Fixed && !o->isOpenable() &&
           o->placement.position.z() < kFloorZ / 2;
}

} // namespace evlm::sim

namespace evlm::sim {

std::optional<std::string> neighbourOf(const World& world, std::string_view id, double reach) {
    const Eigen::AlignedBox3d mine = world.box(id);
    std::optional<std::string> best;
    double bestDistance = reach;
    for (const Object& n : world.objects()) {
        if (n.id == id || n.placement.kind == Placement::Kind::Held ||
            !world.is(n.id, "graspable") || world.coverOn(n.id) ||
            world.closedContainerAround(n.id) || onFloor(world, n.id) ||
            !world.childrenOf(n.id).empty()) {
            continue; // what carries something has that between the fingers, not itself
        }
        const Eigen::AlignedBox3d b = world.box(n.id);
        // The fingers come down to the object's top: a neighbour whose top is near that height
        // and beside it can end up between them; one under or on it cannot.
        if (std::abs(b.max().z() - mine.max().z()) > 0.05 || b.contains(mine) || mine.contains(b) ||
            carriedBy(world, n.id, id) || carriedBy(world, id, n.id)) {
            continue;
        }
        const double d = b.exteriorDistance(mine);
        if (d <= bestDistance) {
            bestDistance = d;
            best = n.id;
        }
    }
    return best;
}

std::string letGoOff(World& world, std::string_view id, Placement::Kind kind,
                     std::string_view target, const Eigen::Vector2d& spot,
                     const Eigen::Vector2d& offset) {
    const Eigen::Vector2d at = spot + offset;
    char cm[32];
    std::snprintf(cm, sizeof cm, "%.0f cm", offset.norm() * 100);
    const std::string name(id);
    if (kind == Placement::Kind::In) {
        // The walls keep it in: it comes to rest at the free place nearest, inside.
        const auto rest = world.freeSpot(id, kind, target, at, false, false);
        world.putDown(id, kind, target, rest ? *rest : spot);
        return name + " was let go " + cm + " off its spot and rests in " + std::string(target);
    }
    // On a support: what overhangs its edge falls off it onto what lies below.
    const Eigen::AlignedBox3d top = world.box(target);
    const Landing landing = drop(world, id, top.center().head<2>() + at, top.max().z(), offset);
    return name + " was let go " + cm + " off its spot and landed " + landing.where;
}

bool topples(const World& world, const Object& o) {
    return !o.lying() && !o.isOpenable() && world.knowledge().isA(o.category, "stands") &&
           o.size.z() > kTopplesAbove * o.size.head<2>().minCoeff();
}

std::string knockedOver(World& world, std::string_view id, const Eigen::Vector2d& way) {
    Object* o = world.find(id);
    const bool in = o && o->placement.kind == Placement::Kind::In;
    if (!o || !topples(world, *o) || way.norm() < 1e-6 ||
        (!in && o->placement.kind != Placement::Kind::On)) {
        return {};
    }
    const Eigen::AlignedBox3d was = world.box(o->id);
    const Eigen::Vector2d dir = way.normalized();
    // About its bottom edge: its middle comes to lie half its height, less half its base, out.
    const Eigen::Vector2d to =
        was.center().head<2>() + dir * (o->size.z() - o->size.head<2>().minCoeff()) / 2;
    const Pose pose = o->pose;
    const double yaw = o->yaw;
    o->pose = Pose::Lying;
    o->yaw = std::atan2(dir.y(), dir.x());
    if (in) {
        const std::string parent = o->placement.parent;
        const Eigen::Vector2d prefer = to - world.interior(parent).center().head<2>();
        const auto spot = world.freeSpot(o->id, Placement::Kind::In, parent, prefer, false, false);
        if (!spot) { // no room to lie: it leans on the wall, standing
            o->pose = pose;
            o->yaw = yaw;
            return {};
        }
        world.putDown(o->id, Placement::Kind::In, parent, *spot);
        return " and knocked it over: it lies in " + parent;
    }
    const std::string name = o->id;
    return " and knocked it over: it lies " + drop(world, name, to, was.min().z()).where;
}

std::optional<std::string> topplingNeighbourOf(const World& world, std::string_view id,
                                               double reach) {
    const Eigen::AlignedBox3d mine = world.box(id);
    std::optional<std::string> best;
    double bestDistance = reach;
    for (const Object& n : world.objects()) {
        if (n.id == id || n.placement.kind == Placement::Kind::Held || !topples(world, n) ||
            world.coverOn(n.id) || world.closedContainerAround(n.id) ||
            carriedBy(world, n.id, id)) {
            continue;
        }
        const Eigen::AlignedBox3d b = world.box(n.id);
        const Eigen::AlignedBox2d flat(b.min().head<2>(), b.max().head<2>());
        const Eigen::AlignedBox2d own(mine.min().head<2>(), mine.max().head<2>());
        const double d = flat.exteriorDistance(own);
        if (d <= bestDistance) {
            bestDistance = d;
            best = n.id;
        }
    }
    return best;
}

std::string pushedBy(World& world, std::string_view id, const Eigen::Vector2d& way) {
    const Object* o = world.find(id);
    if (!o || !world.is(o->id, "graspable") || o->isOpenable() ||
        o->placement.kind == Placement::Kind::Fixed || o->placement.kind == Placement::Kind::Held ||
        way.norm() < 1e-6) {
        return {};
    }
    // A bottle struck falls over; what stands squat slides.
    if (std::string over = knockedOver(world, id, way); !over.empty()) {
        return over;
    }
    const Eigen::Vector2d by = way.normalized() * kPushedBy;
    if (o->placement.kind == Placement::Kind::In) {
        // A container's walls keep it in: at the free place nearest where it was pushed to.
        const std::string parent = o->placement.parent;
        const auto spot = world.freeSpot(o->id, Placement::Kind::In, parent,
                                         o->placement.offset + by, false, false);
        if (!spot) {
            return "; it did not move";
        }
        world.putDown(o->id, Placement::Kind::In, parent, *spot);
        return " and pushed it along inside " + parent;
    }
    const Eigen::AlignedBox3d b = world.box(o->id);
    return " and pushed it: it came to rest " +
           drop(world, o->id, b.center().head<2>() + by, b.min().z()).where;
}

} // namespace evlm::sim
