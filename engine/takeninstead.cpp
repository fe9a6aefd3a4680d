#include "engine/takeninstead.h"

#include "engine/belief.h"
#include "engine/knowledgebase.h"
#include "engine/placespot.h"

#include <algorithm>
#include <cmath>

namespace evlm {

namespace {

double distance(const Position3& a, const Position3& b) {
    return std::hypot(a.x - b.x, a.y - b.y, a.z - b.z);
}

/// How far apart two nodes' footprints on the table are (m; 0 when they touch): the boxes
/// their sizes give about their positions, a node of no size a point.
double footprintGap(const SceneNode& a, const SceneNode& b) {
    const auto sa = nodeSize(a);
    const auto sb = nodeSize(b);
    double gap2 = 0.0;
    for (int axis = 0; axis < 2; ++axis) {
        const double centres =
            axis == 0 ? a.position->x - b.position->x : a.position->y - b.position->y;
        const double halves = ((sa ? (*sa)[static_cast<std::size_t>(axis)] : 0.0) +
                               (sb ? (*sb)[static_cast<std::size_t>(axis)] : 0.0)) /
                              2;
        const double g = std::max(0.0, std::abs(centres) - halves);
        gap2 += g * g;
    }
    return std::sqrt(gap2);
}

/// The node as the camera shows it now; null when only remembered or not there.
const SceneNode* seen(const SceneGraph& g, const std::string& id) {
    const SceneNode* n = g.node(id);
    return n && !Belief::isRemembered(*n) ? n : nullptr;
}

} // namespace

std::optional<std::string> takenInstead(const SceneGraph& before, const SceneGraph& after,
                                        const std::string& object, const KnowledgeBase& kb) {
    const SceneNode* was = before.node(object);
    const SceneNode* now = seen(after, object);
    if (!was || !now || !was->position || !now->position ||
        distance(*was->position, *now->position) > 0.05) {
        return std::nullopt; // it left its place: it may well be what was taken
    }
    std::optional<std::string> best;
    double bestDistance = 0.15; // m between the edges: beside it, within the fingers' reach
    for (const SceneNode& n : before.nodes) {
        if (n.id == object || !n.position || Belief::isRemembered(n) ||
            !kb.isA(n.category, "graspable")) {
            continue;
        }
        // The gap between the two on the table, edge to edge: a wide plate's rim or a big
        // box's corner may be what lay beside the object, however far its middle.
        const double d = footprintGap(n, *was);
        if (d >= bestDistance) {
            continue;
        }
        const SceneNode* after_ = seen(after, n.id);
        const bool left =
            !after_ || !after_->position || distance(*after_->position, *n.position) > 0.05;
        if (left) {
            best = n.id;
            bestDistance = d;
        }
    }
    return best;
}

} // namespace evlm
