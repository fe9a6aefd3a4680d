// BDDL problem files and the importer's type table on arbitrary bytes: the importer refuses
// with a BddlError and the table reader with a JsonError, and nothing else leaves them; a
// problem it accepts becomes a scene that loads and does not hold its goal already.

#include "engine/jsonerror.h"
#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "robot/rig.h"
#include "robot/sim/bddl.h"
#include "robot/sim/scenefile.h"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const evlm::KnowledgeBase& kb = evlm::KnowledgeBase::builtIn();
    if (!text.empty() && text.front() == '{') {
        try {
            (void)evlm::sim::BddlTypes::read(evlm::parseJsonText(text), kb);
        } catch (const evlm::JsonError&) {
        }
        return 0;
    }
    try {
        const evlm::sim::BddlImport imported =
            evlm::sim::importBddl(text, "fuzz.bddl", evlm::sim::BddlTypes::shipped(), kb,
                                  evlm::robot::ur5ArmModel(), {size % 2 == 1, ""});
        const evlm::sim::Scene scene = evlm::sim::parseScene(imported.scene, "fuzz.json", kb);
        if (scene.goalReached()) {
            std::abort(); // the importer refuses a problem that is solved already
        }
    } catch (const evlm::sim::BddlError&) {
    }
    return 0;
}
