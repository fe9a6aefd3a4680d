#include "widgets/mainwindow.h"

#include "widgets/approvalpanel.h"
#include "widgets/cameraview.h"
#include "widgets/consolemodel.h"
#include "widgets/feedbackview.h"
#include "widgets/graphview.h"
#include "widgets/planview.h"
#include "widgets/resultswindow.h"
#include "widgets/robotstatusview.h"
#include "widgets/sessionplayer.h"
#include "widgets/verdictquestion.h"
#include "widgets/windowlayouts.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFontMetrics>
#include <QHBoxLayout>
#include <QKeySequence>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QStatusBar>
#include <QTimer>
#include <QToolBar>
#include <QUndoStack>
#include <QVBoxLayout>

namespace evlm::widgets {

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent)
    , m_inFlightClock(std::make_unique<QElapsedTimer>()) {
    setObjectName(QStringLiteral("MainWindow"));
    setWindowTitle(tr("ExploreVLM Console"));
    resize(1440, 900);
    setDockNestingEnabled(true);
    m_model = new ConsoleModel(this);

    // The centre: the banner over the camera.
    auto* centre = new QWidget;
    auto* column = new QVBoxLayout(centre);
    column->setContentsMargins(0, 0, 0, 0);
    column->setSpacing(0);
    m_bannerBox = new QWidget;
    m_bannerBox->setObjectName(QStringLiteral("banner"));
    auto* bannerRow = new QHBoxLayout(m_bannerBox);
    m_banner = new QLabel;
    m_banner->setObjectName(QStringLiteral("bannerText"));
    m_banner->setWordWrap(true);
    m_banner->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_bannerButton = new QPushButton;
    m_bannerClose = new QPushButton(tr("Dismiss"));
    bannerRow->addWidget(m_banner, 1);
    bannerRow->addWidget(m_bannerButton);
    bannerRow->addWidget(m_bannerClose);
    m_bannerBox->hide();
    connect(m_bannerClose, &QPushButton::clicked, this, &MainWindow::clearBanner);
    connect(m_bannerButton, &QPushButton::clicked, this, [this] {
        if (m_bannerAction) {
            m_bannerAction();
        }
    });
    column->addWidget(m_bannerBox);
    m_camera = new CameraView;
    column->addWidget(m_camera, 1);
    m_detectorInfo = new QLabel;
    m_detectorInfo->setObjectName(QStringLiteral("detectorInfo"));
    m_detectorInfo->setWordWrap(true);
    m_detectorInfo->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_detectorInfo->hide();
    column->addWidget(m_detectorInfo);
    setCentralWidget(centre);

    m_graph = new SceneGraphView;
    m_plan = new PlanView;
    m_feedback = new FeedbackView;
    m_approval = new ApprovalPanel;
    m_question = new VerdictQuestionPanel;
    m_robot = new RobotStatusView;
    m_player = new SessionPlayer(*this);
    createActions();
    createDocks();
    createStatusBar();
    connect(m_graph, &SceneGraphView::correctionRequested, m_model, &ConsoleModel::correct);
    connect(m_graph, &SceneGraphView::markToggled, m_model, &ConsoleModel::toggleMark);
    bindModel();
    connect(m_approval, &ApprovalPanel::decided, this, &MainWindow::decisionMade);
    connect(m_approval, &ApprovalPanel::stopRequested, this, &MainWindow::stopRequested);
    connect(m_question, &VerdictQuestionPanel::answered, this, &MainWindow::verdictAnswered);
    restoreLayout();
    setRunning(false);
    setApprovalMode(ApprovalMode::EveryStep);
}

MainWindow::~MainWindow() = default;

void MainWindow::createActions() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    QAction* open =
        file->addAction(tr("&Open a recorded session…"), this, &MainWindow::chooseSession);
    open->setObjectName(QStringLiteral("actionOpenSession"));
    open->setShortcut(QKeySequence::Open);
    QAction* results =
        file->addAction(tr("Open &benchmark results…"), this, &MainWindow::chooseResults);
    results->setObjectName(QStringLiteral("actionOpenResults"));
    QAction* reset =
        file->addAction(tr("&Reset the scene"), this, &MainWindow::resetSceneRequested);
    reset->setObjectName(QStringLiteral("actionResetScene"));
    file->addSeparator();
    QAction* settings = file->addAction(tr("&Settings…"), this, &MainWindow::settingsRequested);
    settings->setObjectName(QStringLiteral("actionSettings"));
    settings->setShortcut(QKeySequence::Preferences);
    QAction* prompts = file->addAction(tr("&Prompts…"), this, &MainWindow::promptEditorRequested);
    prompts->setObjectName(QStringLiteral("actionPrompts"));
    file->addSeparator();
    QAction* quit = file->addAction(tr("&Quit"), qApp, &QApplication::closeAllWindows);
    quit->setShortcut(QKeySequence::Quit);
    quit->setObjectName(QStringLiteral("actionQuit"));

    QMenu* edit = menuBar()->addMenu(tr("&Edit"));
    QAction* undo = m_model->undoStack()->createUndoAction(this, tr("&Undo graph correction"));
    undo->setShortcut(QKeySequence::Undo);
    undo->setObjectName(QStringLiteral("actionUndo"));
    QAction* redo = m_model->undoStack()->createRedoAction(this, tr("&Redo graph correction"));
    redo->setShortcut(QKeySequence::Redo);
    redo->setObjectName(QStringLiteral("actionRedo"));
    edit->addAction(undo);
    edit->addAction(redo);

    QToolBar* bar = addToolBar(tr("Goal"));
    bar->setObjectName(QStringLiteral("goalBar"));
    bar->setMovable(false);
    bar->addWidget(new QLabel(tr("Goal: ")));
    m_goal = new QComboBox;
    m_goal->setObjectName(QStringLiteral("goalBox"));
    m_goal->setEditable(true);
    m_goal->setInsertPolicy(QComboBox::NoInsert);
    m_goal->setMinimumContentsLength(48);
    m_goal->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    m_goal->lineEdit()->setPlaceholderText(tr("Type the task, e.g. Put the fruits into the "
                                              "drawer containing only fruits"));
    m_goal->setToolTip(tr("The goal in plain words; earlier goals and the scene's own are in "
                          "the list"));
    bar->addWidget(m_goal);
    bar->addSeparator();
    m_mode = new QComboBox;
    m_mode->setObjectName(QStringLiteral("modeBox"));
    for (ApprovalMode m :
         {ApprovalMode::EveryStep, ApprovalMode::MarkedObjects, ApprovalMode::Autonomous}) {
        m_mode->addItem(modeName(m), static_cast<int>(m));
    }
    m_mode->setToolTip(tr("Approve every step: nothing moves until you approve it"));
    bar->addWidget(m_mode);
    connect(m_mode, &QComboBox::currentIndexChanged, this, [this] {
        const auto mode = approvalMode();
        m_modeLabel->setText(tr("Mode: %1").arg(modeName(mode)));
        m_modeLabel->setStyleSheet(mode == ApprovalMode::Autonomous
                                       ? QStringLiteral("background: #ffd9d9; padding: 2px 6px;")
                                       : QStringLiteral("background: #d9f0d9; padding: 2px 6px;"));
        m_robot->setMode(modeName(mode));
        emit approvalModeChanged(mode);
    });

    m_run = bar->addAction(tr("Run"));
    m_run->setObjectName(QStringLiteral("actionRun"));
    m_run->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
    m_run->setToolTip(tr("Run the task (Ctrl+R)"));
    connect(m_goal->lineEdit(), &QLineEdit::returnPressed, m_run, &QAction::trigger);
    connect(m_run, &QAction::triggered, this, [this] {
        const QString goal = goalText();
        if (goal.isEmpty()) {
            showError(tr("Type a goal first, or pick the scene's own from the list."));
            return;
        }
        emit runRequested(goal);
        // The history is written to disk after the run has started, not before it.
        QTimer::singleShot(0, this, [this, goal] { rememberGoal(goal); });
    });
    m_pause = bar->addAction(tr("Pause"));
    m_pause->setObjectName(QStringLiteral("actionPause"));
    m_pause->setCheckable(true);
    m_pause->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_P));
    m_pause->setToolTip(tr("Hold the next step until you resume (Ctrl+P)"));
    connect(m_pause, &QAction::toggled, this, [this](bool on) {
        updateActions();
        emit pauseRequested(on);
    });
    m_step = bar->addAction(tr("Step"));
    m_step->setObjectName(QStringLiteral("actionStep"));
    m_step->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_T));
    m_step->setToolTip(tr("While paused, let exactly one step run (Ctrl+T)"));
    connect(m_step, &QAction::triggered, this, &MainWindow::stepRequested);
    m_stop = bar->addAction(tr("Stop"));
    m_stop->setObjectName(QStringLiteral("actionStop"));
    m_stop->setShortcut(QKeySequence(Qt::Key_Escape));
    m_stop->setShortcutContext(Qt::ApplicationShortcut);
    m_stop->setToolTip(tr("Stop the robot and the run now (Esc). Not a safety function: the "
                          "pendant's emergency stop is."));
    connect(m_stop, &QAction::triggered, this, &MainWindow::stopRequested);

    QMenu* run = menuBar()->addMenu(tr("&Run"));
    run->addActions({m_run, m_pause, m_step, m_stop});
    run->addSeparator();
    run->addActions({m_approval->approveAction(), m_approval->editAction(),
                     m_approval->skipAction(), m_approval->insertAction()});
    addActions({m_approval->approveAction(), m_approval->editAction(), m_approval->skipAction(),
                m_approval->insertAction()});

    QMenu* tools = menuBar()->addMenu(tr("&Tools"));
    QAction* calibrate =
        tools->addAction(tr("&Calibrate camera…"), this, &MainWindow::calibrationRequested);
    calibrate->setObjectName(QStringLiteral("actionCalibrate"));
    calibrate->setToolTip(tr("The camera's intrinsics and its pose on the robot, with a "
                             "chessboard on the gripper"));
    QMenu* help = menuBar()->addMenu(tr("&Help"));
    QAction* about = help->addAction(tr("&About ExploreVLM Console"), this, &MainWindow::showAbout);
    about->setObjectName(QStringLiteral("actionAbout"));
}

void MainWindow::createDocks() {
    auto dock = [this](QWidget* w, const QString& title, const char* name, Qt::DockWidgetArea a) {
        auto* d = new QDockWidget(title, this);
        d->setObjectName(QLatin1String(name));
        d->setWidget(w);
        addDockWidget(a, d);
        return d;
    };
    QDockWidget* graph = dock(m_graph, tr("Scene graph"), "dockGraph", Qt::RightDockWidgetArea);
    // A UR's controller panel makes the robot panel tall: it scrolls in a short dock.
    auto* robotScroll = new QScrollArea;
    robotScroll->setWidget(m_robot);
    robotScroll->setWidgetResizable(true);
    robotScroll->setFrameShape(QFrame::NoFrame);
    QDockWidget* robot = dock(robotScroll, tr("Robot"), "dockRobot", Qt::RightDockWidgetArea);
    auto* placeholder = new QLabel(tr("The 3D view of the simulated world appears here."));
    placeholder->setAlignment(Qt::AlignCenter);
    // Painted means really on screen (a dock in a tab behind another still counts as visible).
    placeholder->installEventFilter(this);
    m_scenePlaceholder = placeholder;
    m_sceneDock = dock(placeholder, tr("3D scene"), "dockScene", Qt::RightDockWidgetArea);
    QDockWidget* plan = dock(m_plan, tr("Plan"), "dockPlan", Qt::LeftDockWidgetArea);
    // The question the validator cannot settle waits above the step approval, in the same dock.
    auto* approvalArea = new QWidget;
    auto* approvalLayout = new QVBoxLayout(approvalArea);
    approvalLayout->setContentsMargins(0, 0, 0, 0);
    approvalLayout->addWidget(m_question);
    approvalLayout->addWidget(m_approval, 1);
    m_approvalDock =
        dock(approvalArea, tr("Step approval"), "dockApproval", Qt::LeftDockWidgetArea);
    QDockWidget* feedback =
        dock(m_feedback, tr("Feedback"), "dockFeedback", Qt::BottomDockWidgetArea);
    m_playerDock = dock(m_player, tr("Recorded session"), "dockSession", Qt::BottomDockWidgetArea);
    m_layouts = new WindowLayouts(
        *this, {graph, robot, m_sceneDock, plan, m_approvalDock, feedback, m_playerDock});
    m_layouts->applyDefault();
    auto* view = new QMenu(tr("&View"), this);
    QMenu* layouts = view->addMenu(tr("&Layouts"));
    layouts->setObjectName(QStringLiteral("menuLayouts"));
    m_layouts->fillMenu(layouts);
    view->addSeparator();
    for (QDockWidget* d : findChildren<QDockWidget*>()) {
        view->addAction(d->toggleViewAction());
    }
    view->addSeparator();
    QAction* masks = view->addAction(tr("Camera: masks"));
    QAction* boxes = view->addAction(tr("Camera: boxes"));
    QAction* labels = view->addAction(tr("Camera: labels"));
    QAction* scores = view->addAction(tr("Camera: the detector's scores"));
    scores->setObjectName(QStringLiteral("actionShowScores"));
    for (QAction* a : {masks, boxes, labels, scores}) {
        a->setCheckable(true);
        a->setChecked(a != scores);
    }
    connect(scores, &QAction::toggled, m_camera, &CameraView::setShowScores);
    connect(masks, &QAction::toggled, m_camera, &CameraView::setShowMasks);
    connect(boxes, &QAction::toggled, m_camera, &CameraView::setShowBoxes);
    connect(labels, &QAction::toggled, m_camera, &CameraView::setShowLabels);
    view->addAction(tr("Camera: zoom in"), QKeySequence::ZoomIn, this,
                    [this] { m_camera->setZoom(m_camera->zoom() * 1.25); });
    view->addAction(tr("Camera: zoom out"), QKeySequence::ZoomOut, this,
                    [this] { m_camera->setZoom(m_camera->zoom() / 1.25); });
    view->addAction(tr("Camera: fit"), this, [this] { m_camera->setZoom(1.0); });
    menuBar()->insertMenu(menuBar()->actions().last(), view);
}

void MainWindow::createStatusBar() {
    m_modeLabel = new QLabel;
    m_modeLabel->setObjectName(QStringLiteral("modeLabel"));
    m_stateLabel = new QLabel(tr("Idle"));
    m_stateLabel->setObjectName(QStringLiteral("stateLabel"));
    m_stepsLabel = new QLabel(tr("Steps: 0"));
    m_vlmLabel = new QLabel(tr("VLM: no calls"));
    m_vlmLabel->setObjectName(QStringLiteral("vlmLabel"));
    m_inFlight = new QLabel;
    m_inFlight->setObjectName(QStringLiteral("vlmInFlight"));
    m_cancelVlm = new QPushButton(tr("Cancel call"));
    m_cancelVlm->setObjectName(QStringLiteral("cancelVlm"));
    m_inFlight->hide();
    m_cancelVlm->hide();
    connect(m_cancelVlm, &QPushButton::clicked, this, &MainWindow::cancelVlmRequested);
    m_inFlightTimer = new QTimer(this);
    m_inFlightTimer->setInterval(100);
    connect(m_inFlightTimer, &QTimer::timeout, this, [this] {
        m_inFlight->setText(tr("%1 call in flight: %2 s")
                                .arg(m_inFlightModule)
                                .arg(m_inFlightClock->elapsed() / 1000.0, 0, 'f', 1));
    });
    // Fixed sizes: a status label that could grow would re-lay the whole window at each text.
    const QFontMetrics fm(m_stateLabel->font());
    const int h = fm.height() + 6;
    m_inFlight->setFixedSize(
        fm.horizontalAdvance(QStringLiteral("reflection call in flight: 000.0 s ")), h);
    m_stateLabel->setFixedSize(
        fm.horizontalAdvance(QStringLiteral("Waiting for your approval of step 000 ")), h);
    m_stepsLabel->setFixedSize(fm.horizontalAdvance(QStringLiteral("Steps: 0000 ")), h);
    m_vlmLabel->setFixedSize(fm.horizontalAdvance(QStringLiteral(
                                 "VLM: 0000 calls, 0000000 + 000000 tokens, $000.0000 ")),
                             h);
    m_modeLabel->setFixedSize(
        fm.horizontalAdvance(QStringLiteral("Mode: Approve steps on marked objects ")), h);
    for (QLabel* l : {m_inFlight, m_stateLabel, m_stepsLabel, m_vlmLabel, m_modeLabel}) {
        l->setToolTip(QString());
        l->setTextInteractionFlags(Qt::NoTextInteraction);
    }
    statusBar()->addPermanentWidget(m_inFlight);
    statusBar()->addPermanentWidget(m_cancelVlm);
    statusBar()->addPermanentWidget(m_stateLabel);
    statusBar()->addPermanentWidget(m_stepsLabel);
    statusBar()->addPermanentWidget(m_vlmLabel);
    statusBar()->addPermanentWidget(m_modeLabel);
    statusBar()->showMessage(tr("Ready"));
}

void MainWindow::setSceneViewFactory(std::function<QWidget*()> factory) {
    m_sceneFactory = std::move(factory);
    if (m_scenePlaceholder && !m_scenePlaceholder->visibleRegion().isEmpty()) {
        makeSceneView();
    }
}

bool MainWindow::eventFilter(QObject* watched, QEvent* event) {
    if (watched == m_scenePlaceholder && event->type() == QEvent::Paint && m_sceneFactory) {
        QTimer::singleShot(0, this, &MainWindow::makeSceneView);
    }
    return QMainWindow::eventFilter(watched, event);
}

void MainWindow::makeSceneView() {
    if (m_sceneView || !m_sceneFactory) {
        return;
    }
    m_sceneView = m_sceneFactory();
    QWidget* old = m_sceneDock->widget();
    m_sceneDock->setWidget(m_sceneView);
    m_scenePlaceholder = nullptr;
    old->deleteLater();
}

QWidget* MainWindow::sceneView() const {
    return m_sceneView;
}

QString MainWindow::modeName(ApprovalMode mode) {
    switch (mode) {
    case ApprovalMode::EveryStep:
        return tr("Approve every step");
    case ApprovalMode::MarkedObjects:
        return tr("Approve steps on marked objects");
    case ApprovalMode::Autonomous:
        return tr("Autonomous");
    }
    return {};
}

void MainWindow::setScene(const QString& name, const QString& goal) {
    setWindowTitle(tr("ExploreVLM Console — %1").arg(name));
    m_sceneGoal = goal;
    QStringList history = QSettings().value(QStringLiteral("goals/history")).toStringList();
    m_goal->clear();
    if (!goal.isEmpty()) {
        m_goal->addItem(goal);
        m_goal->setItemData(0, tr("The scene's own goal"), Qt::ToolTipRole);
    }
    for (const QString& g : history) {
        if (g != goal) {
            m_goal->addItem(g);
        }
    }
    m_goal->setCurrentIndex(goal.isEmpty() ? -1 : 0);
}

QString MainWindow::goalText() const {
    return m_goal->currentText().trimmed();
}

void MainWindow::setGoalText(const QString& goal) {
    m_goal->setEditText(goal);
}

void MainWindow::rememberGoal(const QString& goal) {
    QSettings settings;
    QStringList history = settings.value(QStringLiteral("goals/history")).toStringList();
    history.removeAll(goal);
    history.prepend(goal);
    while (history.size() > 20) {
        history.removeLast();
    }
    settings.setValue(QStringLiteral("goals/history"), history);
    if (m_goal->findText(goal) < 0) {
        m_goal->addItem(goal);
    }
}

ApprovalMode MainWindow::approvalMode() const {
    return static_cast<ApprovalMode>(m_mode->currentData().toInt());
}

void MainWindow::setApprovalMode(ApprovalMode mode) {
    const int i = m_mode->findData(static_cast<int>(mode));
    if (i == m_mode->currentIndex()) {
        emit m_mode->currentIndexChanged(i); // refresh the labels
    } else {
        m_mode->setCurrentIndex(i);
    }
}

bool MainWindow::isPaused() const {
    return m_pause->isChecked();
}

void MainWindow::setRunning(bool running) {
    if (running) {
        m_model->beginRun();
    } else if (isRunning()) {
        m_model->setIdle();
    }
    updateActions();
}

bool MainWindow::isRunning() const {
    return m_model->runState() == ConsoleModel::RunState::Running;
}

int MainWindow::approvalRequests() const {
    return m_model->approvalRequests();
}

const std::vector<GraphCorrection>& MainWindow::corrections() const {
    return m_model->corrections();
}

QUndoStack* MainWindow::undoStack() const {
    return m_model->undoStack();
}

const std::set<std::string>& MainWindow::markedObjects() const {
    return m_model->markedObjects();
}

void MainWindow::updateActions() {
    const bool running = isRunning();
    m_run->setEnabled(!running);
    m_stop->setEnabled(running);
    m_pause->setEnabled(running);
    m_step->setEnabled(running && m_pause->isChecked());
    m_goal->setEnabled(!running);
}

void MainWindow::showError(const QString& message) {
    m_banner->setText(message);
    m_bannerBox->setStyleSheet(
        QStringLiteral("#banner { background: #f8d7da; } #bannerText { color: #58151c; }"));
    m_bannerButton->hide();
    m_bannerAction = {};
    m_bannerBox->show();
}

void MainWindow::showDetectorInfo(const QString& summary, const QStringList& details) {
    m_detectorInfo->setVisible(!summary.isEmpty());
    m_detectorInfo->setText(summary);
    m_detectorInfo->setToolTip(details.join(QLatin1Char('\n')));
}

QString MainWindow::detectorInfo() const {
    return m_detectorInfo->text();
}

void MainWindow::showHint(const QString& message, const QString& button,
                          std::function<void()> action) {
    m_banner->setText(message);
    m_bannerBox->setStyleSheet(
        QStringLiteral("#banner { background: #d7e8f8; } #bannerText { color: #102a43; }"));
    m_bannerButton->setText(button);
    m_bannerButton->setVisible(!button.isEmpty());
    m_bannerAction = std::move(action);
    m_bannerBox->show();
}

void MainWindow::clearBanner() {
    m_bannerBox->hide();
    m_banner->clear();
}

QString MainWindow::bannerText() const {
    return m_bannerBox->isVisible() ? m_banner->text() : QString();
}

void MainWindow::showFrame(const FrameSnapshot& frame) {
    m_model->setFrame(frame);
}

void MainWindow::showPerceived(const SceneGraph& graph) {
    m_model->setPerceived(graph);
}

void MainWindow::showPlan(const PlanSnapshot& plan) {
    m_model->setPlan(plan);
}

void MainWindow::showProposal(const StepProposal& proposal) {
    m_model->setProposal(proposal);
}

void MainWindow::showAwaitingApproval(const StepProposal& proposal) {
    m_model->setAwaitingApproval(proposal);
}

void MainWindow::showHeldByPause(const StepProposal& proposal) {
    m_model->setHeldByPause(proposal);
}

void MainWindow::clearAwaitingApproval() {
    m_model->clearAwaiting();
}

void MainWindow::showExecuted(const StepRecord& record) {
    m_model->addExecuted(record);
}

void MainWindow::showFinished(const RunResult& r) {
    m_model->finish(r);
}

void MainWindow::showQuestion() {
    const auto& q = m_model->question();
    if (!q) {
        m_question->clear();
        return;
    }
    // The camera's last frame around the objects the question is about.
    const cv::Mat& rgb = m_model->frame().frame.rgb;
    QImage frame;
    if (!rgb.empty() && rgb.type() == CV_8UC3) {
        frame = QImage(rgb.data, rgb.cols, rgb.rows, static_cast<qsizetype>(rgb.step),
                       QImage::Format_RGB888)
                    .copy();
    }
    std::vector<ImageBox> boxes;
    for (const std::string& id : q->objects) {
        if (const SceneNode* n = m_model->graph().node(id); n && n->box) {
            boxes.push_back(*n->box);
        }
    }
    m_question->ask(*q, cropAround(frame, boxes));
    m_approvalDock->show();
    m_approvalDock->raise();
}

void MainWindow::bindModel() {
    ConsoleModel* m = m_model;
    connect(m, &ConsoleModel::questionChanged, this, &MainWindow::showQuestion);
    connect(m, &ConsoleModel::frameChanged, this, [this, m] { m_camera->setFrame(m->frame()); });
    connect(m, &ConsoleModel::graphChanged, this, [this, m](bool newStep) {
        if (newStep) {
            m_graph->setGraph(m->graph());
        } else {
            m_graph->replaceGraph(m->graph());
        }
        m_camera->setGraph(m->graph());
    });
    connect(m, &ConsoleModel::planChanged, this, [this, m] {
        if (m->plan()) {
            m_plan->setPlan(*m->plan());
        } else {
            m_plan->clear();
        }
    });
    connect(m, &ConsoleModel::proposalChanged, this, [this, m] {
        if (m->proposal()) {
            m_plan->setCurrent(*m->proposal());
        }
    });
    connect(m, &ConsoleModel::approvalChanged, this, &MainWindow::onApprovalChanged);
    connect(m, &ConsoleModel::historyReset, this, [this] {
        m_feedback->clear();
        m_stepsLabel->setText(tr("Steps: %1").arg(0));
    });
    connect(m, &ConsoleModel::stepAdded, this, [this, m](const StepRecord& record) {
        m_feedback->addStep(record);
        m_stepsLabel->setText(tr("Steps: %1").arg(m->stepsRun()));
        if (isRunning() && !m->awaiting()) {
            m_stateLabel->setText(tr("Running"));
        }
    });
    connect(m, &ConsoleModel::runStateChanged, this, &MainWindow::onRunStateChanged);
    connect(m, &ConsoleModel::armStateChanged, this,
            [this, m] { m_robot->setState(m->armState(), m->heldObject()); });
    connect(m, &ConsoleModel::vlmChanged, this, &MainWindow::onVlmChanged);
    connect(m, &ConsoleModel::markedObjectsChanged, m_graph, &SceneGraphView::setMarkedObjects);
}

void MainWindow::onApprovalChanged() {
    const auto& awaiting = m_model->awaiting();
    if (awaiting) {
        if (awaiting->serial == m_shownApproval && m_approval->proposal()) {
            return; // already shown
        }
        m_shownApproval = awaiting->serial;
        m_approval->showProposal(*awaiting, m_model->graph());
        m_approvalDock->show();
        m_approvalDock->raise();
        m_stateLabel->setText(tr("Waiting for your approval of step %1").arg(awaiting->index));
        statusBar()->showMessage(tr("Step %1 waits: %2 — Approve (Ctrl+Return), Edit (Ctrl+E), "
                                    "Skip (Ctrl+K), Insert (Ctrl+I) or Stop (Esc)")
                                     .arg(awaiting->index)
                                     .arg(QString::fromStdString(toText(awaiting->step))));
        QApplication::alert(this);
        return;
    }
    m_shownApproval = 0;
    m_approval->clearProposal();
    if (const auto& held = m_model->heldByPause()) {
        m_stateLabel->setText(tr("Paused before step %1").arg(held->index));
        statusBar()->showMessage(
            tr("Paused before %1: press Step for one step, or Pause again to resume")
                .arg(QString::fromStdString(toText(held->step))));
    } else if (isRunning()) {
        m_stateLabel->setText(tr("Running"));
    }
}

void MainWindow::onRunStateChanged() {
    updateActions();
    if (m_model->runState() == ConsoleModel::RunState::Running) {
        m_stateLabel->setText(tr("Running"));
        statusBar()->showMessage(tr("Running: %1").arg(goalText()));
        return;
    }
    if (m_model->runState() != ConsoleModel::RunState::Finished || !m_model->result()) {
        return;
    }
    const RunResult& r = *m_model->result();
    m_pause->setChecked(false);
    updateActions();
    const QString outcome = QString::fromStdString(std::string(nameOf(r.outcome)));
    m_stateLabel->setText(tr("Finished: %1").arg(outcome));
    const QString message = QString::fromStdString(r.message);
    statusBar()->showMessage(tr("Finished after %1 steps: %2").arg(r.steps).arg(message));
    switch (r.outcome) {
    case RunOutcome::Success:
        showHint(tr("Done in %1 steps: %2").arg(r.steps).arg(message));
        break;
    case RunOutcome::Stopped:
        showHint(tr("Stopped after %1 steps. The robot holds still; press Run to go on from "
                    "here, or File › Reset the scene to start over.")
                     .arg(r.steps));
        break;
    case RunOutcome::Impossible:
        showError(tr("The planner judges the goal impossible: %1. Check the goal's wording "
                     "and the scene graph, then run again.")
                      .arg(message));
        break;
    case RunOutcome::StepLimit:
    case RunOutcome::TimeLimit:
        showError(tr("The run hit its limit (%1). Look at the feedback for steps that keep "
                     "failing; raise the limit in Settings if the task is long.")
                      .arg(message));
        break;
    case RunOutcome::RobotFault:
        showError(tr("The robot faulted: %1. Clear the fault on the robot, then reset the "
                     "scene or run again.")
                      .arg(message));
        break;
    case RunOutcome::PlannerError:
        showError(tr("The planner could not go on: %1. Nothing was executed for it. Check the "
                     "goal, the VLM settings or the prompts, then run again.")
                      .arg(message));
        break;
    case RunOutcome::PerceptionError:
        showError(tr("Perception failed: %1. Nothing moved. Check the camera and the VLM "
                     "settings, or switch perception to offline in Settings.")
                      .arg(message));
        break;
    case RunOutcome::ValidatorError:
        showError(tr("The validator could not judge the last step: %1. Nothing moved after it. "
                     "Check the VLM settings or the validator's prompt, or switch the validator "
                     "to offline in Settings, then run again.")
                      .arg(message));
        break;
    case RunOutcome::Uncertain:
        showError(tr("The validator could not tell whether the last step worked: %1. Look at "
                     "the camera, correct the scene graph if it is wrong, and press Run to go "
                     "on from here.")
                      .arg(message));
        break;
    case RunOutcome::GaveUp:
        showError(tr("The planner gave up on a step that kept failing: %1. The goal may still "
                     "be reachable: look at why the step fails (the feedback), fix the scene or "
                     "the robot, and press Run to go on from here.")
                      .arg(message));
        break;
    }
}

void MainWindow::showArmState(const ArmState& state, const QString& held) {
    m_model->setArmState(state, held);
}

void MainWindow::showVlmUsage(long calls, long promptTokens, long completionTokens, double cost) {
    m_model->setVlmUsage(calls, promptTokens, completionTokens, cost);
}

void MainWindow::showVlmInFlight(const QString& module) {
    m_model->setVlmInFlight(module);
}

void MainWindow::showVlmIdle() {
    m_model->setVlmIdle();
}

void MainWindow::onVlmChanged() {
    m_vlmLabel->setText(tr("VLM: %1 calls, %2 + %3 tokens, $%4")
                            .arg(m_model->vlmCalls())
                            .arg(m_model->promptTokens())
                            .arg(m_model->completionTokens())
                            .arg(m_model->vlmCost(), 0, 'f', 4));
    const QString& module = m_model->vlmInFlight();
    if (module.isEmpty()) {
        m_inFlightTimer->stop();
        m_inFlight->hide();
        m_cancelVlm->hide();
        m_inFlightModule.clear();
        return;
    }
    if (module != m_inFlightModule || !m_inFlightTimer->isActive()) {
        m_inFlightModule = module;
        m_inFlightClock->start();
        m_inFlight->setText(tr("%1 call in flight: %2 s").arg(module).arg(0.0, 0, 'f', 1));
        m_inFlight->show();
        m_cancelVlm->show();
        m_inFlightTimer->start();
    }
}

void MainWindow::setStatusText(const QString& text) {
    statusBar()->showMessage(text);
}

QString MainWindow::runStateText() const {
    return m_stateLabel->text();
}

QString MainWindow::vlmText() const {
    return m_vlmLabel->text() +
           (m_inFlight->isVisible() ? QStringLiteral(" | ") + m_inFlight->text() : QString());
}

void MainWindow::correct(const GraphCorrection& correction) {
    m_model->correct(correction);
}

void MainWindow::saveLayout() const {
    QSettings settings;
    settings.setValue(QStringLiteral("window/geometry"), saveGeometry());
    settings.setValue(QStringLiteral("window/state"), saveState());
    settings.setValue(QStringLiteral("window/mode"), static_cast<int>(approvalMode()));
}

void MainWindow::restoreLayout() {
    QSettings settings;
    restoreGeometry(settings.value(QStringLiteral("window/geometry")).toByteArray());
    restoreState(settings.value(QStringLiteral("window/state")).toByteArray());
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (isRunning()) {
        const auto answer = QMessageBox::question(
            this, tr("Quit while a task runs?"),
            tr("A task is running. Quitting stops the robot and ends the run."),
            QMessageBox::Yes | QMessageBox::Cancel, QMessageBox::Cancel);
        if (answer != QMessageBox::Yes) {
            event->ignore();
            return;
        }
        emit stopRequested();
    }
    saveLayout();
    QMainWindow::closeEvent(event);
}

void MainWindow::chooseSession() {
    // Not modal and not the platform's own dialog: Stop stays reachable while it is open, and
    // the dialog is a widget of this window (tests find it by its name).
    const QString start = QSettings().value(QStringLiteral("sessions/dir")).toString();
    chooseFolder(tr("Open a recorded session"), QStringLiteral("openSessionDialog"), start,
                 [this](const QString& folder) { openSession(folder); });
}

void MainWindow::chooseFolder(const QString& title, const QString& name, const QString& start,
                              std::function<void(const QString&)> chosen) {
    auto* dialog = new QFileDialog(this, title, start);
    dialog->setObjectName(name);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    dialog->setFileMode(QFileDialog::Directory);
    dialog->setOption(QFileDialog::ShowDirsOnly);
    dialog->setOption(QFileDialog::DontUseNativeDialog);
    dialog->setModal(false);
    connect(dialog, &QFileDialog::fileSelected, this,
            [chosen = std::move(chosen)](const QString& folder) {
                if (!folder.isEmpty()) {
                    chosen(folder);
                }
            });
    dialog->show();
}

void MainWindow::chooseResults() {
    chooseFolder(tr("Open benchmark results (a bench tables folder)"),
                 QStringLiteral("openResultsDialog"), QString(),
                 [this](const QString& folder) { openResults(folder); });
}

bool MainWindow::openResults(const QString& folder) {
    if (!m_results) {
        m_results = new ResultsWindow(this);
    }
    if (!m_results->open(folder)) {
        showError(m_results->problem());
        return false;
    }
    m_results->show();
    m_results->raise();
    return true;
}

bool MainWindow::openSession(const QString& folder) {
    if (isRunning()) {
        showError(tr("A task is running; stop it before opening a recorded session."));
        return false;
    }
    QString error;
    if (!m_player->open(folder, &error)) {
        showError(error);
        return false;
    }
    m_playerDock->show();
    m_playerDock->raise();
    showHint(tr("Showing a recorded session: step through it in the Recorded session panel. "
                "Press Run to work on the live scene again."));
    return true;
}

void MainWindow::showAbout() {
    QMessageBox::about(this, tr("About ExploreVLM Console"),
                       tr("<p><b>ExploreVLM Console</b> %1</p>"
                          "<p>Closed-loop robot task planning with vision-language models: "
                          "scene graph, dual-stage planner with self-reflection, and an "
                          "execution validator after every step.</p>")
                           .arg(QApplication::applicationVersion()));
}

} // namespace evlm::widgets
