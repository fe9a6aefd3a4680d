#pragma once

// The chessboard a lab screws onto the gripper for hand-eye calibration, in the simulator:
// its squares as boxes for the simulated camera, following the simulated tool.

#include "robot/camera/calibration.h"
#include "robot/sim/renderer.h"

#include <vector>

namespace evlm::sim {

/// Where the board sits on the tool: 3 cm in front of the TCP, against the tool's z axis, its
/// squares along the tool's x and y.
Eigen::Isometry3d boardOnTool(const camera::Board& board);

/// The board's squares (black on a white plate with a one-square margin) at `boardInBase`
/// (the frame of its first inner corner, as camera::Board::corners is written).
std::vector<ExtraBox> boardBoxes(const camera::Board& board, const Eigen::Isometry3d& boardInBase);

} // namespace evlm::sim
