#include "robot/camera/v4l2.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

namespace evlm::camera {

namespace {

int xioctl(int fd, unsigned long request, void* arg) {
    int r;
    do {
        r = ::ioctl(fd, request, arg);
    } while (r == -1 && errno == EINTR);
    return r;
}

std::string lower(std::string s) {
    for (char& c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string text(const __u8* bytes, std::size_t n) {
    std::string s(reinterpret_cast<const char*>(bytes),
                  strnlen(reinterpret_cast<const char*>(bytes), n));
    return s;
}

} // namespace

std::uint32_t fourcc(const char code[5]) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(code[0])) |
           static_cast<std::uint32_t>(static_cast<unsigned char>(code[1])) << 8 |
           static_cast<std::uint32_t>(static_cast<unsigned char>(code[2])) << 16 |
           static_cast<std::uint32_t>(static_cast<unsigned char>(code[3])) << 24;
}

std::string fourccText(std::uint32_t code) {
    std::string s(4, ' ');
    for (int i = 0; i < 4; ++i) {
        const char c = static_cast<char>((code >> (8 * i)) & 0xff);
        s[static_cast<std::size_t>(i)] = std::isprint(static_cast<unsigned char>(c)) ? c : '?';
    }
    return s;
}

bool VideoDevice::has(std::uint32_t pixelFormat) const {
    return std::any_of(formats.begin(), formats.end(),
                       [&](const VideoFormat& f) { return f.pixelFormat == pixelFormat; });
}

std::string VideoDevice::role() const {
    if (!capture)
        return {};
    const bool realsense = lower(card).find("realsense") != std::string::npos;
    if (has(fourcc("Z16 ")))
        return realsense ? "D435 depth" : "depth";
    if (realsense && (has(fourcc("GREY")) || has(fourcc("Y8I ")) || has(fourcc("Y12I"))) &&
        !has(fourcc("YUYV")))
        return "D435 infrared";
    if (has(fourcc("YUYV")) || has(fourcc("MJPG")))
        return realsense ? "D435 colour" : "webcam";
    return {};
}

std::vector<VideoDevice> listVideoDevices(const std::string& directory) {
    namespace fs = std::filesystem;
    std::vector<VideoDevice> out;
    std::error_code ec;
    std::vector<std::string> paths;
    for (const auto& entry : fs::directory_iterator(directory, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind("video", 0) == 0)
            paths.push_back(entry.path().string());
    }
    std::sort(paths.begin(), paths.end(), [](const std::string& a, const std::string& b) {
        return a.size() != b.size() ? a.size() < b.size() : a < b; // video2 before video10
    });
    for (const std::string& path : paths) {
        const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
        if (fd < 0)
            continue;
        v4l2_capability cap{};
        if (xioctl(fd, VIDIOC_QUERYCAP, &cap) == 0) {
            VideoDevice d;
            d.path = path;
            d.card = text(cap.card, sizeof cap.card);
            d.driver = text(cap.driver, sizeof cap.driver);
            d.bus = text(cap.bus_info, sizeof cap.bus_info);
            const std::uint32_t caps =
                (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
            d.capture = (caps & V4L2_CAP_VIDEO_CAPTURE) && (caps & V4L2_CAP_STREAMING);
            for (std::uint32_t i = 0; d.capture; ++i) {
                v4l2_fmtdesc f{};
                f.index = i;
                f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
                if (xioctl(fd, VIDIOC_ENUM_FMT, &f) != 0)
                    break;
                VideoFormat vf;
                vf.pixelFormat = f.pixelformat;
                vf.description = text(f.description, sizeof f.description);
                for (std::uint32_t k = 0; k < 64; ++k) {
                    v4l2_frmsizeenum s{};
                    s.index = k;
                    s.pixel_format = f.pixelformat;
                    if (xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &s) != 0 ||
                        s.type != V4L2_FRMSIZE_TYPE_DISCRETE)
                        break;
                    vf.sizes.emplace_back(static_cast<int>(s.discrete.width),
                                          static_cast<int>(s.discrete.height));
                }
                d.formats.push_back(std::move(vf));
            }
            out.push_back(std::move(d));
        }
        ::close(fd);
    }
    return out;
}

V4l2Stream::V4l2Stream(const std::string& path, std::uint32_t pixelFormat, cv::Size size, int fps)
    : m_path(path) {
    const auto fail = [&](const std::string& what) {
        const std::string message =
            path + ": " + what + (errno ? std::string(" (") + std::strerror(errno) + ")" : "");
        if (m_fd >= 0) {
            ::close(m_fd);
            m_fd = -1;
        }
        return V4l2Error(message);
    };
    errno = 0;
    m_fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (m_fd < 0)
        throw fail("cannot be opened; is the camera plugged in, and may this user read it "
                   "(the video group)?");
    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = static_cast<std::uint32_t>(size.width);
    fmt.fmt.pix.height = static_cast<std::uint32_t>(size.height);
    fmt.fmt.pix.pixelformat = pixelFormat;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(m_fd, VIDIOC_S_FMT, &fmt) != 0)
        throw fail("does not take the format " + fourccText(pixelFormat));
    if (fmt.fmt.pix.pixelformat != pixelFormat)
        throw fail("gives " + fourccText(fmt.fmt.pix.pixelformat) + ", not " +
                   fourccText(pixelFormat));
    m_format = pixelFormat;
    m_size = {static_cast<int>(fmt.fmt.pix.width), static_cast<int>(fmt.fmt.pix.height)};
    m_bytesPerLine = static_cast<int>(fmt.fmt.pix.bytesperline);
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = 1;
    parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::max(1, fps));
    xioctl(m_fd, VIDIOC_S_PARM, &parm); // a device without frame rates keeps its own
    v4l2_requestbuffers req{};
    req.count = 4;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(m_fd, VIDIOC_REQBUFS, &req) != 0 || req.count < 2)
        throw fail("gives no mmap buffers");
    for (std::uint32_t i = 0; i < req.count; ++i) {
        v4l2_buffer buf{};
        buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        buf.memory = V4L2_MEMORY_MMAP;
        buf.index = i;
        if (xioctl(m_fd, VIDIOC_QUERYBUF, &buf) != 0)
            throw fail("cannot describe buffer " + std::to_string(i));
        void* start =
            ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, m_fd, buf.m.offset);
        if (start == MAP_FAILED)
            throw fail("cannot map buffer " + std::to_string(i));
        m_buffers.push_back({start, buf.length});
        if (xioctl(m_fd, VIDIOC_QBUF, &buf) != 0)
            throw fail("cannot queue buffer " + std::to_string(i));
    }
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(m_fd, VIDIOC_STREAMON, &type) != 0)
        throw fail("does not start streaming (another program may hold it)");
    m_streaming = true;
}

V4l2Stream::~V4l2Stream() {
    if (m_fd >= 0 && m_streaming) {
        v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        xioctl(m_fd, VIDIOC_STREAMOFF, &type);
    }
    for (const Buffer& b : m_buffers)
        ::munmap(b.start, b.length);
    if (m_fd >= 0)
        ::close(m_fd);
}

RawFrame V4l2Stream::grab(std::chrono::milliseconds timeout) {
    pollfd p{m_fd, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (r == 0)
        throw V4l2Error(m_path + " gave no frame within " + std::to_string(timeout.count()) +
                        " ms; is the camera still connected?");
    if (r < 0 || (p.revents & (POLLERR | POLLHUP)))
        throw V4l2Error(m_path + " failed while streaming (unplugged?)");
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(m_fd, VIDIOC_DQBUF, &buf) != 0)
        throw V4l2Error(m_path + ": no buffer came back (" + std::strerror(errno) + ")");
    RawFrame f;
    f.width = m_size.width;
    f.height = m_size.height;
    f.bytesPerLine = m_bytesPerLine;
    f.pixelFormat = m_format;
    f.sequence = buf.sequence;
    f.timestamp = std::chrono::seconds(buf.timestamp.tv_sec) +
                  std::chrono::microseconds(buf.timestamp.tv_usec);
    if (buf.index < m_buffers.size()) {
        const auto* bytes = static_cast<const std::uint8_t*>(m_buffers[buf.index].start);
        f.data.assign(bytes,
                      bytes + std::min<std::size_t>(buf.bytesused, m_buffers[buf.index].length));
    }
    xioctl(m_fd, VIDIOC_QBUF, &buf);
    return f;
}

cv::Mat colourImage(const RawFrame& f) {
    if (f.pixelFormat == fourcc("MJPG")) {
        const cv::Mat raw(1, static_cast<int>(f.data.size()), CV_8UC1,
                          const_cast<std::uint8_t*>(f.data.data()));
        cv::Mat bgr;
        try {
            bgr = f.data.empty() ? cv::Mat() : cv::imdecode(raw, cv::IMREAD_COLOR);
        } catch (const cv::Exception&) {
        }
        if (bgr.empty())
            throw V4l2Error("an MJPG frame that is no JPEG (" + std::to_string(f.data.size()) +
                            " bytes)");
        cv::Mat rgb;
        cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
        return rgb;
    }
    if (f.pixelFormat == fourcc("YUYV")) {
        const int stride = f.bytesPerLine > 0 ? f.bytesPerLine : f.width * 2;
        if (f.width <= 0 || f.height <= 0 || f.width % 2 != 0 || stride < f.width * 2 ||
            f.data.size() < static_cast<std::size_t>(stride) * static_cast<std::size_t>(f.height))
            throw V4l2Error("a YUYV frame of " + std::to_string(f.data.size()) +
                            " bytes is too short for " + std::to_string(f.width) + "x" +
                            std::to_string(f.height));
        const cv::Mat yuyv(f.height, f.width, CV_8UC2, const_cast<std::uint8_t*>(f.data.data()),
                           static_cast<std::size_t>(stride));
        cv::Mat rgb;
        cv::cvtColor(yuyv, rgb, cv::COLOR_YUV2RGB_YUYV);
        return rgb;
    }
    throw V4l2Error("colour frames in " + fourccText(f.pixelFormat) +
                    " are not read; use YUYV or MJPG");
}

cv::Mat depthImage(const RawFrame& f) {
    if (f.pixelFormat != fourcc("Z16 "))
        throw V4l2Error("depth frames in " + fourccText(f.pixelFormat) + " are not read; use Z16");
    const int stride = f.bytesPerLine > 0 ? f.bytesPerLine : f.width * 2;
    if (f.width <= 0 || f.height <= 0 || stride < f.width * 2 ||
        f.data.size() < static_cast<std::size_t>(stride) * static_cast<std::size_t>(f.height))
        throw V4l2Error("a Z16 frame of " + std::to_string(f.data.size()) +
                        " bytes is too short for " + std::to_string(f.width) + "x" +
                        std::to_string(f.height));
    cv::Mat out(f.height, f.width, CV_16UC1);
    for (int v = 0; v < f.height; ++v) {
        const std::uint8_t* row = f.data.data() + static_cast<std::size_t>(v) * stride;
        auto* o = out.ptr<std::uint16_t>(v);
        for (int u = 0; u < f.width; ++u)
            o[u] = static_cast<std::uint16_t>(row[2 * u] | (row[2 * u + 1] << 8));
    }
    return out;
}

cv::Mat alignDepthToColour(const cv::Mat& depth16, const CameraIntrinsics& dk,
                           const CameraIntrinsics& ck, const Eigen::Isometry3d& depthToColour,
                           double scale) {
    cv::Mat out = cv::Mat::zeros(ck.height, ck.width, CV_32FC1);
    if (depth16.empty() || depth16.type() != CV_16UC1)
        return out;
    const Eigen::Matrix3d R = depthToColour.linear();
    const Eigen::Vector3d t = depthToColour.translation();
    for (int v = 0; v < depth16.rows; ++v) {
        const auto* row = depth16.ptr<std::uint16_t>(v);
        for (int u = 0; u < depth16.cols; ++u) {
            if (row[u] == 0)
                continue;
            const double z = row[u] * scale;
            // The colour pixels the depth pixel's footprint covers (their centres inside the
            // projection of its corners), so that coarse depth leaves no holes; at least the
            // one under its centre.
            const Eigen::Vector3d centre =
                R * Eigen::Vector3d((u - dk.cx) / dk.fx * z, (v - dk.cy) / dk.fy * z, z) + t;
            if (centre.z() <= 1e-6)
                continue;
            double xmin = 1e18, xmax = -1e18, ymin = 1e18, ymax = -1e18;
            for (const double du : {-0.5, 0.5}) {
                for (const double dv : {-0.5, 0.5}) {
                    const Eigen::Vector3d q = R * Eigen::Vector3d((u + du - dk.cx) / dk.fx * z,
                                                                  (v + dv - dk.cy) / dk.fy * z, z) +
                                              t;
                    if (q.z() <= 1e-6)
                        continue;
                    const double x = ck.fx * q.x() / q.z() + ck.cx;
                    const double y = ck.fy * q.y() / q.z() + ck.cy;
                    xmin = std::min(xmin, x), xmax = std::max(xmax, x);
                    ymin = std::min(ymin, y), ymax = std::max(ymax, y);
                }
            }
            const double xc = ck.fx * centre.x() / centre.z() + ck.cx;
            const double yc = ck.fy * centre.y() / centre.z() + ck.cy;
            if (!std::isfinite(xc) || !std::isfinite(yc) || std::abs(xc) > 1e6 ||
                std::abs(yc) > 1e6)
                continue;
            int u0 = static_cast<int>(std::ceil(xmin)), u1 = static_cast<int>(std::floor(xmax));
            int v0 = static_cast<int>(std::ceil(ymin)), v1 = static_cast<int>(std::floor(ymax));
            if (u1 < u0)
                u0 = u1 = static_cast<int>(std::lround(xc));
            if (v1 < v0)
                v0 = v1 = static_cast<int>(std::lround(yc));
            if (u1 - u0 > 16 || v1 - v0 > 16)
                continue; // a pixel seen at a grazing angle, not a surface
            const float zf = static_cast<float>(centre.z());
            u0 = std::max(u0, 0);
            v0 = std::max(v0, 0);
            u1 = std::min(u1, ck.width - 1);
            v1 = std::min(v1, ck.height - 1);
            for (int y = v0; y <= v1; ++y) {
                float* o = out.ptr<float>(y);
                for (int x = u0; x <= u1; ++x) {
                    if (o[x] == 0.0f || zf < o[x])
                        o[x] = zf;
                }
            }
        }
    }
    return out;
}

std::optional<std::size_t> nearestInTime(std::chrono::microseconds colour,
                                         const std::vector<std::chrono::microseconds>& depth,
                                         std::chrono::microseconds slack) {
    std::optional<std::size_t> best;
    std::chrono::microseconds bestGap = slack + std::chrono::microseconds(1);
    for (std::size_t i = 0; i < depth.size(); ++i) {
        const auto gap = depth[i] > colour ? depth[i] - colour : colour - depth[i];
        if (gap < bestGap) {
            bestGap = gap;
            best = i;
        }
    }
    return best;
}

} // namespace evlm::camera
