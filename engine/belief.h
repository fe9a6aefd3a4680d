#pragma once

// What the loop believes, not what one frame shows (DESIGN.md, "Belief, not frame"): every
// object seen is a track (identity, last pose, size, category, colour, what holds it, when it
// was seen and how often the detector found it when its place was in view), updated from each
// new scene graph and from the system's own confirmed steps, kept through detector misses and
// occlusion, and dropped only on evidence: its place seen empty from a view that would show it,
// or an object of its kind seen where it was under another id (perception named it anew).
//
// The graph a belief gives is the frame's graph plus the tracks believed but not seen now; those
// carry the attributes "seen" ("remembered", or "held" for what the gripper holds out of view),
// "last_seen" (the frame that last showed them) and "why_unseen" (why they are still believed),
// so the planner, the validator and the operator can tell a sight from a memory. Plain data: Qt
// Core only, no I/O.

#include "engine/action.h"
#include "engine/camera.h"
#include "engine/scenegraph.h"

#include <Eigen/Core>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace evlm {

class KnowledgeBase;

/// One object as the belief holds it.
struct Track {
    SceneNode node;      ///< as last seen, or where the system's own step put it
    std::string support; ///< what it rests on or in, when known
    Relation relation = Relation::On;
    int firstSeen = 0;  ///< the frame that first showed it (1 is a run's first)
    int lastSeen = 0;   ///< the last frame that showed it
    int detections = 0; ///< frames that showed it
    /// Frames whose view of its place showed something there that no detection took: the
    /// detector missed it (it is kept) or something else stands there.
    int missesInView = 0;
    bool placedUnseen = false; ///< its own PLACE put it where the camera did not see it
    /// GRASPs of it that failed in a row while no frame showed it: the gripper closed on
    /// nothing where it was believed (a detector's phantom).
    int graspsFailedUnseen = 0;
    bool believed = true;    ///< false: kept for its id only (no depth could tell)
    std::string keptBecause; ///< why it is believed while unseen, in words
    /// How sure the belief is that it is there: the share of views of its place in which the
    /// detector found it (1 for one always found).
    double confidence() const;
};

/// An object seen in one frame only and not found by the next view, although its place still
/// showed something: the detector missed it, or its box was of nothing. It is not believed (the
/// planner would act on a phantom), but a goal over every object of its kind does not hold
/// while it may be there: the planner looks again where it was.
struct Doubt {
    SceneNode node;      ///< as seen that once
    std::string support; ///< what it was seen on or in
    Relation relation = Relation::On;
    int since = 0; ///< the frame that dropped it
    int looks = 0; ///< later views of its place that showed something and no detection
    /// No detection ever named it: only the depth inside an open container showed something
    /// that nothing seen explains (engine/unexplained.h). Its label is "unknown"; it is kept
    /// until a view of the open container no longer shows it, and `looks` counts the views
    /// that showed it still unnamed.
    bool unnamed = false;
    /// It slipped from the gripper on the way (the gripper emptied without its PLACE working)
    /// and no view has shown it since: it lies somewhere the camera does not see. Kept until an
    /// object of its kind is seen anew.
    bool lost = false;
    /// Lost: the last frame that showed it under its own id (or held); an object of its kind
    /// first seen in that frame or after is it (perception named it anew in the gripper's
    /// view, or where it fell).
    int seenUntil = 0;
};

/// What a frame's depth says of a place (an object's remembered box).
enum class PlaceView {
    OutOfView, ///< outside the image, too small in it, or no depth: no evidence either way
    Hidden,    ///< something nearer the camera stands in front of it
    Occupied,  ///< the camera's rays end inside it: something is there
    Empty,     ///< the rays pass through it to what lies beyond: nothing is there
};

std::string_view nameOf(PlaceView view);

/// The image rectangle the box from `lo` to `hi` (base frame) projects to, clipped to the
/// frame; empty when a corner is behind or too near the camera, or the frame has no depth.
cv::Rect imageFootprint(const Frame& frame, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

/// Looks at the box (centre and size, base frame) through the frame's depth: rays that end in
/// front of it, inside it, or beyond it. The bottom of the box is left out (its support shows
/// there), and so are the robot's own pixels.
PlaceView viewOfPlace(const Frame& frame, const Eigen::Vector3d& centre,
                      const Eigen::Vector3d& size);

/// The step just taken, as far as the belief needs it.
struct BeliefStep {
    Action step;
    bool succeeded = false; ///< the primitive's own word (the robot's, or the validator's)
};

class Belief {
public:
    explicit Belief(const KnowledgeBase& kb);

    /// Forgets every track, for a new run.
    void reset();

    /// A new frame's scene graph: the tracks it shows are refreshed (ids are perception's);
    /// the others are kept while something explains why they are not seen (inside a container
    /// closed now, riding on the held object, a GRASP of it just failed, furniture, hidden
    /// behind something, missed by the detector where its place still shows something, put
    /// where the camera cannot see) and dropped on evidence. A node new to the belief where a
    /// track seen more often stands unseen, alike in size, is that track relabelled by the
    /// detector: it keeps the track's id and category. `held` is what the gripper holds;
    /// `last` the step just taken: its own PLACE that succeeded puts an object the frame does
    /// not show on or in the target.
    void observe(const SceneGraph& graph, const Frame& frame, const std::string& held,
                 const std::optional<BeliefStep>& last = std::nullopt);
    /// As above, told every step taken since the last frame (none: nothing moved), the last
    /// one last. Knowing what moved, the belief also keeps identity where perception swaps it:
    /// an object no step moved is where it was, so one seen under its id far from there is
    /// another object (its twin, or a detector's phantom), under the id of a track of its
    /// kind believed there or one of its own.
    void observe(const SceneGraph& graph, const Frame& frame, const std::string& held,
                 const std::vector<BeliefStep>& since);

    /// The gripper holds `node` (as the frame before the step showed it), not what the step
    /// was for: the fingers took a neighbour. Its track is kept, held, whatever this frame said.
    void holdsInstead(const SceneNode& node);

    /// The last frame's graph plus what is believed beyond it, marked (see the file comment).
    SceneGraph graph() const;
    const std::map<std::string, Track>& tracks() const { return m_tracks; }
    /// The doubts still open: none is settled by a view of its place (empty, or the object
    /// found there), by a GRASP of it that failed, or by two more views without it.
    const std::vector<Doubt>& doubts() const { return m_doubts; }
    /// Frames observed so far.
    int frames() const { return m_frame; }

    /// Whether a node of a belief's graph is a memory rather than a sight.
    static bool isRemembered(const SceneNode& node);
    /// The frame that last showed a remembered node (0 for a node seen now).
    static int lastSeenOf(const SceneNode& node);

private:
    bool explainUnseen(Track& t, const SceneGraph& g, const Frame& frame, const std::string& held,
                       const std::optional<BeliefStep>& last);
    static Eigen::Vector3d centreOf(const Track& t); ///< its last position (0 without one)
    static Eigen::Vector3d sizeOf(const Track& t);   ///< its last size, or a small object's
    /// True when `n` is seen too far from track `t` for a noisy box or a slipped grasp to put
    /// it there: 10 cm, or three quarters of a wide object's width.
    static bool farFrom(const SceneNode& n, const Track& t);
    std::string supportColour(const Track& t) const; ///< the colour of what it rests on
    /// Whether `id` rests on `below`, directly or through what it rests on.
    bool restsOn(const std::string& id, const std::string& below) const;
    bool renamedNearby(const SceneGraph& g, const Track& t) const;
    /// Whether a node new to the belief stands where a doubt was seen (see observe()).
    bool seenBefore(const SceneNode& n) const;
    /// The frame's graph with a node the detector labelled anew given back its track's id and
    /// category (see observe()).
    SceneGraph relabelled(const SceneGraph& frameGraph) const;
    /// The frame's graph with perception's ids mapped to the tracks': an object standing away
    /// from where the held object was, under the held object's id, is a twin perception took
    /// for it (it does not know what the gripper holds), under an id of its own from then on.
    /// And the object its own PLACE just put down, seen there under a new id, is the one put.
    SceneGraph aliased(const SceneGraph& frameGraph, const std::optional<BeliefStep>& last);
    /// The graph with objects that no step in `since` moved and that perception shows far
    /// from their tracks renamed (see the second observe()); `wasHeld`, what the gripper held at
    /// the last frame, moved whatever the steps' outcomes.
    SceneGraph unjumped(const SceneGraph& g, const std::vector<BeliefStep>& since,
                        const std::string& wasHeld);
    /// Its own PLACE that succeeded: the object seen on or in the target under a new id is the
    /// one put, and one seen elsewhere under the put one's id is a twin.
    void putDown(SceneGraph& g, const Action& place);
    /// The node `id` of this frame's graph is the track `to`, now and in later frames (the
    /// perception id behind it is aliased).
    void alias(SceneGraph& g, const std::string& id, const std::string& to);
    /// A fresh track id for another object of `id`'s kind.
    std::string freshId(const SceneGraph& g, const std::string& id) const;
    /// The frame's graph, its ids the tracks', taken in (see observe()).
    void update(const SceneGraph& graph, const Frame& frame, const std::string& held,
                const std::optional<BeliefStep>& last);
    /// A graspable object, not furniture nor a part of it (only such are relabelled).
    bool movable(const std::string& category) const;
    /// What a seen object without support in this frame rests on or in among the believed
    /// objects this frame missed; empty when none holds it.
    std::string heldByMissed(const SceneNode& n, const SceneGraph& graph, Relation& relation) const;

    /// The patches of each open container's inside that nothing seen explains, as unnamed
    /// doubts: a new one, one more look at one already held, or one settled (see Doubt).
    void noticeUnexplained(const SceneGraph& graph, const Frame& frame);
    /// Settles the doubts this frame answers (see doubts()).
    void reviewDoubts(const SceneGraph& graph, const Frame& frame,
                      const std::optional<BeliefStep>& last);

    const KnowledgeBase& m_kb;
    std::map<std::string, Track> m_tracks;
    std::vector<Doubt> m_doubts;
    std::map<std::string, std::string> m_alias; ///< perception's id -> the track's (aliased())
    std::set<std::string> m_perceived;          ///< the ids perception gave this frame
    SceneGraph m_seen;                          ///< the last frame's graph
    std::string m_held;
    std::string m_wasHeld; ///< what the gripper held at the frame before this one
    int m_frame = 0;
};

} // namespace evlm
