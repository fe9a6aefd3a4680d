#pragma once

// Shared by the tests that run the simulated world: the arm model, one renderer for the whole
// test binary (an EGL context per test would only cost time), and shipped scenes by name.

#include "engine/knowledgebase.h"
#include "engine/robot.h"
#include "robot/armmodel.h"
#include "robot/rig.h"
#include "robot/sim/renderer.h"
#include "robot/sim/scenefile.h"

#include <memory>
#include <string>

namespace evlm::test {

inline const robot::ArmModel& armModel() {
    return robot::ur5ArmModel();
}

inline std::shared_ptr<sim::SceneRenderer> sharedRenderer() {
    static auto renderer = std::make_shared<sim::SceneRenderer>();
    return renderer;
}

inline sim::Scene shippedScene(const std::string& name) {
    return sim::loadScene(resourceDir() + "/scenes/" + name + ".json", KnowledgeBase::builtIn());
}

/// A robot decorator for tests: forwards everything to the robot it wraps; a test overrides
/// execute() to count, log or fail primitives.
class ForwardingRobot : public Robot {
public:
    explicit ForwardingRobot(Robot& inner)
        : m_inner(inner) {}
    std::string description() const override { return m_inner.description(); }
    PrimitiveResult execute(const PrimitiveRequest& r) override { return m_inner.execute(r); }
    void stop() override { m_inner.stop(); }
    void clearStop() override { m_inner.clearStop(); }
    bool isStopped() const override { return m_inner.isStopped(); }
    ArmState state() const override { return m_inner.state(); }
    void setStateObserver(StateObserver o) override { m_inner.setStateObserver(std::move(o)); }

protected:
    Robot& m_inner;
};

} // namespace evlm::test
