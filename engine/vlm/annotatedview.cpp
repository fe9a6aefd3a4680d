#include "engine/vlm/annotatedview.h"

#include <QByteArray>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>

namespace evlm::vlm {

namespace {

// Distinct, saturated colours (RGB), reused in turn.
const cv::Scalar kPalette[] = {{230, 25, 75},  {60, 180, 75},  {0, 130, 200},  {245, 130, 48},
                               {145, 30, 180}, {70, 240, 240}, {240, 50, 230}, {210, 245, 60},
                               {0, 128, 128},  {170, 110, 40}, {128, 0, 0},    {0, 0, 128}};

} // namespace

std::vector<std::string> idsByDetection(const SceneGraph& graph, std::size_t detectionCount) {
    std::vector<std::string> ids(detectionCount);
    const std::string prefix = "detection:";
    for (const auto& n : graph.nodes) {
        if (n.mask.rfind(prefix, 0) != 0) {
            continue;
        }
        try {
            const auto i = std::stoul(n.mask.substr(prefix.size()));
            if (i < detectionCount) {
                ids[i] = n.id;
            }
        } catch (const std::exception&) {
            // not a detection reference: nothing to label
        }
    }
    return ids;
}

cv::Mat annotateDetections(const cv::Mat& rgb, const std::vector<Detection>& detections,
                           const std::vector<std::string>& labels) {
    cv::Mat out = rgb.clone();
    if (out.empty()) {
        return out;
    }
    // Masks first, so that no tint covers a label.
    for (std::size_t i = 0; i < detections.size() && i < labels.size(); ++i) {
        const auto& d = detections[i];
        if (labels[i].empty() || d.mask.size() != out.size()) {
            continue;
        }
        const cv::Scalar c = kPalette[i % std::size(kPalette)];
        cv::Mat tint(out.size(), out.type(), c);
        cv::Mat blended;
        cv::addWeighted(out, 0.6, tint, 0.4, 0.0, blended);
        blended.copyTo(out, d.mask);
        std::vector<std::vector<cv::Point>> contours;
        cv::findContours(d.mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
        cv::drawContours(out, contours, -1, c, 1, cv::LINE_AA);
    }
    for (std::size_t i = 0; i < detections.size() && i < labels.size(); ++i) {
        const auto& d = detections[i];
        if (labels[i].empty()) {
            continue;
        }
        const cv::Scalar c = kPalette[i % std::size(kPalette)];
        const cv::Rect box(d.box.x, d.box.y, d.box.width, d.box.height);
        cv::rectangle(out, box, c, 1, cv::LINE_AA);
        int baseline = 0;
        const double scale = 0.4;
        const cv::Size text =
            cv::getTextSize(labels[i], cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
        cv::Point at(box.x, std::max(text.height + 2, box.y - 2));
        at.x = std::clamp(at.x, 0, std::max(0, out.cols - text.width - 2));
        cv::rectangle(out, {at.x, at.y - text.height - 2}, {at.x + text.width + 2, at.y + 2}, c,
                      cv::FILLED);
        cv::putText(out, labels[i], {at.x + 1, at.y}, cv::FONT_HERSHEY_SIMPLEX, scale,
                    cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    }
    return out;
}

ImagePart pngPart(const cv::Mat& rgb, const std::string& detail) {
    if (rgb.empty()) {
        throw std::runtime_error("the camera gave no image to show the VLM");
    }
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", bgr, png)) {
        throw std::runtime_error("the camera image could not be encoded as PNG");
    }
    const QByteArray encoded =
        QByteArray(reinterpret_cast<const char*>(png.data()), static_cast<qsizetype>(png.size()))
            .toBase64();
    return {"image/png", encoded.toStdString(), detail};
}

} // namespace evlm::vlm
