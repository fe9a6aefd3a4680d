#pragma once

// The one factory of the devices a run drives: the Robot, the Camera and the Detector, built
// from one description (RigConfig), so that the console, every command of the runner and the
// tests assemble a rig the same way. Today every kind is the simulator's ("sim"); the UR5 and
// Robotiq drivers, the D435 and the detector servers add their kinds here and nowhere else.
//
// What only a simulator has (the true state that judges success, the shapes the 3D view draws,
// the instance image behind the detector) is the optional Simulation part of a rig: null on a
// real rig, so a caller that needs it says so, and nothing reaches around the interfaces.

#include "engine/camera.h"
#include "engine/rigconfig.h"
#include "engine/robot.h"
#include "robot/armcontroller.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace evlm {
class FormalGoal;
}
namespace evlm::robot {
struct ArmModel;
}
namespace evlm::sim {
struct Scene;
struct ScenePart;
class World;
class SimulatedArm;
class SimulatedCamera;
class SceneRenderer;
} // namespace evlm::sim

namespace evlm::robot {

/// The rig's one description (engine/rigconfig.h), in the factory's namespace.
using RigConfig = evlm::RigConfig;

/// The kinds each part may be, for help texts and error messages.
const std::vector<std::string>& robotKinds();
const std::vector<std::string>& cameraKinds();
const std::vector<std::string>& detectorKinds();

/// Why this description cannot be built, one sentence that names the field and what to do;
/// nullopt when it can (the scene file is read only by makeRig).
std::optional<std::string> rigProblem(const RigConfig& config);

/// A description makeRig cannot build, or a scene file it cannot load (the message names the
/// file and the field).
class RigError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// One offscreen EGL context for every simulated camera of the process, made on first use.
std::shared_ptr<sim::SceneRenderer> sharedSceneRenderer();

/// The UR5 with its 2F-85 as the URDF in resources/robots describes it; loaded once.
const ArmModel& ur5ArmModel();
/// The file ur5ArmModel() reads.
std::string ur5UrdfPath();

/// A scene given as a file, or as the name of a shipped scene; the path as given when neither
/// exists (loading it then names it).
std::string scenePath(const std::string& sceneOrName);

/// The simulator's own part of a rig. Only the judge of success, the console's 3D view, the
/// render command and tests read it; perception, planner and validator never see it.
class Simulation {
public:
    virtual ~Simulation() = default;
    virtual const sim::Scene& scene() const = 0;
    /// The true state: whether the goal judged by (the scene's formal goal, or the one given
    /// to judgeBy) holds now.
    virtual bool goalReached() const = 0;
    /// Judges by another formal goal (a run's --goal), grounded in the world as it is now;
    /// std::invalid_argument names a description that matches no object or several.
    virtual void judgeBy(const FormalGoal& goal) = 0;
    /// What the gripper truly holds (an object id), empty when nothing.
    virtual std::string heldInTruth() const = 0;
    /// Every shape of the world and of the arm at `state`, for a 3D view; call it on the
    /// thread that runs the primitives (the world changes there).
    virtual std::vector<sim::ScenePart> sceneParts(const ArmState& state) const = 0;
    /// The simulated arm (failure injection, speed); null when the arm is a UR (an emulated
    /// one moves this scene through its scene port).
    virtual sim::SimulatedArm* simulatedArm() = 0;
    /// The simulated camera (the instance image).
    virtual sim::SimulatedCamera& simulatedCamera() = 0;
    virtual sim::World& world() = 0;
};

class Rig {
public:
    virtual ~Rig() = default;
    virtual Robot& robot() = 0;
    virtual Camera& camera() = 0;
    virtual Detector& detector() = 0;
    /// Null on a rig without a simulator.
    virtual Simulation* simulation() = 0;
    /// The robot's controller (a UR's modes, safety and dashboard actions); null for the
    /// simulated arm, which has none.
    virtual ArmController* controller() { return nullptr; }
    /// "simulated UR5 with Robotiq 2F-85; simulated RealSense D435; simulated detector"
    std::string describe();
    /// What the operator should know before trusting the rig (a calibration never measured or
    /// stale), one sentence each, for the console's banner and the runner's stderr.
    virtual std::vector<std::string> warnings() const { return {}; }
};

/// Builds the rig a description names. Throws RigError naming the problem and what to do, and
/// sim::RenderError when the simulated camera finds no OpenGL.
std::unique_ptr<Rig> makeRig(const RigConfig& config);

} // namespace evlm::robot
