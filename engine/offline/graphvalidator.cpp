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

} // namespace

GraphValidator::GraphValidator(const KnowledgeBase& kb)
    : m_kb(kb) {}

Feedback GraphValidator::validate(const ValidationInput& in) {
    const Action& step = in.step;
    const std::string name = toText(step);
    const std::string x = step.object.id;
    const SceneNode* before = in.before.node(x);
    // What the camera shows after the step: a node the belief only remembers is no sight of it.
    const SceneNode* after = in.after.node(x);
    if (after && Belief::isRemembered(*after)) {
        after = nullptr;
    }
    const GraphDiff diff = diffGraphs(in.before, in.after);
    bool ok = false;
    std::string why;
    ReasonCategory reason = ReasonCategory::PrimitiveFailed;

    switch (step.primitive) {
    case Primitive::Grasp: {
        const std::string was = supportOf(in.before, x);
        if (!before) {
            why = x + " was not in the scene graph before the step";
            reason = ReasonCategory::PlanLogic;
        } else if (!after && !in.holdingAfter && in.look == 1) {
            return Feedback::cannotTell(name + ": " + x +
                                        " is not seen after the step and the gripper cannot "
                                        "say whether it holds it");
        } else if (!after) {
            // Gone from view: lifted out of the camera's sight, unless the gripper says it
            // holds nothing (the detector missed an object that never moved).
            ok = !(in.holdingAfter && !*in.holdingAfter);
            why = ok ? x + " is gone from its place"
                     : "the gripper closed on nothing; " + x +
                           " was not picked up (it is not "
                           "seen, but not in the gripper either)";
        } else {
            const bool left = !was.empty() && supportOf(in.after, x) != was;
            const bool moved = distance(*before, *after) > 0.05;
            const bool empty = in.holdingAfter && !*in.holdingAfter;
            ok = (left || moved) && !empty;
            why = ok ? x + " left " + (was.empty() ? std::string("its place") : was)
                  : empty && (left || moved)
                      ? "the gripper closed on nothing; " + x + " was pushed, not picked up"
                      : x + " is still " +
                            (was.empty() ? std::string("where it was") : "on or in " + was);
            const auto taken = in.holdingAfter && *in.holdingAfter && !ok
                                   ? takenInstead(in.before, in.after, x, m_kb)
                                   : std::nullopt;
            if (taken) {
                why += "; the gripper holds " + *taken + " instead (" + *taken +
                       " left its place): put it down before taking " + x;
            }
        }
        break;
    }
    case Primitive::Place: {
        const std::string t = step.target.id;
        const Relation want = step.relation == PlaceRelation::In ? Relation::Inside : Relation::On;
        // Perception may name the object anew once it is put down: one of its category that
        // appeared just where it was to go is the object.
        std::string renamed;
        if (!after && before) {
            for (const auto& id : diff.appeared) {
                const SceneNode* n = in.after.node(id);
                if (n && n->category == before->category &&
                    (in.after.hasRelation(id, want, t) ||
                     in.after.hasRelation(id, Relation::On, t) ||
                     in.after.hasRelation(id, Relation::Inside, t))) {
                    renamed = id;
                }
            }
        }
        if (!renamed.empty()) {
            ok = true;
            why = x + (want == Relation::On ? " is on " : " is in ") + t + " (now seen as " +
                  renamed + ")";
        } else if (!after && in.holdingAfter && !*in.holdingAfter &&
                   in.robotSucceeded.value_or(true) &&
                   (in.after.contains(t) || in.before.contains(t)) &&
                   std::none_of(diff.appeared.begin(), diff.appeared.end(),
                                [&](const std::string& id) {
                                    const SceneNode* n = in.after.node(id);
                                    return before && n && n->category == before->category;
                                })) {
            // Not visible from here is not "not there": the gripper let go of it at the target,
            // whose inside (a drawer under an open one, a shelf behind a door) the camera does
            // not see. One frame may only have missed it: a second look must agree first. The
            // planner then remembers it there; a later look that shows the place empty says
            // otherwise.
            if (in.look == 1) {
                return Feedback::cannotTell(name + ": " + x +
                                            " is not seen after the step; the "
                                            "gripper let go of it at " +
                                            t);
            }
            ok = true;
            why = x + " is out of the camera's sight, and the gripper let go of it " +
                  (want == Relation::On ? "on " : "in ") + t;
        } else if (!after) {
            why = x + " is not seen after the step" +
                  std::string(in.holdingAfter && *in.holdingAfter ? "; the gripper still holds it"
                              : in.robotSucceeded && !*in.robotSucceeded && !in.robotReport.empty()
                                  ? "; the robot reports: " + in.robotReport
                                  : "");
        } else if (in.after.hasRelation(x, want, t) ||
                   (want == Relation::On && in.after.hasRelation(x, Relation::Inside, t)) ||
                   (want == Relation::Inside && in.after.hasRelation(x, Relation::On, t))) {
            ok = true;
            why = x + (want == Relation::On ? " is on " : " is in ") + t;
        } else {
            const std::string now = supportOf(in.after, x);
            why = x + " is not " + (want == Relation::On ? "on " : "in ") + t +
                  (now.empty() ? std::string(" (it rests on nothing seen)") : "; it is at " + now);
            const SceneNode* target = in.before.node(t);
            if (target && target->state == PartState::Closed && want == Relation::Inside) {
                reason = ReasonCategory::PlanLogic;
                why += "; " + t + " was closed";
            }
        }
        // At a spot (left of the plate, at the front of the table): on the target is not enough.
        if (ok && step.spot) {
            const std::string seenAs = renamed.empty() ? x : renamed;
            const auto at = spotHolds(*step.spot, in.after, seenAs, t);
            if (!at || !*at) {
                ok = false;
                reason = ReasonCategory::PrimitiveFailed;
                why = at ? x + " is on " + t + " but not " + step.spot->text()
                         : "cannot tell whether " + x + " is " + step.spot->text() +
                               ": the scene graph gives no position for " +
                               (step.spot->side ? step.spot->anchor : t) + " or " + x;
            } else {
                why += ", " + step.spot->text();
            }
        }
        break;
    }
    case Primitive::Open:
    case Primitive::Close: {
        const bool open = step.primitive == Primitive::Open;
        const PartState want = open ? PartState::Open : PartState::Closed;
        if (!after && in.look == 1) {
            return Feedback::cannotTell(name + ": " + x + " is not seen after the step");
        } else if (!after) {
            why = x + " is not seen after the step, twice";
        } else if (open && after->state == want && openPartWay(*after)) {
            // Seen open, but pulled out less far than drawers come: it stuck part way.
            char cm[48];
            std::snprintf(cm, sizeof cm, "%.0f cm", drawerOpening(*after).value_or(0.0) * 100);
            why = x + " came out only " + cm + ": it stuck part way; OPEN it the rest of the way";
        } else if (after->state == want) {
            ok = true;
            why = x + (open ? " is open" : " is closed");
            if (open && !diff.appeared.empty()) {
                why += "; now seen: " + joined(diff.appeared);
            } else if (open) {
                why += "; nothing new is seen inside";
            }
        } else {
            why = x + " is still " + std::string(open ? "closed" : "open");
            const auto blockers = in.before.objectsInFrontOf(x);
            if (open && !blockers.empty()) {
                reason = ReasonCategory::Obstacle;
                why += "; " + joined(blockers) + " stands in front of it";
            }
        }
        break;
    }
    }

    if (!ok && in.protectiveStop) {
        // The arm met something on the way and stopped: what it met is the reason.
        reason = ReasonCategory::Obstacle;
        why += "; the robot reports: " + in.robotReport;
    }
    if (!ok) {
        Feedback f = Feedback::no(reason, name + ": " + why, false, false);
        return f;
    }
    const bool reached = in.remaining.empty();
    return Feedback::yes(
        reached, name + ": " + why +
                     (reached ? "; the sub-goal \"" + in.subGoal + "\" is reached"
                              : "; " + std::to_string(in.remaining.size()) + " more step" +
                                    (in.remaining.size() == 1 ? "" : "s") + " in this stage"));
}

} // namespace evlm
