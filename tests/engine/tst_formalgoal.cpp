#include "engine/formalgoal.h"
#include "engine/knowledgebase.h"
#include "engine/scenegraph.h"

#include <QTest>

#include <array>
#include <cmath>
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
    std::map<std::string, Extent> extents;
    std::optional<Extent> extentOf(std::string_view id) const override {
        auto it = extents.find(std::string(id));
        return it == extents.end() ? std::nullopt : std::optional(it->second);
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
    void placesOnASurface();
    void placeGeometry();
    void aimsAtAFreeSpot();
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
    {
        // The camera calls a white bowl gray in shade: "the white bowl" still finds it when no
        // bowl is white, and the white one when one is.
        TableState shade = s;
        shade.colours["bowl_white"] = "gray";
        QCOMPARE(resolveDescription("\"the white bowl\"", shade, kb), std::string("bowl_white"));
        shade.colours["bowl_black_2"] = "white";
        QCOMPARE(resolveDescription("\"the white bowl\"", shade, kb), std::string("bowl_black_2"));
        QVERIFY_THROWS_EXCEPTION(DescriptionError,
                                 resolveDescription("\"the purple bowl\"", shade, kb));
    }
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
    // By place, a description is grounded only when nothing is left to explore; not furniture
    // or its parts, which nothing hides (a drawer told by its height is grounded while the
    // drawers are shut, before opening them hides the lower ones behind the upper).
    const KnowledgeBase& full = KnowledgeBase::builtIn();
    QVERIFY(describesByPlace("\"the front bowl\"", full));
    QVERIFY(!describesByPlace("\"the top drawer\"", full));
    QVERIFY(!describesByPlace("\"the top drawer of the dresser\"", full));
    QVERIFY(describesByPlace("\"the bowl in the top drawer of the dresser\"", kb));
    // Told by the drawer it is in: no bowl elsewhere matches, hidden or not.
    QVERIFY(!describesByPlace("\"the bowl in the top drawer of the dresser\"", full));
    QVERIFY(describesByPlace("\"the bowl in the left basket\"", full));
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
// (RightOf apple plate), (At mug table front_left): judged on positions and the surface's box.
void TestFormalGoal::placesOnASurface() {
    KnowledgeBase kb = smallKb();
    kb.add("plate", {{"dishware"}, {"graspable", "surface"}});
    kb.add("table", {{"furniture"}, {"surface"}});
    kb.add("mug", {{"dishware"}, {"graspable"}});
    TableState s;
    s.categories = {{"apple", "apple"}, {"plate", "plate"}, {"mug", "mug"}, {"table", "table"}};
    s.on = {{"apple", "table"}, {"plate", "table"}, {"mug", "table"}};
    s.extents = {{"table", Extent{{0.15, -0.6, -0.04}, {0.75, 0.6, 0.0}}}};
    s.positions = {{"plate", {0.45, 0.0, 0.01}},
                   {"apple", {0.45, -0.20, 0.04}}, // to the plate's right (-y)
                   {"mug", {0.22, 0.45, 0.05}}};   // the table's front left corner
    auto holds = [&](const char* text) {
        return FormalGoal::parse(text, &kb).holds(s, kb);
    };
    QVERIFY(holds("(RightOf apple plate)"));
    QVERIFY(!holds("(LeftOf apple plate)"));
    QVERIFY(!holds("(InFrontOf apple plate)"));
    QVERIFY(holds("(At mug table front_left)"));
    QVERIFY(holds("(at mug table LEFT_FRONT)")); // keywords and corners in any order and case
    QVERIFY(holds("(At mug table left)"));
    QVERIFY(!holds("(At mug table middle)"));
    QVERIFY(!holds("(At apple table front)"));
    QVERIFY(holds("(At plate table middle)"));
    // Held is beside nothing; on the plate is not on the table.
    s.held = "apple";
    QVERIFY(!holds("(RightOf apple plate)"));
    s.held.clear();
    s.on.erase({"mug", "table"});
    s.on.insert({"mug", "plate"});
    QVERIFY(!holds("(At mug table front_left)"));
    // Too far to be beside: 50 cm off.
    s.positions["apple"] = {0.45, -0.50, 0.04};
    QVERIFY(!holds("(RightOf apple plate)"));
    // A region that is not one, and a wrong arity, are refused with what to write.
    for (const char* bad : {"(At mug table top)", "(At mug table)", "(LeftOf mug)"}) {
        try {
            FormalGoal::parse(bad, &kb);
            QFAIL(bad);
        } catch (const GoalError& e) {
            QVERIFY2(QString(e.what()).contains("region of a surface") ||
                         QString(e.what()).contains("takes"),
                     e.what());
        }
    }
    QCOMPARE(FormalGoal::parse("(At mug table front_left)", &kb).namedObjects(),
             (std::vector<std::string>{"mug", "table"})); // the region is no object
}

void TestFormalGoal::placeGeometry() {
    const Point3 b{0.5, 0.0, 0.02};
    QVERIFY(isBeside(Side::LeftOf, {0.5, 0.12, 0.03}, b));
    QVERIFY(isBeside(Side::LeftOf, {0.58, 0.12, 0.03}, b));    // within the wedge
    QVERIFY(!isBeside(Side::LeftOf, {0.65, 0.12, 0.03}, b));   // more behind than left
    QVERIFY(!isBeside(Side::LeftOf, {0.5, 0.04, 0.03}, b));    // not 5 cm to the side
    QVERIFY(!isBeside(Side::LeftOf, {0.5, 0.12, 0.30}, b));    // on a shelf above
    QVERIFY(isBeside(Side::InFrontOf, {0.35, 0.02, 0.02}, b)); // nearer the robot
    QVERIFY(isBeside(Side::Behind, {0.65, -0.02, 0.02}, b));
    QVERIFY(isBeside(Side::RightOf, {0.5, -0.3, 0.02}, b));
    const Extent table{{0.2, -0.6, -0.04}, {0.8, 0.6, 0.0}};
    QVERIFY(isInRegion("front", {0.3, 0.5, 0.02}, table));
    QVERIFY(isInRegion("back_right", {0.7, -0.5, 0.02}, table));
    QVERIFY(!isInRegion("back_right", {0.7, 0.0, 0.02}, table));
    QVERIFY(isInRegion("middle", {0.5, 0.0, 0.02}, table));
    QVERIFY(!isInRegion("middle", {0.3, 0.0, 0.02}, table));
    QVERIFY(!isInRegion("front", {0.1, 0.0, 0.02}, table)); // off the table
    // Aimed points lie where the judge looks, and within comfortable reach.
    for (const char* r : {"front", "back", "left", "right", "middle", "front_left", "front_right",
                          "back_left", "back_right"}) {
        const Point3 p = regionPoint(r, table, 0.06);
        QVERIFY2(isInRegion(r, p, table), r);
        QVERIFY2(std::hypot(p[0], p[1]) < 0.75, r); // the back corners' centres are at 0.81
    }
    for (const Side side : {Side::LeftOf, Side::RightOf, Side::InFrontOf, Side::Behind}) {
        const Point3 p = besidePoint(side, b, Point3{0.2, 0.2, 0.02}, Point3{0.08, 0.08, 0.1});
        QVERIFY(isBeside(side, p, b));
    }
}

// The planner and the loop aim a PLACE at a free spot of the graph: around what stands there,
// and nowhere when the surface ends first.
void TestFormalGoal::aimsAtAFreeSpot() {
    auto node = [](const char* id, Point3 c, const char* size) {
        SceneNode n;
        n.id = id;
        n.category = id;
        n.position = Position3{c[0], c[1], c[2]};
        n.size = sizeFromText(size);
        return n;
    };
    SceneGraph g;
    g.nodes = {node("table", {0.5, 0.0, -0.02}, "0.600 1.200 0.040"),
               node("plate", {0.45, 0.0, 0.01}, "0.200 0.200 0.020"),
               node("box", {0.45, 0.22, 0.06}, "0.120 0.120 0.120"), // where "left of" would go
               node("cup", {0.3, -0.4, 0.05}, "0.080 0.080 0.100")};
    std::string why;
    const auto left = aimPoint(PlaceSpot::beside(Side::LeftOf, "plate"), g, "cup", "table", &why);
    QVERIFY2(left, why.c_str());
    QVERIFY(isBeside(Side::LeftOf, *left, {0.45, 0.0, (*left)[2]}));
    // Clear of the box: the cup's footprint does not reach into it.
    QVERIFY(std::abs((*left)[0] - 0.45) > 0.06 + 0.04 || std::abs((*left)[1] - 0.22) > 0.10);
    QCOMPARE((*left)[2], 0.0); // the table's top
    // In front of a plate at the table's front edge: no room.
    g.nodes[1].position = Position3{0.26, 0.0, 0.01};
    QVERIFY(!aimPoint(PlaceSpot::beside(Side::InFrontOf, "plate"), g, "cup", "table", &why));
    QVERIFY2(QString::fromStdString(why).contains("there is no room for cup in front of plate"),
             why.c_str());
    // A region: inside it, clear of the cup standing there.
    const auto front = aimPoint(PlaceSpot::in("front_right"), g, "box", "table", &why);
    QVERIFY2(front, why.c_str());
    QVERIFY(isInRegion("front_right", *front, Extent{{0.2, -0.6, -0.04}, {0.8, 0.6, 0.0}}));
    QVERIFY(std::abs((*front)[0] - 0.3) > 0.10 - 1e-9 || std::abs((*front)[1] + 0.4) > 0.10 - 1e-9);
    // What the graph cannot say is named.
    QVERIFY(!aimPoint(PlaceSpot::beside(Side::LeftOf, "bowl"), g, "cup", "table", &why));
    QVERIFY2(why.find("no position for bowl") != std::string::npos, why.c_str());
}

#include "tst_formalgoal.moc"
