#pragma once

// The rig's one description: what the command line's --robot / --camera / --detector flags,
// the console's Settings and the tests all fill, and robot/rig.h's factory builds. Plain data
// in one vocabulary (the kinds as the factory names them: "sim", "ur", "realsense", ...),
// compared by operator==, saved and loaded in one place (saveRigConfig / loadRigConfig).

#include <cstdint>
#include <string>

class QSettings;

namespace evlm {

/// A rig as a description: what a command line's --robot / --camera / --detector flags and the
/// console's Settings map onto (each in one place).
struct RigConfig {
    std::string robot = "sim"; ///< "sim" (the simulated UR5 with its 2F-85), "ur"
    std::string robotAddress;  ///< a UR controller's address; unused by "sim"
    int robotPortOffset = 0;   ///< added to the UR's ports (an emulator beside another)
    double robotSpeed = 0.1;   ///< the UR's speed slider, 0..1 (starts low, as on the pendant)
    bool robotPowerOn = false; ///< power the UR on and release its brakes after connecting
    /// How long the UR's RTDE stream may fall silent before the driver takes the controller for
    /// down and stops (s). Strict in the lab; a test's in-process emulator on a loaded machine
    /// needs more.
    double robotSilenceLimit = 0.1;
    /// How long each program the UR runs lets the driver's heartbeat stay unchanged before it
    /// stops the arm (s of controller time): an emulator on a faster clock needs more.
    double robotWatchdog = 0.5;
    /// "sim" (the simulated D435, rendered offscreen), "realsense" (a D435 through V4L2),
    /// "uvc" (a colour-only webcam), "folder" (recorded frames replayed)
    std::string camera = "sim";
    /// "folder": the folder; "realsense": "COLOUR,DEPTH" device nodes, empty to find the D435;
    /// "uvc": the device node, empty for the first webcam. Unused by "sim".
    std::string cameraDevice;
    /// The rig's calibration file (intrinsics, depth → colour, camera → base); empty: the
    /// typical D435 values, camera pose unknown. Unused by "sim" and "folder".
    std::string calibrationFile;
    /// "sim" (masks from the simulated camera's instance image), "groundedsam2" (a
    /// GroundedSAM2-style server), "roboflow" / "roboflow-yolo-world" (Roboflow Inference with
    /// SAM 2), "vlm" (boxes from a grounding VLM, masks from box and depth); an http(s) URL
    /// alone means a GroundedSAM2-style server there.
    std::string detector = "sim";
    std::string detectorEndpoint; ///< the detector's URL (a VLM's base URL); unused by "sim"
    std::string detectorModel;    ///< "vlm": the grounding model's name
    std::string detectorGrounding = "qwen2.5-vl"; ///< "vlm": qwen2.5-vl, qwen2-vl or qwen3-vl
    /// The environment variable that holds the detector server's API key: what a saved
    /// description keeps (the key itself is never stored).
    std::string detectorKeyEnv;
    /// The key itself, when given so; else read from detectorKeyEnv as the rig is built.
    /// Never logged, never saved.
    std::string detectorApiKey;
    double detectorBoxThreshold = 0.35;
    double detectorTextThreshold = 0.25;
    /// The simulator's world: a shipped scene's name ("task5_fruit_drawer") or a scene file.
    std::string scene = "task5_fruit_drawer";
    double failureRate = 0.0; ///< the simulator's injected GRASP and OPEN failures, 0..1
    /// Which failures the simulator injects: "paper" (only the paper's, at failureRate), "lab",
    /// "harsh" or a JSON file (robot/sim/failureprofile.h); drawn from `seed`.
    std::string failureProfile = "paper";
    std::uint64_t seed = 1; ///< of the injected failures
    double timeScale = 0.0; ///< the simulated arm's speed: 0 instant, 1 real time
    /// The simulated camera's and detector's imperfections: a profile (none, d435, harsh) or a
    /// JSON file (robot/sim/perceptionnoise.h); its noise is drawn from `seed`. Only "none"
    /// with a real camera.
    std::string perceptionNoise = "none";

    bool operator==(const RigConfig&) const = default;
    /// The same rig, whatever the world's speed, failures and seed (what a running rig
    /// changes without being built again) and the robot's speed slider (the robot panel moves
    /// it live).
    bool sameDevices(const RigConfig& other) const;
};
/// Reads a description saved by saveRigConfig, each field from its key, missing ones from
/// `defaults`; the console's older spellings ("simulated", "ur5") are read as the kinds they
/// meant. Numbers out of range are clamped.
RigConfig loadRigConfig(const QSettings& settings, const RigConfig& defaults = {});
/// Writes every field but the API key and the seed.
void saveRigConfig(QSettings& settings, const RigConfig& config);

} // namespace evlm
