// Rehearsal without a robot, from the command line as the lab runs it: the emulated UR driven
// over real sockets by `run --robot ur`, and the three commands `detect-server --help` prints.
// Apart from tst_commandline because the arm moves in real time here: ctest runs the two side by
// side rather than one after the other.

#include "tests/app/commandrun.h"

#include <QFile>
#include <QProcess>
#include <QString>
#include <QStringList>
#include <QTemporaryDir>
#include <QTest>

using evlm::test::commandTimeoutMs;
using evlm::test::run;
using evlm::test::Run;

namespace {

const QString cli = QStringLiteral(EVLM_CLI_PATH);

} // namespace

class TestRehearsal : public QObject {
    Q_OBJECT

private slots:
    void runDrivesTheEmulatedUrToTheGoal();
    void theEmulatedUrsMishapsAreRecoveredFrom();
    void theRehearsalInDetectServersHelpReachesTheGoal();
};

void TestRehearsal::runDrivesTheEmulatedUrToTheGoal() {
    // The whole loop over real sockets: the emulator moves task 2's objects, the runner's
    // simulated camera sees them through the scene port, the true state judges.
    QProcess emulator;
    // The emulator's clock ten times faster than the wall clock; the programs' watchdog in step.
    emulator.start(cli, {"ur-emulator", "--port-offset", "1800", "--scene", "task2_bread_plate",
                         "--speedup", "10"});
    QVERIFY(emulator.waitForReadyRead(10000));
    const Run r = run(cli,
                      {"run", "--robot", "ur", "--robot-host", "127.0.0.1", "--robot-port-offset",
                       "1800", "--robot-power-on", "--robot-speed", "1",
                       // two processes on a loaded machine: as the driver tests allow
                       "--robot-silence-limit", "0.5", "--robot-watchdog", "5", "--scene",
                       "task2_bread_plate", "--trials", "1"},
                      QProcessEnvironment::systemEnvironment(),
                      // A minute of arm motion at 1x (every top-down primitive comes in and leaves
                      // at the transit height), six seconds at 10x: room for a loaded machine.
                      3 * commandTimeoutMs());
    emulator.terminate();
    emulator.waitForFinished(10000);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
    QVERIFY2(r.out.contains("success 1/1"), qPrintable(r.out));
    QVERIFY2(r.out.contains("goal reached in the true state"), qPrintable(r.out));
    QVERIFY2(r.out.contains("failure rate the emulator's"), qPrintable(r.out));
    // The simulated arm's failure injection is no flag of a UR's: the emulator has its own.
    const Run injected =
        run(cli, {"run", "--robot", "ur", "--robot-host", "127.0.0.1", "--robot-port-offset",
                  "1800", "--failure-rate", "0.5", "--scene", "task2_bread_plate"});
    QCOMPARE(injected.exitCode, 2);
    QVERIFY2(injected.err.contains("ur-emulator --failure-rate"), qPrintable(injected.err));
    // Without an emulator behind the address, the rig says what it could not reach.
    const Run none = run(cli, {"run", "--robot", "ur", "--robot-host", "127.0.0.1",
                               "--robot-port-offset", "1900", "--scene", "task2_bread_plate"});
    QCOMPARE(none.exitCode, 3);
    QVERIFY2(none.err.contains("cannot connect to the UR at 127.0.0.1") &&
                 none.err.contains("dashboard"),
             qPrintable(none.err));
}

void TestRehearsal::theEmulatedUrsMishapsAreRecoveredFrom() {
    // Task 5 on an emulator that injects the harsh profile's mishaps (seed 4: the cup slips out
    // of the fingers on the way and lands where it falls, and the driver hears it from the
    // 2F-85; the blue drawer sticks 8 cm out and is pulled the rest of the way):
    // the loop finds each where it lies and takes it again.
    QProcess emulator;
    emulator.start(cli, {"ur-emulator", "--port-offset", "1400", "--scene", "task5_fruit_drawer",
                         "--failure-profile", "harsh", "--seed", "4", "--speedup", "10"});
    QVERIFY(emulator.waitForReadyRead(10000));
    // Two minutes of arm motion at 1x, twelve seconds at 10x: room for a loaded machine.
    QTemporaryDir dir;
    const QString json = dir.filePath(QStringLiteral("run.json"));
    QProcess p;
    p.start(cli, {"run",
                  "--robot",
                  "ur",
                  "--robot-host",
                  "127.0.0.1",
                  "--robot-port-offset",
                  "1400",
                  "--robot-power-on",
                  "--robot-speed",
                  "1",
                  "--robot-silence-limit",
                  "0.5",
                  "--robot-watchdog",
                  "5",
                  "--scene",
                  "task5_fruit_drawer",
                  "--trials",
                  "1",
                  "--max-steps",
                  "30",
                  "--json",
                  json});
    const bool finished = p.waitForFinished(360000);
    if (!finished) {
        p.kill();
        p.waitForFinished();
    }
    const QString out = QString::fromUtf8(p.readAllStandardOutput());
    const QString err = QString::fromUtf8(p.readAllStandardError());
    emulator.terminate();
    emulator.waitForFinished(10000);
    QVERIFY2(finished && p.exitCode() == 0, qPrintable(err + out));
    QFile f(json);
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QByteArray record = f.readAll();
    QVERIFY2(record.contains("the gripper lost the object on the way"), record.constData());
    QVERIFY2(out.contains("success 1/1"), qPrintable(out));
    QVERIFY2(out.contains("goal reached in the true state"), qPrintable(out));
    // The failure profile is the emulator's: the runner refuses it for a UR.
    const Run refused = run(cli, {"run", "--robot", "ur", "--robot-host", "127.0.0.1",
                                  "--failure-profile", "lab", "--scene", "task5_fruit_drawer"});
    QCOMPARE(refused.exitCode, 2);
    QVERIFY2(refused.err.contains("ur-emulator --failure-profile"), qPrintable(refused.err));
}

void TestRehearsal::theRehearsalInDetectServersHelpReachesTheGoal() {
    // The three commands detect-server --help prints, as a newcomer types them (S: task 5),
    // each given only a port offset so that the suite's other emulators keep their ports: the
    // emulated UR, the detection server following it, and a run over the driver whose camera
    // sees the arm where the UR's joints say, as does the server's render.
    const Run help = run(cli, {"detect-server", "--help"});
    QCOMPARE(help.exitCode, 0);
    QStringList commands;
    for (const QString& line : help.out.split(QLatin1Char('\n'))) {
        const QString t = line.trimmed();
        if (t.startsWith(QStringLiteral("explorevlm-cli "))) {
            QString c = t.mid(15);
            if (c.endsWith(QLatin1Char('&'))) {
                c.chop(1);
            }
            commands << c.replace(QStringLiteral("--scene S"),
                                  QStringLiteral("--scene task5_fruit_drawer"));
        }
    }
    QCOMPARE(commands.size(), 3);
    auto argsOf = [](const QString& c) {
        return c.split(QLatin1Char(' '), Qt::SkipEmptyParts);
    };
    QStringList emulatorArgs = argsOf(commands[0]);
    QStringList serverArgs = argsOf(commands[1]);
    QStringList runArgs = argsOf(commands[2]);
    QCOMPARE(emulatorArgs.first(), QStringLiteral("ur-emulator"));
    QCOMPARE(serverArgs.first(), QStringLiteral("detect-server"));
    QCOMPARE(runArgs.first(), QStringLiteral("run"));
    const QString offset = QStringLiteral("1450"); // every port but the gripper's below 32768
    emulatorArgs << QStringLiteral("--port-offset") << offset << QStringLiteral("--speedup")
                 << QStringLiteral("10"); // the watchdog in step below
    // The server's own port is 8600 in the help: a free one here.
    const qsizetype port = serverArgs.indexOf(QStringLiteral("--port"));
    QVERIFY(port > 0 && port + 1 < serverArgs.size());
    serverArgs[port + 1] = QStringLiteral("0");
    serverArgs << QStringLiteral("--port-offset") << offset;
    QProcess emulator;
    emulator.start(cli, emulatorArgs);
    QVERIFY(emulator.waitForReadyRead(10000));
    QProcess server;
    server.start(cli, serverArgs);
    QVERIFY2(server.waitForReadyRead(20000), qPrintable(server.readAllStandardError()));
    const QString banner = QString::fromUtf8(server.readLine());
    const qsizetype at = banner.indexOf(QStringLiteral("http://"));
    QVERIFY2(at >= 0, qPrintable(banner));
    const QString url = banner.mid(at).section(QLatin1Char(','), 0, 0).trimmed();
    const qsizetype detector = runArgs.indexOf(QStringLiteral("--detector"));
    QVERIFY(detector > 0 && detector + 1 < runArgs.size());
    runArgs[detector + 1] = url;
    runArgs << QStringLiteral("--robot-port-offset") << offset << QStringLiteral("--robot-speed")
            << QStringLiteral("1") << QStringLiteral("--robot-silence-limit")
            << QStringLiteral("0.5") << QStringLiteral("--robot-watchdog") << QStringLiteral("5");
    QProcess p;
    p.start(cli, runArgs);
    const bool finished = p.waitForFinished(240000);
    if (!finished) {
        p.kill();
        p.waitForFinished();
    }
    const QString out = QString::fromUtf8(p.readAllStandardOutput());
    const QString err = QString::fromUtf8(p.readAllStandardError());
    server.terminate();
    server.waitForFinished(10000);
    emulator.terminate();
    emulator.waitForFinished(10000);
    QVERIFY2(finished, qPrintable(out + err));
    QVERIFY2(!out.contains(QStringLiteral("HTTP 409")), qPrintable(out + err));
    QVERIFY2(out.contains(QStringLiteral("success 1/1")), qPrintable(out + err));
    QVERIFY2(out.contains(QStringLiteral("goal reached in the true state")), qPrintable(out));
    QVERIFY2(QString::fromUtf8(server.readAllStandardOutput()).contains(QStringLiteral("stopped")),
             "the server did not end cleanly");
}

QTEST_GUILESS_MAIN(TestRehearsal)
#include "tst_rehearsal.moc"
