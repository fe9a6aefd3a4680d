#pragma once

// The robot panel's controller part, presented: how connecting goes, the controller's modes and
// safety ten times a second, and the operator's dashboard actions (power on, brake release,
// unlock a protective stop) run through the console's job runner. It knows the rig's
// controller only through robot/armcontroller.h.

#include <QObject>
#include <QString>

#include <functional>
#include <memory>
#include <string>

class QTimer;

namespace evlm::robot {
class ArmController;
class Rig;
} // namespace evlm::robot
namespace evlm {
struct RigConfig;
}
namespace evlm::widgets {
class RobotStatusView;
}

namespace evlm::console {

class JobRunner;

class ControllerPresenter : public QObject {
    Q_OBJECT

public:
    ControllerPresenter(widgets::RobotStatusView& status, JobRunner& jobs,
                        QObject* parent = nullptr);
    ~ControllerPresenter() override;

    /// A rig on its way: for a UR, the panel says where it connects.
    void connecting(const RigConfig& config);
    /// No rig came: the panel lists how far connecting got.
    void connectFailed(const QString& error);
    /// The rig now driven; true when it has a controller (the panel shows it, refreshed ten
    /// times a second, its slider at `speedSlider`).
    bool attach(std::shared_ptr<robot::Rig> rig, double speedSlider);
    /// Before the rig goes: the refresh stops and the presenter lets go of it.
    void detach();
    void refresh();

private:
    /// A dashboard action on the job runner, its answer on the panel; one at a time.
    void act(const QString& what, std::function<std::string(robot::ArmController&)> body);

    widgets::RobotStatusView& m_status;
    JobRunner& m_jobs;
    std::shared_ptr<robot::Rig> m_rig; ///< with a controller, else null
    QTimer* m_timer = nullptr;
};

} // namespace evlm::console
