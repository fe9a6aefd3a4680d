#include "widgets/robotstatusview.h"

#include <QFormLayout>
#include <QLabel>

#include <cmath>

namespace evlm::widgets {

RobotStatusView::RobotStatusView(QWidget* parent)
    : QWidget(parent) {
    setObjectName(QStringLiteral("robotStatusView"));
    auto* form = new QFormLayout(this);
    m_robot = new QLabel(tr("none"));
    m_connection = new QLabel(tr("not connected"));
    m_mode = new QLabel;
    m_gripper = new QLabel(tr("open, empty"));
    m_speed = new QLabel;
    m_joints = new QLabel;
    m_joints->setObjectName(QStringLiteral("robotJoints"));
    m_joints->setTextInteractionFlags(Qt::TextSelectableByMouse);
    form->addRow(tr("Robot"), m_robot);
    form->addRow(tr("Connection"), m_connection);
    form->addRow(tr("Mode"), m_mode);
    form->addRow(tr("Gripper"), m_gripper);
    form->addRow(tr("Speed"), m_speed);
    form->addRow(tr("Joints (°)"), m_joints);
}

void RobotStatusView::setRobot(const QString& description, const QString& connection) {
    m_robot->setText(description);
    m_connection->setText(connection);
}

void RobotStatusView::setMode(const QString& mode) {
    m_mode->setText(mode);
}

void RobotStatusView::setSpeed(double timeScale) {
    m_speed->setText(timeScale <= 0 ? tr("instant (no motion shown)")
                                    : tr("%1× real time").arg(1.0 / timeScale, 0, 'g', 3));
}

void RobotStatusView::setState(const ArmState& s, const QString& held) {
    const int percent = static_cast<int>(std::lround(s.gripper * 100));
    m_gripper->setText(s.holding ? tr("closed on %1").arg(held.isEmpty() ? tr("an object") : held)
                       : percent <= 5 ? tr("open, empty")
                                      : tr("%1 % closed, empty").arg(percent));
    QStringList joints;
    for (double j : s.joints) {
        joints << QString::number(j * 180.0 / M_PI, 'f', 1);
    }
    m_joints->setText(joints.join(QStringLiteral("  ")));
}

QString RobotStatusView::gripperText() const {
    return m_gripper->text();
}

QString RobotStatusView::jointsText() const {
    return m_joints->text();
}

} // namespace evlm::widgets
