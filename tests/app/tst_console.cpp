// The console as the operator uses it: the main window and the console session on a simulated
// paper scene, driven through the window's own actions. Step approval (approve, edit, skip,
// insert, stop; nothing moves without approval), graph corrections reaching the planner, the
// GUI thread serving events while a task runs, a screenshot.

#include "app/console/consolesession.h"
#include "app/console/stallprobe.h"
#include "engine/knowledgebase.h"
#include "engine/session/sessionreader.h"
#include "robot/camera/calibration.h"
#include "robot/detect/scenedetector.h"
#include "robot/rig.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedcamera.h"
#include "robot/ur/emulator/emulator.h"
#include "robot/ur/urrobot.h"
#include "tests/httpserver.h"
#include "tests/testsupport.h"
#include "widgets/approvalpanel.h"
#include "widgets/calibrationwizard.h"
#include "widgets/cameraview.h"
#include "widgets/consolemodel.h"
#include "widgets/controllerpanel.h"
#include "widgets/feedbackview.h"
#include "widgets/graphview.h"
#include "widgets/mainwindow.h"
#include "widgets/planview.h"
#include "widgets/robotstatusview.h"
#include "widgets/sceneview3d.h"
#include "widgets/sessionplayer.h"
#include "widgets/verdictquestion.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QFileDialog>
#include <QLabel>
#include <QListWidget>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSet>
#include <QSettings>
#include <QSlider>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>

#include <cstdio>
#include <thread>

using namespace evlm;
using evlm::widgets::MainWindow;

namespace {

struct Console {
    Console(widgets::ConsoleSettings s, int)
        : settings(std::move(s)) {
        window.show();
        session = std::make_unique<console::ConsoleSession>(window, settings);
    }
    // Settings come first: the window restores its layout from them as it is made.
    int resetLayout = (QSettings().remove(QStringLiteral("window")), 0);
    explicit Console(double timeScale = 0.0, QString sessions = {}) {
        settings.rig.timeScale = timeScale;
        settings.sessionDir = sessions;
        settings.promptDir = QString();
        window.show();
        session = std::make_unique<console::ConsoleSession>(window, settings);
    }
    ~Console() {
        session->stop();
        session->waitForFinish(5000);
    }
    QAction* action(const char* name) { return window.findChild<QAction*>(QLatin1String(name)); }
    /// Waits for the proposal numbered `after` + 1 (counting every proposal shown since the
    /// window opened) to wait at the gate; that number, or 0 when the run ended first.
    int awaitProposal(int after = 0, int ms = 20000) {
        QElapsedTimer t;
        t.start();
        while (t.elapsed() < ms) {
            const auto p = window.approvalPanel()->proposal();
            if (p && window.approvalRequests() > after) {
                return window.approvalRequests();
            }
            if (!session->isRunning() && !window.isRunning()) {
                return 0;
            }
            QTest::qWait(10);
        }
        return 0;
    }
    widgets::ConsoleSettings settings;
    MainWindow window;
    std::unique_ptr<console::ConsoleSession> session;
};

} // namespace

class TestConsole : public QObject {
    Q_OBJECT

private slots:
    void initTestCase();
    void opensOnAPaperSceneReadyToRun();
    void nothingMovesWithoutApproval();
    void editSkipInsertAndStop();
    void task5InApprovalModeReachesTheGoal();
    void graphCorrectionsReachThePlannerWithUndo();
    void guiKeepsServingWhileATaskRuns();
    void recordedSessionStepsThroughThePanels();
    void sceneView3DShowsTheWorldAndTheMovingArm();
    void theTwinPreviewsTheWaitingStep();
    void vlmCallInFlightShowsAndCancels();
    void urEmulatorThroughTheRobotPanelInApprovalMode();
    void aDetectorServerThroughTheCameraPanel();
    void theCalibrationWizardMeasuresTheSimulatedCamera();
    void perceptionNoiseReachesOnlyTheSimulatedCamera();
    void theOperatorIsAskedWhatTheValidatorCannotTell();

private:
    QTemporaryDir m_home;
};

void TestConsole::initTestCase() {
    QCoreApplication::setOrganizationName(QStringLiteral("ExploreVLM-test"));
    QSettings::setDefaultFormat(QSettings::IniFormat);
    QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, m_home.path());
}

void TestConsole::opensOnAPaperSceneReadyToRun() {
    Console c;
    QVERIFY(QTest::qWaitForWindowExposed(&c.window));
    QCOMPARE(c.window.goalText(), QStringLiteral("Put the fruits into the drawer containing only "
                                                 "fruits."));
    QVERIFY2(c.window.cameraView()->hasFrame(), qPrintable(c.window.bannerText()));
    QVERIFY(c.window.cameraView()->detectionCount() >= 6); // the drawers' contents are hidden
    QVERIFY(c.window.graphView()->graph().contains("drawer_blue"));
    QVERIFY(c.window.cameraView()->labels().contains(QStringLiteral("drawer_blue (drawer)")) ||
            c.window.cameraView()->labels().contains(QStringLiteral("drawer_blue")));
    QCOMPARE(c.window.approvalMode(), ApprovalMode::EveryStep);
    QVERIFY(c.action("actionRun")->isEnabled());
    QVERIFY(!c.action("actionStop")->isEnabled());
    QVERIFY(!c.action("actionApprove")->isEnabled());
}

void TestConsole::nothingMovesWithoutApproval() {
    Console c;
    c.action("actionRun")->trigger();
    QVERIFY(c.action("actionStop")->isEnabled());
    QCOMPARE(c.awaitProposal(), 1);
    QTest::qWait(400);
    QCOMPARE(c.session->primitivesExecuted(), 0);
    QVERIFY(c.window.runStateText().contains(QStringLiteral("approval")));
    // Step and Pause are no approval.
    c.action("actionPause")->trigger();
    c.action("actionStep")->trigger();
    c.action("actionPause")->trigger();
    QTest::qWait(200);
    QCOMPARE(c.session->primitivesExecuted(), 0);
    // Switching to autonomous applies from the next step: the shown one still waits.
    c.window.setApprovalMode(ApprovalMode::Autonomous);
    QTest::qWait(200);
    QCOMPARE(c.session->primitivesExecuted(), 0);
    c.window.setApprovalMode(ApprovalMode::EveryStep);
    c.action("actionApprove")->trigger();
    QCOMPARE(c.awaitProposal(1), 2);
    QCOMPARE(c.session->primitivesExecuted(), 1);
    QCOMPARE(c.window.feedbackView()->rowCount(), 1);
    c.action("actionStop")->trigger();
    QVERIFY(c.session->waitForFinish(5000));
    QTRY_VERIFY(!c.window.isRunning());
    QCOMPARE(c.session->primitivesExecuted(), 1);
    QVERIFY(c.window.runStateText().contains(QStringLiteral("stopped")));
}

void TestConsole::editSkipInsertAndStop() {
    Console c;
    c.action("actionRun")->trigger();
    QCOMPARE(c.awaitProposal(), 1);
    const StepProposal first = *c.window.approvalPanel()->proposal();
    QCOMPARE(toText(first.step), std::string("GRASP cup")); // the cup blocks the blue drawer
    // Skip: nothing runs, and the planner hears it.
    c.action("actionSkip")->trigger();
    QCOMPARE(c.awaitProposal(1), 2);
    QCOMPARE(c.session->primitivesExecuted(), 0);
    QCOMPARE(c.window.feedbackView()->rowCount(), 1);
    // Insert a step of the operator's own before the proposed one.
    c.window.approvalPanel()->decideInsert(parseAction("OPEN drawer_red"), QStringLiteral("look"));
    QCOMPARE(c.awaitProposal(2), 3);
    QCOMPARE(c.session->primitivesExecuted(), 1);
    // Edit the proposal into another step: that one runs instead.
    c.window.approvalPanel()->decideEdit(parseAction("CLOSE drawer_red"), QString());
    QCOMPARE(c.awaitProposal(3), 4);
    QCOMPARE(c.session->primitivesExecuted(), 2);
    const QString rows = c.window.feedbackView()->copyRows();
    QVERIFY2(rows.contains(QStringLiteral("OPEN drawer_red\tinsert")), qPrintable(rows));
    QVERIFY2(rows.contains(QStringLiteral("CLOSE drawer_red\tedit")), qPrintable(rows));
    QVERIFY2(rows.contains(QStringLiteral("GRASP cup\tskip")), qPrintable(rows));
    // The step editor offers only valid steps.
    widgets::StepEditor editor(c.window.graphView()->graph(), parseAction("GRASP cup"),
                               QStringLiteral("edit"));
    QVERIFY(editor.problem().isEmpty());
    editor.primitiveBox()->setCurrentIndex(1); // PLACE
    editor.targetBox()->setCurrentIndex(editor.targetBox()->findData(QStringLiteral("cup")));
    QVERIFY(!editor.problem().isEmpty()); // cup into itself
    // Stop at the gate ends the run; nothing more moves.
    const int before = c.session->primitivesExecuted();
    c.window.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&c.window));
    QTest::keyClick(&c.window, Qt::Key_Escape);
    QVERIFY(c.session->waitForFinish(5000));
    QTRY_VERIFY(!c.window.isRunning());
    QCOMPARE(c.session->primitivesExecuted(), before);
}

void TestConsole::task5InApprovalModeReachesTheGoal() {
    Console c;
    c.action("actionRun")->trigger();
    int index = 0;
    while ((index = c.awaitProposal(index)) > 0) {
        QCOMPARE(c.session->primitivesExecuted(), index - 1); // none skipped here
        c.action("actionApprove")->trigger();
    }
    QVERIFY(c.session->waitForFinish(10000));
    QTRY_VERIFY(!c.window.isRunning());
    QVERIFY2(c.session->goalReachedInTruth(), qPrintable(c.window.bannerText()));
    QCOMPARE(c.session->primitivesExecuted(), 8);
    QVERIFY(c.window.runStateText().contains(QStringLiteral("success")));
    QVERIFY(c.window.bannerText().contains(QStringLiteral("Done in 8 steps")));
}

void TestConsole::graphCorrectionsReachThePlannerWithUndo() {
    QTemporaryDir sessions;
    Console c(0.0, sessions.path());
    c.action("actionRun")->trigger();
    QCOMPARE(c.awaitProposal(), 1);
    SceneNode banana = *c.window.graphView()->graph().node("banana");
    banana.attributes["ripe"] = "yes";
    c.window.correct({GraphCorrection::Kind::SetNode, banana, {}});
    SceneNode spoon{.id = "spoon", .category = "spoon", .color = "silver"};
    c.window.correct({GraphCorrection::Kind::AddNode, spoon, {}});
    QVERIFY(c.window.graphView()->graph().contains("spoon"));
    c.action("actionUndo")->trigger(); // the spoon goes again
    QVERIFY(!c.window.graphView()->graph().contains("spoon"));
    QCOMPARE(c.window.corrections().size(), std::size_t(1));
    c.action("actionRedo")->trigger();
    c.action("actionUndo")->trigger();
    c.action("actionApprove")->trigger();
    QCOMPARE(c.awaitProposal(1), 2);
    c.action("actionStop")->trigger();
    QVERIFY(c.session->waitForFinish(5000));
    QTRY_VERIFY(!c.window.isRunning());
    // The session: the corrections as they stood, and the planner's graph after them.
    const auto recorded = session::SessionReader::read(c.session->lastSessionFolder());
    int corrections = 0;
    std::size_t lastCorrections = 0;
    bool ripeSeen = false;
    bool correctedBeforeSecondPlan = false;
    int plans = 0;
    for (const auto& e : recorded.events) {
        if (const auto* c = e.as<session::CorrectionsEvent>()) {
            ++corrections;
            lastCorrections = c->corrections.size();
        }
        if (const auto* g = e.as<session::GraphEvent>()) {
            const SceneNode* banana = g->graph.node("banana");
            if (banana && banana->attributes.count("ripe") &&
                banana->attributes.at("ripe") == "yes") {
                ripeSeen = true;
            }
        }
        if (e.as<session::PlanEvent>()) {
            ++plans;
            if (plans == 2) {
                correctedBeforeSecondPlan = ripeSeen;
            }
        }
    }
    QVERIFY(corrections >= 2); // none at the start, then the banana's
    QCOMPARE(lastCorrections, std::size_t(1));
    QVERIFY(ripeSeen);
    QVERIFY(correctedBeforeSecondPlan);
}

// While a task runs the GUI thread keeps serving its events: the probe's timer ticks all
// through the run, the window ends the run as the true state says, and a screenshot is taken
// mid-run. The figure itself (the longest stall) is the console benchmark's to print
// (explorevlm-bench-console): a wall-clock bound here would fail on a busy machine.
void TestConsole::guiKeepsServingWhileATaskRuns() {
    const QString png = QStringLiteral(EVLM_BINARY_DIR "/console_during_run.png");
    Console c(0.05); // the arm moves, so its motion reaches the window
    const console::Stall s = console::measureStall(c.window, *c.session, false, png);
    std::printf("GUI thread: longest gap between 5 ms ticks %.1f ms (%d ticks in %.1f s, %d "
                "primitives); screenshot %s\n",
                s.worstMs, s.ticks, s.seconds, s.primitives, qPrintable(png));
    QVERIFY(s.goal);
    QVERIFY(s.screenshot);
    QVERIFY(s.primitives >= 8);
    QVERIFY2(s.ticks > 10, qPrintable(QString::number(s.ticks)));
    QVERIFY(!c.window.isRunning());
}

void TestConsole::recordedSessionStepsThroughThePanels() {
    QTemporaryDir sessions;
    Console c(0.0, sessions.path());
    c.window.setApprovalMode(ApprovalMode::Autonomous);
    c.action("actionRun")->trigger();
    QVERIFY(c.session->waitForFinish(20000));
    QTRY_VERIFY(!c.window.isRunning());
    QVERIFY(c.session->goalReachedInTruth());
    QCOMPARE(c.window.feedbackView()->rowCount(), 8);
    // What the panels show at the end of the live run...
    const QString liveRows = c.window.feedbackView()->copyRows();
    const SceneGraph liveGraph = c.window.graphView()->graph();
    const QStringList liveLabels = c.window.cameraView()->labels();

    QVERIFY(c.window.openSession(QString::fromStdString(c.session->lastSessionFolder())));
    widgets::SessionPlayer* player = c.window.sessionPlayer();
    QCOMPARE(player->positions(), 8 + 2); // the first plan, each step, the end
    QCOMPARE(c.window.feedbackView()->rowCount(), 0);
    QVERIFY(c.window.planView()->currentStepText() == QStringLiteral("GRASP cup"));
    player->show(3);
    QCOMPARE(c.window.feedbackView()->rowCount(), 3);
    QVERIFY(c.window.cameraView()->hasFrame());
    player->show(6); // after step 6, PLACE banana in drawer_blue
    QVERIFY(c.window.graphView()->graph().hasRelation("banana", Relation::Inside, "drawer_blue"));
    player->show(player->positions() - 1);
    QCOMPARE(c.window.feedbackView()->rowCount(), 8);
    QCOMPARE(c.window.graphView()->graph().node("drawer_blue")->state,
             std::optional(PartState::Closed)); // closed again, the banana out of sight
    QVERIFY(player->summary().contains(QStringLiteral("success")));
    // ...is what the recorded session shows at its end: both feed the same model.
    QCOMPARE(c.window.feedbackView()->copyRows(), liveRows);
    QCOMPARE(c.window.graphView()->graph(), liveGraph);
    QCOMPARE(c.window.cameraView()->labels(), liveLabels);
    QVERIFY(c.window.model()->showsRecording());
    QVERIFY(!c.window.openSession(sessions.path())); // the parent folder is no session
    QVERIFY(c.window.bannerText().contains(QStringLiteral("no events.jsonl")));
    // As the operator does it: File › Open a recorded session…, a folder, Choose.
    player->show(player->positions() - 1);
    QVERIFY(player->position() > 0);
    c.action("actionOpenSession")->trigger();
    QFileDialog* dialog = nullptr;
    QTRY_VERIFY((dialog = c.window.findChild<QFileDialog*>(QStringLiteral("openSessionDialog"))));
    QVERIFY(dialog->isVisible());
    QVERIFY(c.action("actionStop")->isEnabled() || !c.window.isRunning()); // not modal
    dialog->setDirectory(QString::fromStdString(c.session->lastSessionFolder()));
    dialog->selectFile(QString::fromStdString(c.session->lastSessionFolder()));
    static_cast<QDialog*>(dialog)->accept(); // the Choose button
    QTRY_VERIFY(c.window.bannerText().contains(QStringLiteral("Showing a recorded session")));
    QCOMPARE(player->position(), 0);
    QVERIFY(player->summary().contains(QStringLiteral("success")));
    QVERIFY(c.window.findChild<QDockWidget*>(QStringLiteral("dockSession"))->isVisible());
}

void TestConsole::sceneView3DShowsTheWorldAndTheMovingArm() {
    Console c(0.05);
    // The default layout shows the 3D dock beside the scene graph: its OpenGL view is made
    // as the dock first paints.
    QTRY_VERIFY(c.window.sceneView() != nullptr);
    auto* view = qobject_cast<widgets::SceneView3D*>(c.window.sceneView());
    QVERIFY(view);
    QTRY_VERIFY(view->isVisible() && view->framesDrawn() > 0);
    // Its first frames may come before the world reaches its render thread: the world shows
    // within a few frames.
    auto coloursOf = [](const QImage& image) {
        QSet<QRgb> colours;
        for (int y = 0; y < image.height(); y += 4) {
            for (int x = 0; x < image.width(); x += 4) {
                colours.insert(image.pixel(x, y));
            }
        }
        return colours.size();
    };
    QImage before;
    QTRY_VERIFY2_WITH_TIMEOUT(coloursOf(before = view->grabFramebuffer()) > 20,
                              "the 3D view drew nothing but background", 10000);
    before.save(QStringLiteral(EVLM_BINARY_DIR "/scene3d_before_run.png"));
    c.window.setApprovalMode(ApprovalMode::Autonomous);
    c.action("actionRun")->trigger();
    QTRY_VERIFY_WITH_TIMEOUT(c.session->primitivesExecuted() >= 2, 20000);
    const int frames = view->framesDrawn();
    QTRY_VERIFY(view->framesDrawn() > frames);
    const QImage during = view->grabFramebuffer();
    QVERIFY(during != before); // the arm moved and the cup left its place
    QVERIFY(during.save(QStringLiteral(EVLM_BINARY_DIR "/scene3d_during_run.png")));
    c.action("actionStop")->trigger();
    QVERIFY(c.session->waitForFinish(5000));

    // Orbit: a drag turns the view (rendered on its own thread, shown when done); Space goes
    // back home.
    QTest::qWait(300);
    const QImage still = view->grabFramebuffer();
    auto send = [&](QEvent::Type type, QPoint at, Qt::MouseButtons buttons) {
        QMouseEvent e(type, at, view->mapToGlobal(at), Qt::LeftButton, buttons, Qt::NoModifier);
        QApplication::sendEvent(view, &e);
    };
    send(QEvent::MouseButtonPress, {100, 60}, Qt::LeftButton);
    for (int x = 110; x <= 200; x += 10) {
        send(QEvent::MouseMove, {x, 60}, Qt::LeftButton);
    }
    send(QEvent::MouseButtonRelease, {200, 60}, Qt::NoButton);
    QTRY_VERIFY(view->grabFramebuffer() != still);
    const QImage turned = view->grabFramebuffer();
    QTest::keyClick(view, Qt::Key_Space);
    QTRY_VERIFY(view->grabFramebuffer() != turned);
}

// While a step waits for approval, the twin's preview of it is named in the approval panel and
// played as a ghost arm in the 3D view; nothing moves.
void TestConsole::theTwinPreviewsTheWaitingStep() {
    Console c;
    c.window.findChild<QDockWidget*>(QStringLiteral("dockScene"))->raise();
    QTRY_VERIFY(c.window.sceneView() != nullptr);
    auto* view = qobject_cast<widgets::SceneView3D*>(c.window.sceneView());
    QTRY_VERIFY(view->isVisible() && view->framesDrawn() > 0);
    const QImage before = view->grabFramebuffer();
    c.action("actionRun")->trigger();
    QCOMPARE(c.awaitProposal(), 1);
    const StepProposal p = *c.window.approvalPanel()->proposal();
    QVERIFY(p.twin);
    QVERIFY2(p.twin->clear(), p.twin->problems().empty() ? "" : p.twin->problems().front().c_str());
    QVERIFY(!p.twin->path.empty());
    auto* summary = c.window.approvalPanel()->findChild<QLabel*>(QStringLiteral("twinSummary"));
    QVERIFY2(summary->text().startsWith(QStringLiteral("Twin preview: reachable")),
             qPrintable(summary->text()));
    // The replay plays the path in about real time (a primitive takes a few seconds).
    QTRY_VERIFY_WITH_TIMEOUT(!c.window.approvalPanel()->isReplaying(), 30000);
    const QImage preview = view->grabFramebuffer();
    QVERIFY(preview != before); // the ghost arm stands where the step ends
    if (const QString dir = qEnvironmentVariable("EVLM_SCREENSHOT_DIR"); !dir.isEmpty()) {
        c.window.grab().save(QDir(dir).filePath(QStringLiteral("twin_preview.png")));
    }
    QCOMPARE(c.session->primitivesExecuted(), 0);
    c.action("actionStop")->trigger();
    QVERIFY(c.session->waitForFinish(5000));
    QTRY_VERIFY(!c.window.isRunning());
}

// A VLM planner whose server is slow: the window shows the call in flight with its elapsed
// time; Cancel ends it at once, the run ends with the reason in the banner, nothing moved.
void TestConsole::vlmCallInFlightShowsAndCancels() {
    test::HttpServer server;
    server.push({200, "{}", {}, 30000, false}); // would answer after 30 s
    widgets::ConsoleSettings s;
    s.rig.timeScale = 0;
    s.sessionDir = QString();
    s.promptDir = QString();
    s.backends.planner = PlannerBackend::Vlm;
    s.server = vlm::ServerKind::VLLM;
    s.baseUrl = QString::fromStdString(server.baseUrl());
    s.model = QStringLiteral("scripted");
    Console c(s, 0);
    c.action("actionRun")->trigger();
    QTRY_VERIFY_WITH_TIMEOUT(c.window.vlmText().contains(QStringLiteral("planner call in flight")),
                             10000);
    QTest::qWait(300);
    QVERIFY2(!c.window.vlmText().contains(QStringLiteral("in flight: 0.0 s")),
             qPrintable(c.window.vlmText())); // the elapsed time counts up
    QElapsedTimer t;
    t.start();
    QTest::mouseClick(c.window.findChild<QPushButton*>(QStringLiteral("cancelVlm")),
                      Qt::LeftButton);
    QVERIFY(c.session->waitForFinish(5000));
    QTRY_VERIFY(!c.window.isRunning());
    std::printf("cancel of a VLM call in flight: the run ended %lld ms after the click\n",
                static_cast<long long>(t.elapsed()));
    QVERIFY(t.elapsed() < 2000);
    QCOMPARE(c.session->primitivesExecuted(), 0);
    QVERIFY2(c.window.bannerText().contains(QStringLiteral("The planner could not go on")),
             qPrintable(c.window.bannerText()));
    QVERIFY(!c.window.vlmText().contains(QStringLiteral("in flight")));

    // Stop (Esc) during a VLM call ends the run as stopped, at once, with Settings open.
    server.push({200, "{}", {}, 30000, false});
    c.action("actionRun")->trigger();
    QTRY_VERIFY_WITH_TIMEOUT(c.window.vlmText().contains(QStringLiteral("planner call in flight")),
                             10000);
    c.action("actionSettings")->trigger();
    QWidget* dialog = nullptr;
    QTRY_VERIFY((dialog = c.window.findChild<QWidget*>(QStringLiteral("settingsDialog"))) &&
                dialog->isVisible());
    QVERIFY(!dialog->isModal());
    c.action("actionStop")->trigger();
    QVERIFY(c.session->waitForFinish(5000));
    QTRY_VERIFY(!c.window.isRunning());
    QVERIFY2(c.window.runStateText().contains(QStringLiteral("stopped")),
             qPrintable(c.window.runStateText()));
    dialog->close();
}

// The lab's arm rehearsed on the emulator through the console, as an operator would: Settings
// name a UR at an address; the robot panel shows each connect step, the modes and bits, the
// speed and the packets' age; a step approved while the arm is powered off is refused with the
// mode named and nothing sent; power on and brake release from the panel; the speed slider
// reaches the controller; the task runs to the goal step by step with approval; a protective
// stop shows, and its unlock is refused without the operator's word and within 5 s.
void TestConsole::urEmulatorThroughTheRobotPanelInApprovalMode() {
    using namespace evlm::ur::emulator;
    const int offset = 1350; // every port but the gripper's below 32768 (the ephemeral range)
    EmulatorOptions o;
    o.portOffset = offset;
    o.controller.timeScale = 0.5; // twice real time; the watchdog still has 0.25 s of real time
    o.world = std::make_shared<WorldMover>(
        sim::loadScene(robot::scenePath("task2_bread_plate"), KnowledgeBase::builtIn()), 0.0, 1);
    Emulator emulator(o);
    emulator.start();

    widgets::ConsoleSettings s;
    s.rig.robot = "ur";
    s.rig.robotAddress = "127.0.0.1";
    s.rig.robotPortOffset = offset;
    s.rig.robotSpeed = 0.1;
    s.rig.scene = "task2_bread_plate";
    s.rig.timeScale = 0;
    s.sessionDir = QString();
    s.promptDir = QString();
    Console c(s, 0);
    QVERIFY(c.session->isConnecting() || c.session->hasRig()); // the GUI did not wait
    QTRY_VERIFY_WITH_TIMEOUT(!c.session->isConnecting(), 20000);
    QVERIFY2(c.session->hasRig() && c.session->rig()->controller(),
             qPrintable(c.window.bannerText()));
    // The test reaches around the rig's interfaces to count what the driver sent.
    auto* arm = dynamic_cast<ur::UrRobot*>(&c.session->rig()->robot());
    QVERIFY(arm);
    widgets::ControllerPanel* panel = c.window.robotStatus()->controllerPanel();
    QVERIFY(panel->isVisible());
    QVERIFY2(panel->connectText().contains(QStringLiteral("RTDE protocol 2")),
             qPrintable(panel->connectText()));
    QVERIFY(panel->connectText().contains(QStringLiteral("URSoftware 5.")));
    QVERIFY(panel->connectText().contains(QStringLiteral("gripper")));
    QTRY_VERIFY2(panel->modeText().contains(QStringLiteral("robot POWER_OFF")),
                 qPrintable(panel->modeText()));
    QTRY_VERIFY2(panel->packetAgeText().contains(QStringLiteral("ms ago")),
                 qPrintable(panel->packetAgeText()));
    QTRY_VERIFY2(panel->speedText().startsWith(QStringLiteral("slider 10 %")),
                 qPrintable(panel->speedText()));
    QVERIFY(c.window.cameraView()->hasFrame()); // the simulated camera watches the emulator
    QVERIFY(c.action("actionStop")->toolTip().contains(QStringLiteral("Not a safety function")));
    QVERIFY(panel->findChild<QWidget*>(QStringLiteral("stopNotSafety"))->isVisible());

    // Powered off: the approved step is refused, naming the mode; no program is sent.
    c.action("actionRun")->trigger();
    QVERIFY(c.awaitProposal(0) > 0);
    c.action("actionApprove")->trigger();
    QVERIFY(c.session->waitForFinish(20000));
    QTRY_VERIFY(!c.window.isRunning());
    QCOMPARE(arm->driver().programsSent(), 0);
    QVERIFY2(c.window.bannerText().contains(QStringLiteral("POWER_OFF")),
             qPrintable(c.window.bannerText()));

    // Power on and brake release from the panel (on the dashboard, off the GUI thread).
    auto click = [&](const char* name) {
        auto* b = panel->findChild<QPushButton*>(QLatin1String(name));
        QVERIFY(b);
        QTRY_VERIFY(b->isEnabled());
        QTest::mouseClick(b, Qt::LeftButton);
    };
    click("powerOnButton");
    QTRY_VERIFY_WITH_TIMEOUT(panel->actionResultText().contains(QStringLiteral("robot mode IDLE")),
                             20000);
    click("brakeReleaseButton");
    QTRY_VERIFY_WITH_TIMEOUT(
        panel->actionResultText().contains(QStringLiteral("robot mode RUNNING")), 20000);
    QTRY_VERIFY(panel->modeText().contains(QStringLiteral("safety NORMAL")));
    panel->findChild<QSlider*>(QStringLiteral("speedSlider"))->setValue(100);
    QTRY_VERIFY2(panel->speedText().startsWith(QStringLiteral("slider 100 %")),
                 qPrintable(panel->speedText()));
    QTRY_COMPARE(emulator.controller().snapshot().targetSpeedFraction, 1.0);

    // The task, every step approved, to the goal in the emulator's true state.
    c.action("actionRun")->trigger();
    int index = c.window.approvalRequests();
    const int before = index;
    while ((index = c.awaitProposal(index, 60000)) > 0) {
        // After the first step the camera panel shows the UR where its program left it: the
        // arm in the image, as a lab camera shows it.
        if (const QString dir = qEnvironmentVariable("EVLM_SCREENSHOT_DIR");
            !dir.isEmpty() && index == before + 2) {
            c.window.grab().save(QDir(dir).filePath(QStringLiteral("console_arm_in_camera.png")));
        }
        c.action("actionApprove")->trigger();
    }
    QVERIFY(c.session->waitForFinish(60000));
    QTRY_VERIFY(!c.window.isRunning());
    QVERIFY2(c.session->goalReachedInTruth(), qPrintable(c.window.bannerText()));
    QVERIFY(c.window.runStateText().contains(QStringLiteral("success")));
    QVERIFY(c.window.approvalRequests() > before);
    QVERIFY(arm->driver().programsSent() > 0);
    QTRY_VERIFY2(panel->messagesText().contains(QStringLiteral("PROGRAM_XXX_STARTED")),
                 qPrintable(panel->messagesText()));
    QVERIFY(c.window.grab().save(QStringLiteral(EVLM_BINARY_DIR "/console_ur_emulator.png")));

    // A collision: the arm swept low across the table through the bread (as a program gone
    // wrong would) is stopped by the controller; the panel shows the protective stop decoded
    // and the controller's message. Its unlock is refused without the operator's word, then
    // within 5 s of the stop.
    std::thread sweep([&] {
        Controller& arm = emulator.controller();
        const Eigen::Vector3d bread = emulator.world()->centreOf("bread");
        auto topDown = [](const Eigen::Vector3d& p) {
            Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
            pose.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
            pose.translation() = p;
            return pose;
        };
        const Eigen::Vector3d from(bread.x(), bread.y() - 0.25, bread.z() - 0.02);
        arm.clearProgramEnd();
        if (const auto q = arm.solveInverseKinematics(topDown(from + Eigen::Vector3d(0, 0, 0.3)),
                                                      robot::readyJoints())) {
            arm.moveJoints(robot::readyJoints(), 10.0, 3.0);
            arm.moveJoints(*q, 10.0, 3.0);
            arm.moveLinear(topDown(from), 3.0, 0.5);
            arm.moveLinear(topDown(from + Eigen::Vector3d(0, 0.5, 0)), 3.0, 0.5);
        }
    });
    QTRY_VERIFY_WITH_TIMEOUT(panel->modeText().contains(QStringLiteral("PROTECTIVE_STOP")), 20000);
    sweep.join();
    QVERIFY2(emulator.world()->lastCollision().find("bread") != std::string::npos,
             emulator.world()->lastCollision().c_str());
    QTRY_VERIFY2(panel->messagesText().contains(QStringLiteral("collision detected")),
                 qPrintable(panel->messagesText()));
    QVERIFY(panel->safetyBitsText().contains(QStringLiteral("protective stopped")));
    click("unlockButton");
    QTRY_VERIFY2(panel->actionResultText().contains(QStringLiteral("confirm that the cause")),
                 qPrintable(panel->actionResultText()));
    panel->findChild<QCheckBox*>(QStringLiteral("causeInspected"))->setChecked(true);
    click("unlockButton");
    QTRY_VERIFY2(panel->actionResultText().contains(QStringLiteral("5 s after it happened")),
                 qPrintable(panel->actionResultText()));
    QVERIFY(emulator.controller().snapshot().safetyMode == ur::SafetyMode::ProtectiveStop);
}

void TestConsole::aDetectorServerThroughTheCameraPanel() {
    // The detection server stand-in for the scene as it starts; the console asks it over HTTP
    // on a thread of its own and shows what came back under the camera.
    detect::SceneDetectSource source(
        sim::loadScene(robot::scenePath("task5_fruit_drawer"), KnowledgeBase::builtIn()));
    detect::DetectServer server([&](const detect::DetectRequest& r) { return source(r); });
    widgets::ConsoleSettings s;
    s.rig.detector = "groundedsam2";
    s.rig.detectorEndpoint = server.url();
    s.rig.timeScale = 0;
    s.sessionDir = QString();
    s.promptDir = QString();
    {
        Console c(s, 0);
        QTRY_VERIFY_WITH_TIMEOUT(c.window.cameraView()->hasFrame(), 20000);
        QVERIFY(c.window.cameraView()->detectionCount() >= 6);
        const QString info = c.window.detectorInfo();
        QVERIFY2(info.contains(QStringLiteral("GroundedSAM2 server at http://127.0.0.1:")) &&
                     info.contains(QStringLiteral("instance")) &&
                     info.contains(QStringLiteral(" ms")),
                 qPrintable(info));
        QCOMPARE(server.requestsServed(), 1);
    }
    // A detector that fails is named in the banner with the server's words; nothing is shown
    // as if it had answered.
    test::HttpServer broken;
    broken.setResponder([](const test::HttpRequest&) -> test::HttpResponse {
        return {500, R"({"detail": "model not loaded"})", {}, 0, false};
    });
    s.rig.detectorEndpoint =
        QStringLiteral("http://127.0.0.1:%1/detect").arg(broken.port()).toStdString();
    Console c(s, 0);
    QTRY_VERIFY_WITH_TIMEOUT(c.window.bannerText().contains(QStringLiteral("HTTP 500")), 20000);
    QVERIFY2(c.window.bannerText().contains(QStringLiteral("model not loaded")),
             qPrintable(c.window.bannerText()));
    QVERIFY(!c.window.cameraView()->hasFrame());
}

void TestConsole::theCalibrationWizardMeasuresTheSimulatedCamera() {
    Console c;
    QVERIFY(QTest::qWaitForWindowExposed(&c.window));
    QVERIFY(c.window.cameraView()->hasFrame());
    c.action("actionCalibrate")->trigger();
    auto* wizard = c.window.findChild<widgets::CalibrationWizard*>();
    QVERIFY(wizard && wizard->isVisible());
    auto* move = wizard->findChild<QPushButton*>(QStringLiteral("calibrationMove"));
    auto* solve = wizard->findChild<QPushButton*>(QStringLiteral("calibrationSolve"));
    QVERIFY(move->isEnabled());
    QVERIFY(!solve->isEnabled()); // no views yet
    move->click();
    QTRY_VERIFY_WITH_TIMEOUT(move->isEnabled(), 60000); // the run through the poses ended
    QVERIFY2(wizard->viewCount() >= 10, qPrintable(QString::number(wizard->viewCount())));
    QVERIFY(solve->isEnabled());
    solve->click();
    QTRY_VERIFY_WITH_TIMEOUT(wizard->resultText().contains(QStringLiteral("hand-eye")), 30000);
    QVERIFY2(wizard->resultText().contains(QStringLiteral("reprojection error")),
             qPrintable(wizard->resultText()));
    auto* save = wizard->findChild<QPushButton*>(QStringLiteral("calibrationSave"));
    QVERIFY(save->isEnabled());
    const QString path = m_home.filePath(QStringLiteral("rig-calibration.json"));
    emit wizard->saveRequested(path); // what the file dialog's choice does
    const camera::Calibration saved = camera::readCalibration(path.toStdString());
    const auto* built = c.session->hasRig() ? &c.window.model()->frame().frame : nullptr;
    QVERIFY(built);
    const double mm =
        (saved.cameraToBase.translation() - built->cameraToBase.translation()).norm() * 1000;
    QVERIFY2(mm < 5.0, qPrintable(QString::number(mm)));
    QVERIFY(std::abs(saved.colour.fx - built->intrinsics.fx) / built->intrinsics.fx < 0.005);
    QVERIFY(saved.handEyeMeasured.known());
    // Closing the wizard takes the board out of the camera's images; a run starts as before.
    wizard->close();
    QVERIFY(c.action("actionRun")->isEnabled());
}

void TestConsole::perceptionNoiseReachesOnlyTheSimulatedCamera() {
    widgets::ConsoleSettings s;
    s.rig.perceptionNoise = "harsh";
    QCOMPARE(console::rigToBuild(s, QStringLiteral("task2_bread_plate")).perceptionNoise,
             std::string("harsh"));
    const auto rig = robot::makeRig(console::rigToBuild(s, QStringLiteral("task2_bread_plate")));
    QCOMPARE(rig->simulation()->simulatedCamera().noise().name, std::string("harsh"));
    s.rig.camera = "realsense";
    QCOMPARE(console::rigToBuild(s, QStringLiteral("task2_bread_plate")).perceptionNoise,
             std::string("none"));
}

QTEST_MAIN(TestConsole)
void TestConsole::theOperatorIsAskedWhatTheValidatorCannotTell() {
    // A VLM validator that keeps saying it cannot tell: after three looks the console asks, with
    // the camera's crop of the object; the operator's yes reaches the planner as feedback, and
    // the session records the question and the verdict. In approval mode nothing is guessed.
    test::HttpServer server;
    const nlohmann::json unsure = {{"verdict", "cannot_tell"},
                                   {"primitive_succeeded", false},
                                   {"sub_goal_reached", false},
                                   {"reason", nullptr},
                                   {"text", "the arm hides the cup"}};
    server.setResponder([&](const test::HttpRequest&) -> test::HttpResponse {
        return {
            200,
            nlohmann::json{
                {"choices", {{{"message", {{"role", "assistant"}, {"content", unsure.dump()}}}}}},
                {"usage", {{"prompt_tokens", 10}, {"completion_tokens", 5}}}}
                .dump(),
            {},
            0,
            false};
    });
    QTemporaryDir sessions;
    widgets::ConsoleSettings s;
    s.rig.timeScale = 0;
    s.sessionDir = sessions.path();
    s.promptDir = QString();
    s.maxSteps = 1;
    s.backends.validator = ValidatorBackend::Vlm;
    s.server = vlm::ServerKind::VLLM;
    s.baseUrl = QString::fromStdString(server.baseUrl());
    s.model = QStringLiteral("scripted");
    Console c(s, 0);
    c.action("actionRun")->trigger();
    QCOMPARE(c.awaitProposal(0), 1);
    c.action("actionApprove")->trigger();
    widgets::VerdictQuestionPanel* panel = c.window.questionPanel();
    QTRY_VERIFY_WITH_TIMEOUT(panel->isAsking(), 20000);
    QVERIFY(panel->isVisible());
    QVERIFY2(panel->questionText().contains(QStringLiteral("Did GRASP cup work?")),
             qPrintable(panel->questionText()));
    QVERIFY(!panel->crop().isNull());
    QVERIFY(panel->crop().width() < 640);               // around the cup, not the whole frame
    QCOMPARE(server.requests().size(), std::size_t(3)); // three looks, then the question
    QVERIFY(c.session->isRunning());                    // waiting for the operator, nothing guessed
    QTest::mouseClick(panel->findChild<QPushButton*>(QStringLiteral("answerYes")), Qt::LeftButton);
    QVERIFY(c.session->waitForFinish(20000));
    QTRY_VERIFY(!c.window.isRunning());
    QVERIFY(!panel->isAsking());
    QVERIFY2(
        c.window.feedbackView()->copyRows().contains(QStringLiteral("the operator saw it work")),
        qPrintable(c.window.feedbackView()->copyRows()));
    const auto recorded = session::SessionReader::read(c.session->lastSessionFolder());
    int questions = 0;
    std::optional<OperatorVerdict> verdict;
    int cannotTell = 0;
    for (const auto& e : recorded.events) {
        if (const auto* q = e.as<session::QuestionEvent>()) {
            questions += q->answer ? 0 : 1;
            if (q->answer) {
                verdict = q->answer;
                QCOMPARE(q->question.looks, 3);
            }
        }
        if (const auto* f = e.as<session::FeedbackEvent>()) {
            cannotTell += f->feedback.verdict == Verdict::CannotTell ? 1 : 0;
        }
    }
    QCOMPARE(questions, 1);
    QCOMPARE(verdict, std::optional(OperatorVerdict::Yes));
    QCOMPARE(cannotTell, 3);
}

#include "tst_console.moc"
