#include "robot/rig.h"

#include "engine/jsonerror.h"
#include "engine/knowledgebase.h"
#include "robot/armmodel.h"
#include "robot/detect/detectorclients.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/scenenode.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "robot/ur/urrobot.h"
#include "robot/ur/worldlink.h"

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

/// The network detector the description names, or null for the simulated one.
std::unique_ptr<Detector> networkDetector(const RigConfig& c) {
    if (c.detector == "sim")
        return nullptr;
    detect::DetectorSettings s;
    const bool urlOnly = c.detector.rfind("http://", 0) == 0 || c.detector.rfind("https://", 0) == 0;
    s.kind = urlOnly ? "groundedsam2" : c.detector;
    s.url = urlOnly ? c.detector : c.detectorEndpoint;
    s.model = c.detectorModel;
    s.apiKey = c.detectorApiKey;
    if (auto g = detect::groundingFormatFromString(c.detectorGrounding))
        s.grounding = *g;
    s.limits.boxThreshold = c.detectorBoxThreshold;
    s.limits.textThreshold = c.detectorTextThreshold;
    try {
        return detect::makeNetworkDetector(s);
    } catch (const detect::DetectorError& e) {
        throw RigError(e.what());
    }
}

class SimulatedRig final : public Rig, public Simulation {
public:
    SimulatedRig(sim::Scene scene, const RigConfig& config)
        : m_scene(std::make_unique<sim::Scene>(std::move(scene)))
        , m_arm(m_scene->world, ur5ArmModel(), armOptions(config))
        , m_camera(m_scene->world, sim::CameraSetup{}, sharedSceneRenderer())
        , m_detector(m_camera)
        , m_network(networkDetector(config)) {}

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
    Detector& detector() override { return m_network ? *m_network : m_detector; }
    Simulation* simulation() override { return this; }

    const sim::Scene& scene() const override { return *m_scene; }
    bool goalReached() const override { return m_scene->goalReached(); }
    std::string heldInTruth() const override { return m_scene->world.held(); }
    std::vector<sim::ScenePart> sceneParts(const ArmState& state) const override {
        return sim::sceneParts(m_scene->world, ur5ArmModel(), state);
    }
    sim::SimulatedArm* simulatedArm() override { return &m_arm; }
    sim::SimulatedCamera& simulatedCamera() override { return m_camera; }
    sim::World& world() override { return m_scene->world; }

private:
    // The scene lives on the heap: the arm, the camera and the detector keep references into
    // its world.
    std::unique_ptr<sim::Scene> m_scene;
    sim::SimulatedArm m_arm;
    sim::SimulatedCamera m_camera;
    sim::SimulatedDetector m_detector;
    std::unique_ptr<Detector> m_network;
};

} // namespace

/// An emulated UR (ur-emulator --scene) watched by the simulated camera: the UR driver over
/// real sockets, and a copy of the emulator's scene kept in step through its scene port before
/// every frame and every judgement, so perception sees what the UR did and the true state
/// judges the trial.
class EmulatedUrRig final : public Rig, public Simulation {
public:
    EmulatedUrRig(sim::Scene scene, const RigConfig& config)
        : m_scene(std::make_unique<sim::Scene>(std::move(scene)))
        , m_robot(urOptions(config))
        , m_camera(m_scene->world, sim::CameraSetup{}, sharedSceneRenderer())
        , m_syncedCamera(*this)
        , m_detector(m_camera)
        , m_network(networkDetector(config)) {
        const ur::ConnectReport report = m_robot.connect();
        if (!report.ok()) {
            throw RigError("cannot connect to the UR at " + config.robotAddress + ":\n" +
                           report.text());
        }
        try {
            m_link.connect(config.robotAddress, ur::kScenePort + config.robotPortOffset,
                           m_scene->name, true);
            if (config.robotPowerOn) {
                m_robot.powerOn();
                m_robot.brakeRelease();
            }
        } catch (const std::exception& e) {
            // The handshake went through: say so, so that a real UR's connection is checked
            // this way before its camera is in.
            throw RigError("connected to the UR at " + config.robotAddress + ":\n" + report.text() +
                           "but the simulated camera watches only an emulated UR "
                           "(explorevlm-cli ur-emulator --scene): " +
                           e.what());
        }
    }

    static ur::UrRobotOptions urOptions(const RigConfig& c) {
        ur::UrRobotOptions o;
        o.host = c.robotAddress;
        const int k = c.robotPortOffset;
        o.ports = {30004 + k, 30001 + k, 30002 + k, 29999 + k, 63352 + k};
        o.speedSlider = c.robotSpeed;
        o.flangeToTcp = ur5ArmModel().flangeToTcp;
        o.knowledge = &KnowledgeBase::builtIn();
        return o;
    }

    /// The scene as the emulator left it; a link that fails ends the primitive's frame.
    void sync() const {
        std::lock_guard lock(m_syncMutex);
        m_link.sync(m_scene->world);
    }

    Robot& robot() override { return m_robot; }
    Camera& camera() override { return m_syncedCamera; }
    Detector& detector() override { return m_network ? *m_network : m_detector; }
    Simulation* simulation() override { return this; }

    const sim::Scene& scene() const override { return *m_scene; }
    bool goalReached() const override {
        sync();
        return m_scene->goalReached();
    }
    std::string heldInTruth() const override {
        sync();
        return m_scene->world.held();
    }
    std::vector<sim::ScenePart> sceneParts(const ArmState& state) const override {
        return sim::sceneParts(m_scene->world, ur5ArmModel(), state);
    }
    sim::SimulatedArm* simulatedArm() override { return nullptr; }
    sim::SimulatedCamera& simulatedCamera() override { return m_camera; }
    sim::World& world() override { return m_scene->world; }

private:
    // The camera's frames come after the scene is brought up to date.
    class SyncedCamera : public Camera {
    public:
        explicit SyncedCamera(EmulatedUrRig& rig)
            : m_rig(rig) {}
        std::string description() const override { return m_rig.m_camera.description(); }
        Frame capture() override {
            try {
                m_rig.sync();
            } catch (const std::exception& e) {
                throw std::runtime_error(std::string("the emulator's scene port: ") + e.what());
            }
            return m_rig.m_camera.capture();
        }

    private:
        EmulatedUrRig& m_rig;
    };

    std::unique_ptr<sim::Scene> m_scene;
    ur::UrRobot m_robot;
    sim::SimulatedCamera m_camera;
    SyncedCamera m_syncedCamera;
    sim::SimulatedDetector m_detector;
    std::unique_ptr<Detector> m_network;
    mutable ur::WorldLink m_link;
    mutable std::mutex m_syncMutex;
};

/// One offscreen EGL context for every simulated camera of the process, made on first use and
/// kept to the end: a context costs tens of milliseconds and megabytes (and Mesa keeps some of
/// it after it is gone), the runner builds a rig per trial, and the renderer serialises its
/// calls itself.
std::shared_ptr<sim::SceneRenderer> sharedSceneRenderer() {
    static std::mutex mutex;
    static std::shared_ptr<sim::SceneRenderer> shared;
    std::lock_guard lock(mutex);
    if (!shared) {
        shared = std::make_shared<sim::SceneRenderer>();
    }
    return shared;
}

const std::vector<std::string>& robotKinds() {
    static const std::vector<std::string> kinds{"sim", "ur"};
    return kinds;
}

const std::vector<std::string>& cameraKinds() {
    static const std::vector<std::string> kinds{"sim"};
    return kinds;
}

const std::vector<std::string>& detectorKinds() {
    static const std::vector<std::string> kinds{"sim",      "groundedsam2",        "roboflow",
                                                "roboflow-yolo-world", "vlm"};
    return kinds;
}

std::optional<std::string> rigProblem(const RigConfig& c) {
    if (!known(robotKinds(), c.robot)) {
        return "robot '" + c.robot + "' is not a kind this build drives; use " +
               joined(robotKinds()) + (c.robot == "ur5" ? " (the UR5 is 'ur')" : "");
    }
    if (c.robot == "ur" && c.robotAddress.empty()) {
        return "the UR needs its controller's address: --robot-host 192.168.1.10 (or "
               "127.0.0.1 for explorevlm-cli ur-emulator)";
    }
    if (c.robotPortOffset < 0 || c.robotPortOffset > ur::kMaxPortOffset) {
        return "the UR's port offset must be from 0 to " + std::to_string(ur::kMaxPortOffset) +
               " (the gripper's port 63352 plus it must stay a port), not " +
               std::to_string(c.robotPortOffset);
    }
    if (!std::isfinite(c.robotSpeed) || c.robotSpeed <= 0 || c.robotSpeed > 1) {
        return "the UR's speed slider must be above 0 and at most 1, not " +
               std::to_string(c.robotSpeed);
    }
    if (!known(cameraKinds(), c.camera)) {
        return "camera '" + c.camera + "' is not a kind this build reads; use " +
               joined(cameraKinds()) +
               (c.camera == "realsense" ? " (the RealSense D435 reader is not in this build yet)"
                                        : "");
    }
    const bool detectorUrl =
        c.detector.rfind("http://", 0) == 0 || c.detector.rfind("https://", 0) == 0;
    if (!detectorUrl && !known(detectorKinds(), c.detector)) {
        return "detector '" + c.detector + "' is not a kind this build knows; use " +
               joined(detectorKinds()) + ", or a GroundedSAM2-style server's URL";
    }
    if (!detectorUrl && c.detector != "sim" && c.detectorEndpoint.empty()) {
        return "the " + c.detector + " detector needs its server's URL: --detector-url " +
               (c.detector == "vlm" ? "http://gpu-box:8000/v1" : "http://gpu-box:9001");
    }
    if (c.detector == "vlm" && c.detectorModel.empty()) {
        return "the vlm detector needs the grounding model's name: --detector-model "
               "Qwen/Qwen2.5-VL-7B-Instruct";
    }
    if (!detect::groundingFormatFromString(c.detectorGrounding)) {
        return "the grounding format '" + c.detectorGrounding +
               "' is not one this build reads; use qwen2.5-vl, qwen2-vl or qwen3-vl";
    }
    for (const double t : {c.detectorBoxThreshold, c.detectorTextThreshold}) {
        if (!std::isfinite(t) || t < 0 || t > 1)
            return "the detector's thresholds must be from 0 to 1, not " + std::to_string(t);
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
    std::unique_ptr<Rig> rig;
    if (config.robot == "ur") {
        rig = std::make_unique<EmulatedUrRig>(std::move(scene), config);
    } else {
        rig = std::make_unique<SimulatedRig>(std::move(scene), config);
    }
    qCInfo(lcRig, "rig: %s; scene %s, failure rate %.2f, seed %llu, time scale %.2f",
           rig->describe().c_str(), file.c_str(), config.failureRate,
           static_cast<unsigned long long>(config.seed), config.timeScale);
    return rig;
}

} // namespace evlm::robot
