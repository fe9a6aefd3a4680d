// The headless runner: the same engine as the console, driven from the command line.

#include "app/cli/commands.h"

#include <QCoreApplication>
#include <QGuiApplication>

#include <cstdio>
#include <cstring>
#include <memory>

namespace {

void printUsage() {
    std::printf("Usage: explorevlm-cli <command> [options]\n\n"
                "The headless runner of ExploreVLM Console.\n\n"
                "Commands:\n");
    for (const auto& c : evlm::cli::commands()) {
        std::printf("  %-14s %s\n", c.name, c.summary);
    }
    std::printf("\nOptions:\n"
                "  -h, --help     Show this help and exit.\n"
                "  -v, --version  Show the version and exit.\n\n"
                "Run 'explorevlm-cli <command> --help' for a command's options.\n");
}

} // namespace

int main(int argc, char** argv) {
    // bench draws charts (fonts need a GUI application): offscreen, so no display is needed.
    const bool draws = argc > 1 && std::strcmp(argv[1], "bench") == 0;
    if (draws && qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) {
        qputenv("QT_QPA_PLATFORM", "offscreen");
    }
    std::unique_ptr<QCoreApplication> app = draws ? std::make_unique<QGuiApplication>(argc, argv)
                                                  : std::make_unique<QCoreApplication>(argc, argv);
    QCoreApplication::setApplicationName(QStringLiteral("explorevlm-cli"));
    QCoreApplication::setApplicationVersion(QStringLiteral(EVLM_VERSION));

    const QStringList args = QCoreApplication::arguments();
    if (args.size() < 2) {
        printUsage();
        std::fprintf(stderr, "\nexplorevlm-cli: name a command; try 'explorevlm-cli --help'.\n");
        return evlm::cli::ExitUsage;
    }
    const QString first = args.at(1);
    if (first == QLatin1String("-h") || first == QLatin1String("--help") ||
        first == QLatin1String("help")) {
        printUsage();
        return evlm::cli::ExitOk;
    }
    if (first == QLatin1String("-v") || first == QLatin1String("--version")) {
        std::printf("explorevlm-cli %s\n", EVLM_VERSION);
        return evlm::cli::ExitOk;
    }
    for (const auto& c : evlm::cli::commands()) {
        if (first == QLatin1String(c.name)) {
            QStringList rest = args.mid(1);
            rest[0] = QStringLiteral("explorevlm-cli ") + first;
            return c.run(rest);
        }
    }
    if (first.startsWith(QLatin1Char('-'))) {
        std::fprintf(stderr, "explorevlm-cli: unknown option '%s'.\n", qPrintable(first));
    } else {
        std::fprintf(stderr, "explorevlm-cli: unknown command '%s'.\n", qPrintable(first));
    }
    std::fprintf(stderr, "Try 'explorevlm-cli --help' for the commands.\n");
    return evlm::cli::ExitUsage;
}
