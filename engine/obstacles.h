#pragma once

// What protective stops showed in the way. A robot that meets resistance stops and reports
// where it stopped, not what it met; the digital twin of the scene graph the step was planned
// on tells what stood at that pose. The loop remembers it against what the step was about (the
// drawer it opened, the target it placed on) and marks that node "blocked_by" in the graph the
// planner reads, so that the planner clears the way first: closes the open drawer above, moves
// the bottle aside. A step that meets the same obstacle twice, or one the twin cannot name,
// ends the run: the arm is not sent into the same thing again.

#include "engine/robot.h"
#include "engine/scenegraph.h"

#include <array>
#include <map>
#include <optional>
#include <string>

namespace evlm {

class DigitalTwin;
struct TwinForecast;

/// The node a step is about, for what blocks it: a PLACE's target, else its object.
std::string subjectOf(const Action& step);

class Obstacles {
public:
    /// What stood where the arm stopped at `joints`, doing `request` on `graph` with `held` in
    /// the gripper: the id of the nearest object the twin places there (a door's panel is its
    /// door's), or empty when there is no twin or it sees nothing there. Throws nothing.
    static std::string at(DigitalTwin* twin, const SceneGraph& graph,
                          const PrimitiveRequest& request, const std::string& held,
                          const std::array<double, 6>& joints);
    /// What the twin's preview of the step foresaw the arm meeting (its first collision with
    /// an object of `graph` but `held`), for a stop where the twin sees nothing at the joints
    /// the arm stopped at (a door's panel perceived a little off); empty without a forecast (null).
    static std::string foreseen(const TwinForecast* forecast, const SceneGraph& graph,
                                const std::string& held);

    /// Remembers `obstacle` in the way of `subject`, as `graph` shows it (open, or where it
    /// stands); false when it was already and may still be (the way was not cleared).
    bool remember(const std::string& subject, const std::string& obstacle, const SceneGraph& graph);
    /// A step about `subject` ran: nothing blocks it any more.
    void cleared(const std::string& subject) { m_blocked.erase(subject); }
    /// The plan took `obstacle` (a GRASP of it succeeded): it is out of the way it was in.
    void taken(const std::string& obstacle);
    bool empty() const { return m_blocked.empty(); }
    /// What a protective stop showed in the way of `subject`, or empty: a robot gives it
    /// room to spare the next time (PrimitiveRequest::keepClearOf).
    std::string blockerOf(const std::string& subject) const {
        const auto it = m_blocked.find(subject);
        return it == m_blocked.end() ? std::string() : it->second.obstacle;
    }

    /// Sets the "blocked_by" attribute of each blocked node of `graph` whose obstacle may still
    /// be in the way: the node within 3 cm of where it was, and the obstacle a part that was
    /// open (in the way whenever it is open: the planner closes it first, or takes what it
    /// blocked out while it is shut) or anything else the plan has not taken since, within
    /// 8 cm of where it stood (the arm pushes what it meets a few centimetres on).
    void annotate(SceneGraph& graph) const;

private:
    struct InTheWay {
        std::string obstacle;
        std::optional<PartState> state;     ///< as it was when the arm met it
        std::optional<Position3> position;  ///< where it stood then
        std::optional<Position3> subjectAt; ///< where what it blocked was then
    };
    bool stillInTheWay(const std::string& subject, const InTheWay& w,
                       const SceneGraph& graph) const;

    std::map<std::string, InTheWay> m_blocked; ///< by subject
};

} // namespace evlm
