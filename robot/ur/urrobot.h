#pragma once

// The UR5 (CB3 or e-Series) with its Robotiq 2F-85 as a Robot: the four primitives built on
// the driver (urdriver.h), which speaks the controller's own protocols. Implements Robot: the
// loop cannot tell it from the simulated arm. Here is the task's geometry: the poses of each
// primitive from the scene graph, the doors it opened (their hinge and arc), what it holds.
//
// Safety, in this order, before anything is sent: the robot must be running in normal (or
// reduced) safety mode with a live RTDE stream (the driver's gate); every pose of a primitive
// must lie in the workspace box, above the table plane and within reach of the UR5's inverse
// kinematics. A protective stop, an e-stop, a lost stream or a runtime exception ends the
// primitive as a Fault naming the cause, and nothing is re-sent automatically after one. stop()
// from any thread sends stopj at once and the dashboard's stop right after.

#include "engine/robot.h"
#include "robot/ur/urdriver.h"
#include "robot/ur/urrobotoptions.h"

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace evlm {
class KnowledgeBase;
}

namespace evlm::ur {

class UrRobot : public Robot {
public:
    explicit UrRobot(UrRobotOptions options);
    ~UrRobot() override;

    /// The controller's protocols: connecting, the robot panel's state and actions.
    UrDriver& driver() { return m_driver; }
    const UrDriver& driver() const { return m_driver; }

    std::string description() const override;
    PrimitiveResult execute(const PrimitiveRequest& request) override;
    void stop() override { m_driver.stop(); }
    void clearStop() override { m_driver.clearStop(); }
    bool isStopped() const override { return m_driver.isStopped(); }
    ArmState state() const override { return m_driver.armState(); }
    /// The controller's TCP pose from the RTDE stream (actual_TCP_pose); none before the first
    /// package. The console's calibration reads it at each capture of a hand-moved arm.
    std::optional<Eigen::Isometry3d> toolPose() const override { return m_driver.toolPose(); }
    void setStateObserver(StateObserver observer) override {
        m_driver.setStateObserver(std::move(observer));
    }

    /// Why the TCP may not go to `tcp` (workspace, table, reach), or nullopt.
    std::optional<std::string> poseProblem(const Eigen::Isometry3d& tcp) const;

private:
    PrimitiveResult dispatch(const PrimitiveRequest& r, const std::string& what);
    PrimitiveResult grasp(const PrimitiveRequest& r, const std::string& what);
    PrimitiveResult place(const PrimitiveRequest& r, const std::string& what);
    PrimitiveResult openOrClose(const PrimitiveRequest& r, const std::string& what, bool open);
    PrimitiveResult openOrCloseDoor(const PrimitiveRequest& r, const std::string& what, bool open);
    /// Onto a handle (`before`, then `grip`) and the fingers closed on it; the result when it
    /// did not hold it (the fingers opened and backed off again), nullopt when it does.
    std::optional<PrimitiveResult> gripHandle(const std::string& what, const std::string& kind,
                                              const Eigen::Isometry3d& before,
                                              const Eigen::Isometry3d& grip, double& seconds);
    PrimitiveResult graspFromFront(const PrimitiveRequest& r, const std::string& what);
    /// Every pose checked first; then in along `in` (a joint move to the first, straight lines
    /// after), the fingers closed, out along `out`. A close on nothing fails with `missed`.
    PrimitiveResult pick(const PrimitiveRequest& r, const std::string& what,
                         const std::string& kind, const std::vector<Eigen::Isometry3d>& in,
                         const std::vector<Eigen::Isometry3d>& out, const std::string& missed);
    /// The same with the fingers opened: what a PLACE is. Failed when the object slipped out on
    /// the way (the fingers closed on nothing before they opened).
    PrimitiveResult letGo(const std::string& what, const std::string& kind,
                          const std::vector<Eigen::Isometry3d>& in,
                          const std::vector<Eigen::Isometry3d>& out);
    PrimitiveResult placeFromFront(const PrimitiveRequest& r, const std::string& what);
    /// Where the TCP lets go of an object `heldHeight` tall ON or IN `target` (its middle at
    /// `centreZ`).
    double releaseHeight(const SceneNode& target, PlaceRelation relation, double centreZ,
                         double heldHeight) const;
    bool isA(const SceneNode& node, const char* kind) const;
    /// Where a hinged part's shut box is: remembered from its OPEN, else the node's.
    std::optional<Eigen::AlignedBox3d> shutBox(const SceneNode& node) const;
    std::optional<PrimitiveResult> checkPoses(const std::string& what,
                                              const std::vector<Eigen::Isometry3d>& poses) const;
    /// The driver's next program; the first of a primitive leaves the park pose through the
    /// ready pose.
    ProgramBuilder newProgram(const std::string& kind);
    /// A program's first motion, to `first`: to joints chosen elbow up (robot::elbowUpSolution)
    /// nearest where the program starts; a top-down pose below the transit height from straight
    /// above it.
    void reachFirst(ProgramBuilder& program, const Eigen::Isometry3d& first);
    /// After the last pose of a top-down motion: straight up to the transit height.
    void leaveUp(ProgramBuilder& program, const Eigen::Isometry3d& last) const;
    /// `pose` at the transit height, when it is a top-down pose below it that can be raised.
    std::optional<Eigen::Isometry3d> transitAbove(const Eigen::Isometry3d& pose) const;

    UrRobotOptions m_options;
    UrDriver m_driver;
    bool m_fromPark = false; ///< the next program of this primitive starts at the ready pose
    robot::JointVector m_programStart{}; ///< where the program being built starts
    double m_transitZ = 0.30;            ///< the primitive under way's transit height
    // What follows is the primitives' own, touched only by the thread that executes them.
    Eigen::Vector3d m_heldSize{0.06, 0.06, 0.1}; ///< of what the gripper holds, as perceived
    double m_heldTurn = 0.0; ///< the wrist's turn it was taken with (radians about the vertical)
    /// A door this arm opened: its hinge, which way its free edge lies, its handle shut, and
    /// the cabinet's box, so that its CLOSE and what is put inside need no new guess.
    struct Door {
        Eigen::Vector3d hinge;
        double side = 1.0; ///< +1: the free edge lies toward +y of the hinge
        Eigen::Vector3d handle;
        Eigen::AlignedBox3d shut;
    };
    std::map<std::string, Door> m_doors;
};

} // namespace evlm::ur
