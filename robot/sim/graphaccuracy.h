#pragma once

// How right a perceived scene graph is: the graph the simulator's true state implies for what
// the camera can see, compared with the one perception built from the (perhaps noisy) frame
// and detections. Nodes are matched to objects by their masks; the figures are node precision
// and recall, attribute accuracy (category, colour, open or closed) and relation precision,
// recall and F1 per relation type. Only the benchmark reads this: the loop never sees the truth.

#include "engine/scenegraph.h"
#include "robot/sim/simulatedcamera.h"

#include <map>
#include <string>
#include <vector>

namespace evlm::sim {

class World;

/// The scene graph the true state implies for what shows in the frame: a node for every object
/// with at least `minPixels` in the instance image (not held), with its true category, colour
/// and state; On and Inside from how objects truly rest (furniture fixed in place: by the rules
/// of perception on the true boxes); Front, Left and Above by those rules on the true boxes.
/// Node ids are the world's.
SceneGraph visibleTruthGraph(const World& world, const SimulatedCamera::Truth& truth,
                             int minPixels = 40);

struct GraphAccuracy {
    struct Counts {
        int truePositives = 0;
        int falsePositives = 0;
        int falseNegatives = 0;
        double precision() const;
        double recall() const;
        double f1() const;
        void add(const Counts& other);
    };
    int truthNodes = 0;     ///< objects in view
    int perceivedNodes = 0; ///< nodes perception made
    int matchedNodes = 0;   ///< nodes matched to an object (each object once)
    int categoriesRight = 0;
    int colorsRight = 0;
    /// The colours called wrong: the object's true colour -> what perception called it -> how
    /// often (summed by add()).
    std::map<std::string, std::map<std::string, int>> colorConfusions;
    int statesChecked = 0; ///< matched nodes of what opens
    int statesRight = 0;
    /// Per relation type, between matched nodes only (a missed node costs recall of nodes,
    /// not of relations): an edge is right when the truth has it between the same objects.
    std::map<Relation, Counts> relations;
    /// The wrong edges of one comparison, in the truth's ids (not summed by add()).
    std::vector<SceneEdge> missedEdges;         ///< the truth has them, perception does not
    std::vector<SceneEdge> inventedEdges;       ///< perception has them, the truth does not
    std::map<std::string, std::string> truthOf; ///< perceived node id -> the object it matched

    Counts nodes() const;
    Counts allRelations() const;
    void add(const GraphAccuracy& other);
};

/// Compares a perceived graph (its nodes' masks "detection:i" index `detections`) with the
/// truth graph of the same frame. A node matches the object whose visible pixels its mask
/// overlaps most, when their intersection over union is at least `minIou`.
GraphAccuracy compareGraphs(const SceneGraph& truth, const SceneGraph& perceived,
                            const std::vector<Detection>& detections,
                            const SimulatedCamera::Truth& frame, const World& world,
                            double minIou = 0.5);

} // namespace evlm::sim
