#include "robot/sim/digitaltwin.h"

#include "engine/knowledgebase.h"
#include "engine/placespot.h"
#include "robot/sim/simulatedarm.h"

#include <algorithm>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <sstream>

namespace evlm::sim {

namespace {

constexpr double kDefaultSize = 0.06;
constexpr double kThinnest = 0.005;
constexpr double kLargest = 3.0;
/// Positions farther than this from the base are no tabletop's; such a node stands at the base.
constexpr double kFarthest = 10.0;
/// How thick the twin makes a table whose top alone the camera measured (m).
constexpr double kSurfaceBody = 0.04;

Eigen::Vector3d sizeOf(const SceneNode& n) {
    // A flat thing seen from above (a table, a mat) may measure no height: a thin slab. A size
    // beyond any tabletop's (a perception or VLM answer gone wrong) is cut to one: the twin's
    // free-spot search walks a support's top in centimetres.
    if (const auto s = nodeSize(n); s && (*s)[0] + (*s)[1] + (*s)[2] > 0) {
        return Eigen::Vector3d((*s)[0], (*s)[1], (*s)[2]).cwiseMax(kThinnest).cwiseMin(kLargest);
    }
    return Eigen::Vector3d::Constant(kDefaultSize);
}

double volume(const SceneNode& n) {
    return sizeOf(n).prod();
}

std::optional<Eigen::Vector3d> handleOf(const SceneNode& n) {
    const auto h = nodeHandle(n);
    return h ? std::optional(Eigen::Vector3d((*h)[0], (*h)[1], (*h)[2])) : std::nullopt;
}

using ParentMap = std::map<std::string, std::pair<Placement::Kind, std::string>>;

/// Each object's parent: the smallest container it is inside, else the smallest support.
ParentMap parentsOf(const SceneGraph& graph, const std::string& holding) {
    ParentMap parentOf;
    for (const SceneEdge& e : graph.edges) {
        if (e.relation != Relation::Inside && e.relation != Relation::On) {
            continue;
        }
        const SceneNode* to = graph.node(e.to);
        if (!to || e.from == e.to || e.from == holding) {
            continue;
        }
        const auto kind =
            e.relation == Relation::Inside ? Placement::Kind::In : Placement::Kind::On;
        auto it = parentOf.find(e.from);
        if (it == parentOf.end()) {
            parentOf[e.from] = {kind, e.to};
            continue;
        }
        const bool better =
            (kind == Placement::Kind::In && it->second.first == Placement::Kind::On) ||
            (kind == it->second.first && volume(*to) < volume(*graph.node(it->second.second)));
        if (better) {
            it->second = {kind, e.to};
        }
    }
    return parentOf;
}

/// Builds the twin's world node by node, each after its parent.
class TwinBuilder {
public:
    TwinBuilder(const SceneGraph& graph, const KnowledgeBase& kb, const std::string& holding,
                std::vector<std::string>* notes, std::vector<DoorPanel>* panels)
        : m_graph(graph)
        , m_kb(kb)
        , m_holding(holding)
        , m_notes(notes)
        , m_panels(panels)
        , m_parentOf(parentsOf(graph, holding))
        , m_world(kb) {}

    World build() {
        for (const SceneNode& n : m_graph.nodes) {
            add(n);
        }
        if (!m_holding.empty() && !m_graph.contains(m_holding)) {
            // Held out of the camera's view (the gripper hides it): a default box in the gripper.
            Object o;
            o.id = m_holding;
            o.category = m_holding;
            o.size = Eigen::Vector3d::Constant(kDefaultSize);
            o.placement.kind = Placement::Kind::Held;
            m_world.add(std::move(o));
            note(m_holding + " is held but not in the graph; the twin gives it a 6 cm box");
        }
        return std::move(m_world);
    }

private:
    void note(std::string text) {
        if (m_notes) {
            m_notes->push_back(std::move(text));
        }
    }

    void add(const SceneNode& n) {
        if (m_added.count(n.id) || m_visiting.count(n.id)) {
            return;
        }
        m_visiting.insert(n.id);
        Object o;
        o.id = n.id;
        o.category = n.category;
        o.color = n.color;
        o.size = sizeOf(n);
        const bool placeable = n.position && std::abs(n.position->x) < kFarthest &&
                               std::abs(n.position->y) < kFarthest &&
                               std::abs(n.position->z) < kFarthest;
        Eigen::Vector3d centre = placeable
                                     ? Eigen::Vector3d(n.position->x, n.position->y, n.position->z)
                                     : Eigen::Vector3d::Zero();
        if (m_kb.isA(n.category, "furniture") && m_kb.isA(n.category, "surface") &&
            o.size.z() < kSurfaceBody) {
            // A table seen from above measures its top only: the twin gives it a body below
            // the top, as thick as a table's, so the arm's links meet it as the real one.
            centre.z() += o.size.z() / 2 - kSurfaceBody / 2;
            o.size.z() = kSurfaceBody;
        }
        if (const auto part = n.attributes.find("part_of"); part != n.attributes.end()) {
            o.partOf = part->second;
        }
        mechanismOf(n, o, centre, placeable);
        place(n, o, centre, placeable);
        m_visiting.erase(n.id);
        m_added.insert(n.id);
        m_world.add(std::move(o));
    }

    /// How a part opens, and an open door's panel apart from its body.
    void mechanismOf(const SceneNode& n, Object& o, Eigen::Vector3d& centre, bool placeable) {
        if (m_kb.isA(n.category, "slides")) {
            o.mechanism = Mechanism::Drawer;
            o.travel = 0.6 * o.size.x();
        } else if (m_kb.isA(n.category, "hinged")) {
            // The hinge is on the side away from the handle; left (+y) when the handle is not
            // known.
            const auto handle = handleOf(n);
            o.mechanism = handle && placeable && handle->y() > centre.y()
                              ? Mechanism::DoorHingeRight
                              : Mechanism::DoorHingeLeft;
        }
        o.open = n.state == PartState::Open;
        const bool door =
            o.mechanism == Mechanism::DoorHingeLeft || o.mechanism == Mechanism::DoorHingeRight;
        const auto seenDoor = door ? nodeDoor(n) : std::nullopt;
        if (seenDoor && placeable) {
            // Perception saw the panel apart from the body: the hinge is at its side.
            // A door is as tall as the front it closes: the camera may see only part of it
            // (its top out of view, its foot behind what stands before it).
            const double bodyLow = centre.z() - o.size.z() / 2;
            const double bodyHigh = centre.z() + o.size.z() / 2;
            const Eigen::Vector3d lo(seenDoor->min[0], seenDoor->min[1],
                                     std::min(seenDoor->min[2], bodyLow));
            const Eigen::Vector3d hi(seenDoor->max[0], seenDoor->max[1],
                                     std::max(seenDoor->max[2], bodyHigh));
            o.mechanism = (lo.y() + hi.y()) / 2 > centre.y() ? Mechanism::DoorHingeLeft
                                                             : Mechanism::DoorHingeRight;
            if (m_panels && o.open) {
                m_panels->push_back({n.id, Eigen::AlignedBox3d(lo, hi)});
            }
        } else if (door && o.open && o.size.x() > o.size.y()) {
            // An open door stands out toward the robot, and the camera sees body and door as
            // one box: the body is the back of it, about as deep as it is wide; the door a
            // panel at the hinge's edge in front of it.
            const double body = o.size.y();
            const double front = centre.x() + o.size.x() / 2 - body;
            const double extra = o.size.x() - body;
            const double hingeY = o.mechanism == Mechanism::DoorHingeLeft
                                      ? centre.y() + o.size.y() / 2
                                      : centre.y() - o.size.y() / 2;
            if (m_panels) {
                m_panels->push_back(
                    {n.id,
                     Eigen::AlignedBox3d(
                         Eigen::Vector3d(front - extra, hingeY - 0.01, centre.z() - o.size.z() / 2),
                         Eigen::Vector3d(front, hingeY + 0.01, centre.z() + o.size.z() / 2))});
            }
            centre.x() += extra / 2;
            o.size.x() = body;
        }
    }

    /// Held, on or in its parent (added first), or fixed where it was seen.
    void place(const SceneNode& n, Object& o, const Eigen::Vector3d& centre, bool placeable) {
        const auto parent = m_parentOf.find(n.id);
        const SceneNode* p =
            parent != m_parentOf.end() ? m_graph.node(parent->second.second) : nullptr;
        if (p) {
            add(*p);
        }
        if (n.id == m_holding) {
            o.placement.kind = Placement::Kind::Held;
        } else if (p && m_added.count(p->id) && placeable) {
            const bool in = parent->second.first == Placement::Kind::In;
            const Eigen::Vector3d c = (in ? m_world.interior(p->id) : m_world.box(p->id)).center();
            o.placement.kind = parent->second.first;
            o.placement.parent = p->id;
            o.placement.offset = {centre.x() - c.x(), centre.y() - c.y()};
        } else {
            if (p && !m_added.count(p->id)) {
                note(n.id + " and " + p->id + " rest on each other in the graph; " + n.id +
                     " stands where it was seen");
            }
            if (!placeable) {
                note(n.id + " has no position on the table; the twin puts it at the base");
            }
            o.placement.kind = Placement::Kind::Fixed;
            // An open drawer was seen slid out; its placement is where it rests closed.
            const double slid = o.mechanism == Mechanism::Drawer && o.open ? o.travel : 0.0;
            o.placement.position = {centre.x() + slid, centre.y(), centre.z() - o.size.z() / 2};
        }
    }

    const SceneGraph& m_graph;
    const KnowledgeBase& m_kb;
    const std::string& m_holding;
    std::vector<std::string>* m_notes;
    std::vector<DoorPanel>* m_panels;
    ParentMap m_parentOf;
    World m_world;
    std::set<std::string> m_added, m_visiting;
};

} // namespace

World worldFromGraph(const SceneGraph& graph, const KnowledgeBase& kb, const std::string& holding,
                     std::vector<std::string>* notes, std::vector<DoorPanel>* panels) {
    return TwinBuilder(graph, kb, holding, notes, panels).build();
}

SimulatedTwin::SimulatedTwin(const KnowledgeBase& kb, robot::ArmModel model)
    : m_kb(kb)
    , m_model(std::move(model)) {}

TwinForecast SimulatedTwin::preview(const SceneGraph& graph, const PrimitiveRequest& request,
                                    const std::string& holding) {
    // Whatever the graph, a forecast comes back: one the twin could not play says why.
    try {
        return play(graph, request, holding);
    } catch (const std::exception& e) {
        TwinForecast f;
        f.error = e.what();
        return f;
    }
}

TwinForecast SimulatedTwin::play(const SceneGraph& graph, const PrimitiveRequest& request,
                                 const std::string& holding) const {
    TwinForecast f;
    std::vector<DoorPanel> panels;
    World world = worldFromGraph(graph, m_kb, holding, nullptr, &panels);
    const World before = world;
    SimulatedArmOptions options;
    options.collisions = false; // checked below, before and after the gripper acts
    SimulatedArm arm(world, m_model, options);
    const PrimitiveResult r = arm.execute(request);
    f.ran = true;
    f.succeeds = r.outcome == PrimitiveOutcome::Succeeded;
    f.message = r.message;
    f.reachable = r.message.find("out of the arm's reach") == std::string::npos &&
                  r.message.find("beyond the arm's joint limits") == std::string::npos;
    f.holdsAfter = world.held();
    const Action& a = request.action;
    if (f.succeeds && a.primitive == Primitive::Place && world.find(a.object.id)) {
        const Eigen::Vector3d c = world.box(a.object.id).center();
        f.placedAt = Position3{c.x(), c.y(), c.z()};
    }
    for (const TrajectoryPoint& p : arm.lastTrajectory()) {
        f.path.push_back({p.time, p.joints, p.gripper});
    }
    if (!f.succeeds || f.path.empty()) {
        return f;
    }

    // What the arm may touch: what the step is about, judged on the world before it. GRASP and
    // PLACE change the world when the gripper closes or opens: before that the world is as it
    // was, after it as the twin left it.
    const Clearance clearance = clearanceFor(before, a);
    std::size_t commit = f.path.size();
    for (std::size_t i = 0; i < f.path.size(); ++i) {
        if ((a.primitive == Primitive::Grasp && f.path[i].gripper >= 1.0 - 1e-9) ||
            (a.primitive == Primitive::Place && f.path[i].gripper <= 1e-9)) {
            commit = i;
            break;
        }
    }
    std::map<std::pair<std::string, std::string>, double> first;
    const CollisionScene sceneBefore = CollisionScene::of(before, panels);
    const CollisionScene sceneAfter = CollisionScene::of(world, panels);
    for (std::size_t i = 0; i < f.path.size(); ++i) {
        const CollisionScene& w = i < commit ? sceneBefore : sceneAfter;
        for (const Contact& c : sim::contactsAt(m_model, w, f.path[i].joints, clearance)) {
            first.emplace(std::make_pair(c.part, c.object), f.path[i].time);
        }
    }
    for (const auto& [key, t] : first) {
        f.collisions.push_back({key.first, key.second, t});
    }
    std::sort(f.collisions.begin(), f.collisions.end(),
              [](const TwinCollision& x, const TwinCollision& y) { return x.time < y.time; });
    return f;
}

std::vector<TwinCollision> SimulatedTwin::contactsAt(const SceneGraph& graph,
                                                     const PrimitiveRequest& request,
                                                     const std::string& holding,
                                                     const std::array<double, 6>& joints) {
    std::vector<DoorPanel> panels;
    const World world = worldFromGraph(graph, m_kb, holding, nullptr, &panels);
    const Clearance clearance = clearanceFor(world, request.action);
    std::vector<TwinCollision> out;
    // The perceived scene is off by a few centimetres (a door's far edge, a lid's top): what
    // comes that close to the arm or to the object it holds is what it met.
    const CollisionScene scene = CollisionScene::of(world, panels);
    const auto poses = m_model.linkPoses(joints);
    for (const double margin : {0.03, 0.06}) {
        for (const Contact& c : sim::contactsAt(poses, scene, clearance, false, 0.0, margin)) {
            const bool seen = std::any_of(out.begin(), out.end(), [&](const TwinCollision& t) {
                return t.object == c.object;
            });
            if (!seen) {
                out.push_back({c.part, c.object, 0.0});
            }
        }
        if (!out.empty()) {
            break;
        }
    }
    return out;
}

} // namespace evlm::sim
