#pragma once

// The emulator's scene: what the arm does to the objects of a scene file, as the simulated arm
// does it, so that a camera watching the same scene sees what the program did. The gripper
// closing around a graspable object takes it (unless a seeded draw injects a miss), closing on
// a drawer's front takes its handle; a held object follows the TCP and is put down on, or in,
// what lies under the TCP when the gripper opens; a drawer held by its handle opens with the
// TCP's travel toward the robot and closes with the travel back.
//
// Every motion is checked against the scene with the simulated arm's collision model
// (robot/sim/collision.h): the arm may touch what the TCP is at, or set out from, or goes to;
// anything else it meets is a protective stop, as a real controller's collision detection
// makes one, and what stands free is pushed a few centimetres. The arm does not back off: once
// the stop is unlocked it may move off what it leans on without stopping again.
//
// The world changes on the controller's clock thread; everything else reads it under the
// mover's mutex. Each change is also an event line ("pick banana", "put banana in drawer_red
// 0.010 -0.020", "open drawer_blue 1") for clients that keep a copy of the same scene.

#include "engine/robot.h"
#include "robot/sim/failureprofile.h"
#include "robot/sim/scenefile.h"
#include "robot/ur/emulator/controller.h"

#include <Eigen/Geometry>
#include <cstdint>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace evlm::ur::emulator {

class WorldMover {
public:
    /// `failureRate`: the probability that a GRASP or a drawer's handle slips (the paper's
    /// injected failures), drawn from `seed`. `mishaps`: the lab's (robot/sim/failureprofile.h)
    /// with the simulated arm's physics (robot/sim/landing.h): a carried object slips out on
    /// the way and lands where it falls (the fingers then close on through, as a 2F-85's do), an
    /// object is let go off the spot under the TCP, the fingers close on the neighbour, a door
    /// let go swings shut.
    WorldMover(sim::Scene scene, double failureRate, std::uint64_t seed, sim::Mishaps mishaps = {});

    /// Plugs the mover into a controller's configuration (the gripper's closing test) and, once
    /// the controller exists, into its ticks.
    void configure(ControllerConfig& config);
    void attach(Controller& controller);

    /// Whether motions are checked for collisions (on unless turned off).
    void setCollisions(bool on);
    /// What the last protective stop for a collision met in the true state ("wrist touched
    /// drawer_upper with the TCP at (...)"): for tests and research logs, never the loop's.
    std::string lastCollision() const;

    /// The gripper closes at `tcp`: what it closes on, if anything.
    std::optional<std::string> objectBetweenFingers(const Eigen::Isometry3d& tcp);
    /// After every tick: the held object follows, an opening gripper releases.
    void onTick(const ControllerSnapshot& s, const GripperRegisters& g);

    /// The scene as its file describes it again; the events start over.
    void reset();
    /// How often reset() ran: a scene port's other clients start over when it changes.
    std::size_t resets() const;
    /// Where the TCP was at the last tick.
    Eigen::Vector3d tcp() const;
    /// The arm at the last tick: its joints, the gripper's closing (0..1) and whether it holds.
    ArmState arm() const;

    /// Events after the first `from`, and the count so far.
    std::vector<std::string> eventsFrom(std::size_t from) const;
    std::size_t eventCount() const;

    // The true state, read under the mutex (tests, the scene port).
    std::string held() const;
    bool isOpen(const std::string& id) const;
    bool goalReached() const;
    std::string sceneName() const;
    /// Where an object's box centre is now.
    Eigen::Vector3d centreOf(const std::string& id) const;

private:
    void release(const Eigen::Vector3d& tcp);
    void record(std::string event);
    /// The event line of where `id` rests now ("put ...", or "floor ..." off the table).
    void recordPlacement(const std::string& id);
    bool mishap(double probability);
    /// The lab's knock-over mishap as the fingers close on `taken` (Mishaps::knockOver).
    void knockOverANeighbour(const std::string& taken);
    /// The arm at this tick against the scene: the protective stop's reason when it met
    /// something it may not touch.
    std::optional<std::string> collide(const ControllerSnapshot& s, const Eigen::Vector3d& tcp,
                                       const Eigen::Vector3d& before);
    /// A carried object slips out once the TCP has gone m_dropAfter from where it was picked.
    void dropIfDue(const Eigen::Vector3d& tcp);
    /// What the TCP carries follows it: the held object, the drawer or door by its handle.
    void follow(const Eigen::Vector3d& tcp);

    mutable std::mutex m_mutex;
    sim::Scene m_initial;
    sim::Scene m_scene;
    Eigen::Vector3d m_tcp{0, 0, 0};
    ArmState m_arm;
    double m_failureRate;
    std::mt19937_64 m_rng;
    sim::Mishaps m_mishaps;
    double m_stuckAt = 1.0; ///< how far the drawer in hand comes before it sticks (1: all the way)
    std::mt19937_64 m_mishapRng;
    double m_dropAfter = 0.0; ///< m of travel after which the carried object slips out; 0 never
    Eigen::Vector2d m_pickedAt{0, 0};
    std::string m_handle; ///< the openable held by its handle
    double m_handleStartX = 0.0;
    double m_handleStartAngle = 0.0;    ///< a door's: the TCP's angle about the hinge
    double m_handleStartFraction = 0.0; ///< how far open it was when grasped
    bool m_handleStartOpen = false;
    bool m_wasHolding = false;
    // A closing gripper asks every tick; whether this close slips is drawn once, at the first
    // object it meets, and holds until the fingers are opened again.
    bool m_slipDrawn = false;
    bool m_slips = false;
    std::vector<std::string> m_events;
    std::size_t m_resets = 0;
    Controller* m_controller = nullptr;
    bool m_collisions = true;
    std::set<std::string> m_leaningOn; ///< what the arm touched when it last stopped
    std::string m_lastCollision;
};

} // namespace evlm::ur::emulator
