#pragma once

// The digital twin's preview of a step: before a step reaches the robot, it is played on a twin
// built from the scene graph the robot believes (never the simulator's true state, so it works
// the same on the UR5): the arm's path through inverse kinematics, what the gripper will hold
// and where the object will go, and what the arm or the held object would hit. The preview
// moves no robot. The loop asks for one for every step when its parts name a twin, shows it to
// the operator with the proposal, and counts how often it foretold what then happened.

#include "engine/robot.h"
#include "engine/scenegraph.h"

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace evlm {

/// One sample of the previewed motion.
struct TwinPose {
    double time = 0.0;              ///< seconds from the start of the primitive
    std::array<double, 6> joints{}; ///< radians, base to wrist 3
    double gripper = 0.0;           ///< 0 open .. 1 closed
    bool operator==(const TwinPose&) const = default;
};

/// Something the arm or what it holds would touch on the way.
struct TwinCollision {
    std::string part;   ///< "forearm", "gripper", "the held apple"
    std::string object; ///< the scene graph's id of what it would hit
    double time = 0.0;  ///< first contact, seconds into the motion
    bool operator==(const TwinCollision&) const = default;
};

struct TwinForecast {
    /// False when the twin could not play the step (`error` says why). Such a forecast never
    /// counts as agreeing with what happened.
    bool ran = false;
    std::string error;
    bool succeeds = false; ///< the primitive would achieve its effect on the twin
    /// False when a pose of the motion is out of the arm's reach or beyond its joint limits.
    bool reachable = true;
    std::string message; ///< the twin arm's own account: "holding apple", "the pose at ..."
    std::vector<TwinCollision> collisions;
    std::string holdsAfter;            ///< what the gripper would hold afterwards
    std::optional<Position3> placedAt; ///< a PLACE: where the object's centre would end up
    std::vector<TwinPose> path;        ///< the motion, for a view to replay and scrub
    /// Ran, succeeds and hits nothing.
    bool clear() const { return ran && succeeds && collisions.empty(); }
    /// One sentence per problem, for the approval panel: empty when clear().
    std::vector<std::string> problems() const;
    bool operator==(const TwinForecast&) const = default;
};

/// How often the twin foretold what happened, over a run.
struct TwinTally {
    int previewed = 0;   ///< steps that ran with a forecast
    int matched = 0;     ///< the twin's succeeds equalled what happened
    int missed = 0;      ///< the twin said it would work, and it did not
    int falseAlarms = 0; ///< the twin said it would not work, and it did
    int errors = 0;      ///< the twin could not play the step
    int unreachable = 0; ///< forecasts naming an unreachable pose
    int collisions = 0;  ///< forecasts naming a collision
    bool operator==(const TwinTally&) const = default;
};

class DigitalTwin {
public:
    virtual ~DigitalTwin() = default;
    /// Plays `request` on a twin of `graph` whose gripper holds `holding` (an id, or empty).
    /// Moves no robot. May throw; the loop turns that into a forecast that did not run.
    virtual TwinForecast preview(const SceneGraph& graph, const PrimitiveRequest& request,
                                 const std::string& holding) = 0;
    /// What an arm at `joints` touches, or nearly, on a twin of `graph` whose gripper holds
    /// `holding`, what `request` is about excepted: after a protective stop at `joints` (the
    /// robot knows where it stopped, not what it met), what stood in the way. Nearest first;
    /// empty when the twin sees nothing there. Moves no robot. May throw.
    virtual std::vector<TwinCollision> contactsAt(const SceneGraph& graph,
                                                  const PrimitiveRequest& request,
                                                  const std::string& holding,
                                                  const std::array<double, 6>& joints) {
        (void)graph, (void)request, (void)holding, (void)joints;
        return {};
    }
};

/// "happened" is what the step did: the primitive succeeded and, with a validator, the
/// validator said yes. Adds the forecast to the tally; returns whether it matched.
bool tallyTwin(TwinTally& tally, const TwinForecast& forecast, bool happened);

// JSON: a forecast without its path (a run's record keeps the verdict, not the samples).
void to_json(nlohmann::json& j, const TwinCollision& collision);
void to_json(nlohmann::json& j, const TwinForecast& forecast);
void to_json(nlohmann::json& j, const TwinTally& tally);

} // namespace evlm
