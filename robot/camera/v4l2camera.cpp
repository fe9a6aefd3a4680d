#include "robot/camera/v4l2camera.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace evlm::camera {

V4l2CameraOptions findD435(const std::vector<VideoDevice>& devices) {
    V4l2CameraOptions o;
    for (const VideoDevice& d : devices) {
        const std::string role = d.role();
        if (role == "D435 colour" && o.colourDevice.empty())
            o.colourDevice = d.path;
        if (role == "D435 depth" && o.depthDevice.empty())
            o.depthDevice = d.path;
    }
    if (o.colourDevice.empty()) {
        for (const VideoDevice& d : devices) {
            if (d.role() == "webcam") {
                o.colourDevice = d.path;
                o.depthDevice.clear(); // a webcam's colour with a D435's depth would not pair
                break;
            }
        }
    }
    if (o.colourDevice.empty()) {
        throw V4l2Error("no camera found: no video device gives YUYV or MJPG colour "
                        "(explorevlm-cli cameras lists what this machine has)");
    }
    return o;
}

V4l2Camera::V4l2Camera(V4l2CameraOptions options)
    : m_options(std::move(options)) {
    try {
        m_colour = std::make_unique<V4l2Stream>(m_options.colourDevice, fourcc("YUYV"),
                                                m_options.colourSize, m_options.fps);
    } catch (const V4l2Error&) {
        m_colour = std::make_unique<V4l2Stream>(m_options.colourDevice, fourcc("MJPG"),
                                                m_options.colourSize, m_options.fps);
    }
    if (!m_options.depthDevice.empty()) {
        m_depth = std::make_unique<V4l2Stream>(m_options.depthDevice, fourcc("Z16 "),
                                               m_options.depthSize, m_options.fps);
    }
    const CameraIntrinsics& k = m_options.calibration.colour;
    if (m_colour->size() != cv::Size(k.width, k.height)) {
        throw V4l2Error(m_options.colourDevice + " streams " +
                        std::to_string(m_colour->size().width) + "x" +
                        std::to_string(m_colour->size().height) + " but the calibration is of " +
                        std::to_string(k.width) + "x" + std::to_string(k.height) +
                        "; calibrate at the size the camera streams");
    }
}

V4l2Camera::~V4l2Camera() = default;

std::string V4l2Camera::description() const {
    return m_depth ? "RealSense D435 (" + m_options.colourDevice + " colour, " +
                         m_options.depthDevice + " depth)"
                   : "colour camera " + m_options.colourDevice + " (no depth)";
}

Frame V4l2Camera::capture() {
    const RawFrame colour = m_colour->grab();
    Frame f;
    f.rgb = colourImage(colour);
    const Calibration& c = m_options.calibration;
    if (!c.colourDistortion.empty() &&
        std::any_of(c.colourDistortion.begin(), c.colourDistortion.end(),
                    [](double d) { return std::abs(d) > 1e-9; })) {
        const cv::Mat K = (cv::Mat_<double>(3, 3) << c.colour.fx, 0, c.colour.cx, 0, c.colour.fy,
                           c.colour.cy, 0, 0, 1);
        cv::Mat undistorted;
        cv::undistort(f.rgb, undistorted, K, cv::Mat(c.colourDistortion));
        f.rgb = undistorted;
    }
    f.intrinsics = c.colour;
    f.cameraToBase = c.cameraToBase;
    f.sequence = ++m_sequence;
    if (!m_depth) {
        f.depth = cv::Mat::zeros(f.rgb.size(), CV_32FC1);
        return f;
    }
    // The depth frame nearest in time: the two nodes stream on their own clocks' ticks.
    std::vector<RawFrame> depths;
    std::vector<std::chrono::microseconds> times;
    for (int tries = 0; tries < 4; ++tries) {
        depths.push_back(m_depth->grab());
        times.push_back(depths.back().timestamp);
        if (depths.back().timestamp + m_options.pairing >= colour.timestamp)
            break; // later ones only drift further
    }
    const auto pick = nearestInTime(colour.timestamp, times, m_options.pairing);
    if (!pick) {
        throw V4l2Error("no depth frame within " +
                        std::to_string(m_options.pairing.count() / 1000) +
                        " ms of the colour frame; the two streams drift (USB 2 port, or "
                        "another program reading one of them)");
    }
    const cv::Mat raw = depthImage(depths[*pick]);
    f.depth = c.depth ? alignDepthToColour(raw, *c.depth, c.colour, c.depthToColour) : [&] {
        cv::Mat m;
        raw.convertTo(m, CV_32FC1, 0.001);
        return m;
    }();
    if (f.depth.size() != f.rgb.size()) {
        throw V4l2Error("depth registered to colour is " + std::to_string(f.depth.cols) + "x" +
                        std::to_string(f.depth.rows) +
                        ", not the colour image's size; give the "
                        "depth intrinsics in the calibration");
    }
    return f;
}

} // namespace evlm::camera
