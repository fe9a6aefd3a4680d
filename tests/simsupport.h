#pragma once

// Shared by the tests that run the simulated world: the arm model, one renderer for the whole
// test binary (an EGL context per test would only cost time), and shipped scenes by name.

#include "engine/knowledgebase.h"
#include "robot/armmodel.h"
#include "robot/sim/renderer.h"
#include "robot/sim/scenefile.h"

#include <memory>
#include <string>

namespace evlm::test {

inline const robot::ArmModel& armModel() {
    static const robot::ArmModel model =
        robot::ArmModel::load(resourceDir() + "/robots/ur5_robotiq.urdf");
    return model;
}

inline std::shared_ptr<sim::SceneRenderer> sharedRenderer() {
    static auto renderer = std::make_shared<sim::SceneRenderer>();
    return renderer;
}

inline sim::Scene shippedScene(const std::string& name) {
    return sim::loadScene(resourceDir() + "/scenes/" + name + ".json", KnowledgeBase::builtIn());
}

} // namespace evlm::test
