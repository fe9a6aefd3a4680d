#pragma once

// What the console shows of a rig: the robot as the loop sees it (counted, its motion relayed),
// the rig as its builder left it (the devices and the first look), the 3D view's scene and the
// twin's ghost arm, and the detector's status line.

#include "engine/camera.h"
#include "engine/robot.h"
#include "engine/scenegraph.h"
#include "widgets/consolemodel.h"

#include <QCoreApplication>
#include <QObject>
#include <QPointer>
#include <QString>
#include <QStringList>

#include <atomic>
#include <functional>
#include <memory>

namespace evlm::robot {
class Rig;
} // namespace evlm::robot
namespace evlm {
struct RigConfig;
}
namespace evlm::sim {
class SceneNodeCache;
}
namespace evlm::widgets {
class MainWindow;
class SceneView3D;
} // namespace evlm::widgets

namespace evlm::console {

/// The robot as the loop sees it: the rig's robot, counted, with a hook after each primitive.
/// It holds a share of the rig, so the robot it forwards to lives as long as it does.
class RobotTap : public ForwardingRobot {
public:
    explicit RobotTap(std::shared_ptr<robot::Rig> rig);
    PrimitiveResult execute(const PrimitiveRequest& r) override;
    std::function<void()> afterPrimitive; ///< on the loop's thread, the world as it was left
    std::atomic<int> executed{0};

private:
    std::shared_ptr<robot::Rig> m_rig;
};

/// A rig as its builder left it: the devices and the first view of the scene, or why not.
struct BuiltRig {
    Q_DECLARE_TR_FUNCTIONS(BuiltRig)

public:
    std::unique_ptr<robot::Rig> rig;
    QString error;       ///< why the rig could not be built
    QString viewError;   ///< why the first frame could not be taken
    FrameSnapshot frame; ///< the first frame with its detections
    SceneGraph graph;    ///< what perception makes of it
    bool hasView = false;

    /// Builds the rig and takes the first look; on whichever thread calls it.
    void build(const RigConfig& config);
};

/// The 3D view's scene (the world and the arm) and the twin's ghost arm while a step waits
/// for approval.
class SceneViewPresenter : public QObject {
    Q_OBJECT

public:
    /// Gives the window its 3D view's factory and hears the approval panel's previews.
    explicit SceneViewPresenter(widgets::MainWindow& window, QObject* parent = nullptr);
    ~SceneViewPresenter() override;

    /// The arm's motion to the model and the 3D view: the newest state at most 30 times a
    /// second, always at a primitive's end. `tap` is the rig's robot as the loop drives it.
    void relay(robot::Rig& rig, RobotTap& tap);
    /// The rig's world, drawn at once.
    void show(robot::Rig& rig);

private:
    /// Changes the 3D view's scene graph where that is safe: on the view's render thread once
    /// the view shows it, at once before there is a view.
    void changeScene(std::function<void()> change);

    widgets::MainWindow& m_window;
    /// The 3D view once the window has made it (owned by its dock); shared with queued calls.
    std::shared_ptr<QPointer<widgets::SceneView3D>> m_view =
        std::make_shared<QPointer<widgets::SceneView3D>>();
    /// The 3D view's scene. Changed on the GUI thread until the view exists, then only on
    /// the view's render thread; shared with the changes on their way there.
    std::shared_ptr<sim::SceneNodeCache> m_scene;
    /// The twin's ghost arm (GUI thread only).
    std::shared_ptr<sim::SceneNodeCache> m_preview;
};

/// The line under the camera about a detector's last answer, and its details; empty for a
/// detector with nothing to tell.
struct DetectorLine {
    Q_DECLARE_TR_FUNCTIONS(DetectorLine)

public:
    QString summary;
    QStringList details;
    static DetectorLine of(const Detector& detector);
};

} // namespace evlm::console
