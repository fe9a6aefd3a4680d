#include "robot/sim/simulatedarm.h"

#include "engine/knowledgebase.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/landing.h"
#include "robot/sim/route.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <numbers>
#include <thread>

namespace evlm::sim {

namespace {

/// Summed joint distance (radians) between two configurations.
double jointDistance(const robot::JointVector& a, const robot::JointVector& b) {
    double d = 0.0;
    for (std::size_t j = 0; j < 6; ++j) {
        d += std::abs(a[j] - b[j]);
    }
    return d;
}

constexpr double kApproach = 0.10;   // metres of straight approach before contact
constexpr double kFingerRoom = 0.02; // beside what goes through a narrow gap (a drawer stuck)
constexpr double kSampleRate = 50.0;
/// How high above the table top the arm comes in to a primitive and leaves it (m), at least;
/// and how far above the top of the tallest thing the scene graph shows (the held object
/// hangs below the TCP, and a joint swing dips between its ends).
constexpr double kTransitHeight = 0.30;
constexpr double kAboveTallest = 0.06;
/// How far from the load on what it takes the gripper's body keeps (m): its radius and more.
constexpr double kLoadClearance = 0.045;
/// How far apart the poses of a straight descent from the transit height lie (m).
constexpr double kViaSpacing = 0.05;
/// How much room (m) a planned motion leaves what the scene graph shows, where it can.
constexpr double kPlanningMargin = 0.02;
/// How much wider (m) a step tried again goes of what its last try met.
constexpr double kWiderOfWhatWasMet = 0.05;
/// How far (radians) a grasp from the front may tilt its fingers down, tried in this order.
constexpr double kFrontPitches[] = {0.0, 0.3, 0.55, 0.8};

/// Whether a box at `centre` of `size` (on the table) stands where a drawer's or door's opening
/// sweeps, with the hand that pulls it: the drawer's travel and 12 cm more in front of it, a
/// door's width in front of it. What is put down there is in the way of the next OPEN.
bool inAnOpeningsWay(const World& w, std::string_view except, const Eigen::Vector2d& centre,
                     const Eigen::Vector3d& size) {
    const Eigen::Vector2d half = size.head<2>() / 2;
    for (const Object& o : w.objects()) {
        const bool door = o.isDoor();
        if (o.id == except || (!door && o.travel <= 0)) {
            continue;
        }
        const Eigen::AlignedBox3d b = w.box(o.id);
        const double reach = door ? b.sizes().y() + 0.05 : (o.open ? 0.0 : o.travel) + 0.12;
        if (centre.x() + half.x() > b.min().x() - reach && centre.x() - half.x() < b.min().x() &&
            centre.y() + half.y() > b.min().y() - 0.03 &&
            centre.y() - half.y() < b.max().y() + 0.03) {
            return true;
        }
    }
    return false;
}

PrimitiveResult failed(std::string message) {
    return {PrimitiveOutcome::Failed, std::move(message), 0.0, false};
}

void inject(PrimitiveResult& r, FailureKind kind, std::string detail) {
    r.injectedFailure = true;
    r.injectedKind = std::string(nameOf(kind));
    r.injectedDetail = std::move(detail);
}

double smoothStep(double s) {
    return 0.5 - 0.5 * std::cos(std::numbers::pi * s);
}

} // namespace

SimulatedArm::SimulatedArm(World& world, robot::ArmModel model, SimulatedArmOptions options)
    : m_world(world)
    , m_model(std::move(model))
    , m_options(options)
    , m_rng(options.seed)
    , m_mishapRng(options.seed ^ kMishapStream) {
    m_state.joints = homeJoints();
    m_world.setGripperPoint(m_model.tcpPose(m_state.joints).translation());
    if (!m_world.held().empty()) {
        m_state.gripper = 1.0;
        m_state.holding = true;
    }
}

robot::JointVector SimulatedArm::homeJoints() {
    return robot::parkJoints();
}

robot::JointVector SimulatedArm::readyJoints() {
    return robot::readyJoints();
}

void SimulatedArm::setOptions(const SimulatedArmOptions& options) {
    if (options.seed != m_options.seed) {
        m_rng.seed(options.seed);
        m_mishapRng.seed(options.seed ^ kMishapStream);
    }
    m_options = options;
}

void SimulatedArm::stop() {
    m_stop.store(true);
}

void SimulatedArm::clearStop() {
    m_stop.store(false);
}

ArmState SimulatedArm::state() const {
    std::lock_guard lock(m_stateMutex);
    return m_state;
}

void SimulatedArm::setStateObserver(StateObserver observer) {
    std::lock_guard lock(m_stateMutex);
    m_observer = std::move(observer);
}

void SimulatedArm::publish(const robot::JointVector& q, double gripper) {
    publish(q, gripper, m_model.tcpPose(q));
}

void SimulatedArm::publish(const robot::JointVector& q, double gripper,
                           const Eigen::Isometry3d& tcp) {
    StateObserver observer;
    ArmState copy;
    {
        std::lock_guard lock(m_stateMutex);
        m_state.joints = q;
        m_state.gripper = gripper;
        m_state.holding = !m_world.held().empty();
        copy = m_state;
        observer = m_observer;
    }
    m_world.setGripperPoint(tcp.translation());
    if (observer) {
        observer(copy);
    }
}

bool SimulatedArm::draw(double probability) {
    // One draw per physically possible GRASP or OPEN, in order: a seed fixes the whole run.
    std::uniform_real_distribution<double> u(0.0, 1.0);
    return u(m_rng) < probability;
}

bool SimulatedArm::mishap(double probability) {
    if (probability <= 0) {
        return false;
    }
    std::uniform_real_distribution<double> u(0.0, 1.0);
    return u(m_mishapRng) < probability;
}

Eigen::Isometry3d SimulatedArm::topDown(const Eigen::Vector3d& point, double turn) const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d r;
    r.col(0) = Eigen::Vector3d(1, 0, 0);
    r.col(1) = Eigen::Vector3d(0, -1, 0);
    r.col(2) = Eigen::Vector3d(0, 0, -1);
    t.linear() = turn == 0.0 ? r : Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * r;
    t.translation() = point;
    return t;
}

Eigen::Isometry3d SimulatedArm::fromFront(const Eigen::Vector3d& point, double pitch) const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d r;
    r.col(0) = Eigen::Vector3d(std::sin(pitch), 0, std::cos(pitch));
    r.col(1) = Eigen::Vector3d(0, -1, 0);
    r.col(2) = Eigen::Vector3d(std::cos(pitch), 0, -std::sin(pitch));
    t.linear() = r;
    t.translation() = point;
    return t;
}

Eigen::Isometry3d SimulatedArm::pitchedIfNeeded(std::string_view id,
                                                const Eigen::Isometry3d& level) const {
    if (!m_planning || !underRoof(id)) {
        return level;
    }
    // Reached for from the front: level at first; where that way meets something (the wrist
    // on a low shelf's floor, the forearm at a door's edge), the fingers come down at a slant,
    // the wrist above them, to the same point.
    const robot::JointVector start = state().joints;
    for (const double pitch : kFrontPitches) {
        const Eigen::Isometry3d pose = fromFront(level.translation(), pitch);
        const Eigen::Isometry3d approach = pose * Eigen::Translation3d(0, 0, -kApproach);
        std::string error;
        const auto p =
            plan(Motion{{approach, pose, pose, approach}, {0.0, 0.0, 1.0, 1.0}, 2}, error);
        if (p && Router(m_model, *m_planning).clear(start, *p)) {
            return pose;
        }
    }
    return level;
}

bool SimulatedArm::underRoof(std::string_view id) const {
    // Inside a cabinet or fridge the gripper comes from the front; elsewhere from above.
    const Object* cur = m_world.find(id);
    for (int depth = 0; cur && depth < 32; ++depth) {
        const auto k = cur->placement.kind;
        if (k != Placement::Kind::On && k != Placement::Kind::In) {
            return false;
        }
        const Object& parent = m_world.get(cur->placement.parent);
        if (k == Placement::Kind::In && parent.isOpenable() &&
            parent.mechanism != Mechanism::Drawer) {
            return true;
        }
        cur = &parent;
    }
    return false;
}

Eigen::Isometry3d SimulatedArm::graspPose(std::string_view id) const {
    const Eigen::AlignedBox3d b = m_world.box(id);
    const Eigen::Vector3d c = b.center();
    if (underRoof(id)) {
        return fromFront({b.min().x() + std::min(0.03, b.sizes().x() / 2), c.y(), c.z()});
    }
    // Whatever stands on it or lies in it, the fingers take it where they clear that load: its
    // middle when free, else the point of its rim farthest from the load (a bowl with a lemon in
    // it, a board carrying bottles).
    Eigen::Vector2d at = c.head<2>();
    const std::vector<std::string> load = m_world.childrenOf(id);
    if (!load.empty()) {
        auto clearance = [&](const Eigen::Vector2d& p) {
            double least = 1e9;
            for (const std::string& l : load) {
                const Eigen::AlignedBox3d lb = m_world.box(l);
                const Eigen::AlignedBox2d flat(lb.min().head<2>(), lb.max().head<2>());
                least = std::min(least, flat.exteriorDistance(p));
            }
            return least;
        };
        const double inset = std::min(0.01, b.sizes().head<2>().minCoeff() / 2); // the rim
        const Eigen::Vector2d half = b.sizes().head<2>() / 2 - Eigen::Vector2d::Constant(inset);
        double best = clearance(at);
        for (const Eigen::Vector2d& d : {Eigen::Vector2d(-1, 0), Eigen::Vector2d(1, 0),
                                         Eigen::Vector2d(0, -1), Eigen::Vector2d(0, 1)}) {
            const Eigen::Vector2d p = c.head<2>() + d.cwiseProduct(half);
            if (best < kLoadClearance && clearance(p) > best) {
                best = clearance(p);
                at = p;
            }
        }
    }
    return topDown({at.x(), at.y(), b.max().z() - std::min(0.02, b.sizes().z() / 2)},
                   wristTurn(m_world.get(id)));
}

std::string SimulatedArm::knockOverANeighbour(const std::string& id) {
    // The hand coming down beside a bottle brushes it over, away from the hand; the fingers
    // still close on what they were sent for, and the arm feels nothing of it.
    const auto n = m_options.mishaps.knockOver > 0
                       ? topplingNeighbourOf(m_world, id, m_options.mishaps.neighbourReach)
                       : std::nullopt;
    if (!n || !mishap(m_options.mishaps.knockOver)) {
        return {};
    }
    const Eigen::Vector2d way = m_world.box(*n).center().head<2>() - m_graspedAt;
    const std::string what = knockedOver(m_world, *n, way);
    return what.empty() ? std::string() : "the hand brushed " + *n + what;
}

double SimulatedArm::stuckFraction(const Object& drawer) {
    // Caught once, pulled again, it comes free the rest of the way.
    const Mishaps& k = m_options.mishaps;
    if (drawer.openFraction > 0.0 || !mishap(k.drawerSticks)) {
        return 1.0;
    }
    std::uniform_real_distribution<double> u(k.stuckMin, k.stuckMax);
    return u(m_mishapRng);
}

double SimulatedArm::wristTurn(const Object& o) {
    // The fingers close along the tool's y: across the base's y untouched, across a lying
    // object's length turned by its yaw; half a turn more closes the same way.
    return o.lying() ? robot::acrossTurn(o.yaw) : 0.0;
}

std::optional<Eigen::Vector2d>
SimulatedArm::laidDownSpot(const std::string& id, Placement::Kind kind, const std::string& target,
                           const Eigen::Vector2d& prefer, bool avoidLanes) {
    // Turned in the hand and laid on its side, its length along the target's depth or its
    // width: a wine bottle in a rack's slot, a bottle in a low drawer.
    Object& o = *m_world.find(id);
    const Pose pose = o.pose;
    const double yaw = o.yaw;
    for (double turn : {0.0, std::numbers::pi / 2}) {
        o.pose = Pose::Lying;
        o.yaw = turn;
        if (auto spot = m_world.freeSpot(id, kind, target, prefer, avoidLanes)) {
            return spot;
        }
    }
    o.pose = pose;
    o.yaw = yaw;
    return std::nullopt;
}

bool SimulatedArm::canReach(const Eigen::Isometry3d& tcp) const {
    const Eigen::Isometry3d flange = tcp * m_model.flangeToTcp.inverse();
    const auto solutions = robot::inverseKinematics(robot::DhParameters::ur5(), flange);
    return robot::nearestSolution(solutions, readyJoints(), m_model.upper).has_value();
}

std::string SimulatedArm::resolve(const ObjectRef& ref, const std::optional<SceneNode>& node,
                                  std::string& error) const {
    if (ref.isPlaceholder()) {
        error = "the placeholder <" + ref.placeholder +
                "> is unresolved; a robot acts only on objects it can see";
        return {};
    }
    // A real arm moves to where perception saw the object; the simulator takes the object at
    // that point: the nearest by distance to its box, those of the category perception named
    // first, so a graph whose ids differ from the world's still works.
    if (node && node->position) {
        const Eigen::Vector3d p(node->position->x, node->position->y, node->position->z);
        std::string best;
        double bestDistance = 0.12;
        for (int pass = 0; pass < 2 && best.empty(); ++pass) {
            for (const auto& o : m_world.objects()) {
                if (pass == 0 && o.category != node->category) {
                    continue;
                }
                const double d = m_world.box(o.id).exteriorDistance(p);
                if (d < bestDistance) {
                    best = o.id;
                    bestDistance = d;
                }
            }
        }
        if (!best.empty()) {
            return best;
        }
        error = "nothing is within 12 cm of where perception saw " + ref.id;
        return {};
    }
    if (!m_world.find(ref.id)) {
        error = "the simulated world has no object \"" + ref.id + "\"";
        return {};
    }
    return ref.id;
}

PrimitiveResult SimulatedArm::execute(const PrimitiveRequest& request) {
    const Action& a = request.action;
    const std::string name = toText(a);
    if (m_stop.load()) {
        return {PrimitiveOutcome::Stopped, name + ": stopped before it started", 0.0, false};
    }
    if (const auto problems = a.problems(); !problems.empty()) {
        return failed(name + ": " + problems.front());
    }
    m_transitHeight = std::max(kTransitHeight, request.tallestTop.value_or(0.0) + kAboveTallest);
    std::string error;
    // A gripper places what it holds, whatever the plan calls it and wherever perception last
    // saw it (the graph of a plan run without looking again still shows the held object where
    // it was grasped; a held object out of view has no node at all; the detector may have
    // called the cup a padlock when it was grasped). Only a node of another category that is
    // another graspable object, still where it was seen, says the plan means something else.
    const std::string& held = m_world.held();
    bool placingHeld = a.primitive == Primitive::Place && !held.empty();
    if (placingHeld && a.object.id != held && request.object &&
        request.object->category != m_world.get(held).category) {
        std::string unused;
        const std::string other = resolve(a.object, request.object, unused);
        placingHeld = other.empty() || other == held || !m_world.is(other, "graspable");
    }
    const std::string object = placingHeld ? held : resolve(a.object, request.object, error);
    if (object.empty()) {
        return failed(name + ": " + error);
    }
    PrimitiveResult result;
    std::string target;
    if (a.primitive == Primitive::Place) {
        target = resolve(a.target, request.target, error);
        if (target.empty()) {
            return failed(name + ": " + error);
        }
    }
    // What the step may touch, on the world as it is before it, under the world's own names.
    Action resolved = a;
    resolved.object.id = object;
    resolved.target.id = target;
    m_clearance.reset();
    if (m_options.collisions) {
        m_clearance = clearanceFor(m_world, resolved);
    }
    m_planning = planningScene(request, resolved);
    switch (a.primitive) {
    case Primitive::Grasp:
        result = grasp(object);
        break;
    case Primitive::Place: {
        std::optional<Position3> aim = request.aim;
        if (a.spot && !aim) {
            // A step replayed on its own (a scene's solution, `render --apply`): no loop has
            // aimed it, so the arm aims it from the world it acts in, by the loop's own rule.
            std::string why;
            const auto p = aimPoint(*a.spot, worldGraph(m_world), object, target, &why);
            if (!p) {
                return failed(name + ": " + why);
            }
            aim = Position3{(*p)[0], (*p)[1], (*p)[2]};
        }
        result = place(object, *a.relation, target, aim);
        break;
    }
    case Primitive::Open:
    case Primitive::Close:
        result = openOrClose(object, a.primitive == Primitive::Open);
        break;
    }
    m_clearance.reset();
    m_planning.reset();
    if (result.injectedFailure) {
        result.injectedHarmless = effectHolds(a, object, target);
    }
    result.message = name + ": " + result.message;
    return result;
}

bool SimulatedArm::effectHolds(const Action& a, const std::string& object,
                               const std::string& target) const {
    switch (a.primitive) {
    case Primitive::Grasp:
        return m_world.held() == object;
    case Primitive::Place: {
        const Object* o = m_world.find(object);
        return o && m_world.held() != object &&
               (a.relation == PlaceRelation::In
                    ? o->placement.kind == Placement::Kind::In && o->placement.parent == target
                    : m_world.isOn(object, target));
    }
    case Primitive::Open:
        return m_world.isOpen(object);
    case Primitive::Close:
        return m_world.isClosed(object);
    }
    return false;
}

PrimitiveResult SimulatedArm::moveTool(const Eigen::Isometry3d& tcpInBase) {
    if (m_stop.load()) {
        return {PrimitiveOutcome::Stopped, "stopped before it started", 0.0, false};
    }
    Motion m;
    m.waypoints = {tcpInBase};
    m.gripper = {state().gripper};
    m.commitAt = 0;
    m.returnHome = false;
    m.transit = false;
    PrimitiveResult r = run(m, [] {});
    if (r.outcome == PrimitiveOutcome::Succeeded) {
        r.message = "the tool is at the pose";
    }
    return r;
}

std::optional<Eigen::Isometry3d> SimulatedArm::toolPose() const {
    return m_model.tcpPose(state().joints);
}

PrimitiveResult SimulatedArm::grasp(const std::string& id) {
    const Object& o = m_world.get(id);
    if (!m_world.held().empty()) {
        return failed("the gripper already holds " + m_world.held());
    }
    if (!m_world.is(id, "graspable")) {
        return failed("a " + o.category + " cannot be grasped");
    }
    if (onFloor(m_world, id)) {
        return failed(id + " lies on the floor, out of the arm's reach; pick it up by hand");
    }
    if (const auto cover = m_world.coverOn(id)) {
        return failed(id + " is under " + *cover + "; lift the " + *cover + " first");
    }
    if (const auto closed = m_world.closedContainerAround(id)) {
        const Object& c = m_world.get(*closed);
        if (c.openFraction > 0.0 && c.openFraction < 1.0) {
            char out[48];
            std::snprintf(out, sizeof out, "%.0f cm", c.openFraction * c.travel * 100);
            return failed(id + " is inside " + *closed + ", which is out only " + out +
                          ": the fingers cannot reach in; OPEN it the rest of the way");
        }
        return failed(id + " is inside the closed " + *closed);
    }
    const Eigen::Isometry3d pose = pitchedIfNeeded(id, graspPose(id));
    const Eigen::Isometry3d approach = pose * Eigen::Translation3d(0, 0, -kApproach);
    const bool slip = draw(m_options.graspFailureRate);
    std::string taken = id;
    if (!slip) {
        const auto neighbour = m_options.mishaps.wrongObject > 0
                                   ? neighbourOf(m_world, id, m_options.mishaps.neighbourReach)
                                   : std::nullopt;
        if (neighbour && mishap(m_options.mishaps.wrongObject)) {
            taken = *neighbour;
            if (m_clearance) {
                // Lifted is what the fingers took, out from beside what they were sent for.
                Action took = Action::grasp(ObjectRef::node(taken));
                m_clearance = clearanceFor(m_world, took);
                m_clearance->gripperMay.insert(id);
                m_clearance->heldMay.insert(id);
            }
        }
    }
    Motion m{{approach, pose, pose, approach}, {0.0, 0.0, 1.0, slip ? 0.0 : 1.0}, 2};
    std::string knocked; // what the hand brushed over on its way down
    PrimitiveResult r = run(m, [&] {
        if (!slip) {
            m_graspedAt = m_world.box(taken).center().head<2>();
            if (taken == id) {
                knocked = knockOverANeighbour(id);
            }
            const Eigen::AlignedBox3d lay = m_world.box(taken);
            m_world.pickUp(taken);
            // Held where the fingers closed on it: at its rim, off-centre. The neighbour taken
            // instead is caught by its edge nearest the fingers, and held by it.
            const Eigen::Vector2d tcp = pose.translation().head<2>();
            const Eigen::Vector2d caught =
                taken == id ? tcp : tcp.cwiseMax(lay.min().head<2>()).cwiseMin(lay.max().head<2>());
            m_world.find(taken)->placement.offset = m_graspedAt - caught;
        }
    });
    if (r.outcome == PrimitiveOutcome::Succeeded && slip) {
        r.outcome = PrimitiveOutcome::Failed;
        r.message = "the gripper closed without an object; " + id + " stays where it was";
        inject(r, FailureKind::GraspMiss, id + " stays where it was");
    } else if (r.outcome == PrimitiveOutcome::Succeeded) {
        // The gripper feels an object between its fingers, not which one it is.
        r.message = "holding " + id;
        if (taken != id) {
            inject(r, FailureKind::WrongObject, "the fingers took " + taken + " instead of " + id);
        } else if (!knocked.empty()) {
            inject(r, FailureKind::KnockedOver, knocked);
        }
    }
    return r;
}

PrimitiveResult SimulatedArm::dropOnTheWay(const std::string& id, const std::string& target,
                                           const Eigen::Isometry3d& approach) {
    // It slips while the arm carries it toward the target: it falls short of it, on the line
    // from where it was picked up, from the height it was carried at.
    const Eigen::Vector2d goal = approach.translation().head<2>();
    Eigen::Vector2d way = goal - m_graspedAt;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double angle = 2 * std::numbers::pi * u(m_mishapRng);
    if (way.norm() < 0.02) {
        way = Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
    const Mishaps& k = m_options.mishaps;
    const double shortBy = std::min(k.dropMin + (k.dropMax - k.dropMin) * u(m_mishapRng),
                                    std::max(way.norm() - 0.02, k.dropMin));
    const Eigen::Vector2d where = goal - shortBy * way.normalized();
    Eigen::Isometry3d at = approach;
    at.translation().head<2>() = where;
    const double bottom = at.translation().z() - m_world.get(id).extents().z() / 2;
    Landing landing;
    Motion m{{at, at}, {1.0, 0.0}, 1};
    PrimitiveResult r = run(m, [&] { landing = drop(m_world, id, where, bottom, way); });
    if (r.outcome != PrimitiveOutcome::Succeeded) {
        return r; // stopped first, or out of reach: still held
    }
    r.outcome = PrimitiveOutcome::Failed;
    r.message =
        "the gripper lost " + id + " on the way to " + target + " (the fingers closed on nothing)";
    inject(r, FailureKind::Drop, id + " slipped out and landed " + landing.where);
    return r;
}

std::string SimulatedArm::letGoOffSpot(const std::string& id, Placement::Kind kind,
                                       const std::string& target, const Eigen::Vector2d& spot) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Mishaps& k = m_options.mishaps;
    const double angle = 2 * std::numbers::pi * u(m_mishapRng);
    const double off = k.offsetMin + (k.offsetMax - k.offsetMin) * u(m_mishapRng);
    return letGoOff(m_world, id, kind, target, spot,
                    off * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
}

SceneGraph SimulatedArm::worldGraph(const World& world) {
    SceneGraph g;
    for (const Object& o : world.objects()) {
        if (o.placement.kind == Placement::Kind::Held) {
            continue;
        }
        const Eigen::AlignedBox3d b = world.box(o.id);
        SceneNode n;
        n.id = o.id;
        n.category = o.category;
        n.position = Position3{b.center().x(), b.center().y(), b.center().z()};
        n.size = extentToMm(b.sizes().x(), b.sizes().y(), b.sizes().z());
        g.nodes.push_back(std::move(n));
        if (o.placement.kind == Placement::Kind::On || o.placement.kind == Placement::Kind::In) {
            g.edges.push_back(
                {o.id, o.placement.kind == Placement::Kind::On ? Relation::On : Relation::Inside,
                 o.placement.parent});
        }
    }
    return g;
}

std::optional<PrimitiveResult> SimulatedArm::placeRefusal(const std::string& id,
                                                          PlaceRelation relation,
                                                          const std::string& target) {
    const Object& t = m_world.get(target);
    if (m_world.held().empty()) {
        return failed("the gripper holds nothing; GRASP " + id + " first");
    }
    if (m_world.held() != id) {
        return failed("the gripper holds " + m_world.held() + ", not " + id);
    }
    if (target == id) {
        return failed("cannot place " + id + " in or on itself");
    }
    const bool in = relation == PlaceRelation::In;
    if (in && !m_world.is(target, "container")) {
        return failed("a " + t.category + " is not a container; PLACE " + id + " on it instead");
    }
    if (in && t.isOpenable() && !t.open) {
        // Stuck part way: what the hand holds goes in only where the gap takes it and the
        // fingers beside it.
        const Eigen::Vector3d e = m_world.get(id).extents();
        const double gap = t.travel * t.openFraction;
        if (t.openFraction <= 0.0 || gap < std::min(e.x(), e.y()) + kFingerRoom) {
            if (t.openFraction <= 0.0) {
                return failed(target + " is closed; OPEN it first");
            }
            char cm[96];
            std::snprintf(cm, sizeof cm, "%.0f cm (it stuck part way), too narrow for %s",
                          gap * 100, id.c_str());
            return failed(target + " is open only " + cm + "; OPEN it the rest of the way first");
        }
    }
    // On a table or a shelf, and on anything else whose top is large enough (a bowl, a box):
    // freeSpot finds whether the object fits there. A ball has no top.
    if (!in && !m_world.is(target, "surface") && !m_world.is(id, "cover") &&
        t.shape == Shape::Sphere) {
        return failed("a " + t.category + " has no flat top to put things on");
    }
    if (const auto closed = m_world.closedContainerAround(target)) {
        return failed(target + " is inside the closed " + *closed);
    }
    return std::nullopt;
}

SimulatedArm::Motion SimulatedArm::placeMotion(const Eigen::Isometry3d& p) {
    const Eigen::Isometry3d before = p * Eigen::Translation3d(0, 0, -kApproach);
    return Motion{{before, p, p, before}, {1.0, 1.0, 0.0, 0.0}, 2};
}

std::optional<SimulatedArm::PlaceSpot>
SimulatedArm::choosePlaceSpot(const std::string& id, PlaceRelation relation,
                              const std::string& target, const std::optional<Position3>& aim) {
    const Object& t = m_world.get(target);
    const bool in = relation == PlaceRelation::In;
    const auto kind = in ? Placement::Kind::In : Placement::Kind::On;
    const bool roof = in && t.isOpenable() && t.mechanism != Mechanism::Drawer;
    // Aimed at a spot (left of the plate): the free place nearest it, the lanes before and
    // behind other objects allowed (in front of the bowl may be what was asked).
    Eigen::Vector2d prefer(0, 0);
    if (aim) {
        const Eigen::Vector3d c = (in ? m_world.interior(target) : m_world.box(target)).center();
        prefer = Eigen::Vector2d(aim->x - c.x(), aim->y - c.y());
    }
    auto spot = m_world.freeSpot(id, kind, target, prefer, !aim);
    if (!spot && in && !roof) {
        spot = laidDownSpot(id, kind, target, prefer, !aim);
    }
    if (!spot) {
        return std::nullopt;
    }
    // Where the object's centre will be, which is where the TCP holds it.
    const Object& o = m_world.get(id);
    Eigen::AlignedBox3d region = in ? m_world.interior(target) : m_world.box(target);
    const Eigen::Vector3d c = region.center();
    const double bottom = in ? region.min().z() : region.max().z();
    // The TCP holds it where it was taken: at its centre, or off it at its rim.
    const Eigen::Vector2d held = o.placement.kind == Placement::Kind::Held
                                     ? o.placement.offset
                                     : Eigen::Vector2d::Zero().eval();
    auto motionOf = [](const Eigen::Isometry3d& p) {
        return placeMotion(p);
    };
    // Each spot's pose chosen once, and whether the arm gets there clear found once: a tilt
    // is chosen by planning the way there, and the way is not planned again.
    struct Choice {
        Eigen::Vector2d at;
        Eigen::Isometry3d pose;
        std::optional<bool> reachable;
    };
    auto choose = [&](const Eigen::Vector2d& s) -> Choice {
        const Eigen::Vector3d centre(c.x() + s.x() - held.x(), c.y() + s.y() - held.y(),
                                     bottom + o.extents().z() / 2);
        if (!roof) {
            return {s, topDown(centre, wristTurn(o)), std::nullopt};
        }
        // Put in from the front: level, else tilted down as a grasp there is (pitchedIfNeeded).
        for (const double pitch : kFrontPitches) {
            const Eigen::Isometry3d p = fromFront(centre, pitch);
            if (canReach(p) && canReach(p * Eigen::Translation3d(0, 0, -kApproach)) &&
                motionClear(motionOf(p))) {
                return {s, p, true};
            }
        }
        return {s, fromFront(centre, kFrontPitches[0]), false}; // tried first, and failed
    };
    std::deque<Choice> chosen; // references stay valid as it grows
    auto choiceAt = [&](const Eigen::Vector2d& s) -> Choice& {
        for (Choice& ch : chosen) {
            if (ch.at == s) {
                return ch;
            }
        }
        chosen.push_back(choose(s));
        return chosen.back();
    };
    auto poseAt = [&](const Eigen::Vector2d& s) {
        return choiceAt(s).pose;
    };
    auto reachable = [&](const Eigen::Vector2d& s) {
        Choice& ch = choiceAt(s);
        if (!ch.reachable) {
            ch.reachable = canReach(ch.pose) &&
                           canReach(ch.pose * Eigen::Translation3d(0, 0, -kApproach)) &&
                           motionClear(motionOf(ch.pose));
        }
        return *ch.reachable;
    };
    // Not aimed anywhere: the free place nearest the middle that the arm reaches without
    // touching anything on the way and that keeps out of the way of a drawer's or door's
    // opening, nearer the robot when the middle's nearest free place is at the far edge of a
    // crowded table or beside a dresser the wrist would hit; failing that, one it reaches.
    auto clearOfOpenings = [&](const Eigen::Vector2d& s) {
        return in || !inAnOpeningsWay(m_world, target, c.head<2>() + s, o.extents());
    };
    // Nearer the robot and to either side of the middle: the first free place that will do.
    auto nearer = [&](bool keepOut) -> std::optional<Eigen::Vector2d> {
        const Eigen::Vector2d toRobot = -c.head<2>().normalized();
        const Eigen::Vector2d across(-toRobot.y(), toRobot.x());
        for (double r : {0.1, 0.2, 0.3}) {
            for (double side : {0.0, 0.15, -0.15, 0.3, -0.3}) {
                const auto other =
                    m_world.freeSpot(id, kind, target, r * toRobot + side * across, true);
                if (other && (!keepOut || clearOfOpenings(*other)) && reachable(*other)) {
                    return other;
                }
            }
        }
        return std::nullopt;
    };
    if (!aim && !(reachable(*spot) && clearOfOpenings(*spot))) {
        if (const auto other = nearer(true)) {
            spot = other;
        } else if (!reachable(*spot)) {
            spot = nearer(false).value_or(*spot);
        }
    }
    return PlaceSpot{*spot, poseAt(*spot)};
}

PrimitiveResult SimulatedArm::place(const std::string& id, PlaceRelation relation,
                                    const std::string& target,
                                    const std::optional<Position3>& aim) {
    if (auto refused = placeRefusal(id, relation, target)) {
        return *refused;
    }
    const bool in = relation == PlaceRelation::In;
    const Object& t = m_world.get(target);
    const auto kind = in ? Placement::Kind::In : Placement::Kind::On;
    const bool roof = in && t.isOpenable() && t.mechanism != Mechanism::Drawer;
    const Pose heldPose = m_world.get(id).pose;
    const double heldYaw = m_world.get(id).yaw;
    const auto chosen = choosePlaceSpot(id, relation, target, aim);
    if (!chosen) {
        return failed("no room for " + id + (in ? " in " : " on ") + target);
    }
    const Eigen::Vector2d spot = chosen->spot;
    const Eigen::Isometry3d pose = chosen->pose;
    const Eigen::Isometry3d approach = pose * Eigen::Translation3d(0, 0, -kApproach);
    if (mishap(m_options.mishaps.drop) && canReach(approach)) {
        return dropOnTheWay(id, target, approach);
    }
    // A PLACE let go off its spot is not felt by the arm: it reports what it meant to do.
    const bool off = !roof && mishap(m_options.mishaps.placeOffset);
    std::string offBy;
    PrimitiveResult r = run(placeMotion(pose), [&] {
        if (off) {
            offBy = letGoOffSpot(id, kind, target, spot);
        } else {
            m_world.putDown(id, kind, target, spot);
        }
    });
    if (r.outcome != PrimitiveOutcome::Succeeded && m_world.held() == id) {
        m_world.find(id)->pose = heldPose; // stopped or out of reach: held as it was
        m_world.find(id)->yaw = heldYaw;
    }
    if (r.outcome == PrimitiveOutcome::Succeeded) {
        r.message = id + (in ? " is in " : " is on ") + target;
        if (heldPose == Pose::Upright && m_world.get(id).lying()) {
            r.message += ", laid on its side (it does not fit standing)";
        }
        if (off) {
            inject(r, FailureKind::PlaceOffset, offBy);
        }
    }
    return r;
}

PrimitiveResult SimulatedArm::openOrClose(const std::string& id, bool open) {
    const Object& o = m_world.get(id);
    const char* verb = open ? "OPEN" : "CLOSE";
    if (!o.isOpenable()) {
        return failed("a " + o.category + " does not open or close");
    }
    if (open ? o.open : m_world.isClosed(id)) {
        return failed(id + " is already " + (open ? "open" : "closed"));
    }
    if (!m_world.held().empty()) {
        return failed("the gripper holds " + m_world.held() + "; " + verb +
                      " needs an empty gripper");
    }
    if (open) {
        const Eigen::AlignedBox3d swept = m_world.sweptRegion(id);
        for (const auto& other : m_world.objects()) {
            if (other.id == id || other.id == o.partOf || m_world.isIn(other.id, id) ||
                other.placement.kind == Placement::Kind::Held) {
                continue;
            }
            const Eigen::AlignedBox3d b = m_world.box(other.id);
            const Eigen::AlignedBox3d overlap = b.intersection(swept);
            if (!overlap.isEmpty() && overlap.sizes().minCoeff() > 1e-3) {
                return failed(other.id + " stands in front of " + id + " and blocks it");
            }
        }
    }
    // The handle: the middle of a drawer's front, or the free edge of a door.
    Object shut = o;
    shut.openFraction = 0.0;
    const Eigen::AlignedBox3d b = m_world.box(id);
    std::vector<Eigen::Isometry3d> path;
    // A drawer pulled may catch on its runners part way (the lab's mishap).
    const double stuckAt = open && o.mechanism == Mechanism::Drawer ? stuckFraction(o) : 1.0;
    if (o.mechanism == Mechanism::Drawer) {
        // From where its handle is now (all the way in, or stuck part way) to its end.
        const double closedFront = b.min().x() + o.travel * o.openFraction;
        const Eigen::Vector3d closedHandle(closedFront - 0.01, b.center().y(), b.center().z());
        const Eigen::Vector3d now = closedHandle - Eigen::Vector3d(o.travel * o.openFraction, 0, 0);
        const Eigen::Vector3d end =
            closedHandle - Eigen::Vector3d(open ? o.travel * stuckAt : 0.0, 0, 0);
        path = {fromFront(now), fromFront(end)};
    } else {
        const double side = o.mechanism == Mechanism::DoorHingeLeft ? 1.0 : -1.0; // hinge at +y
        const double hingeY = side > 0 ? b.max().y() : b.min().y();
        const double reach = b.sizes().y() - 0.04;
        const Eigen::Vector3d hinge(b.min().x(), hingeY, b.center().z());
        for (int i = 0; i <= 4; ++i) {
            const double angle = (open ? i : 4 - i) * (std::numbers::pi / 2) / 4;
            // Closed, the handle lies along the front face away from the hinge; the door
            // swings toward the robot (-x).
            const Eigen::Vector3d arm(-std::sin(angle), -side * std::cos(angle), 0.0);
            Eigen::Isometry3d pose = fromFront(hinge + reach * arm + Eigen::Vector3d(-0.01, 0, 0));
            pose.linear() =
                Eigen::AngleAxisd(side * angle, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                pose.linear();
            path.push_back(pose);
        }
    }
    const bool slip = open && draw(m_options.openFailureRate);
    // Handles are approached and left vertically: backing out along the tool would put the
    // wrist inside the arm's own base near the table's front edge.
    const Eigen::Translation3d above(0, 0, kApproach);
    Motion m;
    m.waypoints.push_back(above * path.front());
    m.gripper.push_back(0.0);
    m.waypoints.push_back(path.front());
    m.gripper.push_back(0.0);
    m.waypoints.push_back(path.front());
    m.gripper.push_back(1.0);
    for (std::size_t i = 1; i < path.size(); ++i) {
        m.waypoints.push_back(path[i]);
        m.gripper.push_back(1.0);
    }
    m.commitAt = m.waypoints.size() - 1;
    m.waypoints.push_back(path.back());
    m.gripper.push_back(0.0);
    m.waypoints.push_back(above * path.back());
    m.gripper.push_back(0.0);
    PrimitiveResult r = run(m, [&] {
        if (!slip) {
            m_world.setOpenFraction(id, open ? stuckAt : 0.0);
        }
    });
    if (r.outcome == PrimitiveOutcome::Succeeded && slip) {
        r.outcome = PrimitiveOutcome::Failed;
        r.message = "the handle slipped; " + id + " stays closed";
        inject(r, FailureKind::HandleSlip, id + " stays closed");
    } else if (r.outcome == PrimitiveOutcome::Succeeded) {
        r.message = id + (open ? " is open" : " is closed");
        if (stuckAt < 1.0) { // the arm pulled until the drawer would come no farther
            char cm[96];
            std::snprintf(cm, sizeof cm, " stuck %.0f cm out, %.0f %% of its travel",
                          o.travel * stuckAt * 100, stuckAt * 100);
            inject(r, FailureKind::DrawerStuck, id + cm);
        }
        // A door let go before its detent holds swings shut behind the gripper, unseen by it.
        if (open && o.mechanism != Mechanism::Drawer && mishap(m_options.mishaps.doorSwingsBack)) {
            m_world.setOpen(id, false);
            inject(r, FailureKind::DoorSwingsBack, id + " swung shut when let go");
        }
    }
    return r;
}

SimulatedArm::Motion SimulatedArm::withTransit(const Motion& m) const {
    Motion out = m;
    out.via.assign(m.waypoints.size(), false);
    if (!m.transit || m.waypoints.empty()) {
        return out;
    }
    // A line of poses from `p` straight up to the transit height, nearest `p` first: above the
    // tallest thing the scene graph shows where the arm reaches that high, else at the transit
    // height. Only a top-down approach: one from the front (a handle, a shelf) keeps its height.
    auto line = [&](const Eigen::Isometry3d& p) {
        std::vector<Eigen::Isometry3d> poses;
        for (const double z : {m_transitHeight, kTransitHeight}) {
            if (p.linear().col(2).z() > -0.9 || p.translation().z() >= z - 0.02) {
                continue;
            }
            Eigen::Isometry3d t = p;
            t.translation().z() = z;
            if (!canReach(t)) {
                continue;
            }
            const int steps = static_cast<int>(std::ceil((z - p.translation().z()) / kViaSpacing));
            for (int i = 1; i < steps; ++i) {
                Eigen::Isometry3d v = p;
                v.translation().z() += (z - p.translation().z()) * i / steps;
                poses.push_back(v);
            }
            poses.push_back(t);
            break;
        }
        return poses;
    };
    const std::vector<Eigen::Isometry3d> in = line(m.waypoints.front());
    for (const Eigen::Isometry3d& v : in) { // highest first, down onto the first waypoint
        out.waypoints.insert(out.waypoints.begin(), v);
        out.gripper.insert(out.gripper.begin(), m.gripper.front());
        out.via.insert(out.via.begin(), false);
        ++out.commitAt;
    }
    // The descent's poses but its top are passed through.
    for (std::size_t i = 1; i < in.size(); ++i) {
        out.via[i] = true;
    }
    if (m.returnHome) {
        const std::vector<Eigen::Isometry3d> up = line(m.waypoints.back());
        for (std::size_t i = 0; i < up.size(); ++i) {
            out.waypoints.push_back(up[i]);
            out.gripper.push_back(m.gripper.back());
            out.via.push_back(i + 1 < up.size());
        }
    }
    return out;
}

std::optional<SimulatedArm::Plan> SimulatedArm::solve(const Motion& motion,
                                                      const robot::JointVector* first,
                                                      std::string& error) const {
    // Plan every configuration first: if any waypoint is out of reach, nothing moves.
    Plan out;
    robot::JointVector previous = state().joints;
    const bool fromPark = parked();
    if (fromPark) {
        previous = readyJoints(); // the motion's poses are planned from the ready pose
    }
    const robot::DhParameters dh = robot::DhParameters::ur5();
    for (std::size_t i = 0; i < motion.waypoints.size(); ++i) {
        const Eigen::Isometry3d flange = motion.waypoints[i] * m_model.flangeToTcp.inverse();
        const std::vector<robot::JointVector> solutions = robot::inverseKinematics(dh, flange);
        const auto q = i == 0 && first
                           ? std::optional(*first)
                           : robot::elbowUpSolution(dh, solutions, previous, m_model.upper);
        if (!q) {
            // The digital twin reads these two phrasings as "unreachable" (digitaltwin.cpp).
            const Eigen::Vector3d p = motion.waypoints[i].translation();
            char where[96];
            std::snprintf(where, sizeof where, "(%.2f, %.2f, %.2f)", p.x(), p.y(), p.z());
            error = std::string("the pose at ") + where +
                    (solutions.empty() ? " is out of the arm's reach"
                                       : " is beyond the arm's joint limits");
            return std::nullopt;
        }
        out.configs.push_back(*q);
        previous = *q;
    }
    out.gripper = motion.gripper;
    out.via = motion.via;
    // From the parked pose and back to it, through the ready pose above the table: a swing
    // straight from beside the base would sweep the arm through what stands at the table's
    // sides (the digital twin sees it).
    out.commitAt = motion.commitAt;
    if (fromPark) {
        out.configs.insert(out.configs.begin(), readyJoints());
        out.gripper.insert(out.gripper.begin(), state().gripper);
        out.via.insert(out.via.begin(), false);
        ++out.commitAt;
    }
    if (motion.returnHome) {
        out.configs.push_back(readyJoints());
        out.gripper.push_back(out.gripper.empty() ? 0.0 : out.gripper.back());
        out.configs.push_back(homeJoints());
        out.gripper.push_back(out.gripper.back());
        out.via.insert(out.via.end(), 2, false);
    }
    return out;
}

std::optional<PlanningScene> SimulatedArm::planningScene(const PrimitiveRequest& request,
                                                         const Action& resolved) const {
    if (m_options.dryRun) {
        return std::nullopt;
    }
    if (!request.scene) {
        // Driven directly (a test, a scene's solution replayed): the arm plans on its world.
        return planningSceneOf(m_world, panelsOf(m_world), resolved);
    }
    // In the loop: on the scene graph the step was planned on, under its names, as the UR5
    // would. A graph the twin cannot build is no reason to stop: then no route is planned.
    try {
        const Action& a = request.action;
        const std::string holding =
            m_world.held().empty()
                ? std::string()
                : (a.primitive == Primitive::Place ? a.object.id : std::string());
        std::vector<DoorPanel> panels;
        const World believed =
            worldFromGraph(*request.scene, m_world.knowledge(), holding, nullptr, &panels);
        PlanningScene scene = planningSceneOf(believed, panels, a);
        if (!request.keepClearOf.empty()) {
            widen(scene, request.keepClearOf, kWiderOfWhatWasMet);
        }
        return scene;
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

bool SimulatedArm::parked() const {
    const robot::JointVector q = state().joints;
    for (std::size_t j = 0; j < 6; ++j) {
        if (std::abs(q[j] - homeJoints()[j]) >= 1e-6) {
            return false;
        }
    }
    return true;
}

std::optional<SimulatedArm::Plan> SimulatedArm::plan(const Motion& planned, std::string& error,
                                                     bool* roomToSpare) const {
    const Motion motion = withTransit(planned);
    auto out = solve(motion, nullptr, error);
    if (!out || !m_planning || m_options.dryRun || motion.waypoints.empty()) {
        return out;
    }
    // The first choice, checked against the scene the step was planned on and mended where it
    // meets something (robot/sim/route.h); else the first pose by another of the arm's
    // solutions; else the first choice as it was (the arm will meet what is in the way). With
    // room to spare first (the graph is a camera's), then without.
    const robot::JointVector start = state().joints;
    const robot::JointVector from = parked() ? readyJoints() : start;
    std::vector<robot::JointVector> others;
    const robot::DhParameters dh = robot::DhParameters::ur5();
    for (const robot::JointVector& s :
         robot::inverseKinematics(dh, motion.waypoints.front() * m_model.flangeToTcp.inverse())) {
        if (const auto q = robot::nearestSolution({s}, from, m_model.upper);
            q && *q != out->configs[parked() ? 1 : 0]) {
            others.push_back(*q);
        }
    }
    std::sort(others.begin(), others.end(), [&](const auto& x, const auto& y) {
        return jointDistance(x, from) < jointDistance(y, from);
    });
    for (const double margin : {kPlanningMargin, 0.0}) {
        const Router router(m_model, *m_planning, margin);
        if (roomToSpare) {
            *roomToSpare = margin > 0.0;
        }
        if (Plan mended = *out; router.mend(start, mended)) {
            return mended;
        }
        for (const robot::JointVector& q : others) {
            std::string unused;
            if (auto alt = solve(motion, &q, unused); alt && router.mend(start, *alt)) {
                return alt;
            }
        }
    }
    if (roomToSpare) {
        *roomToSpare = false;
    }
    return out;
}

bool SimulatedArm::motionClear(const Motion& motion) const {
    if (!m_planning) {
        return true;
    }
    std::string error;
    bool roomToSpare = false;
    const auto p = plan(motion, error, &roomToSpare);
    // Up to the gripper's act, in the scene the step was planned on, with room to spare for a
    // graph a little off the truth: the way there is what a spot decides (the arm chooses by
    // what it believes, as the UR5 would). A plan mended clear with that room needs no second
    // look.
    return p &&
           (roomToSpare ||
            Router(m_model, *m_planning, kPlanningMargin).clear(state().joints, *p, p->commitAt));
}

PrimitiveResult SimulatedArm::run(const Motion& motion, const std::function<void()>& commit) {
    std::string error;
    const auto planned = plan(motion, error);
    if (!planned) {
        return failed(error);
    }
    const std::vector<robot::JointVector>& configs = planned->configs;
    const std::vector<double>& gripper = planned->gripper;
    const std::size_t commitAt = planned->commitAt;
    if (m_options.dryRun) {
        // Planned through inverse kinematics like any motion, its effect applied at once.
        commit();
        m_trajectory.clear();
        publish(configs.back(), gripper.back());
        return {PrimitiveOutcome::Succeeded, {}, 0.0, false};
    }

    m_trajectory.clear();
    m_trajectory.reserve(256);
    CollisionScene scene = CollisionScene::of(m_world, panelsOf(m_world));
    std::array<Eigen::Isometry3d, 8> checked = m_model.linkPoses(state().joints);
    double t = 0.0;
    robot::JointVector from = state().joints;
    double gripperFrom = state().gripper;
    m_trajectory.push_back({0.0, from, gripperFrom});
    const auto started = std::chrono::steady_clock::now();
    bool committed = false;
    for (std::size_t seg = 0; seg < configs.size(); ++seg) {
        const robot::JointVector& to = configs[seg];
        double span = 0.0;
        for (std::size_t j = 0; j < 6; ++j) {
            span = std::max(span, std::abs(to[j] - from[j]));
        }
        const bool gripperMoves = std::abs(gripper[seg] - gripperFrom) > 1e-9;
        // A pose passed through on a line takes no pause of its own.
        const bool via = seg < planned->via.size() && planned->via[seg];
        const double least = gripperMoves ? 0.4 : (via ? 0.0 : 0.2);
        const double duration = std::max(least, span / std::max(m_options.jointSpeed, 1e-3));
        const int samples = std::max(2, static_cast<int>(std::ceil(duration * kSampleRate)));
        for (int k = 1; k <= samples; ++k) {
            if (m_stop.load()) {
                return {PrimitiveOutcome::Stopped,
                        committed ? "stopped after the gripper acted; the arm halted there"
                                  : "stopped; nothing in the scene changed",
                        t, false};
            }
            const double s = smoothStep(static_cast<double>(k) / samples);
            robot::JointVector q;
            for (std::size_t j = 0; j < 6; ++j) {
                q[j] = from[j] + (to[j] - from[j]) * s;
            }
            const double g = gripperFrom + (gripper[seg] - gripperFrom) * s;
            const std::array<Eigen::Isometry3d, 8> poses = m_model.linkPoses(q);
            if (m_clearance && (k == samples || movedSince(poses, checked))) {
                checked = poses;
                const std::vector<Contact> c = contactsAt(poses, scene, *m_clearance, true);
                if (!c.empty()) {
                    return protectiveStop(c.front(), m_trajectory.back().joints, q, t);
                }
            }
            t += duration / samples;
            publish(q, g, poses[7]);
            m_trajectory.push_back({t, q, g});
            pace(started, t);
        }
        from = to;
        gripperFrom = gripper[seg];
        if (seg == commitAt && !committed) {
            commit();
            committed = true;
            // What the gripper took is carried from now on; a door opened is in the way.
            scene = CollisionScene::of(m_world, panelsOf(m_world));
            publish(from, gripperFrom);
        }
    }
    return {PrimitiveOutcome::Succeeded, {}, t, false};
}

void SimulatedArm::pace(std::chrono::steady_clock::time_point started, double t) const {
    if (m_options.timeScale <= 0.0) {
        return;
    }
    // Sleep in short slices so a stop is seen within 10 ms.
    const auto due = started + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::duration<double>(t * m_options.timeScale));
    while (!m_stop.load() && std::chrono::steady_clock::now() < due) {
        const auto left = due - std::chrono::steady_clock::now();
        std::this_thread::sleep_for(
            std::min<std::chrono::nanoseconds>(std::chrono::milliseconds(10), left));
    }
}

PrimitiveResult SimulatedArm::protectiveStop(const Contact& contact, const robot::JointVector& from,
                                             const robot::JointVector& at, double t) {
    // What stands free is pushed the way the arm was going, a few centimetres, and falls where
    // it falls; furniture, a drawer or a door takes the blow.
    const Eigen::Vector3d tcp = m_model.tcpPose(at).translation();
    char where[80];
    std::snprintf(where, sizeof where, " with the TCP at (%.3f, %.3f, %.3f)", tcp.x(), tcp.y(),
                  tcp.z());
    std::string aftermath = contact.part + " touched " + contact.object + where;
    Eigen::Vector3d push = tcp - m_model.tcpPose(from).translation();
    if (push.head<2>().norm() < 1e-6 && m_world.find(contact.object)) {
        push = m_world.box(contact.object).center() - tcp;
    }
    aftermath += pushedBy(m_world, contact.object, push.head<2>());
    // Backed off the way it came, the gripper as it is: where the motion started.
    const auto started = std::chrono::steady_clock::now();
    const double gripper = state().gripper;
    double back = 0.0;
    for (auto it = m_trajectory.rbegin(); it != m_trajectory.rend() && !m_stop.load(); ++it) {
        back += 1.0 / kSampleRate;
        publish(it->joints, gripper);
        pace(started, back);
    }
    char when[64];
    std::snprintf(when, sizeof when, "%.1f s into the motion", t);
    PrimitiveResult r{PrimitiveOutcome::Failed,
                      std::string("protective stop: the arm met resistance ") + when +
                          " and stopped; it backed off the way it came",
                      t + back, false};
    r.stoppedAt = at;
    r.contactDetail = aftermath;
    return r;
}

} // namespace evlm::sim
