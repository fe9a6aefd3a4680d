// URScript programs as the emulator receives them on 30001 / 30002: only ScriptError may leave
// the parser, however deep, long or malformed the text.

#include "robot/ur/emulator/urscript.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const auto program = evlm::ur::emulator::urscript::parse(text);
        (void)evlm::ur::emulator::urscript::nameOf(*program);
    } catch (const evlm::ur::emulator::ScriptError&) {
    }
    return 0;
}
