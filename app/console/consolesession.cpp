#include "app/console/consolesession.h"

#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "engine/session/sessionwriter.h"
#include "engine/vlm/chatclient.h"
#include "engine/vlm/promptlibrary.h"
#include "robot/camera/calibrationrun.h"
#include "robot/detect/detectorclients.h"
#include "robot/rig.h"
#include "robot/sim/calibrationboard.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/renderer.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/scenenode.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "robot/ur/urrobot.h"
#include "widgets/approvalpanel.h"
#include "widgets/calibrationwizard.h"
#include "widgets/consolemodel.h"
#include "widgets/controllerpanel.h"
#include "widgets/mainwindow.h"
#include "widgets/prompteditor.h"
#include "widgets/robotstatusview.h"
#include "widgets/sceneview3d.h"
#include "widgets/settingsdialog.h"

#include <QDateTime>
#include <QDir>
#include <QFileInfo>
#include <QLoggingCategory>
#include <QSettings>
#include <QThread>
#include <QTimer>

#include <opencv2/calib3d.hpp>

#include <chrono>
#include <mutex>
#include <optional>
#include <thread>

Q_LOGGING_CATEGORY(lcConsole, "evlm.console", QtInfoMsg)

namespace evlm::console {

namespace {

/// Changes the 3D view's scene graph where that is safe: on the view's render thread once the
/// view shows it, at once before there is a view.
void changeScene(const std::shared_ptr<QPointer<widgets::SceneView3D>>& view,
                 std::function<void()> change) {
    if (*view) {
        (*view)->post(std::move(change));
    } else {
        change();
    }
}

} // namespace

/// The robot as the loop sees it: the simulated arm, counted, its motion relayed to the window
/// at most 30 times a second.
class RobotTap : public ForwardingRobot {
public:
    explicit RobotTap(Robot& inner)
        : ForwardingRobot(inner) {}
    PrimitiveResult execute(const PrimitiveRequest& r) override {
        ++executed;
        PrimitiveResult result = m_inner.execute(r);
        if (afterPrimitive) {
            afterPrimitive(); // on the loop's thread, with the world as the primitive left it
        }
        return result;
    }
    std::function<void()> afterPrimitive;
    std::atomic<int> executed{0};
};

robot::RigConfig rigConfigOf(const widgets::ConsoleSettings& settings, const QString& scene) {
    robot::RigConfig c;
    // Settings spell the simulator "simulated"; the rig factory "sim". Other kinds pass as
    // they are, and the factory names what it cannot build.
    auto kind = [](const QString& s) {
        return s == QLatin1String("simulated") ? std::string("sim")
               : s == QLatin1String("ur5")     ? std::string("ur")
                                               : s.toStdString();
    };
    c.robot = kind(settings.robot);
    c.robotAddress = settings.robotAddress.toStdString();
    c.robotPortOffset = settings.robotPortOffset;
    c.robotSpeed = settings.robotSpeed;
    c.robotPowerOn = settings.robotPowerOn;
    c.camera = kind(settings.camera);
    c.cameraDevice = settings.cameraDevice.toStdString();
    c.calibrationFile = settings.calibrationFile.toStdString();
    c.detector = kind(settings.detector);
    c.detectorEndpoint = settings.detectorUrl.toStdString();
    c.detectorModel = settings.detectorModel.toStdString();
    c.detectorGrounding = settings.detectorGrounding.toStdString();
    if (!settings.detectorKeyEnv.isEmpty()) {
        c.detectorApiKey =
            qEnvironmentVariable(settings.detectorKeyEnv.toUtf8().constData()).toStdString();
    }
    c.detectorBoxThreshold = settings.boxThreshold;
    c.detectorTextThreshold = settings.textThreshold;
    c.scene = scene.toStdString();
    c.failureRate = settings.failureRate;
    c.failureProfile = settings.failureProfile.toStdString();
    c.timeScale = settings.timeScale;
    // Noise only where it imitates something: on the simulated camera.
    c.perceptionNoise = c.camera == "sim" ? settings.perceptionNoise.toStdString() : "none";
    c.seed = static_cast<std::uint64_t>(QDateTime::currentMSecsSinceEpoch() & 0xffffff);
    return c;
}

/// A rig as its builder left it: the devices and the first view of the scene, or why not.
struct BuiltRig {
    std::unique_ptr<robot::Rig> rig;
    QString error;       ///< why the rig could not be built
    QString viewError;   ///< why the first frame could not be taken
    FrameSnapshot frame; ///< the first frame with its detections
    SceneGraph graph;    ///< what perception makes of it
    bool hasView = false;

    /// Builds the rig and takes the first look; on whichever thread calls it.
    void build(const robot::RigConfig& config) {
        try {
            rig = robot::makeRig(config);
        } catch (const robot::RigError& e) {
            error = ConsoleSession::tr("The rig could not be built: %1. Pick a shipped scene and "
                                       "the simulated robot in Settings, or fix the scene file "
                                       "(resources/scenes/README.md describes the format), or "
                                       "the UR's address and port offset.")
                        .arg(QString::fromUtf8(e.what()).trimmed());
            return;
        } catch (const std::exception& e) {
            error = ConsoleSession::tr("The simulated camera could not start: %1")
                        .arg(QString::fromUtf8(e.what()));
            return;
        }
        try {
            frame.frame = rig->camera().capture();
            const robot::Simulation* sim = rig->simulation();
            const std::string goal = sim ? sim->scene().goal : std::string();
            rig->detector().setGoal(goal);
            frame.detections = rig->detector().detect(frame.frame);
            GeometricPerception perception(KnowledgeBase::builtIn());
            graph = perception.perceive(frame.frame, frame.detections, goal);
            hasView = true;
        } catch (const std::exception& e) {
            viewError = ConsoleSession::tr("The camera could not give a frame: %1")
                            .arg(QString::fromUtf8(e.what()));
        }
    }
};

ConsoleSession::ConsoleSession(widgets::MainWindow& window, widgets::ConsoleSettings settings,
                               QObject* parent)
    : QObject(parent)
    , m_window(window)
    , m_settings(std::move(settings)) {
    m_sceneCache = std::make_shared<sim::SceneNodeCache>();
    m_previewCache = std::make_shared<sim::SceneNodeCache>();
    {
        // The ghost arm is drawn see-through, after the scene it stands in.
        osg::StateSet* ghost = m_previewCache->root()->getOrCreateStateSet();
        ghost->setMode(GL_BLEND, osg::StateAttribute::ON);
        ghost->setRenderingHint(osg::StateSet::TRANSPARENT_BIN);
    }
    osg::ref_ptr<osg::Group> scene = new osg::Group;
    scene->addChild(m_sceneCache->root());
    scene->addChild(m_previewCache->root());
    window.setSceneViewFactory([view = m_view3d, scene]() -> QWidget* {
        auto* v = new widgets::SceneView3D;
        v->setScene(scene);
        *view = v;
        return v;
    });
    m_twin = std::make_unique<sim::SimulatedTwin>(KnowledgeBase::builtIn(), robot::ur5ArmModel());
    connect(window.approvalPanel(), &widgets::ApprovalPanel::previewPose, this,
            [this](const TwinPose& pose, bool collides) {
                ArmState state;
                state.joints = pose.joints;
                state.gripper = pose.gripper;
                std::vector<sim::ScenePart> parts = sim::armParts(robot::ur5ArmModel(), state);
                const Eigen::Vector4f tint = collides ? Eigen::Vector4f(0.9f, 0.15f, 0.1f, 0.4f)
                                                      : Eigen::Vector4f(0.1f, 0.75f, 0.3f, 0.4f);
                for (sim::ScenePart& part : parts) {
                    part.rgba = tint;
                }
                changeScene(m_view3d, [cache = m_previewCache, parts = std::move(parts)] {
                    cache->update(parts);
                });
            });
    connect(window.approvalPanel(), &widgets::ApprovalPanel::previewCleared, this,
            [this] { changeScene(m_view3d, [cache = m_previewCache] { cache->update({}); }); });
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
    widgets::ControllerPanel* panel = window.robotStatus()->controllerPanel();
    connect(panel, &widgets::ControllerPanel::powerOnRequested, this, [this] {
        controllerAction(tr("Power on"), [](ur::UrRobot& ur) {
            ur.powerOn();
            return std::string("robot mode ") + ur::nameOf(ur.controllerState().robotMode);
        });
    });
    connect(panel, &widgets::ControllerPanel::brakeReleaseRequested, this, [this] {
        controllerAction(tr("Brake release"), [](ur::UrRobot& ur) {
            ur.brakeRelease();
            return std::string("robot mode ") + ur::nameOf(ur.controllerState().robotMode);
        });
    });
    connect(panel, &widgets::ControllerPanel::unlockRequested, this, [this](bool inspected) {
        controllerAction(tr("Unlock protective stop"), [inspected](ur::UrRobot& ur) {
            return ur.unlockProtectiveStop(inspected);
        });
    });
    connect(panel, &widgets::ControllerPanel::speedSliderChanged, this, [this](double f) {
        if (ur::UrRobot* ur = controller()) {
            ur->setSpeedSlider(f); // the RTDE writer sends it with the next heartbeat
        }
    });
    m_gate.setMode(window.approvalMode());
    if (!loadScene(m_settings.scene) && m_settings.scene != QLatin1String("task5_fruit_drawer")) {
        loadScene(QStringLiteral("task5_fruit_drawer"));
    }
}

ConsoleSession::~ConsoleSession() {
    if (m_rigBuild) {
        m_rigBuild->wait(); // a connect that cannot reach the robot gives up within seconds
    }
    waitForControllerAction();
    if (m_calibration) {
        closeCalibration();
        m_calibration.reset();
    }
    if (m_worker) {
        m_worker->stop();
        if (auto* s = vlmSession()) {
            s->cancel();
        }
        m_worker->wait();
    }
}

bool ConsoleSession::loadScene(const QString& scene) {
    if (isRunning()) {
        m_window.showError(tr("A task is running; stop it before loading another scene."));
        return false;
    }
    if (m_calibration && m_calibration->isVisible()) {
        m_calibration->close(); // its work holds the old rig's devices
    }
    if (m_rigBuild) {
        m_window.showError(tr("The console is still connecting to the robot; wait until the "
                              "robot panel says how it went."));
        return false;
    }
    const robot::RigConfig config = rigConfigOf(m_settings, scene);
    // The simulator alone is built here; a UR, a real camera or a detector server is reached on
    // a thread of its own, so the GUI thread never waits on the network or a device.
    if (config.robot != "ur" && config.camera == "sim" && config.detector == "sim") {
        BuiltRig built;
        built.build(config);
        adoptRig(built);
        return built.rig != nullptr;
    }
    // A UR: the old rig lets go of the controller first, the new one connects on a thread of
    // its own, and the panel shows how far it got.
    waitForControllerAction();
    m_worker.reset();
    m_modules.reset();
    m_robot.reset();
    m_rig.reset();
    if (m_controllerTimer) {
        m_controllerTimer->stop();
    }
    widgets::RobotStatusView* status = m_window.robotStatus();
    if (config.robot == "ur") {
        status->setControllerShown(true);
        status->setRobot(tr("UR5 at %1").arg(QString::fromStdString(config.robotAddress)),
                         tr("connecting…"));
        status->controllerPanel()->setConnectSteps(
            {tr("connecting to %1 (dashboard %2, RTDE %3, ...)")
                 .arg(QString::fromStdString(config.robotAddress))
                 .arg(29999 + config.robotPortOffset)
                 .arg(30004 + config.robotPortOffset)},
            true);
        status->controllerPanel()->setStatus({});
        m_window.setStatusText(
            tr("Connecting to the UR at %1…").arg(QString::fromStdString(config.robotAddress)));
    } else {
        m_window.setStatusText(tr("Opening the camera and asking the detector for a first look…"));
    }
    auto built = std::make_shared<BuiltRig>();
    m_rigBuild.reset(QThread::create([built, config] { built->build(config); }));
    connect(m_rigBuild.get(), &QThread::finished, this, [this, built] {
        m_rigBuild->wait();
        m_rigBuild.reset();
        adoptRig(*built);
    });
    m_rigBuild->start();
    return true;
}

void ConsoleSession::adoptRig(BuiltRig& built) {
    ur::UrRobot* ur = nullptr;
    if (!built.rig) {
        m_window.showError(built.error);
        if (!m_rig) { // a UR that could not be connected: the panel says how far it got
            m_window.robotStatus()->setRobot(tr("none"), tr("not connected"));
            m_window.robotStatus()->controllerPanel()->setConnectSteps(
                built.error.split(QLatin1Char('\n'), Qt::SkipEmptyParts), false);
        }
        m_window.setStatusText(tr("No rig: the banner says why."));
        return;
    }
    waitForControllerAction();
    m_worker.reset();
    m_modules.reset();
    m_robot.reset();
    m_rig = std::move(built.rig);
    connectRig();
    ur = controller();
    widgets::RobotStatusView* status = m_window.robotStatus();
    status->setControllerShown(ur != nullptr);
    if (ur) {
        QStringList lines;
        for (const ur::ConnectStep& step : ur->connectReport().steps) {
            lines << QStringLiteral("%1: %2").arg(QString::fromStdString(step.what),
                                                  QString::fromStdString(step.detail));
        }
        status->controllerPanel()->setConnectSteps(lines, true);
        status->controllerPanel()->setSpeedSlider(m_settings.robotSpeed);
        if (!m_controllerTimer) {
            m_controllerTimer = new QTimer(this);
            m_controllerTimer->setInterval(100);
            connect(m_controllerTimer, &QTimer::timeout, this, &ConsoleSession::refreshController);
        }
        m_controllerTimer->start();
        refreshController();
        m_window.setStatusText(
            tr("Connected to %1.").arg(QString::fromStdString(ur->description())));
    } else if (m_controllerTimer) {
        m_controllerTimer->stop();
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

ur::UrRobot* ConsoleSession::controller() const {
    return m_rig ? dynamic_cast<ur::UrRobot*>(&m_rig->robot()) : nullptr;
}

void ConsoleSession::refreshController() {
    ur::UrRobot* ur = controller();
    if (!ur) {
        return;
    }
    const ur::RtdeState s = ur->controllerState();
    widgets::ControllerStatus c;
    c.connected = s.sequence > 0;
    c.robotMode = QString::fromStdString(ur::nameOf(s.robotMode));
    c.safetyMode = QString::fromStdString(ur::nameOf(s.safetyMode));
    c.safetyNormal =
        s.safetyMode == ur::SafetyMode::Normal || s.safetyMode == ur::SafetyMode::Reduced;
    c.protectiveStop = s.safetyMode == ur::SafetyMode::ProtectiveStop;
    c.runtimeState = QString::fromStdString(ur::nameOf(s.runtimeState));
    for (const std::string& n : ur::robotStatusNames(s.robotStatusBits)) {
        c.robotBits << QString::fromStdString(n);
    }
    for (const std::string& n : ur::safetyStatusNames(s.safetyStatusBits)) {
        c.safetyBits << QString::fromStdString(n);
    }
    c.speedScaling = s.speedScaling;
    c.targetSpeedFraction = s.targetSpeedFraction;
    if (s.sequence > 0) {
        c.packetAgeMs =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s.received)
                .count();
    }
    c.fault = QString::fromStdString(ur->rtdeFault());
    for (const std::string& m : ur->controllerMessages()) {
        c.messages << QString::fromStdString(m);
    }
    m_window.robotStatus()->controllerPanel()->setStatus(c);
    m_window.robotStatus()->setRobot(
        QString::fromStdString(ur->description()),
        !c.fault.isEmpty()  ? tr("lost: %1").arg(c.fault)
        : ur->isConnected() ? (ur::safeToMove(s.robotMode, s.safetyMode)
                                   ? tr("connected, ready to move")
                                   : tr("connected, not ready to move (robot %1, safety %2)")
                                         .arg(c.robotMode, c.safetyMode))
                            : tr("not connected"));
}

void ConsoleSession::controllerAction(const QString& what,
                                      std::function<std::string(ur::UrRobot&)> body) {
    ur::UrRobot* ur = controller();
    widgets::ControllerPanel* panel = m_window.robotStatus()->controllerPanel();
    if (!ur) {
        return;
    }
    if (m_controllerAction) {
        m_window.setStatusText(tr("The last action on the controller is still on its way."));
        return;
    }
    panel->setBusy(true);
    panel->setActionResult(tr("%1…").arg(what));
    auto answer = std::make_shared<QString>();
    m_controllerAction.reset(QThread::create([ur, body = std::move(body), answer, what] {
        try {
            *answer = QStringLiteral("%1: %2").arg(what, QString::fromStdString(body(*ur)));
        } catch (const std::exception& e) {
            *answer = ConsoleSession::tr("%1 failed: %2").arg(what, QString::fromUtf8(e.what()));
        }
    }));
    connect(m_controllerAction.get(), &QThread::finished, this, [this, answer] {
        m_controllerAction->wait();
        m_controllerAction.reset();
        widgets::ControllerPanel* p = m_window.robotStatus()->controllerPanel();
        p->setBusy(false);
        p->setActionResult(*answer);
        refreshController();
    });
    m_controllerAction->start();
}

void ConsoleSession::waitForControllerAction() {
    if (m_controllerAction) {
        m_controllerAction->wait(); // a dashboard command answers within a second or fails
        m_controllerAction.reset();
        m_window.robotStatus()->controllerPanel()->setBusy(false);
    }
}

const sim::Scene* ConsoleSession::scene() const {
    return m_rig && m_rig->simulation() ? &m_rig->simulation()->scene() : nullptr;
}

void ConsoleSession::connectRig() {
    m_robot = std::make_unique<RobotTap>(m_rig->robot());
    robot::Simulation* simulation = m_rig->simulation();
    auto view = m_view3d;
    // On the loop's thread, the only one that moves the arm during a run. The newest state
    // wins: the loop's thread keeps only the newest (with the 3D view's shapes taken from the
    // world as it is then, at most about 30 times a second, and always at a primitive's end),
    // and queues one delivery at a time to the GUI thread, which takes whatever is newest.
    struct Relay {
        std::mutex mutex;
        ArmState state;
        QString held;
        std::shared_ptr<std::vector<sim::ScenePart>> parts;
        bool queued = false;
        std::chrono::steady_clock::time_point lastParts;
    };
    auto relay = std::make_shared<Relay>();
    std::shared_ptr<sim::SceneNodeCache> cache = m_sceneCache;
    widgets::ConsoleModel* model = m_window.model();
    auto publish = [this, relay, simulation, view, cache, model](const ArmState& s, bool final) {
        const auto now = std::chrono::steady_clock::now();
        std::shared_ptr<std::vector<sim::ScenePart>> parts;
        bool due = false;
        {
            std::lock_guard lock(relay->mutex);
            due = now - relay->lastParts > std::chrono::milliseconds(33);
        }
        // What the simulator holds true is asked at most 30 times a second too, outside the
        // relay's lock: on an emulated UR it is a round trip to the scene port, and this runs
        // on the RTDE reader's thread at 500 Hz.
        std::optional<QString> held;
        if (simulation && (final || due)) {
            parts = std::make_shared<std::vector<sim::ScenePart>>(simulation->sceneParts(s));
            held = QString::fromStdString(simulation->heldInTruth());
        }
        std::lock_guard lock(relay->mutex);
        relay->state = s;
        if (held) {
            relay->held = *held;
        }
        if (parts) {
            relay->parts = std::move(parts);
            relay->lastParts = now;
        }
        if (relay->queued) {
            return; // the delivery on its way takes this newest state
        }
        relay->queued = true;
        // The session is the context: a delivery still queued when the session goes is
        // dropped with it (the cache it updates is the session's).
        QMetaObject::invokeMethod(
            this,
            [relay, view, cache, model] {
                ArmState state;
                QString held;
                std::shared_ptr<std::vector<sim::ScenePart>> shapes;
                {
                    std::lock_guard lock(relay->mutex);
                    state = relay->state;
                    held = relay->held;
                    shapes = std::move(relay->parts);
                    relay->queued = false;
                }
                model->setArmState(state, held);
                if (shapes && !shapes->empty()) {
                    changeScene(view, [cache, shapes] { cache->update(*shapes); });
                }
            },
            Qt::QueuedConnection);
    };
    m_rig->robot().setStateObserver([publish](const ArmState& s) { publish(s, false); });
    m_robot->afterPrimitive = [publish, r = &m_rig->robot()] {
        publish(r->state(), true);
    };
    if (simulation) {
        changeScene(m_view3d,
                    [cache = m_sceneCache, parts = simulation->sceneParts(m_rig->robot().state())] {
                        cache->update(parts);
                    });
    }
    if (controller()) {
        m_window.robotStatus()->setSpeedText(tr("the controller's speed slider (below)"));
    } else {
        m_window.robotStatus()->setRobot(QString::fromStdString(m_robot->description()),
                                         simulation ? tr("simulated, connected") : tr("connected"));
        m_window.robotStatus()->setSpeed(m_settings.timeScale);
    }
    m_window.model()->setArmState(m_rig->robot().state(), QString());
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
    const auto* network =
        m_rig ? dynamic_cast<const detect::NetworkDetector*>(&m_rig->detector()) : nullptr;
    if (!network) {
        m_window.showDetectorInfo({}, {});
        return;
    }
    const detect::DetectorExchange e = network->lastExchange();
    if (e.server.empty()) {
        m_window.showDetectorInfo(
            tr("%1: not asked yet").arg(QString::fromStdString(network->description())), {});
        return;
    }
    QString text = tr("%1: %n instance(s) in %2 ms", nullptr, static_cast<int>(e.detections.size()))
                       .arg(QString::fromStdString(e.server))
                       .arg(static_cast<int>(std::lround(e.seconds * 1000)));
    if (!e.report.notes.empty()) {
        text += tr("; %1").arg(QString::fromStdString(e.report.notes.back()));
    }
    QStringList details;
    details << tr("Prompt: %1").arg(QString::fromStdString(e.prompt));
    for (const std::string& n : e.report.notes) {
        details << QString::fromStdString(n);
    }
    details << tr("Answer: %1").arg(QString::fromStdString(e.answer.substr(0, 2000)));
    m_window.showDetectorInfo(text, details);
}

void ConsoleSession::applySettings(const widgets::ConsoleSettings& settings) {
    const bool rigChanged =
        settings.scene != m_settings.scene || settings.camera != m_settings.camera ||
        settings.cameraDevice != m_settings.cameraDevice ||
        settings.calibrationFile != m_settings.calibrationFile ||
        settings.detector != m_settings.detector ||
        settings.detectorUrl != m_settings.detectorUrl ||
        settings.detectorModel != m_settings.detectorModel ||
        settings.detectorGrounding != m_settings.detectorGrounding ||
        settings.detectorKeyEnv != m_settings.detectorKeyEnv ||
        settings.boxThreshold != m_settings.boxThreshold ||
        settings.textThreshold != m_settings.textThreshold || settings.robot != m_settings.robot ||
        settings.robotAddress != m_settings.robotAddress ||
        settings.robotPortOffset != m_settings.robotPortOffset ||
        settings.robotPowerOn != m_settings.robotPowerOn ||
        settings.perceptionNoise != m_settings.perceptionNoise ||
        settings.failureProfile != m_settings.failureProfile;
    const bool worldChanged = settings.timeScale != m_settings.timeScale ||
                              settings.failureRate != m_settings.failureRate;
    m_settings = settings;
    if (isRunning()) {
        m_window.setStatusText(tr("The new settings apply from the next run."));
        return;
    }
    if (rigChanged) {
        loadScene(settings.scene);
    } else if (worldChanged && m_rig && m_rig->simulation() &&
               m_rig->simulation()->simulatedArm()) {
        // The world as it is now, with the arm at the new speed and failure rate.
        sim::SimulatedArm& arm = *m_rig->simulation()->simulatedArm();
        sim::SimulatedArmOptions options = arm.options();
        options.timeScale = settings.timeScale;
        options.graspFailureRate = settings.failureRate;
        options.openFailureRate = settings.failureRate;
        arm.setOptions(options);
        m_window.robotStatus()->setSpeed(settings.timeScale);
    }
}

bool ConsoleSession::isRunning() const {
    return m_worker && m_worker->isRunning();
}

bool ConsoleSession::waitForFinish(unsigned long ms) {
    return !m_worker || m_worker->wait(ms);
}

int ConsoleSession::primitivesExecuted() const {
    return m_robot ? m_robot->executed.load() : 0;
}

bool ConsoleSession::goalReachedInTruth() const {
    return m_rig && m_rig->simulation() && m_rig->simulation()->goalReached();
}

vlm::VlmSession* ConsoleSession::vlmSession() {
    return m_modules ? m_modules->session() : nullptr;
}

void ConsoleSession::run(const QString& goal) {
    if (m_calibration && m_calibration->isVisible()) {
        m_calibration->close(); // the board leaves the simulated camera's images
    }
    if (m_worker && m_worker->isRunning()) {
        if (!m_worker->wait(2000)) {
            m_window.showError(tr("The last run is still ending; try again in a moment."));
            return;
        }
    }
    if (m_rigBuild) {
        m_window.showError(tr("The console is still connecting to the robot; run once the "
                              "robot panel says it is connected."));
        return;
    }
    if (!m_rig) {
        m_window.showError(tr("No rig to run on: the robot and camera in Settings could not be "
                              "built (the banner said why). Choose the simulated robot and "
                              "camera, or fix the scene."));
        return;
    }
    if (auto problem = robot::rigProblem(rigConfigOf(
            m_settings, scene() ? QString::fromStdString(scene()->file) : m_settings.scene))) {
        m_window.showError(tr("The settings describe a rig this build cannot drive: %1.")
                               .arg(QString::fromStdString(*problem)));
        return;
    }
    if (const QString problem = m_settings.vlmProblem(); !problem.isEmpty()) {
        m_window.showError(
            tr("The VLM backends cannot run: %1 (%2). Or choose the offline "
               "backends in Settings.")
                .arg(problem, QString::fromStdString(m_settings.backends.describe())));
        return;
    }
    m_worker.reset();
    m_recorder.reset();
    m_client = std::make_unique<vlm::ChatClient>(m_settings.endpoint());
    m_prompts = std::make_unique<vlm::PromptLibrary>(vlm::builtInPromptDir(),
                                                     m_settings.promptDir.toStdString());
    ModuleOptions options;
    options.graphFormat = m_settings.graphFormat;
    options.offlinePlanner.maxRepeatedFailures = m_settings.giveUpAfter;
    try {
        m_modules = std::make_unique<ModuleStack>(
            m_settings.backends, KnowledgeBase::builtIn(),
            scene() ? std::map<std::string, FormalGoal>{{scene()->goal, scene()->formalGoal}}
                    : std::map<std::string, FormalGoal>{},
            m_client.get(), m_prompts.get(), options);
    } catch (const std::exception& e) {
        m_window.showError(QString::fromUtf8(e.what()));
        return;
    }
    LoopParts parts{&m_rig->camera(), &m_rig->detector(), nullptr, nullptr,
                    nullptr,          m_robot.get(),      &m_gate, {},
                    &m_corrections};
    m_modules->fill(parts);
    parts.twin = m_twin.get();
    LoopConfig config;
    config.maxSteps = m_settings.maxSteps;
    m_modules->adjust(config);
    m_worker = std::make_unique<LoopWorker>(parts, config);
    widgets::ConsoleModel* model = m_window.model();
    connect(m_worker.get(), &LoopWorker::frameCaptured, model, &widgets::ConsoleModel::setFrame);
    connect(m_worker.get(), &LoopWorker::frameCaptured, this,
            &ConsoleSession::showDetectorExchange);
    // The scene graph panel shows what the loop believes: remembered objects drawn apart.
    connect(m_worker.get(), &LoopWorker::graphBelieved, model,
            &widgets::ConsoleModel::setPerceived);
    connect(m_worker.get(), &LoopWorker::planUpdated, model, &widgets::ConsoleModel::setPlan);
    connect(m_worker.get(), &LoopWorker::stepProposed, model, &widgets::ConsoleModel::setProposal);
    connect(m_worker.get(), &LoopWorker::stepExecuted, model, &widgets::ConsoleModel::addExecuted);
    connect(m_worker.get(), &LoopWorker::finished, this, &ConsoleSession::onFinished);

    if (!m_settings.sessionDir.isEmpty()) {
        const QString folder =
            QDir(m_settings.sessionDir)
                .filePath(QDateTime::currentDateTime().toString(QStringLiteral("yyyyMMdd-HHmmss")) +
                          QLatin1Char('-') +
                          QString::fromStdString(scene() ? scene()->name : std::string("rig")));
        try {
            m_recorder = std::make_unique<session::SessionWriter>(folder.toStdString());
            m_recorder->scene(
                {scene() ? scene()->name : std::string(), scene() ? scene()->file : std::string(),
                 std::nullopt, m_settings.failureRate, m_settings.backends.describe(),
                 m_rig->describe(),
                 m_rig->simulation() ? sim::toJson(m_rig->simulation()->simulatedCamera().noise())
                                     : nlohmann::json(),
                 m_rig->simulation() && m_rig->simulation()->simulatedArm()
                     ? sim::toJson(sim::loadFailureProfile(m_settings.failureProfile.toStdString()))
                     : nlohmann::json()});
            m_worker->addObserver(m_recorder.get());
            m_lastSession = folder.toStdString();
        } catch (const std::exception& e) {
            m_window.showError(tr("The session cannot be recorded (%1); the run goes on "
                                  "unrecorded. Choose another session folder in Settings.")
                                   .arg(QString::fromUtf8(e.what())));
            m_recorder.reset();
        }
    }
    if (vlm::VlmSession* s = m_modules->session()) {
        const double promptPrice = m_settings.promptPricePerMillion / 1e6;
        const double completionPrice = m_settings.completionPricePerMillion / 1e6;
        s->setCallStartObserver([model](const std::string& module) {
            const QString m = QString::fromStdString(module);
            QMetaObject::invokeMethod(
                model, [model, m] { model->setVlmInFlight(m); }, Qt::QueuedConnection);
        });
        session::SessionWriter* recorder = m_recorder.get();
        s->setCallObserver(
            [this, model, recorder, promptPrice, completionPrice](const vlm::VlmCall& c) {
                if (recorder) {
                    recorder->vlmCall(c);
                }
                const long calls = ++m_vlmCalls;
                const long p = m_promptTokens += c.usage.prompt;
                const long q = m_completionTokens += c.usage.completion;
                const double cost = p * promptPrice + q * completionPrice;
                QMetaObject::invokeMethod(
                    model,
                    [model, calls, p, q, cost] {
                        model->setVlmIdle();
                        model->setVlmUsage(calls, p, q, cost);
                    },
                    Qt::QueuedConnection);
            });
    }
    m_gate.setMode(m_window.approvalMode());
    m_gate.setMarkedObjects(model->markedObjects());
    m_gate.setPaused(m_window.isPaused());
    m_corrections.set(model->corrections());
    m_window.clearBanner();
    m_window.setRunning(true);
    m_window.setStatusText(tr("Running \"%1\" with %2")
                               .arg(goal, QString::fromStdString(m_settings.backends.describe())));
    qCInfo(lcConsole, "run of \"%s\" with %s, approval mode %s", qUtf8Printable(goal),
           m_settings.backends.describe().c_str(),
           qUtf8Printable(widgets::MainWindow::modeName(m_window.approvalMode())));
    m_worker->start(goal);
}

void ConsoleSession::stop() {
    if (m_worker) {
        m_worker->stop(); // the loop's flag and the robot's own stop, straight away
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
    // Not modal: Stop (Esc, the toolbar, the approval panel) stays reachable while it is open.
    auto* dialog = new widgets::SettingsDialog(m_settings, &m_window);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    dialog->setModal(false);
    connect(dialog, &QDialog::accepted, this, [this, dialog] {
        const widgets::ConsoleSettings s = dialog->settings();
        QSettings store;
        s.save(store);
        const bool languageChanged = s.language != m_settings.language;
        applySettings(s);
        if (languageChanged) {
            m_window.showHint(tr("The language changes at the next start of the console."));
        } else if (s.backends.usesVlm() && !s.vlmProblem().isEmpty()) {
            m_window.showError(
                tr("The VLM modules are chosen but cannot run yet: %1.").arg(s.vlmProblem()));
        }
    });
    dialog->show();
}

void ConsoleSession::editPrompts() {
    if (m_settings.promptDir.isEmpty()) {
        m_window.showError(tr("No folder for your prompts is set; choose one in Settings."));
        return;
    }
    // Not modal, as above: prompts are edited while the loop runs, and Stop must stay at hand.
    auto* editor = new widgets::PromptEditor(QString::fromStdString(vlm::builtInPromptDir()),
                                             m_settings.promptDir, &m_window);
    editor->setAttribute(Qt::WA_DeleteOnClose);
    editor->setModal(false);
    editor->show();
}

void ConsoleSession::resetScene() {
    loadScene(scene() ? QString::fromStdString(scene()->file) : m_settings.scene);
}

void ConsoleSession::onFinished(const RunResult& result) {
    const bool truth = goalReachedInTruth();
    if (m_recorder && m_rig && m_rig->simulation()) {
        m_recorder->judged(truth); // after "finished": the loop's writer saw it before the relay
    }
    m_window.model()->finish(result);
    m_window.setStatusText(
        tr("Finished (%1) after %2 steps. The simulator's true state: the scene's goal is %3.")
            .arg(QString::fromStdString(std::string(nameOf(result.outcome))))
            .arg(result.steps)
            .arg(truth ? tr("reached") : tr("not reached")));
    emit runFinished(result);
}

namespace {

QImage annotatedBoard(const Frame& frame, const std::vector<cv::Point2f>& corners,
                      const camera::Board& board) {
    if (frame.rgb.empty())
        return {};
    cv::Mat out = frame.rgb.clone();
    if (!corners.empty())
        cv::drawChessboardCorners(out, cv::Size(board.cols, board.rows), corners, true);
    return QImage(out.data, out.cols, out.rows, static_cast<qsizetype>(out.step),
                  QImage::Format_RGB888)
        .copy();
}

} // namespace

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
    const camera::Board board;
    if (!m_calibration) {
        m_calibration = std::make_unique<widgets::CalibrationWizard>(
            tr("a chessboard of %1 x %2 inner corners (%3 x %4 squares of %5 mm)")
                .arg(board.cols)
                .arg(board.rows)
                .arg(board.cols + 1)
                .arg(board.rows + 1)
                .arg(board.square * 1000),
            &m_window);
        widgets::CalibrationWizard* w = m_calibration.get();
        connect(w, &QDialog::finished, this, [this] { closeCalibration(); });
        connect(w, &widgets::CalibrationWizard::stopRequested, this, [this] {
            m_calibrationStop = true;
            if (m_rig)
                m_rig->robot().stop(); // at once, from the GUI thread: stop is thread-safe
        });
        connect(w, &widgets::CalibrationWizard::removeRequested, this, [this](int index) {
            if (m_calibrationWork)
                return;
            m_calibrationSession->removeView(static_cast<std::size_t>(index));
            calibrationViewsChanged();
        });
        connect(w, &widgets::CalibrationWizard::captureRequested, this, [this] {
            auto session = m_calibrationSession;
            Robot& robot = m_rig->robot();
            Camera& cam = m_rig->camera();
            calibrationTask(tr("Capturing…"), [this, session, &robot, &cam] {
                const Frame frame = cam.capture();
                const auto tool = robot.toolPose();
                const std::string why = session->addView(frame, tool);
                const std::vector<cv::Point2f> corners =
                    why.empty() ? session->views().back().corners : std::vector<cv::Point2f>{};
                QString message = why.empty() ? tr("View %1 kept: the board's %2 corners found.")
                                                    .arg(session->views().size())
                                                    .arg(corners.size())
                                              : QString::fromStdString(why);
                if (why.empty() && !tool)
                    message += tr(" The robot gives no tool pose: this view serves the "
                                  "intrinsics only.");
                const QImage image = annotatedBoard(frame, corners, session->board());
                QMetaObject::invokeMethod(this, [this, image, message] {
                    if (m_calibration)
                        m_calibration->showView(image, message);
                });
            });
        });
        connect(w, &widgets::CalibrationWizard::moveRequested, this, [this] {
            auto session = m_calibrationSession;
            Robot& robot = m_rig->robot();
            Camera& cam = m_rig->camera();
            const Frame* last = m_window.model() ? &m_window.model()->frame().frame : nullptr;
            const Eigen::Isometry3d cameraPose =
                last ? last->cameraToBase : Eigen::Isometry3d::Identity();
            m_calibrationStop = false;
            calibrationTask(
                tr("Moving the arm through the proposed poses…"), [=, this, &robot, &cam] {
                    const auto poses =
                        camera::proposeBoardPoses(cameraPose, camera::boardLookAt(cameraPose), 20);
                    camera::runPoses(robot, cam, *session, poses, m_calibrationStop,
                                     [this](const camera::PoseRunProgress& p) {
                                         const QString message = QString::fromStdString(p.message);
                                         QMetaObject::invokeMethod(this, [this, message] {
                                             if (m_calibration) {
                                                 m_calibration->showView({}, message);
                                                 calibrationViewsChanged();
                                             }
                                         });
                                     });
                    robot.clearStop();
                });
        });
        connect(w, &widgets::CalibrationWizard::solveRequested, this,
                [this](bool distortion, bool handEye) {
                    auto session = m_calibrationSession;
                    auto result = std::make_shared<camera::Calibration>(camera::typicalD435());
                    result->rig = "the console's rig";
                    if (m_rig->simulation()) {
                        result->depth.reset(); // the simulated depth is registered already
                        result->depthToColour = Eigen::Isometry3d::Identity();
                    }
                    auto text = std::make_shared<QString>();
                    auto ok = std::make_shared<bool>(false);
                    calibrationTask(tr("Solving…"), [=, this] {
                        try {
                            const camera::CalibrationSession::Solved solved =
                                session->solveInto(*result, distortion, handEye);
                            const camera::IntrinsicsResult& k = solved.intrinsics;
                            QStringList lines;
                            lines << QStringLiteral(
                                         "intrinsics from %1 views: fx %2, fy %3, cx %4, cy %5; "
                                         "reprojection error %6 px")
                                         .arg(session->views().size())
                                         .arg(k.intrinsics.fx, 0, 'f', 2)
                                         .arg(k.intrinsics.fy, 0, 'f', 2)
                                         .arg(k.intrinsics.cx, 0, 'f', 2)
                                         .arg(k.intrinsics.cy, 0, 'f', 2)
                                         .arg(k.rmsPixels, 0, 'f', 3);
                            for (std::size_t i = 0; i < k.perViewPixels.size(); ++i)
                                lines << QStringLiteral("  view %1: %2 px")
                                             .arg(i + 1)
                                             .arg(k.perViewPixels[i], 0, 'f', 3);
                            if (solved.handEye) {
                                const camera::HandEyeResult& he = *solved.handEye;
                                const Eigen::Vector3d t = he.cameraToBase.translation();
                                lines << QStringLiteral("hand-eye (eye-to-hand, %1): the camera "
                                                        "at (%2, %3, %4) m in the base frame")
                                             .arg(QString::fromStdString(he.method))
                                             .arg(t.x(), 0, 'f', 4)
                                             .arg(t.y(), 0, 'f', 4)
                                             .arg(t.z(), 0, 'f', 4);
                                for (std::size_t i = 0; i < he.translationMm.size(); ++i) {
                                    const bool outlier =
                                        std::find(he.outliers.begin(), he.outliers.end(), i) !=
                                        he.outliers.end();
                                    lines << QStringLiteral("  pose %1: %2 mm, %3°%4")
                                                 .arg(i + 1)
                                                 .arg(he.translationMm[i], 0, 'f', 2)
                                                 .arg(he.rotationDeg[i], 0, 'f', 3)
                                                 .arg(outlier ? QStringLiteral(
                                                                    "  outlier: remove it or "
                                                                    "capture it again")
                                                              : QString());
                                }
                            }
                            *text = lines.join(QLatin1Char('\n'));
                            *ok = true;
                        } catch (const std::exception& e) {
                            *text = QString::fromStdString(e.what());
                        }
                        QMetaObject::invokeMethod(this, [this, text, ok, result] {
                            if (!m_calibration)
                                return;
                            m_calibration->setResult(*text, *ok);
                            if (*ok)
                                m_calibrationResult = result;
                        });
                    });
                });
        connect(w, &widgets::CalibrationWizard::saveRequested, this, [this](const QString& path) {
            if (!m_calibrationResult)
                return;
            if (!camera::writeCalibration(path.toStdString(), *m_calibrationResult)) {
                m_calibration->showView({}, tr("Could not write %1.").arg(path));
                return;
            }
            m_settings.calibrationFile = path;
            m_calibration->showView({}, tr("Saved %1: Settings › Camera and detector uses it "
                                           "from the next rig.")
                                            .arg(path));
        });
    }
    m_calibrationSession = std::make_shared<camera::CalibrationSession>(board);
    m_calibrationResult.reset();
    m_calibration->setViews({});
    m_calibration->setResult({}, false);
    Robot& robot = m_rig->robot();
    if (robot::Simulation* sim = m_rig->simulation()) {
        // The simulator draws the board where its gripper holds it.
        sim->simulatedCamera().setExtras([&robot, board] {
            const auto tool = robot.toolPose();
            return tool ? sim::boardBoxes(board, *tool * sim::boardOnTool(board))
                        : std::vector<sim::ExtraBox>{};
        });
    }
    const bool canMove = m_rig->simulation() && m_rig->simulation()->simulatedArm();
    m_calibration->setCanMove(
        canMove, canMove ? QString()
                         : tr("The console does not move this robot to poses: move it by hand "
                              "(freedrive) and capture each view."));
    m_calibration->show();
    m_calibration->raise();
}

void ConsoleSession::calibrationTask(const QString& what, std::function<void()> body) {
    if (m_calibrationWork || !m_calibration)
        return;
    m_calibration->setBusy(true, what);
    m_calibrationWork.reset(QThread::create([body = std::move(body)] {
        try {
            body();
        } catch (const std::exception& e) {
            qWarning("calibration: %s", e.what());
        }
    }));
    connect(m_calibrationWork.get(), &QThread::finished, this, [this] {
        m_calibrationWork->wait();
        m_calibrationWork.reset();
        if (m_calibration) {
            m_calibration->setBusy(false);
            calibrationViewsChanged();
        }
    });
    m_calibrationWork->start();
}

void ConsoleSession::calibrationViewsChanged() {
    if (!m_calibration || !m_calibrationSession)
        return;
    QStringList views;
    std::size_t i = 0;
    for (const camera::CalibrationView& v : m_calibrationSession->views()) {
        views << tr("view %1: %2 corners%3")
                     .arg(++i)
                     .arg(v.corners.size())
                     .arg(v.tool ? tr(", with the tool's pose") : QString());
    }
    m_calibration->setViews(views);
}

void ConsoleSession::closeCalibration() {
    m_calibrationStop = true;
    if (m_calibrationWork) {
        if (m_rig)
            m_rig->robot().stop();
        m_calibrationWork->wait();
        m_calibrationWork.reset();
        if (m_rig)
            m_rig->robot().clearStop();
    }
    if (m_rig) {
        if (robot::Simulation* sim = m_rig->simulation())
            sim->simulatedCamera().setExtras({});
    }
}

} // namespace evlm::console
