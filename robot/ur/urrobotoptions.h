#pragma once

// What the UR driver and the primitives on it are told: where the controller is, the
// workspace, the speeds and heights of the primitives, the arm's geometry.

#include "robot/armmodel.h"
#include "robot/ur/rtdeclient.h"
#include "robot/ur/scriptgen.h"
#include "robot/ur5kinematics.h"

#include <Eigen/Geometry>
#include <chrono>
#include <optional>
#include <string>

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

} // namespace evlm::ur
