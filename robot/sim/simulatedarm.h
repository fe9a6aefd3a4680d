#pragma once

// The simulated UR5 with its 2F-85: the same Robot interface as the real arm. Each primitive
// runs as a joint-space motion through inverse kinematics (so an unreachable pose fails as it
// would on the robot), changes the world when the gripper closes, opens or pulls, and fails
// for physical reasons: grasping under a towel or inside something closed, placing into a
// closed container or where there is no room, opening a drawer something stands in front of,
// grasping with a full gripper. On top, GRASP and OPEN fail with a configured probability drawn
// from a seeded generator (the paper injects 50 %), so every run is reproducible; and the lab's
// mishaps (robot/sim/failureprofile.h), drawn from a generator of their own, leave their
// physical aftermath: a dropped object lands where it falls (robot/sim/landing.h).

#include "engine/robot.h"
#include "robot/armmodel.h"
#include "robot/sim/collision.h"
#include "robot/sim/failureprofile.h"
#include "robot/sim/route.h"
#include "robot/sim/world.h"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <random>
#include <vector>

namespace evlm::sim {

struct SimulatedArmOptions {
    double timeScale = 0.0;        ///< 0 instant, 1 real time, 0.5 twice as fast
    double graspFailureRate = 0.0; ///< probability that a physically possible GRASP fails
    double openFailureRate = 0.0;  ///< probability that a physically possible OPEN fails
    Mishaps mishaps;               ///< the lab's failures beyond the paper's
    std::uint64_t seed = 1;
    double jointSpeed = 1.0; ///< rad/s of the fastest joint along a segment
    /// Plan each motion through inverse kinematics and apply its effect at once, without
    /// sampling a trajectory: what a check of a scene needs (the BDDL importer's), a hundred
    /// times cheaper than playing the motion.
    bool dryRun = false;
    /// Check every motion of a primitive against the world with the twin's collision model
    /// (robot/sim/collision.h): a contact is a protective stop, as on the UR5. Off only inside
    /// the digital twin, which checks its own world afterwards.
    bool collisions = true;
};

struct TrajectoryPoint {
    double time = 0.0; ///< seconds from the start of the primitive, before time scaling
    robot::JointVector joints{};
    double gripper = 0.0; ///< 0 open .. 1 closed
};

class SimulatedArm : public Robot {
public:
    SimulatedArm(World& world, robot::ArmModel model, SimulatedArmOptions options = {});

    std::string description() const override { return "simulated UR5 with Robotiq 2F-85"; }
    PrimitiveResult execute(const PrimitiveRequest& request) override;
    PrimitiveResult execute(const Action& action) {
        return execute(PrimitiveRequest{.action = action});
    }

    void stop() override;
    void clearStop() override;
    bool isStopped() const override { return m_stop.load(); }
    ArmState state() const override;
    PrimitiveResult moveTool(const Eigen::Isometry3d& tcpInBase) override;
    std::optional<Eigen::Isometry3d> toolPose() const override;
    void setStateObserver(StateObserver observer) override;

    void setOptions(const SimulatedArmOptions& options);
    const SimulatedArmOptions& options() const { return m_options; }

    /// The motion of the last primitive, for a 3D view to replay or a test to inspect.
    const std::vector<TrajectoryPoint>& lastTrajectory() const { return m_trajectory; }

    /// The TCP pose a GRASP of `id` would use (top-down, or from the front for objects under
    /// a roof such as a cabinet's), and whether the arm can reach it and its approach.
    Eigen::Isometry3d graspPose(std::string_view id) const;
    bool canReach(const Eigen::Isometry3d& tcp) const;

    /// Where the arm parks between primitives: beside its base, out of the camera's view.
    static robot::JointVector homeJoints();
    /// Where every primitive starts and ends its motion: above the near edge of the table.
    static robot::JointVector readyJoints();

private:
    struct Motion {
        std::vector<Eigen::Isometry3d> waypoints; ///< TCP poses after the current one
        std::vector<double> gripper;              ///< gripper at each waypoint
        std::size_t commitAt = 0; ///< the world changes once this waypoint is reached
        bool returnHome = true;   ///< back to the home pose at the end
        /// Come in and leave at a safe height: straight down onto the first waypoint from
        /// above, straight up from the last, when they are approached top-down (a joint-space swing
        /// low across the table would sweep through what stands on it).
        bool transit = true;
        /// Per waypoint (empty: none): a point passed through on the way, the arm not pausing
        /// there (a straight descent from the transit height as a line of them).
        std::vector<bool> via = {};
    };
    /// `motion` with its transit waypoints, where the arm reaches them.
    Motion withTransit(const Motion& motion) const;
    /// A motion's joint configurations, from where the arm is (through the ready pose when it
    /// is parked) and back home when it returns: nullopt, with `error`, when a waypoint is out
    /// of reach.
    using Plan = Route; ///< via per configuration, as Motion::via
    /// `roomToSpare`, if given, says whether the plan is clear with the planning margin.
    std::optional<Plan> plan(const Motion& motion, std::string& error,
                             bool* roomToSpare = nullptr) const;
    /// The first choice of plan (robot/ur5kinematics.h: elbowUpSolution), or with `first` as
    /// the first waypoint's configuration.
    std::optional<Plan> solve(const Motion& motion, const robot::JointVector* first,
                              std::string& error) const;
    bool parked() const;
    /// What the step's motions are planned around (robot/sim/route.h): the request's scene
    /// graph, else the arm's own world; none for a dry run.
    std::optional<PlanningScene> planningScene(const PrimitiveRequest& request,
                                               const Action& resolved) const;
    /// Whether the way to the motion's commit waypoint touches nothing the step may not, in
    /// its planning scene (true without one: a dry run).
    bool motionClear(const Motion& motion) const;

    std::string resolve(const ObjectRef& ref, const std::optional<SceneNode>& node,
                        std::string& error) const;
    PrimitiveResult grasp(const std::string& id);
    PrimitiveResult place(const std::string& id, PlaceRelation relation, const std::string& target,
                          const std::optional<Position3>& aim);
    /// Why a PLACE of `id` on or in `target` cannot be made as things stand; nullopt when it
    /// may be tried.
    std::optional<PrimitiveResult> placeRefusal(const std::string& id, PlaceRelation relation,
                                                const std::string& target);
    /// Where a PLACE lets `id` go: the spot (an offset from the middle of `target`'s top or
    /// inside) and the TCP pose there; nullopt when there is no room.
    struct PlaceSpot {
        Eigen::Vector2d spot;
        Eigen::Isometry3d pose;
    };
    std::optional<PlaceSpot> choosePlaceSpot(const std::string& id, PlaceRelation relation,
                                             const std::string& target,
                                             const std::optional<Position3>& aim);
    /// Down to the pose from above it, let go, and back up.
    static Motion placeMotion(const Eigen::Isometry3d& pose);
    /// The world as a scene graph with true positions and sizes: what a replayed PLACE at a
    /// spot is aimed by.
    static SceneGraph worldGraph(const World& world);
    PrimitiveResult openOrClose(const std::string& id, bool open);
    bool draw(double probability);
    /// Whether the step's effect holds in the world now (the placed object on its target).
    bool effectHolds(const Action& a, const std::string& object, const std::string& target) const;
    /// A draw of one of the lab's mishaps (never for a rate of 0: the paper's profile draws none).
    bool mishap(double probability);
    /// The held object slips out on the way to its target and lands where it falls.
    PrimitiveResult dropOnTheWay(const std::string& id, const std::string& target,
                                 const Eigen::Isometry3d& approach);
    /// Lets go of `id` off the chosen spot by the profile's offset in a random direction
    /// (robot/sim/landing.h, letGoOff).
    std::string letGoOffSpot(const std::string& id, Placement::Kind kind, const std::string& target,
                             const Eigen::Vector2d& spot);

    /// Plans and plays a motion; calls `commit` when the commit waypoint is reached. Returns
    /// Stopped if a stop arrives first (the world then stays as it was), Failed if a waypoint
    /// is out of reach (nothing moves), else Succeeded.
    PrimitiveResult run(const Motion& motion, const std::function<void()>& commit);
    /// A contact: the arm stops where it touched (what it hit, if it stands free, is pushed
    /// aside and lands where it falls), then backs off along the way it came. What the robot
    /// reports: a protective stop at the pose where it stopped.
    PrimitiveResult protectiveStop(const Contact& contact, const robot::JointVector& from,
                                   const robot::JointVector& at, double t);
    /// Sleeps until `t` seconds (scaled) after `started`, in slices a stop cuts short.
    void pace(std::chrono::steady_clock::time_point started, double t) const;
    /// The tool pointing down at `point`, turned `turn` radians about the vertical.
    Eigen::Isometry3d topDown(const Eigen::Vector3d& point, double turn = 0.0) const;
    /// How far the wrist turns for the fingers to close across `o`: across a lying object's
    /// length, within a quarter turn either way.
    static double wristTurn(const Object& o);
    /// How far out a drawer being opened comes: all the way (1), or, shut before, where the
    /// lab's drawer_sticks mishap stops it.
    double stuckFraction(const Object& drawer);
    /// The lab's knock-over mishap as the fingers close on `id` (Mishaps::knockOver): what
    /// happened in words, empty when nothing fell.
    std::string knockOverANeighbour(const std::string& id);
    /// A spot for the held `id` laid on its side where it does not fit as held; the object is
    /// turned in the hand when one is found, left as it was otherwise.
    std::optional<Eigen::Vector2d> laidDownSpot(const std::string& id, Placement::Kind kind,
                                                const std::string& target,
                                                const Eigen::Vector2d& prefer, bool avoidLanes);
    /// The tool pointing forward (+x) at `point`, its fingers tilted `pitch` radians down.
    Eigen::Isometry3d fromFront(const Eigen::Vector3d& point, double pitch = 0.0) const;
    /// A grasp from the front whose level way meets something in the planning scene, tilted
    /// down until the way is clear (`level` itself when none is, or when it comes from above).
    Eigen::Isometry3d pitchedIfNeeded(std::string_view id, const Eigen::Isometry3d& level) const;
    bool underRoof(std::string_view id) const;
    void publish(const robot::JointVector& q, double gripper);
    void publish(const robot::JointVector& q, double gripper, const Eigen::Isometry3d& tcp);

    World& m_world;
    robot::ArmModel m_model;
    SimulatedArmOptions m_options;
    std::mt19937_64 m_rng;
    std::mt19937_64 m_mishapRng;
    Eigen::Vector2d m_graspedAt{0, 0}; ///< where the held object was picked up (x, y)
    std::atomic<bool> m_stop{false};   // read by the motion loop, set from any thread
    mutable std::mutex m_stateMutex;   // guards m_state and m_observer
    ArmState m_state;
    StateObserver m_observer;
    std::vector<TrajectoryPoint> m_trajectory;
    std::optional<Clearance> m_clearance;    ///< what the step under way may touch
    std::optional<PlanningScene> m_planning; ///< what its motions are planned around
    double m_transitHeight = 0.30; ///< the step under way's (PrimitiveRequest::tallestTop)
};

} // namespace evlm::sim
