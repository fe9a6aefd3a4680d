// The UR controller's protocols as bytes: RTDE packets, recipes and data packages, the primary
// stream's messages and robot state, the dashboard's and the gripper's replies, and the
// URScript the emulator accepts. Each malformed input is refused with a message naming it.

#include "robot/ur/controllerstate.h"
#include "robot/ur/dashboard.h"
#include "robot/ur/emulator/urscript.h"
#include "robot/ur/primary.h"
#include "robot/ur/robotiq.h"
#include "robot/ur/rtde.h"
#include "robot/ur/worldlink.h"

#include <QTest>

#include <map>

using namespace evlm::ur;

class TestUrProtocols : public QObject {
    Q_OBJECT

private slots:
    void rtdePacketsAreSizePrefixedBigEndian();
    void framerTakesPacketsHoweverTheyArrive();
    void framerRefusesImpossibleSizes();
    void dataPackagesRoundTripEveryType();
    void dataPackagesOfTheWrongSizeAreRefused();
    void controllerTypesFieldsAsTheOfficialClientDoes();
    void handshakeMessagesRoundTrip();
    void primaryMessagesRoundTrip();
    void primaryRobotStateSkipsUnknownSubPackages();
    void primaryRobotStateRefusesAnOverlongSubPackage();
    void primaryRobotStateHasTheDocumentedLayouts_data();
    void primaryRobotStateHasTheDocumentedLayouts();
    void dashboardRepliesAreParsed();
    void dashboardRepliesThatAreNotTheAnswerAreRefused();
    void gripperRepliesAreParsed();
    void modesAndBitsAreNamed();
    void scenePortLinesAreParsed();
    void scriptsThatDoNotParseNameLineAndColumn_data();
    void scriptsThatDoNotParseNameLineAndColumn();
};

void TestUrProtocols::rtdePacketsAreSizePrefixedBigEndian() {
    const std::string p =
        rtde::encode(rtde::Type::RequestProtocolVersion, rtde::requestProtocolVersion(2));
    QCOMPARE(p, std::string("\x00\x05V\x00\x02", 5));
    QVERIFY_THROWS_EXCEPTION(ProtocolError,
                             rtde::encode(rtde::Type::TextMessage, std::string(4093, 'x')));
    QCOMPARE(rtde::encode(rtde::Type::TextMessage, std::string(4092, 'x')).size(), 4095u);
}

void TestUrProtocols::framerTakesPacketsHoweverTheyArrive() {
    const std::string a = rtde::encode(rtde::Type::Start, {});
    const std::string b = rtde::encode(rtde::Type::DataPackage, std::string("\x01\x02\x03", 3));
    const std::string stream = a + b + a;
    // One byte at a time, and all at once: the same three packets.
    for (const std::size_t piece : {std::size_t{1}, std::size_t{2}, stream.size()}) {
        rtde::Framer f;
        std::vector<rtde::Packet> got;
        for (std::size_t i = 0; i < stream.size(); i += piece) {
            f.feed(std::string_view(stream).substr(i, piece));
            while (auto p = f.next())
                got.push_back(*p);
        }
        QCOMPARE(got.size(), 3u);
        QCOMPARE(got[0].type, std::uint8_t{'S'});
        QCOMPARE(got[1].payload, std::string("\x01\x02\x03", 3));
        QCOMPARE(f.buffered(), 0u);
    }
    primary::Framer pf;
    const std::string m = primary::encode(primary::RobotMessage, "abc");
    pf.feed(m.substr(0, 4));
    QVERIFY(!pf.next());
    pf.feed(m.substr(4) + m);
    QCOMPARE(pf.next()->payload, std::string("abc"));
    QCOMPARE(pf.next()->payload, std::string("abc"));
    QVERIFY(!pf.next());
}

void TestUrProtocols::framerRefusesImpossibleSizes() {
    rtde::Framer f;
    f.feed(std::string("\x00\x02U", 3));
    QVERIFY_THROWS_EXCEPTION(ProtocolError, f.next());
    rtde::Framer g;
    g.feed(std::string("\x10\x00U", 3)); // 4096
    QVERIFY_THROWS_EXCEPTION(ProtocolError, g.next());
    primary::Framer h;
    h.feed(std::string("\x7f\xff\xff\xff\x14", 5));
    QVERIFY_THROWS_EXCEPTION(ProtocolError, h.next());
}

void TestUrProtocols::dataPackagesRoundTripEveryType() {
    using F = rtde::FieldType;
    rtde::Recipe r{3,
                   {"a", "b", "c", "d", "e", "f", "g", "h", "i", "j"},
                   {F::Bool, F::Uint8, F::Int32, F::Uint32, F::Uint64, F::Double, F::Vector3d,
                    F::Vector6d, F::Vector6Int32, F::Vector6Uint32}};
    const std::vector<rtde::Value> values = {true,
                                             std::uint8_t{200},
                                             std::int32_t{-7},
                                             std::uint32_t{0xdeadbeef},
                                             std::uint64_t{1} << 40,
                                             -0.125,
                                             std::array<double, 3>{1, 2, 3},
                                             std::array<double, 6>{1, -2, 3, -4, 5, -6},
                                             std::array<std::int32_t, 6>{-1, 2, -3, 4, -5, 6},
                                             std::array<std::uint32_t, 6>{1, 2, 3, 4, 5, 6}};
    const std::string payload = rtde::encodeData(r, values);
    QCOMPARE(payload.size(), 1u + 1 + 1 + 4 + 4 + 8 + 8 + 24 + 48 + 24 + 24);
    QCOMPARE(payload[0], '\x03');
    QVERIFY(rtde::decodeData(r, payload) == values);
    // A value of another type than the recipe's is refused before anything is sent.
    std::vector<rtde::Value> wrong = values;
    wrong[2] = 1.0;
    QVERIFY_THROWS_EXCEPTION(ProtocolError, rtde::encodeData(r, wrong));
}

void TestUrProtocols::dataPackagesOfTheWrongSizeAreRefused() {
    rtde::Recipe r{1, {"timestamp"}, {rtde::FieldType::Double}};
    const std::string ok = rtde::encodeData(r, {1.5});
    QVERIFY_THROWS_EXCEPTION(ProtocolError, rtde::decodeData(r, ok.substr(0, 5)));
    QVERIFY_THROWS_EXCEPTION(ProtocolError, rtde::decodeData(r, ok + "x"));
    std::string otherRecipe = ok;
    otherRecipe[0] = 2;
    try {
        rtde::decodeData(r, otherRecipe);
        QFAIL("a package of another recipe was read");
    } catch (const ProtocolError& e) {
        QVERIFY2(std::string(e.what()).find("recipe 2") != std::string::npos, e.what());
    }
}

void TestUrProtocols::controllerTypesFieldsAsTheOfficialClientDoes() {
    using F = rtde::FieldType;
    QCOMPARE(rtde::outputType("timestamp"), F::Double);
    QCOMPARE(rtde::outputType("actual_q"), F::Vector6d);
    QCOMPARE(rtde::outputType("actual_TCP_force"), F::Vector6d);
    QCOMPARE(rtde::outputType("actual_digital_input_bits"), F::Uint64);
    QCOMPARE(rtde::outputType("runtime_state"), F::Uint32);
    QCOMPARE(rtde::outputType("robot_status_bits"), F::Uint32);
    QCOMPARE(rtde::outputType("robot_mode"), F::Int32);
    QCOMPARE(rtde::outputType("safety_mode"), F::Int32);
    QCOMPARE(rtde::outputType("output_int_register_24"), F::Int32);
    QCOMPARE(rtde::outputType("output_double_register_47"), F::Double);
    QVERIFY(!rtde::outputType("output_int_register_48"));
    QVERIFY(!rtde::outputType("output_int_register_024"));
    QVERIFY(!rtde::outputType("actual_banana"));
    QCOMPARE(rtde::inputType("speed_slider_mask"), F::Uint32);
    QCOMPARE(rtde::inputType("speed_slider_fraction"), F::Double);
    QCOMPARE(rtde::inputType("input_int_register_24"), F::Int32);
    QVERIFY(!rtde::inputType("actual_q"));
}

void TestUrProtocols::handshakeMessagesRoundTrip() {
    QCOMPARE(rtde::parseRequestProtocolVersion(rtde::requestProtocolVersion(2)), 2);
    const rtde::ControllerVersion v{5, 11, 1, 108318};
    const auto back = rtde::parseControllerVersionReply(rtde::controllerVersionReply(v));
    QCOMPARE(back.text(), std::string("5.11.1.108318"));
    const auto setup = rtde::parseSetupOutputs(2, rtde::setupOutputs(2, 500, {"a", "b"}));
    QCOMPARE(setup.frequency, 500.0);
    QCOMPARE(setup.names, (std::vector<std::string>{"a", "b"}));
    QVERIFY_THROWS_EXCEPTION(ProtocolError,
                             rtde::parseSetupOutputs(2, rtde::setupOutputs(2, -1, {"a"})));
    const auto reply = rtde::parseSetupReply(2, rtde::setupReply(2, {4, {"DOUBLE", "NOT_FOUND"}}));
    QCOMPARE(reply.recipeId, std::uint8_t{4});
    QCOMPARE(reply.types, (std::vector<std::string>{"DOUBLE", "NOT_FOUND"}));
    const auto text = rtde::parseTextMessage(rtde::textMessage({"hello", "robot", 1}));
    QCOMPARE(text.message, std::string("hello"));
    QCOMPARE(text.level, std::uint8_t{1});
    QVERIFY_THROWS_EXCEPTION(ProtocolError, rtde::parseTextMessage(std::string("\x09hi", 3)));
}

void TestUrProtocols::primaryMessagesRoundTrip() {
    {
        // The safety mode message: code, argument, uint8 mode, uint32 report data type and
        // data; the error code message: code, argument, int32 report level, uint8 data type,
        // uint32 data, then its text.
        const std::string safety =
            primary::encodeMessage({1, -2}, primary::SafetyModeMessage{153, 1, 3, 0, 0});
        QCOMPARE(safety.size(), std::size_t(9 + 1 + 4 + 4 + 1 + 4 + 4));
        const auto s = std::get<primary::SafetyModeMessage>(primary::parseMessage(safety));
        QCOMPARE(s.code, 153);
        QCOMPARE(int(s.mode), 3);
        const std::string error = primary::encodeMessage(
            {1, -2}, primary::ErrorCodeMessage{153, 1, 3, 0, 0, "Protective stop: a test"});
        QCOMPARE(error.size(), std::size_t(9 + 1 + 4 + 4 + 4 + 1 + 4 + 23));
        const auto c = std::get<primary::ErrorCodeMessage>(primary::parseMessage(error));
        QCOMPARE(c.reportLevel, 3);
        QCOMPARE(c.text, std::string("Protective stop: a test"));
        QVERIFY_THROWS_EXCEPTION(ProtocolError, primary::parseMessage(safety.substr(0, 16)));
    }
    primary::VersionMessage v;
    v.major = 5;
    v.minor = 11;
    v.bugfix = 1;
    v.build = 108318;
    v.buildDate = "today";
    const auto back = std::get<primary::VersionMessage>(
        primary::parseMessage(primary::encodeMessage({7, -2}, v)));
    QCOMPARE(back.projectName, std::string("URControl"));
    QCOMPARE(back.major, std::uint8_t{5});
    QCOMPARE(back.build, 108318);
    QCOMPARE(back.buildDate, std::string("today"));
    const auto key = std::get<primary::KeyMessage>(primary::parseMessage(
        primary::encodeMessage({1, -2}, primary::KeyMessage{0, 0, "PROGRAM_XXX_STARTED", "evlm"})));
    QCOMPARE(key.title, std::string("PROGRAM_XXX_STARTED"));
    QCOMPARE(key.text, std::string("evlm"));
    const auto ex = std::get<primary::RuntimeExceptionMessage>(primary::parseMessage(
        primary::encodeMessage({1, -2}, primary::RuntimeExceptionMessage{3, 9, "boom"})));
    QCOMPARE(ex.line, 3);
    QCOMPARE(ex.column, 9);
    QVERIFY_THROWS_EXCEPTION(ProtocolError, primary::parseMessage(std::string(5, '\0')));
}

void TestUrProtocols::primaryRobotStateSkipsUnknownSubPackages() {
    primary::RobotStateData s;
    primary::RobotModeData m;
    m.robotMode = 7;
    m.programRunning = true;
    m.speedScaling = 0.5;
    s.mode = m;
    s.kinematics = primary::KinematicsInfoData{};
    s.kinematics->dhD[0] = 0.089159;
    std::string payload = primary::encodeRobotState(s);
    // A sub-package of a type that is not documented (14: a controller sends it after a
    // configuration change), in between.
    ByteWriter w;
    w.u32(9);
    w.u8(14);
    w.u32(0x01020304);
    payload.insert(47, w.take());
    const primary::RobotStateData back = primary::parseRobotState(payload);
    QVERIFY(back.mode && back.kinematics);
    QCOMPARE(back.mode->robotMode, std::int8_t{7});
    QVERIFY(back.mode->programRunning);
    QCOMPARE(back.mode->speedScaling, 0.5);
    QCOMPARE(back.kinematics->dhD[0], 0.089159);
}

void TestUrProtocols::primaryRobotStateRefusesAnOverlongSubPackage() {
    ByteWriter w;
    w.u32(400);
    w.u8(0);
    w.bytes("short");
    QVERIFY_THROWS_EXCEPTION(ProtocolError, primary::parseRobotState(w.take()));
    ByteWriter tooShort;
    tooShort.u32(10);
    tooShort.u8(0);
    tooShort.bytes("12345"); // robot mode data needs 41 bytes of content
    QVERIFY_THROWS_EXCEPTION(ProtocolError, primary::parseRobotState(tooShort.take()));
}

namespace {

/// Every sub-package set, with values to find again by their documented offsets.
primary::RobotStateData fullState() {
    primary::RobotStateData s;
    s.mode = primary::RobotModeData{};
    s.joints = primary::JointData{};
    s.joints->joints[0].q = 1.25;
    s.joints->joints[1].mode = primary::JointRunning;
    s.tool = primary::ToolData{};
    s.masterboard = primary::MasterboardData{};
    s.cartesian = primary::CartesianInfo{};
    s.kinematics = primary::KinematicsInfoData{};
    s.kinematics->dhD[0] = 0.089159;
    s.configuration = primary::ConfigurationData{};
    s.configuration->dhD[0] = 0.089159;
    s.configuration->robotType = 1;
    s.configuration->jointMaxLimit[0] = 6.2832;
    s.forceMode = primary::ForceModeData{};
    s.additional = primary::AdditionalInfo{};
    s.calibration = primary::CalibrationData{};
    s.safety = primary::SafetyData{};
    s.toolCommunication = primary::ToolCommunicationInfo{};
    s.toolMode = primary::ToolModeInfo{};
    return s;
}

double doubleAt(std::string_view bytes, std::size_t at) {
    ByteReader r(bytes.substr(at, 8), "test");
    return r.f64("double");
}

} // namespace

void TestUrProtocols::primaryRobotStateHasTheDocumentedLayouts_data() {
    QTest::addColumn<bool>("eSeries");
    QTest::addColumn<bool>("euromap");
    QTest::addColumn<QString>("expected"); // type:length, in the order sent
    QTest::newRow("e-Series") << true << false
                              << "0:47 1:251 4:101 5:225 9:53 3:75 2:37 6:445 7:61 8:9 10:43 "
                                 "11:26 12:8";
    QTest::newRow("CB3") << false << false
                         << "0:47 1:251 4:101 5:225 9:53 3:75 2:37 6:445 7:61 8:8";
    QTest::newRow("e-Series, Euromap67") << true << true
                                         << "0:47 1:251 4:101 5:225 9:53 3:91 2:37 6:445 7:61 8:9 "
                                            "10:43 11:26 12:8";
}

void TestUrProtocols::primaryRobotStateHasTheDocumentedLayouts() {
    // The Client Interface documentation's lengths (the 5-byte sub-header included) and
    // field offsets, read here by a walker of its own rather than by parseRobotState.
    QFETCH(bool, eSeries);
    QFETCH(bool, euromap);
    QFETCH(QString, expected);
    const auto generation = eSeries ? primary::Generation::ESeries : primary::Generation::CB3;
    primary::RobotStateData s = fullState();
    s.masterboard->euromap67Installed = euromap;
    const std::string payload = primary::encodeRobotState(s, generation);
    QStringList seen;
    std::map<int, std::string_view> content;
    for (std::size_t at = 0; at < payload.size();) {
        ByteReader r(std::string_view(payload).substr(at), "test");
        const std::uint32_t length = r.u32("length");
        const int type = r.u8("type");
        QVERIFY(length >= 5 && at + length <= payload.size());
        seen << QStringLiteral("%1:%2").arg(type).arg(length);
        content[type] = std::string_view(payload).substr(at + 5, length - 5);
        at += length;
    }
    QCOMPARE(seen.join(' '), expected);
    QCOMPARE(doubleAt(content[1], 0), 1.25); // joint 0's q_actual first
    QCOMPARE(static_cast<int>(static_cast<unsigned char>(content[1][41 + 40])),
             int(primary::JointRunning));              // joint 1's mode, its block's last byte
    QCOMPARE(doubleAt(content[5], 24 + 96), 0.089159); // after checksums, theta and a: d
    QCOMPARE(doubleAt(content[6], 8), 6.2832);         // joint 0's max limit after its min
    QCOMPARE(doubleAt(content[6], 192 + 40 + 48), 0.089159); // limits, defaults, a: then d
    ByteReader type(content[6].substr(432, 4), "test");
    QCOMPARE(type.i32("robot type"), 1);
    // Read back whole.
    const primary::RobotStateData back = primary::parseRobotState(payload, generation);
    QVERIFY(back.mode && back.joints && back.tool && back.masterboard && back.cartesian &&
            back.kinematics && back.configuration && back.forceMode && back.additional &&
            back.calibration);
    QCOMPARE(back.safety.has_value(), eSeries);
    QCOMPARE(back.toolMode.has_value(), eSeries);
    QCOMPARE(back.joints->joints[0].q, 1.25);
    QCOMPARE(back.configuration->dhD[0], 0.089159);
    QCOMPARE(back.masterboard->euromap67Installed, euromap);
    QCOMPARE(back.toolCommunication.has_value(), eSeries);
}

void TestUrProtocols::dashboardRepliesAreParsed() {
    QCOMPARE(dashboard::parseRobotMode("Robotmode: RUNNING"), RobotMode::Running);
    QCOMPARE(dashboard::parseRobotMode("Robotmode: POWER_OFF\r"), RobotMode::PowerOff);
    QCOMPARE(dashboard::parseSafetyMode("Safetymode: PROTECTIVE_STOP"), SafetyMode::ProtectiveStop);
    const auto e = dashboard::parsePolyscopeVersion("URSoftware 5.11.1.108318 (Nov 14 2021)");
    QCOMPARE(e.major, 5);
    QCOMPARE(e.minor, 11);
    QCOMPARE(e.build, 108318);
    QVERIFY(e.isESeries());
    QVERIFY(!dashboard::parsePolyscopeVersion("URSoftware 3.15.7.106331 (Jul 2022)").isESeries());
    QVERIFY(dashboard::parseRemoteControl("true"));
    QVERIFY(!dashboard::parseRemoteControl("Robot is in remote control: false"));
}

void TestUrProtocols::dashboardRepliesThatAreNotTheAnswerAreRefused() {
    for (const char* reply : {"Could not understand: 'robotmode'", "Robotmode: DANCING", ""}) {
        try {
            dashboard::parseRobotMode(reply);
            QFAIL(reply);
        } catch (const ProtocolError& e) {
            QVERIFY2(std::string(e.what()).find("dashboard") != std::string::npos, e.what());
        }
    }
    QVERIFY_THROWS_EXCEPTION(ProtocolError, dashboard::parsePolyscopeVersion("URSoftware x.y"));
    QVERIFY_THROWS_EXCEPTION(ProtocolError, dashboard::parseRemoteControl("maybe"));
}

void TestUrProtocols::gripperRepliesAreParsed() {
    QCOMPARE(robotiq::parseGetReply("OBJ", "OBJ 2"), 2);
    QCOMPARE(robotiq::parseGetReply("POS", "POS 255"), 255);
    QVERIFY_THROWS_EXCEPTION(robotiq::GripperFault, robotiq::parseGetReply("OBJ", "?"));
    QVERIFY_THROWS_EXCEPTION(ProtocolError, robotiq::parseGetReply("OBJ", "POS 3"));
    QVERIFY_THROWS_EXCEPTION(ProtocolError, robotiq::parseGetReply("OBJ", "OBJ 300"));
    QVERIFY_THROWS_EXCEPTION(ProtocolError, robotiq::parseGetReply("OBJ", "OBJ 2x"));
    robotiq::expectAck("SET GTO 1", "ack");
    QVERIFY_THROWS_EXCEPTION(robotiq::GripperFault, robotiq::expectAck("SET GTO 1", "?"));
    QCOMPARE(robotiq::setCommand({{"POS", 255}, {"GTO", 1}}), std::string("SET POS 255 GTO 1"));
    QVERIFY(robotiq::faultText(0).empty());
    QVERIFY(robotiq::faultText(0x0E).find("overcurrent") != std::string::npos);
}

void TestUrProtocols::scenePortLinesAreParsed() {
    const WorldEvent put = parseWorldEvent("put banana in drawer_red 0.0100 -0.0200");
    QCOMPARE(put.kind, WorldEvent::Kind::Put);
    QCOMPARE(put.id, std::string("banana"));
    QVERIFY(put.in);
    QCOMPARE(put.parent, std::string("drawer_red"));
    QCOMPARE(put.dy, -0.02);
    QVERIFY(parseWorldEvent("open drawer_blue 1").open);
    QVERIFY(!parseWorldEvent("open drawer_blue 1").fraction);
    // A door left ajar says how far: the copy of the scene draws it there.
    const WorldEvent ajar = parseWorldEvent("open fridge 1 0.797");
    QVERIFY(ajar.open);
    QCOMPARE(ajar.fraction.value_or(-1), 0.797);
    QCOMPARE(parseWorldEvent("tcp 0.1 0.2 0.3").tcp.z(), 0.3);
    // How it rests: a bottle knocked over lies along +y; a line without it leaves the pose.
    const WorldEvent over = parseWorldEvent("put bottle on table 0.1000 -0.2000 lying 90.00");
    QVERIFY(over.lying.value_or(false));
    QCOMPARE(over.yawDegrees, 90.0);
    QVERIFY(!put.lying);
    QVERIFY(!parseWorldEvent("floor bottle 0.5 0.9 upright 0").lying.value_or(true));
    for (const char* bad :
         {"fly banana", "put banana under plate 0 0", "open drawer 2", "tcp 1 2", "tcp nan 0 0",
          "pick", "pick a b", "open fridge 1 1.5", "open fridge 1 -0.1", "open fridge 1 wide",
          "put bottle on table 0 0 sideways 90", "put bottle on table 0 0 lying",
          "put bottle on table 0 0 lying 400", "put bottle on table 0 0 lying 90 more"}) {
        try {
            parseWorldEvent(bad);
            QFAIL(bad);
        } catch (const ProtocolError& e) {
            QVERIFY2(std::string(e.what()).find("scene port") != std::string::npos, e.what());
        }
    }
}

void TestUrProtocols::modesAndBitsAreNamed() {
    QCOMPARE(nameOf(RobotMode::Idle), std::string("IDLE"));
    QCOMPARE(nameOf(static_cast<RobotMode>(42)), std::string("UNKNOWN(42)"));
    QCOMPARE(nameOf(SafetyMode::RobotEmergencyStop), std::string("ROBOT_EMERGENCY_STOP"));
    QCOMPARE(robotStatusNames(robot_status::PowerOn | robot_status::ProgramRunning),
             (std::vector<std::string>{"power on", "program running"}));
    QCOMPARE(safetyStatusNames(safetyStatusBitsFor(SafetyMode::ProtectiveStop)),
             (std::vector<std::string>{"protective stopped", "stopped due to safety"}));
    QVERIFY(safeToMove(RobotMode::Running, SafetyMode::Reduced));
    QVERIFY(!safeToMove(RobotMode::Running, SafetyMode::ProtectiveStop));
    QVERIFY(!safeToMove(RobotMode::Idle, SafetyMode::Normal));
}

void TestUrProtocols::scriptsThatDoNotParseNameLineAndColumn_data() {
    QTest::addColumn<QString>("script");
    QTest::addColumn<int>("line");
    QTest::addColumn<QString>("message");
    QTest::newRow("no def") << "movej([0,0,0,0,0,0])\n" << 1 << "def name";
    QTest::newRow("no end") << "def a():\n  sleep(1)\n" << 3 << "'end' expected";
    QTest::newRow("bad pose") << "def a():\n  x = p[1, 2]\nend\n" << 2 << "six numbers";
    QTest::newRow("stray char") << "def a():\n  x = 1 $ 2\nend\n" << 2 << "unexpected character";
    QTest::newRow("open string") << "def a():\n  textmsg(\"hi)\nend\n" << 2 << "string";
    QTest::newRow("after end") << "def a():\nend\nsleep(1)\n" << 3 << "after the program";
    QTest::newRow("twice") << "def a():\n def f():\n end\n def f():\n end\nend\n"
                           << 4 << "defined twice";
    std::string deep = "def a():\n  x = ";
    for (int i = 0; i < 200; ++i)
        deep += "(";
    deep += "1";
    for (int i = 0; i < 200; ++i)
        deep += ")";
    deep += "\nend\n";
    QTest::newRow("deep") << QString::fromStdString(deep) << 2 << "64 deep";
}

void TestUrProtocols::scriptsThatDoNotParseNameLineAndColumn() {
    QFETCH(QString, script);
    QFETCH(int, line);
    QFETCH(QString, message);
    try {
        evlm::ur::emulator::urscript::parse(script.toStdString());
        QFAIL("the script parsed");
    } catch (const evlm::ur::emulator::ScriptError& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains(message), e.what());
        QCOMPARE(e.line, line);
    }
}

QTEST_GUILESS_MAIN(TestUrProtocols)
#include "tst_urprotocols.moc"
