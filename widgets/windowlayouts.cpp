#include "widgets/windowlayouts.h"

#include <QDockWidget>
#include <QInputDialog>
#include <QLineEdit>
#include <QMainWindow>
#include <QMenu>
#include <QSettings>

namespace evlm::widgets {

namespace {

const QString kGroup = QStringLiteral("layouts");

} // namespace

WindowLayouts::WindowLayouts(QMainWindow& window, Docks docks)
    : QObject(&window)
    , m_window(window)
    , m_docks(docks) {}

void WindowLayouts::applyDefault() {
    QMainWindow& w = m_window;
    const Docks& d = m_docks;
    for (QDockWidget* dock : {d.graph, d.robot, d.scene, d.plan, d.approval, d.feedback, d.player})
        dock->setFloating(false);
    w.addDockWidget(Qt::LeftDockWidgetArea, d.plan);
    w.splitDockWidget(d.plan, d.approval, Qt::Vertical);
    w.addDockWidget(Qt::RightDockWidgetArea, d.graph);
    w.splitDockWidget(d.graph, d.robot, Qt::Horizontal);
    w.splitDockWidget(d.graph, d.scene, Qt::Vertical);
    w.addDockWidget(Qt::BottomDockWidgetArea, d.feedback);
    w.tabifyDockWidget(d.feedback, d.player);
    for (QDockWidget* dock : {d.graph, d.robot, d.scene, d.plan, d.approval, d.feedback})
        dock->show();
    d.player->hide();
    d.feedback->raise();
    w.resizeDocks({d.plan, d.graph, d.robot}, {360, 420, 330}, Qt::Horizontal);
    w.resizeDocks({d.plan, d.approval}, {360, 420}, Qt::Vertical);
    w.resizeDocks({d.graph, d.scene}, {360, 420}, Qt::Vertical);
    w.resizeDocks({d.feedback}, {170}, Qt::Vertical);
}

QStringList WindowLayouts::names() const {
    QSettings s;
    s.beginGroup(kGroup);
    QStringList n = s.childGroups();
    n.sort(Qt::CaseInsensitive);
    return n;
}

void WindowLayouts::save(const QString& name) {
    QSettings s;
    s.beginGroup(kGroup);
    s.beginGroup(name);
    s.setValue(QStringLiteral("state"), m_window.saveState());
}

bool WindowLayouts::restore(const QString& name) {
    QSettings s;
    s.beginGroup(kGroup);
    if (!s.childGroups().contains(name))
        return false;
    s.beginGroup(name);
    return m_window.restoreState(s.value(QStringLiteral("state")).toByteArray());
}

void WindowLayouts::remove(const QString& name) {
    QSettings s;
    s.beginGroup(kGroup);
    s.remove(name);
}

void WindowLayouts::fillMenu(QMenu* menu) {
    // Built each time it opens: the saved names change.
    connect(menu, &QMenu::aboutToShow, this, [this, menu] {
        menu->clear();
        QAction* saveAs = menu->addAction(tr("Save current layout as…"), this, [this] {
            bool ok = false;
            const QString name =
                QInputDialog::getText(&m_window, tr("Save layout"), tr("Name of this layout:"),
                                      QLineEdit::Normal, QString(), &ok)
                    .trimmed();
            if (ok && !name.isEmpty())
                save(name);
        });
        saveAs->setObjectName(QStringLiteral("actionSaveLayout"));
        const QStringList saved = names();
        if (!saved.isEmpty()) {
            menu->addSeparator();
            for (const QString& name : saved)
                menu->addAction(name, this, [this, name] { restore(name); });
            QMenu* del = menu->addMenu(tr("Delete"));
            for (const QString& name : saved)
                del->addAction(name, this, [this, name] { remove(name); });
        }
        menu->addSeparator();
        QAction* reset =
            menu->addAction(tr("Reset to the default layout"), this, &WindowLayouts::applyDefault);
        reset->setObjectName(QStringLiteral("actionResetLayout"));
    });
}

} // namespace evlm::widgets
