#include "app/console/stallprobe.h"

#include "app/console/consolesession.h"
#include "widgets/mainwindow.h"
#include "widgets/sceneview3d.h"

#include <QAction>
#include <QCoreApplication>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QTimer>

namespace evlm::console {

namespace {

void waitFor(const std::function<bool()>& done, int ms) {
    QElapsedTimer t;
    t.start();
    while (!done() && t.elapsed() < ms) {
        QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
    }
}

} // namespace

Stall measureStall(widgets::MainWindow& window, ConsoleSession& session, bool show3d,
                   const QString& screenshot, int timeoutMs) {
    Stall out;
    window.setApprovalMode(ApprovalMode::Autonomous);
    if (show3d) {
        window.findChild<QDockWidget*>(QStringLiteral("dockScene"))->raise();
        auto view = [&] {
            return qobject_cast<widgets::SceneView3D*>(window.sceneView());
        };
        // The GL set-up happens before the measurement.
        waitFor([&] { return view() && view()->framesDrawn() > 0; }, 5000);
        QElapsedTimer settle;
        settle.start();
        waitFor([&] { return settle.elapsed() > 300; }, 400);
    }
    QElapsedTimer clock;
    qint64 last = 0;
    qint64 worst = 0;
    QTimer probe;
    probe.setInterval(5);
    QObject::connect(&probe, &QTimer::timeout, [&] {
        const qint64 now = clock.nsecsElapsed();
        if (last > 0 && now - last > worst) {
            worst = now - last;
            out.worstAtMs = now / 1e6;
        }
        last = now;
        ++out.ticks;
    });
    bool shot = screenshot.isEmpty();
    // A real event loop, not QTest::qWait (which sleeps in 10 ms slices between events).
    QEventLoop loop;
    QTimer check;
    check.setInterval(20);
    QObject::connect(&check, &QTimer::timeout, [&] {
        if (!shot && session.primitivesExecuted() >= 3) {
            probe.stop();
            out.screenshot = window.grab().save(screenshot);
            shot = true;
            last = 0;
            probe.start();
        }
        if (!window.isRunning()) {
            loop.quit();
        }
    });
    QTimer::singleShot(timeoutMs, &loop, &QEventLoop::quit);
    clock.start();
    probe.start();
    check.start();
    window.findChild<QAction*>(QStringLiteral("actionRun"))->trigger();
    QElapsedTimer run;
    run.start();
    loop.exec();
    check.stop();
    probe.stop();
    out.worstMs = worst / 1e6;
    out.seconds = run.elapsed() / 1000.0;
    out.primitives = session.primitivesExecuted();
    out.goal = session.goalReachedInTruth();
    return out;
}

} // namespace evlm::console
