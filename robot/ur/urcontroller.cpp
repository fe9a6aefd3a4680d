#include "robot/ur/urcontroller.h"

#include "robot/ur/urrobot.h"

#include <chrono>

namespace evlm::ur {

std::string UrController::description() const {
    return m_robot.description();
}

std::vector<robot::ControllerConnectStep> UrController::connectSteps() const {
    std::vector<robot::ControllerConnectStep> steps;
    for (const ConnectStep& s : m_robot.driver().connectReport().steps) {
        steps.push_back({s.what, s.ok, s.detail});
    }
    return steps;
}

robot::ControllerSnapshot UrController::snapshot() const {
    const RtdeState s = m_robot.driver().controllerState();
    robot::ControllerSnapshot c;
    c.streaming = s.sequence > 0;
    c.connected = m_robot.driver().isConnected();
    c.readyToMove = safeToMove(s.robotMode, s.safetyMode);
    c.robotMode = nameOf(s.robotMode);
    c.safetyMode = nameOf(s.safetyMode);
    c.safetyNormal = s.safetyMode == SafetyMode::Normal || s.safetyMode == SafetyMode::Reduced;
    c.protectiveStop = s.safetyMode == SafetyMode::ProtectiveStop;
    c.runtimeState = nameOf(s.runtimeState);
    c.robotBits = robotStatusNames(s.robotStatusBits);
    c.safetyBits = safetyStatusNames(s.safetyStatusBits);
    c.speedScaling = s.speedScaling;
    c.targetSpeedFraction = s.targetSpeedFraction;
    if (c.streaming) {
        c.packetAgeMs =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s.received)
                .count();
    }
    c.fault = m_robot.driver().rtdeFault();
    c.messages = m_robot.driver().controllerMessages();
    return c;
}

std::string UrController::powerOn() {
    m_robot.driver().powerOn();
    return std::string("robot mode ") + nameOf(m_robot.driver().controllerState().robotMode);
}

std::string UrController::brakeRelease() {
    m_robot.driver().brakeRelease();
    return std::string("robot mode ") + nameOf(m_robot.driver().controllerState().robotMode);
}

std::string UrController::unlockProtectiveStop(bool causeInspected) {
    return m_robot.driver().unlockProtectiveStop(causeInspected);
}

void UrController::setSpeedSlider(double fraction) {
    m_robot.driver().setSpeedSlider(fraction); // the RTDE writer sends it with the next heartbeat
}

} // namespace evlm::ur
