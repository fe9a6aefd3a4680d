#pragma once

// The session browser: a recorded session (events.jsonl and frames/) stepped through in the
// console's own panels. Position 0 is the first plan; position k shows everything up to the
// k-th executed step: its frame, graph, plan and every feedback row so far.

#include "engine/session/sessionevents.h"

#include <QWidget>

#include <vector>

class QLabel;
class QListWidget;
class QSlider;

namespace evlm::widgets {

class MainWindow;

class SessionPlayer : public QWidget {
    Q_OBJECT

public:
    explicit SessionPlayer(MainWindow& window, QWidget* parent = nullptr);

    /// Reads a session folder; false with the reason in `error` (a folder without events, a
    /// file that is not a session).
    bool open(const QString& folder, QString* error = nullptr);
    int positions() const { return static_cast<int>(m_stops.size()); }
    int position() const { return m_position; }
    /// Shows the session as it stood at `position` (clamped).
    void show(int position);
    QString summary() const;

private:
    MainWindow& m_window;
    QString m_folder;
    std::vector<session::Event> m_events;
    std::vector<std::size_t> m_stops; ///< event indices the positions end at
    int m_position = 0;
    QLabel* m_title;
    QSlider* m_slider;
    QLabel* m_where;
    QListWidget* m_list;
};

} // namespace evlm::widgets
