#pragma once

// What every detector client shares: the text prompt built from the goal and the knowledge
// base, COCO run-length masks, polygon and box-plus-depth masks, and the checks every answer
// passes before perception sees it (boxes inside the frame, masks the frame's size, labels
// from the prompt, thresholds, class-agnostic suppression of duplicates, handles and doors
// folded into the furniture they belong to).

#include "engine/camera.h"

#include <nlohmann/json_fwd.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace evlm {
class KnowledgeBase;
}

namespace evlm::detect {

/// A detector's answer that cannot be used; what() names the server, the field and the fix.
class DetectorError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The phrases a detector is asked to find, lower case, in the order they are sent.
struct DetectorPrompt {
    std::vector<std::string> phrases; ///< "banana", "water bottle", "drawer", "handle"
    /// Grounding DINO's form: each phrase ending in a dot, "banana. water bottle. drawer."
    std::string text() const;
    /// The phrase a detector's label stands for: itself, or the one phrase it is a whole-word
    /// part of ("bottle" of "water bottle"); empty when it stands for none or several.
    std::string phraseFor(const std::string& label) const;
};

/// The parts found on furniture rather than objects of their own: folded into the furniture.
inline constexpr const char* kPartPhrases[] = {"handle", "door"};

/// The goal's objects first (a category it names, or every category of a kind it names:
/// "fruits"), then the furniture and containers the planner needs, then every other
/// category of the knowledge base, then the parts (handle, door). `maxPhrases` > 0 cuts the
/// list (a model's text limit); the goal's and the parts are kept.
DetectorPrompt detectorPrompt(const std::string& goal, const KnowledgeBase& kb,
                              std::size_t maxPhrases = 0);

/// Thresholds and suppression, per request.
struct DetectionLimits {
    double boxThreshold = 0.35;  ///< instances scored below it are dropped
    double textThreshold = 0.25; ///< sent to the server (the phrase match it keeps)
    double duplicateIou = 0.7;   ///< a box overlapping a better one this much is a duplicate
    int minPixels = 30;          ///< masks smaller than this are slivers, dropped
};

/// One instance as a server gave it, before the checks.
struct RawInstance {
    std::string label;
    double score = 1.0;
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0; ///< pixels of the frame, corners
    cv::Mat mask;                          ///< CV_8UC1 or empty (then made from the box)
};

/// What the checks did to an answer, for the log and the console's overlay.
struct CheckReport {
    std::vector<std::string> notes; ///< "dropped 'chair' (not asked for)", one per change
};

/// Checks and completes a server's instances for `frame`: boxes clamped to the frame (a box
/// wholly outside it is dropped), masks that are not the frame's size refused (DetectorError
/// naming `server`), labels mapped onto the prompt's phrases (others dropped), scores below
/// the box threshold dropped, missing masks made from box and depth, duplicates suppressed
/// whatever their labels, handles and doors folded into the furniture that holds them.
std::vector<Detection> checkedDetections(std::vector<RawInstance> raw, const Frame& frame,
                                         const DetectorPrompt& prompt,
                                         const DetectionLimits& limits, const std::string& server,
                                         CheckReport* report = nullptr);

/// COCO run-length encoding of a mask, column-major, as pycocotools writes it:
/// `{"size": [h, w], "counts": "..."}` (compressed) or counts as a list of numbers.
/// Throws DetectorError naming what is wrong (the characters, the total, the size).
cv::Mat decodeCocoRle(const nlohmann::json& segmentation);
/// The compressed form of a CV_8UC1 mask (non-zero is inside).
nlohmann::json encodeCocoRle(const cv::Mat& mask);

/// A mask from polygons in pixels ([[x, y], ...] each), filled, of the given size.
cv::Mat polygonMask(const std::vector<std::vector<cv::Point2f>>& polygons, cv::Size size);

/// A mask for an instance known only by its box: the pixels inside the box whose depth lies
/// near the object's (the depth at the box's middle, the nearer surface when it is hollow),
/// joined to the middle; the whole box where the frame has no depth there. Pixels `exclude`
/// marks (what smaller instances already hold) are never its; a `holder` (furniture that holds
/// other instances) takes the rest of its box.
cv::Mat maskFromBox(const Frame& frame, const cv::Rect& box, const cv::Mat& exclude = {},
                    bool holder = false);

/// Intersection over union of two boxes.
double iou(const cv::Rect& a, const cv::Rect& b);

} // namespace evlm::detect
