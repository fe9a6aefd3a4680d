#include "engine/belief.h"

#include "engine/knowledgebase.h"
#include "engine/offline/surfacecolour.h"
#include "engine/placespot.h"
#include "engine/unexplained.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>

namespace evlm {

namespace {

/// m: how far a depth reading may lie past where a ray leaves a box and still end in it (the
/// D435's noise at the tabletop is 3.5 mm).
constexpr double kExitTolerance = 0.008;
/// m: a reading this much nearer than where a ray enters a box is something in front of it.
constexpr double kFrontMargin = 0.02;
/// Rays a view needs through a place before it says anything of it.
constexpr int kMinRays = 12;
/// m: an object this thin hardly shows in the depth above what it lies on.
constexpr double kFlat = 0.035;
/// Failed GRASPs of an object no frame shows meanwhile, after which it is not believed there.
constexpr int kGraspsOnNothing = 2;

/// Where a ray from the camera enters and leaves an axis-aligned box, in metres along the
/// camera's optical axis (the ray's direction has z = 1 in the camera's frame).
std::optional<std::pair<double, double>> crossing(const Eigen::Vector3d& origin,
                                                  const Eigen::Vector3d& direction,
                                                  const Eigen::Vector3d& lo,
                                                  const Eigen::Vector3d& hi) {
    double t0 = 0.0;
    double t1 = 1e9;
    for (int a = 0; a < 3; ++a) {
        if (std::abs(direction[a]) < 1e-12) {
            if (origin[a] < lo[a] || origin[a] > hi[a]) {
                return std::nullopt;
            }
            continue;
        }
        double ta = (lo[a] - origin[a]) / direction[a];
        double tb = (hi[a] - origin[a]) / direction[a];
        if (ta > tb) {
            std::swap(ta, tb);
        }
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) {
            return std::nullopt;
        }
    }
    return std::pair{t0, t1};
}

std::string supportIn(const SceneGraph& g, const std::string& id, Relation& relation) {
    for (const auto& e : g.edges) {
        if (e.from == id && (e.relation == Relation::On || e.relation == Relation::Inside)) {
            relation = e.relation;
            return e.to;
        }
    }
    return {};
}

} // namespace

double Track::confidence() const {
    const int views = detections + missesInView;
    return views > 0 ? static_cast<double>(detections) / views : 0.0;
}

std::string_view nameOf(PlaceView view) {
    switch (view) {
    case PlaceView::OutOfView:
        return "out_of_view";
    case PlaceView::Hidden:
        return "hidden";
    case PlaceView::Occupied:
        return "occupied";
    case PlaceView::Empty:
        return "empty";
    }
    return "out_of_view";
}

cv::Rect imageFootprint(const Frame& frame, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    const CameraIntrinsics& k = frame.intrinsics;
    if (k.fx <= 0 || k.fy <= 0 || frame.depth.empty()) {
        return {};
    }
    // The corners' projections.
    const Eigen::Isometry3d baseToCamera = frame.cameraToBase.inverse();
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d p((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(),
                                (c & 4) ? hi.z() : lo.z());
        const Eigen::Vector3d q = baseToCamera * p;
        if (q.z() <= 0.05) {
            return {}; // behind the camera or too near it
        }
        const double u = k.fx * q.x() / q.z() + k.cx;
        const double v = k.fy * q.y() / q.z() + k.cy;
        u0 = std::min(u0, u), u1 = std::max(u1, u);
        v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    const int cols = frame.depth.cols;
    const int rows = frame.depth.rows;
    if (!std::isfinite(u0) || !std::isfinite(u1) || !std::isfinite(v0) || !std::isfinite(v1)) {
        return {};
    }
    // Clamped while still doubles: a far node's corners may project anywhere.
    auto clampTo = [](double x, int hi) {
        return static_cast<int>(std::clamp(x, -1.0, static_cast<double>(hi) + 1.0));
    };
    const int ua = std::max(0, clampTo(std::floor(u0), cols));
    const int ub = std::min(cols - 1, clampTo(std::ceil(u1), cols));
    const int va = std::max(0, clampTo(std::floor(v0), rows));
    const int vb = std::min(rows - 1, clampTo(std::ceil(v1), rows));
    if (ua > ub || va > vb) {
        return {};
    }
    return {ua, va, ub - ua + 1, vb - va + 1};
}

PlaceView viewOfPlace(const Frame& frame, const Eigen::Vector3d& centre,
                      const Eigen::Vector3d& size) {
    const CameraIntrinsics& k = frame.intrinsics;
    if (frame.depth.empty() || frame.depth.type() != CV_32FC1 || k.fx <= 0 || k.fy <= 0) {
        return PlaceView::OutOfView;
    }
    // The box, its bottom left out: the support it stands on shows there whether or not the
    // object does. Sides a little in: a neighbour's edge is not the object.
    const Eigen::Vector3d half = size.cwiseMax(Eigen::Vector3d::Constant(0.01)) / 2.0;
    Eigen::Vector3d lo = centre - half;
    Eigen::Vector3d hi = centre + half;
    lo.z() += std::min(0.025, 0.5 * size.z());
    for (int a = 0; a < 2; ++a) {
        const double in = std::min(0.01, 0.2 * size[a]);
        lo[a] += in;
        hi[a] -= in;
    }
    const cv::Rect footprint = imageFootprint(frame, lo, hi);
    if (footprint.empty()) {
        return PlaceView::OutOfView;
    }
    const int ua = footprint.x, ub = footprint.x + footprint.width - 1;
    const int va = footprint.y, vb = footprint.y + footprint.height - 1;
    const int cols = frame.depth.cols;
    const int rows = frame.depth.rows;
    const double area = static_cast<double>(ub - ua + 1) * (vb - va + 1);
    const int step = std::max(1, static_cast<int>(std::sqrt(area / 900.0)));
    const bool masked = frame.robotMask.type() == CV_8UC1 && frame.robotMask.rows == rows &&
                        frame.robotMask.cols == cols;
    const Eigen::Vector3d origin = frame.cameraToBase.translation();
    const Eigen::Matrix3d rotation = frame.cameraToBase.linear();
    int hidden = 0, occupied = 0, through = 0;
    for (int v = va; v <= vb; v += step) {
        for (int u = ua; u <= ub; u += step) {
            const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
            const auto cross = crossing(origin, rotation * ray, lo, hi);
            if (!cross) {
                continue;
            }
            if (masked && frame.robotMask.at<std::uint8_t>(v, u)) {
                ++hidden; // the arm stands in front of it
                continue;
            }
            const float z = frame.depth.at<float>(v, u);
            if (!(z > 0.0f)) {
                continue; // no reading: no evidence
            }
            if (z < cross->first - kFrontMargin) {
                ++hidden;
            } else if (z <= cross->second + kExitTolerance) {
                ++occupied;
            } else {
                ++through;
            }
        }
    }
    const int rays = hidden + occupied + through;
    if (rays < kMinRays) {
        return PlaceView::OutOfView;
    }
    if (through >= 0.6 * rays) {
        return PlaceView::Empty;
    }
    if (hidden >= 0.5 * rays) {
        return PlaceView::Hidden;
    }
    return PlaceView::Occupied;
}

namespace {

/// Whether the top of a box at `centre` of `size` shows `colour` in the frame's image.
bool colourShowsAt(const Frame& frame, const Eigen::Vector3d& centre, const Eigen::Vector3d& size,
                   const std::string& colour) {
    const CameraIntrinsics& k = frame.intrinsics;
    if (colour.empty() || frame.rgb.empty() || frame.rgb.type() != CV_8UC3 || k.fx <= 0 ||
        k.fy <= 0) {
        return false;
    }
    // Its top, a quarter in from each edge (a neighbour's rim, a noisy box).
    const Eigen::Isometry3d baseToCamera = frame.cameraToBase.inverse();
    std::vector<cv::Point> corners;
    for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        const Eigen::Vector3d p =
            centre + Eigen::Vector3d(0.25 * sx * size.x(), 0.25 * sy * size.y(), size.z() / 2);
        const Eigen::Vector3d q = baseToCamera * p;
        if (q.z() <= 0.05) {
            return false;
        }
        const double u = k.fx * q.x() / q.z() + k.cx, v = k.fy * q.y() / q.z() + k.cy;
        if (!(std::abs(u) < 1e5) || !(std::abs(v) < 1e5)) {
            return false;
        }
        corners.emplace_back(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
    }
    Detection d;
    d.mask = cv::Mat::zeros(frame.rgb.rows, frame.rgb.cols, CV_8UC1);
    cv::fillConvexPoly(d.mask, corners, cv::Scalar(255));
    const cv::Rect r = cv::boundingRect(d.mask);
    if (r.area() < 30) {
        return false; // too little of it in the image to tell
    }
    d.box = {r.x, r.y, r.width, r.height};
    const SurfaceColour seen =
        surfaceColour(frame, d, std::max(1, static_cast<int>(std::sqrt(r.area() / 900.0))));
    return seen.name == colour && seen.confidence >= 0.5;
}

} // namespace

Belief::Belief(const KnowledgeBase& kb)
    : m_kb(kb) {}

void Belief::reset() {
    m_tracks.clear();
    m_doubts.clear();
    m_alias.clear();
    m_perceived.clear();
    m_seen = {};
    m_held.clear();
    m_wasHeld.clear();
    m_frame = 0;
}

bool Belief::isRemembered(const SceneNode& node) {
    return node.attributes.count("seen") > 0;
}

int Belief::lastSeenOf(const SceneNode& node) {
    const auto it = node.attributes.find("last_seen");
    if (it == node.attributes.end()) {
        return 0;
    }
    try {
        return std::stoi(it->second);
    } catch (const std::exception&) {
        return 0; // an operator's or a VLM's text: no frame
    }
}

std::string Belief::heldByMissed(const SceneNode& n, const SceneGraph& graph,
                                 Relation& relation) const {
    // Furniture and its parts stand on the floor or hang on their whole: never on an object.
    if (!n.position || m_kb.isA(n.category, "furniture") ||
        m_kb.isA(n.category, "furniture_part")) {
        return {};
    }
    // The smallest believed container or support this frame missed whose box holds the
    // object's centre: an apple seen in an open drawer the detector did not find this time.
    // Never what the object itself holds (an apple put into a drawer that then closed).
    std::string best;
    double bestVolume = 1e9;
    for (const auto& [id, t] : m_tracks) {
        if (graph.contains(id) || !t.believed || !t.node.position || id == n.id ||
            restsOn(id, n.id)) {
            continue;
        }
        const auto size = nodeSize(t.node);
        if (!size) {
            continue;
        }
        const Position3& c = *t.node.position;
        const Position3& p = *n.position;
        const bool within =
            std::abs(p.x - c.x) < (*size)[0] / 2 && std::abs(p.y - c.y) < (*size)[1] / 2;
        const double top = c.z + (*size)[2] / 2;
        const bool inside = within && m_kb.isA(t.node.category, "container") &&
                            t.node.state != PartState::Closed && p.z > c.z - (*size)[2] / 2 &&
                            p.z < top;
        const bool on = within && !inside && p.z >= top && p.z < top + 0.15;
        const double volume = (*size)[0] * (*size)[1] * std::max(0.01, (*size)[2]);
        if ((inside || on) && volume < bestVolume) {
            best = id;
            bestVolume = volume;
            relation = inside ? Relation::Inside : Relation::On;
        }
    }
    return best;
}

bool Belief::seenBefore(const SceneNode& n) const {
    return n.position && std::any_of(m_doubts.begin(), m_doubts.end(), [&](const Doubt& d) {
               if (!d.node.position || d.node.category != n.category) {
                   return false;
               }
               const Position3& p = *d.node.position;
               return d.node.id == n.id || std::hypot(n.position->x - p.x, n.position->y - p.y,
                                                      n.position->z - p.z) < 0.08;
           });
}

Eigen::Vector3d Belief::centreOf(const Track& t) {
    return t.node.position
               ? Eigen::Vector3d(t.node.position->x, t.node.position->y, t.node.position->z)
               : Eigen::Vector3d::Zero();
}

Eigen::Vector3d Belief::sizeOf(const Track& t) {
    // Without a size (a VLM's graph, an operator's node): a small object's.
    const Point3 size = nodeSize(t.node).value_or(Point3{0.06, 0.06, 0.06});
    return {size[0], size[1], size[2]};
}

bool Belief::farFrom(const SceneNode& n, const Track& t) {
    if (!n.position || !t.node.position) {
        return false;
    }
    const Eigen::Vector3d size = sizeOf(t);
    const double limit = std::max(0.10, 0.75 * std::max(size.x(), size.y()));
    return (Eigen::Vector3d(n.position->x, n.position->y, n.position->z) - centreOf(t)).norm() >=
           limit;
}

bool Belief::restsOn(const std::string& id, const std::string& below) const {
    std::string at = id;
    for (int depth = 0; depth < 16; ++depth) { // a chain of supports, cut short of any cycle
        const auto it = m_tracks.find(at);
        if (it == m_tracks.end() || it->second.support.empty()) {
            return false;
        }
        at = it->second.support;
        if (at == below) {
            return true;
        }
    }
    return false;
}

bool Belief::renamedNearby(const SceneGraph& g, const Track& t) const {
    if (!t.node.position) {
        return false;
    }
    // A track seen once under a label the detector then gives up (tape called a tablecloth
    // for one frame) is renamed by any movable object seen where it stood.
    const bool once = t.detections <= 1 && movable(t.node.category);
    for (const auto& n : g.nodes) {
        if (!n.position || n.id == t.node.id || isRemembered(n)) {
            continue;
        }
        const bool same = n.category == t.node.category;
        if (!same && !(once && movable(n.category))) {
            continue;
        }
        const double d =
            std::hypot(n.position->x - t.node.position->x, n.position->y - t.node.position->y,
                       n.position->z - t.node.position->z);
        if (d < (same ? 0.08 : 0.04)) {
            return true;
        }
    }
    return false;
}

bool Belief::explainUnseen(Track& t, const SceneGraph& g, const Frame& frame,
                           const std::string& held, const std::optional<BeliefStep>& last) {
    const std::string& id = t.node.id;
    const SceneNode* container = g.node(t.support);
    if (t.relation == Relation::Inside && container && container->state == PartState::Closed) {
        t.keptBecause = "inside " + t.support + ", which is closed";
        return true;
    }
    // What stands on or in the held object travels with it, out of view or not.
    std::string below = t.support;
    for (int depth = 0; depth < 8 && !below.empty() && !held.empty(); ++depth) {
        if (below == held) {
            t.keptBecause = "on " + held + ", which the gripper holds";
            return true;
        }
        const auto up = m_tracks.find(below);
        below = up == m_tracks.end() ? std::string() : up->second.support;
    }
    const bool renamed = renamedNearby(g, t);
    // A GRASP of it just failed: it is where it was, seen or not (the detector missing it is
    // no evidence that it moved), unless its place is seen empty (a detector's box of nothing
    // on the bare table, which the gripper closes on nothing every time).
    // Twice, with no frame showing it, is evidence enough that nothing is there.
    const bool graspFailed = last && !last->succeeded && last->step.primitive == Primitive::Grasp &&
                             last->step.object.id == id;
    // Not while something stands between the camera and its place (a drawer under an open one):
    // there the detector could not have shown it, and fingers closing on nothing twice is as
    // likely a slip as a phantom.
    const bool hidden = graspFailed && !frame.depth.empty() && t.node.position &&
                        viewOfPlace(frame, centreOf(t), sizeOf(t)) == PlaceView::Hidden;
    if (graspFailed && !hidden && ++t.graspsFailedUnseen >= kGraspsOnNothing) {
        return false;
    }
    if (graspFailed && !renamed &&
        (frame.depth.empty() || !t.node.position ||
         viewOfPlace(frame, centreOf(t), sizeOf(t)) != PlaceView::Empty)) {
        t.keptBecause = "the GRASP of it failed; it is where it was";
        return true;
    }
    // Furniture and its parts do not walk away: a drawer the detector missed in this frame is
    // still where it was, so "the middle drawer" keeps meaning the middle one of three.
    if ((m_kb.isA(t.node.category, "furniture") || m_kb.isA(t.node.category, "furniture_part")) &&
        !renamed) {
        t.keptBecause = "furniture stays where it was";
        return true;
    }
    if (frame.depth.empty() || renamed) {
        return false;
    }
    // Put on a top the camera sees bare (a PLACE let go off a plate, and the object fell out
    // of view): not there. Inside a container the camera may not see the floor it stands on.
    if (t.placedUnseen && t.relation == Relation::On && t.node.position &&
        viewOfPlace(frame, centreOf(t), sizeOf(t)) == PlaceView::Empty) {
        return false;
    }
    if (t.placedUnseen) {
        t.keptBecause = "put " + std::string(t.relation == Relation::Inside ? "in " : "on ") +
                        t.support + " where the camera does not see";
        return true;
    }
    if (!t.node.position) {
        return false;
    }
    // Seen once and not in the very next view: nothing confirms it was there (a detector's
    // box of nothing); a real object is found again when its place shows.
    const bool unconfirmed = t.detections <= 1 && t.lastSeen == m_frame - 1;
    // Missed by the detector where its place still shows it: kept, or a doubt when nothing
    // confirmed it.
    const auto missed = [&](const char* because) {
        ++t.missesInView;
        if (unconfirmed) {
            m_doubts.push_back({t.node, t.support, t.relation, m_frame, 0});
            return false;
        }
        t.keptBecause = because;
        return true;
    };
    switch (viewOfPlace(frame, centreOf(t), sizeOf(t))) {
    case PlaceView::Empty:
        // A flat object's few millimetres are lost in the depth's noise: its colour, where it
        // differs from what it lies on, still shows it there (the plate "nowhere to be seen").
        if (sizeOf(t).z() < kFlat && t.node.color != supportColour(t) &&
            colourShowsAt(frame, centreOf(t), sizeOf(t), t.node.color)) {
            return missed("missed by the detector; its colour still shows where it lay");
        }
        return false; // its place is seen empty: it is gone
    case PlaceView::Hidden:
        t.keptBecause = "hidden behind something nearer the camera";
        return true;
    case PlaceView::OutOfView:
        t.keptBecause = "its place is out of the camera's view";
        return true;
    case PlaceView::Occupied:
        return missed("missed by the detector; its place still shows something");
    }
    return false;
}

std::string Belief::supportColour(const Track& t) const {
    const auto it = m_tracks.find(t.support);
    return it == m_tracks.end() ? std::string() : it->second.node.color;
}

bool Belief::movable(const std::string& category) const {
    return m_kb.isA(category, "graspable") && !m_kb.isA(category, "furniture") &&
           !m_kb.isA(category, "furniture_part");
}

namespace {

/// Intersection over union of two nodes' image boxes; 0 without both.
double imageOverlap(const SceneNode& a, const SceneNode& b) {
    if (!a.box || !b.box) {
        return 0.0;
    }
    const int x0 = std::max(a.box->x, b.box->x), y0 = std::max(a.box->y, b.box->y);
    const int x1 = std::min(a.box->x + a.box->width, b.box->x + b.box->width);
    const int y1 = std::min(a.box->y + a.box->height, b.box->y + b.box->height);
    const double inter = std::max(0, x1 - x0) * static_cast<double>(std::max(0, y1 - y0));
    const double uni = static_cast<double>(a.box->width) * a.box->height +
                       static_cast<double>(b.box->width) * b.box->height - inter;
    return uni > 0 ? inter / uni : 0.0;
}

} // namespace

namespace {

/// The node `from` and its edges under the id `to`.
void renameIn(SceneGraph& g, const std::string& from, const std::string& to) {
    for (auto& n : g.nodes) {
        n.id = n.id == from ? to : n.id;
    }
    for (auto& e : g.edges) {
        e.from = e.from == from ? to : e.from;
        e.to = e.to == from ? to : e.to;
    }
}

/// Each node `from` under the id `to`, all at once: two ids swapped are swapped back together.
template <typename Rename>
void renameAllAtOnce(SceneGraph& g, const std::map<std::string, std::string>& renames,
                     Rename rename) {
    for (const auto& [from, to] : renames) {
        rename(g, from, "\x01" + to);
    }
    for (const auto& [from, to] : renames) {
        rename(g, "\x01" + to, to);
    }
}

} // namespace

std::string Belief::freshId(const SceneGraph& g, const std::string& id) const {
    // Lettered, where perception numbers its own ("bowl_2"): an id the belief gives is never
    // one perception gives another object later.
    std::string fresh;
    for (char k = 'b'; fresh.empty() || m_tracks.count(fresh) || g.contains(fresh); ++k) {
        fresh = k <= 'z' ? id + "_" + k : fresh + "_b";
    }
    return fresh;
}

void Belief::alias(SceneGraph& g, const std::string& id, const std::string& to) {
    // The perception id behind the node: an alias already given, or the id itself.
    std::string perceived = id;
    for (const auto& [from, track] : m_alias) {
        if (track == id && m_perceived.count(from)) {
            perceived = from;
        }
    }
    if (perceived == to) {
        m_alias.erase(perceived);
    } else {
        m_alias[perceived] = to;
    }
    renameIn(g, id, to);
}

SceneGraph Belief::aliased(const SceneGraph& frameGraph, const std::optional<BeliefStep>& last) {
    SceneGraph g = frameGraph;
    m_perceived.clear();
    for (const auto& n : frameGraph.nodes) {
        m_perceived.insert(n.id);
    }
    // Not onto an id perception gives another object now.
    std::map<std::string, std::string> renames;
    for (const auto& [from, to] : m_alias) {
        if (g.contains(from)) {
            renames[from] = to;
        }
    }
    for (bool clash = true; clash;) {
        clash = false;
        for (auto it = renames.begin(); it != renames.end() && !clash; ++it) {
            const std::string& to = it->second;
            const bool taken = g.contains(to) && !renames.count(to);
            const bool twice = std::count_if(renames.begin(), renames.end(),
                                             [&](const auto& r) { return r.second == to; }) > 1;
            if (taken || twice) {
                renames.erase(it);
                clash = true;
            }
        }
    }
    renameAllAtOnce(g, renames, renameIn);
    if (last && last->succeeded && last->step.primitive == Primitive::Place) {
        putDown(g, last->step);
    }
    const auto held = m_tracks.find(m_held);
    const SceneNode* n = g.node(m_held);
    Relation relation = Relation::On;
    if (held == m_tracks.end() || !n || !n->position || !held->second.node.position ||
        supportIn(g, m_held, relation).empty()) {
        return g;
    }
    const Position3& was = *held->second.node.position;
    // Farther than a failed grasp or a noisy box would put it from where it stood.
    if (std::hypot(n->position->x - was.x, n->position->y - was.y, n->position->z - was.z) < 0.06) {
        return g;
    }
    alias(g, m_held, freshId(g, m_held));
    return g;
}

void Belief::putDown(SceneGraph& g, const Action& place) {
    const std::string& put = place.object.id;
    const auto track = m_tracks.find(put);
    if (track == m_tracks.end()) {
        return;
    }
    Relation relation = Relation::On;
    // Seen where the step put it under its own id: nothing to mend.
    const bool seen = g.contains(put);
    if (seen && supportIn(g, put, relation) == place.target.id) {
        return;
    }
    // Seen there under a new id, or under the id of a twin believed elsewhere (perception took
    // it for the twin it missed): the one put. And one seen elsewhere under its id is a twin
    // perception took for it.
    std::string there;
    for (const auto& n : g.nodes) {
        const auto other = m_tracks.find(n.id);
        if (n.id == put || n.category != track->second.node.category ||
            supportIn(g, n.id, relation) != place.target.id) {
            continue;
        }
        if (other == m_tracks.end()) {
            there = n.id;
            break; // a new id: the likeliest
        }
        // A twin believed elsewhere: on another support, or far from its track on this one.
        if ((other->second.support != place.target.id || farFrom(n, other->second)) &&
            there.empty()) {
            there = n.id;
        }
    }
    if (there.empty()) {
        return;
    }
    if (seen) {
        alias(g, put, freshId(g, put));
    }
    alias(g, there, put);
}

SceneGraph Belief::unjumped(const SceneGraph& aliasedGraph, const std::vector<BeliefStep>& since,
                            const std::string& wasHeld) {
    SceneGraph g = aliasedGraph;
    std::set<std::string> moved;
    for (const std::string& h : {m_held, wasHeld}) {
        if (!h.empty()) {
            moved.insert(h);
        }
    }
    for (const auto& s : since) {
        if (s.succeeded) {                  // a step that failed left it where it was
            moved.insert(s.step.object.id); // grasped, placed, or the part opened or closed
        }
    }
    const auto isMoved = [&](const std::string& id) {
        return moved.count(id) > 0 || std::any_of(moved.begin(), moved.end(), [&](const auto& m) {
                   return restsOn(id, m); // on or in what moved
               });
    };
    const auto at = [](const SceneNode& n) {
        return Eigen::Vector3d(n.position->x, n.position->y, n.position->z);
    };
    // Those seen far from their tracks, though nothing moved them.
    std::set<std::string> jumped;
    for (const auto& n : g.nodes) {
        const auto it = m_tracks.find(n.id);
        if (it == m_tracks.end() || !n.position || !movable(n.category) || isMoved(n.id)) {
            continue;
        }
        const Track& t = it->second;
        if (!t.node.position || t.placedUnseen || !t.believed) {
            continue; // where it is believed to be is a guess
        }
        if (farFrom(n, t)) {
            jumped.insert(n.id);
        }
    }
    // A new id where a track of its kind not seen now stands is that track seen again.
    // So is a part of furniture seen anew within a part's front not seen now (a strip of a
    // drawer half hidden below an opened one).
    const auto isPart = [&](const std::string& category) {
        return m_kb.isA(category, "furniture_part");
    };
    std::set<std::string> again = jumped;
    for (const auto& n : g.nodes) {
        if (!m_tracks.count(n.id) && n.position && (movable(n.category) || isPart(n.category))) {
            again.insert(n.id);
        }
    }
    // Each takes the id of the nearest track of its kind believed where it is now and not
    // seen elsewhere in this frame, or (jumped) one of its own; renamed all at once.
    std::map<std::string, std::string> renames;
    std::set<std::string> claimed;
    for (const auto& id : again) {
        const SceneNode& n = *g.node(id);
        std::string to;
        double best = 1e9;
        for (const auto& [other, t] : m_tracks) {
            if (other == id || claimed.count(other) ||
                (g.contains(other) && !jumped.count(other)) || !t.node.position ||
                t.node.category != n.category || other == m_held) {
                continue;
            }
            const double d = (at(n) - centreOf(t)).norm();
            const Eigen::Vector3d half = sizeOf(t) / 2.0, c = centreOf(t);
            const bool within = isPart(n.category) &&
                                std::abs(n.position->y - c.y()) < half.y() + 0.02 &&
                                std::abs(n.position->z - c.z()) < half.z() + 0.02;
            if ((d < 0.06 || within) && d < best) {
                best = d;
                to = other;
            }
        }
        // A new id where a doubt of its kind stood: the doubt seen again, under its id.
        for (const Doubt& d : m_doubts) {
            if (to.empty() && !jumped.count(id) && d.node.category == n.category &&
                d.node.position && !g.contains(d.node.id) && !m_tracks.count(d.node.id) &&
                !claimed.count(d.node.id) && (at(n) - at(d.node)).norm() < 0.06) {
                to = d.node.id;
            }
        }
        if (to.empty() && !jumped.count(id)) {
            continue; // new to the belief
        }
        if (to.empty()) {
            to = freshId(g, id);
            while (claimed.count(to)) {
                to += "_";
            }
        }
        claimed.insert(to);
        renames[id] = to;
    }
    renameAllAtOnce(g, renames,
                    [this](SceneGraph& graph, const std::string& from, const std::string& to) {
                        alias(graph, from, to);
                    });
    return g;
}

SceneGraph Belief::relabelled(const SceneGraph& frameGraph) const {
    // A detector confuses labels now and then (the bread called eggs once, on the plate it was
    // just put on): a node new to the belief, where a track seen more often under another
    // category stands unseen, of its size, is that track; its category is the one the detector
    // gave it most often.
    SceneGraph g = frameGraph;
    for (auto& n : g.nodes) {
        const auto own = m_tracks.find(n.id);
        if ((own != m_tracks.end() && own->second.detections > 1) || !n.position ||
            !movable(n.category)) {
            continue;
        }
        const auto size = nodeSize(n);
        for (const auto& [id, t] : m_tracks) {
            if (g.contains(id) || id == m_held || t.detections < 2 || !t.node.position ||
                t.node.category == n.category || !movable(t.node.category)) {
                continue;
            }
            const auto tsize = nodeSize(t.node);
            const double d =
                std::hypot(n.position->x - t.node.position->x, n.position->y - t.node.position->y,
                           n.position->z - t.node.position->z);
            bool alike = size && tsize;
            for (int a = 0; alike && a < 3; ++a) {
                alike = std::abs((*size)[a] - (*tsize)[a]) <= 0.4 * std::max((*tsize)[a], 0.02);
            }
            // One noisy depth reading may size it wrong; the same pixels say the same object.
            alike = alike || imageOverlap(n, t.node) >= 0.5;
            if (d < 0.04 && alike) {
                n.category = t.node.category;
                renameIn(g, std::string(n.id), id);
                break;
            }
        }
    }
    return g;
}

void Belief::observe(const SceneGraph& frameGraph, const Frame& frame, const std::string& held,
                     const std::optional<BeliefStep>& last) {
    ++m_frame;
    m_wasHeld = m_held;
    m_held = held;
    update(relabelled(aliased(frameGraph, last)), frame, held, last);
}

void Belief::observe(const SceneGraph& frameGraph, const Frame& frame, const std::string& held,
                     const std::vector<BeliefStep>& since) {
    ++m_frame;
    // What the gripper held at the last frame moved, whatever became of the steps since: it
    // may have slipped out on the way, its PLACE failed, and lie anywhere now.
    m_wasHeld = m_held;
    m_held = held;
    const auto last = since.empty() ? std::nullopt : std::optional(since.back());
    update(relabelled(unjumped(aliased(frameGraph, last), since, m_wasHeld)), frame, held, last);
}

void Belief::holdsInstead(const SceneNode& node) {
    auto [it, added] = m_tracks.try_emplace(node.id);
    Track& t = it->second;
    if (added) {
        t.firstSeen = t.lastSeen = m_frame;
        t.detections = 1;
    }
    t.node = node;
    t.support.clear();
    t.believed = true;
    t.keptBecause = "held by the gripper";
    m_held = node.id;
    std::erase_if(m_doubts, [&](const Doubt& d) { return d.node.id == node.id; });
}

void Belief::update(const SceneGraph& graph, const Frame& frame, const std::string& held,
                    const std::optional<BeliefStep>& last) {
    m_seen = graph;
    for (const auto& n : graph.nodes) {
        auto [it, added] = m_tracks.try_emplace(n.id);
        Track& t = it->second;
        if (added) {
            t.firstSeen = m_frame;
            // Seen again where a doubt stood (a flat plate half hidden by what lies on it,
            // found in every other frame): the earlier sight confirms it, so the next miss keeps
            // it rather than dropping it as a phantom again.
            if (seenBefore(n)) {
                ++t.detections;
            }
        }
        // What holds it, as this frame says; when the frame says nothing because what held it
        // was missed (the table, a drawer the detector did not find this time) and it has not
        // moved, it is still held there.
        Relation relation = Relation::On;
        std::string support = supportIn(graph, n.id, relation);
        const bool still =
            !added && t.node.position && n.position &&
            std::hypot(n.position->x - t.node.position->x, n.position->y - t.node.position->y,
                       n.position->z - t.node.position->z) < 0.03;
        if (support.empty() && still && !t.support.empty() && !graph.contains(t.support) &&
            m_tracks.count(t.support)) {
            support = t.support;
            relation = t.relation;
        }
        if (support.empty()) {
            support = heldByMissed(n, graph, relation); // seen first inside a drawer missed now
        }
        t.node = n;
        t.relation = relation;
        t.support = support;
        t.lastSeen = m_frame;
        ++t.detections;
        t.placedUnseen = false;
        t.graspsFailedUnseen = 0;
        t.believed = true;
        t.keptBecause.clear();
    }
    // Its own PLACE that succeeded put the object there, seen or not (a drawer under an open
    // one hides what goes into it): it is believed there until a view shows the place empty.
    if (last && last->succeeded && last->step.primitive == Primitive::Place &&
        !graph.contains(last->step.object.id)) {
        if (auto it = m_tracks.find(last->step.object.id); it != m_tracks.end()) {
            Track& t = it->second;
            t.support = last->step.target.id;
            t.relation = last->step.relation == PlaceRelation::In ? Relation::Inside : Relation::On;
            if (const SceneNode* target = graph.node(t.support); target && target->position) {
                t.node.position = target->position;
            }
            t.placedUnseen = true;
        }
    }
    for (auto it = m_tracks.begin(); it != m_tracks.end();) {
        Track& t = it->second;
        if (graph.contains(it->first) || it->first == held) {
            if (it->first == held && !graph.contains(it->first)) {
                t.keptBecause = "held by the gripper";
            }
            ++it;
            continue;
        }
        if (it->first == m_wasHeld && !t.placedUnseen) {
            // The gripper let go of it without its PLACE working, and no view shows it: it
            // lies somewhere out of sight. Not where it was grasped: a doubt of its own.
            Doubt d{t.node, {}, Relation::On, m_frame, 0};
            d.lost = true;
            d.seenUntil = t.lastSeen;
            m_doubts.push_back(std::move(d));
            it = m_tracks.erase(it);
        } else if (explainUnseen(t, graph, frame, held, last)) {
            t.believed = true;
            ++it;
        } else if (!frame.depth.empty()) {
            it = m_tracks.erase(it); // seen to have gone: forget it
        } else {
            t.believed = false; // nothing tells: kept for its id, not believed
            ++it;
        }
    }
    reviewDoubts(graph, frame, last);
    noticeUnexplained(graph, frame);
}

void Belief::reviewDoubts(const SceneGraph& graph, const Frame& frame,
                          const std::optional<BeliefStep>& last) {
    std::erase_if(m_doubts, [&](Doubt& d) {
        if (d.lost) {
            // Found: seen again under its id, or an object of its kind first seen since it was
            // last seen under its id (perception named it anew in the gripper or where it fell).
            return m_tracks.count(d.node.id) > 0 ||
                   std::any_of(m_tracks.begin(), m_tracks.end(), [&](const auto& t) {
                       return t.second.node.category == d.node.category &&
                              t.second.firstSeen >= d.seenUntil;
                   });
        }
        if (d.since == m_frame || d.unnamed) {
            return false; // dropped by this very frame
        }
        if (m_tracks.count(d.node.id) || !d.node.position) {
            return true; // found again under its id (or nothing to look at)
        }
        if (last && !last->succeeded && last->step.primitive == Primitive::Grasp &&
            last->step.object.id == d.node.id) {
            return true;
        }
        const Position3& p = *d.node.position;
        for (const auto& n : graph.nodes) {
            if (n.position && (n.category == d.node.category || movable(n.category)) &&
                std::hypot(n.position->x - p.x, n.position->y - p.y, n.position->z - p.z) <
                    (n.category == d.node.category ? 0.08 : 0.04)) {
                return true; // found again, under its label or another
            }
        }
        const SceneNode* container = graph.node(d.support);
        if (d.relation == Relation::Inside && container && container->state == PartState::Closed) {
            return false; // nothing shows inside a closed container
        }
        Track t;
        t.node = d.node;
        switch (viewOfPlace(frame, centreOf(t), sizeOf(t))) {
        case PlaceView::Empty:
            return true;
        case PlaceView::OutOfView:
            return false;
        case PlaceView::Hidden:
        case PlaceView::Occupied:
            return ++d.looks >= 2;
        }
        return true;
    });
}

void Belief::noticeUnexplained(const SceneGraph& graph, const Frame& frame) {
    const SceneGraph believed = this->graph();
    std::set<const Doubt*> matched;
    std::vector<Doubt> found;
    for (const auto& c : graph.nodes) {
        if (c.state != PartState::Open || !m_kb.isA(c.category, "container")) {
            continue;
        }
        for (const Unexplained& u : unexplainedInside(frame, c, believed, m_kb)) {
            const auto near = [&](const Doubt& d) {
                return d.support == c.id && d.node.position &&
                       std::hypot(d.node.position->x - u.centre.x(),
                                  d.node.position->y - u.centre.y(),
                                  d.node.position->z - u.centre.z()) < 0.08;
            };
            const auto it = std::find_if(m_doubts.begin(), m_doubts.end(), near);
            if (it != m_doubts.end()) {
                matched.insert(&*it); // a doubt seen once under a label, or one seen before
                if (it->unnamed && it->since != m_frame) {
                    ++it->looks;
                }
                continue;
            }
            Doubt d;
            d.node.id = "unnamed_in_" + c.id + "_" + std::to_string(m_frame) + "_" +
                        std::to_string(found.size() + 1);
            d.node.category = "unknown";
            d.node.position = Position3{u.centre.x(), u.centre.y(), u.centre.z()};
            d.node.size = extentToMm(u.size.x(), u.size.y(), u.size.z());
            d.support = c.id;
            d.relation = Relation::Inside;
            d.since = m_frame;
            d.unnamed = true;
            found.push_back(std::move(d));
        }
    }
    // One no longer there, where its open container is in view and nothing stands in front of
    // it: named by now (its box explains it) or gone.
    std::erase_if(m_doubts, [&](const Doubt& d) {
        const SceneNode* c = graph.node(d.support);
        if (!d.unnamed || d.since == m_frame || matched.count(&d) || !c ||
            c->state != PartState::Open) {
            return false;
        }
        Track t;
        t.node = d.node;
        const PlaceView view = viewOfPlace(frame, centreOf(t), sizeOf(t));
        return view != PlaceView::Hidden && view != PlaceView::OutOfView;
    });
    m_doubts.insert(m_doubts.end(), found.begin(), found.end());
}

SceneGraph Belief::graph() const {
    SceneGraph g = m_seen;
    std::vector<SceneEdge> kept; // seen objects held by what this frame missed
    for (const auto& n : m_seen.nodes) {
        const auto it = m_tracks.find(n.id);
        Relation unused = Relation::On;
        if (it != m_tracks.end() && !it->second.support.empty() &&
            supportIn(m_seen, n.id, unused).empty()) {
            kept.push_back({n.id, it->second.relation, it->second.support});
        }
    }
    for (const auto& [id, t] : m_tracks) {
        if (g.contains(id) || id == m_held || !t.believed) {
            continue;
        }
        SceneNode n = t.node;
        n.attributes["seen"] = "remembered";
        n.attributes["last_seen"] = std::to_string(t.lastSeen);
        if (!t.keptBecause.empty()) {
            n.attributes["why_unseen"] = t.keptBecause;
        }
        n.box.reset(); // not in this frame's image
        n.mask.clear();
        g.nodes.push_back(std::move(n));
        if (!t.support.empty() && (m_seen.contains(t.support) || m_tracks.count(t.support))) {
            g.edges.push_back({id, t.relation, t.support});
        }
    }
    if (!m_held.empty() && !g.contains(m_held)) {
        if (const auto it = m_tracks.find(m_held); it != m_tracks.end()) {
            SceneNode n = it->second.node;
            n.attributes["seen"] = "held";
            n.attributes["last_seen"] = std::to_string(it->second.lastSeen);
            n.box.reset();
            n.mask.clear();
            g.nodes.push_back(std::move(n));
        }
    }
    g.edges.insert(g.edges.end(), kept.begin(), kept.end());
    // Edges to tracks not in the graph (a support the belief dropped) would not be sound.
    std::erase_if(g.edges,
                  [&](const SceneEdge& e) { return !g.contains(e.from) || !g.contains(e.to); });
    return g;
}

} // namespace evlm
