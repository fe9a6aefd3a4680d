#pragma once

// The UR5 (CB3 or e-Series) with its Robotiq 2F-85, over the controller's own protocols: the
// dashboard (power, brakes, stop, unlock), RTDE (the state at 125 / 500 Hz, the speed slider,
// the heartbeat), the secondary interface (one URScript program per phase of a primitive, and
// the controller's messages) and the Robotiq URCap's socket. Implements Robot: the loop cannot
// tell it from the simulated arm.
//
// Safety, in this order, before anything is sent: the robot must be running in normal (or
// reduced) safety mode with a live RTDE stream; every pose of a primitive must lie in the
// workspace box, above the table plane and within reach of the UR5's inverse kinematics.
// A protective stop, an e-stop, a lost stream or a runtime exception ends the primitive as a
// Fault naming the cause, and nothing is re-sent automatically after one. stop() from any
// thread sends stopj at once and the dashboard's stop right after.

#include "engine/robot.h"
#include "robot/armmodel.h"
#include "robot/ur/dashboard.h"
#include "robot/ur/robotiq.h"
#include "robot/ur/rtdeclient.h"
#include "robot/ur/scriptgen.h"
#include "robot/ur5kinematics.h"

#include <Eigen/Geometry>
#include <atomic>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace evlm {
class KnowledgeBase;
}

namespace evlm::ur {

struct UrPorts {
    int rtde = 30004, primary = 30001, secondary = 30002, dashboard = 29999, gripper = 63352;
};

struct Workspace {
    /// Where the TCP may go, in the base frame (m).
    Eigen::AlignedBox3d box{Eigen::Vector3d(-0.95, -0.95, -0.05), Eigen::Vector3d(0.95, 0.95, 0.9)};
    double tableZ = 0.0;          ///< the table's plane in the base frame
    double tableClearance = 0.01; ///< the TCP stays this far above it
};

struct UrRobotOptions {
    std::string host = "192.168.1.10";
    UrPorts ports;
    MotionLimits limits;
    Workspace workspace;
    double speedSlider = 0.1; ///< starts low, as on the pendant
    double approachDistance = 0.10;
    double liftHeight = 0.15;
    /// Above the table plane: a top-down primitive comes in and leaves at this height, so the
    /// swing between primitives clears what stands on the table (a dresser, a drawer pulled out).
    double transitHeight = 0.30;
    /// ... or this far above the top of the tallest thing the scene graph shows, if higher
    /// (PrimitiveRequest::tallestTop): the held object hangs below the TCP.
    double aboveTallest = 0.06;
    double placeHeight = 0.04; ///< above the target's centre for ON, the clearance for IN
    double drawerTravel = 0.18;
    double pullSpeed = 0.08;
    double pullForce = 25.0;
    double pullTimeout = 8.0;
    std::chrono::milliseconds primitiveTimeout{90000};
    /// How long each program lets the heartbeat (written every RTDE heartbeat period) stay
    /// unchanged before it stops the arm, in controller time (s).
    double watchdogSeconds = 0.5;
    Eigen::Isometry3d flangeToTcp = Eigen::Isometry3d::Identity();
    robot::DhParameters dh = robot::DhParameters::ur5();
    RtdeClientOptions rtde;
    int gripperSpeed = 150;
    int gripperForce = 100;
    double doorSpeed = 0.08; ///< along a door's arc, m/s
    /// Where the arm waits between primitives, out of the camera's view (measure the lab's own:
    /// the camera must see the table past it); every primitive starts from `ready` and goes
    /// back through it to park. Empty: the arm stays where its primitive ended.
    std::optional<robot::JointVector> park = robot::parkJoints();
    robot::JointVector ready = robot::readyJoints();
    /// What the scene graph's categories are: a hinged one (a cabinet, a fridge) opens on an
    /// arc and has a roof, so what is inside is reached from the front. Null: every openable
    /// is a drawer and every container is entered from above.
    const KnowledgeBase* knowledge = nullptr;
};

/// A node's attribute "x y z" (perception writes "handle" so; a VLM may write anything): the
/// three finite numbers, or nullopt.
std::optional<Eigen::Vector3d> nodeVector(const SceneNode& node, const std::string& key);

/// One step of connecting, as the console's connect dialog lists it.
struct ConnectStep {
    std::string what; ///< "dashboard", "RTDE", ...
    bool ok = false;
    std::string detail; ///< "URSoftware 5.11.1.108318", or what failed and what to do
};

struct ConnectReport {
    std::vector<ConnectStep> steps;
    RtdeHandshake rtde;
    dashboard::PolyscopeVersion polyscope;
    bool ok() const;
    std::string text() const; ///< one line per step
};

class UrRobot : public Robot {
public:
    explicit UrRobot(UrRobotOptions options);
    ~UrRobot() override;

    /// Dashboard, RTDE, the secondary interface and the gripper, in that order; stops at the
    /// first step that fails (the report names it). Powers nothing on.
    ConnectReport connect();
    void disconnect();
    bool isConnected() const;
    /// What the last connect() found, step by step.
    ConnectReport connectReport() const;

    std::string description() const override;
    PrimitiveResult execute(const PrimitiveRequest& request) override;
    void stop() override;
    void clearStop() override;
    bool isStopped() const override { return m_stop.load(); }
    ArmState state() const override;
    /// The controller's TCP pose from the RTDE stream (actual_TCP_pose); none before the first
    /// package. The console's calibration reads it at each capture of a hand-moved arm.
    std::optional<Eigen::Isometry3d> toolPose() const override;
    void setStateObserver(StateObserver observer) override;

    // What the console's robot panel shows and allows.
    RtdeState controllerState() const;
    std::string rtdeFault() const;
    /// The controller's text, KEY and runtime-exception messages, oldest first (the last 200).
    std::vector<std::string> controllerMessages() const;
    void powerOn();
    void brakeRelease();
    /// Refused (with the reason, nothing sent) unless the operator confirmed the cause was
    /// inspected and 5 s have passed since the stop; else the controller's answer.
    std::string unlockProtectiveStop(bool causeInspected);
    void setSpeedSlider(double fraction);
    int programsSent() const { return m_programsSent.load(); }

    /// Why the TCP may not go to `tcp` (workspace, table, reach), or nullopt.
    std::optional<std::string> poseProblem(const Eigen::Isometry3d& tcp) const;

private:
    struct Outcome;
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
    bool holding() const;
    /// The gripper's object status says its fingers closed on through (an object it held
    /// slipped out); false when it cannot say.
    bool fingersClosedOnNothing();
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
    std::optional<PrimitiveResult> refuseUnlessSafe(const std::string& what) const;
    std::optional<PrimitiveResult> checkPoses(const std::string& what,
                                              const std::vector<Eigen::Isometry3d>& poses) const;
    PrimitiveResult runProgram(ProgramBuilder& program, const std::string& what, double& seconds);
    /// runProgram's work: sends the program and follows it to its end (runProgram logs it).
    PrimitiveResult sendAndAwait(ProgramBuilder& program, const std::string& what, double& seconds);
    PrimitiveResult moveGripper(int position, const std::string& what, robotiq::MoveResult& result);
    ProgramBuilder newProgram(const std::string& kind);
    /// A program's first motion, to `first`: to joints chosen elbow up (robot::elbowUpSolution)
    /// nearest where the program starts; a top-down pose below the transit height from straight
    /// above it.
    void reachFirst(ProgramBuilder& program, const Eigen::Isometry3d& first);
    /// After the last pose of a top-down motion: straight up to the transit height.
    void leaveUp(ProgramBuilder& program, const Eigen::Isometry3d& last) const;
    /// `pose` at the transit height, when it is a top-down pose below it that can be raised.
    std::optional<Eigen::Isometry3d> transitAbove(const Eigen::Isometry3d& pose) const;
    void readMessages();
    void addMessage(std::string text);
    void sendStopToController();
    PrimitiveResult stopped(const std::string& what, double seconds);

    UrRobotOptions m_options;
    dashboard::Client m_dashboard;
    RtdeClient m_rtde;
    robotiq::Client m_gripper;
    TcpSocket m_secondary;
    std::mutex m_sendMutex; // programs and stopj share the secondary socket
    std::thread m_messageReader;
    std::atomic<bool> m_quit{false};
    std::atomic<bool> m_connected{false};
    std::atomic<bool> m_stop{false};
    std::atomic<int> m_programsSent{0};
    bool m_fromPark = false; ///< the next program of this primitive starts at the ready pose
    robot::JointVector m_programStart{}; ///< where the program being built starts
    double m_transitZ = 0.30;            ///< the primitive under way's transit height
    int m_nextJob = 100;

    mutable std::mutex m_mutex; // guards what follows
    std::deque<std::string> m_messages;
    ConnectReport m_report;
    std::uint64_t m_exceptions = 0; ///< runtime exceptions seen so far
    std::string m_lastException;
    bool m_holding = false;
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
    double m_gripperClosed = 0.0;
    std::optional<double> m_protectiveStopSeenAt; ///< steady clock seconds
    StateObserver m_observer;
};

} // namespace evlm::ur
