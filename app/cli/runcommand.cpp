// run: the closed loop on a simulated scene, headless, for one or many seeded trials. The true
// state of the simulated world judges success after each trial, and nothing else reads it.

#include "app/cli/commands.h"
#include "app/cli/trials.h"
#include "app/cli/vlmflags.h"
#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "engine/modulestack.h"
#include "engine/session/sessionwriter.h"
#include "engine/taskloop.h"
#include "engine/utf8.h"
#include "engine/vlm/replaybackend.h"
#include "robot/rig.h"
#include "robot/sim/renderer.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedcamera.h"

#include <QCommandLineParser>
#include <QDir>
#include <QFileInfo>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>

namespace evlm::cli {

namespace {

/// Prints each step as it happens.
class Printer : public LoopObserver {
public:
    void onExecuted(const StepRecord& r) override {
        std::printf("  %2d. %-9s %-44s", r.index, std::string(nameOf(r.stage)).c_str(),
                    toText(r.step).c_str());
        const std::string injected = !r.result.injectedFailure ? std::string()
                                     : r.result.injectedKind.empty()
                                         ? std::string(" [injected failure]")
                                         : " [injected " + r.result.injectedKind + "]";
        if (r.feedback) {
            std::printf(" %s%s%s\n", std::string(nameOf(r.feedback->verdict)).c_str(),
                        r.feedback->reason
                            ? (" (" + std::string(nameOf(*r.feedback->reason)) + ")").c_str()
                            : "",
                        injected.c_str());
        } else {
            std::printf(" %s%s\n", std::string(nameOf(r.result.outcome)).c_str(), injected.c_str());
        }
        if (!r.result.contactDetail.empty()) {
            std::printf("      contact (true state): %s\n", r.result.contactDetail.c_str());
        }
        if (!r.result.injectedDetail.empty()) {
            std::printf("      injected: %s\n", r.result.injectedDetail.c_str());
        }
        // What the digital twin foresaw, when it foresaw trouble or got it wrong.
        if (r.twin && (!r.twin->clear() || (r.twinMatched && !*r.twinMatched))) {
            for (const std::string& p : r.twin->problems()) {
                std::printf("      twin: %s\n", p.c_str());
            }
            if (r.twinMatched && !*r.twinMatched) {
                std::printf("      twin: foresaw %s, and it %s\n",
                            r.twin->succeeds ? "success" : "failure",
                            r.twin->succeeds ? "failed" : "worked");
            }
        }
    }
};

/// The run command's own options (the rig's and the VLM's come from RigFlags and VlmFlags).
struct RunOptions {
    QCommandLineOption scene{QStringLiteral("scene"),
                             QStringLiteral("A scene file, or a shipped scene's name."),
                             QStringLiteral("file")};
    QCommandLineOption goal{QStringLiteral("goal"),
                            QStringLiteral("The goal (default: the scene's own). The offline "
                                           "planner takes the scene's goal text or a formal "
                                           "goal."),
                            QStringLiteral("text")};
    QCommandLineOption trials{QStringLiteral("trials"), QStringLiteral("Trials (default 1)."),
                              QStringLiteral("n"), QStringLiteral("1")};
    QCommandLineOption seed{QStringLiteral("seed"),
                            QStringLiteral("Seed of the first trial (default 1); trial i uses "
                                           "seed + i."),
                            QStringLiteral("s"), QStringLiteral("1")};
    QCommandLineOption failureRate{
        QStringLiteral("failure-rate"),
        QStringLiteral("Probability that a GRASP or OPEN fails (default 0.5, as in the paper)."),
        QStringLiteral("p"), QStringLiteral("0.5")};
    QCommandLineOption ablation{
        QStringLiteral("ablation"),
        QStringLiteral("none (default), no-graph, no-dual-stage or no-validator (the paper's "
                       "Table II: no per-step feedback, no new look until the plan has run, no "
                       "new plan after it), or no-validator-replan (as no-validator, but it looks "
                       "again and plans again when a plan has run)."),
        QStringLiteral("name"), QStringLiteral("none")};
    QCommandLineOption replan{QStringLiteral("replan"),
                              QStringLiteral("every-step (default, Algorithm 1) or on-change."),
                              QStringLiteral("policy"), QStringLiteral("every-step")};
    QCommandLineOption maxSteps{QStringLiteral("max-steps"),
                                QStringLiteral("Step limit per trial (default 40)."),
                                QStringLiteral("k"), QStringLiteral("40")};
    QCommandLineOption giveUp{
        QStringLiteral("give-up-after"),
        QStringLiteral("The offline planner gives up (outcome gave_up) when one step fails this "
                       "many times in a row; 0 never (default %1).")
            .arg(kDefaultMaxRepeatedFailures),
        QStringLiteral("n"), QString::number(kDefaultMaxRepeatedFailures)};
    QCommandLineOption json{QStringLiteral("json"),
                            QStringLiteral("Also write the results to this JSON file."),
                            QStringLiteral("file")};
    QCommandLineOption session{QStringLiteral("session"),
                               QStringLiteral("Record each trial's session under this folder."),
                               QStringLiteral("dir")};
    QCommandLineOption quiet{QStringLiteral("quiet"), QStringLiteral("Print only the summary.")};
    QCommandLineOption noTwin{
        QStringLiteral("no-twin"),
        QStringLiteral("Do not preview steps on the digital twin. By default every step is "
                       "played first on a twin built from the perceived scene graph (inverse "
                       "kinematics, collisions of the arm and the held object); the summary and "
                       "the JSON count how often it foretold what happened.")};
    QCommandLineOption failureProfile = failureProfileOption();

    void addTo(QCommandLineParser& parser) const {
        parser.addOptions({scene, goal, trials, seed, failureRate, failureProfile, ablation, replan,
                           maxSteps, giveUp, json, session, quiet, noTwin});
    }
};

/// What the run command was asked for, its flags read and checked.
struct RunSettings {
    int trials = 1;
    qulonglong firstSeed = 1;
    double rate = 0.5;
    int giveUpAfter = kDefaultMaxRepeatedFailures;
    int stepLimit = 40;
    QString ablation;
    QString replan;
};

/// The run command's own flags into `s`; the exit code of a usage error, or nullopt.
std::optional<int> readRunSettings(const QCommandLineParser& parser, const RunOptions& o,
                                   const VlmFlags& vlmFlags, const QString& name, RunSettings& s) {
    bool ok = false;
    s.trials = parser.value(o.trials).toInt(&ok);
    if (!ok || s.trials < 1) {
        return usageError(name, QStringLiteral("--trials takes a positive whole number, not '%1'")
                                    .arg(parser.value(o.trials)));
    }
    s.firstSeed = parser.value(o.seed).toULongLong(&ok);
    if (!ok) {
        return usageError(
            name,
            QStringLiteral("--seed takes a whole number, not '%1'").arg(parser.value(o.seed)));
    }
    if (s.firstSeed >
        std::numeric_limits<qulonglong>::max() - static_cast<qulonglong>(s.trials - 1)) {
        return usageError(name, QStringLiteral("--seed %1 with %2 trials runs past the largest "
                                               "seed (%3); choose a smaller one")
                                    .arg(s.firstSeed)
                                    .arg(s.trials)
                                    .arg(std::numeric_limits<qulonglong>::max()));
    }
    s.rate = parser.value(o.failureRate).toDouble(&ok);
    if (!ok || !(s.rate >= 0 && s.rate <= 1)) { // written so that nan is refused too
        return usageError(name, QStringLiteral("--failure-rate takes a probability from 0 to 1, "
                                               "not '%1'")
                                    .arg(parser.value(o.failureRate)));
    }
    s.giveUpAfter = parser.value(o.giveUp).toInt(&ok);
    if (!ok || s.giveUpAfter < 0 || s.giveUpAfter > 10000) {
        return usageError(name, QStringLiteral("--give-up-after takes a whole number 0..10000 "
                                               "(0: never give up), not '%1'")
                                    .arg(parser.value(o.giveUp)));
    }
    s.stepLimit = parser.value(o.maxSteps).toInt(&ok);
    if (!ok || s.stepLimit < 1) {
        return usageError(name, QStringLiteral("--max-steps takes a positive whole number, not "
                                               "'%1'")
                                    .arg(parser.value(o.maxSteps)));
    }
    s.ablation = parser.value(o.ablation);
    if (std::find(ablationNames().begin(), ablationNames().end(), s.ablation.toStdString()) ==
        ablationNames().end()) {
        return usageError(name, QStringLiteral("--ablation '%1' is unknown; use none, no-graph, "
                                               "no-dual-stage, no-validator or "
                                               "no-validator-replan")
                                    .arg(s.ablation));
    }
    s.replan = parser.value(o.replan);
    if (s.replan != QLatin1String("every-step") && s.replan != QLatin1String("on-change")) {
        return usageError(name, QStringLiteral("--replan '%1' is unknown; use every-step or "
                                               "on-change")
                                    .arg(s.replan));
    }
    // A baseline has no ablations: said before anything asks for a VLM's key.
    if (const auto p = plannerBackendFromString(parser.value(vlmFlags.planner).toStdString());
        p && (*p == PlannerBackend::Vila || *p == PlannerBackend::ReplanVlm) &&
        s.ablation != QLatin1String("none")) {
        return usageError(name, QStringLiteral("--ablation applies to ExploreVLM's planner, not to "
                                               "the %1 baseline")
                                    .arg(parser.value(vlmFlags.planner)));
    }
    return std::nullopt;
}

/// The rig's flags, with the scene, the seed and the simulated arm's failures; the exit code of
/// a usage error, or nullopt.
std::optional<int> readRunRig(const QCommandLineParser& parser, const RunOptions& o,
                              const RigFlags& rigFlags, const QString& name, const RunSettings& s,
                              robot::RigConfig& rig) {
    if (const auto code = rigFlags.read(parser, name, rig)) {
        return code;
    }
    rig.scene = parser.value(o.scene).toStdString();
    // The simulated arm injects the failures; an emulated UR's are the emulator's own.
    if (rig.robot != "sim" && parser.isSet(o.failureRate)) {
        return usageError(name, QStringLiteral("--failure-rate is the simulated arm's; a UR's "
                                               "injected failures are set on the emulator "
                                               "(explorevlm-cli ur-emulator --failure-rate P)"));
    }
    if (rig.robot != "sim" && parser.isSet(o.failureProfile)) {
        return usageError(name, QStringLiteral("--failure-profile is the simulated arm's; a UR's "
                                               "injected failures are set on the emulator "
                                               "(explorevlm-cli ur-emulator --failure-profile "
                                               "lab)"));
    }
    if (const auto code =
            readFailureProfileFlag(parser, o.failureProfile, name, rig.failureProfile)) {
        return code;
    }
    rig.failureRate = s.rate;
    rig.seed = s.firstSeed;
    return std::nullopt;
}

/// The goal the trials pursue, checked against the offline planner, and the formal goal the
/// true state is judged by when one is given (in English only the scene's own goal can be
/// judged); the exit code of bad input, or nullopt.
std::optional<int> readRunGoal(const QCommandLineParser& parser, const RunOptions& o,
                               const QString& name, PlannerBackend planner, robot::Rig& rig,
                               std::string& goalText, std::optional<FormalGoal>& judged) {
    const sim::Scene& first = rig.simulation()->scene();
    goalText = parser.isSet(o.goal) ? parser.value(o.goal).toStdString() : first.goal;
    if (planner == PlannerBackend::Offline) {
        SymbolicPlanner probe(KnowledgeBase::builtIn(), {{first.goal, first.formalGoal}});
        try {
            probe.resolveGoal(goalText);
        } catch (const std::invalid_argument& e) {
            return inputError(name, QStringLiteral("--goal: %1").arg(QString::fromUtf8(e.what())));
        }
    }
    if (parser.isSet(o.goal) && goalText.find('(') != std::string::npos &&
        goalText.find_first_not_of(" \t\n") == goalText.find('(')) {
        try {
            judged = FormalGoal::parse(goalText, &KnowledgeBase::builtIn());
            rig.simulation()->judgeBy(*judged);
        } catch (const std::exception& e) {
            return inputError(name, QStringLiteral("--goal: %1").arg(QString::fromUtf8(e.what())));
        }
    }
    return std::nullopt;
}

/// What the trials add up to.
struct RunTally {
    int successes = 0;
    /// Trials where the system's own verdict and the true state disagree. A false success: the
    /// system says the goal is reached and it is not. A false failure: the goal holds, and the
    /// system did not say so (it gave up, ran out of steps, or stopped on an error).
    std::vector<int> falseSuccesses, falseFailures;
    double stepsTotal = 0;
    long plannerCalls = 0;
    long validatorCalls = 0;
    long vlmCalls = 0, promptTokens = 0, completionTokens = 0;
    TwinTally twin;
    nlohmann::json results = nlohmann::json::array();

    void add(const TrialResult& t, int trial) {
        const RunResult& r = t.run;
        successes += t.success() ? 1 : 0;
        if (t.claimed && !t.reached) {
            falseSuccesses.push_back(trial);
        } else if (!t.claimed && t.reached) {
            falseFailures.push_back(trial);
        }
        stepsTotal += r.steps;
        plannerCalls += r.plannerCalls;
        validatorCalls += r.validatorCalls;
        vlmCalls += t.vlmCalls;
        promptTokens += t.promptTokens;
        completionTokens += t.completionTokens;
        twin.previewed += r.twin.previewed;
        twin.matched += r.twin.matched;
        twin.missed += r.twin.missed;
        twin.falseAlarms += r.twin.falseAlarms;
        twin.errors += r.twin.errors;
        twin.unreachable += r.twin.unreachable;
        twin.collisions += r.twin.collisions;
    }
};

void printTrialEnd(const TrialResult& t) {
    const RunResult& r = t.run;
    for (const auto& [module, m] : t.perModule) {
        std::printf("  VLM %-10s %ld calls, %ld prompt and %ld completion tokens\n", module.c_str(),
                    m[0], m[1], m[2]);
    }
    std::printf("  -> %s: %s; goal %s in the true state (%d steps, %d planner and %d validator "
                "calls)%s\n\n",
                std::string(nameOf(r.outcome)).c_str(), r.message.c_str(),
                t.reached ? "reached" : "NOT reached", r.steps, r.plannerCalls, r.validatorCalls,
                t.claimed && !t.reached   ? "; a FALSE SUCCESS: the system claims a goal the true "
                                            "state does not hold"
                : !t.claimed && t.reached ? "; a false failure: the goal holds, the system did "
                                            "not say so"
                                          : "");
}

std::string trialList(const std::vector<int>& trials) {
    std::string out;
    for (int t : trials) {
        out += (out.empty() ? "" : ", ") + std::to_string(t);
    }
    return out.empty() ? std::string("none") : "trial " + out;
}

/// What every run prints at the end: the success rate and its interval, the false verdicts,
/// the twin's record and the VLM's calls and cost (returned).
double printRunSummary(const RunTally& t, const RunSettings& s, const std::string& sceneName,
                       bool simulatedArm, const VlmFlags::Choice& vlm) {
    const auto [lo, hi] = wilson(t.successes, s.trials);
    std::printf("%s: success %d/%d = %.0f %% (95 %% interval %.0f-%.0f %%), mean steps %.1f, "
                "planner calls %ld, validator calls %ld (failure rate %s, ablation %s, replan "
                "%s)\n",
                sceneName.c_str(), t.successes, s.trials, 100.0 * t.successes / s.trials, 100 * lo,
                100 * hi, t.stepsTotal / s.trials, t.plannerCalls, t.validatorCalls,
                simulatedArm ? QByteArray::number(s.rate, 'f', 2).constData() : "the emulator's",
                s.ablation.toUtf8().constData(), s.replan.toUtf8().constData());
    std::printf("  false successes: %s; false failures: %s\n", trialList(t.falseSuccesses).c_str(),
                trialList(t.falseFailures).c_str());
    const TwinTally& twin = t.twin;
    if (twin.previewed > 0) {
        std::printf("  twin: %d steps previewed, %d foretold (%.0f %%), %d failed where it foresaw "
                    "success, %d worked where it foresaw failure, %d unreachable, %d with a "
                    "collision, %d it could not play\n",
                    twin.previewed, twin.matched, 100.0 * twin.matched / twin.previewed,
                    twin.missed, twin.falseAlarms, twin.unreachable, twin.collisions, twin.errors);
    }
    const double cost = (static_cast<double>(t.promptTokens) * vlm.pricePrompt +
                         static_cast<double>(t.completionTokens) * vlm.priceCompletion) /
                        1e6;
    if (t.vlmCalls > 0) {
        std::printf("  VLM: %ld calls, %ld prompt and %ld completion tokens", t.vlmCalls,
                    t.promptTokens, t.completionTokens);
        if (vlm.pricePrompt > 0 || vlm.priceCompletion > 0) {
            std::printf(", USD %.4f (%.4f per trial)", cost, cost / s.trials);
        }
        std::printf("\n");
    }
    return cost;
}

/// The results file: the summary's figures and every trial's record.
bool writeRunJson(const std::string& path, const RunTally& t, const RunSettings& s,
                  const std::string& sceneName, const std::string& goalText, bool simulatedArm,
                  double cost) {
    const auto [lo, hi] = wilson(t.successes, s.trials);
    std::ofstream out(path);
    out << nlohmann::json{{"scene", sceneName},
                          {"goal", goalText},
                          {"failure_rate", simulatedArm ? nlohmann::json(s.rate) : nullptr},
                          {"ablation", s.ablation.toStdString()},
                          {"replan", s.replan.toStdString()},
                          {"successes", t.successes},
                          {"false_successes", t.falseSuccesses},
                          {"false_failures", t.falseFailures},
                          {"trials", s.trials},
                          {"interval95", {lo, hi}},
                          {"mean_steps", t.stepsTotal / s.trials},
                          {"planner_calls", t.plannerCalls},
                          {"validator_calls", t.validatorCalls},
                          {"vlm_calls", t.vlmCalls},
                          {"prompt_tokens", t.promptTokens},
                          {"completion_tokens", t.completionTokens},
                          {"cost_usd", cost},
                          {"twin", t.twin},
                          {"results", t.results}}
               .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
        << "\n";
    return static_cast<bool>(out);
}

} // namespace

int runRun(const QStringList& arguments) {
    const QString name = QStringLiteral("run");
    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "Runs the ExploreVLM closed loop on a simulated scene. Each module's backend is chosen on "
        "its own: offline (geometric perception, the symbolic dual-stage planner, the graph "
        "validator) or a VLM behind an OpenAI-compatible endpoint; the planner may also be one "
        "of the paper's baselines. Prints "
        "every step with its feedback, then the success rate with a 95 % interval (a trial "
        "succeeds when the simulator's true state holds the goal and the run itself ended in "
        "success), the mean number of steps and the module calls.\n"
        "Exit codes: 0 it ran (whatever the success rate), 2 usage error, 3 bad input, 4 no "
        "OpenGL."));
    const RunOptions o;
    const VlmFlags vlmFlags;
    const RigFlags rigFlags;
    rigFlags.addTo(parser);
    vlmFlags.addTo(parser);
    o.addTo(parser);
    if (const auto code = parseCommand(parser, arguments, name, {&o.scene})) {
        return *code;
    }
    RunSettings s;
    if (const auto code = readRunSettings(parser, o, vlmFlags, name, s)) {
        return *code;
    }
    VlmFlags::Choice vlm;
    if (const auto code = vlmFlags.read(parser, name, vlm)) {
        return *code;
    }
    robot::RigConfig rigConfig;
    if (const auto code = readRunRig(parser, o, rigFlags, name, s, rigConfig)) {
        return *code;
    }
    const bool simulatedArm = rigConfig.robot == "sim";
    // The first trial's rig, built here so that a scene it cannot load ends the command before
    // any trial starts.
    int code = ExitOk;
    std::unique_ptr<robot::Rig> rig = buildRig(name, rigConfig, code);
    if (!rig) {
        return code;
    }
    // Success is judged by the simulator's true state: a rig without one cannot be scored.
    if (!rig->simulation()) {
        return usageError(name, QStringLiteral("run scores trials by the simulator's true state; "
                                               "use the simulated robot and camera"));
    }
    const std::string sceneName = rig->simulation()->scene().name;
    std::string goalText;
    std::optional<FormalGoal> judged;
    if (const auto bad =
            readRunGoal(parser, o, name, vlm.backends.planner, *rig, goalText, judged)) {
        return *bad;
    }
    const bool print = !parser.isSet(o.quiet);
    RunTally tally;
    try {
        for (int trial = 0; trial < s.trials; ++trial) {
            rigConfig.seed = s.firstSeed + static_cast<qulonglong>(trial);
            if (!rig) {
                rig = robot::makeRig(rigConfig);
            }
            Printer printer;
            if (print) {
                std::printf("trial %d (seed %llu): %s\n", trial + 1,
                            static_cast<unsigned long long>(rigConfig.seed), goalText.c_str());
            }
            TrialSetup setup{.rig = rigConfig,
                             .choice = vlm.backends,
                             .ablation = s.ablation.toStdString(),
                             .replan = s.replan == QLatin1String("on-change")
                                           ? ReplanPolicy::OnChange
                                           : ReplanPolicy::EveryStep,
                             .maxSteps = s.stepLimit,
                             .giveUpAfter = s.giveUpAfter,
                             .graphFormat = vlm.format,
                             .endpoint = &vlm.endpoint,
                             .recorded = vlm.recorded.get(),
                             .goal = goalText,
                             .judged = judged ? &*judged : nullptr,
                             .observer = print ? &printer : nullptr,
                             .twin = !parser.isSet(o.noTwin)};
            if (parser.isSet(o.session)) {
                setup.sessionDir = QDir(parser.value(o.session))
                                       .filePath(QStringLiteral("trial_%1").arg(trial + 1))
                                       .toStdString();
            }
            const TrialResult t = runTrial(setup, rigConfig.seed, std::move(rig));
            tally.add(t, trial + 1);
            if (print) {
                printTrialEnd(t);
            }
            rig.reset();                // the next trial starts from the scene file again
            if (parser.isSet(o.json)) { // the per-trial record is for the results file only
                nlohmann::json record = trialJson(t, true);
                record["trial"] = trial + 1;
                tally.results.push_back(std::move(record));
            }
        }
    } catch (const sim::RenderError& e) {
        std::fprintf(stderr, "explorevlm-cli run: %s\n", e.what());
        return 4;
    } catch (const std::exception& e) {
        return inputError(name, QString::fromUtf8(e.what()));
    }
    const double cost = printRunSummary(tally, s, sceneName, simulatedArm, vlm);
    if (parser.isSet(o.json) && !writeRunJson(parser.value(o.json).toStdString(), tally, s,
                                              sceneName, goalText, simulatedArm, cost)) {
        return inputError(name, QStringLiteral("cannot write '%1'").arg(parser.value(o.json)));
    }
    return ExitOk;
}

} // namespace evlm::cli
