// The console's controller presenter on its own, driven by a controller that is not a UR
// (robot/armcontroller.h is all it knows), its actions through the console's job runner.

#include "app/console/controllerpresenter.h"
#include "app/console/jobrunner.h"
#include "robot/armcontroller.h"
#include "robot/rig.h"
#include "tests/latch.h"
#include "widgets/controllerpanel.h"
#include "widgets/robotstatusview.h"

#include <QPushButton>
#include <QSlider>
#include <QTest>

#include <atomic>
#include <stdexcept>

using namespace evlm;
using namespace evlm::console;
using evlm::test::Latch;

namespace {

class StillRobot : public Robot {
public:
    std::string description() const override { return "a robot that stays put"; }
    PrimitiveResult execute(const PrimitiveRequest&) override { return {}; }
    void stop() override {}
    void clearStop() override {}
    bool isStopped() const override { return false; }
    ArmState state() const override { return {}; }
    void setStateObserver(StateObserver) override {}
};

class NoCamera : public Camera {
public:
    std::string description() const override { return "no camera"; }
    Frame capture() override { throw std::runtime_error("no camera"); }
};

class NoDetector : public Detector {
public:
    std::vector<Detection> detect(const Frame&) override { return {}; }
};

/// A controller whose power-on waits at a latch; its brake release fails.
class ScriptedController : public robot::ArmController {
public:
    std::string description() const override { return "a scripted controller"; }
    std::vector<robot::ControllerConnectStep> connectSteps() const override {
        return {{"dashboard", true, "scripted 1.0"}, {"state stream", true, "100 Hz"}};
    }
    robot::ControllerSnapshot snapshot() const override {
        robot::ControllerSnapshot s;
        s.streaming = true;
        s.connected = true;
        s.robotMode = powered ? "RUNNING" : "POWER_OFF";
        s.safetyMode = "NORMAL";
        s.safetyNormal = true;
        s.readyToMove = powered;
        s.packetAgeMs = 3.0;
        return s;
    }
    std::string powerOn() override {
        latch.wait();
        powered = true;
        return "robot mode RUNNING";
    }
    std::string brakeRelease() override { throw std::runtime_error("the brakes answer nothing"); }
    std::string unlockProtectiveStop(bool) override { return "no protective stop"; }
    void setSpeedSlider(double f) override { slider = f; }

    Latch latch;
    std::atomic<bool> powered{false};
    std::atomic<double> slider{0.0};
};

class ScriptedRig : public robot::Rig {
public:
    Robot& robot() override { return m_robot; }
    Camera& camera() override { return m_camera; }
    Detector& detector() override { return m_detector; }
    robot::Simulation* simulation() override { return nullptr; }
    robot::ArmController* controller() override { return &arm; }
    ScriptedController arm;

private:
    StillRobot m_robot;
    NoCamera m_camera;
    NoDetector m_detector;
};

} // namespace

class TestConsoleRooms : public QObject {
    Q_OBJECT

private slots:
    void theControllerPanelShowsAndActsThroughTheInterface();
};

void TestConsoleRooms::theControllerPanelShowsAndActsThroughTheInterface() {
    widgets::RobotStatusView status;
    status.show();
    JobRunner jobs;
    ControllerPresenter presenter(status, jobs);
    auto rig = std::make_shared<ScriptedRig>();
    QVERIFY(presenter.attach(rig, 0.25));
    widgets::ControllerPanel* panel = status.controllerPanel();
    QVERIFY(panel->isVisible());
    QVERIFY2(panel->connectText().contains(QStringLiteral("dashboard: scripted 1.0")),
             qPrintable(panel->connectText()));
    QVERIFY2(panel->modeText().contains(QStringLiteral("robot POWER_OFF")),
             qPrintable(panel->modeText()));

    // Power on waits on the controller: the panel is busy, a second action waits its turn.
    QTest::mouseClick(panel->findChild<QPushButton*>(QStringLiteral("powerOnButton")),
                      Qt::LeftButton);
    QTRY_VERIFY(jobs.busy());
    QVERIFY(panel->actionResultText().contains(QStringLiteral("Power on")));
    rig->arm.latch.release();
    QTRY_VERIFY2(panel->actionResultText().contains(QStringLiteral("robot mode RUNNING")),
                 qPrintable(panel->actionResultText()));
    QTRY_VERIFY(panel->modeText().contains(QStringLiteral("robot RUNNING")));

    // A controller that throws: the panel names the action and the reason.
    auto* brake = panel->findChild<QPushButton*>(QStringLiteral("brakeReleaseButton"));
    QTRY_VERIFY(brake->isEnabled());
    QTest::mouseClick(brake, Qt::LeftButton);
    QTRY_VERIFY2(panel->actionResultText().contains(QStringLiteral("the brakes answer nothing")),
                 qPrintable(panel->actionResultText()));

    // The slider reaches the controller; detached, the presenter lets go of the rig.
    panel->findChild<QSlider*>(QStringLiteral("speedSlider"))->setValue(60);
    QCOMPARE(rig->arm.slider.load(), 0.6);
    presenter.detach();
    QCOMPARE(rig.use_count(), 1);
    QVERIFY(!presenter.attach(nullptr, 0.1));
    QVERIFY(!panel->isVisible());
}

QTEST_MAIN(TestConsoleRooms)
#include "tst_consolerooms.moc"
