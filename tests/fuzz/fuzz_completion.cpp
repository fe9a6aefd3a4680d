// The chat-completion envelope and an error reply on arbitrary bytes: only ChatError may leave
// the parser, and what it gives back is valid UTF-8 without the key.

#include "engine/utf8.h"
#include "engine/vlm/chatclient.h"

#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

const std::string kKey = "sk-fuzz-SECRET-42";

void check(const std::string& text) {
    if (!evlm::isValidUtf8(text) || text.find(kKey) != std::string::npos) {
        std::abort(); // a finding: invalid UTF-8 or the key came out
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string body(reinterpret_cast<const char*>(data), size);
    for (long status : {200L, 429L, 500L}) {
        try {
            const auto r = evlm::vlm::parseCompletion(status, body, "http://127.0.0.1/v1", kKey);
            check(r.content);
            check(r.refusal);
            check(r.model);
        } catch (const evlm::vlm::ChatError& e) {
            check(e.what());
        }
    }
    return 0;
}
