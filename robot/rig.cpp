#include "robot/rig.h"

#include "engine/jsonerror.h"
#include "engine/knowledgebase.h"
#include "robot/armmodel.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/scenenode.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"

#include <QLoggingCategory>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>

Q_LOGGING_CATEGORY(lcRig, "evlm.robot.rig", QtInfoMsg)

namespace evlm::robot {

namespace {

std::string joined(const std::vector<std::string>& kinds) {
    std::string out;
    for (std::size_t i = 0; i < kinds.size(); ++i) {
        out += (i == 0 ? "" : i + 1 == kinds.size() ? " or " : ", ") + kinds[i];
    }
    return out;
}

bool known(const std::vector<std::string>& kinds, const std::string& kind) {
    return std::find(kinds.begin(), kinds.end(), kind) != kinds.end();
}

/// One offscreen EGL context for every simulated camera of the process, made on first use and
/// kept to the end: a context costs tens of milliseconds and megabytes (and Mesa keeps some of
/// it after it is gone), the runner builds a rig per trial, and the renderer serialises its
/// calls itself.
std::shared_ptr<sim::SceneRenderer> sharedRenderer() {
    static std::mutex mutex;
    static std::shared_ptr<sim::SceneRenderer> shared;
    std::lock_guard lock(mutex);
    if (!shared) {
        shared = std::make_shared<sim::SceneRenderer>();
    }
    return shared;
}

class SimulatedRig final : public Rig, public Simulation {
public:
    SimulatedRig(sim::Scene scene, const RigConfig& config)
        : m_scene(std::make_unique<sim::Scene>(std::move(scene)))
        , m_arm(m_scene->world, ur5ArmModel(), armOptions(config))
        , m_camera(m_scene->world, sim::CameraSetup{}, sharedRenderer())
        , m_detector(m_camera) {}

    static sim::SimulatedArmOptions armOptions(const RigConfig& config) {
        sim::SimulatedArmOptions options;
        options.timeScale = config.timeScale;
        options.graspFailureRate = config.failureRate;
        options.openFailureRate = config.failureRate;
        options.seed = config.seed;
        return options;
    }

    Robot& robot() override { return m_arm; }
    Camera& camera() override { return m_camera; }
    Detector& detector() override { return m_detector; }
    Simulation* simulation() override { return this; }

    const sim::Scene& scene() const override { return *m_scene; }
    bool goalReached() const override { return m_scene->goalReached(); }
    std::string heldInTruth() const override { return m_scene->world.held(); }
    std::vector<sim::ScenePart> sceneParts(const ArmState& state) const override {
        return sim::sceneParts(m_scene->world, ur5ArmModel(), state);
    }
    sim::SimulatedArm& simulatedArm() override { return m_arm; }
    sim::SimulatedCamera& simulatedCamera() override { return m_camera; }
    sim::World& world() override { return m_scene->world; }

private:
    // The scene lives on the heap: the arm, the camera and the detector keep references into
    // its world.
    std::unique_ptr<sim::Scene> m_scene;
    sim::SimulatedArm m_arm;
    sim::SimulatedCamera m_camera;
    sim::SimulatedDetector m_detector;
};

} // namespace

const std::vector<std::string>& robotKinds() {
    static const std::vector<std::string> kinds{"sim"};
    return kinds;
}

const std::vector<std::string>& cameraKinds() {
    static const std::vector<std::string> kinds{"sim"};
    return kinds;
}

const std::vector<std::string>& detectorKinds() {
    static const std::vector<std::string> kinds{"sim"};
    return kinds;
}

std::optional<std::string> rigProblem(const RigConfig& c) {
    if (!known(robotKinds(), c.robot)) {
        return "robot '" + c.robot + "' is not a kind this build drives; use " +
               joined(robotKinds()) +
               (c.robot == "ur5" ? " (the UR5 and Robotiq drivers are not in this build yet)" : "");
    }
    if (!known(cameraKinds(), c.camera)) {
        return "camera '" + c.camera + "' is not a kind this build reads; use " +
               joined(cameraKinds()) +
               (c.camera == "realsense" ? " (the RealSense D435 reader is not in this build yet)"
                                        : "");
    }
    if (!known(detectorKinds(), c.detector)) {
        return "detector '" + c.detector + "' is not a kind this build knows; use " +
               joined(detectorKinds());
    }
    if (c.scene.empty()) {
        return "the simulated rig needs a scene: a shipped scene's name (explorevlm-cli scenes "
               "lists them) or a scene file";
    }
    if (!std::isfinite(c.failureRate) || c.failureRate < 0 || c.failureRate > 1) {
        return "the failure rate must be a probability from 0 to 1, not " +
               std::to_string(c.failureRate);
    }
    if (!std::isfinite(c.timeScale) || c.timeScale < 0 || c.timeScale > 100) {
        return "the time scale must be from 0 (instant) to 100, not " + std::to_string(c.timeScale);
    }
    return std::nullopt;
}

std::string ur5UrdfPath() {
    return resourceDir() + "/robots/ur5_robotiq.urdf"; // the one place that names the URDF
}

const ArmModel& ur5ArmModel() {
    static const ArmModel model = ArmModel::load(ur5UrdfPath()); // on first use, once
    return model;
}

std::string scenePath(const std::string& sceneOrName) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!sceneOrName.empty() && fs::is_regular_file(sceneOrName, ec)) {
        return sceneOrName;
    }
    const std::string shipped = resourceDir() + "/scenes/" + sceneOrName + ".json";
    return !sceneOrName.empty() && sceneOrName.find('/') == std::string::npos &&
                   fs::is_regular_file(shipped, ec)
               ? shipped
               : sceneOrName;
}

std::string Rig::describe() {
    return robot().description() + "; " + camera().description();
}

std::unique_ptr<Rig> makeRig(const RigConfig& config) {
    if (auto problem = rigProblem(config)) {
        throw RigError(*problem);
    }
    const std::string file = scenePath(config.scene);
    sim::Scene scene = [&] {
        try {
            return sim::loadScene(file, KnowledgeBase::builtIn());
        } catch (const JsonError& e) {
            throw RigError(e.what());
        }
    }();
    auto rig = std::make_unique<SimulatedRig>(std::move(scene), config);
    qCInfo(lcRig, "rig: %s; scene %s, failure rate %.2f, seed %llu, time scale %.2f",
           rig->describe().c_str(), file.c_str(), config.failureRate,
           static_cast<unsigned long long>(config.seed), config.timeScale);
    return rig;
}

} // namespace evlm::robot
