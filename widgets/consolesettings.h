#pragma once

// What the operator sets in the settings dialog, kept in the user's settings file (never in a
// session): the robot, the scene, each module's backend, the VLM endpoint with its key, failure
// injection, the speed, the language and where prompts and sessions go.

#include "engine/modulestack.h"
#include "engine/rigconfig.h"
#include "engine/vlm/chatclient.h"

#include <QString>

class QSettings;

namespace evlm::widgets {

struct ConsoleSettings {
    /// The rig: robot, camera, detector, scene, the simulator's failures and speed, in the one
    /// description every part of the project fills (engine/rigconfig.h).
    RigConfig rig = consoleRig();
    evlm::BackendChoice backends;
    evlm::vlm::ServerKind server = evlm::vlm::ServerKind::OpenAI;
    QString baseUrl; ///< empty: the server kind's default
    QString model;   ///< empty: the server kind's default
    QString apiKey;  ///< empty: read from the variable apiKeyEnv names
    QString apiKeyEnv = QStringLiteral("OPENAI_API_KEY");
    evlm::vlm::GraphFormat graphFormat = evlm::vlm::GraphFormat::Json;
    int maxSteps = 40;
    int giveUpAfter = 12; ///< the offline planner gives up on a step failing this often; 0 never
    QString language;     ///< "", "en" or "zh_CN"
    double promptPricePerMillion = 2.50;     ///< US$ per million prompt tokens (GPT-4o)
    double completionPricePerMillion = 10.0; ///< US$ per million completion tokens
    QString promptDir;                       ///< the user's prompt overrides
    QString sessionDir;                      ///< where runs are recorded; empty: not recorded

    /// The rig a console starts with: the simulator at 0.3 of real time, so the operator sees
    /// the arm move.
    static RigConfig consoleRig();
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
