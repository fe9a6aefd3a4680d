#include "engine/offline/symbolicplanner.h"

#include "engine/knowledgebase.h"
#include "engine/offline/believedstate.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace evlm {

namespace {

std::string normalised(const std::string& text) {
    std::string out;
    bool space = false;
    for (char c : text) {
        if (std::isspace(static_cast<unsigned char>(c))) {
            space = !out.empty();
            continue;
        }
        if (space) {
            out += ' ';
            space = false;
        }
        out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    while (!out.empty() && (out.back() == '.' || out.back() == '!')) {
        out.pop_back();
    }
    return out;
}

/// A ground requirement the goal puts on the scene: (In x c), (On x s), (Open x), (Closed x),
/// (Holding x), or the negation of one. x may be a placeholder (in angle brackets).
/// The goal's predicates (formalgoal.h); LeftOf, RightOf, InFrontOf and Behind are Beside
/// with their side.
enum class Predicate { In, On, Open, Closed, Holding, Beside, At };

struct Fact {
    Predicate predicate = Predicate::On;
    bool positive = true;
    std::string a;
    std::string b;
    std::string region;       ///< At: the region of b
    Side side = Side::LeftOf; ///< Beside: which side of b

    bool operator==(const Fact&) const = default;
};

/// The fact of a goal's predicate named `name` (the goal's own spelling) over a and b.
Fact factOf(const std::string& name, std::string a, std::string b, std::string region) {
    Fact f{Predicate::Holding, true, std::move(a), std::move(b), std::move(region)};
    static const std::pair<std::string_view, Predicate> kNamed[] = {
        {"In", Predicate::In},         {"On", Predicate::On},           {"Open", Predicate::Open},
        {"Closed", Predicate::Closed}, {"Holding", Predicate::Holding}, {"At", Predicate::At}};
    for (const auto& [word, predicate] : kNamed) {
        if (name == word) {
            f.predicate = predicate;
            return f;
        }
    }
    if (const auto side = sideFromPredicate(name)) {
        f.predicate = Predicate::Beside;
        f.side = *side;
    }
    return f;
}

bool isPlaceholder(const std::string& ref) {
    return !ref.empty() && ref.front() == '<';
}

ObjectRef refOf(const std::string& ref) {
    return isPlaceholder(ref) ? ObjectRef::waiting(ref.substr(1, ref.size() - 2))
                              : ObjectRef::node(ref);
}

/// Turns the goal into facts over the believed objects. Variables of an Exists bind to the
/// cheapest candidate, or to a placeholder when none is known (or exploration must decide).
class Compiler {
public:
    Compiler(const KnowledgeBase& kb, const SceneGraph& g, const BelievedState& state,
             bool placeholders)
        : m_kb(kb)
        , m_graph(g)
        , m_state(state)
        , m_placeholders(placeholders) {}

    bool usedPlaceholder = false;
    std::vector<std::string> missingNamed;
    /// Set for the ablation that cannot explore: ties among candidates are broken by a guess.
    std::mt19937* guess = nullptr;

    std::optional<std::vector<Fact>> compile(const GoalExpr& e) {
        std::map<std::string, std::string> b;
        return run(e, b);
    }

private:
    using Bindings = std::map<std::string, std::string>;

    std::string ground(const std::string& arg, const Bindings& b) {
        if (arg[0] == '?') {
            return b.at(arg);
        }
        if (!m_graph.contains(arg)) {
            if (std::find(missingNamed.begin(), missingNamed.end(), arg) == missingNamed.end()) {
                missingNamed.push_back(arg);
            }
            return "<" + (isDescription(arg) ? arg.substr(1, arg.size() - 2) : arg) +
                   ", once found>";
        }
        return arg;
    }

    bool holds(const Fact& f) const {
        if (isPlaceholder(f.a) || isPlaceholder(f.b)) {
            return false;
        }
        bool v = false;
        switch (f.predicate) {
        case Predicate::In:
            v = m_state.isIn(f.a, f.b);
            break;
        case Predicate::On:
            v = m_state.isOn(f.a, f.b);
            break;
        case Predicate::Open:
            v = m_state.isOpen(f.a);
            break;
        case Predicate::Closed:
            v = m_state.isClosed(f.a);
            break;
        case Predicate::Beside:
            v = holdsBeside(m_state, f.side, f.a, f.b);
            break;
        case Predicate::At:
            v = holdsAt(m_state, f.a, f.b, f.region);
            break;
        case Predicate::Holding:
            v = m_state.isHeld(f.a);
            break;
        }
        return v == f.positive;
    }

    std::size_t unmet(const std::vector<Fact>& facts) const {
        return static_cast<std::size_t>(
            std::count_if(facts.begin(), facts.end(), [&](const Fact& f) { return !holds(f); }));
    }

    bool typeTest(const std::string& ref, const std::string& type) const {
        if (isPlaceholder(ref)) {
            return true; // a placeholder stands for an object of the type the goal asks for
        }
        const SceneNode* n = m_graph.node(ref);
        return n && m_kb.isA(n->category, type);
    }

    std::vector<std::string> candidates(const std::string& type) const {
        std::vector<std::string> out;
        for (const auto& n : m_graph.nodes) {
            if (type.empty() || m_kb.isA(n.category, type)) {
                out.push_back(n.id);
            }
        }
        return out;
    }

    std::optional<std::vector<Fact>> run(const GoalExpr& e, Bindings& b) {
        switch (e.kind) {
        case GoalExpr::Kind::Predicate: {
            Fact f = factOf(e.name, ground(e.args[0], b),
                            e.args.size() > 1 ? ground(e.args[1], b) : "", e.region);
            return std::vector<Fact>{f};
        }
        case GoalExpr::Kind::TypeTest:
            return typeTest(ground(e.args[0], b), e.name) ? std::optional(std::vector<Fact>{})
                                                          : std::nullopt;
        case GoalExpr::Kind::Not: {
            const GoalExpr& c = e.children[0];
            if (c.kind == GoalExpr::Kind::Predicate) {
                auto inner = run(c, b);
                (*inner)[0].positive = false;
                return inner;
            }
            if (c.kind == GoalExpr::Kind::TypeTest) {
                return typeTest(ground(c.args[0], b), c.name) ? std::nullopt
                                                              : std::optional(std::vector<Fact>{});
            }
            return std::nullopt; // (Not (And ...)) and the like: beyond this planner
        }
        case GoalExpr::Kind::And: {
            std::vector<Fact> out;
            for (const auto& c : e.children) {
                auto part = run(c, b);
                if (!part) {
                    return std::nullopt;
                }
                out.insert(out.end(), part->begin(), part->end());
            }
            return out;
        }
        case GoalExpr::Kind::Or: {
            std::optional<std::vector<Fact>> best;
            for (const auto& c : e.children) {
                auto part = run(c, b);
                if (part && (!best || unmet(*part) < unmet(*best))) {
                    best = part;
                }
            }
            return best;
        }
        case GoalExpr::Kind::Imply: {
            auto condition = run(e.children[0], b);
            if (!condition || unmet(*condition) > 0) {
                return std::vector<Fact>{}; // the condition does not hold: nothing to do
            }
            if (auto then = run(e.children[1], b)) {
                return then;
            }
            // The consequence cannot be made true: undo the condition instead.
            if (e.children[0].kind == GoalExpr::Kind::Predicate) {
                (*condition)[0].positive = false;
                return condition;
            }
            return std::nullopt;
        }
        case GoalExpr::Kind::Forall: {
            std::vector<Fact> out;
            for (const auto& id : candidates(e.variableType)) {
                b[e.variable] = id;
                auto part = run(e.children[0], b);
                b.erase(e.variable);
                if (!part) {
                    return std::nullopt;
                }
                out.insert(out.end(), part->begin(), part->end());
            }
            return out;
        }
        case GoalExpr::Kind::Exists: {
            std::optional<std::vector<Fact>> best;
            std::vector<std::vector<Fact>> tied;
            for (const auto& id : candidates(e.variableType)) {
                b[e.variable] = id;
                auto part = run(e.children[0], b);
                b.erase(e.variable);
                if (part && (!best || unmet(*part) < unmet(*best))) {
                    best = part;
                    tied = {*part};
                } else if (part && unmet(*part) == unmet(*best)) {
                    tied.push_back(*part);
                    if (m_state.isHeld(id)) {
                        best = part; // of equals, the one in the gripper: putting it down to
                                     // fetch its twin would undo the last step
                    }
                }
            }
            if (guess && tied.size() > 1) {
                best = tied[std::uniform_int_distribution<std::size_t>(0, tied.size() - 1)(*guess)];
            }
            // Exploration decides the binding unless a known candidate already satisfies it.
            if ((!best || (m_placeholders && unmet(*best) > 0))) {
                const std::string what = e.variableType.empty() ? "object" : e.variableType;
                b[e.variable] = "<the " + what + " the goal asks for>";
                auto part = run(e.children[0], b);
                b.erase(e.variable);
                if (part) {
                    usedPlaceholder = true;
                    return part;
                }
            }
            return best;
        }
        }
        return std::nullopt;
    }

    const KnowledgeBase& m_kb;
    const SceneGraph& m_graph;
    const BelievedState& m_state;
    bool m_placeholders;
};

bool hasForall(const GoalExpr& e) {
    if (e.kind == GoalExpr::Kind::Forall) {
        return true;
    }
    return std::any_of(e.children.begin(), e.children.end(), hasForall);
}

/// Builds steps over the believed graph, tracking what the plan changes as it goes.
class StepWriter {
public:
    StepWriter(const KnowledgeBase& kb, SceneGraph g, std::string held, bool seeRelations)
        : m_kb(&kb)
        , m_graph(std::move(g))
        , m_held(std::move(held))
        , m_relations(seeRelations) {}

    std::vector<Action> steps;
    std::set<std::string> opened;
    bool clearObstacles = true; ///< criterion (c) of self-reflection; off in its ablation
    /// Drawers seen part way out that an object is not taken from until pulled the rest of the way.
    std::set<std::string> pullFurther;

    const SceneGraph& graph() const { return m_graph; }
    const std::string& held() const { return m_held; }

    std::string tableId() const {
        for (const auto& n : m_graph.nodes) {
            if (n.category == "table") {
                return n.id;
            }
        }
        for (const auto& n : m_graph.nodes) {
            if (m_kb->isA(n.category, "surface") && !m_kb->isA(n.category, "graspable")) {
                return n.id;
            }
        }
        return "table";
    }

    std::string containerOf(const std::string& x) const {
        for (const auto& e : m_graph.edges) {
            if (e.from == x && e.relation == Relation::Inside) {
                return e.to;
            }
        }
        return {};
    }

    bool isClosed(const std::string& x) const {
        const SceneNode* n = m_graph.node(x);
        return n && n->state == PartState::Closed;
    }

    /// Whether a fact holds in the state the steps so far leave.
    bool holds(Predicate predicate, const std::string& a, const std::string& b) const {
        if (predicate == Predicate::On) {
            return m_graph.hasRelation(a, Relation::On, b);
        }
        if (predicate == Predicate::In) {
            std::string cur = a;
            for (int depth = 0; depth < 16 && !cur.empty(); ++depth) {
                std::string next;
                for (const auto& e : m_graph.edges) {
                    if (e.from == cur &&
                        (e.relation == Relation::Inside || e.relation == Relation::On)) {
                        if (e.relation == Relation::Inside && e.to == b) {
                            return true;
                        }
                        next = e.to;
                        break;
                    }
                }
                cur = next;
            }
            return false;
        }
        if (predicate == Predicate::Open) {
            // A drawer stuck part way is neither open nor closed, as in the true state.
            const SceneNode* n = m_graph.node(a);
            return n && n->state == PartState::Open && !openPartWay(*n);
        }
        if (predicate == Predicate::Closed) {
            const SceneNode* n = m_graph.node(a);
            return n && n->state == PartState::Closed;
        }
        return m_held == a;
    }

    void emptyHand(const std::string& keep = {}) {
        if (m_held.empty() || m_held == keep) {
            return;
        }
        // What the fingers took instead of what was asked goes back where it came from (the
        // loop marks it "taken_from"), while that is still open; anything else onto the table.
        const SceneNode* n = m_graph.node(m_held);
        if (n && n->attributes.count("taken_from")) {
            const auto from = n->attributes.find("taken_from");
            const bool in = from->second.rfind("in ", 0) == 0;
            const std::string target = from->second.substr(3);
            const SceneNode* t = m_graph.node(target);
            if (t && (!in || t->state != PartState::Closed)) {
                place(m_held, in ? PlaceRelation::In : PlaceRelation::On, target);
                return;
            }
        }
        place(m_held, PlaceRelation::On, tableId());
    }

    /// Moves every object standing in front of `target` out of the way.
    void clearFront(const std::string& target, int depth = 0) {
        if (!m_relations || !clearObstacles || isPlaceholder(target) || depth > 3) {
            return;
        }
        for (const auto& blocker : m_graph.objectsInFrontOf(target)) {
            if (blocker == m_held || !m_kb->isA(m_graph.node(blocker)->category, "graspable")) {
                continue;
            }
            clearFront(blocker, depth + 1);
            grasp(blocker, false);
            place(blocker, PlaceRelation::On, tableId());
        }
    }

    /// What a protective stop showed in the way of `x`; empty when nothing.
    std::string blockedBy(const std::string& x) const {
        const SceneNode* n = isPlaceholder(x) ? nullptr : m_graph.node(x);
        const auto b = n ? n->attributes.find("blocked_by")
                         : std::map<std::string, std::string>::const_iterator();
        return n && b != n->attributes.end() ? b->second : std::string();
    }

    /// `x` cannot be reached while `target` is open (a protective stop showed the open drawer
    /// above in the way): it is taken out onto the table first, while `target` is still shut.
    void stageOutOfTheWay(const std::string& x, const std::string& target) {
        SceneNode* n = isPlaceholder(x) ? nullptr : m_graph.node(x);
        if (!n || m_held == x || blockedBy(x) != target) {
            return;
        }
        n->attributes.erase("blocked_by");
        if (!isClosed(target)) {
            close(target);
        }
        access(x);
        grasp(x);
        place(x, PlaceRelation::On, tableId());
    }

    /// Clears what a protective stop showed in the way of `x` (the loop marks it "blocked_by",
    /// engine/obstacles.h): an open drawer or door is closed, what stands free is moved onto the
    /// table.
    void clearWay(const std::string& x, int depth = 0) {
        SceneNode* n = isPlaceholder(x) || depth > 2 ? nullptr : m_graph.node(x);
        if (!n) {
            return;
        }
        const auto b = n->attributes.find("blocked_by");
        if (b == n->attributes.end()) {
            return;
        }
        const std::string blocker = b->second;
        n->attributes.erase(b);
        const SceneNode* o = m_graph.node(blocker);
        // The arm met the open door of the very container it reaches into: shutting it would
        // shut `x` in. Nothing a plan can move (as furniture): the step is tried again.
        if (!o || blocker == x || containerOf(x) == blocker) {
            return;
        }
        if (o->state == PartState::Open) {
            clearWay(blocker, depth + 1);
            close(blocker);
        } else if (m_kb->isA(o->category, "graspable") && blocker != m_held) {
            clearWay(blocker, depth + 1);
            grasp(blocker, false);
            place(blocker, PlaceRelation::On, tableId());
        }
    }

    /// A drawer seen pulled out part way (engine/scenegraph.h: openPartWay) too little for `x`
    /// to go in: narrower than `x`'s narrower side and room for the fingers. It stuck part way,
    /// and is opened the rest of the way first.
    bool openTooLittle(const std::string& target, const std::string& x) const {
        constexpr double kRoom = 0.04; // the fingers beside it, and the drawer's front panel
        const SceneNode* t = isPlaceholder(target) ? nullptr : m_graph.node(target);
        const SceneNode* n = isPlaceholder(x) ? nullptr : m_graph.node(x);
        const auto opening = t && openPartWay(*t) ? drawerOpening(*t) : std::nullopt;
        const auto size = n ? nodeSize(*n) : std::nullopt;
        return opening && size && *opening < std::min((*size)[0], (*size)[1]) + kRoom;
    }

    void open(const std::string& x, bool further = false) {
        // Open already, unless stuck part way: that is neither open nor closed.
        const SceneNode* seen = isPlaceholder(x) ? nullptr : m_graph.node(x);
        further = further || (seen && openPartWay(*seen));
        if (!further && !isPlaceholder(x) && !isClosed(x) && m_relations) {
            return;
        }
        if (SceneNode* n = isPlaceholder(x) ? nullptr : m_graph.node(x)) {
            n->attributes.erase("opening"); // pulled the whole way this time
        }
        emptyHand();
        clearWay(x);
        clearFront(x);
        steps.push_back(Action::open(refOf(x)));
        opened.insert(x);
        setState(x, PartState::Open);
    }

    void close(const std::string& x) {
        emptyHand();
        clearWay(x);
        steps.push_back(Action::close(refOf(x)));
        opened.erase(x);
        setState(x, PartState::Closed);
    }

    /// Makes `x` reachable: opens the container around it.
    void access(const std::string& x) {
        const std::string c = containerOf(x);
        if (!c.empty() && (isClosed(c) || pullFurther.erase(c) > 0)) {
            open(c);
        }
        clearFront(x);
    }

    /// The arm reaches from the front: what stands in front of `x` is moved aside first
    /// (`clear`), as for an OPEN.
    void grasp(const std::string& x, bool clear = true) {
        if (m_held == x) {
            return;
        }
        emptyHand();
        if (clear) {
            clearWay(x);
            clearFront(x);
        }
        steps.push_back(Action::grasp(refOf(x)));
        m_held = x;
        removeFrontEdges(x);
        removeSupport(x);
    }

    void place(const std::string& x, PlaceRelation relation, const std::string& target) {
        steps.push_back(Action::place(refOf(x), relation, refOf(target)));
        m_held.clear();
        removeSupport(x);
        if (!isPlaceholder(x) && !isPlaceholder(target)) {
            m_graph.edges.push_back(
                {x, relation == PlaceRelation::In ? Relation::Inside : Relation::On, target});
        }
    }

    /// Whether a fact's predicate holds in the state the steps so far leave.
    bool holds(const Fact& f) const {
        if (f.predicate == Predicate::Beside) {
            const auto a = positionOf(f.a);
            const auto b = positionOf(f.b);
            return m_held != f.a && m_held != f.b && a && b && isBeside(f.side, *a, *b);
        }
        if (f.predicate == Predicate::At) {
            const SceneNode* s = m_graph.node(f.b);
            const auto extent = s ? nodeExtent(*s) : std::nullopt;
            const auto a = positionOf(f.a);
            return m_graph.hasRelation(f.a, Relation::On, f.b) && a && extent &&
                   isInRegion(f.region, *a, *extent);
        }
        return holds(f.predicate, f.a, f.b);
    }

    /// What `x` ultimately rests on, down its chain of supports (the table under the mat under
    /// the plate): room beside it is there. The table when nothing is known.
    std::string groundOf(const std::string& x) const {
        std::string cur = x;
        for (int depth = 0; depth < 16; ++depth) {
            std::string next;
            for (const auto& e : m_graph.edges) {
                if (e.from == cur && e.relation == Relation::On) {
                    next = e.to;
                    break;
                }
            }
            if (next.empty()) {
                break;
            }
            cur = next;
        }
        return cur == x ? tableId() : cur;
    }

    /// Set when a PLACE at a spot finds no free room there in the believed graph (in front of a
    /// plate at the table's edge, a region full of other things).
    std::string noRoom;

    /// PLACE on a surface at a spot: the object's believed centre moves to where it is aimed.
    void placeAt(const std::string& x, const std::string& target, const PlaceSpot& spot) {
        std::string why;
        const auto aim = aimPoint(spot, m_graph, x, target, &why);
        if (!aim && noRoom.empty() && why.rfind("there is no room", 0) == 0) {
            noRoom = why;
        }
        place(x, PlaceRelation::On, target);
        steps.back().spot = spot;
        if (SceneNode* n = m_graph.node(x); n && aim) {
            const auto size = nodeSize(*n);
            n->position = Position3{(*aim)[0], (*aim)[1], (*aim)[2] + (size ? (*size)[2] / 2 : 0)};
        }
    }

    void moveTo(const std::string& x, const std::string& target, const PlaceSpot& spot) {
        access(x);
        clearWay(target);
        grasp(x);
        placeAt(x, target, spot);
    }

    void move(const std::string& x, PlaceRelation relation, const std::string& target) {
        if (relation == PlaceRelation::In &&
            (isPlaceholder(target) || isClosed(target) || blockedBy(x) == target)) {
            stageOutOfTheWay(x, target);
            open(target);
        } else if (relation == PlaceRelation::In && openTooLittle(target, x)) {
            open(target, true);
        }
        access(x);
        clearWay(target);
        grasp(x);
        place(x, relation, target);
    }

private:
    std::optional<Point3> positionOf(const std::string& x) const {
        const SceneNode* n = m_graph.node(x);
        if (!n || !n->position) {
            return std::nullopt;
        }
        return Point3{n->position->x, n->position->y, n->position->z};
    }
    void setState(const std::string& x, PartState s) {
        if (SceneNode* n = m_graph.node(x)) {
            n->state = s;
        }
    }
    void removeSupport(const std::string& x) {
        std::erase_if(m_graph.edges, [&](const SceneEdge& e) {
            return e.from == x && (e.relation == Relation::On || e.relation == Relation::Inside);
        });
    }
    void removeFrontEdges(const std::string& x) {
        std::erase_if(m_graph.edges, [&](const SceneEdge& e) {
            return (e.relation == Relation::Front && e.from == x) ||
                   (e.relation == Relation::Behind && e.to == x);
        });
    }

    const KnowledgeBase* m_kb;
    SceneGraph m_graph;
    std::string m_held;
    bool m_relations;
};

/// Whether the goal would not hold with the doubt's object inside its container, named
/// `category`.
bool doubtDecides(const Doubt& d, const std::string& category, const FormalGoal& goal,
                  const SceneGraph& g, const std::string& held, const KnowledgeBase& kb) {
    SceneGraph with = g;
    SceneNode n = d.node;
    n.category = category;
    with.nodes.push_back(n);
    with.edges.push_back({n.id, Relation::Inside, d.support});
    return !goal.holds(BelievedState(with, held), kb);
}

std::vector<std::string> movableCategories(const KnowledgeBase& kb) {
    std::vector<std::string> out;
    for (const std::string& c : kb.categories()) {
        if (kb.isA(c, "graspable") && !kb.isA(c, "furniture") && !kb.isA(c, "furniture_part")) {
            out.push_back(c);
        }
    }
    return out;
}

/// Whether the goal holds as the graph shows it and would not with the doubt's object inside
/// its container under its label or any other (`movable`).
bool decidesUnderAnyLabel(const Doubt& d, const FormalGoal& goal, const SceneGraph& g,
                          const std::string& held, const KnowledgeBase& kb,
                          const std::vector<std::string>& movable) {
    try {
        if (!goal.holds(BelievedState(g, held), kb)) {
            return false;
        }
        // Seen once and not confirmed, its label is as unsure as its being there: the milk
        // labelled "cereal box" once decides "everything that needs refrigeration".
        bool decides = doubtDecides(d, d.node.category, goal, g, held, kb);
        for (std::size_t i = 0; !decides && i < movable.size(); ++i) {
            decides = doubtDecides(d, movable[i], goal, g, held, kb);
        }
        return decides;
    } catch (const std::exception&) {
        return false; // a goal the graph cannot decide yet (a description not grounded)
    }
}

} // namespace

std::vector<std::string> lookAgainInto(const std::vector<Doubt>& doubts, const FormalGoal& goal,
                                       const SceneGraph& g, const std::string& held,
                                       const KnowledgeBase& kb) {
    std::vector<std::string> out;
    const std::vector<std::string> movable = movableCategories(kb);
    for (const Doubt& d : doubts) {
        const SceneNode* container = g.node(d.support);
        if (d.relation != Relation::Inside || !container || container->state != PartState::Closed ||
            g.contains(d.node.id) || std::find(out.begin(), out.end(), d.support) != out.end() ||
            (d.unnamed && d.looks >= kUnnamedLooks)) {
            continue;
        }
        if (decidesUnderAnyLabel(d, goal, g, held, kb, movable)) {
            out.push_back(d.support);
        }
    }
    return out;
}

std::optional<std::string> lostThatDecides(const std::vector<Doubt>& doubts, const FormalGoal& goal,
                                           const SceneGraph& g, const std::string& held,
                                           const KnowledgeBase& kb) {
    for (const Doubt& d : doubts) {
        if (!d.lost || g.contains(d.node.id)) {
            continue;
        }
        try {
            // Lying somewhere unseen, on or in nothing the graph knows: the goal over its kind
            // may not hold with it there.
            SceneGraph with = g;
            with.nodes.push_back(d.node);
            if (goal.holds(BelievedState(g, held), kb) &&
                !goal.holds(BelievedState(with, held), kb)) {
                return d.node.id;
            }
        } catch (const std::exception&) {
            // a goal the graph cannot decide yet
        }
    }
    return std::nullopt;
}

std::optional<std::string> unnamedThatDecides(const std::vector<Doubt>& doubts,
                                              const FormalGoal& goal, const SceneGraph& g,
                                              const std::string& held, const KnowledgeBase& kb) {
    const std::vector<std::string> movable = movableCategories(kb);
    for (const Doubt& d : doubts) {
        if (d.unnamed && d.looks >= kUnnamedLooks && g.contains(d.support) &&
            decidesUnderAnyLabel(d, goal, g, held, kb, movable)) {
            return d.support;
        }
    }
    return std::nullopt;
}

SymbolicPlanner::SymbolicPlanner(const KnowledgeBase& kb,
                                 std::map<std::string, FormalGoal> knownGoals,
                                 SymbolicPlannerOptions options)
    : m_kb(kb)
    , m_options(options)
    , m_grounding(kb)
    , m_rng(options.seed)
    , m_belief(kb) {
    for (auto& [text, goal] : knownGoals) {
        m_knownGoals[normalised(text)] = goal;
    }
}

std::string SymbolicPlanner::signature(const SceneGraph& g, const std::string& held) const {
    std::vector<std::string> parts;
    for (const auto& e : g.edges) {
        if (e.relation == Relation::On || e.relation == Relation::Inside ||
            e.relation == Relation::Front) {
            parts.push_back(toText(e));
        }
    }
    for (const auto& n : g.nodes) {
        if (n.state) {
            parts.push_back(n.id + (*n.state == PartState::Open ? " open" : " closed"));
        }
    }
    std::sort(parts.begin(), parts.end());
    std::string out = "held " + held + ";";
    for (const auto& p : parts) {
        out += p + ";";
    }
    for (const auto& id : m_explored) {
        out += " explored " + id;
    }
    return out;
}

void SymbolicPlanner::reset() {
    m_suspects.clear();
    m_pullFurther.clear();
    m_pulledFurther.clear();
    m_grounding.reset();
    m_namedAs.clear();
    m_taken.clear();
    m_lastSignature.clear();
    m_lastFirst.reset();
    m_belief.reset();
    m_explored.clear();
    m_openedByMe.clear();
    m_failing.reset();
    m_failures = 0;
    m_selfEdges.clear();
    m_selfStates.clear();
    m_rng.seed(m_options.seed);
    m_believed = {};
}

FormalGoal SymbolicPlanner::resolveGoal(const std::string& text) const {
    const std::string key = normalised(text);
    if (auto it = m_knownGoals.find(key); it != m_knownGoals.end()) {
        return it->second;
    }
    if (!key.empty() && key.front() == '(') {
        try {
            return FormalGoal::parse(text, &m_kb);
        } catch (const GoalError& e) {
            throw std::invalid_argument(std::string("the offline planner cannot read this goal: ") +
                                        e.what());
        }
    }
    std::string known;
    for (const auto& [k, g] : m_knownGoals) {
        known += " \"" + k + "\"";
    }
    throw std::invalid_argument(
        "the offline planner understands formal goals only, such as (In banana drawer_blue) or "
        "(Forall (?f fruit) (In ?f basket)), and the scene's own goal text" +
        (known.empty() ? std::string() : ":" + known) +
        ". For a goal in free English, choose the VLM planner (--planner vlm).");
}

void SymbolicPlanner::remember(const PlannerInput& input) {
    const SceneGraph& g = input.graph;
    std::optional<BeliefStep> last;
    if (input.lastStep && input.feedback) {
        last = BeliefStep{*input.lastStep, input.feedback->primitiveSucceeded};
    }
    m_belief.observe(g, input.frame, input.held, last);
    for (const auto& n : g.nodes) {
        // A drawer that stuck part way shows only its front: what its back holds is unseen.
        const bool seenOpen =
            n.state == PartState::Open && !m_options.objectListOnly && !openPartWay(n);
        if (seenOpen || m_kb.isA(n.category, "open_top")) {
            m_explored.insert(n.id);
        }
        if (n.state == PartState::Closed) {
            m_openedByMe.erase(n.id);
        }
    }
    // A cover that lies flat hides nothing (any more).
    for (const auto& n : g.nodes) {
        if (const auto size = nodeSize(n);
            m_kb.isA(n.category, "cover") && size && (*size)[2] < 0.03) {
            m_explored.insert(n.id);
        }
    }
    if (m_options.objectListOnly && input.feedback && input.lastStep &&
        input.feedback->primitiveSucceeded) {
        const Action& s = *input.lastStep;
        std::erase_if(m_selfEdges, [&](const SceneEdge& e) { return e.from == s.object.id; });
        if (s.primitive == Primitive::Place) {
            m_selfEdges.push_back(
                {s.object.id, s.relation == PlaceRelation::In ? Relation::Inside : Relation::On,
                 s.target.id});
        } else if (s.primitive == Primitive::Open || s.primitive == Primitive::Close) {
            m_selfStates[s.object.id] =
                s.primitive == Primitive::Open ? PartState::Open : PartState::Closed;
        }
    }
    if (input.feedback && input.lastStep && input.feedback->primitiveSucceeded) {
        const Action& s = *input.lastStep;
        if (s.primitive == Primitive::Open) {
            m_openedByMe.insert(s.object.id);
        }
        if (s.primitive == Primitive::Grasp) {
            m_explored.insert(s.object.id); // a cover lifted, a tall object moved aside
        }
    }
    // The believed graph: what is seen now, plus every object seen before that nothing says
    // has moved (engine/belief.h says what counts as evidence).
    m_believed = m_belief.graph();
    m_grounding.observe(m_believed);
    if (m_options.objectListOnly) {
        // The ablation: an object list, no relations and no states from perception; what the
        // planner knows of them is what its own successful steps did.
        m_believed.edges.clear();
        for (auto& n : m_believed.nodes) {
            auto it = m_selfStates.find(n.id);
            n.state = it == m_selfStates.end() ? std::nullopt : std::optional(it->second);
        }
        for (const auto& e : m_selfEdges) {
            if (m_believed.contains(e.from) && m_believed.contains(e.to)) {
                m_believed.edges.push_back(e);
            }
        }
    }
}

FormalGoal SymbolicPlanner::namedByCategory(const FormalGoal& goal, const SceneGraph& g,
                                            bool hiddenPlaces) {
    // A goal that names "plate" where perception calls the one plate it sees "plate_white" (it
    // saw a second, a phantom, when it first named them) means that plate. Kept while it is
    // believed; never while a place not looked into may hold the one meant.
    return goal.bindNamed([&](const std::string& name) -> std::optional<std::string> {
        if (g.contains(name) || !m_kb.hasCategory(name)) {
            return std::nullopt;
        }
        if (const auto it = m_namedAs.find(name); it != m_namedAs.end() && g.contains(it->second)) {
            return it->second;
        }
        std::vector<std::string> of;
        for (const auto& n : g.nodes) {
            if (n.category == name) {
                of.push_back(n.id);
            }
        }
        if (of.size() != 1 || hiddenPlaces) {
            return std::nullopt;
        }
        m_namedAs[name] = of.front();
        return of.front();
    });
}

PlannerOutput SymbolicPlanner::plan(const PlannerInput& input) {
    PlannerOutput out = decide(input);
    // A description that names another object than it did (a twin found since): say so, so
    // the operator reads why the plan undoes what the last one did.
    std::string regrounded;
    for (const auto& c : m_grounding.changes()) {
        regrounded += c.description + " is " + c.to + ", not " + c.from +
                      " (as the objects stood when first seen); ";
    }
    if (!regrounded.empty()) {
        out.plan.reasoning = "Grounded anew: " + regrounded + out.plan.reasoning;
    }
    return out;
}

std::vector<std::string> SymbolicPlanner::unexploredPlaces(const SceneGraph& g,
                                                           const FormalGoal& goal,
                                                           const std::string& held) const {
    const bool seeRelations = !m_options.objectListOnly;
    std::vector<std::string> out;
    for (const auto& n : g.nodes) {
        if (m_explored.count(n.id)) {
            continue;
        }
        const bool closedContainer =
            m_kb.isA(n.category, "container") && m_kb.isA(n.category, "openable") &&
            (n.state == PartState::Closed || !seeRelations || openPartWay(n));
        if (closedContainer || m_kb.isA(n.category, "cover")) {
            out.push_back(n.id);
        }
    }
    if (!m_options.singleStage && seeRelations) {
        for (const std::string& id : lookAgainInto(m_belief.doubts(), goal, g, held, m_kb)) {
            if (std::find(out.begin(), out.end(), id) == out.end()) {
                out.push_back(id);
            }
        }
    }
    return out;
}

std::optional<PlannerOutput> SymbolicPlanner::undecidedByTheUnnamed(const SceneGraph& g,
                                                                    const FormalGoal& goal,
                                                                    const std::string& held) const {
    const auto where = unnamedThatDecides(m_belief.doubts(), goal, g, held, m_kb);
    if (!where) {
        return std::nullopt;
    }
    PlannerOutput out;
    out.impossible = true;
    out.impossibleReason =
        "the goal holds as seen, but something inside " + *where +
        " that the detector does not name (" + std::to_string(kUnnamedLooks + 1) +
        " views) could undo it: name it in the scene graph or take it out, then run again";
    return out;
}

void SymbolicPlanner::noticeAGraspInADrawerPartWayOut(const PlannerInput& input) {
    if (!input.lastStep || !input.feedback) {
        return;
    }
    const Action& last = *input.lastStep;
    if (last.primitive == Primitive::Open && input.feedback->primitiveSucceeded) {
        m_pullFurther.erase(last.object.id);
        return;
    }
    if (last.primitive != Primitive::Grasp || input.feedback->verdict != Verdict::No ||
        input.feedback->primitiveSucceeded) {
        return;
    }
    for (const SceneEdge& e : m_believed.edges) {
        if (e.from != last.object.id || e.relation != Relation::Inside) {
            continue;
        }
        const SceneNode* d = m_believed.node(e.to);
        if (d && openPartWay(*d) && m_pulledFurther[e.to] < 2) {
            ++m_pulledFurther[e.to];
            m_pullFurther.insert(e.to);
        }
        return;
    }
}

namespace {

/// Ends the run without a plan: impossible, or given up (gaveUp), with the reason.
void markImpossible(PlannerOutput& out, std::string reason, bool gaveUp) {
    out.impossible = true;
    out.gaveUp = gaveUp;
    out.impossibleReason = std::move(reason);
    out.plan.reasoning = (gaveUp ? "Giving up: " : "Impossible: ") + out.impossibleReason + ".";
}

/// Why a goal cannot be met once nothing is left to explore.
std::string notFoundAnywhere(const Compiler& probe, const FormalGoal& goal) {
    if (!probe.missingNamed.empty()) {
        return "the goal names " + probe.missingNamed.front() +
               ", which is nowhere to be seen: every container has been opened and every cover "
               "lifted";
    }
    if (probe.usedPlaceholder) {
        return "no object the goal asks for is in the scene: every container has been opened "
               "and every cover lifted";
    }
    return "the goal cannot be met with the objects seen: " + goal.text();
}

/// The explore stage: each unexplored place opened, each cover or tall object moved aside.
StepWriter exploreSteps(const KnowledgeBase& kb, const SceneGraph& g, const std::string& held,
                        bool seeRelations, const std::vector<std::string>& unexplored) {
    StepWriter e(kb, g, held, seeRelations);
    for (const auto& id : unexplored) {
        const SceneNode* n = g.node(id);
        if (!kb.isA(n->category, "openable")) { // a cover, or a tall object: moved aside
            e.grasp(id);
            e.place(id, PlaceRelation::On, e.tableId());
        } else {
            e.open(id, openPartWay(*n));
        }
    }
    return e;
}

std::string exploreReason(const std::vector<std::string>& missingNamed,
                          const std::vector<std::string>& unexplored) {
    std::ostringstream why;
    why << "Information is missing: ";
    if (!missingNamed.empty()) {
        why << missingNamed.front() << " is not seen; ";
    }
    why << "unexplored: ";
    for (std::size_t i = 0; i < unexplored.size(); ++i) {
        why << (i ? ", " : "") << unexplored[i];
    }
    why << ". Explore first, then complete the goal.";
    return why.str();
}

/// The complete stage for one order of the goal's facts. Each pass brings about the facts that
/// do not hold yet, so a later fact that undoes an earlier one (the drawer a PLACE opens that
/// the goal wants closed) is made good by the next pass.
class CompleteStageWriter {
public:
    CompleteStageWriter(StepWriter start, const BelievedState& state,
                        std::vector<std::string> toClose, bool singleStage)
        : m_start(std::move(start))
        , m_state(state)
        , m_toClose(std::move(toClose))
        , m_singleStage(singleStage) {}

    StepWriter write(const std::vector<Fact>& order) const {
        StepWriter c = m_start;
        takeAwayWhatMustNotBeThere(c, order);
        for (int pass = 0; pass < 3; ++pass) {
            if (!onePass(c, order, pass)) {
                break;
            }
        }
        for (const auto& f : order) {
            if (f.positive && f.predicate == Predicate::Holding) {
                c.grasp(f.a);
            }
        }
        closeWhatWasOpened(c, order);
        return c;
    }

private:
    /// Takes away what must not be there first (the eggplant off the plate), then brings.
    void takeAwayWhatMustNotBeThere(StepWriter& c, const std::vector<Fact>& order) const {
        for (const auto& f : order) {
            if (f.positive || (f.predicate != Predicate::On && f.predicate != Predicate::In) ||
                isPlaceholder(f.a)) {
                continue;
            }
            if ((f.predicate == Predicate::On && m_state.isOn(f.a, f.b)) ||
                (f.predicate == Predicate::In && m_state.isIn(f.a, f.b))) {
                c.access(f.a);
                c.grasp(f.a);
                c.place(f.a, PlaceRelation::On, c.tableId());
            }
        }
    }

    /// One pass over the facts; whether it wrote a step.
    static bool onePass(StepWriter& c, const std::vector<Fact>& order, int pass) {
        bool acted = false;
        for (const auto& f : order) {
            const bool waiting = isPlaceholder(f.a) || isPlaceholder(f.b);
            if (!f.positive || (!waiting && c.holds(f))) {
                continue;
            }
            if (pass > 0 && waiting) {
                continue; // written once: exploration resolves it
            }
            const bool placed = f.predicate == Predicate::Beside || f.predicate == Predicate::At;
            if (placed && waiting) {
                continue; // a place beside what is not found yet: exploration first
            }
            acted = true;
            bringAbout(c, f);
        }
        return acted;
    }

    static void bringAbout(StepWriter& c, const Fact& f) {
        switch (f.predicate) {
        case Predicate::Beside: // beside the anchor, on what the anchor stands on
            c.moveTo(f.a, c.groundOf(f.b), PlaceSpot::beside(f.side, f.b));
            break;
        case Predicate::At:
            c.moveTo(f.a, f.b, PlaceSpot::in(f.region));
            break;
        case Predicate::In:
        case Predicate::On:
            c.move(f.a, f.predicate == Predicate::In ? PlaceRelation::In : PlaceRelation::On, f.b);
            break;
        case Predicate::Open:
            c.open(f.a);
            break;
        case Predicate::Closed:
            c.close(f.a);
            break;
        case Predicate::Holding:
            c.access(f.a);
            c.grasp(f.a);
            break;
        }
    }

    /// Closes what this plan and earlier explorations opened, unless the goal wants it open.
    void closeWhatWasOpened(StepWriter& c, const std::vector<Fact>& order) const {
        std::set<std::string> close(c.opened.begin(), c.opened.end());
        close.insert(m_toClose.begin(), m_toClose.end());
        for (const auto& id : close) {
            const bool wanted = std::any_of(order.begin(), order.end(), [&](const Fact& f) {
                return f.positive && f.predicate == Predicate::Open && f.a == id;
            });
            if (!wanted && !m_singleStage && !c.isClosed(id)) {
                if (!c.held().empty()) {
                    c.emptyHand();
                }
                c.close(id);
            }
        }
    }

    StepWriter m_start;
    const BelievedState& m_state;
    std::vector<std::string> m_toClose;
    bool m_singleStage;
};

/// The goal's facts (placeholders aside) a complete stage leaves unmet.
std::size_t unmetAfter(const StepWriter& c, const std::vector<Fact>& order) {
    std::size_t n = 0;
    for (const auto& f : order) {
        if (isPlaceholder(f.a) || isPlaceholder(f.b)) {
            continue;
        }
        n += c.holds(f) != f.positive ? 1 : 0;
    }
    return n;
}

/// Orders of the facts to try: as written, the state of parts last (they follow from the
/// moves), and for a few facts every order. What the gripper already holds goes first:
/// putting it down to fetch something else would undo the last step.
std::vector<std::vector<Fact>> ordersToTry(std::vector<Fact> required, const std::string& held) {
    std::stable_partition(required.begin(), required.end(),
                          [&](const Fact& f) { return !held.empty() && f.a == held; });
    std::vector<std::vector<Fact>> orders{required};
    std::vector<Fact> statesLast = required;
    std::stable_partition(statesLast.begin(), statesLast.end(), [](const Fact& f) {
        return f.predicate != Predicate::Open && f.predicate != Predicate::Closed;
    });
    orders.push_back(statesLast);
    std::vector<std::size_t> index(required.size());
    for (std::size_t i = 0; i < index.size(); ++i) {
        index[i] = i;
    }
    if (required.size() <= 5) {
        while (std::next_permutation(index.begin(), index.end())) {
            std::vector<Fact> order;
            for (std::size_t i : index) {
                order.push_back(required[i]);
            }
            orders.push_back(std::move(order));
        }
    }
    return orders;
}

struct ChosenComplete {
    StepWriter steps;
    int repeats = 0; ///< how often its first step was taken from this very state before
};

/// The complete stage kept: the one that leaves the fewest facts unmet, then the one with the
/// fewest steps, then one that does not repeat a step taken from this very state before (a
/// cycle; `taken` counts them, when the plan has no explore stage), then the first.
ChosenComplete bestComplete(const CompleteStageWriter& writer,
                            const std::vector<std::vector<Fact>>& orders,
                            const std::map<std::string, int>* taken) {
    std::optional<StepWriter> best;
    std::tuple<std::size_t, std::size_t, int> bestScore{};
    for (const auto& order : orders) {
        StepWriter c = writer.write(order);
        int repeats = 0;
        if (taken && !c.steps.empty()) {
            auto t = taken->find(toText(c.steps.front()));
            repeats = t == taken->end() ? 0 : t->second;
        }
        const std::tuple<std::size_t, std::size_t, int> score{unmetAfter(c, order), c.steps.size(),
                                                              repeats};
        if (!best || score < bestScore) {
            best = std::move(c);
            bestScore = score;
        }
    }
    return {std::move(*best), std::get<2>(bestScore)};
}

} // namespace

std::optional<PlannerOutput> SymbolicPlanner::tallyFeedback(const PlannerInput& input) {
    if (input.feedback && input.lastStep && input.feedback->verdict == Verdict::No &&
        !input.feedback->primitiveSucceeded) {
        m_failures = (m_failing && *m_failing == *input.lastStep) ? m_failures + 1 : 1;
        m_failing = input.lastStep;
        if (m_options.maxRepeatedFailures > 0 && m_failures >= m_options.maxRepeatedFailures) {
            PlannerOutput out;
            markImpossible(out,
                           toText(*input.lastStep) + " failed " + std::to_string(m_failures) +
                               " times in a row (" + input.feedback->text + ")",
                           true);
            return out;
        }
    } else if (input.feedback && input.feedback->primitiveSucceeded) {
        m_failing.reset();
        m_failures = 0;
    }
    if (input.feedback && input.feedback->primitiveSucceeded && input.lastStep && m_lastFirst &&
        *input.lastStep == *m_lastFirst) {
        ++m_taken[m_lastSignature][toText(*m_lastFirst)];
    }
    m_lastFirst.reset();
    return std::nullopt;
}

void SymbolicPlanner::suspectWhatBlocksAFailingOpen(const std::string& held) {
    // Self-reflection on an OPEN that keeps failing with nothing seen in front: what stands
    // before the part within a drawer's travel may block it unseen (a tall box that hides most
    // of the drawer from the camera). Suspected, it is moved aside like a seen obstacle.
    if (m_failing && m_failures >= kSuspectAfter && m_failing->primitive == Primitive::Open &&
        !m_options.objectListOnly) {
        const std::string& part = m_failing->object.id;
        const SceneNode* p = m_believed.node(part);
        if (p && p->position && m_believed.objectsInFrontOf(part).empty()) {
            for (const auto& n : m_believed.nodes) {
                if (n.id == part || n.id == held || !n.position ||
                    !m_kb.isA(n.category, "graspable")) {
                    continue;
                }
                const double ahead = p->position->x - n.position->x;
                if (ahead > 0.0 && ahead < 0.3 && std::abs(n.position->y - p->position->y) < 0.2) {
                    m_suspects.insert({n.id, part});
                }
            }
        }
    }
    std::erase_if(m_suspects, [&](const std::pair<std::string, std::string>& s) {
        return m_explored.count(s.first) > 0; // moved aside since
    });
    for (const auto& [blocker, part] : m_suspects) {
        if (m_believed.contains(blocker) && m_believed.contains(part) &&
            !m_believed.hasRelation(blocker, Relation::Front, part)) {
            m_believed.edges.push_back({blocker, Relation::Front, part});
        }
    }
}

bool SymbolicPlanner::hidesUnexplored(const SceneGraph& g) const {
    return std::any_of(g.nodes.begin(), g.nodes.end(), [&](const SceneNode& n) {
        return !m_explored.count(n.id) &&
               ((m_kb.isA(n.category, "container") && m_kb.isA(n.category, "openable") &&
                 n.state == PartState::Closed) ||
                m_kb.isA(n.category, "cover"));
    });
}

std::optional<PlannerOutput> SymbolicPlanner::undecidedAsSeen(const SceneGraph& g,
                                                              const FormalGoal& goal,
                                                              const std::string& held) const {
    if (!m_options.singleStage && !m_options.objectListOnly) {
        if (auto undecided = undecidedByTheUnnamed(g, goal, held)) {
            return undecided;
        }
    }
    if (const auto lost = lostThatDecides(m_belief.doubts(), goal, g, held, m_kb)) {
        PlannerOutput out;
        out.impossible = true;
        out.impossibleReason = "the goal holds as seen, but " + *lost +
                               " slipped from the gripper on the way and no view has shown "
                               "it since: find it (on the floor, behind something), put it "
                               "where the camera sees it, then run again";
        return out;
    }
    return std::nullopt;
}

PlannerOutput SymbolicPlanner::closingWhatWasOpened(const SceneGraph& g, const FormalGoal& goal,
                                                    const std::string& held,
                                                    const std::vector<std::string>& toClose) const {
    // Post-task handling (paper, III-C): close what exploration opened, if the goal allows.
    PlannerOutput out;
    SceneGraph closed = g;
    for (const auto& id : toClose) {
        closed.node(id)->state = PartState::Closed;
    }
    if (toClose.empty() || !goal.holds(BelievedState(closed, held), m_kb) ||
        m_options.singleStage) {
        out.plan.reasoning = "The goal holds: nothing is left to do.";
        return out;
    }
    StepWriter w(m_kb, g, held, !m_options.objectListOnly);
    for (const auto& id : toClose) {
        w.close(id);
    }
    out.plan.reasoning = "The goal holds; closing what was opened to explore.";
    out.plan.complete = StagePlan{"Close what was opened", w.steps};
    return out;
}

void SymbolicPlanner::lookBehindTallObjects(const SceneGraph& g, const std::string& held,
                                            std::vector<std::string>& unexplored) const {
    for (const auto& n : g.nodes) {
        const auto size = nodeSize(n);
        if (m_explored.count(n.id) || n.id == held || !size || !m_kb.isA(n.category, "graspable") ||
            m_kb.isA(n.category, "cover")) {
            continue;
        }
        if ((*size)[2] >= kOccluderHeight) {
            unexplored.push_back(n.id);
        }
    }
}

PlannerOutput SymbolicPlanner::decide(const PlannerInput& input) {
    FormalGoal goal = resolveGoal(input.goal);
    remember(input);
    noticeAGraspInADrawerPartWayOut(input);
    if (auto givenUp = tallyFeedback(input)) {
        return *givenUp;
    }
    suspectWhatBlocksAFailingOpen(input.held);
    const SceneGraph& g = m_believed;
    const BelievedState state(g, input.held);
    // Descriptions ("the black bowl at the front") are grounded on the objects where they were
    // first seen, anew on every plan: one found since that is the one meant takes over.
    const bool hiddenPlaces = hidesUnexplored(g);
    goal = namedByCategory(m_grounding.bind(goal, g, hiddenPlaces), g, hiddenPlaces);
    const std::string here = signature(g, input.held);
    const bool seeRelations = !m_options.objectListOnly;

    std::vector<std::string> unexplored = unexploredPlaces(g, goal, input.held);
    // A goal over every object of a kind ("everything that needs refrigeration") holds
    // vacuously while such objects may hide in unexplored places: not done until explored.
    // So does one with a description by place: the one meant may hide there.
    const bool holdsAsSeen = goal.holds(state, m_kb);
    const bool goalHolds =
        holdsAsSeen &&
        (unexplored.empty() || (!hasForall(goal.root()) && !m_grounding.groundsByPlace()) ||
         m_options.singleStage);
    std::vector<std::string> toClose;
    for (const auto& id : m_openedByMe) {
        if (const SceneNode* n = g.node(id); n && n->state == PartState::Open) {
            toClose.push_back(id);
        }
    }
    if (holdsAsSeen) {
        if (auto undecided = undecidedAsSeen(g, goal, input.held)) {
            return *undecided;
        }
    }
    if (goalHolds) {
        return closingWhatWasOpened(g, goal, input.held, toClose);
    }

    Compiler probe(m_kb, g, state, false);
    const bool compiled = probe.compile(goal.root()).has_value();
    // An object the goal names, or one of the kind it asks for, not seen anywhere may stand
    // behind or under a tall one: those are looked behind (moved aside) after the closed
    // containers and covers. Not for a Forall alone: what it ranges over is found by opening.
    const bool unseen = !probe.missingNamed.empty() || probe.usedPlaceholder;
    if (!m_options.singleStage && seeRelations && unseen) {
        lookBehindTallObjects(g, input.held, unexplored);
    }
    // Met as seen but not yet a success (what a description by place means may hide in a
    // place not looked into): looking there is what is left to do, not a dead end.
    const bool missing = unseen || !compiled || hasForall(goal.root()) || holdsAsSeen;
    const bool explore = !m_options.singleStage && missing && !unexplored.empty();
    PlannerOutput out;
    if (!explore && (unseen || !compiled) && unexplored.empty() && !m_options.singleStage) {
        markImpossible(out, notFoundAnywhere(probe, goal), false);
        return out;
    }

    // Complete stage, with placeholders where exploration must decide.
    Compiler compiler(m_kb, g, state, explore);
    if (m_options.singleStage) {
        compiler.guess = &m_rng;
    }
    auto required = compiler.compile(goal.root());
    StepWriter w(m_kb, g, input.held, seeRelations);
    std::string why = "All the goal needs is known. ";
    if (explore) {
        why = exploreReason(probe.missingNamed, unexplored);
        const StepWriter e = exploreSteps(m_kb, g, input.held, seeRelations, unexplored);
        out.plan.explore =
            StagePlan{"Find what the goal needs by exploring " + std::to_string(unexplored.size()) +
                          (unexplored.size() == 1 ? " place" : " places"),
                      e.steps};
        // The complete stage starts from the state exploration leaves.
        w = StepWriter(m_kb, e.graph(), e.held(), seeRelations);
        w.opened.insert(e.opened.begin(), e.opened.end());
    }
    w.clearObstacles = !m_options.singleStage;
    w.pullFurther = m_pullFurther;
    const CompleteStageWriter complete(w, state, toClose, m_options.singleStage);
    if (required) {
        const auto taken = m_taken.find(here);
        ChosenComplete chosen =
            bestComplete(complete, ordersToTry(*required, input.held),
                         !explore && taken != m_taken.end() ? &taken->second : nullptr);
        w = std::move(chosen.steps);
        if (!w.noRoom.empty()) {
            markImpossible(out, w.noRoom, false);
            return out;
        }
        if (chosen.repeats >= kCycleLimit) {
            markImpossible(out,
                           "the plans go round in a cycle: " + toText(w.steps.front()) +
                               " was taken from this same state " + std::to_string(chosen.repeats) +
                               " times before and every plan starts with it again",
                           true);
            return out;
        }
    } else {
        w = complete.write({});
    }
    if (out.plan.explore && !out.plan.explore->steps.empty()) {
        m_lastFirst = out.plan.explore->steps.front();
    } else if (!w.steps.empty()) {
        m_lastFirst = w.steps.front();
    }
    m_lastSignature = here;
    if (!w.steps.empty()) {
        out.plan.complete = StagePlan{"Reach the goal: " + goal.text(), w.steps};
    } else if (!out.plan.explore) {
        out.impossible = true;
        out.impossibleReason = "no step brings the goal closer: " + goal.text();
    }
    out.plan.reasoning = why;
    return out;
}

} // namespace evlm
