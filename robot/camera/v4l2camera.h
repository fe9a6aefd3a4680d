#pragma once

// The lab's camera through V4L2 (camera/v4l2.h): a RealSense D435 as two nodes, colour (YUYV
// or MJPG) and depth (Z16), frames paired by their buffer timestamps and depth registered to
// colour in software with the rig's calibration; or any UVC webcam for a colour-only rig
// (depth then 0, and perception says what it cannot do without it).

#include "robot/camera/calibration.h"
#include "robot/camera/v4l2.h"

#include <memory>
#include <string>

namespace evlm::camera {

struct V4l2CameraOptions {
    std::string colourDevice; ///< "/dev/video4"
    std::string depthDevice;  ///< "/dev/video2"; empty: colour only
    Calibration calibration;  ///< intrinsics, depth → colour, camera → base
    cv::Size colourSize{640, 480};
    cv::Size depthSize{640, 480};
    int fps = 30;
    /// The largest gap between a colour and a depth frame that still pairs them.
    std::chrono::microseconds pairing{20000};
};

/// The devices a D435 shows, found in the machine's list: colour and depth nodes of the first
/// D435, else the first webcam as colour only. Throws V4l2Error when there is none.
V4l2CameraOptions findD435(const std::vector<VideoDevice>& devices);

class V4l2Camera : public Camera {
public:
    /// Opens and starts the streams; throws V4l2Error naming the device and the fix.
    explicit V4l2Camera(V4l2CameraOptions options);
    ~V4l2Camera() override;

    std::string description() const override;
    Frame capture() override;

private:
    V4l2CameraOptions m_options;
    std::unique_ptr<V4l2Stream> m_colour;
    std::unique_ptr<V4l2Stream> m_depth;
    std::int64_t m_sequence = 0;
};

} // namespace evlm::camera
