#include "app/cli/commands.h"

#include "engine/jsonerror.h"
#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "engine/plan.h"
#include "engine/planverifier.h"
#include "engine/scenegraph.h"
#include "robot/rig.h"
#include "robot/sim/failureprofile.h"
#include "robot/sim/renderer.h"

#include <QCommandLineParser>
#include <QFileInfo>

#include <algorithm>
#include <cstdio>

namespace evlm::cli {

int usageError(const QString& command, const QString& message) {
    std::fprintf(stderr, "explorevlm-cli %s: %s\nTry 'explorevlm-cli %s --help' for its options.\n",
                 qPrintable(command), qPrintable(message), qPrintable(command));
    return ExitUsage;
}

int inputError(const QString& command, const QString& message) {
    std::fprintf(stderr, "explorevlm-cli %s: %s\n", qPrintable(command), qPrintable(message));
    return ExitInput;
}

const QList<Command>& commands() {
    static const QList<Command> all = {
        {"run", "Run the closed loop on a simulated scene for seeded trials.", &runRun},
        {"scenes", "List the shipped scenes and their goals.", &runScenes},
        {"render", "Render a scene's camera images, detections and true state to a folder.",
         &runRender},
        {"import-bddl", "Import BDDL problem files (LIBERO's dialect) as scene files.",
         &runImportBddl},
        {"bench-sim", "Measure rendering and primitive times on the paper scenes.", &runBenchSim},
        {"bench-engine", "Measure the engine's work per loop iteration at 30 and 300 objects.",
         &runBenchEngine},
        {"bench-vlm", "Measure VLM calls, prompt bytes and tokens per step on recorded sessions.",
         &runBenchVlm},
        {"verify", "Check a dual-stage plan against a scene graph with the plan verifier.",
         &runVerify},
        {"ur-emulator",
         "Run a UR controller on this machine (RTDE, dashboard, gripper) to "
         "rehearse on.",
         &runUrEmulator},
        {"detect-server",
         "Play a GroundedSAM2-style detection server from a simulated scene's masks.",
         &runDetectServer},
        {"cameras", "List the video devices and which look like a RealSense D435.", &runCameras},
        {"calibrate",
         "Calibrate the camera (intrinsics and hand-eye) with a board on the simulated gripper.",
         &runCalibrate},
        {"bench-detect",
         "Measure each detector path's time per frame and graph accuracy from box masks.",
         &runBenchDetect},
        {"bench-perception",
         "Measure the scene graph's accuracy against the true state under each perception "
         "noise profile.",
         &runBenchPerception},
        {"bench",
         "bench tables: the paper's Tables I and II in one command (Markdown, CSV, JSON, PNG); "
         "bench merge: gather its shards.",
         &runBench},
        {"bench-ur",
         "Measure the UR5 driver's stop latency, overhead and RTDE loss on the "
         "emulator.",
         &runBenchUr},
    };
    return all;
}

std::optional<int> parseCommand(QCommandLineParser& parser, const QStringList& arguments,
                                const QString& name,
                                std::initializer_list<const QCommandLineOption*> required,
                                const QStringList& repeatable, bool positional) {
    const QCommandLineOption help({QStringLiteral("h"), QStringLiteral("help")},
                                  QStringLiteral("Show this help."));
    parser.addOption(help);
    if (!parser.parse(arguments)) {
        return usageError(name, parser.errorText());
    }
    if (parser.isSet(help)) {
        // Qt names the program by the path it was started with; the usage line names the
        // command as one types it (the man page is made from this same text).
        QString text = parser.helpText();
        const qsizetype options = text.indexOf(QLatin1String(" [options]"));
        if (text.startsWith(QLatin1String("Usage: ")) && options > 0) {
            text.replace(7, options - 7, QStringLiteral("explorevlm-cli ") + name);
        }
        std::fputs(qPrintable(text), stdout);
        return ExitOk;
    }
    if (!positional && !parser.positionalArguments().isEmpty()) {
        return usageError(name, QStringLiteral("unexpected argument '%1'")
                                    .arg(parser.positionalArguments().constFirst()));
    }
    for (const auto* option : required) {
        if (!parser.isSet(*option)) {
            return usageError(name, QStringLiteral("--%1 <%2> is required")
                                        .arg(option->names().constFirst(), option->valueName()));
        }
        if (!option->valueName().isEmpty() && parser.value(*option).trimmed().isEmpty()) {
            return usageError(name, QStringLiteral("--%1 is empty; give it a %2")
                                        .arg(option->names().constFirst(), option->valueName()));
        }
    }
    // A flag given twice would silently take the last value: say so instead (the options meant
    // to repeat, such as bench-vlm's --replay, are named by the command).
    QStringList seen;
    for (const QString& n : parser.optionNames()) {
        if (seen.contains(n) && !repeatable.contains(n)) {
            return usageError(name, QStringLiteral("--%1 is given more than once (%2); give it "
                                                   "once")
                                        .arg(n, parser.values(n).join(QStringLiteral(", "))));
        }
        seen << n;
    }
    return std::nullopt;
}

std::string scenePath(const QString& value) {
    return robot::scenePath(value.toStdString());
}

namespace {

QString kindList(const std::vector<std::string>& kinds) {
    QStringList out;
    for (const auto& k : kinds) {
        out << QString::fromStdString(k);
    }
    return out.join(QStringLiteral(", "));
}

} // namespace

namespace {
/// The flags' defaults are the rig description's own.
const robot::RigConfig kDefaultRig{};

QString number(double v) {
    return QString::number(v);
}
} // namespace

RigFlags::RigFlags()
    : robot(QStringLiteral("robot"),
            QStringLiteral("The robot to drive: %1 (default sim, the simulated UR5 with its "
                           "2F-85).")
                .arg(kindList(robot::robotKinds())),
            QStringLiteral("kind"), QString::fromStdString(kDefaultRig.robot))
    , robotHost(QStringLiteral("robot-host"),
                QStringLiteral("The UR controller's address (--robot ur; 127.0.0.1 for "
                               "explorevlm-cli ur-emulator)."),
                QStringLiteral("address"))
    , robotPortOffset(QStringLiteral("robot-port-offset"),
                      QStringLiteral("Added to the UR's ports: an emulator started with "
                                     "--port-offset K (default %1).")
                          .arg(kDefaultRig.robotPortOffset),
                      QStringLiteral("K"), QString::number(kDefaultRig.robotPortOffset))
    , robotSpeed(QStringLiteral("robot-speed"),
                 QStringLiteral("The UR's speed slider, above 0 and at most 1 (default %1).")
                     .arg(number(kDefaultRig.robotSpeed)),
                 QStringLiteral("fraction"), number(kDefaultRig.robotSpeed))
    , robotPowerOn(QStringLiteral("robot-power-on"),
                   QStringLiteral("Power the UR on and release its brakes after connecting "
                                  "(the emulator, or a cell cleared for it)."))
    , robotSilenceLimit(QStringLiteral("robot-silence-limit"),
                        QStringLiteral("How long the UR's RTDE stream may fall silent before the "
                                       "driver stops, 0.02 to 5 s (default %1).")
                            .arg(number(kDefaultRig.robotSilenceLimit)),
                        QStringLiteral("s"), number(kDefaultRig.robotSilenceLimit))
    , robotWatchdog(QStringLiteral("robot-watchdog"),
                    QStringLiteral("How long each UR program lets the driver's heartbeat stop "
                                   "before it stops the arm, 0.1 to 30 s of controller time "
                                   "(default %1; more for an emulator on a faster clock).")
                        .arg(number(kDefaultRig.robotWatchdog)),
                    QStringLiteral("s"), number(kDefaultRig.robotWatchdog))
    , camera(QStringLiteral("camera"),
             QStringLiteral("The camera to read: %1 (default sim, the simulated D435).")
                 .arg(kindList(robot::cameraKinds())),
             QStringLiteral("kind"), QString::fromStdString(kDefaultRig.camera))
    , cameraDevice(QStringLiteral("camera-device"),
                   QStringLiteral("--camera folder: the folder of frames (what render writes, or "
                                  "a session's frames/); realsense: COLOUR,DEPTH device nodes "
                                  "(default: the D435 explorevlm-cli cameras finds); uvc: the "
                                  "device node."),
                   QStringLiteral("path"))
    , calibration(QStringLiteral("calibration"),
                  QStringLiteral("The rig's calibration file (explorevlm-cli calibrate or the "
                                 "console's wizard writes it); needed before a UR moves on what "
                                 "a real camera sees."),
                  QStringLiteral("file"))
    , detector(QStringLiteral("detector"),
               QStringLiteral("The detector that finds the objects: %1 (default sim), or the URL "
                              "of a GroundedSAM2-style server (http://gpu-box:8000/detect).")
                   .arg(kindList(robot::detectorKinds())),
               QStringLiteral("kind|url"), QString::fromStdString(kDefaultRig.detector))
    , detectorUrl(QStringLiteral("detector-url"),
                  QStringLiteral("The detector's server: groundedsam2 its POST URL, roboflow its "
                                 "base URL (http://gpu-box:9001), vlm an OpenAI-compatible base "
                                 "URL (http://gpu-box:8000/v1)."),
                  QStringLiteral("url"))
    , detectorModel(QStringLiteral("detector-model"),
                    QStringLiteral("--detector vlm: the grounding model "
                                   "(Qwen/Qwen2.5-VL-7B-Instruct)."),
                    QStringLiteral("name"))
    , detectorGrounding(QStringLiteral("detector-grounding"),
                        QStringLiteral("--detector vlm: how its boxes are written: qwen2.5-vl "
                                       "(pixels of the resized image, the default), qwen2-vl or "
                                       "qwen3-vl (0-1000)."),
                        QStringLiteral("format"),
                        QString::fromStdString(kDefaultRig.detectorGrounding))
    , detectorKeyEnv(QStringLiteral("detector-key-env"),
                     QStringLiteral("The environment variable that holds the detector server's "
                                    "API key (Roboflow's api_key, a VLM server's key)."),
                     QStringLiteral("VAR"))
    , boxThreshold(QStringLiteral("box-threshold"),
                   QStringLiteral("The detector's box threshold, 0..1 (default %1).")
                       .arg(number(kDefaultRig.detectorBoxThreshold)),
                   QStringLiteral("t"), number(kDefaultRig.detectorBoxThreshold))
    , textThreshold(QStringLiteral("text-threshold"),
                    QStringLiteral("The detector's text threshold, 0..1 (default %1).")
                        .arg(number(kDefaultRig.detectorTextThreshold)),
                    QStringLiteral("t"), number(kDefaultRig.detectorTextThreshold))
    , perceptionNoise(QStringLiteral("perception-noise"),
                      QStringLiteral("The simulated camera's and detector's imperfections: none "
                                     "(exact, the default), d435 (a RealSense D435 and "
                                     "GroundedSAM2 as a lab sees them), harsh, or a JSON profile "
                                     "file (resources/noise/README.md). Drawn from the seed."),
                      QStringLiteral("profile|file"),
                      QString::fromStdString(kDefaultRig.perceptionNoise)) {}

void RigFlags::addTo(QCommandLineParser& parser) const {
    parser.addOptions({robot, robotHost, robotPortOffset, robotSpeed, robotPowerOn,
                       robotSilenceLimit, robotWatchdog, camera, cameraDevice, calibration,
                       detector, detectorUrl, detectorModel, detectorGrounding, detectorKeyEnv,
                       boxThreshold, textThreshold, perceptionNoise});
}

std::optional<int> RigFlags::read(const QCommandLineParser& parser, const QString& command,
                                  robot::RigConfig& config) const {
    config.robot = parser.value(robot).toStdString();
    config.robotAddress = parser.value(robotHost).toStdString();
    bool ok = false;
    config.robotPortOffset = parser.value(robotPortOffset).toInt(&ok);
    if (!ok) {
        return usageError(command, QStringLiteral("--robot-port-offset takes a whole number"));
    }
    config.robotSpeed = parser.value(robotSpeed).toDouble(&ok);
    if (!ok) {
        return usageError(command,
                          QStringLiteral("--robot-speed takes a number above 0, at most 1"));
    }
    config.robotPowerOn = parser.isSet(robotPowerOn);
    config.robotSilenceLimit = parser.value(robotSilenceLimit).toDouble(&ok);
    if (!ok) {
        return usageError(command,
                          QStringLiteral("--robot-silence-limit takes seconds, 0.02 to 5"));
    }
    config.robotWatchdog = parser.value(robotWatchdog).toDouble(&ok);
    if (!ok)
        return usageError(command, QStringLiteral("--robot-watchdog takes seconds, 0.1 to 30"));
    config.camera = parser.value(camera).toStdString();
    config.cameraDevice = parser.value(cameraDevice).toStdString();
    config.calibrationFile = parser.value(calibration).toStdString();
    config.detector = parser.value(detector).toStdString();
    config.detectorEndpoint = parser.value(detectorUrl).toStdString();
    config.detectorModel = parser.value(detectorModel).toStdString();
    config.detectorGrounding = parser.value(detectorGrounding).toStdString();
    if (parser.isSet(detectorKeyEnv)) {
        const QByteArray var = parser.value(detectorKeyEnv).toLocal8Bit();
        const QByteArray key = qgetenv(var.constData());
        if (key.isEmpty()) {
            return usageError(command, QStringLiteral("--detector-key-env: the environment "
                                                      "variable %1 is not set or empty")
                                           .arg(parser.value(detectorKeyEnv)));
        }
        config.detectorKeyEnv = parser.value(detectorKeyEnv).toStdString();
        config.detectorApiKey = key.toStdString();
    }
    config.detectorBoxThreshold = parser.value(boxThreshold).toDouble(&ok);
    if (!ok) {
        return usageError(command, QStringLiteral("--box-threshold takes a number from 0 to 1"));
    }
    config.detectorTextThreshold = parser.value(textThreshold).toDouble(&ok);
    if (!ok) {
        return usageError(command, QStringLiteral("--text-threshold takes a number from 0 to 1"));
    }
    config.perceptionNoise = parser.value(perceptionNoise).toStdString();
    robot::RigConfig kindsOnly = config;
    kindsOnly.scene = kindsOnly.scene.empty() ? std::string("-") : kindsOnly.scene;
    if (auto problem = robot::rigProblem(kindsOnly)) {
        // "robot 'ur5' is not a kind ..." names its flag: "--robot 'ur5' is not a kind ..."
        const std::string& p = *problem;
        const bool namesFlag = p.rfind("robot ", 0) == 0 || p.rfind("camera ", 0) == 0 ||
                               p.rfind("detector ", 0) == 0 || p.rfind("perception-noise ", 0) == 0;
        return usageError(command, (namesFlag ? QStringLiteral("--") : QString()) +
                                       QString::fromStdString(p));
    }
    return std::nullopt;
}

QCommandLineOption failureProfileOption() {
    return {
        QStringLiteral("failure-profile"),
        QStringLiteral(
            "Which failures the simulator injects: paper (the default: a GRASP or "
            "OPEN fails at --failure-rate and nothing moves), lab (also drops "
            "that land where they fall, places off the spot, the neighbour "
            "taken, doors that swing shut, bottles knocked over), harsh, or a JSON profile file "
            "(resources/failures/README.md). Drawn from the seed."),
        QStringLiteral("profile|file"), QStringLiteral("paper")};
}

std::optional<int> readFailureProfileFlag(const QCommandLineParser& parser,
                                          const QCommandLineOption& option, const QString& command,
                                          std::string& profile) {
    profile = parser.value(option).toStdString();
    const auto& names = sim::failureProfiles();
    const bool shipped = std::find(names.begin(), names.end(), profile) != names.end();
    try {
        (void)sim::loadFailureProfile(profile);
    } catch (const JsonError& e) {
        const QString what =
            QStringLiteral("--failure-profile: ") + QString::fromStdString(e.what());
        return shipped || QFileInfo::exists(parser.value(option)) ? inputError(command, what)
                                                                  : usageError(command, what);
    }
    return std::nullopt;
}

std::unique_ptr<robot::Rig> buildRig(const QString& command, const robot::RigConfig& config,
                                     int& exitCode) {
    try {
        std::unique_ptr<robot::Rig> rig = robot::makeRig(config);
        for (const std::string& w : rig->warnings()) {
            std::fprintf(stderr, "explorevlm-cli %s: warning: %s\n", qPrintable(command),
                         w.c_str());
        }
        return rig;
    } catch (const robot::RigError& e) {
        exitCode = inputError(command, QString::fromStdString(e.what()));
    } catch (const sim::RenderError& e) {
        std::fprintf(stderr, "explorevlm-cli %s: %s\n", qPrintable(command), e.what());
        exitCode = 4;
    }
    return nullptr;
}

int runVerify(const QStringList& arguments) {
    const QString name = QStringLiteral("verify");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Checks a dual-stage plan (JSON) against a scene graph (JSON) with the rules of "
        "self-reflection: GRASP before PLACE, an empty gripper before GRASP, OPEN and CLOSE with "
        "an empty gripper, what is opened gets closed, obstacles in front are cleared first, no "
        "unknown objects, no unresolved placeholder in the stage that executes next; and no "
        "step an arm should not try: GRASP of furniture, OPEN or CLOSE of what does not open, a "
        "state already reached, a GRASP inside a closed container.\n"
        "Exit codes: 0 the plan is valid, 1 it breaks a rule, 2 usage error, 3 bad input."));
    const QCommandLineOption graph(QStringLiteral("graph"),
                                   QStringLiteral("The scene graph, a JSON file."),
                                   QStringLiteral("file"));
    const QCommandLineOption plan(QStringLiteral("plan"),
                                  QStringLiteral("The dual-stage plan, a JSON file."),
                                  QStringLiteral("file"));
    const QCommandLineOption held(QStringLiteral("held"),
                                  QStringLiteral("The id of what the gripper holds now "
                                                 "(default: nothing)."),
                                  QStringLiteral("id"));
    const QCommandLineOption json(QStringLiteral("json"),
                                  QStringLiteral("Print the findings as JSON."));
    parser.addOptions({graph, plan, held, json});
    if (const auto code = parseCommand(parser, arguments, name, {&graph, &plan})) {
        return *code;
    }

    SceneGraph sceneGraph;
    DualStagePlan dualStagePlan;
    try {
        sceneGraph = readJsonFileAs<SceneGraph>(parser.value(graph).toStdString());
        dualStagePlan = readJsonFileAs<DualStagePlan>(parser.value(plan).toStdString());
    } catch (const JsonError& e) {
        return inputError(name, QString::fromStdString(e.what()));
    }
    const std::string heldId = parser.value(held).toStdString();
    if (!heldId.empty() && !sceneGraph.contains(heldId)) {
        return inputError(name, QStringLiteral("--held '%1' is not a node of the scene graph")
                                    .arg(QString::fromStdString(heldId)));
    }

    const auto findings = verifyPlan(sceneGraph, heldId, dualStagePlan);
    if (parser.isSet(json)) {
        const nlohmann::json out = {{"valid", findings.empty()}, {"findings", findings}};
        std::printf("%s\n", out.dump(2).c_str());
    } else if (findings.empty()) {
        std::printf("The plan is valid: the plan verifier found nothing to fix.\n");
    } else {
        std::printf("The plan breaks %zu rule%s:\n%s", findings.size(),
                    findings.size() == 1 ? "" : "s", describeFindings(findings).c_str());
    }
    return findings.empty() ? ExitOk : ExitFindings;
}

} // namespace evlm::cli
