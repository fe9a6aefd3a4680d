#include "engine/offline/geometricperception.h"

#include "engine/knowledgebase.h"
#include "engine/offline/surfacecolour.h"
#include "engine/placespot.h"

#include <opencv2/core.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <tuple>

namespace evlm {

namespace {

struct Box3 {
    Eigen::Vector3d min{0, 0, 0};
    Eigen::Vector3d max{0, 0, 0};
    Eigen::Vector3d centre() const { return (min + max) / 2; }
    Eigen::Vector3d size() const { return max - min; }
};

struct Seen {
    std::string category;
    std::string color;
    Box3 box;
    ImageBox imageBox;
    std::vector<Eigen::Vector3d> points;
    std::string id;
    std::optional<PartState> state;
    std::optional<Eigen::Vector3d> handle;   ///< a drawer's or door's handle, where seen
    std::optional<Eigen::AlignedBox3d> door; ///< an open door's panel, apart from the body
    std::optional<double> lyingAlong;        ///< a kind that stands, seen on its side: degrees
    std::size_t detection = 0;               ///< index into the detections
};

/// The plane most of a part's points lie on, as an x (a closed front, or a drawer's panel, is
/// one x; a top or an inside spreads over many). Needs a few points (the caller checks).
double frontPlane(const std::vector<Eigen::Vector3d>& points) {
    constexpr double kBin = 0.005;
    double lo = points.front().x();
    for (const auto& p : points) {
        lo = std::min(lo, p.x());
    }
    std::map<long, int> bins;
    for (const auto& p : points) {
        ++bins[std::lround((p.x() - lo) / kBin)];
    }
    long mode = 0;
    int most = 0;
    for (const auto& [bin, count] : bins) {
        if (count > most) {
            most = count;
            mode = bin;
        }
    }
    return lo + static_cast<double>(mode) * kBin;
}

/// A drawer's or a door's handle: the few points that stand out of the front toward the camera
/// by more than a centimetre, in a cluster the size of a handle. Takes the handle's points out
/// of `points` (the part's box is fitted without them).
std::optional<Eigen::Vector3d> takeHandle(std::vector<Eigen::Vector3d>& points) {
    if (points.size() < 20) {
        return std::nullopt;
    }
    const double front = frontPlane(points);
    Eigen::AlignedBox3d cluster;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    for (const auto& p : points) {
        if (p.x() < front - 0.012) {
            cluster.extend(p);
            sum += p;
            ++n;
        }
    }
    if (n < 4 || static_cast<double>(n) > 0.3 * static_cast<double>(points.size())) {
        return std::nullopt;
    }
    const Eigen::Vector3d extent = cluster.sizes();
    if (extent.x() > 0.045 || std::min(extent.y(), extent.z()) > 0.05 ||
        std::max(extent.y(), extent.z()) > 0.2) {
        return std::nullopt; // not a handle: an open door's panel, or something in front
    }
    // A handle is on the front it stands out of: what stands out beside or above it is a
    // corner of something nearer (an open drawer above a strip of the one below).
    Eigen::AlignedBox3d onFront;
    for (const auto& p : points) {
        if (std::abs(p.x() - front) < 0.012) {
            onFront.extend(p);
        }
    }
    const Eigen::Vector3d centre = sum / static_cast<double>(n);
    if (onFront.isEmpty() || centre.y() < onFront.min().y() - 0.01 ||
        centre.y() > onFront.max().y() + 0.01 || centre.z() < onFront.min().z() - 0.01 ||
        centre.z() > onFront.max().z() + 0.01) {
        return std::nullopt;
    }
    std::erase_if(points, [&](const Eigen::Vector3d& p) { return p.x() < front - 0.012; });
    return centre;
}

/// An open door stands out toward the robot as a panel at one side of its body: in slices along
/// x, the points before the body's front span little of the body's width. Takes the panel's
/// points out of `points` (the body's box is fitted without them) and returns its box; nullopt
/// when nothing stands out so (a closed door, a door swung down flat, or no door at all).
std::optional<Eigen::AlignedBox3d> takeOpenDoor(std::vector<Eigen::Vector3d>& points) {
    if (points.size() < 40) {
        return std::nullopt;
    }
    constexpr double kSlice = 0.01; // m
    std::vector<double> ys;
    ys.reserve(points.size());
    double lo = points.front().x();
    for (const auto& p : points) {
        ys.push_back(p.y());
        lo = std::min(lo, p.x());
    }
    std::sort(ys.begin(), ys.end());
    const double width = ys[ys.size() * 98 / 100] - ys[ys.size() * 2 / 100];
    std::map<long, Eigen::Vector3d> slices; // slice -> (min y, max y, count)
    for (const auto& p : points) {
        auto [it, added] = slices.try_emplace(std::lround(std::floor((p.x() - lo) / kSlice)),
                                              Eigen::Vector3d(p.y(), p.y(), 0.0));
        it->second.x() = std::min(it->second.x(), p.y());
        it->second.y() = std::max(it->second.y(), p.y());
        it->second.z() += 1.0;
    }
    double front = lo;
    for (const auto& [slice, span] : slices) {
        if (span.z() >= 3 && span.y() - span.x() >= 0.5 * width) {
            front = lo + static_cast<double>(slice) * kSlice;
            break;
        }
    }
    if (front - lo < 0.04) {
        return std::nullopt;
    }
    Eigen::AlignedBox3d panel;
    std::size_t n = 0;
    for (const auto& p : points) {
        if (p.x() < front) {
            panel.extend(p);
            ++n;
        }
    }
    // A panel: thin across, at one side; and not most of what shows.
    if (panel.sizes().y() > 0.25 * width || static_cast<double>(n) > 0.5 * points.size()) {
        return std::nullopt;
    }
    std::erase_if(points, [&](const Eigen::Vector3d& p) { return p.x() < front; });
    return panel;
}

/// Of a drawer half hidden below an opened one only a strip shows, and its mask may take in
/// some of the open drawer in front of it: how deep its box runs says nothing. Where the strip's
/// front stands does: pulled out of the front of the furniture it belongs to, it is open. Its
/// box is its front's, as wide as the furniture.
void settleStripStates(std::vector<Seen>& seen, const KnowledgeBase& kb) {
    constexpr double kStrip = 0.06;  // m: narrower than any drawer's front
    constexpr double kPulled = 0.04; // m: ahead of the furniture's front
    for (auto& part : seen) {
        if (!kb.isA(part.category, "slides") || part.box.size().y() >= kStrip ||
            part.points.size() < 8) {
            continue;
        }
        for (const auto& whole : seen) {
            if (&whole == &part || !kb.isA(whole.category, "furniture") ||
                kb.isA(whole.category, "furniture_part") ||
                part.box.min.y() < whole.box.min.y() - 0.02 ||
                part.box.max.y() > whole.box.max.y() + 0.02 ||
                part.box.max.z() > whole.box.max.z() + 0.02) {
                continue;
            }
            const double front = frontPlane(part.points);
            part.state = front < whole.box.min.x() - kPulled ? PartState::Open : PartState::Closed;
            // Its box from its front alone: what the mask took in of the open drawer above is
            // not the strip, and put its height 5 cm off.
            Eigen::AlignedBox3d onFront;
            for (const auto& p : part.points) {
                if (std::abs(p.x() - front) < 0.012) {
                    onFront.extend(p);
                }
            }
            if (!onFront.isEmpty()) {
                part.box.min = onFront.min();
                part.box.max = onFront.max();
            }
            // Across, it is as wide as what it belongs to (the strip is its edge), and what
            // stands out of a strip is no handle: a corner of the drawer above, or its edge.
            part.box.min.y() = whole.box.min.y();
            part.box.max.y() = whole.box.max.y();
            part.handle.reset();
            break;
        }
    }
}

/// A mask that spills over its object's outline (grown a few pixels, or bleeding into a
/// neighbour) takes in points of what lies behind or beside it, across a jump in depth. Keeps
/// the points of the mask's main surface: the samples joined to their grid neighbours without
/// such a jump, in pieces at least half the size of the largest (an object cut in two by
/// something in front of it keeps both halves).
void keepSurfaces(std::vector<Eigen::Vector3d>& points, const std::vector<int>& cell,
                  const std::vector<float>& depths, int gw, int gh) {
    if (points.size() < 8) {
        return;
    }
    constexpr float kJump = 0.02f; // m between samples a few millimetres apart
    std::vector<int> piece(points.size(), -1);
    std::vector<int> sizes;
    std::vector<int> queue;
    for (int start = 0; start < gw * gh; ++start) {
        const int first = cell[static_cast<std::size_t>(start)];
        if (first < 0 || piece[static_cast<std::size_t>(first)] >= 0) {
            continue;
        }
        const int label = static_cast<int>(sizes.size());
        sizes.push_back(0);
        queue.assign(1, start);
        piece[static_cast<std::size_t>(first)] = label;
        while (!queue.empty()) {
            const int at = queue.back();
            queue.pop_back();
            ++sizes.back();
            const int x = at % gw, y = at / gw;
            const float z = depths[static_cast<std::size_t>(cell[static_cast<std::size_t>(at)])];
            // Neighbours up to three samples away: a band of pixels without depth (at an
            // edge, on a dark stripe) does not cut a surface in two.
            for (int dy = -3; dy <= 3; ++dy) {
                for (int dx = -3; dx <= 3; ++dx) {
                    const int nx = x + dx, ny = y + dy;
                    if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= gw || ny >= gh) {
                        continue;
                    }
                    const int c = ny * gw + nx;
                    const int p = cell[static_cast<std::size_t>(c)];
                    if (p < 0 || piece[static_cast<std::size_t>(p)] >= 0 ||
                        std::abs(depths[static_cast<std::size_t>(p)] - z) > kJump) {
                        continue;
                    }
                    piece[static_cast<std::size_t>(p)] = label;
                    queue.push_back(c);
                }
            }
        }
    }
    const int largest = *std::max_element(sizes.begin(), sizes.end());
    std::vector<Eigen::Vector3d> kept;
    kept.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (2 * sizes[static_cast<std::size_t>(piece[i])] >= largest) {
            kept.push_back(points[i]);
        }
    }
    points = std::move(kept);
}

/// The detections that repeat a better-scored one: a detector that finds an object twice (two
/// boxes of one label, or of two labels, over nearly the same pixels) would make two nodes of
/// it. Masks are compared where their boxes meet: the same label from 60 % overlap of the
/// union, another label from 85 %.
std::vector<bool> duplicateDetections(const std::vector<Detection>& detections) {
    std::vector<bool> out(detections.size(), false);
    std::vector<std::size_t> order(detections.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        order[i] = i;
    }
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return detections[a].score > detections[b].score;
    });
    std::vector<int> area(detections.size(), -1);
    auto areaOf = [&](std::size_t i) {
        if (area[i] < 0) {
            area[i] = detections[i].mask.empty() ? 0 : cv::countNonZero(detections[i].mask);
        }
        return area[i];
    };
    for (std::size_t x = 0; x < order.size(); ++x) {
        const std::size_t a = order[x];
        if (out[a]) {
            continue;
        }
        const Detection& A = detections[a];
        const cv::Rect ra(A.box.x, A.box.y, A.box.width, A.box.height);
        for (std::size_t y = x + 1; y < order.size(); ++y) {
            const std::size_t b = order[y];
            const Detection& B = detections[b];
            if (out[b] || A.mask.empty() || B.mask.size() != A.mask.size()) {
                continue;
            }
            const cv::Rect rb(B.box.x, B.box.y, B.box.width, B.box.height);
            const cv::Rect both = (ra & rb) & cv::Rect(0, 0, A.mask.cols, A.mask.rows);
            if (both.area() <= 0) {
                continue;
            }
            cv::Mat common;
            cv::bitwise_and(A.mask(both), B.mask(both), common);
            const int inter = cv::countNonZero(common);
            const int uni = areaOf(a) + areaOf(b) - inter;
            const double iou = uni > 0 ? static_cast<double>(inter) / uni : 0.0;
            if (iou > (A.label == B.label ? 0.6 : 0.85)) {
                out[b] = true;
            }
        }
    }
    return out;
}

double percentile(std::vector<double>& v, double p) {
    const auto k = static_cast<std::size_t>(std::clamp(p, 0.0, 1.0) * (v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

double overlap(double a0, double a1, double b0, double b1) {
    return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
}

/// Where a kind that stands on its base lies along (degrees from +x, 0 to 180) when what the
/// camera sees of it is markedly longer along the table than it is high: a bottle knocked
/// over, a book laid flat. Its length is the spread of its points along their main direction
/// on the table. Nullopt for one standing.
std::optional<double> lyingAlong(const std::vector<Eigen::Vector3d>& points, double height) {
    constexpr double kLowerThanLong = 0.6;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : points) {
        mean += p.head<2>();
    }
    mean /= static_cast<double>(points.size());
    Eigen::Matrix2d spread = Eigen::Matrix2d::Zero();
    for (const auto& p : points) {
        const Eigen::Vector2d d = p.head<2>() - mean;
        spread += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> axes(spread);
    const Eigen::Vector2d along = axes.eigenvectors().col(1); // the larger spread
    std::vector<double> reach;
    reach.reserve(points.size());
    for (const auto& p : points) {
        reach.push_back(along.dot(p.head<2>() - mean));
    }
    const double length = percentile(reach, 0.98) - percentile(reach, 0.02);
    if (!(height < kLowerThanLong * length)) {
        return std::nullopt;
    }
    double degrees = std::atan2(along.y(), along.x()) * 180.0 / M_PI;
    degrees = std::fmod(degrees + 360.0, 180.0);
    return std::round(degrees) >= 180.0 ? 0.0 : std::round(degrees);
}

std::string categoryOf(const std::string& label) {
    std::string out;
    for (char c : label) {
        out += (c == ' ' || c == '-') ? '_' : static_cast<char>(std::tolower(c));
    }
    return out;
}

constexpr double kSheet = 0.04; ///< m: as thin as a sheet, a mat or a towel, within the noise

/// The scene graph's node for what was seen: its id, kind, colour, state, where it is in the
/// image and in 3D, its size, and what perception measured of it (a handle, an open door's
/// panel, how far a drawer is out, whether it lies).
SceneNode nodeOf(const Seen& s, const KnowledgeBase& kb) {
    SceneNode n;
    n.id = s.id;
    n.category = s.category;
    n.color = s.color;
    n.state = s.state;
    n.box = s.imageBox;
    n.mask = "detection:" + std::to_string(s.detection);
    const Eigen::Vector3d c = s.box.centre();
    n.position = Position3{c.x(), c.y(), c.z()};
    n.size = extentToMm(s.box.size().x(), s.box.size().y(), s.box.size().z());
    if (!kb.knowsTerm(s.category)) {
        n.attributes["notice"] = "\"" + s.category +
                                 "\" is not in the knowledge base: taken for a generic "
                                 "graspable object";
    }
    if (s.handle) {
        n.handle = positionToMm(s.handle->x(), s.handle->y(), s.handle->z());
    }
    if (s.door) {
        const Eigen::Vector3d& lo = s.door->min();
        const Eigen::Vector3d& hi = s.door->max();
        n.door =
            Corners3{positionToMm(lo.x(), lo.y(), lo.z()), positionToMm(hi.x(), hi.y(), hi.z())};
    }
    if (s.state == PartState::Open && kb.isA(s.category, "slides")) {
        // How far it is pulled out: the tray seen in front of the furniture, its front
        // panel with it. A drawer stuck part way shows a shallow one.
        char opening[32];
        std::snprintf(opening, sizeof opening, "%.2f", s.box.size().x());
        n.attributes["opening"] = opening;
    }
    if (s.lyingAlong) { // its length's direction, for the fingers to close across it
        n.lyingAxis = static_cast<int>(*s.lyingAlong);
    }
    return n;
}

/// The relations among objects' boxes, phase by phase: which part belongs to which piece of
/// furniture, what rests on or in what, and then, pair by pair, what stands in front of,
/// beside or above what.
class BoxRelations {
public:
    BoxRelations(const std::vector<ObjectBox>& objects, const KnowledgeBase& kb,
                 const GeometricPerceptionOptions& o)
        : m_objects(objects)
        , m_kb(kb)
        , m_o(o)
        , m_support(objects.size(), -1)
        , m_whole(objects.size(), -1) {
        // Knowledge asked of every pair, looked up once per object.
        const std::size_t n = objects.size();
        m_container.resize(n);
        m_hinged.resize(n);
        m_slides.resize(n);
        m_openable.resize(n);
        m_openTop.resize(n);
        m_boxes.reserve(n);
        for (std::size_t i = 0; i < n; ++i) {
            const std::string& c = objects[i].category;
            m_container[i] = kb.isA(c, "container");
            m_hinged[i] = kb.isA(c, "hinged");
            m_slides[i] = kb.isA(c, "slides");
            m_openable[i] = kb.isA(c, "openable");
            m_openTop[i] = kb.isA(c, "open_top") && !m_openable[i];
            m_boxes.push_back({objects[i].min, objects[i].max});
        }
    }

    std::vector<SceneEdge> relate(const std::vector<SceneEdge>* supports,
                                  std::vector<std::string>* wholes) {
        findWholes();
        growWholes();
        if (wholes) {
            wholes->assign(m_objects.size(), std::string());
            for (std::size_t a = 0; a < m_objects.size(); ++a) {
                if (m_whole[a] >= 0) {
                    (*wholes)[a] = m_objects[static_cast<std::size_t>(m_whole[a])].id;
                }
            }
        }
        if (supports) {
            takeSupports(*supports);
        } else {
            for (std::size_t a = 0; a < m_objects.size(); ++a) {
                findSupport(a);
            }
        }
        reachDownToSupports();
        for (std::size_t a = 0; a < m_objects.size(); ++a) {
            for (std::size_t b = 0; b < m_objects.size(); ++b) {
                if (a != b && !related(a, b)) {
                    relatePair(a, b);
                }
            }
        }
        return std::move(m_edges);
    }

private:
    /// A drawer or a door flush with the front of a piece of furniture is part of it: the
    /// furniture reaches as far as its parts do (its own frame may show little below the bottom
    /// drawer), and a part is not in front of, beside or above what it belongs to.
    void findWholes() {
        for (std::size_t a = 0; a < m_objects.size(); ++a) {
            if (!m_kb.isA(m_objects[a].category, "furniture_part")) {
                continue;
            }
            const Box3& A = m_boxes[a];
            for (std::size_t b = 0; b < m_objects.size(); ++b) {
                const Box3& B = m_boxes[b];
                if (a == b || !m_kb.isA(m_objects[b].category, "furniture") ||
                    m_kb.isA(m_objects[b].category, "furniture_part")) {
                    continue;
                }
                // Within its width, not above its top, flush with its front or pulled out of it
                // (the furniture's own frame may show only above its drawers).
                const double out = m_slides[a] ? m_o.drawerTravel : 0.03;
                if (A.min.y() > B.min.y() - 0.02 && A.max.y() < B.max.y() + 0.02 &&
                    A.max.z() < B.max.z() + 0.02 && A.max.x() > B.min.x() - out &&
                    A.min.x() < B.max.x()) {
                    m_whole[a] = static_cast<int>(b);
                    break;
                }
            }
        }
    }

    void growWholes() {
        for (std::size_t a = 0; a < m_objects.size(); ++a) {
            if (m_whole[a] < 0) {
                continue;
            }
            Box3& B = m_boxes[static_cast<std::size_t>(m_whole[a])];
            B.min.y() = std::min(B.min.y(), m_boxes[a].min.y());
            B.max.y() = std::max(B.max.y(), m_boxes[a].max.y());
            B.min.z() = std::min(B.min.z(), m_boxes[a].min.z());
            // A drawer reaches into the carcass behind its front: a closed one to the back,
            // one pulled out as far back as the carcass is deep behind its front (the camera
            // sees the part pulled out, never the back of the tray).
            const double depth = B.max.x() - B.min.x();
            m_boxes[a].max.x() = std::max(
                m_boxes[a].max.x(),
                depth < 0.05        ? B.min.x() + 0.03
                : m_objects[a].open ? std::max(B.min.x() + 0.03, m_boxes[a].min.x() + depth - 0.02)
                                    : B.max.x() - 0.02);
        }
    }

    bool partOf(std::size_t a, std::size_t b) const {
        return m_whole[a] == static_cast<int>(b) || m_whole[b] == static_cast<int>(a);
    }

    /// How things rest is known (the simulator's true state): take it as given.
    void takeSupports(const std::vector<SceneEdge>& supports) {
        for (const SceneEdge& e : supports) {
            std::size_t from = m_objects.size(), to = m_objects.size();
            for (std::size_t i = 0; i < m_objects.size(); ++i) {
                from = m_objects[i].id == e.from ? i : from;
                to = m_objects[i].id == e.to ? i : to;
            }
            if (from < m_objects.size() && to < m_objects.size() &&
                (e.relation == Relation::On || e.relation == Relation::Inside)) {
                m_edges.push_back(e);
                m_support[from] = static_cast<int>(to);
            }
        }
    }

    /// Whether a's box lies within container b's.
    bool within(std::size_t a, std::size_t b) const {
        const Box3& A = m_boxes[a];
        const Box3& B = m_boxes[b];
        const Eigen::Vector3d ca = A.centre();
        // What a closed drawer or cupboard holds is out of sight.
        // A basket, a caddy or a tray holds what sticks out above its rim (a book stood in a
        // caddy, a bottle in a basket): from below the rim up, it is in.
        const bool below =
            A.max.z() < B.max.z() + 0.03 || (m_openTop[b] && A.min.z() < B.max.z() - 0.02 &&
                                             A.min.z() < B.min.z() + 0.5 * B.size().z());
        return m_container[b] && !(m_openable[b] && !m_objects[b].open) &&
               ca.x() > B.min.x() - 0.01 && ca.x() < B.max.x() + 0.01 &&
               ca.y() > B.min.y() - 0.01 && ca.y() < B.max.y() + 0.01 &&
               A.min.z() > B.min.z() - 0.02 && below && B.size().prod() > A.size().prod() &&
               // What is inside fits within the container's footprint: a table's top, which
               // has no height and so no volume, is never inside a deep basket on it.
               A.size().x() < B.size().x() + 0.02 && A.size().y() < B.size().y() + 0.02;
    }

    /// What a rests in (the smallest container it lies within), failing that on.
    void findSupport(std::size_t a) {
        int inside = -1;
        double bestVolume = 1e9;
        for (std::size_t b = 0; b < m_objects.size(); ++b) {
            if (a == b || !m_container[b]) {
                continue;
            }
            const double volume = m_boxes[b].size().prod();
            if (within(a, b) && volume < bestVolume) {
                inside = static_cast<int>(b);
                bestVolume = volume;
            }
        }
        if (inside >= 0) {
            m_edges.push_back({m_objects[a].id, Relation::Inside,
                               m_objects[static_cast<std::size_t>(inside)].id});
            m_support[a] = inside;
            return;
        }
        int on = sheetUnder(a, restsOnTop(a));
        if (on >= 0) {
            m_edges.push_back(
                {m_objects[a].id, Relation::On, m_objects[static_cast<std::size_t>(on)].id});
            m_support[a] = on;
        }
    }

    /// The highest top below a, or -1.
    int restsOnTop(std::size_t a) const {
        const Box3& A = m_boxes[a];
        const Eigen::Vector3d ca = A.centre();
        int on = -1;
        // Furniture stands on something however little of its foot shows (what stands in front
        // of it, or its drawers when they are not seen, hide it).
        const bool furniture = m_kb.isA(m_objects[a].category, "furniture") &&
                               !m_kb.isA(m_objects[a].category, "furniture_part");
        double bestGap = furniture ? std::max(m_o.restingGap, 0.25) : m_o.restingGap;
        for (std::size_t b = 0; b < m_objects.size(); ++b) {
            // A container does not rest on what it holds.
            if (a == b || within(b, a)) {
                continue;
            }
            const Box3& B = m_boxes[b];
            // Things rest on the highest top below them: the camera rarely sees an object's
            // very bottom (a sphere's lowest visible point is well above its contact), so the
            // gap allowed is generous; only a held object floats higher.
            const double gap = A.min.z() - B.max.z();
            const bool over = ca.x() > B.min.x() - 0.01 && ca.x() < B.max.x() + 0.01 &&
                              ca.y() > B.min.y() - 0.01 && ca.y() < B.max.y() + 0.01;
            // A sheet's noisy top may come out below the table's it lies on.
            const bool sheetOn = A.size().z() < kSheet && A.min.x() > B.min.x() &&
                                 A.max.x() < B.max.x() && A.min.y() > B.min.y() &&
                                 A.max.y() < B.max.y() && B.max.z() < A.max.z() + kSheet / 2;
            if (over && gap > -m_o.supportGap && gap <= bestGap &&
                (B.max.z() < A.max.z() || sheetOn)) {
                on = static_cast<int>(b);
                bestGap = gap;
            }
        }
        return on;
    }

    /// A sheet or a mat (a handover zone, a towel) lies on the table within the depth's noise
    /// of its top: what stands over it stands on it, however the noise ordered the two tops.
    int sheetUnder(std::size_t a, int on) const {
        const Box3& A = m_boxes[a];
        const Eigen::Vector3d ca = A.centre();
        for (std::size_t b = 0; on >= 0 && b < m_objects.size(); ++b) {
            const Box3& B = m_boxes[b];
            const Box3& S = m_boxes[static_cast<std::size_t>(on)];
            const bool over = ca.x() > B.min.x() && ca.x() < B.max.x() && ca.y() > B.min.y() &&
                              ca.y() < B.max.y();
            const bool lyingOn = B.min.x() > S.min.x() - 0.01 && B.max.x() < S.max.x() + 0.01 &&
                                 B.min.y() > S.min.y() - 0.01 && B.max.y() < S.max.y() + 0.01 &&
                                 std::abs(B.max.z() - S.max.z()) < kSheet;
            if (static_cast<int>(b) != on && b != a && !within(b, a) && over && lyingOn &&
                B.size().z() < kSheet && B.max.z() < A.max.z()) {
                on = static_cast<int>(b);
            }
        }
        return on;
    }

    bool related(std::size_t a, std::size_t b) const {
        return m_support[a] == static_cast<int>(b) || m_support[b] == static_cast<int>(a) ||
               partOf(a, b);
    }

    /// What rests on something reaches down to it: the camera seldom sees an object's bottom,
    /// and a box fitted to what shows would float over the support's neighbours.
    void reachDownToSupports() {
        for (std::size_t a = 0; a < m_objects.size(); ++a) {
            // A drawer hangs in its dresser: it rests on nothing, whatever lies below it.
            if (m_support[a] < 0 || m_whole[a] >= 0 ||
                m_kb.isA(m_objects[a].category, "furniture_part")) {
                continue;
            }
            const Box3& S = m_boxes[static_cast<std::size_t>(m_support[a])];
            const bool inside =
                std::any_of(m_edges.begin(), m_edges.end(), [&](const SceneEdge& e) {
                    return e.from == m_objects[a].id && e.relation == Relation::Inside;
                });
            m_boxes[a].min.z() =
                std::min(m_boxes[a].min.z(), inside ? S.min.z() + 0.01 : S.max.z());
        }
    }

    /// Whether a rests on b through a chain of supports and wholes.
    bool restsOn(std::size_t a, std::size_t b) const {
        int at = static_cast<int>(a);
        for (std::size_t hops = 0; at >= 0 && hops <= m_objects.size(); ++hops) {
            const auto i = static_cast<std::size_t>(at);
            at = m_support[i] >= 0 ? m_support[i] : m_whole[i];
            if (at == static_cast<int>(b)) {
                return true;
            }
        }
        return false;
    }

    /// Front, left and above between two objects that neither rest on nor belong to each other.
    void relatePair(std::size_t a, std::size_t b) {
        const Box3& A = m_boxes[a];
        const Box3& B = m_boxes[b];
        const double zOverlap = overlap(A.min.z(), A.max.z(), B.min.z(), B.max.z());
        const double yOverlap = overlap(A.min.y(), A.max.y(), B.min.y(), B.max.y());
        const double xOverlap = overlap(A.min.x(), A.max.x(), B.min.x(), B.max.x());
        const double narrower = std::min(A.size().y(), B.size().y());
        // At the same height: overlapping by more than a centimetre (what is flatter, a
        // towel or a tray, lies beside or in front of nothing a gripper must clear).
        const bool level = zOverlap > 0.01;
        // Front: nearer the robot (smaller x), overlapping in width and height, close by.
        const double xGap = B.min.x() - A.max.x();
        // What opens sweeps the space before it: a door its width, a drawer its travel.
        double reach = m_o.obstacleGap;
        if (m_hinged[b]) {
            reach = std::max(reach, B.size().y());
        } else if (m_slides[b]) {
            reach = std::max(reach, m_o.drawerTravel);
        }
        if (level && yOverlap > m_o.minOverlapFraction * narrower && xGap > -0.02 && xGap < reach &&
            A.centre().x() < B.min.x()) {
            m_edges.push_back({m_objects[a].id, Relation::Front, m_objects[b].id});
        }
        // Left: toward +y, side by side and close.
        const double yGap = A.min.y() - B.max.y();
        if (level && xOverlap > 0.0 && yGap > -0.01 && yGap < m_o.neighbourGap) {
            m_edges.push_back({m_objects[a].id, Relation::Left, m_objects[b].id});
        }
        // Above: over it without resting on it, directly or through what holds it (an
        // apple in a drawer of a dresser on the table), and not a drawer over its sibling.
        const double xyOverlap =
            xOverlap * yOverlap /
            std::max(1e-9, std::min(A.size().x() * A.size().y(), B.size().x() * B.size().y()));
        if (A.min.z() > B.max.z() + m_o.supportGap && xyOverlap > 0.3 && !restsOn(a, b) &&
            !(m_whole[a] >= 0 && m_whole[a] == m_whole[b])) {
            m_edges.push_back({m_objects[a].id, Relation::Above, m_objects[b].id});
        }
    }

    const std::vector<ObjectBox>& m_objects;
    const KnowledgeBase& m_kb;
    const GeometricPerceptionOptions& m_o;
    std::vector<char> m_container, m_hinged, m_slides, m_openable, m_openTop;
    std::vector<Box3> m_boxes;
    std::vector<int> m_support; ///< what each rests on or in, or -1
    std::vector<int> m_whole;   ///< the furniture each part belongs to, or -1
    std::vector<SceneEdge> m_edges;
};

} // namespace

std::vector<SceneEdge> relationsOfBoxes(const std::vector<ObjectBox>& objects,
                                        const KnowledgeBase& kb,
                                        const GeometricPerceptionOptions& o,
                                        const std::vector<SceneEdge>* supports,
                                        std::vector<std::string>* wholes) {
    return BoxRelations(objects, kb, o).relate(supports, wholes);
}

GeometricPerception::GeometricPerception(const KnowledgeBase& kb,
                                         GeometricPerceptionOptions options)
    : m_kb(kb)
    , m_options(options) {}

namespace {

/// The mask's samples on a grid in the base frame, the arm's pixels left out, and the main
/// surface kept of a graspable object; nullopt without depth enough to place it in 3D.
std::optional<Seen> sampled(const Frame& frame, const Detection& d, std::size_t di,
                            const KnowledgeBase& kb, const GeometricPerceptionOptions& o) {
    const CameraIntrinsics& k = frame.intrinsics;
    Seen s;
    s.detection = di;
    s.category = categoryOf(d.label);
    s.imageBox = d.box;
    int colored = 0;
    const int step = std::max(1, o.pixelStep);
    // The mask's samples on a grid, so that those on one surface can be told from those
    // across a jump in depth.
    const int gw = std::max(0, (d.box.width + step - 1) / step);
    const int gh = std::max(0, (d.box.height + step - 1) / step);
    std::vector<int> cell(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh), -1);
    std::vector<float> depths;
    for (int v = d.box.y; v < d.box.y + d.box.height; v += step) {
        for (int u = d.box.x; u < d.box.x + d.box.width; u += step) {
            if (v < 0 || u < 0 || v >= d.mask.rows || u >= d.mask.cols ||
                !d.mask.at<std::uint8_t>(v, u)) {
                continue;
            }
            // The arm in front of an object is not the object (a mask may take it in).
            if (v < frame.robotMask.rows && u < frame.robotMask.cols &&
                frame.robotMask.type() == CV_8UC1 && frame.robotMask.at<std::uint8_t>(v, u)) {
                continue;
            }
            if (!frame.rgb.empty()) {
                ++colored;
            }
            const float z = frame.depth.empty() ? 0.0f : frame.depth.at<float>(v, u);
            if (!(z > 0.0f)) {
                continue;
            }
            const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
            cell[static_cast<std::size_t>((v - d.box.y) / step) * static_cast<std::size_t>(gw) +
                 static_cast<std::size_t>((u - d.box.x) / step)] =
                static_cast<int>(s.points.size());
            s.points.push_back(frame.cameraToBase * (ray * static_cast<double>(z)));
            depths.push_back(z);
        }
    }
    if (o.keepMainSurface && kb.isA(s.category, "graspable") && !kb.isA(s.category, "openable")) {
        keepSurfaces(s.points, cell, depths, gw, gh);
    }
    if (s.points.size() < 3) {
        return std::nullopt; // no depth on this instance: it cannot be placed in 3D
    }
    s.color = colored ? surfaceColour(frame, d, step).name : std::string();
    return s;
}

/// From its points: a part's door and handle, the box, how a standing kind lies, and whether
/// a part is open.
void measure(Seen& s, const KnowledgeBase& kb) {
    if (kb.isA(s.category, "openable")) {
        if (kb.isA(s.category, "hinged")) {
            s.door = takeOpenDoor(s.points);
        }
        s.handle = takeHandle(s.points);
    }
    for (int axis = 0; axis < 3; ++axis) {
        std::vector<double> values;
        values.reserve(s.points.size());
        for (const auto& p : s.points) {
            values.push_back(p[axis]);
        }
        s.box.min[axis] = percentile(values, 0.02);
        s.box.max[axis] = percentile(values, 0.98);
    }
    if (kb.isA(s.category, "stands") && !kb.isA(s.category, "openable")) {
        s.lyingAlong = lyingAlong(s.points, s.box.size().z());
    }
    if (!kb.isA(s.category, "openable")) {
        return;
    }
    // Seen open, a part shows its inside: points behind its front, between its sides, below
    // its top. Closed, only the front, the top and the outer sides show.
    int inside = 0;
    for (const auto& p : s.points) {
        inside += (p.x() > s.box.min.x() + 0.03 && p.y() > s.box.min.y() + 0.03 &&
                   p.y() < s.box.max.y() - 0.03 && p.z() < s.box.max.z() - 0.03)
                      ? 1
                      : 0;
    }
    bool open = inside > 0.15 * static_cast<double>(s.points.size());
    if (kb.isA(s.category, "slides")) {
        // A closed drawer shows only its front panel; an open one its tray, deep in x.
        open = s.box.size().x() > 0.06;
    }
    s.state = open || s.door ? PartState::Open : PartState::Closed;
}

/// A closed container hides what it holds: an object seen behind a part's front, within its
/// width and height, says the part is open, however little of its inside shows around what
/// fills it (two bowls in a cabinet).
void openWhereSomethingShowsBehind(std::vector<Seen>& seen, const KnowledgeBase& kb) {
    for (auto& part : seen) {
        if (part.state != PartState::Closed || !kb.isA(part.category, "container")) {
            continue;
        }
        for (const auto& other : seen) {
            if (&other == &part || kb.isA(other.category, "furniture_part") ||
                !kb.isA(other.category, "graspable")) {
                continue;
            }
            const Eigen::Vector3d c = other.box.centre();
            if (c.x() > part.box.min.x() + 0.02 && c.x() < part.box.min.x() + 0.6 &&
                c.y() > part.box.min.y() + 0.01 && c.y() < part.box.max.y() - 0.01 &&
                c.z() > part.box.min.z() + 0.01 && c.z() < part.box.max.z() - 0.01) {
                part.state = PartState::Open;
                break;
            }
        }
    }
}

/// Ids: kept from the last frame where an object of the same category was seen at the same
/// place (the nearest first, so two identical bowls never swap), failing that where one of the
/// same category and colour was seen (a drawer slid out, an object moved by a step); new ones
/// read "drawer", or "drawer_blue" when there are several.
class IdKeeper {
public:
    IdKeeper(const KnowledgeBase& kb, const SceneGraph& previous, std::vector<Seen>& seen)
        : m_kb(kb)
        , m_previous(previous)
        , m_seen(seen)
        , m_assigned(seen.size(), false) {}

    void assign() {
        reuse(within(0.05)); // at the same place
        // Where it was first, its colour second: a drawer opened shows its inside and may
        // change colour name, and three drawers alike in colour must not trade ids when one
        // does (the top drawer would become the one its old colour named).
        const auto near = within(0.15);
        reuse([&](const SceneNode& n, const Seen& s) { return slid(n, s) && atItsLevel(n, s); });
        reuse([&](const SceneNode& n, const Seen& s) { return sameColour(n, s) && near(n, s); });
        reuse(near);
        // Moved by the robot: its colour follows it.
        reuse([&](const SceneNode& n, const Seen& s) {
            return sameColour(n, s) && atItsLevel(n, s);
        });
        lastOfItsKind();
        newIds();
    }

private:
    /// A drawer is where it was when it is in the same lane: it slides along x, so how far it
    /// came out says nothing of which drawer it is (a box of a strip or of two drawers merged,
    /// nearer in x, took the id of the drawer opened next).
    double distance(const SceneNode& n, const Seen& s) const {
        if (!n.position) {
            return 1e9;
        }
        Eigen::Vector3d d =
            Eigen::Vector3d(n.position->x, n.position->y, n.position->z) - s.box.centre();
        if (m_kb.isA(s.category, "slides")) {
            d.x() = 0.0;
        }
        return d.norm();
    }

    /// A drawer slides along its own axis only: it keeps its height, and its handle's. Handles
    /// or boxes a drawer's height apart are two drawers, however near they come out (the
    /// middle drawer, seen while the top one is missed, took the top one's id and colour;
    /// opened under the open top one, it took the top one's id again, and "the top drawer"
    /// named it).
    bool atItsLevel(const SceneNode& n, const Seen& s) const {
        if (!m_kb.isA(s.category, "slides")) {
            return true;
        }
        const auto handle = nodeHandle(n);
        if (s.handle && handle) {
            return std::abs((*handle)[2] - s.handle->z()) < 0.03;
        }
        // A handle's height is the drawer's surer than a box's (a box of two drawers merged).
        const double was = handle ? (*handle)[2] : n.position ? n.position->z : 0.0;
        const double is = s.handle ? s.handle->z() : s.box.centre().z();
        return (!handle && !n.position) || std::abs(was - is) < 0.04;
    }

    /// Near enough to be where it was, at its level.
    struct Near {
        const IdKeeper* keeper;
        double limit;
        bool operator()(const SceneNode& n, const Seen& s) const {
            return keeper->distance(n, s) < limit && keeper->atItsLevel(n, s);
        }
    };
    Near within(double limit) const { return {this, limit}; }

    static bool sameColour(const SceneNode& n, const Seen& s) {
        return !s.color.empty() && n.color == s.color;
    }

    /// A drawer slides along its own axis (toward and away from the robot) only: one seen at a
    /// drawer's height and across, nearer or farther, is that drawer pulled out or pushed in,
    /// whatever colour its inside reads and wherever a noisy neighbour's box lands. Its handle
    /// says so best: a box fitted to an opened drawer takes in its floor, and one of a drawer
    /// half hidden below it is a sliver.
    bool slid(const SceneNode& n, const Seen& s) const {
        if (!n.position || !m_kb.isA(s.category, "slides")) {
            return false;
        }
        const auto handle = nodeHandle(n);
        if (s.handle && handle) {
            const auto [x, y, z] = *handle;
            return std::abs(y - s.handle->y()) < 0.03 && std::abs(z - s.handle->z()) < 0.03 &&
                   std::abs(x - s.handle->x()) < 0.4;
        }
        const Eigen::Vector3d c = s.box.centre();
        return std::abs(n.position->y - c.y()) < 0.04 && std::abs(n.position->z - c.z()) < 0.04 &&
               std::abs(n.position->x - c.x()) < 0.4;
    }

    /// Each pass pairs the nearest first: a bowl still where it was keeps its id before a twin
    /// seen farther off (just found in the drawer above) can take it.
    template <class Matches>
    void reuse(Matches matches) {
        std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
        for (std::size_t i = 0; i < m_seen.size(); ++i) {
            for (std::size_t j = 0; j < m_previous.nodes.size() && !m_assigned[i]; ++j) {
                const SceneNode& n = m_previous.nodes[j];
                if (!m_taken.count(n.id) && n.category == m_seen[i].category &&
                    matches(n, m_seen[i])) {
                    pairs.emplace_back(distance(n, m_seen[i]), i, j);
                }
            }
        }
        std::stable_sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) {
            return std::get<0>(a) < std::get<0>(b);
        });
        for (const auto& [d, i, j] : pairs) {
            const std::string& id = m_previous.nodes[j].id;
            if (!m_assigned[i] && !m_taken.count(id)) {
                m_seen[i].id = id;
                m_taken.insert(id);
                m_assigned[i] = true;
            }
        }
    }

    /// Whether an object was last seen inside what is closed now: it is still in there.
    bool shutIn(const std::string& id) const {
        for (const auto& e : m_previous.edges) {
            if (e.from != id || e.relation != Relation::Inside) {
                continue;
            }
            for (const auto& c : m_seen) {
                if (c.id == e.to && c.state == PartState::Closed) {
                    return true;
                }
            }
        }
        return false;
    }

    /// Moved and seen in another light (a colour name is not stable across shading): the one
    /// object of its category left unaccounted for is the one id of it left over.
    void lastOfItsKind() {
        for (std::size_t i = 0; i < m_seen.size(); ++i) {
            if (m_assigned[i]) {
                continue;
            }
            const auto unassigned = std::count_if(m_seen.begin(), m_seen.end(), [&](const Seen& o) {
                return o.category == m_seen[i].category && !m_assigned[&o - m_seen.data()];
            });
            std::vector<std::string> free;
            for (const auto& n : m_previous.nodes) {
                if (n.category == m_seen[i].category && !m_taken.count(n.id) && !shutIn(n.id) &&
                    atItsLevel(n, m_seen[i])) {
                    free.push_back(n.id);
                }
            }
            if (unassigned == 1 && free.size() == 1) {
                m_seen[i].id = free.front();
                m_taken.insert(free.front());
                m_assigned[i] = true;
            }
        }
    }

    void newIds() {
        std::set<std::string> everUsed = m_taken;
        for (const auto& n : m_previous.nodes) {
            everUsed.insert(n.id);
        }
        for (std::size_t i = 0; i < m_seen.size(); ++i) {
            if (m_assigned[i]) {
                continue;
            }
            auto& s = m_seen[i];
            const bool several =
                std::count_if(m_seen.begin(), m_seen.end(),
                              [&](const Seen& o) { return o.category == s.category; }) > 1 ||
                std::any_of(m_previous.nodes.begin(), m_previous.nodes.end(),
                            [&](const SceneNode& n) { return n.category == s.category; });
            const std::string base =
                several && !s.color.empty() ? s.category + "_" + s.color : s.category;
            std::string id = base;
            for (int n = 2; everUsed.count(id); ++n) {
                id = base + "_" + std::to_string(n);
            }
            s.id = id;
            everUsed.insert(id);
        }
    }

    const KnowledgeBase& m_kb;
    const SceneGraph& m_previous;
    std::vector<Seen>& m_seen;
    std::set<std::string> m_taken;
    std::vector<bool> m_assigned;
};

/// The graph of what was seen: a node each, the relations of their boxes, and the furniture
/// each part belongs to.
SceneGraph graphOf(const std::vector<Seen>& seen, const KnowledgeBase& kb,
                   const GeometricPerceptionOptions& o, const SceneGraph& previous) {
    SceneGraph g;
    std::vector<ObjectBox> boxes;
    boxes.reserve(seen.size());
    for (const Seen& s : seen) {
        g.nodes.push_back(nodeOf(s, kb));
        boxes.push_back({s.id, s.category, s.box.min, s.box.max, s.state == PartState::Open});
    }
    std::vector<std::string> wholes;
    g.edges = relationsOfBoxes(boxes, kb, o, nullptr, &wholes);
    // A drawer belongs to its dresser: said as an attribute (no relation says "part of"), and
    // remembered while the dresser is in view (a drawer pulled far out, half hidden by the one
    // above it, may not show where it joins).
    for (std::size_t i = 0; i < g.nodes.size(); ++i) {
        std::string whole = wholes[i];
        if (whole.empty()) {
            const SceneNode* before = previous.node(g.nodes[i].id);
            if (before) {
                const auto it = before->attributes.find("part_of");
                if (it != before->attributes.end() && g.contains(it->second)) {
                    whole = it->second;
                }
            }
        }
        if (!whole.empty()) {
            g.nodes[i].attributes["part_of"] = whole;
        }
    }
    return g;
}

} // namespace

SceneGraph GeometricPerception::perceive(const Frame& frame,
                                         const std::vector<Detection>& detections,
                                         const std::string& /*goal*/) {
    const std::vector<bool> duplicate = duplicateDetections(detections);
    std::vector<Seen> seen;
    for (std::size_t di = 0; di < detections.size(); ++di) {
        if (duplicate[di]) {
            continue;
        }
        if (auto s = sampled(frame, detections[di], di, m_kb, m_options)) {
            measure(*s, m_kb);
            seen.push_back(std::move(*s));
        }
    }
    settleStripStates(seen, m_kb);
    openWhereSomethingShowsBehind(seen, m_kb);
    IdKeeper(m_kb, m_previous, seen).assign();
    SceneGraph g = graphOf(seen, m_kb, m_options, m_previous);
    // Ids outlive sight: an object out of view (held, in a closed drawer) keeps its id for when
    // it is seen again, so another of its kind cannot take it.
    SceneGraph known = g;
    for (auto& n : m_previous.nodes) {
        if (!known.contains(n.id)) {
            for (const auto& e : m_previous.edges) {
                if (e.from == n.id &&
                    (e.relation == Relation::Inside || e.relation == Relation::On)) {
                    known.edges.push_back(e);
                }
            }
            known.nodes.push_back(std::move(n));
        }
    }
    m_previous = std::move(known);
    return g;
}

} // namespace evlm
