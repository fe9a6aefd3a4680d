#include "robot/sim/simulatedcamera.h"

#include "engine/knowledgebase.h"
#include "robot/sim/world.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace evlm::sim {

SimulatedCamera::SimulatedCamera(const World& world, CameraSetup setup,
                                 std::shared_ptr<SceneRenderer> renderer)
    : m_world(world)
    , m_setup(setup)
    , m_renderer(renderer ? std::move(renderer)
                          : std::make_shared<SceneRenderer>(setup.intrinsics.width,
                                                            setup.intrinsics.height)) {}

void SimulatedCamera::setNoise(PerceptionNoise noise, std::uint64_t seed) {
    m_noise = std::move(noise);
    m_noiseSeed = seed;
}

namespace {

/// The image area of a box's hull, seen from `cameraToBase`; 0 when part of it is behind the
/// camera.
double silhouette(const Eigen::AlignedBox3d& box, const Eigen::Isometry3d& cameraToBase,
                  const CameraIntrinsics& k) {
    const Eigen::Isometry3d toCamera = cameraToBase.inverse();
    std::vector<cv::Point2f> corners;
    for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d p =
            toCamera * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
        if (p.z() < 0.05) {
            return 0.0;
        }
        corners.emplace_back(static_cast<float>(k.fx * p.x() / p.z() + k.cx),
                             static_cast<float>(k.fy * p.y() / p.z() + k.cy));
    }
    std::vector<cv::Point2f> hull;
    cv::convexHull(corners, hull);
    return cv::contourArea(hull);
}

} // namespace

Frame SimulatedCamera::capture() {
    std::vector<ExtraBox> extras = m_extras ? m_extras() : std::vector<ExtraBox>{};
    // While the calibration board is on the gripper the arm is left out: the simulated board
    // faces the camera 3 cm from the tool centre, with the wrist between it and the camera,
    // where no lab would mount it (a board mounted facing away from the arm is still to do).
    const bool arm = m_arm && extras.empty();
    if (arm) {
        const std::vector<ExtraBox> arm = m_arm();
        extras.insert(extras.end(), arm.begin(), arm.end());
    }
    RenderedImages images = m_renderer->render(m_world, m_setup, extras);
    Frame frame;
    frame.rgb = images.rgb;
    frame.depth = images.depth;
    frame.intrinsics = m_setup.intrinsics;
    frame.lighting = rendererLighting();
    frame.sequence = ++m_sequence;
    m_truth.cameraToBase = m_setup.cameraToBase();
    frame.cameraToBase = miscalibrated(m_truth.cameraToBase, m_noise.calibration, m_noiseSeed);
    if (!m_noise.isNone()) {
        std::mt19937_64 random = frameRandom(m_noiseSeed, frame.sequence, 1);
        addDepthNoise(frame.depth, frame.rgb, m_noise.depth, random);
    }
    m_truth.sequence = frame.sequence;
    m_truth.ids = images.ids;
    if (arm) {
        frame.robotMask = images.ids == kArmInstance;
    }
    m_truth.objectIds.clear();
    m_truth.categories.clear();
    m_truth.silhouettePixels.clear();
    for (const auto& o : m_world.objects()) {
        m_truth.objectIds.push_back(o.id);
        m_truth.categories.push_back(o.category);
        m_truth.silhouettePixels.push_back(
            silhouette(m_world.box(o.id), m_truth.cameraToBase, m_setup.intrinsics));
    }
    return frame;
}

std::vector<int> SimulatedCamera::Truth::pixelsPerInstance() const {
    std::vector<int> pixels(objectIds.size() + 1, 0);
    for (int y = 0; y < ids.rows; ++y) {
        const auto* row = ids.ptr<std::uint16_t>(y);
        for (int x = 0; x < ids.cols; ++x) {
            if (row[x] < pixels.size()) {
                ++pixels[row[x]];
            }
        }
    }
    return pixels;
}

std::string detectorLabel(const std::string& category) {
    std::string out = category;
    std::replace(out.begin(), out.end(), '_', ' ');
    return out;
}

SimulatedDetector::SimulatedDetector(const SimulatedCamera& camera, int minPixels)
    : m_camera(camera)
    , m_minPixels(minPixels) {}

std::vector<Detection> SimulatedDetector::detect(const Frame& frame) {
    const auto& truth = m_camera.lastTruth();
    if (frame.sequence != truth.sequence) {
        throw std::invalid_argument("the simulated detector works on the camera's last frame (" +
                                    std::to_string(truth.sequence) + "), not on frame " +
                                    std::to_string(frame.sequence));
    }
    const std::vector<int> pixels = truth.pixelsPerInstance();
    std::vector<Detection> out;
    std::vector<std::size_t> instances;
    for (std::size_t k = 1; k < pixels.size(); ++k) {
        if (pixels[k] < m_minPixels) {
            continue;
        }
        Detection d;
        d.label = detectorLabel(truth.categories[k - 1]);
        d.mask = truth.ids == static_cast<std::uint16_t>(k);
        const cv::Rect r = cv::boundingRect(d.mask);
        d.box = ImageBox{r.x, r.y, r.width, r.height};
        // Mostly hidden objects are found with less confidence, as a real detector would.
        const double fraction = std::min(1.0, pixels[k] / 2000.0);
        d.score = 0.55 + 0.4 * fraction;
        out.push_back(std::move(d));
        instances.push_back(k);
    }
    if (m_camera.noise().isNone()) {
        return out;
    }
    return perturbed(std::move(out), pixels, instances, frame.sequence);
}

const std::vector<std::string>& SimulatedDetector::similarTo(const std::string& category) {
    auto it = m_similar.find(category);
    if (it != m_similar.end()) {
        return it->second;
    }
    // Similar: graspable categories of the same first kind (an apple and a peach are fruit).
    std::vector<std::string> similar;
    const KnowledgeBase& kb = m_camera.world().knowledge();
    const auto& entries = kb.entries();
    const auto own = entries.find(category);
    if (own != entries.end() && !own->second.kinds.empty()) {
        const std::string& kind = own->second.kinds.front();
        for (const auto& [name, info] : entries) {
            if (name != category && !info.kinds.empty() && info.kinds.front() == kind &&
                kb.isA(name, "graspable")) {
                similar.push_back(name);
            }
        }
    }
    return m_similar.emplace(category, std::move(similar)).first->second;
}

namespace {

/// The detector noise's draws, from one seeded stream in a fixed order.
struct Dice {
    explicit Dice(std::mt19937_64 r)
        : random(r) {}
    std::mt19937_64 random;
    std::uniform_real_distribution<double> uniform{0.0, 1.0};
    std::normal_distribution<double> normal{0.0, 1.0};

    bool chance(double p) { return p > 0 && uniform(random) < p; }
    int between(int lo, int hi) {
        return lo >= hi ? lo : std::uniform_int_distribution<int>(lo, hi)(random);
    }
};

/// A mask grown (by > 0) or shrunk by `by` pixels.
cv::Mat morphed(const cv::Mat& mask, int by) {
    if (by == 0) {
        return mask.clone();
    }
    const int k = 2 * std::abs(by) + 1;
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k));
    cv::Mat out;
    if (by > 0) {
        cv::dilate(mask, out, kernel);
    } else {
        cv::erode(mask, out, kernel);
    }
    return out;
}

/// The detection's box around its mask; false for an empty mask.
bool boxAroundMask(Detection& d) {
    const cv::Rect r = cv::boundingRect(d.mask);
    d.box = ImageBox{r.x, r.y, r.width, r.height};
    return r.area() > 0;
}

/// The strip of the neighbour most present around the mask of instance k joins it.
void bleedFromNeighbour(Detection& d, const SimulatedCamera::Truth& truth, std::size_t k,
                        int width) {
    cv::Mat ring = morphed(d.mask, width);
    ring.setTo(0, d.mask);
    std::map<std::uint16_t, int> around;
    for (int y = 0; y < ring.rows; ++y) {
        const auto* r = ring.ptr<std::uint8_t>(y);
        const auto* ids = truth.ids.ptr<std::uint16_t>(y);
        for (int x = 0; x < ring.cols; ++x) {
            // Only objects bleed into a mask: not the background, not the arm.
            if (r[x] && ids[x] != 0 && ids[x] <= truth.objectIds.size() &&
                ids[x] != static_cast<std::uint16_t>(k)) {
                ++around[ids[x]];
            }
        }
    }
    const auto most =
        std::max_element(around.begin(), around.end(),
                         [](const auto& a, const auto& b) { return a.second < b.second; });
    if (most != around.end()) {
        cv::Mat neighbour = truth.ids == most->first;
        cv::Mat strip;
        cv::bitwise_and(ring, neighbour, strip);
        d.mask.setTo(255, strip);
    }
}

/// False positives: a blob of whatever lies somewhere in view, named after something that
/// could be there.
void addFalsePositives(std::vector<Detection>& out, const std::vector<std::string>& names,
                       const SimulatedCamera::Truth& truth, double rate, Dice& dice) {
    const int count = std::poisson_distribution<int>(rate)(dice.random);
    for (int f = 0; f < count && !names.empty(); ++f) {
        const int cx = dice.between(0, truth.ids.cols - 1);
        const int cy = dice.between(truth.ids.rows / 4, truth.ids.rows - 1);
        Detection d;
        d.label = detectorLabel(
            names[static_cast<std::size_t>(dice.between(0, static_cast<int>(names.size()) - 1))]);
        d.mask = cv::Mat::zeros(truth.ids.size(), CV_8UC1);
        cv::ellipse(d.mask, cv::Point(cx, cy), cv::Size(dice.between(6, 24), dice.between(6, 24)),
                    dice.between(0, 179), 0, 360, cv::Scalar(255), cv::FILLED);
        d.score = 0.2 + 0.3 * dice.uniform(dice.random);
        if (boxAroundMask(d)) {
            out.push_back(std::move(d));
        }
    }
}

} // namespace

std::vector<Detection> SimulatedDetector::perturbed(std::vector<Detection> exact,
                                                    const std::vector<int>& pixels,
                                                    const std::vector<std::size_t>& instances,
                                                    std::int64_t sequence) {
    const DetectorNoise& n = m_camera.noise().detector;
    const auto& truth = m_camera.lastTruth();
    const KnowledgeBase& kb = m_camera.world().knowledge();
    Dice dice(frameRandom(m_camera.noiseSeed(), sequence, 2));
    std::vector<Detection> out;
    for (std::size_t i = 0; i < exact.size(); ++i) {
        Detection& d = exact[i];
        const std::size_t k = instances[i];
        const double seen = pixels[k];
        const double whole = truth.silhouettePixels[k - 1];
        const double hidden = whole > seen ? 1.0 - seen / whole : 0.0;
        // A box's hull overstates a round object's outline: only what is hidden beyond a
        // quarter counts as occlusion.
        const double miss = n.missRate + (seen < n.smallPixels ? n.smallMissRate : 0.0) +
                            n.occludedMissRate * std::max(0.0, hidden - 0.25) / 0.75;
        if (dice.chance(miss)) {
            continue;
        }
        const std::string& category = truth.categories[k - 1];
        if (kb.isA(category, "graspable") && dice.chance(n.confusionRate)) {
            const auto& similar = similarTo(category);
            if (!similar.empty()) {
                d.label = detectorLabel(similar[static_cast<std::size_t>(
                    dice.between(0, static_cast<int>(similar.size()) - 1))]);
            }
        }
        d.mask = morphed(d.mask, dice.between(-n.maskErode, n.maskDilate));
        if (dice.chance(n.bleedRate) && n.bleedWidth > 0) {
            bleedFromNeighbour(d, truth, k, n.bleedWidth);
        }
        d.score = std::clamp(d.score + n.scoreSigma * dice.normal(dice.random), 0.01, 0.99);
        if (!boxAroundMask(d)) {
            continue;
        }
        if (dice.chance(n.duplicateRate)) {
            Detection twin = d;
            twin.mask = morphed(d.mask, dice.between(-3, 3));
            twin.score = std::max(0.01, d.score - 0.05 - 0.15 * dice.uniform(dice.random));
            if (boxAroundMask(twin)) {
                out.push_back(std::move(twin));
            }
        }
        out.push_back(std::move(d));
    }
    if (n.falsePositives > 0 && !truth.ids.empty()) {
        std::vector<std::string> names;
        for (const auto& c : truth.categories) {
            if (kb.isA(c, "graspable")) {
                names.push_back(c);
                const auto& similar = similarTo(c);
                names.insert(names.end(), similar.begin(), similar.end());
            }
        }
        addFalsePositives(out, names, truth, n.falsePositives, dice);
    }
    std::erase_if(out, [&](const Detection& d) { return d.score < n.boxThreshold; });
    return out;
}

} // namespace evlm::sim
