// The UR commands of the runner: ur-emulator (a UR controller on 127.0.0.1 to rehearse on)
// and bench-ur (the driver's stop latency, overhead and RTDE loss against that emulator).

#include "app/cli/commands.h"
#include "engine/knowledgebase.h"
#include "robot/armmodel.h"
#include "robot/rig.h"
#include "robot/sim/failureprofile.h"
#include "robot/sim/scenefile.h"
#include "robot/ur/emulator/emulator.h"
#include "robot/ur/urrobot.h"

#include <QCommandLineParser>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <random>
#include <thread>

namespace evlm::cli {

using namespace std::chrono_literals;

namespace {

std::atomic<bool> g_quit{false};

extern "C" void onSignal(int) {
    g_quit = true;
}

double percentile(std::vector<double> v, double p) {
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    const auto i = static_cast<std::size_t>(
        std::clamp(p * static_cast<double>(v.size() - 1), 0.0, static_cast<double>(v.size() - 1)));
    return v[i];
}

/// --programs DIR: the dashboard's program store (programstore.h); the built-in set without it.
std::optional<int> readProgramsFlag(const QCommandLineParser& parser,
                                    const QCommandLineOption& programs, const QString& name,
                                    ur::emulator::EmulatorOptions& o) {
    if (!parser.isSet(programs)) {
        return std::nullopt;
    }
    try {
        o.programs =
            ur::emulator::ProgramStore::fromDirectory(parser.value(programs).toStdString());
    } catch (const std::exception& e) {
        return usageError(name, QStringLiteral("--programs: %1").arg(QString::fromUtf8(e.what())));
    }
    return std::nullopt;
}

/// The controller itself: its version, its clock, the faults at moments of that clock and how
/// its writes are shaped.
struct ControllerFlags {
    const QCommandLineOption &cb3, &speedup, &fault, &split, &merge;
};

std::optional<int> readControllerFlags(const QCommandLineParser& parser, const ControllerFlags& f,
                                       const QString& name, ur::emulator::EmulatorOptions& o) {
    if (parser.isSet(f.cb3)) {
        o.controller.version = {3, 15, 7, 106331};
    }
    if (parser.isSet(f.speedup)) {
        bool ok = false;
        const double factor = parser.value(f.speedup).toDouble(&ok);
        if (!ok || !(factor >= 1.0 && factor <= 50.0)) {
            return usageError(name, QStringLiteral("--speedup takes a factor from 1 (real time) "
                                                   "to 50"));
        }
        o.controller.timeScale = 1.0 / factor;
    }
    for (const QString& text : parser.values(f.fault)) {
        std::string problem;
        const auto plan = ur::emulator::parseFault(text.toStdString(), problem);
        if (!plan) {
            return usageError(name,
                              QStringLiteral("--fault: %1").arg(QString::fromStdString(problem)));
        }
        o.faults.push_back(*plan);
    }
    if (parser.isSet(f.split) && parser.isSet(f.merge)) {
        return usageError(name, QStringLiteral("--split-writes and --merge-writes exclude each "
                                               "other; give one"));
    }
    o.shaping = parser.isSet(f.split)   ? ur::emulator::WriteShaping::Split
                : parser.isSet(f.merge) ? ur::emulator::WriteShaping::Merge
                                        : ur::emulator::WriteShaping::Whole;
    return std::nullopt;
}

/// The scene the emulator's arm acts on and the failures injected on it.
struct SceneFlags {
    const QCommandLineOption &scene, &failureRate, &seed, &failureProfile;
};

std::optional<int> readSceneFlags(const QCommandLineParser& parser, const SceneFlags& f,
                                  const QString& name, ur::emulator::EmulatorOptions& o) {
    bool ok = false;
    const double rate = parser.value(f.failureRate).toDouble(&ok);
    if (!ok || !(rate >= 0.0 && rate <= 1.0)) {
        return usageError(name, QStringLiteral("--failure-rate takes a probability from 0 to 1"));
    }
    const qulonglong seedValue = parser.value(f.seed).toULongLong(&ok);
    if (!ok) {
        return usageError(name, QStringLiteral("--seed takes a whole number >= 0"));
    }
    std::string profileName;
    if (const auto code = readFailureProfileFlag(parser, f.failureProfile, name, profileName)) {
        return *code;
    }
    const sim::FailureProfile failures = sim::loadFailureProfile(profileName);
    if (parser.isSet(f.failureProfile) && !parser.isSet(f.scene)) {
        return usageError(name, QStringLiteral("--failure-profile acts on the scene's objects; "
                                               "give --scene too"));
    }
    if (!parser.isSet(f.scene)) {
        return std::nullopt;
    }
    if (parser.value(f.scene).trimmed().isEmpty()) {
        return usageError(name, QStringLiteral("--scene is empty; give it a scene's name or a "
                                               "scene file"));
    }
    const std::string file = scenePath(parser.value(f.scene));
    try {
        o.world = std::make_shared<ur::emulator::WorldMover>(
            sim::loadScene(file, KnowledgeBase::builtIn()), failures.graspMiss.value_or(rate),
            seedValue, failures.mishaps);
    } catch (const std::exception& e) {
        return inputError(name, QString::fromStdString(e.what()));
    }
    return std::nullopt;
}

} // namespace

int runUrEmulator(const QStringList& arguments) {
    const QString name = QStringLiteral("ur-emulator");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Runs a UR controller on this machine: RTDE (30004), primary and secondary (30001, "
        "30002), the dashboard (29999) and the Robotiq URCap's gripper socket (63352), in front "
        "of one UR5 model, until interrupted. Programs sent to 30001 / 30002 run in its URScript "
        "interpreter. The console and the runner connect to it as to a robot."));
    const QCommandLineOption host(QStringLiteral("host"),
                                  QStringLiteral("The address to listen on (default 127.0.0.1)."),
                                  QStringLiteral("address"), QStringLiteral("127.0.0.1"));
    const QCommandLineOption offset(
        QStringLiteral("port-offset"),
        QStringLiteral("Added to every port, to run beside another controller (default 0)."),
        QStringLiteral("K"), QStringLiteral("0"));
    const QCommandLineOption fault(
        QStringLiteral("fault"),
        QStringLiteral("A fault at a moment of the controller's clock: protective-stop@T, "
                       "estop@T, disconnect@T or stall@T (T in seconds; repeatable)."),
        QStringLiteral("kind@T"));
    const QCommandLineOption cb3(QStringLiteral("cb3"),
                                 QStringLiteral("Be a CB3 controller (3.15, RTDE at 125 Hz, no "
                                                "remote-control query) instead of an e-Series."));
    const QCommandLineOption split(QStringLiteral("split-writes"),
                                   QStringLiteral("Send every packet in pieces of a few bytes."));
    const QCommandLineOption merge(QStringLiteral("merge-writes"),
                                   QStringLiteral("Send several packets in one write."));
    const QCommandLineOption seconds(QStringLiteral("for"),
                                     QStringLiteral("Stop after this many seconds (default: run "
                                                    "until interrupted)."),
                                     QStringLiteral("seconds"));
    const QCommandLineOption scene(
        QStringLiteral("scene"),
        QStringLiteral("The scene the arm acts on: a shipped scene's name or a scene file (its "
                       "objects are taken, put down and opened as the programs move the arm)."),
        QStringLiteral("name|file"));
    const QCommandLineOption failureRate(
        QStringLiteral("failure-rate"),
        QStringLiteral("Probability that a grasp or a drawer's handle slips (default 0)."),
        QStringLiteral("P"), QStringLiteral("0"));
    const QCommandLineOption seed(QStringLiteral("seed"),
                                  QStringLiteral("Seed of the injected slips (default 1)."),
                                  QStringLiteral("N"), QStringLiteral("1"));
    const QCommandLineOption failureProfile = failureProfileOption();
    const QCommandLineOption programs(
        QStringLiteral("programs"),
        QStringLiteral("The dashboard's program store: a folder of .urp files, each a URScript "
                       "program, beside the built-in empty.urp, wait_program.urp and "
                       "external_control.urp."),
        QStringLiteral("dir"));
    const QCommandLineOption speedup(
        QStringLiteral("speedup"),
        QStringLiteral("Run the controller's clock this many times faster than the wall clock, "
                       "1 to 50 (default 1); give the runner --robot-watchdog in step (0.5 s "
                       "times the factor)."),
        QStringLiteral("factor"));
    parser.addOptions({host, offset, fault, cb3, split, merge, seconds, scene, failureRate,
                       failureProfile, seed, programs, speedup});
    if (const auto code = parseCommand(parser, arguments, name, {}, {QStringLiteral("fault")})) {
        return *code;
    }
    ur::emulator::EmulatorOptions o;
    o.host = parser.value(host).toStdString();
    bool ok = false;
    o.portOffset = parser.value(offset).toInt(&ok);
    if (!ok || o.portOffset < 0 || o.portOffset > ur::kMaxPortOffset) {
        return usageError(name, QStringLiteral("--port-offset takes a whole number 0..%1 (the "
                                               "gripper's port 63352 plus it must stay a port)")
                                    .arg(ur::kMaxPortOffset));
    }
    if (const auto code =
            readControllerFlags(parser, {cb3, speedup, fault, split, merge}, name, o)) {
        return *code;
    }
    if (const auto code = readProgramsFlag(parser, programs, name, o)) {
        return *code;
    }
    if (const auto code =
            readSceneFlags(parser, {scene, failureRate, seed, failureProfile}, name, o)) {
        return *code;
    }
    double duration = 0.0;
    if (parser.isSet(seconds)) {
        duration = parser.value(seconds).toDouble(&ok);
        if (!ok || !(duration > 0.0) || duration > 1e7) {
            return usageError(name, QStringLiteral("--for takes a number of seconds above 0"));
        }
    }
    // Before the banner: whoever read it may send SIGTERM at once (a loaded machine has let a
    // test's SIGTERM arrive before the handler was there, and it killed the process).
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    ur::emulator::Emulator emulator(o);
    try {
        emulator.start();
    } catch (const std::exception& e) {
        return inputError(name, QString::fromStdString(e.what()) +
                                    QStringLiteral(" (is another controller or emulator running? "
                                                   "try --port-offset)"));
    }
    const auto p = emulator.ports();
    std::printf("ur-emulator: UR5 controller %s on %s: RTDE %d, primary %d, secondary %d, "
                "dashboard %d, gripper %d%s\n",
                o.controller.version.text().c_str(), o.host.c_str(), p.rtde, p.primary, p.secondary,
                p.dashboard, p.gripper, o.world ? ("; scene " + o.world->sceneName()).c_str() : "");
    std::fflush(stdout);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
    while (!g_quit && (duration == 0.0 || std::chrono::steady_clock::now() < until)) {
        std::this_thread::sleep_for(50ms);
    }
    emulator.stop();
    std::printf("ur-emulator: stopped\n");
    return ExitOk;
}

namespace {
int measureUr(const QString& name, int n);
}

int runBenchUr(const QStringList& arguments) {
    const QString name = QStringLiteral("bench-ur");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Measures the UR5 driver against the controller emulator in this process, over real "
        "sockets: the latency from stop() to the controller receiving stopj in each phase of a "
        "GRASP (reaching, closing the gripper, lifting), the driver's time per primitive beside "
        "the controller's motion time, and RTDE packages lost at 500 Hz."));
    const QCommandLineOption trials(QStringLiteral("trials"),
                                    QStringLiteral("Stops measured per phase (default 20)."),
                                    QStringLiteral("n"), QStringLiteral("20"));
    parser.addOptions({trials});
    if (const auto code = parseCommand(parser, arguments, name)) {
        return *code;
    }
    bool ok = false;
    const int n = parser.value(trials).toInt(&ok);
    if (!ok || n < 1 || n > 10000) {
        return usageError(name, QStringLiteral("--trials takes a whole number 1..10000"));
    }
    try {
        return measureUr(name, n);
    } catch (const std::exception& e) {
        // A port taken, a protocol error: the benchmark says what and ends.
        return inputError(name, QString::fromStdString(e.what()));
    }
}

namespace {

int measureUr(const QString& name, int n) {
    using Clock = std::chrono::steady_clock;
    const Eigen::Vector3d banana(0.45, 0.10, 0.05);
    ur::emulator::EmulatorOptions o;
    o.anyPorts = true;
    o.controller.objectBetweenFingers =
        [&](const Eigen::Isometry3d& tcp) -> std::optional<std::string> {
        if ((tcp.translation() - banana).norm() < 0.03)
            return "banana";
        return std::nullopt;
    };
    std::mutex stopMutex;
    std::optional<Clock::time_point> stopjAt;
    std::atomic<double> busySeconds{0.0};
    ur::emulator::Emulator emulator(o);
    emulator.setProgramObserver([&](const std::string& text) {
        if (text.find("stopj") != std::string::npos) {
            std::lock_guard lock(stopMutex);
            if (!stopjAt)
                stopjAt = Clock::now();
        }
    });
    emulator.controller().setTickObserver(
        [&](const ur::emulator::ControllerSnapshot& s, const ur::emulator::GripperRegisters& g) {
            if (s.programRunning || (g.gto == 1 && g.obj == 0 && g.sta == 3))
                busySeconds = busySeconds + 0.002;
        });
    emulator.start();
    ur::UrRobotOptions r;
    r.host = "127.0.0.1";
    const auto p = emulator.ports();
    r.ports = {p.rtde, p.primary, p.secondary, p.dashboard, p.gripper};
    r.speedSlider = 1.0;
    r.flangeToTcp = robot::ur5ArmModel().flangeToTcp;
    ur::UrRobot robot(r);
    const ur::ConnectReport report = robot.driver().connect();
    if (!report.ok()) {
        return inputError(name, QString::fromStdString(report.text()));
    }
    robot.driver().powerOn();
    robot.driver().brakeRelease();
    std::printf("%s", report.text().c_str());

    SceneNode node;
    node.id = "banana";
    node.position = Position3{banana.x(), banana.y(), banana.z()};
    SceneNode plate;
    plate.id = "plate";
    plate.position = Position3{0.40, -0.20, 0.02};
    const PrimitiveRequest grasp{.action = Action::grasp(ObjectRef::node("banana")),
                                 .object = node};
    const PrimitiveRequest place{
        Action::place(ObjectRef::node("banana"), PlaceRelation::On, ObjectRef::node("plate")),
        node,
        plate,
        {},
        {}};

    // The driver's time per primitive beside the controller's motion (programs running or the
    // gripper moving).
    std::vector<double> overhead, total;
    for (int i = 0; i < std::min(n, 10); ++i) {
        for (const PrimitiveRequest* req : {&grasp, &place}) {
            busySeconds = 0.0;
            const auto start = Clock::now();
            const PrimitiveResult res = robot.execute(*req);
            const double wall = std::chrono::duration<double>(Clock::now() - start).count();
            if (res.outcome != PrimitiveOutcome::Succeeded) {
                return inputError(name, QStringLiteral("a primitive failed: %1")
                                            .arg(QString::fromStdString(res.message)));
            }
            total.push_back(wall * 1000);
            overhead.push_back(std::max(0.0, wall - busySeconds.load()) * 1000);
        }
    }
    std::printf(
        "\nprimitive (GRASP, PLACE; %zu runs)  wall ms p50 %.0f  max %.0f | driver ms beside "
        "the motion p50 %.1f  p99 %.1f  max %.1f\n",
        total.size(), percentile(total, 0.5), percentile(total, 1.0), percentile(overhead, 0.5),
        percentile(overhead, 0.99), percentile(overhead, 1.0));

    // Stop latency, by phase: stop() at a random moment inside the phase's time window.
    std::mt19937_64 rng(1);
    std::printf("\nstop() to the controller receiving stopj (ms), %d stops per phase:\n", n);
    struct Phase {
        const char* name;
        double from, to; // seconds after execute() starts
    };
    const Phase phases[] = {{"reaching", 0.05, 0.5}, {"gripper", 0.9, 1.1}, {"lifting", 1.3, 1.6}};
    for (const Phase& phase : phases) {
        std::vector<double> latency, returned;
        for (int i = 0; i < n; ++i) {
            robot.clearStop();
            {
                std::lock_guard lock(stopMutex);
                stopjAt.reset();
            }
            const double at = std::uniform_real_distribution<double>(phase.from, phase.to)(rng);
            Clock::time_point stopCalled;
            std::thread stopper([&] {
                std::this_thread::sleep_for(std::chrono::duration<double>(at));
                stopCalled = Clock::now();
                robot.stop();
            });
            robot.execute(grasp);
            const auto ended = Clock::now();
            stopper.join();
            std::optional<Clock::time_point> received;
            for (int w = 0; w < 200 && !received; ++w) {
                {
                    std::lock_guard lock(stopMutex);
                    received = stopjAt;
                }
                if (!received)
                    std::this_thread::sleep_for(1ms);
            }
            if (received)
                latency.push_back(std::chrono::duration<double>(*received - stopCalled).count() *
                                  1000);
            returned.push_back(std::chrono::duration<double>(ended - stopCalled).count() * 1000);
            // Put the arm back: release and place whatever the GRASP got hold of.
            robot.clearStop();
            std::this_thread::sleep_for(50ms);
            if (robot.state().holding)
                robot.execute(place);
        }
        std::printf("  %-9s p50 %6.2f  p99 %6.2f  max %6.2f  (%zu of %d received) | execute() "
                    "returned p50 %6.1f  max %6.1f\n",
                    phase.name, percentile(latency, 0.5), percentile(latency, 0.99),
                    percentile(latency, 1.0), latency.size(), n, percentile(returned, 0.5),
                    percentile(returned, 1.0));
    }

    // RTDE: packages at 500 Hz over 5 s, gaps in the controller's timestamps counted as lost
    // (a client of its own: the driver's connection owns the inputs).
    std::mutex m;
    std::vector<double> stamps;
    robot.driver().disconnect();
    ur::RtdeClient client;
    client.connect("127.0.0.1", p.rtde);
    client.setObserver([&](const ur::RtdeState& s) {
        std::lock_guard lock(m);
        stamps.push_back(s.timestamp);
    });
    std::this_thread::sleep_for(5s);
    client.setObserver({});
    client.disconnect();
    {
        std::lock_guard lock(m);
        const double period = 1.0 / report.rtde.frequency;
        long missed = 0;
        double longest = 0.0;
        for (std::size_t i = 1; i < stamps.size(); ++i) {
            const double gap = stamps[i] - stamps[i - 1];
            longest = std::max(longest, gap);
            missed += std::max(0L, std::lround(gap / period) - 1);
        }
        const double expected = 5.0 * report.rtde.frequency;
        std::printf("\nRTDE at %.0f Hz for 5 s: %zu packages received (%.0f expected); %ld control "
                    "cycles skipped between them (%.2f %%), longest gap %.1f ms\n",
                    report.rtde.frequency, stamps.size(), expected, missed,
                    100.0 * static_cast<double>(missed) / std::max(1.0, expected), longest * 1000);
    }
    emulator.stop();
    return ExitOk;
}

} // namespace

} // namespace evlm::cli
