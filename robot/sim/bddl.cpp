#include "robot/sim/bddl.h"

#include "engine/formalgoal.h"
#include "engine/jsonreader.h"
#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "engine/scenegraph.h"
#include "robot/armmodel.h"
#include "robot/sim/renderer.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/world.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <set>

namespace evlm::sim {

using detail::JsonReader;

namespace {

constexpr std::size_t kMaxText = 1 << 20; // bytes: a problem file is a few kilobytes
constexpr int kMaxDepth = 64;
constexpr std::size_t kMaxNodes = 100000;
constexpr std::size_t kMaxObjects = 80;
constexpr double kMaxSize = 2.0; // m

// The simulator's table: its top at z = 0, its centre where BDDL's table regions are measured
// from (x away from the robot, y to its left, as in robosuite's table frame).
const Eigen::Vector3d kTableSize(0.8, 1.4, 0.04);
const Eigen::Vector2d kTableCentre(0.55, 0.0);
/// m from one drawer's bottom to the next: three or more are shallower, so the top of the
/// cabinet stays where the arm can put things on it (LIBERO's cabinets hold bowls in drawers).
double drawerPitch(std::size_t drawers) {
    return drawers >= 3 ? 0.10 : 0.14;
}
constexpr double kDrawerTravel = 0.18; // m

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) {
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    return out;
}

/// The words of a name written with underscores: "stove_front_region" -> stove, front, region.
std::vector<std::string> wordsOf(std::string_view name) {
    std::vector<std::string> words;
    std::string w;
    for (char c : name) {
        if (c == '_') {
            if (!w.empty()) {
                words.push_back(std::move(w));
            }
            w.clear();
        } else {
            w += c;
        }
    }
    if (!w.empty()) {
        words.push_back(std::move(w));
    }
    return words;
}

std::string centimetres(double metres) {
    return std::to_string(static_cast<int>(std::lround(metres * 100))) + " cm";
}

/// Why `id` finds no room in `container`, in numbers: its size standing and laid on its side
/// against the inside's, and that through a door the arm puts things in standing.
std::string roomFor(const World& world, const std::string& id, const std::string& container) {
    Object laid = world.get(id);
    const Eigen::Vector3d standing = laid.size;
    laid.pose = Pose::Lying;
    const Eigen::Vector3d lying = laid.extents();
    const Eigen::Vector3d room = world.interior(container).sizes();
    const Object& t = world.get(container);
    const bool door = t.isOpenable() && t.mechanism != Mechanism::Drawer;
    std::string why = id + " stands " + centimetres(standing.z()) + " tall on " +
                      centimetres(standing.x()) + " by " + centimetres(standing.y());
    if (!door) {
        why += "; laid on its side it is " + centimetres(lying.x()) + " by " +
               centimetres(lying.y()) + " and " + centimetres(lying.z()) + " high";
    }
    why += "; the inside of " + container + " is " + centimetres(room.x()) + " by " +
           centimetres(room.y()) +
           (world.limitsHeight(container) ? " and " + centimetres(room.z()) + " high" : "");
    if (door) {
        why += ", and through a door the arm puts things in standing";
    }
    return why;
}

std::string listed(const std::vector<std::string>& items, std::size_t most = 12) {
    std::string out;
    for (std::size_t i = 0; i < items.size() && i < most; ++i) {
        out += (i == 0 ? "" : ", ") + items[i];
    }
    if (items.size() > most) {
        out += " and " + std::to_string(items.size() - most) + " more";
    }
    return out.empty() ? "none" : out;
}

// --- S-expressions -------------------------------------------------------------------------

struct Sexp {
    bool list = false;
    std::string atom;
    std::vector<Sexp> items;
    int line = 1;

    /// The first atom of a list, in lower case: "(:init ...)" -> ":init", "(On a b)" -> "on".
    std::string head() const {
        return list && !items.empty() && !items[0].list ? lower(items[0].atom) : std::string();
    }
};

class SexpReader {
public:
    SexpReader(std::string_view text, const std::string& file)
        : m_text(text)
        , m_file(file) {}

    std::vector<Sexp> readAll() {
        std::vector<Sexp> out;
        while (skipSpace()) {
            out.push_back(read(0));
        }
        return out;
    }

private:
    [[noreturn]] void fail(int line, const std::string& problem) const {
        throw BddlError(m_file + ":" + std::to_string(line) + ": " + problem);
    }

    bool skipSpace() {
        while (m_pos < m_text.size()) {
            const char c = m_text[m_pos];
            if (c == '\n') {
                ++m_line;
                ++m_pos;
            } else if (c == ';') {
                while (m_pos < m_text.size() && m_text[m_pos] != '\n') {
                    ++m_pos;
                }
            } else if (std::isspace(static_cast<unsigned char>(c))) {
                ++m_pos;
            } else {
                return true;
            }
        }
        return false;
    }

    Sexp read(int depth) {
        if (depth > kMaxDepth) {
            fail(m_line, "expressions nested more than " + std::to_string(kMaxDepth) +
                             " deep; a problem file needs a handful of levels");
        }
        if (++m_nodes > kMaxNodes) {
            fail(m_line, "more than " + std::to_string(kMaxNodes) +
                             " atoms and lists; this is not a problem file of a tabletop task");
        }
        Sexp s;
        s.line = m_line;
        const char c = m_text[m_pos];
        if (c == ')') {
            fail(m_line, "a ')' closes nothing; check the parentheses before it");
        }
        if (c == '(') {
            s.list = true;
            ++m_pos;
            while (true) {
                if (!skipSpace()) {
                    fail(s.line, "the '(' opened here is never closed; add the missing ')'");
                }
                if (m_text[m_pos] == ')') {
                    ++m_pos;
                    return s;
                }
                s.items.push_back(read(depth + 1));
            }
        }
        while (m_pos < m_text.size()) {
            const char a = m_text[m_pos];
            if (a == '(' || a == ')' || a == ';' || std::isspace(static_cast<unsigned char>(a))) {
                break;
            }
            s.atom += a;
            ++m_pos;
        }
        return s;
    }

    std::string_view m_text;
    const std::string& m_file;
    std::size_t m_pos = 0;
    int m_line = 1;
    std::size_t m_nodes = 0;
};

// --- The type table ------------------------------------------------------------------------

enum class RegionMeaning { In, On, Refused };

struct Body {
    std::string category;
    std::string color;
    std::optional<Shape> shape;
    std::optional<Eigen::Vector3d> size;
    std::optional<Mechanism> mechanism;
    std::optional<double> wall;
    std::vector<std::string> drawers; ///< region names, top first
    std::map<std::string, std::pair<RegionMeaning, std::string>> regions;

    /// Fills what this body leaves open from a more general one.
    void fillFrom(const Body& general) {
        if (color.empty()) {
            color = general.color;
        }
        shape = shape ? shape : general.shape;
        size = size ? size : general.size;
        mechanism = mechanism ? mechanism : general.mechanism;
        wall = wall ? wall : general.wall;
        if (drawers.empty()) {
            drawers = general.drawers;
        }
        for (const auto& [name, meaning] : general.regions) {
            regions.emplace(name, meaning);
        }
    }
};

Body readBody(const JsonReader& in, const KnowledgeBase& kb, bool withCategory) {
    if (withCategory) {
        in.expectObject(
            {"category", "color", "shape", "size", "mechanism", "wall", "drawers", "regions"});
    } else {
        in.expectObject(
            {"kind", "color", "shape", "size", "mechanism", "wall", "drawers", "regions"});
    }
    Body b;
    if (withCategory) {
        b.category = in.requiredString("category");
        if (!kb.hasCategory(b.category)) {
            in.failAt("category", "unknown category \"" + b.category +
                                      "\"; use one of resources/knowledge/categories.json");
        }
    }
    b.color = in.optionalString("color");
    if (!b.color.empty() && !namedColor(b.color)) {
        in.failAt("color", "unknown colour \"" + b.color +
                               "\"; use a colour name of resources/scenes/README.md");
    }
    if (in.has("shape")) {
        const std::string s = in.requiredString("shape");
        if (s == "box") {
            b.shape = Shape::Box;
        } else if (s == "cylinder") {
            b.shape = Shape::Cylinder;
        } else if (s == "sphere") {
            b.shape = Shape::Sphere;
        } else {
            in.failAt("shape", "unknown shape \"" + s + "\"; use box, cylinder or sphere");
        }
    }
    if (auto size = in.optionalField("size")) {
        size->expectArray();
        if (size->size() != 3) {
            size->fail("three extents [x, y, z] in metres");
        }
        Eigen::Vector3d v;
        for (int i = 0; i < 3; ++i) {
            v[i] = size->element(static_cast<std::size_t>(i)).number();
        }
        if (!v.allFinite() || v.minCoeff() <= 0 || v.maxCoeff() > kMaxSize) {
            size->fail("every extent must be positive and at most 2 m");
        }
        b.size = v;
    }
    if (in.has("mechanism")) {
        const std::string m = in.requiredString("mechanism");
        if (m == "door_hinge_left") {
            b.mechanism = Mechanism::DoorHingeLeft;
        } else if (m == "door_hinge_right") {
            b.mechanism = Mechanism::DoorHingeRight;
        } else {
            in.failAt("mechanism", "unknown mechanism \"" + m +
                                       "\"; use door_hinge_left or door_hinge_right (drawers "
                                       "are listed under \"drawers\")");
        }
    }
    if (auto wall = in.optionalField("wall")) {
        const double w = wall->number();
        if (!std::isfinite(w) || w <= 0 || w > 0.05) {
            wall->fail("a wall thickness between 0 and 0.05 m");
        }
        b.wall = w;
    }
    if (auto drawers = in.optionalField("drawers")) {
        drawers->expectArray();
        if (drawers->size() > 4) {
            drawers->fail("at most four drawers, one above the other");
        }
        for (std::size_t i = 0; i < drawers->size(); ++i) {
            b.drawers.push_back(lower(drawers->element(i).string()));
        }
    }
    if (auto regions = in.optionalField("regions")) {
        regions->expectMap();
        for (const auto& [name, value] : regions->value().items()) {
            const JsonReader r = regions->field(name);
            if (value.is_string()) {
                const std::string v = r.string();
                if (v != "in" && v != "on") {
                    r.fail("\"in\", \"on\" or {\"refuse\": reason}, not \"" + v + "\"");
                }
                b.regions[lower(name)] = {v == "in" ? RegionMeaning::In : RegionMeaning::On, ""};
            } else {
                r.expectObject({"refuse"});
                b.regions[lower(name)] = {RegionMeaning::Refused, r.requiredString("refuse")};
            }
        }
    }
    return b;
}

} // namespace

struct BddlTypes::Table {
    std::set<std::string> tables;
    std::map<std::string, Body> types;
    std::map<std::string, Body> categories;
    std::vector<std::pair<std::string, Body>> kinds;
    Body fallback;
};

BddlTypes BddlTypes::read(const nlohmann::json& j, const KnowledgeBase& kb) {
    const JsonReader in(j, "");
    in.expectObject({"description", "tables", "types", "categories", "kinds", "default"});
    auto t = std::make_shared<Table>();
    const JsonReader tables = in.field("tables");
    tables.expectArray();
    for (std::size_t i = 0; i < tables.size(); ++i) {
        t->tables.insert(lower(tables.element(i).string()));
    }
    const JsonReader types = in.field("types");
    types.expectMap();
    for (const auto& [name, value] : types.value().items()) {
        t->types[lower(name)] = readBody(types.field(name), kb, true);
    }
    const JsonReader categories = in.field("categories");
    categories.expectMap();
    for (const auto& [name, value] : categories.value().items()) {
        if (!kb.hasCategory(name)) {
            categories.failAt(name, "unknown category \"" + name +
                                        "\"; use one of resources/knowledge/categories.json");
        }
        t->categories[name] = readBody(categories.field(name), kb, false);
    }
    const JsonReader kinds = in.field("kinds");
    kinds.expectArray();
    for (std::size_t i = 0; i < kinds.size(); ++i) {
        const JsonReader k = kinds.element(i);
        const std::string kind = k.requiredString("kind");
        if (!kb.knowsTerm(kind)) {
            k.failAt("kind", "unknown kind \"" + kind +
                                 "\"; use a category, kind or property of the knowledge base");
        }
        t->kinds.emplace_back(kind, readBody(k, kb, false));
    }
    t->fallback = readBody(in.field("default"), kb, false);
    if (!t->fallback.size) {
        in.failAt("default", "the default body needs a \"size\"");
    }
    if (t->fallback.color.empty()) {
        t->fallback.color = "gray";
    }
    BddlTypes out;
    out.table = std::move(t);
    return out;
}

BddlTypes BddlTypes::load(const std::string& path, const KnowledgeBase& kb) {
    const nlohmann::json j = readJsonFile(path);
    try {
        return read(j, kb);
    } catch (const JsonError& e) {
        throw JsonError(e.path().empty() ? path : path + ": " + e.path(), e.problem());
    }
}

const BddlTypes& BddlTypes::shipped() {
    static const BddlTypes types =
        load(resourceDir() + "/bddl/types.json", KnowledgeBase::builtIn());
    return types;
}

namespace {

// --- The problem ---------------------------------------------------------------------------

struct Decl {
    std::string name;
    std::string type;
    int line = 1;
    bool fixture = false;
    Body body;
    bool table = false;
    bool fixed = false; ///< furniture: stands at a position, does not move
};

struct Region {
    std::string name; ///< as declared: "top_region"
    std::string target;
    std::string full; ///< "wooden_cabinet_1_top_region"
    int line = 1;
    std::optional<Eigen::AlignedBox2d> rect; ///< on a table, from its centre
};

/// What a name in :init or :goal stands for.
struct Ref {
    enum class Kind { Object, TableArea };
    Kind kind = Kind::Object;
    std::string object; ///< the simulated object's id (a drawer for a cabinet's region)
    /// How the name relates what is put there: a region says it ("contain_region": in), a
    /// plain object leaves it to the predicate.
    std::optional<RegionMeaning> meaning;
    Eigen::Vector2d centre{0, 0}; ///< TableArea: in the base frame
    std::string area;             ///< TableArea: the region's name
    std::string text;             ///< as written
};

/// A goal as the importer keeps it until the world is final and descriptions can be chosen.
struct GoalNode {
    enum class Kind { And, Or, Not, In, On, Open, Closed, OnArea };
    Kind kind = Kind::And;
    std::vector<GoalNode> children;
    std::string subject;
    std::string target;
    Eigen::Vector2d centre{0, 0}; ///< OnArea
    std::string area;             ///< OnArea: the region's name ("stove_front_region")
    int line = 1;
};

class Importer {
public:
    Importer(const std::string& file, const BddlTypes& types, const KnowledgeBase& kb,
             const robot::ArmModel& arm, const BddlOptions& options)
        : m_file(file)
        , m_types(*types.table)
        , m_kb(kb)
        , m_arm(arm)
        , m_options(options)
        , m_world(kb) {}

    BddlImport run(std::string_view text);

private:
    [[noreturn]] void fail(int line, const std::string& problem) const {
        throw BddlError(m_file + ":" + std::to_string(line) + ": " + problem);
    }
    void note(std::string text) { m_notes.push_back(std::move(text)); }

    void readProblem(const std::vector<Sexp>& forms);
    void readTyped(const Sexp& section, bool fixtures);
    void readRegions(const Sexp& section);
    Body bodyOf(const std::string& type, int line) const;

    Ref resolve(const Sexp& arg) const;
    std::string describeRefs() const;

    void buildWorld();
    /// The one table, the problem's or the simulator's.
    void addTable();
    /// Where (:init ...) puts each object (nullptr: on the table, for want of a place).
    using PlacedBy = std::map<std::string, const Sexp*>;
    PlacedBy placesInInit() const;
    /// Furniture first, where its region puts it.
    void placeFurniture(const PlacedBy& placedBy);
    /// Then what stands on or in something, each after what it stands on.
    void placeMovables(PlacedBy& placedBy);
    void addFixed(const Decl& d);
    bool fixedFits(const std::vector<std::string>& ids, bool withArm) const;
    void placeFixed(const Decl& d, const Eigen::Vector2d& desired);
    /// False, with the world as it was, when the table has no room for it.
    bool tryPlaceFixed(const Decl& d, const Eigen::Vector2d& desired);
    void placeMovable(const Decl& d, const Sexp& fact);
    /// What takes things on or in it keeps the space above it clear of where drawers and doors
    /// swing, or whatever is put there would block them.
    bool columnClear(const std::string& id) const;
    /// Nothing fixed stands in front of it if it is to be grasped, and, if it is fixed, it
    /// stands in front of nothing to grasp (what belongs to `parent` aside).
    bool unblocked(const std::string& id, const std::string& parent) const;
    bool reachable(const std::string& id) const;
    void applyStates();

    GoalNode readGoal(const Sexp& e) const;
    const GoalNode* movedAtom(const GoalNode& g) const;
    void hide();
    /// Puts `id` into `container` where it is in view and within reach; false, with `id` where
    /// it was, when there is no such place.
    bool tryHideIn(const std::string& id, const std::string& container);
    bool hideInAContainer(const std::string& id, const std::set<std::string>& avoid);
    bool hideInANewCabinet(const std::string& id);
    void hideUnderATowel(const std::string& id);
    void checkGoal(const GoalNode& g) const;
    /// A description that picks out `id` alone in the world as it is; the id when none does.
    std::string describe(const std::string& id, int depth = 0) const;
    std::string goalText(const GoalNode& g) const;

    const std::string& m_file;
    const BddlTypes::Table& m_types;
    const KnowledgeBase& m_kb;
    const robot::ArmModel& m_arm;
    BddlOptions m_options;

    std::string m_problem;
    std::string m_language;
    std::vector<Decl> m_decls;
    std::map<std::string, std::size_t> m_declIndex;
    std::vector<Region> m_regions;
    std::vector<Sexp> m_init;
    std::optional<Sexp> m_goal;
    std::string m_table = "table";

    World m_world;
    std::vector<std::string> m_notes;
    std::string m_hiddenIn;
};

void Importer::readProblem(const std::vector<Sexp>& forms) {
    if (forms.empty()) {
        fail(1, "the file is empty; a BDDL problem starts with (define (problem NAME) ...)");
    }
    const Sexp& def = forms.front();
    if (def.head() != "define") {
        fail(def.line, "a BDDL problem starts with (define (problem NAME) ...), not with " +
                           (def.list ? "(" + def.head() + " ...)" : "\"" + def.atom + "\""));
    }
    if (forms.size() > 1) {
        fail(forms[1].line, "text after the (define ...) form; a file holds one problem");
    }
    if (def.items.size() < 2 || def.items[1].head() != "problem" ||
        def.items[1].items.size() != 2 || def.items[1].items[1].list) {
        fail(def.line, "(define ...) must name its problem first: (define (problem NAME) ...)");
    }
    m_problem = def.items[1].items[1].atom;
    std::set<std::string> seen;
    for (std::size_t i = 2; i < def.items.size(); ++i) {
        const Sexp& s = def.items[i];
        const std::string key = s.head();
        if (key.empty() || key.front() != ':') {
            fail(s.line, "expected a section such as (:objects ...) or (:goal ...) inside "
                         "(define ...)");
        }
        if (!seen.insert(key).second) {
            fail(s.line, "a second (" + key + " ...) section; give each section once");
        }
        if (key == ":domain" || key == ":obj_of_interest" || key == ":requirements") {
            continue;
        }
        if (key == ":language") {
            std::function<void(const Sexp&)> words = [&](const Sexp& w) {
                if (w.list) {
                    for (const auto& x : w.items) {
                        words(x);
                    }
                } else {
                    m_language += (m_language.empty() ? "" : " ") + w.atom;
                }
            };
            for (std::size_t k = 1; k < s.items.size(); ++k) {
                words(s.items[k]);
            }
        } else if (key == ":regions") {
            readRegions(s);
        } else if (key == ":fixtures" || key == ":objects") {
            readTyped(s, key == ":fixtures");
        } else if (key == ":init") {
            m_init.assign(s.items.begin() + 1, s.items.end());
        } else if (key == ":goal") {
            if (s.items.size() != 2) {
                fail(s.line, "(:goal ...) holds one expression; join several with (And ...)");
            }
            m_goal = s.items[1];
        } else {
            note("The section (" + key + " ...) at line " + std::to_string(s.line) +
                 " means nothing to the simulator and was skipped.");
        }
    }
    if (!m_goal) {
        fail(def.line, "the problem has no (:goal ...); without one there is nothing to reach");
    }
}

void Importer::readTyped(const Sexp& section, bool fixtures) {
    std::vector<std::pair<std::string, int>> pending;
    for (std::size_t i = 1; i < section.items.size(); ++i) {
        const Sexp& a = section.items[i];
        if (a.list) {
            fail(a.line, "(" + section.head() +
                             " ...) lists names and types as \"name - type\", "
                             "not lists");
        }
        if (a.atom == "-") {
            if (pending.empty() || i + 1 >= section.items.size() || section.items[i + 1].list) {
                fail(a.line, "a '-' must stand between names and their type: \"plate_1 - plate\"");
            }
            const std::string type = lower(section.items[++i].atom);
            for (const auto& [name, line] : pending) {
                if (!isValidObjectId(name) || name.size() > 60) {
                    fail(line, "\"" + name +
                                   "\" cannot be an object's id: use one word of "
                                   "letters, digits, '_', '-' or '.'");
                }
                if (m_declIndex.count(name)) {
                    fail(line, "\"" + name +
                                   "\" is declared twice; give every object its own "
                                   "name");
                }
                if (m_decls.size() >= kMaxObjects) {
                    fail(line, "more than " + std::to_string(kMaxObjects) +
                                   " objects; a tabletop holds fewer");
                }
                Decl d;
                d.name = name;
                d.type = type;
                d.line = line;
                d.fixture = fixtures;
                d.table = m_types.tables.count(type) > 0;
                if (!d.table) {
                    d.body = bodyOf(type, line);
                    d.fixed = !m_kb.isA(d.body.category, "graspable") &&
                              (d.body.mechanism || !d.body.drawers.empty() ||
                               m_kb.isA(d.body.category, "furniture") ||
                               m_kb.isA(d.body.category, "appliance"));
                }
                m_declIndex[name] = m_decls.size();
                m_decls.push_back(std::move(d));
            }
            pending.clear();
        } else {
            pending.emplace_back(a.atom, a.line);
        }
    }
    if (!pending.empty()) {
        fail(pending.front().second, "\"" + pending.front().first + "\" has no type; write \"" +
                                         pending.front().first + " - TYPE\"");
    }
}

void Importer::readRegions(const Sexp& section) {
    for (std::size_t i = 1; i < section.items.size(); ++i) {
        const Sexp& r = section.items[i];
        if (!r.list || r.items.empty() || r.items[0].list) {
            fail(r.line, "a region is written (NAME (:target OBJECT) (:ranges ((x1 y1 x2 y2))))");
        }
        Region region;
        region.name = lower(r.items[0].atom);
        region.line = r.line;
        for (std::size_t k = 1; k < r.items.size(); ++k) {
            const Sexp& p = r.items[k];
            const std::string key = p.head();
            if (key == ":target") {
                if (p.items.size() != 2 || p.items[1].list) {
                    fail(p.line, "(:target OBJECT) names one object or fixture");
                }
                region.target = p.items[1].atom;
            } else if (key == ":ranges") {
                if (p.items.size() != 2 || !p.items[1].list || p.items[1].items.empty()) {
                    fail(p.line, "(:ranges ((x1 y1 x2 y2) ...)) lists rectangles of four numbers");
                }
                const Sexp& rects = p.items[1];
                for (const Sexp& rect : rects.items) {
                    if (!rect.list || rect.items.size() != 4) {
                        fail(rect.line, "a range is four numbers (x1 y1 x2 y2)");
                    }
                    double v[4];
                    for (int n = 0; n < 4; ++n) {
                        const Sexp& num = rect.items[static_cast<std::size_t>(n)];
                        char* end = nullptr;
                        v[n] = num.list ? NAN : std::strtod(num.atom.c_str(), &end);
                        if (num.list || end == num.atom.c_str() || *end != '\0' ||
                            !std::isfinite(v[n]) || std::abs(v[n]) > 10) {
                            fail(num.line, "\"" + (num.list ? "(...)" : num.atom) +
                                               "\" is not a distance in metres");
                        }
                    }
                    if (!region.rect) {
                        region.rect = Eigen::AlignedBox2d(
                            Eigen::Vector2d(std::min(v[0], v[2]), std::min(v[1], v[3])),
                            Eigen::Vector2d(std::max(v[0], v[2]), std::max(v[1], v[3])));
                    }
                }
                if (rects.items.size() > 1) {
                    note("Region " + region.name + " (line " + std::to_string(r.line) + ") lists " +
                         std::to_string(rects.items.size()) +
                         " rectangles; its objects start in the first.");
                }
            } else if (key == ":yaw_rotation") {
                // Furniture in the simulator faces the robot; objects stand upright.
                bool turned = false;
                std::function<void(const Sexp&)> any = [&](const Sexp& x) {
                    if (x.list) {
                        for (const auto& y : x.items) {
                            any(y);
                        }
                    } else {
                        const double a = std::strtod(x.atom.c_str(), nullptr);
                        turned = turned || (std::isfinite(a) && std::abs(a) > 1e-6);
                    }
                };
                for (std::size_t n = 1; n < p.items.size(); ++n) {
                    any(p.items[n]);
                }
                if (turned) {
                    note("Region " + region.name +
                         " turns its objects (:yaw_rotation); in the "
                         "simulator furniture faces the robot and objects keep their axes.");
                }
            }
        }
        if (region.target.empty()) {
            fail(r.line, "region " + region.name + " has no (:target OBJECT)");
        }
        region.full = region.target + "_" + region.name;
        m_regions.push_back(std::move(region));
    }
}

Body Importer::bodyOf(const std::string& type, int line) const {
    Body b;
    if (auto it = m_types.types.find(type); it != m_types.types.end()) {
        b = it->second;
    } else {
        // Numbers in a type name ("chefmate_8_frypan") name nothing.
        std::vector<std::string> words = wordsOf(type);
        std::erase_if(words, [](const std::string& w) {
            return std::all_of(w.begin(), w.end(),
                               [](char d) { return std::isdigit(static_cast<unsigned char>(d)); });
        });
        std::size_t start = words.size();
        for (std::size_t s = 0; s < words.size(); ++s) {
            std::string joined = words[s];
            for (std::size_t k = s + 1; k < words.size(); ++k) {
                joined += "_" + words[k];
            }
            if (auto it = m_types.types.find(joined); it != m_types.types.end()) {
                b = it->second;
                start = s;
                break;
            }
            if (m_kb.hasCategory(joined)) {
                b.category = joined;
                start = s;
                break;
            }
        }
        if (start == words.size()) {
            fail(line, "the type \"" + type +
                           "\" names no category of the knowledge base "
                           "(resources/knowledge/categories.json); add it to "
                           "resources/bddl/types.json with the category it is, or use a type "
                           "whose last words name one (\"red_mug\")");
        }
        for (std::size_t s = 0; s < start; ++s) {
            if (namedColor(words[s]) && b.color.empty()) {
                b.color = words[s];
            }
        }
        if (b.color.empty()) {
            // A colour word fused with the next ("dark_green") is one colour.
            for (std::size_t s = 0; s + 1 < start; ++s) {
                if (namedColor(words[s] + "_" + words[s + 1])) {
                    b.color = words[s] + "_" + words[s + 1];
                }
            }
        }
    }
    if (auto it = m_types.categories.find(b.category); it != m_types.categories.end()) {
        b.fillFrom(it->second);
    }
    for (const auto& [kind, body] : m_types.kinds) {
        if (m_kb.isA(b.category, kind)) {
            b.fillFrom(body);
            break;
        }
    }
    b.fillFrom(m_types.fallback);
    if (b.mechanism && !m_kb.isA(b.category, "openable")) {
        b.mechanism.reset();
    }
    if (!b.mechanism && m_kb.isA(b.category, "hinged") && b.drawers.empty()) {
        b.mechanism = Mechanism::DoorHingeLeft;
    }
    if (m_kb.isA(b.category, "openable") && !b.mechanism && b.drawers.empty()) {
        fail(line, "a " + b.category + " (type \"" + type +
                       "\") opens, but the type table says neither how (a door's hinge) nor "
                       "which drawers it has; add the type to resources/bddl/types.json with "
                       "\"mechanism\" or \"drawers\"");
    }
    return b;
}

std::string Importer::describeRefs() const {
    std::vector<std::string> names;
    for (const auto& d : m_decls) {
        names.push_back(d.name);
    }
    std::vector<std::string> regions;
    for (const auto& r : m_regions) {
        regions.push_back(r.full);
    }
    return "the file declares " + listed(names) + " and the regions " + listed(regions);
}

Ref Importer::resolve(const Sexp& arg) const {
    if (arg.list) {
        fail(arg.line, "expected the name of an object or a region, not a list");
    }
    Ref ref;
    ref.text = arg.atom;
    // A region: declared, or a fixture's name and a region name it has.
    const Region* region = nullptr;
    for (const auto& r : m_regions) {
        if (r.full == arg.atom) {
            region = &r;
        }
    }
    std::string target;
    std::string name;
    if (region) {
        target = region->target;
        name = region->name;
    } else if (auto it = m_declIndex.find(arg.atom); it != m_declIndex.end()) {
        const Decl& d = m_decls[it->second];
        ref.object = d.table ? m_table : d.name;
        if (!d.table && !d.body.drawers.empty()) {
            ref.object = d.name; // the cabinet itself: its top, or an error where a drawer is meant
        }
        return ref;
    } else {
        for (const auto& d : m_decls) {
            if (arg.atom.size() > d.name.size() + 1 && arg.atom.starts_with(d.name + "_") &&
                d.name.size() > target.size()) {
                target = d.name;
                name = lower(arg.atom.substr(d.name.size() + 1));
            }
        }
    }
    auto it = m_declIndex.find(target);
    if (it == m_declIndex.end()) {
        fail(arg.line,
             "\"" + arg.atom + "\" names no object, fixture or region; " + describeRefs());
    }
    const Decl& d = m_decls[it->second];
    if (d.table) {
        if (!region || !region->rect) {
            fail(arg.line, "\"" + arg.atom +
                               "\" is a region of the table without (:ranges ...); "
                               "give it the rectangle where its objects go");
        }
        ref.kind = Ref::Kind::TableArea;
        ref.object = m_table;
        ref.meaning = RegionMeaning::On;
        ref.centre = kTableCentre + region->rect->center();
        ref.area = region->name;
        return ref;
    }
    const Body& b = d.body;
    if (auto k = std::find(b.drawers.begin(), b.drawers.end(), name); k != b.drawers.end()) {
        ref.object = d.name + "_" + name;
        ref.meaning = RegionMeaning::In;
        return ref;
    }
    if (auto k = b.regions.find(name); k != b.regions.end()) {
        if (k->second.first == RegionMeaning::Refused) {
            fail(arg.line, "\"" + arg.atom + "\": " + k->second.second);
        }
        ref.object = d.name;
        ref.meaning = k->second.first;
        return ref;
    }
    ref.object = d.name;
    if (name == "top_side" || name == "cook_region" || name.ends_with("_side")) {
        ref.meaning = RegionMeaning::On;
    } else if (name.ends_with("contain_region") || name == "heating_region" ||
               m_kb.isA(b.category, "container")) {
        ref.meaning = RegionMeaning::In;
    } else if (m_kb.isA(b.category, "surface")) {
        ref.meaning = RegionMeaning::On;
    }
    if (!b.drawers.empty() && ref.meaning != RegionMeaning::On) {
        std::vector<std::string> drawers;
        for (const auto& dr : b.drawers) {
            drawers.push_back(d.name + "_" + dr);
        }
        fail(arg.line, "\"" + arg.atom + "\": " + d.name + " (a " + b.category +
                           ") has the drawers " + listed(drawers) + " and its top " + d.name +
                           "_top_side; name one of them");
    }
    if (!ref.meaning) {
        fail(arg.line, "\"" + arg.atom + "\": a " + b.category +
                           " has no inside and no top in the simulator, so its region " + name +
                           " cannot be expressed");
    }
    return ref;
}

// --- The world -----------------------------------------------------------------------------

void Importer::addFixed(const Decl& d) {
    const Body& b = d.body;
    Object o;
    o.id = d.name;
    o.category = b.category;
    o.color = b.color;
    o.rgb = namedColor(b.color).value_or(Eigen::Vector3f(0.5f, 0.5f, 0.5f));
    o.shape = b.shape.value_or(Shape::Box);
    o.size = *b.size;
    o.placement.kind = Placement::Kind::Fixed;
    o.wall = b.wall.value_or(0.01);
    if (!b.drawers.empty()) {
        o.size.z() = 0.02 + drawerPitch(b.drawers.size()) * static_cast<double>(b.drawers.size());
        o.size.x() = std::max(o.size.x(), kDrawerTravel + 0.06);
    } else if (b.mechanism && m_kb.isA(b.category, "openable")) {
        o.mechanism = *b.mechanism;
    }
    m_world.add(o);
    for (std::size_t i = 0; i < b.drawers.size(); ++i) {
        Object dr;
        dr.id = d.name + "_" + b.drawers[i];
        dr.category = "drawer";
        dr.color = b.color;
        dr.rgb = o.rgb;
        dr.size =
            Eigen::Vector3d(o.size.x(), o.size.y() - 0.02, drawerPitch(b.drawers.size()) - 0.02);
        dr.placement.kind = Placement::Kind::Fixed;
        dr.mechanism = Mechanism::Drawer;
        dr.travel = kDrawerTravel;
        dr.partOf = d.name;
        m_world.add(dr);
    }
}

/// Whether the camera sees the whole box: every corner falls inside the image, away from its
/// edges. What stands at the table's corners is out of the simulated D435's view, as in the lab.
bool inView(const Eigen::AlignedBox3d& box) {
    static const CameraSetup setup;
    static const Eigen::Isometry3d baseToCamera = setup.cameraToBase().inverse();
    constexpr double kMargin = 10; // px
    const CameraIntrinsics& k = setup.intrinsics;
    for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d p =
            baseToCamera * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
        if (p.z() < 0.1) {
            return false;
        }
        const double u = k.fx * p.x() / p.z() + k.cx;
        const double v = k.fy * p.y() / p.z() + k.cy;
        if (u < kMargin || u > k.width - kMargin || v < kMargin || v > k.height - kMargin) {
            return false;
        }
    }
    return true;
}

/// The simulated arm as the importer's checks drive it: no failures, no trajectories.
SimulatedArmOptions dryRun() {
    SimulatedArmOptions o;
    o.dryRun = true;
    return o;
}

/// The parts that move with a piece of furniture: itself and its drawers.
std::vector<std::string> partsOf(const World& w, const std::string& id) {
    std::vector<std::string> ids{id};
    for (const auto& o : w.objects()) {
        if (o.partOf == id) {
            ids.push_back(o.id);
        }
    }
    return ids;
}

void setFixedAt(World& w, const std::vector<std::string>& ids, const Eigen::Vector2d& xy) {
    Object* main = w.find(ids.front());
    const Eigen::Vector3d base(xy.x(), xy.y(), 0.0);
    main->placement.position = base;
    const std::size_t drawers = ids.size() - 1;
    for (std::size_t i = 1; i < ids.size(); ++i) {
        Object* dr = w.find(ids[i]);
        const double z =
            0.02 + drawerPitch(drawers) * static_cast<double>(drawers - i); // top first
        dr->placement.position = Eigen::Vector3d(xy.x() - 0.015, xy.y(), z);
    }
}

bool Importer::fixedFits(const std::vector<std::string>& ids, bool withArm) const {
    const std::set<std::string> own(ids.begin(), ids.end());
    Eigen::AlignedBox3d mine = m_world.box(ids.front());
    Eigen::AlignedBox3d reach = mine;
    for (const auto& id : ids) {
        reach.extend(m_world.sweptRegion(id).isEmpty() ? mine : m_world.sweptRegion(id));
    }
    const double tableMinX = kTableCentre.x() - kTableSize.x() / 2;
    const double tableMaxX = kTableCentre.x() + kTableSize.x() / 2;
    if (mine.min().x() < tableMinX - 1e-9 || mine.max().x() > tableMaxX + 1e-9 ||
        mine.min().y() < -kTableSize.y() / 2 - 1e-9 || mine.max().y() > kTableSize.y() / 2 + 1e-9 ||
        reach.min().x() < tableMinX - 0.03) {
        return false;
    }
    // The camera sees its foot, its front, and its drawers pulled out (what they hold); the
    // back of a tall top may leave the image, as it does in the lab, and so may a door swung
    // wide open.
    Eigen::AlignedBox3d foot = mine;
    foot.max().z() = foot.min().z() + 0.01;
    Eigen::AlignedBox3d front = mine;
    front.max().x() = front.min().x() + 0.01;
    if (!inView(foot) || !inView(front)) {
        return false;
    }
    for (const auto& id : ids) {
        if (m_world.get(id).mechanism == Mechanism::Drawer && !inView(m_world.sweptRegion(id))) {
            return false;
        }
    }
    constexpr double kGap = 0.03;
    for (const auto& o : m_world.objects()) {
        if (own.count(o.id) || o.id == m_table) {
            continue;
        }
        Eigen::AlignedBox3d theirs = m_world.box(o.id);
        Eigen::AlignedBox3d theirReach = theirs;
        if (!m_world.sweptRegion(o.id).isEmpty()) {
            theirReach.extend(m_world.sweptRegion(o.id));
        }
        Eigen::AlignedBox3d padded = mine;
        padded.min() -= Eigen::Vector3d(kGap, kGap, 0);
        padded.max() += Eigen::Vector3d(kGap, kGap, 0);
        if (!padded.intersection(theirReach).isEmpty() || !reach.intersection(theirs).isEmpty()) {
            return false;
        }
    }
    if (!withArm) {
        return true;
    }
    // Every door and drawer opens and closes again with the arm's own kinematics.
    for (const auto& id : ids) {
        const Object& o = m_world.get(id);
        if (!o.isOpenable()) {
            continue;
        }
        World copy = m_world;
        SimulatedArm arm(copy, m_arm, dryRun());
        const Primitive first = o.open ? Primitive::Close : Primitive::Open;
        const Primitive second = o.open ? Primitive::Open : Primitive::Close;
        for (Primitive p : {first, second}) {
            const Action a = p == Primitive::Open ? Action::open(ObjectRef::node(id))
                                                  : Action::close(ObjectRef::node(id));
            if (arm.execute(a).outcome != PrimitiveOutcome::Succeeded) {
                return false;
            }
        }
    }
    // What stands on it or goes into it must be within reach: the middle of its top, from
    // high enough above to carry a bowl or a book onto it.
    const Eigen::AlignedBox3d box = m_world.box(ids.front());
    const double above = m_kb.isA(m_world.get(ids.front()).category, "surface") ? 0.16 : 0.05;
    const Eigen::Vector3d top(box.center().x(), box.center().y(), box.max().z() + above);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = top;
    pose.linear() =
        Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    World copy = m_world;
    const SimulatedArm arm(copy, m_arm, dryRun());
    return arm.canReach(pose);
}

void Importer::placeFixed(const Decl& d, const Eigen::Vector2d& desired) {
    if (!tryPlaceFixed(d, desired)) {
        const Eigen::Vector3d size = *d.body.size;
        fail(d.line, "no place on the table for " + d.name + " (a " + d.body.category + " of " +
                         centimetres(size.x()) + " by " + centimetres(size.y()) +
                         ") where it stands clear of the other furniture, in the camera's view "
                         "and where the arm reaches it; the simulator's table is 0.8 m by 1.4 m: "
                         "use fewer or smaller fixtures");
    }
}

bool Importer::tryPlaceFixed(const Decl& d, const Eigen::Vector2d& desired) {
    const World before = m_world;
    addFixed(d);
    const std::vector<std::string> ids = partsOf(m_world, d.name);
    const Eigen::Vector3d size = m_world.get(d.name).size;
    std::vector<Eigen::Vector2d> candidates;
    const double step = 0.02;
    const double x0 = kTableCentre.x() - kTableSize.x() / 2 + size.x() / 2;
    const double x1 = kTableCentre.x() + kTableSize.x() / 2 - size.x() / 2;
    const double y0 = -kTableSize.y() / 2 + size.y() / 2;
    const double y1 = kTableSize.y() / 2 - size.y() / 2;
    for (double x = x0; x <= x1 + 1e-9; x += step) {
        for (double y = y0; y <= y1 + 1e-9; y += step) {
            candidates.emplace_back(x, y);
        }
    }
    if (desired.x() >= x0 && desired.x() <= x1 && desired.y() >= y0 && desired.y() <= y1) {
        candidates.insert(candidates.begin(), desired);
    }
    std::stable_sort(candidates.begin(), candidates.end(), [&](const auto& a, const auto& b) {
        return (a - desired).squaredNorm() < (b - desired).squaredNorm() - 1e-12;
    });
    int armTests = 0;
    for (const auto& c : candidates) {
        setFixedAt(m_world, ids, c);
        if (!fixedFits(ids, false)) {
            continue;
        }
        if (fixedFits(ids, true)) {
            if ((c - desired).norm() > 0.02) {
                note(d.name + " stands " + centimetres((c - desired).norm()) +
                     " from where its region puts it, to keep clear of other furniture and "
                     "within the arm's reach.");
            }
            return true;
        }
        if (++armTests > 400) {
            break;
        }
    }
    m_world = before;
    return false;
}

bool Importer::reachable(const std::string& id) const {
    World copy = m_world;
    // Whatever it is inside opens first, as a plan would open it.
    std::string parent = copy.get(id).placement.parent;
    for (int guard = 0; !parent.empty() && guard < 16; ++guard) {
        const Object& p = copy.get(parent);
        if (p.isOpenable() && !p.open) {
            copy.setOpen(parent, true);
        }
        parent = p.placement.kind == Placement::Kind::Fixed ? "" : p.placement.parent;
    }
    SimulatedArm arm(copy, m_arm, dryRun());
    return arm.execute(Action::grasp(ObjectRef::node(id))).outcome == PrimitiveOutcome::Succeeded;
}

/// Nothing the arm cannot move stands in front of what it must grasp, as perception would see
/// it (level, overlapping across, within 12 cm before it; a margin on each): the verifier
/// refuses a GRASP behind an obstacle, and a wine rack cannot be put aside.
bool inFront(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
    const double z = std::min(a.max().z(), b.max().z()) - std::max(a.min().z(), b.min().z());
    const double y = std::min(a.max().y(), b.max().y()) - std::max(a.min().y(), b.min().y());
    const double narrower = std::min(a.sizes().y(), b.sizes().y());
    const double gap = b.min().x() - a.max().x();
    return z > 0.0 && y > 0.2 * narrower && gap > -0.04 && gap < 0.16 &&
           a.center().x() < b.min().x() + 0.02;
}

/// Where the region puts it, else as near as there is room: the layout is the task's (a bowl
/// beside the plate), so lanes before other objects are not kept clear; only the sweep of doors
/// and drawers is. Then nearer the middle of what it stands on, then around.
std::vector<Eigen::Vector2d> spotsToTry(const Eigen::Vector2d& prefer) {
    std::vector<Eigen::Vector2d> prefers = {prefer, prefer * 0.5, Eigen::Vector2d(0, 0)};
    for (double r : {0.1, 0.2, 0.3}) {
        for (int k = 0; k < 8; ++k) {
            const double a = k * std::numbers::pi / 4;
            prefers.push_back(prefer + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
        }
    }
    return prefers;
}

bool Importer::columnClear(const std::string& id) const {
    const std::string& category = m_world.get(id).category;
    if (!m_kb.isA(category, "surface") && !m_kb.isA(category, "container")) {
        return true;
    }
    Eigen::AlignedBox3d column = m_world.box(id);
    column.max().z() += 0.2;
    for (const auto& other : m_world.objects()) {
        if (!other.isOpenable() || m_world.sweptRegion(other.id).isEmpty()) {
            continue;
        }
        Eigen::AlignedBox3d swept = m_world.sweptRegion(other.id);
        swept.min() -= Eigen::Vector3d(0.06, 0.03, 0.0);
        swept.max() += Eigen::Vector3d(0.0, 0.03, 0.0);
        const Eigen::AlignedBox3d both = column.intersection(swept);
        if (!both.isEmpty() && both.sizes().minCoeff() > 1e-3) {
            return false;
        }
    }
    return true;
}

bool Importer::unblocked(const std::string& id, const std::string& parent) const {
    const bool graspable = m_kb.isA(m_world.get(id).category, "graspable");
    const Eigen::AlignedBox3d mine = m_world.box(id);
    for (const auto& other : m_world.objects()) {
        if (other.id == id || other.id == m_table || m_world.isIn(id, other.id) ||
            m_world.isOn(id, other.id) || other.partOf == parent ||
            m_world.belongsTo(id, other.id) || other.placement.parent == id) {
            continue;
        }
        const bool otherMoves = m_kb.isA(other.category, "graspable");
        const Eigen::AlignedBox3d theirs = m_world.box(other.id);
        if (graspable && !otherMoves && inFront(theirs, mine)) {
            return false; // it would stand behind furniture
        }
        if (!graspable && otherMoves && inFront(mine, theirs)) {
            return false; // it would stand before something to grasp
        }
    }
    return true;
}

void Importer::placeMovable(const Decl& d, const Sexp& fact) {
    const std::string pred = fact.head();
    const Ref where = resolve(fact.items[2]);
    const bool in = where.meaning ? *where.meaning == RegionMeaning::In : pred == "in";
    const Object* parent = m_world.find(where.object);
    if (!parent) {
        fail(fact.line, "internal: " + where.object + " is not placed yet");
    }
    if (in && !m_kb.isA(parent->category, "container")) {
        fail(fact.line, "(" + fact.items[0].atom + " " + d.name + " " + where.text + "): a " +
                            parent->category + " holds nothing inside in the simulator; put " +
                            d.name + " on it with (On ...)");
    }
    if (!in && !m_kb.isA(parent->category, "surface") && !m_kb.isA(d.body.category, "cover")) {
        fail(fact.line, "(" + fact.items[0].atom + " " + d.name + " " + where.text + "): a " +
                            parent->category + " has no top to stand things on in the simulator");
    }
    Object o;
    o.id = d.name;
    o.category = d.body.category;
    o.color = d.body.color;
    o.rgb = namedColor(d.body.color).value_or(Eigen::Vector3f(0.5f, 0.5f, 0.5f));
    o.shape = d.body.shape.value_or(Shape::Box);
    o.size = *d.body.size;
    o.wall = d.body.wall.value_or(0.01);
    if (d.body.mechanism && m_kb.isA(d.body.category, "openable")) {
        o.mechanism = *d.body.mechanism;
    }
    o.placement.kind = in ? Placement::Kind::In : Placement::Kind::On;
    o.placement.parent = where.object;
    const Eigen::Vector2d prefer = where.kind == Ref::Kind::TableArea
                                       ? Eigen::Vector2d(where.centre - kTableCentre)
                                       : Eigen::Vector2d(0, 0);
    o.placement.offset = prefer;
    m_world.add(o);
    Object* placed = m_world.find(d.name);
    const bool graspable = m_kb.isA(o.category, "graspable");
    for (const auto& p : spotsToTry(prefer)) {
        const auto spot = m_world.freeSpot(d.name, o.placement.kind, where.object, p, false);
        if (!spot) {
            continue;
        }
        placed->placement.offset = *spot;
        if (!m_world.problems().empty() || !inView(m_world.box(d.name)) || !columnClear(d.name) ||
            !unblocked(d.name, where.object) || (graspable && !reachable(d.name))) {
            continue;
        }
        if ((*spot - prefer).norm() > 0.03) {
            note(d.name + " stands " + centimetres((*spot - prefer).norm()) +
                 " from where its region puts it, to keep clear of the others, in view and "
                 "within the arm's reach.");
        }
        return;
    }
    fail(fact.line, d.name + " (a " + o.category + " of " + centimetres(o.size.x()) + " by " +
                        centimetres(o.size.y()) + " by " + centimetres(o.size.z()) +
                        ") finds no free place " + (in ? "in " : "on ") + where.object +
                        " where the arm can grasp it; give it a region with room, or fewer "
                        "objects there");
}

void Importer::addTable() {
    // The one table.
    const Decl* table = nullptr;
    for (const auto& d : m_decls) {
        if (d.table) {
            if (table) {
                fail(d.line, d.name + " is a second table (after " + table->name +
                                 "); the simulator has one table");
            }
            table = &d;
        }
    }
    if (table) {
        m_table = table->name;
    } else {
        note("The problem declares no table; its objects stand on the simulator's table.");
        if (m_declIndex.count("table")) {
            fail(m_decls[m_declIndex["table"]].line,
                 "an object named \"table\" that is not a table; rename it");
        }
    }
    Object t;
    t.id = m_table;
    t.category = "table";
    t.color = "beige";
    t.rgb = *namedColor("beige");
    t.size = kTableSize;
    t.placement.kind = Placement::Kind::Fixed;
    t.placement.position = Eigen::Vector3d(kTableCentre.x(), kTableCentre.y(), -kTableSize.z());
    m_world.add(t);
}

Importer::PlacedBy Importer::placesInInit() const {
    PlacedBy placedBy;
    for (const Sexp& f : m_init) {
        const std::string p = f.head();
        if (p == "on" || p == "in") {
            if (f.items.size() != 3) {
                fail(f.line, "(" + f.items[0].atom + " OBJECT WHERE) takes two names");
            }
            const Sexp& subject = f.items[1];
            auto it = subject.list ? m_declIndex.end() : m_declIndex.find(subject.atom);
            if (it == m_declIndex.end()) {
                fail(f.line, "\"" + (subject.list ? std::string("(...)") : subject.atom) +
                                 "\" is no declared object; " + describeRefs());
            }
            if (m_decls[it->second].table) {
                fail(f.line, "the table " + subject.atom +
                                 " stands where it stands; only "
                                 "objects are placed");
            }
            if (placedBy.count(subject.atom)) {
                fail(f.line, subject.atom + " is placed twice in (:init ...), first at line " +
                                 std::to_string(placedBy[subject.atom]->line));
            }
            placedBy[subject.atom] = &f;
        } else if (p == "open" || p == "close" || p == "closed") {
            if (f.items.size() != 2) {
                fail(f.line, "(" + f.items[0].atom + " OBJECT) takes one name");
            }
        } else if (p == "not" && f.items.size() == 2 &&
                   (f.items[1].head() == "open" || f.items[1].head() == "close" ||
                    f.items[1].head() == "closed")) {
            // (Not (Open x)): the default for what opens.
        } else {
            fail(f.line, "the simulator cannot start from (" +
                             (f.list && !f.items.empty() && !f.items[0].list ? f.items[0].atom
                                                                             : std::string("...")) +
                             " ...): (:init ...) may place objects with On and In and set "
                             "states with Open and Close");
        }
    }
    return placedBy;
}

void Importer::placeFurniture(const PlacedBy& placedBy) {
    // Furniture first, where its region puts it.
    for (const auto& d : m_decls) {
        if (d.table || !d.fixed) {
            continue;
        }
        Eigen::Vector2d desired(kTableCentre.x() + 0.2, 0.0);
        if (auto it = placedBy.find(d.name); it != placedBy.end()) {
            const Ref where = resolve(it->second->items[2]);
            if (where.kind != Ref::Kind::TableArea && where.object != m_table) {
                fail(it->second->line, d.name + " is furniture in the simulator (a " +
                                           d.body.category + ") and stands on the table; (" +
                                           it->second->items[0].atom + " " + d.name + " " +
                                           where.text + ") cannot be expressed");
            }
            if (where.kind == Ref::Kind::TableArea) {
                desired = where.centre;
            }
        } else {
            note(d.name + " has no place in (:init ...); it stands at the back of the table.");
        }
        placeFixed(d, desired);
    }
}

void Importer::placeMovables(PlacedBy& placedBy) {
    // Then what stands on or in something, each after what it stands on.
    std::set<std::string> done;
    for (const auto& d : m_decls) {
        if (d.table || d.fixed) {
            done.insert(d.name);
        }
    }
    std::vector<const Decl*> left;
    for (const auto& d : m_decls) {
        if (!done.count(d.name)) {
            left.push_back(&d);
        }
    }
    while (!left.empty()) {
        bool progress = false;
        for (auto it = left.begin(); it != left.end();) {
            const Decl& d = **it;
            auto by = placedBy.find(d.name);
            if (by == placedBy.end()) {
                note(d.name + " has no place in (:init ...); it stands on the table.");
                Sexp fact;
                fact.list = true;
                fact.line = d.line;
                fact.items.resize(3);
                fact.items[0].atom = "On";
                fact.items[1].atom = d.name;
                fact.items[2].atom = m_table;
                placedBy[d.name] = nullptr;
                placeMovable(d, fact);
                done.insert(d.name);
                it = left.erase(it);
                progress = true;
                continue;
            }
            if (!by->second) {
                ++it;
                continue;
            }
            const Ref where = resolve(by->second->items[2]);
            const Object* parent = m_world.find(where.object);
            if (!parent) {
                ++it;
                continue;
            }
            placeMovable(d, *by->second);
            done.insert(d.name);
            it = left.erase(it);
            progress = true;
        }
        if (!progress) {
            const Decl& d = *left.front();
            fail(placedBy[d.name]->line, "(:init ...) places " + d.name +
                                             " on or in something that is itself placed on " +
                                             d.name + " (a loop); break the chain");
        }
    }
}

void Importer::buildWorld() {
    addTable();
    PlacedBy placedBy = placesInInit();
    placeFurniture(placedBy);
    placeMovables(placedBy);
}

void Importer::applyStates() {
    for (const Sexp& f : m_init) {
        const std::string p = f.head();
        if (p != "open" && p != "close" && p != "closed") {
            continue;
        }
        const Ref r = resolve(f.items[1]);
        Object* o = m_world.find(r.object);
        if (!o || (!o->isOpenable())) {
            if (o && partsOf(m_world, r.object).size() > 1) {
                fail(f.line, "(" + f.items[0].atom + " " + r.text + "): " + r.object +
                                 " opens by its drawers; name one");
            }
            fail(f.line, "(" + f.items[0].atom + " " + r.text + "): a " +
                             (o ? o->category : std::string("region")) +
                             " does not open or close in the simulator");
        }
        m_world.setOpen(r.object, p == "open");
    }
}

// --- The goal ------------------------------------------------------------------------------

GoalNode Importer::readGoal(const Sexp& e) const {
    GoalNode g;
    g.line = e.line;
    const std::string h = e.head();
    if (h == "and" || h == "or") {
        g.kind = h == "and" ? GoalNode::Kind::And : GoalNode::Kind::Or;
        if (e.items.size() < 2) {
            fail(e.line, "(" + e.items[0].atom + ") joins nothing; give it expressions");
        }
        for (std::size_t i = 1; i < e.items.size(); ++i) {
            g.children.push_back(readGoal(e.items[i]));
        }
        return g;
    }
    if (h == "not") {
        if (e.items.size() != 2) {
            fail(e.line, "(Not e) takes one expression");
        }
        g.kind = GoalNode::Kind::Not;
        g.children.push_back(readGoal(e.items[1]));
        return g;
    }
    if (h == "on" || h == "in") {
        if (e.items.size() != 3) {
            fail(e.line, "(" + e.items[0].atom + " OBJECT WHERE) takes two names");
        }
        const Ref subject = resolve(e.items[1]);
        const Object* s = m_world.find(subject.object);
        if (subject.kind != Ref::Kind::Object || !s || !m_kb.isA(s->category, "graspable")) {
            fail(e.line, "\"" + e.items[1].atom + "\" cannot be moved by the arm (" +
                             (s ? "a " + s->category + " is not graspable"
                                : std::string("it is a region")) +
                             "), so the goal cannot put it anywhere");
        }
        const Ref where = resolve(e.items[2]);
        g.subject = subject.object;
        g.target = where.object;
        if (where.kind == Ref::Kind::TableArea) {
            g.kind = GoalNode::Kind::OnArea;
            g.centre = where.centre;
            g.area = where.area;
            return g;
        }
        const bool in = where.meaning ? *where.meaning == RegionMeaning::In : h == "in";
        const Object* t = m_world.find(where.object);
        if (in && !m_kb.isA(t->category, "container")) {
            fail(e.line, "(" + e.items[0].atom + " ...): a " + t->category +
                             " holds nothing inside in the simulator");
        }
        if (where.object == subject.object) {
            fail(e.line, "the goal puts " + subject.object + " into itself");
        }
        g.kind = in ? GoalNode::Kind::In : GoalNode::Kind::On;
        return g;
    }
    if (h == "open" || h == "close" || h == "closed") {
        if (e.items.size() != 2) {
            fail(e.line, "(" + e.items[0].atom + " OBJECT) takes one name");
        }
        const Ref r = resolve(e.items[1]);
        const Object* o = m_world.find(r.object);
        if (!o || !o->isOpenable()) {
            if (o && partsOf(m_world, r.object).size() > 1) {
                fail(e.line, "(" + e.items[0].atom + " " + r.text + "): " + r.object +
                                 " opens by its drawers; name one, as " + r.object + "_top_region");
            }
            fail(e.line, "(" + e.items[0].atom + " " + r.text + "): a " +
                             (o ? o->category : std::string("region")) +
                             " does not open or close in the simulator");
        }
        g.kind = h == "open" ? GoalNode::Kind::Open : GoalNode::Kind::Closed;
        g.subject = r.object;
        return g;
    }
    const std::string name =
        e.list && !e.items.empty() && !e.items[0].list ? e.items[0].atom : std::string("...");
    fail(e.line, "the simulator cannot express the predicate " + name +
                     ": its primitives are GRASP, PLACE, OPEN and CLOSE, so goals may use On, "
                     "In, Open and Close, joined by And, Or and Not");
}

const GoalNode* Importer::movedAtom(const GoalNode& g) const {
    switch (g.kind) {
    case GoalNode::Kind::In:
    case GoalNode::Kind::On:
    case GoalNode::Kind::OnArea:
        return &g;
    case GoalNode::Kind::And:
    case GoalNode::Kind::Or:
        for (const auto& c : g.children) {
            if (const GoalNode* m = movedAtom(c)) {
                return m;
            }
        }
        return nullptr;
    default:
        return nullptr;
    }
}

/// The places of a goal, in and on what, its object should not be hidden in.
void destinations(const GoalNode& g, std::set<std::string>& out) {
    if (!g.target.empty()) {
        out.insert(g.target);
    }
    if (g.kind == GoalNode::Kind::Open || g.kind == GoalNode::Kind::Closed) {
        out.insert(g.subject);
    }
    for (const auto& c : g.children) {
        destinations(c, out);
    }
}

bool Importer::tryHideIn(const std::string& id, const std::string& container) {
    Object* o = m_world.find(id);
    const Placement before = o->placement;
    o->placement.kind = Placement::Kind::In;
    o->placement.parent = container;
    for (double pull : {1.0, 0.0}) {
        const auto spot = m_world.freeSpot(id, Placement::Kind::In, container,
                                           Eigen::Vector2d(0, 0) * pull, false);
        if (!spot) {
            continue;
        }
        o->placement.offset = *spot;
        if (m_world.problems().empty() && inView(m_world.box(id)) && reachable(id)) {
            return true;
        }
    }
    o->placement = before;
    return false;
}

bool Importer::hideInAContainer(const std::string& id, const std::set<std::string>& avoid) {
    // Not a drawer below another one: opened together, the upper one hides what the lower holds.
    auto covered = [&](const Object& o) {
        return std::any_of(m_world.objects().begin(), m_world.objects().end(),
                           [&](const Object& p) {
                               return !o.partOf.empty() && p.partOf == o.partOf && p.id != o.id &&
                                      p.placement.position.z() > o.placement.position.z();
                           });
    };
    for (const auto& o : m_world.objects()) {
        if (!o.isOpenable() || !m_kb.isA(o.category, "container") || avoid.count(o.id) ||
            m_world.isIn(o.id, id) || covered(o)) {
            continue;
        }
        const std::string container = o.id;
        if (tryHideIn(id, container)) {
            m_world.setOpen(container, false);
            m_hiddenIn = container;
            note("--explore: " + id + " starts inside " + container + ", closed.");
            return true;
        }
    }
    return false;
}

bool Importer::hideInANewCabinet(const std::string& id) {
    const Eigen::Vector3d size = m_world.get(id).size;
    const bool drawerFits = size.x() <= 0.28 && size.y() <= 0.22 && size.z() <= 0.11;
    Decl cabinet;
    cabinet.name = "explore_cabinet";
    for (int n = 2; m_world.find(cabinet.name); ++n) {
        cabinet.name = "explore_cabinet_" + std::to_string(n);
    }
    cabinet.line = m_goal->line;
    cabinet.fixed = true;
    if (drawerFits) {
        cabinet.type = "dresser";
        cabinet.body.category = "dresser";
        cabinet.body.color = "brown";
        cabinet.body.size = Eigen::Vector3d(0.3, 0.26, 0.16);
        cabinet.body.drawers = {"drawer"};
    } else {
        cabinet.type = "cabinet";
        cabinet.body.category = "cabinet";
        cabinet.body.color = "wood";
        cabinet.body.size =
            Eigen::Vector3d(std::max(0.3, size.x() + 0.08), std::max(0.32, size.y() + 0.08),
                            std::max(0.3, size.z() + 0.08));
        cabinet.body.mechanism = Mechanism::DoorHingeLeft;
        cabinet.body.wall = 0.015;
    }
    const World before = m_world;
    const std::string drawer = drawerFits ? cabinet.name + "_drawer" : cabinet.name;
    if (tryPlaceFixed(cabinet, Eigen::Vector2d(kTableCentre.x() + 0.2, -0.4)) &&
        m_world.problems().empty() && tryHideIn(id, drawer)) {
        m_world.setOpen(drawer, false);
        m_hiddenIn = drawer;
        note("--explore: " + id + " starts inside " + drawer + (drawerFits ? ", the drawer" : "") +
             " of a cabinet added for it, closed.");
        return true;
    }
    m_world = before;
    return false;
}

void Importer::hideUnderATowel(const std::string& id) {
    const Eigen::Vector3d size = m_world.get(id).size;
    Object towel;
    towel.id = "explore_towel";
    for (int n = 2; m_world.find(towel.id); ++n) {
        towel.id = "explore_towel_" + std::to_string(n);
    }
    towel.category = "towel";
    towel.color = "white";
    towel.rgb = *namedColor("white");
    towel.size = Eigen::Vector3d(size.x() + 0.08, size.y() + 0.08, 0.01);
    towel.placement.kind = Placement::Kind::On;
    towel.placement.parent = id;
    if (size.z() < 0.04) {
        fail(m_goal->line, "--explore: no closed container " + id +
                               " fits in and no room for a cabinet; a towel over " + id + " (" +
                               centimetres(size.z()) +
                               " tall) would lie flat and hide nothing. Import it without "
                               "--explore");
    }
    if (m_kb.isA(m_world.get(id).category, "surface")) {
        fail(m_goal->line, "--explore: no closed container " + id +
                               " fits in and no room for a cabinet; a towel on " + id +
                               " would lie on its top, not hide it (a " + m_world.get(id).category +
                               " is a surface). Import it without --explore");
    }
    m_world.add(towel);
    if (!m_world.problems().empty()) {
        fail(m_goal->line, "--explore: no closed container " + id +
                               " fits in, no room for a cabinet, and a towel over it would "
                               "touch its neighbours (" +
                               m_world.problems().front() + "); import it without --explore");
    }
    m_hiddenIn = towel.id;
    note("--explore: the table has no room for a cabinet, so " + id + " starts under a towel, " +
         towel.id + ".");
}

void Importer::hide() {
    const GoalNode root = readGoal(*m_goal);
    const GoalNode* moved = movedAtom(root);
    if (!moved) {
        fail(m_goal->line, "--explore hides the object the goal moves, and this goal moves "
                           "none (it only opens or closes); import it without --explore");
    }
    const std::string id = moved->subject;
    std::set<std::string> avoid;
    destinations(root, avoid);
    if (!m_world.childrenOf(id).empty()) {
        fail(moved->line, "--explore cannot hide " + id + ": " + listed(m_world.childrenOf(id)) +
                              " stands on it");
    }
    if (m_world.closedContainerAround(id)) {
        note(id + " starts hidden already, in " + *m_world.closedContainerAround(id) + ".");
        m_hiddenIn = *m_world.closedContainerAround(id);
        return;
    }
    // An openable container the goal does not name (another drawer, a closed fixture); else a
    // cabinet of its own where the table has room, with one drawer, or with a door when the
    // object is too large for a drawer; else, where it stands, under a towel (as the carton of
    // the paper's first task).
    if (!hideInAContainer(id, avoid) && !hideInANewCabinet(id)) {
        hideUnderATowel(id);
    }
}

void Importer::checkGoal(const GoalNode& g) const {
    if (g.kind == GoalNode::Kind::And) {
        for (const auto& c : g.children) {
            checkGoal(c);
        }
        return;
    }
    if (g.kind == GoalNode::Kind::Or) {
        // One way must be possible; the first one's reason is given when none is.
        std::optional<BddlError> first;
        for (const auto& c : g.children) {
            try {
                checkGoal(c);
                return;
            } catch (const BddlError& e) {
                first = first ? first : e;
            }
        }
        throw *first;
    }
    if (g.kind != GoalNode::Kind::In && g.kind != GoalNode::Kind::On) {
        return;
    }
    World copy = m_world;
    for (const std::string& id : {g.subject, g.target}) {
        for (std::string p = id; !p.empty();) {
            const Object& o = copy.get(p);
            if (o.isOpenable() && !o.open) {
                copy.setOpen(p, true);
            }
            p = o.placement.kind == Placement::Kind::Fixed ? "" : o.placement.parent;
        }
    }
    SimulatedArm arm(copy, m_arm, dryRun());
    if (const auto cover = copy.coverOn(g.subject)) {
        // Lifted first, as a plan would.
        const PrimitiveResult lifted = arm.execute(Action::grasp(ObjectRef::node(*cover)));
        const PrimitiveResult put = arm.execute(
            Action::place(ObjectRef::node(*cover), PlaceRelation::On, ObjectRef::node(m_table)));
        if (lifted.outcome != PrimitiveOutcome::Succeeded ||
            put.outcome != PrimitiveOutcome::Succeeded) {
            fail(g.line, "the goal moves " + g.subject + ", but the simulated arm cannot lift " +
                             *cover + " off it: " + lifted.message + "; " + put.message);
        }
    }
    const PrimitiveResult r = arm.execute(Action::grasp(ObjectRef::node(g.subject)));
    if (r.outcome != PrimitiveOutcome::Succeeded) {
        fail(g.line, "the goal moves " + g.subject +
                         ", but the simulated arm cannot grasp it: " + r.message);
    }
    const PrimitiveResult p = arm.execute(
        Action::place(ObjectRef::node(g.subject),
                      g.kind == GoalNode::Kind::In ? PlaceRelation::In : PlaceRelation::On,
                      ObjectRef::node(g.target)));
    if (p.outcome != PrimitiveOutcome::Succeeded) {
        std::string why;
        if (g.kind == GoalNode::Kind::In) {
            why = " (" + roomFor(copy, g.subject, g.target) + ")";
        }
        fail(g.line, "the goal puts " + g.subject +
                         (g.kind == GoalNode::Kind::In ? " in " : " on ") + g.target +
                         ", which the simulator cannot do: " + p.message + why);
    }
}

std::string Importer::describe(const std::string& id, int depth) const {
    const Object& o = m_world.get(id);
    std::string noun = o.category;
    std::replace(noun.begin(), noun.end(), '_', ' ');
    std::vector<std::string> candidates;
    std::string colour = o.color;
    std::replace(colour.begin(), colour.end(), '_', ' ');
    // A drawer is told by its height first: "the top drawer", not "the front drawer" because
    // it happens to stand open.
    const std::vector<const char*> places =
        o.partOf.empty()
            ? std::vector<const char*>{"front", "back", "left", "right", "top", "bottom", "middle"}
            : std::vector<const char*>{"top", "bottom", "middle", "left", "right", "front", "back"};
    std::string owner;
    if (!o.partOf.empty()) {
        std::string whole = m_world.get(o.partOf).category;
        std::replace(whole.begin(), whole.end(), '_', ' ');
        owner = " of the " + whole;
    }
    // What it stands in or on, when that is not the table: "the bowl in the top drawer".
    std::string holder;
    if ((o.placement.kind == Placement::Kind::In || o.placement.kind == Placement::Kind::On) &&
        o.placement.parent != m_table && depth < 3) {
        const std::string h = describe(o.placement.parent, depth + 1);
        if (isDescription(h)) {
            holder = std::string(o.placement.kind == Placement::Kind::In ? " in " : " on ") +
                     h.substr(1, h.size() - 2);
        }
    }
    // Front and back change when a drawer slides out with what it holds: "the back bowl" at the
    // start, in a closed drawer, is the front one once the drawer is open. Among objects of a
    // kind one of which rides in a drawer, only the sides and heights tell them apart.
    auto rides = [&](const Object& x) {
        for (const Object* p = &x; p && p->placement.kind != Placement::Kind::Fixed;
             p = m_world.find(p->placement.parent)) {
            if (const Object* up = m_world.find(p->placement.parent); up && up->isOpenable()) {
                return true;
            }
        }
        return false;
    };
    const bool steady =
        std::none_of(m_world.objects().begin(), m_world.objects().end(),
                     [&](const Object& x) { return x.category == o.category && rides(x); });
    // By what it is, then by where it stands (what perception measures best), then by what
    // holds it (a relation perception may get wrong).
    for (const std::string& of : {std::string(), owner}) {
        if (of.empty() && !candidates.empty()) {
            continue;
        }
        candidates.push_back("the " + noun + of);
        if (!colour.empty()) {
            candidates.push_back("the " + colour + " " + noun + of);
        }
    }
    for (const std::string& of : {std::string(), owner}) {
        for (const char* p : places) {
            const std::string_view w = p;
            if (!steady && o.partOf.empty() && (w == "front" || w == "back" || w == "middle")) {
                continue;
            }
            candidates.push_back("the " + std::string(p) + " " + noun + of);
            if (!colour.empty()) {
                candidates.push_back("the " + colour + " " + noun + of + " at the " + p);
            }
        }
    }
    if (!holder.empty()) {
        candidates.push_back("the " + noun + holder);
        if (!colour.empty()) {
            candidates.push_back("the " + colour + " " + noun + holder);
        }
    }
    // A category whose words read otherwise ("cream cheese": the colour cream and cheese) is
    // written as the one word the knowledge base knows.
    const std::size_t spelled = candidates.size();
    for (std::size_t i = 0; i < spelled && noun != o.category; ++i) {
        std::string c = candidates[i];
        if (auto at = c.find(noun); at != std::string::npos) {
            c.replace(at, noun.size(), o.category);
            candidates.push_back(c);
        }
    }
    for (const auto& c : candidates) {
        try {
            if (resolveDescription("\"" + c + "\"", m_world, m_kb) == id) {
                return "\"" + c + "\"";
            }
        } catch (const std::exception&) {
            // not this one
        }
    }
    return id;
}

std::string Importer::goalText(const GoalNode& g) const {
    switch (g.kind) {
    case GoalNode::Kind::And:
    case GoalNode::Kind::Or: {
        if (g.children.size() == 1) {
            return goalText(g.children.front());
        }
        std::string s = g.kind == GoalNode::Kind::And ? "(And" : "(Or";
        for (const auto& c : g.children) {
            s += " " + goalText(c);
        }
        return s + ")";
    }
    case GoalNode::Kind::Not:
        return "(Not " + goalText(g.children.front()) + ")";
    case GoalNode::Kind::In:
        return "(In " + describe(g.subject) + " " + describe(g.target) + ")";
    case GoalNode::Kind::On:
        return "(On " + describe(g.subject) + " " + describe(g.target) + ")";
    case GoalNode::Kind::Open:
        return "(Open " + describe(g.subject) + ")";
    case GoalNode::Kind::Closed:
        return "(Closed " + describe(g.subject) + ")";
    case GoalNode::Kind::OnArea: {
        // A region of the table: beside the nearest object, as the robot sees it, else a
        // ninth of the table.
        const std::string on = "(On " + describe(g.subject) + " " + describe(g.target) + ")";
        std::string best;
        double bestDistance = 0.30;
        Eigen::Vector2d offset(0, 0);
        for (const auto& o : m_world.objects()) {
            if (o.id == g.subject || o.id == m_table || !o.partOf.empty() ||
                m_world.closedContainerAround(o.id) || o.placement.kind == Placement::Kind::In) {
                continue;
            }
            const Eigen::Vector3d c = m_world.box(o.id).center();
            const Eigen::Vector2d d = g.centre - c.head<2>();
            // Beside holds within 15 cm of height between the centres.
            const double height = std::abs(c.z() - m_world.get(g.subject).size.z() / 2);
            if (d.norm() < bestDistance && d.cwiseAbs().maxCoeff() >= 0.06 && height < 0.12) {
                bestDistance = d.norm();
                best = o.id;
                offset = d;
            }
        }
        // A region named for an object and a side ("stove_front_region") means that side of
        // that object, wherever the importer had to put it.
        const std::vector<std::string> words = wordsOf(g.area);
        const char* named = nullptr;
        std::string namedAnchor;
        for (const auto& word : words) {
            if (word == "front") {
                named = "InFrontOf";
            } else if (word == "back" || word == "behind" || word == "rear") {
                named = "Behind";
            } else if (word == "left") {
                named = "LeftOf";
            } else if (word == "right") {
                named = "RightOf";
            }
        }
        for (const auto& d : m_decls) {
            if (d.table || d.name == g.subject || namedAnchor.size()) {
                continue;
            }
            for (const auto& word : words) {
                if (word.size() > 2 && (d.type.find(word) != std::string::npos ||
                                        d.body.category.find(word) != std::string::npos)) {
                    namedAnchor = d.name;
                    break;
                }
            }
        }
        if (named && !namedAnchor.empty()) {
            return "(And " + on + " (" + named + " " + describe(g.subject) + " " +
                   describe(namedAnchor) + "))";
        }
        if (!best.empty()) {
            const char* rel = std::abs(offset.x()) >= std::abs(offset.y())
                                  ? (offset.x() < 0 ? "InFrontOf" : "Behind")
                                  : (offset.y() > 0 ? "LeftOf" : "RightOf");
            return "(And " + on + " (" + rel + " " + describe(g.subject) + " " + describe(best) +
                   "))";
        }
        const Eigen::Vector2d rel = g.centre - kTableCentre;
        const double tx = kTableSize.x() / 6;
        const double ty = kTableSize.y() / 6;
        const std::string row = rel.x() < -tx ? "front" : rel.x() > tx ? "back" : "";
        const std::string col = rel.y() > ty ? "left" : rel.y() < -ty ? "right" : "";
        const std::string region = row.empty() && col.empty() ? "middle"
                                   : row.empty()              ? col
                                   : col.empty()              ? row
                                                              : row + "_" + col;
        return "(At " + describe(g.subject) + " " + describe(g.target) + " " + region + ")";
    }
    }
    return "";
}

std::string stemOf(const std::string& file) {
    std::string stem = std::filesystem::path(file).stem().string();
    std::string out;
    for (char c : stem) {
        const auto u = static_cast<unsigned char>(c);
        out += std::isalnum(u) ? static_cast<char>(std::tolower(u)) : '_';
    }
    return out.empty() ? std::string("problem") : out.substr(0, 60);
}

BddlImport Importer::run(std::string_view text) {
    if (text.size() > kMaxText) {
        throw BddlError(m_file + ": " + std::to_string(text.size()) +
                        " bytes; a BDDL problem file is a few kilobytes (at most 1 MiB)");
    }
    readProblem(SexpReader(text, m_file).readAll());
    buildWorld();
    applyStates();
    if (m_options.explore) {
        hide();
    }
    const GoalNode goal = readGoal(*m_goal);
    checkGoal(goal);
    const std::string formal = goalText(goal);

    std::string english =
        m_language.empty() ? "Reach the goal of BDDL problem " + m_problem : m_language;
    english[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(english[0])));
    if (english.back() != '.' && english.back() != '?' && english.back() != '!') {
        english += '.';
    }
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& o : m_world.objects()) {
        objects.push_back(sceneObjectJson(o));
    }
    const std::string name = m_options.name.empty()
                                 ? "bddl_" + stemOf(m_file) + (m_options.explore ? "_explore" : "")
                                 : m_options.name;
    std::string description = "Imported from BDDL problem " + m_problem + " (" +
                              std::filesystem::path(m_file).filename().string() + ")";
    if (!m_hiddenIn.empty()) {
        description += "; the goal's object starts hidden in " + m_hiddenIn;
    }
    BddlImport out;
    out.scene = {{"name", name},    {"title", english},      {"description", description},
                 {"goal", english}, {"formal_goal", formal}, {"objects", objects}};
    // What the importer wrote must load as any scene file does, and must not be done already.
    try {
        const Scene scene = parseScene(out.scene, name + ".json", m_kb);
        if (scene.goalReached()) {
            fail(m_goal->line, "the goal already holds where the problem starts (" + formal +
                                   "); there is nothing to do");
        }
    } catch (const BddlError&) {
        throw;
    } catch (const std::exception& e) {
        fail(m_goal->line,
             std::string("the scene made from this problem does not load: ") + e.what());
    }
    out.notes = std::move(m_notes);
    return out;
}

} // namespace

BddlImport importBddl(std::string_view text, const std::string& file, const BddlTypes& types,
                      const KnowledgeBase& kb, const robot::ArmModel& arm,
                      const BddlOptions& options) {
    try {
        return Importer(file, types, kb, arm, options).run(text);
    } catch (const BddlError&) {
        throw;
    } catch (const std::exception& e) {
        // Nothing else may leave the importer: whatever failed is named as the file's problem.
        throw BddlError(file + ": " + e.what());
    }
}

} // namespace evlm::sim
