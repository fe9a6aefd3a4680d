#pragma once

// What `explorevlm-cli detect-server --scene` answers from: the simulated camera's instance
// masks of a scene, so that a run can be rehearsed over the GroundedSAM2 wire format. Each
// request's image is compared with the scene as the server renders it: an image of another
// scene, or of the scene in another state, is refused (HTTP 409) instead of answered with
// masks of something else. The scene follows an emulated UR's scene port when given one, or
// a world in this process (tests, the console's rehearsal).

#include "engine/robot.h"
#include "robot/detect/detectserver.h"

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace evlm::sim {
struct Scene;
class World;
class SimulatedCamera;
class SimulatedDetector;
} // namespace evlm::sim

namespace evlm::ur {
class WorldLink;
}

namespace evlm::detect {

class SceneDetectSource {
public:
    /// A scene of its own, still or following the emulator at host:port (its scene port).
    explicit SceneDetectSource(sim::Scene scene, const std::string& followHost = {},
                               int followPort = 0);
    /// A world that lives elsewhere in this process (it must outlive the source), with the arm
    /// its camera sees, asked for at each request (none: no arm in view).
    explicit SceneDetectSource(const sim::World& world,
                               std::function<std::optional<ArmState>()> arm = {});
    ~SceneDetectSource();

    /// Answers one request (DetectServer::Source); throws std::runtime_error for an image that
    /// is not the scene as it stands.
    std::vector<Detection> operator()(const DetectRequest& request);

    /// The share of clearly different pixels above which an image is not the scene's.
    static constexpr double kMaxChangedFraction = 0.001;
    /// The share of `image`'s pixels that clearly differ from `rendered`, leaving out the arm
    /// (the rendered frame's robot mask, widened by a few pixels).
    static double changedFraction(const cv::Mat& image, const Frame& rendered);

private:
    /// The camera draws the arm where `arm` says it is at each request.
    void drawArm(std::function<std::optional<ArmState>()> arm);

    std::unique_ptr<sim::Scene> m_scene;
    const sim::World* m_world = nullptr;
    std::unique_ptr<sim::SimulatedCamera> m_camera;
    std::unique_ptr<sim::SimulatedDetector> m_detector;
    std::unique_ptr<ur::WorldLink> m_link;
    std::mutex m_mutex;
};

} // namespace evlm::detect
