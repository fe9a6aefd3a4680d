#pragma once

// What a VLM module is shown of a frame: the colour image with every detection's mask tinted,
// outlined, boxed and labelled with its id (the paper's annotated image), as a PNG image part.

#include "engine/camera.h"
#include "engine/vlm/chatclient.h"

#include <string>
#include <vector>

namespace evlm::vlm {

/// The id of the node made from each detection, read from the nodes' mask references
/// ("detection:3"); empty for a detection that made no node.
std::vector<std::string> idsByDetection(const SceneGraph& graph, std::size_t detectionCount);

/// A copy of `rgb` (RGB order) with detection i drawn in its own colour and labelled labels[i];
/// detections whose label is empty are not drawn.
cv::Mat annotateDetections(const cv::Mat& rgb, const std::vector<Detection>& detections,
                           const std::vector<std::string>& labels);

/// The image as a base64 PNG part. Throws std::runtime_error when it cannot be encoded.
ImagePart pngPart(const cv::Mat& rgb, const std::string& detail = "high");

} // namespace evlm::vlm
