#pragma once

// Camera frames as files, the one format `explorevlm-cli render`, session recordings and the
// folder camera share: RGB as PNG, depth as a 16-bit PNG in millimetres (0 unknown), and
// camera.json with the colour intrinsics and the camera's pose in the robot's base frame:
//
//   {"format": "explorevlm-camera", "version": 1,
//    "intrinsics": {"width": 640, "height": 480, "fx": 612, "fy": 611, "cx": 314, "cy": 238},
//    "camera_to_base": [[r00, r01, r02, tx], [r10, r11, r12, ty], [r20, r21, r22, tz],
//                       [0, 0, 0, 1]],
//    "depth_scale_m": 0.001,
//    "lighting": {"toward_light": [x, y, z], "ambient": [r, g, b], "diffuse": [r, g, b]}}
//
// The lighting (Frame::lighting: the direction toward the light in the optical frame, the
// ambient and diffuse shares of full scale per channel) is optional.

#include "engine/camera.h"

#include <nlohmann/json_fwd.hpp>

#include <string>

namespace evlm {

nlohmann::json cameraJson(const Frame& frame);

/// The intrinsics and the pose of camera.json; throws JsonError naming the file and the field.
struct CameraFile {
    CameraIntrinsics intrinsics;
    Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
    double depthScale = 0.001; ///< metres per unit of the depth PNG
    std::optional<Lighting> lighting;
};
CameraFile readCameraFile(const std::string& path);
/// The same from JSON already read; `where` names it in errors.
CameraFile cameraFileFromJson(const nlohmann::json& j, const std::string& where);

/// Writes a depth image (metres, CV_32FC1) as a 16-bit PNG in millimetres; false on failure.
bool writeDepthPng(const std::string& path, const cv::Mat& depthMetres);
/// Reads a 16-bit depth PNG into metres; throws std::runtime_error naming the file when it is
/// not one.
cv::Mat readDepthPng(const std::string& path, double scale = 0.001);

} // namespace evlm
