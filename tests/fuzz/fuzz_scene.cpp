// Scene files on arbitrary bytes: the loader refuses with a JsonError or GoalError naming the
// field, and nothing else leaves it; a scene it accepts is checked for soundness without
// throwing.

#include "engine/formalgoal.h"
#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "robot/sim/scenefile.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const auto scene = evlm::sim::parseScene(evlm::parseJsonText(text), "fuzz.json",
                                                 evlm::KnowledgeBase::builtIn());
        (void)scene.world.problems();
        (void)scene.goalReached();
    } catch (const evlm::JsonError&) {
    } catch (const evlm::GoalError&) {
    }
    return 0;
}
