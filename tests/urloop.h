#pragma once

// The loop over the UR driver and an in-process emulator acting on a scene, with the offline
// modules, the digital twin and the simulated camera, as `run --robot ur` assembles them; the
// emulator's clock twenty times faster than the wall clock, the programs' watchdog in step.

#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "engine/offline/graphvalidator.h"
#include "engine/offline/symbolicplanner.h"
#include "engine/taskloop.h"
#include "robot/rig.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/scenefile.h"
#include "robot/ur/emulator/emulator.h"

#include <memory>
#include <mutex>
#include <string>

namespace evlm::test {

/// The emulator runs twenty times faster than the wall clock; the programs' heartbeat
/// watchdog is given the same real time as at 1x (0.5 s) in controller time.
inline constexpr double kUrTimeScale = 0.05;

/// `offset`: every port but the gripper's (63352 + K) should stay below the system's ephemeral
/// range (32768 on), where another test's connection may hold it. Throws NetworkError naming a
/// port that is taken.
struct UrLoop {
    UrLoop(const std::string& scenePath, int offset, double failureRate = 0.0,
           std::uint64_t seed = 1)
        : scene(sim::loadScene(scenePath, KnowledgeBase::builtIn()))
        , perception(KnowledgeBase::builtIn())
        , planner(KnowledgeBase::builtIn(), {{scene.goal, scene.formalGoal}})
        , validator(KnowledgeBase::builtIn())
        , twin(KnowledgeBase::builtIn(), robot::ur5ArmModel()) {
        ur::emulator::EmulatorOptions o;
        o.portOffset = offset;
        o.controller.timeScale = kUrTimeScale;
        o.world = std::make_shared<ur::emulator::WorldMover>(scene, failureRate, seed);
        emulator = std::make_unique<ur::emulator::Emulator>(o);
        emulator->setProgramObserver([this](const std::string& program) {
            std::lock_guard lock(programMutex);
            lastProgram = program;
        });
        emulator->start();
        robot::RigConfig c;
        c.robot = "ur";
        c.robotAddress = "127.0.0.1";
        c.robotPortOffset = offset;
        c.robotSpeed = 1.0;
        c.robotPowerOn = true;
        c.robotSilenceLimit = 0.5; // the in-process emulator on a loaded machine
        c.robotWatchdog = 0.5 / kUrTimeScale;
        c.scene = scenePath;
        rig = robot::makeRig(c);
    }

    RunResult run(int maxSteps = 20, LoopObserver* observer = nullptr) {
        LoopConfig config;
        config.maxSteps = maxSteps;
        config.previewSteps = false;
        LoopParts parts{&rig->camera(),
                        &rig->detector(),
                        &perception,
                        &planner,
                        &validator,
                        &rig->robot(),
                        nullptr,
                        [this] {
                            return planner.believedGraph();
                        }};
        parts.twin = &twin;
        TaskLoop loop(parts, config);
        if (observer)
            loop.addObserver(observer);
        return loop.run(scene.goal);
    }

    sim::Scene scene;
    GeometricPerception perception;
    SymbolicPlanner planner;
    GraphValidator validator;
    sim::SimulatedTwin twin;
    std::unique_ptr<ur::emulator::Emulator> emulator;
    std::unique_ptr<robot::Rig> rig;
    std::mutex programMutex;
    std::string lastProgram; ///< the last program the driver sent (a failure's message)
};

} // namespace evlm::test
