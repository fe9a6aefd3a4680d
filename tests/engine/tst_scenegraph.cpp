#include "engine/jsontext.h"
#include "engine/scenegraph.h"
#include "tests/testsupport.h"

#include <QTest>

using namespace evlm;
using nlohmann::json;

Q_DECLARE_METATYPE(evlm::SceneGraph)

namespace {

SceneGraph drawerScene() {
    SceneGraph g;
    SceneNode banana{.id = "banana",
                     .category = "banana",
                     .color = "yellow",
                     .box = ImageBox{10, 20, 30, 40},
                     .mask = "masks/1.png",
                     .position = Position3{0.4, 0.1, 0.05}};
    banana.attributes["ripe"] = "yes";
    g.nodes.push_back(banana);
    g.nodes.push_back({.id = "cup",
                       .category = "cup",
                       .color = "green",
                       .position = Position3{0.35, -0.2, 0.05}});
    g.nodes.push_back(
        {.id = "drawer_blue", .category = "drawer", .color = "blue", .state = PartState::Closed});
    g.nodes.push_back(
        {.id = "drawer_red", .category = "drawer", .color = "red", .state = PartState::Closed});
    g.nodes.push_back({.id = "table", .category = "table"});
    g.edges = {{"banana", Relation::On, "table"},
               {"cup", Relation::Front, "drawer_blue"},
               {"drawer_red", Relation::Left, "drawer_blue"}};
    return g;
}

} // namespace

class TestSceneGraph : public QObject {
    Q_OBJECT

private slots:
    void roundTrip_data();
    void roundTrip();
    void malformed_data();
    void malformed();
    void relationNames();
    void canonicalSpelling();
    void objectsInFront();
    void problems();
    void diffReportsEveryKindOfChange();
    void diffIgnoresSpellingAndNoise();
    void diffRoundTrip();
    void compactTextKeepsWhatThePlannerNeeds();
    void aSizeIsAFieldWrittenAsItAlwaysWas();
    void handleDoorAndLyingAreFieldsReadStrictly();
};

void TestSceneGraph::roundTrip_data() {
    QTest::addColumn<SceneGraph>("graph");
    QTest::newRow("empty") << SceneGraph{};
    QTest::newRow("drawer scene") << drawerScene();
    SceneGraph every;
    for (Relation r : allRelations()) {
        every.nodes.push_back({.id = "a" + std::string(nameOf(r)), .category = "thing"});
    }
    for (std::size_t i = 0; i + 1 < every.nodes.size(); ++i) {
        every.edges.push_back({every.nodes[i].id, allRelations()[i], every.nodes[i + 1].id});
    }
    every.nodes[0].state = PartState::Open;
    QTest::newRow("every relation") << every;
}

void TestSceneGraph::roundTrip() {
    QFETCH(SceneGraph, graph);
    const json j = graph;
    QCOMPARE(j.get<SceneGraph>(), graph);
    // And through text, as a session file stores it.
    QCOMPARE(fromJsonText<SceneGraph>(j.dump()), graph);
}

void TestSceneGraph::malformed_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("path");
    QTest::addColumn<QString>("problem");

    QTest::newRow("not an object") << "[]"
                                   << ""
                                   << "expected an object";
    QTest::newRow("no nodes") << R"({"edges": []})"
                              << "nodes"
                              << "required field is missing";
    QTest::newRow("nodes not array") << R"({"nodes": {}})"
                                     << "nodes"
                                     << "expected an array";
    QTest::newRow("missing id") << R"({"nodes": [{"category": "cup"}]})"
                                << "nodes[0].id"
                                << "required field is missing";
    QTest::newRow("id with space") << R"({"nodes": [{"id": "red apple", "category": "apple"}]})"
                                   << "nodes[0].id"
                                   << "is not an object id";
    QTest::newRow("id a number") << R"({"nodes": [{"id": 3, "category": "apple"}]})"
                                 << "nodes[0].id"
                                 << "expected a string, found the number 3";
    QTest::newRow("empty category") << R"({"nodes": [{"id": "a", "category": ""}]})"
                                    << "nodes[0].category"
                                    << "is empty";
    QTest::newRow("duplicate id")
        << R"({"nodes": [{"id": "a", "category": "x"}, {"id": "a", "category": "y"}]})"
        << "nodes[1].id"
        << "already the id of nodes[0]";
    QTest::newRow("unknown state")
        << R"({"nodes": [{"id": "a", "category": "x", "state": "ajar"}]})"
        << "nodes[0].state"
        << "unknown state \"ajar\"";
    QTest::newRow("typo field") << R"({"nodes": [{"id": "a", "category": "x", "colour": "red"}]})"
                                << "nodes[0].colour"
                                << "unknown field";
    QTest::newRow("attribute not text")
        << R"({"nodes": [{"id": "a", "category": "x", "attributes": {"weight": 3}}]})"
        << "nodes[0].attributes.weight"
        << "expected a string";
    QTest::newRow("box negative")
        << R"({"nodes": [{"id": "a", "category": "x", "box": {"x": 1, "y": 2, "width": -3, "height": 4}}]})"
        << "nodes[0].box"
        << "must be positive";
    QTest::newRow("box missing height")
        << R"({"nodes": [{"id": "a", "category": "x", "box": {"x": 1, "y": 2, "width": 3}}]})"
        << "nodes[0].box.height"
        << "required field is missing";
    QTest::newRow("box fractional")
        << R"({"nodes": [{"id": "a", "category": "x", "box": {"x": 1.5, "y": 2, "width": 3, "height": 4}}]})"
        << "nodes[0].box.x"
        << "expected an integer";
    QTest::newRow("position two numbers")
        << R"({"nodes": [{"id": "a", "category": "x", "position": [1, 2]}]})"
        << "nodes[0].position"
        << "expected [x, y, z]";
    QTest::newRow("position text")
        << R"({"nodes": [{"id": "a", "category": "x", "position": [1, "2", 3]}]})"
        << "nodes[0].position[1]"
        << "expected a number";
    QTest::newRow("unknown relation")
        << R"({"nodes": [{"id": "a", "category": "x"}, {"id": "b", "category": "y"}],
              "edges": [{"from": "a", "relation": "near", "to": "b"}]})"
        << "edges[0].relation"
        << "unknown relation \"near\"";
    QTest::newRow("edge to missing node") << R"({"nodes": [{"id": "a", "category": "x"}],
              "edges": [{"from": "a", "relation": "on", "to": "table"}]})"
                                          << "edges[0].to"
                                          << "\"table\" is not a node of the graph";
    QTest::newRow("self edge") << R"({"nodes": [{"id": "a", "category": "x"}],
              "edges": [{"from": "a", "relation": "on", "to": "a"}]})"
                               << "edges[0]"
                               << "to itself";
    QTest::newRow("edge missing relation")
        << R"({"nodes": [{"id": "a", "category": "x"}, {"id": "b", "category": "y"}],
              "edges": [{"from": "a", "to": "b"}]})"
        << "edges[0].relation"
        << "required field is missing";
    QTest::newRow("syntax error") << R"({"nodes": [)"
                                  << ""
                                  << "not valid JSON: line 1";
}

void TestSceneGraph::malformed() {
    QFETCH(QString, text);
    QFETCH(QString, path);
    QFETCH(QString, problem);
    expectJsonError<SceneGraph>(text, path, problem);
}

void TestSceneGraph::relationNames() {
    QCOMPARE(allRelations().size(), std::size_t(8));
    for (Relation r : allRelations()) {
        QCOMPARE(relationFromString(nameOf(r)), std::optional<Relation>(r));
    }
    QCOMPARE(relationFromString("FRONT"), std::optional<Relation>(Relation::Front));
    QVERIFY(!relationFromString("near"));
}

void TestSceneGraph::canonicalSpelling() {
    QCOMPARE(canonical({"a", Relation::Behind, "b"}), (SceneEdge{"b", Relation::Front, "a"}));
    QCOMPARE(canonical({"a", Relation::Below, "b"}), (SceneEdge{"b", Relation::Above, "a"}));
    QCOMPARE(canonical({"a", Relation::Right, "b"}), (SceneEdge{"b", Relation::Left, "a"}));
    QCOMPARE(canonical({"a", Relation::Inside, "b"}), (SceneEdge{"a", Relation::Inside, "b"}));
    const SceneGraph g = drawerScene();
    QVERIFY(g.hasRelation("drawer_blue", Relation::Behind, "cup"));
    QVERIFY(g.hasRelation("cup", Relation::Front, "drawer_blue"));
    QVERIFY(!g.hasRelation("drawer_blue", Relation::Front, "cup"));
    QVERIFY(g.hasRelation("drawer_blue", Relation::Right, "drawer_red"));
}

void TestSceneGraph::objectsInFront() {
    SceneGraph g = drawerScene();
    QCOMPARE(g.objectsInFrontOf("drawer_blue"), std::vector<std::string>{"cup"});
    QVERIFY(g.objectsInFrontOf("drawer_red").empty());
    // The same fact written from the drawer's side.
    g.nodes.push_back({.id = "bowl", .category = "bowl"});
    g.edges.push_back({"drawer_red", Relation::Behind, "bowl"});
    QCOMPARE(g.objectsInFrontOf("drawer_red"), std::vector<std::string>{"bowl"});
}

void TestSceneGraph::problems() {
    QVERIFY(drawerScene().problems().empty());
    SceneGraph g = drawerScene();
    g.nodes.push_back(g.nodes.front());
    g.nodes.push_back({.id = "two words", .category = "x"});
    g.edges.push_back({"banana", Relation::On, "ghost"});
    g.edges.push_back({"drawer_blue", Relation::Behind, "cup"}); // repeats edges[1]
    const auto p = g.problems();
    QCOMPARE(p.size(), std::size_t(4));
    QVERIFY(QString::fromStdString(p[0]).contains("used by an earlier node"));
    QVERIFY(QString::fromStdString(p[1]).contains("not one word"));
    QVERIFY(QString::fromStdString(p[2]).contains("\"ghost\" is not a node"));
    QVERIFY(QString::fromStdString(p[3]).contains("repeats an earlier edge"));
}

void TestSceneGraph::diffReportsEveryKindOfChange() {
    const SceneGraph before = drawerScene();
    SceneGraph after = before;
    // OPEN drawer_blue, GRASP the banana: its node moves, the drawer's state changes.
    after.node("drawer_blue")->state = PartState::Open;
    after.node("banana")->position = Position3{0.4, 0.1, 0.30};
    after.node("banana")->attributes["ripe"] = "no";
    after.node("cup")->color = "dark green";
    after.edges.erase(after.edges.begin()); // banana no longer on the table
    after.nodes.push_back({.id = "apple", .category = "apple", .color = "red"});
    after.edges.push_back({"apple", Relation::Inside, "drawer_blue"});
    after.nodes.erase(after.nodes.begin() + 4); // the table is no longer seen

    const GraphDiff d = diffGraphs(before, after);
    QCOMPARE(d.appeared, std::vector<std::string>{"apple"});
    QCOMPARE(d.disappeared, std::vector<std::string>{"table"});
    const std::vector<NodeChange> expected = {
        {"banana", "attributes.ripe", "yes", "no"},
        {"banana", "position", "0.400 0.100 0.050", "0.400 0.100 0.300"},
        {"cup", "color", "green", "dark green"},
        {"drawer_blue", "state", "closed", "open"},
    };
    QCOMPARE(d.changed, expected);
    QCOMPARE(d.addedRelations,
             (std::vector<SceneEdge>{{"apple", Relation::Inside, "drawer_blue"}}));
    QCOMPARE(d.removedRelations, (std::vector<SceneEdge>{{"banana", Relation::On, "table"}}));
    QVERIFY(!d.empty());
    const QString text = QString::fromStdString(d.describe());
    QVERIFY(text.contains("changed: drawer_blue state closed -> open"));
    QVERIFY(text.contains("removed relation: banana on table"));
}

void TestSceneGraph::diffIgnoresSpellingAndNoise() {
    const SceneGraph before = drawerScene();
    SceneGraph after = before;
    after.edges[1] = {"drawer_blue", Relation::Behind, "cup"}; // same fact, other spelling
    after.node("cup")->position->x += 0.01;                    // depth noise below 2 cm
    const GraphDiff d = diffGraphs(before, after);
    QVERIFY2(d.empty(), d.describe().c_str());
    QCOMPARE(d.describe(), std::string("nothing changed\n"));
    DiffOptions strict;
    strict.moveTolerance = 0.005;
    QCOMPARE(diffGraphs(before, after, strict).changed.size(), std::size_t(1));
}

void TestSceneGraph::diffRoundTrip() {
    SceneGraph after = drawerScene();
    after.node("drawer_red")->state = PartState::Open;
    after.nodes.push_back({.id = "apple", .category = "apple", .color = "red"});
    after.edges.push_back({"apple", Relation::Inside, "drawer_red"});
    const GraphDiff d = diffGraphs(drawerScene(), after);
    QCOMPARE(json(d).get<GraphDiff>(), d);
    QCOMPARE(json(GraphDiff{}).get<GraphDiff>(), GraphDiff{});
    try {
        json bad = d;
        bad["appeared"] = "apple";
        bad.get<GraphDiff>();
        QFAIL("accepted a string for a list");
    } catch (const JsonError& e) {
        QCOMPARE(e.path(), std::string("appeared"));
    }
}

void TestSceneGraph::compactTextKeepsWhatThePlannerNeeds() {
    SceneGraph g = drawerScene();
    g.edges.push_back({"drawer_blue", Relation::Behind, "cup"}); // the same fact again
    const std::string text = compactText(g);
    QCOMPARE(QString::fromStdString(text).split('\n').first(), QStringLiteral("objects:"));
    QVERIFY(text.find("banana: banana, yellow, ripe=yes\n") != std::string::npos);
    QVERIFY(text.find("drawer_blue: drawer, blue, closed\n") != std::string::npos);
    QVERIFY(text.find("table: table\n") != std::string::npos);
    for (const auto& e : drawerScene().edges) {
        QVERIFY2(text.find(toText(canonical(e)) + "\n") != std::string::npos, toText(e).c_str());
    }
    QCOMPARE(QString::fromStdString(text).count(QStringLiteral("cup front drawer_blue")), 1);
    QVERIFY(text.find("masks/1.png") == std::string::npos); // what planning does not use
    QVERIFY(text.size() < nlohmann::json(g).dump().size() / 2);
}

void TestSceneGraph::aSizeIsAFieldWrittenAsItAlwaysWas() {
    SceneGraph g;
    SceneNode apple{.id = "apple", .category = "apple", .size = extentToMm(0.08049, 0.0801, 0.05)};
    QCOMPARE(*apple.size, (Extent3{0.080, 0.080, 0.050})); // to the millimetre
    apple.attributes["ripe"] = "yes";
    g.nodes.push_back(apple);
    // Written among the attributes, as sessions and prompts have always had it.
    const json j = g;
    QCOMPARE(j["nodes"][0]["attributes"]["size"].get<std::string>(),
             std::string("0.080 0.080 0.050"));
    const SceneGraph back = fromJsonText<SceneGraph>(j.dump());
    QCOMPARE(back.nodes[0].size, apple.size);
    QVERIFY(!back.nodes[0].attributes.count("size")); // the field, not a free attribute
    // A size that is no three numbers stays a free attribute, and the size is unknown.
    for (const char* words : {"small", "0.1 0.2", "-0.1 0.2 0.3", "1e999 0 0", "nan 0 0", ""}) {
        const SceneGraph v = fromJsonText<SceneGraph>(
            std::string(R"({"nodes": [{"id": "a", "category": "apple", "attributes": {"size": ")") +
            words + R"("}}]})");
        QVERIFY2(!v.nodes[0].size, words);
        QCOMPARE(v.nodes[0].attributes.at("size"), std::string(words));
    }
    // A change of size reads in a diff as the attribute it is written as.
    SceneGraph grown = g;
    grown.nodes[0].size = Extent3{0.1, 0.08, 0.05};
    const GraphDiff d = diffGraphs(g, grown);
    QCOMPARE(d.changed.size(), std::size_t{1});
    QCOMPARE(d.changed[0].field, std::string("attributes.size"));
    QCOMPARE(d.changed[0].after, std::string("0.100 0.080 0.050"));
    // What the planner reads leaves geometry out.
    QVERIFY(compactText(g).find("0.080") == std::string::npos);
}

// Where the arm goes comes from the scene graph's geometry, which a VLM may write as text: a
// handle of three finite numbers, a door of two corners in order, a lying object's whole
// degrees; anything else stays a free attribute and the field is unknown. Written as the
// attributes sessions and prompts have always had.
void TestSceneGraph::handleDoorAndLyingAreFieldsReadStrictly() {
    SceneNode drawer{.id = "drawer",
                     .category = "drawer",
                     .handle = positionToMm(0.51249, -0.26, 0.15),
                     .door = Corners3{{0.48, 0.52, 0.0}, {0.62, 0.54, 0.293}},
                     .lyingAxis = 90};
    QCOMPARE(*drawer.handle, (Position3{0.512, -0.26, 0.15})); // to the millimetre
    SceneGraph g;
    g.nodes.push_back(drawer);
    const json j = g;
    QCOMPARE(j["nodes"][0]["attributes"]["handle"].get<std::string>(),
             std::string("0.512 -0.260 0.150"));
    QCOMPARE(j["nodes"][0]["attributes"]["door"].get<std::string>(),
             std::string("0.480 0.520 0.000 0.620 0.540 0.293"));
    QCOMPARE(j["nodes"][0]["attributes"]["pose"].get<std::string>(), std::string("lying"));
    QCOMPARE(j["nodes"][0]["attributes"]["axis"].get<std::string>(), std::string("90"));
    const SceneGraph back = fromJsonText<SceneGraph>(j.dump());
    QCOMPARE(back.nodes[0], drawer);
    QVERIFY(back.nodes[0].attributes.empty());
    // The planner's text still lists them, as it did when they were free attributes.
    QVERIFY(compactText(g).find("handle=0.512 -0.260 0.150") != std::string::npos);
    const auto read = [](const char* key, const std::string& value) {
        SceneNode n;
        n.attributes[key] = value;
        if (std::string(key) == "axis") {
            n.attributes["pose"] = "lying";
        }
        takeTypedAttributes(n);
        return n;
    };
    for (const char* bad : {"", "0.5 0.2", "0.5 0.2 0.1 0.9", "nan 0 0", "1e999 0 0", "0.5,0.2,0.1",
                            "left", "0.5 0.2 0.1m", "100 0 0"}) {
        const SceneNode n = read("handle", bad);
        QVERIFY2(!n.handle && n.attributes.at("handle") == bad, bad);
    }
    for (const char* bad : {"0 0 0 1 1", "1 0 0 0 1 1", "0 0 0 1 1 nan", "0 0 0 1 1 1 x"}) {
        const SceneNode n = read("door", bad);
        QVERIFY2(!n.door && n.attributes.at("door") == bad, bad);
    }
    for (const char* bad : {"", "ninety", "90.5", "400", "90 degrees"}) {
        const SceneNode n = read("axis", bad);
        QVERIFY2(!n.lyingAxis && n.attributes.at("pose") == "lying", bad);
    }
    QCOMPARE(*read("axis", "-45").lyingAxis, -45);
    // Standing up is no lying axis: "pose" "upright" stays what it says.
    SceneNode upright;
    upright.attributes = {{"pose", "upright"}, {"axis", "90"}};
    takeTypedAttributes(upright);
    QVERIFY(!upright.lyingAxis && upright.attributes.size() == 2);
}

QTEST_GUILESS_MAIN(TestSceneGraph)
#include "tst_scenegraph.moc"
