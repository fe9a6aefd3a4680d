// The perception commands of the runner: detect-server (a GroundedSAM2-style server played
// from the simulator's instance masks, to rehearse the loop over the real wire format),
// cameras (the machine's video devices) and calibrate (intrinsics and hand-eye on the
// simulated rig, the wizard's session without the console).

#include "app/cli/commands.h"
#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "robot/camera/calibrationrun.h"
#include "robot/camera/v4l2camera.h"
#include "robot/detect/detectorclients.h"
#include "robot/detect/scenedetector.h"
#include "robot/rig.h"
#include "robot/sim/calibrationboard.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "robot/ur/worldlink.h"

#include <QCommandLineParser>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <map>
#include <set>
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
        return usageError(
            name,
            QStringLiteral("--port-offset takes a whole number 0..%1").arg(ur::kMaxPortOffset));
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
    // Before the banner: whoever read it may send SIGTERM at once.
    std::signal(SIGINT, onQuitSignal);
    std::signal(SIGTERM, onQuitSignal);
    std::unique_ptr<detect::DetectServer> server;
    try {
        server = std::make_unique<detect::DetectServer>(
            [&](const detect::DetectRequest& r) { return (*source)(r); },
            parser.value(host).toStdString(), portValue);
    } catch (const std::exception& e) {
        return inputError(name, QString::fromStdString(e.what()) +
                                    QStringLiteral(" (is another server on it? try --port 0)"));
    }
    std::printf(
        "detect-server: scene %s at %s%s\n", file.c_str(), server->url().c_str(),
        parser.isSet(follow)
            ? (", following the emulated UR at " + parser.value(follow).toStdString()).c_str()
            : "");
    std::fflush(stdout);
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
    const QCommandLineOption scene(
        QStringLiteral("scene"), QStringLiteral("The scene (default task2_bread_plate)."),
        QStringLiteral("name|file"), QStringLiteral("task2_bread_plate"));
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
        camera::runPoses(
            arm, rig->camera(), session,
            camera::proposeBoardPoses(truePose, camera::boardLookAt(truePose), count, tiltDeg),
            stop, [](const camera::PoseRunProgress& p) { std::printf("%s\n", p.message.c_str()); });
        camera::Calibration c = camera::typicalD435();
        c.rig = "simulated D435 (scene " + config.scene + ")";
        c.depth.reset(); // the simulated camera's depth is registered to colour
        c.depthToColour = Eigen::Isometry3d::Identity();
        const camera::CalibrationSession::Solved solved =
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
        const camera::HandEyeResult& he = *solved.handEye;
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

namespace {

double msSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

/// The relations of `test` and `reference`, nodes matched by category and nearest position:
/// how many of test's are in reference (precision's numerator), and the counts.
struct RelationCounts {
    long tested = 0, reference = 0, common = 0, nodesMatched = 0, nodes = 0;
};

RelationCounts compareRelations(const SceneGraph& test, const SceneGraph& reference) {
    std::map<std::string, std::string> to; // test id -> reference id
    std::set<std::string> taken;
    for (const SceneNode& n : test.nodes) {
        double best = 0.10;
        std::string match;
        for (const SceneNode& r : reference.nodes) {
            if (r.category != n.category || taken.count(r.id) || !r.position || !n.position)
                continue;
            const double d =
                std::hypot(r.position->x - n.position->x, r.position->y - n.position->y,
                           r.position->z - n.position->z);
            if (d < best) {
                best = d;
                match = r.id;
            }
        }
        if (!match.empty()) {
            to[n.id] = match;
            taken.insert(match);
        }
    }
    const auto key = [](SceneEdge e) {
        e = canonical(e);
        return e.from + " " + std::string(nameOf(e.relation)) + " " + e.to;
    };
    std::set<std::string> ref;
    for (const SceneEdge& e : reference.edges)
        ref.insert(key(e));
    std::set<std::string> mine;
    for (SceneEdge e : test.edges) {
        const auto f = to.find(e.from), t = to.find(e.to);
        e.from = f == to.end() ? "?" + e.from : f->second;
        e.to = t == to.end() ? "?" + e.to : t->second;
        mine.insert(key(e));
    }
    RelationCounts c;
    c.tested = static_cast<long>(mine.size());
    c.reference = static_cast<long>(ref.size());
    for (const std::string& k : mine)
        c.common += ref.count(k) ? 1 : 0;
    c.nodes = static_cast<long>(reference.nodes.size());
    c.nodesMatched = static_cast<long>(to.size());
    return c;
}

} // namespace

int runBenchDetect(const QStringList& arguments) {
    const QString name = QStringLiteral("bench-detect");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Measures each detector path of perception on the paper's five tasks, at the first "
        "frame and after every step of each scene's solution: the simulated detector; the "
        "GroundedSAM2 client over HTTP on 127.0.0.1 against the detection server stand-in "
        "(PNG, request, RLE masks, answer checks), with the reading and checking of its answer "
        "on its own; and masks made from boxes and depth (what Roboflow without SAM and VLM "
        "grounding give). Then the scene graph geometric perception makes from box-and-depth "
        "masks against the one from full masks: node matches and relation precision / recall. "
        "Prints a table; nothing is written."));
    parser.addOptions({});
    if (const auto code = parseCommand(parser, arguments, name)) {
        return *code;
    }
    const char* scenes[] = {"task1_carton_towel", "task2_bread_plate", "task3_pepsi_fridge",
                            "task4_refrigerate", "task5_fruit_drawer"};
    std::printf("%-20s %6s %9s %9s %9s %9s %7s %8s %8s\n", "scene", "frames", "sim ms", "http ms",
                "read ms", "boxes ms", "nodes", "rel P", "rel R");
    RelationCounts all;
    double simTotal = 0, httpTotal = 0, readTotal = 0, boxTotal = 0;
    long framesTotal = 0;
    for (const char* sceneName : scenes) {
        std::unique_ptr<sim::Scene> loaded;
        try {
            loaded = std::make_unique<sim::Scene>(
                sim::loadScene(robot::scenePath(sceneName), KnowledgeBase::builtIn()));
        } catch (const std::exception& e) {
            return inputError(name, QString::fromStdString(e.what()));
        }
        sim::Scene& scene = *loaded;
        sim::SimulatedArm arm(scene.world, robot::ur5ArmModel(), {});
        sim::SimulatedCamera cam(scene.world, {}, robot::sharedSceneRenderer());
        sim::SimulatedDetector simulated(cam);
        detect::SceneDetectSource source(scene.world);
        detect::DetectServer server([&](const detect::DetectRequest& r) { return source(r); });
        detect::DetectorSettings settings;
        settings.url = server.url();
        detect::GroundedSamDetector client(settings);
        client.setGoal(scene.goal);
        double simMs = 0, httpMs = 0, readMs = 0, boxMs = 0;
        long wireCommon = 0, wireTested = 0, wireReference = 0;
        RelationCounts counts;
        int frames = 0;
        for (std::size_t step = 0; step <= scene.solution.size(); ++step) {
            if (step > 0 &&
                arm.execute(scene.solution[step - 1]).outcome != PrimitiveOutcome::Succeeded)
                break;
            const Frame frame = cam.capture();
            auto t = std::chrono::steady_clock::now();
            const std::vector<Detection> full = simulated.detect(frame);
            simMs += msSince(t);
            t = std::chrono::steady_clock::now();
            std::vector<Detection> overHttp;
            try {
                overHttp = client.detect(frame);
            } catch (const std::exception& e) {
                return inputError(name, QString::fromStdString(e.what()));
            }
            httpMs += msSince(t);
            const std::string answer = client.lastExchange().answer;
            t = std::chrono::steady_clock::now();
            (void)detect::checkedDetections(
                detect::parseGroundedSamAnswer(answer, frame.rgb.size()), frame, client.prompt(),
                settings.limits, "bench");
            readMs += msSince(t);
            std::vector<detect::RawInstance> boxes;
            for (const Detection& d : full) {
                boxes.push_back({d.label, d.score, double(d.box.x), double(d.box.y),
                                 double(d.box.x + d.box.width), double(d.box.y + d.box.height),
                                 cv::Mat()});
            }
            detect::DetectorPrompt everything = client.prompt();
            t = std::chrono::steady_clock::now();
            const std::vector<Detection> fromBoxes =
                detect::checkedDetections(boxes, frame, everything, settings.limits, "bench");
            boxMs += msSince(t);
            GeometricPerception a(KnowledgeBase::builtIn()), b(KnowledgeBase::builtIn()),
                h(KnowledgeBase::builtIn());
            const SceneGraph reference = a.perceive(frame, full, scene.goal);
            const SceneGraph boxed = b.perceive(frame, fromBoxes, scene.goal);
            const RelationCounts c = compareRelations(boxed, reference);
            const RelationCounts w =
                compareRelations(h.perceive(frame, overHttp, scene.goal), reference);
            wireCommon += w.common, wireTested += w.tested, wireReference += w.reference;
            if (std::getenv("EVLM_BENCH_DETECT_DEBUG")) {
                for (const SceneEdge& e : reference.edges)
                    std::printf("  full  %s\n", toText(e).c_str());
                for (const SceneEdge& e : boxed.edges)
                    std::printf("  boxes %s\n", toText(e).c_str());
            }
            counts.tested += c.tested;
            counts.reference += c.reference;
            counts.common += c.common;
            counts.nodes += c.nodes;
            counts.nodesMatched += c.nodesMatched;
            ++frames;
        }
        const auto ratio = [](long a, long b) {
            return b > 0 ? double(a) / double(b) : 1.0;
        };
        std::printf("%-20s %6d %9.2f %9.2f %9.2f %9.2f %3ld/%-3ld %8.3f %8.3f\n", sceneName, frames,
                    simMs / frames, httpMs / frames, readMs / frames, boxMs / frames,
                    counts.nodesMatched, counts.nodes, ratio(counts.common, counts.tested),
                    ratio(counts.common, counts.reference));
        if (wireCommon != wireTested || wireCommon != wireReference) {
            std::printf("  the graph over HTTP differs from the simulated detector's: %ld of %ld "
                        "relations in common (%ld)\n",
                        wireCommon, wireReference, wireTested);
        }
        simTotal += simMs, httpTotal += httpMs, readTotal += readMs, boxTotal += boxMs;
        framesTotal += frames;
        all.tested += counts.tested, all.reference += counts.reference;
        all.common += counts.common, all.nodes += counts.nodes;
        all.nodesMatched += counts.nodesMatched;
    }
    const auto ratio = [](long a, long b) {
        return b > 0 ? double(a) / double(b) : 1.0;
    };
    std::printf("%-20s %6ld %9.2f %9.2f %9.2f %9.2f %3ld/%-3ld %8.3f %8.3f\n", "all", framesTotal,
                simTotal / framesTotal, httpTotal / framesTotal, readTotal / framesTotal,
                boxTotal / framesTotal, all.nodesMatched, all.nodes, ratio(all.common, all.tested),
                ratio(all.common, all.reference));
    std::printf("\nper frame, 640x480: sim = the simulated detector on its instance image; http = "
                "the GroundedSAM2 client end to end over 127.0.0.1 (PNG encode, request, the "
                "server's render check and RLE encode, answer read and checked); read = reading "
                "and checking that answer alone (RLE decode included); boxes = masks from box and "
                "depth. nodes and rel P / R: the graph from box-and-depth masks against the graph "
                "from full masks.\n");
    return ExitOk;
}

} // namespace evlm::cli
