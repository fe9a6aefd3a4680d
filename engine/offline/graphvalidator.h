#pragma once

// Offline execution validator: compares the scene graphs before and after a step (paper,
// section III-D). Stage (1): did the primitive do what it should - GRASP: the object left its
// place; PLACE: it is in or on the target; OPEN / CLOSE: the state changed. Stage (2): is the
// step's sub-goal reached. A "no" carries the paper's reason categories.

#include "engine/modules.h"

namespace evlm {

class KnowledgeBase;

class GraphValidator : public ExecutionValidator {
public:
    explicit GraphValidator(const KnowledgeBase& kb);
    Feedback validate(const ValidationInput& input) override;

private:
    const KnowledgeBase& m_kb;
};

} // namespace evlm
