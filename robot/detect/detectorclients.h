#pragma once

// The detectors a lab runs on a GPU box, as clients of their HTTP APIs (libcurl through
// engine/http): a GroundedSAM2-style server, Roboflow Inference (Grounding DINO or YOLO-World
// for boxes, SAM 2 for masks), and a VLM that grounds phrases in boxes (Qwen2.5-VL, Qwen2-VL,
// Qwen3-VL) through the OpenAI-compatible chat client. Each asks for the prompt's phrases, checks
// the answer (detections.h) and throws DetectorError naming the server's answer when it cannot
// be used: the loop then ends the run before anything moves.

#include "robot/detect/detections.h"

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace evlm::vlm {
class ChatBackend;
}

namespace evlm::detect {

/// The coordinate conventions of VLM grounding, named as in the settings.
enum class GroundingFormat {
    Qwen25Absolute, ///< "qwen2.5-vl": bbox_2d in pixels of the image as the model resized it
    Normalised1000, ///< "qwen2-vl", "qwen3-vl": bbox_2d from 0 to 1000 on both axes
};
std::optional<GroundingFormat> groundingFormatFromString(const std::string& name);
std::string nameOf(GroundingFormat format);

struct DetectorSettings {
    /// "groundedsam2" (POST the URL), "roboflow" (Grounding DINO at URL/grounding_dino/infer),
    /// "roboflow-yolo-world" (URL/yolo_world/infer), "vlm" (chat completions at a base URL).
    std::string kind = "groundedsam2";
    std::string url;
    std::string apiKey; ///< Roboflow's api_key, a VLM server's bearer key; never logged
    std::string model;  ///< vlm: the model that grounds
    GroundingFormat grounding = GroundingFormat::Qwen25Absolute;
    bool sam2Masks = true; ///< roboflow: ask SAM 2 for masks (else masks from box and depth)
    DetectionLimits limits;
    double connectTimeoutSeconds = 5.0;
    double timeoutSeconds = 30.0;
    /// The prompt's length in phrases; the goal's phrases and the parts are always kept, and a
    /// cut keeps general words before compound ones. 0: every category of the knowledge base.
    std::size_t maxPhrases = 0;
};

/// What one call sent and got, for the console's overlay and the session record.
struct DetectorExchange {
    std::string server;
    std::string prompt;
    cv::Mat imageSent;  ///< RGB, what went over the wire
    std::string answer; ///< the raw body (cut at 64 kB)
    std::vector<Detection> detections;
    CheckReport report;
    double seconds = 0.0;
    std::int64_t frameSequence = 0;
};

/// The part every network detector shares: the prompt from the goal, the cancel flag, the
/// record of the last exchange.
class NetworkDetector : public Detector {
public:
    void setGoal(const std::string& goal) override;
    void setCancelFlag(const std::atomic<bool>* cancel) override { m_cancel.store(cancel); }
    std::vector<Detection> detect(const Frame& frame) final;

    DetectorExchange lastExchange() const;
    std::optional<DetectorDiagnostics> diagnostics() const override;
    const DetectorPrompt& prompt() const { return m_prompt; }

protected:
    explicit NetworkDetector(DetectorSettings settings);
    /// One call: the instances as the server gave them. `exchange` gets the body.
    virtual std::vector<RawInstance> ask(const Frame& frame, DetectorExchange& exchange) = 0;
    /// POSTs JSON to `url`; the body of a 2xx answer, else DetectorError naming the status
    /// and the server's words.
    std::string post(const std::string& url, const std::string& body,
                     std::vector<std::string> headers = {}) const;

    DetectorSettings m_settings;
    DetectorPrompt m_prompt;
    std::atomic<const std::atomic<bool>*> m_cancel{nullptr};

private:
    mutable std::mutex m_mutex;
    DetectorExchange m_last;
};

/// A GroundedSAM2-style server (README: "A detector server of your own"):
/// POST {image: base64 PNG, text_prompt: "banana. drawer.", box_threshold, text_threshold}
/// answered {annotations: [{class_name, bbox: [x0, y0, x1, y1], score,
/// segmentation: {size: [h, w], counts}}]}.
class GroundedSamDetector final : public NetworkDetector {
public:
    explicit GroundedSamDetector(DetectorSettings settings);
    std::string description() const override;

private:
    std::vector<RawInstance> ask(const Frame& frame, DetectorExchange& exchange) override;
};

/// Roboflow Inference: boxes from Grounding DINO or YOLO-World, masks from SAM 2.
class RoboflowDetector final : public NetworkDetector {
public:
    explicit RoboflowDetector(DetectorSettings settings);
    std::string description() const override;

private:
    std::vector<RawInstance> ask(const Frame& frame, DetectorExchange& exchange) override;
};

/// A VLM asked for boxes of the prompt's phrases; masks from box and depth.
class VlmGroundingDetector final : public NetworkDetector {
public:
    VlmGroundingDetector(DetectorSettings settings, std::unique_ptr<vlm::ChatBackend> chat);
    ~VlmGroundingDetector() override;
    std::string description() const override;

private:
    std::vector<RawInstance> ask(const Frame& frame, DetectorExchange& exchange) override;
    std::unique_ptr<vlm::ChatBackend> m_chat;
};

/// Builds the detector the settings name; throws DetectorError for a kind or URL it cannot use.
std::unique_ptr<NetworkDetector> makeNetworkDetector(const DetectorSettings& settings);

// The answers' parsers, public for the tests and the fuzz target. Each throws DetectorError
// (and nothing else) naming the field at fault.

/// A GroundedSAM2-style answer.
std::vector<RawInstance> parseGroundedSamAnswer(const std::string& body, cv::Size frame);
/// Roboflow's object-detection answer (x, y the box's centre).
std::vector<RawInstance> parseRoboflowBoxes(const std::string& body);
/// Roboflow's SAM 2 answer: the polygons of the first (best) prediction as a mask.
cv::Mat parseRoboflowSam2(const std::string& body, cv::Size frame);
/// A VLM's grounding answer (a JSON list, bare or in a ```json fence, or an object holding
/// one), boxes turned into pixels of the frame. `modelInput` is the image size the model saw
/// (after Qwen2.5-VL's resize to multiples of 28).
std::vector<RawInstance> parseGroundingAnswer(const std::string& text, GroundingFormat format,
                                              cv::Size frame, cv::Size modelInput);
/// Qwen2.5-VL's resize: each side a multiple of 28, the area between 4·28² and 16384·28²,
/// the aspect kept.
cv::Size qwenResize(cv::Size image, int minPixels = 4 * 28 * 28, int maxPixels = 16384 * 28 * 28);

} // namespace evlm::detect
