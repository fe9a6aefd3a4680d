#pragma once

// One QLoggingCategory per module (evlm.engine.loop, evlm.engine.vlm, evlm.engine.session; the
// robot and console layers declare theirs the same way), and the log file each session folder
// keeps. Info and debug messages go to every open log file and, only when EVLM_LOG_STDERR is
// set, to stderr; warnings and worse go to stderr as Qt prints them, and to the log files.
// QT_LOGGING_RULES turns categories on and off as usual ("evlm.engine.vlm.debug=true").

#include <QLoggingCategory>

#include <fstream>
#include <mutex>
#include <string>

Q_DECLARE_LOGGING_CATEGORY(lcLoop)
Q_DECLARE_LOGGING_CATEGORY(lcVlm)
Q_DECLARE_LOGGING_CATEGORY(lcSession)

namespace evlm {

/// A log file that receives every message of the process while it is open (a session's
/// log.txt). Safe from any thread; several may be open at once.
class LogFile {
public:
    /// Opens (appends to) `path`; a file that cannot be opened just receives nothing.
    explicit LogFile(const std::string& path);
    ~LogFile();
    LogFile(const LogFile&) = delete;
    LogFile& operator=(const LogFile&) = delete;

    bool isOpen() const { return m_open; }
    void write(const std::string& line);

private:
    std::mutex m_mutex;
    std::ofstream m_out;
    bool m_open = false;
};

} // namespace evlm
