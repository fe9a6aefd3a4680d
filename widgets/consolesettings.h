#pragma once

// What the operator sets in the settings dialog, kept in the user's settings file (never in a
// session): the robot, the scene, each module's backend, the VLM endpoint with its key, failure
// injection, the speed, the language and where prompts and sessions go.

#include "engine/modulestack.h"
#include "engine/vlm/chatclient.h"

#include <QString>

class QSettings;

namespace evlm::widgets {

struct ConsoleSettings {
    QString robot = QStringLiteral("simulated"); ///< "simulated" or "ur5"
    QString robotAddress;                        ///< the UR5's IP address
    int robotPortOffset = 0;   ///< added to the UR's ports (an emulator beside another)
    double robotSpeed = 0.1;   ///< the UR's speed slider at connect, 0..1 (starts low)
    bool robotPowerOn = false; ///< power on and release the brakes right after connecting
    /// "simulated", "realsense" (a D435 through V4L2), "uvc" (a colour-only webcam) or
    /// "folder" (recorded frames)
    QString camera = QStringLiteral("simulated");
    QString cameraDevice;    ///< realsense "COLOUR,DEPTH" nodes (empty: found), uvc, folder
    QString calibrationFile; ///< the rig's calibration (Tools › Calibrate camera writes it)
    /// The simulated camera's and detector's noise: "none", "d435", "harsh" or a profile file
    QString perceptionNoise = QStringLiteral("none");
    /// "simulated", "groundedsam2", "roboflow", "roboflow-yolo-world" or "vlm"
    QString detector = QStringLiteral("simulated");
    QString detectorUrl;
    QString detectorModel;                                    ///< vlm: the grounding model
    QString detectorGrounding = QStringLiteral("qwen2.5-vl"); ///< vlm: how boxes are written
    QString detectorKeyEnv;                                   ///< the variable with its API key
    double boxThreshold = 0.35;
    double textThreshold = 0.25;
    QString scene = QStringLiteral("task5_fruit_drawer"); ///< a shipped scene's name or a file
    evlm::BackendChoice backends;
    evlm::vlm::ServerKind server = evlm::vlm::ServerKind::OpenAI;
    QString baseUrl; ///< empty: the server kind's default
    QString model;   ///< empty: the server kind's default
    QString apiKey;  ///< empty: read from the variable apiKeyEnv names
    QString apiKeyEnv = QStringLiteral("OPENAI_API_KEY");
    evlm::vlm::GraphFormat graphFormat = evlm::vlm::GraphFormat::Json;
    double failureRate = 0.0; ///< injected GRASP and OPEN failures in the simulator
    /// Which failures the simulator injects: paper, lab, harsh or a JSON profile's path.
    QString failureProfile = QStringLiteral("paper");
    double timeScale = 0.3; ///< 0 instant, 1 real time
    int maxSteps = 40;
    int giveUpAfter = 12; ///< the offline planner gives up on a step failing this often; 0 never
    QString language;     ///< "", "en" or "zh_CN"
    double promptPricePerMillion = 2.50;     ///< US$ per million prompt tokens (GPT-4o)
    double completionPricePerMillion = 10.0; ///< US$ per million completion tokens
    QString promptDir;                       ///< the user's prompt overrides
    QString sessionDir;                      ///< where runs are recorded; empty: not recorded

    static ConsoleSettings load(QSettings& settings);
    void save(QSettings& settings) const;

    /// The endpoint the VLM modules use, with the key from the settings or the environment.
    evlm::vlm::EndpointConfig endpoint() const;
    /// Why the VLM modules cannot be used as configured; empty when they can.
    QString vlmProblem() const;
    /// A key for display: "sk-…1234", or "(none)".
    static QString maskedKey(const QString& key);
};

} // namespace evlm::widgets
