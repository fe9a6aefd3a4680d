#include "robot/ur/worldlink.h"

#include "robot/sim/landing.h"
#include "robot/sim/world.h"
#include "robot/ur/bytes.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace evlm::ur {

using namespace std::chrono_literals;

namespace {

std::string quoted(std::string_view s) {
    return "'" + std::string(s.substr(0, 100)) + (s.size() > 100 ? "...'" : "'");
}

double number(std::istringstream& in, std::string_view line) {
    std::string word;
    in >> word;
    char* end = nullptr;
    const double v = std::strtod(word.c_str(), &end);
    if (word.empty() || end != word.c_str() + word.size() || !std::isfinite(v) ||
        std::abs(v) > 100.0)
        throw ProtocolError("the scene port sent " + quoted(line) + ": '" + word +
                            "' is not a coordinate");
    return v;
}

/// An optional "upright|lying YAW" after a put's or a floor's coordinates.
void readPose(std::istringstream& in, std::string_view line, WorldEvent& e) {
    in >> std::ws;
    if (in.eof())
        return;
    std::string pose;
    in >> pose;
    if (pose != "upright" && pose != "lying")
        throw ProtocolError("the scene port sent " + quoted(line) +
                            ": 'upright' or 'lying' "
                            "expected after the coordinates");
    e.lying = pose == "lying";
    e.yawDegrees = number(in, line);
    if (std::abs(e.yawDegrees) > 360.0)
        throw ProtocolError("the scene port sent " + quoted(line) +
                            ": a turn from -360 to 360 degrees expected");
}

} // namespace

WorldEvent parseWorldEvent(std::string_view line) {
    std::istringstream in{std::string(line)};
    std::string verb;
    in >> verb;
    WorldEvent e;
    auto word = [&](const char* what) {
        std::string w;
        if (!(in >> w) || w.size() > 64)
            throw ProtocolError("the scene port sent " + quoted(line) + " without " + what);
        return w;
    };
    if (verb == "pick") {
        e.kind = WorldEvent::Kind::Pick;
        e.id = word("an object id");
    } else if (verb == "put") {
        e.kind = WorldEvent::Kind::Put;
        e.id = word("an object id");
        const std::string rel = word("on or in");
        if (rel != "on" && rel != "in")
            throw ProtocolError("the scene port sent " + quoted(line) + ": 'on' or 'in' expected");
        e.in = rel == "in";
        e.parent = word("a parent id");
        e.dx = number(in, line);
        e.dy = number(in, line);
        readPose(in, line, e);
    } else if (verb == "floor") {
        e.kind = WorldEvent::Kind::Floor;
        e.id = word("an object id");
        e.dx = number(in, line);
        e.dy = number(in, line);
        readPose(in, line, e);
    } else if (verb == "open") {
        e.kind = WorldEvent::Kind::Open;
        e.id = word("an object id");
        const std::string v = word("0 or 1");
        if (v != "0" && v != "1")
            throw ProtocolError("the scene port sent " + quoted(line) + ": 0 or 1 expected");
        e.open = v == "1";
        in >> std::ws;
        if (!in.eof()) {
            const double f = number(in, line);
            if (!(f >= 0.0 && f <= 1.0))
                throw ProtocolError("the scene port sent " + quoted(line) +
                                    ": how far it is open must be from 0 to 1");
            e.fraction = f;
        }
    } else if (verb == "arm") {
        e.kind = WorldEvent::Kind::Arm;
        for (double& q : e.arm.joints)
            q = number(in, line);
        e.arm.gripper = number(in, line);
        if (!(e.arm.gripper >= 0.0 && e.arm.gripper <= 1.0))
            throw ProtocolError("the scene port sent " + quoted(line) +
                                ": the gripper's closing must be from 0 to 1");
        const std::string v = word("0 or 1");
        if (v != "0" && v != "1")
            throw ProtocolError("the scene port sent " + quoted(line) + ": 0 or 1 expected");
        e.arm.holding = v == "1";
    } else if (verb == "tcp") {
        e.kind = WorldEvent::Kind::Tcp;
        e.tcp.x() = number(in, line);
        e.tcp.y() = number(in, line);
        e.tcp.z() = number(in, line);
    } else {
        throw ProtocolError("the scene port sent " + quoted(line) + ", which is no change");
    }
    std::string extra;
    if (in >> extra)
        throw ProtocolError("the scene port sent " + quoted(line) + " with more than it needs");
    return e;
}

std::string armLine(const ArmState& arm) {
    char buf[200];
    const auto& q = arm.joints;
    std::snprintf(buf, sizeof buf, "arm %.6f %.6f %.6f %.6f %.6f %.6f %.4f %d", q[0], q[1], q[2],
                  q[3], q[4], q[5], std::clamp(arm.gripper, 0.0, 1.0), arm.holding ? 1 : 0);
    return buf;
}

namespace {

void setPose(const WorldEvent& e, sim::World& world) {
    if (!e.lying)
        return;
    sim::Object& o = *world.find(e.id);
    if (o.isOpenable() || (*e.lying && o.placement.kind == sim::Placement::Kind::Fixed &&
                           !sim::onFloor(world, e.id) && world.held() != e.id))
        throw ProtocolError("the emulator laid '" + e.id +
                            "' down, which is furniture here: both sides must load the same "
                            "scene file");
    o.pose = *e.lying ? sim::Pose::Lying : sim::Pose::Upright;
    o.yaw = e.yawDegrees * M_PI / 180.0;
}

} // namespace

void apply(const WorldEvent& e, sim::World& world) {
    auto need = [&](const std::string& id) {
        if (!world.find(id))
            throw ProtocolError("the emulator moved '" + id +
                                "', which this scene does not have: both sides must load the "
                                "same scene file");
    };
    switch (e.kind) {
    case WorldEvent::Kind::Pick:
        need(e.id);
        if (world.held() != e.id)
            world.pickUp(e.id);
        return;
    case WorldEvent::Kind::Put:
        need(e.id);
        need(e.parent);
        if (world.held() != e.id)
            world.pickUp(e.id);
        setPose(e, world);
        world.putDown(e.id, e.in ? sim::Placement::Kind::In : sim::Placement::Kind::On, e.parent,
                      {e.dx, e.dy});
        return;
    case WorldEvent::Kind::Floor:
        need(e.id);
        if (const sim::Object& o = world.get(e.id);
            o.isOpenable() ||
            (o.placement.kind == sim::Placement::Kind::Fixed && !sim::onFloor(world, e.id)))
            throw ProtocolError("the emulator dropped '" + e.id +
                                "' to the floor, which is furniture here: both sides must load "
                                "the same scene file");
        if (world.held() != e.id)
            world.pickUp(e.id);
        setPose(e, world);
        world.putDown(e.id, sim::Placement::Kind::Fixed, "", {0, 0});
        world.find(e.id)->placement.position = Eigen::Vector3d(e.dx, e.dy, sim::kFloorZ);
        return;
    case WorldEvent::Kind::Open:
        need(e.id);
        if (!world.get(e.id).isOpenable())
            throw ProtocolError("the emulator opened '" + e.id + "', which does not open here");
        world.setOpen(e.id, e.open);
        if (e.fraction)
            world.find(e.id)->openFraction = *e.fraction;
        return;
    case WorldEvent::Kind::Tcp:
        world.setGripperPoint(e.tcp);
        return;
    case WorldEvent::Kind::Arm:
        return; // the arm is no object of the scene's
    }
}

void WorldLink::connect(const std::string& host, int port, const std::string& sceneName,
                        bool reset) {
    TcpSocket s = TcpSocket::connect(host, port, 3s);
    const auto greeting = s.receiveLine(2s, 256);
    if (!greeting || !greeting->starts_with("scene "))
        throw ProtocolError(s.peer() + " is not an emulator's scene port (no 'scene NAME' "
                                       "greeting); start it with ur-emulator --scene");
    const std::string theirs = greeting->substr(6);
    if (theirs != sceneName)
        throw ProtocolError("the emulator at " + host + " runs scene '" + theirs + "', this rig '" +
                            sceneName + "': give both the same --scene");
    if (reset) {
        s.sendAll("reset\n");
        const auto answer = s.receiveLine(2s, 256);
        if (!answer || *answer != "reset")
            throw ProtocolError("the emulator did not reset its scene");
    }
    m_socket = std::move(s);
}

void WorldLink::sync(sim::World& world, const std::function<void()>& onReset) {
    if (!m_socket.isOpen())
        throw NetworkError("the emulator's scene port is not connected");
    m_socket.sendAll("sync\n");
    while (true) {
        const auto line = m_socket.receiveLine(2s, 256);
        if (!line)
            throw NetworkError("the emulator's scene port did not answer 'sync' within 2 s");
        if (*line == "synced")
            return;
        if (*line == "reset") {
            if (!onReset)
                throw ProtocolError("the emulator's scene was started over by another client");
            onReset();
            continue;
        }
        try {
            const WorldEvent e = parseWorldEvent(*line);
            if (e.kind == WorldEvent::Kind::Arm)
                m_arm = e.arm;
            apply(e, world);
        } catch (const std::out_of_range& e) {
            throw ProtocolError(std::string("the emulator's change does not fit this scene: ") +
                                e.what());
        }
    }
}

} // namespace evlm::ur
