// The console's composition root: it parses the command line, builds the main window and, in
// later stages, the engine thread, the robot and the views, and wires them together.

#include "widgets/mainwindow.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QCoreApplication>
#include <QLibraryInfo>
#include <QLocale>
#include <QTimer>
#include <QTranslator>

#include <cstdio>
#include <optional>

namespace {

struct ConsoleOptions {
    int exitAfterMs = -1;
    QString language;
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
    parser.addOptions({help, version, language, exitAfter});

    auto fail = [](const QString& message) {
        std::fprintf(stderr, "explorevlm: %s\nTry 'explorevlm --help' for the options.\n",
                     qPrintable(message));
        return 2;
    };
    if (!parser.parse(QCoreApplication::arguments())) {
        return fail(parser.errorText());
    }
    if (parser.isSet(help)) {
        std::fputs(qPrintable(parser.helpText()), stdout);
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

    QApplication app(argc, argv);
    QApplication::setApplicationName(QStringLiteral("explorevlm"));
    QApplication::setApplicationDisplayName(QStringLiteral("ExploreVLM Console"));
    QApplication::setOrganizationName(QStringLiteral("ExploreVLM"));
    QApplication::setApplicationVersion(QStringLiteral(EVLM_VERSION));

    const QLocale locale =
        options.language.isEmpty() ? QLocale::system() : QLocale(options.language);
    QTranslator translator;
    if (locale.language() != QLocale::English &&
        translator.load(locale, QStringLiteral("explorevlm"), QStringLiteral("_"),
                        QStringLiteral(":/i18n"))) {
        QApplication::installTranslator(&translator);
    }

    evlm::widgets::MainWindow window;
    window.show();
    if (options.exitAfterMs >= 0) {
        QTimer::singleShot(options.exitAfterMs, &app, &QApplication::quit);
    }
    return QApplication::exec();
}
