#include "robot/sim/scenefile.h"

#include "engine/jsonreader.h"
#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "engine/scenegraph.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

namespace evlm::sim {

namespace {

// What no tabletop scene exceeds: the loader refuses it with a message rather than take
// seconds (or crash) on it.
constexpr std::size_t kMaxObjects = 500;
constexpr std::size_t kMaxIdLength = 64;
constexpr std::size_t kMaxStack = 32;
constexpr double kMaxExtent = 5.0; ///< metres
constexpr double kMaxReach = 10.0; ///< metres from the base

std::string metres(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return buffer;
}

using detail::JsonReader;
using nlohmann::json;

const std::map<std::string, Eigen::Vector3f, std::less<>>& colorTable() {
    static const std::map<std::string, Eigen::Vector3f, std::less<>> table = {
        {"red", {0.80f, 0.10f, 0.10f}},        {"green", {0.15f, 0.60f, 0.20f}},
        {"blue", {0.15f, 0.30f, 0.80f}},       {"yellow", {0.95f, 0.85f, 0.15f}},
        {"orange", {0.95f, 0.55f, 0.10f}},     {"purple", {0.45f, 0.20f, 0.55f}},
        {"brown", {0.45f, 0.28f, 0.12f}},      {"wood", {0.70f, 0.52f, 0.32f}},
        {"white", {0.92f, 0.92f, 0.90f}},      {"black", {0.10f, 0.10f, 0.10f}},
        {"gray", {0.50f, 0.50f, 0.52f}},       {"silver", {0.75f, 0.76f, 0.78f}},
        {"pink", {0.95f, 0.55f, 0.70f}},       {"beige", {0.88f, 0.80f, 0.64f}},
        {"cardboard", {0.72f, 0.58f, 0.40f}},  {"dark_green", {0.10f, 0.35f, 0.15f}},
        {"light_blue", {0.55f, 0.75f, 0.95f}}, {"cream", {0.96f, 0.93f, 0.80f}},
    };
    return table;
}

Eigen::Vector3d readVector3(const JsonReader& in, const char* what) {
    in.expectArray();
    if (in.size() != 3) {
        in.fail(std::string("expected ") + what + " as three numbers, found " +
                std::to_string(in.size()));
    }
    return {in.element(0).number(), in.element(1).number(), in.element(2).number()};
}

/// "pose": "upright" or "lying", "yaw": degrees about the vertical. Furniture stands as placed,
/// facing the robot; what rests on or in something, or is held, may lie and turn.
void readPose(const JsonReader& in, Object& o) {
    const std::string pose = in.optionalString("pose");
    if (pose == "lying") {
        o.pose = Pose::Lying;
    } else if (!pose.empty() && pose != "upright") {
        in.failAt("pose", "unknown pose \"" + pose + "\"; use upright or lying");
    }
    if (auto yaw = in.optionalField("yaw")) {
        const double degrees = yaw->number();
        if (!std::isfinite(degrees) || std::abs(degrees) > 360) {
            yaw->fail("a turn in degrees about the vertical, from -360 to 360");
        }
        o.yaw = degrees * M_PI / 180.0;
    }
    const bool turned = o.lying() || o.yaw != 0.0;
    if (turned && (o.placement.kind == Placement::Kind::Fixed || o.isOpenable())) {
        in.failAt(o.lying() ? "pose" : "yaw",
                  o.id + " is furniture (fixed or opening): it stands as placed, facing the "
                         "robot; only what rests on or in something, or is held, lies or turns");
    }
}

/// "id" and "category": an id of one word, a category the knowledge base knows.
void readIdentity(const JsonReader& in, Object& o, const KnowledgeBase& kb) {
    const JsonReader id = in.field("id");
    o.id = id.string();
    if (o.id.size() > kMaxIdLength) {
        id.fail("an id of " + std::to_string(o.id.size()) + " characters (\"" + o.id.substr(0, 24) +
                "...\"); ids are at most " + std::to_string(kMaxIdLength));
    }
    if (!isValidObjectId(o.id)) {
        id.fail("\"" + o.id + "\" is not an id: one word of letters, digits, '_', '-' or '.'");
    }
    const JsonReader category = in.field("category");
    o.category = category.string();
    if (!kb.hasCategory(o.category)) {
        category.fail("unknown category \"" + o.category +
                      "\"; add it to resources/knowledge/categories.json or use a known one");
    }
}

/// "color" by name, or "rgb".
void readColour(const JsonReader& in, Object& o) {
    o.color = in.optionalString("color");
    if (auto rgb = in.optionalField("rgb")) {
        const Eigen::Vector3d v = readVector3(*rgb, "[r, g, b] from 0 to 1");
        if (v.minCoeff() < 0 || v.maxCoeff() > 1) {
            rgb->fail("each of r, g, b goes from 0 to 1");
        }
        o.rgb = v.cast<float>();
    } else if (!o.color.empty()) {
        auto c = namedColor(o.color);
        if (!c) {
            std::string names;
            for (const auto& [name, value] : colorTable()) {
                names += (names.empty() ? "" : ", ") + name;
            }
            in.failAt("color", "unknown colour \"" + o.color + "\"; use one of " + names +
                                   ", or give \"rgb\"");
        }
        o.rgb = *c;
    }
}

/// "shape" and "size", within what a tabletop holds.
void readShape(const JsonReader& in, Object& o) {
    const std::string shape = in.optionalString("shape");
    if (shape.empty() || shape == "box") {
        o.shape = Shape::Box;
    } else if (shape == "cylinder") {
        o.shape = Shape::Cylinder;
    } else if (shape == "sphere") {
        o.shape = Shape::Sphere;
    } else {
        in.failAt("shape", "unknown shape \"" + shape + "\"; use box, cylinder or sphere");
    }
    const JsonReader size = in.field("size");
    o.size = readVector3(size, "[x, y, z] in metres");
    if (!o.size.allFinite() || o.size.minCoeff() <= 0) {
        size.fail("every extent must be positive");
    }
    if (o.size.maxCoeff() > kMaxExtent) {
        size.fail("an extent of " + metres(o.size.maxCoeff()) +
                  " m; nothing on a tabletop is larger than " + metres(kMaxExtent) + " m");
    }
}

/// Exactly one of "position", "on", "in" or "held", and an offset "at" on or in the parent.
void readPlacement(const JsonReader& in, Object& o, const KnowledgeBase& kb) {
    int placements = 0;
    for (const char* key : {"position", "on", "in", "held"}) {
        placements += in.has(key) ? 1 : 0;
    }
    if (placements != 1) {
        in.fail("give exactly one of \"position\" (fixed furniture), \"on\", \"in\" or "
                "\"held\"; found " +
                std::to_string(placements));
    }
    if (auto p = in.optionalField("position")) {
        o.placement.kind = Placement::Kind::Fixed;
        o.placement.position = readVector3(*p, "[x, y, z] in metres");
        const Eigen::Vector3d& at = o.placement.position;
        if (!at.allFinite() || std::abs(at.x()) > kMaxReach || std::abs(at.y()) > kMaxReach ||
            at.z() < -kMaxReach || at.z() > kMaxReach) {
            p->fail("a position within " + metres(kMaxReach) +
                    " m of the robot's base in every direction");
        }
    } else if (in.has("on") || in.has("in")) {
        const bool on = in.has("on");
        o.placement.kind = on ? Placement::Kind::On : Placement::Kind::In;
        o.placement.parent = in.requiredString(on ? "on" : "in");
    } else {
        if (!in.requiredBool("held")) {
            in.failAt("held", "write \"held\": true, or leave it out");
        }
        if (!kb.isA(o.category, "graspable")) {
            in.failAt("held", "a " + o.category +
                                  " cannot be in the gripper; only what can be "
                                  "grasped can be held");
        }
        o.placement.kind = Placement::Kind::Held;
    }
    if (auto at = in.optionalField("at")) {
        if (o.placement.kind != Placement::Kind::On && o.placement.kind != Placement::Kind::In) {
            at->fail("an offset only applies with \"on\" or \"in\"");
        }
        at->expectArray();
        if (at->size() != 2) {
            at->fail("expected [x, y] in metres from the parent's centre");
        }
        o.placement.offset = {at->element(0).number(), at->element(1).number()};
        if (!o.placement.offset.allFinite() ||
            o.placement.offset.cwiseAbs().maxCoeff() > kMaxExtent) {
            at->fail("an offset within " + metres(kMaxExtent) + " m of the parent's centre");
        }
    }
}

/// An openable kind's "mechanism", "state" and a drawer's "travel"; none of them for
/// another kind.
void readOpening(const JsonReader& in, Object& o, const KnowledgeBase& kb) {
    const bool openable = kb.isA(o.category, "openable");
    const std::string mechanism = in.optionalString("mechanism");
    if (openable) {
        if (mechanism == "drawer") {
            o.mechanism = Mechanism::Drawer;
        } else if (mechanism == "door_hinge_left") {
            o.mechanism = Mechanism::DoorHingeLeft;
        } else if (mechanism == "door_hinge_right") {
            o.mechanism = Mechanism::DoorHingeRight;
        } else {
            in.failAt("mechanism", mechanism.empty()
                                       ? "a " + o.category +
                                             " opens; say how: drawer, door_hinge_left or "
                                             "door_hinge_right"
                                       : "unknown mechanism \"" + mechanism +
                                             "\"; use drawer, door_hinge_left or "
                                             "door_hinge_right");
        }
        const JsonReader state = in.field("state");
        const std::string s = state.string();
        if (s != "open" && s != "closed") {
            state.fail("unknown state \"" + s + "\"; use open or closed");
        }
        o.open = s == "open";
        if (o.mechanism == Mechanism::Drawer) {
            if (o.placement.kind != Placement::Kind::Fixed) {
                in.failAt("position", "a drawer needs a fixed \"position\" (closed)");
            }
            const JsonReader travel = in.field("travel");
            o.travel = travel.number();
            if (o.travel <= 0 || o.travel > o.size.x()) {
                travel.fail("a drawer slides out between 0 and its depth (" +
                            std::to_string(o.size.x()) + " m)");
            }
        }
    } else {
        for (const char* key : {"state", "mechanism", "travel"}) {
            if (in.has(key)) {
                in.failAt(key, "a " + o.category +
                                   " does not open (the knowledge base does not call it "
                                   "openable)");
            }
        }
    }
}

/// "part_of" and "wall".
void readPartAndWall(const JsonReader& in, Object& o) {
    o.partOf = in.optionalString("part_of");
    if (o.partOf == o.id) {
        in.failAt("part_of", o.id + " cannot be part of itself");
    }
    if (auto wall = in.optionalField("wall")) {
        o.wall = wall->number();
        if (o.wall <= 0 || 2 * o.wall >= o.size.minCoeff()) {
            wall->fail("a wall is thinner than half the object");
        }
    }
}

Object readObject(const JsonReader& in, const KnowledgeBase& kb) {
    in.expectObject({"id", "category", "color", "rgb", "shape", "size", "position", "on", "in",
                     "at", "held", "state", "mechanism", "travel", "part_of", "wall", "pose",
                     "yaw"});
    Object o;
    readIdentity(in, o, kb);
    readColour(in, o);
    readShape(in, o);
    readPlacement(in, o, kb);
    readOpening(in, o, kb);
    readPartAndWall(in, o);
    readPose(in, o);
    return o;
}

} // namespace

json sceneObjectJson(const Object& o) {
    auto round = [](double v) {
        return std::round(v * 10000.0) / 10000.0;
    };
    auto vec = [&](const auto& v) {
        return json::array({round(v[0]), round(v[1]), round(v[2])});
    };
    json j = {{"id", o.id}, {"category", o.category}};
    if (!o.color.empty()) {
        j["color"] = o.color;
    } else {
        j["rgb"] = vec(o.rgb.template cast<double>());
    }
    j["shape"] = std::string(nameOf(o.shape));
    j["size"] = vec(o.size);
    switch (o.placement.kind) {
    case Placement::Kind::Fixed:
        j["position"] = vec(o.placement.position);
        break;
    case Placement::Kind::On:
    case Placement::Kind::In:
        j[o.placement.kind == Placement::Kind::On ? "on" : "in"] = o.placement.parent;
        j["at"] = json::array({round(o.placement.offset.x()), round(o.placement.offset.y())});
        break;
    case Placement::Kind::Held:
        j["held"] = true;
        break;
    }
    if (o.isOpenable()) {
        j["mechanism"] = std::string(nameOf(o.mechanism));
        j["state"] = o.open ? "open" : "closed";
        if (o.mechanism == Mechanism::Drawer) {
            j["travel"] = round(o.travel);
        }
    }
    if (!o.partOf.empty()) {
        j["part_of"] = o.partOf;
    }
    if (std::abs(o.wall - 0.01) > 1e-9) {
        j["wall"] = round(o.wall);
    }
    if (o.lying()) {
        j["pose"] = std::string(nameOf(o.pose));
    }
    if (o.yaw != 0.0) {
        j["yaw"] = std::round(o.yaw * 180.0 / M_PI * 100.0) / 100.0;
    }
    return j;
}

std::optional<Eigen::Vector3f> namedColor(std::string_view name) {
    auto it = colorTable().find(name);
    if (it == colorTable().end()) {
        return std::nullopt;
    }
    return it->second;
}

/// An object on or in another: the parent exists, holds or bears it, and the chain of
/// parents ends at something fixed within a stack a tabletop can hold.
void checkParent(const JsonReader& item, const Object& o, const World& world, std::size_t count,
                 const KnowledgeBase& kb) {
    if (o.placement.kind == Placement::Kind::On || o.placement.kind == Placement::Kind::In) {
        const bool on = o.placement.kind == Placement::Kind::On;
        const char* key = on ? "on" : "in";
        const Object* parent = world.find(o.placement.parent);
        if (!parent) {
            item.failAt(key, "\"" + o.placement.parent +
                                 "\" is not an object of this "
                                 "scene");
        }
        if (!on && !kb.isA(parent->category, "container")) {
            item.failAt(key, "a " + parent->category + " is not a container; put the " + o.id +
                                 " \"on\" it, or in a container");
        }
        if (on && !kb.isA(parent->category, "surface") && !kb.isA(o.category, "cover")) {
            item.failAt(key, "a " + parent->category +
                                 " has no surface to stand on; only covers such as a "
                                 "towel rest on objects");
        }
        // Walk up the chain: it must end at something fixed, within a stack height
        // a tabletop can hold (a longer chain is a loop or no tabletop).
        const Object* cur = &o;
        for (std::size_t depth = 0; cur; ++depth) {
            if (depth > std::min<std::size_t>(count, kMaxStack)) {
                item.failAt(key, depth > count
                                     ? "the chain of supports and containers from " + o.id +
                                           " loops back on itself"
                                     : "the chain of supports and containers from " + o.id +
                                           " is more than " + std::to_string(kMaxStack) +
                                           " objects deep; no tabletop stacks so high");
            }
            const auto k = cur->placement.kind;
            cur = (k == Placement::Kind::On || k == Placement::Kind::In)
                      ? world.find(cur->placement.parent)
                      : nullptr;
        }
    }
}

/// "solution": steps that name only objects of the scene.
void readSolution(const JsonReader& in, Scene& scene) {
    if (auto solution = in.optionalField("solution")) {
        try {
            scene.solution = parseActions(solution->string());
        } catch (const std::invalid_argument& e) {
            solution->fail(e.what());
        }
        for (const auto& step : scene.solution) {
            for (const ObjectRef* ref : {&step.object, &step.target}) {
                if (!ref->isEmpty() && !scene.world.find(ref->id)) {
                    solution->fail("\"" + toText(step) + "\" names \"" + ref->text() +
                                   "\", which is not an object of this scene");
                }
            }
        }
    }
}

Scene parseScene(const json& j, const std::string& file, const KnowledgeBase& kb) {
    const JsonReader in(j, "");
    Scene scene{.file = file, .world = World(kb)};
    try {
        in.expectObject(
            {"name", "title", "description", "goal", "formal_goal", "solution", "objects"});
        scene.name = in.requiredString("name");
        scene.title = in.optionalString("title");
        scene.description = in.optionalString("description");
        scene.goal = in.requiredString("goal");
        const JsonReader objects = in.field("objects");
        objects.expectArray();
        if (objects.size() > kMaxObjects) {
            objects.fail(std::to_string(objects.size()) + " objects; a scene has at most " +
                         std::to_string(kMaxObjects));
        }
        std::set<std::string, std::less<>> ids;
        for (std::size_t i = 0; i < objects.size(); ++i) {
            const JsonReader item = objects.element(i);
            Object o = readObject(item, kb);
            if (!ids.insert(o.id).second) {
                item.failAt("id", "\"" + o.id + "\" is already used by another object");
            }
            scene.world.add(std::move(o));
        }
        // References, now that every object is known.
        int held = 0;
        for (std::size_t i = 0; i < objects.size(); ++i) {
            const JsonReader item = objects.element(i);
            const Object& o = scene.world.objects()[i];
            held += o.placement.kind == Placement::Kind::Held ? 1 : 0;
            if (held > 1) {
                item.failAt("held", "the gripper holds one object at a time");
            }
            checkParent(item, o, scene.world, objects.size(), kb);
            if (!o.partOf.empty() && !scene.world.find(o.partOf)) {
                item.failAt("part_of", "\"" + o.partOf + "\" is not an object of this scene");
            }
        }
        for (const auto& problem : scene.world.problems()) {
            std::string where = "objects";
            for (std::size_t i = 0; i < scene.world.objects().size(); ++i) {
                if (problem.rfind(scene.world.objects()[i].id + " ", 0) == 0) {
                    where = "objects[" + std::to_string(i) + "]";
                    break;
                }
            }
            throw JsonError(where, problem);
        }
        const JsonReader goal = in.field("formal_goal");
        try {
            scene.formalGoal = FormalGoal::parse(goal.string(), &kb);
        } catch (const GoalError& e) {
            goal.fail(e.what());
        }
        readSolution(in, scene);
        for (const auto& id : scene.formalGoal.namedObjects()) {
            if (!scene.world.find(id)) {
                goal.fail("the goal names \"" + id + "\", which is not an object of this scene");
            }
        }
        try {
            scene.judgeBy(scene.formalGoal);
        } catch (const std::invalid_argument& e) {
            goal.fail(e.what());
        }
    } catch (const JsonError& e) {
        throw JsonError(e.path().empty() ? file : file + ": " + e.path(), e.problem());
    }
    return scene;
}

void Scene::judgeBy(const FormalGoal& goal) {
    judgedGoal = goal.bind([&](const std::string& d) -> std::optional<std::string> {
        try {
            return resolveDescription(d, world, world.knowledge());
        } catch (const DescriptionError& e) {
            throw std::invalid_argument(std::string("the goal's description cannot be judged: ") +
                                        e.what());
        }
    });
}

Scene loadScene(const std::string& path, const KnowledgeBase& kb) {
    return parseScene(readJsonFile(path), path, kb);
}

std::vector<std::string> shippedScenes() {
    std::vector<std::string> out;
    const std::filesystem::path dir = std::filesystem::path(resourceDir()) / "scenes";
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
        if (entry.path().extension() == ".json") {
            out.push_back(entry.path().string());
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

} // namespace evlm::sim
