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
    double bestDistance = 0.20;
    for (const SceneNode& n : before.nodes) {
        if (n.id == object || !n.position || Belief::isRemembered(n) ||
            !kb.isA(n.category, "graspable")) {
            continue;
        }
        // Centre to centre, less half the neighbour's width: a wide plate's rim may be what
        // lay beside the object.
        double d = distance(*n.position, *was->position);
        if (const auto size = nodeSize(n)) {
            d -= std::max((*size)[0], (*size)[1]) / 2;
        }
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
