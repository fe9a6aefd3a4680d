#pragma once

// What the emulated controller's primary and secondary interfaces report at 10 Hz: every
// ROBOT_STATE sub-package (robot/ur/robotstate.h) filled from the controller's state, as an
// e-Series or a CB3 controller fills it.

#include "robot/ur/robotstate.h"

#include <Eigen/Geometry>

namespace evlm::ur::emulator {

struct ControllerConfig;
struct ControllerSnapshot;

/// The robot state for one message. `onConnect`: the first message a client gets, which alone
/// (and a message after the configuration changed) carries the kinematics info and the
/// configuration data that a driver waits for before it starts.
primary::RobotStateData stateReport(const ControllerSnapshot& s, const ControllerConfig& config,
                                    const Eigen::Isometry3d& tcpOffset, bool onConnect);

} // namespace evlm::ur::emulator
