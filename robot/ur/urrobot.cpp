#include "robot/ur/urrobot.h"

#include "engine/knowledgebase.h"
#include "robot/ur/primary.h"

#include <QLoggingCategory>

#include <algorithm>
#include <cmath>
#include <cstdio>

// The driver's log (urdriver.cpp defines it): the primitives refused or parked.
Q_DECLARE_LOGGING_CATEGORY(lcUr)

namespace evlm::ur {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

std::string where(const Eigen::Vector3d& p) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
    return buf;
}

/// The gripper pointing straight down (tool z = -z of the base), turned `turn` radians about
/// the vertical.
Eigen::Isometry3d topDown(const Eigen::Vector3d& p, double turn = 0.0) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = (Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
    pose.translation() = p;
    return pose;
}

/// How far the wrist turns for the fingers (closing along the tool's y) to close across what
/// the scene graph sees lying (SceneNode::lyingAxis, degrees from +x): within a quarter turn
/// either way. Zero for what stands.
double wristTurnFor(const SceneNode& n) {
    if (!n.lyingAxis)
        return 0.0;
    return robot::acrossTurn(*n.lyingAxis * M_PI / 180.0);
}

/// The gripper pointing away from the robot (tool z = +x of the base), for drawer handles.
Eigen::Isometry3d fromFront(const Eigen::Vector3d& p) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d r;
    r.col(0) = Eigen::Vector3d(0, 0, -1);
    r.col(1) = Eigen::Vector3d(0, 1, 0);
    r.col(2) = Eigen::Vector3d(1, 0, 0);
    pose.linear() = r;
    pose.translation() = p;
    return pose;
}

/// The gripper pointing into a door that has turned by `angle` about z.
Eigen::Isometry3d fromFrontTurned(const Eigen::Vector3d& p, double angle) {
    Eigen::Isometry3d pose = fromFront(p);
    pose.linear() =
        Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix() * pose.linear();
    return pose;
}

Eigen::Isometry3d raised(Eigen::Isometry3d pose, double height) {
    pose.translation().z() += height;
    return pose;
}

Eigen::Vector3d centreOf(const SceneNode& n) {
    return {n.position->x, n.position->y, n.position->z};
}

/// How far a handle's middle lies in front of the door's hinge line (the door's thickness
/// and half the handle's).
constexpr double kHandleStandOff = 0.03;
/// A shelf's floor is this far above the cabinet's bottom; what is put in clears it by as much.
constexpr double kShelfClearance = 0.015;
constexpr double kReleaseClearance = 0.005; ///< between what is let go and what it lands on

} // namespace

namespace {

/// Where perception saw the node's handle (SceneNode::handle).
std::optional<Eigen::Vector3d> handleOf(const SceneNode& node) {
    if (!node.handle)
        return std::nullopt;
    return Eigen::Vector3d(node.handle->x, node.handle->y, node.handle->z);
}

/// The node's measured extents (SceneNode::size) as a vector.
std::optional<Eigen::Vector3d> sizeOf(const SceneNode& node) {
    if (!node.size)
        return std::nullopt;
    return Eigen::Vector3d(node.size->x, node.size->y, node.size->z);
}

} // namespace

UrRobot::UrRobot(UrRobotOptions options)
    : m_options(std::move(options))
    , m_driver(m_options) {}

UrRobot::~UrRobot() = default;

std::string UrRobot::description() const {
    return "UR5 at " + m_options.host;
}

std::optional<std::string> UrRobot::poseProblem(const Eigen::Isometry3d& tcp) const {
    const Eigen::Vector3d p = tcp.translation();
    if (!p.allFinite())
        return "a pose that is not a number";
    if (!m_options.workspace.box.contains(p))
        return "the pose " + where(p) + " is outside the workspace box " +
               where(m_options.workspace.box.min()) + " .. " + where(m_options.workspace.box.max());
    if (p.z() < m_options.workspace.tableZ + m_options.workspace.tableClearance)
        return "the pose " + where(p) + " is below the table plane (z " +
               std::to_string(m_options.workspace.tableZ) + " m) plus its clearance";
    const Eigen::Isometry3d flange = tcp * m_options.flangeToTcp.inverse();
    if (robot::inverseKinematics(m_options.dh, flange).empty())
        return "the pose " + where(p) + " is out of the UR5's reach";
    return std::nullopt;
}

std::optional<PrimitiveResult>
UrRobot::checkPoses(const std::string& what, const std::vector<Eigen::Isometry3d>& poses) const {
    for (const Eigen::Isometry3d& p : poses)
        if (const auto problem = poseProblem(p))
            return primitiveResult(PrimitiveOutcome::Failed, what + ": not sent, " + *problem, 0);
    return std::nullopt;
}

ProgramBuilder UrRobot::newProgram(const std::string& kind) {
    ProgramBuilder p = m_driver.newProgram(kind);
    const RtdeState s = m_driver.controllerState();
    std::copy(s.q.begin(), s.q.end(), m_programStart.begin());
    if (m_fromPark) {
        // The first motion of a primitive leaves the park pose through the ready pose, and its
        // configurations are chosen from there, as the simulated arm's are.
        p.moveJoints(m_options.ready);
        m_programStart = m_options.ready;
        m_fromPark = false;
    }
    return p;
}

std::optional<Eigen::Isometry3d> UrRobot::transitAbove(const Eigen::Isometry3d& pose) const {
    // A top-down pose, or one from the front (a handle, a shelf): the arm comes down to it from
    // straight above, so the joint motion that brings it there ends above the tallest thing the
    // scene graph shows (where that is in reach, else at the transit height) and never sweeps
    // through what the hand reaches into (a joint move from the ready pose to a pose in front
    // of a fridge swings the forearm over the fridge's roof). A pose from the front keeps its
    // distance from the front it faces: it rises in front of it.
    const double toolZ = pose.linear().col(2).z();
    const bool topDown = toolZ < -0.9, fromTheFront = std::abs(toolZ) < 0.1;
    for (const double z : {m_transitZ, m_options.workspace.tableZ + m_options.transitHeight}) {
        if ((!topDown && !fromTheFront) || pose.translation().z() >= z - 0.02)
            continue;
        Eigen::Isometry3d t = pose;
        t.translation().z() = z;
        if (!poseProblem(t))
            return t;
    }
    return std::nullopt;
}

void UrRobot::reachFirst(ProgramBuilder& program, const Eigen::Isometry3d& first) {
    // The configuration at the pose itself: elbow up, nearest where the program starts. The
    // transit above it is taken in the same branch (the solution nearest that one), so the
    // straight line down keeps it: in front of a fridge another branch of the raised pose
    // brings the forearm down onto the table.
    auto solve = [&](const Eigen::Isometry3d& tcp) {
        return robot::inverseKinematics(m_options.dh, tcp * m_options.flangeToTcp.inverse());
    };
    const auto atFirst =
        robot::elbowUpSolution(m_options.dh, solve(first), m_programStart, robot::ur5JointLimits());
    const auto transit = transitAbove(first);
    std::optional<robot::JointVector> q = atFirst;
    if (transit) {
        q = atFirst ? robot::nearestSolution(solve(*transit), *atFirst, robot::ur5JointLimits())
                    : robot::elbowUpSolution(m_options.dh, solve(*transit), m_programStart,
                                             robot::ur5JointLimits());
    }
    if (q)
        program.moveJoints(*q);
    else
        program.moveJointsTo(transit.value_or(first)); // the controller's choice (in reach)
    if (transit)
        program.moveLinearTo(first);
}

void UrRobot::leaveUp(ProgramBuilder& program, const Eigen::Isometry3d& last) const {
    if (const auto transit = transitAbove(last))
        program.moveLinearTo(*transit);
}

PrimitiveResult UrRobot::execute(const PrimitiveRequest& r) {
    const std::string what = toText(r.action);
    if (m_driver.isStopped())
        return primitiveResult(PrimitiveOutcome::Stopped, what + ": the robot is stopped", 0);
    if (auto refused = m_driver.refuseUnlessSafe(what))
        return *refused;
    if (!r.object || !r.object->position)
        return primitiveResult(PrimitiveOutcome::Failed,
                               what + ": the scene graph gives no 3D position for " +
                                   r.action.object.text() +
                                   "; it must be seen before the arm can reach it",
                               0);
    m_fromPark = m_options.park.has_value();
    m_transitZ = std::max(m_options.workspace.tableZ + m_options.transitHeight,
                          r.tallestTop.value_or(0.0) + m_options.aboveTallest);
    const int sent = m_driver.programsSent();
    PrimitiveResult out = dispatch(r, what);
    m_fromPark = false;
    if (!m_options.park || m_driver.programsSent() == sent ||
        (out.outcome != PrimitiveOutcome::Succeeded && out.outcome != PrimitiveOutcome::Failed))
        return out; // nothing moved (a pose refused), or it must not move again (a fault, a stop)
    // Out of the camera's view before the next frame: the arm at the table hides what the
    // validator must see (the cup before task 5's drawers).
    ProgramBuilder park = newProgram("park");
    park.moveJoints(m_options.ready);
    park.moveJoints(*m_options.park);
    double parking = 0;
    if (auto p = m_driver.runProgram(park, what, parking);
        p.outcome != PrimitiveOutcome::Succeeded) {
        p.seconds += out.seconds;
        return p;
    }
    out.seconds += parking;
    return out;
}

PrimitiveResult UrRobot::dispatch(const PrimitiveRequest& r, const std::string& what) {
    switch (r.action.primitive) {
    case Primitive::Grasp:
        return grasp(r, what);
    case Primitive::Place:
        return place(r, what);
    case Primitive::Open:
        return openOrClose(r, what, true);
    case Primitive::Close:
        return openOrClose(r, what, false);
    }
    return primitiveResult(PrimitiveOutcome::Failed, what + ": unknown primitive", 0);
}

PrimitiveResult UrRobot::grasp(const PrimitiveRequest& r, const std::string& what) {
    if (m_driver.holding())
        return primitiveResult(PrimitiveOutcome::Failed,
                               what + ": the gripper already holds something", 0);
    if (r.container && r.container->position && isA(*r.container, "hinged"))
        return graspFromFront(r, what);
    const Eigen::Vector3d at = centreOf(*r.object);
    const double turn = wristTurnFor(*r.object); // across a bottle lying on its side
    const Eigen::Isometry3d grasp = topDown(at, turn);
    const Eigen::Isometry3d above =
        topDown(at + Eigen::Vector3d(0, 0, m_options.approachDistance), turn);
    const Eigen::Isometry3d lifted =
        topDown(at + Eigen::Vector3d(0, 0, m_options.liftHeight), turn);
    return pick(r, what, "grasp", {above, grasp}, {lifted},
                "the gripper closed without an object at " + where(at));
}

PrimitiveResult UrRobot::pick(const PrimitiveRequest& r, const std::string& what,
                              const std::string& kind, const std::vector<Eigen::Isometry3d>& in,
                              const std::vector<Eigen::Isometry3d>& out,
                              const std::string& missed) {
    std::vector<Eigen::Isometry3d> all = in;
    all.insert(all.end(), out.begin(), out.end());
    if (auto refused = checkPoses(what, all))
        return *refused;
    double seconds = 0;
    robotiq::MoveResult moved;
    if (auto g = m_driver.moveGripper(0, what, moved); g.outcome != PrimitiveOutcome::Succeeded)
        return g;
    ProgramBuilder reach = newProgram(kind);
    reachFirst(reach, in.front());
    for (std::size_t i = 1; i < in.size(); ++i)
        reach.moveLinearTo(in[i]);
    if (auto p = m_driver.runProgram(reach, what, seconds);
        p.outcome != PrimitiveOutcome::Succeeded)
        return p;
    if (auto g = m_driver.moveGripper(255, what, moved); g.outcome != PrimitiveOutcome::Succeeded)
        return g;
    const bool holds = moved.object == robotiq::ObjectStatus::ContactClosing;
    m_driver.setHolding(holds);
    m_heldSize = sizeOf(*r.object).value_or(Eigen::Vector3d(0.06, 0.06, 0.1));
    m_heldTurn = kind == "grasp" ? wristTurnFor(*r.object) : 0.0;
    ProgramBuilder back = newProgram("lift");
    for (const Eigen::Isometry3d& pose : out)
        back.moveLinearTo(pose);
    leaveUp(back, out.back());
    PrimitiveResult p = m_driver.runProgram(back, what, seconds);
    if (p.outcome != PrimitiveOutcome::Succeeded)
        return p;
    if (!holds)
        return primitiveResult(PrimitiveOutcome::Failed, what + ": " + missed, seconds);
    p.seconds = seconds;
    return p;
}

PrimitiveResult UrRobot::letGo(const std::string& what, const std::string& kind,
                               const std::vector<Eigen::Isometry3d>& in,
                               const std::vector<Eigen::Isometry3d>& out) {
    std::vector<Eigen::Isometry3d> all = in;
    all.insert(all.end(), out.begin(), out.end());
    if (auto refused = checkPoses(what, all))
        return *refused;
    double seconds = 0;
    ProgramBuilder down = newProgram(kind);
    reachFirst(down, in.front());
    for (std::size_t i = 1; i < in.size(); ++i)
        down.moveLinearTo(in[i]);
    if (auto p = m_driver.runProgram(down, what, seconds); p.outcome != PrimitiveOutcome::Succeeded)
        return p;
    // The 2F-85 says whether its fingers still close on the object: they closed on through
    // (gOBJ 3) when it slipped out on the way.
    const bool lost = m_driver.holding() && m_driver.fingersClosedOnNothing();
    robotiq::MoveResult moved;
    if (auto g = m_driver.moveGripper(0, what, moved); g.outcome != PrimitiveOutcome::Succeeded)
        return g;
    m_driver.setHolding(false);
    ProgramBuilder up = newProgram("retreat");
    for (const Eigen::Isometry3d& pose : out)
        up.moveLinearTo(pose);
    leaveUp(up, out.back());
    PrimitiveResult p = m_driver.runProgram(up, what, seconds);
    p.seconds = seconds;
    if (lost && p.outcome == PrimitiveOutcome::Succeeded) {
        return primitiveResult(
            PrimitiveOutcome::Failed,
            what + ": the gripper lost the object on the way (its fingers closed on "
                   "nothing)",
            seconds);
    }
    return p;
}

double UrRobot::releaseHeight(const SceneNode& target, PlaceRelation relation, double centreZ,
                              double heldHeight) const {
    // The object hangs from the TCP by its middle (it was taken there): it is let go where its
    // bottom is just clear of the target's top (ON) or of the container's floor (IN), as the
    // simulated arm sets it down; never lower than placeHeight above the target's middle, so
    // that what goes into a container is let go inside it, over its floor.
    const double hangs = heldHeight / 2 + kReleaseClearance;
    const auto size = sizeOf(target);
    if (!size)
        return centreZ + m_options.placeHeight;
    if (relation == PlaceRelation::In)
        return std::max(centreZ + m_options.placeHeight, centreZ - size->z() / 2 + 0.01 + hangs);
    return centreZ + size->z() / 2 + hangs;
}

PrimitiveResult UrRobot::place(const PrimitiveRequest& r, const std::string& what) {
    if (!r.target || !r.target->position)
        return primitiveResult(PrimitiveOutcome::Failed,
                               what + ": the scene graph gives no 3D position for the target " +
                                   r.action.target.text(),
                               0);
    if (r.action.relation == PlaceRelation::In && isA(*r.target, "hinged"))
        return placeFromFront(r, what);
    if (r.action.spot && !r.aim)
        return primitiveResult(PrimitiveOutcome::Failed,
                               what + ": the place " + r.action.spot->text() +
                                   " was not worked out from the scene graph; nothing moved",
                               0);
    // At a spot (left of the plate) the loop gives the point; the height is the target's.
    const Position3 t =
        r.aim ? Position3{r.aim->x, r.aim->y, r.target->position->z} : *r.target->position;
    const double turn = m_heldTurn; // held as it was taken: a lying bottle keeps its direction
    const Eigen::Vector3d held = m_heldSize;
    const Eigen::Vector3d at(
        t.x, t.y,
        releaseHeight(*r.target, r.action.relation.value_or(PlaceRelation::On), t.z, held.z()));
    const Eigen::Isometry3d release = topDown(at, turn);
    const Eigen::Isometry3d above =
        topDown(at + Eigen::Vector3d(0, 0, m_options.approachDistance), turn);
    return letGo(what, "place", {above, release}, {above});
}

std::optional<PrimitiveResult> UrRobot::gripHandle(const std::string& what, const std::string& kind,
                                                   const Eigen::Isometry3d& before,
                                                   const Eigen::Isometry3d& grip, double& seconds) {
    robotiq::MoveResult g;
    if (auto p = m_driver.moveGripper(0, what, g); p.outcome != PrimitiveOutcome::Succeeded)
        return p;
    ProgramBuilder reach = newProgram(kind);
    reachFirst(reach, before);
    reach.moveLinearTo(grip);
    if (auto p = m_driver.runProgram(reach, what, seconds);
        p.outcome != PrimitiveOutcome::Succeeded)
        return p;
    if (auto p = m_driver.moveGripper(255, what, g); p.outcome != PrimitiveOutcome::Succeeded)
        return p;
    if (g.object == robotiq::ObjectStatus::ContactClosing)
        return std::nullopt;
    // The fingers closed on nothing: no handle to move. Open them and back off.
    robotiq::MoveResult ignored;
    m_driver.moveGripper(0, what, ignored);
    ProgramBuilder back = newProgram("retreat");
    back.moveLinearTo(before);
    m_driver.runProgram(back, what, seconds);
    return primitiveResult(
        PrimitiveOutcome::Failed,
        what + ": the gripper closed without the handle at " + where(grip.translation()), seconds);
}

PrimitiveResult UrRobot::openOrClose(const PrimitiveRequest& r, const std::string& what,
                                     bool open) {
    if (isA(*r.object, "hinged"))
        return openOrCloseDoor(r, what, open);
    // A drawer: grasp its handle from the front and pull toward the robot (-x) or push it back.
    // The handle is where perception saw it, else the middle of the front.
    const Eigen::Vector3d handle = handleOf(*r.object).value_or(centreOf(*r.object));
    const Eigen::Vector3d toward = open ? Eigen::Vector3d(-1, 0, 0) : Eigen::Vector3d(1, 0, 0);
    // A drawer seen out part way (it stuck) comes the rest of its travel, not a travel more.
    double travel = m_options.drawerTravel;
    if (const auto out = open ? drawerOpening(*r.object) : std::nullopt)
        travel = std::max(0.02, travel - *out + 0.01);
    // Onto the handle from above: from in front of a drawer pulled out toward the robot the
    // wrist would be inside the arm's own base.
    const Eigen::Isometry3d grip = fromFront(handle);
    const Eigen::Isometry3d front = raised(grip, m_options.approachDistance);
    const Eigen::Isometry3d moved = fromFront(handle + toward * travel);
    // Off the handle upward: backing further toward the robot would fold the wrist into the
    // base for drawers near it.
    const Eigen::Isometry3d away =
        fromFront(handle + toward * travel + Eigen::Vector3d(0, 0, m_options.approachDistance));
    if (auto refused = checkPoses(what, {front, grip, moved, away}))
        return *refused;
    double seconds = 0;
    robotiq::MoveResult g;
    if (auto failed = gripHandle(what, open ? "open" : "close", front, grip, seconds))
        return *failed;
    ProgramBuilder pull = newProgram(open ? "pull" : "push");
    pull.forceMove(toward, travel, m_options.pullSpeed, m_options.pullForce, m_options.pullTimeout);
    PrimitiveResult p = m_driver.runProgram(pull, what, seconds);
    if (auto release = m_driver.moveGripper(0, what, g);
        release.outcome != PrimitiveOutcome::Succeeded)
        return release;
    if (p.outcome != PrimitiveOutcome::Succeeded)
        return p;
    ProgramBuilder back = newProgram("retreat");
    back.moveLinearTo(away);
    PrimitiveResult b = m_driver.runProgram(back, what, seconds);
    b.seconds = seconds;
    return b;
}

bool UrRobot::isA(const SceneNode& node, const char* kind) const {
    return m_options.knowledge && m_options.knowledge->isA(node.category, kind);
}

std::optional<Eigen::AlignedBox3d> UrRobot::shutBox(const SceneNode& node) const {
    if (const auto d = m_doors.find(node.id); d != m_doors.end())
        return d->second.shut;
    const auto size = sizeOf(node);
    if (!node.position || !size)
        return std::nullopt;
    const Eigen::Vector3d c = centreOf(node);
    return Eigen::AlignedBox3d(c - *size / 2, c + *size / 2);
}

// Inside a cabinet or a fridge (a roof above): in from the front at the object's height, close,
// lift a little under the roof, back out the way it came, then up.
PrimitiveResult UrRobot::graspFromFront(const PrimitiveRequest& r, const std::string& what) {
    const Eigen::Vector3d at = centreOf(*r.object);
    double outside = at.x() - m_options.approachDistance;
    if (const auto box = shutBox(*r.container))
        outside = std::min(outside, box->min().x() - 0.05);
    const Eigen::Isometry3d grip = fromFront(at);
    const Eigen::Isometry3d before = fromFront({outside, at.y(), at.z()});
    const Eigen::Isometry3d up = raised(grip, kShelfClearance);
    const Eigen::Isometry3d out = raised(before, kShelfClearance);
    const Eigen::Isometry3d lifted = raised(before, m_options.liftHeight);
    return pick(r, what, "grasp_front", {before, grip}, {up, out, lifted},
                "the gripper closed without an object at " + where(at) +
                    " (reached from the front of " + r.container->id + ")");
}

// Into a cabinet or a fridge: in from the front at the height that sets the held object just
// above the shelf, open, back out, then up. Refused when it would not fit under the roof.
PrimitiveResult UrRobot::placeFromFront(const PrimitiveRequest& r, const std::string& what) {
    const auto box = shutBox(*r.target);
    if (!box)
        return primitiveResult(PrimitiveOutcome::Failed,
                               what + ": not sent, the scene graph gives no size for " +
                                   r.target->id + ", so where its shelf is is not known",
                               0);
    Eigen::Vector3d held;
    held = m_heldSize;
    const double floor = box->min().z() + kShelfClearance;
    const double roof = box->max().z() - kShelfClearance;
    if (floor + held.z() + kShelfClearance > roof)
        return primitiveResult(PrimitiveOutcome::Failed,
                               what + ": not sent, what the gripper holds (" +
                                   std::to_string(held.z()) +
                                   " m tall) does not fit under the roof of " + r.target->id,
                               0);
    const Eigen::Vector3d at(box->center().x(), box->center().y(),
                             floor + held.z() / 2 + kShelfClearance);
    const Eigen::Isometry3d release = fromFront(at);
    const Eigen::Isometry3d before = fromFront({box->min().x() - 0.05, at.y(), at.z()});
    const Eigen::Isometry3d lifted = raised(before, m_options.liftHeight);
    return letGo(what, "place_front", {before, release}, {before, lifted});
}

// A hinged door: grasp its handle, swing it 75 degrees on an arc about the hinge (toward
// the robot to open, back to shut), let go and lift off. OPEN finds the hinge
// from the handle perception saw: the hinge is on the far edge from it. CLOSE uses what the
// OPEN found (a door found open shows no handle where it would be shut).
PrimitiveResult UrRobot::openOrCloseDoor(const PrimitiveRequest& r, const std::string& what,
                                         bool open) {
    Door door;
    if (open) {
        const auto handle = handleOf(*r.object);
        const auto size = sizeOf(*r.object);
        if (!handle || !size)
            return primitiveResult(
                PrimitiveOutcome::Failed,
                what + ": not sent, the scene graph shows no handle on the door of " +
                    r.object->id + " (perception found none); with it the hinge is on the far edge",
                0);
        const Eigen::Vector3d c = centreOf(*r.object);
        door.side = handle->y() > c.y() ? 1.0 : -1.0;
        door.hinge = {handle->x() + kHandleStandOff, c.y() - door.side * size->y() / 2,
                      handle->z()};
        door.handle = *handle;
        door.shut = Eigen::AlignedBox3d(c - *size / 2, c + *size / 2);
        door.shut.min().x() = std::min(door.shut.min().x(), door.hinge.x());
    } else {
        const auto d = m_doors.find(r.object->id);
        if (d == m_doors.end())
            return primitiveResult(PrimitiveOutcome::Failed,
                                   what + ": not sent, this arm did not open " + r.object->id +
                                       ", so where its hinge is is not known; close it by hand",
                                   0);
        door = d->second;
    }
    // The handle's path: 75 degrees about the hinge (wide enough to see and reach inside; a
    // full quarter turn takes the wrist past the UR5's reach beside the cabinet), in steps of
    // 15 degrees.
    const Eigen::Vector3d arm = door.handle - door.hinge;
    std::vector<Eigen::Isometry3d> arc;
    for (int i = 0; i <= 5; ++i) {
        const double angle = door.side * (open ? i : 5 - i) * (M_PI / 12);
        const Eigen::Vector3d p =
            door.hinge +
            Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix() * arm;
        arc.push_back(fromFrontTurned(p, angle));
    }
    // On and off the handle vertically: backing out along the tool from a door swung toward
    // the robot's side would put the wrist out of reach.
    const Eigen::Isometry3d before = raised(arc.front(), m_options.approachDistance);
    const Eigen::Isometry3d after = raised(arc.back(), m_options.approachDistance);
    std::vector<Eigen::Isometry3d> all{before, after};
    all.insert(all.end(), arc.begin(), arc.end());
    if (auto refused = checkPoses(what, all))
        return *refused;
    double seconds = 0;
    robotiq::MoveResult g;
    if (auto failed =
            gripHandle(what, open ? "open_door" : "close_door", before, arc.front(), seconds))
        return *failed;
    ProgramBuilder swing = newProgram(open ? "swing_open" : "swing_shut");
    for (std::size_t i = 1; i < arc.size(); ++i)
        swing.moveLinearTo(arc[i], m_options.doorSpeed);
    PrimitiveResult p = m_driver.runProgram(swing, what, seconds);
    if (auto release = m_driver.moveGripper(0, what, g);
        release.outcome != PrimitiveOutcome::Succeeded)
        return release;
    if (p.outcome != PrimitiveOutcome::Succeeded)
        return p;
    if (open)
        m_doors[r.object->id] = door;
    ProgramBuilder back = newProgram("retreat");
    back.moveLinearTo(after);
    PrimitiveResult b = m_driver.runProgram(back, what, seconds);
    b.seconds = seconds;
    return b;
}

} // namespace evlm::ur
