#include "engine/formalgoal.h"

#include "engine/knowledgebase.h"
#include "engine/scenegraph.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

namespace evlm {

GoalError::GoalError(std::size_t position, const std::string& problem)
    : std::runtime_error("formal goal, at character " + std::to_string(position + 1) + ": " +
                         problem)
    , m_position(position) {}

namespace {

std::string lower(std::string_view text) {
    std::string out(text);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
}

struct Token {
    enum Type { Open, Close, Symbol, End } type;
    std::string text;
    std::size_t position;
};

class Parser {
public:
    static constexpr int kMaxDepth = 64;
    static constexpr std::size_t kMaxLength = 100000;

    explicit Parser(std::string_view text)
        : m_text(text) {
        if (text.size() > kMaxLength) {
            throw GoalError(kMaxLength, "the goal is " + std::to_string(text.size()) +
                                            " characters long, more than the " +
                                            std::to_string(kMaxLength) + " a goal may have");
        }
        tokenize();
    }

    GoalExpr parseAll() {
        if (m_tokens.front().type == Token::End) {
            throw GoalError(0, "the goal is empty; write an expression such as (In banana "
                               "drawer_blue)");
        }
        GoalExpr e = parseExpr();
        if (peek().type != Token::End) {
            throw GoalError(peek().position, "unexpected \"" + peek().text +
                                                 "\" after the goal; wrap several conditions "
                                                 "in (And ...)");
        }
        return e;
    }

private:
    void tokenize() {
        std::size_t i = 0;
        while (i < m_text.size()) {
            const char c = m_text[i];
            if (std::isspace(static_cast<unsigned char>(c))) {
                ++i;
            } else if (c == ';') { // comment to end of line
                while (i < m_text.size() && m_text[i] != '\n') {
                    ++i;
                }
            } else if (c == '(' || c == ')') {
                m_tokens.push_back({c == '(' ? Token::Open : Token::Close, std::string(1, c), i});
                ++i;
            } else if (c == '"') {
                const std::size_t end = m_text.find('"', i + 1);
                if (end == std::string_view::npos) {
                    throw GoalError(i, "the description that starts here has no closing quote");
                }
                m_tokens.push_back({Token::Symbol, std::string(m_text.substr(i, end + 1 - i)), i});
                i = end + 1;
            } else {
                const std::size_t start = i;
                while (i < m_text.size() && !std::isspace(static_cast<unsigned char>(m_text[i])) &&
                       m_text[i] != '(' && m_text[i] != ')') {
                    ++i;
                }
                m_tokens.push_back(
                    {Token::Symbol, std::string(m_text.substr(start, i - start)), start});
            }
        }
        m_tokens.push_back({Token::End, "end of the goal", m_text.size()});
    }

    const Token& peek() const { return m_tokens[m_next]; }
    const Token& take() { return m_tokens[m_next == m_tokens.size() - 1 ? m_next : m_next++]; }

    const Token& expect(Token::Type type, const std::string& what) {
        const Token& t = take();
        if (t.type != type) {
            throw GoalError(t.position, "expected " + what + ", found \"" + t.text + "\"");
        }
        return t;
    }

    GoalExpr parseExpr(int depth = 1) {
        // A bound on nesting: the parser, the checker and the destructor all recurse, and no
        // tabletop goal needs more than a handful of levels.
        if (depth > kMaxDepth) {
            throw GoalError(peek().position, "the goal nests deeper than " +
                                                 std::to_string(kMaxDepth) +
                                                 " levels; write it with fewer nested expressions");
        }
        const Token& open = expect(Token::Open, "'(' to start an expression");
        GoalExpr e;
        e.position = open.position;
        const Token& head = expect(Token::Symbol, "a connective, quantifier or predicate");
        const std::string key = lower(head.text);
        static const std::map<std::string, GoalExpr::Kind> connectives = {
            {"and", GoalExpr::Kind::And},       {"or", GoalExpr::Kind::Or},
            {"not", GoalExpr::Kind::Not},       {"imply", GoalExpr::Kind::Imply},
            {"implies", GoalExpr::Kind::Imply}, {"forall", GoalExpr::Kind::Forall},
            {"exists", GoalExpr::Kind::Exists},
        };
        if (auto it = connectives.find(key); it != connectives.end()) {
            e.kind = it->second;
            e.name = key;
            if (e.kind == GoalExpr::Kind::Forall || e.kind == GoalExpr::Kind::Exists) {
                parseBinding(e);
            }
            while (peek().type == Token::Open) {
                e.children.push_back(parseExpr(depth + 1));
            }
            const std::size_t want = e.kind == GoalExpr::Kind::Not      ? 1
                                     : e.kind == GoalExpr::Kind::Imply  ? 2
                                     : e.kind == GoalExpr::Kind::Forall ? 1
                                     : e.kind == GoalExpr::Kind::Exists ? 1
                                                                        : 0;
            if (want > 0 && e.children.size() != want) {
                throw GoalError(e.position, "(" + head.text + " ...) takes " +
                                                std::to_string(want) + " expression" +
                                                (want == 1 ? "" : "s") + ", found " +
                                                std::to_string(e.children.size()));
            }
            if (want == 0 && e.children.empty()) {
                throw GoalError(e.position,
                                "(" + head.text + " ...) needs at least one expression");
            }
        } else {
            static const std::map<std::string, std::pair<std::string, std::size_t>> predicates = {
                {"in", {"In", 2}},           {"inside", {"In", 2}},
                {"on", {"On", 2}},           {"ontop", {"On", 2}},
                {"open", {"Open", 1}},       {"closed", {"Closed", 1}},
                {"holding", {"Holding", 1}}, {"leftof", {"LeftOf", 2}},
                {"rightof", {"RightOf", 2}}, {"infrontof", {"InFrontOf", 2}},
                {"behind", {"Behind", 2}},   {"at", {"At", 3}},
            };
            while (peek().type == Token::Symbol) {
                e.args.push_back(take().text);
            }
            if (auto it = predicates.find(key); it != predicates.end()) {
                e.kind = GoalExpr::Kind::Predicate;
                e.name = it->second.first;
                if (e.args.size() != it->second.second) {
                    throw GoalError(e.position, "(" + e.name + " ...) takes " +
                                                    std::to_string(it->second.second) + " object" +
                                                    (it->second.second == 1 ? "" : "s") +
                                                    ", found " + std::to_string(e.args.size()));
                }
                if (e.name == "At") { // (At apple table front): the last is a region, no object
                    if (!isRegionName(e.args[2])) {
                        throw GoalError(e.position, "(At " + e.args[0] + " " + e.args[1] + " " +
                                                        e.args[2] + "): \"" + e.args[2] +
                                                        "\" is not a region of a surface; use " +
                                                        std::string(kRegionNames));
                    }
                    e.region = canonicalRegion(e.args[2]);
                    e.args.pop_back();
                }
            } else {
                e.kind = GoalExpr::Kind::TypeTest;
                e.name = head.text;
                if (e.args.size() != 1) {
                    throw GoalError(e.position,
                                    "(" + head.text +
                                        " ...) is read as a type test and takes one object, "
                                        "found " +
                                        std::to_string(e.args.size()) +
                                        "; the predicates are In, On, Open, Closed, Holding, "
                                        "LeftOf, RightOf, InFrontOf, Behind and At");
                }
            }
        }
        const Token& close = expect(Token::Close, "')'");
        e.end = close.position + 1;
        return e;
    }

    void parseBinding(GoalExpr& e) {
        expect(Token::Open, "'(' and a variable such as (?f fruit)");
        const Token& var = expect(Token::Symbol, "a variable such as ?f");
        if (var.text.size() < 2 || var.text[0] != '?') {
            throw GoalError(var.position,
                            "a variable starts with '?', as in ?f; found \"" + var.text + "\"");
        }
        e.variable = var.text;
        if (peek().type == Token::Symbol) {
            e.variableType = take().text;
        }
        expect(Token::Close, "')' after the variable and its type");
    }

    std::string_view m_text;
    std::vector<Token> m_tokens;
    std::size_t m_next = 0;
};

void check(const GoalExpr& e, std::vector<std::string>& bound, const KnowledgeBase* kb) {
    auto checkType = [&](const std::string& type, std::size_t at) {
        if (kb && !kb->knowsTerm(type)) {
            throw GoalError(at, "\"" + type +
                                    "\" is not a category, kind or property of the knowledge "
                                    "base; add it to resources/knowledge/categories.json");
        }
    };
    switch (e.kind) {
    case GoalExpr::Kind::Forall:
    case GoalExpr::Kind::Exists:
        if (std::find(bound.begin(), bound.end(), e.variable) != bound.end()) {
            throw GoalError(e.position, "variable " + e.variable +
                                            " is already bound; use "
                                            "another name");
        }
        if (!e.variableType.empty()) {
            checkType(e.variableType, e.position);
        }
        bound.push_back(e.variable);
        check(e.children.front(), bound, kb);
        bound.pop_back();
        return;
    case GoalExpr::Kind::Predicate:
    case GoalExpr::Kind::TypeTest:
        if (e.kind == GoalExpr::Kind::TypeTest) {
            checkType(e.name, e.position);
        }
        for (const auto& a : e.args) {
            if (a[0] == '?') {
                if (std::find(bound.begin(), bound.end(), a) == bound.end()) {
                    throw GoalError(e.position, "variable " + a +
                                                    " is not bound by an enclosing Forall or "
                                                    "Exists");
                }
            } else if (isDescription(a)) {
                if (a.size() < 3) {
                    throw GoalError(e.position, "an empty description \"\"; describe the object, "
                                                "as in \"the black bowl at the front\"");
                }
            } else if (!isValidObjectId(a)) {
                throw GoalError(e.position, "\"" + a + "\" is not an object id");
            }
        }
        return;
    default:
        for (const auto& c : e.children) {
            check(c, bound, kb);
        }
    }
}

using Bindings = std::map<std::string, std::string, std::less<>>;

bool evaluate(const GoalExpr& e, const GoalState& s, const KnowledgeBase& kb, Bindings& b) {
    auto arg = [&](std::size_t i) -> std::string {
        const std::string& a = e.args[i];
        if (a[0] == '?') {
            return b.at(a);
        }
        if (isDescription(a)) {
            // Not bound: grounded in this state; one that picks out nothing holds nothing.
            try {
                return resolveDescription(a, s, kb);
            } catch (const std::exception&) {
                return {};
            }
        }
        return a;
    };
    switch (e.kind) {
    case GoalExpr::Kind::And:
        return std::all_of(e.children.begin(), e.children.end(),
                           [&](const GoalExpr& c) { return evaluate(c, s, kb, b); });
    case GoalExpr::Kind::Or:
        return std::any_of(e.children.begin(), e.children.end(),
                           [&](const GoalExpr& c) { return evaluate(c, s, kb, b); });
    case GoalExpr::Kind::Not:
        return !evaluate(e.children[0], s, kb, b);
    case GoalExpr::Kind::Imply:
        return !evaluate(e.children[0], s, kb, b) || evaluate(e.children[1], s, kb, b);
    case GoalExpr::Kind::Forall:
    case GoalExpr::Kind::Exists: {
        const bool all = e.kind == GoalExpr::Kind::Forall;
        for (const auto& id : s.objectIds()) {
            if (!e.variableType.empty() && !kb.isA(s.categoryOf(id), e.variableType)) {
                continue;
            }
            b[e.variable] = id;
            const bool v = evaluate(e.children[0], s, kb, b);
            b.erase(e.variable);
            if (all && !v) {
                return false;
            }
            if (!all && v) {
                return true;
            }
        }
        return all;
    }
    case GoalExpr::Kind::TypeTest: {
        const std::string category = s.categoryOf(arg(0));
        return !category.empty() && kb.isA(category, e.name);
    }
    case GoalExpr::Kind::Predicate:
        if (e.name == "In") {
            return s.isIn(arg(0), arg(1));
        }
        if (e.name == "On") {
            return s.isOn(arg(0), arg(1));
        }
        if (e.name == "Open") {
            return s.isOpen(arg(0));
        }
        if (e.name == "Closed") {
            return s.isClosed(arg(0));
        }
        if (const auto side = sideFromPredicate(e.name)) {
            return holdsBeside(s, *side, arg(0), arg(1));
        }
        if (e.name == "At") {
            return holdsAt(s, arg(0), arg(1), e.region);
        }
        return s.isHeld(arg(0));
    }
    return false;
}

void collectNamed(const GoalExpr& e, std::set<std::string>& out, bool descriptions = false) {
    for (const auto& a : e.args) {
        if (a[0] != '?' && isDescription(a) == descriptions) {
            out.insert(a);
        }
    }
    for (const auto& c : e.children) {
        collectNamed(c, out, descriptions);
    }
}

} // namespace

bool holdsBeside(const GoalState& s, Side side, std::string_view object, std::string_view anchor) {
    if (object == anchor || s.isHeld(object) || s.isHeld(anchor)) {
        return false;
    }
    const auto a = s.positionOf(object);
    const auto b = s.positionOf(anchor);
    return a && b && isBeside(side, *a, *b);
}

bool holdsAt(const GoalState& s, std::string_view object, std::string_view surface,
             std::string_view region) {
    if (!s.isOn(object, surface)) {
        return false;
    }
    const auto a = s.positionOf(object);
    const auto e = s.extentOf(surface);
    return a && e && isInRegion(region, *a, *e);
}

FormalGoal FormalGoal::parse(std::string_view text, const KnowledgeBase* kb) {
    FormalGoal g;
    g.m_root = Parser(text).parseAll();
    std::vector<std::string> bound;
    check(g.m_root, bound, kb);
    g.m_text = std::string(text);
    return g;
}

std::vector<std::string> FormalGoal::namedObjects() const {
    std::set<std::string> out;
    collectNamed(m_root, out);
    return {out.begin(), out.end()};
}

std::vector<std::string> FormalGoal::descriptions() const {
    std::set<std::string> out;
    collectNamed(m_root, out, true);
    return {out.begin(), out.end()};
}

namespace {
void bindInto(GoalExpr& e,
              const std::function<std::optional<std::string>(const std::string&)>& resolve,
              bool named = false) {
    for (auto& a : e.args) {
        const bool description = isDescription(a);
        if (named ? !description && !a.empty() && a[0] != '?' : description) {
            if (auto id = resolve(a)) {
                a = *id;
            }
        }
    }
    for (auto& c : e.children) {
        bindInto(c, resolve, named);
    }
}
} // namespace

FormalGoal FormalGoal::bind(
    const std::function<std::optional<std::string>(const std::string&)>& resolve) const {
    FormalGoal out = *this;
    bindInto(out.m_root, resolve);
    return out;
}

FormalGoal FormalGoal::bindNamed(
    const std::function<std::optional<std::string>(const std::string&)>& resolve) const {
    FormalGoal out = *this;
    bindInto(out.m_root, resolve, true);
    return out;
}

bool FormalGoal::holds(const GoalState& state, const KnowledgeBase& kb) const {
    if (isEmpty()) {
        return false;
    }
    Bindings b;
    return evaluate(m_root, state, kb, b);
}

std::vector<std::string> FormalGoal::unmet(const GoalState& state, const KnowledgeBase& kb) const {
    std::vector<std::string> out;
    if (isEmpty()) {
        return out;
    }
    const std::vector<GoalExpr> top =
        m_root.kind == GoalExpr::Kind::And ? m_root.children : std::vector<GoalExpr>{m_root};
    for (const auto& part : top) {
        Bindings b;
        if (!evaluate(part, state, kb, b)) {
            out.push_back(m_text.substr(part.position, part.end - part.position));
        }
    }
    return out;
}

} // namespace evlm
