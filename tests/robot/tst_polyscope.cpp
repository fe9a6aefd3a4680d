// The emulator's dashboard as a standard UR client walks through it: the program store's load,
// play, pause and stop answered as PolyScope answers them (the dashboard server manual; the
// replies a client library matches), programState naming the loaded program, a program played
// from the store running in the URScript interpreter, and the commands around them.

#include "robot/ur/dashboard.h"
#include "robot/ur/emulator/emulator.h"
#include "robot/ur/emulator/programstore.h"
#include "tests/waitfor.h"

#include <QTemporaryDir>
#include <QTest>

#include <fstream>

using namespace evlm::ur;
using namespace evlm::ur::emulator;
using namespace std::chrono_literals;

namespace {

EmulatorOptions fastEmulator() {
    EmulatorOptions o;
    o.anyPorts = true;
    o.controller.timeScale = 0.05; // twenty times faster than the wall clock
    return o;
}

} // namespace

class TestPolyscope : public QObject {
    Q_OBJECT

private slots:
    void theDashboardWalkThroughAnswersAsPolyscope();
    void aStoredProgramRunsAndAPauseHoldsTheArm();
    void aProgramThatDoesNotParseFailsToLoad();
    void theCommandsAroundThePrograms();
    void aFolderOfProgramsIsReadOrNamed();
};

void TestPolyscope::theDashboardWalkThroughAnswersAsPolyscope() {
    Emulator e(fastEmulator());
    e.start();
    dashboard::Client d;
    d.connect("127.0.0.1", e.ports().dashboard);
    QCOMPARE(d.command("get loaded program"), std::string("No program loaded"));
    // Loaded but not yet powered: nothing plays.
    QCOMPARE(d.command("load wait_program.urp"), std::string("Loading program: wait_program.urp"));
    QCOMPARE(d.command("play"), std::string("Failed to execute: play"));
    d.powerOn(5s);
    d.brakeRelease(5s);
    // The client waits for "STOPPED <the file it loaded>" before it calls the load done.
    QCOMPARE(d.command("programState"), std::string("STOPPED wait_program.urp"));
    QCOMPARE(d.command("get loaded program"),
             std::string("Loaded program: /programs/wait_program.urp"));
    QCOMPARE(d.command("isProgramSaved"), std::string("true wait_program.urp"));
    QCOMPARE(d.command("play"), std::string("Starting program"));
    QVERIFY(waitFor([&] { return d.command("programState") == "PLAYING wait_program.urp"; }));
    QCOMPARE(d.command("running"), std::string("Program running: true"));
    QCOMPARE(d.command("pause"), std::string("Pausing program"));
    QCOMPARE(d.command("programState"), std::string("PAUSED wait_program.urp"));
    QCOMPARE(e.controller().snapshot().runtimeState, RuntimeState::Paused);
    QCOMPARE(d.command("play"), std::string("Starting program"));
    QCOMPARE(d.command("programState"), std::string("PLAYING wait_program.urp"));
    QCOMPARE(d.command("stop"), std::string("Stopped"));
    QVERIFY(waitFor([&] { return d.command("programState") == "STOPPED wait_program.urp"; }));
    QCOMPARE(d.command("stop"), std::string("Failed to execute: stop"));
    QCOMPARE(d.command("pause"), std::string("Failed to execute: pause"));
    // A file the store does not hold is never "Loading program", and the loaded one stays.
    QCOMPARE(d.command("load /programs/missing.urp"),
             std::string("File not found: /programs/missing.urp"));
    QCOMPARE(d.command("programState"), std::string("STOPPED wait_program.urp"));
    // A path under /programs names the same file.
    QCOMPARE(d.command("load /programs/empty.urp"),
             std::string("Loading program: /programs/empty.urp"));
    QCOMPARE(d.command("programState"), std::string("STOPPED empty.urp"));
}

void TestPolyscope::aStoredProgramRunsAndAPauseHoldsTheArm() {
    QTemporaryDir dir;
    std::ofstream(dir.filePath("reach.urp").toStdString())
        << "def reach():\n"
           "  movej([0.5, -1.9, 1.9, -1.571, -1.571, 0.0], a=0.5, v=0.2)\n"
           "  write_output_integer_register(0, 7)\n"
           "end\n";
    EmulatorOptions o = fastEmulator();
    o.programs = ProgramStore::fromDirectory(dir.path().toStdString());
    o.controller.home = {0.0, -1.9, 1.9, -1.571, -1.571, 0.0};
    Emulator e(o);
    e.start();
    dashboard::Client d;
    d.connect("127.0.0.1", e.ports().dashboard);
    d.powerOn(5s);
    d.brakeRelease(5s);
    QCOMPARE(d.command("load reach.urp"), std::string("Loading program: reach.urp"));
    QCOMPARE(d.command("play"), std::string("Starting program"));
    QVERIFY(waitFor([&] { return e.controller().snapshot().q[0] > 0.1; }));
    QCOMPARE(d.command("pause"), std::string("Pausing program"));
    const double held = e.controller().snapshot().q[0];
    const double at = e.controller().snapshot().timestamp;
    // A second of controller time paused: the arm stays where it was.
    QVERIFY(waitFor([&] { return e.controller().snapshot().timestamp > at + 1.0; }));
    QCOMPARE(e.controller().snapshot().q[0], held);
    QCOMPARE(d.command("play"), std::string("Starting program"));
    QVERIFY(waitFor([&] { return !e.controller().snapshot().programRunning; }));
    const ControllerSnapshot s = e.controller().snapshot();
    QVERIFY(std::abs(s.q[0] - 0.5) < 1e-3);
    QCOMPARE(s.outputInt[0], 7); // the register the program wrote last
    QCOMPARE(d.command("programState"), std::string("STOPPED reach.urp"));
}

void TestPolyscope::aProgramThatDoesNotParseFailsToLoad() {
    QTemporaryDir dir;
    std::ofstream(dir.filePath("broken.urp").toStdString()) << "def broken():\n  movej(\nend\n";
    EmulatorOptions o = fastEmulator();
    o.programs = ProgramStore::fromDirectory(dir.path().toStdString());
    Emulator e(o);
    e.start();
    dashboard::Client d;
    d.connect("127.0.0.1", e.ports().dashboard);
    QCOMPARE(d.command("load broken.urp"), std::string("Error while loading program: broken.urp"));
    QCOMPARE(d.command("get loaded program"), std::string("No program loaded"));
    // The built-in set is there beside the folder's.
    QCOMPARE(d.command("load wait_program.urp"), std::string("Loading program: wait_program.urp"));
}

void TestPolyscope::theCommandsAroundThePrograms() {
    Emulator e(fastEmulator());
    e.start();
    dashboard::Client d;
    d.connect("127.0.0.1", e.ports().dashboard);
    QCOMPARE(d.command("popup Check the gripper"), std::string("showing popup"));
    QCOMPARE(d.command("close popup"), std::string("closing popup"));
    QCOMPARE(d.command("close safety popup"), std::string("closing safety popup"));
    QCOMPARE(d.command("get robot model"), std::string("UR5"));
    QVERIFY(d.command("get serial number").starts_with("20"));
    QCOMPARE(d.command("is in remote control"), std::string("true"));
    QCOMPARE(d.command("load installation default.installation"),
             std::string("Loading installation: default.installation"));
    QCOMPARE(d.command("load installation lab.installation"),
             std::string("File not found: lab.installation"));
    QVERIFY(d.command("generate flight report controller").starts_with("Error"));
    d.powerOn(5s);
    QCOMPARE(d.command("restart safety"), std::string("Restarting safety"));
    QCOMPARE(d.robotMode(), RobotMode::PowerOff);
}

void TestPolyscope::aFolderOfProgramsIsReadOrNamed() {
    try {
        (void)ProgramStore::fromDirectory("/nonexistent/programs");
        QFAIL("a folder that is not there was read");
    } catch (const std::runtime_error& e) {
        QVERIFY2(std::string(e.what()).find("/nonexistent/programs: no such folder") == 0,
                 e.what());
    }
    QTemporaryDir dir;
    std::ofstream(dir.filePath("wait_program.urp").toStdString()) << "def mine():\n  sync()\nend\n";
    std::ofstream(dir.filePath("notes.txt").toStdString()) << "not a program";
    const ProgramStore store = ProgramStore::fromDirectory(dir.path().toStdString());
    QVERIFY(store.find("/programs/wait_program.urp"));
    QCOMPARE(store.find("wait_program.urp")->script, std::string("def mine():\n  sync()\nend\n"));
    QVERIFY(!store.find("notes.txt"));
    QCOMPARE(store.names().size(), 3u);
}

QTEST_GUILESS_MAIN(TestPolyscope)
#include "tst_polyscope.moc"
