// The perception commands of the runner: detect-server (a GroundedSAM2-style server played
// from the simulator's instance masks, to rehearse the loop over the real wire format).

#include "app/cli/commands.h"
#include "engine/knowledgebase.h"
#include "robot/detect/scenedetector.h"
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

} // namespace evlm::cli
