#pragma once

// The simulated world and the arm as lit OpenSceneGraph geometry, for the console's 3D view:
// the same shapes the camera renders, plus the arm along its links with its gripper. The
// shapes are taken on the thread that owns the world (the loop's, during a run) as plain data;
// a SceneNodeCache on the GUI thread turns them into a scene whose geometry is built once and
// whose transforms follow each new set of shapes.

#include "engine/robot.h"
#include "robot/sim/world.h"

#include <osg/Group>
#include <osg/MatrixTransform>
#include <osg/ref_ptr>
#include <vector>

namespace evlm::robot {
struct ArmModel;
}

namespace evlm::sim {

struct ScenePart {
    Shape shape = Shape::Box;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    Eigen::Vector3d size = Eigen::Vector3d::Ones();
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector4f rgba{0.5f, 0.5f, 0.5f, 1.0f};
};

/// Every shape of the world and of the arm at `state`, in the base frame.
std::vector<ScenePart> sceneParts(const World& world, const robot::ArmModel& arm,
                                  const ArmState& state);
/// The arm's shapes alone: a cylinder along each link, a sphere at each joint, the gripper.
std::vector<ScenePart> armParts(const robot::ArmModel& arm, const ArmState& state);

class SceneNodeCache {
public:
    SceneNodeCache();
    osg::ref_ptr<osg::Group> root() const { return m_root; }
    /// Moves the scene to `parts`; geometry is rebuilt only when the shapes themselves change
    /// (their number, kind or colour), not when they move.
    void update(const std::vector<ScenePart>& parts);
    int rebuilds() const { return m_rebuilds; }

private:
    osg::ref_ptr<osg::Group> m_root;
    std::vector<osg::ref_ptr<osg::MatrixTransform>> m_transforms;
    std::vector<ScenePart> m_parts;
    int m_rebuilds = 0;
};

} // namespace evlm::sim
