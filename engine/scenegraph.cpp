#include "engine/scenegraph.h"

#include "engine/jsonread_p.h"
#include "engine/names_p.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>

namespace evlm {

namespace {

constexpr detail::EnumName<Relation> kRelationNames[] = {
    {Relation::Above, "above"},   {Relation::Below, "below"}, {Relation::Left, "left"},
    {Relation::Right, "right"},   {Relation::Front, "front"}, {Relation::Behind, "behind"},
    {Relation::Inside, "inside"}, {Relation::On, "on"},
};

std::string lower(std::string_view text) {
    std::string out(text);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
}

std::string formatPosition(const std::optional<Position3>& p) {
    if (!p) {
        return {};
    }
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "%.3f %.3f %.3f", p->x, p->y, p->z);
    return buffer;
}

std::string stateText(const std::optional<PartState>& state) {
    return state ? std::string(nameOf(*state)) : std::string();
}

} // namespace

std::string_view nameOf(Relation relation) {
    return detail::nameIn(kRelationNames, relation);
}

std::optional<Relation> relationFromString(std::string_view text) {
    return detail::findIn(kRelationNames, text);
}

const std::vector<Relation>& allRelations() {
    static const std::vector<Relation> all = detail::valuesIn(kRelationNames);
    return all;
}

std::string_view nameOf(PartState state) {
    return state == PartState::Open ? "open" : "closed";
}

std::optional<PartState> partStateFromString(std::string_view text) {
    const std::string key = lower(text);
    if (key == "open") {
        return PartState::Open;
    }
    if (key == "closed") {
        return PartState::Closed;
    }
    return std::nullopt;
}

std::string toText(const SceneEdge& edge) {
    return edge.from + " " + std::string(nameOf(edge.relation)) + " " + edge.to;
}

std::optional<double> drawerOpening(const SceneNode& node) {
    const auto it = node.attributes.find("opening");
    if (node.state != PartState::Open || it == node.attributes.end()) {
        return std::nullopt;
    }
    char* end = nullptr;
    const double v = std::strtod(it->second.c_str(), &end);
    if (end == it->second.c_str() || *end != '\0' || !std::isfinite(v) || v < 0) {
        return std::nullopt;
    }
    return v;
}

SceneEdge canonical(const SceneEdge& edge) {
    switch (edge.relation) {
    case Relation::Below:
        return {edge.to, Relation::Above, edge.from};
    case Relation::Right:
        return {edge.to, Relation::Left, edge.from};
    case Relation::Behind:
        return {edge.to, Relation::Front, edge.from};
    default:
        return edge;
    }
}

const SceneNode* SceneGraph::node(std::string_view id) const {
    auto it =
        std::find_if(nodes.begin(), nodes.end(), [&](const SceneNode& n) { return n.id == id; });
    return it == nodes.end() ? nullptr : &*it;
}

SceneNode* SceneGraph::node(std::string_view id) {
    auto it =
        std::find_if(nodes.begin(), nodes.end(), [&](const SceneNode& n) { return n.id == id; });
    return it == nodes.end() ? nullptr : &*it;
}

std::vector<std::string> SceneGraph::ids() const {
    std::vector<std::string> out;
    out.reserve(nodes.size());
    for (const auto& n : nodes) {
        out.push_back(n.id);
    }
    return out;
}

namespace {

/// The relation that says the same from the other side, if there is one.
std::optional<Relation> inverseOf(Relation r) {
    switch (r) {
    case Relation::Above:
        return Relation::Below;
    case Relation::Below:
        return Relation::Above;
    case Relation::Left:
        return Relation::Right;
    case Relation::Right:
        return Relation::Left;
    case Relation::Front:
        return Relation::Behind;
    case Relation::Behind:
        return Relation::Front;
    default:
        return std::nullopt;
    }
}

} // namespace

bool SceneGraph::hasRelation(std::string_view from, Relation relation, std::string_view to) const {
    // On the planner's hot path: compare in place, without building canonical copies.
    const auto inverse = inverseOf(relation);
    return std::any_of(edges.begin(), edges.end(), [&](const SceneEdge& e) {
        return (e.relation == relation && e.from == from && e.to == to) ||
               (inverse && e.relation == *inverse && e.from == to && e.to == from);
    });
}

std::vector<std::string> SceneGraph::objectsInFrontOf(std::string_view id) const {
    std::vector<std::string> out;
    for (const auto& e : edges) {
        const std::string* blocker = nullptr;
        if (e.relation == Relation::Front && e.to == id) {
            blocker = &e.from;
        } else if (e.relation == Relation::Behind && e.from == id) {
            blocker = &e.to;
        }
        if (blocker && *blocker != id && std::find(out.begin(), out.end(), *blocker) == out.end()) {
            out.push_back(*blocker);
        }
    }
    // What lies in `id` is in nobody's way of it (the fork seen in front of a dresser while its
    // drawer was pulled out, and remembered so).
    std::erase_if(out, [&](const std::string& b) {
        return std::any_of(edges.begin(), edges.end(), [&](const SceneEdge& e) {
            return e.from == b && e.to == id && e.relation == Relation::Inside;
        });
    });
    return out;
}

bool isValidObjectId(std::string_view id) {
    if (id.empty() || id.size() > 64) {
        return false;
    }
    return std::all_of(id.begin(), id.end(), [](unsigned char c) {
        return std::isalnum(c) || c == '_' || c == '-' || c == '.';
    });
}

std::vector<std::string> SceneGraph::problems() const {
    std::vector<std::string> out;
    std::set<std::string> seen;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const auto& id = nodes[i].id;
        const std::string where = "nodes[" + std::to_string(i) + "]";
        if (!isValidObjectId(id)) {
            out.push_back(where + ": id \"" + id +
                          "\" is not one word of letters, digits, '_', '-' or '.' "
                          "(write red_apple, not \"red apple\")");
        } else if (!seen.insert(id).second) {
            out.push_back(where + ": id \"" + id + "\" is used by an earlier node; ids are unique");
        }
    }
    std::set<std::string> edgesSeen;
    for (std::size_t i = 0; i < edges.size(); ++i) {
        const auto& e = edges[i];
        const std::string where = "edges[" + std::to_string(i) + "]";
        if (!contains(e.from)) {
            out.push_back(where + ".from: \"" + e.from + "\" is not a node of the graph");
        }
        if (!contains(e.to)) {
            out.push_back(where + ".to: \"" + e.to + "\" is not a node of the graph");
        }
        if (e.from == e.to) {
            out.push_back(where + ": an edge from \"" + e.from + "\" to itself says nothing");
        }
        if (!edgesSeen.insert(toText(canonical(e))).second) {
            out.push_back(where + ": \"" + toText(e) + "\" repeats an earlier edge");
        }
    }
    return out;
}

bool GraphDiff::empty() const {
    return appeared.empty() && disappeared.empty() && changed.empty() && addedRelations.empty() &&
           removedRelations.empty();
}

std::string GraphDiff::describe() const {
    if (empty()) {
        return "nothing changed\n";
    }
    std::string out;
    for (const auto& id : appeared) {
        out += "appeared: " + id + "\n";
    }
    for (const auto& id : disappeared) {
        out += "disappeared: " + id + "\n";
    }
    for (const auto& c : changed) {
        out += "changed: " + c.id + " " + c.field + " " + (c.before.empty() ? "(none)" : c.before) +
               " -> " + (c.after.empty() ? "(none)" : c.after) + "\n";
    }
    for (const auto& e : addedRelations) {
        out += "added relation: " + toText(e) + "\n";
    }
    for (const auto& e : removedRelations) {
        out += "removed relation: " + toText(e) + "\n";
    }
    return out;
}

std::string compactText(const SceneGraph& g) {
    std::string out = "objects:\n";
    for (const auto& n : g.nodes) {
        out += n.id + ": " + n.category;
        if (!n.color.empty()) {
            out += ", " + n.color;
        }
        if (n.state) {
            out += ", " + std::string(nameOf(*n.state));
        }
        // The extents (n.size) are geometry, not something to plan with: not listed.
        for (const auto& [k, v] : attributesAsText(n)) {
            if (k != "size") {
                out += ", " + k + "=" + v;
            }
        }
        out += "\n";
    }
    out += "relations:\n";
    std::set<std::string> seen;
    for (const auto& e : g.edges) {
        const std::string line = toText(canonical(e));
        if (seen.insert(line).second) {
            out += line + "\n";
        }
    }
    return out;
}

GraphDiff diffGraphs(const SceneGraph& before, const SceneGraph& after,
                     const DiffOptions& options) {
    GraphDiff diff;
    for (const auto& n : after.nodes) {
        if (!before.contains(n.id)) {
            diff.appeared.push_back(n.id);
        }
    }
    for (const auto& old : before.nodes) {
        const SceneNode* now = after.node(old.id);
        if (!now) {
            diff.disappeared.push_back(old.id);
            continue;
        }
        auto note = [&](std::string field, std::string a, std::string b) {
            if (a != b) {
                diff.changed.push_back({old.id, std::move(field), std::move(a), std::move(b)});
            }
        };
        note("category", old.category, now->category);
        note("color", old.color, now->color);
        note("state", stateText(old.state), stateText(now->state));
        // The extents compare as the attribute they are written as ("attributes.size").
        const auto was = attributesAsText(old);
        const auto is = attributesAsText(*now);
        std::set<std::string> keys;
        for (const auto& [k, v] : was) {
            keys.insert(k);
        }
        for (const auto& [k, v] : is) {
            keys.insert(k);
        }
        for (const auto& k : keys) {
            auto a = was.find(k);
            auto b = is.find(k);
            note("attributes." + k, a == was.end() ? std::string() : a->second,
                 b == is.end() ? std::string() : b->second);
        }
        if (old.position && now->position) {
            const double dx = old.position->x - now->position->x;
            const double dy = old.position->y - now->position->y;
            const double dz = old.position->z - now->position->z;
            if (std::sqrt(dx * dx + dy * dy + dz * dz) > options.moveTolerance) {
                note("position", formatPosition(old.position), formatPosition(now->position));
            }
        }
    }
    // Relations compare in canonical spelling, through sets: graphs of hundreds of objects
    // carry thousands of edges.
    auto canonicalSet = [](const SceneGraph& g) {
        std::vector<SceneEdge> order;
        std::set<std::string> keys;
        for (const auto& e : g.edges) {
            SceneEdge c = canonical(e);
            if (keys.insert(toText(c)).second) {
                order.push_back(std::move(c));
            }
        }
        return std::make_pair(std::move(order), std::move(keys));
    };
    const auto [a, aKeys] = canonicalSet(before);
    const auto [b, bKeys] = canonicalSet(after);
    for (const auto& e : b) {
        if (!aKeys.count(toText(e))) {
            diff.addedRelations.push_back(e);
        }
    }
    for (const auto& e : a) {
        if (!bKeys.count(toText(e))) {
            diff.removedRelations.push_back(e);
        }
    }
    return diff;
}

// --- JSON -------------------------------------------------------------------------------------

using nlohmann::json;

Extent3 extentToMm(double x, double y, double z) {
    // Through the text a size is written as, so a size kept typed is the one read back.
    return sizeFromText(sizeText({x, y, z})).value_or(Extent3{});
}

std::string sizeText(const Extent3& size) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "%.3f %.3f %.3f", size.x, size.y, size.z);
    return buffer;
}

std::optional<Extent3> sizeFromText(std::string_view text) {
    const std::string t(text);
    Extent3 s;
    if (std::sscanf(t.c_str(), "%lf %lf %lf", &s.x, &s.y, &s.z) != 3) {
        return std::nullopt;
    }
    for (double v : {s.x, s.y, s.z}) {
        if (!(v >= 0 && v < 100)) {
            return std::nullopt;
        }
    }
    return s;
}

namespace {

/// Three numbers of at most 100 m each way; nullopt for anything else.
std::optional<Position3> pointFromText(const std::string& text) {
    Position3 p;
    char rest = 0;
    if (std::sscanf(text.c_str(), "%lf %lf %lf %c", &p.x, &p.y, &p.z, &rest) != 3) {
        return std::nullopt;
    }
    for (double v : {p.x, p.y, p.z}) {
        if (!(std::abs(v) < 100)) {
            return std::nullopt;
        }
    }
    return p;
}

std::string pointText3(const Position3& p) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "%.3f %.3f %.3f", p.x, p.y, p.z);
    return buffer;
}

/// Two corners, each at most 100 m each way and the first nowhere beyond the second.
std::optional<Corners3> cornersFromText(const std::string& text) {
    Corners3 c;
    char rest = 0;
    if (std::sscanf(text.c_str(), "%lf %lf %lf %lf %lf %lf %c", &c.min.x, &c.min.y, &c.min.z,
                    &c.max.x, &c.max.y, &c.max.z, &rest) != 6) {
        return std::nullopt;
    }
    const double lo[] = {c.min.x, c.min.y, c.min.z}, hi[] = {c.max.x, c.max.y, c.max.z};
    for (int i = 0; i < 3; ++i) {
        if (!(std::abs(lo[i]) < 100) || !(std::abs(hi[i]) < 100) || lo[i] > hi[i]) {
            return std::nullopt;
        }
    }
    return c;
}

/// A whole number of degrees, -360 to 360.
std::optional<int> degreesFromText(const std::string& text) {
    int d = 0;
    char rest = 0;
    if (std::sscanf(text.c_str(), "%d %c", &d, &rest) != 1 || d < -360 || d > 360) {
        return std::nullopt;
    }
    return d;
}

/// The attribute `key`, taken out of the free ones into `field` when `read` reads it.
template <class T, class Read>
void take(SceneNode& node, const char* key, std::optional<T>& field, Read read) {
    const auto it = node.attributes.find(key);
    if (it == node.attributes.end()) {
        return;
    }
    field = read(it->second);
    if (field) {
        node.attributes.erase(it);
    }
}

} // namespace

Position3 positionToMm(double x, double y, double z) {
    // Through the text a handle is written as, so a point kept typed is the one read back.
    return pointFromText(pointText3({x, y, z})).value_or(Position3{});
}

std::map<std::string, std::string> attributesAsText(const SceneNode& node) {
    std::map<std::string, std::string> a = node.attributes;
    if (node.size) {
        a["size"] = sizeText(*node.size);
    }
    if (node.handle) {
        a["handle"] = pointText3(*node.handle);
    }
    if (node.door) {
        a["door"] = pointText3(node.door->min) + " " + pointText3(node.door->max);
    }
    if (node.lyingAxis) {
        a["pose"] = "lying";
        a["axis"] = std::to_string(*node.lyingAxis);
    }
    return a;
}

SceneGraph withHeldObject(SceneGraph graph, const std::string& held) {
    if (!held.empty() && !graph.contains(held)) {
        SceneNode node;
        node.id = held;
        node.category = "held_object";
        graph.nodes.push_back(std::move(node));
    }
    return graph;
}

void takeTypedAttributes(SceneNode& node) {
    take(node, "size", node.size, [](const std::string& t) { return sizeFromText(t); });
    take(node, "handle", node.handle, pointFromText);
    take(node, "door", node.door, cornersFromText);
    const auto pose = node.attributes.find("pose");
    if (pose != node.attributes.end() && pose->second == "lying") {
        take(node, "axis", node.lyingAxis, degreesFromText);
        if (node.lyingAxis) {
            node.attributes.erase("pose");
        }
    }
}

void to_json(json& j, const SceneNode& n) {
    j = json::object();
    j["id"] = n.id;
    j["category"] = n.category;
    if (!n.color.empty()) {
        j["color"] = n.color;
    }
    if (auto attributes = attributesAsText(n); !attributes.empty()) {
        j["attributes"] = std::move(attributes);
    }
    if (n.state) {
        j["state"] = std::string(nameOf(*n.state));
    }
    if (n.box) {
        j["box"] = {
            {"x", n.box->x}, {"y", n.box->y}, {"width", n.box->width}, {"height", n.box->height}};
    }
    if (!n.mask.empty()) {
        j["mask"] = n.mask;
    }
    if (n.position) {
        j["position"] = json::array({n.position->x, n.position->y, n.position->z});
    }
}

void to_json(json& j, const SceneEdge& e) {
    j = {{"from", e.from}, {"relation", std::string(nameOf(e.relation))}, {"to", e.to}};
}

void to_json(json& j, const SceneGraph& g) {
    j = {{"nodes", g.nodes}, {"edges", g.edges}};
}

void to_json(json& j, const NodeChange& c) {
    j = {{"id", c.id}, {"field", c.field}, {"before", c.before}, {"after", c.after}};
}

void to_json(json& j, const GraphDiff& d) {
    j = {{"appeared", d.appeared},
         {"disappeared", d.disappeared},
         {"changed", d.changed},
         {"added_relations", d.addedRelations},
         {"removed_relations", d.removedRelations}};
}

namespace detail {

static Relation readRelation(const JsonReader& in) {
    const std::string text = in.string();
    auto r = relationFromString(text);
    if (!r) {
        in.fail("unknown relation \"" + text +
                "\"; use above, below, left, right, front, behind, inside or on");
    }
    return *r;
}

static std::string readId(const JsonReader& in) {
    std::string id = in.string();
    if (!isValidObjectId(id)) {
        in.fail("\"" + id +
                "\" is not an object id: ids are one word of letters, digits, '_', '-' or '.' "
                "such as red_apple");
    }
    return id;
}

SceneNode readSceneNode(const JsonReader& in) {
    in.expectObject({"id", "category", "color", "attributes", "state", "box", "mask", "position"});
    SceneNode n;
    n.id = readId(in.field("id"));
    n.category = in.requiredString("category");
    if (n.category.empty()) {
        in.failAt("category", "is empty; name what the object is (\"banana\", \"drawer\")");
    }
    n.color = in.optionalString("color");
    if (auto attrs = in.optionalField("attributes")) {
        if (!attrs->value().is_object()) {
            attrs->fail("expected an object of text values, found " + describeType(attrs->value()));
        }
        for (const auto& item : attrs->value().items()) {
            n.attributes[item.key()] =
                JsonReader(item.value(), attrs->path() + "." + item.key()).string();
        }
        takeTypedAttributes(n);
    }
    if (auto s = in.optionalField("state")) {
        const std::string text = s->string();
        n.state = partStateFromString(text);
        if (!n.state) {
            s->fail("unknown state \"" + text + "\"; use open or closed, or leave it out");
        }
    }
    if (auto b = in.optionalField("box")) {
        b->expectObject({"x", "y", "width", "height"});
        n.box = ImageBox{b->field("x").integer(), b->field("y").integer(),
                         b->field("width").integer(), b->field("height").integer()};
        if (n.box->width <= 0 || n.box->height <= 0) {
            b->fail("width and height must be positive, found " + std::to_string(n.box->width) +
                    " x " + std::to_string(n.box->height));
        }
    }
    n.mask = in.optionalString("mask");
    if (auto p = in.optionalField("position")) {
        p->expectArray();
        if (p->size() != 3) {
            p->fail("expected [x, y, z] in metres, found " + std::to_string(p->size()) +
                    " numbers");
        }
        n.position =
            Position3{p->element(0).number(), p->element(1).number(), p->element(2).number()};
    }
    return n;
}

SceneEdge readSceneEdge(const JsonReader& in) {
    in.expectObject({"from", "relation", "to"});
    SceneEdge e;
    e.from = readId(in.field("from"));
    e.relation = readRelation(in.field("relation"));
    e.to = readId(in.field("to"));
    return e;
}

SceneGraph readSceneGraph(const JsonReader& in) {
    in.expectObject({"nodes", "edges"});
    SceneGraph g;
    const JsonReader nodes = in.field("nodes");
    nodes.expectArray();
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const JsonReader item = nodes.element(i);
        g.nodes.push_back(readSceneNode(item));
        for (std::size_t k = 0; k + 1 < g.nodes.size(); ++k) {
            if (g.nodes[k].id == g.nodes.back().id) {
                item.failAt("id", "\"" + g.nodes.back().id + "\" is already the id of nodes[" +
                                      std::to_string(k) + "]; ids are unique");
            }
        }
    }
    if (auto edges = in.optionalField("edges")) {
        edges->expectArray();
        for (std::size_t i = 0; i < edges->size(); ++i) {
            const JsonReader item = edges->element(i);
            SceneEdge e = readSceneEdge(item);
            for (const char* end : {"from", "to"}) {
                const std::string& id = std::string_view(end) == "from" ? e.from : e.to;
                if (!g.contains(id)) {
                    item.failAt(end, "\"" + id + "\" is not a node of the graph");
                }
            }
            if (e.from == e.to) {
                item.fail("an edge from \"" + e.from + "\" to itself says nothing");
            }
            g.edges.push_back(std::move(e));
        }
    }
    return g;
}

static NodeChange readNodeChange(const JsonReader& in) {
    in.expectObject({"id", "field", "before", "after"});
    return {in.requiredString("id"), in.requiredString("field"), in.optionalString("before"),
            in.optionalString("after")};
}

static std::vector<std::string> readIdList(const JsonReader& in) {
    in.expectArray();
    std::vector<std::string> out;
    for (std::size_t i = 0; i < in.size(); ++i) {
        out.push_back(readId(in.element(i)));
    }
    return out;
}

template <typename T, typename Read>
static std::vector<T> readList(const std::optional<JsonReader>& in, Read read) {
    std::vector<T> out;
    if (in) {
        in->expectArray();
        for (std::size_t i = 0; i < in->size(); ++i) {
            out.push_back(read(in->element(i)));
        }
    }
    return out;
}

} // namespace detail

void from_json(const json& j, SceneNode& n) {
    n = detail::readSceneNode(detail::JsonReader(j, ""));
}

void from_json(const json& j, SceneEdge& e) {
    e = detail::readSceneEdge(detail::JsonReader(j, ""));
}

void from_json(const json& j, SceneGraph& g) {
    g = detail::readSceneGraph(detail::JsonReader(j, ""));
}

void from_json(const json& j, NodeChange& c) {
    c = detail::readNodeChange(detail::JsonReader(j, ""));
}

void from_json(const json& j, GraphDiff& d) {
    using namespace detail;
    const JsonReader in(j, "");
    in.expectObject({"appeared", "disappeared", "changed", "added_relations", "removed_relations"});
    GraphDiff out;
    if (auto a = in.optionalField("appeared")) {
        out.appeared = readIdList(*a);
    }
    if (auto a = in.optionalField("disappeared")) {
        out.disappeared = readIdList(*a);
    }
    out.changed = readList<NodeChange>(in.optionalField("changed"), readNodeChange);
    out.addedRelations = readList<SceneEdge>(in.optionalField("added_relations"), readSceneEdge);
    out.removedRelations =
        readList<SceneEdge>(in.optionalField("removed_relations"), readSceneEdge);
    d = std::move(out);
}

} // namespace evlm
