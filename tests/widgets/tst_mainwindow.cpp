#include "widgets/mainwindow.h"

#include <QAction>
#include <QApplication>
#include <QDockWidget>
#include <QFile>
#include <QLabel>
#include <QMenuBar>
#include <QStatusBar>
#include <QTest>
#include <QTranslator>
#include <QXmlStreamReader>

class TestMainWindow : public QObject {
    Q_OBJECT

private slots:
    void opensWithMenusAndStatus();
    void chineseTranslationIsComplete();
    void chineseTranslationApplies();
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
    QVERIFY(window.findChild<QWidget*>(QStringLiteral("cameraView"))->isVisible());
    for (const char* dock : {"dockGraph", "dockPlan", "dockFeedback", "dockApproval", "dockRobot",
                             "dockScene"}) {
        QVERIFY2(window.findChild<QDockWidget*>(QLatin1String(dock)), dock);
    }
    QCOMPARE(window.findChild<QAction*>(QStringLiteral("actionStop"))->shortcut(),
             QKeySequence(Qt::Key_Escape));
    QVERIFY(!window.findChild<QAction*>(QStringLiteral("actionStop"))->isEnabled());
    window.setRunning(true);
    QVERIFY(window.findChild<QAction*>(QStringLiteral("actionStop"))->isEnabled());
    QVERIFY(!window.findChild<QAction*>(QStringLiteral("actionRun"))->isEnabled());
    // The mode is always in the status bar.
    window.setApprovalMode(evlm::ApprovalMode::Autonomous);
    QCOMPARE(window.findChild<QLabel*>(QStringLiteral("modeLabel"))->text(),
             QStringLiteral("Mode: Autonomous"));
}

// Every message lupdate found has a finished Simplified Chinese translation.
void TestMainWindow::chineseTranslationIsComplete() {
    QFile ts(QStringLiteral(EVLM_SOURCE_DIR "/translations/explorevlm_zh_CN.ts"));
    QVERIFY(ts.open(QIODevice::ReadOnly));
    QXmlStreamReader xml(&ts);
    int messages = 0;
    QStringList unfinished;
    QString source;
    while (!xml.atEnd()) {
        xml.readNext();
        if (!xml.isStartElement()) {
            continue;
        }
        if (xml.name() == QLatin1String("source")) {
            source = xml.readElementText();
            ++messages;
        } else if (xml.name() == QLatin1String("translation")) {
            const bool open =
                xml.attributes().value(QLatin1String("type")) == QLatin1String("unfinished");
            if (open || xml.readElementText().trimmed().isEmpty()) {
                unfinished << source;
            }
        }
    }
    QVERIFY2(!xml.hasError(), qPrintable(xml.errorString()));
    QVERIFY(messages > 0);
    QVERIFY2(unfinished.isEmpty(), qPrintable(unfinished.join(QLatin1String(" | "))));
}

void TestMainWindow::chineseTranslationApplies() {
    QTranslator translator;
    QVERIFY(translator.load(QStringLiteral(EVLM_BINARY_DIR "/app/explorevlm_zh_CN.qm")));
    QApplication::installTranslator(&translator);
    evlm::widgets::MainWindow window;
    QApplication::removeTranslator(&translator);
    QCOMPARE(window.windowTitle(), QStringLiteral("ExploreVLM 控制台"));
    QCOMPARE(window.statusBar()->currentMessage(), QStringLiteral("就绪"));
}

QTEST_MAIN(TestMainWindow)
#include "tst_mainwindow.moc"
