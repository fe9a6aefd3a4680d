#include "engine/modulestack.h"

#include "engine/names_p.h"
#include "engine/offline/geometricperception.h"
#include "engine/offline/graphvalidator.h"
#include "engine/vlm/baselines.h"
#include "engine/vlm/vlmperception.h"

#include <stdexcept>

namespace evlm {

namespace {

constexpr detail::EnumName<PerceptionBackend> kPerception[] = {
    {PerceptionBackend::Offline, "offline"}, {PerceptionBackend::Vlm, "vlm"}};
constexpr detail::EnumName<PlannerBackend> kPlanner[] = {{PlannerBackend::Offline, "offline"},
                                                         {PlannerBackend::Vlm, "vlm"},
                                                         {PlannerBackend::Vila, "vila"},
                                                         {PlannerBackend::ReplanVlm, "replanvlm"}};
constexpr detail::EnumName<ValidatorBackend> kValidator[] = {{ValidatorBackend::Offline, "offline"},
                                                             {ValidatorBackend::Vlm, "vlm"}};

} // namespace

std::string_view nameOf(PerceptionBackend b) {
    return detail::nameIn(kPerception, b);
}
std::string_view nameOf(PlannerBackend b) {
    return detail::nameIn(kPlanner, b);
}
std::string_view nameOf(ValidatorBackend b) {
    return detail::nameIn(kValidator, b);
}
std::optional<PerceptionBackend> perceptionBackendFromString(std::string_view text) {
    return detail::findIn(kPerception, text);
}
std::optional<PlannerBackend> plannerBackendFromString(std::string_view text) {
    return detail::findIn(kPlanner, text);
}
std::optional<ValidatorBackend> validatorBackendFromString(std::string_view text) {
    return detail::findIn(kValidator, text);
}

bool BackendChoice::usesVlm() const {
    return perception == PerceptionBackend::Vlm || planner != PlannerBackend::Offline ||
           (usesValidator() && validator == ValidatorBackend::Vlm);
}

bool BackendChoice::usesValidator() const {
    return planner != PlannerBackend::Vila && planner != PlannerBackend::ReplanVlm;
}

std::string BackendChoice::describe() const {
    return "perception " + std::string(nameOf(perception)) + ", planner " +
           std::string(nameOf(planner)) + ", validator " +
           (usesValidator() ? std::string(nameOf(validator)) : std::string("none"));
}

ModuleStack::ModuleStack(BackendChoice choice, const KnowledgeBase& kb,
                         std::map<std::string, FormalGoal> goals, vlm::ChatBackend* chat,
                         vlm::PromptLibrary* prompts, ModuleOptions options)
    : m_choice(choice)
    , m_kb(&kb) {
    if (choice.usesVlm()) {
        if (!chat || !prompts) {
            throw std::invalid_argument("a VLM backend was chosen (" + choice.describe() +
                                        ") but no VLM endpoint is configured");
        }
        m_session = std::make_unique<vlm::VlmSession>(*chat, *prompts);
        m_session->setGraphFormat(options.graphFormat);
    }
    m_offlinePlanner =
        std::make_unique<SymbolicPlanner>(kb, std::move(goals), options.offlinePlanner);
    if (choice.perception == PerceptionBackend::Vlm) {
        m_perception = std::make_unique<vlm::VlmPerception>(*m_session, kb);
    } else {
        m_perception = std::make_unique<GeometricPerception>(kb);
    }
    switch (choice.planner) {
    case PlannerBackend::Offline:
        break;
    case PlannerBackend::Vlm:
        m_planner = std::make_unique<vlm::VlmPlanner>(*m_session);
        break;
    case PlannerBackend::Vila:
        m_planner = std::make_unique<vlm::VilaPlanner>(*m_session);
        break;
    case PlannerBackend::ReplanVlm:
        m_planner = std::make_unique<vlm::ReplanVlmPlanner>(*m_session);
        break;
    }
    if (choice.validator == ValidatorBackend::Vlm && choice.usesValidator()) {
        m_validator = std::make_unique<vlm::VlmValidator>(*m_session);
    } else {
        m_validator = std::make_unique<GraphValidator>(kb);
    }
}

ModuleStack::~ModuleStack() = default;

void ModuleStack::fill(LoopParts& parts) {
    parts.perception = m_perception.get();
    parts.planner = m_planner ? m_planner.get() : m_offlinePlanner.get();
    parts.validator = m_validator.get();
    parts.knowledge = m_kb;
    parts.believedGraph = {};
    if (!m_planner) {
        parts.believedGraph = [p = m_offlinePlanner.get()] {
            return p->believedGraph();
        };
    }
    parts.cancelModuleCalls = {};
    if (m_session) {
        parts.cancelModuleCalls = [s = m_session.get()] {
            s->cancel();
        };
    }
}

void ModuleStack::adjust(LoopConfig& config) const {
    // The second look before a claimed goal asks the planner once more: free offline; with a
    // VLM planner it would cost a call per run and make recorded lab runs replay differently.
    config.confirmGoal = config.confirmGoal && m_choice.planner == PlannerBackend::Offline;
    if (!m_choice.usesValidator()) {
        config.useValidator = false;
        config.selfReflection = false;
        config.openLoopReplan = m_choice.planner == PlannerBackend::Vila;
    }
}

} // namespace evlm
