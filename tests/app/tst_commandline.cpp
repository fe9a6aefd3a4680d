// Runs the real executables as a user would: --help, wrong flags, the verify command on files,
// and the console opening its window under Xvfb with nothing on stderr.

#include "robot/ur/tcp.h"
#include "tests/app/commandrun.h"
#include "tests/httpserver.h"

#include <QDir>
#include <QDirIterator>
#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QProcess>
#include <QProcessEnvironment>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QTest>

#include <nlohmann/json.hpp>
#include <signal.h>

#include <cmath>
#include <fstream>

namespace {

using evlm::test::run;
using evlm::test::Run;

/// One line per event of a recorded session, with what decides the run (event type, steps,
/// outcomes, verdicts, node ids, relations) and none of what varies between machines (times,
/// positions, pixel boxes). Sessions write a "session" header since format version 1; the
/// golden files were recorded before it, so it is left out here.
QStringList eventSummary(const QString& events) {
    QStringList out;
    QFile f(events);
    if (!f.open(QIODevice::ReadOnly)) {
        return {QStringLiteral("cannot open ") + events};
    }
    auto text = [](const nlohmann::json& j, const char* key) {
        return QString::fromStdString(j.contains(key) && j[key].is_string()
                                          ? j[key].get<std::string>()
                                          : (j.contains(key) ? j[key].dump() : std::string()));
    };
    auto steps = [](const nlohmann::json& stage) {
        QStringList s;
        if (stage.is_object()) {
            for (const auto& a : stage.value("steps", nlohmann::json::array())) {
                s << QString::fromStdString(a.dump());
            }
        }
        return s.join(QLatin1Char(','));
    };
    while (!f.atEnd()) {
        const auto e = nlohmann::json::parse(f.readLine().toStdString(), nullptr, false);
        if (e.is_discarded()) {
            out << QStringLiteral("unreadable line");
            continue;
        }
        const QString type = text(e, "event");
        QString line = type;
        if (type == QLatin1String("session")) {
            continue;
        } else if (type == QLatin1String("scene")) {
            line += QLatin1Char(' ') + text(e, "scene") + QLatin1Char(' ') + text(e, "seed");
        } else if (type == QLatin1String("started")) {
            line += QLatin1Char(' ') + text(e, "goal") + QLatin1Char(' ') + text(e, "approval");
        } else if (type == QLatin1String("frame")) {
            QStringList labels;
            for (const auto& d : e.value("detections", nlohmann::json::array())) {
                labels << text(d, "label");
            }
            line += QLatin1Char(' ') + text(e, "sequence") + QLatin1Char(' ') +
                    labels.join(QLatin1Char(','));
        } else if (type == QLatin1String("graph")) {
            QStringList nodes, edges;
            for (const auto& n : e["graph"].value("nodes", nlohmann::json::array())) {
                nodes << text(n, "id") + QLatin1Char('/') + text(n, "state");
            }
            for (const auto& r : e["graph"].value("edges", nlohmann::json::array())) {
                edges << text(r, "from") + QLatin1Char(' ') + text(r, "relation") +
                             QLatin1Char(' ') + text(r, "to");
            }
            line += QLatin1Char(' ') + nodes.join(QLatin1Char(',')) + QStringLiteral(" | ") +
                    edges.join(QLatin1Char(','));
        } else if (type == QLatin1String("plan")) {
            line += QStringLiteral(" E[") + steps(e["plan"].value("explore", nlohmann::json())) +
                    QStringLiteral("] C[") + steps(e["plan"].value("complete", nlohmann::json())) +
                    QStringLiteral("] ") + text(e, "impossible") + QLatin1Char(' ') +
                    QString::number(e.value("findings", nlohmann::json::array()).size());
        } else if (type == QLatin1String("proposal") || type == QLatin1String("decision")) {
            line += QLatin1Char(' ') + text(e, "index") + QLatin1Char(' ') + text(e, "text") +
                    QLatin1Char(' ') + text(e, "decision");
        } else if (type == QLatin1String("executed")) {
            line += QLatin1Char(' ') + text(e, "index") + QLatin1Char(' ') + text(e, "text") +
                    QLatin1Char(' ') + text(e, "decision") + QLatin1Char(' ') + text(e, "outcome") +
                    QLatin1Char(' ') + text(e, "injected_failure");
            if (e.contains("feedback") && e["feedback"].is_object()) {
                line += QLatin1Char(' ') + text(e["feedback"], "verdict") + QLatin1Char(' ') +
                        text(e["feedback"], "reason");
            }
        } else if (type == QLatin1String("feedback")) {
            line += QLatin1Char(' ') + text(e["feedback"], "verdict") + QLatin1Char(' ') +
                    text(e["feedback"], "reason");
        } else if (type == QLatin1String("finished")) {
            line += QLatin1Char(' ') + text(e, "outcome") + QLatin1Char(' ') + text(e, "steps") +
                    QLatin1Char(' ') + text(e, "planner_calls") + QLatin1Char(' ') +
                    text(e, "validator_calls") + QLatin1Char(' ') + text(e, "message");
        } else if (type == QLatin1String("judged")) {
            line += QLatin1Char(' ') + text(e, "goal_reached");
        }
        out << line;
    }
    return out;
}

const QString console = QStringLiteral(EVLM_CONSOLE_PATH);
const QString cli = QStringLiteral(EVLM_CLI_PATH);

} // namespace

namespace {

/// Scripts a VLM planner and validator through task 2 (bread onto the plate): nine answers,
/// each counting 1000 prompt and 100 completion tokens.
void scriptBreadPlate(evlm::test::HttpServer& server) {
    auto step = [](const char* p, const char* o, const char* t = nullptr, const char* r = nullptr) {
        return nlohmann::json{{"primitive", p},
                              {"object", o},
                              {"target", t ? nlohmann::json(t) : nlohmann::json(nullptr)},
                              {"relation", r ? nlohmann::json(r) : nlohmann::json(nullptr)}};
    };
    const std::vector<nlohmann::json> all = {
        step("GRASP", "eggplant"), step("PLACE", "eggplant", "table", "on"), step("GRASP", "bread"),
        step("PLACE", "bread", "plate", "on")};
    auto reply = [](const nlohmann::json& content) {
        return evlm::test::HttpResponse{
            200,
            nlohmann::json{
                {"choices", {{{"message", {{"role", "assistant"}, {"content", content.dump()}}}}}},
                {"usage",
                 {{"prompt_tokens", 1000}, {"completion_tokens", 100}, {"total_tokens", 1100}}}}
                .dump(),
            {},
            0,
            false};
    };
    for (std::size_t i = 0; i <= all.size(); ++i) {
        nlohmann::json plan = {{"reasoning", "Clear the plate, then put the bread on it."},
                               {"missing_information", false},
                               {"explore", nullptr},
                               {"complete", nullptr},
                               {"impossible", nullptr}};
        if (i < all.size()) {
            plan["complete"] = {{"sub_goal", "only bread on the plate"},
                                {"steps", std::vector<nlohmann::json>(all.begin() + i, all.end())}};
        }
        server.push(reply(plan));
        if (i < all.size()) {
            server.push(reply({{"verdict", "yes"},
                               {"primitive_succeeded", true},
                               {"sub_goal_reached", i + 1 == all.size()},
                               {"reason", nullptr},
                               {"text", "as expected"}}));
        }
    }
}

/// The flags that point the VLM modules at the scripted server, with prices.
QStringList scriptedVlmFlags(const evlm::test::HttpServer& server) {
    return {"--planner",
            "vlm",
            "--validator",
            "vlm",
            "--vlm-url",
            QString::fromStdString(server.baseUrl()),
            "--model",
            "scripted-4o",
            "--api-key-env",
            "EVLM_TEST_KEY",
            "--price-prompt",
            "2.5",
            "--price-completion",
            "10"};
}

} // namespace

class TestCommandLine : public QObject {
    Q_OBJECT

private slots:
    void helpExitsZero_data();
    void helpExitsZero();
    void wrongFlagNamesIt_data();
    void wrongFlagNamesIt();
    void verifyReportsFindings();
    void aTrialSucceedsOnlyWhenTheSystemAlsoSaysSo();
    void verifyRejectsBadInput();
    void scenesListsThePaperTasks();
    void renderWritesImagesAndState();
    void renderReportsBadInput_data();
    void renderReportsBadInput();
    void runReachesTheGoal();
    void runRecordsTheSameSessionAsBefore_data();
    void runRecordsTheSameSessionAsBefore();
    void aKilledRunLeavesAReadableSession();
    void ablationsNeverSendARefusedStepToTheArm_data();
    void ablationsNeverSendARefusedStepToTheArm();
    void runReportsBadInput_data();
    void runReportsBadInput();
    void runWithVlmBackendsReachesTheGoal();
    void vlmExchangesAreRecordedWithoutTheKey();
    void runReplaysHandWrittenExchanges();
    void benchVlmComparesGraphFormats();
    void consoleOpensUnderXvfbQuietly();
    void urEmulatorServesUntilTerminated();
    void recordedFramesAndADetectorServerFromTheCommandLine();
    void camerasAndCalibrateFromTheCommandLine();
    void perceptionNoiseIsRecordedAndMeasured();
    void theValidatorAblationIsThePapers();
    void benchTablesShardsMergeAndResume();
    void benchTablesJobsWriteTheSameTrials();
    void importedBddlProblemsRunToTheirGoals();
    void benchTablesRunsTheVlmBackends();
    void theTwinForetellsEveryStepInTheJson();
};

void TestCommandLine::helpExitsZero_data() {
    QTest::addColumn<QString>("program");
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("expected");
    QTest::newRow("console --help") << console << QStringList{"--help"} << "--exit-after";
    QTest::newRow("console -h") << console << QStringList{"-h"} << "Usage:";
    QTest::newRow("console --version") << console << QStringList{"--version"} << "explorevlm 0.";
    QTest::newRow("cli --help") << cli << QStringList{"--help"} << "verify";
    QTest::newRow("cli verify --help") << cli << QStringList{"verify", "--help"} << "--graph";
    // The usage line names the command as one types it (the man page is made from it), not the
    // path the program was started with.
    QTest::newRow("cli verify usage")
        << cli << QStringList{"verify", "--help"} << "Usage: explorevlm-cli verify [options]";
    QTest::newRow("console usage")
        << console << QStringList{"--help"} << "Usage: explorevlm [options]";
    QTest::newRow("cli --version") << cli << QStringList{"--version"} << "explorevlm-cli 0.";
}

void TestCommandLine::helpExitsZero() {
    QFETCH(QString, program);
    QFETCH(QStringList, args);
    QFETCH(QString, expected);
    // --help must work without any display: the console parses before touching the GUI.
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.remove(QStringLiteral("DISPLAY"));
    env.insert(QStringLiteral("QT_QPA_PLATFORM"), QStringLiteral("xcb"));
    const Run r = run(program, args, env);
    QCOMPARE(r.exitCode, 0);
    QVERIFY2(r.out.contains(expected), qPrintable(r.out));
    QVERIFY2(r.err.isEmpty(), qPrintable(r.err));
}

void TestCommandLine::wrongFlagNamesIt_data() {
    QTest::addColumn<QString>("program");
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("expected");
    QTest::newRow("console flag") << console << QStringList{"--frobnicate"} << "'frobnicate'";
    QTest::newRow("console argument") << console << QStringList{"scene.json"} << "'scene.json'";
    QTest::newRow("console exit-after")
        << console << QStringList{"--exit-after", "soon"} << "--exit-after needs a number";
    QTest::newRow("console language")
        << console << QStringList{"--language", "fr"} << "--language 'fr' is not available";
    QTest::newRow("cli flag") << cli << QStringList{"--frobnicate"} << "'--frobnicate'";
    QTest::newRow("cli command") << cli << QStringList{"fly"} << "unknown command 'fly'";
    QTest::newRow("cli nothing") << cli << QStringList{} << "name a command";
    QTest::newRow("verify flag") << cli << QStringList{"verify", "--grpah", "g.json"} << "'grpah'";
    QTest::newRow("verify missing")
        << cli << QStringList{"verify", "--graph", "g.json"} << "--plan <file> is required";
    QTest::newRow("ur-emulator fault")
        << cli << QStringList{"ur-emulator", "--fault", "meteor@1"} << "unknown fault 'meteor'";
    QTest::newRow("ur-emulator fault time")
        << cli << QStringList{"ur-emulator", "--fault", "estop@soon"} << "'soon' is not a number";
    QTest::newRow("ur-emulator offset")
        << cli << QStringList{"ur-emulator", "--port-offset", "-3"} << "--port-offset takes";
    QTest::newRow("ur-emulator shaping")
        << cli << QStringList{"ur-emulator", "--split-writes", "--merge-writes"} << "give one";
    QTest::newRow("ur-emulator speedup")
        << cli << QStringList{"ur-emulator", "--speedup", "0.5"} << "--speedup takes a factor";
    QTest::newRow("run robot watchdog")
        << cli << QStringList{"run",          "--robot",   "ur",
                              "--robot-host", "127.0.0.1", "--robot-watchdog",
                              "0.01",         "--scene",   "task1_carton_towel"}
        << "heartbeat watchdog must be from 0.1 to 30 s";
    QTest::newRow("ur-emulator failure rate")
        << cli << QStringList{"ur-emulator", "--failure-rate", "2"} << "a probability";
    QTest::newRow("ur-emulator programs")
        << cli << QStringList{"ur-emulator", "--programs", "/nonexistent/programs"}
        << "/nonexistent/programs: no such folder of programs";
    QTest::newRow("bench-ur trials")
        << cli << QStringList{"bench-ur", "--trials", "0"} << "--trials takes";
}

void TestCommandLine::wrongFlagNamesIt() {
    QFETCH(QString, program);
    QFETCH(QStringList, args);
    QFETCH(QString, expected);
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.remove(QStringLiteral("DISPLAY"));
    const Run r = run(program, args, env);
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains(expected), qPrintable(r.err));
    QVERIFY2(r.err.contains("--help"), qPrintable(r.err));
}

void TestCommandLine::verifyReportsFindings() {
    QTemporaryDir dir;
    const QString graph = dir.filePath("graph.json");
    const QString plan = dir.filePath("plan.json");
    std::ofstream(graph.toStdString()) << R"({"nodes": [
        {"id": "cup", "category": "cup"},
        {"id": "drawer_blue", "category": "drawer", "state": "closed"}],
      "edges": [{"from": "cup", "relation": "front", "to": "drawer_blue"}]})";
    std::ofstream(plan.toStdString()) << R"({"reasoning": "",
      "complete": {"sub_goal": "look inside", "steps": [
        {"primitive": "OPEN", "object": "drawer_blue"},
        {"primitive": "CLOSE", "object": "drawer_blue"}]}})";
    Run r = run(cli, {"verify", "--graph", graph, "--plan", plan});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.out.contains("1. complete step 1 (OPEN drawer_blue): cup is in front of "
                            "drawer_blue"),
             qPrintable(r.out));

    r = run(cli, {"verify", "--graph", graph, "--plan", plan, "--held", "cup", "--json"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.out.contains("\"rule\": \"manipulate_while_holding\""), qPrintable(r.out));
    QVERIFY2(r.out.contains("\"valid\": false"), qPrintable(r.out));

    std::ofstream(plan.toStdString(), std::ios::trunc) << R"({"complete": {"sub_goal": "clear",
      "steps": [{"primitive": "GRASP", "object": "cup"},
                {"primitive": "PLACE", "object": "cup", "target": "drawer_blue", "relation": "on"}]}})";
    r = run(cli, {"verify", "--graph", graph, "--plan", plan});
    QCOMPARE(r.exitCode, 0);
    QVERIFY2(r.out.contains("The plan is valid"), qPrintable(r.out));
}

void TestCommandLine::verifyRejectsBadInput() {
    QTemporaryDir dir;
    const QString graph = dir.filePath("graph.json");
    std::ofstream(graph.toStdString())
        << R"({"nodes": [{"id": "cup", "category": "cup", "state": "half"}]})";
    Run r = run(cli, {"verify", "--graph", graph, "--plan", dir.filePath("none.json")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains(graph + ": nodes[0].state: unknown state \"half\""), qPrintable(r.err));

    std::ofstream(graph.toStdString(), std::ios::trunc)
        << R"({"nodes": [{"id": "cup", "category": "cup"}]})";
    r = run(cli, {"verify", "--graph", graph, "--plan", dir.filePath("none.json")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("none.json: cannot open the file"), qPrintable(r.err));

    const QString plan = dir.filePath("plan.json");
    std::ofstream(plan.toStdString()) << R"({"complete": null})";
    r = run(cli, {"verify", "--graph", graph, "--plan", plan, "--held", "ghost"});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("--held 'ghost' is not a node"), qPrintable(r.err));
}

void TestCommandLine::scenesListsThePaperTasks() {
    const Run r = run(cli, {"scenes"});
    QCOMPARE(r.exitCode, 0);
    for (const char* name : {"task1_carton_towel", "task2_bread_plate", "task3_pepsi_fridge",
                             "task4_refrigerate", "task5_fruit_drawer"}) {
        QVERIFY2(r.out.contains(name), name);
    }
    QVERIFY(r.out.contains("goal: Put the fruits into the drawer containing only fruits."));
    const Run j = run(cli, {"scenes", "--json"});
    QCOMPARE(j.exitCode, 0);
    QVERIFY(nlohmann::json::parse(j.out.toStdString()).size() >= 10);
}

void TestCommandLine::renderWritesImagesAndState() {
    QTemporaryDir dir;
    const Run r = run(cli, {"render", "--scene", "task5_fruit_drawer", "--out", dir.path(),
                            "--apply", "GRASP cup; PLACE cup on table; OPEN drawer_blue"});
    QCOMPARE(r.exitCode, 0);
    QVERIFY2(r.out.contains("succeeded OPEN drawer_blue"), qPrintable(r.out));
    QVERIFY2(r.err.isEmpty(), qPrintable(r.err));
    for (const char* f : {"rgb.png", "ids.png", "depth.png", "detections.json", "world.json"}) {
        QVERIFY2(QFileInfo::exists(dir.filePath(f)), f);
    }
    const QImage rgb(dir.filePath("rgb.png"));
    QCOMPARE(rgb.size(), QSize(640, 480));
    const QImage depth(dir.filePath("depth.png"));
    QCOMPARE(depth.format(), QImage::Format_Grayscale16);
    const QImage ids(dir.filePath("ids.png"));
    QCOMPARE(ids.format(), QImage::Format_Grayscale16);
    QFile detections(dir.filePath("detections.json"));
    QVERIFY(detections.open(QIODevice::ReadOnly));
    const auto d = nlohmann::json::parse(detections.readAll().toStdString());
    QStringList labels;
    for (const auto& item : d["detections"]) {
        labels << QString::fromStdString(item["label"].get<std::string>());
        QVERIFY(QFileInfo::exists(dir.filePath(QString::fromStdString(item["mask"]))));
    }
    QVERIFY2(labels.contains("apple") && labels.contains("peach"), qPrintable(labels.join(',')));
    QVERIFY2(!labels.contains("marker"), "the closed red drawer's marker was detected");
    QFile world(dir.filePath("world.json"));
    QVERIFY(world.open(QIODevice::ReadOnly));
    const auto w = nlohmann::json::parse(world.readAll().toStdString());
    QCOMPARE(w["goal_reached"].get<bool>(), false);
    bool open = false;
    for (const auto& o : w["objects"]) {
        open = open || (o["id"] == "drawer_blue" && o["state"] == "open");
    }
    QVERIFY(open);
}

void TestCommandLine::renderReportsBadInput_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<int>("code");
    QTest::addColumn<QString>("expected");
    QTest::newRow("missing object")
        << QStringList{"--scene", "task5_fruit_drawer", "--apply", "GRASP pineapple"} << 1
        << "GRASP pineapple: the simulated world has no object \"pineapple\"";
    QTest::newRow("blocked") << QStringList{"--scene", "task5_fruit_drawer", "--apply",
                                            "OPEN drawer_blue"}
                             << 1 << "OPEN drawer_blue: cup stands in front of drawer_blue";
    QTest::newRow("bad step") << QStringList{"--scene", "task5_fruit_drawer", "--apply",
                                             "OPEN drawer_blue; PICK banana"}
                              << 2 << "--apply: step 2: \"PICK banana\": unknown primitive";
    QTest::newRow("no scene") << QStringList{"--scene", "no_such_scene"} << 3
                              << "no_such_scene: cannot open the file";
    QTest::newRow("bad rate") << QStringList{"--scene", "task1_carton_towel", "--failure-rate",
                                             "1.5"}
                              << 2 << "--failure-rate takes a probability";
}

void TestCommandLine::renderReportsBadInput() {
    QFETCH(QStringList, args);
    QFETCH(int, code);
    QFETCH(QString, expected);
    QTemporaryDir dir;
    const Run r = run(cli, QStringList{"render", "--out", dir.path()} + args);
    QCOMPARE(r.exitCode, code);
    QVERIFY2((r.out + r.err).contains(expected), qPrintable(r.out + r.err));
}

// The true state reaching the goal is not enough: a trial succeeds only when the system itself
// says it did. One OPEN reaches this goal; with a step limit of one, the run ends on the limit
// before the planner can say the goal is reached, and the trial is no success.
void TestCommandLine::aTrialSucceedsOnlyWhenTheSystemAlsoSaysSo() {
    QTemporaryDir dir;
    QFile in(QStringLiteral(EVLM_SOURCE_DIR "/resources/scenes/task5_fruit_drawer.json"));
    QVERIFY(in.open(QIODevice::ReadOnly));
    nlohmann::json scene = nlohmann::json::parse(in.readAll().toStdString());
    scene["name"] = "open_red";
    scene["goal"] = "Open the red drawer.";
    scene["formal_goal"] = "(Open drawer_red)";
    scene.erase("solution");
    const QString file = dir.filePath("open_red.json");
    QFile out(file);
    QVERIFY(out.open(QIODevice::WriteOnly));
    out.write(QByteArray::fromStdString(scene.dump(2)));
    out.close();
    const QString json = dir.filePath("limited.json");
    const Run limited = run(cli, {"run", "--scene", file, "--trials", "1", "--failure-rate", "0",
                                  "--max-steps", "1", "--json", json});
    QCOMPARE(limited.exitCode, 0);
    // The goal holds but the system did not say so: a false failure, listed as one.
    QVERIFY2(limited.out.contains("a false failure"), qPrintable(limited.out));
    QVERIFY2(limited.out.contains("false successes: none; false failures: trial 1"),
             qPrintable(limited.out));
    QFile results(json);
    QVERIFY(results.open(QIODevice::ReadOnly));
    const auto j = nlohmann::json::parse(results.readAll().toStdString());
    QVERIFY2(j["false_failures"] == nlohmann::json::array({1}), j.dump().c_str());
    QVERIFY2(j["false_successes"] == nlohmann::json::array(), j.dump().c_str());
    QCOMPARE(j["results"][0]["verdict"].get<std::string>(), std::string("false_failure"));
    QCOMPARE(j["results"][0]["system_claims_success"].get<bool>(), false);
    QVERIFY2(limited.out.contains("step_limit") || limited.out.contains("step limit"),
             qPrintable(limited.out));
    QVERIFY2(limited.out.contains("goal reached in the true state"), qPrintable(limited.out));
    QVERIFY2(limited.out.contains("success 0/1"), qPrintable(limited.out));
    const Run enough = run(cli, {"run", "--scene", file, "--trials", "1", "--failure-rate", "0"});
    QVERIFY2(enough.out.contains("success 1/1"), qPrintable(enough.out));
    QVERIFY2(enough.out.contains("false successes: none; false failures: none"),
             qPrintable(enough.out));
    // A planner that claims the goal holds at once (a VLM that took the red drawer for open):
    // the true state says it is still shut.
    const QString claim = dir.filePath("claim.json");
    QFile claimFile(claim);
    QVERIFY(claimFile.open(QIODevice::WriteOnly));
    claimFile.write(R"({"exchanges": [{"module": "planner", "answer": {
        "reasoning": "The red drawer is open already.", "missing_information": false,
        "explore": null, "complete": null, "impossible": null}}]})");
    claimFile.close();
    const Run other = run(cli, {"run", "--scene", file, "--trials", "1", "--failure-rate", "0",
                                "--planner", "vlm", "--replay", claim});
    QVERIFY2(other.out.contains("a FALSE SUCCESS") &&
                 other.out.contains("false successes: trial 1; false failures: none"),
             qPrintable(other.out));
    QVERIFY2(other.out.contains("success 0/1"), qPrintable(other.out));
    // A step that keeps failing is given up on, and called so: not "impossible".
    const Run stubborn = run(cli, {"run", "--scene", "task2_bread_plate", "--trials", "1",
                                   "--failure-rate", "1", "--give-up-after", "2"});
    QVERIFY2(stubborn.out.contains("-> gave_up: gave up: GRASP") &&
                 stubborn.out.contains("failed 2 times in a row"),
             qPrintable(stubborn.out));
    QCOMPARE(run(cli, {"run", "--scene", file, "--give-up-after", "-1"}).exitCode, 2);
}

void TestCommandLine::runReachesTheGoal() {
    QTemporaryDir dir;
    const QString json = dir.filePath("results.json");
    const Run r = run(cli, {"run", "--scene", "task2_bread_plate", "--trials", "2", "--seed", "5",
                            "--json", json, "--session", dir.filePath("sessions")});
    QCOMPARE(r.exitCode, 0);
    QVERIFY2(r.out.contains("trial 1 (seed 5): Give me only bread on a plate."), qPrintable(r.out));
    QVERIFY2(r.out.contains("complete  GRASP eggplant"), qPrintable(r.out));
    QVERIFY2(r.out.contains("task2_bread_plate: success 2/2 = 100 % (95 % interval 34-100 %)"),
             qPrintable(r.out));
    QFile file(json);
    QVERIFY(file.open(QIODevice::ReadOnly));
    const auto j = nlohmann::json::parse(file.readAll().toStdString());
    QCOMPARE(j["successes"].get<int>(), 2);
    QCOMPARE(j["results"].size(), std::size_t(2));
    QVERIFY(j["planner_calls"].get<int>() > j["results"][0]["steps"].get<int>());
    QVERIFY(QFileInfo::exists(dir.filePath("sessions/trial_2/events.jsonl")));
    QVERIFY(QFileInfo::exists(dir.filePath("sessions/trial_2/log.txt")));
    QVERIFY2(r.err.isEmpty(), qPrintable(r.err)); // the log goes to the session, not stderr

    // A goal of one's own, written in either order and naming objects by description, is what
    // the true state is judged by: not the scene's goal, which happens to hold as well.
    for (const char* goal :
         {"(And (Closed \"the blue drawer\") (In banana \"the blue drawer\"))",
          "(And (In banana \"the blue drawer\") (Closed \"the blue drawer\"))"}) {
        const Run own = run(cli, {"run", "--scene", "task5_fruit_drawer", "--trials", "2",
                                  "--failure-rate", "0.5", "--goal", goal});
        QCOMPARE(own.exitCode, 0);
        QVERIFY2(own.out.contains("success 2/2"), qPrintable(own.out));
    }
    const Run other = run(cli, {"run", "--scene", "task5_fruit_drawer", "--failure-rate", "0",
                                "--goal", "(Open \"the red drawer\")"});
    QCOMPARE(other.exitCode, 0);
    QVERIFY2(other.out.contains("success 1/1"), qPrintable(other.out));
    QVERIFY2(other.out.contains("OPEN drawer_red"), qPrintable(other.out));

    // Places on a surface: beside an object and in a region, judged by the true state; and a
    // place with no room (in front of a plate at the table's front edge) is impossible before
    // anything moves.
    const Run places =
        run(cli, {"run", "--scene", "task2_bread_plate", "--trials", "3", "--failure-rate", "0.5",
                  "--goal", "(And (LeftOf mug plate) (At bread table back_right))"});
    QCOMPARE(places.exitCode, 0);
    QVERIFY2(places.out.contains("success 3/3"), qPrintable(places.out));
    QVERIFY2(places.out.contains("PLACE mug on table left of plate"), qPrintable(places.out));
    QVERIFY2(places.out.contains("PLACE bread on table at the back right"), qPrintable(places.out));
    const Run noRoom = run(cli, {"run", "--scene", "task2_bread_plate", "--failure-rate", "0",
                                 "--goal", "(InFrontOf bread plate)"});
    QVERIFY2(noRoom.out.contains("-> impossible: there is no room for bread in front of plate"),
             qPrintable(noRoom.out));
    QVERIFY2(noRoom.out.contains("(0 steps"), qPrintable(noRoom.out));
}

void TestCommandLine::runRecordsTheSameSessionAsBefore_data() {
    QTest::addColumn<QString>("golden");
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<int>("trials");
    QTest::newRow("algorithm 1") << "task5_seed3"
                                 << QStringList{"--scene",        "task5_fruit_drawer",
                                                "--trials",       "2",
                                                "--seed",         "3",
                                                "--failure-rate", "0.5"}
                                 << 2;
    QTest::newRow("no validator") << "task5_novalidator_seed3"
                                  << QStringList{"--scene",    "task5_fruit_drawer", "--seed",
                                                 "3",          "--failure-rate",     "0.3",
                                                 "--ablation", "no-validator"}
                                  << 1;
    QTest::newRow("re-plan on change")
        << "task4_onchange_seed4"
        << QStringList{"--scene", "task4_refrigerate", "--seed",   "4", "--failure-rate",
                       "0.5",     "--replan",          "on-change"}
        << 1;
}

void TestCommandLine::runRecordsTheSameSessionAsBefore() {
    // Seeded runs with failures injected, against the event sequences recorded before the rig
    // factory, the session writer and the loop's named steps: the refactoring changed no
    // decision and no event. EVLM_UPDATE_GOLDEN=1 rewrites the files (only after a deliberate
    // change of behaviour; say why in the commit).
    QFETCH(QString, golden);
    QFETCH(QStringList, args);
    QFETCH(int, trials);
    QTemporaryDir dir;
    const Run r =
        run(cli, QStringList{"run", "--quiet", "--session", dir.filePath("sessions")} + args);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    for (int trial = 1; trial <= trials; ++trial) {
        const QStringList got =
            eventSummary(dir.filePath(QStringLiteral("sessions/trial_%1/events.jsonl").arg(trial)));
        const QString goldenPath =
            QStringLiteral(EVLM_SOURCE_DIR "/tests/data/sessions/%1_trial_%2.txt")
                .arg(golden)
                .arg(trial);
        QFile file(goldenPath);
        if (qEnvironmentVariableIntValue("EVLM_UPDATE_GOLDEN") == 1) {
            QVERIFY(file.open(QIODevice::WriteOnly | QIODevice::Truncate));
            file.write((got.join(QLatin1Char('\n')) + QLatin1Char('\n')).toUtf8());
            continue;
        }
        QVERIFY2(file.open(QIODevice::ReadOnly), qPrintable(goldenPath));
        const QStringList want =
            QString::fromUtf8(file.readAll()).split(QLatin1Char('\n'), Qt::SkipEmptyParts);
        QVERIFY2(got.size() > 10, qPrintable(got.join(QLatin1Char('\n'))));
        for (int i = 0; i < std::min(got.size(), want.size()); ++i) {
            QVERIFY2(got[i] == want[i],
                     qPrintable(QStringLiteral("trial %1 event %2:\n  now    %3\n  before %4")
                                    .arg(trial)
                                    .arg(i + 1)
                                    .arg(got[i], want[i])));
        }
        QCOMPARE(got.size(), want.size());
    }
}

void TestCommandLine::aKilledRunLeavesAReadableSession() {
    // kill -9 in the middle of a run: every line of the session but perhaps the last is a
    // whole event, and each trial folder that has events begins with the format's header.
    QTemporaryDir dir;
    QProcess p;
    p.start(cli, {"run", "--scene", "task5_fruit_drawer", "--trials", "200", "--quiet", "--session",
                  dir.filePath("s")});
    QVERIFY(p.waitForStarted());
    QTRY_VERIFY_WITH_TIMEOUT(QFileInfo::exists(dir.filePath("s/trial_3/events.jsonl")), 60000);
    ::kill(static_cast<pid_t>(p.processId()), SIGKILL);
    QVERIFY(p.waitForFinished(10000));
    int checked = 0;
    for (int trial = 1; trial <= 3; ++trial) {
        QFile f(dir.filePath(QStringLiteral("s/trial_%1/events.jsonl").arg(trial)));
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QList<QByteArray> lines = f.readAll().split('\n');
        for (int i = 0; i < lines.size(); ++i) {
            if (lines[i].isEmpty()) {
                continue;
            }
            const auto e = nlohmann::json::parse(lines[i].toStdString(), nullptr, false);
            const bool last =
                i + 1 >= lines.size() || (i + 2 == lines.size() && lines[i + 1].isEmpty());
            QVERIFY2(!e.is_discarded() || last, lines[i].constData());
            if (i == 0) {
                QCOMPARE(e.value("event", ""), std::string("session"));
            }
            ++checked;
        }
    }
    QVERIFY(checked > 50);
}

void TestCommandLine::ablationsNeverSendARefusedStepToTheArm_data() {
    QTest::addColumn<QString>("ablation");
    QTest::newRow("no-graph") << "no-graph";
    QTest::newRow("no-dual-stage") << "no-dual-stage";
}

void TestCommandLine::ablationsNeverSendARefusedStepToTheArm() {
    // Issue 11: in the ablations `OPEN fridge` with a cereal box in front of it reached the arm
    // six times. An ablation removes a module of the method, never the safety checks: the step
    // is refused before the arm, each time, and the run ends when the planner insists.
    QFETCH(QString, ablation);
    QTemporaryDir dir;
    const QString json = dir.filePath("r.json");
    const Run r = run(cli, {"run", "--scene", "scene9_dairy_fridge", "--ablation", ablation,
                            "--failure-rate", "0", "--seed", "8495", "--quiet", "--json", json});
    QCOMPARE(r.exitCode, 0);
    QFile file(json);
    QVERIFY(file.open(QIODevice::ReadOnly));
    const auto j = nlohmann::json::parse(file.readAll().toStdString());
    const auto& trial = j["results"][0];
    for (const auto& h : trial["history"]) {
        // Every OPEN of the blocked fridge is a refusal, never a primitive the arm ran.
        if (h["step"] == "OPEN fridge") {
            QCOMPARE(h["outcome"].get<std::string>(), std::string("failed"));
        }
    }
    QCOMPARE(trial["steps"].get<int>(), 0);
    QCOMPARE(trial["outcome"].get<std::string>(), std::string("planner_error"));
    QVERIFY2(trial["message"].get<std::string>().find("cereal_box is in front of fridge") !=
                 std::string::npos,
             trial["message"].get<std::string>().c_str());
}

void TestCommandLine::runReportsBadInput_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<int>("code");
    QTest::addColumn<QString>("expected");
    QTest::newRow("english goal") << QStringList{"--scene", "task2_bread_plate", "--goal",
                                                 "tidy up the kitchen"}
                                  << 3 << "formal goals only";
    QTest::newRow("ambiguous description")
        << QStringList{"--scene", "scene8_three_drawers", "--goal", "(In banana \"the drawer\")"}
        << 3 << "\"the drawer\" could be drawer_green, drawer_blue or drawer_red";
    QTest::newRow("description of nothing")
        << QStringList{"--scene", "scene8_three_drawers", "--goal",
                       "(In banana \"the purple drawer\")"}
        << 3 << "no object matches \"the purple drawer\"";
    QTest::newRow("bad formal goal")
        << QStringList{"--scene", "task2_bread_plate", "--goal", "(On bread"} << 3
        << "at character";
    QTest::newRow("nan rate") << QStringList{"--scene", "task2_bread_plate", "--failure-rate",
                                             "nan"}
                              << 2 << "--failure-rate takes a probability from 0 to 1, not 'nan'";
    QTest::newRow("seed wraps") << QStringList{"--scene",  "task2_bread_plate",
                                               "--seed",   "18446744073709551615",
                                               "--trials", "2"}
                                << 2 << "runs past the largest seed";
    QTest::newRow("flag twice") << QStringList{"--scene", "task2_bread_plate", "--trials",
                                               "2",       "--trials",          "3"}
                                << 2 << "--trials is given more than once (2, 3)";
    QTest::newRow("empty scene") << QStringList{"--scene", ""} << 2 << "--scene is empty";
    QTest::newRow("unknown noise profile")
        << QStringList{"--scene", "task2_bread_plate", "--perception-noise", "d455"} << 3
        << "d455: neither a perception noise profile (none, d435, harsh) nor a file";
    QTest::newRow("noise on a real camera")
        << QStringList{"--scene", "task2_bread_plate",  "--camera", "folder", "--camera-device",
                       "/tmp",    "--perception-noise", "d435"}
        << 2 << "--perception-noise 'd435' imitates a D435";
    QTest::newRow("huge number in scene")
        << QStringList{"--scene", EVLM_SOURCE_DIR "/tests/data/bad/huge_number.json"} << 3
        << "beyond what a double can hold";
    QTest::newRow("deep goal") << QStringList{"--scene", "task2_bread_plate", "--goal",
                                              QString("(Not ").repeated(8000) + "(On bread plate)" +
                                                  QString(")").repeated(8000)}
                               << 3 << "nests deeper than 64 levels";
    QTest::newRow("missing replay")
        << QStringList{"--scene", "task2_bread_plate", "--planner",
                       "vlm",     "--replay",          "/nonexistent/dir/"}
        << 3 << "no such file or folder";
    QTest::newRow("file url") << QStringList{"--scene",   "task2_bread_plate",  "--planner",
                                             "vlm",       "--server",           "vllm",
                                             "--vlm-url", "file:///etc/passwd?"}
                              << 2 << "--vlm-url: the VLM base URL";
    QTest::newRow("ur without host")
        << QStringList{"--scene", "task2_bread_plate", "--robot", "ur"} << 2 << "--robot-host";
    QTest::newRow("ur speed") << QStringList{"--scene",       "task2_bread_plate",
                                             "--robot",       "ur",
                                             "--robot-host",  "127.0.0.1",
                                             "--robot-speed", "3"}
                              << 2 << "speed slider";
    QTest::newRow("robot") << QStringList{"--scene", "task2_bread_plate", "--robot", "ur5"} << 2
                           << "--robot 'ur5' is not a kind this build drives; use sim";
    QTest::newRow("ablation") << QStringList{"--scene", "task2_bread_plate", "--ablation", "magic"}
                              << 2 << "--ablation 'magic' is unknown";
    QTest::newRow("replan") << QStringList{"--scene", "task2_bread_plate", "--replan", "never"} << 2
                            << "--replan 'never' is unknown";
    QTest::newRow("trials") << QStringList{"--scene", "task2_bread_plate", "--trials", "0"} << 2
                            << "--trials takes a positive whole number";
    QTest::newRow("planner") << QStringList{"--scene", "task2_bread_plate", "--planner", "gpt"} << 2
                             << "--planner 'gpt' is unknown; use offline, vlm, vila or replanvlm";
    QTest::newRow("perception") << QStringList{"--scene", "task2_bread_plate", "--perception",
                                               "sam"}
                                << 2 << "--perception 'sam' is unknown";
    QTest::newRow("graph format") << QStringList{"--scene", "task2_bread_plate", "--graph-format",
                                                 "xml"}
                                  << 2 << "--graph-format 'xml' is unknown";
    QTest::newRow("ablation of a baseline")
        << QStringList{"--scene", "task2_bread_plate", "--planner",
                       "vila",    "--ablation",        "no-graph"}
        << 2 << "not to the vila baseline";
    QTest::newRow("no scene") << QStringList{} << 2 << "--scene <file> is required";
    QTest::newRow("missing scene")
        << QStringList{"--scene", "nowhere.json"} << 3 << "nowhere.json: cannot open the file";
}

void TestCommandLine::runReportsBadInput() {
    QFETCH(QStringList, args);
    QFETCH(int, code);
    QFETCH(QString, expected);
    const Run r = run(cli, QStringList{"run"} + args);
    QCOMPARE(r.exitCode, code);
    QVERIFY2(r.err.contains(expected), qPrintable(r.err));
}

// The whole loop on paper task 2 with the VLM planner and validator, against a scripted
// OpenAI-compatible server that this test runs on 127.0.0.1.
void TestCommandLine::runWithVlmBackendsReachesTheGoal() {
    evlm::test::HttpServer server;
    scriptBreadPlate(server);
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert(QStringLiteral("EVLM_TEST_KEY"), QStringLiteral("sk-scripted"));
    QTemporaryDir sessions;
    const Run r = run(cli,
                      QStringList{"run", "--scene", "task2_bread_plate", "--failure-rate", "0",
                                  "--session", sessions.path()} +
                          scriptedVlmFlags(server),
                      env);
    QCOMPARE(r.exitCode, 0);
    QVERIFY2(r.out.contains("success 1/1"), qPrintable(r.out + r.err));
    // 9000 prompt tokens at 2.5 USD a million and 900 completion tokens at 10.
    QVERIFY2(r.out.contains("VLM: 9 calls, 9000 prompt and 900 completion tokens, USD 0.0315"),
             qPrintable(r.out));
    QVERIFY2(r.out.contains("VLM planner    5 calls, 5000 prompt and 500 completion tokens"),
             qPrintable(r.out));
    QVERIFY2(r.out.contains("VLM validator  4 calls"), qPrintable(r.out));
    const auto requests = server.requests();
    QCOMPARE(requests.size(), std::size_t(9));
    QCOMPARE(requests[0].headers.at("authorization"), std::string("Bearer sk-scripted"));
    QCOMPARE(nlohmann::json::parse(requests[0].body)["model"].get<std::string>(),
             std::string("scripted-4o"));
    QVERIFY(!r.out.contains("sk-scripted") && !r.err.contains("sk-scripted"));

    // The recorded session, replayed as the backend: the same run, with no endpoint at all.
    const Run replayed =
        run(cli, {"run", "--scene", "task2_bread_plate", "--failure-rate", "0", "--planner", "vlm",
                  "--validator", "vlm", "--replay", sessions.filePath("trial_1")});
    QCOMPARE(replayed.exitCode, 0);
    auto steps = [](const QString& out) {
        QStringList lines;
        for (const auto& line : out.split('\n')) {
            if (line.contains(" complete ") || line.contains("VLM ") || line.contains("success")) {
                lines << line;
            }
        }
        return lines;
    };
    QCOMPARE(steps(replayed.out), steps(r.out));
    QCOMPARE(server.requests().size(), std::size_t(9)); // nothing more was asked of the server

    // The benchmark reads the recorded session's scene and tokens: 5 planner calls of 1000.
    const Run bench = run(cli, {"bench-vlm", "--replay", sessions.filePath("trial_1")});
    QCOMPARE(bench.exitCode, 0);
    QVERIFY2(bench.out.contains(QRegularExpression(
                 "task2_bread_plate +json +4 +planner +5 +1.25 +\\d+ +5000 +500")),
             qPrintable(bench.out + bench.err));
}

void TestCommandLine::benchVlmComparesGraphFormats() {
    const Run r = run(cli, {"bench-vlm", "--replay", EVLM_SOURCE_DIR "/tests/data/replay"});
    QCOMPARE(r.exitCode, 0);
    QVERIFY2(!r.out.contains("did not reach the goal"), qPrintable(r.out));
    for (const char* task : {"task1_carton_towel", "task2_bread_plate", "task3_pepsi_fridge",
                             "task4_refrigerate", "task5_fruit_drawer"}) {
        // bytes per call of all modules, JSON against compact: the compact prompts are smaller.
        const QRegularExpression row(
            QStringLiteral("%1 +(json|compact) +\\d+ +all +\\d+ +[\\d.]+ +(\\d+)")
                .arg(QLatin1String(task)));
        std::map<QString, int> bytes;
        for (auto it = row.globalMatch(r.out); it.hasNext();) {
            const auto m = it.next();
            bytes[m.captured(1)] = m.captured(2).toInt();
        }
        QVERIFY2(bytes.size() == 2, qPrintable(r.out));
        QVERIFY(bytes["compact"] < bytes["json"]);
    }
    const Run none = run(cli, {"bench-vlm"});
    QCOMPARE(none.exitCode, 2);
}

void TestCommandLine::runReplaysHandWrittenExchanges() {
    for (const char* scene : {"task1_carton_towel", "task2_bread_plate", "task3_pepsi_fridge",
                              "task4_refrigerate", "task5_fruit_drawer"}) {
        const Run r =
            run(cli, {"run", "--scene", scene, "--failure-rate", "0", "--planner", "vlm",
                      "--validator", "vlm", "--replay",
                      QStringLiteral(EVLM_SOURCE_DIR "/tests/data/replay/%1.json").arg(scene)});
        QCOMPARE(r.exitCode, 0);
        QVERIFY2(r.out.contains("success 1/1"), qPrintable(r.out + r.err));
    }
    const Run missing = run(cli, {"run", "--scene", "task2_bread_plate", "--planner", "vlm",
                                  "--replay", "/nonexistent/replay.json"});
    QCOMPARE(missing.exitCode, 3);
    QVERIFY(missing.err.contains("/nonexistent/replay.json: no such file or folder"));
}

void TestCommandLine::vlmExchangesAreRecordedWithoutTheKey() {
    evlm::test::HttpServer server;
    server.push(
        {200,
         R"({"choices": [{"message": {"role": "assistant", "content": "{\"reasoning\": \"done\", \"missing_information\": false, \"explore\": null, \"complete\": null, \"impossible\": \"no bread anywhere\"}"}}], "usage": {"prompt_tokens": 10, "completion_tokens": 5}})",
         {},
         0,
         false});
    QTemporaryDir dir;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert(QStringLiteral("EVLM_TEST_KEY"), QStringLiteral("sk-never-written"));
    const Run r = run(cli,
                      {"run", "--scene", "task2_bread_plate", "--planner", "vlm", "--vlm-url",
                       QString::fromStdString(server.baseUrl()), "--api-key-env", "EVLM_TEST_KEY",
                       "--session", dir.path()},
                      env);
    QCOMPARE(r.exitCode, 0);
    QVERIFY2(r.out.contains("impossible: no bread anywhere"), qPrintable(r.out));
    QFile events(dir.filePath("trial_1/events.jsonl"));
    QVERIFY(events.open(QIODevice::ReadOnly));
    const QByteArray all = events.readAll();
    QVERIFY(all.contains("\"event\":\"vlm_call\""));
    QVERIFY(all.contains("\"template_hash\""));
    QVERIFY(all.contains("Goal: Give me only bread on a plate."));
    QVERIFY(!all.contains("sk-never-written"));
}

void TestCommandLine::consoleOpensUnderXvfbQuietly() {
    if (qEnvironmentVariableIsEmpty("DISPLAY")) {
        if (qEnvironmentVariableIntValue("EVLM_ALLOW_NO_DISPLAY") == 1) {
            QSKIP("no X display and EVLM_ALLOW_NO_DISPLAY=1");
        }
        QFAIL("no X display: run the suite under xvfb-run (scripts/test.sh does), or set "
              "EVLM_ALLOW_NO_DISPLAY=1 to skip this test on purpose");
    }
    QTemporaryDir runtime;
    QFile::setPermissions(runtime.path(), QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert(QStringLiteral("QT_QPA_PLATFORM"), QStringLiteral("xcb"));
    env.insert(QStringLiteral("XDG_RUNTIME_DIR"), runtime.path());
    const Run r = run(console, {"--exit-after", "1500"}, env);
    QCOMPARE(r.exitCode, 0);
    QVERIFY2(r.err.isEmpty(), qPrintable(r.err));
}

void TestCommandLine::urEmulatorServesUntilTerminated() {
    // The rehearsal controller as a newcomer starts it: a process on the real ports plus an
    // offset, answering the dashboard, ending cleanly on SIGTERM.
    using namespace std::chrono_literals;
    QProcess p;
    p.start(cli, {"ur-emulator", "--port-offset", "1700", "--scene", "task5_fruit_drawer"});
    QVERIFY(p.waitForReadyRead(10000));
    const QString banner = QString::fromUtf8(p.readLine());
    QVERIFY2(banner.contains("dashboard 31699"), qPrintable(banner));
    QVERIFY2(banner.contains("scene task5_fruit_drawer"), qPrintable(banner));
    evlm::ur::TcpSocket s = evlm::ur::TcpSocket::connect("127.0.0.1", 31699, 2s);
    const auto greeting = s.receiveLine(2s);
    QVERIFY(greeting);
    QCOMPARE(QString::fromStdString(*greeting),
             QStringLiteral("Connected: Universal Robots Dashboard Server"));
    s.sendAll("robotmode\n");
    QCOMPARE(QString::fromStdString(s.receiveLine(2s).value_or("")),
             QStringLiteral("Robotmode: POWER_OFF"));
    p.terminate();
    QVERIFY(p.waitForFinished(10000));
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);
    QCOMPARE(p.exitCode(), 0);
    QVERIFY(QString::fromUtf8(p.readAllStandardOutput()).contains("ur-emulator: stopped"));
}

void TestCommandLine::recordedFramesAndADetectorServerFromTheCommandLine() {
    // What render writes is a folder camera's input; detect-server answers it over HTTP.
    QTemporaryDir dir;
    Run r = run(cli, {"render", "--scene", "task5_fruit_drawer", "--out", dir.path()});
    QCOMPARE(r.exitCode, 0);
    QVERIFY(QFileInfo::exists(dir.filePath("camera.json")));
    QProcess server;
    server.start(cli, {"detect-server", "--scene", "task5_fruit_drawer", "--port", "0"});
    QVERIFY(server.waitForReadyRead(20000));
    const QString banner = QString::fromUtf8(server.readLine());
    const qsizetype at = banner.indexOf(QStringLiteral("http://"));
    QVERIFY2(at >= 0, qPrintable(banner));
    const QString url = banner.mid(at).section(QLatin1Char(','), 0, 0).trimmed();
    r = run(cli, {"run", "--scene", "task5_fruit_drawer", "--camera", "folder", "--camera-device",
                  dir.path(), "--detector", url, "--max-steps", "1", "--failure-rate", "0"});
    server.terminate();
    server.waitForFinished(10000);
    QVERIFY2(r.out.contains("GRASP cup"), qPrintable(r.out + r.err));
    QVERIFY2(r.err.contains("the camera does not watch the simulated arm's scene"),
             qPrintable(r.err));
    QVERIFY2(QString::fromUtf8(server.readAllStandardOutput()).contains("stopped after"),
             "the server did not end cleanly");
    // A detector nobody serves ends the run before anything moves, and says where it looked.
    r = run(cli,
            {"run", "--scene", "task2_bread_plate", "--detector", "http://127.0.0.1:9/detect"});
    QVERIFY2(r.out.contains("perception_error") && r.out.contains("cannot reach"),
             qPrintable(r.out + r.err));
    QVERIFY2(!r.out.contains("GRASP"), qPrintable(r.out));
    // Kinds that need more say what.
    r = run(cli, {"run", "--scene", "task2_bread_plate", "--detector", "roboflow"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--detector-url"), qPrintable(r.err));
    r = run(cli, {"run", "--scene", "task2_bread_plate", "--camera", "folder"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--camera-device"), qPrintable(r.err));
}

void TestCommandLine::camerasAndCalibrateFromTheCommandLine() {
    QTemporaryDir dir;
    Run r = run(cli, {"cameras", "--dev", dir.path()});
    QCOMPARE(r.exitCode, 0);
    QVERIFY2(r.out.contains("no video devices"), qPrintable(r.out));
    const QString file = dir.filePath("calibration.json");
    r = run(cli, {"calibrate", "--out", file, "--poses", "20"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
    QVERIFY2(r.out.contains("board found") && r.out.contains("hand-eye"), qPrintable(r.out));
    QFile f(file);
    QVERIFY(f.open(QIODevice::ReadOnly));
    const auto j = nlohmann::json::parse(f.readAll().toStdString());
    QCOMPARE(j["version"].get<int>(), 1);
    QVERIFY(j["camera_to_base"]["measured"]["how"].get<std::string>().find("eye-to-hand") !=
            std::string::npos);
    r = run(cli, {"calibrate", "--out", file, "--poses", "2"});
    QCOMPARE(r.exitCode, 2);
}

void TestCommandLine::perceptionNoiseIsRecordedAndMeasured() {
    QTemporaryDir dir;
    const Run r =
        run(cli, {"run", "--scene", "task2_bread_plate", "--trials", "1", "--perception-noise",
                  "d435", "--quiet", "--session", dir.filePath("sessions")});
    QCOMPARE(r.exitCode, 0);
    QFile events(dir.filePath("sessions/trial_1/events.jsonl"));
    QVERIFY(events.open(QIODevice::ReadOnly));
    bool recorded = false;
    for (const QByteArray& line : events.readAll().split('\n')) {
        if (line.isEmpty()) {
            continue;
        }
        const auto e = nlohmann::json::parse(line.toStdString());
        if (e.value("event", std::string()) == "scene") {
            recorded = e["perception_noise"]["name"] == "d435" &&
                       e["perception_noise"]["depth"]["quantum"] == 0.001;
        }
    }
    QVERIFY2(recorded, "the session does not name the noise profile");

    const QString json = dir.filePath("accuracy.json");
    const Run b = run(cli, {"bench-perception", "--scene", "task2_bread_plate", "--draws", "1",
                            "--profile", "none", "--profile", "d435", "--json", json});
    QCOMPARE(b.exitCode, 0);
    QVERIFY2(b.out.contains("perception noise d435"), qPrintable(b.out));
    QFile file(json);
    QVERIFY(file.open(QIODevice::ReadOnly));
    const auto j = nlohmann::json::parse(file.readAll().toStdString());
    QCOMPARE(j["profiles"].size(), std::size_t(2));
    // Exact perception finds every object in view and nothing else.
    QCOMPARE(j["profiles"][0]["all"]["nodes"]["precision"].get<double>(), 1.0);
    QCOMPARE(j["profiles"][0]["all"]["nodes"]["recall"].get<double>(), 1.0);
    QVERIFY(j["profiles"][0]["frames"].get<int>() > 1); // the first state and after each step
    const Run bad = run(cli, {"bench-perception", "--profile", "nonesuch"});
    QCOMPARE(bad.exitCode, 3);
    QVERIFY2(bad.err.contains("--profile: nonesuch: neither"), qPrintable(bad.err));
}

void TestCommandLine::theValidatorAblationIsThePapers() {
    // Without the execution validator the plan runs open-loop to its end: on task 5 the drawer
    // holding only fruits is found by the explore stage, but no new plan hears of it, so the
    // banana is never put away (the paper's Table II: 0 %). Our variant that looks again and
    // plans again when a plan has run reaches the goal.
    QTemporaryDir dir;
    const QString json = dir.filePath("r.json");
    const Run paper =
        run(cli, {"run", "--scene", "task5_fruit_drawer", "--ablation", "no-validator",
                  "--failure-rate", "0", "--trials", "2", "--quiet", "--json", json});
    QCOMPARE(paper.exitCode, 0);
    QVERIFY2(paper.out.contains("success 0/2"), qPrintable(paper.out));
    QFile file(json);
    QVERIFY(file.open(QIODevice::ReadOnly));
    const auto j = nlohmann::json::parse(file.readAll().toStdString());
    QCOMPARE(j["results"][0]["outcome"].get<std::string>(), std::string("gave_up"));
    QVERIFY(j["results"][0]["message"].get<std::string>().find("not planned again") !=
            std::string::npos);
    QCOMPARE(j["validator_calls"].get<int>(), 0);
    const Run ours =
        run(cli, {"run", "--scene", "task5_fruit_drawer", "--ablation", "no-validator-replan",
                  "--failure-rate", "0", "--trials", "2", "--quiet"});
    QCOMPARE(ours.exitCode, 0);
    QVERIFY2(ours.out.contains("success 2/2"), qPrintable(ours.out));
}

void TestCommandLine::benchTablesJobsWriteTheSameTrials() {
    // Two worker processes write the same trial records as one job does (the wall clock
    // aside), and the tables read the same; within a shard the workers split its trials.
    QTemporaryDir dir;
    const QStringList common = {"bench",       "tables",
                                "--tasks",     "task2_bread_plate,task5_fruit_drawer",
                                "--methods",   "explorevlm,vila",
                                "--ablations", "skip",
                                "--trials",    "4"};
    const QString one = dir.filePath("one"), two = dir.filePath("two");
    const Run serial = run(cli, common + QStringList{"--jobs", "1", "--out", one});
    QCOMPARE(serial.exitCode, 0);
    QVERIFY2(serial.out.contains("16 trials run") && serial.out.contains("by 1 job "),
             qPrintable(serial.out));
    const Run parallel = run(cli, common + QStringList{"--jobs", "2", "--out", two});
    QCOMPARE(parallel.exitCode, 0);
    QVERIFY2(parallel.out.contains("16 trials run") && parallel.out.contains("by 2 jobs"),
             qPrintable(parallel.out));
    const auto record = [](const QString& file) {
        QFile f(file);
        if (!f.open(QIODevice::ReadOnly)) {
            return nlohmann::json();
        }
        nlohmann::json j = nlohmann::json::parse(f.readAll().toStdString(), nullptr, false);
        j.erase("wall_s");
        return j;
    };
    int compared = 0;
    QDirIterator it(QDir(one).filePath("trials"), {"*.json"}, QDir::Files,
                    QDirIterator::Subdirectories);
    while (it.hasNext()) {
        const QString file = it.next();
        const QString same = two + file.mid(one.size());
        const nlohmann::json a = record(file), b = record(same);
        QVERIFY2(!a.is_null() && a == b, qPrintable(file + " differs from " + same));
        ++compared;
    }
    QCOMPARE(compared, 16);
    // The tables' figures, the wall clock aside.
    const auto figures = [](const QString& folder) {
        QFile f(QDir(folder).filePath("tables.json"));
        nlohmann::json j = f.open(QIODevice::ReadOnly)
                               ? nlohmann::json::parse(f.readAll().toStdString(), nullptr, false)
                               : nlohmann::json();
        for (auto& cell : j["cells"]) {
            cell.erase("wall_s_per_trial");
        }
        return j;
    };
    QVERIFY(!figures(one)["cells"].empty());
    QVERIFY(figures(one) == figures(two));
    // A shard's workers take only its trials; a rerun runs nothing.
    const QString half = dir.filePath("half");
    const Run shard =
        run(cli, common + QStringList{"--shard", "2/2", "--jobs", "2", "--out", half});
    QCOMPARE(shard.exitCode, 0);
    QVERIFY2(shard.out.contains("8 trials run"), qPrintable(shard.out));
    QVERIFY(
        QFileInfo::exists(QDir(half).filePath("trials/table1__task2_bread_plate__vila/4.json")));
    QVERIFY(
        !QFileInfo::exists(QDir(half).filePath("trials/table1__task2_bread_plate__vila/3.json")));
    const Run again =
        run(cli, common + QStringList{"--shard", "2/2", "--jobs", "2", "--out", half});
    QVERIFY2(again.out.contains("0 trials run"), qPrintable(again.out));
    // A wrong count says what it takes.
    const Run bad = run(cli, common + QStringList{"--jobs", "0", "--out", dir.filePath("bad")});
    QCOMPARE(bad.exitCode, 2);
    QVERIFY2(bad.err.contains("--jobs takes a whole number from 1 to 64"), qPrintable(bad.err));
}

void TestCommandLine::importedBddlProblemsRunToTheirGoals() {
    // Every shipped BDDL problem imports in one batch, and each scene it becomes reaches its
    // goal in the closed loop with failures injected, judged by the simulator's true state.
    QTemporaryDir dir;
    const QDir data(QStringLiteral(EVLM_SOURCE_DIR "/tests/data/bddl"));
    QStringList args = {"import-bddl", "--out", dir.filePath("scenes"), "--quiet"};
    const QStringList files = data.entryList({"*.bddl"}, QDir::Files, QDir::Name);
    QVERIFY(files.size() >= 10);
    for (const auto& f : files) {
        args << data.filePath(f);
    }
    const Run imported = run(cli, args);
    QCOMPARE(imported.exitCode, 0);
    QVERIFY2(imported.out.contains(QStringLiteral("imported %1 of %1 files").arg(files.size())),
             qPrintable(imported.out + imported.err));
    for (const auto& f : files) {
        const QString scene =
            dir.filePath("scenes/bddl_" + QFileInfo(f).completeBaseName() + ".json");
        const Run r = run(
            cli, {"run", "--scene", scene, "--trials", "1", "--failure-rate", "0.5", "--quiet"});
        QCOMPARE(r.exitCode, 0);
        QVERIFY2(r.out.contains("false successes: none"), qPrintable(f + ": " + r.out + r.err));
        // Known on issue 27: reaching into a drawer pulled out close to the arm's base (the
        // cabinet's top one, the bottom one under the dresser's body) the forearm or the upper
        // arm meets the dresser, and the milk lifted out of the short fridge meets its door;
        // the twin foresees each. These end without the goal, never claiming it falsely.
        if (f == QStringLiteral("cabinet_top_drawer_bowl.bddl") ||
            f == QStringLiteral("bowl_in_drawer_then_plate.bddl") ||
            f == QStringLiteral("fridge_milk.bddl")) {
            continue;
        }
        QVERIFY2(r.out.contains("success 1/1"), qPrintable(f + ": " + r.out + r.err));
    }

    // With --explore the goal's object starts hidden, and the planner explores to find it.
    const QString hidden = dir.filePath("hidden.json");
    const Run explore = run(cli, {"import-bddl", data.filePath("bowl_in_drawer_then_plate.bddl"),
                                  "--explore", "--out", hidden});
    QCOMPARE(explore.exitCode, 0);
    QVERIFY2(explore.out.contains("starts inside"), qPrintable(explore.out));
    const Run found = run(cli, {"run", "--scene", hidden, "--trials", "1", "--quiet"});
    // Issue 27: with collisions on, the explored variant may end without the goal; never falsely.
    QVERIFY2(found.out.contains("false successes: none"), qPrintable(found.out + found.err));

    // What the simulator cannot express is refused, each file by name and line; the batch says
    // how many imported.
    const QDir refused(data.filePath("refused"));
    QStringList bad = {"import-bddl", "--out", dir.filePath("refused")};
    for (const auto& f : refused.entryList({"*.bddl"}, QDir::Files, QDir::Name)) {
        bad << refused.filePath(f);
    }
    const Run no = run(cli, bad);
    QCOMPARE(no.exitCode, 1);
    QVERIFY2(no.out.contains(QStringLiteral("imported 0 of %1 files").arg(bad.size() - 3)),
             qPrintable(no.out));
    QVERIFY2(no.err.contains("turn_on_stove.bddl:18: the simulator cannot express the "
                             "predicate TurnOn"),
             qPrintable(no.err));
    QVERIFY2(no.err.contains("unknown_type.bddl:12: the type \"flux_capacitor\""),
             qPrintable(no.err));
    // A wrong flag and a missing file are usage and input errors.
    QCOMPARE(run(cli, {"import-bddl", data.filePath(files.front())}).exitCode, 2);
    QCOMPARE(run(cli, {"import-bddl", "/nonexistent.bddl", "--out", hidden}).exitCode, 3);
}

void TestCommandLine::benchTablesRunsTheVlmBackends() {
    // The tables take run's VLM flags: the cell's trial asks the endpoint, the settings record
    // the backends and the model (not the key), and the tables price the tokens.
    evlm::test::HttpServer server;
    scriptBreadPlate(server);
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert(QStringLiteral("EVLM_TEST_KEY"), QStringLiteral("sk-scripted"));
    QTemporaryDir dir;
    const Run r = run(cli,
                      QStringList{"bench", "tables", "--tasks", "task2_bread_plate", "--methods",
                                  "explorevlm", "--ablations", "skip", "--trials", "1",
                                  "--failure-rate", "0", "--out", dir.path()} +
                          scriptedVlmFlags(server),
                      env);
    QCOMPARE(r.exitCode, 0);
    QFile tables(dir.filePath("tables.json"));
    QVERIFY(tables.open(QIODevice::ReadOnly));
    const auto j = nlohmann::json::parse(tables.readAll().toStdString());
    QCOMPARE(j["settings"]["backends"]["planner"].get<std::string>(), std::string("vlm"));
    QCOMPARE(j["settings"]["backends"]["model"].get<std::string>(), std::string("scripted-4o"));
    QVERIFY(j.dump().find("sk-scripted") == std::string::npos);
    const auto& cell = j["cells"][0];
    QCOMPARE(cell["successes"].get<int>(), 1);
    QCOMPARE(cell["vlm_calls"].get<double>(), 9.0);
    QVERIFY2(std::abs(cell["cost_usd_per_trial"].get<double>() - 0.0315) < 1e-9,
             cell.dump().c_str());
    QFile md(dir.filePath("tables.md"));
    QVERIFY(md.open(QIODevice::ReadOnly));
    QVERIFY(md.readAll().contains("| 9000 / 900 | 0.0315 |"));
    // The baselines run on the VLM as Table I's methods, not as a backend of their own.
    QCOMPARE(
        run(cli, {"bench", "tables", "--planner", "vila", "--out", dir.filePath("x")}).exitCode, 2);
    // Without a key an OpenAI endpoint is refused before anything runs.
    QCOMPARE(run(cli, {"bench", "tables", "--planner", "vlm", "--api-key-env", "EVLM_NO_SUCH_KEY",
                       "--out", dir.filePath("y")})
                 .exitCode,
             2);
}

void TestCommandLine::benchTablesShardsMergeAndResume() {
    // Two shards of one small experiment, then merged: the tables count every trial once, and
    // a rerun of a finished shard runs nothing.
    QTemporaryDir dir;
    const QStringList common = {
        "bench",           "tables",      "--tasks",           "task2_bread_plate", "--methods",
        "explorevlm,vila", "--ablations", "none,no-validator", "--trials",          "3"};
    const QString a = dir.filePath("a"), b = dir.filePath("b"), merged = dir.filePath("all");
    const Run first = run(cli, common + QStringList{"--shard", "1/2", "--out", a});
    QCOMPARE(first.exitCode, 0);
    QVERIFY2(first.out.contains("trials of other shards are still missing"), qPrintable(first.out));
    const Run second = run(cli, common + QStringList{"--shard", "2/2", "--out", b});
    QCOMPARE(second.exitCode, 0);
    const Run again = run(cli, common + QStringList{"--shard", "2/2", "--out", b});
    QVERIFY2(again.out.contains("0 trials run"), qPrintable(again.out));
    const Run m = run(cli, {"bench", "merge", "--out", merged, a, b});
    QCOMPARE(m.exitCode, 0);
    QVERIFY2(m.out.contains("0 trials missing"), qPrintable(m.out));
    QFile md(QDir(merged).filePath("tables.md"));
    QVERIFY(md.open(QIODevice::ReadOnly));
    const QString text = QString::fromUtf8(md.readAll());
    QVERIFY2(text.contains("| task2_bread_plate | 100 % [44–100] (100 %) |"), qPrintable(text));
    QVERIFY2(text.contains("| w/o execution validator | 0 % [0–56] | 0 %"), qPrintable(text));
    QFile json(QDir(merged).filePath("tables.json"));
    QVERIFY(json.open(QIODevice::ReadOnly));
    const auto j = nlohmann::json::parse(json.readAll().toStdString());
    QCOMPARE(j["cells"].size(), std::size_t(4));
    QCOMPARE(j["cells"][0]["trials"].get<int>(), 3);
    QCOMPARE(j["missing_trials"].get<int>(), 0);
    QImage chart(QDir(merged).filePath("table1.png"));
    QVERIFY(!chart.isNull() && chart.width() >= 640);
    QVERIFY(QFileInfo::exists(QDir(merged).filePath("table2.png")));
    QVERIFY(QFileInfo::exists(QDir(merged).filePath("tables.csv")));
    // Other settings in the same folder are refused; so are a wrong shard and an unknown method.
    const Run other =
        run(cli, {"bench", "tables", "--tasks", "task2_bread_plate", "--trials", "4", "--out", a});
    QCOMPARE(other.exitCode, 2);
    QVERIFY2(other.err.contains("holds trials of other settings"), qPrintable(other.err));
    const Run shard = run(cli, {"bench", "tables", "--shard", "3/2", "--out", a});
    QCOMPARE(shard.exitCode, 2);
    QVERIFY2(shard.err.contains("--shard takes i/n"), qPrintable(shard.err));
    const Run method = run(cli, {"bench", "tables", "--methods", "saycan", "--out", a});
    QCOMPARE(method.exitCode, 2);
    QVERIFY2(method.err.contains("'saycan' is unknown"), qPrintable(method.err));
    // A record of another shape (edited by hand, cut short) counts as not run: the merge says
    // so and goes on, and a rerun of its shard runs that trial again.
    const QString cell = QDir(b).filePath("trials/table1__task2_bread_plate__explorevlm");
    const QStringList records = QDir(cell).entryList({"*.json"}, QDir::Files);
    QVERIFY(!records.isEmpty());
    {
        QFile bad(QDir(cell).filePath(records.front()));
        QVERIFY(bad.open(QIODevice::WriteOnly | QIODevice::Truncate));
        bad.write(R"({"success": "yes", "steps": [1], "verdict": 7})");
    }
    const Run remerged = run(cli, {"bench", "merge", "--out", dir.filePath("again"), a, b});
    QCOMPARE(remerged.exitCode, 0);
    QVERIFY2(remerged.err.contains("does not read"), qPrintable(remerged.err));
    QVERIFY2(remerged.out.contains("; 1 trials missing"), qPrintable(remerged.out));
    const Run rerun = run(cli, common + QStringList{"--shard", "2/2", "--out", b});
    QCOMPARE(rerun.exitCode, 0);
    QVERIFY2(rerun.out.contains("1 trials run"), qPrintable(rerun.out));
}

// Headless, the twin previews every step of a run from the perceived scene graph and the JSON
// counts how often it foretold what happened: on the paper's five tasks without injected
// failures it foretells every step and finds no collision; on a scene made for it, it names
// the unreachable grasp each time; with injected failures it says which it did not foresee.
void TestCommandLine::theTwinForetellsEveryStepInTheJson() {
    QTemporaryDir dir;
    auto twinOf = [&](const QStringList& args, nlohmann::json& all) {
        const QString json = dir.filePath("twin.json");
        const Run r = run(cli, QStringList{"run", "--json", json} + args);
        if (r.exitCode != 0) {
            return r;
        }
        QFile file(json);
        if (file.open(QIODevice::ReadOnly)) {
            all = nlohmann::json::parse(file.readAll().toStdString());
        }
        return r;
    };
    for (const char* scene : {"task1_carton_towel", "task2_bread_plate", "task3_pepsi_fridge",
                              "task4_refrigerate", "task5_fruit_drawer"}) {
        nlohmann::json j;
        const Run r = twinOf({"--scene", scene, "--trials", "2", "--failure-rate", "0"}, j);
        QCOMPARE(r.exitCode, 0);
        const auto& t = j["twin"];
        QVERIFY2(t["previewed"].get<int>() > 0, scene);
        QCOMPARE(t["matched"].get<int>(), t["previewed"].get<int>());
        QCOMPARE(t["collisions"].get<int>(), 0);
        QCOMPARE(t["unreachable"].get<int>(), 0);
        QCOMPARE(t["errors"].get<int>(), 0);
        int steps = 0;
        for (const auto& trial : j["results"]) {
            steps += trial["steps"].get<int>();
            for (const auto& h : trial["history"]) {
                QVERIFY2(h["twin"]["matched"].get<bool>(), h.dump().c_str());
            }
        }
        QCOMPARE(t["previewed"].get<int>(), steps);
    }
    nlohmann::json far;
    const Run r = twinOf({"--scene", EVLM_SOURCE_DIR "/tests/data/twin/apple_out_of_reach.json",
                          "--failure-rate", "0", "--give-up-after", "3"},
                         far);
    QCOMPARE(r.exitCode, 0);
    QVERIFY2(r.out.contains("twin: unreachable: GRASP apple"), qPrintable(r.out));
    QCOMPARE(far["twin"]["unreachable"].get<int>(), far["results"][0]["steps"].get<int>());
    QCOMPARE(far["twin"]["matched"].get<int>(), far["twin"]["previewed"].get<int>());
    QCOMPARE(far["results"][0]["history"][0]["twin"]["reachable"].get<bool>(), false);

    nlohmann::json injected;
    QCOMPARE(twinOf({"--scene", "task5_fruit_drawer", "--trials", "3"}, injected).exitCode, 0);
    int injectedFailures = 0;
    for (const auto& trial : injected["results"]) {
        for (const auto& h : trial["history"]) {
            injectedFailures += h["injected_failure"].get<bool>() ? 1 : 0;
        }
    }
    QVERIFY(injectedFailures > 0);
    // A failure drawn at random is nothing a twin foresees; everything else it does.
    QCOMPARE(injected["twin"]["missed"].get<int>(), injectedFailures);
    QCOMPARE(injected["twin"]["false_alarms"].get<int>(), 0);

    nlohmann::json off;
    QCOMPARE(twinOf({"--scene", "task2_bread_plate", "--no-twin"}, off).exitCode, 0);
    QCOMPARE(off["twin"]["previewed"].get<int>(), 0);
    QVERIFY(!off["results"][0].contains("twin"));
}

QTEST_GUILESS_MAIN(TestCommandLine)
#include "tst_commandline.moc"
