#pragma once

// The object-centric spatial relation graph of the paper (section III-B): nodes are the objects
// perception found, edges their pairwise spatial relations. Plain values: copy them freely and
// pass them across threads.

#include <nlohmann/json_fwd.hpp>

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace evlm {

/// A directed edge (from, relation, to) reads as a sentence: (cup, Front, drawer_blue) is "the
/// cup is in front of drawer_blue". Front is nearer the robot, which reaches from the front.
enum class Relation { Above, Below, Left, Right, Front, Behind, Inside, On };

std::string_view nameOf(Relation relation);
std::optional<Relation> relationFromString(std::string_view text);
const std::vector<Relation>& allRelations();

/// Open or closed, for articulated parts and openable containers (drawers, doors, cartons).
enum class PartState { Open, Closed };

std::string_view nameOf(PartState state);
std::optional<PartState> partStateFromString(std::string_view text);

/// A pixel box in the camera image: top-left corner and size.
struct ImageBox {
    int x = 0;
    int y = 0;
    int width = 0;
    int height = 0;

    bool operator==(const ImageBox&) const = default;
};

/// A point in metres in the robot's base frame.
struct Position3 {
    double x = 0.0;
    double y = 0.0;
    double z = 0.0;

    bool operator==(const Position3&) const = default;
};

/// An object's extents along the base frame's x, y and z (m), to the millimetre, as
/// perception reports them.
struct Extent3 {
    double x = 0.0;
    double y = 0.0;
    double z = 0.0;

    bool operator==(const Extent3&) const = default;
};

/// An axis-aligned box by its two corners, in the base frame (m): an open door's panel.
struct Corners3 {
    Position3 min;
    Position3 max;

    bool operator==(const Corners3&) const = default;
};

/// Extents rounded to the millimetre, as every writer of a size gives them.
Extent3 extentToMm(double x, double y, double z);
/// A point rounded to the millimetre, as a handle is written.
Position3 positionToMm(double x, double y, double z);
/// "0.080 0.080 0.050": how a size is written wherever it is text (a scene graph's JSON keeps
/// it as the attribute "size", so sessions and prompts read as before).
std::string sizeText(const Extent3& size);
/// The one reader of a size given as text: three numbers, each from 0 to 100 m; nullopt for
/// anything else (a VLM's "small" is then a free attribute).
std::optional<Extent3> sizeFromText(std::string_view text);

struct SceneNode {
    std::string id;       ///< stable across frames, one word: "drawer_blue", "banana_1"
    std::string category; ///< "banana", "drawer", "cup"
    std::string color;    ///< may be empty when unknown
    std::map<std::string, std::string> attributes; ///< free attributes: "material": "wood"
    std::optional<PartState> state;                ///< only where it applies
    std::optional<ImageBox> box;                   ///< where the object is in the image
    std::string mask; ///< reference to its instance mask ("masks/3.png"), may be empty
    std::optional<Position3> position; ///< 3D centroid when known
    std::optional<Extent3> size;       ///< the extents perception measured, when it did
    std::optional<Position3> handle;   ///< where perception saw a drawer's or door's handle
    std::optional<Corners3> door;      ///< an open door's panel, seen apart from its body
    /// Seen lying on its side: its length's direction about the vertical, whole degrees from
    /// +x (the fingers close across it).
    std::optional<int> lyingAxis;

    bool operator==(const SceneNode&) const = default;
};

/// The node's attributes as text shows them (JSON, prompts, diffs, the graph view): the free
/// ones and its measured geometry as "size", "handle", "door" ("x0 y0 z0 x1 y1 z1") and
/// "pose": "lying" with "axis" (degrees), so sessions and prompts read as before.
std::map<std::string, std::string> attributesAsText(const SceneNode& node);
/// "size", "handle", "door" and "pose"/"axis" among the free attributes (read from JSON,
/// written by a VLM) take the place of the node's typed fields when they read as such (three
/// numbers, six, "lying" with a whole number of degrees); anything else stays a free
/// attribute and leaves the field unknown.
void takeTypedAttributes(SceneNode& node);

struct SceneEdge {
    std::string from;
    Relation relation = Relation::On;
    std::string to;

    bool operator==(const SceneEdge&) const = default;
};

/// How far a drawer seen open is pulled out, from perception's "opening" (m); nullopt for one
/// not seen so (closed, not a drawer, or no such attribute).
std::optional<double> drawerOpening(const SceneNode& node);
/// A drawer out this far (m) is as open as drawers come; one seen open less far stuck part way
/// (or was left so) and may be opened further.
inline constexpr double kDrawerPulledOut = 0.15;
inline bool openPartWay(const SceneNode& node) {
    const auto o = drawerOpening(node);
    return o && *o < kDrawerPulledOut;
}

/// "cup front drawer_blue"
std::string toText(const SceneEdge& edge);

/// The same fact in one spelling: (a, Below, b) becomes (b, Above, a), Right becomes Left,
/// Behind becomes Front. Inside and On have no inverse and stay as they are.
SceneEdge canonical(const SceneEdge& edge);

struct SceneGraph {
    std::vector<SceneNode> nodes;
    std::vector<SceneEdge> edges;

    const SceneNode* node(std::string_view id) const;
    SceneNode* node(std::string_view id);
    bool contains(std::string_view id) const { return node(id) != nullptr; }
    std::vector<std::string> ids() const;

    /// True when the graph states the relation, in this spelling or its inverse.
    bool hasRelation(std::string_view from, Relation relation, std::string_view to) const;

    /// Ids of the objects the graph places in front of `id`: potential obstacles for a
    /// manipulation of `id` (paper, III-C, criterion c), but what lies inside `id`. In the order
    /// the edges list them.
    std::vector<std::string> objectsInFrontOf(std::string_view id) const;

    /// Every structural problem, one sentence each: empty or malformed ids, duplicate ids,
    /// edges naming missing nodes, edges from a node to itself. Empty when the graph is sound.
    std::vector<std::string> problems() const;

    bool operator==(const SceneGraph&) const = default;
};

/// The graph and, when the gripper holds `held` and the graph has no node for it (a held object
/// is often lifted out of the camera's view, yet a plan may name it), a node of category
/// "held_object" for it.
SceneGraph withHeldObject(SceneGraph graph, const std::string& held);

/// An id is one word of letters, digits, '_', '-' or '.', so plans can name it in text.
bool isValidObjectId(std::string_view id);

/// One changed field of a node present in both graphs. `field` is "category", "color",
/// "state", "position" or "attributes.<key>"; an absent value reads as an empty string.
struct NodeChange {
    std::string id;
    std::string field;
    std::string before;
    std::string after;

    bool operator==(const NodeChange&) const = default;
};

/// What changed between two graphs; relations compare in canonical spelling.
struct GraphDiff {
    std::vector<std::string> appeared;
    std::vector<std::string> disappeared;
    std::vector<NodeChange> changed;
    std::vector<SceneEdge> addedRelations;
    std::vector<SceneEdge> removedRelations;

    bool empty() const;
    /// One line per change, for a validator prompt or an operator's log.
    std::string describe() const;

    bool operator==(const GraphDiff&) const = default;
};

struct DiffOptions {
    /// A node whose position moves less than this (metres) has not moved: depth noise.
    double moveTolerance = 0.02;
};

/// The graph as a prompt needs it, in few bytes: one line per node ("drawer_blue: drawer, blue,
/// closed") and one per relation in canonical spelling ("cup front drawer_blue"). Ids,
/// categories, colours, free attributes, states and relations are all kept; image boxes, mask
/// references and 3D positions, which a planner does not reason with, are left out.
std::string compactText(const SceneGraph& graph);

GraphDiff diffGraphs(const SceneGraph& before, const SceneGraph& after,
                     const DiffOptions& options = {});

// JSON. from_json throws JsonError naming the field and the problem; nodes, edges and node
// references are checked, unknown fields are rejected so typos do not pass unnoticed.
void to_json(nlohmann::json& j, const SceneNode& node);
void from_json(const nlohmann::json& j, SceneNode& node);
void to_json(nlohmann::json& j, const SceneEdge& edge);
void from_json(const nlohmann::json& j, SceneEdge& edge);
void to_json(nlohmann::json& j, const SceneGraph& graph);
void from_json(const nlohmann::json& j, SceneGraph& graph);
void to_json(nlohmann::json& j, const NodeChange& change);
void from_json(const nlohmann::json& j, NodeChange& change);
void to_json(nlohmann::json& j, const GraphDiff& diff);
void from_json(const nlohmann::json& j, GraphDiff& diff);

} // namespace evlm
