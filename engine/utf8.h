#pragma once

// Text from outside (a server's answer, a robot's message, a file) made valid UTF-8 before it is
// stored, printed or written as JSON: every byte sequence that is not UTF-8 becomes U+FFFD, and
// everything else is kept as it was.

#include <string>
#include <string_view>

namespace evlm {

std::string validUtf8(std::string_view text);

/// True when `text` is valid UTF-8 (no overlong forms, no surrogates, nothing past U+10FFFF).
bool isValidUtf8(std::string_view text);

} // namespace evlm
