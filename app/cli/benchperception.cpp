// bench-perception: how right the scene graph is under each perception noise profile. Every
// scene is perceived at its first state and after every step of its solution, with several
// noise draws per state; each perceived graph is compared with the graph the simulator's true
// state implies for what is in view. A benchmark prints numbers; it asserts nothing.

#include "app/cli/commands.h"
#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "robot/rig.h"
#include "robot/sim/graphaccuracy.h"
#include "robot/sim/perceptionnoise.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "robot/sim/world.h"

#include <QCommandLineParser>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <tuple>

namespace evlm::cli {

namespace {

struct SceneFigures {
    std::string scene;
    int frames = 0;
    sim::GraphAccuracy accuracy;
};

nlohmann::json countsJson(const sim::GraphAccuracy::Counts& c) {
    return {{"true_positives", c.truePositives},
            {"false_positives", c.falsePositives},
            {"false_negatives", c.falseNegatives},
            {"precision", c.precision()},
            {"recall", c.recall()},
            {"f1", c.f1()}};
}

nlohmann::json accuracyJson(const sim::GraphAccuracy& a) {
    nlohmann::json relations = nlohmann::json::object();
    for (const auto& [relation, counts] : a.relations) {
        relations[std::string(nameOf(relation))] = countsJson(counts);
    }
    const auto share = [](int a, int b) {
        return b > 0 ? double(a) / b : 1.0;
    };
    return {{"nodes", countsJson(a.nodes())},
            {"category_accuracy", share(a.categoriesRight, a.matchedNodes)},
            {"color_accuracy", share(a.colorsRight, a.matchedNodes)},
            {"color_confusions", a.colorConfusions},
            {"state_accuracy", share(a.statesRight, a.statesChecked)},
            {"relations", countsJson(a.allRelations())},
            {"per_relation", relations}};
}

std::string boxText(const Eigen::AlignedBox3d& b) {
    char out[160];
    std::snprintf(out, sizeof out, "x %.3f..%.3f y %.3f..%.3f z %.3f..%.3f", b.min().x(),
                  b.max().x(), b.min().y(), b.max().y(), b.min().z(), b.max().z());
    return out;
}

/// A perceived node's box, from its centre and size.
std::string seenText(const SceneNode& n) {
    if (!n.position || !n.size) {
        return "(no box)";
    }
    const Eigen::Vector3d extent(n.size->x, n.size->y, n.size->z);
    const Eigen::Vector3d c(n.position->x, n.position->y, n.position->z);
    return boxText(Eigen::AlignedBox3d(c - extent / 2, c + extent / 2));
}

void printRow(const std::string& name, int frames, const sim::GraphAccuracy& a) {
    const auto share = [](int x, int y) {
        return y > 0 ? double(x) / y : 1.0;
    };
    const auto n = a.nodes();
    const auto r = a.allRelations();
    std::printf("%-34s %6d | %6.3f %6.3f | %6.3f %6.3f %6.3f | %6.3f %6.3f %6.3f\n", name.c_str(),
                frames, n.precision(), n.recall(), share(a.categoriesRight, a.matchedNodes),
                share(a.colorsRight, a.matchedNodes), share(a.statesRight, a.statesChecked),
                r.precision(), r.recall(), r.f1());
}

/// The colours perception called wrong, most frequent first (at most `limit` rows).
void printColorConfusions(const sim::GraphAccuracy& a, std::size_t limit = 12) {
    std::vector<std::tuple<int, std::string, std::string>> rows;
    for (const auto& [truth, seen] : a.colorConfusions) {
        for (const auto& [color, count] : seen) {
            rows.emplace_back(count, truth, color);
        }
    }
    if (rows.empty()) {
        return;
    }
    std::sort(rows.begin(), rows.end(), std::greater<>());
    std::printf("%-12s %-12s %7s\n", "colour", "called", "nodes");
    for (std::size_t i = 0; i < std::min(limit, rows.size()); ++i) {
        const auto& [count, truth, color] = rows[i];
        std::printf("%-12s %-12s %7d\n", truth.c_str(), color.c_str(), count);
    }
}

} // namespace

int runBenchPerception(const QStringList& arguments) {
    const QString name = QStringLiteral("bench-perception");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Measures how right offline perception's scene graph is under each perception noise "
        "profile. Every shipped scene (or those given) is perceived at its first state and after "
        "every step of its solution, with N noise draws per state, and each graph is compared "
        "with the graph the simulator's true state implies for what is in view: node precision "
        "and recall (nodes matched to objects by their masks), category, colour and open/closed "
        "accuracy of the matched nodes, and relation precision, recall and F1 per relation type "
        "(between matched nodes). Prints one table per profile."));
    const QCommandLineOption profile(
        QStringLiteral("profile"),
        QStringLiteral("A noise profile (none, d435, harsh) or a JSON profile file; repeatable "
                       "(default: none, d435 and harsh)."),
        QStringLiteral("profile|file"));
    const QCommandLineOption draws(QStringLiteral("draws"),
                                   QStringLiteral("Noise draws (seeds) per scene state "
                                                  "(default 3)."),
                                   QStringLiteral("N"), QStringLiteral("3"));
    const QCommandLineOption scenesOption(
        QStringLiteral("scene"),
        QStringLiteral("Only this scene (a shipped scene's name or a file); repeatable."),
        QStringLiteral("scene"));
    const QCommandLineOption perScene(QStringLiteral("per-scene"),
                                      QStringLiteral("Print a row for every scene."));
    const QCommandLineOption explain(QStringLiteral("explain"),
                                     QStringLiteral("Print every frame's wrong relations: those "
                                                    "perception missed and those it invented."));
    const QCommandLineOption json(QStringLiteral("json"),
                                  QStringLiteral("Also write the figures to this JSON file."),
                                  QStringLiteral("file"));
    parser.addOptions({profile, draws, scenesOption, perScene, explain, json});
    if (const auto code = parseCommand(parser, arguments, name, {},
                                       {QStringLiteral("profile"), QStringLiteral("scene")})) {
        return *code;
    }
    bool ok = false;
    const int drawCount = parser.value(draws).toInt(&ok);
    if (!ok || drawCount < 1 || drawCount > 1000) {
        return usageError(name, QStringLiteral("--draws takes a whole number from 1 to 1000, not "
                                               "'%1'")
                                    .arg(parser.value(draws)));
    }
    std::vector<sim::PerceptionNoise> profiles;
    const QStringList profileNames =
        parser.isSet(profile)
            ? parser.values(profile)
            : QStringList{QStringLiteral("none"), QStringLiteral("d435"), QStringLiteral("harsh")};
    for (const QString& p : profileNames) {
        try {
            profiles.push_back(sim::loadPerceptionNoise(p.toStdString()));
        } catch (const std::exception& e) {
            return inputError(name, QStringLiteral("--profile: %1").arg(e.what()));
        }
    }
    std::vector<std::string> files;
    if (parser.isSet(scenesOption)) {
        for (const QString& s : parser.values(scenesOption)) {
            files.push_back(robot::scenePath(s.toStdString()));
        }
    } else {
        files = sim::shippedScenes();
    }
    std::vector<sim::Scene> scenes;
    for (const std::string& file : files) {
        try {
            scenes.push_back(sim::loadScene(file, KnowledgeBase::builtIn()));
        } catch (const std::exception& e) {
            return inputError(name, QString::fromStdString(e.what()));
        }
    }

    nlohmann::json out = {{"draws", drawCount}, {"profiles", nlohmann::json::array()}};
    const auto start = std::chrono::steady_clock::now();
    try {
        for (const sim::PerceptionNoise& noise : profiles) {
            std::vector<SceneFigures> figures;
            sim::GraphAccuracy total;
            int totalFrames = 0;
            for (const sim::Scene& original : scenes) {
                SceneFigures f;
                f.scene = original.name;
                for (int draw = 1; draw <= drawCount; ++draw) {
                    sim::Scene scene = original;
                    sim::SimulatedArm arm(scene.world, robot::ur5ArmModel(), {});
                    sim::SimulatedCamera camera(scene.world, {}, robot::sharedSceneRenderer());
                    camera.setNoise(noise, static_cast<std::uint64_t>(draw));
                    sim::SimulatedDetector detector(camera);
                    GeometricPerception perception(KnowledgeBase::builtIn());
                    for (std::size_t step = 0; step <= scene.solution.size(); ++step) {
                        if (step > 0 &&
                            arm.execute(PrimitiveRequest{.action = scene.solution[step - 1]})
                                    .outcome != PrimitiveOutcome::Succeeded) {
                            break;
                        }
                        const Frame frame = camera.capture();
                        const std::vector<Detection> detections = detector.detect(frame);
                        const SceneGraph perceived =
                            perception.perceive(frame, detections, scene.goal);
                        const auto& truth = camera.lastTruth();
                        const SceneGraph expected = sim::visibleTruthGraph(scene.world, truth);
                        const sim::GraphAccuracy a =
                            sim::compareGraphs(expected, perceived, detections, truth, scene.world);
                        if (parser.isSet(explain) &&
                            (!a.missedEdges.empty() || !a.inventedEdges.empty())) {
                            std::printf("%s, %s, draw %d, after %zu steps:\n", scene.name.c_str(),
                                        noise.name.c_str(), draw, step);
                            for (const SceneEdge& e : a.missedEdges) {
                                std::printf("  missed   %s\n", toText(e).c_str());
                            }
                            for (const SceneEdge& e : a.inventedEdges) {
                                std::printf("  invented %s\n", toText(e).c_str());
                            }
                            std::set<std::string> named;
                            for (const auto* list : {&a.missedEdges, &a.inventedEdges}) {
                                for (const SceneEdge& e : *list) {
                                    named.insert(e.from);
                                    named.insert(e.to);
                                }
                            }
                            for (const std::string& id : named) {
                                std::printf("  %-14s true %s\n", id.c_str(),
                                            boxText(scene.world.box(id)).c_str());
                                for (const SceneNode& n : perceived.nodes) {
                                    if (a.truthOf.count(n.id) && a.truthOf.at(n.id) == id) {
                                        std::printf("  %-14s seen %s\n", "", seenText(n).c_str());
                                    }
                                }
                            }
                        }
                        f.accuracy.add(a);
                        ++f.frames;
                    }
                }
                total.add(f.accuracy);
                totalFrames += f.frames;
                figures.push_back(std::move(f));
            }
            std::printf("\nperception noise %s: %zu scenes, %d draws per state\n",
                        noise.name.c_str(), scenes.size(), drawCount);
            std::printf("%-34s %6s | %-13s | %-20s | %s\n", "", "", "nodes", "attributes",
                        "relations");
            std::printf("%-34s %6s | %6s %6s | %6s %6s %6s | %6s %6s %6s\n", "scene", "frames", "P",
                        "R", "categ", "colour", "state", "P", "R", "F1");
            if (parser.isSet(perScene)) {
                for (const SceneFigures& f : figures) {
                    printRow(f.scene, f.frames, f.accuracy);
                }
            }
            printRow("all", totalFrames, total);
            std::printf("%-12s %7s %7s %7s %7s\n", "relation", "edges", "P", "R", "F1");
            for (const auto& [relation, c] : total.relations) {
                std::printf("%-12s %7d %7.3f %7.3f %7.3f\n", std::string(nameOf(relation)).c_str(),
                            c.truePositives + c.falseNegatives, c.precision(), c.recall(), c.f1());
            }
            printColorConfusions(total);
            nlohmann::json p = {{"profile", sim::toJson(noise)},
                                {"frames", totalFrames},
                                {"all", accuracyJson(total)},
                                {"scenes", nlohmann::json::array()}};
            for (const SceneFigures& f : figures) {
                p["scenes"].push_back({{"scene", f.scene},
                                       {"frames", f.frames},
                                       {"accuracy", accuracyJson(f.accuracy)}});
            }
            out["profiles"].push_back(std::move(p));
        }
    } catch (const sim::RenderError& e) {
        std::fprintf(stderr, "explorevlm-cli %s: %s\n", qPrintable(name), e.what());
        return 4;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("\n%.1f s in all\n", seconds);
    out["seconds"] = seconds;
    if (parser.isSet(json)) {
        std::ofstream file(parser.value(json).toStdString());
        file << out.dump(2) << "\n";
        if (!file) {
            return inputError(name, QStringLiteral("cannot write %1").arg(parser.value(json)));
        }
    }
    return ExitOk;
}

} // namespace evlm::cli
