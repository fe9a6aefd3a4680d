#pragma once

// Offline scene perception: the scene graph by geometry. Each detection's mask is lifted to 3D
// with the depth image, the intrinsics and the camera's pose; extents, relations, colours and the
// open or closed state of articulated parts follow from the points. Nothing here knows about the
// simulator: it works the same on a RealSense frame with GroundedSAM2 masks.

#include "engine/modules.h"

namespace evlm {

class KnowledgeBase;

struct GeometricPerceptionOptions {
    int pixelStep = 2;               ///< sample every n-th pixel of a mask in x and y
    double supportGap = 0.03;        ///< m: a bottom may sink this far into what it rests on
    double restingGap = 0.06;        ///< m: the lowest seen point this far above a top still rests
    double obstacleGap = 0.12;       ///< m: "front" only for objects this close in x...
    double drawerTravel = 0.2;       ///< ...or within a drawer's travel (a door: its width)
    double neighbourGap = 0.15;      ///< m: "left" / "right" only for objects this close in y
    double minOverlapFraction = 0.3; ///< of the narrower footprint, for "front"
    /// Fit each box to the mask's main surface only, without pieces across a jump in depth.
    bool keepMainSurface = true;
};

/// An object as perception places it in 3D: what the relation rules read.
struct ObjectBox {
    std::string id;
    std::string category;
    Eigen::Vector3d min = Eigen::Vector3d::Zero(); ///< base frame, m
    Eigen::Vector3d max = Eigen::Vector3d::Zero();
    bool open = false; ///< a drawer pulled out, a door swung open
};

/// The relations the rules of perception find between boxes, each pair once in canonical
/// spelling: Inside and On from how the boxes rest on and in each other (or, when `supports`
/// is given, those edges as they are), then Front, Left and Above between the pairs neither
/// supports nor joins (a drawer and its dresser). `wholes`, when given, receives for each object
/// the id of the furniture it is part of, or "". The scene-graph accuracy benchmark applies the
/// same rules to the true boxes.
std::vector<SceneEdge> relationsOfBoxes(const std::vector<ObjectBox>& objects,
                                        const KnowledgeBase& kb,
                                        const GeometricPerceptionOptions& options = {},
                                        const std::vector<SceneEdge>* supports = nullptr,
                                        std::vector<std::string>* wholes = nullptr);

class GeometricPerception : public ScenePerception {
public:
    explicit GeometricPerception(const KnowledgeBase& kb, GeometricPerceptionOptions options = {});

    SceneGraph perceive(const Frame& frame, const std::vector<Detection>& detections,
                        const std::string& goal) override;
    void reset() override { m_previous = {}; }

private:
    const KnowledgeBase& m_kb;
    GeometricPerceptionOptions m_options;
    SceneGraph m_previous; ///< every object seen, as last seen: ids stay the same across frames
};

} // namespace evlm
