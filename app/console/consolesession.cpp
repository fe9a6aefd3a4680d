#include "app/console/consolesession.h"

#include "app/console/calibrationcontroller.h"
#include "app/console/controllerpresenter.h"
#include "app/console/dialogs.h"
#include "app/console/jobrunner.h"
#include "app/console/rigview.h"
#include "app/console/runassembler.h"
#include "engine/knowledgebase.h"
#include "engine/modulestack.h"
#include "engine/session/sessionwriter.h"
#include "robot/rig.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "widgets/consolemodel.h"
#include "widgets/mainwindow.h"
#include "widgets/robotstatusview.h"

#include <QDateTime>
#include <QLoggingCategory>

Q_LOGGING_CATEGORY(lcConsole, "evlm.console", QtInfoMsg)

namespace evlm::console {

RigConfig rigToBuild(const widgets::ConsoleSettings& settings, const QString& scene) {
    RigConfig c = settings.rig;
    c.scene = scene.toStdString();
    // Noise only where it imitates something: on the simulated camera.
    if (c.camera != "sim") {
        c.perceptionNoise = "none";
    }
    c.seed = static_cast<std::uint64_t>(QDateTime::currentMSecsSinceEpoch() & 0xffffff);
    return c;
}

ConsoleSession::ConsoleSession(widgets::MainWindow& window, widgets::ConsoleSettings settings,
                               QObject* parent)
    : QObject(parent)
    , m_window(window)
    , m_settings(std::move(settings))
    , m_jobs(std::make_unique<JobRunner>())
    , m_twin(std::make_unique<sim::SimulatedTwin>(KnowledgeBase::builtIn(), robot::ur5ArmModel()))
    , m_sceneView(std::make_unique<SceneViewPresenter>(window))
    , m_controller(std::make_unique<ControllerPresenter>(*window.robotStatus(), *m_jobs))
    , m_calibration(std::make_unique<CalibrationController>(window, *m_jobs))
    , m_usage(std::make_shared<VlmUsage>()) {
    wireWindow();
    connect(m_calibration.get(), &CalibrationController::saved, this,
            [this](const QString& path) { m_settings.rig.calibrationFile = path.toStdString(); });
    m_gate.setMode(window.approvalMode());
    if (!loadScene(QString::fromStdString(m_settings.rig.scene)) &&
        m_settings.rig.scene != "task5_fruit_drawer") {
        loadScene(QStringLiteral("task5_fruit_drawer"));
    }
}

void ConsoleSession::wireWindow() {
    widgets::MainWindow& window = m_window;
    connect(&window, &widgets::MainWindow::runRequested, this, &ConsoleSession::run);
    connect(&window, &widgets::MainWindow::stopRequested, this, &ConsoleSession::stop);
    connect(&window, &widgets::MainWindow::pauseRequested, this, &ConsoleSession::setPaused);
    connect(&window, &widgets::MainWindow::stepRequested, this, &ConsoleSession::stepOnce);
    connect(&window, &widgets::MainWindow::decisionMade, this, &ConsoleSession::decide);
    connect(&window, &widgets::MainWindow::verdictAnswered, this, &ConsoleSession::answerQuestion);
    // The operator's corrections and marks live in the console's model; the loop reads the
    // corrections through m_corrections (thread-safe), the gate gets the marks.
    connect(window.model(), &widgets::ConsoleModel::correctionsChanged, this,
            &ConsoleSession::setCorrections);
    connect(window.model(), &widgets::ConsoleModel::markedObjectsChanged, this,
            &ConsoleSession::setMarkedObjects);
    connect(&window, &widgets::MainWindow::approvalModeChanged, this,
            &ConsoleSession::setApprovalMode);
    connect(&window, &widgets::MainWindow::cancelVlmRequested, this,
            &ConsoleSession::cancelVlmCall);
    connect(&window, &widgets::MainWindow::resetSceneRequested, this, &ConsoleSession::resetScene);
    connect(&window, &widgets::MainWindow::settingsRequested, this, &ConsoleSession::editSettings);
    connect(&window, &widgets::MainWindow::calibrationRequested, this,
            &ConsoleSession::openCalibration);
    connect(&window, &widgets::MainWindow::promptEditorRequested, this,
            &ConsoleSession::editPrompts);
    m_gate.setWaitObserver([m = window.model()](const StepProposal& p, bool approval) {
        // On the loop's thread: the model hears of it on the GUI thread.
        QMetaObject::invokeMethod(
            m,
            [m, p, approval] {
                if (approval) {
                    m->setAwaitingApproval(p);
                } else {
                    m->setHeldByPause(p);
                }
            },
            Qt::QueuedConnection);
    });
    m_gate.setQuestionObserver([m = window.model()](const VerdictQuestion& q) {
        // On the loop's thread: the question reaches the panel on the GUI thread.
        QMetaObject::invokeMethod(
            m, [m, q] { m->setQuestion(q); }, Qt::QueuedConnection);
    });
}

ConsoleSession::~ConsoleSession() {
    m_calibration->close();
    m_jobs->abandon(); // a connect that cannot reach the robot gives up within seconds
    if (m_run) {
        m_run->worker->stop();
        if (auto* s = vlmSession()) {
            s->cancel();
        }
        m_run->worker->wait();
    }
}

void ConsoleSession::releaseRig() {
    m_calibration->close(); // its work holds the old rig's devices
    m_jobs->drain();
    m_controller->detach();
    m_run.reset();
    m_robot.reset();
    m_rig.reset();
}

bool ConsoleSession::loadScene(const QString& scene) {
    if (isRunning()) {
        m_window.showError(tr("A task is running; stop it before loading another scene."));
        return false;
    }
    if (m_connecting) {
        m_window.showError(tr("The console is still connecting to the robot; wait until the "
                              "robot panel says how it went."));
        return false;
    }
    const robot::RigConfig config = rigToBuild(m_settings, scene);
    // The simulator alone is built here; a UR, a real camera or a detector server is reached on
    // the job runner, so the GUI thread never waits on the network or a device.
    if (config.robot != "ur" && config.camera == "sim" && config.detector == "sim") {
        BuiltRig built;
        built.build(config);
        adoptRig(built);
        return built.rig != nullptr;
    }
    // A UR: the old rig lets go of the controller first, the new one connects on the job
    // runner, and the panel shows how far it got.
    releaseRig();
    m_controller->connecting(config);
    m_window.setStatusText(
        config.robot == "ur"
            ? tr("Connecting to the UR at %1…").arg(QString::fromStdString(config.robotAddress))
            : tr("Opening the camera and asking the detector for a first look…"));
    auto built = std::make_shared<BuiltRig>();
    m_connecting = true;
    m_jobs->start(
        tr("Connecting the rig"), [built, config] { built->build(config); },
        [this, built] {
            m_connecting = false;
            adoptRig(*built);
        });
    return true;
}

void ConsoleSession::adoptRig(BuiltRig& built) {
    if (!built.rig) {
        m_window.showError(built.error);
        if (!m_rig) { // a UR that could not be connected: the panel says how far it got
            m_controller->connectFailed(built.error);
        }
        m_window.setStatusText(tr("No rig: the banner says why."));
        return;
    }
    releaseRig();
    m_rig = std::shared_ptr<robot::Rig>(std::move(built.rig));
    m_robot = std::make_unique<RobotTap>(m_rig);
    m_sceneView->relay(*m_rig, *m_robot);
    if (m_controller->attach(m_rig, m_settings.rig.robotSpeed)) {
        m_window.setStatusText(
            tr("Connected to %1.").arg(QString::fromStdString(m_rig->controller()->description())));
    } else {
        m_window.robotStatus()->setRobot(QString::fromStdString(m_robot->description()),
                                         m_rig->simulation() ? tr("simulated, connected")
                                                             : tr("connected"));
        m_window.robotStatus()->setSpeed(m_settings.rig.timeScale);
    }
    if (const sim::Scene* s = this->scene()) {
        m_window.setScene(QString::fromStdString(s->name), QString::fromStdString(s->goal));
    }
    showInitialView(built);
    QStringList warnings;
    for (const std::string& w : m_rig->warnings()) {
        warnings << QString::fromStdString(w);
    }
    if (!warnings.isEmpty() && built.hasView) {
        m_window.showHint(
            tr("Before trusting this rig: %1.").arg(warnings.join(QStringLiteral("; "))),
            tr("Calibrate…"), [this] { openCalibration(); });
    }
}

const sim::Scene* ConsoleSession::scene() const {
    return m_rig && m_rig->simulation() ? &m_rig->simulation()->scene() : nullptr;
}

void ConsoleSession::showInitialView(const BuiltRig& built) {
    if (!built.hasView) {
        m_window.showError(built.viewError);
        showDetectorExchange();
        return;
    }
    m_window.model()->setFrame(built.frame);
    m_window.model()->setPerceived(built.graph);
    showDetectorExchange();
}

void ConsoleSession::showDetectorExchange() {
    const DetectorLine line = m_rig ? DetectorLine::of(m_rig->detector()) : DetectorLine{};
    m_window.showDetectorInfo(line.summary, line.details);
}

void ConsoleSession::applySettings(const widgets::ConsoleSettings& settings) {
    const bool rigChanged = !settings.rig.sameDevices(m_settings.rig);
    const bool worldChanged = settings.rig.timeScale != m_settings.rig.timeScale ||
                              settings.rig.failureRate != m_settings.rig.failureRate;
    m_settings = settings;
    if (isRunning()) {
        m_window.setStatusText(tr("The new settings apply from the next run."));
        return;
    }
    if (rigChanged) {
        loadScene(QString::fromStdString(settings.rig.scene));
    } else if (worldChanged && m_rig && m_rig->simulation() &&
               m_rig->simulation()->simulatedArm()) {
        // The world as it is now, with the arm at the new speed and failure rate.
        sim::SimulatedArm& arm = *m_rig->simulation()->simulatedArm();
        sim::SimulatedArmOptions options = arm.options();
        options.timeScale = settings.rig.timeScale;
        options.graspFailureRate = settings.rig.failureRate;
        options.openFailureRate = settings.rig.failureRate;
        arm.setOptions(options);
        m_window.robotStatus()->setSpeed(settings.rig.timeScale);
    }
}

bool ConsoleSession::isRunning() const {
    return m_run && m_run->worker->isRunning();
}

bool ConsoleSession::waitForFinish(unsigned long ms) {
    return !m_run || m_run->worker->wait(ms);
}

int ConsoleSession::primitivesExecuted() const {
    return m_robot ? m_robot->executed.load() : 0;
}

bool ConsoleSession::goalReachedInTruth() const {
    return m_rig && m_rig->simulation() && m_rig->simulation()->goalReached();
}

vlm::VlmSession* ConsoleSession::vlmSession() {
    return m_run ? m_run->modules->session() : nullptr;
}

QString ConsoleSession::runProblem() const {
    if (m_connecting) {
        return tr("The console is still connecting to the robot; run once the robot panel says "
                  "it is connected.");
    }
    if (!m_rig) {
        return tr("No rig to run on: the robot and camera in Settings could not be built (the "
                  "banner said why). Choose the simulated robot and camera, or fix the scene.");
    }
    if (auto problem = robot::rigProblem(
            rigToBuild(m_settings, scene() ? QString::fromStdString(scene()->file)
                                           : QString::fromStdString(m_settings.rig.scene)))) {
        return tr("The settings describe a rig this build cannot drive: %1.")
            .arg(QString::fromStdString(*problem));
    }
    if (const QString problem = m_settings.vlmProblem(); !problem.isEmpty()) {
        return tr("The VLM backends cannot run: %1 (%2). Or choose the offline backends in "
                  "Settings.")
            .arg(problem, QString::fromStdString(m_settings.backends.describe()));
    }
    return {};
}

void ConsoleSession::run(const QString& goal) {
    m_calibration->close(); // the board leaves the simulated camera's images
    if (isRunning() && !m_run->worker->wait(2000)) {
        m_window.showError(tr("The last run is still ending; try again in a moment."));
        return;
    }
    if (const QString problem = runProblem(); !problem.isEmpty()) {
        m_window.showError(problem);
        return;
    }
    m_run.reset();
    try {
        m_run = RunAssembler::assemble(
            {m_settings, m_rig, *m_robot, m_gate, m_corrections, m_twin.get()});
    } catch (const std::exception& e) {
        m_window.showError(QString::fromUtf8(e.what()));
        return;
    }
    m_lastSession = m_run->sessionFolder.empty() ? m_lastSession : m_run->sessionFolder;
    widgets::ConsoleModel* model = m_window.model();
    RunAssembler::showIn(*m_run, model, m_settings, m_usage);
    connect(m_run->worker.get(), &LoopWorker::frameCaptured, this,
            &ConsoleSession::showDetectorExchange);
    connect(m_run->worker.get(), &LoopWorker::finished, this, &ConsoleSession::onFinished);
    m_gate.setMode(m_window.approvalMode());
    m_gate.setMarkedObjects(model->markedObjects());
    m_gate.setPaused(m_window.isPaused());
    m_corrections.set(model->corrections());
    m_window.clearBanner();
    if (!m_run->recordError.isEmpty()) {
        m_window.showError(m_run->recordError);
    }
    m_window.setRunning(true);
    m_window.setStatusText(tr("Running \"%1\" with %2")
                               .arg(goal, QString::fromStdString(m_settings.backends.describe())));
    qCInfo(lcConsole, "run of \"%s\" with %s, approval mode %s", qUtf8Printable(goal),
           m_settings.backends.describe().c_str(),
           qUtf8Printable(widgets::MainWindow::modeName(m_window.approvalMode())));
    m_run->worker->start(goal);
}

void ConsoleSession::stop() {
    if (m_run) {
        m_run->worker->stop(); // the loop's flag and the robot's own stop, straight away
    }
    if (auto* s = vlmSession()) {
        s->cancel();
    }
}

void ConsoleSession::setPaused(bool paused) {
    m_gate.setPaused(paused);
}

void ConsoleSession::stepOnce() {
    m_gate.stepOnce();
}

void ConsoleSession::decide(int serial, const Decision& decision) {
    if (m_gate.submit(serial, decision)) {
        m_window.model()->clearAwaiting();
    } else {
        m_window.setStatusText(tr("That step no longer waits for a decision."));
    }
}

void ConsoleSession::answerQuestion(OperatorVerdict verdict) {
    m_window.model()->clearQuestion();
    if (!m_gate.answer(verdict)) {
        m_window.setStatusText(tr("No question waits for an answer."));
    }
}

void ConsoleSession::setCorrections(const std::vector<GraphCorrection>& corrections) {
    m_corrections.set(corrections);
}

void ConsoleSession::setMarkedObjects(const std::set<std::string>& ids) {
    m_gate.setMarkedObjects(ids);
}

void ConsoleSession::setApprovalMode(ApprovalMode mode) {
    m_gate.setMode(mode);
}

void ConsoleSession::cancelVlmCall() {
    if (auto* s = vlmSession()) {
        s->cancel();
    }
}

void ConsoleSession::editSettings() {
    ConsoleDialogs::editSettings(m_window, m_settings,
                                 [this](const widgets::ConsoleSettings& s) { applySettings(s); });
}

void ConsoleSession::editPrompts() {
    ConsoleDialogs::editPrompts(m_window, m_settings);
}

void ConsoleSession::resetScene() {
    loadScene(scene() ? QString::fromStdString(scene()->file)
                      : QString::fromStdString(m_settings.rig.scene));
}

void ConsoleSession::onFinished(const RunResult& result) {
    const bool truth = goalReachedInTruth();
    if (m_run && m_run->recorder && m_rig && m_rig->simulation()) {
        m_run->recorder->judged(
            truth); // after "finished": the loop's writer saw it before the relay
    }
    m_window.model()->finish(result);
    m_window.setStatusText(
        tr("Finished (%1) after %2 steps. The simulator's true state: the scene's goal is %3.")
            .arg(QString::fromStdString(std::string(nameOf(result.outcome))))
            .arg(result.steps)
            .arg(truth ? tr("reached") : tr("not reached")));
    emit runFinished(result);
}

void ConsoleSession::openCalibration() {
    if (isRunning()) {
        m_window.showError(tr("A task is running; stop it before calibrating the camera."));
        return;
    }
    if (!m_rig) {
        m_window.showError(tr("No rig to calibrate: the robot and camera in Settings could not "
                              "be built; the banner said why."));
        return;
    }
    m_calibration->open(m_rig);
}

} // namespace evlm::console
