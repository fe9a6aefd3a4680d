#include "robot/sim/perceptionnoise.h"

#include "engine/jsonreader.h"
#include "engine/jsontext.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace evlm::sim {

namespace {

using detail::JsonReader;
using nlohmann::json;

PerceptionNoise d435() {
    PerceptionNoise p;
    p.name = "d435";
    // Intel's figure for the D435: RMS error ≈ z² · subpixel / (focal length · baseline), with
    // a 0.08 px subpixel, a 50 mm baseline and 612 px: 2.6 mm at 1 m, 3.5 mm at the tabletop.
    p.depth.sigmaAtOneMetre = 0.0026;
    p.depth.quantum = 0.001;
    p.depth.minRange = 0.175; // its minimum depth at 640 x 480
    p.depth.edgeJump = 0.03;
    p.depth.edgeWidth = 2;
    p.depth.edgeHoleRate = 0.5;
    p.depth.darkHoleRate = 0.3;
    p.depth.shinyHoleRate = 0.5;
    // GroundedSAM2 on a tidy tabletop with a box threshold of 0.35.
    p.detector.missRate = 0.02;
    p.detector.smallMissRate = 0.1;
    p.detector.occludedMissRate = 0.2;
    p.detector.falsePositives = 0.1;
    p.detector.confusionRate = 0.02;
    p.detector.maskErode = 2;
    p.detector.maskDilate = 2;
    p.detector.bleedRate = 0.05;
    p.detector.bleedWidth = 5;
    p.detector.scoreSigma = 0.04;
    p.detector.duplicateRate = 0.03;
    p.detector.boxThreshold = 0.35;
    // A hand-eye calibration done with care.
    p.calibration.translation = 0.003;
    p.calibration.rotationDegrees = 0.2;
    return p;
}

PerceptionNoise harsh() {
    PerceptionNoise p;
    p.name = "harsh";
    p.depth.sigmaAtOneMetre = 0.008;
    p.depth.quantum = 0.001;
    p.depth.minRange = 0.3;
    p.depth.edgeJump = 0.02;
    p.depth.edgeWidth = 4;
    p.depth.edgeHoleRate = 0.8;
    p.depth.darkHoleRate = 0.7;
    p.depth.darkLevel = 45;
    p.depth.shinyHoleRate = 0.8;
    p.depth.shinyLevel = 230;
    p.detector.missRate = 0.08;
    p.detector.smallMissRate = 0.25;
    p.detector.smallPixels = 900;
    p.detector.occludedMissRate = 0.4;
    p.detector.falsePositives = 0.6;
    p.detector.confusionRate = 0.08;
    p.detector.maskErode = 4;
    p.detector.maskDilate = 4;
    p.detector.bleedRate = 0.2;
    p.detector.bleedWidth = 10;
    p.detector.scoreSigma = 0.1;
    p.detector.duplicateRate = 0.1;
    p.detector.boxThreshold = 0.35;
    p.calibration.translation = 0.01;
    p.calibration.rotationDegrees = 1.0;
    return p;
}

double readRate(const JsonReader& in, std::string_view key, double current) {
    const auto f = in.optionalField(key);
    if (!f) {
        return current;
    }
    const double v = f->number();
    if (!std::isfinite(v) || v < 0 || v > 1) {
        f->fail("a rate from 0 to 1, not " + f->value().dump());
    }
    return v;
}

double readAmount(const JsonReader& in, std::string_view key, double current, double most,
                  const char* unit) {
    const auto f = in.optionalField(key);
    if (!f) {
        return current;
    }
    const double v = f->number();
    if (!std::isfinite(v) || v < 0 || v > most) {
        char buffer[64];
        std::snprintf(buffer, sizeof buffer, "%g", most);
        f->fail(std::string("a number from 0 to ") + buffer + " " + unit + ", not " +
                f->value().dump());
    }
    return v;
}

int readPixels(const JsonReader& in, std::string_view key, int current, int most) {
    const auto f = in.optionalField(key);
    if (!f) {
        return current;
    }
    const int v = f->integer();
    if (v < 0 || v > most) {
        f->fail("a whole number of pixels from 0 to " + std::to_string(most) + ", not " +
                std::to_string(v));
    }
    return v;
}

} // namespace

bool PerceptionNoise::isNone() const {
    PerceptionNoise none;
    none.name = name;
    return *this == none;
}

const std::vector<std::string>& perceptionNoiseProfiles() {
    static const std::vector<std::string> names = {"none", "d435", "harsh"};
    return names;
}

PerceptionNoise perceptionNoiseProfile(std::string_view name) {
    if (name == "none") {
        return {};
    }
    if (name == "d435") {
        return d435();
    }
    if (name == "harsh") {
        return harsh();
    }
    throw std::invalid_argument("\"" + std::string(name) +
                                "\" is not a perception noise profile; use none, d435, harsh or "
                                "a JSON file");
}

PerceptionNoise readPerceptionNoise(const nlohmann::json& j) {
    const JsonReader in(j, "");
    in.expectObject({"name", "base", "depth", "detector", "calibration"});
    PerceptionNoise p;
    if (const auto base = in.optionalField("base")) {
        const std::string name = base->string();
        try {
            p = perceptionNoiseProfile(name);
        } catch (const std::invalid_argument&) {
            base->fail("\"" + name + "\" is not a shipped profile; use none, d435 or harsh");
        }
    }
    p.name = in.has("name") ? in.requiredString("name") : std::string("custom");
    if (p.name.empty() || p.name.size() > 64) {
        in.failAt("name", "a name of 1 to 64 characters");
    }
    if (const auto d = in.optionalField("depth")) {
        d->expectObject({"sigma_at_1m", "quantum", "min_range", "edge_jump", "edge_width",
                         "edge_hole_rate", "dark_hole_rate", "dark_level", "shiny_hole_rate",
                         "shiny_level"});
        auto& o = p.depth;
        o.sigmaAtOneMetre = readAmount(*d, "sigma_at_1m", o.sigmaAtOneMetre, 0.1, "m");
        o.quantum = readAmount(*d, "quantum", o.quantum, 0.05, "m");
        o.minRange = readAmount(*d, "min_range", o.minRange, 2.0, "m");
        o.edgeJump = readAmount(*d, "edge_jump", o.edgeJump, 1.0, "m");
        if (o.edgeJump <= 0) {
            d->failAt("edge_jump", "a step above 0 m");
        }
        o.edgeWidth = readPixels(*d, "edge_width", o.edgeWidth, 20);
        o.edgeHoleRate = readRate(*d, "edge_hole_rate", o.edgeHoleRate);
        o.darkHoleRate = readRate(*d, "dark_hole_rate", o.darkHoleRate);
        o.darkLevel = readPixels(*d, "dark_level", o.darkLevel, 255);
        o.shinyHoleRate = readRate(*d, "shiny_hole_rate", o.shinyHoleRate);
        o.shinyLevel = readPixels(*d, "shiny_level", o.shinyLevel, 255);
    }
    if (const auto d = in.optionalField("detector")) {
        d->expectObject({"miss_rate", "small_miss_rate", "small_pixels", "occluded_miss_rate",
                         "false_positives", "confusion_rate", "mask_erode", "mask_dilate",
                         "bleed_rate", "bleed_width", "score_sigma", "duplicate_rate",
                         "box_threshold"});
        auto& o = p.detector;
        o.missRate = readRate(*d, "miss_rate", o.missRate);
        o.smallMissRate = readRate(*d, "small_miss_rate", o.smallMissRate);
        o.smallPixels = readPixels(*d, "small_pixels", o.smallPixels, 100000);
        o.occludedMissRate = readRate(*d, "occluded_miss_rate", o.occludedMissRate);
        o.falsePositives = readAmount(*d, "false_positives", o.falsePositives, 20, "per frame");
        o.confusionRate = readRate(*d, "confusion_rate", o.confusionRate);
        o.maskErode = readPixels(*d, "mask_erode", o.maskErode, 20);
        o.maskDilate = readPixels(*d, "mask_dilate", o.maskDilate, 20);
        o.bleedRate = readRate(*d, "bleed_rate", o.bleedRate);
        o.bleedWidth = readPixels(*d, "bleed_width", o.bleedWidth, 40);
        o.scoreSigma = readAmount(*d, "score_sigma", o.scoreSigma, 1.0, "");
        o.duplicateRate = readRate(*d, "duplicate_rate", o.duplicateRate);
        o.boxThreshold = readRate(*d, "box_threshold", o.boxThreshold);
    }
    if (const auto c = in.optionalField("calibration")) {
        c->expectObject({"translation", "rotation_degrees"});
        p.calibration.translation =
            readAmount(*c, "translation", p.calibration.translation, 0.5, "m");
        p.calibration.rotationDegrees =
            readAmount(*c, "rotation_degrees", p.calibration.rotationDegrees, 45, "degrees");
    }
    return p;
}

PerceptionNoise loadPerceptionNoise(const std::string& nameOrFile) {
    const auto& names = perceptionNoiseProfiles();
    if (std::find(names.begin(), names.end(), nameOrFile) != names.end()) {
        return perceptionNoiseProfile(nameOrFile);
    }
    std::error_code ec;
    if (!std::filesystem::is_regular_file(nameOrFile, ec)) {
        throw JsonError(nameOrFile, "neither a perception noise profile (none, d435, harsh) nor "
                                    "a file; give a profile's name or a JSON file's path");
    }
    return readJsonFileWith(nameOrFile, [](const json& j) { return readPerceptionNoise(j); });
}

nlohmann::json toJson(const PerceptionNoise& p) {
    const auto& d = p.depth;
    const auto& t = p.detector;
    return {
        {"name", p.name},
        {"depth",
         {{"sigma_at_1m", d.sigmaAtOneMetre},
          {"quantum", d.quantum},
          {"min_range", d.minRange},
          {"edge_jump", d.edgeJump},
          {"edge_width", d.edgeWidth},
          {"edge_hole_rate", d.edgeHoleRate},
          {"dark_hole_rate", d.darkHoleRate},
          {"dark_level", d.darkLevel},
          {"shiny_hole_rate", d.shinyHoleRate},
          {"shiny_level", d.shinyLevel}}},
        {"detector",
         {{"miss_rate", t.missRate},
          {"small_miss_rate", t.smallMissRate},
          {"small_pixels", t.smallPixels},
          {"occluded_miss_rate", t.occludedMissRate},
          {"false_positives", t.falsePositives},
          {"confusion_rate", t.confusionRate},
          {"mask_erode", t.maskErode},
          {"mask_dilate", t.maskDilate},
          {"bleed_rate", t.bleedRate},
          {"bleed_width", t.bleedWidth},
          {"score_sigma", t.scoreSigma},
          {"duplicate_rate", t.duplicateRate},
          {"box_threshold", t.boxThreshold}}},
        {"calibration",
         {{"translation", p.calibration.translation},
          {"rotation_degrees", p.calibration.rotationDegrees}}},
    };
}

std::mt19937_64 frameRandom(std::uint64_t seed, std::int64_t sequence, std::uint64_t stream) {
    // SplitMix-style mixing, so that neighbouring seeds and frames draw unrelated noise.
    std::uint64_t z =
        seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(sequence) + (stream << 48);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return std::mt19937_64(z);
}

Eigen::Isometry3d miscalibrated(const Eigen::Isometry3d& truePose, const CalibrationNoise& noise,
                                std::uint64_t seed) {
    if (noise.translation <= 0 && noise.rotationDegrees <= 0) {
        return truePose;
    }
    std::mt19937_64 random = frameRandom(seed, -1, 7);
    std::normal_distribution<double> normal;
    auto direction = [&] {
        Eigen::Vector3d v(normal(random), normal(random), normal(random));
        return v.norm() > 1e-9 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::UnitX();
    };
    const Eigen::Vector3d shift = direction() * noise.translation;
    const Eigen::AngleAxisd turn(noise.rotationDegrees * M_PI / 180.0, direction());
    // The error is in the base frame: the camera believed a little displaced and turned about
    // its own optical centre.
    Eigen::Isometry3d believed = truePose;
    believed.linear() = turn.toRotationMatrix() * truePose.linear();
    believed.translation() += shift;
    return believed;
}

void addDepthNoise(cv::Mat& depth, const cv::Mat& rgb, const DepthNoise& n,
                   std::mt19937_64& random) {
    if (depth.empty() || depth.type() != CV_32FC1) {
        return;
    }
    const bool colour = !rgb.empty() && rgb.type() == CV_8UC3 && rgb.size() == depth.size();
    // Edges first, on the exact depth: where neighbours differ by more than a step.
    cv::Mat edges;
    if (n.edgeWidth > 0 && n.edgeHoleRate > 0) {
        edges = cv::Mat::zeros(depth.size(), CV_8UC1);
        for (int y = 0; y < depth.rows; ++y) {
            const float* row = depth.ptr<float>(y);
            const float* below = y + 1 < depth.rows ? depth.ptr<float>(y + 1) : nullptr;
            auto* e = edges.ptr<std::uint8_t>(y);
            for (int x = 0; x < depth.cols; ++x) {
                const float z = row[x];
                const bool right = x + 1 < depth.cols && std::abs(row[x + 1] - z) > n.edgeJump;
                const bool down = below && std::abs(below[x] - z) > n.edgeJump;
                if (right || down) {
                    e[x] = 255;
                }
            }
        }
        const int k = 2 * n.edgeWidth + 1;
        cv::dilate(edges, edges, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
    }
    std::normal_distribution<float> normal(0.0f, 1.0f);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    const auto sigma = static_cast<float>(n.sigmaAtOneMetre);
    const auto quantum = static_cast<float>(n.quantum);
    const auto minRange = static_cast<float>(n.minRange);
    for (int y = 0; y < depth.rows; ++y) {
        float* row = depth.ptr<float>(y);
        const auto* e = edges.empty() ? nullptr : edges.ptr<std::uint8_t>(y);
        const auto* px = colour ? rgb.ptr<cv::Vec3b>(y) : nullptr;
        for (int x = 0; x < depth.cols; ++x) {
            float z = row[x];
            if (!(z > 0.0f)) {
                continue;
            }
            if (e && e[x] && uniform(random) < n.edgeHoleRate) {
                row[x] = 0.0f;
                continue;
            }
            if (px) {
                const cv::Vec3b c = px[x];
                const int brightest = std::max({c[0], c[1], c[2]});
                const int darkest = std::min({c[0], c[1], c[2]});
                if ((n.darkHoleRate > 0 && brightest < n.darkLevel &&
                     uniform(random) < n.darkHoleRate) ||
                    (n.shinyHoleRate > 0 && darkest > n.shinyLevel &&
                     uniform(random) < n.shinyHoleRate)) {
                    row[x] = 0.0f;
                    continue;
                }
            }
            if (sigma > 0) {
                z += sigma * z * z * normal(random);
            }
            if (quantum > 0) {
                z = std::round(z / quantum) * quantum;
            }
            row[x] = z < minRange || !(z > 0.0f) ? 0.0f : z;
        }
    }
}

} // namespace evlm::sim
