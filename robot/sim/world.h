#pragma once

// The simulated tabletop's true state. Objects rest on a support, sit in a container, are held
// by the gripper, or stand fixed (furniture); their positions follow from that chain, so what is
// on a plate moves with the plate and what is in a drawer slides out with it. Only the goal
// checker, the simulated arm and the renderer read this; perception sees camera images.

#include "engine/formalgoal.h"

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace evlm {
class KnowledgeBase;
}

namespace evlm::sim {

enum class Shape { Box, Cylinder, Sphere };

/// How an openable object opens: a drawer slides toward the robot (-x), a door swings about a
/// vertical hinge on its left (+y) or right (-y) edge.
enum class Mechanism { None, Drawer, DoorHingeLeft, DoorHingeRight };

/// How an object rests: as modelled, its own z axis up, or lying on a side, its own z axis
/// along the table (a bottle in a rack, one knocked over, a book laid flat).
enum class Pose { Upright, Lying };

struct Placement {
    enum class Kind { Fixed, On, In, Held };
    Kind kind = Kind::Fixed;
    std::string parent;                ///< the support (On) or container (In)
    Eigen::Vector2d offset{0, 0};      ///< from the parent's centre, in the base frame's x and y
    Eigen::Vector3d position{0, 0, 0}; ///< Fixed: centre of the bottom face
};

struct Object {
    std::string id;
    std::string category;
    std::string color; ///< a name: "blue", "wood"
    Eigen::Vector3f rgb{0.5f, 0.5f, 0.5f};
    Shape shape = Shape::Box;
    Eigen::Vector3d size{0.05, 0.05, 0.05}; ///< extents along x, y, z (cylinder: diameter, height)
    Placement placement;
    Mechanism mechanism = Mechanism::None;
    bool open = false;
    double openFraction = 0.0; ///< 0 closed .. 1 open, for animation; equals `open` at rest
    double travel = 0.0;       ///< drawer: how far it slides out (m)
    std::string partOf;        ///< a drawer's dresser
    double wall = 0.01;        ///< container wall thickness (m)
    Pose pose = Pose::Upright;
    /// Radians about the vertical from the base's +x: where a lying object's own z axis points
    /// (its length), how far an upright one is turned.
    double yaw = 0.0;

    bool lying() const { return pose == Pose::Lying; }
    /// The object's own axes in the base frame. Lying, it rests on its broader side: the
    /// smaller of its own x and y extents is up.
    Eigen::Matrix3d rotation() const;
    /// The axis-aligned extents of the box it fills, along the base's x, y and z: `size` for
    /// an upright object that is not turned.
    Eigen::Vector3d extents() const;
    bool isOpenable() const { return mechanism != Mechanism::None; }
    bool isDoor() const {
        return mechanism == Mechanism::DoorHingeLeft || mechanism == Mechanism::DoorHingeRight;
    }
};

class World : public GoalState {
public:
    explicit World(const KnowledgeBase& kb);

    const KnowledgeBase& knowledge() const { return *m_kb; }

    void add(Object object);
    const std::vector<Object>& objects() const { return m_objects; }
    const Object* find(std::string_view id) const;
    Object* find(std::string_view id);
    const Object& get(std::string_view id) const; ///< throws std::out_of_range naming the id

    bool is(std::string_view id, std::string_view kind) const; ///< knowledge-base type test

    /// The axis-aligned box an object occupies now (a covering towel drapes over what it
    /// covers; a held object hangs below the gripper).
    Eigen::AlignedBox3d box(std::string_view id) const;
    /// Whether a container limits how tall what it holds may stand: all but the open-topped that
    /// do not close (a basket, a carton, a caddy hold what sticks out above their rim; a drawer,
    /// a cabinet, a box with a lid, a rack's slots do not).
    bool limitsHeight(std::string_view id) const;
    /// Where a container's contents go: its inside, moved with the drawer when it slides.
    Eigen::AlignedBox3d interior(std::string_view id) const;
    /// A drawer's or a door's handle as it is now: a bar standing out of the front (a drawer's
    /// across the middle, a door's upright near its free edge), what the gripper closes on.
    struct Handle {
        Eigen::Vector3d centre = Eigen::Vector3d::Zero();
        Eigen::Vector3d size = Eigen::Vector3d::Zero(); ///< along the bar's own axes
        Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    };
    /// Nullopt for what does not open.
    std::optional<Handle> handle(std::string_view id) const;
    /// How far a handle stands out of its front (m).
    static constexpr double kHandleDepth = 0.025;

    /// The region a drawer or door sweeps through while opening; empty for others.
    Eigen::AlignedBox3d sweptRegion(std::string_view id) const;

    /// Objects placed directly on or in `id`.
    std::vector<std::string> childrenOf(std::string_view id) const;
    /// True when `id` sits, possibly through others, inside a closed container.
    std::optional<std::string> closedContainerAround(std::string_view id) const;
    /// The towel (or other cover) on `id`, if any.
    std::optional<std::string> coverOn(std::string_view id) const;

    /// What the gripper holds; empty when it holds nothing.
    const std::string& held() const { return m_held; }
    /// Where a held object hangs: the gripper's tool centre point.
    void setGripperPoint(const Eigen::Vector3d& tcp) { m_tcp = tcp; }
    const Eigen::Vector3d& gripperPoint() const { return m_tcp; }

    // State changes used by the simulated arm. They keep the placement chain consistent; they do
    // not check physics (the arm does).
    void pickUp(std::string_view id);
    void putDown(std::string_view id, Placement::Kind kind, std::string_view parent,
                 const Eigen::Vector2d& offset);
    void setOpen(std::string_view id, bool open);
    /// A drawer stuck part way: `fraction` (0..1) of its travel out, neither open nor closed
    /// (the whole way out it is open, all the way in closed).
    void setOpenFraction(std::string_view id, double fraction);

    /// A free spot for `id` on or in `parent`, nearest to the parent's centre (or to `prefer`,
    /// an offset from it); nullopt when it does not fit anywhere. With `avoidLanes` it first
    /// tries spots outside the lanes in front of and behind other objects. With
    /// `keepSweepsClear` it never puts it where a drawer or a door sweeps (what a placing hand
    /// heeds; a falling object does not).
    std::optional<Eigen::Vector2d> freeSpot(std::string_view id, Placement::Kind kind,
                                            std::string_view parent,
                                            const Eigen::Vector2d& prefer = {0, 0},
                                            bool avoidLanes = true,
                                            bool keepSweepsClear = true) const;

    /// Problems of a scene, one sentence each: objects that do not fit their container or
    /// support, objects that overlap, chains that loop. Empty when the world is sound.
    std::vector<std::string> problems() const;

    // GoalState: the true state judges success.
    std::vector<std::string> objectIds() const override;
    std::string categoryOf(std::string_view id) const override;
    bool isIn(std::string_view object, std::string_view container) const override;
    bool isOn(std::string_view object, std::string_view support) const override;
    bool isOpen(std::string_view object) const override;
    bool isClosed(std::string_view object) const override;
    bool isHeld(std::string_view object) const override;
    /// Its scene colour's name and the name perception gives its colour ("wood", "brown").
    std::vector<std::string> colorsOf(std::string_view object) const override;
    std::optional<std::array<double, 3>> positionOf(std::string_view object) const override;
    /// A drawer of its dresser, or in or on it (through supports).
    bool belongsTo(std::string_view part, std::string_view whole) const override;
    std::optional<Extent> extentOf(std::string_view object) const override;

private:
    Eigen::AlignedBox3d boxAt(const Object& o, const Eigen::Vector3d& bottomCentre) const;
    Eigen::Vector3d bottomCentre(const Object& o, int depth) const;
    Eigen::AlignedBox3d closedBox(const Object& o) const; ///< drawer at rest, door shut
    // freeSpot's phases: the boxes of what stands beside `id` on or in `parent`, where drawers
    // and doors other than the parent sweep, and the lanes in front of and behind what stands
    // on a surface at height `bottom`.
    std::vector<Eigen::AlignedBox3d> boxesBeside(std::string_view id,
                                                 std::string_view parent) const;
    std::vector<Eigen::AlignedBox3d> sweepsBeside(std::string_view parent) const;
    std::vector<Eigen::AlignedBox3d> lanesOn(std::string_view id, std::string_view parent,
                                             double bottom) const;

    const KnowledgeBase* m_kb;
    std::vector<Object> m_objects;
    std::string m_held;
    Eigen::Vector3d m_tcp{0.3, 0.0, 0.4};
};

std::string_view nameOf(Shape shape);
std::string_view nameOf(Mechanism mechanism);
std::string_view nameOf(Pose pose); ///< "upright", "lying"

} // namespace evlm::sim
