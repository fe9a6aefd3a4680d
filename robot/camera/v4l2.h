#pragma once

// Video4Linux2 without a vendor SDK: a reader of its own over mmap buffers (OpenCV 4.6's
// VideoCapture does not try Z16), the pixel formats a RealSense D435 and UVC webcams give
// (YUYV, MJPG, Z16), the list of the machine's video devices with their formats, and the
// software registration of depth to colour (deproject, extrinsic, project) that librealsense
// would otherwise do.

#include "engine/camera.h"

#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace evlm::camera {

class V4l2Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// "YUYV", "MJPG", "Z16 " as V4L2's four-character codes.
std::uint32_t fourcc(const char code[5]);
std::string fourccText(std::uint32_t code);

struct VideoFormat {
    std::uint32_t pixelFormat = 0;
    std::string description;     ///< the driver's words: "YUYV 4:2:2", "16-bit Depth"
    std::vector<cv::Size> sizes; ///< discrete frame sizes (empty: stepwise)
};

struct VideoDevice {
    std::string path;   ///< "/dev/video2"
    std::string card;   ///< "Intel(R) RealSense(TM) Depth Camera 435"
    std::string driver; ///< "uvcvideo"
    std::string bus;    ///< "usb-0000:00:14.0-1"
    bool capture = false;
    std::vector<VideoFormat> formats;

    bool has(std::uint32_t pixelFormat) const;
    /// What it looks like: "D435 colour", "D435 depth", "D435 infrared", "webcam" or "".
    std::string role() const;
};

/// Every /dev/video* node that answers VIDIOC_QUERYCAP, with its capture formats.
std::vector<VideoDevice> listVideoDevices(const std::string& directory = "/dev");

/// One frame as the driver gave it.
struct RawFrame {
    std::vector<std::uint8_t> data;
    int width = 0;
    int height = 0;
    int bytesPerLine = 0;
    std::uint32_t pixelFormat = 0;
    std::chrono::microseconds timestamp{0}; ///< the buffer's timestamp (monotonic)
    std::uint32_t sequence = 0;
};

/// A capture device streaming through mmap buffers.
class V4l2Stream {
public:
    /// Opens `path`, sets the format (the driver may choose a size near the one asked) and
    /// starts streaming. Throws V4l2Error naming the device and what failed.
    V4l2Stream(const std::string& path, std::uint32_t pixelFormat, cv::Size size, int fps = 30);
    ~V4l2Stream();
    V4l2Stream(const V4l2Stream&) = delete;
    V4l2Stream& operator=(const V4l2Stream&) = delete;

    /// The next frame within `timeout`; throws V4l2Error on a timeout or an error.
    RawFrame grab(std::chrono::milliseconds timeout = std::chrono::milliseconds(1000));
    cv::Size size() const { return m_size; }
    const std::string& path() const { return m_path; }

private:
    std::string m_path;
    int m_fd = -1;
    cv::Size m_size;
    std::uint32_t m_format = 0;
    int m_bytesPerLine = 0;
    struct Buffer {
        void* start = nullptr;
        std::size_t length = 0;
    };
    std::vector<Buffer> m_buffers;
    bool m_streaming = false;
};

/// Colour as RGB (CV_8UC3) from YUYV or MJPG; throws V4l2Error for a frame it cannot read.
cv::Mat colourImage(const RawFrame& frame);
/// Z16 as CV_16UC1 (little-endian units, 0 invalid); throws V4l2Error.
cv::Mat depthImage(const RawFrame& frame);

/// Registers a depth image to the colour camera: every depth pixel deprojected with the depth
/// intrinsics (z = raw · scale metres), moved by `depthToColour`, projected with the colour
/// intrinsics; the nearest surface wins where several land on one pixel, and each point fills
/// the colour pixels its depth pixel covers (no holes when depth is coarser). CV_32FC1 metres
/// of the colour image's size, 0 unknown.
cv::Mat alignDepthToColour(const cv::Mat& depth16, const CameraIntrinsics& depthK,
                           const CameraIntrinsics& colourK, const Eigen::Isometry3d& depthToColour,
                           double scale = 0.001);

/// The depth frame to pair with a colour frame: the one nearest in time, if within `slack`.
std::optional<std::size_t> nearestInTime(std::chrono::microseconds colour,
                                         const std::vector<std::chrono::microseconds>& depth,
                                         std::chrono::microseconds slack);

} // namespace evlm::camera
