#include "widgets/mainwindow.h"

#include <QAction>
#include <QApplication>
#include <QKeySequence>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QStatusBar>

namespace evlm::widgets {

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent) {
    setObjectName(QStringLiteral("MainWindow"));
    setWindowTitle(tr("ExploreVLM Console"));
    resize(1280, 800);

    auto* placeholder = new QLabel(tr("No task is running. Panels for the camera, the scene graph "
                                      "and the plans will appear here."),
                                   this);
    placeholder->setObjectName(QStringLiteral("centralHint"));
    placeholder->setAlignment(Qt::AlignCenter);
    placeholder->setWordWrap(true);
    setCentralWidget(placeholder);

    createMenus();
    statusBar()->showMessage(tr("Ready"));
}

void MainWindow::createMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    QAction* quit = file->addAction(tr("&Quit"), qApp, &QApplication::closeAllWindows);
    quit->setShortcut(QKeySequence::Quit);
    quit->setObjectName(QStringLiteral("actionQuit"));

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    QAction* about = help->addAction(tr("&About ExploreVLM Console"), this, &MainWindow::showAbout);
    about->setObjectName(QStringLiteral("actionAbout"));
}

void MainWindow::showAbout() {
    QMessageBox::about(this, tr("About ExploreVLM Console"),
                       tr("<p><b>ExploreVLM Console</b> %1</p>"
                          "<p>Closed-loop robot task planning with vision-language models: "
                          "scene graph, dual-stage planner with self-reflection, and an "
                          "execution validator after every step.</p>")
                           .arg(QApplication::applicationVersion()));
}

} // namespace evlm::widgets
