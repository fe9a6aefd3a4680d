#include "robot/ur/emulator/worldmover.h"

#include "robot/rig.h"
#include "robot/sim/collision.h"
#include "robot/sim/landing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>

namespace evlm::ur::emulator {

using sim::Placement;

WorldMover::WorldMover(sim::Scene scene, double failureRate, std::uint64_t seed,
                       sim::Mishaps mishaps)
    : m_initial(scene)
    , m_scene(std::move(scene))
    , m_failureRate(failureRate)
    , m_rng(seed)
    , m_mishaps(mishaps)
    , m_mishapRng(seed ^ sim::kMishapStream) {}

bool WorldMover::mishap(double probability) {
    return probability > 0 &&
           std::uniform_real_distribution<double>(0, 1)(m_mishapRng) < probability;
}

void WorldMover::recordPlacement(const std::string& id) {
    const sim::Object& o = m_scene.world.get(id);
    char buf[160];
    // How it rests too: what fell over or was laid down lies on its side.
    const char* pose = o.lying() ? "lying" : "upright";
    const double yaw = std::remainder(o.yaw * 180.0 / M_PI, 360.0);
    if (o.placement.kind == Placement::Kind::Fixed) {
        std::snprintf(buf, sizeof buf, "floor %s %.4f %.4f %s %.2f", id.c_str(),
                      o.placement.position.x(), o.placement.position.y(), pose, yaw);
    } else {
        std::snprintf(buf, sizeof buf, "put %s %s %s %.4f %.4f %s %.2f", id.c_str(),
                      o.placement.kind == Placement::Kind::In ? "in" : "on",
                      o.placement.parent.c_str(), o.placement.offset.x(), o.placement.offset.y(),
                      pose, yaw);
    }
    record(buf);
}

void WorldMover::knockOverANeighbour(const std::string& taken) {
    sim::World& w = m_scene.world;
    const auto n = m_mishaps.knockOver > 0
                       ? sim::topplingNeighbourOf(w, taken, m_mishaps.neighbourReach)
                       : std::nullopt;
    if (!n || !mishap(m_mishaps.knockOver))
        return;
    if (!sim::knockedOver(w, *n, w.box(*n).center().head<2>() - m_pickedAt).empty())
        recordPlacement(*n); // brushed over by the hand: the scene port's clients lay it down too
}

void WorldMover::dropIfDue(const Eigen::Vector3d& tcp) {
    sim::World& w = m_scene.world;
    if (m_dropAfter <= 0 || w.held().empty() || (tcp.head<2>() - m_pickedAt).norm() < m_dropAfter) {
        return;
    }
    m_dropAfter = 0;
    const std::string id = w.held();
    sim::drop(w, id, tcp.head<2>(), tcp.z() - w.get(id).extents().z() / 2);
    recordPlacement(id);
}

void WorldMover::reset() {
    std::lock_guard lock(m_mutex);
    m_scene = m_initial;
    m_handle.clear();
    m_events.clear();
    ++m_resets;
}

std::size_t WorldMover::resets() const {
    std::lock_guard lock(m_mutex);
    return m_resets;
}

Eigen::Vector3d WorldMover::tcp() const {
    std::lock_guard lock(m_mutex);
    return m_tcp;
}

ArmState WorldMover::arm() const {
    std::lock_guard lock(m_mutex);
    return m_arm;
}

void WorldMover::configure(ControllerConfig& config) {
    config.objectBetweenFingers = [this](const Eigen::Isometry3d& tcp) {
        return objectBetweenFingers(tcp);
    };
    config.stillBetweenFingers = [this](const std::string& id) {
        std::lock_guard lock(m_mutex);
        // A handle stays in the fingers; a carried object only while the world holds it.
        const sim::Object* o = m_scene.world.find(id);
        return !o || o->isOpenable() || m_scene.world.held() == id;
    };
}

void WorldMover::setCollisions(bool on) {
    std::lock_guard lock(m_mutex);
    m_collisions = on;
    m_leaningOn.clear();
}

std::string WorldMover::lastCollision() const {
    std::lock_guard lock(m_mutex);
    return m_lastCollision;
}

void WorldMover::attach(Controller& controller) {
    m_controller = &controller;
    controller.setTickObserver(
        [this](const ControllerSnapshot& s, const GripperRegisters& g) { onTick(s, g); });
}

void WorldMover::record(std::string event) {
    m_events.push_back(std::move(event));
}

namespace {
/// Where a door turns: its hinge, and which way its free edge lies from it (+1: +y).
struct Hinge {
    Eigen::Vector2d at;
    double side;
};
std::optional<Hinge> hingeOf(const sim::World& w, const sim::Object& o) {
    if (o.mechanism != sim::Mechanism::DoorHingeLeft &&
        o.mechanism != sim::Mechanism::DoorHingeRight)
        return std::nullopt;
    const Eigen::AlignedBox3d b = w.box(o.id); // a door's box is the shut cabinet's
    const bool left = o.mechanism == sim::Mechanism::DoorHingeLeft;
    return Hinge{{b.min().x(), left ? b.max().y() : b.min().y()}, left ? -1.0 : 1.0};
}
/// What both allow.
sim::Clearance common(const sim::Clearance& a, const sim::Clearance& b) {
    auto both = [](const std::set<std::string>& x, const std::set<std::string>& y) {
        std::set<std::string> out;
        std::set_intersection(x.begin(), x.end(), y.begin(), y.end(),
                              std::inserter(out, out.end()));
        return out;
    };
    sim::Clearance c;
    c.gripperMay = both(a.gripperMay, b.gripperMay);
    c.heldMay = both(a.heldMay, b.heldMay);
    c.reachInto = both(a.reachInto, b.reachInto);
    c.heldIsSoft = a.heldIsSoft && b.heldIsSoft;
    return c;
}
/// The TCP's angle about the hinge, 0 along the shut door, growing as it swings toward -x.
double angleAbout(const Hinge& h, const Eigen::Vector3d& tcp) {
    const Eigen::Vector2d v = tcp.head<2>() - h.at;
    return std::atan2(-v.x(), h.side * v.y());
}
} // namespace

std::optional<std::string> WorldMover::objectBetweenFingers(const Eigen::Isometry3d& pose) {
    const Eigen::Vector3d tcp = pose.translation();
    std::lock_guard lock(m_mutex);
    sim::World& w = m_scene.world;
    if (!w.held().empty())
        return w.held();
    // The nearest graspable object whose box (with the fingers' reach, 2 cm) holds the TCP;
    // failing that, the drawer or door whose handle is within the fingers' reach.
    std::optional<std::string> best;
    double bestDistance = 1e9;
    bool bestGraspable = false;
    for (const sim::Object& o : w.objects()) {
        if (o.placement.kind == Placement::Kind::Held)
            continue;
        bool graspable = false;
        double d = 1e9;
        if (w.is(o.id, "graspable") && !w.coverOn(o.id) && !w.closedContainerAround(o.id)) {
            Eigen::AlignedBox3d b = w.box(o.id);
            b.min() -= Eigen::Vector3d::Constant(0.02);
            b.max() += Eigen::Vector3d::Constant(0.02);
            if (b.contains(tcp)) {
                graspable = true;
                d = (b.center() - tcp).norm();
            }
        }
        if (!graspable) {
            const auto h = w.handle(o.id);
            if (!h || (h->centre - tcp).norm() > 0.03)
                continue;
            d = (h->centre - tcp).norm();
        }
        if ((graspable && !bestGraspable) || (graspable == bestGraspable && d < bestDistance)) {
            best = o.id;
            bestDistance = d;
            bestGraspable = graspable;
        }
    }
    if (!best)
        return std::nullopt;
    if (!m_slipDrawn) {
        m_slipDrawn = true;
        m_slips = m_failureRate > 0 &&
                  std::uniform_real_distribution<double>(0, 1)(m_rng) < m_failureRate;
    }
    if (m_slips)
        return std::nullopt; // it slips: the fingers close on nothing
    if (bestGraspable) {
        if (m_mishaps.wrongObject > 0) {
            const auto neighbour = sim::neighbourOf(w, *best, m_mishaps.neighbourReach);
            if (neighbour && mishap(m_mishaps.wrongObject))
                best = neighbour; // the fingers close on the neighbour
        }
        m_pickedAt = w.box(*best).center().head<2>();
        knockOverANeighbour(*best);
        m_dropAfter = 0;
        if (mishap(m_mishaps.drop)) {
            std::uniform_real_distribution<double> u(0.10, 0.30);
            m_dropAfter = u(m_mishapRng);
        }
        w.pickUp(*best);
        w.setGripperPoint(tcp);
        record("pick " + *best);
    } else {
        const sim::Object& o = w.get(*best);
        m_handle = *best;
        m_handleStartX = tcp.x();
        m_handleStartOpen = o.open;
        m_handleStartFraction = o.openFraction;
        if (const auto hinge = hingeOf(w, o))
            m_handleStartAngle = angleAbout(*hinge, tcp);
        // A drawer shut may catch on its runners part way out (the lab's drawer_stuck); one
        // caught once, pulled again, comes free.
        m_stuckAt = 1.0;
        if (o.travel > 0 && !o.open && o.openFraction <= 0.0 && mishap(m_mishaps.drawerSticks))
            m_stuckAt = std::uniform_real_distribution<double>(m_mishaps.stuckMin,
                                                               m_mishaps.stuckMax)(m_mishapRng);
    }
    return best;
}

void WorldMover::onTick(const ControllerSnapshot& s, const GripperRegisters& g) {
    const Eigen::Vector3d tcp(s.tcpPose[0], s.tcpPose[1], s.tcpPose[2]);
    std::optional<std::string> stop;
    {
        std::lock_guard lock(m_mutex);
        const Eigen::Vector3d before = m_tcp;
        const bool moved = !std::equal(s.q.begin(), s.q.end(), m_arm.joints.begin());
        m_tcp = tcp;
        std::copy(s.q.begin(), s.q.end(), m_arm.joints.begin());
        m_arm.gripper = std::clamp(g.position / 255.0, 0.0, 1.0);
        const bool holding = !g.holding.empty();
        m_arm.holding = holding;
        if (g.pre < g.pos || g.pre == 0)
            m_slipDrawn = false; // opening: the next close draws again
        follow(tcp);
        if (m_wasHolding && !holding)
            release(tcp);
        m_wasHolding = holding;
        if (m_collisions && moved && s.safetyMode == SafetyMode::Normal)
            stop = collide(s, tcp, before);
    }
    // The controller's lock is taken after the mover's is let go: the controller asks the
    // mover (objectBetweenFingers) under its own.
    if (stop && m_controller)
        m_controller->protectiveStop(*stop);
}

void WorldMover::follow(const Eigen::Vector3d& tcp) {
    sim::World& w = m_scene.world;
    if (!w.held().empty()) {
        w.setGripperPoint(tcp);
        dropIfDue(tcp);
    }
    if (m_handle.empty())
        return;
    sim::Object* o = w.find(m_handle);
    if (o && o->travel > 0) {
        // A drawer slides toward the robot (-x); its travel decides where it rests.
        // Stuck, it comes no farther however the arm pulls.
        const double pulled = (m_handleStartX - tcp.x()) / o->travel;
        o->openFraction = std::clamp(m_handleStartFraction + pulled, 0.0, m_stuckAt);
    } else if (o) {
        // A door turns as far as the TCP has turned about its hinge (a quarter turn is open).
        if (const auto hinge = hingeOf(w, *o)) {
            const double turned = angleAbout(*hinge, tcp) - m_handleStartAngle;
            o->openFraction = std::clamp(m_handleStartFraction + turned / (M_PI / 2), 0.0, 1.0);
        }
    }
}

std::optional<std::string> WorldMover::collide(const ControllerSnapshot& s,
                                               const Eigen::Vector3d& tcp,
                                               const Eigen::Vector3d& before) {
    sim::World& w = m_scene.world;
    // A program's motions are not steps: what the TCP goes to may be touched throughout (the
    // object it takes, the drawer it pulls, what it puts into), what it set out from only while
    // the TCP is still at it (leaving it); standing still (a pull in force mode), what it is at.
    sim::Clearance may = sim::clearanceAt(w, s.motionEnds ? s.motionEnds->second : tcp);
    if (s.motionEnds)
        sim::allow(may, common(sim::clearanceAt(w, s.motionEnds->first), sim::clearanceAt(w, tcp)));
    robot::JointVector q{};
    std::copy(s.q.begin(), s.q.end(), q.begin());
    const std::vector<sim::Contact> contacts =
        sim::contactsAt(robot::ur5ArmModel(), w, q, may, sim::panelsOf(w));
    // What the arm leaned on when it stopped does not stop it again while it moves off.
    std::set<std::string> leaning;
    const sim::Contact* hit = nullptr;
    for (const sim::Contact& c : contacts) {
        if (m_leaningOn.count(c.object))
            leaning.insert(c.object);
        else if (!hit)
            hit = &c;
    }
    m_leaningOn = std::move(leaning);
    if (!hit)
        return std::nullopt;
    for (const sim::Contact& c : contacts)
        m_leaningOn.insert(c.object);
    char where[80];
    std::snprintf(where, sizeof where, "the TCP at (%.3f, %.3f, %.3f)", tcp.x(), tcp.y(), tcp.z());
    std::string pushed;
    if (w.find(hit->object)) { // not a door's panel ("fridge's door")
        Eigen::Vector3d way = tcp - before;
        const Eigen::Vector3d was = w.box(hit->object).center();
        if (way.head<2>().norm() < 1e-6)
            way = was - tcp;
        pushed = sim::pushedBy(w, hit->object, way.head<2>());
        if ((w.box(hit->object).center() - was).norm() > 1e-6)
            recordPlacement(hit->object); // pushed: the scene port's clients move it too
    }
    m_lastCollision = hit->part + " touched " + hit->object + " with " + where + pushed;
    return std::string("collision detected: the arm met resistance with ") + where;
}

void WorldMover::release(const Eigen::Vector3d& tcp) {
    sim::World& w = m_scene.world;
    if (!m_handle.empty()) {
        sim::Object* o = w.find(m_handle);
        if (o) {
            bool open = o->openFraction > 0.5;
            if (o->travel > 0 && m_stuckAt < 1.0 && o->openFraction > m_stuckAt - 1e-3) {
                // Caught part way: it rests where it stuck, neither open nor closed.
                w.setOpenFraction(m_handle, m_stuckAt);
                char buf[120];
                std::snprintf(buf, sizeof buf, "open %s 0 %.3f", m_handle.c_str(), m_stuckAt);
                record(buf);
            } else if (o->travel > 0) { // a drawer runs to its end
                // A stuck one pushed in or pulled out moves too, though `open` stays false.
                const bool moved = std::abs(m_handleStartFraction - (open ? 1.0 : 0.0)) > 1e-3;
                if (open != o->open || moved) {
                    w.setOpen(m_handle, open);
                    record("open " + m_handle + (open ? " 1" : " 0"));
                } else {
                    o->openFraction = o->open ? 1.0 : 0.0;
                }
            } else { // a door stays where it was let go; past halfway it is open
                // Let go before its detent holds it, an opened door swings shut again.
                const bool swings = open && !m_handleStartOpen && mishap(m_mishaps.doorSwingsBack);
                const double fraction = open && !swings ? o->openFraction : 0.0;
                if (swings)
                    open = false;
                if (open != o->open || std::abs(fraction - m_handleStartFraction) > 1e-3) {
                    w.setOpen(m_handle, open);
                    w.find(m_handle)->openFraction = fraction;
                    char buf[120];
                    std::snprintf(buf, sizeof buf, "open %s %d %.3f", m_handle.c_str(),
                                  open ? 1 : 0, fraction);
                    record(buf);
                } else {
                    o->openFraction = fraction;
                }
            }
        }
        m_handle.clear();
        return;
    }
    const std::string id = w.held();
    if (id.empty())
        return;
    // What lies under the TCP: an open container whose inside holds it, else the highest
    // surface below it.
    std::string parent;
    Placement::Kind kind = Placement::Kind::On;
    double bestTop = -1e9;
    for (const sim::Object& o : w.objects()) {
        if (o.id == id)
            continue;
        if (w.is(o.id, "container") && (!o.isOpenable() || o.open)) {
            const Eigen::AlignedBox3d in = w.interior(o.id);
            if (tcp.x() >= in.min().x() && tcp.x() <= in.max().x() && tcp.y() >= in.min().y() &&
                tcp.y() <= in.max().y() && tcp.z() >= in.min().z() && in.max().z() > bestTop &&
                tcp.z() <= in.max().z() + 0.25) {
                parent = o.id;
                kind = Placement::Kind::In;
                bestTop = in.max().z();
                continue;
            }
        }
        if (!w.is(o.id, "surface"))
            continue;
        const Eigen::AlignedBox3d b = w.box(o.id);
        if (tcp.x() >= b.min().x() && tcp.x() <= b.max().x() && tcp.y() >= b.min().y() &&
            tcp.y() <= b.max().y() && b.max().z() <= tcp.z() && b.max().z() > bestTop) {
            parent = o.id;
            kind = Placement::Kind::On;
            bestTop = b.max().z();
        }
    }
    if (parent.empty())
        return; // nothing below: it stays in the fingers' place (a real object would fall)
    const Eigen::AlignedBox3d region =
        kind == Placement::Kind::In ? w.interior(parent) : w.box(parent);
    const Eigen::Vector2d prefer(tcp.x() - region.center().x(), tcp.y() - region.center().y());
    auto spot = w.freeSpot(id, kind, parent, prefer);
    if (!spot)
        spot = w.freeSpot(id, kind, parent);
    if (!spot)
        return;
    if (mishap(m_mishaps.placeOffset)) {
        // Let go off the spot: the walls of a container keep it in, off a support it falls.
        std::uniform_real_distribution<double> u(0.0, 1.0);
        const double angle = 2 * M_PI * u(m_mishapRng);
        const double off =
            m_mishaps.offsetMin + (m_mishaps.offsetMax - m_mishaps.offsetMin) * u(m_mishapRng);
        sim::letGoOff(w, id, kind, parent, *spot,
                      off * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    } else {
        w.putDown(id, kind, parent, *spot);
    }
    recordPlacement(id);
}

std::vector<std::string> WorldMover::eventsFrom(std::size_t from) const {
    std::lock_guard lock(m_mutex);
    if (from >= m_events.size())
        return {};
    return {m_events.begin() + static_cast<std::ptrdiff_t>(from), m_events.end()};
}

std::size_t WorldMover::eventCount() const {
    std::lock_guard lock(m_mutex);
    return m_events.size();
}

std::string WorldMover::held() const {
    std::lock_guard lock(m_mutex);
    return m_scene.world.held();
}

bool WorldMover::isOpen(const std::string& id) const {
    std::lock_guard lock(m_mutex);
    return m_scene.world.isOpen(id);
}

bool WorldMover::goalReached() const {
    std::lock_guard lock(m_mutex);
    return m_scene.goalReached();
}

std::string WorldMover::sceneName() const {
    std::lock_guard lock(m_mutex);
    return m_scene.name;
}

Eigen::Vector3d WorldMover::centreOf(const std::string& id) const {
    std::lock_guard lock(m_mutex);
    return m_scene.world.box(id).center();
}

} // namespace evlm::ur::emulator
