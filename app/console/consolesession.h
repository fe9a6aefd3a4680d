#pragma once

// The console's composition root at run time: the session owns the rig (robot/rig.h: the
// robot, camera and detector the settings describe, with the simulator's part when it is
// simulated) and the one job runner all slow work goes through, and hands the rest to rooms of
// their own: the run assembler (each run's modules, loop and recording), the controller
// presenter (a UR's panel), the calibration controller (the wizard) and the scene view
// presenter (the 3D view). Only this layer knows concrete robots and widgets together.

#include "engine/corrections.h"
#include "engine/loopworker.h"
#include "engine/operatorgate.h"
#include "widgets/consolesettings.h"

#include <QObject>

#include <memory>
#include <string>

namespace evlm {
class DigitalTwin;
}
namespace evlm::robot {
class Rig;
} // namespace evlm::robot
namespace evlm {
struct RigConfig;
}
namespace evlm::sim {
struct Scene;
}
namespace evlm::vlm {
class VlmSession;
}
namespace evlm::widgets {
class MainWindow;
}

namespace evlm::console {

struct AssembledRun;
struct BuiltRig;
class CalibrationController;
class ControllerPresenter;
class JobRunner;
class RobotTap;
class SceneViewPresenter;
struct VlmUsage;

/// The rig the settings describe, on `scene` (a shipped scene's name or a file), with a fresh
/// seed; perception noise only on the simulated camera.
RigConfig rigToBuild(const widgets::ConsoleSettings& settings, const QString& scene);

class ConsoleSession : public QObject {
    Q_OBJECT

public:
    ConsoleSession(widgets::MainWindow& window, widgets::ConsoleSettings settings,
                   QObject* parent = nullptr);
    ~ConsoleSession() override;

    /// Builds the rig the settings describe on a shipped scene's name or a scene file; on a
    /// problem the window says what and the old rig stays. Refused while a task runs. A UR, a
    /// real camera or a detector server is reached on the job runner (the GUI thread never
    /// waits on the network): the call returns once connecting has begun, the robot panel
    /// shows each step, and isConnecting() holds until the rig is there or the banner says why
    /// it is not.
    bool loadScene(const QString& scene);
    bool isConnecting() const { return m_connecting; }
    bool hasRig() const { return m_rig != nullptr; }
    /// The rig now driven; null while none could be built.
    robot::Rig* rig() const { return m_rig.get(); }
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
    void wireWindow();
    /// Lets go of the rig: the run, the robot tap, the controller panel and any job on it.
    void releaseRig();
    void adoptRig(BuiltRig& built);
    void showInitialView(const BuiltRig& built);
    /// Why a run cannot start now, for the banner; empty when it can.
    QString runProblem() const;
    void onFinished(const evlm::RunResult& result);

    widgets::MainWindow& m_window;
    widgets::ConsoleSettings m_settings;
    std::unique_ptr<JobRunner> m_jobs;
    OperatorGate m_gate;
    CorrectionList m_corrections;
    /// Previews every step on the twin of the perceived scene graph (the loop's thread).
    std::unique_ptr<DigitalTwin> m_twin;
    std::unique_ptr<SceneViewPresenter> m_sceneView;
    std::unique_ptr<ControllerPresenter> m_controller;
    std::unique_ptr<CalibrationController> m_calibration;
    std::shared_ptr<robot::Rig> m_rig;
    std::unique_ptr<RobotTap> m_robot;
    std::unique_ptr<AssembledRun> m_run;
    std::shared_ptr<VlmUsage> m_usage;
    bool m_connecting = false; ///< a rig being built on the job runner
    std::string m_lastSession;
};

} // namespace evlm::console
