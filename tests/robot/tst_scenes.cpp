#include "engine/jsontext.h"
#include "engine/knowledgebase.h"
#include "robot/sim/scenefile.h"

#include <QTest>

#include <filesystem>

using namespace evlm;
using namespace evlm::sim;
using nlohmann::json;

namespace {

std::string scenePath(const std::string& name) {
    return resourceDir() + "/scenes/" + name + ".json";
}

Scene load(const std::string& name) {
    return loadScene(scenePath(name), KnowledgeBase::builtIn());
}

void move(World& w, const std::string& id, Placement::Kind kind, const std::string& parent) {
    w.pickUp(id);
    const auto spot = w.freeSpot(id, kind, parent);
    QVERIFY2(spot.has_value(), (id + " has no room at " + parent).c_str());
    w.putDown(id, kind, parent, *spot);
}

json sceneJson(const std::string& name) {
    return readJsonFile(scenePath(name));
}

std::size_t indexOf(const json& scene, const std::string& id) {
    for (std::size_t i = 0; i < scene["objects"].size(); ++i) {
        if (scene["objects"][i]["id"] == id) {
            return i;
        }
    }
    return 0;
}

} // namespace

class TestScenes : public QObject {
    Q_OBJECT

private slots:
    void everyShippedSceneLoads();
    void paperEndStates();
    void supportAndContainmentFollowMoves();
    void freeSpotRespectsRoom();
    void aLyingObjectFillsItsLengthAlongTheTable();
    void descriptionsInGoalsAreJudgedAsTheyWereAtTheStart();
    void badScenes_data();
    void badScenes();
    void unreadableFiles();
};

void TestScenes::everyShippedSceneLoads() {
    const auto files = shippedScenes();
    QVERIFY2(files.size() >= 10, "the five paper tasks and at least five more");
    int paper = 0;
    for (const auto& f : files) {
        std::optional<Scene> loaded;
        try {
            loaded = loadScene(f, KnowledgeBase::builtIn());
        } catch (const JsonError& e) {
            QFAIL(e.what());
        }
        const Scene& s = *loaded;
        QVERIFY2(s.world.problems().empty(), f.c_str());
        QVERIFY2(!s.goal.empty() && !s.formalGoal.isEmpty(), f.c_str());
        QVERIFY2(!s.goalReached(), (f + ": the goal holds before anything happens").c_str());
        paper += s.name.rfind("task", 0) == 0 ? 1 : 0;
    }
    QCOMPARE(paper, 5);
}

// The goal checker says success on hand-built end states and failure on near misses.
void TestScenes::paperEndStates() {
    {
        Scene s = load("task1_carton_towel");
        move(s.world, "towel", Placement::Kind::On, "table");
        move(s.world, "apple", Placement::Kind::In, "carton");
        move(s.world, "sponge", Placement::Kind::In, "carton");
        QVERIFY(!s.goalReached()); // the toy is still out
        move(s.world, "toy_duck", Placement::Kind::In, "carton");
        QVERIFY(s.goalReached());
    }
    {
        Scene s = load("task2_bread_plate");
        move(s.world, "bread", Placement::Kind::On, "plate");
        QVERIFY2(!s.goalReached(), "bread on the plate with the eggplant still there");
        move(s.world, "eggplant", Placement::Kind::On, "table");
        QVERIFY(s.goalReached());
    }
    {
        Scene s = load("task3_pepsi_fridge");
        move(s.world, "sprite_can", Placement::Kind::On, "handover_zone");
        QVERIFY2(!s.goalReached(), "a Sprite handed over for a Pepsi");
        s.world.setOpen("fridge", true);
        move(s.world, "pepsi_can", Placement::Kind::On, "handover_zone");
        QVERIFY(s.goalReached());
    }
    {
        Scene s = load("task4_refrigerate");
        s.world.setOpen("cabinet", true);
        s.world.setOpen("fridge", true);
        move(s.world, "cookies", Placement::Kind::In, "fridge");
        QVERIFY2(!s.goalReached(), "the cookies went in, the milk did not");
        move(s.world, "milk", Placement::Kind::In, "fridge");
        QVERIFY(s.goalReached());
    }
    {
        Scene s = load("task5_fruit_drawer");
        s.world.setOpen("drawer_red", true);
        move(s.world, "banana", Placement::Kind::In, "drawer_red");
        QVERIFY2(!s.goalReached(), "the banana in the wrong drawer");
        s.world.setOpen("drawer_blue", true);
        move(s.world, "banana", Placement::Kind::In, "drawer_blue");
        QVERIFY(s.goalReached());
        s.world.setOpen("drawer_blue", false);
        QVERIFY(s.goalReached()); // closing the drawer keeps the banana in it
    }
}

void TestScenes::supportAndContainmentFollowMoves() {
    Scene s = load("task5_fruit_drawer");
    World& w = s.world;
    const Eigen::AlignedBox3d closed = w.box("apple");
    w.setOpen("drawer_blue", true);
    const Eigen::AlignedBox3d open = w.box("apple");
    QVERIFY(std::abs((closed.center() - open.center()).x() - 0.18) < 1e-9); // slid out with it
    QVERIFY(std::abs(closed.min().z() - open.min().z()) < 1e-12);

    Scene plate = load("task2_bread_plate");
    World& p = plate.world;
    const Eigen::Vector3d before = p.box("eggplant").center();
    p.setGripperPoint({0.4, 0.1, 0.3});
    p.pickUp("plate");
    const Eigen::Vector3d after = p.box("eggplant").center();
    QVERIFY((after - before).norm() > 0.1); // the eggplant rides on the held plate
    QVERIFY(std::abs(p.box("eggplant").min().z() - p.box("plate").max().z()) < 1e-12);
    QVERIFY(p.isHeld("plate") && p.isOn("eggplant", "plate"));

    Scene towel = load("task1_carton_towel");
    QVERIFY(towel.world.box("towel").contains(towel.world.box("toy_duck")));
    QCOMPARE(towel.world.coverOn("toy_duck"), std::optional<std::string>("towel"));
    QVERIFY(!towel.world.coverOn("apple"));

    Scene cabinet = load("task4_refrigerate");
    QCOMPARE(cabinet.world.closedContainerAround("milk"), std::optional<std::string>("cabinet"));
    cabinet.world.setOpen("cabinet", true);
    QVERIFY(!cabinet.world.closedContainerAround("milk"));
}

void TestScenes::freeSpotRespectsRoom() {
    Scene s = load("task5_fruit_drawer");
    World& w = s.world;
    // The cup stands in front of the blue drawer: the drawer's swept region contains it.
    QVERIFY(w.sweptRegion("drawer_blue").intersects(w.box("cup")));
    QVERIFY(!w.sweptRegion("drawer_red").intersects(w.box("cup")));
    // The drawer's inside holds the banana next to the apple and the peach...
    const auto spot = w.freeSpot("banana", Placement::Kind::In, "drawer_blue");
    QVERIFY(spot.has_value());
    // ...but not the cereal-box-sized cup turned sideways.
    Object big = w.get("cup");
    big.id = "big_box";
    big.size = {0.3, 0.3, 0.3};
    big.placement = Placement{Placement::Kind::Held, {}, {0, 0}, {0, 0, 0}};
    w.add(big);
    QVERIFY(!w.freeSpot("big_box", Placement::Kind::In, "drawer_blue"));
}

void TestScenes::aLyingObjectFillsItsLengthAlongTheTable() {
    json s = sceneJson("task5_fruit_drawer");
    const std::size_t cup = s["objects"].size();
    // A 20 cm bottle on its side, its length across the table (yaw 90: along +y).
    s["objects"][cup] = {{"id", "bottle"},      {"category", "wine_bottle"},
                         {"shape", "cylinder"}, {"size", {0.07, 0.07, 0.2}},
                         {"on", "table"},       {"at", {-0.2, 0.3}},
                         {"pose", "lying"},     {"yaw", 90}};
    Scene scene = parseScene(s, "lying.json", KnowledgeBase::builtIn());
    const Object& bottle = scene.world.get("bottle");
    QVERIFY(bottle.lying());
    const Eigen::Vector3d e = scene.world.box("bottle").sizes();
    QVERIFY2(std::abs(e.x() - 0.07) < 1e-6 && std::abs(e.y() - 0.2) < 1e-6 &&
                 std::abs(e.z() - 0.07) < 1e-6,
             "lying along y: 7 cm deep, 20 cm wide, 7 cm high");
    // Its own length is along +y; its own x (as wide as its y) points down.
    QVERIFY((bottle.rotation() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitY()).norm() <
            1e-9);
    QVERIFY(scene.world.problems().empty());
    // Written and read back, it lies as it did.
    json again = s;
    again["objects"][cup] = sceneObjectJson(bottle);
    QVERIFY(again["objects"][cup]["pose"] == "lying");
    QCOMPARE(again["objects"][cup]["yaw"].get<double>(), 90.0);
    Scene back = parseScene(again, "lying.json", KnowledgeBase::builtIn());
    QVERIFY(back.world.box("bottle").isApprox(scene.world.box("bottle")));
    // A box lies on its broad side: a book 22 cm tall, 15 wide and 3 thick laid flat is 3 high.
    Object book;
    book.id = "book";
    book.category = "book";
    book.size = {0.15, 0.03, 0.22};
    book.pose = Pose::Lying;
    QVERIFY(book.extents().isApprox(Eigen::Vector3d(0.22, 0.15, 0.03)));
    book.yaw = M_PI / 2;
    QVERIFY(book.extents().isApprox(Eigen::Vector3d(0.15, 0.22, 0.03)));
}

void TestScenes::badScenes_data() {
    QTest::addColumn<QString>("edit");
    QTest::addColumn<QString>("path");
    QTest::addColumn<QString>("problem");
    QTest::newRow("unknown category") << "category"
                                      << "objects[9].category"
                                      << "unknown category \"bananna\"";
    QTest::newRow("does not fit") << "fit"
                                  << "objects[4]"
                                  << "apple does not fit in drawer_blue";
    QTest::newRow("same place") << "overlap"
                                << "objects[8]"
                                << "are in the same place";
    QTest::newRow("unknown parent") << "parent"
                                    << "objects[4].in"
                                    << "\"drawer_green\" is not an object of this scene";
    QTest::newRow("not a container") << "container"
                                     << "objects[4].in"
                                     << "a banana is not a container";
    QTest::newRow("no surface") << "surface"
                                << "objects[8].on"
                                << "has no surface";
    QTest::newRow("two placements") << "placements"
                                    << "objects[8]"
                                    << "exactly one of";
    QTest::newRow("no mechanism") << "mechanism"
                                  << "objects[2].mechanism"
                                  << "say how";
    QTest::newRow("state on a cup") << "state"
                                    << "objects[8].state"
                                    << "does not open";
    QTest::newRow("goal object") << "goal object"
                                 << "formal_goal"
                                 << "names \"drawer_green\", which is not an object";
    QTest::newRow("goal ambiguous") << "goal ambiguous"
                                    << "formal_goal"
                                    << "\"the drawer\" could be drawer_blue or drawer_red";
    QTest::newRow("goal matches nothing") << "goal nothing"
                                          << "formal_goal"
                                          << "no object matches \"the green drawer\"";
    QTest::newRow("goal syntax") << "goal syntax"
                                 << "formal_goal"
                                 << "at character";
    QTest::newRow("duplicate id") << "duplicate"
                                  << "objects[9].id"
                                  << "already used";
    QTest::newRow("bad colour") << "colour"
                                << "objects[9].color"
                                << "unknown colour \"blu\"";
    QTest::newRow("negative size") << "size"
                                   << "objects[9].size"
                                   << "must be positive";
    QTest::newRow("typo") << "typo"
                          << "objects[9].colour"
                          << "unknown field";
    QTest::newRow("loop") << "loop"
                          << "objects[8].on"
                          << "loops back on itself";
    // What no tabletop can be (issue 11).
    QTest::newRow("held table") << "held table"
                                << "objects[0].held"
                                << "a table cannot be in the gripper";
    QTest::newRow("part of itself") << "part of itself"
                                    << "objects[2].part_of"
                                    << "cannot be part of itself";
    QTest::newRow("kilometre") << "kilometre"
                               << "objects[9].size"
                               << "an extent of 1000 m; nothing on a tabletop is larger than 5 m";
    QTest::newRow("huge size") << "huge size"
                               << "objects[9].size"
                               << "nothing on a tabletop is larger";
    QTest::newRow("far table") << "far table"
                               << "objects[0].position"
                               << "within 10 m of the robot's base";
    QTest::newRow("far offset") << "far offset"
                                << "objects[9].at"
                                << "an offset within 5";
    QTest::newRow("long id") << "long id"
                             << "objects[9].id"
                             << "ids are at most 64";
    QTest::newRow("too many objects") << "too many"
                                      << "objects"
                                      << "a scene has at most 500";
    QTest::newRow("tall stack") << "tall stack"
                                << "objects[42].on"
                                << "more than 32 objects deep";
    // Orientations (issue 27): a pose is upright or lying, a yaw a turn in degrees, and
    // furniture stands as placed.
    QTest::newRow("unknown pose") << "pose"
                                  << "objects[9].pose"
                                  << "unknown pose \"sideways\"; use upright or lying";
    QTest::newRow("wild yaw") << "yaw"
                              << "objects[9].yaw"
                              << "from -360 to 360";
    QTest::newRow("lying drawer") << "lying drawer"
                                  << "objects[2].pose"
                                  << "is furniture (fixed or opening)";
    QTest::newRow("lying bottle too tall") << "lying fit"
                                           << "objects[6]"
                                           << "tall lying and the inside is";
}

void TestScenes::descriptionsInGoalsAreJudgedAsTheyWereAtTheStart() {
    json s = sceneJson("task5_fruit_drawer");
    s["formal_goal"] = "(And (In \"the yellow banana\" \"the drawer on the right\") "
                       "(Closed \"the drawer on the right\"))";
    Scene scene = parseScene(s, "task5_described.json", KnowledgeBase::builtIn());
    QCOMPARE(scene.judgedGoal.root().children[0].args,
             (std::vector<std::string>{"banana", "drawer_blue"}));    // -y is the robot's right
    QCOMPARE(scene.formalGoal.descriptions().size(), std::size_t{2}); // the planner's, as written
    QVERIFY(!scene.goalReached());
    scene.world.setOpen("drawer_blue", true);
    move(scene.world, "banana", Placement::Kind::In, "drawer_blue");
    scene.world.setOpen("drawer_blue", false);
    QVERIFY(scene.goalReached());
    // Another goal to judge by, grounded as the world is now.
    scene.judgeBy(
        FormalGoal::parse("(In \"the red apple\" \"the blue drawer\")", &KnowledgeBase::builtIn()));
    QVERIFY(scene.goalReached());
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                             scene.judgeBy(FormalGoal::parse("(In \"the bowl\" \"the drawer\")",
                                                             &KnowledgeBase::builtIn())));
}

void TestScenes::badScenes() {
    QFETCH(QString, edit);
    QFETCH(QString, path);
    QFETCH(QString, problem);
    json s = sceneJson("task5_fruit_drawer");
    auto& objects = s["objects"];
    const std::size_t banana = indexOf(s, "banana");
    const std::size_t cup = indexOf(s, "cup");
    const std::size_t apple = indexOf(s, "apple");
    QCOMPARE(banana, std::size_t(9));
    QCOMPARE(cup, std::size_t(8));
    QCOMPARE(apple, std::size_t(4));
    const std::string e = edit.toStdString();
    if (e == "category") {
        objects[banana]["category"] = "bananna";
    } else if (e == "fit") {
        objects[apple]["size"] = {0.1, 0.1, 0.2};
    } else if (e == "overlap") {
        objects[cup]["at"] = objects[banana]["at"];
    } else if (e == "parent") {
        objects[apple]["in"] = "drawer_green";
    } else if (e == "container") {
        objects[apple]["in"] = "banana";
    } else if (e == "surface") {
        objects[cup]["on"] = "banana";
    } else if (e == "placements") {
        objects[cup]["in"] = "drawer_blue";
    } else if (e == "mechanism") {
        objects[2].erase("mechanism");
    } else if (e == "state") {
        objects[cup]["state"] = "open";
    } else if (e == "goal object") {
        s["formal_goal"] = "(In banana drawer_green)";
    } else if (e == "goal ambiguous") {
        s["formal_goal"] = "(In banana \"the drawer\")";
    } else if (e == "goal nothing") {
        s["formal_goal"] = "(In banana \"the green drawer\")";
    } else if (e == "goal syntax") {
        s["formal_goal"] = "(In banana drawer_blue";
    } else if (e == "duplicate") {
        objects[banana]["id"] = "cup";
    } else if (e == "colour") {
        objects[banana]["color"] = "blu";
    } else if (e == "size") {
        objects[banana]["size"] = {0.1, -0.1, 0.1};
    } else if (e == "typo") {
        objects[banana]["colour"] = "yellow";
    } else if (e == "loop") {
        // A tray on a plate on the tray.
        objects.push_back(
            {{"id", "tray"}, {"category", "tray"}, {"size", {0.3, 0.3, 0.02}}, {"on", "cup"}});
        objects[cup] = {
            {"id", "plate"}, {"category", "plate"}, {"size", {0.2, 0.2, 0.02}}, {"on", "tray"}};
        objects[cup + 2]["on"] = "plate";
    } else if (e == "held table") {
        objects[0].erase("position");
        objects[0]["held"] = true;
    } else if (e == "part of itself") {
        objects[2]["part_of"] = objects[2]["id"];
    } else if (e == "kilometre") {
        objects[banana]["size"] = {1000.0, 0.1, 0.1};
    } else if (e == "huge size") {
        objects[banana]["size"] = {1e308, 0.1, 0.1};
    } else if (e == "far table") {
        objects[0]["position"] = {0.5, 1e30, 0.0};
    } else if (e == "far offset") {
        objects[banana]["at"] = {1e300, 0.0};
    } else if (e == "long id") {
        objects[banana]["id"] = std::string(100000, 'b');
    } else if (e == "too many") {
        for (int i = 0; i < 600; ++i) {
            objects.push_back(objects[banana]);
        }
    } else if (e == "pose") {
        objects[banana]["pose"] = "sideways";
    } else if (e == "yaw") {
        objects[banana]["yaw"] = 400;
    } else if (e == "lying drawer") {
        objects[2]["pose"] = "lying";
    } else if (e == "lying fit") {
        // 15 cm high when it lies: more than the drawer's inside is.
        objects[6]["size"] = {0.15, 0.16, 0.03};
        objects[6]["at"] = {0.08, 0.0};
        objects[6]["pose"] = "lying";
    } else if (e == "tall stack") {
        // 3,000 plates on each other: refused at once for its height, not taken for a loop.
        std::string below = "table";
        for (int i = 0; i < 40; ++i) {
            const std::string id = "plate_" + std::to_string(i);
            objects.push_back({{"id", id},
                               {"category", "plate"},
                               {"size", {0.2, 0.2, 0.01}},
                               {"on", below},
                               {"at", {-0.4, 0.4}}});
            below = id;
        }
    }
    try {
        parseScene(s, "task5_edited.json", KnowledgeBase::builtIn());
        QFAIL("a broken scene was accepted");
    } catch (const JsonError& error) {
        QCOMPARE(QString::fromStdString(error.path()), "task5_edited.json: " + path);
        QVERIFY2(QString::fromStdString(error.problem()).contains(problem), error.what());
    }
}

void TestScenes::unreadableFiles() {
    try {
        loadScene("/nonexistent/scene.json", KnowledgeBase::builtIn());
        QFAIL("loaded a missing file");
    } catch (const JsonError& e) {
        QVERIFY(QString::fromUtf8(e.what()).startsWith("/nonexistent/scene.json: cannot open"));
    }
}

QTEST_GUILESS_MAIN(TestScenes)
#include "tst_scenes.moc"
