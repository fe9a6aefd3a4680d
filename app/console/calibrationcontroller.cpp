#include "app/console/calibrationcontroller.h"

#include "app/console/jobrunner.h"
#include "robot/camera/calibrationrun.h"
#include "robot/rig.h"
#include "robot/sim/calibrationboard.h"
#include "robot/sim/simulatedcamera.h"
#include "widgets/calibrationwizard.h"
#include "widgets/consolemodel.h"
#include "widgets/mainwindow.h"

#include <QImage>
#include <QStringList>

#include <opencv2/calib3d.hpp>

#include <algorithm>

namespace evlm::console {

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

/// The solved figures as the wizard lists them: the intrinsics with each view's error, the
/// camera's pose with each pose's residual and its outliers named.
QString solvedText(const camera::CalibrationSession& session,
                   const camera::CalibrationSession::Solved& solved) {
    const camera::IntrinsicsResult& k = solved.intrinsics;
    QStringList lines;
    lines << QStringLiteral("intrinsics from %1 views: fx %2, fy %3, cx %4, cy %5; "
                            "reprojection error %6 px")
                 .arg(session.views().size())
                 .arg(k.intrinsics.fx, 0, 'f', 2)
                 .arg(k.intrinsics.fy, 0, 'f', 2)
                 .arg(k.intrinsics.cx, 0, 'f', 2)
                 .arg(k.intrinsics.cy, 0, 'f', 2)
                 .arg(k.rmsPixels, 0, 'f', 3);
    for (std::size_t i = 0; i < k.perViewPixels.size(); ++i)
        lines << QStringLiteral("  view %1: %2 px").arg(i + 1).arg(k.perViewPixels[i], 0, 'f', 3);
    if (!solved.handEye)
        return lines.join(QLatin1Char('\n'));
    const camera::HandEyeResult& he = *solved.handEye;
    const Eigen::Vector3d t = he.cameraToBase.translation();
    lines << QStringLiteral("hand-eye (eye-to-hand, %1): the camera at (%2, %3, %4) m in the "
                            "base frame")
                 .arg(QString::fromStdString(he.method))
                 .arg(t.x(), 0, 'f', 4)
                 .arg(t.y(), 0, 'f', 4)
                 .arg(t.z(), 0, 'f', 4);
    for (std::size_t i = 0; i < he.translationMm.size(); ++i) {
        const bool outlier =
            std::find(he.outliers.begin(), he.outliers.end(), i) != he.outliers.end();
        lines << QStringLiteral("  pose %1: %2 mm, %3°%4")
                     .arg(i + 1)
                     .arg(he.translationMm[i], 0, 'f', 2)
                     .arg(he.rotationDeg[i], 0, 'f', 3)
                     .arg(outlier ? QStringLiteral("  outlier: remove it or capture it again")
                                  : QString());
    }
    return lines.join(QLatin1Char('\n'));
}

} // namespace

CalibrationController::CalibrationController(widgets::MainWindow& window, JobRunner& jobs,
                                             QObject* parent)
    : QObject(parent)
    , m_window(window)
    , m_jobs(jobs) {}

CalibrationController::~CalibrationController() {
    finished();
}

void CalibrationController::makeWizard() {
    const camera::Board board;
    m_wizard = std::make_unique<widgets::CalibrationWizard>(
        tr("a chessboard of %1 x %2 inner corners (%3 x %4 squares of %5 mm)")
            .arg(board.cols)
            .arg(board.rows)
            .arg(board.cols + 1)
            .arg(board.rows + 1)
            .arg(board.square * 1000),
        &m_window);
    widgets::CalibrationWizard* w = m_wizard.get();
    connect(w, &QDialog::finished, this, &CalibrationController::finished);
    connect(w, &widgets::CalibrationWizard::stopRequested, this, &CalibrationController::stopArm);
    connect(w, &widgets::CalibrationWizard::removeRequested, this,
            &CalibrationController::removeView);
    connect(w, &widgets::CalibrationWizard::captureRequested, this,
            &CalibrationController::capture);
    connect(w, &widgets::CalibrationWizard::moveRequested, this,
            &CalibrationController::moveThroughPoses);
    connect(w, &widgets::CalibrationWizard::solveRequested, this, &CalibrationController::solve);
    connect(w, &widgets::CalibrationWizard::saveRequested, this, &CalibrationController::save);
}

void CalibrationController::open(std::shared_ptr<robot::Rig> rig) {
    if (!m_wizard) {
        makeWizard();
    }
    m_rig = std::move(rig);
    const camera::Board board;
    m_session = std::make_shared<camera::CalibrationSession>(board);
    m_result.reset();
    m_wizard->setViews({});
    m_wizard->setResult({}, false);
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
    m_wizard->setCanMove(canMove, canMove
                                      ? QString()
                                      : tr("The console does not move this robot to poses: move it "
                                           "by hand (freedrive) and capture each view."));
    m_wizard->show();
    m_wizard->raise();
}

void CalibrationController::close() {
    if (m_wizard && m_wizard->isVisible()) {
        m_wizard->close(); // finished() follows
    }
    finished();
}

void CalibrationController::stopArm() {
    *m_stop = true;
    if (m_rig)
        m_rig->robot().stop(); // at once, from the GUI thread: stop is thread-safe
}

void CalibrationController::removeView(int index) {
    if (m_jobs.busy() || !m_session)
        return;
    m_session->removeView(static_cast<std::size_t>(index));
    viewsChanged();
}

void CalibrationController::showLater(const QString& message) {
    QMetaObject::invokeMethod(this, [this, message] {
        if (m_wizard) {
            m_wizard->showView({}, message);
            viewsChanged();
        }
    });
}

void CalibrationController::capture() {
    task(tr("Capturing…"), [this, rig = m_rig, session = m_session] {
        const Frame frame = rig->camera().capture();
        const auto tool = rig->robot().toolPose();
        const std::string why = session->addView(frame, tool);
        const std::vector<cv::Point2f> corners =
            why.empty() ? session->views().back().corners : std::vector<cv::Point2f>{};
        QString message = why.empty() ? tr("View %1 kept: the board's %2 corners found.")
                                            .arg(session->views().size())
                                            .arg(corners.size())
                                      : QString::fromStdString(why);
        if (why.empty() && !tool)
            message += tr(" The robot gives no tool pose: this view serves the intrinsics only.");
        const QImage image = annotatedBoard(frame, corners, session->board());
        QMetaObject::invokeMethod(this, [this, image, message] {
            if (m_wizard)
                m_wizard->showView(image, message);
        });
    });
}

void CalibrationController::moveThroughPoses() {
    const Eigen::Isometry3d cameraPose = m_window.model()->frame().frame.cameraToBase;
    *m_stop = false;
    task(tr("Moving the arm through the proposed poses…"),
         [this, rig = m_rig, session = m_session, stop = m_stop, cameraPose] {
             const auto poses =
                 camera::proposeBoardPoses(cameraPose, camera::boardLookAt(cameraPose), 20);
             camera::runPoses(rig->robot(), rig->camera(), *session, poses, *stop,
                              [this](const camera::PoseRunProgress& p) {
                                  showLater(QString::fromStdString(p.message));
                              });
             rig->robot().clearStop();
         });
}

void CalibrationController::solve(bool distortion, bool handEye) {
    auto result = std::make_shared<camera::Calibration>(camera::typicalD435());
    result->rig = "the console's rig";
    if (m_rig->simulation()) {
        result->depth.reset(); // the simulated depth is registered already
        result->depthToColour = Eigen::Isometry3d::Identity();
    }
    task(tr("Solving…"), [this, session = m_session, result, distortion, handEye] {
        QString text;
        bool ok = false;
        try {
            text = solvedText(*session, session->solveInto(*result, distortion, handEye));
            ok = true;
        } catch (const std::exception& e) {
            text = QString::fromStdString(e.what());
        }
        QMetaObject::invokeMethod(this, [this, text, ok, result] {
            if (!m_wizard)
                return;
            m_wizard->setResult(text, ok);
            if (ok)
                m_result = result;
        });
    });
}

void CalibrationController::save(const QString& path) {
    if (!m_result)
        return;
    if (!camera::writeCalibration(path.toStdString(), *m_result)) {
        m_wizard->showView({}, tr("Could not write %1.").arg(path));
        return;
    }
    emit saved(path);
    m_wizard->showView(
        {}, tr("Saved %1: Settings › Camera and detector uses it from the next rig.").arg(path));
}

void CalibrationController::task(const QString& what, std::function<void()> body) {
    if (!m_wizard || !m_rig)
        return;
    auto done = [this] {
        m_working = false;
        if (m_wizard) {
            m_wizard->setBusy(false);
            viewsChanged();
        }
    };
    if (!m_jobs.start(what, std::move(body), std::move(done))) {
        m_wizard->showView({}, tr("%1 waits: %2 is still on its way.").arg(what, m_jobs.current()));
        return;
    }
    m_working = true;
    m_wizard->setBusy(true, what);
}

void CalibrationController::viewsChanged() {
    if (!m_wizard || !m_session)
        return;
    QStringList views;
    std::size_t i = 0;
    for (const camera::CalibrationView& v : m_session->views()) {
        views << tr("view %1: %2 corners%3")
                     .arg(++i)
                     .arg(v.corners.size())
                     .arg(v.tool ? tr(", with the tool's pose") : QString());
    }
    m_wizard->setViews(views);
}

void CalibrationController::finished() {
    *m_stop = true;
    if (!m_rig)
        return;
    if (m_working) {
        m_rig->robot().stop();
        m_jobs.drain();
        m_rig->robot().clearStop();
    }
    if (robot::Simulation* sim = m_rig->simulation())
        sim->simulatedCamera().setExtras({});
    m_rig.reset();
}

} // namespace evlm::console
