#include "robot/sim/simulatedcamera.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <stdexcept>

namespace evlm::sim {

SimulatedCamera::SimulatedCamera(const World& world, CameraSetup setup,
                                 std::shared_ptr<SceneRenderer> renderer)
    : m_world(world)
    , m_setup(setup)
    , m_renderer(renderer ? std::move(renderer)
                          : std::make_shared<SceneRenderer>(setup.intrinsics.width,
                                                            setup.intrinsics.height)) {}

Frame SimulatedCamera::capture() {
    RenderedImages images =
        m_renderer->render(m_world, m_setup, m_extras ? m_extras() : std::vector<ExtraBox>{});
    Frame frame;
    frame.rgb = images.rgb;
    frame.depth = images.depth;
    frame.intrinsics = m_setup.intrinsics;
    frame.cameraToBase = m_setup.cameraToBase();
    frame.sequence = ++m_sequence;
    m_truth.sequence = frame.sequence;
    m_truth.ids = images.ids;
    m_truth.objectIds.clear();
    m_truth.categories.clear();
    for (const auto& o : m_world.objects()) {
        m_truth.objectIds.push_back(o.id);
        m_truth.categories.push_back(o.category);
    }
    return frame;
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
    std::vector<int> pixels(truth.objectIds.size() + 1, 0);
    for (int y = 0; y < truth.ids.rows; ++y) {
        const auto* row = truth.ids.ptr<std::uint16_t>(y);
        for (int x = 0; x < truth.ids.cols; ++x) {
            if (row[x] < pixels.size()) {
                ++pixels[row[x]];
            }
        }
    }
    std::vector<Detection> out;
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
    }
    return out;
}

} // namespace evlm::sim
