// Every reader of a detector's answer, and the detection server's request reader, on arbitrary
// bytes (the first byte picks the reader): each lets only its own error type out
// (DetectorError, BadRequest), and what it returns passes the answer checks without throwing
// anything else.

#include "robot/detect/detections.h"
#include "robot/detect/detectorclients.h"
#include "robot/detect/detectserver.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace {

evlm::Frame frame() {
    static const evlm::Frame f = [] {
        evlm::Frame out;
        out.rgb = cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 90, 90));
        out.depth = cv::Mat(48, 64, CV_32FC1, cv::Scalar(1.0f));
        out.depth(cv::Rect(20, 10, 10, 8)).setTo(0.8f);
        return out;
    }();
    return f;
}

void check(std::vector<evlm::detect::RawInstance> raw) {
    evlm::detect::DetectorPrompt prompt;
    prompt.phrases = {"banana", "water bottle", "drawer", "handle", "door"};
    (void)evlm::detect::checkedDetections(std::move(raw), frame(), prompt, {}, "fuzz");
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) {
        return 0;
    }
    const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
    const cv::Size small(64, 48);
    try {
        switch (data[0] % 6) {
        case 0:
            check(evlm::detect::parseGroundedSamAnswer(text, small));
            break;
        case 1:
            check(evlm::detect::parseRoboflowBoxes(text));
            break;
        case 2:
            (void)evlm::detect::parseRoboflowSam2(text, small);
            break;
        case 3:
            check(evlm::detect::parseGroundingAnswer(
                text,
                data[0] % 2 ? evlm::detect::GroundingFormat::Normalised1000
                            : evlm::detect::GroundingFormat::Qwen25Absolute,
                small, evlm::detect::qwenResize(small)));
            break;
        case 4: {
            const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
            if (!j.is_discarded()) {
                const cv::Mat m = evlm::detect::decodeCocoRle(j);
                if (m.total() <= 1 << 16) {
                    (void)evlm::detect::encodeCocoRle(m);
                }
            }
            break;
        }
        default:
            (void)evlm::detect::parseDetectRequest(text);
            break;
        }
    } catch (const evlm::detect::DetectorError&) {
    } catch (const evlm::detect::BadRequest&) {
    }
    return 0;
}
