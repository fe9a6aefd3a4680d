#include "engine/offline/surfacecolour.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace evlm {

namespace {

struct Sample {
    Eigen::Vector3d rgb;   ///< 0..1 as the camera shows it
    double shading = 1.0;  ///< how lit it is (the lighting's mean over the channels), 1 unknown
    Eigen::Vector3d gain;  ///< the shading per channel that divides out
    double brightness = 0; ///< the brightest channel of the albedo estimate
    bool shadingKnown = false;
};

/// Where the mask takes in the object's own pixels (not the robot's).
class MaskView {
public:
    MaskView(const Frame& frame, const Detection& d)
        : m_frame(frame)
        , m_mask(d.mask)
        , m_robot(frame.robotMask.type() == CV_8UC1 && frame.robotMask.size() == d.mask.size()) {}

    bool inside(int v, int u) const {
        return v >= 0 && u >= 0 && v < m_mask.rows && u < m_mask.cols &&
               m_mask.at<std::uint8_t>(v, u) != 0 &&
               !(m_robot && m_frame.robotMask.at<std::uint8_t>(v, u));
    }
    /// Inside, and so are its neighbours `reach` away in all eight directions.
    bool inner(int v, int u, int reach) const {
        for (int dv = -1; dv <= 1; ++dv) {
            for (int du = -1; du <= 1; ++du) {
                if (!inside(v + dv * reach, u + du * reach)) {
                    return false;
                }
            }
        }
        return true;
    }

private:
    const Frame& m_frame;
    const cv::Mat& m_mask;
    bool m_robot;
};

/// The surface normal at a pixel, in the optical frame and facing the camera, from the depth
/// `reach` pixels to each side (each averaged over its 3 x 3 neighbourhood against the depth
/// sensor's noise); none where the depth is missing or jumps (an edge between surfaces).
std::optional<Eigen::Vector3d> normalAt(const Frame& frame, const MaskView& mask, int v, int u,
                                        int reach) {
    const cv::Mat& depth = frame.depth;
    const CameraIntrinsics& k = frame.intrinsics;
    auto pointAt = [&](int pv, int pu) -> std::optional<Eigen::Vector3d> {
        double sum = 0;
        int n = 0;
        for (int dv = -1; dv <= 1; ++dv) {
            for (int du = -1; du <= 1; ++du) {
                const int y = pv + dv, x = pu + du;
                if (!mask.inside(y, x)) {
                    continue;
                }
                const float z = depth.at<float>(y, x);
                if (z > 0.0f) {
                    sum += z;
                    ++n;
                }
            }
        }
        if (n < 3) {
            return std::nullopt;
        }
        const double z = sum / n;
        return Eigen::Vector3d((pu - k.cx) / k.fx * z, (pv - k.cy) / k.fy * z, z);
    };
    const auto centre = pointAt(v, u);
    const auto left = pointAt(v, u - reach), right = pointAt(v, u + reach);
    const auto up = pointAt(v - reach, u), down = pointAt(v + reach, u);
    if (!centre || !left || !right || !up || !down) {
        return std::nullopt;
    }
    // A jump in depth between neighbours a few pixels apart is an edge, not a slope.
    const double jump = 0.02 + 0.05 * centre->z();
    for (const auto& p : {*left, *right, *up, *down}) {
        if (std::abs(p.z() - centre->z()) > jump) {
            return std::nullopt;
        }
    }
    Eigen::Vector3d n = (*right - *left).cross(*down - *up);
    if (n.norm() < 1e-12) {
        return std::nullopt;
    }
    n.normalize();
    return n.dot(*centre) > 0 ? -n : n;
}

/// The samples of the mask, away from its edge where there are enough of those.
std::vector<Sample> samplesOf(const Frame& frame, const Detection& d, int step) {
    const MaskView mask(frame, d);
    // Away from the edge by a few pixels: how far a detector's mask strays (d435: 2 px, a
    // neighbour's strip 5 px), less for a small mask.
    const int reach = std::clamp(std::min(d.box.width, d.box.height) / 8, 1, 4);
    const bool lit =
        frame.lighting && frame.depth.type() == CV_32FC1 && frame.depth.size() == frame.rgb.size();
    std::vector<Sample> inner, all;
    for (int v = d.box.y; v < d.box.y + d.box.height; v += step) {
        for (int u = d.box.x; u < d.box.x + d.box.width; u += step) {
            if (!mask.inside(v, u)) {
                continue;
            }
            const cv::Vec3b px = frame.rgb.at<cv::Vec3b>(v, u);
            Sample s;
            s.rgb = Eigen::Vector3d(px[0], px[1], px[2]) / 255.0;
            s.gain = Eigen::Vector3d::Ones();
            const bool isInner = mask.inner(v, u, reach);
            if (lit && isInner) {
                const auto n = normalAt(frame, mask, v, u, std::max(2, reach));
                if (!n) {
                    continue; // an edge in depth or no depth: its shading is unknown
                }
                const Lighting& l = *frame.lighting;
                s.gain = l.ambient + l.diffuse * std::max(0.0, n->dot(l.towardLight));
                s.shading = s.gain.mean();
                s.shadingKnown = true;
            }
            (isInner ? inner : all).push_back(s);
        }
    }
    if (inner.size() >= 8) {
        return inner;
    }
    // Too small for an inside: every pixel, named as it shows.
    all.insert(all.end(), inner.begin(), inner.end());
    for (Sample& s : all) {
        s.gain = Eigen::Vector3d::Ones();
        s.shading = 1.0;
        s.shadingKnown = false;
    }
    return all;
}

} // namespace

SurfaceColour surfaceColour(const Frame& frame, const Detection& d, int step) {
    if (frame.rgb.empty() || frame.rgb.type() != CV_8UC3 || d.mask.size() != frame.rgb.size()) {
        return {};
    }
    // A colour needs no more than a couple of thousand samples: a large mask (the table) is
    // sampled more sparsely.
    const double area = static_cast<double>(d.box.width) * static_cast<double>(d.box.height);
    const int sparse = static_cast<int>(std::ceil(std::sqrt(area / 2000.0)));
    std::vector<Sample> samples = samplesOf(frame, d, std::max({1, step, sparse}));
    if (samples.empty()) {
        return {};
    }
    // The well-lit part decides: a face turned from the light is dark and its colour is
    // mostly noise. With the shading known, every face nearly as lit as the best one; without
    // it, the brighter half of the pixels.
    const double best =
        std::max_element(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) {
            return a.shading < b.shading;
        })->shading;
    std::vector<Sample> lit;
    for (Sample& s : samples) {
        if (s.shading >= 0.6 * best && s.shading > 0.05) {
            s.rgb = s.rgb.cwiseQuotient(s.gain);
            s.brightness = s.rgb.maxCoeff();
            lit.push_back(s);
        }
    }
    if (lit.empty()) {
        return {}; // every face turned from the light, and no ambient light: no colour shows
    }
    std::sort(lit.begin(), lit.end(),
              [](const Sample& a, const Sample& b) { return a.brightness < b.brightness; });
    const bool shaded = samples.front().shadingKnown;
    // Short of the brightest 3 % (highlights); without the shading, from the median up.
    const std::size_t from = shaded ? lit.size() / 10 : lit.size() / 2;
    const std::size_t to = std::max(from + 1, lit.size() - lit.size() * 3 / 100);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t i = from; i < to; ++i) {
        mean += lit[i].rgb;
    }
    mean /= static_cast<double>(to - from);
    // An albedo past full scale (a normal a little off) keeps its hue: scaled, not clipped.
    if (mean.maxCoeff() > 1.0) {
        mean /= mean.maxCoeff();
    }
    SurfaceColour out;
    out.name = colorName(mean.x() * 255.0, mean.y() * 255.0, mean.z() * 255.0);
    int agree = 0;
    for (std::size_t i = from; i < to; ++i) {
        const Eigen::Vector3d c = lit[i].rgb.cwiseMin(1.0) * 255.0;
        agree += colorName(c.x(), c.y(), c.z()) == out.name ? 1 : 0;
    }
    out.confidence = static_cast<double>(agree) / static_cast<double>(to - from);
    return out;
}

std::string colorName(double r, double g, double b) {
    r /= 255.0;
    g /= 255.0;
    b /= 255.0;
    const double v = std::max({r, g, b});
    const double c = v - std::min({r, g, b});
    const double s = v > 0 ? c / v : 0;
    double h = 0;
    if (c > 1e-9) {
        if (v == r) {
            h = 60 * std::fmod((g - b) / c, 6.0);
        } else if (v == g) {
            h = 60 * ((b - r) / c + 2);
        } else {
            h = 60 * ((r - g) / c + 4);
        }
    }
    if (h < 0) {
        h += 360;
    }
    if (v < 0.16) {
        return "black";
    }
    if (s < 0.16) {
        return v > 0.72 ? "white" : "gray";
    }
    if (s < 0.38 && v > 0.55 && h >= 20 && h < 65) {
        return "beige";
    }
    if (h < 15 || h >= 340) {
        return "red";
    }
    if (h < 42) {
        return v < 0.6 ? "brown" : "orange";
    }
    if (h < 70) {
        return "yellow";
    }
    if (h < 165) {
        return v < 0.4 ? "dark_green" : "green";
    }
    if (h < 200) {
        return "light_blue";
    }
    if (h < 255) {
        return s < 0.45 ? "light_blue" : "blue";
    }
    if (h < 300) {
        return "purple";
    }
    return "pink";
}

} // namespace evlm
