// explorevlm-bench-console: the GUI thread's longest stall while task 5 runs in the console,
// with the 3D view hidden (the default layout) and showing, printed with the machine's load.
// A benchmark prints figures; nothing here passes or fails on them.
//
//   xvfb-run -a -s "-screen 0 1600x1000x24" build/app/explorevlm-bench-console --runs 3

#include "app/console/consolesession.h"
#include "app/console/stallprobe.h"
#include "widgets/mainwindow.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QFile>
#include <QSettings>
#include <QTemporaryDir>
#include <QThread>

#include <algorithm>
#include <cstdio>
#include <vector>

using namespace evlm;

namespace {

QString loadAverage() {
    QFile f(QStringLiteral("/proc/loadavg"));
    if (!f.open(QIODevice::ReadOnly)) {
        return QStringLiteral("unknown");
    }
    return QString::fromLatin1(f.readAll()).section(QLatin1Char(' '), 0, 2);
}

} // namespace

int main(int argc, char** argv) {
    // A settings store of its own: the benchmark neither reads nor changes the operator's.
    QTemporaryDir home;
    QCoreApplication::setOrganizationName(QStringLiteral("ExploreVLM-bench"));
    QSettings::setDefaultFormat(QSettings::IniFormat);
    QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, home.path());
    QApplication app(argc, argv);
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Runs task 5 in the console, autonomously at 20x real time, and prints the GUI "
        "thread's longest stall (the longest gap between the ticks of a 5 ms timer) with the 3D "
        "view hidden and showing, with the machine's load average."));
    parser.addHelpOption();
    const QCommandLineOption runs(QStringLiteral("runs"),
                                  QStringLiteral("Runs of each layout (default 3)."),
                                  QStringLiteral("n"), QStringLiteral("3"));
    const QCommandLineOption scale(QStringLiteral("time-scale"),
                                   QStringLiteral("The arm's speed (default 0.05: 20x real "
                                                  "time)."),
                                   QStringLiteral("s"), QStringLiteral("0.05"));
    parser.addOptions({runs, scale});
    parser.process(app);
    bool ok1 = false, ok2 = false;
    const int n = parser.value(runs).toInt(&ok1);
    const double timeScale = parser.value(scale).toDouble(&ok2);
    if (!ok1 || n < 1 || !ok2 || timeScale < 0 || timeScale > 10) {
        std::fprintf(stderr, "explorevlm-bench-console: --runs takes a positive whole number and "
                             "--time-scale a speed from 0 to 10\n");
        return 2;
    }
    std::printf("machine: %d cores, load average %s; platform %s\n", QThread::idealThreadCount(),
                qPrintable(loadAverage()), qPrintable(QGuiApplication::platformName()));
    std::printf("%-12s %4s %12s %12s %8s %8s %6s\n", "layout", "run", "stall ms", "at ms", "ticks",
                "seconds", "goal");
    for (const bool show3d : {false, true}) {
        std::vector<double> worst;
        for (int i = 0; i < n; ++i) {
            QSettings().remove(QStringLiteral("window"));
            widgets::ConsoleSettings settings;
            settings.rig.timeScale = timeScale;
            settings.rig.failureRate = 0;
            settings.sessionDir.clear();
            settings.promptDir.clear();
            widgets::MainWindow window;
            window.resize(1600, 1000);
            window.show();
            console::ConsoleSession session(window, settings);
            const console::Stall s = console::measureStall(window, session, show3d);
            worst.push_back(s.worstMs);
            std::printf("%-12s %4d %12.1f %12.0f %8d %8.1f %6s\n",
                        show3d ? "3D showing" : "default", i + 1, s.worstMs, s.worstAtMs, s.ticks,
                        s.seconds, s.goal ? "yes" : "NO");
            std::fflush(stdout);
            session.stop();
            session.waitForFinish(5000);
        }
        std::sort(worst.begin(), worst.end());
        std::printf("%-12s longest stall: median %.1f ms, max %.1f ms over %d runs (load now %s)\n",
                    show3d ? "3D showing" : "default", worst[worst.size() / 2], worst.back(), n,
                    qPrintable(loadAverage()));
    }
    return 0;
}
