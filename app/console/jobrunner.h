#pragma once

// The console's one way to do slow work off the GUI thread (the GUI thread never waits on the
// network, a device or the arm): connecting a rig, a dashboard action, a calibration step. One
// named job at a time; drained (waited for, its completion run) before the rig changes, so no
// job outlives the devices it works on. A job holds its own share of what it works on, never
// a raw pointer into a rig that could go while it runs.

#include <QObject>
#include <QString>

#include <functional>
#include <memory>

class QThread;

namespace evlm::console {

class JobRunner : public QObject {
    Q_OBJECT

public:
    explicit JobRunner(QObject* parent = nullptr);
    ~JobRunner() override; ///< drains

    /// Runs `work` on a thread of its own, then `done` on the GUI thread. Refused (false,
    /// nothing started) while another job runs. What `work` throws is logged with the job's
    /// name and ends it; `done` still runs.
    bool start(const QString& what, std::function<void()> work, std::function<void()> done = {});
    bool busy() const { return m_thread != nullptr; }
    /// The running job's name, empty when idle.
    QString current() const { return m_what; }
    /// Waits for the running job (each gives up within seconds: a connect that cannot reach
    /// the robot, a dashboard command, a calibration step after a stop) and runs its
    /// completion now.
    void drain();
    /// Waits for the running job and drops its completion (the console is closing).
    void abandon();

signals:
    void busyChanged(bool busy);

private:
    void finish();

    std::unique_ptr<QThread> m_thread;
    std::function<void()> m_done;
    QString m_what;
    quint64 m_serial = 0;
};

} // namespace evlm::console
