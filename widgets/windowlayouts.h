#pragma once

// The main window's dock layouts: the default one (every control of the robot panel and a
// useful 3D view in sight at 1600 x 1000, nothing to scroll), layouts the operator saves under
// a name in the user's settings, and View › Layouts to save, restore, delete and reset.

#include <QObject>
#include <QStringList>

class QDockWidget;
class QMainWindow;
class QMenu;

namespace evlm::widgets {

class WindowLayouts : public QObject {
    Q_OBJECT

public:
    struct Docks {
        QDockWidget* graph = nullptr;
        QDockWidget* robot = nullptr;
        QDockWidget* scene = nullptr;
        QDockWidget* plan = nullptr;
        QDockWidget* approval = nullptr;
        QDockWidget* feedback = nullptr;
        QDockWidget* player = nullptr;
    };

    WindowLayouts(QMainWindow& window, Docks docks);

    /// Plan over step approval on the left; the scene graph over the 3D scene, and the robot
    /// panel its own column, on the right; feedback (and a recorded session) below.
    void applyDefault();
    /// The names saved so far, sorted.
    QStringList names() const;
    void save(const QString& name);
    /// False when no layout of that name is saved (or it no longer fits this window's docks).
    bool restore(const QString& name);
    void remove(const QString& name);
    /// View › Layouts: save the current one as…, each saved one, delete, reset to default.
    void fillMenu(QMenu* menu);

private:
    QMainWindow& m_window;
    Docks m_docks;
};

} // namespace evlm::widgets
