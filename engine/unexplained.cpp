#include "engine/unexplained.h"

#include "engine/belief.h"
#include "engine/knowledgebase.h"
#include "engine/placespot.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>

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

/// m: the box taken for a node with a position and no size (an operator's correction).
constexpr double kUnsized = 0.10;

/// The boxes of the nodes that may explain what the inside shows: every node but the container
/// and what encloses it (the dresser around a drawer). Nullopt when a node the graph puts in the
/// container has no position: it may explain anything there.
std::optional<std::vector<Box>> explainers(const SceneNode& container, const SceneGraph& graph,
                                           const Box& outer) {
    std::vector<Box> out;
    for (const SceneNode& n : graph.nodes) {
        if (n.id == container.id) {
            continue;
        }
        std::optional<Box> b = boxOf(n, kAroundNodes);
        if (!b && n.position) {
            const Eigen::Vector3d c(n.position->x, n.position->y, n.position->z);
            const Eigen::Vector3d half = Eigen::Vector3d::Constant(kUnsized / 2 + kAroundNodes);
            b = Box{c - half, c + half};
        }
        if (!b) {
            if (graph.hasRelation(n.id, Relation::Inside, container.id)) {
                return std::nullopt;
            }
            continue;
        }
        if (!(b->contains(outer.lo) && b->contains(outer.hi))) {
            out.push_back(*b);
        }
    }
    return out;
}

/// m: a patch from within this of a hinged container's front, running this deep, is its door
/// swung open (when perception did not see the panel apart: no "door" attribute).
constexpr double kDoorFront = 0.04;
constexpr double kDoorDeep = 0.08;

/// Whether the patch between `lo` and `hi` is the open door of a hinged container whose box
/// took the panel in.
bool theDoor(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Box& outer,
             bool hingedWithoutPanel) {
    return hingedWithoutPanel && lo.x() < outer.lo.x() + kDoorFront && hi.x() - lo.x() > kDoorDeep;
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

/// Samples of the inside, one pixel in `step` each way: 255 where the depth ends inside it and
/// outside every named box, with the point there (base frame).
struct Samples {
    cv::Mat patch;  ///< CV_8UC1
    cv::Mat points; ///< CV_32FC3
    int step = 1;
};

/// Pixels of a drawer's inside sampled: about this many (enough for a 3 cm object to cover a
/// few dozen).
constexpr double kSamples = 8000.0;

Samples sampleInside(const Frame& frame, const Box& inside, const cv::Rect& area,
                     const std::vector<Box>& named) {
    const CameraIntrinsics& k = frame.intrinsics;
    Samples s;
    s.step = std::max(1, static_cast<int>(std::ceil(std::sqrt(area.area() / kSamples))));
    const cv::Size size((area.width + s.step - 1) / s.step, (area.height + s.step - 1) / s.step);
    s.patch = cv::Mat::zeros(size, CV_8UC1);
    s.points = cv::Mat(size, CV_32FC3, cv::Scalar::all(0));
    const bool masked =
        frame.robotMask.type() == CV_8UC1 && frame.robotMask.size() == frame.depth.size();
    const Eigen::Matrix3d r = frame.cameraToBase.linear();
    const Eigen::Vector3d t = frame.cameraToBase.translation();
    for (int y = 0; y < size.height; ++y) {
        const int v = area.y + y * s.step;
        for (int x = 0; x < size.width; ++x) {
            const int u = area.x + x * s.step;
            const float z = frame.depth.at<float>(v, u);
            if (!(z > 0.0f) || (masked && frame.robotMask.at<std::uint8_t>(v, u))) {
                continue;
            }
            const Eigen::Vector3d p =
                r * Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z) + t;
            if (!inside.contains(p) || std::any_of(named.begin(), named.end(),
                                                   [&](const Box& b) { return b.contains(p); })) {
                continue;
            }
            s.patch.at<std::uint8_t>(y, x) = 255;
            s.points.at<cv::Vec3f>(y, x) = cv::Vec3f(
                static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
        }
    }
    return s;
}

/// The samples' connected patches that are objects: speckle opened away, each as large in the
/// image as a 3 cm object would be at its distance, neither a shelf nor a wall.
std::vector<Unexplained> patchesOf(Samples samples, const Frame& frame, const Box& inside,
                                   const Box& outer, bool hingedWithoutPanel) {
    // Speckle (a flying pixel at an edge, a noisy wall) is no object.
    cv::morphologyEx(samples.patch, samples.patch, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    cv::Mat labels, stats, centroids;
    const int count =
        cv::connectedComponentsWithStats(samples.patch, labels, stats, centroids, 8, CV_32S);
    struct Sum {
        Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo,
                        sum = Eigen::Vector3d::Zero();
        int n = 0;
    };
    std::vector<Sum> sums(static_cast<std::size_t>(std::max(count, 1)));
    for (int y = 0; y < labels.rows; ++y) {
        for (int x = 0; x < labels.cols; ++x) {
            if (const int c = labels.at<int>(y, x); c > 0) {
                const cv::Vec3f& q = samples.points.at<cv::Vec3f>(y, x);
                const Eigen::Vector3d p(q[0], q[1], q[2]);
                Sum& s = sums[static_cast<std::size_t>(c)];
                s.lo = s.lo.cwiseMin(p), s.hi = s.hi.cwiseMax(p), s.sum += p, ++s.n;
            }
        }
    }
    std::vector<Unexplained> out;
    const Eigen::Isometry3d toCamera = frame.cameraToBase.inverse();
    for (int c = 1; c < count; ++c) {
        const Sum& s = sums[static_cast<std::size_t>(c)];
        const Eigen::Vector3d centre = s.sum / std::max(1, s.n);
        const double side =
            kSmallest * frame.intrinsics.fx / std::max(0.1, (toCamera * centre).z());
        const Eigen::Vector3d span = s.hi - s.lo, room = inside.hi - inside.lo;
        const bool shelf = span.z() < kFlattest && span.x() > kShelfShare * room.x() &&
                           span.y() > kShelfShare * room.y();
        const int pixels = s.n * samples.step * samples.step;
        if (pixels >= 0.5 * side * side && !shelf && !alongAWall(s.lo, s.hi, outer) &&
            !theDoor(s.lo, s.hi, outer, hingedWithoutPanel)) {
            out.push_back({centre, span, pixels});
        }
    }
    return out;
}

} // namespace

std::vector<Unexplained> unexplainedInside(const Frame& frame, const SceneNode& container,
                                           const SceneGraph& graph, const KnowledgeBase& kb) {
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
    const cv::Rect area = imageFootprint(frame, inside.lo, inside.hi);
    if (area.area() <= 0) {
        return {};
    }
    const auto all = explainers(container, graph, *outer);
    if (!all) {
        return {};
    }
    std::vector<Box> named;
    for (const Box& b : *all) {
        if ((b.lo.array() <= inside.hi.array()).all() &&
            (b.hi.array() >= inside.lo.array()).all()) {
            named.push_back(b); // only what reaches into the inside can explain part of it
        }
    }
    const bool hingedWithoutPanel = kb.isA(container.category, "hinged") && !nodeDoor(container);
    return patchesOf(sampleInside(frame, inside, area, named), frame, inside, *outer,
                     hingedWithoutPanel);
}

} // namespace evlm
