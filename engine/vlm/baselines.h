#pragma once

// The paper's baselines (section IV-A) as planner modes, so that Table I can be reproduced with
// a real model. Neither sees the scene graph: both get the annotated image, the detected
// objects' ids and the goal, and answer a flat list of steps.
// - VILA-like: plans from the image, the first step runs, it sees a new image and plans again;
//   no validator (the loop runs with LoopConfig::useValidator off and openLoopReplan on).
// - ReplanVLM-like: plans, the whole plan runs, then it looks at the image, judges whether the
//   goal is reached and re-plans if not (useValidator off; the loop asks again when the plan
//   has run out).

#include "engine/vlm/vlmmodules.h"

#include <string>
#include <vector>

namespace evlm::vlm {

class VilaPlanner : public TaskPlanner {
public:
    explicit VilaPlanner(VlmSession& session);
    PlannerOutput plan(const PlannerInput& input) override;
    void reset() override { m_history.clear(); }

private:
    VlmSession& m_session;
    std::vector<std::string> m_history; ///< steps executed so far, its only memory
};

class ReplanVlmPlanner : public TaskPlanner {
public:
    explicit ReplanVlmPlanner(VlmSession& session);
    PlannerOutput plan(const PlannerInput& input) override;
    void reset() override { m_previous.clear(); }

private:
    VlmSession& m_session;
    std::string m_previous; ///< the last plan it made, executed to its end since
};

/// Reads a baseline's answer: `flag` names the boolean that ends the task ("done",
/// "goal_reached"); ids must be among `known`. The problem, if any, names the step.
std::string readStepListAnswer(const std::string& answer, const char* flag,
                               const std::vector<std::string>& known, const std::string& goal,
                               PlannerOutput& out);

} // namespace evlm::vlm
