// The loop on its own thread: snapshots arrive as queued signals in order, and stop ends a run
// promptly while the robot moves (what it takes is bench-sim's figure).

#include "engine/knowledgebase.h"
#include "engine/loopworker.h"
#include "engine/offline/geometricperception.h"
#include "engine/offline/graphvalidator.h"
#include "engine/offline/symbolicplanner.h"
#include "robot/rig.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "tests/queuedspy.h"

#include <QElapsedTimer>
#include <QTest>

using namespace evlm;
using namespace evlm::sim;

namespace {

struct Parts {
    explicit Parts(double timeScale)
        : scene(
              loadScene(resourceDir() + "/scenes/task2_bread_plate.json", KnowledgeBase::builtIn()))
        , robot(scene.world, robot::ur5ArmModel(), SimulatedArmOptions{timeScale, 0.0, 0.0, 1, 1.0})
        , camera(scene.world)
        , detector(camera)
        , perception(KnowledgeBase::builtIn())
        , planner(KnowledgeBase::builtIn(), {{scene.goal, scene.formalGoal}})
        , validator(KnowledgeBase::builtIn()) {}
    LoopParts parts() {
        return {&camera, &detector, &perception, &planner, &validator, &robot, nullptr, [this] {
                    return planner.believedGraph();
                }};
    }
    Scene scene;
    SimulatedArm robot;
    SimulatedCamera camera;
    SimulatedDetector detector;
    GeometricPerception perception;
    SymbolicPlanner planner;
    GraphValidator validator;
};

} // namespace

class TestLoopWorker : public QObject {
    Q_OBJECT

private slots:
    void snapshotsArriveInOrder();
    void stopEndsTheStepPromptly();
};

void TestLoopWorker::snapshotsArriveInOrder() {
    Parts p(0.0);
    LoopWorker worker(p.parts(), {});
    QStringList order;
    connect(&worker, &LoopWorker::graphUpdated, this, [&](const SceneGraph&) { order << "graph"; });
    connect(&worker, &LoopWorker::planUpdated, this, [&](const PlanSnapshot&) { order << "plan"; });
    connect(&worker, &LoopWorker::stepProposed, this,
            [&](const StepProposal&) { order << "step"; });
    connect(&worker, &LoopWorker::stepExecuted, this,
            [&](const StepRecord&) { order << "executed"; });
    connect(&worker, &LoopWorker::feedbackReceived, this,
            [&](const Feedback&) { order << "feedback"; });
    QueuedSpy frames(&worker, &LoopWorker::frameCaptured);
    QueuedSpy finished(&worker, &LoopWorker::finished);
    QVERIFY(worker.start(QString::fromStdString(p.scene.goal)));
    QVERIFY(!worker.start(QStringLiteral("again"))); // one run at a time
    QVERIFY(finished.wait(30000));
    const RunResult r = finished.at(0).at(0).value<RunResult>();
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(p.scene.goalReached());
    QCOMPARE(frames.count(), r.perceptionCalls);
    QCOMPARE(order.mid(0, 6),
             (QStringList{"graph", "plan", "step", "graph", "feedback", "executed"}));
    QCOMPARE(order.count("executed"), r.steps);
    const FrameSnapshot f = frames.at(0).at(0).value<FrameSnapshot>();
    QCOMPARE(f.frame.rgb.cols, 640);
    QVERIFY(!f.detections.empty());
}

void TestLoopWorker::stopEndsTheStepPromptly() {
    Parts p(1.0); // real time
    LoopWorker worker(p.parts(), {});
    QueuedSpy executed(&worker, &LoopWorker::stepExecuted);
    QueuedSpy finished(&worker, &LoopWorker::finished);
    QueuedSpy proposed(&worker, &LoopWorker::stepProposed);
    worker.start(QString::fromStdString(p.scene.goal));
    QVERIFY(proposed.wait(10000));
    QTest::qWait(700); // the arm is moving now
    QElapsedTimer clock;
    clock.start();
    worker.stop();
    QVERIFY(worker.wait(2000));
    const qint64 ms = clock.elapsed();
    qInfo("the loop's thread ended %lld ms after stop()", static_cast<long long>(ms));
    QVERIFY(finished.wait(1000) || finished.count() == 1);
    QCOMPARE(finished.at(0).at(0).value<RunResult>().outcome, RunOutcome::Stopped);
    // It can run again after a stop.
    QVERIFY(worker.start(QString::fromStdString(p.scene.goal)));
    worker.stop();
    QVERIFY(worker.wait(2000));
}

QTEST_GUILESS_MAIN(TestLoopWorker)
#include "tst_loopworker.moc"
