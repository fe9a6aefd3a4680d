#include "app/cli/trials.h"

#include "engine/knowledgebase.h"
#include "engine/session/sessionwriter.h"
#include "engine/utf8.h"
#include "engine/vlm/chatclient.h"
#include "engine/vlm/promptlibrary.h"
#include "robot/armmodel.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/failureprofile.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedcamera.h"

#include <QtGlobal>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>

namespace evlm::cli {

const std::vector<std::string>& ablationNames() {
    static const std::vector<std::string> names = {"none", "no-graph", "no-dual-stage",
                                                   "no-validator", "no-validator-replan"};
    return names;
}

const std::vector<std::string>& methodNames() {
    static const std::vector<std::string> names = {"explorevlm", "vila", "replanvlm"};
    return names;
}

const char* TrialResult::verdict() const {
    return success() ? "success"
           : claimed ? "false_success"
           : reached ? "false_failure"
                     : "failure";
}

std::pair<double, double> wilson(int k, int n) {
    if (n == 0) {
        return {0, 0};
    }
    const double z = 1.959964;
    const double p = static_cast<double>(k) / n;
    const double denom = 1 + z * z / n;
    const double centre = (p + z * z / (2 * n)) / denom;
    const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / denom;
    return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

TrialResult runTrial(const TrialSetup& setup, std::uint64_t seed, std::unique_ptr<robot::Rig> rig) {
    const auto start = std::chrono::steady_clock::now();
    robot::RigConfig rigConfig = setup.rig;
    rigConfig.seed = seed;
    if (!rig) {
        rig = robot::makeRig(rigConfig);
    }
    robot::Simulation& truth = *rig->simulation();
    if (setup.judged) {
        truth.judgeBy(*setup.judged);
    }
    const sim::Scene& s = truth.scene();
    const std::string& a = setup.ablation;
    ModuleOptions moduleOptions;
    moduleOptions.offlinePlanner.objectListOnly = a == "no-graph";
    moduleOptions.offlinePlanner.singleStage = a == "no-dual-stage";
    moduleOptions.offlinePlanner.seed = static_cast<unsigned>(seed);
    moduleOptions.offlinePlanner.maxRepeatedFailures = setup.giveUpAfter;
    moduleOptions.graphFormat = setup.graphFormat;
    BackendChoice choice = setup.choice;
    const bool baseline = setup.method != "explorevlm";
    if (baseline && choice.planner == PlannerBackend::Vlm) {
        choice.planner = setup.method == "vila" ? PlannerBackend::Vila : PlannerBackend::ReplanVlm;
    } else if (baseline) {
        moduleOptions.offlinePlanner.objectListOnly = true;
        moduleOptions.offlinePlanner.singleStage = true;
    }
    std::unique_ptr<vlm::ChatClient> client;
    std::unique_ptr<vlm::PromptLibrary> prompts;
    vlm::ChatBackend* chat = setup.recorded;
    if (choice.usesVlm()) {
        prompts = std::make_unique<vlm::PromptLibrary>(
            vlm::builtInPromptDir(), qEnvironmentVariable("EVLM_PROMPT_DIR").toStdString());
        if (!chat && setup.endpoint) {
            client = std::make_unique<vlm::ChatClient>(*setup.endpoint);
            chat = client.get();
        }
    }
    ModuleStack modules(choice, KnowledgeBase::builtIn(), {{s.goal, s.formalGoal}}, chat,
                        prompts.get(), moduleOptions);
    LoopConfig config;
    config.maxSteps = setup.maxSteps;
    config.replan = setup.replan;
    config.selfReflection = a != "no-dual-stage";
    config.useValidator = a != "no-validator" && a != "no-validator-replan";
    config.planAgainAfterPlan = a != "no-validator";
    if (baseline) {
        config.useValidator = false;
        config.selfReflection = setup.method == "replanvlm";
        config.openLoopReplan = setup.method == "vila";
        config.planAgainAfterPlan = true;
    }
    modules.adjust(config);
    LoopParts parts{&rig->camera(), &rig->detector(), nullptr, nullptr,
                    nullptr,        &rig->robot(),    nullptr, {}};
    modules.fill(parts);
    // The twin previews steps when asked; it always tells what a protective stop met.
    sim::SimulatedTwin twin(KnowledgeBase::builtIn(), robot::ur5ArmModel());
    parts.twin = &twin;
    config.previewSteps = setup.twin;
    TaskLoop loop(parts, config);
    if (setup.observer) {
        loop.addObserver(setup.observer);
    }
    std::unique_ptr<session::SessionWriter> writer;
    if (!setup.sessionDir.empty()) {
        writer = std::make_unique<session::SessionWriter>(setup.sessionDir);
        writer->scene({s.name, s.file, seed, rigConfig.failureRate, choice.describe(),
                       rig->describe(), sim::toJson(truth.simulatedCamera().noise()),
                       sim::toJson(sim::loadFailureProfile(rigConfig.failureProfile))});
        loop.addObserver(writer.get());
        if (modules.session()) {
            modules.session()->setCallObserver(
                [&writer](const vlm::VlmCall& c) { writer->vlmCall(c); });
        }
    }
    TrialResult out;
    out.seed = seed;
    out.run = loop.run(setup.goal.empty() ? s.goal : setup.goal);
    // The true state must hold the goal and the system itself must say it does: a run that
    // ends on a limit, or gives up, is no success however the world looks.
    out.reached = truth.goalReached();
    out.claimed = out.run.outcome == RunOutcome::Success;
    if (writer) {
        writer->judged(out.reached);
    }
    if (modules.session()) {
        for (const auto& c : modules.session()->calls()) {
            ++out.vlmCalls;
            out.promptTokens += c.usage.prompt;
            out.completionTokens += c.usage.completion;
            auto& m = out.perModule[c.module];
            m[0] += 1;
            m[1] += c.usage.prompt;
            m[2] += c.usage.completion;
        }
    }
    out.wallSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

nlohmann::json injectedByKind(const RunResult& run) {
    // Each failure the simulator injected, by kind, and how many the validator caught on the
    // step it happened (its feedback said no there).
    nlohmann::json out = nlohmann::json::object();
    for (const auto& h : run.history) {
        if (!h.result.injectedFailure) {
            continue;
        }
        const std::string kind =
            h.result.injectedKind.empty() ? "grasp_miss_or_handle_slip" : h.result.injectedKind;
        nlohmann::json& k = out[kind];
        if (k.is_null()) {
            k = {{"injected", 0}, {"caught", 0}, {"harmless", 0}};
        }
        const auto add = [&k](const char* key) {
            k[key] = k[key].get<int>() + 1;
        };
        add("injected");
        if (h.feedback && h.feedback->verdict == Verdict::No) {
            add("caught");
        }
        if (h.result.injectedHarmless) {
            add("harmless"); // the step's effect holds all the same: rightly not caught
        }
    }
    return out;
}

nlohmann::json trialJson(const TrialResult& r, bool withHistory) {
    nlohmann::json j = {{"seed", r.seed},
                        {"outcome", std::string(nameOf(r.run.outcome))},
                        {"message", validUtf8(r.run.message)},
                        {"goal_reached", r.reached},
                        {"system_claims_success", r.claimed},
                        {"verdict", r.verdict()},
                        {"success", r.success()},
                        {"steps", r.run.steps},
                        {"planner_calls", r.run.plannerCalls},
                        {"validator_calls", r.run.validatorCalls},
                        {"perception_calls", r.run.perceptionCalls},
                        {"vlm_calls", r.vlmCalls},
                        {"prompt_tokens", r.promptTokens},
                        {"completion_tokens", r.completionTokens},
                        {"wall_s", r.wallSeconds}};
    if (r.run.twin.previewed > 0) {
        j["twin"] = r.run.twin;
    }
    if (auto injected = injectedByKind(r.run); !injected.empty()) {
        j["injected"] = std::move(injected);
    }
    if (withHistory) {
        nlohmann::json steps = nlohmann::json::array();
        for (const auto& h : r.run.history) {
            nlohmann::json step = {{"step", toText(h.step)},
                                   {"stage", std::string(nameOf(h.stage))},
                                   {"outcome", std::string(nameOf(h.result.outcome))},
                                   {"injected_failure", h.result.injectedFailure}};
            if (!h.result.injectedKind.empty()) {
                step["injected_kind"] = h.result.injectedKind;
                step["injected_detail"] = validUtf8(h.result.injectedDetail);
                step["injected_harmless"] = h.result.injectedHarmless;
            }
            if (h.result.stoppedAt) {
                step["protective_stop"] = validUtf8(h.result.contactDetail);
            }
            if (!h.result.message.empty()) {
                step["robot_message"] = validUtf8(h.result.message);
            }
            if (h.feedback) {
                step["feedback"] = *h.feedback;
            }
            if (h.twin) {
                step["twin"] = *h.twin;
                if (h.twinMatched) {
                    step["twin"]["matched"] = *h.twinMatched;
                }
            }
            steps.push_back(step);
        }
        j["history"] = steps;
    }
    return j;
}

} // namespace evlm::cli
