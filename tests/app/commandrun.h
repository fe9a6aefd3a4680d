#pragma once

// Shared by the tests that run the real executables: a command run to its end, with its exit
// code and what it printed, under a limit that allows for a sanitizer build.

#include <QProcess>
#include <QProcessEnvironment>
#include <QString>
#include <QStringList>

namespace evlm::test {

struct Run {
    int exitCode = -1;
    QString out;
    QString err;
};

/// How long a command may take: a minute, five under a sanitizer (scripts/test.sh raises
/// QtTest's own limit for those builds, which run several times slower).
inline int commandTimeoutMs() {
    return qEnvironmentVariableIsSet("QTEST_FUNCTION_TIMEOUT") ? 300000 : 60000;
}

/// `timeoutMs` 0: commandTimeoutMs(); a command that moves an arm in real time may need more.
inline Run run(const QString& program, const QStringList& args,
               const QProcessEnvironment& env = QProcessEnvironment::systemEnvironment(),
               int timeoutMs = 0) {
    QProcess p;
    p.setProcessEnvironment(env);
    p.start(program, args);
    if (!p.waitForFinished(timeoutMs > 0 ? timeoutMs : commandTimeoutMs())) {
        p.kill();
        p.waitForFinished();
        return {-1, {}, QStringLiteral("timed out")};
    }
    return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1,
            QString::fromUtf8(p.readAllStandardOutput()),
            QString::fromUtf8(p.readAllStandardError())};
}

} // namespace evlm::test
