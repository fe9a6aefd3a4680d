// Subcommands over the simulated world: list the scenes, render one.

#include "app/cli/commands.h"
#include "engine/framefiles.h"
#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "robot/rig.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"

#include <QCommandLineParser>
#include <QDir>
#include <QFileInfo>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <fstream>

namespace evlm::cli {

namespace {

nlohmann::json worldJson(const sim::Scene& scene) {
    const sim::World& w = scene.world;
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& o : w.objects()) {
        const Eigen::AlignedBox3d b = w.box(o.id);
        nlohmann::json j = {{"id", o.id},
                            {"category", o.category},
                            {"color", o.color},
                            {"box_min", {b.min().x(), b.min().y(), b.min().z()}},
                            {"box_max", {b.max().x(), b.max().y(), b.max().z()}}};
        switch (o.placement.kind) {
        case sim::Placement::Kind::Fixed:
            j["placement"] = "fixed";
            break;
        case sim::Placement::Kind::On:
            j["placement"] = "on";
            j["parent"] = o.placement.parent;
            break;
        case sim::Placement::Kind::In:
            j["placement"] = "in";
            j["parent"] = o.placement.parent;
            break;
        case sim::Placement::Kind::Held:
            j["placement"] = "held";
            break;
        }
        if (o.isOpenable()) {
            j["state"] = o.open ? "open" : "closed";
        }
        objects.push_back(j);
    }
    return {{"scene", scene.name},
            {"goal", scene.goal},
            {"formal_goal", scene.formalGoal.text()},
            {"goal_reached", scene.goalReached()},
            {"held", w.held()},
            {"objects", objects}};
}

} // namespace

int runScenes(const QStringList& arguments) {
    const QString name = QStringLiteral("scenes");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral("Lists the scenes shipped in resources/scenes "
                                                    "with their goals."));
    const QCommandLineOption json(QStringLiteral("json"), QStringLiteral("Print JSON."));
    parser.addOptions({json});
    if (const auto code = parseCommand(parser, arguments, name)) {
        return *code;
    }
    nlohmann::json list = nlohmann::json::array();
    for (const auto& file : sim::shippedScenes()) {
        try {
            const sim::Scene s = sim::loadScene(file, KnowledgeBase::builtIn());
            list.push_back({{"name", s.name},
                            {"title", s.title},
                            {"goal", s.goal},
                            {"formal_goal", s.formalGoal.text()},
                            {"file", file}});
        } catch (const JsonError& e) {
            return inputError(name, QString::fromStdString(e.what()));
        }
    }
    if (parser.isSet(json)) {
        std::printf("%s\n", list.dump(2).c_str());
        return ExitOk;
    }
    for (const auto& s : list) {
        std::printf("%-28s %s\n%-28s goal: %s\n\n", s["name"].get<std::string>().c_str(),
                    s["title"].get<std::string>().c_str(), "",
                    s["goal"].get<std::string>().c_str());
    }
    return ExitOk;
}

int runRender(const QStringList& arguments) {
    const QString name = QStringLiteral("render");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Renders what the simulated D435 sees of a scene, after applying primitives with the "
        "simulated arm, and writes rgb.png, ids.png (16-bit instance ids), depth.png (16-bit, "
        "millimetres), camera.json (intrinsics and pose; with rgb.png and depth.png the input of "
        "--camera folder), detections.json with masks/, graph.json (the scene graph offline "
        "perception builds from them) and world.json (the true state).\n"
        "Exit codes: 0 done, 1 a primitive failed, 2 usage error, 3 bad input, 4 no OpenGL."));
    const QCommandLineOption scene(QStringLiteral("scene"),
                                   QStringLiteral("A scene file, or a shipped scene's name."),
                                   QStringLiteral("file"));
    const QCommandLineOption out(QStringLiteral("out"), QStringLiteral("The folder to write to."),
                                 QStringLiteral("dir"));
    const QCommandLineOption apply(
        QStringLiteral("apply"),
        QStringLiteral("Primitives to run first, separated by ';': \"OPEN drawer_blue; GRASP "
                       "banana\"."),
        QStringLiteral("steps"));
    const QCommandLineOption failureRate(
        QStringLiteral("failure-rate"),
        QStringLiteral("Probability that a GRASP or OPEN fails (default 0)."), QStringLiteral("p"),
        QStringLiteral("0"));
    const QCommandLineOption seed(QStringLiteral("seed"),
                                  QStringLiteral("Seed of the failure injection (default 1)."),
                                  QStringLiteral("n"), QStringLiteral("1"));
    parser.addOptions({scene, out, apply, failureRate, seed});
    const RigFlags rigFlags;
    rigFlags.addTo(parser);
    if (const auto code = parseCommand(parser, arguments, name, {&scene, &out})) {
        return *code;
    }
    bool ok = false;
    const double rate = parser.value(failureRate).toDouble(&ok);
    if (!ok || !(rate >= 0 && rate <= 1)) { // written so that nan is refused too
        return usageError(name, QStringLiteral("--failure-rate takes a probability from 0 to 1, "
                                               "not '%1'")
                                    .arg(parser.value(failureRate)));
    }
    const qulonglong seedValue = parser.value(seed).toULongLong(&ok);
    if (!ok) {
        return usageError(
            name, QStringLiteral("--seed takes a whole number, not '%1'").arg(parser.value(seed)));
    }
    std::vector<Action> steps;
    try {
        steps = parseActions(parser.value(apply).toStdString());
    } catch (const std::invalid_argument& e) {
        return usageError(name, QStringLiteral("--apply: %1").arg(QString::fromUtf8(e.what())));
    }

    robot::RigConfig config;
    if (const auto code = rigFlags.read(parser, name, config)) {
        return *code;
    }
    config.scene = parser.value(scene).toStdString();
    config.failureRate = rate;
    config.seed = seedValue;
    int code = ExitOk;
    const std::unique_ptr<robot::Rig> rig = buildRig(name, config, code);
    if (!rig) {
        return code;
    }
    robot::Simulation* truth = rig->simulation();
    if (!steps.empty() && !truth) {
        // --apply drives the arm without the plan verifier and the approval gate: a rehearsal
        // on the simulator only, never a way to move a real robot.
        return usageError(name, QStringLiteral("--apply runs primitives without the plan verifier "
                                               "and the approval gate, so only on the simulated "
                                               "robot; use `run` to drive a real one"));
    }
    const QDir dir(parser.value(out));
    if (!QDir().mkpath(dir.filePath(QStringLiteral("masks")))) {
        return inputError(name, QStringLiteral("cannot create the folder '%1'").arg(dir.path()));
    }

    for (const auto& step : steps) {
        const PrimitiveResult r = rig->robot().execute(PrimitiveRequest{.action = step});
        std::printf("%-9s %s\n", std::string(nameOf(r.outcome)).c_str(), r.message.c_str());
        if (r.outcome != PrimitiveOutcome::Succeeded) {
            code = ExitFindings; // render the scene as the failure left it
            break;
        }
    }

    try {
        const Frame frame = rig->camera().capture();
        const auto detections = rig->detector().detect(frame);
        cv::Mat bgr;
        cv::cvtColor(frame.rgb, bgr, cv::COLOR_RGB2BGR);
        const std::string base = dir.path().toStdString() + "/";
        bool written =
            cv::imwrite(base + "rgb.png", bgr) && writeDepthPng(base + "depth.png", frame.depth);
        std::ofstream(base + "camera.json") << cameraJson(frame).dump(2) << "\n";
        if (truth) { // what only a simulator knows: the instance image and the true state
            written =
                written && cv::imwrite(base + "ids.png", truth->simulatedCamera().lastTruth().ids);
            std::ofstream(base + "world.json") << worldJson(truth->scene()).dump(2) << "\n";
        }
        nlohmann::json list = nlohmann::json::array();
        for (std::size_t i = 0; i < detections.size(); ++i) {
            const auto& d = detections[i];
            const std::string mask = "masks/" + std::to_string(i) + ".png";
            written = written && cv::imwrite(base + mask, d.mask);
            list.push_back({{"label", d.label},
                            {"score", d.score},
                            {"box",
                             {{"x", d.box.x},
                              {"y", d.box.y},
                              {"width", d.box.width},
                              {"height", d.box.height}}},
                            {"pixels", cv::countNonZero(d.mask)},
                            {"mask", mask}});
        }
        const nlohmann::json intrinsics = {
            {"width", frame.intrinsics.width}, {"height", frame.intrinsics.height},
            {"fx", frame.intrinsics.fx},       {"fy", frame.intrinsics.fy},
            {"cx", frame.intrinsics.cx},       {"cy", frame.intrinsics.cy}};
        std::ofstream(base + "detections.json")
            << nlohmann::json{{"intrinsics", intrinsics}, {"detections", list}}.dump(2) << "\n";
        GeometricPerception perception(KnowledgeBase::builtIn());
        const SceneGraph graph =
            perception.perceive(frame, detections, truth ? truth->scene().goal : std::string());
        std::ofstream(base + "graph.json") << nlohmann::json(graph).dump(2) << "\n";
        if (!written) {
            return inputError(name,
                              QStringLiteral("could not write the images to '%1'").arg(dir.path()));
        }
        std::printf("wrote %s: %zu detections; goal %s\n", dir.path().toUtf8().constData(),
                    detections.size(),
                    !truth                 ? "not known"
                    : truth->goalReached() ? "reached"
                                           : "not reached");
    } catch (const sim::RenderError& e) {
        std::fprintf(stderr, "explorevlm-cli render: %s\n", e.what());
        return 4;
    }
    return code;
}

} // namespace evlm::cli
