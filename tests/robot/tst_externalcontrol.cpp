// External Control on the emulated controller: a client listens, the controller runs the
// External Control program (sent over the primary interface, as a driver's headless mode does),
// connects back, and follows the servoj targets and speedj speeds streamed over that reverse
// socket (eight big-endian int32s a message, as the client library's reverse interface writes
// them). servoj and speedj themselves, on the controller's own clock.

#include "robot/ur/dashboard.h"
#include "robot/ur/emulator/controller.h"
#include "robot/ur/emulator/emulator.h"
#include "robot/ur/emulator/programstore.h"
#include "robot/ur/primary.h"
#include "robot/ur/tcp.h"

#include <QTest>

#include <chrono>
#include <cmath>
#include <thread>

using namespace evlm::ur;
using namespace evlm::ur::emulator;
using namespace std::chrono_literals;

namespace {

/// One reverse-socket message: the next read's timeout (ms), six values, the control mode.
std::string message(int timeoutMs, const std::array<double, 6>& values, int mode) {
    std::string out;
    auto put = [&](std::int32_t v) {
        const auto u = static_cast<std::uint32_t>(v);
        for (int shift = 24; shift >= 0; shift -= 8)
            out.push_back(static_cast<char>((u >> shift) & 0xff));
    };
    put(timeoutMs);
    for (const double v : values)
        put(static_cast<std::int32_t>(std::lround(v * 1e6)));
    put(mode);
    return out;
}

template <typename F>
bool waitFor(F done, std::chrono::milliseconds within) {
    const auto deadline = std::chrono::steady_clock::now() + within;
    while (std::chrono::steady_clock::now() < deadline) {
        if (done())
            return true;
        std::this_thread::sleep_for(1ms);
    }
    return done();
}

/// A powered emulator running in real time, its brakes released.
struct Powered {
    Emulator e{[] {
        EmulatorOptions o;
        o.anyPorts = true;
        o.controller.timeScale = 1.0;
        return o;
    }()};
    Powered() {
        e.start();
        dashboard::Client d;
        d.connect("127.0.0.1", e.ports().dashboard);
        d.powerOn(5s);
        d.brakeRelease(5s);
        // The speed slider at 100 %, as a driver sets it over RTDE: streamed motion is scaled
        // by it as every other.
        e.controller().setInput("speed_slider_mask", std::uint32_t{1});
        e.controller().setInput("speed_slider_fraction", 1.0);
    }
};

/// Runs `program` on `c` in a thread of its own, as the emulator's primary port does.
struct Running {
    std::thread t;
    Running(Controller& c, const std::string& text) {
        t = std::thread([&c, text] {
            c.programStarted("test");
            bool failed = false;
            try {
                urscript::run(*urscript::parse(text), c);
            } catch (const ScriptError&) {
                failed = true;
            }
            c.programEnded("test", failed);
        });
    }
    ~Running() {
        if (t.joinable())
            t.join();
    }
};

} // namespace

class TestExternalControl : public QObject {
    Q_OBJECT

private slots:
    void servojReachesItsTargetWithinItsTime();
    void speedjHoldsItsSpeeds();
    void aClientStreamsServojTargetsAndTheJointsFollow();
    void aSilentClientStopsTheProgram();
    void listsAndSocketsWithoutAPeer();
};

void TestExternalControl::servojReachesItsTargetWithinItsTime() {
    // A target a control period's motion away is reached in that period, on the controller's
    // clock; one further is approached as fast as the joints may go, and reached in time.
    Powered p;
    Controller& c = p.e.controller();
    const double period = c.stepTime();
    QCOMPARE(period, 0.002);
    evlm::robot::JointVector q = c.joints();
    q[0] += 0.8 * c.config().maxJointSpeed * period;
    const double t0 = c.snapshot().timestamp;
    QCOMPARE(c.servoJoints(q, period), MotionEnd::Reached);
    QVERIFY(c.snapshot().timestamp - t0 <= period + 1e-9 + 0.002);
    QVERIFY2(std::abs(c.joints()[0] - q[0]) < 1e-9, std::to_string(c.joints()[0] - q[0]).c_str());
    q[1] += 0.1; // 16 periods at the joint speed limit
    for (int i = 0; i < 40 && std::abs(c.joints()[1] - q[1]) > 1e-9; ++i)
        c.servoJoints(q, period);
    QVERIFY(std::abs(c.joints()[1] - q[1]) < 1e-9);
    // A target outside the joint limits is refused and nothing moves.
    evlm::robot::JointVector far = q;
    far[2] = 10.0;
    QCOMPARE(c.servoJoints(far, period), MotionEnd::Unreachable);
    QVERIFY(std::abs(c.joints()[2] - q[2]) < 1e-12);
}

void TestExternalControl::speedjHoldsItsSpeeds() {
    Powered p;
    Controller& c = p.e.controller();
    const double before = c.joints()[5];
    QCOMPARE(c.speedJoints({0, 0, 0, 0, 0, 0.5}, 10.0, 0.4), MotionEnd::Reached);
    QVERIFY(std::abs(c.snapshot().qd[5] - 0.5) < 1e-6); // sped up in 0.05 s, then held
    const double moved = c.joints()[5] - before;
    QVERIFY2(moved > 0.15 && moved < 0.2, std::to_string(moved).c_str());
    c.stopMotion(10.0);
    QVERIFY(std::abs(c.snapshot().qd[5]) < 1e-6);
}

void TestExternalControl::aClientStreamsServojTargetsAndTheJointsFollow() {
    Powered p;
    Controller& c = p.e.controller();
    TcpListener server = TcpListener::listen("127.0.0.1", 0);
    // The driver's headless mode: the program over the primary interface.
    TcpSocket primarySocket = TcpSocket::connect("127.0.0.1", p.e.ports().primary, 1s);
    primarySocket.sendAll(externalControlProgram("127.0.0.1", server.port()));
    std::optional<TcpSocket> robot = server.accept(5s);
    QVERIFY2(robot, "the External Control program did not connect back");
    QVERIFY(waitFor([&] { return c.snapshot().programRunning; }, 2s));
    const evlm::robot::JointVector q0 = c.joints();
    std::array<double, 6> target{};
    std::copy(q0.begin(), q0.end(), target.begin());
    // Half a second of targets, one each control period, joint 0 turning at 0.5 rad/s.
    double worstLag = 0.0;
    for (int k = 1; k <= 250; ++k) {
        target[0] = q0[0] + 0.001 * k;
        robot->sendAll(message(100, target, 1));
        std::this_thread::sleep_for(2ms);
        worstLag = std::max(worstLag, target[0] - c.joints()[0]);
    }
    QVERIFY2(waitFor([&] { return std::abs(c.joints()[0] - target[0]) < 1e-6; }, 1s),
             std::to_string(c.joints()[0] - target[0]).c_str());
    for (std::size_t j = 1; j < 6; ++j)
        QVERIFY(std::abs(c.joints()[j] - q0[j]) < 1e-9); // the others stood still
    // The joints trail what was sent by the few periods a message takes to arrive and be
    // taken up, not by the stream's length (250 periods).
    qInfo("the joints trailed the latest target by at most %.4f rad (%.1f periods of motion)",
          worstLag, worstLag / 0.001);
    QVERIFY2(worstLag < 0.05, std::to_string(worstLag).c_str());
    // Mode stopped: the program ends.
    robot->sendAll(message(100, target, -2));
    QVERIFY(waitFor([&] { return !c.snapshot().programRunning; }, 3s));
}

void TestExternalControl::aSilentClientStopsTheProgram() {
    // The client's message says how long the next may take; when none comes in that time the
    // program stops the arm and ends, and says why.
    Powered p;
    Controller& c = p.e.controller();
    TcpListener server = TcpListener::listen("127.0.0.1", 0);
    const std::uint64_t seen = c.latestMessageSequence();
    Running run(c, externalControlProgram("127.0.0.1", server.port()));
    std::optional<TcpSocket> robot = server.accept(5s);
    QVERIFY(robot);
    std::array<double, 6> target{};
    const auto q = c.joints();
    std::copy(q.begin(), q.end(), target.begin());
    robot->sendAll(message(50, target, 1));
    QVERIFY(waitFor([&] { return !c.snapshot().programRunning; }, 3s));
    bool said = false;
    for (const ControllerMessage& m : c.messagesAfter(seen)) {
        if (const auto* t = std::get_if<primary::TextMessage>(&m.message))
            said = said || t->text.find("no command from the client in time") != std::string::npos;
    }
    QVERIFY(said);
    // Nobody listening: socket_open fails, and the program says so and halts.
    const std::uint64_t before = c.latestMessageSequence();
    TcpListener gone = TcpListener::listen("127.0.0.1", 0);
    const int port = gone.port();
    gone.shutdown();
    { Running refused(c, externalControlProgram("127.0.0.1", port)); }
    bool cannot = false;
    for (const ControllerMessage& m : c.messagesAfter(before)) {
        if (const auto* t = std::get_if<primary::TextMessage>(&m.message))
            cannot = cannot || t->text.find("cannot connect") != std::string::npos;
    }
    QVERIFY(cannot);
}

void TestExternalControl::listsAndSocketsWithoutAPeer() {
    // What the External Control program computes with: lists element by element, a list
    // divided by a number; a socket of no name sends nothing and reads a count of 0.
    Powered p;
    Controller& c = p.e.controller();
    {
        Running run(c, "def lists():\n"
                       "  v = ([1, 2, 3] * 2 + [1, 1, 1]) / 2\n"
                       "  w = -[4, 5]\n"
                       "  write_output_float_register(0, v[0] + v[1] + v[2])\n"
                       "  write_output_float_register(1, w[1])\n"
                       "  r = socket_read_binary_integer(3, \"nobody\", 0.01)\n"
                       "  write_output_integer_register(0, r[0])\n"
                       "  if socket_send_int(7, \"nobody\"):\n"
                       "    write_output_integer_register(1, 1)\n"
                       "  end\n"
                       "  write_output_float_register(2, get_steptime())\n"
                       "end\n");
    }
    const ControllerSnapshot s = c.snapshot();
    QCOMPARE(s.outputDouble[0], 7.5); // (3 + 5 + 7) / 2
    QCOMPARE(s.outputDouble[1], -5.0);
    QCOMPARE(s.outputInt[0], 0);
    QCOMPARE(s.outputInt[1], 0);
    QCOMPARE(s.outputDouble[2], 0.002);
}

QTEST_GUILESS_MAIN(TestExternalControl)
#include "tst_externalcontrol.moc"
