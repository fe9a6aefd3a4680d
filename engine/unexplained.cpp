#include "engine/unexplained.h"

#include "engine/placespot.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace evlm {

namespace {

/// m: how far above the floor of the inside a patch starts (its floor and its noise).
constexpr double kAboveFloor = 0.03;
/// m: how far in from the walls of the inside (their edges and their noise).
constexpr double kFromWalls = 0.02;
/// m: how far around a node's box its own points may fall (a mask eroded, a box from noise).
constexpr double kAroundNodes = 0.03;
/// m: a patch covers at least half of what a square of this side would at its distance.
constexpr double kSmallest = 0.03;
/// m: a patch lower than this, across most of the inside, is a shelf or a roof, not an object.
constexpr double kFlattest = 0.035;
constexpr double kShelfShare = 0.6;
/// m: a patch this thin across, near a wall or this long, is a wall (a box a little narrower
/// or wider than the container, a wall seen edge on).
constexpr double kWallThin = 0.025;
constexpr double kWallNear = 0.04;
constexpr double kWallLong = 0.08;

struct Box {
    Eigen::Vector3d lo, hi;
    bool contains(const Eigen::Vector3d& p) const {
        return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    }
};

std::optional<Box> boxOf(const SceneNode& n, double grow) {
    const auto e = nodeExtent(n);
    if (!e) {
        return std::nullopt;
    }
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(grow);
    return Box{Eigen::Vector3d(e->min[0], e->min[1], e->min[2]) - margin,
               Eigen::Vector3d(e->max[0], e->max[1], e->max[2]) + margin};
}

/// The boxes of the nodes that may explain what the inside shows: every node but the container
/// and what encloses it (the dresser around a drawer).
std::vector<Box> explainers(const SceneNode& container, const SceneGraph& graph, const Box& outer) {
    std::vector<Box> out;
    for (const SceneNode& n : graph.nodes) {
        if (n.id == container.id) {
            continue;
        }
        if (const auto b = boxOf(n, kAroundNodes)) {
            if (!(b->contains(outer.lo) && b->contains(outer.hi))) {
                out.push_back(*b);
            }
        }
    }
    return out;
}

/// Whether the patch between `lo` and `hi` is thin and lies along one of the walls of `outer`.
bool alongAWall(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Box& outer) {
    for (int a = 0; a < 2; ++a) {
        if (hi[a] - lo[a] < kWallThin &&
            (lo[a] - outer.lo[a] < kWallNear || outer.hi[a] - hi[a] < kWallNear ||
             hi[1 - a] - lo[1 - a] > kWallLong)) {
            return true;
        }
    }
    return false;
}

/// The image rectangle the box projects to, clipped to the image; empty when out of view.
cv::Rect footprint(const Frame& frame, const Box& box) {
    const CameraIntrinsics& k = frame.intrinsics;
    const Eigen::Isometry3d baseToCamera = frame.cameraToBase.inverse();
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d p((c & 1) ? box.hi.x() : box.lo.x(),
                                (c & 2) ? box.hi.y() : box.lo.y(),
                                (c & 4) ? box.hi.z() : box.lo.z());
        const Eigen::Vector3d q = baseToCamera * p;
        if (q.z() <= 0.05) {
            return {};
        }
        const double u = k.fx * q.x() / q.z() + k.cx, v = k.fy * q.y() / q.z() + k.cy;
        if (!(std::abs(u) < 1e5) || !(std::abs(v) < 1e5)) {
            return {};
        }
        u0 = std::min(u0, u), u1 = std::max(u1, u);
        v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    const cv::Rect r(
        cv::Point(static_cast<int>(std::floor(u0)), static_cast<int>(std::floor(v0))),
        cv::Point(static_cast<int>(std::ceil(u1)) + 1, static_cast<int>(std::ceil(v1)) + 1));
    return r & cv::Rect(0, 0, frame.depth.cols, frame.depth.rows);
}

} // namespace

std::vector<Unexplained> unexplainedInside(const Frame& frame, const SceneNode& container,
                                           const SceneGraph& graph) {
    const CameraIntrinsics& k = frame.intrinsics;
    const auto outer = boxOf(container, 0.0);
    if (!outer || frame.depth.empty() || frame.depth.type() != CV_32FC1 || k.fx <= 0 || k.fy <= 0) {
        return {};
    }
    Box inside = *outer;
    inside.lo += Eigen::Vector3d(kFromWalls, kFromWalls, kAboveFloor);
    inside.hi -= Eigen::Vector3d::Constant(kFromWalls);
    if ((inside.hi.array() <= inside.lo.array()).any()) {
        return {};
    }
    const cv::Rect area = footprint(frame, inside);
    if (area.area() <= 0) {
        return {};
    }
    const std::vector<Box> named = explainers(container, graph, *outer);
    const bool masked =
        frame.robotMask.type() == CV_8UC1 && frame.robotMask.size() == frame.depth.size();
    cv::Mat patch = cv::Mat::zeros(area.size(), CV_8UC1);
    cv::Mat points(area.size(), CV_32FC3, cv::Scalar::all(0));
    for (int v = area.y; v < area.y + area.height; ++v) {
        for (int u = area.x; u < area.x + area.width; ++u) {
            const float z = frame.depth.at<float>(v, u);
            if (!(z > 0.0f) || (masked && frame.robotMask.at<std::uint8_t>(v, u))) {
                continue;
            }
            const Eigen::Vector3d p =
                frame.cameraToBase *
                Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
            if (!inside.contains(p) || std::any_of(named.begin(), named.end(),
                                                   [&](const Box& b) { return b.contains(p); })) {
                continue;
            }
            patch.at<std::uint8_t>(v - area.y, u - area.x) = 255;
            points.at<cv::Vec3f>(v - area.y, u - area.x) = cv::Vec3f(
                static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
        }
    }
    // Speckle (a flying pixel at an edge, a noisy wall) is no object.
    cv::morphologyEx(patch, patch, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    cv::Mat labels, stats, centroids;
    const int count = cv::connectedComponentsWithStats(patch, labels, stats, centroids, 8, CV_32S);
    std::vector<Unexplained> out;
    for (int c = 1; c < count; ++c) {
        Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo,
                        sum = Eigen::Vector3d::Zero();
        int n = 0;
        for (int v = 0; v < labels.rows; ++v) {
            for (int u = 0; u < labels.cols; ++u) {
                if (labels.at<int>(v, u) == c) {
                    const cv::Vec3f& q = points.at<cv::Vec3f>(v, u);
                    const Eigen::Vector3d p(q[0], q[1], q[2]);
                    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p), sum += p, ++n;
                }
            }
        }
        const Eigen::Vector3d centre = sum / std::max(1, n);
        const double distance = (frame.cameraToBase.inverse() * centre).z();
        const double side = kSmallest * k.fx / std::max(0.1, distance);
        const Eigen::Vector3d span = hi - lo, room = inside.hi - inside.lo;
        const bool shelf = span.z() < kFlattest && span.x() > kShelfShare * room.x() &&
                           span.y() > kShelfShare * room.y();
        if (n < 0.5 * side * side || shelf || alongAWall(lo, hi, *outer)) {
            continue;
        }
        out.push_back({centre, hi - lo, n});
    }
    return out;
}

} // namespace evlm
