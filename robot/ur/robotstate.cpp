#include "robot/ur/robotstate.h"

#include "robot/ur/bytes.h"

#include <bit>
#include <type_traits>

namespace evlm::ur::primary {

namespace {

// Each sub-package's fields in wire order, visited by a writer or a reader: one list serves
// both directions, so they cannot disagree.

template <class V>
void fields(V& v, RobotModeData& m, Generation) {
    v(m.timestamp);
    for (bool* b : {&m.realRobotConnected, &m.robotEnabled, &m.powerOn, &m.emergencyStopped,
                    &m.protectiveStopped, &m.programRunning, &m.programPaused})
        v(*b);
    v(m.robotMode);
    v(m.controlMode);
    v(m.targetSpeedFraction);
    v(m.speedScaling);
    v(m.targetSpeedFractionLimit);
    v(m.reserved);
}

template <class V>
void fields(V& v, JointData& d, Generation) {
    for (JointState& j : d.joints) {
        v(j.q);
        v(j.qTarget);
        v(j.qd);
        v(j.current);
        v(j.voltage);
        v(j.motorTemperature);
        v(j.microTemperature);
        v(j.mode);
    }
}

template <class V>
void fields(V& v, ToolData& t, Generation) {
    v(t.analogInputRange[0]);
    v(t.analogInputRange[1]);
    v(t.analogInput[0]);
    v(t.analogInput[1]);
    v(t.voltage48V);
    v(t.outputVoltage);
    v(t.current);
    v(t.temperature);
    v(t.mode);
}

template <class V>
void fields(V& v, MasterboardData& m, Generation) {
    v(m.digitalInputBits);
    v(m.digitalOutputBits);
    v(m.analogInputRange[0]);
    v(m.analogInputRange[1]);
    v(m.analogInput[0]);
    v(m.analogInput[1]);
    v(m.analogOutputDomain[0]);
    v(m.analogOutputDomain[1]);
    v(m.analogOutput[0]);
    v(m.analogOutput[1]);
    v(m.temperature);
    v(m.robotVoltage48V);
    v(m.robotCurrent);
    v(m.ioCurrent);
    v(m.safetyMode);
    v(m.reducedMode);
    v(m.euromap67Installed);
    if (m.euromap67Installed) {
        v(m.euromapInputBits);
        v(m.euromapOutputBits);
        v(m.euromapVoltage);
        v(m.euromapCurrent);
    }
    v(m.reserved);
    v(m.operationalModeSelectorInput);
    v(m.threePositionEnablingDeviceInput);
    v(m.reserved2);
}

template <class V>
void fields(V& v, CartesianInfo& c, Generation) {
    for (double& x : c.pose)
        v(x);
    for (double& x : c.tcpOffset)
        v(x);
}

template <class V>
void fields(V& v, KinematicsInfoData& k, Generation) {
    for (std::uint32_t& c : k.checksum)
        v(c);
    for (auto* column : {&k.dhTheta, &k.dhA, &k.dhD, &k.dhAlpha})
        for (double& x : *column)
            v(x);
    v(k.calibrationStatus);
}

template <class V>
void fields(V& v, ConfigurationData& c, Generation) {
    for (std::size_t j = 0; j < 6; ++j) { // each joint's pair together
        v(c.jointMinLimit[j]);
        v(c.jointMaxLimit[j]);
    }
    for (std::size_t j = 0; j < 6; ++j) {
        v(c.jointMaxSpeed[j]);
        v(c.jointMaxAcceleration[j]);
    }
    for (double* x :
         {&c.vJointDefault, &c.aJointDefault, &c.vToolDefault, &c.aToolDefault, &c.eqRadius})
        v(*x);
    for (auto* column : {&c.dhA, &c.dhD, &c.dhAlpha, &c.dhTheta}) // not kinematics info's order
        for (double& x : *column)
            v(x);
    for (std::int32_t* x :
         {&c.masterboardVersion, &c.controllerBoxType, &c.robotType, &c.robotSubType})
        v(*x);
}

template <class V>
void fields(V& v, ForceModeData& f, Generation) {
    for (double& x : f.wrench)
        v(x);
    v(f.robotDexterity);
}

template <class V>
void fields(V& v, AdditionalInfo& a, Generation g) {
    v(a.freedriveButtonPressed);
    v(a.freedriveButtonEnabled);
    v(a.ioEnabledFreedrive);
    if (g == Generation::ESeries)
        v(a.reserved);
}

template <class V>
void fields(V& v, CalibrationData& c, Generation) {
    for (double& x : c.values)
        v(x);
}

template <class V>
void fields(V& v, SafetyData& s, Generation) {
    v(s.reserved);
    v(s.flags[0]);
    v(s.flags[1]);
    for (double& x : s.values)
        v(x);
}

template <class V>
void fields(V& v, ToolCommunicationInfo& t, Generation) {
    v(t.enabled);
    v(t.baudRate);
    v(t.parity);
    v(t.stopBits);
    v(t.rxIdleChars);
    v(t.txIdleChars);
}

template <class V>
void fields(V& v, ToolModeInfo& t, Generation) {
    v(t.outputMode);
    v(t.digitalOutputMode0);
    v(t.digitalOutputMode1);
}

struct Writer {
    ByteWriter& w;
    void operator()(bool b) { w.u8(b ? 1 : 0); }
    void operator()(std::uint8_t x) { w.u8(x); }
    void operator()(std::int8_t x) { w.i8(x); }
    void operator()(std::uint32_t x) { w.u32(x); }
    void operator()(std::int32_t x) { w.i32(x); }
    void operator()(std::uint64_t x) { w.u64(x); }
    void operator()(float x) { w.u32(std::bit_cast<std::uint32_t>(x)); }
    void operator()(double x) { w.f64(x); }
};

struct Reader {
    ByteReader& r;
    void operator()(bool& b) { b = r.u8("flag") != 0; }
    void operator()(std::uint8_t& x) { x = r.u8("uint8 field"); }
    void operator()(std::int8_t& x) { x = r.i8("int8 field"); }
    void operator()(std::uint32_t& x) { x = r.u32("uint32 field"); }
    void operator()(std::int32_t& x) { x = r.i32("int32 field"); }
    void operator()(std::uint64_t& x) { x = r.u64("uint64 field"); }
    void operator()(float& x) { x = std::bit_cast<float>(r.u32("float field")); }
    void operator()(double& x) { x = r.f64("double field"); }
};

bool sentBy(SubPackage type, Generation g) {
    return g == Generation::ESeries ||
           (type != SubPackage::SafetyData && type != SubPackage::ToolCommunicationInfo &&
            type != SubPackage::ToolModeInfo);
}

template <class T>
void write(ByteWriter& out, SubPackage type, const std::optional<T>& data, Generation g) {
    if (!data || !sentBy(type, g))
        return;
    T copy = *data;
    ByteWriter body;
    Writer writer{body};
    fields(writer, copy, g);
    const std::string bytes = body.take();
    out.u32(static_cast<std::uint32_t>(bytes.size() + 5));
    out.u8(static_cast<std::uint8_t>(type));
    out.bytes(bytes);
}

template <class T>
void read(std::string_view content, std::optional<T>& into, Generation g) {
    ByteReader sub(content, "primary robot state sub-package");
    Reader reader{sub};
    T data;
    fields(reader, data, g);
    into = data; // newer controllers append fields: the rest is not read
}

} // namespace

std::string encodeRobotState(const RobotStateData& s, Generation g) {
    ByteWriter w;
    write(w, SubPackage::RobotModeData, s.mode, g);
    write(w, SubPackage::JointData, s.joints, g);
    write(w, SubPackage::CartesianInfo, s.cartesian, g);
    write(w, SubPackage::KinematicsInfo, s.kinematics, g);
    write(w, SubPackage::CalibrationData, s.calibration, g);
    write(w, SubPackage::MasterboardData, s.masterboard, g);
    write(w, SubPackage::ToolData, s.tool, g);
    write(w, SubPackage::ConfigurationData, s.configuration, g);
    write(w, SubPackage::ForceModeData, s.forceMode, g);
    write(w, SubPackage::AdditionalInfo, s.additional, g);
    write(w, SubPackage::SafetyData, s.safety, g);
    write(w, SubPackage::ToolCommunicationInfo, s.toolCommunication, g);
    write(w, SubPackage::ToolModeInfo, s.toolMode, g);
    return w.take();
}

RobotStateData parseRobotState(std::string_view payload, Generation g) {
    RobotStateData s;
    ByteReader r(payload, "primary robot state");
    while (!r.atEnd()) {
        const std::uint32_t length = r.u32("sub-package length");
        // What remains holds the type byte and the content: length - 4 bytes.
        if (length < 5 || length - 4 > r.remaining())
            throw ProtocolError("primary robot state: a sub-package of " + std::to_string(length) +
                                " bytes where " + std::to_string(r.remaining() + 4) + " remain");
        const auto type = static_cast<SubPackage>(r.u8("sub-package type"));
        const std::string_view content = r.bytes(length - 5, "sub-package");
        switch (type) {
        case SubPackage::RobotModeData:
            read(content, s.mode, g);
            break;
        case SubPackage::JointData:
            read(content, s.joints, g);
            break;
        case SubPackage::ToolData:
            read(content, s.tool, g);
            break;
        case SubPackage::MasterboardData:
            read(content, s.masterboard, g);
            break;
        case SubPackage::CartesianInfo:
            read(content, s.cartesian, g);
            break;
        case SubPackage::KinematicsInfo:
            read(content, s.kinematics, g);
            break;
        case SubPackage::ConfigurationData:
            read(content, s.configuration, g);
            break;
        case SubPackage::ForceModeData:
            read(content, s.forceMode, g);
            break;
        case SubPackage::AdditionalInfo:
            read(content, s.additional, g);
            break;
        case SubPackage::CalibrationData:
            read(content, s.calibration, g);
            break;
        case SubPackage::SafetyData:
            read(content, s.safety, g);
            break;
        case SubPackage::ToolCommunicationInfo:
            read(content, s.toolCommunication, g);
            break;
        case SubPackage::ToolModeInfo:
            read(content, s.toolMode, g);
            break;
        default:
            break; // a sub-package this client does not read: skipped by its length
        }
    }
    return s;
}

} // namespace evlm::ur::primary
