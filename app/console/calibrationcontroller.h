#pragma once

// Tools › Calibrate camera: the wizard on the rig as it is. Views are captured (the board
// where the gripper holds it), the arm is moved through proposed poses when the console moves
// this robot, the intrinsics and the hand-eye pose are solved and saved; each slow step runs
// through the console's job runner with its own share of the rig, and Stop stops the arm at
// once.

#include <QObject>
#include <QString>

#include <atomic>
#include <functional>
#include <memory>

namespace evlm::camera {
class CalibrationSession;
struct Calibration;
} // namespace evlm::camera
namespace evlm::robot {
class Rig;
}
namespace evlm::widgets {
class CalibrationWizard;
class MainWindow;
} // namespace evlm::widgets

namespace evlm::console {

class JobRunner;

class CalibrationController : public QObject {
    Q_OBJECT

public:
    CalibrationController(widgets::MainWindow& window, JobRunner& jobs, QObject* parent = nullptr);
    ~CalibrationController() override;

    /// Opens the wizard on `rig` (a new calibration each time).
    void open(std::shared_ptr<robot::Rig> rig);
    /// Closes the wizard when it shows; its work ends first (the arm stopped if it moves).
    void close();

signals:
    /// A calibration was written to `path`: the next rig reads it.
    void saved(const QString& path);

private:
    void makeWizard();
    void capture();
    void moveThroughPoses();
    void solve(bool distortion, bool handEye);
    void save(const QString& path);
    void removeView(int index);
    void stopArm();
    /// A step on the job runner, the wizard busy meanwhile; refused while another job runs.
    void task(const QString& what, std::function<void()> body);
    void viewsChanged();
    /// When the wizard is done: its work ended, the simulator's board gone.
    void finished();
    /// Sets a message on the wizard from any thread (the GUI thread shows it).
    void showLater(const QString& message);

    widgets::MainWindow& m_window;
    JobRunner& m_jobs;
    std::unique_ptr<widgets::CalibrationWizard> m_wizard;
    std::shared_ptr<robot::Rig> m_rig;
    std::shared_ptr<camera::CalibrationSession> m_session;
    std::shared_ptr<camera::Calibration> m_result; ///< set once solved
    bool m_working = false;                        ///< a step of ours is on the job runner
    std::shared_ptr<std::atomic<bool>> m_stop = std::make_shared<std::atomic<bool>>(false);
};

} // namespace evlm::console
