#include "app/console/jobrunner.h"

#include <QLoggingCategory>
#include <QThread>

#include <exception>

Q_LOGGING_CATEGORY(lcJobs, "evlm.console.jobs", QtInfoMsg)

namespace evlm::console {

JobRunner::JobRunner(QObject* parent)
    : QObject(parent) {}

JobRunner::~JobRunner() {
    drain();
}

bool JobRunner::start(const QString& what, std::function<void()> work, std::function<void()> done) {
    if (m_thread) {
        return false;
    }
    m_what = what;
    m_done = std::move(done);
    m_thread.reset(QThread::create([what, work = std::move(work)] {
        try {
            work();
        } catch (const std::exception& e) {
            qCWarning(lcJobs, "%s: %s", qUtf8Printable(what), e.what());
        }
    }));
    // A drained job's finished signal may still be queued when the next job runs: only the
    // job it belongs to is finished by it.
    const quint64 serial = ++m_serial;
    connect(m_thread.get(), &QThread::finished, this, [this, serial] {
        if (serial == m_serial) {
            finish();
        }
    });
    qCInfo(lcJobs, "job: %s", qUtf8Printable(what));
    m_thread->start();
    emit busyChanged(true);
    return true;
}

void JobRunner::drain() {
    if (m_thread) {
        m_thread->wait();
        finish();
    }
}

void JobRunner::abandon() {
    m_done = nullptr;
    drain();
}

void JobRunner::finish() {
    if (!m_thread) {
        return; // drained already: the queued finished signal comes after
    }
    m_thread->wait();
    m_thread.reset();
    m_what.clear();
    // Taken first: the completion may start the next job.
    std::function<void()> done = std::move(m_done);
    m_done = nullptr;
    emit busyChanged(false);
    if (done) {
        done();
    }
}

} // namespace evlm::console
