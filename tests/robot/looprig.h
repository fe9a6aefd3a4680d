#pragma once

// The whole loop on a simulated scene, wired as the runner wires it (offline modules, the
// simulated arm, camera and detector): shared by the tests of the closed loop.

#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "engine/offline/graphvalidator.h"
#include "engine/offline/symbolicplanner.h"
#include "engine/taskloop.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "tests/simsupport.h"

#include <string>
#include <vector>

namespace evlm::test {

/// Records every planner input, then asks the real planner: a decorator of the interface.
class RecordingPlanner : public TaskPlanner {
public:
    explicit RecordingPlanner(TaskPlanner& inner)
        : m_inner(inner) {}
    PlannerOutput plan(const PlannerInput& input) override {
        inputs.push_back(input);
        outputs.push_back(m_inner.plan(input));
        return outputs.back();
    }
    std::vector<PlannerInput> inputs;
    std::vector<PlannerOutput> outputs;

private:
    TaskPlanner& m_inner;
};

/// One scene with everything the loop needs, wired as the runner wires it.
struct Rig {
    explicit Rig(const std::string& name, sim::SimulatedArmOptions arm = {}, LoopConfig config = {})
        : scene(
              sim::loadScene(resourceDir() + "/scenes/" + name + ".json", KnowledgeBase::builtIn()))
        , robot(scene.world, test::armModel(), arm)
        , camera(scene.world, {}, test::sharedRenderer())
        , detector(camera)
        , perception(KnowledgeBase::builtIn())
        , planner(KnowledgeBase::builtIn(), {{scene.goal, scene.formalGoal}})
        , recording(planner)
        , validator(KnowledgeBase::builtIn())
        , ownTwin(KnowledgeBase::builtIn(), test::armModel())
        , config(config) {
        this->config.previewSteps = false; // the twin tells what a protective stop met
    }
    TaskLoop loop(Robot* r = nullptr, ApprovalGate* gate = nullptr) {
        LoopParts parts{
            &camera, &detector, &perception, &recording, &validator, r ? r : &robot, gate, [this] {
                return planner.believedGraph();
            }};
        parts.twin = twin;
        return TaskLoop(parts, config);
    }
    /// The loop's digital twin (it tells what a protective stop met); null for none.
    DigitalTwin* twin = &ownTwin;
    sim::Scene scene;
    sim::SimulatedArm robot;
    sim::SimulatedCamera camera;
    sim::SimulatedDetector detector;
    GeometricPerception perception;
    SymbolicPlanner planner;
    RecordingPlanner recording;
    GraphValidator validator;
    sim::SimulatedTwin ownTwin;
    LoopConfig config;
};

} // namespace evlm::test
