#pragma once

// The scene tst_collision and tst_route share: a tall paper towel roll stood where the arm's
// swing toward task 2's bread passes, unseen (the arm meets it) or seen (the arm goes round).

#include "robot/sim/simulatedarm.h"
#include "tests/simsupport.h"

#include <string>

namespace evlm::test {

/// Stands a paper towel roll `id` on the table where the first choice of the GRASP of the bread
/// passes more than 30 cm out and 15 cm up, a tenth of a metre taller than the arm there.
/// False, the world as it was, when the swing passes nowhere so.
inline bool standRollInTheSwing(sim::World& w, const std::string& id) {
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    {
        sim::World clear = w;
        sim::SimulatedArm arm(clear, armModel(), {});
        if (arm.execute(parseAction("GRASP bread")).outcome != PrimitiveOutcome::Succeeded) {
            return false;
        }
        for (const sim::TrajectoryPoint& p : arm.lastTrajectory()) {
            const Eigen::Vector3d tcp = armModel().tcpPose(p.joints).translation();
            if (tcp.x() > 0.3 && tcp.z() > 0.15 && at.isZero()) {
                at = tcp;
            }
        }
    }
    if (at.isZero()) {
        return false;
    }
    sim::Object roll;
    roll.id = id;
    roll.category = "paper_towel";
    roll.shape = sim::Shape::Cylinder;
    roll.size = {0.06, 0.06, at.z() + 0.1};
    roll.placement.kind = sim::Placement::Kind::On;
    roll.placement.parent = "table";
    const Eigen::Vector3d t = w.box("table").center();
    roll.placement.offset = {at.x() - t.x(), at.y() - t.y()};
    w.add(roll);
    return true;
}

} // namespace evlm::test
