// The console's composition root: it parses the command line, reads the settings, builds the
// main window and the console session (the simulated world, the modules and the loop's thread)
// and wires them together.

#include "app/console/consolesession.h"
#include "engine/knowledgebase.h"
#include "widgets/consolesettings.h"
#include "widgets/mainwindow.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QCoreApplication>
#include <QIcon>
#include <QLibraryInfo>
#include <QLocale>
#include <QSettings>
#include <QTimer>
#include <QTranslator>

#include <cstdio>
#include <memory>
#include <optional>

namespace {

struct ConsoleOptions {
    int exitAfterMs = -1;
    QString language;
    QString scene;
    QString robotHost;
    int robotPortOffset = 0;
};

/// Parses the command line before any window system is touched, so --help and a wrong flag
/// work on a machine without a display. Returns the exit code when the program should stop.
std::optional<int> parseOptions(int argc, char** argv, ConsoleOptions& options) {
    QCoreApplication app(argc, argv);
    QCoreApplication::setApplicationName(QStringLiteral("explorevlm"));
    QCoreApplication::setApplicationVersion(QStringLiteral(EVLM_VERSION));

    QCommandLineParser parser;
    parser.setApplicationDescription(QCoreApplication::translate(
        "main", "ExploreVLM Console: watch and steer closed-loop robot task planning with "
                "vision-language models."));
    const QCommandLineOption help({QStringLiteral("h"), QStringLiteral("help")},
                                  QCoreApplication::translate("main", "Show this help and exit."));
    const QCommandLineOption version({QStringLiteral("v"), QStringLiteral("version")},
                                     QCoreApplication::translate("main", "Show the version."));
    const QCommandLineOption language(
        QStringLiteral("language"),
        QCoreApplication::translate("main", "User interface language: en or zh_CN (default: the "
                                            "system's language)."),
        QStringLiteral("code"));
    const QCommandLineOption exitAfter(
        QStringLiteral("exit-after"),
        QCoreApplication::translate("main",
                                    "Close the console after <ms> milliseconds (smoke tests)."),
        QStringLiteral("ms"));
    const QCommandLineOption scene(
        QStringLiteral("scene"),
        QCoreApplication::translate("main", "Open this scene (a shipped scene's name such as "
                                            "task5_fruit_drawer, or a scene file) instead of "
                                            "the one in the settings."),
        QStringLiteral("scene"));
    const QCommandLineOption robotHost(
        QStringLiteral("robot-host"),
        QCoreApplication::translate("main", "Drive the UR5 at this address (127.0.0.1 for "
                                            "explorevlm-cli ur-emulator) instead of the robot "
                                            "in the settings."),
        QStringLiteral("address"));
    const QCommandLineOption robotPortOffset(
        QStringLiteral("robot-port-offset"),
        QCoreApplication::translate("main", "Added to the UR's ports, as the emulator's "
                                            "--port-offset (default 0)."),
        QStringLiteral("K"));
    parser.addOptions({help, version, language, exitAfter, scene, robotHost, robotPortOffset});

    auto fail = [](const QString& message) {
        std::fprintf(stderr, "explorevlm: %s\nTry 'explorevlm --help' for the options.\n",
                     qPrintable(message));
        return 2;
    };
    if (!parser.parse(QCoreApplication::arguments())) {
        return fail(parser.errorText());
    }
    if (parser.isSet(help)) {
        // The usage line names the program as one types it, not by the path it was started
        // with (the man page is made from this text).
        QString text = parser.helpText();
        const qsizetype options = text.indexOf(QLatin1String(" [options]"));
        if (text.startsWith(QLatin1String("Usage: ")) && options > 0) {
            text.replace(7, options - 7, QStringLiteral("explorevlm"));
        }
        std::fputs(qPrintable(text), stdout);
        return 0;
    }
    if (parser.isSet(version)) {
        std::printf("explorevlm %s\n", EVLM_VERSION);
        return 0;
    }
    if (!parser.positionalArguments().isEmpty()) {
        return fail(QStringLiteral("unexpected argument '%1'; the console takes only options")
                        .arg(parser.positionalArguments().constFirst()));
    }
    if (parser.isSet(exitAfter)) {
        bool ok = false;
        options.exitAfterMs = parser.value(exitAfter).toInt(&ok);
        if (!ok || options.exitAfterMs < 0) {
            return fail(QStringLiteral("--exit-after needs a number of milliseconds, not '%1'")
                            .arg(parser.value(exitAfter)));
        }
    }
    options.scene = parser.value(scene);
    options.robotHost = parser.value(robotHost).trimmed();
    if (parser.isSet(robotHost) && options.robotHost.isEmpty()) {
        return fail(QStringLiteral("--robot-host is empty; give the UR's address"));
    }
    if (parser.isSet(robotPortOffset)) {
        bool ok = false;
        options.robotPortOffset = parser.value(robotPortOffset).toInt(&ok);
        if (!ok || options.robotPortOffset < 0 || options.robotPortOffset > 65535 - 63352) {
            return fail(QStringLiteral("--robot-port-offset takes a number from 0 to %1, not '%2'")
                            .arg(65535 - 63352)
                            .arg(parser.value(robotPortOffset)));
        }
        if (options.robotHost.isEmpty()) {
            return fail(QStringLiteral("--robot-port-offset needs --robot-host"));
        }
    }
    if (parser.isSet(language)) {
        options.language = parser.value(language);
        if (options.language != QLatin1String("en") && options.language != QLatin1String("zh_CN")) {
            return fail(QStringLiteral("--language '%1' is not available; use en or zh_CN")
                            .arg(options.language));
        }
    }
    return std::nullopt;
}

} // namespace

int main(int argc, char** argv) {
    ConsoleOptions options;
    if (const auto code = parseOptions(argc, argv, options)) {
        return *code;
    }

    // The simulated camera renders through EGL on other threads; Qt's GLX integration for the
    // 3D view would keep that EGL context from being made current (EGL_BAD_ACCESS with Mesa),
    // so Qt uses EGL on X11 too unless the user chose otherwise.
    if (!qEnvironmentVariableIsSet("QT_XCB_GL_INTEGRATION")) {
        qputenv("QT_XCB_GL_INTEGRATION", "xcb_egl");
    }
    QApplication app(argc, argv);
    QApplication::setApplicationName(QStringLiteral("explorevlm"));
    QApplication::setApplicationDisplayName(QStringLiteral("ExploreVLM Console"));
    QApplication::setOrganizationName(QStringLiteral("ExploreVLM"));
    QApplication::setApplicationVersion(QStringLiteral(EVLM_VERSION));

    QSettings store;
    evlm::widgets::ConsoleSettings settings = evlm::widgets::ConsoleSettings::load(store);
    if (!options.scene.isEmpty()) {
        settings.rig.scene = options.scene.toStdString();
    }
    if (!options.robotHost.isEmpty()) { // for this start only; Settings keep their own
        settings.rig.robot = "ur";
        settings.rig.robotAddress = options.robotHost.toStdString();
        settings.rig.robotPortOffset = options.robotPortOffset;
    }
    const QString languageCode = !options.language.isEmpty() ? options.language : settings.language;
    const QLocale locale = languageCode.isEmpty() ? QLocale::system() : QLocale(languageCode);
    QApplication::setDesktopFileName(QStringLiteral("explorevlm"));
    QApplication::setWindowIcon(QIcon(QStringLiteral(":/icons/explorevlm.svg")));
    // An installed console reads its translations from share/explorevlm/translations (a
    // translator may drop a newer .qm there); the ones built into the program are the fallback.
    QTranslator translator;
    if (locale.language() != QLocale::English) {
        const QString installed = QString::fromStdString(evlm::installedDataDir());
        for (const QString& dir :
             {installed + QStringLiteral("/translations"), QStringLiteral(":/i18n")}) {
            if ((dir.startsWith(QLatin1Char(':')) || !installed.isEmpty()) &&
                translator.load(locale, QStringLiteral("explorevlm"), QStringLiteral("_"), dir)) {
                QApplication::installTranslator(&translator);
                break;
            }
        }
    }

    evlm::widgets::MainWindow window;
    std::unique_ptr<evlm::console::ConsoleSession> session;
    try {
        session = std::make_unique<evlm::console::ConsoleSession>(window, settings);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "explorevlm: %s\n", e.what());
        window.showError(QCoreApplication::translate("main",
                                                     "The simulated world could not start: %1. Run "
                                                     "scripts/setup.sh to install what it needs.")
                             .arg(QString::fromUtf8(e.what())));
    }
    if (session && !settings.backends.usesVlm()) {
        window.showHint(
            QCoreApplication::translate(
                "main", "Running with the offline backends (geometric perception, symbolic "
                        "planner, graph validator). To use GPT-4o, vLLM or Ollama, open File › "
                        "Settings and choose a VLM for each module. Press Run (Ctrl+R) to start "
                        "the scene's goal in approval mode."),
            QCoreApplication::translate("main", "Open settings"),
            [&window] { emit window.settingsRequested(); });
    }
    window.show();
    if (options.exitAfterMs >= 0) {
        QTimer::singleShot(options.exitAfterMs, &app, &QApplication::quit);
    }
    return QApplication::exec();
}
