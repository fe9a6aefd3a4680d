#include "robot/camera/robotmask.h"

#include "robot/sim/scenenode.h"

#include <opencv2/imgproc.hpp>

#include <vector>

namespace evlm::camera {

cv::Mat robotMask(const Frame& frame, const robot::ArmModel& model, const ArmState& state) {
    const int w = frame.rgb.empty() ? frame.depth.cols : frame.rgb.cols;
    const int h = frame.rgb.empty() ? frame.depth.rows : frame.rgb.rows;
    cv::Mat mask = cv::Mat::zeros(std::max(h, 0), std::max(w, 0), CV_8UC1);
    if (mask.empty()) {
        return mask;
    }
    const Eigen::Isometry3d baseToCamera = frame.cameraToBase.inverse();
    const CameraIntrinsics& k = frame.intrinsics;
    for (const sim::ScenePart& part : sim::armParts(model, state)) {
        std::vector<cv::Point> corners;
        bool visible = true;
        for (int c = 0; c < 8 && visible; ++c) {
            const Eigen::Vector3d local((c & 1 ? 0.5 : -0.5) * part.size.x(),
                                        (c & 2 ? 0.5 : -0.5) * part.size.y(),
                                        (c & 4 ? 0.5 : -0.5) * part.size.z());
            const Eigen::Vector3d p = baseToCamera * (part.centre + part.rotation * local);
            visible = p.z() > 0.05;
            corners.emplace_back(static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx)),
                                 static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy)));
        }
        if (!visible) {
            continue;
        }
        std::vector<cv::Point> hull;
        cv::convexHull(corners, hull);
        cv::fillConvexPoly(mask, hull, cv::Scalar(255));
    }
    return mask;
}

RobotMaskingCamera::RobotMaskingCamera(std::unique_ptr<Camera> inner, const Robot& robot,
                                       robot::ArmModel model)
    : m_inner(std::move(inner))
    , m_robot(robot)
    , m_model(std::move(model)) {}

Frame RobotMaskingCamera::capture() {
    Frame f = m_inner->capture();
    f.robotMask = robotMask(f, m_model, m_robot.state());
    return f;
}

} // namespace evlm::camera
