// The console's job runner on its own (Qt Core only, so it runs under ThreadSanitizer cheaply):
// one named job at a time, its completion on the GUI thread, drain and abandon.

#include "app/console/jobrunner.h"
#include "tests/latch.h"

#include <QCoreApplication>
#include <QSignalSpy>
#include <QTest>
#include <QThread>

#include <atomic>
#include <stdexcept>

using namespace evlm::console;
using evlm::test::Latch;

class TestJobRunner : public QObject {
    Q_OBJECT

private slots:
    void oneJobAtATimeAndItsCompletionOnTheGuiThread();
    void drainRunsTheCompletionAndAStaleSignalFinishesNothing();
    void abandonWaitsAndDropsTheCompletion();
};

void TestJobRunner::oneJobAtATimeAndItsCompletionOnTheGuiThread() {
    JobRunner jobs;
    QSignalSpy busy(&jobs, &JobRunner::busyChanged);
    Latch latch;
    QThread* doneOn = nullptr;
    bool done = false;
    QVERIFY(jobs.start(
        QStringLiteral("first"), [&] { latch.wait(); },
        [&] {
            done = true;
            doneOn = QThread::currentThread();
        }));
    QVERIFY(jobs.busy());
    QCOMPARE(jobs.current(), QStringLiteral("first"));
    bool secondRan = false;
    QVERIFY(!jobs.start(QStringLiteral("second"), [&] { secondRan = true; }));
    latch.release();
    QTRY_VERIFY(done);
    QCOMPARE(doneOn, QThread::currentThread());
    QVERIFY(!jobs.busy());
    QVERIFY(jobs.current().isEmpty());
    QVERIFY(!secondRan);
    QCOMPARE(busy.count(), 2);
    // A job that throws ends; its completion still runs, and the next job may start.
    bool after = false;
    QVERIFY(jobs.start(
        QStringLiteral("throws"), [] { throw std::runtime_error("the device is gone"); },
        [&] { after = true; }));
    QTRY_VERIFY(after);
    QVERIFY(jobs.start(QStringLiteral("next"), [] {}));
    jobs.drain();
}

void TestJobRunner::drainRunsTheCompletionAndAStaleSignalFinishesNothing() {
    JobRunner jobs;
    int completions = 0;
    QVERIFY(jobs.start(
        QStringLiteral("quick"), [] {}, [&] { ++completions; }));
    jobs.drain(); // its finished signal is still queued
    QCOMPARE(completions, 1);
    QVERIFY(!jobs.busy());
    Latch latch;
    QVERIFY(jobs.start(
        QStringLiteral("slow"), [&] { latch.wait(); }, [&] { ++completions; }));
    QCoreApplication::processEvents(); // the first job's signal arrives: the slow one goes on
    QCoreApplication::processEvents();
    QVERIFY(jobs.busy());
    QCOMPARE(completions, 1);
    latch.release();
    QTRY_COMPARE(completions, 2);
}

void TestJobRunner::abandonWaitsAndDropsTheCompletion() {
    JobRunner jobs;
    std::atomic<bool> ran{false};
    bool completed = false;
    QVERIFY(jobs.start(
        QStringLiteral("closing"),
        [&] {
            QThread::msleep(50);
            ran = true;
        },
        [&] { completed = true; }));
    jobs.abandon();
    QVERIFY(ran);
    QVERIFY(!jobs.busy());
    QCoreApplication::processEvents();
    QVERIFY(!completed);
}

QTEST_GUILESS_MAIN(TestJobRunner)
#include "tst_jobrunner.moc"
