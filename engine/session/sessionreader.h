#pragma once

// The one reader of session folders (the format: engine/session/README.md): every line of
// events.jsonl as a typed event. A last line cut short by a crash is skipped and said so;
// anything else that is not an event of the format is an error naming the file, the line and
// the field.

#include "engine/session/sessionevents.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace evlm::session {

class SessionError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct Session {
    std::string folder;
    int version = 0; ///< 0 for sessions written before the header line
    std::vector<Event> events;
    bool cutShort = false; ///< the last line was cut short (a crash) and skipped

    /// The first event of this type, or null.
    template <typename T>
    const T* first() const {
        for (const auto& e : events) {
            if (const T* t = e.as<T>()) {
                return t;
            }
        }
        return nullptr;
    }
    /// True when the run recorded how it ended.
    bool finished() const { return first<FinishedEvent>() != nullptr; }
};

class SessionReader {
public:
    /// True when `folder` holds an events.jsonl.
    static bool isSession(const std::string& folder);

    /// Reads a session folder. Throws SessionError: a folder that is not a session (naming
    /// what it holds instead, such as the trial_N folders `explorevlm-cli run --session`
    /// writes), a line that is not an event ("<file>:<line>: executed.outcome: ..."), a version
    /// newer than this build reads.
    static Session read(const std::string& folder);

    /// One line of events.jsonl as an event; throws SessionError naming `where` (file:line).
    static Event parseLine(const std::string& line, const std::string& where);
};

} // namespace evlm::session
