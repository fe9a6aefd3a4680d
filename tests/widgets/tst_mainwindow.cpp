#include "widgets/mainwindow.h"

#include <QAction>
#include <QApplication>
#include <QDockWidget>
#include <QFile>
#include <QGlyphRun>
#include <QLabel>
#include <QMenuBar>
#include <QProcess>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTest>
#include <QTextLayout>
#include <QTranslator>
#include <QXmlStreamReader>

#include <algorithm>

class TestMainWindow : public QObject {
    Q_OBJECT

private slots:
    void opensWithMenusAndStatus();
    void chineseTranslationIsComplete();
    void chineseTranslationApplies();
    void chineseLabelsHaveGlyphs();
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
    for (const char* dock :
         {"dockGraph", "dockPlan", "dockFeedback", "dockApproval", "dockRobot", "dockScene"}) {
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

// Every user-visible string in the sources has a finished Simplified Chinese translation:
// lupdate reads the sources again into a copy of the shipped file, so a string added without
// a translation shows up here as unfinished.
void TestMainWindow::chineseTranslationIsComplete() {
    QTemporaryDir dir;
    const QString copy = dir.filePath(QStringLiteral("zh_CN.ts"));
    QVERIFY(QFile::copy(QStringLiteral(EVLM_SOURCE_DIR "/translations/explorevlm_zh_CN.ts"), copy));
    QFile::setPermissions(copy, QFileDevice::ReadOwner | QFileDevice::WriteOwner);
    QProcess lupdate;
    lupdate.setWorkingDirectory(QStringLiteral(EVLM_SOURCE_DIR));
    lupdate.start(QStringLiteral(EVLM_LUPDATE),
                  {QStringLiteral("-silent"), QStringLiteral("-no-obsolete"),
                   QStringLiteral("-extensions"), QStringLiteral("cpp,h"), QStringLiteral("-I"),
                   QStringLiteral("."), QStringLiteral("app/console"), QStringLiteral("widgets"),
                   QStringLiteral("-ts"), copy});
    QVERIFY(lupdate.waitForFinished(60000));
    QCOMPARE(lupdate.exitCode(), 0);
    QFile ts(copy);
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
            // A plural message holds its forms as <numerusform> children.
            if (open ||
                xml.readElementText(QXmlStreamReader::IncludeChildElements).trimmed().isEmpty()) {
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
    QCOMPARE(window.findChild<QAction*>(QStringLiteral("actionRun"))->text(),
             QStringLiteral("运行"));
    QCOMPARE(window.findChild<QAction*>(QStringLiteral("actionApprove"))->text(),
             QStringLiteral("批准"));
    QCOMPARE(window.findChild<QDockWidget*>(QStringLiteral("dockGraph"))->windowTitle(),
             QStringLiteral("场景图"));
}

// With --language zh_CN every label must be readable: laid out in the console's font (and the
// fonts fontconfig falls back to), no character of the translated labels may come out as the
// missing-glyph box (glyph 0). A machine without a CJK font (scripts/setup.sh installs
// fonts-wqy-microhei) fails here.
void TestMainWindow::chineseLabelsHaveGlyphs() {
    QTranslator translator;
    QVERIFY(translator.load(QStringLiteral(EVLM_BINARY_DIR "/app/explorevlm_zh_CN.qm")));
    QApplication::installTranslator(&translator);
    // Installed while the window lives: widgets translate some texts when they paint.
    struct Uninstall {
        QTranslator* t;
        ~Uninstall() { QApplication::removeTranslator(t); }
    } uninstall{&translator};
    evlm::widgets::MainWindow window;
    const QStringList labels = {
        window.windowTitle(), window.statusBar()->currentMessage(),
        window.findChild<QAction*>(QStringLiteral("actionRun"))->text(),
        window.findChild<QDockWidget*>(QStringLiteral("dockGraph"))->windowTitle()};
    for (const QString& text : labels) {
        QVERIFY2(std::any_of(text.begin(), text.end(),
                             [](QChar c) { return c.script() == QChar::Script_Han; }),
                 qPrintable(text));
        QTextLayout layout(text, window.font());
        layout.beginLayout();
        layout.createLine();
        layout.endLayout();
        int glyphs = 0;
        for (const QGlyphRun& run : layout.glyphRuns()) {
            for (quint32 g : run.glyphIndexes()) {
                QVERIFY2(g != 0,
                         qPrintable(QStringLiteral("\"%1\" shows a missing-glyph box in %2; "
                                                   "install a CJK font "
                                                   "(fonts-wqy-microhei)")
                                        .arg(text, run.rawFont().familyName())));
                ++glyphs;
            }
        }
        QVERIFY(glyphs >= text.size() - 1);
    }
    // EVLM_SCREENSHOT_DIR set: the Chinese console as a picture, for the README and the notes.
    if (const QString dir = qEnvironmentVariable("EVLM_SCREENSHOT_DIR"); !dir.isEmpty()) {
        window.resize(1280, 800);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        QVERIFY(window.grab().save(dir + QStringLiteral("/console_zh_CN.png")));
    }
}

QTEST_MAIN(TestMainWindow)
#include "tst_mainwindow.moc"
