// bench-vlm: what the VLM modules cost on recorded sessions. Each recording (a session folder or
// a file of exchanges) is replayed on its scene with the VLM planner and validator, once with
// the graph in the prompts as JSON and once in the compact text form; the replayed answers are
// the same, so the two runs differ only in what was sent. A benchmark prints numbers.

#include "app/cli/commands.h"
#include "engine/knowledgebase.h"
#include "engine/modulestack.h"
#include "engine/session/sessionreader.h"
#include "engine/vlm/replaybackend.h"
#include "robot/rig.h"
#include "robot/sim/renderer.h"
#include "robot/sim/scenefile.h"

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

/// The scene a recording belongs to: its "scene" field, or the session's scene event. Throws
/// session::SessionError for a folder that is not one session.
std::string sceneOf(const QString& path) {
    if (QFileInfo(path).isDir()) {
        const auto recorded = session::SessionReader::read(path.toStdString());
        const auto* scene = recorded.first<session::SceneEvent>();
        return scene ? scene->scene : std::string();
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
    if (const auto code =
            parseCommand(parser, arguments, name, {&replay}, {QStringLiteral("replay")})) {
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
            // The folder `run --session` writes: one session per trial_N.
            for (const QString& d :
                 QDir(p).entryList(QDir::Dirs | QDir::NoDotAndDotDot, QDir::Name)) {
                if (session::SessionReader::isSession(QDir(p).filePath(d).toStdString())) {
                    paths << QDir(p).filePath(d);
                }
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
        for (const QString& path : paths) {
            const std::string sceneName = sceneOf(path);
            if (sceneName.empty()) {
                return inputError(name, QStringLiteral("%1 names no scene; add \"scene\": "
                                                       "\"<name>\" to it")
                                            .arg(path));
            }
            for (const auto format : {vlm::GraphFormat::Json, vlm::GraphFormat::Compact}) {
                auto replay = vlm::ReplayBackend::load(path.toStdString());
                robot::RigConfig rigConfig; // no failure injection: the recorded answers must fit
                rigConfig.scene = sceneName;
                const auto rig = robot::makeRig(rigConfig);
                const sim::Scene& s = rig->simulation()->scene();
                vlm::PromptLibrary prompts(vlm::builtInPromptDir());
                ModuleOptions options;
                options.graphFormat = format;
                ModuleStack modules(
                    {PerceptionBackend::Offline, PlannerBackend::Vlm, ValidatorBackend::Vlm},
                    KnowledgeBase::builtIn(), {{s.goal, s.formalGoal}}, replay.get(), &prompts,
                    options);
                LoopParts parts{&rig->camera(), &rig->detector(), nullptr, nullptr,
                                nullptr,        &rig->robot(),    nullptr, {}};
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
                if (!rig->simulation()->goalReached()) {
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
