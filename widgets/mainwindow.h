#pragma once

#include <QMainWindow>

namespace evlm::widgets {

/// The console's main window. It arranges the dock panels and wires their signals; the views
/// and the loop live elsewhere, so this class stays a frame and nothing more.
class MainWindow : public QMainWindow {
    Q_OBJECT

public:
    explicit MainWindow(QWidget* parent = nullptr);

private:
    void createMenus();
    void showAbout();
};

} // namespace evlm::widgets
