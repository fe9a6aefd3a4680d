#pragma once

// How far the simulated camera and detector fall short of perfect, as a named profile: depth
// like a RealSense D435's (noise growing with the square of the distance, 1 mm steps, holes at
// depth edges and on dark or shiny surfaces, a minimum range), a detector like GroundedSAM2's
// (missed objects, false positives, labels confused between similar categories, masks eroded,
// dilated or bleeding into a neighbour, noisy scores, duplicate boxes), and a camera pose off
// by a calibration error. Every draw is seeded: the same seed and frame give the same noise.
//
// Profiles: "none" (the default: exact depth, masks and labels), "d435" (a D435 and
// GroundedSAM2 on a tabletop as a lab sees them), "harsh" (a poor day: glare, clutter, a camera
// knocked out of calibration), or a JSON file of one's own (see resources/noise/README.md).

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core/mat.hpp>

#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace evlm::sim {

struct DepthNoise {
    double sigmaAtOneMetre = 0.0; ///< m: the RMS error at 1 m; it grows with z²
    double quantum = 0.0;         ///< m: the depth unit (a D435 reports whole millimetres)
    double minRange = 0.0;        ///< m: nearer than this reads no depth
    double edgeJump = 0.03;       ///< m: a step in depth this large between neighbours is an edge
    int edgeWidth = 0;            ///< px: holes reach this far from an edge
    double edgeHoleRate = 0.0;    ///< of the pixels near an edge that read no depth
    double darkHoleRate = 0.0;    ///< of the pixels darker than darkLevel that read no depth
    int darkLevel = 30;           ///< 0..255, the brightest channel
    double shinyHoleRate = 0.0;   ///< of the pixels brighter than shinyLevel (specular glare)
    int shinyLevel = 245;         ///< 0..255, the darkest channel

    bool operator==(const DepthNoise&) const = default;
};

struct DetectorNoise {
    double missRate = 0.0;         ///< of the objects in view that go undetected
    double smallMissRate = 0.0;    ///< added for an object showing fewer than smallPixels
    int smallPixels = 600;         ///< px
    double occludedMissRate = 0.0; ///< added in proportion to how much of an object is hidden
    double falsePositives = 0.0;   ///< boxes of nothing the prompt names, per frame on average
    double confusionRate = 0.0;    ///< of the graspable objects labelled as a similar category
    int maskErode = 0;             ///< px: a mask shrinks by up to this...
    int maskDilate = 0;            ///< ...or grows by up to this
    double bleedRate = 0.0;        ///< of the masks that take in a strip of a neighbour
    int bleedWidth = 6;            ///< px: how wide that strip is
    double scoreSigma = 0.0;       ///< the spread of the scores around their exact value
    double duplicateRate = 0.0;    ///< of the objects found twice, the second box a little off
    double boxThreshold = 0.0;     ///< a box scored below this is not returned (GroundedSAM2's)

    bool operator==(const DetectorNoise&) const = default;
};

struct CalibrationNoise {
    double translation = 0.0;     ///< m: how far the believed camera position is off
    double rotationDegrees = 0.0; ///< how far its believed orientation is off

    bool operator==(const CalibrationNoise&) const = default;
};

struct PerceptionNoise {
    std::string name = "none"; ///< the profile's name, or the file's
    DepthNoise depth;
    DetectorNoise detector;
    CalibrationNoise calibration;

    /// True when nothing is perturbed (the profile "none" or its equal).
    bool isNone() const;
    bool operator==(const PerceptionNoise&) const = default;
};

/// The shipped profiles, in order of severity: none, d435, harsh.
const std::vector<std::string>& perceptionNoiseProfiles();

/// A shipped profile; std::invalid_argument lists the profiles for another name.
PerceptionNoise perceptionNoiseProfile(std::string_view name);

/// A profile as JSON: {"name", "base" (a shipped profile to start from), "depth": {...},
/// "detector": {...}, "calibration": {...}}, keys as toJson writes them. A JsonError names the
/// field at fault and what it takes.
PerceptionNoise readPerceptionNoise(const nlohmann::json& j);

/// A shipped profile's name or a JSON file; a JsonError names the file and the field, or says
/// that the name is neither a profile nor a file.
PerceptionNoise loadPerceptionNoise(const std::string& nameOrFile);

nlohmann::json toJson(const PerceptionNoise& noise);

/// The camera pose perception is told: the true one moved by the calibration error (its size
/// as the profile says, its direction drawn from the seed, the same for every frame of a run).
Eigen::Isometry3d miscalibrated(const Eigen::Isometry3d& truePose, const CalibrationNoise& noise,
                                std::uint64_t seed);

/// Perturbs a depth image (CV_32FC1, metres, 0 unknown) as a D435 would; `rgb` (CV_8UC3, same
/// size) tells dark and shiny pixels. Deterministic for a given generator state.
void addDepthNoise(cv::Mat& depth, const cv::Mat& rgb, const DepthNoise& noise,
                   std::mt19937_64& random);

/// The generator of one frame's noise: the run's seed and the frame's number.
std::mt19937_64 frameRandom(std::uint64_t seed, std::int64_t sequence, std::uint64_t stream);

} // namespace evlm::sim
