#pragma once

// The GUI thread's responsiveness while a task runs, measured in a real event loop: a 5 ms
// timer on the GUI thread notes the longest gap between its ticks from the press of Run to the
// end of the run. The console benchmark (explorevlm-bench-console) prints it; the console's
// test runs it as a functional check, with no bound on the figure.

#include <QString>

namespace evlm::widgets {
class MainWindow;
}

namespace evlm::console {

class ConsoleSession;

struct Stall {
    double worstMs = 0;
    double worstAtMs = 0; ///< when the longest gap ended, from the press of Run
    int ticks = 0;
    double seconds = 0;
    int primitives = 0;
    bool goal = false;       ///< the simulator's true state reached the goal
    bool screenshot = false; ///< saved, when one was asked for
};

/// Runs the window's task autonomously to its end (at most `timeoutMs`), with the 3D view
/// showing or not; saves a screenshot of the window after the third primitive when `screenshot`
/// names a file (grabbing is not counted as a stall).
Stall measureStall(widgets::MainWindow& window, ConsoleSession& session, bool show3d,
                   const QString& screenshot = {}, int timeoutMs = 60000);

} // namespace evlm::console
