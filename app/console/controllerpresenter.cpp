#include "app/console/controllerpresenter.h"

#include "app/console/jobrunner.h"
#include "robot/armcontroller.h"
#include "robot/rig.h"
#include "widgets/controllerpanel.h"
#include "widgets/robotstatusview.h"

#include <QTimer>

#include <exception>

namespace evlm::console {

namespace {

QStringList linesOf(const std::vector<std::string>& texts) {
    QStringList lines;
    for (const std::string& t : texts) {
        lines << QString::fromStdString(t);
    }
    return lines;
}

widgets::ControllerStatus statusOf(const robot::ControllerSnapshot& s) {
    widgets::ControllerStatus c;
    c.connected = s.streaming;
    c.robotMode = QString::fromStdString(s.robotMode);
    c.safetyMode = QString::fromStdString(s.safetyMode);
    c.safetyNormal = s.safetyNormal;
    c.protectiveStop = s.protectiveStop;
    c.runtimeState = QString::fromStdString(s.runtimeState);
    c.robotBits = linesOf(s.robotBits);
    c.safetyBits = linesOf(s.safetyBits);
    c.speedScaling = s.speedScaling;
    c.targetSpeedFraction = s.targetSpeedFraction;
    c.packetAgeMs = s.packetAgeMs.value_or(-1.0);
    c.fault = QString::fromStdString(s.fault);
    c.messages = linesOf(s.messages);
    return c;
}

} // namespace

ControllerPresenter::ControllerPresenter(widgets::RobotStatusView& status, JobRunner& jobs,
                                         QObject* parent)
    : QObject(parent)
    , m_status(status)
    , m_jobs(jobs)
    , m_timer(new QTimer(this)) {
    m_timer->setInterval(100);
    connect(m_timer, &QTimer::timeout, this, &ControllerPresenter::refresh);
    widgets::ControllerPanel* panel = status.controllerPanel();
    connect(panel, &widgets::ControllerPanel::powerOnRequested, this,
            [this] { act(tr("Power on"), [](robot::ArmController& c) { return c.powerOn(); }); });
    connect(panel, &widgets::ControllerPanel::brakeReleaseRequested, this, [this] {
        act(tr("Brake release"), [](robot::ArmController& c) { return c.brakeRelease(); });
    });
    connect(panel, &widgets::ControllerPanel::unlockRequested, this, [this](bool inspected) {
        act(tr("Unlock protective stop"),
            [inspected](robot::ArmController& c) { return c.unlockProtectiveStop(inspected); });
    });
    connect(panel, &widgets::ControllerPanel::speedSliderChanged, this, [this](double f) {
        if (m_rig) {
            m_rig->controller()->setSpeedSlider(f);
        }
    });
}

ControllerPresenter::~ControllerPresenter() = default;

void ControllerPresenter::connecting(const robot::RigConfig& config) {
    if (config.robot != "ur") {
        return;
    }
    m_status.setControllerShown(true);
    m_status.setRobot(tr("UR5 at %1").arg(QString::fromStdString(config.robotAddress)),
                      tr("connecting…"));
    m_status.controllerPanel()->setConnectSteps(
        {tr("connecting to %1 (dashboard %2, RTDE %3, ...)")
             .arg(QString::fromStdString(config.robotAddress))
             .arg(29999 + config.robotPortOffset)
             .arg(30004 + config.robotPortOffset)},
        true);
    m_status.controllerPanel()->setStatus({});
}

void ControllerPresenter::connectFailed(const QString& error) {
    m_status.setRobot(tr("none"), tr("not connected"));
    m_status.controllerPanel()->setConnectSteps(error.split(QLatin1Char('\n'), Qt::SkipEmptyParts),
                                                false);
}

bool ControllerPresenter::attach(std::shared_ptr<robot::Rig> rig, double speedSlider) {
    detach();
    const bool has = rig && rig->controller();
    m_status.setControllerShown(has);
    if (!has) {
        return false;
    }
    m_rig = std::move(rig);
    robot::ArmController& c = *m_rig->controller();
    QStringList lines;
    for (const robot::ControllerConnectStep& step : c.connectSteps()) {
        lines << QStringLiteral("%1: %2").arg(QString::fromStdString(step.what),
                                              QString::fromStdString(step.detail));
    }
    m_status.controllerPanel()->setConnectSteps(lines, true);
    m_status.controllerPanel()->setSpeedSlider(speedSlider);
    m_status.setSpeedText(tr("the controller's speed slider (below)"));
    m_timer->start();
    refresh();
    return true;
}

void ControllerPresenter::detach() {
    m_timer->stop();
    m_rig.reset();
}

void ControllerPresenter::refresh() {
    if (!m_rig) {
        return;
    }
    const robot::ArmController& controller = *m_rig->controller();
    const robot::ControllerSnapshot s = controller.snapshot();
    const widgets::ControllerStatus c = statusOf(s);
    m_status.controllerPanel()->setStatus(c);
    m_status.setRobot(
        QString::fromStdString(controller.description()),
        !c.fault.isEmpty() ? tr("lost: %1").arg(c.fault)
        : s.connected      ? (s.readyToMove ? tr("connected, ready to move")
                                            : tr("connected, not ready to move (robot %1, safety %2)")
                                             .arg(c.robotMode, c.safetyMode))
                           : tr("not connected"));
}

void ControllerPresenter::act(const QString& what,
                              std::function<std::string(robot::ArmController&)> body) {
    widgets::ControllerPanel* panel = m_status.controllerPanel();
    if (!m_rig) {
        return;
    }
    auto answer = std::make_shared<QString>();
    // The job holds its own share of the rig: the rig cannot go while it talks to it.
    auto work = [rig = m_rig, body = std::move(body), answer, what] {
        try {
            *answer = QStringLiteral("%1: %2").arg(
                what, QString::fromStdString(body(*rig->controller())));
        } catch (const std::exception& e) {
            *answer =
                ControllerPresenter::tr("%1 failed: %2").arg(what, QString::fromUtf8(e.what()));
        }
    };
    auto done = [this, panel, answer] {
        panel->setBusy(false);
        panel->setActionResult(*answer);
        refresh();
    };
    if (!m_jobs.start(what, std::move(work), std::move(done))) {
        panel->setActionResult(tr("%1 waits: %2 is still on its way.").arg(what, m_jobs.current()));
        return;
    }
    panel->setBusy(true);
    panel->setActionResult(tr("%1…").arg(what));
}

} // namespace evlm::console
