#pragma once

// The robot controller's part of the robot panel, shown for a UR: how the connection went (the
// handshake step by step), robot mode, safety mode and every safety bit decoded, runtime state,
// power / program running / teach button, the speed slider (it starts low) and the effective
// speed, the age of the last RTDE packet, the controller's messages; power on, brake release
// and unlock protective stop (only with the operator's word that the cause was inspected).
// It knows no robot: the console fills a ControllerStatus and hears the buttons' signals.

#include <QStringList>
#include <QWidget>

class QCheckBox;
class QLabel;
class QPlainTextEdit;
class QPushButton;
class QSlider;

namespace evlm::widgets {

/// What the panel shows, already in words (the console decodes the controller's codes).
struct ControllerStatus {
    bool connected = false;
    QString robotMode;         ///< "RUNNING"
    QString safetyMode;        ///< "NORMAL", "PROTECTIVE_STOP"
    bool safetyNormal = false; ///< normal or reduced: primitives may be sent
    bool protectiveStop = false;
    QString runtimeState;   ///< "PLAYING"
    QStringList robotBits;  ///< "power on", "program running", "teach button"
    QStringList safetyBits; ///< "normal", "protective stopped", ...
    double speedScaling = 0.0;
    double targetSpeedFraction = 0.0;
    double packetAgeMs = -1.0; ///< negative: no packet yet
    QString fault;             ///< the stream's fault, empty when it is live
    QStringList messages;      ///< the controller's, oldest first
};

class ControllerPanel : public QWidget {
    Q_OBJECT

public:
    explicit ControllerPanel(QWidget* parent = nullptr);

    /// The connect steps, one line each ("RTDE: protocol 2, controller 5.11.1, 500 Hz, ...").
    void setConnectSteps(const QStringList& lines, bool ok);
    void setStatus(const ControllerStatus& status);
    /// The slider's position without a signal (the settings' value at connect).
    void setSpeedSlider(double fraction);
    double speedSlider() const;
    /// A dashboard action is on its way: its buttons wait.
    void setBusy(bool busy);
    /// The answer to the last button ("Protective stop releasing", or why it was refused).
    void setActionResult(const QString& text);

    QString connectText() const;
    QString modeText() const; ///< "robot RUNNING, safety NORMAL, runtime PLAYING"
    QString safetyBitsText() const;
    QString speedText() const; ///< "slider 10 %, effective 10 %"
    QString packetAgeText() const;
    QString messagesText() const;
    QString actionResultText() const;

signals:
    void powerOnRequested();
    void brakeReleaseRequested();
    /// `causeInspected`: the operator ticked that the cause of the stop was inspected.
    void unlockRequested(bool causeInspected);
    void speedSliderChanged(double fraction);

private:
    QLabel* m_connect;
    QLabel* m_robotMode;
    QLabel* m_safetyMode;
    QLabel* m_safetyBits;
    QLabel* m_runtime;
    QLabel* m_robotBits;
    QLabel* m_speed;
    QLabel* m_packetAge;
    QLabel* m_result;
    QSlider* m_slider;
    QPushButton* m_powerOn;
    QPushButton* m_brakeRelease;
    QPushButton* m_unlock;
    QCheckBox* m_inspected;
    QPlainTextEdit* m_messages;
    QStringList m_shownMessages;
    ControllerStatus m_status;
    bool m_busy = false;
};

} // namespace evlm::widgets
