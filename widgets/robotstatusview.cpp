#include "widgets/robotstatusview.h"

#include "widgets/controllerpanel.h"

#include <QFontMetrics>
#include <QFormLayout>
#include <QLabel>
#include <QVBoxLayout>

#include <cmath>

namespace evlm::widgets {

RobotStatusView::RobotStatusView(QWidget* parent)
    : QWidget(parent) {
    setObjectName(QStringLiteral("robotStatusView"));
    auto* layout = new QVBoxLayout(this);
    auto* form = new QFormLayout;
    // In a narrow dock a long value goes below its label rather than widening the panel.
    form->setRowWrapPolicy(QFormLayout::WrapLongRows);
    layout->addLayout(form);
    m_robot = new QLabel(tr("none"));
    m_connection = new QLabel(tr("not connected"));
    m_mode = new QLabel;
    m_gripper = new QLabel(tr("open, empty"));
    m_speed = new QLabel;
    for (QLabel* l : {m_robot, m_connection, m_mode, m_speed})
        l->setWordWrap(true);
    m_joints = new QLabel;
    m_joints->setObjectName(QStringLiteral("robotJoints"));
    m_joints->setTextInteractionFlags(Qt::TextSelectableByMouse);
    form->addRow(tr("Robot"), m_robot);
    form->addRow(tr("Connection"), m_connection);
    form->addRow(tr("Mode"), m_mode);
    form->addRow(tr("Gripper"), m_gripper);
    form->addRow(tr("Speed"), m_speed);
    form->addRow(tr("Joints (°)"), m_joints);
    // Labels that change many times a second get a fixed size: a label whose size can change
    // asks the whole main window to lay itself out again at every new text.
    const QFontMetrics fm(m_joints->font());
    m_joints->setFixedSize(fm.horizontalAdvance(QStringLiteral("-000.0  ")) * 6, fm.height() + 4);
    m_gripper->setFixedSize(fm.horizontalAdvance(QStringLiteral("closed on a_long_object_name_1")),
                            fm.height() + 4);
    m_controller = new ControllerPanel;
    m_controller->hide();
    layout->addWidget(m_controller, 1);
}

void RobotStatusView::setControllerShown(bool shown) {
    m_controller->setVisible(shown);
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

void RobotStatusView::setSpeedText(const QString& text) {
    m_speed->setText(text);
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
