#pragma once

// A GroundedSAM2-style detection server on a TCP port: POST /detect with
// {image: base64 PNG, text_prompt, box_threshold, text_threshold} is answered
// {annotations: [{class_name, bbox, score, segmentation: COCO RLE}], img_width, img_height,
// box_format: "xyxy"} — the wire format of README's "A detector server of your own", spoken
// by `explorevlm-cli detect-server` from the simulator's instance masks so that the whole loop
// can be rehearsed over the real protocol, and by tests. HTTP/1.1, one request a connection.

#include "engine/camera.h"

#include <atomic>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace evlm::detect {

struct DetectRequest {
    cv::Mat rgb; ///< the decoded image, RGB
    std::string textPrompt;
    std::vector<std::string> phrases; ///< the prompt split at its dots, trimmed
    double boxThreshold = 0.35;
    double textThreshold = 0.25;
};

/// A request body the server cannot use; what() says what is wrong (answered HTTP 400).
class BadRequest : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Reads a request body; throws BadRequest and nothing else.
DetectRequest parseDetectRequest(const std::string& body);

/// The answer's JSON for detections in an image of `size`.
std::string detectAnswer(const std::vector<Detection>& detections, cv::Size size);

class DetectServer {
public:
    /// Answers a request; throws BadRequest (HTTP 400), std::runtime_error (HTTP 409, e.g. an
    /// image of another scene) .
    using Source = std::function<std::vector<Detection>(const DetectRequest&)>;

    /// Listens on host:port (0: any free port); throws std::runtime_error naming the port.
    DetectServer(Source source, const std::string& host = "127.0.0.1", int port = 0);
    ~DetectServer();
    DetectServer(const DetectServer&) = delete;
    DetectServer& operator=(const DetectServer&) = delete;

    int port() const;
    /// "http://127.0.0.1:PORT/detect"
    std::string url() const;
    int requestsServed() const { return m_served.load(); }

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    std::atomic<int> m_served{0};
};

} // namespace evlm::detect
