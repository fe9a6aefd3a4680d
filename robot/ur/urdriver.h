#pragma once

// The UR5's driver: one client per protocol of the controller, as the official client
// library's driver holds them. The dashboard (power, brakes, stop, unlock), RTDE (the state at
// 125 / 500 Hz, the speed slider, the heartbeat), the secondary interface (programs, and the
// controller's messages on a thread of its own) and the Robotiq URCap's socket. It sends a
// program only when the robot is safe to move, follows it to its end by the job registers, and
// ends it as a Fault naming the cause on a protective stop, an e-stop, a lost stream or a
// runtime exception. It knows nothing of objects: UrRobot (urrobot.h) builds the primitives'
// programs on it.

#include "engine/robot.h"
#include "robot/ur/dashboard.h"
#include "robot/ur/robotiq.h"
#include "robot/ur/rtdeclient.h"
#include "robot/ur/scriptgen.h"
#include "robot/ur/urrobotoptions.h"

#include <Eigen/Geometry>
#include <atomic>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace evlm::ur {

/// One step of connecting, as the console's connect dialog lists it.
struct ConnectStep {
    std::string what; ///< "dashboard", "RTDE", ...
    bool ok = false;
    std::string detail; ///< "URSoftware 5.11.1.108318", or what failed and what to do
};

struct ConnectReport {
    std::vector<ConnectStep> steps;
    RtdeHandshake rtde;
    dashboard::PolyscopeVersion polyscope;
    bool ok() const;
    std::string text() const; ///< one line per step
};

/// A primitive's result: its outcome, what to tell the operator, how long it took.
PrimitiveResult primitiveResult(PrimitiveOutcome outcome, std::string message, double seconds);

class UrDriver {
public:
    /// Reads the connection's options (host, ports, RTDE, the speed slider, the gripper's speed
    /// and force, the programs' limits, watchdog and timeout) from `options`.
    explicit UrDriver(UrRobotOptions options);
    ~UrDriver();
    UrDriver(const UrDriver&) = delete;
    UrDriver& operator=(const UrDriver&) = delete;

    /// Dashboard, RTDE, the secondary interface and the gripper, in that order; stops at the
    /// first step that fails (the report names it). Powers nothing on.
    ConnectReport connect();
    void disconnect();
    bool isConnected() const;
    /// What the last connect() found, step by step.
    ConnectReport connectReport() const;

    // What the console's robot panel shows and allows.
    RtdeState controllerState() const;
    std::string rtdeFault() const;
    /// The controller's text, KEY and runtime-exception messages, oldest first (the last 200).
    std::vector<std::string> controllerMessages() const;
    void powerOn();
    void brakeRelease();
    /// Refused (with the reason, nothing sent) unless the operator confirmed the cause was
    /// inspected and 5 s have passed since the stop; else the controller's answer.
    std::string unlockProtectiveStop(bool causeInspected);
    void setSpeedSlider(double fraction);
    int programsSent() const { return m_programsSent.load(); }

    /// stopj at once, from any thread; the running program's wait ends Stopped, and nothing is
    /// sent until clearStop().
    void stop();
    void clearStop();
    bool isStopped() const { return m_stop.load(); }

    /// The joints from the RTDE stream, the gripper's opening and whether it holds something.
    ArmState armState() const;
    /// The controller's TCP pose from the RTDE stream (actual_TCP_pose); none before the first
    /// package.
    std::optional<Eigen::Isometry3d> toolPose() const;
    void setStateObserver(Robot::StateObserver observer);
    /// What the primitives found the fingers closed on (ArmState::holding).
    void setHolding(bool holding);
    bool holding() const;

    /// A Fault naming why nothing may be sent now (not connected, the stream lost, the robot not
    /// running in a normal or reduced safety mode), or nullopt.
    std::optional<PrimitiveResult> refuseUnlessSafe(const std::string& what) const;
    /// A program with the next job id, the arm's limits and the heartbeat watchdog.
    ProgramBuilder newProgram(const std::string& kind);
    /// Sends the program and follows it to its end, adding its time to `seconds`; logs how it
    /// ended.
    PrimitiveResult runProgram(ProgramBuilder& program, const std::string& what, double& seconds);
    PrimitiveResult moveGripper(int position, const std::string& what, robotiq::MoveResult& moved);
    /// The gripper's object status says its fingers closed on through (an object it held
    /// slipped out); false when it cannot say.
    bool fingersClosedOnNothing();
    /// The result of a primitive the operator stopped (the dashboard's stop after stopj).
    PrimitiveResult stopped(const std::string& what, double seconds);

private:
    PrimitiveResult sendAndAwait(ProgramBuilder& program, const std::string& what, double& seconds);
    /// The program's job registers, safety and exceptions in one RTDE package: its result once
    /// it ended, nullopt while it runs.
    std::optional<PrimitiveResult> judgePackage(const RtdeState& s, const ProgramBuilder& program,
                                                const std::string& what, bool& started,
                                                std::uint64_t exceptionsBefore, double seconds);
    void readMessages();
    void addMessage(std::string text);
    void sendStopToController();
    void observe(const RtdeState& s);

    UrRobotOptions m_options;
    dashboard::Client m_dashboard;
    RtdeClient m_rtde;
    robotiq::Client m_gripper;
    TcpSocket m_secondary;
    std::mutex m_sendMutex; // programs and stopj share the secondary socket
    std::thread m_messageReader;
    std::atomic<bool> m_quit{false};
    std::atomic<bool> m_connected{false};
    std::atomic<bool> m_stop{false};
    std::atomic<int> m_programsSent{0};
    int m_nextJob = 100;

    mutable std::mutex m_mutex; // guards what follows
    std::deque<std::string> m_messages;
    ConnectReport m_report;
    std::uint64_t m_exceptions = 0; ///< runtime exceptions seen so far
    std::string m_lastException;
    bool m_holding = false;
    double m_gripperClosed = 0.0;
    std::optional<double> m_protectiveStopSeenAt; ///< steady clock seconds
    Robot::StateObserver m_observer;
};

} // namespace evlm::ur
