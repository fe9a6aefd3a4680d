#pragma once

// Shared by the tests that run the simulated world: the arm model, one renderer for the whole
// test binary (an EGL context per test would only cost time), and shipped scenes by name.

#include "engine/knowledgebase.h"
#include "engine/robot.h"
#include "robot/armmodel.h"
#include "robot/rig.h"
#include "robot/sim/renderer.h"
#include "robot/sim/scenefile.h"

#include <cstdio>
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

/// The scene graph of the true state, with true boxes: what exact perception would make of it.
inline SceneGraph trueGraph(const sim::World& w) {
    SceneGraph g;
    for (const sim::Object& o : w.objects()) {
        if (o.placement.kind == sim::Placement::Kind::Held) {
            continue;
        }
        const Eigen::AlignedBox3d b = w.box(o.id);
        SceneNode n;
        n.id = o.id;
        n.category = o.category;
        n.color = o.color;
        n.position = Position3{b.center().x(), b.center().y(), b.center().z()};
        n.size = extentToMm(b.sizes().x(), b.sizes().y(), b.sizes().z());
        if (!o.partOf.empty()) {
            n.attributes["part_of"] = o.partOf;
        }
        if (o.isOpenable()) {
            n.state = o.open ? PartState::Open : PartState::Closed;
        }
        g.nodes.push_back(std::move(n));
        if (o.placement.kind == sim::Placement::Kind::On ||
            o.placement.kind == sim::Placement::Kind::In) {
            g.edges.push_back(
                {o.id,
                 o.placement.kind == sim::Placement::Kind::On ? Relation::On : Relation::Inside,
                 o.placement.parent});
        }
    }
    return g;
}

/// The engine's robot decorator (engine/robot.h), as the tests have long named it.
using evlm::ForwardingRobot;

} // namespace evlm::test
