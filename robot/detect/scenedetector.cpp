#include "robot/detect/scenedetector.h"

#include "robot/detect/detections.h"
#include "robot/rig.h"
#include "robot/sim/renderer.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedcamera.h"
#include "robot/ur/worldlink.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace evlm::detect {

SceneDetectSource::SceneDetectSource(sim::Scene scene, const std::string& followHost,
                                     int followPort)
    : m_scene(std::make_unique<sim::Scene>(std::move(scene))) {
    m_world = &m_scene->world;
    if (!followHost.empty()) {
        m_link = std::make_unique<ur::WorldLink>();
        m_link->connect(followHost, followPort, m_scene->name, false);
    }
    m_camera = std::make_unique<sim::SimulatedCamera>(*m_world, sim::CameraSetup{},
                                                      robot::sharedSceneRenderer());
    if (m_link) {
        // The lab's camera sees the arm: so does the server's render, where the UR says it is.
        drawArm([this] { return m_link->arm(); });
    }
    m_detector = std::make_unique<sim::SimulatedDetector>(*m_camera);
}

SceneDetectSource::SceneDetectSource(const sim::World& world,
                                     std::function<std::optional<ArmState>()> arm)
    : m_world(&world) {
    m_camera = std::make_unique<sim::SimulatedCamera>(world, sim::CameraSetup{},
                                                      robot::sharedSceneRenderer());
    if (arm) {
        drawArm(std::move(arm));
    }
    m_detector = std::make_unique<sim::SimulatedDetector>(*m_camera);
}

void SceneDetectSource::drawArm(std::function<std::optional<ArmState>()> arm) {
    m_camera->setArm([arm = std::move(arm)] {
        const auto a = arm();
        return a ? sim::armShapes(robot::ur5ArmModel(), *a) : std::vector<sim::ExtraBox>{};
    });
}

double SceneDetectSource::changedFraction(const cv::Mat& image, const Frame& rendered) {
    // Pixels that differ clearly (more than a rendering's rounding in some channel): an object
    // moved, a drawer opened. A few may differ between two renderers of the same scene, and
    // along the arm's outline (its joints a sample apart, the fingers a register step): the
    // arm's own pixels, widened a little, are what both see of the robot, not of the scene.
    cv::Mat diff;
    cv::absdiff(image, rendered.rgb, diff);
    std::vector<cv::Mat> channels;
    cv::split(diff, channels);
    cv::Mat most = cv::max(channels[0], cv::max(channels[1], channels[2])) > 24;
    if (!rendered.robotMask.empty() && rendered.robotMask.size() == most.size()) {
        cv::Mat arm;
        cv::dilate(rendered.robotMask, arm, cv::Mat(), cv::Point(-1, -1), 4);
        most.setTo(0, arm);
    }
    return cv::countNonZero(most) / static_cast<double>(rendered.rgb.total());
}

SceneDetectSource::~SceneDetectSource() = default;

std::vector<Detection> SceneDetectSource::operator()(const DetectRequest& request) {
    std::lock_guard lock(m_mutex);
    if (m_link) {
        m_link->sync(m_scene->world, [this] {
            m_scene->world = sim::loadScene(m_scene->file, m_scene->world.knowledge()).world;
        });
    }
    const Frame frame = m_camera->capture();
    if (request.rgb.size() != frame.rgb.size()) {
        throw std::runtime_error("the image is " + std::to_string(request.rgb.cols) + "x" +
                                 std::to_string(request.rgb.rows) + "; this scene's camera sees " +
                                 std::to_string(frame.rgb.cols) + "x" +
                                 std::to_string(frame.rgb.rows));
    }
    const double changed = changedFraction(request.rgb, frame);
    if (changed > kMaxChangedFraction) {
        char buffer[64];
        std::snprintf(buffer, sizeof buffer, "%.2f %%", 100.0 * changed);
        throw std::runtime_error(
            std::string("the image is not the scene as this server renders it (") + buffer +
            " of its pixels differ): the server answers for its own scene only; follow an "
            "emulated UR with detect-server --follow-ur, or give it the scene the camera watches");
    }
    DetectorPrompt asked;
    asked.phrases = request.phrases;
    std::vector<Detection> out;
    for (Detection& d : m_detector->detect(frame)) {
        // A grounding detector finds only what it is asked for.
        const std::string phrase = asked.phraseFor(d.label);
        if (phrase.empty() || d.score < request.boxThreshold)
            continue;
        d.label = phrase;
        out.push_back(std::move(d));
    }
    return out;
}

} // namespace evlm::detect
