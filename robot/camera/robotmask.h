#pragma once

// Where the robot itself is in a lab camera's frame: its arm and gripper, from its joint angles,
// its model and the camera's measured pose, drawn as the silhouettes of the same shapes the 3D
// view and the simulated camera draw. Perception leaves those pixels out of every object
// (Frame::robotMask), as it does in simulation, where the renderer knows them exactly.

#include "engine/camera.h"
#include "engine/robot.h"
#include "robot/armmodel.h"

#include <memory>

namespace evlm::camera {

/// The robot's pixels in `frame` (CV_8UC1, 255 on the robot): each shape's box projected through
/// the frame's intrinsics and camera pose and filled as a convex hull, so the mask errs on the
/// robot's side. Shapes behind the camera or nearer than 5 cm are left out.
cv::Mat robotMask(const Frame& frame, const robot::ArmModel& model, const ArmState& state);

/// A camera that adds the robot's mask to every frame of another, at the robot's pose when the
/// frame comes (the camera's pose must be measured: a rig without calibration has none).
class RobotMaskingCamera : public Camera {
public:
    RobotMaskingCamera(std::unique_ptr<Camera> inner, const Robot& robot, robot::ArmModel model);
    std::string description() const override { return m_inner->description(); }
    Frame capture() override;

private:
    std::unique_ptr<Camera> m_inner;
    const Robot& m_robot;
    robot::ArmModel m_model;
};

} // namespace evlm::camera
