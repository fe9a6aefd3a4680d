// The paper's five tasks over the UR driver and the emulated controller, as `run --robot ur`
// assembles them (the offline modules, the digital twin, the simulated camera on the scene the
// emulator's arm acts on), a few seeds each at the paper's 50 % injected failures: so a change
// to the arm's poses, the driver or the emulator cannot break the UR path unseen. And one
// seeded trial run twice, once beside CPU hogs: the emulator runs its program threads in step
// with its clock (lockstep.h), so the session is the same event for event.

#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "engine/offline/graphvalidator.h"
#include "engine/offline/symbolicplanner.h"
#include "engine/session/sessionwriter.h"
#include "engine/taskloop.h"
#include "robot/rig.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/scenefile.h"
#include "robot/ur/emulator/emulator.h"
#include "tests/cpuhogs.h"
#include "tests/urloop.h"

#include <QTemporaryDir>
#include <QTest>

#include <nlohmann/json.hpp>

#include <fstream>
#include <mutex>
#include <thread>

using namespace evlm;
using namespace evlm::ur::emulator;

namespace {

using UrTrial = test::UrLoop;

std::string stepsOf(const RunResult& r) {
    std::string steps = r.message + ": ";
    for (const auto& h : r.history)
        steps += toText(h.step) + " (" + std::string(nameOf(h.result.outcome)) + ": " +
                 h.result.message + "); ";
    return steps;
}

/// A session's events without what the wall clock decides: when each was written and how long
/// things took.
std::vector<std::string> eventsOf(const std::string& folder) {
    std::vector<std::string> out;
    std::ifstream in(folder + "/events.jsonl");
    std::string line;
    while (std::getline(in, line)) {
        nlohmann::json j = nlohmann::json::parse(line);
        std::function<void(nlohmann::json&)> strip = [&](nlohmann::json& v) {
            if (v.is_object()) {
                for (const char* key : {"t", "seconds", "started", "finished", "latency_ms"})
                    v.erase(key);
                for (auto& [k, child] : v.items())
                    strip(child);
            } else if (v.is_array()) {
                for (auto& child : v)
                    strip(child);
            }
        };
        strip(j);
        out.push_back(j.dump());
    }
    return out;
}

} // namespace

class TestUrTasks : public QObject {
    Q_OBJECT

private slots:
    void thePapersTasksReachTheGoalOverTheDriver_data();
    void thePapersTasksReachTheGoalOverTheDriver();
    void aSeededTrialIsTheSameBesideCpuHogs();
};

void TestUrTasks::thePapersTasksReachTheGoalOverTheDriver_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<int>("seed");
    for (const char* scene : {"task1_carton_towel", "task2_bread_plate", "task3_pepsi_fridge",
                              "task4_refrigerate", "task5_fruit_drawer"})
        for (const int seed : {1, 2})
            QTest::addRow("%s seed %d", scene, seed) << QString::fromLatin1(scene) << seed;
}

void TestUrTasks::thePapersTasksReachTheGoalOverTheDriver() {
    QFETCH(QString, scene);
    QFETCH(int, seed);
    std::unique_ptr<UrTrial> made;
    try {
        made = std::make_unique<UrTrial>(robot::scenePath(scene.toStdString()), 1500, 0.5,
                                         static_cast<std::uint64_t>(seed));
    } catch (const std::exception& e) {
        QFAIL(e.what()); // a port taken: the message names it
    }
    UrTrial& trial = *made;
    const RunResult r = trial.run(25);
    const std::string steps =
        stepsOf(r) + " The emulator's last collision: " + trial.emulator->world()->lastCollision();
    if (r.outcome != RunOutcome::Success)
        qWarning("the last program the driver sent:\n%s", trial.lastProgram.c_str());
    QVERIFY2(r.outcome == RunOutcome::Success, steps.c_str());
    QVERIFY2(trial.emulator->world()->goalReached(), steps.c_str()); // the true state judges
}

void TestUrTasks::aSeededTrialIsTheSameBesideCpuHogs() {
    QTemporaryDir dir;
    auto once = [&](const QString& name, bool hogged) {
        const std::string folder = dir.filePath(name).toStdString();
        UrTrial trial(robot::scenePath("task5_fruit_drawer"), 1550, 0.5, 3); // throws naming a port
        std::optional<test::CpuHogs> hogs;
        if (hogged)
            hogs.emplace();
        session::SessionWriter writer(folder);
        const RunResult r = trial.run(25, &writer);
        return std::make_pair(r, eventsOf(folder));
    };
    const auto [quiet, quietEvents] = once(QStringLiteral("quiet"), false);
    const auto [loaded, loadedEvents] = once(QStringLiteral("loaded"), true);
    QVERIFY2(quiet.outcome == RunOutcome::Success, stepsOf(quiet).c_str());
    QVERIFY2(quiet.history.size() > 5, stepsOf(quiet).c_str());
    QVERIFY2(std::any_of(quiet.history.begin(), quiet.history.end(),
                         [](const StepRecord& h) {
                             return h.result.outcome != PrimitiveOutcome::Succeeded;
                         }),
             "seed 3 at 50 % injects a failure: the comparison covers a recovery");
    QCOMPARE(loaded.history.size(), quiet.history.size());
    QCOMPARE(loadedEvents.size(), quietEvents.size());
    for (std::size_t i = 0; i < quietEvents.size(); ++i)
        QVERIFY2(loadedEvents[i] == quietEvents[i],
                 ("event " + std::to_string(i) + " differs:\n  quiet:  " +
                  quietEvents[i].substr(0, 600) + "\n  loaded: " + loadedEvents[i].substr(0, 600))
                     .c_str());
}

QTEST_GUILESS_MAIN(TestUrTasks)
#include "tst_urtasks.moc"
