#pragma once

// The subset of URScript the emulator runs: what the driver generates and what small
// hand-written programs use. def / sec / thread, if / elif / else, while, break, continue,
// return, halt, global / local, assignment (also to a list element), run / kill / join of
// threads; numbers, booleans, strings, lists and poses p[...]; the arithmetic, comparison and
// boolean operators; and the motion, register, pose and force functions below. Anything else
// (a parse error, an unknown function, a wrong argument) is a runtime exception, as on the
// controller, with its line and column.

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

namespace evlm::ur::emulator {

class Controller;

/// A program the controller cannot run: where and why.
class ScriptError : public std::runtime_error {
public:
    ScriptError(int line, int column, const std::string& message)
        : std::runtime_error(message)
        , line(line)
        , column(column) {}
    int line;
    int column;
};

namespace urscript {

struct Program;

/// Parses a whole program (`def name():` ... `end`). Throws ScriptError. Programs are limited
/// to 1 MB and 64 levels of nesting.
std::shared_ptr<const Program> parse(std::string_view text);
std::string nameOf(const Program& program);

/// Runs a parsed program against the controller until it ends, halts, or the controller says
/// it must end (a new program, a stop, a safety stop). Throws ScriptError on a runtime error.
/// The caller reports start and end to the controller.
void run(const Program& program, Controller& controller);

} // namespace urscript
} // namespace evlm::ur::emulator
