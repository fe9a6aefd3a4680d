#include "widgets/controllerpanel.h"
#include "widgets/mainwindow.h"
#include "widgets/robotstatusview.h"
#include "widgets/windowlayouts.h"

#include <QAction>
#include <QApplication>
#include <QDockWidget>
#include <QFile>
#include <QGlyphRun>
#include <QLabel>
#include <QMenuBar>
#include <QProcess>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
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
    void theDefaultLayoutShowsEveryRobotControlAndThe3DView();
    void layoutsAreSavedRestoredAndReset();
};

namespace {

/// Whether `w` shows whole inside the scroll area's viewport (nothing to scroll to reach it).
bool wholeInView(QWidget* w, QScrollArea* area) {
    const QRect inViewport(w->mapTo(area->viewport(), QPoint(0, 0)), w->size());
    return w->isVisible() && area->viewport()->rect().contains(inViewport);
}

} // namespace

void TestMainWindow::theDefaultLayoutShowsEveryRobotControlAndThe3DView() {
    QSettings().remove(QStringLiteral("window"));
    evlm::widgets::MainWindow window;
    window.layouts()->applyDefault();
    window.resize(1600, 1000);
    window.robotStatus()->setControllerShown(true); // a UR: the panel at its tallest
    // With what a connected UR shows: its connect steps, long states, the controller's words.
    window.robotStatus()->setRobot(
        QStringLiteral("UR5 at 192.168.100.200 (URSoftware 5.11.1.108318, e-Series)"),
        QStringLiteral("connected, not ready to move (robot POWER_OFF, safety NORMAL)"));
    window.robotStatus()->controllerPanel()->setConnectSteps(
        {QStringLiteral("dashboard: URSoftware 5.11.1.108318 (Nov 14 2021), e-Series, remote "
                        "control, POWER_OFF, NORMAL"),
         QStringLiteral("RTDE: RTDE protocol 2, controller 5.11.1.108318, 500 Hz, output recipe "
                        "1 (14 fields), input recipe 2 (3 fields)"),
         QStringLiteral("secondary interface: port 30002: programs and the controller's "
                        "messages"),
         QStringLiteral("gripper: Robotiq 2F-85 through the URCap (port 63352), active")},
        true);
    evlm::widgets::ControllerStatus status;
    status.connected = true;
    status.robotMode = QStringLiteral("POWER_OFF");
    status.safetyMode = QStringLiteral("NORMAL");
    status.safetyBits = {QStringLiteral("normal"), QStringLiteral("reduced"),
                         QStringLiteral("safeguard stop input"), QStringLiteral("recovery mode")};
    status.robotBits = {QStringLiteral("power on"), QStringLiteral("program running")};
    status.packetAgeMs = 2.0;
    window.robotStatus()->controllerPanel()->setStatus(status);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QTest::qWait(50);
    auto* robotDock = window.findChild<QDockWidget*>(QStringLiteral("dockRobot"));
    auto* area = qobject_cast<QScrollArea*>(robotDock->widget());
    QVERIFY(area);
    for (const char* name : {"powerOnButton", "brakeReleaseButton", "unlockButton"}) {
        auto* b = window.robotStatus()->controllerPanel()->findChild<QPushButton*>(name);
        QVERIFY2(b, name);
        QVERIFY2(wholeInView(b, area),
                 qPrintable(QStringLiteral("%1 at %2 in a viewport of %3 x %4")
                                .arg(QLatin1String(name))
                                .arg(QStringLiteral("(%1, %2) %3 x %4, panel %5 wide")
                                         .arg(b->mapTo(area->viewport(), QPoint(0, 0)).x())
                                         .arg(b->mapTo(area->viewport(), QPoint(0, 0)).y())
                                         .arg(b->width())
                                         .arg(b->height())
                                         .arg(area->widget()->width()))
                                .arg(area->viewport()->width())
                                .arg(area->viewport()->height())));
    }
    auto* sceneDock = window.findChild<QDockWidget*>(QStringLiteral("dockScene"));
    QVERIFY(sceneDock->isVisible());
    QVERIFY(window.tabifiedDockWidgets(sceneDock).isEmpty()); // not behind another tab
    const QSize view = sceneDock->widget()->size();
    QVERIFY2(view.width() >= 360 && view.height() >= 300,
             qPrintable(QStringLiteral("%1 x %2").arg(view.width()).arg(view.height())));
    auto* camera = window.findChild<QWidget*>(QStringLiteral("cameraView"));
    QVERIFY2(camera->width() >= 420 && camera->height() >= 320,
             qPrintable(QStringLiteral("%1 x %2").arg(camera->width()).arg(camera->height())));
}

void TestMainWindow::layoutsAreSavedRestoredAndReset() {
    QSettings().remove(QStringLiteral("layouts"));
    evlm::widgets::MainWindow window;
    window.resize(1600, 1000);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    evlm::widgets::WindowLayouts& layouts = *window.layouts();
    auto* robotDock = window.findChild<QDockWidget*>(QStringLiteral("dockRobot"));
    auto* graphDock = window.findChild<QDockWidget*>(QStringLiteral("dockGraph"));
    robotDock->hide();
    window.tabifyDockWidget(graphDock, window.findChild<QDockWidget*>(QStringLiteral("dockScene")));
    layouts.save(QStringLiteral("camera first"));
    QCOMPARE(layouts.names(), QStringList{QStringLiteral("camera first")});
    layouts.applyDefault();
    QVERIFY(robotDock->isVisible());
    QVERIFY(window.tabifiedDockWidgets(graphDock).isEmpty());
    QVERIFY(layouts.restore(QStringLiteral("camera first")));
    QVERIFY(!robotDock->isVisible());
    QCOMPARE(window.tabifiedDockWidgets(graphDock).size(), 1);
    QVERIFY(!layouts.restore(QStringLiteral("no such layout")));
    // The menu lists the saved layout and resets to the default.
    auto* menu = window.findChild<QMenu*>(QStringLiteral("menuLayouts"));
    QVERIFY(menu);
    QMetaObject::invokeMethod(menu, "aboutToShow");
    QStringList texts;
    for (QAction* a : menu->actions())
        texts << a->text();
    QVERIFY2(texts.contains(QStringLiteral("camera first")), qPrintable(texts.join(", ")));
    menu->findChild<QAction*>(QStringLiteral("actionResetLayout"))->trigger();
    QVERIFY(robotDock->isVisible());
    layouts.remove(QStringLiteral("camera first"));
    QVERIFY(layouts.names().isEmpty());
}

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
