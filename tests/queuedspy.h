#pragma once

// A signal spy that records on the thread it lives in, through the event queue, as the
// console's widgets receive the loop worker's signals. QSignalSpy connects directly: a signal
// emitted on the loop's thread is appended there while the test reads the list on its own,
// a data race (ThreadSanitizer reports it).

#include <QDeadlineTimer>
#include <QEventLoop>
#include <QList>
#include <QObject>
#include <QTimer>
#include <QVariant>

#include <type_traits>

class QueuedSpy : public QObject {
public:
    template <typename Sender, typename... Args>
    QueuedSpy(const Sender* sender, void (Sender::*signal)(Args...)) {
        connect(
            sender, signal, this,
            [this](Args... args) {
                m_calls.append(QVariantList{QVariant::fromValue(std::decay_t<Args>(args))...});
                m_loop.quit();
            },
            Qt::QueuedConnection);
    }

    qsizetype count() const { return m_calls.size(); }
    const QVariantList& at(qsizetype i) const { return m_calls.at(i); }

    /// Waits for one more emission than there was at the call; false after `ms`.
    bool wait(int ms = 5000) {
        const qsizetype before = m_calls.size();
        QTimer timeout;
        timeout.setSingleShot(true);
        connect(&timeout, &QTimer::timeout, &m_loop, &QEventLoop::quit);
        QDeadlineTimer deadline(ms);
        while (m_calls.size() == before && !deadline.hasExpired()) {
            timeout.start(static_cast<int>(std::max<qint64>(1, deadline.remainingTime())));
            m_loop.exec();
        }
        return m_calls.size() > before;
    }

private:
    QList<QVariantList> m_calls;
    QEventLoop m_loop;
};
