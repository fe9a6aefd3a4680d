#pragma once

// The console's composition root at run time: the rig (robot/rig.h: the robot, camera and
// detector the settings describe, with the simulator's part when it is simulated), each
// module's backend, the operator gate, the corrections and the loop's thread, wired to the main
// window. Only this layer knows concrete robots and widgets together.

#include "engine/corrections.h"
#include "engine/loopworker.h"
#include "engine/modulestack.h"
#include "engine/operatorgate.h"
#include "widgets/consolesettings.h"

#include <QObject>
#include <QPointer>

#include <atomic>
#include <functional>
#include <memory>

class QThread;
class QTimer;

namespace evlm {
namespace robot {
class Rig;
struct RigConfig;
} // namespace robot
namespace session {
class SessionWriter;
}
namespace ur {
class UrRobot;
}
namespace camera {
class CalibrationSession;
struct Calibration;
} // namespace camera
namespace sim {
struct Scene;
class SceneNodeCache;
} // namespace sim
namespace vlm {
class ChatClient;
class PromptLibrary;
} // namespace vlm
namespace widgets {
class CalibrationWizard;
class MainWindow;
class SceneView3D;
} // namespace widgets
} // namespace evlm

namespace evlm::console {

class RobotTap;
struct BuiltRig;

/// The console's settings as a rig description: the one place they map onto RigConfig.
robot::RigConfig rigConfigOf(const widgets::ConsoleSettings& settings, const QString& scene);

class ConsoleSession : public QObject {
    Q_OBJECT

public:
    ConsoleSession(widgets::MainWindow& window, widgets::ConsoleSettings settings,
                   QObject* parent = nullptr);
    ~ConsoleSession() override;

    /// Builds the rig the settings describe on a shipped scene's name or a scene file; on a
    /// problem the window says what and the old rig stays. Refused while a task runs. A UR is
    /// connected on a thread of its own (the GUI thread never waits on the network): the
    /// call returns once connecting has begun, the robot panel shows each step, and
    /// isConnecting() holds until the rig is there or the banner says why it is not.
    bool loadScene(const QString& scene);
    bool isConnecting() const { return m_rigBuild != nullptr; }
    bool hasRig() const { return m_rig != nullptr; }
    /// The UR behind the rig; null for the simulated arm.
    ur::UrRobot* controller() const;
    void applySettings(const widgets::ConsoleSettings& settings);
    const widgets::ConsoleSettings& settings() const { return m_settings; }

    bool isRunning() const;
    /// Blocks until the run's thread has ended (tests, shutdown).
    bool waitForFinish(unsigned long ms);
    /// Primitives the robot was asked to execute since the scene was loaded.
    int primitivesExecuted() const;
    /// The simulator's true state: whether the scene's goal holds now (never shown to the
    /// modules; the console reports it after a run).
    bool goalReachedInTruth() const;
    OperatorGate& gate() { return m_gate; }
    /// The simulated scene; null on a rig without a simulator.
    const sim::Scene* scene() const;
    /// The VLM session of the current run; null when all modules are offline.
    vlm::VlmSession* vlmSession();
    std::string lastSessionFolder() const { return m_lastSession; }

public slots:
    void run(const QString& goal);
    void stop();
    void setPaused(bool paused);
    void stepOnce();
    void decide(int serial, const evlm::Decision& decision);
    /// The operator's verdict on a step the validator could not tell.
    void answerQuestion(evlm::OperatorVerdict verdict);
    void setCorrections(const std::vector<evlm::GraphCorrection>& corrections);
    void setMarkedObjects(const std::set<std::string>& ids);
    void setApprovalMode(evlm::ApprovalMode mode);
    void cancelVlmCall();
    void resetScene();
    void editSettings();
    void editPrompts();
    /// The line under the camera about the network detector's last answer.
    void showDetectorExchange();
    /// Tools › Calibrate camera: the wizard, on the rig as it is (not while a task runs).
    void openCalibration();

signals:
    void runFinished(const evlm::RunResult& result);

private:
    void connectRig();
    void adoptRig(BuiltRig& built);
    void showInitialView(const BuiltRig& built);
    void refreshController();
    /// Runs a dashboard action of the UR's (power on, brake release, unlock) on its own
    /// thread; its answer goes to the panel. One at a time.
    void controllerAction(const QString& what, std::function<std::string(ur::UrRobot&)> body);
    void waitForControllerAction();
    void onFinished(const evlm::RunResult& result);
    /// Runs calibration work (moving, capturing, solving) on its own thread; one at a time.
    void calibrationTask(const QString& what, std::function<void()> body);
    void calibrationViewsChanged();
    void closeCalibration();

    widgets::MainWindow& m_window;
    /// The 3D view once the window has made it (owned by its dock); shared with queued calls.
    std::shared_ptr<QPointer<widgets::SceneView3D>> m_view3d =
        std::make_shared<QPointer<widgets::SceneView3D>>();
    /// The 3D view's scene. Changed on the GUI thread until the view exists, then only on the
    /// view's render thread (changeScene); shared with the changes on their way there.
    std::shared_ptr<sim::SceneNodeCache> m_sceneCache;
    /// The twin's ghost arm in the 3D view while a step waits for approval (GUI thread only).
    std::shared_ptr<sim::SceneNodeCache> m_previewCache;
    /// Previews every step on the twin of the perceived scene graph (the loop's thread).
    std::unique_ptr<DigitalTwin> m_twin;
    widgets::ConsoleSettings m_settings;
    std::unique_ptr<robot::Rig> m_rig;
    std::unique_ptr<RobotTap> m_robot;
    std::unique_ptr<QThread> m_rigBuild;         ///< a UR being connected
    std::unique_ptr<QThread> m_controllerAction; ///< a dashboard action on its way
    std::unique_ptr<widgets::CalibrationWizard> m_calibration;
    std::shared_ptr<camera::CalibrationSession> m_calibrationSession;
    std::shared_ptr<camera::Calibration> m_calibrationResult; ///< set once solved
    std::unique_ptr<QThread> m_calibrationWork;
    std::atomic<bool> m_calibrationStop{false};
    QTimer* m_controllerTimer = nullptr; ///< the controller panel's 10 Hz refresh
    OperatorGate m_gate;
    CorrectionList m_corrections;
    std::unique_ptr<vlm::ChatClient> m_client;
    std::unique_ptr<vlm::PromptLibrary> m_prompts;
    std::unique_ptr<ModuleStack> m_modules;
    std::unique_ptr<session::SessionWriter> m_recorder;
    std::unique_ptr<LoopWorker> m_worker;
    std::string m_lastSession;
    // VLM usage across runs, updated on the loop's thread.
    std::atomic<long> m_vlmCalls{0};
    std::atomic<long> m_promptTokens{0};
    std::atomic<long> m_completionTokens{0};
};

} // namespace evlm::console
