#include "widgets/controllerpanel.h"

#include <QCheckBox>
#include <QFontMetrics>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSlider>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace evlm::widgets {

namespace {
void setIfChanged(QLabel* label, const QString& text) {
    if (label->text() != text) {
        label->setText(text);
    }
}
QString percent(double fraction) {
    return QStringLiteral("%1 %").arg(std::lround(fraction * 100));
}
} // namespace

ControllerPanel::ControllerPanel(QWidget* parent)
    : QWidget(parent) {
    setObjectName(QStringLiteral("controllerPanel"));
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    auto* form = new QFormLayout;
    // In a narrow dock a long value goes below its label rather than widening the panel.
    form->setRowWrapPolicy(QFormLayout::WrapLongRows);
    layout->addLayout(form);
    m_connect = new QLabel(tr("not connected"));
    m_connect->setObjectName(QStringLiteral("controllerConnect"));
    m_connect->setWordWrap(true);
    m_connect->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_robotMode = new QLabel;
    m_safetyMode = new QLabel;
    m_safetyBits = new QLabel;
    m_safetyBits->setWordWrap(true);
    m_runtime = new QLabel;
    m_robotBits = new QLabel;
    m_speed = new QLabel;
    m_packetAge = new QLabel;
    // Labels that change many times a second get a fixed size (no new layout at every text).
    const QFontMetrics fm(m_packetAge->font());
    m_packetAge->setFixedSize(fm.horizontalAdvance(QStringLiteral("no packet for 00000.0 s (stream "
                                                                  "lost)")),
                              fm.height() + 4);
    m_speed->setFixedSize(fm.horizontalAdvance(QStringLiteral("slider 100 %, effective 100 % "
                                                              "(scaling 100 %)")),
                          fm.height() + 4);
    m_slider = new QSlider(Qt::Horizontal);
    m_slider->setObjectName(QStringLiteral("speedSlider"));
    m_slider->setRange(1, 100);
    m_slider->setValue(10);
    m_slider->setToolTip(tr("The controller's speed slider (target speed fraction); it starts "
                            "low, as on the pendant"));
    connect(m_slider, &QSlider::valueChanged, this,
            [this](int v) { emit speedSliderChanged(v / 100.0); });
    form->addRow(tr("Controller"), m_connect);
    form->addRow(tr("Robot mode"), m_robotMode);
    form->addRow(tr("Safety mode"), m_safetyMode);
    form->addRow(tr("Safety bits"), m_safetyBits);
    form->addRow(tr("Runtime"), m_runtime);
    form->addRow(tr("Status"), m_robotBits);
    form->addRow(tr("Speed slider"), m_slider);
    form->addRow(tr("Effective speed"), m_speed);
    form->addRow(tr("Last RTDE packet"), m_packetAge);

    auto* buttons = new QHBoxLayout;
    m_powerOn = new QPushButton(tr("Power on"));
    m_powerOn->setObjectName(QStringLiteral("powerOnButton"));
    m_brakeRelease = new QPushButton(tr("Brake release"));
    m_brakeRelease->setObjectName(QStringLiteral("brakeReleaseButton"));
    m_unlock = new QPushButton(tr("Unlock protective stop"));
    m_unlock->setObjectName(QStringLiteral("unlockButton"));
    m_unlock->setToolTip(tr("Allowed 5 s after the stop, once you confirm that its cause was "
                            "inspected"));
    buttons->addWidget(m_powerOn);
    buttons->addWidget(m_brakeRelease);
    layout->addLayout(buttons);
    // Unlocking goes with the operator's word on the cause, in a row of its own (the panel
    // then fits a narrow dock).
    m_inspected = new QCheckBox(tr("I inspected the cause of the protective stop"));
    m_inspected->setObjectName(QStringLiteral("causeInspected"));
    layout->addWidget(m_inspected);
    auto* unlockRow = new QHBoxLayout;
    unlockRow->addWidget(m_unlock);
    unlockRow->addStretch(1);
    layout->addLayout(unlockRow);
    connect(m_powerOn, &QPushButton::clicked, this, &ControllerPanel::powerOnRequested);
    connect(m_brakeRelease, &QPushButton::clicked, this, &ControllerPanel::brakeReleaseRequested);
    connect(m_unlock, &QPushButton::clicked, this, [this] {
        const bool inspected = m_inspected->isChecked();
        m_inspected->setChecked(false); // asked again for the next stop
        emit unlockRequested(inspected);
    });
    m_result = new QLabel;
    m_result->setObjectName(QStringLiteral("controllerActionResult"));
    m_result->setWordWrap(true);
    layout->addWidget(m_result);
    auto* note = new QLabel(tr("Stop (Esc) is not a safety function: the pendant's emergency "
                               "stop is."));
    note->setObjectName(QStringLiteral("stopNotSafety"));
    note->setWordWrap(true);
    layout->addWidget(note);
    layout->addWidget(new QLabel(tr("Controller messages")));
    m_messages = new QPlainTextEdit;
    m_messages->setObjectName(QStringLiteral("controllerMessages"));
    m_messages->setReadOnly(true);
    m_messages->setMaximumBlockCount(200);
    m_messages->setMinimumHeight(fm.height() * 4);
    layout->addWidget(m_messages, 1);
    setStatus({});
}

void ControllerPanel::setConnectSteps(const QStringList& lines, bool ok) {
    m_connect->setText(lines.join(QLatin1Char('\n')));
    m_connect->setStyleSheet(ok ? QString() : QStringLiteral("color: #b00020;"));
}

void ControllerPanel::setStatus(const ControllerStatus& s) {
    m_status = s;
    if (!s.connected) {
        setIfChanged(m_robotMode, tr("not connected"));
        setIfChanged(m_safetyMode, QString());
        setIfChanged(m_safetyBits, QString());
        setIfChanged(m_runtime, QString());
        setIfChanged(m_robotBits, QString());
    } else {
        setIfChanged(m_robotMode, s.robotMode);
        setIfChanged(m_safetyMode, s.safetyMode);
        const QString style = s.safetyNormal ? QString() : QStringLiteral("color: #b00020;");
        if (m_safetyMode->styleSheet() != style) {
            m_safetyMode->setStyleSheet(style);
        }
        setIfChanged(m_safetyBits, s.safetyBits.isEmpty()
                                       ? tr("none set")
                                       : s.safetyBits.join(QStringLiteral(", ")));
        setIfChanged(m_runtime, s.runtimeState);
        setIfChanged(m_robotBits, s.robotBits.isEmpty() ? tr("powered off, no program")
                                                        : s.robotBits.join(QStringLiteral(", ")));
    }
    setIfChanged(m_speed, s.connected ? tr("slider %1, effective %2 (scaling %3)")
                                            .arg(percent(s.targetSpeedFraction),
                                                 percent(s.speedScaling * s.targetSpeedFraction),
                                                 percent(s.speedScaling))
                                      : QString());
    QString age;
    if (!s.fault.isEmpty()) {
        age = tr("stream lost: %1").arg(s.fault);
        m_packetAge->setToolTip(s.fault);
    } else if (s.packetAgeMs < 0) {
        age = tr("none yet");
    } else if (s.packetAgeMs < 1000) {
        age = tr("%1 ms ago").arg(s.packetAgeMs, 0, 'f', 0);
    } else {
        age = tr("no packet for %1 s").arg(s.packetAgeMs / 1000.0, 0, 'f', 1);
    }
    setIfChanged(m_packetAge, age);
    // New messages are appended; the view keeps the last 200 as the driver does.
    if (s.messages != m_shownMessages) {
        qsizetype common = 0;
        // The driver's list drops its oldest; find where the shown tail continues.
        for (qsizetype start = 0; start < m_shownMessages.size(); ++start) {
            const qsizetype n = m_shownMessages.size() - start;
            if (n <= s.messages.size() && std::equal(m_shownMessages.begin() + start,
                                                     m_shownMessages.end(), s.messages.begin())) {
                common = n;
                break;
            }
        }
        if (common == 0 && !m_shownMessages.isEmpty() && !s.messages.isEmpty()) {
            m_messages->clear(); // nothing in common: start over
        }
        for (qsizetype i = common; i < s.messages.size(); ++i) {
            m_messages->appendPlainText(s.messages[i]);
        }
        m_shownMessages = s.messages;
    }
    setBusy(m_busy);
}

void ControllerPanel::setSpeedSlider(double fraction) {
    const QSignalBlocker block(m_slider);
    m_slider->setValue(static_cast<int>(std::lround(std::clamp(fraction, 0.01, 1.0) * 100)));
}

double ControllerPanel::speedSlider() const {
    return m_slider->value() / 100.0;
}

void ControllerPanel::setBusy(bool busy) {
    m_busy = busy;
    const bool on = m_status.connected && !busy;
    m_powerOn->setEnabled(on);
    m_brakeRelease->setEnabled(on);
    m_unlock->setEnabled(on && m_status.protectiveStop);
    m_slider->setEnabled(m_status.connected);
}

void ControllerPanel::setActionResult(const QString& text) {
    m_result->setText(text);
}

QString ControllerPanel::connectText() const {
    return m_connect->text();
}

QString ControllerPanel::modeText() const {
    return tr("robot %1, safety %2, runtime %3")
        .arg(m_robotMode->text(), m_safetyMode->text(), m_runtime->text());
}

QString ControllerPanel::safetyBitsText() const {
    return m_safetyBits->text() + QStringLiteral("; ") + m_robotBits->text();
}

QString ControllerPanel::speedText() const {
    return m_speed->text();
}

QString ControllerPanel::packetAgeText() const {
    return m_packetAge->text();
}

QString ControllerPanel::messagesText() const {
    return m_messages->toPlainText();
}

QString ControllerPanel::actionResultText() const {
    return m_result->text();
}

} // namespace evlm::widgets
