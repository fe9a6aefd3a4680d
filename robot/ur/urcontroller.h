#pragma once

// The UR driver as the console's controller panel sees it (robot/armcontroller.h): the
// controller's codes decoded into words, the dashboard actions with their answers.

#include "robot/armcontroller.h"

namespace evlm::ur {

class UrRobot;

class UrController final : public robot::ArmController {
public:
    explicit UrController(UrRobot& robot)
        : m_robot(robot) {}
    std::string description() const override;
    std::vector<robot::ControllerConnectStep> connectSteps() const override;
    robot::ControllerSnapshot snapshot() const override;
    std::string powerOn() override;
    std::string brakeRelease() override;
    std::string unlockProtectiveStop(bool causeInspected) override;
    void setSpeedSlider(double fraction) override;

private:
    UrRobot& m_robot;
};

} // namespace evlm::ur
