// bench-sim: figures for the simulated world (render time per frame, primitive time at instant
// scale) on the five paper scenes. A benchmark prints numbers; it asserts nothing.

#include "app/cli/commands.h"
#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "robot/armmodel.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"

#include <QCommandLineParser>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>

namespace evlm::cli {

namespace {

struct Stats {
    double mean = 0, min = 0, max = 0;
};

Stats stats(const std::vector<double>& v) {
    if (v.empty()) {
        return {};
    }
    return {std::accumulate(v.begin(), v.end(), 0.0) / v.size(),
            *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end())};
}

double msSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

} // namespace

int runBenchSim(const QStringList& arguments) {
    const QString name = QStringLiteral("bench-sim");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Measures the simulated world on the five paper scenes: the time to render one camera "
        "frame (RGB, instance ids and depth at 640x480, read back to memory), and the time of each "
        "primitive of the scene's solution at instant scale (inverse kinematics, trajectory, "
        "world update)."));
    const QCommandLineOption help({QStringLiteral("h"), QStringLiteral("help")},
                                  QStringLiteral("Show this help."));
    const QCommandLineOption frames(QStringLiteral("frames"),
                                    QStringLiteral("Frames rendered per scene (default 30)."),
                                    QStringLiteral("n"), QStringLiteral("30"));
    const QCommandLineOption runs(QStringLiteral("runs"),
                                  QStringLiteral("Times each solution is run (default 5)."),
                                  QStringLiteral("n"), QStringLiteral("5"));
    parser.addOptions({help, frames, runs});
    if (!parser.parse(arguments)) {
        return usageError(name, parser.errorText());
    }
    if (parser.isSet(help)) {
        std::fputs(qPrintable(parser.helpText()), stdout);
        return ExitOk;
    }
    bool ok1 = false, ok2 = false;
    const int frameCount = parser.value(frames).toInt(&ok1);
    const int runCount = parser.value(runs).toInt(&ok2);
    if (!ok1 || !ok2 || frameCount < 1 || runCount < 1) {
        return usageError(name, QStringLiteral("--frames and --runs take positive whole numbers"));
    }

    try {
        const auto arm = robot::ArmModel::load(resourceDir() + "/robots/ur5_robotiq.urdf");
        auto renderer = std::make_shared<sim::SceneRenderer>();
        std::printf("renderer: %s\n", renderer->glDescription().c_str());
        std::printf("%-20s %7s | %-26s | %-24s\n", "scene", "objects",
                    "render ms/frame mean min max", "primitive ms mean max (n)");
        for (const auto& file : sim::shippedScenes()) {
            sim::Scene scene = sim::loadScene(file, KnowledgeBase::builtIn());
            if (scene.name.rfind("task", 0) != 0) {
                continue;
            }
            sim::SimulatedCamera camera(scene.world, {}, renderer);
            const auto firstStart = std::chrono::steady_clock::now();
            camera.capture(); // the first frame compiles state: reported apart
            const double first = msSince(firstStart);
            std::vector<double> render;
            for (int i = 0; i < frameCount; ++i) {
                const auto start = std::chrono::steady_clock::now();
                camera.capture();
                render.push_back(msSince(start));
            }
            std::vector<double> primitive;
            for (int r = 0; r < runCount; ++r) {
                sim::Scene fresh = sim::loadScene(file, KnowledgeBase::builtIn());
                sim::SimulatedArm simArm(fresh.world, arm);
                for (const auto& step : fresh.solution) {
                    const auto start = std::chrono::steady_clock::now();
                    simArm.execute(step);
                    primitive.push_back(msSince(start));
                }
            }
            const Stats rs = stats(render);
            const Stats ps = stats(primitive);
            std::printf("%-20s %7zu | %6.2f %6.2f %6.2f (1st %5.1f) | %6.2f %6.2f (%zu)\n",
                        scene.name.c_str(), scene.world.objects().size(), rs.mean, rs.min, rs.max,
                        first, ps.mean, ps.max, primitive.size());
        }
    } catch (const sim::RenderError& e) {
        std::fprintf(stderr, "explorevlm-cli bench-sim: %s\n", e.what());
        return 4;
    } catch (const std::exception& e) {
        return inputError(name, QString::fromUtf8(e.what()));
    }
    return ExitOk;
}

} // namespace evlm::cli
