#pragma once

// The camera and the detector the perception module reads: a RealSense D435 with
// GroundedSAM2, or the simulated RGB-D camera with its simulated detector.

#include "engine/scenegraph.h"

#include <opencv2/core/mat.hpp>

#include <Eigen/Geometry>
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace evlm {

/// Pinhole intrinsics of the colour image; depth is registered to it.
struct CameraIntrinsics {
    int width = 640;
    int height = 480;
    double fx = 612.0;
    double fy = 611.0;
    double cx = 314.0;
    double cy = 238.0;
};

/// How the scene is lit, as the camera's photometric calibration gives it: a matte surface of
/// albedo a (0..1 per channel) whose normal is n, in the camera's optical frame, reads
/// a * (ambient + diffuse * max(0, n . towardLight)) of full scale in each channel. Perception
/// divides the shading out to tell a white box's shaded side from a gray one.
struct Lighting {
    Eigen::Vector3d towardLight = -Eigen::Vector3d::UnitZ(); ///< unit, optical frame
    Eigen::Vector3d ambient = Eigen::Vector3d::Zero();       ///< RGB
    Eigen::Vector3d diffuse = Eigen::Vector3d::Ones();       ///< RGB
};

struct Frame {
    cv::Mat rgb;   ///< CV_8UC3, RGB order, rows top to bottom
    cv::Mat depth; ///< CV_32FC1, metres along the optical axis, 0 where unknown
    CameraIntrinsics intrinsics;
    /// The camera's pose in the robot's base frame; the optical frame looks along +z with +x to
    /// the right of the image and +y down it (the OpenCV convention).
    Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
    std::int64_t sequence = 0;
    /// CV_8UC1, 255 where the image shows the robot itself (its arm and gripper, known from its
    /// pose and model); empty when unknown. Perception leaves these pixels out of every object.
    cv::Mat robotMask;
    /// The scene's lighting, when the camera knows it (the simulator's; a calibrated lab's);
    /// without it colours are named from the pixels as they are.
    std::optional<Lighting> lighting;
};

class Camera {
public:
    virtual ~Camera() = default;
    virtual std::string description() const = 0;
    /// Takes a frame of the scene as it is now.
    virtual Frame capture() = 0;
};

/// One object the detector found: the stand-in for a GroundedSAM2 instance.
struct Detection {
    std::string label; ///< lower-case phrase: "banana", "drawer"
    double score = 1.0;
    ImageBox box;
    cv::Mat mask; ///< CV_8UC1, 255 inside the instance, same size as the frame
};

/// What a detector tells the operator about its last call (a network detector's server, the
/// prompt it sent, what came back), for the status line under the camera.
struct DetectorDiagnostics {
    std::string description; ///< "GroundedSAM2 server at http://gpu-box:8000/detect"
    bool asked = false;      ///< false before the first call
    std::string server;
    std::string prompt;
    std::string answer; ///< the raw answer, cut
    std::size_t instances = 0;
    double seconds = 0.0;
    std::vector<std::string> notes; ///< what the checks of its answer dropped or mended
};

class Detector {
public:
    virtual ~Detector() = default;
    virtual std::string description() const { return "simulated detector"; }
    /// Finds the objects in a frame. Throws std::runtime_error naming the problem when it
    /// cannot (a server that fails, an answer that cannot be used): the loop then ends the run
    /// before anything moves.
    virtual std::vector<Detection> detect(const Frame& frame) = 0;
    /// The run's goal, before its first frame: a network detector asks for what it names.
    virtual void setGoal(const std::string& goal) { (void)goal; }
    /// Set from any thread (the operator's stop): a request in flight then ends within 100 ms.
    virtual void setCancelFlag(const std::atomic<bool>* cancel) { (void)cancel; }
    /// The last call as the operator may look into it; none for a detector with nothing to
    /// tell (the simulator's). Any thread.
    virtual std::optional<DetectorDiagnostics> diagnostics() const { return std::nullopt; }
};

} // namespace evlm
