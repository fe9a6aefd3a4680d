#pragma once

// The robot panel: which robot, its connection, the approval mode, the gripper and the speed,
// and the six joint angles as the arm moves; for a UR, its controller's panel below.

#include "engine/robot.h"

#include <QWidget>

class QLabel;

namespace evlm::widgets {

class ControllerPanel;

class RobotStatusView : public QWidget {
    Q_OBJECT

public:
    explicit RobotStatusView(QWidget* parent = nullptr);

    void setRobot(const QString& description, const QString& connection);
    void setMode(const QString& mode);
    void setSpeed(double timeScale);
    void setSpeedText(const QString& text);
    void setState(const evlm::ArmState& state, const QString& held);

    /// The UR controller's part, shown only for a robot that has a controller.
    ControllerPanel* controllerPanel() const { return m_controller; }
    void setControllerShown(bool shown);

    QString gripperText() const;
    QString jointsText() const;

private:
    QLabel* m_robot;
    QLabel* m_connection;
    QLabel* m_mode;
    QLabel* m_gripper;
    QLabel* m_speed;
    QLabel* m_joints;
    ControllerPanel* m_controller;
};

} // namespace evlm::widgets
