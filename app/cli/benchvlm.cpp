// bench-vlm: what the VLM modules cost on recorded sessions. Each recording (a session folder or
// a file of exchanges) is replayed on its scene with the VLM planner and validator, once with
// the graph in the prompts as JSON and once in the compact text form; the replayed answers are
// the same, so the two runs differ only in what was sent. A benchmark prints numbers.

#include "app/cli/commands.h"
#include "engine/knowledgebase.h"
#include "engine/modulestack.h"
#include "engine/vlm/replaybackend.h"
#include "robot/armmodel.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"

#include <QCommandLineParser>
#include <QDir>
#include <QFileInfo>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <map>

namespace evlm::cli {

namespace {

struct ModuleCost {
    long calls = 0;
    long promptBytes = 0;
    long promptTokens = 0;
    long completionTokens = 0;
};

/// The scene a recording belongs to: its "scene" field, or the session's scene event.
std::string sceneOf(const QString& path) {
    if (QFileInfo(path).isDir()) {
        std::ifstream in(QDir(path).filePath(QStringLiteral("events.jsonl")).toStdString());
        for (std::string line; std::getline(in, line);) {
            const auto j = nlohmann::json::parse(line, nullptr, false);
            if (j.is_object() && j.contains("scene") && j["scene"].is_string()) {
                return j["scene"].get<std::string>();
            }
        }
        return {};
    }
    std::ifstream in(path.toStdString());
    const auto j = nlohmann::json::parse(in, nullptr, false);
    return j.is_object() && j.contains("scene") && j["scene"].is_string()
               ? j["scene"].get<std::string>()
               : std::string();
}

std::string perStep(long value, int steps) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.2f", steps ? static_cast<double>(value) / steps : 0.0);
    return buffer;
}

} // namespace

int runBenchVlm(const QStringList& arguments) {
    const QString name = QStringLiteral("bench-vlm");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Replays recorded VLM exchanges (session folders or JSON files of exchanges, each naming "
        "its scene) with the VLM planner and validator, without failure injection, and prints per "
        "task and module: calls, calls per step, prompt bytes per call with the graph as JSON and "
        "as compact text, and the prompt and completion tokens the recording reports (hand-written "
        "recordings report none)."));
    const QCommandLineOption replay(
        QStringLiteral("replay"),
        QStringLiteral("A recording: a session folder, a JSON file of exchanges, or a folder of "
                       "such files (read whole). Repeat it for several."),
        QStringLiteral("path"));
    parser.addOption(replay);
    if (const auto code = parseCommand(parser, arguments, name, {&replay})) {
        return *code;
    }
    QStringList paths;
    for (const QString& p : parser.values(replay)) {
        const QFileInfo info(p);
        if (info.isDir() && !QFileInfo(QDir(p).filePath(QStringLiteral("events.jsonl"))).exists()) {
            for (const QString& f :
                 QDir(p).entryList({QStringLiteral("*.json")}, QDir::Files, QDir::Name)) {
                paths << QDir(p).filePath(f);
            }
        } else {
            paths << p;
        }
    }
    if (paths.isEmpty()) {
        return inputError(name, QStringLiteral("no recording found in %1")
                                    .arg(parser.values(replay).join(QStringLiteral(", "))));
    }
    std::printf("%-20s %-8s %5s  %-10s %5s %9s %12s %12s %10s\n", "task", "graph", "steps",
                "module", "calls", "per step", "bytes/call", "prompt tok", "compl tok");
    try {
        const auto armModel = robot::ArmModel::load(resourceDir() + "/robots/ur5_robotiq.urdf");
        auto renderer = std::make_shared<sim::SceneRenderer>();
        for (const QString& path : paths) {
            const std::string sceneName = sceneOf(path);
            if (sceneName.empty()) {
                return inputError(name, QStringLiteral("%1 names no scene; add \"scene\": "
                                                       "\"<name>\" to it")
                                            .arg(path));
            }
            for (const auto format : {vlm::GraphFormat::Json, vlm::GraphFormat::Compact}) {
                auto replay = vlm::ReplayBackend::load(path.toStdString());
                sim::Scene s = sim::loadScene(scenePath(QString::fromStdString(sceneName)),
                                              KnowledgeBase::builtIn());
                sim::SimulatedArmOptions armOptions;
                armOptions.graspFailureRate = 0;
                armOptions.openFailureRate = 0;
                sim::SimulatedArm arm(s.world, armModel, armOptions);
                sim::SimulatedCamera camera(s.world, {}, renderer);
                sim::SimulatedDetector detector(camera);
                vlm::PromptLibrary prompts(vlm::builtInPromptDir());
                ModuleOptions options;
                options.graphFormat = format;
                ModuleStack modules(
                    {PerceptionBackend::Offline, PlannerBackend::Vlm, ValidatorBackend::Vlm},
                    KnowledgeBase::builtIn(), {{s.goal, s.formalGoal}}, replay.get(), &prompts,
                    options);
                LoopParts parts{&camera, &detector, nullptr, nullptr, nullptr, &arm, nullptr, {}};
                modules.fill(parts);
                LoopConfig config;
                modules.adjust(config);
                TaskLoop loop(parts, config);
                const RunResult r = loop.run(s.goal);
                std::map<std::string, ModuleCost> costs;
                ModuleCost total;
                for (const auto& c : modules.session()->calls()) {
                    for (ModuleCost* m : {&costs[c.module], &total}) {
                        m->calls += 1;
                        m->promptBytes += static_cast<long>(c.prompt.size());
                        m->promptTokens += c.usage.prompt;
                        m->completionTokens += c.usage.completion;
                    }
                }
                costs["all"] = total;
                const char* label = format == vlm::GraphFormat::Json ? "json" : "compact";
                for (const auto& [module, m] : costs) {
                    std::printf(
                        "%-20s %-8s %5d  %-10s %5ld %9s %12ld %12s %10s\n",
                        sceneName.substr(0, 20).c_str(), label, r.steps, module.c_str(), m.calls,
                        perStep(m.calls, r.steps).c_str(), m.calls ? m.promptBytes / m.calls : 0,
                        m.promptTokens ? std::to_string(m.promptTokens).c_str() : "-",
                        m.completionTokens ? std::to_string(m.completionTokens).c_str() : "-");
                }
                if (!s.goalReached()) {
                    std::printf("%-20s %-8s the replay did not reach the goal (%s: %s)\n",
                                sceneName.c_str(), label, std::string(nameOf(r.outcome)).c_str(),
                                r.message.c_str());
                }
            }
        }
    } catch (const sim::RenderError& e) {
        std::fprintf(stderr, "explorevlm-cli bench-vlm: %s\n", e.what());
        return 4;
    } catch (const std::exception& e) {
        return inputError(name, QString::fromUtf8(e.what()));
    }
    std::printf("(tokens: '-' where the recording reports none, as hand-written ones do)\n");
    return ExitOk;
}

} // namespace evlm::cli
