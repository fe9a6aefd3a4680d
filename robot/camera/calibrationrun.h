#pragma once

// A calibration session as the wizard and `explorevlm-cli calibrate` run it: views of the board
// collected one by one (the robot moved through proposed poses, or by hand with the tool pose
// read at each capture), then intrinsics and hand-eye solved from them into a Calibration.

#include "engine/robot.h"
#include "robot/camera/calibration.h"

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace evlm::camera {

struct CalibrationView {
    std::vector<cv::Point2f> corners;
    std::optional<Eigen::Isometry3d> tool; ///< the tool's pose at the capture, when known
    std::int64_t sequence = 0;
};

class CalibrationSession {
public:
    explicit CalibrationSession(Board board = {});

    /// Looks for the board in the frame; keeps the view and returns an empty string, or says
    /// why not ("the board is not in view", "the same view again").
    std::string addView(const Frame& frame, std::optional<Eigen::Isometry3d> tool);
    const std::vector<CalibrationView>& views() const { return m_views; }
    void removeView(std::size_t index);
    cv::Size imageSize() const { return m_image; }
    const Board& board() const { return m_board; }

    /// Throws std::invalid_argument when there are too few views.
    IntrinsicsResult solveIntrinsics(bool withDistortion) const;
    /// The views with a tool pose, with the intrinsics given; throws std::invalid_argument.
    HandEyeResult solveHandEye(const CameraIntrinsics& k,
                               const std::vector<double>& distortion) const;

    struct Solved {
        IntrinsicsResult intrinsics;
        std::optional<HandEyeResult> handEye;
    };
    /// Both, each solved once, written into `into` (its other parts kept) with when and how;
    /// what was solved comes back for the per-view and per-pose figures.
    Solved solveInto(Calibration& into, bool withDistortion, bool handEye) const;

private:
    Board m_board;
    cv::Size m_image;
    std::vector<CalibrationView> m_views;
};

struct PoseRunProgress {
    std::size_t index = 0;
    std::size_t total = 0;
    std::string message; ///< "pose 3 of 12: board found (48 corners)"
};

/// Moves the robot through `poses` (Robot::moveTool), captures at each and adds the view.
/// Poses the arm cannot reach are skipped and said so; a stop ends the run where it is.
/// Returns the number of views added.
std::size_t runPoses(Robot& robot, Camera& camera, CalibrationSession& session,
                     const std::vector<Eigen::Isometry3d>& poses, const std::atomic<bool>& stop,
                     const std::function<void(const PoseRunProgress&)>& progress = {});

} // namespace evlm::camera
