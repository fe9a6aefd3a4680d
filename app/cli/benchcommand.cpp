// bench-sim: figures for the simulated world (render time per frame, primitive time at instant
// scale, how soon a stop ends a run) on the five paper scenes. A benchmark prints numbers; it
// asserts nothing.

#include "app/cli/commands.h"
#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "engine/modulestack.h"
#include "engine/offline/geometricperception.h"
#include "engine/taskloop.h"
#include "robot/rig.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"

#include <QCommandLineParser>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <thread>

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

/// Runs the scene's closed loop with the arm in real time and stops it `count` times at moments
/// spread over the first 2.5 s (perceiving, planning, moving), printing how long run() took to
/// return after stop() and where each stop fell.
void benchStops(const std::string& file, int count) {
    std::vector<double> ms;
    std::map<std::string, int> where;
    std::string sceneName;
    for (int i = 0; i < count; ++i) {
        robot::RigConfig config;
        config.scene = file;
        config.timeScale = 1.0;
        auto rig = robot::makeRig(config);
        const sim::Scene& s = rig->simulation()->scene();
        if (s.name.rfind("task", 0) != 0) {
            return;
        }
        sceneName = s.name;
        ModuleStack modules({}, KnowledgeBase::builtIn(), {{s.goal, s.formalGoal}}, nullptr,
                            nullptr);
        LoopParts parts{&rig->camera(), &rig->detector(), nullptr, nullptr,
                        nullptr,        &rig->robot(),    nullptr, {}};
        modules.fill(parts);
        LoopConfig loopConfig;
        modules.adjust(loopConfig);
        TaskLoop loop(parts, loopConfig);
        RunResult result;
        std::thread runner([&] { result = loop.run(s.goal); });
        const int delay = 100 + (count > 1 ? 2400 * i / (count - 1) : 1200);
        std::this_thread::sleep_for(std::chrono::milliseconds(delay));
        const auto stoppedAt = std::chrono::steady_clock::now();
        loop.stop();
        runner.join();
        ms.push_back(msSince(stoppedAt));
        std::string at = result.message;
        if (const auto pos = at.find("stopped by the operator "); pos != std::string::npos) {
            at = at.substr(pos + 24);
        }
        if (const auto pos = at.find("during "); pos == 0) {
            at = "during " + at.substr(7, at.find(' ', 7) - 7); // the primitive, not its object
        }
        if (result.outcome != RunOutcome::Stopped) {
            at = std::string(nameOf(result.outcome)) + " before the stop";
        }
        ++where[at];
    }
    if (ms.empty()) {
        return;
    }
    std::string places;
    for (const auto& [at, n] : where) {
        places += (places.empty() ? "" : ", ") + std::to_string(n) + " " + at;
    }
    const Stats st = stats(ms);
    std::printf("%-20s %5zu | %10.1f %10.1f   | %s\n", sceneName.c_str(), ms.size(), st.mean,
                st.max, places.c_str());
}

} // namespace

int runBenchSim(const QStringList& arguments) {
    const QString name = QStringLiteral("bench-sim");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Measures the simulated world on the five paper scenes: the time to render one camera "
        "frame (RGB, instance ids and depth at 640x480, read back to memory), and the time of each "
        "primitive of the scene's solution at instant scale (inverse kinematics, trajectory, "
        "world update), and how soon a stop ends a closed-loop run with the arm moving in real "
        "time (the operator's stop: from stop() to the run's end, the arm halted)."));
    const QCommandLineOption frames(QStringLiteral("frames"),
                                    QStringLiteral("Frames rendered per scene (default 30)."),
                                    QStringLiteral("n"), QStringLiteral("30"));
    const QCommandLineOption runs(QStringLiteral("runs"),
                                  QStringLiteral("Times each solution is run (default 5)."),
                                  QStringLiteral("n"), QStringLiteral("5"));
    const QCommandLineOption stops(
        QStringLiteral("stops"),
        QStringLiteral("Runs stopped per scene, at times spread over the first 2.5 s (default 5; "
                       "0 skips)."),
        QStringLiteral("n"), QStringLiteral("5"));
    const QCommandLineOption only(QStringLiteral("scene"),
                                  QStringLiteral("Only this paper scene (task1_carton_towel...)."),
                                  QStringLiteral("name"));
    parser.addOptions({frames, runs, stops, only});
    if (const auto code = parseCommand(parser, arguments, name)) {
        return *code;
    }
    const std::string onlyScene = parser.value(only).toStdString();
    bool ok1 = false, ok2 = false, ok3 = false;
    const int frameCount = parser.value(frames).toInt(&ok1);
    const int runCount = parser.value(runs).toInt(&ok2);
    const int stopCount = parser.value(stops).toInt(&ok3);
    if (!ok1 || !ok2 || frameCount < 1 || runCount < 1) {
        return usageError(name, QStringLiteral("--frames and --runs take positive whole numbers"));
    }
    if (!ok3 || stopCount < 0) {
        return usageError(name, QStringLiteral("--stops takes a whole number, 0 or more"));
    }

    try {
        bool first = true;
        for (const auto& file : sim::shippedScenes()) {
            robot::RigConfig config;
            config.scene = file;
            auto rig = robot::makeRig(config);
            robot::Simulation& sim = *rig->simulation();
            const sim::Scene& scene = sim.scene();
            if (scene.name.rfind("task", 0) != 0 ||
                (!onlyScene.empty() && scene.name != onlyScene)) {
                continue;
            }
            if (first) {
                std::printf("renderer: %s\n", sim.simulatedCamera().rendererDescription().c_str());
                std::printf("%-20s %7s | %-26s | %-24s | %s\n", "scene", "objects",
                            "render ms/frame mean min max", "primitive ms mean max (n)",
                            "graph bytes: JSON as prompted, compact");
                first = false;
            }
            Camera& camera = rig->camera();
            const auto firstStart = std::chrono::steady_clock::now();
            camera.capture(); // the first frame compiles state: reported apart
            const double firstMs = msSince(firstStart);
            std::vector<double> render;
            for (int i = 0; i < frameCount; ++i) {
                const auto start = std::chrono::steady_clock::now();
                camera.capture();
                render.push_back(msSince(start));
            }
            std::vector<double> primitive;
            for (int r = 0; r < runCount; ++r) {
                auto fresh = robot::makeRig(config);
                for (const auto& step : fresh->simulation()->scene().solution) {
                    const auto start = std::chrono::steady_clock::now();
                    fresh->robot().execute(PrimitiveRequest{.action = step});
                    primitive.push_back(msSince(start));
                }
            }
            const Stats rs = stats(render);
            const Stats ps = stats(primitive);
            // The graph the planner prompt carries, as JSON and in the compact text form.
            const Frame frame = camera.capture();
            GeometricPerception perception(KnowledgeBase::builtIn());
            const SceneGraph graph =
                perception.perceive(frame, rig->detector().detect(frame), scene.goal);
            std::printf(
                "%-20s %7zu | %6.2f %6.2f %6.2f (1st %5.1f) | %6.2f %6.2f (%zu) | %zu, %zu\n",
                scene.name.c_str(), scene.world.objects().size(), rs.mean, rs.min, rs.max, firstMs,
                ps.mean, ps.max, primitive.size(), nlohmann::json(graph).dump().size(),
                compactText(graph).size());
        }
        if (stopCount > 0) {
            std::printf("\n%-20s %5s | %-24s | %s\n", "scene", "stops",
                        "stop to run's end ms mean max", "where the stops fell");
            for (const auto& file : sim::shippedScenes()) {
                if (std::filesystem::path(file).filename().string().rfind("task", 0) != 0) {
                    continue;
                }
                benchStops(file, stopCount);
            }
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

// ---------------------------------------------------------------------------------------------

#include "engine/belief.h"
#include "engine/offline/geometricperception.h"
#include "engine/offline/graphvalidator.h"
#include "engine/offline/symbolicplanner.h"
#include "engine/planverifier.h"

#include <opencv2/imgproc.hpp>

namespace evlm::cli {

namespace {

/// A synthetic frame of n small objects on a table, seen by the default camera: the detections
/// are filled rectangles at the depth of each object's projected centre. What matters here is the
/// engine's work per iteration, not realism.
std::pair<Frame, std::vector<Detection>> syntheticFrame(int n) {
    Frame f;
    const Eigen::Vector3d eye(-0.15, 0.0, 0.9), target(0.62, 0.0, 0.05);
    const Eigen::Vector3d fw = (target - eye).normalized();
    const Eigen::Vector3d r = fw.cross(Eigen::Vector3d::UnitZ()).normalized();
    f.cameraToBase.linear().col(0) = r;
    f.cameraToBase.linear().col(1) = fw.cross(r);
    f.cameraToBase.linear().col(2) = fw;
    f.cameraToBase.translation() = eye;
    const auto& k = f.intrinsics;
    f.rgb = cv::Mat(k.height, k.width, CV_8UC3, cv::Scalar(190, 170, 130));
    f.depth = cv::Mat(k.height, k.width, CV_32FC1, cv::Scalar(1.2f));
    std::vector<Detection> out;
    const Eigen::Isometry3d toCamera = f.cameraToBase.inverse();
    const char* labels[] = {"apple",  "banana", "cup",   "sponge",
                            "marker", "orange", "plate", "tape"};
    const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
    for (int i = 0; i < n; ++i) {
        const double x = 0.3 + 0.6 * (i / side + 0.5) / side;
        const double y = -0.55 + 1.1 * (i % side + 0.5) / side;
        const Eigen::Vector3d c = toCamera * Eigen::Vector3d(x, y, 0.03);
        const int u = static_cast<int>(k.fx * c.x() / c.z() + k.cx);
        const int v = static_cast<int>(k.fy * c.y() / c.z() + k.cy);
        const int half = std::max(2, static_cast<int>(0.02 * k.fx / c.z()));
        const cv::Rect rect =
            cv::Rect(u - half, v - half, 2 * half, 2 * half) & cv::Rect(0, 0, k.width, k.height);
        if (rect.area() == 0) {
            continue;
        }
        Detection d;
        d.label = labels[i % 8];
        d.box = {rect.x, rect.y, rect.width, rect.height};
        d.mask = cv::Mat::zeros(k.height, k.width, CV_8UC1);
        d.mask(rect).setTo(255);
        f.depth(rect).setTo(static_cast<float>(c.z()));
        f.rgb(rect).setTo(cv::Scalar(40 * (i % 6), 200 - 30 * (i % 5), 60 + 20 * (i % 7)));
        out.push_back(std::move(d));
    }
    return {f, out};
}

/// The graph with an open drawer around the near half of the table's objects: the belief then
/// also looks through the depth of that drawer's inside for what no node explains
/// (engine/unexplained.h), its costliest pass.
SceneGraph withOpenDrawer(SceneGraph g) {
    SceneNode drawer;
    drawer.id = "drawer_bench";
    drawer.category = "drawer";
    drawer.state = PartState::Open;
    drawer.position = Position3{0.6, -0.3, 0.05};
    drawer.size = Extent3{0.6, 0.6, 0.12};
    g.nodes.push_back(std::move(drawer));
    return g;
}

} // namespace

int runBenchEngine(const QStringList& arguments) {
    const QString name = QStringLiteral("bench-engine");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Measures the engine's own work per loop iteration, without rendering or motion: offline "
        "perception of a frame, the belief's update (engine/belief.h: every track checked against "
        "the frame's depth, and an open drawer's inside over half the objects looked through), "
        "one planner call (its own belief included), the plan verifier and "
        "one validator call, for synthetic scenes of 30 and 300 objects."));
    const QCommandLineOption iterations(QStringLiteral("iterations"),
                                        QStringLiteral("Iterations per size (default 20)."),
                                        QStringLiteral("n"), QStringLiteral("20"));
    parser.addOptions({iterations});
    if (const auto code = parseCommand(parser, arguments, name)) {
        return *code;
    }
    bool ok = false;
    const int count = parser.value(iterations).toInt(&ok);
    if (!ok || count < 1) {
        return usageError(name, QStringLiteral("--iterations takes a positive whole number"));
    }
    const KnowledgeBase& kb = KnowledgeBase::builtIn();
    const FormalGoal goal =
        FormalGoal::parse("(Exists (?p plate) (Forall (?f fruit) (On ?f ?p)))", &kb);
    std::printf("%8s %8s | %-13s %-13s %-13s %-13s %-13s | %s\n", "objects", "nodes", "perceive ms",
                "belief ms", "plan ms", "verify ms", "validate ms", "total ms (mean, max)");
    for (int n : {30, 300}) {
        const auto [frame, detections] = syntheticFrame(n);
        GeometricPerception perception(kb);
        SymbolicPlanner planner(kb, {{"goal", goal}});
        GraphValidator validator(kb);
        Belief belief(kb);
        std::vector<double> perceive, believe, plan, verify, validate, total;
        SceneGraph previous;
        std::size_t nodes = 0;
        for (int i = 0; i < count; ++i) {
            const auto t0 = std::chrono::steady_clock::now();
            const SceneGraph g = perception.perceive(frame, detections, "goal");
            const double a = msSince(t0);
            const auto tb = std::chrono::steady_clock::now();
            belief.observe(withOpenDrawer(g), frame, "");
            const SceneGraph believed = belief.graph();
            const double e = msSince(tb);
            const auto t1 = std::chrono::steady_clock::now();
            const PlannerOutput out = planner.plan({.graph = g, .goal = "goal"});
            const double b = msSince(t1);
            const auto t2 = std::chrono::steady_clock::now();
            const auto findings = verifyPlan(planner.believedGraph(), "", out.plan);
            const double c = msSince(t2);
            const auto t3 = std::chrono::steady_clock::now();
            const Action step = out.plan.nextStep()
                                    ? *out.plan.nextStep()
                                    : Action::grasp(ObjectRef::node(g.nodes.front().id));
            validator.validate({previous.nodes.empty() ? g : previous,
                                g,
                                step,
                                "sub-goal",
                                StageKind::Complete,
                                {},
                                std::nullopt});
            const double d = msSince(t3);
            perceive.push_back(a);
            believe.push_back(e);
            plan.push_back(b);
            verify.push_back(c);
            validate.push_back(d);
            total.push_back(a + e + b + c + d);
            previous = g;
            nodes = believed.nodes.size();
            (void)findings;
        }
        std::printf("%8d %8zu | %13.3f %13.3f %13.3f %13.3f %13.3f | %.3f, %.3f\n", n, nodes,
                    stats(perceive).mean, stats(believe).mean, stats(plan).mean, stats(verify).mean,
                    stats(validate).mean, stats(total).mean, stats(total).max);
    }
    return ExitOk;
}

} // namespace evlm::cli
