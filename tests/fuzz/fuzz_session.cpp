// The session reader on arbitrary lines: only SessionError may leave it.

#include "engine/session/sessionreader.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t end = std::min(text.find('\n', start), text.size());
        try {
            evlm::session::SessionReader::parseLine(text.substr(start, end - start),
                                                    "events.jsonl:1");
        } catch (const evlm::session::SessionError&) {
            // refused with a message: what a parser should do
        }
        start = end + 1;
    }
    return 0;
}
