// Formal goals on arbitrary text: only GoalError leaves the parser, however deep or long.

#include "engine/formalgoal.h"
#include "engine/knowledgebase.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const auto goal = evlm::FormalGoal::parse(text, &evlm::KnowledgeBase::builtIn());
        (void)goal.text();
    } catch (const evlm::GoalError&) {
    }
    return 0;
}
