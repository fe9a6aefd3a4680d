#include "engine/logging.h"

#include <QDateTime>

#include <algorithm>
#include <cstdio>
#include <string_view>
#include <vector>

// Info and above by default: the session's log file gets the run's story; stderr only what
// goes wrong (see the message handler below).
Q_LOGGING_CATEGORY(lcLoop, "evlm.engine.loop", QtInfoMsg)
Q_LOGGING_CATEGORY(lcVlm, "evlm.engine.vlm", QtInfoMsg)
Q_LOGGING_CATEGORY(lcSession, "evlm.engine.session", QtInfoMsg)

namespace evlm {

namespace {

struct Sinks {
    std::mutex mutex;
    std::vector<LogFile*> files;
    QtMessageHandler previous = nullptr;
    bool installed = false;
};

Sinks& sinks() {
    static Sinks s;
    return s;
}

const char* levelName(QtMsgType type) {
    switch (type) {
    case QtDebugMsg:
        return "debug";
    case QtInfoMsg:
        return "info";
    case QtWarningMsg:
        return "warning";
    case QtCriticalMsg:
        return "critical";
    case QtFatalMsg:
        return "fatal";
    }
    return "info";
}

void handler(QtMsgType type, const QMessageLogContext& context, const QString& message) {
    Sinks& s = sinks();
    const std::string text = std::string(levelName(type)) + " " +
                             (context.category ? context.category : "default") + ": " +
                             message.toStdString();
    QtMessageHandler previous = nullptr;
    {
        std::lock_guard lock(s.mutex);
        // Stamped under the lock, so a file's lines are in time order whichever thread logs.
        const std::string line =
            QDateTime::currentDateTime().toString(Qt::ISODateWithMs).toStdString() + " " + text;
        for (LogFile* f : s.files) {
            f->write(line);
        }
        previous = s.previous;
    }
    const bool ours = context.category && std::string_view(context.category).rfind("evlm.", 0) == 0;
    // QtInfoMsg sorts after QtFatalMsg in the enum: name the levels that reach stderr.
    const bool problem = type == QtWarningMsg || type == QtCriticalMsg || type == QtFatalMsg;
    if (!ours || problem || qEnvironmentVariableIsSet("EVLM_LOG_STDERR")) {
        if (previous) {
            previous(type, context, message);
        } else {
            std::fprintf(stderr, "%s\n", qPrintable(qFormatLogMessage(type, context, message)));
        }
    }
}

void install() {
    Sinks& s = sinks();
    std::lock_guard lock(s.mutex);
    // Again each time a log file opens: a handler installed after ours (QtTest installs one
    // as a test starts) would otherwise keep the messages from the files. It becomes ours to
    // forward to.
    QtMessageHandler current = qInstallMessageHandler(handler);
    if (current != handler) {
        s.previous = current;
    }
    s.installed = true;
}

// Installed as the program starts (this file is linked whenever a category is used), so that
// info messages never reach stderr unasked, with or without a log file open.
const bool kInstalled = (install(), true);

} // namespace

LogFile::LogFile(const std::string& path)
    : m_out(path, std::ios::app) {
    m_open = static_cast<bool>(m_out);
    install();
    Sinks& s = sinks();
    std::lock_guard lock(s.mutex);
    s.files.push_back(this);
}

LogFile::~LogFile() {
    Sinks& s = sinks();
    std::lock_guard lock(s.mutex);
    s.files.erase(std::remove(s.files.begin(), s.files.end(), this), s.files.end());
}

void LogFile::write(const std::string& line) {
    std::lock_guard lock(m_mutex);
    if (m_open) {
        m_out << line << '\n' << std::flush;
    }
}

} // namespace evlm
