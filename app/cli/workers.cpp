#include "app/cli/workers.h"

#include <QCoreApplication>
#include <QProcess>

#include <cstdio>
#include <memory>
#include <vector>

namespace evlm::cli {

QStringList workerArguments(const QStringList& options, int j, int jobs, Shard own) {
    QStringList out;
    for (int i = 0; i < options.size(); ++i) {
        const QString& a = options[i];
        if (a == QLatin1String("--jobs") || a == QLatin1String("--shard")) {
            ++i; // and its value
            continue;
        }
        if (a.startsWith(QLatin1String("--jobs=")) || a.startsWith(QLatin1String("--shard=")) ||
            a == QLatin1String("--worker")) {
            continue;
        }
        out << a;
    }
    const int index = own.index + own.count * j;
    out << QStringLiteral("--shard") << QStringLiteral("%1/%2").arg(index).arg(own.count * jobs)
        << QStringLiteral("--worker");
    return out;
}

int runWorkers(const QStringList& command, const QStringList& options, int jobs, Shard own) {
    std::fflush(stdout); // what the caller printed comes before what the workers print
    std::vector<std::unique_ptr<QProcess>> workers;
    for (int j = 0; j < jobs; ++j) {
        auto p = std::make_unique<QProcess>();
        p->setProcessChannelMode(QProcess::ForwardedChannels);
        p->start(QCoreApplication::applicationFilePath(),
                 command + workerArguments(options, j, jobs, own));
        workers.push_back(std::move(p));
    }
    int failed = 0;
    for (int j = 0; j < jobs; ++j) {
        QProcess& p = *workers[static_cast<std::size_t>(j)];
        const bool started = p.waitForStarted(-1);
        const bool ended = started && p.waitForFinished(-1);
        const bool ok = ended && p.exitStatus() == QProcess::NormalExit && p.exitCode() == 0;
        if (!ok && failed == 0) {
            std::fprintf(
                stderr, "explorevlm-cli %s: worker %d of %d %s\n",
                qPrintable(command.join(QLatin1Char(' '))), j + 1, jobs,
                !started ? qPrintable(QStringLiteral("did not start: ") + p.errorString())
                : p.exitStatus() != QProcess::NormalExit
                    ? "crashed; its trials so far are kept, run the command again to "
                      "finish them"
                    : qPrintable(QStringLiteral("ended with exit code %1").arg(p.exitCode())));
            failed = !started || p.exitStatus() != QProcess::NormalExit ? 1 : p.exitCode();
        }
    }
    return failed;
}

} // namespace evlm::cli
