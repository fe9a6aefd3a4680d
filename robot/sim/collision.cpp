#include "robot/sim/collision.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace evlm::sim {

namespace {

/// Boxes shrink by this much on every side before a contact counts: boxes touch their supports
/// and neighbours, and depth noise is a few millimetres.
constexpr double kContactSlack = 0.01;
/// How far from an object's box the TCP may be and still be at it (a handle stands 2.5 cm out
/// of a drawer's front; the fingers close around what they take).
constexpr double kAtObject = 0.04;
constexpr double kPanelThickness = 0.02;

/// A link of the arm between two of ArmModel::linkPoses' frames, as a capsule. A hand link
/// (the wrists and the gripper) may touch what the step is about: the object, what it rests on
/// or in, the drawer it pulls. The forearm too may reach into the container the step takes
/// from or puts into (deep in a cabinet, through its open front).
struct Link {
    const char* name;
    int from;
    int to;
    double radius;
    bool hand;
};
// The UR5's links between its joint frames, and the 2F-85's body from the flange to its palm,
// 4 cm above the TCP (its fingers close around the object, whose own box is checked).
constexpr Link kLinks[] = {
    {"shoulder", 0, 1, 0.06, false}, {"upper arm", 1, 2, 0.055, false},
    {"forearm", 2, 3, 0.045, false}, {"wrist", 3, 4, 0.04, true},
    {"wrist", 4, 5, 0.04, true},     {"wrist", 5, 6, 0.04, true},
    {"gripper", 6, 7, 0.03, true},
};
constexpr double kPalmAboveTcp = 0.04;

bool touches(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
             double radius) {
    const double length = (b - a).norm();
    const int samples = std::max(2, static_cast<int>(std::ceil(length / 0.02)) + 1);
    for (int i = 0; i < samples; ++i) {
        const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / (samples - 1));
        if (box.exteriorDistance(p) < radius) {
            return true;
        }
    }
    return false;
}

/// `b` shrunk by the slack on every side; along an axis thinner than twice the slack, the
/// plane through its middle (a table seen as a thin slab stays a table, not a point).
Eigen::AlignedBox3d shrunk(const Eigen::AlignedBox3d& b) {
    Eigen::Vector3d lo = b.min(), hi = b.max();
    for (int i = 0; i < 3; ++i) {
        if (hi[i] - lo[i] > 2 * kContactSlack) {
            lo[i] += kContactSlack;
            hi[i] -= kContactSlack;
        } else {
            lo[i] = hi[i] = (lo[i] + hi[i]) / 2;
        }
    }
    return Eigen::AlignedBox3d(lo, hi);
}

/// What `id` rests on or in, and that one's own part-of whole.
void addParentChain(const World& w, const std::string& id, std::set<std::string>& out) {
    const Object* o = w.find(id);
    if (!o) {
        return;
    }
    if (o->placement.kind == Placement::Kind::On || o->placement.kind == Placement::Kind::In) {
        out.insert(o->placement.parent);
        if (const Object* p = w.find(o->placement.parent); p && !p->partOf.empty()) {
            out.insert(p->partOf);
        }
    }
    if (!o->partOf.empty()) {
        out.insert(o->partOf);
    }
}

/// What `id` lies in, through what it rests on (a can on a can in a drawer is in the drawer).
std::optional<std::string> enclosingContainer(const World& w, const std::string& id) {
    const Object* o = w.find(id);
    for (int depth = 0; depth < 8 && o; ++depth) {
        if (o->placement.kind == Placement::Kind::In) {
            return o->placement.parent;
        }
        o = o->placement.kind == Placement::Kind::On ? w.find(o->placement.parent) : nullptr;
    }
    return std::nullopt;
}

void addContents(const World& w, const std::string& id, std::set<std::string>& out, int depth = 0) {
    if (depth > 8) {
        return;
    }
    for (const std::string& c : w.childrenOf(id)) {
        out.insert(c);
        addContents(w, c, out, depth + 1);
    }
}

/// A link's two ends at `poses`: the gripper's ends at its palm, back from the TCP along the
/// tool's axis.
std::pair<Eigen::Vector3d, Eigen::Vector3d> endsOf(const Link& l,
                                                   const std::array<Eigen::Isometry3d, 8>& poses) {
    Eigen::Vector3d end = poses[l.to].translation();
    if (l.to == 7) {
        end -= poses[7].linear().col(2) * kPalmAboveTcp;
    }
    return {poses[l.from].translation(), end};
}

/// A whole the hand may touch (the dresser whose drawer it opens) holds its closed parts within
/// its body: those it may touch too. An open one stands out of it.
void addClosedParts(const World& w, std::set<std::string>& out) {
    for (const Object& o : w.objects()) {
        if (!o.partOf.empty() && out.count(o.partOf) && !o.open) {
            out.insert(o.id);
        }
    }
}

} // namespace

std::vector<DoorPanel> panelsOf(const World& world) {
    std::vector<DoorPanel> out;
    for (const Object& o : world.objects()) {
        if (!o.isDoor() || !o.open || o.openFraction < 0.99) {
            continue;
        }
        // Swung open a quarter turn: the panel stands at the hinge, as deep as the door is wide.
        const Eigen::AlignedBox3d b = world.box(o.id);
        const double width = b.sizes().y();
        const double hingeY = o.mechanism == Mechanism::DoorHingeLeft ? b.max().y() : b.min().y();
        const double inward = o.mechanism == Mechanism::DoorHingeLeft ? -1.0 : 1.0;
        const double y0 = hingeY;
        const double y1 = hingeY + inward * kPanelThickness;
        out.push_back(
            {o.id, Eigen::AlignedBox3d(
                       Eigen::Vector3d(b.min().x() - width, std::min(y0, y1), b.min().z()),
                       Eigen::Vector3d(b.min().x(), std::max(y0, y1), b.max().z()))});
    }
    return out;
}

Clearance clearanceFor(const World& before, const Action& a) {
    Clearance c;
    const std::string object =
        a.primitive == Primitive::Place && !before.held().empty() ? before.held() : a.object.id;
    c.gripperMay.insert(object);
    if (const auto around = enclosingContainer(before, object)) {
        c.reachInto.insert(*around);
    }
    if (a.primitive == Primitive::Grasp) {
        addParentChain(before, object, c.gripperMay);
        addParentChain(before, object, c.heldMay); // lifted off its support, out of its bowl
        // and off whatever it touched as it lay (a towel draped over a carton).
        if (before.find(object)) {
            const Eigen::AlignedBox3d lay = before.box(object);
            for (const Object& o : before.objects()) {
                if (o.id != object && lay.intersects(before.box(o.id))) {
                    c.heldMay.insert(o.id);
                }
            }
        }
    } else if (a.primitive == Primitive::Place) {
        c.reachInto.clear();
        if (a.relation == PlaceRelation::In) {
            c.reachInto.insert(a.target.id);
        }
        c.gripperMay.insert(a.target.id);
        c.heldMay.insert(a.target.id);
        if (const Object* t = before.find(a.target.id); t && !t->partOf.empty()) {
            c.gripperMay.insert(t->partOf);
            c.heldMay.insert(t->partOf);
        }
    } else {
        addParentChain(before, object, c.gripperMay);
        addContents(before, object, c.gripperMay);
        c.reachInto.insert(object);
    }
    const std::string& h = a.primitive == Primitive::Grasp ? object : before.held();
    c.heldIsSoft = !h.empty() && before.find(h) && before.is(h, "cover");
    addClosedParts(before, c.gripperMay);
    addClosedParts(before, c.heldMay);
    return c;
}

Clearance clearanceAt(const World& world, const Eigen::Vector3d& tcp) {
    Clearance c;
    for (const Object& o : world.objects()) {
        if (o.placement.kind == Placement::Kind::Held) {
            continue;
        }
        if (world.box(o.id).exteriorDistance(tcp) > kAtObject) {
            continue;
        }
        c.gripperMay.insert(o.id);
        c.heldMay.insert(o.id);
        c.reachInto.insert(o.id);
        addParentChain(world, o.id, c.gripperMay);
        addParentChain(world, o.id, c.heldMay);
        if (o.isOpenable()) {
            addContents(world, o.id, c.gripperMay); // a drawer pulled moves what it holds
        }
    }
    const std::string& h = world.held();
    if (!h.empty()) {
        c.gripperMay.insert(h);
        c.heldIsSoft = world.is(h, "cover");
    }
    addClosedParts(world, c.gripperMay);
    addClosedParts(world, c.heldMay);
    return c;
}

void allow(Clearance& to, const Clearance& more) {
    to.gripperMay.insert(more.gripperMay.begin(), more.gripperMay.end());
    to.heldMay.insert(more.heldMay.begin(), more.heldMay.end());
    to.reachInto.insert(more.reachInto.begin(), more.reachInto.end());
    to.heldIsSoft = to.heldIsSoft || more.heldIsSoft;
}

CollisionScene CollisionScene::of(const World& w, const std::vector<DoorPanel>& panels) {
    CollisionScene scene;
    scene.held = w.held();
    if (!scene.held.empty() && w.find(scene.held)) {
        scene.heldSize = w.get(scene.held).extents();
        scene.heldOffset = w.get(scene.held).placement.offset;
    }
    // What the held object carries (the lemon in the bowl) moves with it: no obstacle either.
    auto carried = [&](const Object& o) {
        const Object* at = &o;
        for (int depth = 0; depth < 8 && at; ++depth) {
            if (at->id == scene.held) {
                return true;
            }
            const bool resting = at->placement.kind == Placement::Kind::On ||
                                 at->placement.kind == Placement::Kind::In;
            at = resting ? w.find(at->placement.parent) : nullptr;
        }
        return false;
    };
    for (const Object& o : w.objects()) {
        if (scene.held.empty() || !carried(o)) {
            scene.obstacles.push_back({o.id, o.id, shrunk(w.box(o.id)), true});
        }
    }
    for (const DoorPanel& d : panels) {
        // The hand closing a door (or opening it further) touches it by design.
        scene.obstacles.push_back({d.object, d.object + "'s door", d.box, false});
    }
    return scene;
}

std::vector<Contact> contactsAt(const robot::ArmModel& model, const World& w,
                                const robot::JointVector& q, const Clearance& clearance,
                                const std::vector<DoorPanel>& panels, bool firstOnly,
                                double margin) {
    return contactsAt(model, CollisionScene::of(w, panels), q, clearance, firstOnly, margin);
}

std::vector<Contact> contactsAt(const robot::ArmModel& model, const CollisionScene& scene,
                                const robot::JointVector& q, const Clearance& clearance,
                                bool firstOnly, double margin) {
    return contactsAt(model.linkPoses(q), scene, clearance, firstOnly, margin);
}

bool movedSince(const std::array<Eigen::Isometry3d, 8>& poses,
                const std::array<Eigen::Isometry3d, 8>& checked) {
    for (std::size_t i = 0; i < poses.size(); ++i) {
        if ((poses[i].translation() - checked[i].translation()).squaredNorm() >=
            kCheckSpacing * kCheckSpacing) {
            return true;
        }
    }
    return false;
}

std::vector<Contact> contactsAt(const std::array<Eigen::Isometry3d, 8>& poses,
                                const CollisionScene& scene, const Clearance& clearance,
                                bool firstOnly, double margin, double grown) {
    margin += grown;
    std::vector<Contact> out;
    auto hit = [&](std::string part, const std::string& id) {
        const bool seen = std::any_of(out.begin(), out.end(), [&](const Contact& c) {
            return c.part == part && c.object == id;
        });
        if (!seen) {
            out.push_back({std::move(part), id});
        }
        return firstOnly;
    };
    // Broad phase: the box around each capsule, around them all, and the held object's box at
    // the TCP.
    constexpr std::size_t kLinkCount = std::size(kLinks);
    std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, kLinkCount> ends;
    std::array<Eigen::AlignedBox3d, kLinkCount> around;
    Eigen::AlignedBox3d reach;
    for (std::size_t i = 0; i < kLinkCount; ++i) {
        ends[i] = endsOf(kLinks[i], poses);
        around[i].extend(ends[i].first);
        around[i].extend(ends[i].second);
        around[i].min().array() -= kLinks[i].radius + margin;
        around[i].max().array() += kLinks[i].radius + margin;
        reach.extend(around[i]);
    }
    std::optional<Eigen::AlignedBox3d> heldBox;
    if (!scene.held.empty() && scene.heldSize.norm() > 0 && !clearance.heldIsSoft) {
        const Eigen::Vector3d at =
            poses[7].translation() + Eigen::Vector3d(scene.heldOffset.x(), scene.heldOffset.y(), 0);
        heldBox = shrunk(Eigen::AlignedBox3d(at - scene.heldSize / 2, at + scene.heldSize / 2));
        heldBox->min().array() -= grown;
        heldBox->max().array() += grown;
        reach.extend(*heldBox);
    }
    for (const CollisionScene::Obstacle& o : scene.obstacles) {
        if (!reach.intersects(o.box)) {
            continue;
        }
        const bool handMay = clearance.gripperMay.count(o.id) > 0;
        const bool reachInto = o.name == o.id && clearance.reachInto.count(o.id) > 0;
        for (std::size_t i = 0; i < kLinkCount; ++i) {
            const Link& l = kLinks[i];
            if ((l.hand && handMay) || ((l.hand || l.from == 2) && reachInto)) {
                continue;
            }
            if (around[i].intersects(o.box) &&
                touches(o.box, ends[i].first, ends[i].second, l.radius + margin) &&
                hit(l.name, o.name)) {
                return out;
            }
        }
        if (heldBox && !(o.exemptHeld && clearance.heldMay.count(o.id)) &&
            heldBox->intersects(o.box) && hit("held " + scene.held, o.name)) {
            return out;
        }
    }
    return out;
}

} // namespace evlm::sim
