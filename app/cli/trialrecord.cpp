#include "app/cli/trialrecord.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace evlm::cli {

void CellFigures::add(const CellFigures& one) {
    trials += one.trials;
    successes += one.successes;
    falseSuccesses += one.falseSuccesses;
    steps += one.steps;
    planner += one.planner;
    validator += one.validator;
    perception += one.perception;
    vlmCalls += one.vlmCalls;
    tokensIn += one.tokensIn;
    tokensOut += one.tokensOut;
    wall += one.wall;
    for (const auto& [kind, n] : one.injected) {
        injected[kind].injected += n.injected;
        injected[kind].caught += n.caught;
        injected[kind].harmless += n.harmless;
    }
}

std::optional<CellFigures> readTrialRecord(std::string_view text, std::string& problem) {
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (!isTrialRecord(text)) {
        problem = j.is_discarded() ? "not JSON"
                                   : "not a trial record (an object with a boolean \"success\" "
                                     "and a number \"steps\")";
        return std::nullopt;
    }
    CellFigures one;
    try {
        one.trials = 1;
        one.successes = j.value("success", false) ? 1 : 0;
        one.falseSuccesses = j.value("verdict", std::string()) == "false_success" ? 1 : 0;
        one.steps = j.value("steps", 0.0);
        one.planner = j.value("planner_calls", 0.0);
        one.validator = j.value("validator_calls", 0.0);
        one.perception = j.value("perception_calls", 0.0);
        one.vlmCalls = j.value("vlm_calls", 0.0);
        one.tokensIn = j.value("prompt_tokens", 0.0);
        one.tokensOut = j.value("completion_tokens", 0.0);
        one.wall = j.value("wall_s", 0.0);
        if (const auto k = j.find("injected"); k != j.end() && k->is_object()) {
            for (const auto& [kind, n] : k->items()) {
                const int in = n.value("injected", 0);
                const int caught = n.value("caught", 0);
                const int harmless = n.value("harmless", 0);
                if (in < 0 || caught < 0 || caught > in || harmless < 0 || harmless > in ||
                    kind.size() > 64) {
                    problem = "injected failures of kind \"" + kind.substr(0, 64) +
                              "\" that do not count up (caught more than injected, or below 0)";
                    return std::nullopt;
                }
                one.injected[kind] = {in, caught, harmless};
            }
        }
    } catch (const nlohmann::json::exception& e) {
        problem = e.what();
        return std::nullopt;
    }
    for (double v : {one.steps, one.planner, one.validator, one.perception, one.vlmCalls,
                     one.tokensIn, one.tokensOut, one.wall}) {
        if (!std::isfinite(v) || v < 0) {
            problem = "a count that is negative or not finite";
            return std::nullopt;
        }
    }
    return one;
}

bool isTrialRecord(std::string_view text) {
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    return j.is_object() && j.contains("success") && j["success"].is_boolean() &&
           j.contains("steps") && j["steps"].is_number();
}

} // namespace evlm::cli
