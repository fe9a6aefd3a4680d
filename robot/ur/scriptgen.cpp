#include "robot/ur/scriptgen.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace evlm::ur {

namespace {

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6f", std::isfinite(v) ? v : 0.0);
    return buf;
}

/// The end of a job as the driver reads it: the result in register 25, then the job's id in 26
/// (written last: the driver takes 26 as "25 is final"), and with `halt` the program's end.
std::string report(const std::string& indent, int result, int job, bool halt) {
    std::string s = indent + "write_output_integer_register(25, " + std::to_string(result) + ")\n" +
                    indent + "write_output_integer_register(26, " + std::to_string(job) + ")\n";
    return halt ? s + indent + "halt\n" : s;
}

} // namespace

std::string poseLiteral(const Eigen::Isometry3d& pose) {
    const Eigen::AngleAxisd aa(pose.rotation());
    const Eigen::Vector3d r = aa.axis() * aa.angle();
    const Eigen::Vector3d t = pose.translation();
    return "p[" + number(t.x()) + ", " + number(t.y()) + ", " + number(t.z()) + ", " +
           number(r.x()) + ", " + number(r.y()) + ", " + number(r.z()) + "]";
}

ProgramBuilder::ProgramBuilder(std::string name, int job, const Eigen::Isometry3d& tcpOffset,
                               MotionLimits limits, double watchdogSeconds)
    : m_name(std::move(name))
    , m_job(job)
    , m_tcpOffset(tcpOffset)
    , m_limits(limits)
    , m_watchdogSeconds(watchdogSeconds) {}

void ProgramBuilder::moveJointsTo(const Eigen::Isometry3d& tcp) {
    m_body += "  movej(get_inverse_kin(" + poseLiteral(tcp) +
              "), a=" + number(m_limits.jointAcceleration) + ", v=" + number(m_limits.jointSpeed) +
              ")\n";
}

void ProgramBuilder::moveJoints(const std::array<double, 6>& q) {
    m_body += "  movej([" + number(q[0]) + ", " + number(q[1]) + ", " + number(q[2]) + ", " +
              number(q[3]) + ", " + number(q[4]) + ", " + number(q[5]) +
              "], a=" + number(m_limits.jointAcceleration) + ", v=" + number(m_limits.jointSpeed) +
              ")\n";
}

void ProgramBuilder::moveLinearTo(const Eigen::Isometry3d& tcp, double speed) {
    const double v = speed > 0.0 ? std::min(speed, m_limits.toolSpeed) : m_limits.toolSpeed;
    m_body += "  movel(" + poseLiteral(tcp) + ", a=" + number(m_limits.toolAcceleration) +
              ", v=" + number(v) + ")\n";
}

void ProgramBuilder::forceMove(const Eigen::Vector3d& direction, double distance, double speed,
                               double force, double timeoutSeconds) {
    const int n = ++m_forceMoves;
    const std::string start = "evlm_start_" + std::to_string(n);
    const std::string t = "evlm_t_" + std::to_string(n);
    const Eigen::Vector3d d = direction.normalized();
    auto component = [&](int i) {
        return number(d[i] * force);
    };
    auto limit = [&](int i) {
        return number(std::abs(d[i]) > 1e-9 ? speed : 0.1);
    };
    m_body += "  zero_ftsensor()\n  sleep(0.02)\n";
    m_body += "  " + start + " = get_actual_tcp_pose()\n";
    m_body += "  force_mode(p[0, 0, 0, 0, 0, 0], [1, 1, 1, 0, 0, 0], [" + component(0) + ", " +
              component(1) + ", " + component(2) + ", 0, 0, 0], 2, [" + limit(0) + ", " + limit(1) +
              ", " + limit(2) + ", 0.35, 0.35, 0.35])\n";
    m_body += "  " + t + " = 0\n";
    m_body +=
        "  while point_dist(get_actual_tcp_pose(), " + start + ") < " + number(distance) + ":\n";
    m_body += "    if " + t + " > " + number(timeoutSeconds) + ":\n";
    m_body += "      end_force_mode()\n";
    m_body += report("      ", job_result::Timeout, m_job, true);
    m_body += "    end\n";
    m_body += "    sync()\n";
    m_body += "    " + t + " = " + t + " + get_steptime()\n";
    m_body += "  end\n";
    m_body += "  end_force_mode()\n";
}

void ProgramBuilder::sleep(double seconds) {
    m_body += "  sleep(" + number(seconds) + ")\n";
}

std::string ProgramBuilder::finish() const {
    const std::string job = std::to_string(m_job);
    std::string p = "def " + m_name + "():\n";
    p += "  write_output_integer_register(25, " + std::to_string(job_result::Running) + ")\n";
    p += "  write_output_integer_register(24, " + job + ")\n";
    p += "  set_tcp(" + poseLiteral(m_tcpOffset) + ")\n";
    // The watchdog: the console writes an increasing heartbeat to input_int_register_24; when
    // it stops changing, the console is gone and nothing may keep moving the arm.
    p += "  thread evlm_watchdog():\n";
    p += "    last = read_input_integer_register(24)\n";
    p += "    quiet = 0\n";
    p += "    while True:\n";
    p += "      sync()\n";
    p += "      beat = read_input_integer_register(24)\n";
    p += "      if beat == last:\n";
    p += "        quiet = quiet + get_steptime()\n";
    p += "        if quiet > " + number(m_watchdogSeconds) + ":\n";
    p += "          textmsg(\"ExploreVLM: the console's heartbeat stopped; stopping the arm\")\n";
    p += report("          ", job_result::HeartbeatLost, m_job, true);
    p += "        end\n";
    p += "      else:\n";
    p += "        quiet = 0\n";
    p += "        last = beat\n";
    p += "      end\n";
    p += "    end\n";
    p += "  end\n";
    p += "  evlm_watchdog_thread = run evlm_watchdog()\n";
    p += m_body;
    p += "  kill evlm_watchdog_thread\n";
    p += report("  ", job_result::Done, m_job, false);
    p += "end\n";
    return p;
}

} // namespace evlm::ur
