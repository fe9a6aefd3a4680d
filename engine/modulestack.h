#pragma once

// Each module's backend chosen on its own (paper modules, offline or VLM, and the baselines as
// planner modes), built and owned in one place, so that the command line, the console and the
// tests assemble the loop the same way.

#include "engine/formalgoal.h"
#include "engine/offline/symbolicplanner.h"
#include "engine/taskloop.h"
#include "engine/vlm/vlmmodules.h"

#include <map>
#include <memory>
#include <optional>
#include <string>

namespace evlm {

class KnowledgeBase;

enum class PerceptionBackend { Offline, Vlm };
enum class PlannerBackend {
    Offline,   ///< the symbolic dual-stage planner
    Vlm,       ///< ExploreVLM's dual-stage planner with self-reflection on a VLM
    Vila,      ///< the VILA-like baseline
    ReplanVlm, ///< the ReplanVLM-like baseline
};
enum class ValidatorBackend { Offline, Vlm };

std::string_view nameOf(PerceptionBackend b); ///< "offline", "vlm"
std::string_view nameOf(PlannerBackend b);    ///< "offline", "vlm", "vila", "replanvlm"
std::string_view nameOf(ValidatorBackend b);
std::optional<PerceptionBackend> perceptionBackendFromString(std::string_view text);
std::optional<PlannerBackend> plannerBackendFromString(std::string_view text);
std::optional<ValidatorBackend> validatorBackendFromString(std::string_view text);

struct BackendChoice {
    PerceptionBackend perception = PerceptionBackend::Offline;
    PlannerBackend planner = PlannerBackend::Offline;
    ValidatorBackend validator = ValidatorBackend::Offline;

    bool usesVlm() const;
    /// The baselines plan without a validator: ValidatorBackend does not apply to them.
    bool usesValidator() const;
    /// "perception offline, planner vlm, validator offline"
    std::string describe() const;
};

struct ModuleOptions {
    SymbolicPlannerOptions offlinePlanner;
    vlm::GraphFormat graphFormat = vlm::GraphFormat::Json;
};

class ModuleStack {
public:
    /// `goals`: the goal texts the offline planner knows with their formal form. `chat` and
    /// `prompts` may be null when no module uses a VLM; throws std::invalid_argument otherwise.
    ModuleStack(BackendChoice choice, const KnowledgeBase& kb,
                std::map<std::string, FormalGoal> goals, vlm::ChatBackend* chat,
                vlm::PromptLibrary* prompts, ModuleOptions options = {});
    ~ModuleStack();
    ModuleStack(const ModuleStack&) = delete;
    ModuleStack& operator=(const ModuleStack&) = delete;

    const BackendChoice& choice() const { return m_choice; }

    /// Sets perception, planner, validator, believedGraph and cancelModuleCalls of `parts`;
    /// camera, detector, robot and gate are the caller's.
    void fill(LoopParts& parts);
    /// What a planner mode asks of the loop: the baselines run without a validator, without
    /// the plan verifier's self-reflection, and (VILA) re-plan after every step.
    void adjust(LoopConfig& config) const;

    /// Null when no module uses a VLM.
    vlm::VlmSession* session() { return m_session.get(); }
    /// The offline planner, always built: it also resolves goals for the simulator.
    SymbolicPlanner& offlinePlanner() { return *m_offlinePlanner; }

private:
    BackendChoice m_choice;
    const KnowledgeBase* m_kb;
    std::unique_ptr<vlm::VlmSession> m_session;
    std::unique_ptr<SymbolicPlanner> m_offlinePlanner;
    std::unique_ptr<ScenePerception> m_perception;
    std::unique_ptr<TaskPlanner> m_planner; ///< null when the offline planner is the planner
    std::unique_ptr<ExecutionValidator> m_validator;
};

} // namespace evlm
