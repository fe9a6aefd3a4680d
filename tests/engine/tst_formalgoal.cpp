#include "engine/formalgoal.h"
#include "engine/knowledgebase.h"

#include <QTest>

#include <array>
#include <map>
#include <optional>
#include <set>

using namespace evlm;

namespace {

// A small state written by hand: the other implementation of GoalState (the simulated world is
// the real one), so the goal language can be tested without a simulator.
class TableState : public GoalState {
public:
    std::map<std::string, std::string> categories;
    std::set<std::pair<std::string, std::string>> in, on;
    std::set<std::string> open, closed;
    std::string held;

    std::vector<std::string> objectIds() const override {
        std::vector<std::string> out;
        for (const auto& [id, c] : categories) {
            out.push_back(id);
        }
        return out;
    }
    std::string categoryOf(std::string_view id) const override {
        auto it = categories.find(std::string(id));
        return it == categories.end() ? std::string() : it->second;
    }
    bool isIn(std::string_view a, std::string_view b) const override {
        return in.count({std::string(a), std::string(b)}) > 0;
    }
    bool isOn(std::string_view a, std::string_view b) const override {
        return on.count({std::string(a), std::string(b)}) > 0;
    }
    bool isOpen(std::string_view a) const override { return open.count(std::string(a)) > 0; }
    bool isClosed(std::string_view a) const override { return closed.count(std::string(a)) > 0; }
    bool isHeld(std::string_view a) const override { return held == a; }

    std::map<std::string, std::string> colours;
    std::map<std::string, std::array<double, 3>> positions;
    std::set<std::pair<std::string, std::string>> parts;
    std::vector<std::string> colorsOf(std::string_view id) const override {
        auto it = colours.find(std::string(id));
        return it == colours.end() ? std::vector<std::string>{}
                                   : std::vector<std::string>{it->second};
    }
    std::optional<std::array<double, 3>> positionOf(std::string_view id) const override {
        auto it = positions.find(std::string(id));
        return it == positions.end() ? std::nullopt : std::optional(it->second);
    }
    bool belongsTo(std::string_view a, std::string_view b) const override {
        return parts.count({std::string(a), std::string(b)}) > 0;
    }
};

KnowledgeBase smallKb() {
    KnowledgeBase kb;
    kb.add("fruit", {{"food"}, {}});
    kb.add("banana", {{"fruit"}, {"graspable"}});
    kb.add("apple", {{"fruit"}, {"graspable"}});
    kb.add("marker", {{"tool"}, {"graspable"}});
    kb.add("drawer", {{}, {"container", "openable"}});
    kb.add("milk", {{"drink"}, {"needs_refrigeration"}});
    return kb;
}

TableState drawers() {
    TableState s;
    s.categories = {{"banana", "banana"},
                    {"apple", "apple"},
                    {"marker", "marker"},
                    {"drawer_blue", "drawer"},
                    {"drawer_red", "drawer"}};
    s.in = {{"apple", "drawer_blue"}, {"marker", "drawer_red"}};
    s.closed = {"drawer_blue", "drawer_red"};
    return s;
}

const char* kFruitDrawer = "(Exists (?d drawer) (And (Forall (?f fruit) (In ?f ?d)) "
                           "(Forall (?x) (Imply (In ?x ?d) (fruit ?x)))))";

} // namespace

class TestFormalGoal : public QObject {
    Q_OBJECT

private slots:
    void evaluates();
    void unmetParts();
    void parseErrors_data();
    void parseErrors();
    void namedObjects();
    void descriptions();
};

void TestFormalGoal::descriptions() {
    KnowledgeBase kb = smallKb();
    kb.add("bowl", {{"dishware"}, {"graspable"}});
    kb.add("dresser", {{"furniture"}, {}});
    kb.add("orange", {{"fruit"}, {"graspable"}});
    TableState s;
    s.categories = {{"bowl_black", "bowl"}, {"bowl_black_2", "bowl"}, {"bowl_white", "bowl"},
                    {"top", "drawer"},      {"middle", "drawer"},     {"bottom", "drawer"},
                    {"dresser", "dresser"}, {"orange", "orange"},     {"other", "drawer"}};
    s.colours = {{"bowl_black", "black"},
                 {"bowl_black_2", "black"},
                 {"bowl_white", "white"},
                 {"top", "dark_green"}};
    s.positions = {{"bowl_black", {0.40, 0.1, 0.03}},  {"bowl_black_2", {0.55, 0.1, 0.03}},
                   {"bowl_white", {0.45, -0.2, 0.03}}, {"top", {0.7, 0.3, 0.30}},
                   {"middle", {0.7, 0.3, 0.18}},       {"bottom", {0.7, 0.3, 0.06}},
                   {"other", {0.7, -0.3, 0.06}},       {"orange", {0.4, 0.3, 0.03}}};
    s.parts = {{"top", "dresser"}, {"middle", "dresser"}, {"bottom", "dresser"}};
    auto resolve = [&](const char* d) {
        return resolveDescription(d, s, kb);
    };
    QCOMPARE(resolve("\"the black bowl at the front\""), std::string("bowl_black"));
    QCOMPARE(resolve("\"the black bowl at the back\""), std::string("bowl_black_2"));
    QCOMPARE(resolve("\"the white bowl\""), std::string("bowl_white"));
    QCOMPARE(resolve("\"the bowl on the right\""), std::string("bowl_white"));
    QCOMPARE(resolve("\"the top drawer of the dresser\""), std::string("top"));
    QCOMPARE(resolve("\"the middle drawer of the dresser\""), std::string("middle"));
    QCOMPARE(resolve("\"the lowest drawer in the dresser\""), std::string("bottom"));
    QCOMPARE(resolve("\"the green drawer\""), std::string("top")); // said of a dark_green one
    QCOMPARE(resolve("\"the orange\""), std::string("orange"));    // the fruit, not the colour
    QCOMPARE(resolve("\"the Fruits\""), std::string("orange"));    // a kind, in the plural
    // Nothing, or several: the error says which and how to tell them apart.
    try {
        resolve("\"the black bowl\"");
        QFAIL("ambiguous");
    } catch (const DescriptionError& e) {
        QVERIFY(e.ambiguous());
        QVERIFY2(std::string(e.what()).find("bowl_black or bowl_black_2") != std::string::npos,
                 e.what());
    }
    try {
        resolve("\"the red bowl\"");
        QFAIL("no match");
    } catch (const DescriptionError& e) {
        QVERIFY(!e.ambiguous());
        QVERIFY2(std::string(e.what()).find("no object matches \"the red bowl\"") !=
                     std::string::npos,
                 e.what());
    }
    // By place, a description is grounded only when nothing is left to explore.
    QVERIFY(describesByPlace("\"the top drawer\"", kb));
    QVERIFY(describesByPlace("\"the bowl in the top drawer of the dresser\"", kb));
    QVERIFY(!describesByPlace("\"the white bowl\"", kb));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, resolve("\"the shiny bowl\""));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, resolve("\"the thing at the front\""));

    // In a goal: parsed, listed, bound once, and judged.
    const FormalGoal goal = FormalGoal::parse(
        "(And (In \"the black bowl at the front\" \"the top drawer of the dresser\") "
        "(Closed \"the top drawer of the dresser\"))",
        &kb);
    QCOMPARE(goal.descriptions().size(), std::size_t{2});
    QVERIFY(goal.namedObjects().empty());
    const FormalGoal bound = goal.bind(
        [&](const std::string& d) { return std::optional(resolveDescription(d, s, kb)); });
    QCOMPARE(bound.root().children[0].args, (std::vector<std::string>{"bowl_black", "top"}));
    s.closed.insert("top");
    s.in.insert({"bowl_black", "top"});
    // Moved, the black bowl is no longer at the front; the bound goal still means it.
    s.positions["bowl_black"] = {0.7, 0.3, 0.3};
    QVERIFY(bound.holds(s, kb));
    QVERIFY_THROWS_EXCEPTION(GoalError, FormalGoal::parse("(In \"the bowl top)", &kb));
    QVERIFY_THROWS_EXCEPTION(GoalError, FormalGoal::parse("(In \"\" top)", &kb));
}

void TestFormalGoal::evaluates() {
    const KnowledgeBase kb = smallKb();
    const FormalGoal goal = FormalGoal::parse(kFruitDrawer, &kb);
    TableState s = drawers();
    QVERIFY(!goal.holds(s, kb)); // the banana is still out
    s.in.insert({"banana", "drawer_red"});
    QVERIFY(!goal.holds(s, kb)); // the wrong drawer: it holds a marker
    s.in.erase({"banana", "drawer_red"});
    s.in.insert({"banana", "drawer_blue"});
    QVERIFY(goal.holds(s, kb));

    s.held = "banana";
    QVERIFY(FormalGoal::parse("(holding banana)", &kb).holds(s, kb));
    QVERIFY(
        FormalGoal::parse("(AND (Closed drawer_red) (not (Open drawer_red)))", &kb).holds(s, kb));
    QVERIFY(FormalGoal::parse("(Or (Open drawer_red) (In apple drawer_blue))", &kb).holds(s, kb));
    QVERIFY(!FormalGoal::parse("(Exists (?x needs_refrigeration) (Closed ?x))", &kb).holds(s, kb));
    QVERIFY(FormalGoal::parse("(Forall (?x needs_refrigeration) (Closed ?x))", &kb).holds(s, kb));
    QVERIFY(FormalGoal::parse("(food apple)", &kb).holds(s, kb));
    QVERIFY(!FormalGoal::parse("(food marker)", &kb).holds(s, kb));
    QVERIFY(!FormalGoal().holds(s, kb));
}

void TestFormalGoal::unmetParts() {
    const KnowledgeBase kb = smallKb();
    const FormalGoal goal = FormalGoal::parse(
        "(And (In banana drawer_blue) (Closed drawer_blue) (Open drawer_red))", &kb);
    const auto unmet = goal.unmet(drawers(), kb);
    QCOMPARE(unmet.size(), std::size_t(2));
    QCOMPARE(unmet[0], std::string("(In banana drawer_blue)"));
    QCOMPARE(unmet[1], std::string("(Open drawer_red)"));
}

void TestFormalGoal::parseErrors_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<int>("position");
    QTest::addColumn<QString>("problem");
    QTest::newRow("empty") << "  " << 0 << "the goal is empty";
    QTest::newRow("no paren") << "In banana drawer" << 0 << "expected '(' to start";
    QTest::newRow("unclosed") << "(In banana drawer_blue" << 22 << "expected ')'";
    QTest::newRow("two goals") << "(Open a) (Open b)" << 9 << "wrap several conditions in (And";
    QTest::newRow("arity") << "(In banana)" << 0 << "(In ...) takes 2 objects, found 1";
    QTest::newRow("not arity") << "(Not (Open a) (Open b))" << 0 << "takes 1 expression, found 2";
    QTest::newRow("empty and") << "(And)" << 0 << "needs at least one expression";
    QTest::newRow("unknown type") << "(fruti banana)" << 0 << "\"fruti\" is not a category";
    QTest::newRow("type arity") << "(fruit banana apple)" << 0 << "read as a type test";
    QTest::newRow("unbound") << "(In ?f drawer_blue)" << 0 << "variable ?f is not bound";
    QTest::newRow("bad variable") << "(Forall (f fruit) (In f drawer))" << 9
                                  << "a variable starts with '?'";
    QTest::newRow("bound twice") << "(Forall (?f fruit) (Exists (?f drawer) (In ?f ?f)))" << 19
                                 << "already bound";
    QTest::newRow("unknown quantifier type")
        << "(Forall (?f fruits) (In ?f drawer_blue))" << 0 << "\"fruits\" is not a category";
    QTest::newRow("bad object") << "(Open drawer@1)" << 0 << "is not an object id";
}

void TestFormalGoal::parseErrors() {
    QFETCH(QString, text);
    QFETCH(int, position);
    QFETCH(QString, problem);
    const KnowledgeBase kb = smallKb();
    try {
        FormalGoal::parse(text.toStdString(), &kb);
        QFAIL("a broken goal was accepted");
    } catch (const GoalError& e) {
        QCOMPARE(static_cast<int>(e.position()), position);
        QVERIFY2(QString::fromUtf8(e.what()).contains(problem), e.what());
        QVERIFY(QString::fromUtf8(e.what()).startsWith("formal goal, at character "));
    }
}

void TestFormalGoal::namedObjects() {
    const KnowledgeBase kb = smallKb();
    const auto named = FormalGoal::parse("(And (In banana drawer_blue) (Forall (?x fruit) "
                                         "(Not (In ?x drawer_red))))",
                                         &kb)
                           .namedObjects();
    QCOMPARE(named, (std::vector<std::string>{"banana", "drawer_blue", "drawer_red"}));
}

QTEST_GUILESS_MAIN(TestFormalGoal)
#include "tst_formalgoal.moc"
