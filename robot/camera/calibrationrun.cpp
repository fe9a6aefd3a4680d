#include "robot/camera/calibrationrun.h"

#include <cmath>
#include <sstream>

namespace evlm::camera {

CalibrationSession::CalibrationSession(Board board)
    : m_board(board) {}

std::string CalibrationSession::addView(const Frame& frame, std::optional<Eigen::Isometry3d> tool) {
    if (frame.rgb.empty())
        return "the camera gave no image";
    if (!m_views.empty() && frame.rgb.size() != m_image)
        return "the image size changed since the first view";
    std::vector<cv::Point2f> corners = findBoard(frame.rgb, m_board);
    if (corners.empty()) {
        return "the board (" + std::to_string(m_board.cols) + "x" + std::to_string(m_board.rows) +
               " inner corners) is not in view, or not all of it";
    }
    if (!m_views.empty()) {
        double moved = 0;
        const auto& last = m_views.back().corners;
        for (std::size_t i = 0; i < corners.size(); ++i)
            moved = std::max(moved, static_cast<double>(cv::norm(corners[i] - last[i])));
        if (moved < 2.0)
            return "the board has not moved since the last view; move it to a new pose";
    }
    m_image = frame.rgb.size();
    m_views.push_back({std::move(corners), tool, frame.sequence});
    return {};
}

void CalibrationSession::removeView(std::size_t index) {
    if (index < m_views.size())
        m_views.erase(m_views.begin() + static_cast<std::ptrdiff_t>(index));
}

IntrinsicsResult CalibrationSession::solveIntrinsics(bool withDistortion) const {
    std::vector<std::vector<cv::Point2f>> views;
    for (const auto& v : m_views)
        views.push_back(v.corners);
    return calibrateIntrinsics(views, m_board, m_image, withDistortion);
}

HandEyeResult CalibrationSession::solveHandEye(const CameraIntrinsics& k,
                                               const std::vector<double>& distortion) const {
    std::vector<Eigen::Isometry3d> tools, boards;
    for (const auto& v : m_views) {
        if (!v.tool)
            continue;
        const auto b = boardInCamera(v.corners, m_board, k, distortion);
        if (!b)
            continue;
        tools.push_back(*v.tool);
        boards.push_back(*b);
    }
    return calibrateHandEye(tools, boards);
}

CalibrationSession::Solved CalibrationSession::solveInto(Calibration& into, bool withDistortion,
                                                         bool handEye) const {
    Solved solved{solveIntrinsics(withDistortion), std::nullopt};
    const IntrinsicsResult& k = solved.intrinsics;
    std::ostringstream how;
    how << "chessboard " << m_board.cols << "x" << m_board.rows << " inner corners, "
        << m_board.square * 1000 << " mm squares, " << m_views.size() << " views, "
        << (withDistortion ? "with" : "without") << " distortion";
    into.colour = k.intrinsics;
    into.colourDistortion = k.distortion;
    into.colourRmsPixels = k.rmsPixels;
    into.colourMeasured = {nowIso(), how.str()};
    if (handEye) {
        solved.handEye = solveHandEye(k.intrinsics, k.distortion);
        const HandEyeResult& he = *solved.handEye;
        std::size_t poses = 0;
        for (const auto& v : m_views)
            poses += v.tool ? 1 : 0;
        into.cameraToBase = he.cameraToBase;
        into.handEyeRotationDeg = he.rotationDeg;
        into.handEyeTranslationMm = he.translationMm;
        into.handEyeMeasured = {nowIso(), "cv::calibrateHandEye (" + he.method +
                                              "), eye-to-hand, board on the tool, " +
                                              std::to_string(poses) + " poses"};
    }
    return solved;
}

std::size_t runPoses(Robot& robot, Camera& camera, CalibrationSession& session,
                     const std::vector<Eigen::Isometry3d>& poses, const std::atomic<bool>& stop,
                     const std::function<void(const PoseRunProgress&)>& progress) {
    std::size_t added = 0;
    for (std::size_t i = 0; i < poses.size(); ++i) {
        if (stop.load())
            break;
        PoseRunProgress p{i + 1, poses.size(), {}};
        const std::string head =
            "pose " + std::to_string(i + 1) + " of " + std::to_string(poses.size()) + ": ";
        const PrimitiveResult moved = robot.moveTool(poses[i]);
        if (moved.outcome == PrimitiveOutcome::Stopped)
            break;
        if (moved.outcome != PrimitiveOutcome::Succeeded) {
            p.message = head + "skipped, " + moved.message;
        } else {
            const Frame frame = camera.capture();
            const std::string why = session.addView(frame, robot.toolPose());
            if (why.empty()) {
                ++added;
                p.message = head + "board found (" +
                            std::to_string(session.views().back().corners.size()) + " corners)";
            } else {
                p.message = head + why;
            }
        }
        if (progress)
            progress(p);
    }
    return added;
}

} // namespace evlm::camera
