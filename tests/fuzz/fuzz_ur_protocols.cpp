// The UR controller's protocols on arbitrary bytes, as a client reads them from the network:
// RTDE and primary streams (framing, every reply and data package), dashboard and gripper
// reply lines, the emulator's scene-port change lines, and a scene-graph node's "x y z"
// attributes the driver moves to (a VLM writes them). Only ProtocolError (and the gripper's
// GripperFault) may leave the parsers; an attribute read gives three finite numbers or none.

#include "robot/ur/dashboard.h"
#include "robot/ur/primary.h"
#include "robot/ur/robotiq.h"
#include "robot/ur/rtde.h"
#include "robot/ur/urrobot.h"
#include "robot/ur/worldlink.h"

#include <cmath>
#include <cstdint>
#include <string>

using namespace evlm::ur;

namespace {

void rtdeStream(std::string_view bytes) {
    rtde::Framer framer;
    // Fed in two pieces, as a network might cut it.
    framer.feed(bytes.substr(0, bytes.size() / 2));
    framer.feed(bytes.substr(bytes.size() / 2));
    const rtde::Recipe recipe{1,
                              {"timestamp", "actual_q", "robot_mode", "runtime_state", "flag"},
                              {rtde::FieldType::Double, rtde::FieldType::Vector6d,
                               rtde::FieldType::Int32, rtde::FieldType::Uint32,
                               rtde::FieldType::Bool}};
    while (auto p = framer.next()) {
        try {
            switch (static_cast<rtde::Type>(p->type)) {
            case rtde::Type::RequestProtocolVersion:
                rtde::parseAcceptedReply(p->payload, "V");
                rtde::parseRequestProtocolVersion(p->payload);
                break;
            case rtde::Type::GetUrControlVersion:
                (void)rtde::parseControllerVersionReply(p->payload).text();
                break;
            case rtde::Type::SetupOutputs:
                for (const auto& t : rtde::parseSetupReply(2, p->payload).types)
                    (void)rtde::fieldTypeNamed(t);
                (void)rtde::parseSetupOutputs(2, p->payload);
                (void)rtde::parseSetupOutputs(1, p->payload);
                break;
            case rtde::Type::SetupInputs:
                (void)rtde::parseSetupReply(1, p->payload);
                (void)rtde::parseSetupInputs(p->payload);
                break;
            case rtde::Type::DataPackage:
                (void)rtde::decodeData(recipe, p->payload);
                break;
            case rtde::Type::TextMessage:
                (void)rtde::parseTextMessage(p->payload);
                break;
            default:
                rtde::parseAcceptedReply(p->payload, "S");
            }
        } catch (const ProtocolError&) {
        }
    }
}

void primaryStream(std::string_view bytes) {
    primary::Framer framer;
    framer.feed(bytes);
    while (auto p = framer.next()) {
        for (const auto generation : {primary::Generation::ESeries, primary::Generation::CB3}) {
            try {
                if (p->type == primary::RobotState)
                    (void)primary::parseRobotState(p->payload, generation);
                else
                    (void)primary::parseMessage(p->payload);
            } catch (const ProtocolError&) {
            }
        }
    }
}

/// Where the arm goes comes from the scene graph's geometry, which a VLM may write as text:
/// what reads as a handle, a door or a lying axis is finite and in range, and reads back the
/// same from the text it is written as.
void typedAttributes(const std::string& text) {
    evlm::SceneNode node;
    node.attributes["handle"] = text;
    node.attributes["door"] = text;
    node.attributes["pose"] = "lying";
    node.attributes["axis"] = text;
    evlm::takeTypedAttributes(node);
    const auto inRange = [](double v) {
        return std::isfinite(v) && std::abs(v) < 100;
    };
    if (node.handle &&
        !(inRange(node.handle->x) && inRange(node.handle->y) && inRange(node.handle->z)))
        __builtin_trap();
    if (node.door && !(node.door->min.x <= node.door->max.x && inRange(node.door->min.x) &&
                       inRange(node.door->max.z)))
        __builtin_trap();
    if (node.lyingAxis && std::abs(*node.lyingAxis) > 360)
        __builtin_trap();
    evlm::SceneNode again;
    again.attributes = evlm::attributesAsText(node);
    evlm::takeTypedAttributes(again);
    if (again.lyingAxis != node.lyingAxis || again.handle.has_value() != node.handle.has_value() ||
        again.door.has_value() != node.door.has_value())
        __builtin_trap();
}

void replyLine(const std::string& line) {
    for (auto parse : {+[](const std::string& l) { (void)dashboard::parseRobotMode(l); },
                       +[](const std::string& l) { (void)dashboard::parseSafetyMode(l); },
                       +[](const std::string& l) { (void)dashboard::parsePolyscopeVersion(l); },
                       +[](const std::string& l) { (void)dashboard::parseRemoteControl(l); },
                       +[](const std::string& l) { (void)robotiq::parseGetReply("OBJ", l); },
                       +[](const std::string& l) { robotiq::expectAck("SET GTO 1", l); },
                       +[](const std::string& l) {
                           (void)parseWorldEvent(l);
                       }}) {
        try {
            parse(line);
        } catch (const ProtocolError&) {
        } catch (const robotiq::GripperFault&) {
        }
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    typedAttributes(bytes);
    try {
        rtdeStream(bytes);
    } catch (const ProtocolError&) { // an impossible packet size ends the stream
    }
    try {
        primaryStream(bytes);
    } catch (const ProtocolError&) {
    }
    replyLine(bytes.substr(0, bytes.find('\n')));
    std::string problem;
    (void)primary::programName(bytes, &problem);
    return 0;
}
