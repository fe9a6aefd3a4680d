#pragma once

// Formal goals: BDDL-style s-expressions that decide success from a state, for example
//   (Forall (?f fruit) (In ?f drawer_blue))
//   (And (Exists (?b bread) (On ?b plate)) (Forall (?x) (Imply (On ?x plate) (bread ?x))))
// Predicates: In, On (two objects), Open, Closed, Holding (one object), and any category, kind
// or property of the knowledge base as a one-place type test: (fruit ?x), (pepsi_can ?x).
// Places on a surface (engine/placespot.h): LeftOf, RightOf, InFrontOf, Behind (an object beside
// another: (RightOf apple plate)) and At (an object on a region of a surface:
// (At apple table front_left)).
// Connectives: And, Or, Not, Imply; quantifiers Forall and Exists over typed or untyped
// variables. Keywords take any letter case.

#include "engine/placespot.h"

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace evlm {

class KnowledgeBase;

/// Thrown for a goal that does not parse or names what the knowledge base does not know.
/// what() gives the character position and the problem.
class GoalError : public std::runtime_error {
public:
    GoalError(std::size_t position, const std::string& problem);
    std::size_t position() const { return m_position; }

private:
    std::size_t m_position;
};

/// The state a goal is judged on: the simulator's true world, or a scene graph.
class GoalState {
public:
    virtual ~GoalState() = default;
    virtual std::vector<std::string> objectIds() const = 0;
    virtual std::string categoryOf(std::string_view id) const = 0; ///< empty: no such object
    virtual bool isIn(std::string_view object, std::string_view container) const = 0;
    virtual bool isOn(std::string_view object, std::string_view support) const = 0;
    virtual bool isOpen(std::string_view object) const = 0;
    virtual bool isClosed(std::string_view object) const = 0;
    virtual bool isHeld(std::string_view object) const = 0;

    // What descriptions in goals ("the black bowl at the front") are grounded by. A state that
    // cannot say grounds only by category.
    /// Colour names of the object ("dark_green"); a world may give its own name and the name
    /// perception would give the same colour.
    virtual std::vector<std::string> colorsOf(std::string_view) const { return {}; }
    /// The object's centre in the robot's base frame (+x away from the robot, +y to its left).
    virtual std::optional<std::array<double, 3>> positionOf(std::string_view) const {
        return std::nullopt;
    }
    /// Whether `part` belongs to `whole`: a drawer of a dresser, a cup in a box, on a tray.
    virtual bool belongsTo(std::string_view, std::string_view) const { return false; }
    /// The box the object occupies in the base frame: where a surface's regions lie.
    virtual std::optional<Extent> extentOf(std::string_view) const { return std::nullopt; }
};

/// The place predicates on a state: `object` beside `anchor` (neither held, their centres as
/// isBeside wants), or `object` on `surface` over the region. False when a position is unknown.
bool holdsBeside(const GoalState& s, Side side, std::string_view object, std::string_view anchor);
bool holdsAt(const GoalState& s, std::string_view object, std::string_view surface,
             std::string_view region);

/// A description in a goal is written in double quotes where an object id may stand:
/// (In "the black bowl at the front" "the top drawer of the dresser"). It names a category,
/// kind or property of the knowledge base, and optionally colours, place words (front, back,
/// left, right, top, bottom, middle) and, after "of", "in" or "on", what the object belongs to.
bool isDescription(std::string_view arg);

/// Thrown when a description matches no object (ambiguous() false) or several (true).
class DescriptionError : public std::runtime_error {
public:
    DescriptionError(bool ambiguous, const std::string& problem)
        : std::runtime_error(problem)
        , m_ambiguous(ambiguous) {}
    bool ambiguous() const { return m_ambiguous; }

private:
    bool m_ambiguous;
};

/// The one object of `state` that `description` picks out; DescriptionError names the
/// description, what it found and how to say which. std::invalid_argument for a description
/// with words it cannot ground (the message names them).
std::string resolveDescription(std::string_view description, const GoalState& state,
                               const KnowledgeBase& kb);

/// Whether a description picks its object out by place ("at the front"): what is hidden may
/// be the one meant, so it is grounded only once nothing is left to explore. False for
/// furniture and its parts ("the top drawer"), which nothing hides: they are grounded at once,
/// while the drawers are still shut and plainly one above the other.
bool describesByPlace(std::string_view description, const KnowledgeBase& kb);
/// Whether a description names a place word at all ("the top drawer", "the left plate"),
/// furniture or not: one such picks its object among others of its kind.
bool namesAPlace(std::string_view description, const KnowledgeBase& kb);

struct GoalExpr {
    enum class Kind { And, Or, Not, Imply, Forall, Exists, Predicate, TypeTest };

    Kind kind = Kind::And;
    std::string name;              ///< predicate or type name
    std::vector<std::string> args; ///< object ids or ?variables
    std::string region;            ///< At: the region of the surface ("front_left")
    std::string variable;          ///< quantifiers: "?f"
    std::string variableType;      ///< quantifiers: "fruit"; empty for every object
    std::vector<GoalExpr> children;
    std::size_t position = 0; ///< where it starts in the text, for messages
    std::size_t end = 0;      ///< one past its closing parenthesis
};

class FormalGoal {
public:
    FormalGoal() = default;

    /// Parses and checks the goal: syntax, arity, bound variables, and (when a knowledge base
    /// is given) that every type is a term the knowledge base knows.
    static FormalGoal parse(std::string_view text, const KnowledgeBase* kb = nullptr);

    bool isEmpty() const { return m_text.empty(); }
    const std::string& text() const { return m_text; }
    const GoalExpr& root() const { return m_root; }

    /// Object ids the goal names directly (not variables, not descriptions), for checking them
    /// against a scene.
    std::vector<std::string> namedObjects() const;
    /// The descriptions it names, in quotes as written.
    std::vector<std::string> descriptions() const;
    /// The same goal with each description replaced by the id `resolve` gives it; one it gives
    /// nothing for stays a description. A goal is bound once, at the start of a task: "the bowl
    /// at the front" means the one at the front then, not whichever is at the front later.
    FormalGoal
    bind(const std::function<std::optional<std::string>(const std::string&)>& resolve) const;
    /// The same goal with each object it names directly replaced by the id `resolve` gives it.
    FormalGoal
    bindNamed(const std::function<std::optional<std::string>(const std::string&)>& resolve) const;

    bool holds(const GoalState& state, const KnowledgeBase& kb) const;

    /// The parts of a top-level And that do not hold, as text: what is still missing.
    std::vector<std::string> unmet(const GoalState& state, const KnowledgeBase& kb) const;

private:
    std::string m_text;
    GoalExpr m_root;
};

} // namespace evlm
