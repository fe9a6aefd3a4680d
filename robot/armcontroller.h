#pragma once

// A robot controller's own face, beside the Robot interface the loop drives: what the console's
// controller panel shows (modes, safety, the stream's health, the controller's messages) and
// the actions it allows (power on, brake release, unlock a protective stop, the speed slider).
// A rig whose robot has a controller of this kind (a UR) gives it through Rig::controller(), so
// nothing above robot/ casts a Robot to find out which driver it is.

#include <optional>
#include <string>
#include <vector>

namespace evlm::robot {

/// The controller as the panel shows it, already in words.
struct ControllerSnapshot {
    bool streaming = false;    ///< a state packet has come
    bool connected = false;    ///< the driver's connection stands
    bool readyToMove = false;  ///< powered, brakes released, safety normal
    std::string robotMode;     ///< "RUNNING"
    std::string safetyMode;    ///< "NORMAL", "PROTECTIVE_STOP"
    bool safetyNormal = false; ///< normal or reduced: primitives may be sent
    bool protectiveStop = false;
    std::string runtimeState;            ///< "PLAYING"
    std::vector<std::string> robotBits;  ///< "power on", "program running", "teach button"
    std::vector<std::string> safetyBits; ///< "normal", "protective stopped", ...
    double speedScaling = 0.0;
    double targetSpeedFraction = 0.0;
    std::optional<double> packetAgeMs; ///< none before the first packet
    std::string fault;                 ///< the stream's fault, empty while it is live
    std::vector<std::string> messages; ///< the controller's, oldest first
};

/// One step of connecting, as the panel lists it: "RTDE: protocol 2, 500 Hz, ..."
struct ControllerConnectStep {
    std::string what;
    bool ok = false;
    std::string detail;
};

class ArmController {
public:
    virtual ~ArmController() = default;
    /// "UR5 at 192.168.1.10 (URSoftware 5.11.1)"
    virtual std::string description() const = 0;
    virtual std::vector<ControllerConnectStep> connectSteps() const = 0;
    /// Cheap (the driver's last packet): the panel asks ten times a second.
    virtual ControllerSnapshot snapshot() const = 0;
    /// The actions below wait on the controller (up to seconds): call them off the GUI
    /// thread. Each returns the controller's answer in words, or throws std::runtime_error
    /// naming what failed.
    virtual std::string powerOn() = 0;
    virtual std::string brakeRelease() = 0;
    /// Refused (with the reason, nothing sent) unless the operator confirmed the cause of the
    /// stop was inspected.
    virtual std::string unlockProtectiveStop(bool causeInspected) = 0;
    /// 0..1; sent with the driver's next packet (any thread).
    virtual void setSpeedSlider(double fraction) = 0;
};

} // namespace evlm::robot
