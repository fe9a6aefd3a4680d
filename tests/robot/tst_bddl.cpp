// BDDL import: what a problem file becomes (objects, furniture, placement, the formal goal),
// that the result is deterministic and loads as a scene, what --explore hides, and that
// everything the simulator cannot express is refused by name with the file's line.

#include "engine/formalgoal.h"
#include "engine/jsonerror.h"
#include "engine/knowledgebase.h"
#include "robot/sim/bddl.h"
#include "robot/sim/scenefile.h"
#include "tests/simsupport.h"

#include <QTest>

#include <fstream>
#include <sstream>

using namespace evlm;

namespace {

std::string readData(const std::string& name) {
    std::ifstream in(std::string(EVLM_SOURCE_DIR "/tests/data/bddl/") + name);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

sim::BddlImport import(const std::string& text, bool explore = false,
                       const std::string& file = "t.bddl") {
    sim::BddlOptions o;
    o.explore = explore;
    return sim::importBddl(text, file, sim::BddlTypes::shipped(), KnowledgeBase::builtIn(),
                           test::armModel(), o);
}

sim::Scene sceneOf(const sim::BddlImport& i) {
    return sim::parseScene(i.scene, "imported.json", KnowledgeBase::builtIn());
}

/// The message of the BddlError the import throws, or "" when it imports.
std::string refusal(const std::string& text, bool explore = false) {
    try {
        (void)import(text, explore);
    } catch (const sim::BddlError& e) {
        return e.what();
    }
    return {};
}

/// A small problem: a bowl and a plate on the table, the goal given.
std::string problem(const std::string& goal, const std::string& extraObjects = "",
                    const std::string& extraInit = "") {
    return "(define (problem P)\n"
           " (:domain robosuite)\n"
           " (:language put the bowl on the plate)\n"
           " (:regions\n"
           "  (bowl_init_region (:target kitchen_table) (:ranges ((-0.12 -0.1 -0.1 -0.08))))\n"
           "  (plate_init_region (:target kitchen_table) (:ranges ((-0.02 0.2 0.0 0.22)))))\n"
           " (:fixtures kitchen_table - kitchen_table)\n"
           " (:objects akita_black_bowl_1 - akita_black_bowl plate_1 - plate " +
           extraObjects +
           ")\n"
           " (:init (On akita_black_bowl_1 kitchen_table_bowl_init_region)\n"
           "        (On plate_1 kitchen_table_plate_init_region) " +
           extraInit +
           ")\n"
           " (:goal " +
           goal + "))\n";
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

} // namespace

class TestBddl : public QObject {
    Q_OBJECT

private slots:
    void typesBecomeCategoriesAndFurniture();
    void regionsPlaceObjectsDeterministically();
    void goalsBecomeDescriptions();
    void exploreHidesTheMovedObject();
    void refusalsNameTheProblemAndTheLine_data();
    void refusalsNameTheProblemAndTheLine();
    void anOpenBasketHoldsWhatSticksOutOfIt();
    void typeTableErrorsNameTheField();
    void garbageIsRefusedNeverThrownOtherwise();
};

void TestBddl::typesBecomeCategoriesAndFurniture() {
    const sim::BddlImport i = import(readData("cabinet_top_drawer_bowl.bddl"));
    const sim::Scene s = sceneOf(i);
    // akita_black_bowl: the category is the last word the knowledge base knows, the colour
    // the colour word before it.
    const sim::Object& bowl = s.world.get("akita_black_bowl_1");
    QCOMPARE(bowl.category, std::string("bowl"));
    QCOMPARE(bowl.color, std::string("black"));
    QVERIFY(bowl.shape == sim::Shape::Cylinder);
    // The wooden cabinet: a dresser with three drawers, one above the other, its parts.
    const sim::Object& cabinet = s.world.get("wooden_cabinet_1");
    QCOMPARE(cabinet.category, std::string("dresser"));
    QVERIFY(cabinet.placement.kind == sim::Placement::Kind::Fixed);
    const sim::Object& top = s.world.get("wooden_cabinet_1_top_region");
    const sim::Object& middle = s.world.get("wooden_cabinet_1_middle_region");
    const sim::Object& bottom = s.world.get("wooden_cabinet_1_bottom_region");
    for (const auto* d : {&top, &middle, &bottom}) {
        QCOMPARE(d->category, std::string("drawer"));
        QCOMPARE(d->partOf, std::string("wooden_cabinet_1"));
        QVERIFY(d->mechanism == sim::Mechanism::Drawer);
        QVERIFY(!d->open);
    }
    QVERIFY(top.placement.position.z() > middle.placement.position.z());
    QVERIFY(middle.placement.position.z() > bottom.placement.position.z());
    QVERIFY(s.world.problems().empty());
    // Fixtures and objects of other benchmarks' names.
    const sim::Scene m = sceneOf(import(readData("microwave_white_bowl.bddl")));
    QCOMPARE(m.world.get("microwave_1").category, std::string("microwave"));
    QVERIFY(m.world.get("microwave_1").isOpenable());
    QVERIFY(m.world.isOn("white_bowl_1", "microwave_1")); // (On ... microwave_1_top_side)
    const sim::Scene f = sceneOf(import(readData("frypan_on_stove_and_drawer.bddl")));
    QCOMPARE(f.world.get("chefmate_8_frypan_1").category, std::string("frying_pan"));
    QCOMPARE(f.world.get("flat_stove_1").category, std::string("stove"));
}

void TestBddl::regionsPlaceObjectsDeterministically() {
    const std::string text = readData("tray_butter_or_cheese.bddl");
    const sim::BddlImport a = import(text);
    const sim::BddlImport b = import(text);
    QCOMPARE(a.scene.dump(), b.scene.dump());
    const sim::Scene s = sceneOf(a);
    QVERIFY(s.world.problems().empty());
    QVERIFY(!s.goalReached());
    // The butter's region is (-0.14 -0.2 -0.12 -0.18) from the table's centre: it stands
    // there, on the table.
    const Eigen::Vector3d butter = s.world.box("butter_1").center();
    QVERIFY2(std::abs(butter.x() - (0.55 - 0.13)) < 0.02 && std::abs(butter.y() + 0.19) < 0.02,
             a.scene.dump(1).c_str());
    QVERIFY(s.world.isOn("butter_1", "kitchen_table"));
    // English from :language, as a sentence.
    QCOMPARE(s.goal, std::string("Put the butter or the cream cheese in the tray but keep the "
                                 "ketchup out."));
    // The open drawer of another problem starts open, and what its region holds is in it.
    const sim::Scene d = sceneOf(import(readData("bowl_in_drawer_then_plate.bddl")));
    QVERIFY(d.world.get("wooden_cabinet_1_bottom_region").open);
    QVERIFY(d.world.isIn("akita_black_bowl_1", "wooden_cabinet_1_bottom_region"));
}

void TestBddl::goalsBecomeDescriptions() {
    // The planner sees perception's ids, never the file's, so the goal names objects by what
    // they are; the judge grounds the same words in the true world at the start.
    const sim::BddlImport i = import(readData("cabinet_top_drawer_bowl.bddl"));
    QCOMPARE(i.scene["formal_goal"].get<std::string>(),
             std::string("(And (Open \"the top drawer\") (In \"the bowl\" \"the top drawer\"))"));
    const sim::Scene s = sceneOf(i);
    const KnowledgeBase& kb = KnowledgeBase::builtIn();
    QCOMPARE(resolveDescription("\"the bowl\"", s.world, kb), std::string("akita_black_bowl_1"));
    QCOMPARE(resolveDescription("\"the top drawer\"", s.world, kb),
             std::string("wooden_cabinet_1_top_region"));
    // Two bowls alike: the one meant is told by where it stands.
    const sim::Scene two = sceneOf(import(readData("two_black_bowls_plate.bddl")));
    QCOMPARE(resolveDescription("\"the front bowl\"", two.world, kb),
             std::string("akita_black_bowl_1"));
    QVERIFY(contains(two.formalGoal.text(), "\"the front bowl\""));
    // A region of the table: beside the object it is next to.
    const std::string front = import(readData("plate_front_of_stove.bddl")).scene["formal_goal"];
    QCOMPARE(front,
             std::string("(And (On \"the plate\" \"the table\") (InFrontOf \"the plate\" \"the "
                         "stove\"))"));
    // Or and Not pass through; Close is Closed.
    const std::string orNot = import(readData("tray_butter_or_cheese.bddl")).scene["formal_goal"];
    QVERIFY2(contains(orNot, "(Or (In \"the butter\"") &&
                 contains(orNot, "(Not (In \"the ketchup\""),
             orNot.c_str());
    const std::string closed = import(readData("fridge_milk.bddl")).scene["formal_goal"];
    QVERIFY2(contains(closed, "(Closed \"the fridge\")"), closed.c_str());
}

void TestBddl::exploreHidesTheMovedObject() {
    // The bowl the goal moves starts in a closed container that is not the goal's drawer and
    // that the camera sees into when opened (not a drawer under another).
    const sim::BddlImport i = import(readData("cabinet_top_drawer_bowl.bddl"), true);
    const sim::Scene s = sceneOf(i);
    // Here the other drawers lie under the goal's, and the table has no room for another
    // cabinet, so a towel hides it.
    const auto around = s.world.closedContainerAround("akita_black_bowl_1");
    QVERIFY2(around || s.world.coverOn("akita_black_bowl_1"), i.scene.dump(1).c_str());
    QVERIFY(!around || (*around != "wooden_cabinet_1_top_region" &&
                        *around != "wooden_cabinet_1_middle_region" &&
                        *around != "wooden_cabinet_1_bottom_region"));
    // A problem with a fixture its goal does not name: the object starts in it, closed.
    const sim::BddlImport m = import(readData("bowl_in_drawer_then_plate.bddl"), true);
    const auto in = sceneOf(m).world.closedContainerAround("akita_black_bowl_1");
    QVERIFY2(in == std::optional<std::string>("wooden_cabinet_1_top_region"),
             m.scene.dump(1).c_str());
    QVERIFY(s.world.problems().empty());
    QVERIFY(!s.goalReached());
    QVERIFY(contains(i.scene["description"].get<std::string>(), "hidden in"));
    // No room for a cabinet: under a towel, as the paper's first task hides the carton.
    const sim::Scene towel = sceneOf(import(readData("fridge_milk.bddl"), true));
    QVERIFY(towel.world.coverOn("milk_1").has_value());
    // Twins told apart by place: hidden in a drawer, the bowl is told by its side, which the
    // drawer does not change, never by front or back, which it does.
    const sim::BddlImport twins = import(readData("two_black_bowls_plate.bddl"), true);
    const std::string said = twins.scene["formal_goal"];
    QVERIFY2(!contains(said, "front") && !contains(said, "back"), said.c_str());
    const std::string bowl = said.substr(4, said.find("\" \"") - 3);
    QCOMPARE(resolveDescription(bowl, sceneOf(twins).world, KnowledgeBase::builtIn()),
             std::string("akita_black_bowl_1"));
    // Refused where the goal moves nothing.
    QVERIFY(contains(refusal(problem("(Open plate_1)"), true), "does not open or close"));
}

void TestBddl::refusalsNameTheProblemAndTheLine_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("expected");
    QTest::newRow("predicate") << QString::fromStdString(problem("(TurnOn plate_1)"))
                               << "t.bddl:11: the simulator cannot express the predicate TurnOn";
    QTest::newRow("unknown name") << QString::fromStdString(
                                         problem("(On akita_black_bowl_1 plat_1)"))
                                  << "\"plat_1\" names no object, fixture or region";
    QTest::newRow("type") << QString::fromStdString(problem("(On akita_black_bowl_1 plate_1)",
                                                            "gizmo_1 - flux_capacitor"))
                          << "t.bddl:8: the type \"flux_capacitor\" names no category";
    // Neither standing nor laid on its side (a rack's slot takes it lying: wine_bottle_rack).
    QTest::newRow("too long")
        << QString::fromStdString(
               problem("(In wine_bottle_1 wooden_cabinet_1_top_region)",
                       "wine_bottle_1 - wine_bottle wooden_cabinet_1 - wooden_cabinet"))
        << "laid on its side it is 30 cm by 8 cm and 8 cm high; the inside of";
    QTest::newRow("too tall behind a door")
        << QString::fromStdString(problem("(In wine_bottle_1 microwave_1)",
                                          "wine_bottle_1 - wine_bottle microwave_1 - microwave"))
        << "and through a door the arm puts things in standing";
    QTest::newRow("already reached")
        << QString::fromStdString(problem("(Not (On akita_black_bowl_1 plate_1))"))
        << "the goal already holds where the problem starts";
    QTest::newRow("not graspable") << QString::fromStdString(problem("(On kitchen_table plate_1)"))
                                   << "cannot be moved by the arm";
    QTest::newRow("unclosed") << "(define (problem P)\n (:goal (And (On a b))"
                              << "t.bddl:2: the '(' opened here is never closed";
    QTest::newRow("stray") << ")"
                           << "t.bddl:1: a ')' closes nothing";
    QTest::newRow("no goal") << "(define (problem P) (:domain robosuite))"
                             << "the problem has no (:goal ...)";
    QTest::newRow("not bddl") << "{\"objects\": []}"
                              << "a BDDL problem starts with (define";
    QTest::newRow("empty") << ""
                           << "the file is empty";
    QTest::newRow("deep") << QString(200, '(') + QString(200, ')') << "nested more than";
    QTest::newRow("twice placed") << QString::fromStdString(
                                         problem("(On akita_black_bowl_1 plate_1)", "",
                                                 "(On plate_1 kitchen_table_bowl_init_region)"))
                                  << "plate_1 is placed twice";
    QTest::newRow("cabinet without a drawer")
        << QString::fromStdString(
               problem("(Open wooden_cabinet_1)", "wooden_cabinet_1 - wooden_cabinet"))
        << "opens by its drawers";
}

void TestBddl::refusalsNameTheProblemAndTheLine() {
    QFETCH(QString, text);
    QFETCH(QString, expected);
    const std::string message = refusal(text.toStdString());
    QVERIFY2(contains(message, expected.toStdString()), message.c_str());
}

void TestBddl::anOpenBasketHoldsWhatSticksOutOfIt() {
    // Refused once as too tall to stand in it: only what closes, or a rack's slots, limit how
    // tall its contents stand.
    const std::string basket = refusal(
        problem("(In wine_bottle_1 basket_1)", "wine_bottle_1 - wine_bottle basket_1 - basket"));
    QVERIFY2(basket.empty(), basket.c_str());
}

void TestBddl::typeTableErrorsNameTheField() {
    auto error = [](const char* text) {
        try {
            (void)sim::BddlTypes::read(nlohmann::json::parse(text), KnowledgeBase::builtIn());
        } catch (const JsonError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    const std::string base = R"("tables": ["table"], "categories": {}, "kinds": [],
                                "default": {"size": [0.1, 0.1, 0.1]})";
    QVERIFY(error(("{" + base + R"(, "types": {}})").c_str()).empty());
    std::string e = error(("{" + base + R"(, "types": {"gizmo": {"category": "gizm"}}})").c_str());
    QVERIFY2(contains(e, "types.gizmo.category") && contains(e, "unknown category"), e.c_str());
    e = error(
        ("{" + base + R"(, "types": {"x": {"category": "bowl", "size": [1, -1, 1]}}})").c_str());
    QVERIFY2(contains(e, "types.x.size"), e.c_str());
    e = error(
        ("{" + base + R"(, "types": {"x": {"category": "shelf", "regions": {"r": "under"}}}})")
            .c_str());
    QVERIFY2(contains(e, "types.x.regions.r"), e.c_str());
    e = error(R"({"tables": []})");
    QVERIFY2(contains(e, "types"), e.c_str());
}

void TestBddl::garbageIsRefusedNeverThrownOtherwise() {
    // Mangled versions of a real problem: each either imports or is refused with a BddlError;
    // nothing else escapes.
    const std::string text = readData("frypan_on_stove_and_drawer.bddl");
    std::size_t refused = 0;
    for (std::size_t cut = 0; cut < text.size(); cut += 37) {
        for (const std::string& mangled :
             {text.substr(0, cut), text.substr(cut), text.substr(0, cut) + ")" + text.substr(cut),
              text.substr(0, cut) + "(" + text.substr(cut)}) {
            try {
                (void)import(mangled);
            } catch (const sim::BddlError&) {
                ++refused;
            }
        }
    }
    QVERIFY(refused > 0);
}

QTEST_GUILESS_MAIN(TestBddl)
#include "tst_bddl.moc"
