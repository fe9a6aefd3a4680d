#pragma once

// The VLM backend of scene perception (paper, III-B): the detector's instances are placed in 3D
// and given ids by geometry, then the model sees the annotated image, the textual summary of the
// detections and the goal, and answers the graph: categories, colours, states, attributes and
// relations. Ids it invents or leaves out, and relations it cannot spell, are refused and asked
// again once; boxes, masks and 3D positions stay those measured.

#include "engine/offline/geometricperception.h"
#include "engine/vlm/vlmmodules.h"

namespace evlm::vlm {

class VlmPerception : public ScenePerception {
public:
    VlmPerception(VlmSession& session, const KnowledgeBase& kb);

    /// Throws std::runtime_error when no usable graph came back; the loop then stops before
    /// anything moves.
    SceneGraph perceive(const Frame& frame, const std::vector<Detection>& detections,
                        const std::string& goal) override;
    void reset() override { m_geometry.reset(); }

private:
    VlmSession& m_session;
    GeometricPerception m_geometry;
};

/// The detector's summary as the perception prompt shows it: one line per object with its id,
/// the detector's label and score, its box and its 3D centre and size.
std::string detectionSummary(const SceneGraph& measured, const std::vector<Detection>& detections);

/// Reads a perception answer into `graph` over the measured nodes; the problem, if any, names
/// the object or relation.
std::string readPerceptionAnswer(const std::string& answer, const SceneGraph& measured,
                                 SceneGraph& graph);

} // namespace evlm::vlm
