#pragma once

// One seeded trial of the closed loop on a simulated scene, as `run` and `bench tables` run it:
// the rig built from its description, the modules from the backend choice and the ablation,
// the true state judging the end. Shared so that a table's cell and a `run` are the same thing.

#include "engine/modulestack.h"
#include "engine/taskloop.h"
#include "robot/rig.h"

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace evlm {
class FormalGoal;
namespace vlm {
class ChatBackend;
struct EndpointConfig;
} // namespace vlm
} // namespace evlm

namespace evlm::cli {

/// The ablations, as the paper's Table II names them, and one of our own.
/// "no-validator" is the paper's: no per-step feedback, no new look until the plan has run, and
/// no new plan after it. "no-validator-replan" looks again and plans again when a plan has run.
const std::vector<std::string>& ablationNames();

/// The methods of the paper's Table I: "explorevlm", and the baselines "vila" and "replanvlm".
/// With the VLM planner they are the VLM baselines; with the offline planner, offline stand-ins
/// built of the same mechanisms: VILA-like plans one stage from the object list alone, with no
/// self-reflection and no feedback, looking again and planning again after every step;
/// ReplanVLM-like plans one stage from the object list, checks its plans, and hears only at
/// the end of a plan how the scene stands (it plans again then).
const std::vector<std::string>& methodNames();

/// What every trial of a series shares.
struct TrialSetup {
    robot::RigConfig rig; ///< the scene, failure rate and perception noise; the seed is per trial
    BackendChoice choice;
    std::string method = "explorevlm"; ///< one of methodNames()
    std::string ablation = "none";     ///< one of ablationNames()
    ReplanPolicy replan = ReplanPolicy::EveryStep;
    int maxSteps = 40;
    int giveUpAfter = kDefaultMaxRepeatedFailures;
    vlm::GraphFormat graphFormat = vlm::GraphFormat::Json;
    const vlm::EndpointConfig* endpoint = nullptr; ///< the VLM's, when a module uses one
    vlm::ChatBackend* recorded = nullptr;          ///< answers from a recording instead
    std::string goal;                              ///< the goal text; empty: the scene's own
    const FormalGoal* judged = nullptr;            ///< judge by this goal instead of the scene's
    std::string sessionDir;                        ///< record the trial here; empty: not
    LoopObserver* observer = nullptr;              ///< sees every step (the printer)
    /// Preview every step on the digital twin of the perceived scene and tally how often it
    /// foretold what happened (RunResult::twin).
    bool twin = false;
};

struct TrialResult {
    RunResult run;
    std::uint64_t seed = 0;
    bool reached = false; ///< the true state holds the goal
    bool claimed = false; ///< the system itself says it does
    long vlmCalls = 0;
    long promptTokens = 0;
    long completionTokens = 0;
    double wallSeconds = 0.0;
    /// Per VLM module ("planner", "validator", ...): calls, prompt and completion tokens.
    std::map<std::string, std::array<long, 3>> perModule;
    bool success() const { return reached && claimed; }
    /// "success", "false_success", "false_failure" or "failure".
    const char* verdict() const;
};

/// Runs one trial with `seed`; `rig` is built from the setup when null. Throws what the rig,
/// the modules or the renderer throw (RigError, RenderError, std::invalid_argument).
TrialResult runTrial(const TrialSetup& setup, std::uint64_t seed,
                     std::unique_ptr<robot::Rig> rig = nullptr);

/// A trial's record for results files: outcome, verdict, steps, calls, tokens, time.
nlohmann::json trialJson(const TrialResult& r, bool withHistory);
/// The failures the simulator injected in a run, by kind: {"drop": {"injected": 2, "caught":
/// 1, "harmless": 1}}; caught: the validator said no on the step it happened; harmless: the
/// step's effect held all the same (the dropped cup landed on the table it was going to).
nlohmann::json injectedByKind(const RunResult& run);

/// Wilson score interval for k successes in n trials, 95 %.
std::pair<double, double> wilson(int k, int n);

} // namespace evlm::cli
