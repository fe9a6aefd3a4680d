#pragma once

// The headless runner's subcommands. Each takes its own arguments (after the command name) and
// returns the process exit code.

#include <QStringList>

namespace evlm::cli {

/// Exit codes shared by every subcommand.
enum ExitCode {
    ExitOk = 0,
    ExitFindings = 1, ///< the command ran and found problems (verify: the plan breaks a rule)
    ExitUsage = 2,    ///< a wrong flag or a missing argument
    ExitInput = 3,    ///< an input file is missing or malformed
};

struct Command {
    const char* name;
    const char* summary;
    int (*run)(const QStringList& arguments); ///< arguments[0] is "explorevlm-cli <name>"
};

/// Every subcommand, in the order the help lists them.
const QList<Command>& commands();

int runVerify(const QStringList& arguments);
int runScenes(const QStringList& arguments);
int runRender(const QStringList& arguments);
int runBenchSim(const QStringList& arguments);
int runRun(const QStringList& arguments);
int runBenchEngine(const QStringList& arguments);

// Shared by the subcommands: messages in one format, with the exit code they return.
int usageError(const QString& command, const QString& message);
int inputError(const QString& command, const QString& message);

} // namespace evlm::cli
