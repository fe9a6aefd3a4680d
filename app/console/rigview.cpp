#include "app/console/rigview.h"

#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "robot/rig.h"
#include "robot/sim/renderer.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/scenenode.h"
#include "widgets/approvalpanel.h"
#include "widgets/mainwindow.h"
#include "widgets/sceneview3d.h"

#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>

namespace evlm::console {

RobotTap::RobotTap(std::shared_ptr<robot::Rig> rig)
    : ForwardingRobot(rig->robot())
    , m_rig(std::move(rig)) {}

PrimitiveResult RobotTap::execute(const PrimitiveRequest& r) {
    ++executed;
    PrimitiveResult result = m_inner.execute(r);
    if (afterPrimitive) {
        afterPrimitive();
    }
    return result;
}

void BuiltRig::build(const robot::RigConfig& config) {
    try {
        rig = robot::makeRig(config);
    } catch (const robot::RigError& e) {
        error = tr("The rig could not be built: %1. Pick a shipped scene and the simulated robot "
                   "in Settings, or fix the scene file (resources/scenes/README.md describes the "
                   "format), or the UR's address and port offset.")
                    .arg(QString::fromUtf8(e.what()).trimmed());
        return;
    } catch (const std::exception& e) {
        error = tr("The simulated camera could not start: %1").arg(QString::fromUtf8(e.what()));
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
        viewError = tr("The camera could not give a frame: %1").arg(QString::fromUtf8(e.what()));
    }
}

SceneViewPresenter::SceneViewPresenter(widgets::MainWindow& window, QObject* parent)
    : QObject(parent)
    , m_window(window)
    , m_scene(std::make_shared<sim::SceneNodeCache>())
    , m_preview(std::make_shared<sim::SceneNodeCache>()) {
    // The ghost arm is drawn see-through, after the scene it stands in.
    osg::StateSet* ghost = m_preview->root()->getOrCreateStateSet();
    ghost->setMode(GL_BLEND, osg::StateAttribute::ON);
    ghost->setRenderingHint(osg::StateSet::TRANSPARENT_BIN);
    osg::ref_ptr<osg::Group> scene = new osg::Group;
    scene->addChild(m_scene->root());
    scene->addChild(m_preview->root());
    window.setSceneViewFactory([view = m_view, scene]() -> QWidget* {
        auto* v = new widgets::SceneView3D;
        v->setScene(scene);
        *view = v;
        return v;
    });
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
                changeScene(
                    [cache = m_preview, parts = std::move(parts)] { cache->update(parts); });
            });
    connect(window.approvalPanel(), &widgets::ApprovalPanel::previewCleared, this,
            [this] { changeScene([cache = m_preview] { cache->update({}); }); });
}

SceneViewPresenter::~SceneViewPresenter() = default;

void SceneViewPresenter::changeScene(std::function<void()> change) {
    if (*m_view) {
        (*m_view)->post(std::move(change));
    } else {
        change();
    }
}

void SceneViewPresenter::show(robot::Rig& rig) {
    if (robot::Simulation* simulation = rig.simulation()) {
        changeScene([cache = m_scene, parts = simulation->sceneParts(rig.robot().state())] {
            cache->update(parts);
        });
    }
}

namespace {

/// The newest arm state on its way from the loop's (or the RTDE reader's) thread to the GUI
/// thread: one delivery queued at a time, which takes whatever is newest.
struct Relay {
    std::mutex mutex;
    ArmState state;
    QString held;
    std::shared_ptr<std::vector<sim::ScenePart>> parts;
    bool queued = false;
    std::chrono::steady_clock::time_point lastParts;
};

} // namespace

void SceneViewPresenter::relay(robot::Rig& rig, RobotTap& tap) {
    robot::Simulation* simulation = rig.simulation();
    auto relay = std::make_shared<Relay>();
    auto deliver = [relay, view = m_view, cache = m_scene, model = m_window.model()] {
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
            auto change = [cache, shapes] {
                cache->update(*shapes);
            };
            if (*view) {
                (*view)->post(change);
            } else {
                change();
            }
        }
    };
    auto publish = [this, relay, simulation, deliver](const ArmState& s, bool final) {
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
        // The presenter is the context: a delivery still queued when it goes is dropped with
        // it (the cache it updates is the presenter's).
        QMetaObject::invokeMethod(this, deliver, Qt::QueuedConnection);
    };
    rig.robot().setStateObserver([publish](const ArmState& s) { publish(s, false); });
    tap.afterPrimitive = [publish, r = &rig.robot()] {
        publish(r->state(), true);
    };
    show(rig);
    m_window.model()->setArmState(rig.robot().state(), QString());
}

DetectorLine DetectorLine::of(const Detector& detector) {
    const std::optional<DetectorDiagnostics> d = detector.diagnostics();
    if (!d) {
        return {};
    }
    if (!d->asked) {
        return {tr("%1: not asked yet").arg(QString::fromStdString(d->description)), {}};
    }
    QString text = tr("%1: %n instance(s) in %2 ms", nullptr, static_cast<int>(d->instances))
                       .arg(QString::fromStdString(d->server))
                       .arg(static_cast<int>(std::lround(d->seconds * 1000)));
    if (!d->notes.empty()) {
        text += tr("; %1").arg(QString::fromStdString(d->notes.back()));
    }
    QStringList details;
    details << tr("Prompt: %1").arg(QString::fromStdString(d->prompt));
    for (const std::string& n : d->notes) {
        details << QString::fromStdString(n);
    }
    details << tr("Answer: %1").arg(QString::fromStdString(d->answer));
    return {text, details};
}

} // namespace evlm::console
