// Perception noise profile files on arbitrary bytes: the reader refuses with a JsonError naming
// the field, and nothing else leaves it; a profile it accepts perturbs a small depth image and
// a camera pose without throwing and without values outside what a depth image holds.

#include "engine/jsonerror.h"
#include "engine/jsontext.h"
#include "robot/sim/perceptionnoise.h"

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const evlm::sim::PerceptionNoise noise =
            evlm::sim::readPerceptionNoise(evlm::parseJsonText(text));
        cv::Mat depth(24, 32, CV_32FC1, cv::Scalar(0.9f));
        depth(cv::Rect(8, 8, 8, 8)).setTo(0.6f);
        const cv::Mat rgb(24, 32, CV_8UC3, cv::Scalar(20, 200, 250));
        std::mt19937_64 random(size);
        evlm::sim::addDepthNoise(depth, rgb, noise.depth, random);
        for (int y = 0; y < depth.rows; ++y) {
            for (int x = 0; x < depth.cols; ++x) {
                const float z = depth.at<float>(y, x);
                if (!std::isfinite(z) || z < 0) {
                    std::abort(); // a depth image holds metres or 0
                }
            }
        }
        const auto pose =
            evlm::sim::miscalibrated(Eigen::Isometry3d::Identity(), noise.calibration, size);
        if (!pose.matrix().allFinite()) {
            std::abort();
        }
        (void)evlm::sim::readPerceptionNoise(evlm::sim::toJson(noise));
    } catch (const evlm::JsonError&) {
    }
    return 0;
}
