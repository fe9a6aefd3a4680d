// The perception commands of the runner: detect-server (a GroundedSAM2-style server played
// from the simulator's instance masks, to rehearse the loop over the real wire format),
// cameras (the machine's video devices) and calibrate (intrinsics and hand-eye on the
// simulated rig, the wizard's session without the console).

#include "app/cli/commands.h"
#include "engine/knowledgebase.h"
#include "robot/camera/calibrationrun.h"
#include "robot/camera/v4l2camera.h"
#include "robot/detect/scenedetector.h"
#include "robot/sim/calibrationboard.h"
#include "robot/sim/simulatedcamera.h"
#include "robot/rig.h"
#include "robot/sim/scenefile.h"
#include "robot/ur/worldlink.h"

#include <QCommandLineParser>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>

namespace evlm::cli {

using namespace std::chrono_literals;

namespace {

std::atomic<bool> g_quit{false};

extern "C" void onQuitSignal(int) {
    g_quit = true;
}

} // namespace

int runDetectServer(const QStringList& arguments) {
    const QString name = QStringLiteral("detect-server");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Plays a GroundedSAM2-style detection server: POST /detect with {image, text_prompt, "
        "box_threshold, text_threshold} is answered with the annotations (class_name, bbox, "
        "score, COCO RLE segmentation) of the scene's objects the simulated camera sees, for "
        "the phrases asked. An image that is not the scene as the server renders it is refused "
        "(HTTP 409). With --follow-ur the scene follows an emulated UR's moves, so that\n"
        "  explorevlm-cli ur-emulator --scene S &\n"
        "  explorevlm-cli detect-server --scene S --follow-ur 127.0.0.1 --port 8600 &\n"
        "  explorevlm-cli run --robot ur --robot-host 127.0.0.1 --robot-power-on --scene S "
        "--detector http://127.0.0.1:8600/detect\n"
        "rehearses the whole loop over the detector's wire format. Runs until interrupted."));
    const QCommandLineOption scene(QStringLiteral("scene"),
                                   QStringLiteral("The scene: a shipped scene's name or a file."),
                                   QStringLiteral("name|file"));
    const QCommandLineOption host(QStringLiteral("host"),
                                  QStringLiteral("The address to listen on (default 127.0.0.1)."),
                                  QStringLiteral("address"), QStringLiteral("127.0.0.1"));
    const QCommandLineOption port(QStringLiteral("port"),
                                  QStringLiteral("The port (default 8600; 0 picks a free one)."),
                                  QStringLiteral("port"), QStringLiteral("8600"));
    const QCommandLineOption follow(
        QStringLiteral("follow-ur"),
        QStringLiteral("Follow the scene of the emulated UR at this address (its scene port)."),
        QStringLiteral("address"));
    const QCommandLineOption offset(
        QStringLiteral("port-offset"),
        QStringLiteral("The emulator's --port-offset, with --follow-ur (default 0)."),
        QStringLiteral("K"), QStringLiteral("0"));
    const QCommandLineOption seconds(QStringLiteral("for"),
                                     QStringLiteral("Stop after this many seconds (default: run "
                                                    "until interrupted)."),
                                     QStringLiteral("seconds"));
    parser.addOptions({scene, host, port, follow, offset, seconds});
    if (const auto code = parseCommand(parser, arguments, name, {&scene})) {
        return *code;
    }
    bool ok = false;
    const int portValue = parser.value(port).toInt(&ok);
    if (!ok || portValue < 0 || portValue > 65535) {
        return usageError(name, QStringLiteral("--port takes a port number 0..65535"));
    }
    const int offsetValue = parser.value(offset).toInt(&ok);
    if (!ok || offsetValue < 0 || offsetValue > ur::kMaxPortOffset) {
        return usageError(name, QStringLiteral("--port-offset takes a whole number 0..%1")
                                    .arg(ur::kMaxPortOffset));
    }
    if (parser.isSet(offset) && !parser.isSet(follow)) {
        return usageError(name, QStringLiteral("--port-offset belongs to --follow-ur; give both"));
    }
    double duration = 0.0;
    if (parser.isSet(seconds)) {
        duration = parser.value(seconds).toDouble(&ok);
        if (!ok || !(duration > 0.0) || duration > 1e7) {
            return usageError(name, QStringLiteral("--for takes a number of seconds above 0"));
        }
    }
    const std::string file = scenePath(parser.value(scene));
    std::unique_ptr<detect::SceneDetectSource> source;
    try {
        source = std::make_unique<detect::SceneDetectSource>(
            sim::loadScene(file, KnowledgeBase::builtIn()), parser.value(follow).toStdString(),
            ur::kScenePort + offsetValue);
    } catch (const std::exception& e) {
        return inputError(name, QString::fromStdString(e.what()));
    }
    std::unique_ptr<detect::DetectServer> server;
    try {
        server = std::make_unique<detect::DetectServer>(
            [&](const detect::DetectRequest& r) { return (*source)(r); },
            parser.value(host).toStdString(), portValue);
    } catch (const std::exception& e) {
        return inputError(name, QString::fromStdString(e.what()) +
                                    QStringLiteral(" (is another server on it? try --port 0)"));
    }
    std::printf("detect-server: scene %s at %s%s\n", file.c_str(), server->url().c_str(),
                parser.isSet(follow)
                    ? (", following the emulated UR at " + parser.value(follow).toStdString())
                          .c_str()
                    : "");
    std::fflush(stdout);
    std::signal(SIGINT, onQuitSignal);
    std::signal(SIGTERM, onQuitSignal);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
    while (!g_quit && (duration == 0.0 || std::chrono::steady_clock::now() < until)) {
        std::this_thread::sleep_for(50ms);
    }
    std::printf("detect-server: stopped after %d requests\n", server->requestsServed());
    return ExitOk;
}

int runCameras(const QStringList& arguments) {
    const QString name = QStringLiteral("cameras");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Lists the video devices (/dev/video*) with their capture formats and sizes, and says "
        "which look like a RealSense D435's colour and depth nodes (--camera realsense finds "
        "them the same way) or a webcam (--camera uvc)."));
    const QCommandLineOption directory(QStringLiteral("dev"),
                                       QStringLiteral("Where to look (default /dev)."),
                                       QStringLiteral("dir"), QStringLiteral("/dev"));
    parser.addOptions({directory});
    if (const auto code = parseCommand(parser, arguments, name)) {
        return *code;
    }
    const auto devices = camera::listVideoDevices(parser.value(directory).toStdString());
    if (devices.empty()) {
        std::printf("no video devices in %s (is the camera plugged in, and is this user in the "
                    "video group?)\n",
                    qPrintable(parser.value(directory)));
        return ExitOk;
    }
    for (const camera::VideoDevice& d : devices) {
        const std::string role = d.role();
        std::printf("%s  %s (%s, %s)%s\n", d.path.c_str(), d.card.c_str(), d.driver.c_str(),
                    d.bus.c_str(), role.empty() ? "" : ("  -> " + role).c_str());
        if (!d.capture) {
            std::printf("    no video capture (a metadata node)\n");
        }
        for (const camera::VideoFormat& f : d.formats) {
            std::string sizes;
            for (const cv::Size& s : f.sizes) {
                sizes += (sizes.empty() ? "" : " ") + std::to_string(s.width) + "x" +
                         std::to_string(s.height);
            }
            std::printf("    %s  %s%s%s\n", camera::fourccText(f.pixelFormat).c_str(),
                        f.description.c_str(), sizes.empty() ? "" : ": ", sizes.c_str());
        }
    }
    try {
        const camera::V4l2CameraOptions found = camera::findD435(devices);
        std::printf("\n--camera %s --camera-device %s%s\n",
                    found.depthDevice.empty() ? "uvc" : "realsense", found.colourDevice.c_str(),
                    found.depthDevice.empty() ? "" : ("," + found.depthDevice).c_str());
    } catch (const std::exception& e) {
        std::printf("\n%s\n", e.what());
    }
    return ExitOk;
}

int runCalibrate(const QStringList& arguments) {
    const QString name = QStringLiteral("calibrate");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Calibrates the simulated rig's camera as the console's wizard does: the simulated "
        "gripper holds a chessboard and moves through the poses the wizard proposes; the "
        "colour intrinsics come from the board's corners (OpenCV calib3d) and the camera's "
        "pose on the robot from cv::calibrateHandEye (eye-to-hand). Prints each pose, the "
        "result beside the simulator's truth and the residuals, and writes the calibration "
        "file. On the lab's rig, use the console's wizard (Tools › Calibrate camera): the arm "
        "is moved by hand there.\n"
        "Exit codes: 0 done, 1 too few views, 2 usage error, 3 bad input, 4 no OpenGL."));
    const QCommandLineOption out(QStringLiteral("out"),
                                 QStringLiteral("The calibration file to write."),
                                 QStringLiteral("file"));
    const QCommandLineOption scene(QStringLiteral("scene"),
                                   QStringLiteral("The scene (default task2_bread_plate)."),
                                   QStringLiteral("name|file"),
                                   QStringLiteral("task2_bread_plate"));
    const QCommandLineOption poses(QStringLiteral("poses"),
                                   QStringLiteral("Poses proposed (default 20)."),
                                   QStringLiteral("n"), QStringLiteral("20"));
    const QCommandLineOption tilt(QStringLiteral("tilt"),
                                  QStringLiteral("The board's largest tilt, degrees (default 30)."),
                                  QStringLiteral("deg"), QStringLiteral("30"));
    const QCommandLineOption distortion(QStringLiteral("distortion"),
                                        QStringLiteral("Estimate lens distortion too."));
    parser.addOptions({out, scene, poses, tilt, distortion});
    if (const auto code = parseCommand(parser, arguments, name, {&out})) {
        return *code;
    }
    bool ok = false;
    const int count = parser.value(poses).toInt(&ok);
    if (!ok || count < 3 || count > 200) {
        return usageError(name, QStringLiteral("--poses takes a whole number 3..200"));
    }
    const double tiltDeg = parser.value(tilt).toDouble(&ok);
    if (!ok || !(tiltDeg >= 0 && tiltDeg <= 60)) {
        return usageError(name, QStringLiteral("--tilt takes degrees from 0 to 60"));
    }
    robot::RigConfig config;
    config.scene = parser.value(scene).toStdString();
    int code = ExitOk;
    const std::unique_ptr<robot::Rig> rig = buildRig(name, config, code);
    if (!rig) {
        return code;
    }
    robot::Simulation& sim = *rig->simulation();
    const camera::Board board;
    Robot& arm = rig->robot();
    sim.simulatedCamera().setExtras(
        [&] { return sim::boardBoxes(board, *arm.toolPose() * sim::boardOnTool(board)); });
    const Eigen::Isometry3d truePose = sim.simulatedCamera().setup().cameraToBase();
    const CameraIntrinsics truth = sim.simulatedCamera().setup().intrinsics;
    camera::CalibrationSession session(board);
    std::atomic<bool> stop{false};
    try {
        camera::runPoses(arm, rig->camera(), session,
                         camera::proposeBoardPoses(truePose, camera::boardLookAt(truePose), count,
                                                   tiltDeg),
                         stop, [](const camera::PoseRunProgress& p) {
                             std::printf("%s\n", p.message.c_str());
                         });
        camera::Calibration c = camera::typicalD435();
        c.rig = "simulated D435 (scene " + config.scene + ")";
        c.depth.reset(); // the simulated camera's depth is registered to colour
        c.depthToColour = Eigen::Isometry3d::Identity();
        session.solveInto(c, parser.isSet(distortion), true);
        const double mm = (c.cameraToBase.translation() - truePose.translation()).norm() * 1000;
        const double deg =
            Eigen::AngleAxisd(c.cameraToBase.linear().transpose() * truePose.linear()).angle() *
            180.0 / M_PI;
        std::printf("\nintrinsics from %zu views: fx %.2f fy %.2f cx %.2f cy %.2f, reprojection "
                    "error %.3f px (the simulator's: fx %.1f fy %.1f cx %.1f cy %.1f)\n",
                    session.views().size(), c.colour.fx, c.colour.fy, c.colour.cx, c.colour.cy,
                    c.colourRmsPixels, truth.fx, truth.fy, truth.cx, truth.cy);
        std::printf("hand-eye: the camera at (%.4f, %.4f, %.4f), %.2f mm and %.3f deg from the "
                    "simulator's pose\n",
                    c.cameraToBase.translation().x(), c.cameraToBase.translation().y(),
                    c.cameraToBase.translation().z(), mm, deg);
        const camera::HandEyeResult he = session.solveHandEye(c.colour, c.colourDistortion);
        for (std::size_t i = 0; i < he.translationMm.size(); ++i) {
            const bool outlier =
                std::find(he.outliers.begin(), he.outliers.end(), i) != he.outliers.end();
            std::printf("  view %zu: %.2f mm, %.3f deg%s\n", i + 1, he.translationMm[i],
                        he.rotationDeg[i], outlier ? "  OUTLIER: move it again or remove it" : "");
        }
        if (!camera::writeCalibration(parser.value(out).toStdString(), c)) {
            return inputError(name, QStringLiteral("cannot write %1").arg(parser.value(out)));
        }
        std::printf("wrote %s\n", qPrintable(parser.value(out)));
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "explorevlm-cli calibrate: %s\n", e.what());
        return ExitFindings;
    } catch (const sim::RenderError& e) {
        std::fprintf(stderr, "explorevlm-cli calibrate: %s\n", e.what());
        return 4;
    }
    return ExitOk;
}

} // namespace evlm::cli
