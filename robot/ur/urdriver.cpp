#include "robot/ur/urdriver.h"

#include "robot/ur/primary.h"

#include <QLoggingCategory>

#include <algorithm>
#include <cmath>
#include <cstdio>

// The driver's log (engine/logging.h): each connect step, every program sent and how it
// ended, the controller's messages, each fault and safety action. urrobot.cpp logs the
// primitives to it too.
Q_LOGGING_CATEGORY(lcUr, "evlm.robot.ur", QtInfoMsg)

namespace evlm::ur {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::size_t kMessagesKept = 200;

double nowSeconds() {
    return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

std::string safetyText(const RtdeState& s) {
    std::string bits;
    for (const std::string& b : safetyStatusNames(s.safetyStatusBits))
        bits += (bits.empty() ? "" : ", ") + b;
    return "robot mode " + nameOf(s.robotMode) + ", safety mode " + nameOf(s.safetyMode) +
           (bits.empty() ? "" : " (" + bits + ")");
}

std::string seconds3(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", s);
    return buf;
}

} // namespace

PrimitiveResult primitiveResult(PrimitiveOutcome outcome, std::string message, double seconds) {
    PrimitiveResult r;
    r.outcome = outcome;
    r.message = std::move(message);
    r.seconds = seconds;
    return r;
}

bool ConnectReport::ok() const {
    if (steps.empty())
        return false;
    for (const ConnectStep& s : steps)
        if (!s.ok)
            return false;
    return true;
}

std::string ConnectReport::text() const {
    std::string t;
    for (const ConnectStep& s : steps)
        t += (s.ok ? "ok      " : "FAILED  ") + s.what + ": " + s.detail + "\n";
    return t;
}

UrDriver::UrDriver(UrRobotOptions options)
    : m_options(std::move(options)) {}

UrDriver::~UrDriver() {
    disconnect();
}

ConnectReport UrDriver::connect() {
    disconnect();
    ConnectReport report;
    const std::string& host = m_options.host;
    auto step = [&](const std::string& what, auto&& body) {
        ConnectStep s{what, false, {}};
        try {
            s.detail = body();
            s.ok = true;
        } catch (const std::exception& e) {
            s.detail = e.what();
        }
        report.steps.push_back(s);
        if (s.ok)
            qCInfo(lcUr, "connect: %s: %s", what.c_str(), s.detail.c_str());
        else
            qCWarning(lcUr, "connect: %s failed: %s", what.c_str(), s.detail.c_str());
        return s.ok;
    };
    const bool ok =
        step(
            "dashboard",
            [&] {
                m_dashboard.connect(host, m_options.ports.dashboard);
                report.polyscope = m_dashboard.polyscopeVersion();
                std::string d = report.polyscope.text + ", " +
                                (report.polyscope.isESeries() ? "e-Series" : "CB3");
                if (report.polyscope.isESeries() &&
                    (report.polyscope.major > 5 || report.polyscope.minor >= 6)) {
                    if (!dashboard::parseRemoteControl(m_dashboard.command("is in remote control")))
                        throw ProtocolError(
                            "the robot is in local control: switch it to Remote Control on the "
                            "pendant (Settings > System > Remote Control), then connect again");
                    d += ", remote control";
                }
                return d + ", " + nameOf(m_dashboard.robotMode()) + ", " +
                       nameOf(m_dashboard.safetyMode());
            }) &&
        step(
            "RTDE",
            [&] {
                report.rtde = m_rtde.connect(host, m_options.ports.rtde, m_options.rtde);
                m_rtde.setSpeedSlider(m_options.speedSlider);
                // Job ids continue after whatever the registers hold from an earlier client,
                // so a stale "done" can never be taken for this program's.
                if (const auto first = m_rtde.waitNewer(0, 1s))
                    m_nextJob = std::max({m_nextJob, first->registers[0], first->registers[2]}) + 1;
                m_rtde.setObserver([this](const RtdeState& s) { observe(s); });
                return report.rtde.summary();
            }) &&
        step("secondary interface",
             [&] {
                 m_secondary = TcpSocket::connect(host, m_options.ports.secondary, 3s);
                 m_quit = false;
                 m_messageReader = std::thread([this] { readMessages(); });
                 return "port " + std::to_string(m_options.ports.secondary) +
                        ": programs and the controller's messages";
             }) &&
        step("gripper", [&] {
            m_gripper.connect(host, m_options.ports.gripper);
            if (!m_gripper.isActive())
                m_gripper.activate();
            return std::string("Robotiq 2F-85 through the URCap (port ") +
                   std::to_string(m_options.ports.gripper) + "), active";
        });
    m_connected = ok;
    if (!ok)
        disconnect();
    {
        std::lock_guard lock(m_mutex);
        m_report = report;
    }
    return report;
}

void UrDriver::observe(const RtdeState& s) {
    Robot::StateObserver observer;
    ArmState a;
    {
        std::lock_guard lock(m_mutex);
        observer = m_observer;
        a.gripper = m_gripperClosed;
        a.holding = m_holding;
        if (s.safetyMode == SafetyMode::ProtectiveStop && !m_protectiveStopSeenAt)
            m_protectiveStopSeenAt = nowSeconds();
        if (s.safetyMode != SafetyMode::ProtectiveStop)
            m_protectiveStopSeenAt.reset();
    }
    if (observer) {
        std::copy(s.q.begin(), s.q.end(), a.joints.begin());
        observer(a);
    }
}

ConnectReport UrDriver::connectReport() const {
    std::lock_guard lock(m_mutex);
    return m_report;
}

void UrDriver::disconnect() {
    m_connected = false;
    m_quit = true;
    m_secondary.shutdown();
    if (m_messageReader.joinable())
        m_messageReader.join();
    m_secondary.close();
    m_rtde.disconnect();
    m_dashboard.disconnect();
    m_gripper.disconnect();
}

bool UrDriver::isConnected() const {
    return m_connected && m_rtde.isRunning();
}

void UrDriver::readMessages() {
    primary::Framer framer;
    try {
        while (!m_quit) {
            framer.feed(m_secondary.receiveSome(50ms));
            while (auto p = framer.next()) {
                if (p->type != primary::RobotMessage)
                    continue;
                const primary::Message m = primary::parseMessage(p->payload);
                if (const auto* x = std::get_if<primary::RuntimeExceptionMessage>(&m)) {
                    {
                        std::lock_guard lock(m_mutex);
                        ++m_exceptions;
                        m_lastException = x->text + " (line " + std::to_string(x->line) + ")";
                    }
                    addMessage("runtime exception: " + x->text + " (line " +
                               std::to_string(x->line) + ", column " + std::to_string(x->column) +
                               ")");
                } else if (const auto* t = std::get_if<primary::TextMessage>(&m)) {
                    addMessage(t->text);
                } else if (const auto* k = std::get_if<primary::KeyMessage>(&m)) {
                    addMessage(k->title + " " + k->text);
                } else if (const auto* c = std::get_if<primary::ErrorCodeMessage>(&m)) {
                    // As the controller's log writes it: C<code>A<argument> and the text.
                    addMessage("C" + std::to_string(c->code) + "A" + std::to_string(c->argument) +
                               ": " + c->text);
                } else if (const auto* v = std::get_if<primary::VersionMessage>(&m)) {
                    addMessage(v->projectName + " " + std::to_string(v->major) + "." +
                               std::to_string(v->minor) + "." + std::to_string(v->bugfix));
                }
            }
        }
    } catch (const std::exception& e) {
        // The stream ended (or sent what no controller sends): the RTDE stream's own silence
        // check faults the running primitive; this thread only records why.
        if (!m_quit)
            addMessage(std::string("the secondary interface closed: ") + e.what());
    }
}

void UrDriver::addMessage(std::string text) {
    qCInfo(lcUr, "controller: %s", text.c_str());
    std::lock_guard lock(m_mutex);
    m_messages.push_back(std::move(text));
    while (m_messages.size() > kMessagesKept)
        m_messages.pop_front();
}

std::vector<std::string> UrDriver::controllerMessages() const {
    std::lock_guard lock(m_mutex);
    return {m_messages.begin(), m_messages.end()};
}

RtdeState UrDriver::controllerState() const {
    return m_rtde.latest();
}

std::string UrDriver::rtdeFault() const {
    return m_rtde.fault();
}

namespace {
// The dashboard answers before the next RTDE package shows the new mode: wait for the stream
// to agree, so that the first primitive after a brake release is not refused on a stale state.
void awaitMode(const RtdeClient& rtde, std::initializer_list<RobotMode> modes) {
    const auto deadline = Clock::now() + 1s;
    while (Clock::now() < deadline && rtde.isRunning()) {
        const RobotMode m = rtde.latest().robotMode;
        if (std::find(modes.begin(), modes.end(), m) != modes.end())
            return;
        std::this_thread::sleep_for(2ms);
    }
}
} // namespace

void UrDriver::powerOn() {
    qCInfo(lcUr, "power on");
    m_dashboard.powerOn();
    awaitMode(m_rtde, {RobotMode::Idle, RobotMode::Running});
}

void UrDriver::brakeRelease() {
    qCInfo(lcUr, "brake release");
    m_dashboard.brakeRelease();
    awaitMode(m_rtde, {RobotMode::Running});
}

std::string UrDriver::unlockProtectiveStop(bool causeInspected) {
    std::optional<double> since;
    {
        std::lock_guard lock(m_mutex);
        since = m_protectiveStopSeenAt;
    }
    if (!since)
        return "the robot is not in a protective stop";
    if (!causeInspected)
        return "refused: confirm that the cause of the protective stop was inspected first";
    const double waited = nowSeconds() - *since;
    if (waited < 5.0) {
        char buf[120];
        std::snprintf(buf, sizeof buf,
                      "refused: a protective stop can be unlocked 5 s after it happened (%.1f s "
                      "to go)",
                      5.0 - waited);
        return buf;
    }
    qCInfo(lcUr, "unlock protective stop (the cause inspected, %.1f s after the stop)", waited);
    return m_dashboard.unlockProtectiveStop();
}

void UrDriver::setSpeedSlider(double fraction) {
    m_options.speedSlider = fraction;
    m_rtde.setSpeedSlider(fraction);
}

ArmState UrDriver::armState() const {
    const RtdeState s = m_rtde.latest();
    ArmState a;
    std::copy(s.q.begin(), s.q.end(), a.joints.begin());
    std::lock_guard lock(m_mutex);
    a.gripper = m_gripperClosed;
    a.holding = m_holding;
    return a;
}

std::optional<Eigen::Isometry3d> UrDriver::toolPose() const {
    const RtdeState s = m_rtde.latest();
    if (s.sequence == 0)
        return std::nullopt;
    const Eigen::Vector3d axis(s.tcpPose[3], s.tcpPose[4], s.tcpPose[5]);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    if (axis.norm() > 1e-12)
        t.linear() = Eigen::AngleAxisd(axis.norm(), axis.normalized()).toRotationMatrix();
    t.translation() = Eigen::Vector3d(s.tcpPose[0], s.tcpPose[1], s.tcpPose[2]);
    return t;
}

void UrDriver::setStateObserver(Robot::StateObserver observer) {
    std::lock_guard lock(m_mutex);
    m_observer = std::move(observer);
}

void UrDriver::setHolding(bool holding) {
    std::lock_guard lock(m_mutex);
    m_holding = holding;
}

bool UrDriver::holding() const {
    std::lock_guard lock(m_mutex);
    return m_holding;
}

void UrDriver::sendStopToController() {
    // stopj first: it reaches the controller in one packet, ahead of anything else.
    try {
        std::lock_guard lock(m_sendMutex);
        if (m_secondary.isOpen())
            m_secondary.sendAll("stopj(4.0)\n");
    } catch (const NetworkError&) {
        // the RTDE stream's silence will say so; the dashboard's stop follows
    }
}

void UrDriver::stop() {
    qCInfo(lcUr, "stop");
    m_stop = true;
    sendStopToController();
}

void UrDriver::clearStop() {
    m_stop = false;
}

PrimitiveResult UrDriver::stopped(const std::string& what, double seconds) {
    try {
        m_dashboard.command("stop");
    } catch (const std::exception&) {
        // stopj is already on its way; a broken dashboard does not undo it
    }
    return primitiveResult(PrimitiveOutcome::Stopped, what + ": stopped by the operator", seconds);
}

std::optional<PrimitiveResult> UrDriver::refuseUnlessSafe(const std::string& what) const {
    if (!m_connected)
        return primitiveResult(PrimitiveOutcome::Fault, what + ": the UR5 is not connected", 0);
    if (const std::string f = m_rtde.fault(); !f.empty())
        return primitiveResult(PrimitiveOutcome::Fault, what + ": " + f, 0);
    const RtdeState s = m_rtde.latest();
    if (!safeToMove(s.robotMode, s.safetyMode))
        return primitiveResult(
            PrimitiveOutcome::Fault,
            what + ": not sent, the robot is not ready to move (" + safetyText(s) +
                "); power on, release the brakes, or clear the stop on the robot panel",
            0);
    return std::nullopt;
}

ProgramBuilder UrDriver::newProgram(const std::string& kind) {
    const int job = ++m_nextJob;
    return ProgramBuilder("evlm_" + kind + "_" + std::to_string(job), job, m_options.flangeToTcp,
                          m_options.limits, m_options.watchdogSeconds);
}

PrimitiveResult UrDriver::runProgram(ProgramBuilder& program, const std::string& what,
                                     double& seconds) {
    const double before = seconds;
    const PrimitiveResult r = sendAndAwait(program, what, seconds);
    const std::string outcome(nameOf(r.outcome));
    if (r.outcome == PrimitiveOutcome::Succeeded)
        qCInfo(lcUr, "program %s (%s): %s in %.2f s", program.name().c_str(), what.c_str(),
               outcome.c_str(), seconds - before);
    else
        qCWarning(lcUr, "program %s (%s): %s after %.2f s: %s", program.name().c_str(),
                  what.c_str(), outcome.c_str(), seconds - before, r.message.c_str());
    return r;
}

std::optional<PrimitiveResult>
UrDriver::judgePackage(const RtdeState& s, const ProgramBuilder& program, const std::string& what,
                       bool& started, std::uint64_t exceptionsBefore, double seconds) {
    {
        std::lock_guard lock(m_mutex);
        if (m_exceptions != exceptionsBefore) {
            return primitiveResult(
                PrimitiveOutcome::Fault,
                what + ": the controller stopped the program: " + m_lastException, seconds);
        }
    }
    if (s.safetyMode == SafetyMode::ProtectiveStop) {
        // The controller felt resistance and stopped the arm where it met it: the loop
        // works out from the scene graph what stood there; the operator inspects and
        // unlocks the stop before anything moves again.
        PrimitiveResult r = primitiveResult(
            PrimitiveOutcome::Fault,
            what + ": protective stop: the arm met resistance and the controller stopped it (" +
                safetyText(s) +
                "); inspect the arm and the scene, then unlock the protective stop on the "
                "robot panel",
            seconds);
        r.stoppedAt.emplace();
        std::copy(s.q.begin(), s.q.end(), r.stoppedAt->begin());
        return r;
    }
    if (!safeToMove(s.robotMode, s.safetyMode)) {
        return primitiveResult(PrimitiveOutcome::Fault,
                               what + ": the robot stopped (" + safetyText(s) + ")", seconds);
    }
    const int job = program.job();
    if (s.registers[0] == job)
        started = true;
    if (s.registers[2] == job && s.registers[1] != job_result::Running) {
        switch (s.registers[1]) {
        case job_result::Done:
            return primitiveResult(PrimitiveOutcome::Succeeded, {}, seconds);
        case job_result::Timeout:
            return primitiveResult(
                PrimitiveOutcome::Failed,
                what + ": the pull did not reach its travel in time (stuck or locked)", seconds);
        case job_result::ForceLimit:
            return primitiveResult(PrimitiveOutcome::Failed,
                                   what + ": it resisted more than allowed", seconds);
        case job_result::HeartbeatLost:
            return primitiveResult(
                PrimitiveOutcome::Fault,
                what +
                    ": the program's watchdog stopped the arm (no heartbeat from "
                    "the console for " +
                    seconds3(m_options.watchdogSeconds) + " s of controller time)",
                seconds);
        default:
            return primitiveResult(
                PrimitiveOutcome::Fault,
                what + ": the program reported result " + std::to_string(s.registers[1]), seconds);
        }
    }
    if (started && !s.programRunning() && s.registers[2] != job) {
        return primitiveResult(PrimitiveOutcome::Fault,
                               what +
                                   ": the program ended without reporting its result (stopped on "
                                   "the pendant, or aborted by another program)",
                               seconds);
    }
    return std::nullopt;
}

PrimitiveResult UrDriver::sendAndAwait(ProgramBuilder& program, const std::string& what,
                                       double& seconds) {
    if (auto refused = refuseUnlessSafe(what))
        return *refused;
    if (m_stop)
        return stopped(what, seconds);
    const auto begin = Clock::now();
    std::uint64_t exceptionsBefore = 0;
    {
        std::lock_guard lock(m_mutex);
        exceptionsBefore = m_exceptions;
    }
    RtdeState s = m_rtde.latest();
    std::uint64_t seq = s.sequence;
    try {
        std::lock_guard lock(m_sendMutex);
        const std::string text = program.finish();
        m_secondary.sendAll(text);
        ++m_programsSent;
        qCDebug(lcUr, "sent program %s:\n%s", program.name().c_str(), text.c_str());
    } catch (const NetworkError& e) {
        return primitiveResult(PrimitiveOutcome::Fault,
                               what + ": the program could not be sent: " + e.what(), seconds);
    }
    bool started = false;
    const auto deadline = begin + m_options.primitiveTimeout;
    auto elapsed = [&] {
        return seconds + std::chrono::duration<double>(Clock::now() - begin).count();
    };
    while (true) {
        if (m_stop) {
            const PrimitiveResult r = stopped(what, elapsed());
            seconds = r.seconds;
            return r;
        }
        const auto next = m_rtde.waitNewer(seq, 20ms);
        if (!next) {
            if (const std::string f = m_rtde.fault(); !f.empty()) {
                seconds = elapsed();
                return primitiveResult(PrimitiveOutcome::Fault, what + ": " + f, seconds);
            }
            continue;
        }
        s = *next;
        seq = s.sequence;
        if (auto ended = judgePackage(s, program, what, started, exceptionsBefore, elapsed())) {
            seconds = ended->seconds;
            return *ended;
        }
        if (Clock::now() > deadline) {
            sendStopToController();
            seconds = elapsed();
            return primitiveResult(PrimitiveOutcome::Fault,
                                   what + ": did not finish within " +
                                       std::to_string(m_options.primitiveTimeout.count() / 1000) +
                                       " s",
                                   seconds);
        }
    }
}

PrimitiveResult UrDriver::moveGripper(int position, const std::string& what,
                                      robotiq::MoveResult& moved) {
    try {
        const auto r = m_gripper.move(position, m_options.gripperSpeed, m_options.gripperForce, 5s,
                                      [this] { return m_stop.load(); });
        if (!r)
            return stopped(what, 0);
        moved = *r;
        qCInfo(lcUr, "gripper to %d (%s): at %d, object status %d", position, what.c_str(),
               r->position, static_cast<int>(r->object));
        std::lock_guard lock(m_mutex);
        m_gripperClosed = r->position / 255.0;
        return primitiveResult(PrimitiveOutcome::Succeeded, {}, 0);
    } catch (const std::exception& e) {
        // GripperFault, ProtocolError: the gripper cannot be trusted for the rest of the run
        qCWarning(lcUr, "gripper (%s): %s", what.c_str(), e.what());
        return primitiveResult(PrimitiveOutcome::Fault, what + ": " + e.what(), 0);
    }
}

bool UrDriver::fingersClosedOnNothing() {
    try {
        return m_gripper.get("OBJ") == static_cast<int>(robotiq::ObjectStatus::AtRequested);
    } catch (const std::exception&) {
        return false; // a gripper that does not answer faults on the next command
    }
}

} // namespace evlm::ur
