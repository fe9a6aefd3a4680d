#include "engine/obstacles.h"

#include "engine/logging.h"
#include "engine/twin.h"

#include <iterator>

namespace evlm {

std::string subjectOf(const Action& step) {
    return step.primitive == Primitive::Place ? step.target.id : step.object.id;
}

namespace {

/// The first of `contacts` with an object of `graph` but `held`: a door's panel is its door's.
std::string firstMet(const std::vector<TwinCollision>& contacts, const SceneGraph& graph,
                     const std::string& held) {
    for (const TwinCollision& c : contacts) {
        std::string id = c.object;
        if (const auto door = id.rfind("'s door"); door != std::string::npos) {
            id.resize(door);
        }
        if (graph.contains(id) && id != held) {
            return id;
        }
    }
    return {};
}

} // namespace

std::string Obstacles::at(DigitalTwin* twin, const SceneGraph& graph,
                          const PrimitiveRequest& request, const std::string& held,
                          const std::array<double, 6>& joints) {
    if (!twin) {
        return {};
    }
    try {
        return firstMet(twin->contactsAt(graph, request, held, joints), graph, held);
    } catch (const std::exception& e) {
        // A twin that cannot play the graph names nothing; the loop then stops the run.
        qCWarning(lcLoop, "the twin could not tell what the arm met: %s", e.what());
    }
    return {};
}

std::string Obstacles::foreseen(const TwinForecast* forecast, const SceneGraph& graph,
                                const std::string& held) {
    return forecast ? firstMet(forecast->collisions, graph, held) : std::string();
}

namespace {
/// m: what blocked was moved this far is elsewhere.
constexpr double kMovedAway = 0.03;
/// m: an obstacle this far from where the arm met it is out of the way (a push moves it less).
constexpr double kObstacleAway = 0.08;
/// m: what moved less than this since the arm met it was not pushed.
constexpr double kPushed = 0.01;
} // namespace

bool Obstacles::remember(const std::string& subject, const std::string& obstacle,
                         const SceneGraph& graph) {
    const auto it = m_blocked.find(subject);
    if (it != m_blocked.end() && it->second.obstacle == obstacle &&
        stillInTheWay(subject, it->second, graph)) {
        return false;
    }
    InTheWay w{obstacle, std::nullopt, std::nullopt, std::nullopt};
    if (const SceneNode* n = graph.node(obstacle)) {
        w.state = n->state;
        w.position = n->position;
    }
    if (const SceneNode* n = graph.node(subject)) {
        w.subjectAt = n->position;
    }
    m_blocked[subject] = w;
    return true;
}

bool Obstacles::stillInTheWay(const std::string& subject, const InTheWay& w,
                              const SceneGraph& graph) const {
    const auto near = [](const std::optional<Position3>& a, const std::optional<Position3>& b,
                         double within) {
        if (!a || !b) {
            return true;
        }
        const double dx = a->x - b->x, dy = a->y - b->y, dz = a->z - b->z;
        return dx * dx + dy * dy + dz * dz < within * within;
    };
    const SceneNode* n = graph.node(w.obstacle);
    const SceneNode* s = graph.node(subject);
    if (w.obstacle == subject) {
        // The arm met what it reached for with a link that may not touch it (a tall box close
        // to the base): pushed on, it may be reached now; unmoved, the way is as it was.
        return s && near(s->position, w.subjectAt, kPushed);
    }
    if (!n || !s || !near(s->position, w.subjectAt, kMovedAway)) {
        return false;
    }
    if (w.state == PartState::Open) {
        return true; // in the way whenever it is open again, until what it blocked has moved
    }
    return near(n->position, w.position, kObstacleAway);
}

void Obstacles::taken(const std::string& obstacle) {
    for (auto it = m_blocked.begin(); it != m_blocked.end();) {
        it = it->second.obstacle == obstacle ? m_blocked.erase(it) : std::next(it);
    }
}

void Obstacles::annotate(SceneGraph& graph) const {
    for (const auto& [subject, w] : m_blocked) {
        SceneNode* n = graph.node(subject);
        if (n && stillInTheWay(subject, w, graph)) {
            n->attributes["blocked_by"] = w.obstacle;
        }
    }
}

} // namespace evlm
