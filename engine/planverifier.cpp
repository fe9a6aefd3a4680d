#include "engine/planverifier.h"

#include "engine/jsonread_p.h"
#include "engine/names_p.h"
#include "engine/scenegraph.h"

#include <algorithm>
#include <map>
#include <set>

namespace evlm {

namespace {

constexpr detail::EnumName<VerifierRule> kRuleNames[] = {
    {VerifierRule::PlaceWithEmptyGripper, "place_with_empty_gripper"},
    {VerifierRule::PlaceNotHeld, "place_not_held"},
    {VerifierRule::GraspWithFullGripper, "grasp_with_full_gripper"},
    {VerifierRule::UnknownObject, "unknown_object"},
    {VerifierRule::ManipulateWhileHolding, "manipulate_while_holding"},
    {VerifierRule::PlaceIntoClosed, "place_into_closed"},
    {VerifierRule::LeftOpen, "left_open"},
    {VerifierRule::Obstacle, "obstacle"},
    {VerifierRule::UnresolvedPlaceholder, "unresolved_placeholder"},
    {VerifierRule::NotGraspable, "not_graspable"},
    {VerifierRule::NotOpenable, "not_openable"},
    {VerifierRule::AlreadyInState, "already_in_state"},
    {VerifierRule::InsideClosed, "inside_closed"},
};

struct StepPosition {
    StageKind stage;
    int index;
};

std::string label(StepPosition at, const Action& action) {
    return std::string(nameOf(at.stage)) + " step " + std::to_string(at.index + 1) + " (" +
           toText(action) + ")";
}

std::string joinIds(const std::vector<std::string>& ids) {
    std::string out;
    for (std::size_t i = 0; i < ids.size() && i < 40; ++i) {
        out += (i ? ", " : "") + ids[i];
    }
    if (ids.size() > 40) {
        out += ", ...";
    }
    return out.empty() ? "(the graph is empty)" : out;
}

/// The walk over the plan: what the gripper holds, which parts are open, which objects the plan
/// has already moved out of the way, and which parts it opened and has not closed.
class Walk {
public:
    Walk(const SceneGraph& graph, std::string_view held, StageKind executesNext,
         const KnowledgeBase& kb)
        : m_graph(graph)
        , m_kb(kb)
        , m_executesNext(executesNext) {
        if (!held.empty()) {
            m_held = ObjectRef::node(std::string(held));
        }
        for (const auto& n : graph.nodes) {
            // A drawer seen open part way may be opened further: neither open nor closed here.
            if (n.state && !openPartWay(n)) {
                m_state[n.id] = *n.state;
            }
        }
    }

    void step(StepPosition at, const Action& a) {
        const std::string where = label(at, a);
        checkKnown(at, where, a.object);
        if (a.primitive == Primitive::Place) {
            checkKnown(at, where, a.target);
            if (a.spot && a.spot->side) {
                checkKnown(at, where, ObjectRef::node(a.spot->anchor));
            }
        }
        if (at.stage == m_executesNext) {
            for (const ObjectRef* ref : {&a.object, &a.target}) {
                if (ref->isPlaceholder()) {
                    add(VerifierRule::UnresolvedPlaceholder, at,
                        where + ": the placeholder \"" + ref->placeholder +
                            "\" is unresolved and "
                            "this stage executes next; name the object from the scene graph, or "
                            "explore first to find it.");
                }
            }
        }
        switch (a.primitive) {
        case Primitive::Grasp:
            if (m_held) {
                add(VerifierRule::GraspWithFullGripper, at,
                    where + ": the gripper already holds " + m_held->text() + "; PLACE " +
                        m_held->text() + " somewhere before grasping " + a.object.text() + ".");
            }
            checkGraspable(at, where, a.object);
            // Walk on as the plan believes, holding the new object, so one mistake is reported
            // once and not again at every later step that follows from it.
            m_held = a.object;
            checkObstacles(at, where, a.object);
            checkInTheWay(at, where, a.object);
            break;
        case Primitive::Place:
            if (!m_held) {
                add(VerifierRule::PlaceWithEmptyGripper, at,
                    where + ": the gripper is empty at this point; GRASP " + a.object.text() +
                        " before placing it.");
            } else if (*m_held != a.object) {
                add(VerifierRule::PlaceNotHeld, at,
                    where + ": the gripper holds " + m_held->text() + ", not " + a.object.text() +
                        "; place what is held, or GRASP " + a.object.text() + " first.");
            }
            if (a.relation == PlaceRelation::In && !a.target.isPlaceholder()) {
                auto s = m_state.find(a.target.id);
                if (s != m_state.end() && s->second == PartState::Closed) {
                    add(VerifierRule::PlaceIntoClosed, at,
                        where + ": " + a.target.id + " is closed at this point; OPEN " +
                            a.target.id + " before placing anything in it.");
                }
            }
            checkInTheWay(at, where, a.target);
            if (m_held) {
                m_moved.insert(m_held->text());
            }
            m_held.reset(); // the gripper opens whatever it held
            break;
        case Primitive::Open:
        case Primitive::Close: {
            const bool open = a.primitive == Primitive::Open;
            if (m_held) {
                add(VerifierRule::ManipulateWhileHolding, at,
                    where + ": the gripper holds " + m_held->text() + "; " +
                        std::string(open ? "OPEN" : "CLOSE") +
                        " needs an empty gripper, so PLACE " + m_held->text() + " first.");
            }
            checkOpenable(at, where, a.object, open);
            checkInTheWay(at, where, a.object);
            if (open) {
                checkObstacles(at, where, a.object);
                m_opened.emplace(a.object.text(), std::make_pair(at, a));
            } else {
                m_opened.erase(a.object.text());
            }
            if (!a.object.isPlaceholder()) {
                m_state[a.object.id] = open ? PartState::Open : PartState::Closed;
            }
            break;
        }
        }
    }

    std::vector<PlanFinding> finish() {
        for (const auto& [name, opened] : m_opened) {
            const auto& [at, action] = opened;
            add(VerifierRule::LeftOpen, at,
                label(at, action) + ": " + name +
                    " is opened here and no later step closes it; "
                    "add CLOSE " +
                    name + " once it has been inspected or used.");
        }
        std::stable_sort(m_findings.begin(), m_findings.end(), [](const auto& a, const auto& b) {
            return std::make_pair(a.stage, a.step) < std::make_pair(b.stage, b.step);
        });
        return std::move(m_findings);
    }

private:
    void add(VerifierRule rule, StepPosition at, std::string message) {
        m_findings.push_back({rule, at.stage, at.index, std::move(message)});
    }

    void checkKnown(StepPosition at, const std::string& where, const ObjectRef& ref) {
        if (ref.isPlaceholder() || ref.isEmpty() || m_graph.contains(ref.id)) {
            return;
        }
        add(VerifierRule::UnknownObject, at,
            where + ": \"" + ref.id + "\" is not in the scene graph; use one of its ids: " +
                joinIds(m_graph.ids()) + ".");
    }

    /// The category of a node of the graph; empty for placeholders and unknown ids.
    std::string categoryOf(const ObjectRef& ref) const {
        const SceneNode* n = ref.isPlaceholder() ? nullptr : m_graph.node(ref.id);
        return n ? n->category : std::string();
    }

    void checkGraspable(StepPosition at, const std::string& where, const ObjectRef& ref) {
        const std::string category = categoryOf(ref);
        if (!category.empty() && m_kb.hasCategory(category) && !m_kb.isA(category, "graspable")) {
            add(VerifierRule::NotGraspable, at,
                where + ": " + ref.id + " is a " + category +
                    ", which the gripper cannot pick up; grasp something movable, or open it if "
                    "it opens.");
        }
        if (ref.isPlaceholder()) {
            return;
        }
        for (const auto& e : m_graph.edges) {
            if (e.from == ref.id && e.relation == Relation::Inside) {
                auto s = m_state.find(e.to);
                if (s != m_state.end() && s->second == PartState::Closed) {
                    add(VerifierRule::InsideClosed, at,
                        where + ": " + ref.id + " is inside " + e.to +
                            ", which is closed at this point; OPEN " + e.to + " first.");
                }
            }
        }
    }

    void checkOpenable(StepPosition at, const std::string& where, const ObjectRef& ref, bool open) {
        if (ref.isPlaceholder()) {
            return;
        }
        const std::string category = categoryOf(ref);
        auto s = m_state.find(ref.id);
        if (s == m_state.end()) {
            // No open or closed state seen: only a category the knowledge base calls openable
            // may be opened (an unknown one gets the benefit of the doubt).
            if (!category.empty() && m_kb.hasCategory(category) &&
                !m_kb.isA(category, "openable")) {
                add(VerifierRule::NotOpenable, at,
                    where + ": " + ref.id + " is a " + category + ", which does not " +
                        (open ? "open" : "close") + "; only drawers, doors, lids and the like do.");
            }
            return;
        }
        if (s->second == (open ? PartState::Open : PartState::Closed)) {
            add(VerifierRule::AlreadyInState, at,
                where + ": " + ref.id + " is already " + (open ? "open" : "closed") +
                    " at this point; leave this step out.");
        }
    }

    // Criterion (c): the arm reaches from the front, so whatever stands in front of a GRASP or
    // OPEN target must be grasped and placed elsewhere before that step.
    void checkObstacles(StepPosition at, const std::string& where, const ObjectRef& target) {
        if (target.isPlaceholder()) {
            return;
        }
        for (const auto& blocker : m_graph.objectsInFrontOf(target.id)) {
            const bool movedAway = m_moved.count(blocker) > 0;
            const bool inHand = m_held && m_held->id == blocker && m_held->id != target.id;
            if (!movedAway && !inHand && blocker != target.id) {
                add(VerifierRule::Obstacle, at,
                    where + ": " + blocker + " is in front of " + target.id + "; GRASP " + blocker +
                        " and PLACE it elsewhere before this step.");
            }
        }
    }

    // A protective stop showed what stands in the way of the target (the loop marks it
    // "blocked_by", engine/obstacles.h): an open part is closed, anything else moved, first.
    void checkInTheWay(StepPosition at, const std::string& where, const ObjectRef& target) {
        const SceneNode* n = target.isPlaceholder() ? nullptr : m_graph.node(target.id);
        if (!n) {
            return;
        }
        const auto b = n->attributes.find("blocked_by");
        if (b == n->attributes.end() || b->second == target.id || !m_graph.contains(b->second)) {
            return;
        }
        const std::string& blocker = b->second;
        const bool holdsTarget =
            std::any_of(m_graph.edges.begin(), m_graph.edges.end(), [&](const SceneEdge& e) {
                return e.from == target.id && e.to == blocker && e.relation == Relation::Inside;
            });
        if (holdsTarget) {
            return; // its own container's door: closing it is no way in (the loop ends a repeat)
        }
        const std::string targetCategory = categoryOf(target);
        if (m_kb.isA(targetCategory, "furniture") && m_kb.isA(targetCategory, "surface")) {
            return; // a table: a PLACE goes to another spot of it, planned wider of what it met
        }
        const std::string met = where + ": the arm met " + blocker + " on its way to " + target.id +
                                " (a protective stop)";
        if (const auto s = m_state.find(blocker); s != m_state.end()) {
            if (s->second == PartState::Open) {
                add(VerifierRule::Obstacle, at,
                    met + " and it is still open at this point; CLOSE " + blocker +
                        " before this step.");
            }
            return;
        }
        const std::string category = categoryOf(ObjectRef::node(blocker));
        if (m_kb.hasCategory(category) && !m_kb.isA(category, "graspable")) {
            return; // furniture: nothing a plan can move (the loop ends a run that meets it again)
        }
        const bool inHand = m_held && m_held->id == blocker;
        if (!m_moved.count(blocker) && !inHand) {
            add(VerifierRule::Obstacle, at,
                met + "; GRASP " + blocker + " and PLACE it elsewhere before this step.");
        }
    }

    const SceneGraph& m_graph;
    const KnowledgeBase& m_kb;
    StageKind m_executesNext;
    std::optional<ObjectRef> m_held;
    std::map<std::string, PartState> m_state;
    std::set<std::string> m_moved;
    std::map<std::string, std::pair<StepPosition, Action>> m_opened;
    std::vector<PlanFinding> m_findings;
};

} // namespace

std::string_view nameOf(VerifierRule rule) {
    return detail::nameIn(kRuleNames, rule);
}

std::optional<VerifierRule> verifierRuleFromString(std::string_view text) {
    return detail::findIn(kRuleNames, text);
}

const std::vector<VerifierRule>& allVerifierRules() {
    static const std::vector<VerifierRule> all = detail::valuesIn(kRuleNames);
    return all;
}

bool blocksStep(const PlanFinding& finding) {
    return finding.rule != VerifierRule::LeftOpen;
}

std::vector<PlanFinding> verifyPlan(const SceneGraph& graph, std::string_view held,
                                    const DualStagePlan& plan, const KnowledgeBase& kb) {
    const auto next = plan.activeStage();
    if (!next) {
        return {};
    }
    Walk walk(graph, held, *next, kb);
    for (StageKind kind : {StageKind::Explore, StageKind::Complete}) {
        if (const StagePlan* stage = plan.stage(kind)) {
            for (std::size_t i = 0; i < stage->steps.size(); ++i) {
                walk.step({kind, static_cast<int>(i)}, stage->steps[i]);
            }
        }
    }
    return walk.finish();
}

std::string describeFindings(const std::vector<PlanFinding>& findings) {
    std::string out;
    for (std::size_t i = 0; i < findings.size(); ++i) {
        out += std::to_string(i + 1) + ". " + findings[i].message + "\n";
    }
    return out;
}

using nlohmann::json;

void to_json(json& j, const PlanFinding& f) {
    j = {{"rule", std::string(nameOf(f.rule))},
         {"stage", std::string(nameOf(f.stage))},
         {"step", f.step},
         {"message", f.message}};
}

void from_json(const json& j, PlanFinding& f) {
    using namespace detail;
    const JsonReader in(j, "");
    in.expectObject({"rule", "stage", "step", "message"});
    PlanFinding out;
    const JsonReader rule = in.field("rule");
    const auto r = verifierRuleFromString(rule.string());
    if (!r) {
        rule.fail("unknown verifier rule \"" + rule.string() + "\"");
    }
    out.rule = *r;
    const JsonReader stage = in.field("stage");
    const std::string s = stage.string();
    if (s != "explore" && s != "complete") {
        stage.fail("unknown stage \"" + s + "\"; use explore or complete");
    }
    out.stage = s == "explore" ? StageKind::Explore : StageKind::Complete;
    const JsonReader step = in.field("step");
    out.step = step.integer();
    if (out.step < 0) {
        step.fail("a step index counts from 0, found " + std::to_string(out.step));
    }
    out.message = in.requiredString("message");
    f = std::move(out);
}

} // namespace evlm
