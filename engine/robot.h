#pragma once

// The robot the loop drives: a UR5 with a Robotiq 2F-85, or the simulated arm. The loop never
// asks which; both implement this interface. It exists so the loop, the console and the tests
// can run against either, and so a test can pass a small fake.

#include "engine/action.h"
#include "engine/scenegraph.h"

#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>

namespace evlm {

enum class PrimitiveOutcome {
    Succeeded,
    Failed,  ///< the primitive ran and did not achieve its effect, or could not start
    Stopped, ///< the operator stopped it
    Fault,   ///< the robot faulted (protective stop, lost connection): the run must end
};

std::string_view nameOf(PrimitiveOutcome outcome);

struct PrimitiveResult {
    PrimitiveResult() = default;
    PrimitiveResult(PrimitiveOutcome o, std::string m, double s = 0.0, bool injected = false)
        : outcome(o)
        , message(std::move(m))
        , seconds(s)
        , injectedFailure(injected) {}

    PrimitiveOutcome outcome = PrimitiveOutcome::Failed;
    std::string message;  ///< what the robot reports: "the gripper closed without an object"
    double seconds = 0.0; ///< how long the motion took (simulated time at the chosen scale)
    /// Set only by a simulator that failed the primitive on purpose (failure injection). For
    /// research logs; the loop must not show it to the validator, which sees only the camera.
    bool injectedFailure = false;
    /// Which kind was injected ("grasp_miss", "drop", "wrong_object": robot/sim/failureprofile.h)
    /// and its aftermath in the true state ("banana landed on table at (0.41, -0.18)"). For
    /// research logs only, like injectedFailure: a mishap the robot cannot sense (the fingers
    /// took the neighbour) still reports the primitive as it believes it went.
    std::string injectedKind;
    std::string injectedDetail;
    /// Whether the step's own effect holds in the true state all the same (the dropped cup
    /// landed on the table it was to be put on): such a mishap is rightly not caught.
    bool injectedHarmless = false;
    /// A protective stop: the robot met resistance and stopped at these joints (radians, base
    /// to wrist 3), then backed off. What a UR5 reports; what it touched is the loop's to work
    /// out from the scene graph (DigitalTwin::contactsAt).
    std::optional<std::array<double, 6>> stoppedAt;
    /// Research logs only, like injectedDetail: what the simulator's true state says was touched
    /// and what moved ("wrist touched drawer_upper").
    std::string contactDetail;
};

/// A step to execute, with where perception saw the objects it names: a real robot moves to
/// those positions; the simulator uses them to find the object it means.
struct PrimitiveRequest {
    Action action;
    std::optional<SceneNode> object; ///< the scene graph's node for action.object
    std::optional<SceneNode> target; ///< the node for a PLACE's target
    /// The node of what the scene graph has the object inside (a GRASP reaches into a
    /// cabinet's or fridge's shelf from the front, not through its top).
    std::optional<SceneNode> container;
    /// A PLACE at a spot (left of the plate, at the front of the table): where the object's
    /// centre goes, in the base frame, its z the target's top. Computed by the loop from the
    /// scene graph with aimPoint.
    std::optional<Position3> aim;
    /// How high (m, base frame) the top of the tallest thing in the scene graph stands, the
    /// held object aside: a top-down primitive comes in and leaves above it (at the arm's own
    /// transit height at least), so the swing between primitives clears a tall cabinet. Set by
    /// the loop; unset, the arm's transit height alone.
    std::optional<double> tallestTop = std::nullopt;
    /// The scene graph the step was planned on, as the loop's safety check reads it (what the
    /// camera shows, what the planner remembers, the held object): the scene a robot plans its
    /// motion around, never the simulator's true state. Unset, a robot plans on what it knows
    /// of its own (a test driving the arm directly).
    std::shared_ptr<const SceneGraph> scene = nullptr;
    /// What the arm met on an earlier try of this step (a protective stop, engine/obstacles.h):
    /// the scene graph shows it a little off where it is, so a robot plans wider of it.
    std::string keepClearOf = {};
};

struct ArmState {
    std::array<double, 6> joints{}; ///< radians, base to wrist 3
    double gripper = 0.0;           ///< 0 open .. 1 closed
    bool holding = false;           ///< the gripper closed on an object
};

class Robot {
public:
    virtual ~Robot() = default;

    /// "simulated UR5", "UR5 at 192.168.1.10"
    virtual std::string description() const = 0;

    /// Runs one primitive and blocks until it ends. Never moves while stopped.
    virtual PrimitiveResult execute(const PrimitiveRequest& request) = 0;

    /// Safe from any thread, at any moment: a running execute() returns Stopped within 100 ms
    /// and no motion starts until clearStop().
    virtual void stop() = 0;
    virtual void clearStop() = 0;
    virtual bool isStopped() const = 0;

    virtual ArmState state() const = 0;

    /// Moves the tool centre point to `tcpInBase` and stays there (calibration: the board on
    /// the gripper in view of the camera); blocks until it arrives. Never moves while stopped.
    /// A robot that cannot answers Failed with the reason (the operator then moves it by hand).
    virtual PrimitiveResult moveTool(const Eigen::Isometry3d& tcpInBase) {
        (void)tcpInBase;
        return {PrimitiveOutcome::Failed,
                description() + " is not moved to poses by the console; move it by hand "
                                "(freedrive) and capture",
                0.0, false};
    }
    /// Where the tool centre point is now, in the base frame, when the robot knows it.
    virtual std::optional<Eigen::Isometry3d> toolPose() const { return std::nullopt; }

    /// Called from the thread that runs execute(), for every state along a motion (the 3D view
    /// animates the arm with it). Keep it cheap: copy the state and return.
    using StateObserver = std::function<void(const ArmState&)>;
    virtual void setStateObserver(StateObserver observer) = 0;
};

/// A robot decorator: forwards everything to the robot it wraps; a subclass overrides
/// execute() to count, relay, log or fail primitives (the console's tap, tests).
class ForwardingRobot : public Robot {
public:
    explicit ForwardingRobot(Robot& inner)
        : m_inner(inner) {}
    std::string description() const override { return m_inner.description(); }
    PrimitiveResult execute(const PrimitiveRequest& r) override { return m_inner.execute(r); }
    void stop() override { m_inner.stop(); }
    void clearStop() override { m_inner.clearStop(); }
    bool isStopped() const override { return m_inner.isStopped(); }
    ArmState state() const override { return m_inner.state(); }
    PrimitiveResult moveTool(const Eigen::Isometry3d& tcpInBase) override {
        return m_inner.moveTool(tcpInBase);
    }
    std::optional<Eigen::Isometry3d> toolPose() const override { return m_inner.toolPose(); }
    void setStateObserver(StateObserver o) override { m_inner.setStateObserver(std::move(o)); }

protected:
    Robot& m_inner;
};

} // namespace evlm
