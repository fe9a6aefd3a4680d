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
    const QCommandLineOption scene(QStringLiteral("scene"),
                                   QStringLiteral("A scene file, or a shipped scene's name."),
                                   QStringLiteral("file"));
    const QCommandLineOption goal(QStringLiteral("goal"),
                                  QStringLiteral("The goal (default: the scene's own). The "
                                                 "offline planner takes the scene's goal text or "
                                                 "a formal goal."),
                                  QStringLiteral("text"));
    const QCommandLineOption trials(QStringLiteral("trials"), QStringLiteral("Trials (default 1)."),
                                    QStringLiteral("n"), QStringLiteral("1"));
    const QCommandLineOption seed(QStringLiteral("seed"),
                                  QStringLiteral("Seed of the first trial (default 1); trial i "
                                                 "uses seed + i."),
                                  QStringLiteral("s"), QStringLiteral("1"));
    const QCommandLineOption failureRate(
        QStringLiteral("failure-rate"),
        QStringLiteral("Probability that a GRASP or OPEN fails (default 0.5, as in the paper)."),
        QStringLiteral("p"), QStringLiteral("0.5"));
    const QCommandLineOption ablation(
        QStringLiteral("ablation"),
        QStringLiteral("none (default), no-graph, no-dual-stage or no-validator (the paper's "
                       "Table II: no per-step feedback, no new look until the plan has run, no "
                       "new plan after it), or no-validator-replan (as no-validator, but it looks "
                       "again and plans again when a plan has run)."),
        QStringLiteral("name"), QStringLiteral("none"));
    const QCommandLineOption replan(QStringLiteral("replan"),
                                    QStringLiteral("every-step (default, Algorithm 1) or "
                                                   "on-change."),
                                    QStringLiteral("policy"), QStringLiteral("every-step"));
    const QCommandLineOption maxSteps(QStringLiteral("max-steps"),
                                      QStringLiteral("Step limit per trial (default 40)."),
                                      QStringLiteral("k"), QStringLiteral("40"));
    const QCommandLineOption giveUp(
        QStringLiteral("give-up-after"),
        QStringLiteral("The offline planner gives up (outcome gave_up) when one step fails this "
                       "many times in a row; 0 never (default %1).")
            .arg(kDefaultMaxRepeatedFailures),
        QStringLiteral("n"), QString::number(kDefaultMaxRepeatedFailures));
    const QCommandLineOption json(QStringLiteral("json"),
                                  QStringLiteral("Also write the results to this JSON file."),
                                  QStringLiteral("file"));
    const QCommandLineOption session(QStringLiteral("session"),
                                     QStringLiteral("Record each trial's session under this "
                                                    "folder."),
                                     QStringLiteral("dir"));
    const QCommandLineOption quiet(QStringLiteral("quiet"),
                                   QStringLiteral("Print only the summary."));
    const QCommandLineOption noTwin(
        QStringLiteral("no-twin"),
        QStringLiteral("Do not preview steps on the digital twin. By default every step is "
                       "played first on a twin built from the perceived scene graph (inverse "
                       "kinematics, collisions of the arm and the held object); the summary and "
                       "the JSON count how often it foretold what happened."));
    const QCommandLineOption failureProfile = failureProfileOption();
    const VlmFlags vlmFlags;
    const RigFlags rigFlags;
    rigFlags.addTo(parser);
    vlmFlags.addTo(parser);
    parser.addOptions({scene, goal, trials, seed, failureRate, failureProfile, ablation, replan,
                       maxSteps, giveUp, json, session, quiet, noTwin});
    if (const auto code = parseCommand(parser, arguments, name, {&scene})) {
        return *code;
    }
    bool ok = false;
    const int trialCount = parser.value(trials).toInt(&ok);
    if (!ok || trialCount < 1) {
        return usageError(name, QStringLiteral("--trials takes a positive whole number, not '%1'")
                                    .arg(parser.value(trials)));
    }
    const qulonglong firstSeed = parser.value(seed).toULongLong(&ok);
    if (!ok) {
        return usageError(
            name, QStringLiteral("--seed takes a whole number, not '%1'").arg(parser.value(seed)));
    }
    if (firstSeed >
        std::numeric_limits<qulonglong>::max() - static_cast<qulonglong>(trialCount - 1)) {
        return usageError(name, QStringLiteral("--seed %1 with %2 trials runs past the largest "
                                               "seed (%3); choose a smaller one")
                                    .arg(firstSeed)
                                    .arg(trialCount)
                                    .arg(std::numeric_limits<qulonglong>::max()));
    }
    const double rate = parser.value(failureRate).toDouble(&ok);
    if (!ok || !(rate >= 0 && rate <= 1)) { // written so that nan is refused too
        return usageError(name, QStringLiteral("--failure-rate takes a probability from 0 to 1, "
                                               "not '%1'")
                                    .arg(parser.value(failureRate)));
    }
    const int giveUpAfter = parser.value(giveUp).toInt(&ok);
    if (!ok || giveUpAfter < 0 || giveUpAfter > 10000) {
        return usageError(name, QStringLiteral("--give-up-after takes a whole number 0..10000 "
                                               "(0: never give up), not '%1'")
                                    .arg(parser.value(giveUp)));
    }
    const int stepLimit = parser.value(maxSteps).toInt(&ok);
    if (!ok || stepLimit < 1) {
        return usageError(name, QStringLiteral("--max-steps takes a positive whole number, not "
                                               "'%1'")
                                    .arg(parser.value(maxSteps)));
    }
    const QString ablationName = parser.value(ablation);
    if (std::find(ablationNames().begin(), ablationNames().end(), ablationName.toStdString()) ==
        ablationNames().end()) {
        return usageError(name, QStringLiteral("--ablation '%1' is unknown; use none, no-graph, "
                                               "no-dual-stage, no-validator or "
                                               "no-validator-replan")
                                    .arg(ablationName));
    }
    const QString replanName = parser.value(replan);
    if (replanName != QLatin1String("every-step") && replanName != QLatin1String("on-change")) {
        return usageError(name, QStringLiteral("--replan '%1' is unknown; use every-step or "
                                               "on-change")
                                    .arg(replanName));
    }
    // A baseline has no ablations: said before anything asks for a VLM's key.
    if (const auto p = plannerBackendFromString(parser.value(vlmFlags.planner).toStdString());
        p && (*p == PlannerBackend::Vila || *p == PlannerBackend::ReplanVlm) &&
        ablationName != QLatin1String("none")) {
        return usageError(name, QStringLiteral("--ablation applies to ExploreVLM's planner, not to "
                                               "the %1 baseline")
                                    .arg(parser.value(vlmFlags.planner)));
    }
    VlmFlags::Choice vlm;
    if (const auto code = vlmFlags.read(parser, name, vlm)) {
        return *code;
    }
    const BackendChoice& choice = vlm.backends;
    robot::RigConfig rigConfig;
    if (const auto code = rigFlags.read(parser, name, rigConfig)) {
        return *code;
    }
    rigConfig.scene = parser.value(scene).toStdString();
    // The simulated arm injects the failures; an emulated UR's are the emulator's own.
    const bool simulatedArm = rigConfig.robot == "sim";
    if (!simulatedArm && parser.isSet(failureRate)) {
        return usageError(name, QStringLiteral("--failure-rate is the simulated arm's; a UR's "
                                               "injected failures are set on the emulator "
                                               "(explorevlm-cli ur-emulator --failure-rate P)"));
    }
    if (!simulatedArm && parser.isSet(failureProfile)) {
        return usageError(name, QStringLiteral("--failure-profile is the simulated arm's; a UR's "
                                               "injected failures are set on the emulator "
                                               "(explorevlm-cli ur-emulator --failure-profile "
                                               "lab)"));
    }
    if (const auto code =
            readFailureProfileFlag(parser, failureProfile, name, rigConfig.failureProfile)) {
        return *code;
    }
    rigConfig.failureRate = rate;
    rigConfig.seed = firstSeed;
    const std::string file = robot::scenePath(rigConfig.scene);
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
    const sim::Scene& first = rig->simulation()->scene();
    const std::string sceneName = first.name;
    const std::string goalText = parser.isSet(goal) ? parser.value(goal).toStdString() : first.goal;
    if (choice.planner == PlannerBackend::Offline) {
        SymbolicPlanner probe(KnowledgeBase::builtIn(), {{first.goal, first.formalGoal}});
        try {
            probe.resolveGoal(goalText);
        } catch (const std::invalid_argument& e) {
            return inputError(name, QStringLiteral("--goal: %1").arg(QString::fromUtf8(e.what())));
        }
    }
    // A goal of one's own in the formal form is what the true state is judged by; in English
    // only the scene's own goal can be judged.
    std::optional<FormalGoal> judged;
    if (parser.isSet(goal) && goalText.find('(') != std::string::npos &&
        goalText.find_first_not_of(" \t\n") == goalText.find('(')) {
        try {
            judged = FormalGoal::parse(goalText, &KnowledgeBase::builtIn());
            rig->simulation()->judgeBy(*judged);
        } catch (const std::exception& e) {
            return inputError(name, QStringLiteral("--goal: %1").arg(QString::fromUtf8(e.what())));
        }
    }

    const bool print = !parser.isSet(quiet);
    nlohmann::json results = nlohmann::json::array();
    int successes = 0;
    // Trials where the system's own verdict and the true state disagree.
    std::vector<int> falseSuccesses, falseFailures;
    double stepsTotal = 0;
    long plannerCalls = 0;
    long validatorCalls = 0;
    long vlmCalls = 0, promptTokens = 0, completionTokens = 0;
    TwinTally twin;
    try {
        for (int trial = 0; trial < trialCount; ++trial) {
            rigConfig.seed = firstSeed + static_cast<qulonglong>(trial);
            if (!rig) {
                rig = robot::makeRig(rigConfig);
            }
            Printer printer;
            if (print) {
                std::printf("trial %d (seed %llu): %s\n", trial + 1,
                            static_cast<unsigned long long>(rigConfig.seed), goalText.c_str());
            }
            TrialSetup setup;
            setup.rig = rigConfig;
            setup.choice = choice;
            setup.ablation = ablationName.toStdString();
            setup.replan = replanName == QLatin1String("on-change") ? ReplanPolicy::OnChange
                                                                    : ReplanPolicy::EveryStep;
            setup.maxSteps = stepLimit;
            setup.giveUpAfter = giveUpAfter;
            setup.graphFormat = vlm.format;
            setup.endpoint = &vlm.endpoint;
            setup.recorded = vlm.recorded.get();
            setup.goal = goalText;
            setup.judged = judged ? &*judged : nullptr;
            setup.observer = print ? &printer : nullptr;
            setup.twin = !parser.isSet(noTwin);
            if (parser.isSet(session)) {
                setup.sessionDir = QDir(parser.value(session))
                                       .filePath(QStringLiteral("trial_%1").arg(trial + 1))
                                       .toStdString();
            }
            const TrialResult t = runTrial(setup, rigConfig.seed, std::move(rig));
            const RunResult& r = t.run;
            const bool reached = t.reached;
            const bool claimed = t.claimed;
            successes += t.success() ? 1 : 0;
            // A false success: the system says the goal is reached and it is not. A false
            // failure: the goal holds, and the system did not say so (it gave up, ran out of
            // steps, or stopped on an error).
            if (claimed && !reached) {
                falseSuccesses.push_back(trial + 1);
            } else if (!claimed && reached) {
                falseFailures.push_back(trial + 1);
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
            if (print) {
                for (const auto& [module, m] : t.perModule) {
                    std::printf("  VLM %-10s %ld calls, %ld prompt and %ld completion tokens\n",
                                module.c_str(), m[0], m[1], m[2]);
                }
            }
            if (print) {
                std::printf("  -> %s: %s; goal %s in the true state (%d steps, %d planner and %d "
                            "validator calls)%s\n\n",
                            std::string(nameOf(r.outcome)).c_str(), r.message.c_str(),
                            reached ? "reached" : "NOT reached", r.steps, r.plannerCalls,
                            r.validatorCalls,
                            claimed && !reached ? "; a FALSE SUCCESS: the system claims a goal the "
                                                  "true state does not hold"
                            : !claimed && reached ? "; a false failure: the goal holds, the system "
                                                    "did not say so"
                                                  : "");
            }
            rig.reset(); // the next trial starts from the scene file again
            if (!parser.isSet(json)) {
                continue; // the per-trial record is for the results file only: it is not kept
            }
            nlohmann::json record = trialJson(t, true);
            record["trial"] = trial + 1;
            results.push_back(std::move(record));
        }
    } catch (const sim::RenderError& e) {
        std::fprintf(stderr, "explorevlm-cli run: %s\n", e.what());
        return 4;
    } catch (const std::exception& e) {
        return inputError(name, QString::fromUtf8(e.what()));
    }
    const auto [lo, hi] = wilson(successes, trialCount);
    std::printf("%s: success %d/%d = %.0f %% (95 %% interval %.0f-%.0f %%), mean steps %.1f, "
                "planner calls %ld, validator calls %ld (failure rate %s, ablation %s, replan "
                "%s)\n",
                sceneName.c_str(), successes, trialCount, 100.0 * successes / trialCount, 100 * lo,
                100 * hi, stepsTotal / trialCount, plannerCalls, validatorCalls,
                simulatedArm ? QByteArray::number(rate, 'f', 2).constData() : "the emulator's",
                ablationName.toUtf8().constData(), replanName.toUtf8().constData());
    const auto trialList = [](const std::vector<int>& trials) {
        std::string out;
        for (int t : trials) {
            out += (out.empty() ? "" : ", ") + std::to_string(t);
        }
        return out.empty() ? std::string("none") : "trial " + out;
    };
    std::printf("  false successes: %s; false failures: %s\n", trialList(falseSuccesses).c_str(),
                trialList(falseFailures).c_str());
    if (twin.previewed > 0) {
        std::printf("  twin: %d steps previewed, %d foretold (%.0f %%), %d failed where it foresaw "
                    "success, %d worked where it foresaw failure, %d unreachable, %d with a "
                    "collision, %d it could not play\n",
                    twin.previewed, twin.matched, 100.0 * twin.matched / twin.previewed,
                    twin.missed, twin.falseAlarms, twin.unreachable, twin.collisions, twin.errors);
    }
    const double cost = (static_cast<double>(promptTokens) * vlm.pricePrompt +
                         static_cast<double>(completionTokens) * vlm.priceCompletion) /
                        1e6;
    if (vlmCalls > 0) {
        std::printf("  VLM: %ld calls, %ld prompt and %ld completion tokens", vlmCalls,
                    promptTokens, completionTokens);
        if (vlm.pricePrompt > 0 || vlm.priceCompletion > 0) {
            std::printf(", USD %.4f (%.4f per trial)", cost, cost / trialCount);
        }
        std::printf("\n");
    }
    if (parser.isSet(json)) {
        std::ofstream out(parser.value(json).toStdString());
        out << nlohmann::json{{"scene", sceneName},
                              {"goal", goalText},
                              {"failure_rate", simulatedArm ? nlohmann::json(rate) : nullptr},
                              {"ablation", ablationName.toStdString()},
                              {"replan", replanName.toStdString()},
                              {"successes", successes},
                              {"false_successes", falseSuccesses},
                              {"false_failures", falseFailures},
                              {"trials", trialCount},
                              {"interval95", {lo, hi}},
                              {"mean_steps", stepsTotal / trialCount},
                              {"planner_calls", plannerCalls},
                              {"validator_calls", validatorCalls},
                              {"vlm_calls", vlmCalls},
                              {"prompt_tokens", promptTokens},
                              {"completion_tokens", completionTokens},
                              {"cost_usd", cost},
                              {"twin", twin},
                              {"results", results}}
                   .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
            << "\n";
        if (!out) {
            return inputError(name, QStringLiteral("cannot write '%1'").arg(parser.value(json)));
        }
    }
    return ExitOk;
}

} // namespace evlm::cli
