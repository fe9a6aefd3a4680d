#pragma once

// What an open container's inside shows that no object of the scene graph explains: depth that
// rises above its floor, away from its walls and from every object perception named. The
// detector may miss an object in a drawer or a cabinet in every view (half hidden by the walls,
// in the shadow, confused); the depth still shows it, and a goal over every object of a kind
// must not hold while it may be one. Plain data: OpenCV and Eigen, no I/O.

#include "engine/camera.h"
#include "engine/scenegraph.h"

#include <Eigen/Core>
#include <vector>

namespace evlm {

class KnowledgeBase;

/// One patch of an inside that no node explains.
struct Unexplained {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero(); ///< of its points, base frame (m)
    Eigen::Vector3d size = Eigen::Vector3d::Zero();   ///< the box of its points (m)
    int pixels = 0;                                   ///< how much of the image it covers
};

/// The patches inside `container` (an open drawer, cabinet or fridge of `graph`) that rise at
/// least 3 cm above its floor, stand 2 cm clear of its walls and 2.5 cm clear of every other
/// node's box, and cover as much of the image as a 3 cm object would at their distance. A node
/// with a position and no size (an operator's correction) counts as a 10 cm box. None for a
/// container without a box, out of view, or a frame without depth, and none while a node the
/// graph puts inside it has no position (it may be what shows).
/// A hinged container whose box took its open door in (no "door" attribute: perception did
/// not see the panel apart) shows that panel from its front inward: that is no patch.
std::vector<Unexplained> unexplainedInside(const Frame& frame, const SceneNode& container,
                                           const SceneGraph& graph, const KnowledgeBase& kb);

} // namespace evlm
