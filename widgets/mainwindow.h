#pragma once

// The console's main window: the goal bar, the dock panels (camera, scene graph, plan,
// feedback, step approval, robot, 3D scene), the status bar, and the banner for errors and
// hints. Its panels bind to one ConsoleModel (widgets/consolemodel.h), which the composition
// root (app/console) feeds from the loop, the gate, the VLM and the arm, and which also holds
// the operator's graph corrections with undo and redo and the marked objects. The window turns
// the operator's actions into signals, and restores its layout on the next start.

#include "engine/corrections.h"
#include "engine/loopworker.h"

#include <QMainWindow>

#include <functional>
#include <set>

class QComboBox;
class QElapsedTimer;
class QLabel;
class QPushButton;
class QTimer;
class QUndoStack;

namespace evlm::widgets {

class WindowLayouts;

class ApprovalPanel;
class VerdictQuestionPanel;
class CameraView;
class ConsoleModel;
class FeedbackView;
class PlanView;
class ResultsWindow;
class RobotStatusView;
class SceneGraphView;
class SessionPlayer;

class MainWindow : public QMainWindow {
    Q_OBJECT

public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    /// The model the panels show; feed it (on the GUI thread) rather than the panels.
    ConsoleModel* model() const { return m_model; }
    CameraView* cameraView() const { return m_camera; }
    SceneGraphView* graphView() const { return m_graph; }
    PlanView* planView() const { return m_plan; }
    FeedbackView* feedbackView() const { return m_feedback; }
    ApprovalPanel* approvalPanel() const { return m_approval; }
    VerdictQuestionPanel* questionPanel() const { return m_question; }
    RobotStatusView* robotStatus() const { return m_robot; }
    SessionPlayer* sessionPlayer() const { return m_player; }
    /// Opens a recorded session in the panels; refused while a task runs. False with the
    /// reason in the banner.
    bool openSession(const QString& folder);
    /// Opens a `bench tables` folder in the results window (shown); false with the reason in the
    /// banner. The window is kept and reused.
    bool openResults(const QString& folder);
    ResultsWindow* resultsWindow() const { return m_results; }
    /// Makes the 3D scene dock's content the first time the dock shows (the composition root
    /// knows the world). Until then no OpenGL widget exists: with one showing, Qt composes the
    /// whole window through OpenGL, which costs a machine without a GPU dearly.
    void setSceneViewFactory(std::function<QWidget*()> factory);
    /// The 3D view, or null while it has not been made.
    QWidget* sceneView() const;

    /// The scene's own goal, offered first in the goal box, and its name in the title.
    void setScene(const QString& name, const QString& goal);
    QString goalText() const;
    void setGoalText(const QString& goal);
    evlm::ApprovalMode approvalMode() const;
    void setApprovalMode(evlm::ApprovalMode mode);
    static QString modeName(evlm::ApprovalMode mode);

    /// true: a run begins (the model clears the last run's plan and steps); false: idle.
    void setRunning(bool running);
    bool isRunning() const;
    bool isPaused() const;

    /// A red banner with what went wrong and what to do; stays until closed or replaced.
    void showError(const QString& message);
    /// A blue banner; `button` (if given) runs `action`.
    void showHint(const QString& message, const QString& button = {},
                  std::function<void()> action = {});
    void clearBanner();
    QString bannerText() const;

    // Shorthands that feed the model.
    void showFrame(const evlm::FrameSnapshot& frame);
    /// The graph as perception made it; the views show it with the operator's corrections.
    void showPerceived(const evlm::SceneGraph& graph);
    void showPlan(const evlm::PlanSnapshot& plan);
    void showProposal(const evlm::StepProposal& proposal);
    void showAwaitingApproval(const evlm::StepProposal& proposal);
    void showHeldByPause(const evlm::StepProposal& proposal);
    void clearAwaitingApproval();
    void showExecuted(const evlm::StepRecord& record);
    void showFinished(const evlm::RunResult& result);
    void showArmState(const evlm::ArmState& state, const QString& held);
    void showVlmUsage(long calls, long promptTokens, long completionTokens, double cost);
    void showVlmInFlight(const QString& module);
    void showVlmIdle();
    /// The line under the camera about the detector's last answer (server, instances,
    /// latency, what the checks changed); the details (prompt, notes, raw answer) as its
    /// tooltip. Hidden when empty.
    void showDetectorInfo(const QString& summary, const QStringList& details);
    QString detectorInfo() const;
    void setStatusText(const QString& text);
    QString runStateText() const;
    /// How many proposals have waited for approval since the window opened.
    int approvalRequests() const;
    QString vlmText() const;

    const std::vector<evlm::GraphCorrection>& corrections() const;
    QUndoStack* undoStack() const;
    /// Adds a correction through the undo stack, as the graph panel does.
    void correct(const evlm::GraphCorrection& correction);
    const std::set<std::string>& markedObjects() const;

    void saveLayout() const;
    void restoreLayout();
    /// The default layout, the operator's saved ones and View › Layouts.
    WindowLayouts* layouts() const { return m_layouts; }

signals:
    void runRequested(const QString& goal);
    void pauseRequested(bool paused);
    void stepRequested();
    void stopRequested();
    void decisionMade(int serial, const evlm::Decision& decision);
    /// The operator's answer to the question the validator could not settle.
    void verdictAnswered(evlm::OperatorVerdict verdict);
    void approvalModeChanged(evlm::ApprovalMode mode);
    void cancelVlmRequested();
    void resetSceneRequested();
    void settingsRequested();
    void promptEditorRequested();
    void calibrationRequested();

protected:
    void closeEvent(QCloseEvent* event) override;
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    void createActions();
    void createDocks();
    void createStatusBar();
    void bindModel();
    void showQuestion();
    void onApprovalChanged();
    void onRunStateChanged();
    void onVlmChanged();
    void rememberGoal(const QString& goal);
    void updateActions();
    void showAbout();
    /// File › Open a recorded session…: a folder dialog whose choice opens in the panels.
    void chooseSession();
    /// File › Open benchmark results…: a folder dialog for a bench tables folder.
    void chooseResults();
    /// A folder dialog that is not modal and not the platform's own (Stop stays reachable, and
    /// tests find it by `name`); `chosen` gets the folder picked.
    void chooseFolder(const QString& title, const QString& name, const QString& start,
                      std::function<void(const QString&)> chosen);

    ResultsWindow* m_results = nullptr;
    CameraView* m_camera;
    SceneGraphView* m_graph;
    PlanView* m_plan;
    FeedbackView* m_feedback;
    ApprovalPanel* m_approval;
    VerdictQuestionPanel* m_question;
    RobotStatusView* m_robot;
    SessionPlayer* m_player;
    QDockWidget* m_playerDock = nullptr;
    QDockWidget* m_sceneDock = nullptr;
    WindowLayouts* m_layouts = nullptr;
    std::function<QWidget*()> m_sceneFactory;
    QWidget* m_sceneView = nullptr;
    QWidget* m_scenePlaceholder = nullptr;
    void makeSceneView();
    QDockWidget* m_approvalDock = nullptr;
    QComboBox* m_goal;
    QComboBox* m_mode;
    QAction* m_run;
    QAction* m_pause;
    QAction* m_step;
    QAction* m_stop;
    QLabel* m_banner;
    QPushButton* m_bannerButton;
    QPushButton* m_bannerClose;
    QWidget* m_bannerBox;
    std::function<void()> m_bannerAction;
    QLabel* m_modeLabel;
    QLabel* m_stateLabel;
    QLabel* m_stepsLabel;
    QLabel* m_vlmLabel;
    QLabel* m_inFlight;
    QPushButton* m_cancelVlm;
    QTimer* m_inFlightTimer;
    std::unique_ptr<QElapsedTimer> m_inFlightClock;
    QString m_inFlightModule;
    ConsoleModel* m_model;
    QLabel* m_detectorInfo = nullptr;
    int m_shownApproval = 0; ///< the serial of the proposal the approval panel shows
    QString m_sceneGoal;
};

} // namespace evlm::widgets
