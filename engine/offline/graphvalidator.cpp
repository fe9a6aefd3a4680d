#include "engine/offline/graphvalidator.h"

#include "engine/belief.h"
#include "engine/knowledgebase.h"
#include "engine/takeninstead.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace evlm {

namespace {

std::string supportOf(const SceneGraph& g, const std::string& id) {
    for (const auto& e : g.edges) {
        if (e.from == id && (e.relation == Relation::On || e.relation == Relation::Inside)) {
            return e.to;
        }
    }
    return {};
}

double distance(const SceneNode& a, const SceneNode& b) {
    if (!a.position || !b.position) {
        return 0.0;
    }
    return std::hypot(a.position->x - b.position->x, a.position->y - b.position->y,
                      a.position->z - b.position->z);
}

std::string joined(const std::vector<std::string>& ids) {
    std::string out;
    for (std::size_t i = 0; i < ids.size(); ++i) {
        out += (i ? ", " : "") + ids[i];
    }
    return out;
}

/// The step's object before and after, as the validator compares them.
struct Compared {
    const ValidationInput& in;
    std::string name; ///< the step, as text
    std::string x;    ///< its object
    const SceneNode* before;
    const SceneNode* after; ///< null when not seen after (a remembered node is no sight of it)
    GraphDiff diff;
};

/// A verdict in the making: whether the step did what it should, why, and a failure's
/// category; or, when one look cannot tell, the feedback that asks for another.
struct Judgement {
    bool ok = false;
    std::string why;
    ReasonCategory reason = ReasonCategory::PrimitiveFailed;
    std::optional<Feedback> unsure;
};

Judgement judgeGrasp(const Compared& c, const KnowledgeBase& kb) {
    const ValidationInput& in = c.in;
    const std::string& x = c.x;
    Judgement j;
    const std::string was = supportOf(in.before, x);
    if (!c.before) {
        j.why = x + " was not in the scene graph before the step";
        j.reason = ReasonCategory::PlanLogic;
    } else if (!c.after && !in.holdingAfter && in.look == 1) {
        j.unsure = Feedback::cannotTell(c.name + ": " + x +
                                        " is not seen after the step and the gripper cannot "
                                        "say whether it holds it");
    } else if (!c.after) {
        // Gone from view: lifted out of the camera's sight, unless the gripper says it holds
        // nothing (the detector missed an object that never moved).
        j.ok = !(in.holdingAfter && !*in.holdingAfter);
        j.why = j.ok ? x + " is gone from its place"
                     : "the gripper closed on nothing; " + x +
                           " was not picked up (it is not "
                           "seen, but not in the gripper either)";
    } else {
        const bool left = !was.empty() && supportOf(in.after, x) != was;
        const bool moved = distance(*c.before, *c.after) > 0.05;
        const bool empty = in.holdingAfter && !*in.holdingAfter;
        j.ok = (left || moved) && !empty;
        j.why = j.ok ? x + " left " + (was.empty() ? std::string("its place") : was)
                : empty && (left || moved)
                    ? "the gripper closed on nothing; " + x + " was pushed, not picked up"
                    : x + " is still " +
                          (was.empty() ? std::string("where it was") : "on or in " + was);
        const auto taken = in.holdingAfter && *in.holdingAfter && !j.ok
                               ? takenInstead(in.before, in.after, x, kb)
                               : std::nullopt;
        if (taken) {
            j.why += "; the gripper holds " + *taken + " instead (" + *taken +
                     " left its place): put it down before taking " + x;
        }
    }
    return j;
}

/// Perception may name the object anew once it is put down: one of its category that appeared
/// just where it was to go is the object.
std::string renamedAtTarget(const Compared& c, Relation want, const std::string& t) {
    std::string renamed;
    if (!c.after && c.before) {
        for (const auto& id : c.diff.appeared) {
            const SceneNode* n = c.in.after.node(id);
            if (n && n->category == c.before->category &&
                (c.in.after.hasRelation(id, want, t) ||
                 c.in.after.hasRelation(id, Relation::On, t) ||
                 c.in.after.hasRelation(id, Relation::Inside, t))) {
                renamed = id;
            }
        }
    }
    return renamed;
}

/// Let go of at the target, out of the camera's sight: nothing of its kind appeared, the
/// gripper is empty and the robot says the step went well.
bool letGoOutOfSight(const Compared& c, const std::string& t) {
    const ValidationInput& in = c.in;
    return !c.after && in.holdingAfter && !*in.holdingAfter && in.robotSucceeded.value_or(true) &&
           (in.after.contains(t) || in.before.contains(t)) &&
           std::none_of(c.diff.appeared.begin(), c.diff.appeared.end(), [&](const std::string& id) {
               const SceneNode* n = in.after.node(id);
               return c.before && n && n->category == c.before->category;
           });
}

/// At a spot (left of the plate, at the front of the table): on the target is not enough.
void judgeSpot(Judgement& j, const Compared& c, const std::string& seenAs, const std::string& t) {
    const PlaceSpot& spot = *c.in.step.spot;
    const auto at = spotHolds(spot, c.in.after, seenAs, t);
    if (!at || !*at) {
        j.ok = false;
        j.reason = ReasonCategory::PrimitiveFailed;
        j.why = at ? c.x + " is on " + t + " but not " + spot.text()
                   : "cannot tell whether " + c.x + " is " + spot.text() +
                         ": the scene graph gives no position for " +
                         (spot.side ? spot.anchor : t) + " or " + c.x;
    } else {
        j.why += ", " + spot.text();
    }
}

Judgement judgePlace(const Compared& c) {
    const ValidationInput& in = c.in;
    const std::string& x = c.x;
    const std::string t = in.step.target.id;
    const Relation want = in.step.relation == PlaceRelation::In ? Relation::Inside : Relation::On;
    Judgement j;
    const std::string renamed = renamedAtTarget(c, want, t);
    if (!renamed.empty()) {
        j.ok = true;
        j.why = x + (want == Relation::On ? " is on " : " is in ") + t + " (now seen as " +
                renamed + ")";
    } else if (letGoOutOfSight(c, t)) {
        // Not visible from here is not "not there": the gripper let go of it at the target,
        // whose inside (a drawer under an open one, a shelf behind a door) the camera does not
        // see. One frame may only have missed it: a second look must agree first. The planner
        // then remembers it there; a later look that shows the place empty says otherwise.
        if (in.look == 1) {
            j.unsure = Feedback::cannotTell(c.name + ": " + x +
                                            " is not seen after the step; the "
                                            "gripper let go of it at " +
                                            t);
            return j;
        }
        j.ok = true;
        j.why = x + " is out of the camera's sight, and the gripper let go of it " +
                (want == Relation::On ? "on " : "in ") + t;
    } else if (!c.after) {
        j.why = x + " is not seen after the step" +
                std::string(in.holdingAfter && *in.holdingAfter ? "; the gripper still holds it"
                            : in.robotSucceeded && !*in.robotSucceeded && !in.robotReport.empty()
                                ? "; the robot reports: " + in.robotReport
                                : "");
    } else if (in.after.hasRelation(x, want, t) ||
               (want == Relation::On && in.after.hasRelation(x, Relation::Inside, t)) ||
               (want == Relation::Inside && in.after.hasRelation(x, Relation::On, t))) {
        j.ok = true;
        j.why = x + (want == Relation::On ? " is on " : " is in ") + t;
    } else {
        const std::string now = supportOf(in.after, x);
        j.why = x + " is not " + (want == Relation::On ? "on " : "in ") + t +
                (now.empty() ? std::string(" (it rests on nothing seen)") : "; it is at " + now);
        const SceneNode* target = in.before.node(t);
        if (target && target->state == PartState::Closed && want == Relation::Inside) {
            j.reason = ReasonCategory::PlanLogic;
            j.why += "; " + t + " was closed";
        }
    }
    if (j.ok && in.step.spot) {
        judgeSpot(j, c, renamed.empty() ? x : renamed, t);
    }
    return j;
}

Judgement judgeOpenOrClose(const Compared& c) {
    const ValidationInput& in = c.in;
    const std::string& x = c.x;
    const bool open = in.step.primitive == Primitive::Open;
    const PartState want = open ? PartState::Open : PartState::Closed;
    Judgement j;
    if (!c.after && in.look == 1) {
        j.unsure = Feedback::cannotTell(c.name + ": " + x + " is not seen after the step");
    } else if (!c.after) {
        j.why = x + " is not seen after the step, twice";
    } else if (open && c.after->state == want && openPartWay(*c.after)) {
        // Seen open, but pulled out less far than drawers come: it stuck part way.
        char cm[48];
        std::snprintf(cm, sizeof cm, "%.0f cm", drawerOpening(*c.after).value_or(0.0) * 100);
        j.why = x + " came out only " + cm + ": it stuck part way; OPEN it the rest of the way";
    } else if (c.after->state == want) {
        j.ok = true;
        j.why = x + (open ? " is open" : " is closed");
        if (open && !c.diff.appeared.empty()) {
            j.why += "; now seen: " + joined(c.diff.appeared);
        } else if (open) {
            j.why += "; nothing new is seen inside";
        }
    } else {
        j.why = x + " is still " + std::string(open ? "closed" : "open");
        const auto blockers = in.before.objectsInFrontOf(x);
        if (open && !blockers.empty()) {
            j.reason = ReasonCategory::Obstacle;
            j.why += "; " + joined(blockers) + " stands in front of it";
        }
    }
    return j;
}

} // namespace

GraphValidator::GraphValidator(const KnowledgeBase& kb)
    : m_kb(kb) {}

Feedback GraphValidator::validate(const ValidationInput& in) {
    const std::string x = in.step.object.id;
    const SceneNode* after = in.after.node(x);
    if (after && Belief::isRemembered(*after)) {
        after = nullptr;
    }
    const Compared c{
        in, toText(in.step), x, in.before.node(x), after, diffGraphs(in.before, in.after)};
    Judgement j;
    switch (in.step.primitive) {
    case Primitive::Grasp:
        j = judgeGrasp(c, m_kb);
        break;
    case Primitive::Place:
        j = judgePlace(c);
        break;
    case Primitive::Open:
    case Primitive::Close:
        j = judgeOpenOrClose(c);
        break;
    }
    if (j.unsure) {
        return *j.unsure;
    }
    if (!j.ok && in.protectiveStop) {
        // The arm met something on the way and stopped: what it met is the reason.
        j.reason = ReasonCategory::Obstacle;
        j.why += "; the robot reports: " + in.robotReport;
    }
    if (!j.ok) {
        return Feedback::no(j.reason, c.name + ": " + j.why, false, false);
    }
    const bool reached = in.remaining.empty();
    return Feedback::yes(
        reached, c.name + ": " + j.why +
                     (reached ? "; the sub-goal \"" + in.subGoal + "\" is reached"
                              : "; " + std::to_string(in.remaining.size()) + " more step" +
                                    (in.remaining.size() == 1 ? "" : "s") + " in this stage"));
}

} // namespace evlm
