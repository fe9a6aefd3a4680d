#include "robot/sim/route.h"

#include "robot/ur5kinematics.h"

#include <algorithm>
#include <cmath>

namespace evlm::sim {

namespace {

/// How far (m) above the higher end of a swing its detour passes.
constexpr double kDetourRise[] = {0.12, 0.25};
/// The coarse pass: checks this far apart (m of any frame's travel), with the arm grown by half
/// of it, stand for every pose between them. Most moves cross open space and end there.
constexpr double kCoarseSpacing = 0.10;

robot::JointVector lerp(const robot::JointVector& a, const robot::JointVector& b, double s) {
    robot::JointVector q;
    for (std::size_t j = 0; j < 6; ++j) {
        q[j] = a[j] + (b[j] - a[j]) * s;
    }
    return q;
}

} // namespace

PlanningScene planningSceneOf(const World& world, const std::vector<DoorPanel>& panels,
                              const Action& step) {
    PlanningScene out;
    out.before = CollisionScene::of(world, panels);
    out.clearance = clearanceFor(world, step);
    World after = world;
    const std::string& id = step.object.id;
    try {
        switch (step.primitive) {
        case Primitive::Grasp:
            if (after.find(id) && after.held().empty()) {
                after.pickUp(id);
            }
            break;
        case Primitive::Open:
        case Primitive::Close:
            if (const Object* o = after.find(id); o && o->isOpenable()) {
                after.setOpen(id, step.primitive == Primitive::Open);
            }
            break;
        case Primitive::Place:
            break;
        }
    } catch (const std::exception&) {
        // An id the world does not hold: the scene after is the scene before.
    }
    std::vector<DoorPanel> afterPanels = panels;
    for (DoorPanel& d : panelsOf(after)) {
        const bool known = std::any_of(afterPanels.begin(), afterPanels.end(),
                                       [&](const DoorPanel& p) { return p.object == d.object; });
        if (!known) {
            afterPanels.push_back(std::move(d));
        }
    }
    out.after = CollisionScene::of(after, afterPanels);
    if (step.primitive == Primitive::Place) {
        // Let go of: it stays at the target, where the hand may touch it as it leaves.
        out.after.held.clear();
        out.after.heldSize.setZero();
    }
    return out;
}

void widen(PlanningScene& scene, const std::string& id, double by) {
    for (CollisionScene* c : {&scene.before, &scene.after}) {
        for (CollisionScene::Obstacle& o : c->obstacles) {
            if (o.id == id) {
                o.box.min().array() -= by;
                o.box.max().array() += by;
            }
        }
    }
}

Router::Router(const robot::ArmModel& model, const PlanningScene& scene, double margin)
    : m_model(model)
    , m_scene(scene)
    , m_margin(margin) {}

bool Router::poseClear(const robot::JointVector& q, bool after) const {
    return poseClearGrown(q, after, 0.0);
}

bool Router::moveClear(const robot::JointVector& a, const robot::JointVector& b, bool after) const {
    // Steps of at most kJointStep on any joint: no frame of the arm (at most 0.95 m out from a
    // joint it turns about) moves farther than the check spacing between two checks
    // (collision.h: kCheckSpacing). First coarsely, the arm grown by half the coarse spacing: a
    // coarse pose clear so stands for every pose within half the coarse spacing of it, so the
    // fine checks are needed only around the coarse poses that were not (near a door, a
    // drawer), at the fine samples of the whole move that lie there.
    double span = 0.0;
    for (std::size_t j = 0; j < 6; ++j) {
        span = std::max(span, std::abs(b[j] - a[j]));
    }
    const int coarse = std::max(1, static_cast<int>(std::ceil(span / (kCoarseSpacing / 0.95))));
    const int fine = std::max(1, static_cast<int>(std::ceil(span / (kCheckSpacing / 0.95))));
    int checkedUpTo = 0; // the fine samples checked so far (in order: each is checked once)
    for (int k = 1; k <= coarse; ++k) {
        const double s = static_cast<double>(k) / coarse;
        if (poseClearGrown(lerp(a, b, s), after, kCoarseSpacing / 2)) {
            continue;
        }
        // The first pose not clear also calls for the fine poses next to the start, which no
        // coarse pose stands for (the move's whole fine pass checked them).
        const double lo = checkedUpTo == 0 ? 0.0 : (k - 0.5) / coarse;
        const double hi = std::min(1.0, (k + 0.5) / coarse);
        const int first = std::max(checkedUpTo + 1, static_cast<int>(std::floor(lo * fine)));
        const int last = std::min(fine, static_cast<int>(std::ceil(hi * fine)));
        for (int i = first; i <= last; ++i) {
            if (!poseClearGrown(lerp(a, b, static_cast<double>(i) / fine), after, 0.0)) {
                return false;
            }
        }
        checkedUpTo = std::max(checkedUpTo, last);
    }
    return true;
}

bool Router::poseClearGrown(const robot::JointVector& q, bool after, double grown) const {
    return contactsAt(m_model.linkPoses(q), after ? m_scene.after : m_scene.before,
                      m_scene.clearance, true, m_margin, grown)
        .empty();
}

bool Router::clear(const robot::JointVector& start, const Route& route, std::size_t last) const {
    robot::JointVector from = start;
    for (std::size_t i = 0; i < route.configs.size() && i <= last; ++i) {
        if (!moveClear(from, route.configs[i], i > route.commitAt)) {
            return false;
        }
        from = route.configs[i];
    }
    return true;
}

bool Router::mend(const robot::JointVector& start, Route& route) const {
    robot::JointVector from = start;
    for (std::size_t i = 0; i < route.configs.size(); ++i) {
        const bool after = i > route.commitAt;
        const robot::JointVector to = route.configs[i];
        if (!moveClear(from, to, after)) {
            const bool line = i < route.via.size() && route.via[i];
            const auto v = line ? std::nullopt : detour(from, to, after);
            if (!v) {
                return false; // a move no detour clears: the route is not taken (no need to go on)
            } else {
                const auto at = static_cast<std::ptrdiff_t>(i);
                route.configs.insert(route.configs.begin() + at, *v);
                route.via.insert(route.via.begin() + at, false);
                if (i < route.gripper.size()) {
                    const double g = route.gripper[i > 0 ? i - 1 : 0];
                    route.gripper.insert(route.gripper.begin() + at, g);
                }
                if (i <= route.commitAt) {
                    ++route.commitAt;
                }
                ++i; // the detour's second half is clear: on to the next move
            }
        }
        from = to;
    }
    return true;
}

std::optional<robot::JointVector> Router::detour(const robot::JointVector& a,
                                                 const robot::JointVector& b, bool after) const {
    if (!poseClear(a, after) || !poseClear(b, after)) {
        return std::nullopt; // an end that touches something: no way round helps
    }
    std::vector<robot::JointVector> candidates;
    // The base turned first, or last: a swing across the table then runs beside the base.
    robot::JointVector turnedFirst = a, turnedLast = b;
    turnedFirst[0] = b[0];
    turnedLast[0] = a[0];
    candidates.push_back(turnedFirst);
    candidates.push_back(turnedLast);
    // Lifted: the tool halfway between the two, above the higher, as the arm holds it there.
    const robot::JointVector half = lerp(a, b, 0.5);
    const Eigen::Isometry3d mid = m_model.tcpPose(half);
    const double top =
        std::max(m_model.tcpPose(a).translation().z(), m_model.tcpPose(b).translation().z());
    const robot::DhParameters dh = robot::DhParameters::ur5();
    for (const double rise : kDetourRise) {
        Eigen::Isometry3d up = mid;
        up.translation().z() = top + rise;
        const auto q = robot::elbowUpSolution(
            dh, robot::inverseKinematics(dh, up * m_model.flangeToTcp.inverse()), half,
            m_model.upper);
        if (q) {
            candidates.push_back(*q);
        }
    }
    for (const robot::JointVector& v : candidates) {
        bool inLimits = true;
        for (std::size_t j = 0; j < 6 && inLimits; ++j) {
            inLimits = v[j] >= m_model.lower[j] - 1e-9 && v[j] <= m_model.upper[j] + 1e-9;
        }
        if (inLimits && poseClear(v, after) && moveClear(a, v, after) && moveClear(v, b, after)) {
            return v;
        }
    }
    return std::nullopt;
}

} // namespace evlm::sim
