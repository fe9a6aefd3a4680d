#include "robot/ur/emulator/urscript.h"

#include "robot/ur/emulator/controller.h"
#include "robot/ur/emulator/scriptsockets.h"

#include <array>
#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

namespace evlm::ur::emulator::urscript {

namespace {

constexpr std::size_t kMaxProgram = 1u << 20;
constexpr int kMaxDepth = 64;
constexpr long kMaxStepsWithoutWaiting = 200000;

// ---------------------------------------------------------------------------------------------
// Tokens

struct Token {
    enum Kind { Name, Number, String, Op, Newline, End } kind = End;
    std::string text;
    double number = 0.0;
    int line = 1, column = 1;
};

std::vector<Token> tokenize(std::string_view src) {
    std::vector<Token> out;
    int line = 1, column = 1;
    std::size_t i = 0;
    auto advance = [&](std::size_t n) {
        for (std::size_t k = 0; k < n; ++k, ++i) {
            if (src[i] == '\n') {
                ++line;
                column = 1;
            } else {
                ++column;
            }
        }
    };
    while (i < src.size()) {
        const char c = src[i];
        if (c == '#') {
            while (i < src.size() && src[i] != '\n')
                advance(1);
            continue;
        }
        if (c == '\n') {
            out.push_back({Token::Newline, "\n", 0, line, column});
            advance(1);
            continue;
        }
        if (c == ' ' || c == '\t' || c == '\r') {
            advance(1);
            continue;
        }
        Token t;
        t.line = line;
        t.column = column;
        if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
            std::size_t n = 0;
            while (i + n < src.size() &&
                   (std::isalnum(static_cast<unsigned char>(src[i + n])) || src[i + n] == '_'))
                ++n;
            t.kind = Token::Name;
            t.text = std::string(src.substr(i, n));
            advance(n);
        } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                   (c == '.' && i + 1 < src.size() &&
                    std::isdigit(static_cast<unsigned char>(src[i + 1])))) {
            std::size_t n = 0;
            while (i + n < src.size() &&
                   (std::isdigit(static_cast<unsigned char>(src[i + n])) || src[i + n] == '.' ||
                    src[i + n] == 'e' || src[i + n] == 'E' ||
                    ((src[i + n] == '-' || src[i + n] == '+') && n > 0 &&
                     (src[i + n - 1] == 'e' || src[i + n - 1] == 'E'))))
                ++n;
            const std::string_view digits = src.substr(i, n);
            t.kind = Token::Number;
            const auto [end, ec] =
                std::from_chars(digits.data(), digits.data() + digits.size(), t.number);
            if (ec != std::errc() || end != digits.data() + digits.size() ||
                !std::isfinite(t.number))
                throw ScriptError(line, column, "'" + std::string(digits) + "' is not a number");
            t.text = std::string(digits);
            advance(n);
        } else if (c == '"' || c == '\'') {
            std::size_t n = 1;
            while (i + n < src.size() && src[i + n] != c && src[i + n] != '\n')
                ++n;
            if (i + n >= src.size() || src[i + n] != c)
                throw ScriptError(line, column, "a string that does not end on its line");
            t.kind = Token::String;
            t.text = std::string(src.substr(i + 1, n - 1));
            advance(n + 1);
        } else {
            static const std::array<std::string_view, 6> twoChar = {
                "==", "!=", "<=", ">=", "->", "**"};
            std::string op(1, c);
            if (i + 1 < src.size())
                for (const std::string_view two : twoChar)
                    if (src.substr(i, 2) == two)
                        op = std::string(two);
            if (op.size() == 1 && std::string_view("()[],:=<>+-*/%").find(c) == std::string::npos)
                throw ScriptError(
                    line, column,
                    std::string("unexpected character '") +
                        (std::isprint(static_cast<unsigned char>(c))
                             ? std::string(1, c)
                             : "\\x" + std::to_string(static_cast<unsigned char>(c))) +
                        "'");
            t.kind = Token::Op;
            t.text = op;
            advance(op.size());
        }
        out.push_back(std::move(t));
    }
    out.push_back({Token::End, "", 0, line, column});
    return out;
}

} // namespace

// ---------------------------------------------------------------------------------------------
// Syntax tree

struct Expr;
using ExprPtr = std::unique_ptr<Expr>;
struct Expr {
    enum Kind { Number, Bool, String, Name, List, Pose, Unary, Binary, Call, Index } kind = Number;
    int line = 0, column = 0;
    double number = 0.0;
    bool boolean = false;
    std::string text; ///< the name, string, operator or function
    std::vector<ExprPtr> items;
    std::vector<std::string> argNames; ///< a call's keyword names ("" for positional)
};

struct Stmt;
using StmtPtr = std::unique_ptr<Stmt>;
using Block = std::vector<StmtPtr>;
struct Stmt {
    enum Kind {
        Eval,
        Assign,
        If,
        While,
        Break,
        Continue,
        Return,
        Halt,
        Def,
        Run,
        Kill,
        Join
    } kind = Eval;
    int line = 0, column = 0;
    std::string name;
    ExprPtr target; ///< an element assignment's `list[i]`
    ExprPtr value;
    bool global = false;
    std::vector<std::pair<ExprPtr, Block>> branches; ///< if / elif / else (null condition)
    Block body;
    std::vector<std::string> params;
    bool isThread = false;
};

struct Program {
    std::string name;
    Block body;
    std::map<std::string, const Stmt*, std::less<>> functions;
};

namespace {

class Parser {
public:
    explicit Parser(std::vector<Token> tokens)
        : m_t(std::move(tokens)) {}

    std::shared_ptr<Program> program() {
        auto p = std::make_shared<Program>();
        skipNewlines();
        const Token& kw = peek();
        if (kw.kind != Token::Name || (kw.text != "def" && kw.text != "sec"))
            error(kw, "a program starts with 'def name():'");
        next();
        p->name = expectName("the program's name");
        expectOp("(");
        expectOp(")");
        expectOp(":");
        p->body = block(1, {"end"});
        expectKeyword("end");
        skipNewlines();
        if (peek().kind != Token::End)
            error(peek(), "text after the program's 'end'");
        m_program = p.get();
        collect(p->body, *p);
        return p;
    }

private:
    void collect(const Block& b, Program& p) {
        for (const StmtPtr& s : b) {
            if (s->kind == Stmt::Def) {
                if (!p.functions.emplace(s->name, s.get()).second)
                    throw ScriptError(s->line, s->column, "'" + s->name + "' is defined twice");
                collect(s->body, p);
            }
        }
    }

    const Token& peek(std::size_t ahead = 0) const {
        return m_t[std::min(m_i + ahead, m_t.size() - 1)];
    }
    const Token& next() {
        const Token& t = peek();
        if (m_i < m_t.size() - 1)
            ++m_i;
        return t;
    }
    [[noreturn]] void error(const Token& t, const std::string& what) const {
        throw ScriptError(t.line, t.column,
                          what + (t.kind == Token::End       ? " (at the end of the program)"
                                  : t.kind == Token::Newline ? " (at the end of the line)"
                                                             : " (at '" + t.text + "')"));
    }
    bool isOp(std::string_view op) const { return peek().kind == Token::Op && peek().text == op; }
    bool isKeyword(std::string_view kw) const {
        return peek().kind == Token::Name && peek().text == kw;
    }
    void expectOp(std::string_view op) {
        if (!isOp(op))
            error(peek(), "'" + std::string(op) + "' expected");
        next();
    }
    void expectKeyword(std::string_view kw) {
        if (!isKeyword(kw))
            error(peek(), "'" + std::string(kw) + "' expected");
        next();
    }
    std::string expectName(const std::string& what) {
        if (peek().kind != Token::Name || isReserved(peek().text))
            error(peek(), what + " expected");
        return next().text;
    }
    static bool isReserved(std::string_view s) {
        static const std::set<std::string_view> words = {
            "def",   "sec",      "thread", "if",   "elif",   "else",  "while", "end",
            "break", "continue", "return", "halt", "global", "local", "run",   "kill",
            "join",  "and",      "or",     "not",  "True",   "False"};
        return words.contains(s);
    }
    void skipNewlines() {
        while (peek().kind == Token::Newline)
            next();
    }
    void endOfStatement() {
        if (peek().kind != Token::Newline && peek().kind != Token::End && !isKeyword("end") &&
            !isKeyword("else") && !isKeyword("elif"))
            error(peek(), "the end of the statement expected");
    }

    Block block(int depth, std::initializer_list<std::string_view> enders) {
        if (depth > kMaxDepth)
            error(peek(), "blocks nested more than 64 deep");
        Block b;
        while (true) {
            skipNewlines();
            if (peek().kind == Token::End)
                error(peek(), "'end' expected");
            for (const std::string_view e : enders)
                if (isKeyword(e))
                    return b;
            b.push_back(statement(depth));
        }
    }

    StmtPtr statement(int depth) {
        auto s = std::make_unique<Stmt>();
        const Token& t = peek();
        s->line = t.line;
        s->column = t.column;
        if (t.kind == Token::Name && keywordStatement(s.get(), t.text, depth))
            return s;
        ExprPtr e = expression(depth);
        if (isOp("=")) {
            if (e->kind != Expr::Index)
                error(peek(), "only a name or a list element can be assigned");
            next();
            s->kind = Stmt::Assign;
            s->target = std::move(e);
            s->value = expression(depth);
        } else {
            s->kind = Stmt::Eval;
            s->value = std::move(e);
        }
        endOfStatement();
        return s;
    }

    /// A statement a keyword starts, or a name assigned; false when the statement is neither
    /// (an expression, or an element assigned).
    bool keywordStatement(Stmt* s, const std::string word, int depth) {
        if (word == "def" || word == "thread") {
            definition(s, word, depth);
            return true;
        }
        if (word == "if") {
            conditional(s, depth);
            return true;
        }
        if (word == "while") {
            next();
            s->kind = Stmt::While;
            s->value = expression(depth);
            expectOp(":");
            s->body = block(depth + 1, {"end"});
            expectKeyword("end");
            return true;
        }
        if (word == "break" || word == "continue" || word == "halt") {
            next();
            s->kind = word == "break"      ? Stmt::Break
                      : word == "continue" ? Stmt::Continue
                                           : Stmt::Halt;
            endOfStatement();
            return true;
        }
        if (word == "return") {
            next();
            s->kind = Stmt::Return;
            if (peek().kind != Token::Newline && !isKeyword("end"))
                s->value = expression(depth);
            endOfStatement();
            return true;
        }
        if (word == "kill" || word == "join") {
            next();
            s->kind = word == "kill" ? Stmt::Kill : Stmt::Join;
            s->name = expectName("a thread handle");
            endOfStatement();
            return true;
        }
        if (word == "global" || word == "local") {
            next();
            s->global = word == "global";
            s->kind = Stmt::Assign;
            s->name = expectName("a variable name");
            expectOp("=");
            s->value = expression(depth);
            endOfStatement();
            return true;
        }
        if (!isReserved(word) && peek(1).kind == Token::Op && peek(1).text == "=") {
            next();
            next();
            s->name = word;
            if (isKeyword("run")) {
                next();
                s->kind = Stmt::Run;
                s->value = std::make_unique<Expr>();
                s->value->text = expectName("a thread name");
                expectOp("(");
                expectOp(")");
            } else {
                s->kind = Stmt::Assign;
                s->value = expression(depth);
            }
            endOfStatement();
            return true;
        }
        return false;
    }

    /// def NAME(PARAMS): ... end, or thread NAME(): ... end.
    void definition(Stmt* s, const std::string& word, int depth) {
        next();
        s->kind = Stmt::Def;
        s->isThread = word == "thread";
        s->name = expectName("a function name");
        expectOp("(");
        while (!isOp(")")) {
            s->params.push_back(expectName("a parameter name"));
            if (!isOp(")"))
                expectOp(",");
        }
        expectOp(")");
        expectOp(":");
        s->body = block(depth + 1, {"end"});
        expectKeyword("end");
    }

    /// if COND: ... [elif COND: ...]* [else: ...] end.
    void conditional(Stmt* s, int depth) {
        next();
        ExprPtr cond = expression(depth);
        expectOp(":");
        s->kind = Stmt::If;
        s->branches.emplace_back(std::move(cond), block(depth + 1, {"elif", "else", "end"}));
        while (isKeyword("elif")) {
            next();
            ExprPtr c = expression(depth);
            expectOp(":");
            s->branches.emplace_back(std::move(c), block(depth + 1, {"elif", "else", "end"}));
        }
        if (isKeyword("else")) {
            next();
            expectOp(":");
            s->branches.emplace_back(nullptr, block(depth + 1, {"end"}));
        }
        expectKeyword("end");
    }

    ExprPtr make(Expr::Kind kind, const Token& at) {
        auto e = std::make_unique<Expr>();
        e->kind = kind;
        e->line = at.line;
        e->column = at.column;
        return e;
    }

    ExprPtr expression(int depth) {
        if (depth > kMaxDepth)
            error(peek(), "an expression nested more than 64 deep");
        return binary(0, depth);
    }

    static int precedence(const Token& t) {
        if (t.kind == Token::Name)
            return t.text == "or" ? 1 : t.text == "and" ? 2 : -1;
        if (t.kind != Token::Op)
            return -1;
        const std::string& o = t.text;
        if (o == "==" || o == "!=" || o == "<" || o == "<=" || o == ">" || o == ">=")
            return 4;
        if (o == "+" || o == "-")
            return 5;
        if (o == "*" || o == "/" || o == "%")
            return 6;
        return -1;
    }

    ExprPtr binary(int minPrecedence, int depth) {
        ExprPtr lhs = unary(depth);
        while (true) {
            const Token& op = peek();
            const int p = precedence(op);
            if (p < 0 || p < minPrecedence)
                return lhs;
            next();
            ExprPtr rhs = binary(p + 1, depth + 1);
            auto e = make(Expr::Binary, op);
            e->text = op.text;
            e->items.push_back(std::move(lhs));
            e->items.push_back(std::move(rhs));
            lhs = std::move(e);
        }
    }

    ExprPtr unary(int depth) {
        if (depth > kMaxDepth)
            error(peek(), "an expression nested more than 64 deep");
        const Token& t = peek();
        if (isOp("-") || isKeyword("not")) {
            next();
            auto e = make(Expr::Unary, t);
            e->text = t.text;
            e->items.push_back(unary(depth + 1));
            return e;
        }
        return postfix(depth);
    }

    ExprPtr postfix(int depth) {
        ExprPtr e = primaryExpr(depth);
        while (true) {
            const Token& t = peek();
            if (isOp("(") && e->kind == Expr::Name) {
                next();
                auto call = make(Expr::Call, t);
                call->text = e->text;
                call->line = e->line;
                call->column = e->column;
                while (!isOp(")")) {
                    if (peek().kind == Token::Name && peek(1).kind == Token::Op &&
                        peek(1).text == "=") {
                        call->argNames.push_back(next().text);
                        next();
                    } else {
                        call->argNames.emplace_back();
                    }
                    call->items.push_back(expression(depth + 1));
                    if (!isOp(")") && !isOp(","))
                        error(peek(), "',' or ')' expected in the call of " + call->text + "()");
                    if (isOp(","))
                        next();
                }
                next();
                e = std::move(call);
            } else if (isOp("[")) {
                next();
                auto index = make(Expr::Index, t);
                index->items.push_back(std::move(e));
                index->items.push_back(expression(depth + 1));
                expectOp("]");
                e = std::move(index);
            } else {
                return e;
            }
        }
    }

    ExprPtr primaryExpr(int depth) {
        const Token& t = peek();
        switch (t.kind) {
        case Token::Number: {
            next();
            auto e = make(Expr::Number, t);
            e->number = t.number;
            return e;
        }
        case Token::String: {
            next();
            auto e = make(Expr::String, t);
            e->text = t.text;
            return e;
        }
        case Token::Name: {
            if (t.text == "True" || t.text == "False") {
                next();
                auto e = make(Expr::Bool, t);
                e->boolean = t.text == "True";
                return e;
            }
            if (t.text == "p" && peek(1).kind == Token::Op && peek(1).text == "[") {
                next();
                auto e = list(Expr::Pose, depth);
                if (e->items.size() != 6)
                    throw ScriptError(t.line, t.column, "a pose p[...] has six numbers");
                return e;
            }
            if (isReserved(t.text))
                error(t, "an expression expected");
            next();
            auto e = make(Expr::Name, t);
            e->text = t.text;
            return e;
        }
        case Token::Op:
            if (t.text == "(") {
                next();
                ExprPtr e = expression(depth + 1);
                expectOp(")");
                return e;
            }
            if (t.text == "[")
                return list(Expr::List, depth);
            break;
        default:
            break;
        }
        error(t, "an expression expected");
    }

    ExprPtr list(Expr::Kind kind, int depth) {
        const Token& open = peek();
        expectOp("[");
        auto e = make(kind, open);
        while (!isOp("]")) {
            e->items.push_back(expression(depth + 1));
            if (!isOp("]") && !isOp(","))
                error(peek(), "',' or ']' expected in a list");
            if (isOp(","))
                next();
        }
        next();
        return e;
    }

    std::vector<Token> m_t;
    std::size_t m_i = 0;
    Program* m_program = nullptr;
};

// ---------------------------------------------------------------------------------------------
// Values

struct Value;
using List = std::vector<Value>;
struct Value {
    enum Kind { None, Bool, Number, String, ListV, Pose, Thread } kind = None;
    double number = 0.0;
    bool boolean = false;
    std::string text;
    std::shared_ptr<List> list;
    std::array<double, 6> pose{};
    int thread = 0;

    static Value of(double n) {
        Value v;
        v.kind = Number;
        v.number = n;
        return v;
    }
    static Value of(bool b) {
        Value v;
        v.kind = Bool;
        v.boolean = b;
        return v;
    }
    static Value ofPose(const std::array<double, 6>& p) {
        Value v;
        v.kind = Pose;
        v.pose = p;
        return v;
    }
    static Value ofList(std::vector<double> xs) {
        Value v;
        v.kind = ListV;
        v.list = std::make_shared<List>();
        for (const double x : xs)
            v.list->push_back(of(x));
        return v;
    }
};

std::string kindName(const Value& v) {
    switch (v.kind) {
    case Value::None:
        return "nothing";
    case Value::Bool:
        return "a boolean";
    case Value::Number:
        return "a number";
    case Value::String:
        return "a string";
    case Value::ListV:
        return "a list";
    case Value::Pose:
        return "a pose";
    case Value::Thread:
        return "a thread";
    }
    return "?";
}

std::string toText(const Value& v) {
    auto number = [](double x) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.6g", x);
        return std::string(buf);
    };
    switch (v.kind) {
    case Value::None:
        return "None";
    case Value::Bool:
        return v.boolean ? "True" : "False";
    case Value::Number:
        return number(v.number);
    case Value::String:
        return v.text;
    case Value::ListV: {
        std::string s = "[";
        for (std::size_t i = 0; i < v.list->size(); ++i)
            s += (i ? ", " : "") + toText((*v.list)[i]);
        return s + "]";
    }
    case Value::Pose: {
        std::string s = "p[";
        for (std::size_t i = 0; i < 6; ++i)
            s += (i ? ", " : "") + number(v.pose[i]);
        return s + "]";
    }
    case Value::Thread:
        return "thread " + std::to_string(v.thread);
    }
    return "";
}

// ---------------------------------------------------------------------------------------------
// The interpreter: one per program run. Threads share the program's variables; a global lock
// is held while any of them evaluates and released while one waits (a motion, sleep, sync), so
// the watchdog thread runs while the main thread's movel blocks.

enum class Flow { Normal, Break, Continue, Return, Halt };

class Interpreter {
public:
    Interpreter(const Program& program, Controller& controller)
        : m_program(program)
        , m_c(controller) {}

    void runMain() {
        // The main thread is the program's first runner (lockstep.h): it starts in the next
        // period and runs in its turns; its end ends every thread it started.
        const int runner = m_c.addProgramThread();
        m_c.beginProgramThread(runner);
        std::unique_lock lock(m_gil);
        Frame frame;
        frame.isMain = true;
        try {
            Value ignored;
            execBlock(m_program.body, frame, lock, ignored);
        } catch (const ScriptError&) {
            endMain(lock, runner);
            throw;
        }
        endMain(lock, runner);
        std::lock_guard e(m_errorMutex);
        if (m_threadError)
            throw *m_threadError;
    }

private:
    struct Frame {
        bool isMain = false;
        std::map<std::string, Value, std::less<>> locals;
        std::set<std::string, std::less<>> globals; ///< names declared global here
        long steps = 0;
        std::atomic<bool>* killed = nullptr;
    };

    struct ThreadSlot {
        std::thread thread;
        std::atomic<bool> killed{false};
        std::atomic<bool> done{false}; ///< its body has ended (it no longer runs in turns)
        int runner = 0;
    };

    /// The main program's end: every thread it started ends at its next turn, then is joined.
    void endMain(std::unique_lock<std::mutex>& lock, int runner) {
        m_halt = true;
        for (auto& [id, slot] : m_threads) {
            slot->killed = true;
            m_c.cancelProgramThread(slot->runner);
        }
        lock.unlock();
        m_c.endProgramThread(runner);
        joinAll();
    }

    [[noreturn]] void fail(int line, int column, const std::string& what) {
        throw ScriptError(line, column, what);
    }

    bool mustEnd(const Frame& f) const {
        return m_halt || (f.killed && f.killed->load()) || m_c.programMustEnd();
    }

    // Releases the global lock around a wait on the controller.
    template <typename F>
    auto waiting(std::unique_lock<std::mutex>& lock, Frame& f, F&& wait) {
        f.steps = 0;
        lock.unlock();
        struct Relock {
            std::unique_lock<std::mutex>& l;
            ~Relock() { l.lock(); }
        } relock{lock};
        return wait();
    }

    Flow execBlock(const Block& block, Frame& f, std::unique_lock<std::mutex>& lock, Value& ret) {
        for (const StmtPtr& s : block) {
            const Flow flow = exec(*s, f, lock, ret);
            if (flow != Flow::Normal)
                return flow;
        }
        return Flow::Normal;
    }

    Flow exec(const Stmt& s, Frame& f, std::unique_lock<std::mutex>& lock, Value& ret) {
        if (mustEnd(f))
            return Flow::Halt;
        if (++f.steps > kMaxStepsWithoutWaiting)
            fail(s.line, s.column,
                 "the program ran " + std::to_string(kMaxStepsWithoutWaiting) +
                     " statements without waiting (no motion, sleep or sync): the controller "
                     "would fall behind");
        switch (s.kind) {
        case Stmt::Eval:
            // A critical section: threads here switch only where one waits, so it holds.
            if (s.value->kind == Expr::Name &&
                (s.value->text == "enter_critical" || s.value->text == "exit_critical"))
                return Flow::Normal;
            eval(*s.value, f, lock);
            return Flow::Normal;
        case Stmt::Assign: {
            Value v = eval(*s.value, f, lock);
            if (s.target) {
                Value& list = lookUpRef(*s.target->items[0], f);
                const Value index = eval(*s.target->items[1], f, lock);
                elementRef(list, index, *s.target) = std::move(v);
            } else {
                assign(s.name, std::move(v), f, s.global);
            }
            return Flow::Normal;
        }
        case Stmt::If:
            for (const auto& [cond, body] : s.branches)
                if (!cond || truth(eval(*cond, f, lock), *cond))
                    return execBlock(body, f, lock, ret);
            return Flow::Normal;
        case Stmt::While:
            while (truth(eval(*s.value, f, lock), *s.value)) {
                const Flow flow = execBlock(s.body, f, lock, ret);
                if (flow == Flow::Break)
                    break;
                if (flow == Flow::Return || flow == Flow::Halt)
                    return flow;
                if (mustEnd(f))
                    return Flow::Halt;
            }
            return Flow::Normal;
        case Stmt::Break:
            return Flow::Break;
        case Stmt::Continue:
            return Flow::Continue;
        case Stmt::Return:
            if (s.value)
                ret = eval(*s.value, f, lock);
            return Flow::Return;
        case Stmt::Halt:
            // halt ends the whole program from any thread: a motion in progress stops too.
            m_halt = true;
            m_c.requestProgramEnd();
            return Flow::Halt;
        case Stmt::Def:
            return Flow::Normal; // collected at parse time
        case Stmt::Run: {
            const auto it = m_program.functions.find(s.value->text);
            if (it == m_program.functions.end() || !it->second->isThread)
                fail(s.line, s.column, "'" + s.value->text + "' is not a thread");
            const Stmt* body = it->second;
            const int id = ++m_threadCount;
            auto slot = std::make_unique<ThreadSlot>();
            ThreadSlot* started = slot.get();
            started->runner = m_c.addProgramThread(); // its first turn follows this one's
            try {
                slot->thread = std::thread([this, body, started] { threadMain(*body, *started); });
            } catch (const std::system_error&) {
                m_c.endProgramThread(started->runner);
                fail(s.line, s.column, "the controller cannot start another thread");
            }
            m_threads[id] = std::move(slot);
            Value handle;
            handle.kind = Value::Thread;
            handle.thread = id;
            assign(s.name, handle, f, false);
            return Flow::Normal;
        }
        case Stmt::Kill:
        case Stmt::Join: {
            const Value handle = lookUp(s.name, f, s.line, s.column);
            if (handle.kind != Value::Thread)
                fail(s.line, s.column, "'" + s.name + "' is not a thread handle");
            const auto it = m_threads.find(handle.thread);
            if (it == m_threads.end())
                return Flow::Normal;
            std::unique_ptr<ThreadSlot> slot = std::move(it->second);
            m_threads.erase(it);
            if (s.kind == Stmt::Kill) {
                slot->killed = true;
                m_c.cancelProgramThread(slot->runner);
            }
            // Waits in step with the clock for the thread's body to end; a thread that has not
            // ended when the program must is joined with the rest at the program's end.
            const bool ended =
                waiting(lock, f, [&] { return m_c.waitFor([&] { return slot->done.load(); }); });
            if (ended && slot->thread.joinable())
                slot->thread.join();
            else if (!ended)
                m_unjoined.push_back(std::move(slot));
            return Flow::Normal;
        }
        }
        return Flow::Normal;
    }

    void threadMain(const Stmt& body, ThreadSlot& slot) {
        m_c.beginProgramThread(slot.runner);
        std::unique_lock lock(m_gil);
        Frame frame;
        frame.killed = &slot.killed;
        try {
            Value ret;
            execBlock(body.body, frame, lock, ret);
        } catch (const ScriptError& e) {
            std::lock_guard g(m_errorMutex);
            if (!m_threadError)
                m_threadError = e;
            m_halt = true;
            m_c.requestProgramEnd();
        }
        if (lock.owns_lock())
            lock.unlock();
        slot.done = true;
        m_c.endProgramThread(slot.runner);
    }

    void joinAll() {
        std::vector<std::unique_ptr<ThreadSlot>> threads;
        {
            std::lock_guard lock(m_gil);
            for (auto& [id, slot] : m_threads)
                threads.push_back(std::move(slot));
            m_threads.clear();
            for (auto& slot : m_unjoined)
                threads.push_back(std::move(slot));
            m_unjoined.clear();
        }
        for (auto& slot : threads) {
            slot->killed = true;
            m_c.cancelProgramThread(slot->runner);
            if (slot->thread.joinable())
                slot->thread.join();
        }
    }

    void assign(const std::string& name, Value v, Frame& f, bool declareGlobal) {
        if (declareGlobal)
            f.globals.insert(name);
        if (f.isMain || f.globals.contains(name) ||
            (!f.locals.contains(name) && m_globals.contains(name) && f.isMain))
            m_globals[name] = std::move(v);
        else
            f.locals[name] = std::move(v);
    }

    Value lookUp(const std::string& name, Frame& f, int line, int column) {
        if (const auto it = f.locals.find(name); it != f.locals.end())
            return it->second;
        if (const auto it = m_globals.find(name); it != m_globals.end())
            return it->second;
        fail(line, column, "the variable '" + name + "' is not defined");
    }

    Value& lookUpRef(const Expr& e, Frame& f) {
        if (e.kind != Expr::Name)
            fail(e.line, e.column, "only a named list's element can be assigned");
        if (const auto it = f.locals.find(e.text); it != f.locals.end())
            return it->second;
        if (const auto it = m_globals.find(e.text); it != m_globals.end())
            return it->second;
        fail(e.line, e.column, "the variable '" + e.text + "' is not defined");
    }

    Value& elementRef(Value& container, const Value& index, const Expr& at) {
        const int i = indexOf(index, at);
        if (container.kind == Value::ListV) {
            if (i < 0 || static_cast<std::size_t>(i) >= container.list->size())
                fail(at.line, at.column, "index " + std::to_string(i) + " is outside the list");
            if (container.list.use_count() > 1) // lists are values: copy before writing
                container.list = std::make_shared<List>(*container.list);
            return (*container.list)[static_cast<std::size_t>(i)];
        }
        fail(at.line, at.column,
             "only a list's element can be assigned, not " + kindName(container) + "'s");
    }

    int indexOf(const Value& v, const Expr& at) {
        if (v.kind != Value::Number || v.number != std::floor(v.number) || std::abs(v.number) > 1e6)
            fail(at.line, at.column, "an index must be a whole number");
        return static_cast<int>(v.number);
    }

    bool truth(const Value& v, const Expr& at) {
        if (v.kind == Value::Bool)
            return v.boolean;
        if (v.kind == Value::Number)
            return v.number != 0.0;
        fail(at.line, at.column, "a condition must be a boolean, not " + kindName(v));
    }

    double number(const Value& v, const Expr& at, std::string_view what) {
        if (v.kind == Value::Number)
            return v.number;
        if (v.kind == Value::Bool)
            return v.boolean ? 1.0 : 0.0;
        fail(at.line, at.column, std::string(what) + " must be a number, not " + kindName(v));
    }

    std::array<double, 6> six(const Value& v, const Expr& at, std::string_view what) {
        std::array<double, 6> out{};
        if (v.kind == Value::Pose)
            return v.pose;
        if (v.kind == Value::ListV && v.list->size() == 6) {
            for (std::size_t i = 0; i < 6; ++i)
                out[i] = number((*v.list)[i], at, what);
            return out;
        }
        fail(at.line, at.column, std::string(what) + " must be six numbers, not " + kindName(v));
    }

    Value eval(const Expr& e, Frame& f, std::unique_lock<std::mutex>& lock) {
        switch (e.kind) {
        case Expr::Number:
            return Value::of(e.number);
        case Expr::Bool:
            return Value::of(e.boolean);
        case Expr::String: {
            Value v;
            v.kind = Value::String;
            v.text = e.text;
            return v;
        }
        case Expr::Name:
            return lookUp(e.text, f, e.line, e.column);
        case Expr::List: {
            Value v;
            v.kind = Value::ListV;
            v.list = std::make_shared<List>();
            for (const ExprPtr& item : e.items)
                v.list->push_back(eval(*item, f, lock));
            return v;
        }
        case Expr::Pose: {
            std::array<double, 6> p{};
            for (std::size_t i = 0; i < 6; ++i)
                p[i] = number(eval(*e.items[i], f, lock), *e.items[i], "a pose's element");
            return Value::ofPose(p);
        }
        case Expr::Unary: {
            const Value v = eval(*e.items[0], f, lock);
            if (e.text == "not")
                return Value::of(!truth(v, e));
            if (v.kind == Value::ListV)
                return elementwise("*", v, Value::of(-1.0), e);
            return Value::of(-number(v, e, "the operand of '-'"));
        }
        case Expr::Binary:
            return binary(e, f, lock);
        case Expr::Index: {
            const Value base = eval(*e.items[0], f, lock);
            const int i = indexOf(eval(*e.items[1], f, lock), e);
            if (base.kind == Value::Pose && i >= 0 && i < 6)
                return Value::of(base.pose[static_cast<std::size_t>(i)]);
            if (base.kind == Value::ListV && i >= 0 &&
                static_cast<std::size_t>(i) < base.list->size())
                return (*base.list)[static_cast<std::size_t>(i)];
            fail(e.line, e.column, "index " + std::to_string(i) + " is outside " + kindName(base));
        }
        case Expr::Call:
            return call(e, f, lock);
        }
        return {};
    }

    Value binary(const Expr& e, Frame& f, std::unique_lock<std::mutex>& lock) {
        const std::string& op = e.text;
        if (op == "and") {
            if (!truth(eval(*e.items[0], f, lock), e))
                return Value::of(false);
            return Value::of(truth(eval(*e.items[1], f, lock), e));
        }
        if (op == "or") {
            if (truth(eval(*e.items[0], f, lock), e))
                return Value::of(true);
            return Value::of(truth(eval(*e.items[1], f, lock), e));
        }
        const Value a = eval(*e.items[0], f, lock);
        const Value b = eval(*e.items[1], f, lock);
        if (op == "==" || op == "!=") {
            bool equal = false;
            if (a.kind == Value::String && b.kind == Value::String)
                equal = a.text == b.text;
            else if ((a.kind == Value::Number || a.kind == Value::Bool) &&
                     (b.kind == Value::Number || b.kind == Value::Bool))
                equal = number(a, e, "") == number(b, e, "");
            else if (a.kind == Value::Pose && b.kind == Value::Pose)
                equal = a.pose == b.pose;
            else
                equal = a.kind == Value::None && b.kind == Value::None;
            return Value::of(op == "==" ? equal : !equal);
        }
        if (op == "+" && a.kind == Value::String && b.kind == Value::String) {
            Value v = a;
            v.text += b.text;
            return v;
        }
        if ((a.kind == Value::ListV || b.kind == Value::ListV) &&
            (op == "+" || op == "-" || op == "*" || op == "/"))
            return elementwise(op, a, b, e);
        if ((op == "+" || op == "-") && a.kind == Value::Pose && b.kind == Value::Pose) {
            Value v = a;
            for (std::size_t i = 0; i < 6; ++i)
                v.pose[i] += op == "+" ? b.pose[i] : -b.pose[i];
            return v;
        }
        const double x = number(a, *e.items[0], "the left of '" + op + "'");
        const double y = number(b, *e.items[1], "the right of '" + op + "'");
        if (op == "<")
            return Value::of(x < y);
        if (op == "<=")
            return Value::of(x <= y);
        if (op == ">")
            return Value::of(x > y);
        if (op == ">=")
            return Value::of(x >= y);
        if (op == "+")
            return Value::of(x + y);
        if (op == "-")
            return Value::of(x - y);
        if (op == "*")
            return Value::of(x * y);
        if (op == "/" || op == "%") {
            if (y == 0.0)
                fail(e.line, e.column, "division by zero");
            return Value::of(op == "/" ? x / y : std::fmod(x, y));
        }
        fail(e.line, e.column, "the operator '" + op + "' is not supported");
    }

    /// A list and a list of its length, or a list and a number: element by element.
    Value elementwise(const std::string& op, const Value& a, const Value& b, const Expr& e) {
        const std::size_t n = a.kind == Value::ListV ? a.list->size() : b.list->size();
        if (a.kind == Value::ListV && b.kind == Value::ListV && b.list->size() != n)
            fail(e.line, e.column, "'" + op + "' of lists of different lengths");
        const Expr& left = *e.items[0];
        const Expr& right = e.items.size() > 1 ? *e.items[1] : e; // a unary minus has one
        std::vector<double> out;
        for (std::size_t i = 0; i < n; ++i) {
            const double x = a.kind == Value::ListV ? number((*a.list)[i], left, "a list's element")
                                                    : number(a, left, "the left of '" + op + "'");
            const double y = b.kind == Value::ListV
                                 ? number((*b.list)[i], right, "a list's element")
                                 : number(b, right, "the right of '" + op + "'");
            if (op == "/" && y == 0.0)
                fail(e.line, e.column, "division by zero");
            out.push_back(op == "+" ? x + y : op == "-" ? x - y : op == "*" ? x * y : x / y);
        }
        return Value::ofList(out);
    }

    struct Args {
        std::vector<Value> values;
        std::vector<std::string> names;
        const Expr* call = nullptr;
        /// The argument at `position`, or the keyword `name`; nullopt when neither is given.
        std::optional<Value> get(std::size_t position, std::string_view name) const {
            std::size_t positional = 0;
            for (std::size_t i = 0; i < values.size(); ++i) {
                if (names[i].empty()) {
                    if (positional++ == position)
                        return values[i];
                } else if (names[i] == name) {
                    return values[i];
                }
            }
            return std::nullopt;
        }
    };

    Value need(const Args& a, std::size_t position, std::string_view name) {
        if (auto v = a.get(position, name))
            return *v;
        fail(a.call->line, a.call->column,
             a.call->text + "() needs its argument '" + std::string(name) + "'");
    }

    double numberArg(const Args& a, std::size_t position, std::string_view name,
                     std::optional<double> fallback = std::nullopt) {
        const auto v = a.get(position, name);
        if (!v) {
            if (fallback)
                return *fallback;
            need(a, position, name);
        }
        const double x = number(*v, *a.call, a.call->text + "()'s '" + std::string(name) + "'");
        if (!std::isfinite(x))
            fail(a.call->line, a.call->column,
                 a.call->text + "()'s '" + std::string(name) + "' is not finite");
        return x;
    }

    std::array<double, 6> sixArg(const Args& a, std::size_t position, std::string_view name) {
        return six(need(a, position, name), *a.call,
                   a.call->text + "()'s '" + std::string(name) + "'");
    }

    Value motion(MotionEnd end, const Expr& at, std::string_view what) {
        if (end == MotionEnd::Unreachable)
            fail(at.line, at.column,
                 std::string(what) + ": no inverse kinematics solution reaches the target "
                                     "(outside the arm's reach or joint limits)");
        return {};
    }

    Value call(const Expr& e, Frame& f, std::unique_lock<std::mutex>& lock) {
        Args a;
        a.call = &e;
        for (std::size_t i = 0; i < e.items.size(); ++i) {
            a.values.push_back(eval(*e.items[i], f, lock));
            a.names.push_back(e.argNames[i]);
        }
        const std::string& name = e.text;

        if (const auto it = m_program.functions.find(name);
            it != m_program.functions.end() && !it->second->isThread) {
            const Stmt& def = *it->second;
            if (a.values.size() != def.params.size())
                fail(e.line, e.column,
                     name + "() takes " + std::to_string(def.params.size()) + " arguments, not " +
                         std::to_string(a.values.size()));
            if (++m_depth > kMaxDepth) {
                --m_depth;
                fail(e.line, e.column, "functions call each other more than 64 deep");
            }
            Frame inner;
            inner.killed = f.killed;
            for (std::size_t i = 0; i < def.params.size(); ++i)
                inner.locals[def.params[i]] = a.values[i];
            Value ret;
            const Flow flow = execBlock(def.body, inner, lock, ret);
            --m_depth;
            f.steps += inner.steps;
            if (flow == Flow::Halt)
                m_halt = m_halt || mustEnd(f);
            return ret;
        }

        using Group = std::optional<Value> (Interpreter::*)(
            const std::string&, const Args&, const Expr&, Frame&, std::unique_lock<std::mutex>&);
        for (const Group group :
             {&Interpreter::motionCall, &Interpreter::ioCall, &Interpreter::kinematicsCall,
              &Interpreter::settingCall, &Interpreter::mathCall, &Interpreter::streamed,
              &Interpreter::socketCall})
            if (auto v = (this->*group)(name, a, e, f, lock))
                return *v;
        fail(e.line, e.column, "the function '" + name + "' is not defined");
    }

    /// movej, movel, stopj, stopl, sleep, sync: what waits on the arm or the clock; nullopt for
    /// another name.
    std::optional<Value> motionCall(const std::string& name, const Args& a, const Expr& e, Frame& f,
                                    std::unique_lock<std::mutex>& lock) {
        if (name == "movej" || name == "movel") {
            const Value target = need(a, 0, "q");
            const double acc = numberArg(a, 1, "a", name == "movej" ? 1.4 : 1.2);
            const double vel = numberArg(a, 2, "v", name == "movej" ? 1.05 : 0.25);
            const MoveShape shape{numberArg(a, 3, "t", 0.0), numberArg(a, 4, "r", 0.0)};
            if (shape.time < 0 || shape.blend < 0)
                fail(e.line, e.column, name + "()'s 't' and 'r' must not be negative");
            const std::array<double, 6> t = six(target, e, name + "()'s target");
            MotionEnd end;
            if (name == "movej") {
                robot::JointVector q{};
                if (target.kind == Value::Pose) {
                    const auto solution =
                        m_c.solveInverseKinematics(fromPoseVector(t), std::nullopt);
                    if (!solution)
                        return motion(MotionEnd::Unreachable, e, name);
                    q = *solution;
                } else {
                    std::copy(t.begin(), t.end(), q.begin());
                }
                end = waiting(lock, f, [&] { return m_c.moveJoints(q, acc, vel, shape); });
            } else {
                Eigen::Isometry3d pose;
                if (target.kind == Value::Pose) {
                    pose = fromPoseVector(t);
                } else {
                    robot::JointVector q{};
                    std::copy(t.begin(), t.end(), q.begin());
                    pose = m_c.forwardKinematicsTcp(q);
                }
                end = waiting(lock, f, [&] { return m_c.moveLinear(pose, acc, vel, shape); });
            }
            return motion(end, e, name);
        }
        if (name == "stopj" || name == "stopl") {
            const double dec = numberArg(a, 0, "a", 2.0);
            waiting(lock, f, [&] {
                m_c.stopMotion(dec);
                return 0;
            });
            return Value{};
        }
        if (name == "sleep") {
            const double t = numberArg(a, 0, "t");
            if (t < 0)
                fail(e.line, e.column, "sleep() of a negative time");
            waiting(lock, f, [&] { return m_c.sleep(t); });
            return Value{};
        }
        if (name == "sync") { // the rest of this control period
            waiting(lock, f, [&] { return m_c.sleep(m_c.stepTime()); });
            return Value{};
        }
        return std::nullopt;
    }

    /// textmsg and the RTDE registers; nullopt for another name.
    std::optional<Value> ioCall(const std::string& name, const Args& a, const Expr& e, Frame& f,
                                std::unique_lock<std::mutex>& lock) {
        (void)f, (void)lock, (void)a, (void)e; // one signature for every group
        if (name == "textmsg") {
            std::string text;
            for (const Value& v : a.values)
                text += toText(v);
            m_c.postMessage(primary::TextMessage{text});
            return Value{};
        }
        if (name == "write_output_integer_register") {
            const double i = numberArg(a, 0, "address");
            const double v = numberArg(a, 1, "value");
            if (i < 0 || i > 47 || v < INT32_MIN || v > INT32_MAX)
                fail(e.line, e.column,
                     "write_output_integer_register(): address 0..47, a 32-bit value");
            m_c.writeOutputInt(static_cast<int>(i), static_cast<std::int32_t>(v));
            return Value{};
        }
        if (name == "write_output_float_register") {
            const double i = numberArg(a, 0, "address");
            if (i < 0 || i > 47)
                fail(e.line, e.column, "write_output_float_register(): address 0..47");
            m_c.writeOutputDouble(static_cast<int>(i), numberArg(a, 1, "value"));
            return Value{};
        }
        if (name == "read_input_integer_register" || name == "read_input_float_register") {
            const double i = numberArg(a, 0, "address");
            if (i < 0 || i > 47)
                fail(e.line, e.column, name + "(): address 0..47");
            return Value::of(name == "read_input_integer_register"
                                 ? static_cast<double>(m_c.readInputInt(static_cast<int>(i)))
                                 : m_c.readInputDouble(static_cast<int>(i)));
        }
        return std::nullopt;
    }

    /// Where the arm is, forward and inverse kinematics, pose arithmetic; nullopt for another name.
    std::optional<Value> kinematicsCall(const std::string& name, const Args& a, const Expr& e,
                                        Frame& f, std::unique_lock<std::mutex>& lock) {
        (void)f, (void)lock, (void)a, (void)e; // one signature for every group
        if (name == "get_actual_tcp_pose" || name == "get_target_tcp_pose")
            return Value::ofPose(toPoseVector(m_c.tcpPose()));
        if (name == "get_actual_joint_positions" || name == "get_target_joint_positions") {
            const robot::JointVector q = m_c.joints();
            return Value::ofList({q.begin(), q.end()});
        }
        if (name == "get_tcp_force")
            return Value::ofPose({0, 0, 0, 0, 0, 0});
        if (name == "get_forward_kin") {
            const std::array<double, 6> t = sixArg(a, 0, "q");
            robot::JointVector q{};
            std::copy(t.begin(), t.end(), q.begin());
            return Value::ofPose(toPoseVector(m_c.forwardKinematicsTcp(q)));
        }
        if (name == "get_inverse_kin") {
            const std::array<double, 6> t = sixArg(a, 0, "x");
            std::optional<robot::JointVector> near;
            if (const auto qnear = a.get(1, "qnear")) {
                const auto n = six(*qnear, e, "get_inverse_kin()'s qnear");
                near = robot::JointVector{};
                std::copy(n.begin(), n.end(), near->begin());
            }
            const auto q = m_c.solveInverseKinematics(fromPoseVector(t), near);
            if (!q)
                fail(e.line, e.column,
                     "get_inverse_kin(): no solution for " + toText(Value::ofPose(t)));
            return Value::ofList({q->begin(), q->end()});
        }
        if (name == "is_within_safety_limits") {
            const std::array<double, 6> t = sixArg(a, 0, "pose");
            return Value::of(
                m_c.solveInverseKinematics(fromPoseVector(t), std::nullopt).has_value());
        }
        if (name == "pose_trans" || name == "pose_add") {
            const Eigen::Isometry3d p1 = fromPoseVector(sixArg(a, 0, "p_from"));
            const Eigen::Isometry3d p2 = fromPoseVector(sixArg(a, 1, "p_from_to"));
            if (name == "pose_trans")
                return Value::ofPose(toPoseVector(p1 * p2));
            Eigen::Isometry3d sum = Eigen::Isometry3d::Identity();
            sum.translation() = p1.translation() + p2.translation();
            sum.linear() = p2.rotation() * p1.rotation();
            return Value::ofPose(toPoseVector(sum));
        }
        if (name == "pose_inv")
            return Value::ofPose(toPoseVector(fromPoseVector(sixArg(a, 0, "p_from")).inverse()));
        if (name == "point_dist" || name == "pose_dist") {
            const auto p = sixArg(a, 0, "p_from");
            const auto q = sixArg(a, 1, "p_to");
            return Value::of(std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
        }
        return std::nullopt;
    }

    /// The TCP, the payload and force mode; nullopt for another name.
    std::optional<Value> settingCall(const std::string& name, const Args& a, const Expr& e,
                                     Frame& f, std::unique_lock<std::mutex>& lock) {
        (void)f, (void)lock, (void)a, (void)e; // one signature for every group
        if (name == "set_tcp") {
            m_c.setTcpOffset(fromPoseVector(sixArg(a, 0, "pose")));
            return Value{};
        }
        if (name == "set_payload" || name == "set_payload_cog" || name == "zero_ftsensor" ||
            name == "set_gravity" || name == "popup_close" || name == "set_standard_digital_out")
            return Value{}; // accepted; nothing in the emulator depends on them
        if (name == "force_mode") {
            const Eigen::Isometry3d frame = fromPoseVector(sixArg(a, 0, "task_frame"));
            const auto selection = sixArg(a, 1, "selection_vector");
            const auto wrench = sixArg(a, 2, "wrench");
            numberArg(a, 3, "type");
            const auto limits = sixArg(a, 4, "limits");
            Eigen::Vector3d direction = Eigen::Vector3d::Zero();
            double speed = 0.0;
            for (int i = 0; i < 3; ++i) {
                if (selection[static_cast<std::size_t>(i)] != 0.0 &&
                    wrench[static_cast<std::size_t>(i)] != 0.0) {
                    direction[i] = wrench[static_cast<std::size_t>(i)] > 0 ? 1.0 : -1.0;
                    speed = std::max(speed, std::abs(limits[static_cast<std::size_t>(i)]));
                }
            }
            m_c.forceMode(frame.rotation() * direction, speed);
            return Value{};
        }
        if (name == "end_force_mode") {
            m_c.endForceMode();
            return Value{};
        }
        return std::nullopt;
    }

    /// Numbers and strings, the speed slider and the control period; nullopt for another name.
    std::optional<Value> mathCall(const std::string& name, const Args& a, const Expr& e, Frame& f,
                                  std::unique_lock<std::mutex>& lock) {
        (void)f, (void)lock, (void)a, (void)e; // one signature for every group
        if (name == "norm") {
            const Value v = need(a, 0, "a");
            if (v.kind == Value::Number)
                return Value::of(std::abs(v.number));
            const auto s = six(v, e, "norm()'s argument");
            double sum = 0;
            for (const double x : s)
                sum += x * x;
            return Value::of(std::sqrt(sum));
        }
        if (name == "sqrt") {
            const double x = numberArg(a, 0, "f");
            if (x < 0)
                fail(e.line, e.column, "sqrt() of a negative number");
            return Value::of(std::sqrt(x));
        }
        if (name == "fabs")
            return Value::of(std::abs(numberArg(a, 0, "f")));
        if (name == "floor")
            return Value::of(std::floor(numberArg(a, 0, "f")));
        if (name == "d2r")
            return Value::of(numberArg(a, 0, "d") * M_PI / 180.0);
        if (name == "r2d")
            return Value::of(numberArg(a, 0, "r") * 180.0 / M_PI);
        if (name == "to_str" || name == "str_cat") {
            Value v;
            v.kind = Value::String;
            for (const Value& x : a.values)
                v.text += toText(x);
            return v;
        }
        if (name == "get_speed_slider_fraction" || name == "get_steptime")
            return Value::of(name == "get_steptime" ? m_c.stepTime()
                                                    : m_c.snapshot().targetSpeedFraction);
        return std::nullopt;
    }

    /// servoj, speedj and what a streaming program reads of the joints; nullopt for another
    /// name.
    std::optional<Value> streamed(const std::string& name, const Args& a, const Expr& e, Frame& f,
                                  std::unique_lock<std::mutex>& lock) {
        auto joints = [&](std::size_t position, std::string_view what) {
            const std::array<double, 6> t = sixArg(a, position, what);
            robot::JointVector q{};
            std::copy(t.begin(), t.end(), q.begin());
            return q;
        };
        if (name == "servoj") {
            const robot::JointVector q = joints(0, "q");
            const double t = numberArg(a, 3, "t", 0.002);
            numberArg(a, 4, "lookahead_time", 0.1);
            numberArg(a, 5, "gain", 300);
            if (t <= 0)
                fail(e.line, e.column, "servoj(): t must be above 0");
            return motion(waiting(lock, f, [&] { return m_c.servoJoints(q, t); }), e, name);
        }
        if (name == "speedj") {
            const robot::JointVector qd = joints(0, "qd");
            const double acc = numberArg(a, 1, "a");
            const double t = numberArg(a, 2, "t", 0.0);
            return motion(waiting(lock, f, [&] { return m_c.speedJoints(qd, acc, t); }), e, name);
        }
        if (name == "get_actual_joint_speeds" || name == "get_target_joint_speeds") {
            const auto qd = m_c.snapshot().qd;
            return Value::ofList({qd.begin(), qd.end()});
        }
        if (name == "set_tool_voltage") {
            const double v = numberArg(a, 0, "voltage");
            if (v != 0 && v != 12 && v != 24)
                fail(e.line, e.column, "set_tool_voltage(): 0, 12 or 24 V");
            return Value{};
        }
        if (name == "popup") { // shown on the teach pendant: here, a text message
            m_c.postMessage(primary::TextMessage{"popup: " + toText(need(a, 0, "s"))});
            return Value{};
        }
        return std::nullopt;
    }

    /// socket_open and its kin (scriptsockets.h); nullopt for another name.
    std::optional<Value> socketCall(const std::string& name, const Args& a, const Expr& e, Frame& f,
                                    std::unique_lock<std::mutex>& lock) {
        if (name.rfind("socket_", 0) != 0)
            return std::nullopt;
        auto text = [&](std::size_t position, std::string_view what) {
            const Value v = need(a, position, what);
            if (v.kind != Value::String)
                fail(e.line, e.column, name + "()'s '" + std::string(what) + "' must be a string");
            return v.text;
        };
        auto socketName = [&](std::size_t position) {
            const auto v = a.get(position, "socket_name");
            return v && v->kind == Value::String ? v->text : std::string("socket_0");
        };
        if (name == "socket_open") {
            const std::string host = text(0, "address");
            const double port = numberArg(a, 1, "port");
            if (port < 1 || port > 65535)
                fail(e.line, e.column, "socket_open(): a port 1..65535");
            return Value::of(waiting(lock, f, [&] {
                return m_sockets.open(host, static_cast<int>(port), socketName(2));
            }));
        }
        if (name == "socket_close") {
            m_sockets.close(socketName(0));
            return Value{};
        }
        if (name == "socket_read_binary_integer") {
            const double n = numberArg(a, 0, "number");
            if (n < 1 || n > 30 || n != std::floor(n))
                fail(e.line, e.column, "socket_read_binary_integer(): 1 to 30 integers");
            const double timeout = numberArg(a, 2, "timeout", 2.0);
            // In controller time: the socket is looked at once a period until the integers
            // have come, the timeout has run out or the program must end.
            const auto ints = waiting(lock, f, [&] {
                return m_sockets.readIntegers(
                    static_cast<int>(n), socketName(1), timeout, m_c.stepTime(),
                    [&] { return !mustEnd(f) && m_c.sleep(m_c.stepTime()) && !mustEnd(f); });
            });
            std::vector<double> out{ints ? static_cast<double>(ints->size()) : 0.0};
            if (ints)
                out.insert(out.end(), ints->begin(), ints->end());
            return Value::ofList(out);
        }
        if (name == "socket_send_int") {
            const double v = numberArg(a, 0, "value");
            if (v < INT32_MIN || v > INT32_MAX || v != std::floor(v))
                fail(e.line, e.column, "socket_send_int(): a 32-bit whole number");
            const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
            const std::string bytes{static_cast<char>(u >> 24), static_cast<char>(u >> 16),
                                    static_cast<char>(u >> 8), static_cast<char>(u)};
            return Value::of(m_sockets.send(socketName(1), bytes));
        }
        if (name == "socket_send_string" || name == "socket_send_line") {
            std::string s = toText(need(a, 0, "str"));
            if (name == "socket_send_line")
                s += "\n";
            return Value::of(m_sockets.send(socketName(1), s));
        }
        return std::nullopt;
    }

    const Program& m_program;
    Controller& m_c;
    ScriptSockets m_sockets; ///< closed when the program ends, before its threads are joined
    std::mutex m_gil;
    std::map<std::string, Value, std::less<>> m_globals;
    std::map<int, std::unique_ptr<ThreadSlot>> m_threads;
    std::vector<std::unique_ptr<ThreadSlot>> m_unjoined; ///< killed or joined, not yet ended
    int m_threadCount = 0;
    int m_depth = 0;
    std::atomic<bool> m_halt{false};
    std::mutex m_errorMutex;
    std::optional<ScriptError> m_threadError;
};

} // namespace

std::shared_ptr<const Program> parse(std::string_view text) {
    if (text.size() > kMaxProgram)
        throw ScriptError(1, 1, "the program is larger than 1 MB");
    Parser parser(tokenize(text));
    return parser.program();
}

std::string nameOf(const Program& program) {
    return program.name;
}

void run(const Program& program, Controller& controller) {
    Interpreter interpreter(program, controller);
    interpreter.runMain();
}

} // namespace evlm::ur::emulator::urscript
