#include "robot/rig.h"

#include "engine/jsonerror.h"
#include "engine/knowledgebase.h"
#include "robot/armmodel.h"
#include "robot/camera/calibration.h"
#include "robot/camera/foldercamera.h"
#include "robot/camera/robotmask.h"
#include "robot/camera/v4l2camera.h"
#include "robot/detect/detectorclients.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/scenenode.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "robot/ur/urcontroller.h"
#include "robot/ur/urrobot.h"
#include "robot/ur/worldlink.h"

#include <QLoggingCategory>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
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
    const bool urlOnly =
        c.detector.rfind("http://", 0) == 0 || c.detector.rfind("https://", 0) == 0;
    s.kind = urlOnly ? "groundedsam2" : c.detector;
    s.url = urlOnly ? c.detector : c.detectorEndpoint;
    s.model = c.detectorModel;
    s.apiKey = c.detectorApiKey;
    if (s.apiKey.empty() && !c.detectorKeyEnv.empty()) {
        if (const char* key = std::getenv(c.detectorKeyEnv.c_str()))
            s.apiKey = key;
    }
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

/// A camera that is no simulator's, with what the operator should know about it.
struct LabCamera {
    std::unique_ptr<Camera> camera;
    std::vector<std::string> warnings;
    bool poseMeasured = false;
};

/// The camera's pose on the robot was never measured: a UR must not move on what it sees.
RigError unplacedCamera() {
    return RigError("the camera's pose on the robot was never measured: the UR would reach for "
                    "objects where they are not. Calibrate it first (Tools › Calibrate camera, "
                    "or explorevlm-cli calibrate) and give the file with --calibration");
}

LabCamera labCamera(const RigConfig& c, bool needPose = false) {
    LabCamera out;
    if (needPose && c.calibrationFile.empty())
        throw unplacedCamera();
    if (c.camera == "sim")
        return out;
    try {
        if (c.camera == "folder") {
            out.camera = std::make_unique<camera::FolderCamera>(c.cameraDevice);
            out.poseMeasured = true; // the recording's own camera.json
            return out;
        }
        camera::Calibration calibration = camera::typicalD435();
        if (c.calibrationFile.empty()) {
            out.warnings.push_back("no calibration file: typical D435 intrinsics, and the "
                                   "camera's pose on the robot is unknown (Tools › Calibrate)");
        } else {
            calibration = camera::readCalibration(c.calibrationFile);
            for (const std::string& w : camera::calibrationWarnings(calibration, camera::nowIso()))
                out.warnings.push_back(c.calibrationFile + ": " + w);
            out.poseMeasured = calibration.handEyeMeasured.known();
            if (needPose && !out.poseMeasured)
                throw unplacedCamera();
        }
        camera::V4l2CameraOptions o;
        if (c.camera == "realsense") {
            if (c.cameraDevice.empty()) {
                o = camera::findD435(camera::listVideoDevices());
                if (o.depthDevice.empty())
                    throw RigError("no D435 depth node found (explorevlm-cli cameras lists the "
                                   "devices); for a colour-only camera use --camera uvc");
            } else {
                const auto comma = c.cameraDevice.find(',');
                if (comma == std::string::npos)
                    throw RigError("--camera realsense takes its devices as COLOUR,DEPTH "
                                   "(/dev/video4,/dev/video2), or none to find them");
                o.colourDevice = c.cameraDevice.substr(0, comma);
                o.depthDevice = c.cameraDevice.substr(comma + 1);
            }
        } else { // uvc
            o.colourDevice = c.cameraDevice.empty()
                                 ? camera::findD435(camera::listVideoDevices()).colourDevice
                                 : c.cameraDevice;
            calibration.depth.reset();
            out.warnings.push_back("a colour-only camera: perception cannot place objects in "
                                   "3D without depth");
        }
        o.calibration = calibration;
        o.colourSize = {calibration.colour.width, calibration.colour.height};
        if (calibration.depth)
            o.depthSize = {calibration.depth->width, calibration.depth->height};
        out.camera = std::make_unique<camera::V4l2Camera>(o);
    } catch (const JsonError& e) {
        throw RigError(e.what());
    } catch (const RigError&) {
        throw;
    } catch (const std::exception& e) {
        throw RigError(std::string("the camera: ") + e.what());
    }
    return out;
}

sim::PerceptionNoise noiseOf(const RigConfig& config) {
    try {
        return sim::loadPerceptionNoise(config.perceptionNoise);
    } catch (const JsonError& e) {
        throw RigError(std::string("the perception noise: ") + e.what());
    }
}

sim::FailureProfile failuresOf(const RigConfig& config) {
    try {
        return sim::loadFailureProfile(config.failureProfile);
    } catch (const JsonError& e) {
        throw RigError(std::string("the failure profile: ") + e.what());
    }
}

class SimulatedRig final : public Rig, public Simulation {
public:
    SimulatedRig(sim::Scene scene, const RigConfig& config)
        : m_scene(std::make_unique<sim::Scene>(std::move(scene)))
        , m_arm(m_scene->world, ur5ArmModel(), armOptions(config))
        , m_camera(m_scene->world, sim::CameraSetup{}, sharedSceneRenderer())
        , m_detector(m_camera)
        , m_network(networkDetector(config))
        , m_lab(labCamera(config)) {
        m_camera.setNoise(noiseOf(config), config.seed);
        // The camera sees the arm where it is, as a lab camera does.
        m_camera.setArm([this] { return sim::armShapes(ur5ArmModel(), m_arm.state()); });
        if (m_lab.camera) {
            m_lab.warnings.insert(m_lab.warnings.begin(),
                                  "the camera does not watch the simulated arm's scene: the "
                                  "simulator's true state judges what the camera never saw");
        }
    }
    std::vector<std::string> warnings() const override { return m_lab.warnings; }

    static sim::SimulatedArmOptions armOptions(const RigConfig& config) {
        sim::SimulatedArmOptions options;
        options.timeScale = config.timeScale;
        const sim::FailureProfile failures = failuresOf(config);
        options.graspFailureRate = failures.graspMiss.value_or(config.failureRate);
        options.openFailureRate = failures.handleSlip.value_or(config.failureRate);
        options.mishaps = failures.mishaps;
        options.seed = config.seed;
        return options;
    }

    Robot& robot() override { return m_arm; }
    Camera& camera() override { return m_lab.camera ? *m_lab.camera : m_camera; }
    Detector& detector() override { return m_network ? *m_network : m_detector; }
    Simulation* simulation() override { return this; }

    const sim::Scene& scene() const override { return *m_scene; }
    bool goalReached() const override { return m_scene->goalReached(); }
    void judgeBy(const FormalGoal& goal) override { m_scene->judgeBy(goal); }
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
    LabCamera m_lab;
};

/// The lab: a UR with its gripper, a camera and a detector server; no simulator.
class LabRig final : public Rig {
public:
    explicit LabRig(const RigConfig& config);
    Robot& robot() override { return *m_robot; }
    Camera& camera() override { return *m_camera.camera; }
    Detector& detector() override { return *m_detector; }
    Simulation* simulation() override { return nullptr; }
    ArmController* controller() override { return &m_controller; }
    std::vector<std::string> warnings() const override { return m_camera.warnings; }

private:
    std::unique_ptr<ur::UrRobot> m_robot;
    ur::UrController m_controller{*m_robot};
    LabCamera m_camera;
    std::unique_ptr<Detector> m_detector;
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
        m_camera.setNoise(noiseOf(config), config.seed);
        // The camera sees the UR where its joints say it is.
        m_camera.setArm([this] { return sim::armShapes(ur5ArmModel(), m_robot.state()); });
        const ur::ConnectReport report = m_robot.driver().connect();
        if (!report.ok()) {
            throw RigError("cannot connect to the UR at " + config.robotAddress + ":\n" +
                           report.text());
        }
        try {
            m_link.connect(config.robotAddress, ur::kScenePort + config.robotPortOffset,
                           m_scene->name, true);
            if (config.robotPowerOn) {
                m_robot.driver().powerOn();
                m_robot.driver().brakeRelease();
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
        o.rtde.silenceLimit =
            std::chrono::milliseconds(static_cast<long>(std::lround(c.robotSilenceLimit * 1000)));
        o.watchdogSeconds = c.robotWatchdog;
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
    ArmController* controller() override { return &m_controller; }

    const sim::Scene& scene() const override { return *m_scene; }
    bool goalReached() const override {
        sync();
        return m_scene->goalReached();
    }
    void judgeBy(const FormalGoal& goal) override {
        sync();
        m_scene->judgeBy(goal);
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
    ur::UrController m_controller{m_robot};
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

LabRig::LabRig(const RigConfig& config)
    : m_robot(std::make_unique<ur::UrRobot>(EmulatedUrRig::urOptions(config)))
    , m_camera(labCamera(config, true))
    , m_detector(networkDetector(config)) {
    const ur::ConnectReport report = m_robot->driver().connect();
    if (!report.ok()) {
        throw RigError("cannot connect to the UR at " + config.robotAddress + ":\n" +
                       report.text());
    }
    if (config.robotPowerOn) {
        m_robot->driver().powerOn();
        m_robot->driver().brakeRelease();
    }
    // The camera's pose is measured here: every frame says where the UR itself is in it.
    m_camera.camera = std::make_unique<camera::RobotMaskingCamera>(std::move(m_camera.camera),
                                                                   *m_robot, ur5ArmModel());
}

const std::vector<std::string>& robotKinds() {
    static const std::vector<std::string> kinds{"sim", "ur"};
    return kinds;
}

const std::vector<std::string>& cameraKinds() {
    static const std::vector<std::string> kinds{"sim", "realsense", "uvc", "folder"};
    return kinds;
}

const std::vector<std::string>& detectorKinds() {
    static const std::vector<std::string> kinds{"sim", "groundedsam2", "roboflow",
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
    if (!std::isfinite(c.robotSilenceLimit) || c.robotSilenceLimit < 0.02 ||
        c.robotSilenceLimit > 5) {
        return "the UR's RTDE silence limit must be from 0.02 to 5 s, not " +
               std::to_string(c.robotSilenceLimit);
    }
    if (!std::isfinite(c.robotWatchdog) || c.robotWatchdog < 0.1 || c.robotWatchdog > 30) {
        return "the UR program's heartbeat watchdog must be from 0.1 to 30 s, not " +
               std::to_string(c.robotWatchdog);
    }
    if (!known(cameraKinds(), c.camera)) {
        return "camera '" + c.camera + "' is not a kind this build reads; use " +
               joined(cameraKinds()) + (c.camera == "d435" ? " (the D435 is 'realsense')" : "");
    }
    if (c.camera == "folder" && c.cameraDevice.empty()) {
        return "the folder camera needs its folder: --camera-device DIR (what explorevlm-cli "
               "render writes, or a session's frames/)";
    }
    if (c.failureProfile.empty()) {
        return "the failure profile must be a profile (paper, lab, harsh) or a JSON file";
    }
    if (c.perceptionNoise.empty()) {
        return "the perception noise must be a profile (none, d435, harsh) or a JSON file";
    }
    if (c.perceptionNoise != "none" && c.camera != "sim") {
        return "perception-noise '" + c.perceptionNoise +
               "' imitates a D435 and GroundedSAM2 on the simulated camera; the " + c.camera +
               " camera brings its own: leave it at none";
    }
    if (c.camera != "sim" && c.detector == "sim") {
        return "the simulated detector sees only the simulated camera's images; with camera '" +
               c.camera +
               "' give a detector server (--detector URL, or groundedsam2, roboflow, "
               "vlm with --detector-url)";
    }
    if (c.camera == "folder" && c.robot == "ur") {
        return "recorded frames cannot watch a live UR; use --camera realsense or uvc with it";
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
    if (config.robot == "ur" && config.camera != "sim") {
        rig = std::make_unique<LabRig>(config);
    } else if (config.robot == "ur") {
        rig = std::make_unique<EmulatedUrRig>(std::move(scene), config);
    } else {
        rig = std::make_unique<SimulatedRig>(std::move(scene), config);
    }
    qCInfo(lcRig,
           "rig: %s; scene %s, failure rate %.2f (profile %s), seed %llu, time scale %.2f, "
           "perception noise %s",
           rig->describe().c_str(), file.c_str(), config.failureRate, config.failureProfile.c_str(),
           static_cast<unsigned long long>(config.seed), config.timeScale,
           config.perceptionNoise.c_str());
    return rig;
}

} // namespace evlm::robot
