// Formal goals on arbitrary text: only GoalError leaves the parser, however deep or long; the
// descriptions it accepts are grounded in a small state, where only DescriptionError (nothing
// or several match) and std::invalid_argument (words it cannot ground) may leave.

#include "engine/formalgoal.h"
#include "engine/knowledgebase.h"

#include <cstdint>
#include <stdexcept>
#include <string>

namespace {

class Bowls : public evlm::GoalState {
public:
    std::vector<std::string> objectIds() const override {
        return {"bowl_black", "bowl_black_2", "drawer_top", "dresser"};
    }
    std::string categoryOf(std::string_view id) const override {
        return id.starts_with("bowl") ? "bowl" : id == "dresser" ? "dresser" : "drawer";
    }
    bool isIn(std::string_view, std::string_view) const override { return false; }
    bool isOn(std::string_view, std::string_view) const override { return false; }
    bool isOpen(std::string_view) const override { return false; }
    bool isClosed(std::string_view id) const override { return id == "drawer_top"; }
    bool isHeld(std::string_view) const override { return false; }
    std::vector<std::string> colorsOf(std::string_view) const override { return {"black"}; }
    std::optional<std::array<double, 3>> positionOf(std::string_view id) const override {
        return std::array<double, 3>{id.size() * 0.05, 0.0, 0.0};
    }
    bool belongsTo(std::string_view part, std::string_view whole) const override {
        return part == "drawer_top" && whole == "dresser";
    }
};

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const evlm::KnowledgeBase& kb = evlm::KnowledgeBase::builtIn();
    try {
        const auto goal = evlm::FormalGoal::parse(text, &kb);
        (void)goal.text();
        const Bowls state;
        const auto bound = goal.bind([&](const std::string& d) -> std::optional<std::string> {
            try {
                return evlm::resolveDescription(d, state, kb);
            } catch (const evlm::DescriptionError&) {
            } catch (const std::invalid_argument&) {
            }
            return std::nullopt;
        });
        (void)bound.holds(state, kb);
        (void)goal.holds(state, kb);
    } catch (const evlm::GoalError&) {
    }
    return 0;
}
