#pragma once

// Offscreen rendering of the simulated world with OpenSceneGraph on a Mesa EGL context of the
// surfaceless platform: no display server needed, so it runs in CI and inside tests. One pass
// gives the lit colour image and the depth buffer; a second, flat-coloured pass gives an exact
// instance-id image (lighting, blending, dithering and multisampling forced off).

#include "engine/camera.h"
#include "engine/robot.h"
#include "robot/sim/world.h"

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace evlm::robot {
struct ArmModel;
}

namespace evlm::sim {

/// Where the simulated D435 sits and what it looks at: the default looks over the robot's
/// shoulder at the table, as in the paper's setup.
struct CameraSetup {
    CameraIntrinsics intrinsics;
    Eigen::Vector3d eye{-0.15, 0.0, 0.9};
    Eigen::Vector3d target{0.62, 0.0, 0.05};

    /// The optical frame in the base frame (OpenCV convention: +z forward, +x right, +y down).
    Eigen::Isometry3d cameraToBase() const;
};

/// The instance id of the arm's own pixels (the robot and its gripper, drawn from its pose):
/// no object of the world, and never part of a detection.
constexpr std::uint16_t kArmInstance = 0xffff;

/// A shape the camera sees that is no object of the world (the calibration board on the
/// gripper, the arm itself): drawn in colour and depth, with instance id 0, or kArmInstance
/// for the arm's parts.
struct ExtraBox {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    Eigen::Vector3d size = Eigen::Vector3d::Ones();
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector3f rgb{1.0f, 1.0f, 1.0f};
    Shape shape = Shape::Box;
    bool arm = false;
};

/// The arm's shapes at `state` (armParts of scenenode.h) for the camera to draw as the arm.
std::vector<ExtraBox> armShapes(const robot::ArmModel& arm, const ArmState& state);

/// The light the renderer draws with: one directional light fixed to the camera (above it,
/// behind it, to its left) and an ambient term, as Frame::lighting describes it.
Lighting rendererLighting();

struct RenderedImages {
    cv::Mat rgb; ///< CV_8UC3, RGB
    /// CV_16UC1: 0 background, k > 0 the object World::objects()[k - 1], kArmInstance the arm
    cv::Mat ids;
    cv::Mat depth; ///< CV_32FC1: metres along the optical axis, 0 where nothing was drawn
};

/// No GL context could be made (no Mesa EGL driver). The message says what to install.
class RenderError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class SceneRenderer {
public:
    SceneRenderer(int width = 640, int height = 480);
    ~SceneRenderer();
    SceneRenderer(const SceneRenderer&) = delete;
    SceneRenderer& operator=(const SceneRenderer&) = delete;

    /// Renders the world as the camera sees it. Safe from any one thread at a time: the
    /// context is made current for the call and released after.
    RenderedImages render(const World& world, const CameraSetup& camera,
                          const std::vector<ExtraBox>& extras = {});

    /// "Mesa llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5"
    std::string glDescription() const;

    /// How much nicer than its creator the renderer's threads run (see the constructor).
    static constexpr int kRenderNiceness = 10;

private:
    void makeContext();
    struct Private;
    std::unique_ptr<Private> d;
};

} // namespace evlm::sim
