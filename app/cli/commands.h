#pragma once

// The headless runner's subcommands. Each takes its own arguments (after the command name) and
// returns the process exit code.

#include <QCommandLineOption>
#include <QCommandLineParser>
#include <QStringList>

#include <initializer_list>
#include <memory>
#include <optional>
#include <string>

namespace evlm::robot {
class Rig;
} // namespace evlm::robot
namespace evlm {
struct RigConfig;
}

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
int runBenchVlm(const QStringList& arguments);
int runUrEmulator(const QStringList& arguments);
int runBenchUr(const QStringList& arguments);
int runDetectServer(const QStringList& arguments);
int runCameras(const QStringList& arguments);
int runCalibrate(const QStringList& arguments);
int runBenchDetect(const QStringList& arguments);
int runBenchPerception(const QStringList& arguments);
int runBench(const QStringList& arguments);
int runImportBddl(const QStringList& arguments);

// Shared by the subcommands: messages in one format, with the exit code they return.
int usageError(const QString& command, const QString& message);
int inputError(const QString& command, const QString& message);

/// Adds --help, parses, prints the help when asked, and refuses stray arguments and missing
/// required options. Returns the exit code when the command should end here.
/// Refuses a flag given twice, unless it is among `repeatable`, and an empty value of a
/// required one. Positional arguments are refused unless `positional`.
std::optional<int> parseCommand(QCommandLineParser& parser, const QStringList& arguments,
                                const QString& name,
                                std::initializer_list<const QCommandLineOption*> required = {},
                                const QStringList& repeatable = {}, bool positional = false);

/// A scene given as a file, or as the name of a shipped scene ("task5_fruit_drawer").
std::string scenePath(const QString& value);

/// The flags of the commands that drive a rig (--robot, --camera, --detector), mapped onto
/// robot::RigConfig here and nowhere else.
struct RigFlags {
    RigFlags();
    QCommandLineOption robot;
    QCommandLineOption robotHost;
    QCommandLineOption robotPortOffset;
    QCommandLineOption robotSpeed;
    QCommandLineOption robotPowerOn;
    QCommandLineOption robotSilenceLimit;
    QCommandLineOption robotWatchdog;
    QCommandLineOption camera;
    QCommandLineOption cameraDevice;
    QCommandLineOption calibration;
    QCommandLineOption detector;
    QCommandLineOption detectorUrl;
    QCommandLineOption detectorModel;
    QCommandLineOption detectorGrounding;
    QCommandLineOption detectorKeyEnv;
    QCommandLineOption boxThreshold;
    QCommandLineOption textThreshold;
    QCommandLineOption perceptionNoise;
    void addTo(QCommandLineParser& parser) const;
    /// Sets the kinds of `config` from the flags; the exit code of a usage error when one names
    /// a kind this build cannot drive.
    std::optional<int> read(const QCommandLineParser& parser, const QString& command,
                            RigConfig& config) const;
};

/// --failure-profile: which failures the simulator injects (paper, lab, harsh or a file).
QCommandLineOption failureProfileOption();
/// Reads --failure-profile into `profile` (a file is parsed here, so a broken one ends the
/// command before any trial); the exit code of the error otherwise.
std::optional<int> readFailureProfileFlag(const QCommandLineParser& parser,
                                          const QCommandLineOption& option, const QString& command,
                                          std::string& profile);

/// robot::makeRig for a command: null with `exitCode` set (and the reason on stderr) when the
/// description cannot be built (3) or the simulated camera finds no OpenGL (4).
std::unique_ptr<robot::Rig> buildRig(const QString& command, const RigConfig& config,
                                     int& exitCode);

} // namespace evlm::cli
