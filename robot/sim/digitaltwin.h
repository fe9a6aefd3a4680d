#pragma once

// The digital twin (engine/twin.h) built from the scene graph the robot believes: every node
// becomes a box where perception saw it, resting on or inside what the graph says it rests on
// or is inside, and the simulated arm plays the step on that world through inverse kinematics.
// It reads nothing of the simulator's true state, so it previews the UR5's steps the same way.
// Along the motion it checks the arm's links (as capsules), the gripper and the held object
// against every other object's box and the table, and the door panels the camera saw, with the
// collision model the simulated arm checks the true world with (robot/sim/collision.h).

#include "engine/twin.h"
#include "robot/armmodel.h"
#include "robot/sim/collision.h"
#include "robot/sim/world.h"

#include <string>
#include <vector>

namespace evlm {
class KnowledgeBase;
}

namespace evlm::sim {

/// A world of `graph`'s objects: boxes of their perceived sizes (SceneNode::size, else
/// 6 cm) at their perceived positions; On and Inside edges make supports and containers (the
/// smallest container, else the smallest support, when the graph names several); drawers
/// (what slides) and doors (what is hinged) open as the graph's state says; `holding` hangs in
/// the gripper. Nodes without a position and loops of supports are placed as they can be and
/// named in `notes`. An open door's box is split into its body and its panel (`panels`).
World worldFromGraph(const SceneGraph& graph, const KnowledgeBase& kb, const std::string& holding,
                     std::vector<std::string>* notes = nullptr,
                     std::vector<DoorPanel>* panels = nullptr);

class SimulatedTwin : public DigitalTwin {
public:
    SimulatedTwin(const KnowledgeBase& kb, robot::ArmModel model);
    /// Throws nothing: a graph it cannot play gives a forecast that did not run.
    TwinForecast preview(const SceneGraph& graph, const PrimitiveRequest& request,
                         const std::string& holding) override;
    /// Within 3 cm of the arm's links, else within 6 (perception places boxes to a centimetre or
    /// two; the true contact is where the robot stopped).
    std::vector<TwinCollision> contactsAt(const SceneGraph& graph, const PrimitiveRequest& request,
                                          const std::string& holding,
                                          const std::array<double, 6>& joints) override;

private:
    TwinForecast play(const SceneGraph& graph, const PrimitiveRequest& request,
                      const std::string& holding) const;

    const KnowledgeBase& m_kb;
    robot::ArmModel m_model;
};

} // namespace evlm::sim
