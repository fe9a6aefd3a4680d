#include "widgets/mainwindow.h"

#include <QAction>
#include <QLabel>
#include <QMenuBar>
#include <QStatusBar>
#include <QTest>

class TestMainWindow : public QObject {
    Q_OBJECT

private slots:
    void opensWithMenusAndStatus();
};

void TestMainWindow::opensWithMenusAndStatus() {
    evlm::widgets::MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QCOMPARE(window.windowTitle(), QStringLiteral("ExploreVLM Console"));
    QVERIFY(window.findChild<QAction*>(QStringLiteral("actionQuit")) != nullptr);
    QCOMPARE(window.findChild<QAction*>(QStringLiteral("actionQuit"))->shortcut(),
             QKeySequence(QKeySequence::Quit));
    QCOMPARE(window.statusBar()->currentMessage(), QStringLiteral("Ready"));
    QVERIFY(window.findChild<QLabel*>(QStringLiteral("centralHint"))->isVisible());
}

QTEST_MAIN(TestMainWindow)
#include "tst_mainwindow.moc"
