#pragma once

// One rig's calibration, as a versioned JSON file: the colour camera's intrinsics and
// distortion, the depth camera's intrinsics, depth → colour extrinsics, and camera → base
// (hand-eye, eye-to-hand: the camera fixed, a board on the gripper), each with when and how it
// was measured and its residuals. And the measurements: intrinsics from chessboard views
// (OpenCV calib3d), hand-eye from board views at known tool poses (cv::calibrateHandEye), with
// the residual of every pose and the outliers named.

#include "engine/camera.h"

#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <vector>

namespace evlm::camera {

struct Measurement {
    std::string when; ///< ISO 8601, UTC: "2026-12-15T10:04:00Z"
    std::string how;  ///< "chessboard 7x5, 25 mm, 14 views"
    bool known() const { return !when.empty(); }
};

struct Calibration {
    static constexpr int kVersion = 1;
    std::string rig; ///< the rig's name, free text

    CameraIntrinsics colour;
    std::vector<double> colourDistortion; ///< k1 k2 p1 p2 k3 (OpenCV's order); empty: none
    double colourRmsPixels = 0.0;
    Measurement colourMeasured;

    std::optional<CameraIntrinsics> depth; ///< none: depth is registered to colour already
    Measurement depthMeasured;

    Eigen::Isometry3d depthToColour = Eigen::Isometry3d::Identity();
    Measurement extrinsicMeasured;

    Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
    Measurement handEyeMeasured;
    std::vector<double> handEyeRotationDeg;   ///< per pose
    std::vector<double> handEyeTranslationMm; ///< per pose
};

nlohmann::json toJson(const Calibration& c);
/// Throws JsonError naming the field ("camera_to_base.matrix[1][2]").
Calibration calibrationFromJson(const nlohmann::json& j);
/// Throws JsonError naming the file and the field.
Calibration readCalibration(const std::string& path);
/// Writes through a temporary file, so a crash leaves the old file whole; false on failure.
bool writeCalibration(const std::string& path, const Calibration& c);

/// The typical D435 colour intrinsics at 640x480 (the reference sheet), for a rig without a
/// calibration file; depth registered to colour is not assumed.
Calibration typicalD435();

/// What an operator should know before trusting the calibration: parts never measured and
/// parts older than `maxAgeDays` (one sentence each). Empty: nothing to say.
std::vector<std::string> calibrationWarnings(const Calibration& c, const std::string& nowIso,
                                             int maxAgeDays = 90);
/// Now, as the file writes it.
std::string nowIso();

// ------------------------------------------------------------------------------------------
// Measuring

struct Board {
    int cols = 9;          ///< inner corners across (one count even, one odd: no 180° ambiguity)
    int rows = 6;          ///< inner corners down (the classic 10 x 7 squares, A4)
    double square = 0.025; ///< metres
    /// The corners in the board's frame (z = 0), row by row.
    std::vector<cv::Point3f> corners() const;
};

/// The board's inner corners in an RGB image, refined to sub-pixel; empty when not found.
std::vector<cv::Point2f> findBoard(const cv::Mat& rgb, const Board& board);

struct IntrinsicsResult {
    CameraIntrinsics intrinsics;
    std::vector<double> distortion;
    double rmsPixels = 0.0;
    std::vector<double> perViewPixels; ///< the reprojection error of each view
};

/// Needs at least 3 views of the board (better 10 or more, tilted); throws
/// std::invalid_argument saying how many more and why.
IntrinsicsResult calibrateIntrinsics(const std::vector<std::vector<cv::Point2f>>& views,
                                     const Board& board, cv::Size image, bool withDistortion);

/// The board's pose in the camera (solvePnP with the intrinsics); nullopt when it fails.
std::optional<Eigen::Isometry3d> boardInCamera(const std::vector<cv::Point2f>& corners,
                                               const Board& board, const CameraIntrinsics& k,
                                               const std::vector<double>& distortion);

struct HandEyeResult {
    Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d boardToTool = Eigen::Isometry3d::Identity();
    std::vector<double> rotationDeg;   ///< per pose: how far its board pose is from the mean
    std::vector<double> translationMm; ///< per pose
    std::vector<std::size_t> outliers; ///< poses far off the others (named to the operator)
    std::string method = "Park";
};

/// Eye-to-hand: the camera fixed, the board on the tool. `toolInBase[i]` and `boardInCamera[i]`
/// at the same moment; at least 3 poses with rotations about different axes. Throws
/// std::invalid_argument naming what is missing.
HandEyeResult calibrateHandEye(const std::vector<Eigen::Isometry3d>& toolInBase,
                               const std::vector<Eigen::Isometry3d>& boardInCamera);

/// Tool poses for a hand-eye session: the board (facing along the tool's z axis) held in front
/// of the camera at about `distance`, tilted up to `tiltDeg` about different axes, `count`
/// of them. The caller keeps those the arm reaches.
/// Where the proposed poses gather: 0.75 m along the camera's optical axis.
Eigen::Vector3d boardLookAt(const Eigen::Isometry3d& cameraToBase);

std::vector<Eigen::Isometry3d> proposeBoardPoses(const Eigen::Isometry3d& cameraToBase,
                                                 const Eigen::Vector3d& lookAt, int count,
                                                 double tiltDeg = 30.0);

} // namespace evlm::camera
