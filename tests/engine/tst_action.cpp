#include "engine/action.h"
#include "engine/jsontext.h"
#include "tests/testsupport.h"

#include <QTest>

#include <stdexcept>

using namespace evlm;
using nlohmann::json;

Q_DECLARE_METATYPE(evlm::Action)

class TestAction : public QObject {
    Q_OBJECT

private slots:
    void primitiveNames();
    void roundTrip_data();
    void roundTrip();
    void malformedJson_data();
    void malformedJson();
    void parseText_data();
    void parseText();
    void parseTextErrors_data();
    void parseTextErrors();
    void parseSeveralSteps();
    void problems();
};

void TestAction::primitiveNames() {
    QCOMPARE(allPrimitives().size(), std::size_t(4));
    for (Primitive p : allPrimitives()) {
        QCOMPARE(primitiveFromString(nameOf(p)), std::optional<Primitive>(p));
    }
    QCOMPARE(primitiveFromString("grasp"), std::optional<Primitive>(Primitive::Grasp));
    QVERIFY(!primitiveFromString("PICK"));
    QCOMPARE(placeRelationFromString("into"), std::optional<PlaceRelation>(PlaceRelation::In));
    QCOMPARE(placeRelationFromString("ON"), std::optional<PlaceRelation>(PlaceRelation::On));
    QVERIFY(!placeRelationFromString("under"));
}

void TestAction::roundTrip_data() {
    QTest::addColumn<Action>("action");
    QTest::addColumn<QString>("text");
    QTest::newRow("grasp") << Action::grasp(ObjectRef::node("banana")) << "GRASP banana";
    QTest::newRow("open") << Action::open(ObjectRef::node("drawer_blue")) << "OPEN drawer_blue";
    QTest::newRow("close") << Action::close(ObjectRef::node("fridge_door")) << "CLOSE fridge_door";
    QTest::newRow("place in") << Action::place(ObjectRef::node("banana"), PlaceRelation::In,
                                               ObjectRef::node("drawer_blue"))
                              << "PLACE banana in drawer_blue";
    QTest::newRow("place on") << Action::place(ObjectRef::node("bread"), PlaceRelation::On,
                                               ObjectRef::node("plate"))
                              << "PLACE bread on plate";
    QTest::newRow("placeholder target")
        << Action::place(ObjectRef::node("banana"), PlaceRelation::In,
                         ObjectRef::waiting("the drawer containing only fruits"))
        << "PLACE banana in <the drawer containing only fruits>";
    QTest::newRow("placeholder object")
        << Action::grasp(ObjectRef::waiting("the object that requires refrigeration"))
        << "GRASP <the object that requires refrigeration>";
    QTest::newRow("beside") << Action::place(ObjectRef::node("apple"), PlaceRelation::On,
                                             ObjectRef::node("table"),
                                             PlaceSpot::beside(Side::RightOf, "plate"))
                            << "PLACE apple on table right of plate";
    QTest::newRow("in front of") << Action::place(ObjectRef::node("cup"), PlaceRelation::On,
                                                  ObjectRef::node("table"),
                                                  PlaceSpot::beside(Side::InFrontOf, "bowl_2"))
                                 << "PLACE cup on table in front of bowl_2";
    QTest::newRow("behind") << Action::place(ObjectRef::node("cup"), PlaceRelation::On,
                                             ObjectRef::node("tray"),
                                             PlaceSpot::beside(Side::Behind, "box"))
                            << "PLACE cup on tray behind box";
    QTest::newRow("region") << Action::place(ObjectRef::node("mug"), PlaceRelation::On,
                                             ObjectRef::node("table"), PlaceSpot::in("front_left"))
                            << "PLACE mug on table at the front left";
}

void TestAction::roundTrip() {
    QFETCH(Action, action);
    QFETCH(QString, text);
    QVERIFY(action.problems().empty());
    const json j = action;
    QCOMPARE(j.get<Action>(), action);
    QCOMPARE(QString::fromStdString(toText(action)), text);
    QCOMPARE(parseAction(text.toStdString()), action);
}

void TestAction::malformedJson_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("path");
    QTest::addColumn<QString>("problem");
    QTest::newRow("not an object") << R"("GRASP banana")"
                                   << ""
                                   << "expected an object";
    QTest::newRow("unknown primitive") << R"({"primitive": "PICK", "object": "banana"})"
                                       << "primitive"
                                       << "unknown primitive \"PICK\"";
    QTest::newRow("no primitive") << R"({"object": "banana"})"
                                  << "primitive"
                                  << "required field is missing";
    QTest::newRow("no object") << R"({"primitive": "GRASP"})"
                               << "object"
                               << "required field is missing";
    QTest::newRow("object with space") << R"({"primitive": "GRASP", "object": "the banana"})"
                                       << "object"
                                       << "is not an object id";
    QTest::newRow("object a number") << R"({"primitive": "GRASP", "object": 7})"
                                     << "object"
                                     << "expected an object id or {\"placeholder\"";
    QTest::newRow("empty placeholder")
        << R"({"primitive": "GRASP", "object": {"placeholder": "  "}})"
        << "object.placeholder"
        << "is empty";
    QTest::newRow("placeholder typo") << R"({"primitive": "GRASP", "object": {"placeholdr": "x"}})"
                                      << "object.placeholdr"
                                      << "unknown field";
    QTest::newRow("place without target")
        << R"({"primitive": "PLACE", "object": "banana", "relation": "in"})"
        << "target"
        << "PLACE needs a target";
    QTest::newRow("place without relation")
        << R"({"primitive": "PLACE", "object": "banana", "target": "plate"})"
        << "relation"
        << "PLACE needs a relation";
    QTest::newRow("place bad relation")
        << R"({"primitive": "PLACE", "object": "banana", "target": "plate", "relation": "under"})"
        << "relation"
        << "unknown place relation \"under\"";
    QTest::newRow("place in itself")
        << R"({"primitive": "PLACE", "object": "banana", "target": "banana", "relation": "on"})"
        << "target"
        << "in or on itself";
    QTest::newRow("grasp with target")
        << R"({"primitive": "GRASP", "object": "banana", "target": "plate"})"
        << "target"
        << "GRASP takes no target";
    QTest::newRow("open with relation")
        << R"({"primitive": "OPEN", "object": "drawer", "relation": "in"})"
        << "relation"
        << "OPEN takes no relation";
    QTest::newRow("extra field") << R"({"primitive": "OPEN", "object": "drawer", "speed": 2})"
                                 << "speed"
                                 << "unknown field";
    QTest::newRow("spot on grasp")
        << R"({"primitive": "GRASP", "object": "cup", "spot": {"region": "front"}})"
        << "spot"
        << "GRASP takes no place";
    QTest::newRow("spot in a container")
        << R"({"primitive": "PLACE", "object": "cup", "target": "drawer", "relation": "in",
              "spot": {"region": "front"}})"
        << "spot"
        << "is a place on a surface";
    QTest::newRow("spot unknown region")
        << R"({"primitive": "PLACE", "object": "cup", "target": "table", "relation": "on",
              "spot": {"region": "top"}})"
        << "spot.region"
        << "\"top\" is not a region of a surface";
    QTest::newRow("spot unknown side")
        << R"({"primitive": "PLACE", "object": "cup", "target": "table", "relation": "on",
              "spot": {"side": "Under", "of": "plate"}})"
        << "spot.side"
        << "\"Under\" is not a side";
    QTest::newRow("spot side and region")
        << R"({"primitive": "PLACE", "object": "cup", "target": "table", "relation": "on",
              "spot": {"side": "LeftOf", "of": "plate", "region": "front"}})"
        << "spot"
        << "give one of side or region";
    QTest::newRow("spot side without anchor")
        << R"({"primitive": "PLACE", "object": "cup", "target": "table", "relation": "on",
              "spot": {"side": "LeftOf"}})"
        << "spot.of"
        << "required field is missing";
    QTest::newRow("spot beside itself")
        << R"({"primitive": "PLACE", "object": "cup", "target": "table", "relation": "on",
              "spot": {"side": "LeftOf", "of": "cup"}})"
        << "spot"
        << "beside itself";
}

void TestAction::malformedJson() {
    QFETCH(QString, text);
    QFETCH(QString, path);
    QFETCH(QString, problem);
    expectJsonError<Action>(text, path, problem);
}

void TestAction::parseText_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("canonical");
    QTest::newRow("lower case") << "grasp banana"
                                << "GRASP banana";
    QTest::newRow("spaces") << "   OPEN    drawer_blue  "
                            << "OPEN drawer_blue";
    QTest::newRow("into") << "place banana into drawer_blue"
                          << "PLACE banana in drawer_blue";
    QTest::newRow("onto") << "PLACE bread onto plate"
                          << "PLACE bread on plate";
    QTest::newRow("placeholder spaces") << "PLACE banana in < the fruit drawer >"
                                        << "PLACE banana in <the fruit drawer>";
    QTest::newRow("region without the") << "place mug on table at back_right"
                                        << "PLACE mug on table at the back right";
    QTest::newRow("region centre") << "PLACE mug on table at the centre"
                                   << "PLACE mug on table at the middle";
    QTest::newRow("corner either way") << "PLACE mug on table at left_front"
                                       << "PLACE mug on table at the front left";
    QTest::newRow("predicate form") << "PLACE apple on table RightOf plate"
                                    << "PLACE apple on table right of plate";
    QTest::newRow("side any case") << "PLACE apple ON table In Front Of plate"
                                   << "PLACE apple on table in front of plate";
}

void TestAction::parseText() {
    QFETCH(QString, text);
    QFETCH(QString, canonical);
    QCOMPARE(QString::fromStdString(toText(parseAction(text.toStdString()))), canonical);
}

void TestAction::parseTextErrors_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("problem");
    QTest::newRow("empty") << "  "
                           << "an empty step";
    QTest::newRow("unknown primitive") << "PICK banana"
                                       << "unknown primitive \"PICK\"";
    QTest::newRow("grasp two objects") << "GRASP banana apple"
                                       << "takes exactly one object";
    QTest::newRow("grasp nothing") << "GRASP"
                                   << "takes exactly one object";
    QTest::newRow("place short") << "PLACE banana drawer"
                                 << "PLACE <object> in|on <target>";
    QTest::newRow("place relation") << "PLACE banana under plate"
                                    << "\"under\" is not a place relation";
    QTest::newRow("place itself") << "PLACE banana on banana"
                                  << "in or on itself";
    QTest::newRow("unclosed placeholder") << "PLACE banana in <the drawer"
                                          << "is not closed with '>'";
    QTest::newRow("stray bracket") << "GRASP banana>"
                                   << "'>' without a matching '<'";
    QTest::newRow("nested") << "GRASP <a <b>>"
                            << "cannot hold another '<'";
    QTest::newRow("bad id") << "GRASP ban@na"
                            << "is not an object id";
    QTest::newRow("spot in a container") << "PLACE cup in drawer left of plate"
                                         << "is a place on a surface";
    QTest::newRow("unknown region") << "PLACE cup on table at the top"
                                    << "\"top\" is not a region of a surface";
    QTest::newRow("half a side") << "PLACE cup on table left plate"
                                 << "after the target comes left of|right of";
    QTest::newRow("beside two") << "PLACE cup on table behind plate bowl"
                                << "after the target comes";
    QTest::newRow("beside itself") << "PLACE cup on table left of cup"
                                   << "beside itself";
}

void TestAction::parseTextErrors() {
    QFETCH(QString, text);
    QFETCH(QString, problem);
    try {
        parseAction(text.toStdString());
        QFAIL("malformed step was accepted");
    } catch (const std::invalid_argument& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains(problem), e.what());
    }
}

void TestAction::parseSeveralSteps() {
    const auto steps = parseActions("OPEN drawer_blue; GRASP banana\nPLACE banana in drawer_blue;");
    QCOMPARE(steps.size(), std::size_t(3));
    QCOMPARE(steps[2], Action::place(ObjectRef::node("banana"), PlaceRelation::In,
                                     ObjectRef::node("drawer_blue")));
    QVERIFY(parseActions(" ; \n").empty());
    try {
        parseActions("OPEN drawer_blue; GRASP; CLOSE drawer_blue");
        QFAIL("accepted a GRASP without object");
    } catch (const std::invalid_argument& e) {
        QVERIFY2(QString::fromUtf8(e.what()).startsWith("step 2: "), e.what());
    }
}

void TestAction::problems() {
    Action a;
    a.primitive = Primitive::Place;
    const auto p = a.problems();
    QCOMPARE(p.size(), std::size_t(3));
    QVERIFY(QString::fromStdString(p[0]).contains("needs an object"));
    QVERIFY(QString::fromStdString(p[1]).contains("needs a target"));
    QVERIFY(QString::fromStdString(p[2]).contains("needs a relation"));
    Action open = Action::open(ObjectRef::node("drawer"));
    open.relation = PlaceRelation::In;
    QCOMPARE(open.problems().size(), std::size_t(1));
}

QTEST_GUILESS_MAIN(TestAction)
#include "tst_action.moc"
