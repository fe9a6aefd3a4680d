// The lab's failures (robot/sim/failureprofile.h) as the simulated arm applies them: each kind
// injected at a known step, its aftermath checked in the true state, and the profiles read as
// their documentation says.

#include "engine/jsonerror.h"
#include "engine/knowledgebase.h"
#include "robot/sim/failureprofile.h"
#include "robot/sim/landing.h"
#include "robot/sim/simulatedarm.h"
#include "tests/simsupport.h"

#include <QTest>

#include <nlohmann/json.hpp>

using namespace evlm;
using namespace evlm::sim;

namespace {

PrimitiveResult run(SimulatedArm& a, const char* step) {
    return a.execute(parseAction(step));
}

/// Whether `id` rests on what its placement names: its bottom on the parent's top (or its
/// floor), its centre over the parent's footprint.
bool supported(const World& w, const std::string& id) {
    const Object& o = w.get(id);
    const Eigen::AlignedBox3d b = w.box(id);
    if (o.placement.kind == Placement::Kind::Fixed) {
        return onFloor(w, id) && std::abs(b.min().z() - kFloorZ) < 1e-6;
    }
    const bool in = o.placement.kind == Placement::Kind::In;
    const Eigen::AlignedBox3d p = in ? w.interior(o.placement.parent) : w.box(o.placement.parent);
    const double floor = in ? p.min().z() : p.max().z();
    const Eigen::Vector3d c = b.center();
    return std::abs(b.min().z() - floor) < 1e-6 && c.x() >= p.min().x() && c.x() <= p.max().x() &&
           c.y() >= p.min().y() && c.y() <= p.max().y();
}

Object lemonBeside(const World& w, const std::string& of, double dy) {
    Object lemon;
    lemon.id = "lemon";
    lemon.category = "lemon";
    lemon.color = "yellow";
    lemon.shape = Shape::Sphere;
    lemon.size = {0.05, 0.05, 0.05};
    lemon.placement.kind = Placement::Kind::On;
    lemon.placement.parent = "table";
    const Eigen::Vector3d c = w.box(of).center() - w.box("table").center();
    lemon.placement.offset = Eigen::Vector2d(c.x(), c.y() + dy);
    return lemon;
}

/// A 25 cm wine bottle standing on the table `dy` to the side of `of`.
Object bottleBeside(const World& w, const std::string& of, double dy) {
    Object bottle = lemonBeside(w, of, dy);
    bottle.id = "bottle";
    bottle.category = "wine_bottle";
    bottle.color = "green";
    bottle.shape = Shape::Cylinder;
    bottle.size = {0.07, 0.07, 0.25};
    return bottle;
}

SimulatedArmOptions only(Mishaps m) {
    SimulatedArmOptions o;
    o.mishaps = m;
    o.seed = 7;
    return o;
}

} // namespace

class TestMishaps : public QObject {
    Q_OBJECT

private slots:
    void profilesReadAsDocumented();
    void badProfilesNameTheField_data();
    void badProfilesNameTheField();
    void aFallingObjectLandsOnWhatIsBelow();
    void aDroppedObjectLiesWhereItFell();
    void aPlaceLetGoOffItsSpotFallsOffItsSupport();
    void theFingersMayTakeTheNeighbour();
    void aDoorLetGoSwingsShut();
    void thePaperProfileDrawsAsBefore();
    void theHandKnocksOverABottleBeside();
    void aDrawerSticksPartWay();
    void whatTopplesFallsOverWhenStruckOrDropped();
};

void TestMishaps::profilesReadAsDocumented() {
    QCOMPARE(failureProfiles(), (std::vector<std::string>{"paper", "lab", "harsh"}));
    const FailureProfile paper = failureProfile("paper");
    QVERIFY(!paper.mishaps.any());
    QVERIFY(!paper.graspMiss && !paper.handleSlip); // the run's --failure-rate
    const FailureProfile lab = failureProfile("lab");
    QVERIFY(lab.mishaps.any());
    QVERIFY(lab.mishaps.drop > 0 && lab.mishaps.placeOffset > 0 && lab.mishaps.wrongObject > 0 &&
            lab.mishaps.doorSwingsBack > 0);
    const FailureProfile harsh = failureProfile("harsh");
    QVERIFY(harsh.mishaps.drop > lab.mishaps.drop);

    const auto mine = readFailureProfile(nlohmann::json::parse(
        R"({"name": "sticky", "base": "lab", "drop": 0.2, "grasp_miss": 0.1,
            "offset_cm": [2, 4], "neighbour_cm": 6})"));
    QCOMPARE(mine.name, std::string("sticky"));
    QCOMPARE(mine.mishaps.drop, 0.2);
    QCOMPARE(mine.mishaps.placeOffset, lab.mishaps.placeOffset); // from the base
    QCOMPARE(*mine.graspMiss, 0.1);
    QVERIFY(!mine.handleSlip);
    QVERIFY(std::abs(mine.mishaps.offsetMin - 0.02) < 1e-12);
    QVERIFY(std::abs(mine.mishaps.offsetMax - 0.04) < 1e-12);
    QVERIFY(std::abs(mine.mishaps.neighbourReach - 0.06) < 1e-12);
    QCOMPARE(readFailureProfile(toJson(mine)), mine);
    QCOMPARE(readFailureProfile(toJson(harsh)), harsh);
    QCOMPARE(std::string(nameOf(FailureKind::WrongObject)), std::string("wrong_object"));
    QCOMPARE(std::string(nameOf(FailureKind::KnockedOver)), std::string("knocked_over"));
    QVERIFY(lab.mishaps.knockOver > 0 && harsh.mishaps.knockOver > lab.mishaps.knockOver);
    QCOMPARE(readFailureProfile(nlohmann::json::parse(R"({"knock_over": 0.3})")).mishaps.knockOver,
             0.3);
}

void TestMishaps::badProfilesNameTheField_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("path");
    QTest::addColumn<QString>("says");
    QTest::newRow("rate above 1") << R"({"drop": 2})"
                                  << "drop"
                                  << "from 0 to 1";
    QTest::newRow("rate not a number") << R"({"wrong_object": "often"})"
                                       << "wrong_object"
                                       << "number";
    QTest::newRow("unknown key") << R"({"drops": 0.1})"
                                 << "drops"
                                 << "drop";
    QTest::newRow("unknown base") << R"({"base": "kind"})"
                                  << "base"
                                  << "paper, lab or harsh";
    QTest::newRow("range reversed") << R"({"offset_cm": [5, 2]})"
                                    << "offset_cm"
                                    << "least";
    QTest::newRow("range of one") << R"({"drop_cm": [5]})"
                                  << "drop_cm"
                                  << "two numbers";
    QTest::newRow("stuck past its travel") << R"({"stuck_travel": [0.5, 1.5]})"
                                           << "stuck_travel"
                                           << "fractions of a drawer's travel";
    QTest::newRow("not an object") << R"([1, 2])"
                                   << ""
                                   << "object";
}

void TestMishaps::badProfilesNameTheField() {
    QFETCH(QString, text);
    QFETCH(QString, path);
    QFETCH(QString, says);
    try {
        (void)readFailureProfile(nlohmann::json::parse(text.toStdString()));
        QFAIL("accepted");
    } catch (const JsonError& e) {
        QCOMPARE(QString::fromStdString(e.path()), path);
        QVERIFY2(QString::fromStdString(e.what()).contains(says), e.what());
    }
    try {
        (void)loadFailureProfile("no_such_profile");
        QFAIL("accepted");
    } catch (const JsonError& e) {
        QVERIFY2(QString(e.what()).contains("paper, lab, harsh"), e.what());
    }
}

void TestMishaps::aFallingObjectLandsOnWhatIsBelow() {
    Scene s = test::shippedScene("task5_fruit_drawer");
    World& w = s.world;
    // Onto the cup, whose top is too small for a banana: beside it, on the table.
    const Eigen::Vector3d cup = w.box("cup").center();
    const Landing beside = landingOf(w, "banana", cup.head<2>(), 0.3);
    QCOMPARE(beside.placement.kind, Placement::Kind::On);
    QCOMPARE(beside.placement.parent, std::string("table"));
    QVERIFY2(beside.where.find("on table at") == 0, beside.where.c_str());
    // Over the open drawer (the cup that blocks it taken away): into it.
    w.pickUp("cup");
    w.putDown("cup", Placement::Kind::On, "table", Eigen::Vector2d(-0.3, 0.3));
    w.setOpen("drawer_blue", true);
    const Eigen::Vector3d inside = w.interior("drawer_blue").center();
    const Landing into = landingOf(w, "banana", inside.head<2>() + Eigen::Vector2d(-0.05, 0), 0.3);
    QCOMPARE(into.placement.kind, Placement::Kind::In);
    QCOMPARE(into.placement.parent, std::string("drawer_blue"));
    // Past the table's edge: the floor, out of reach.
    const Landing off = drop(w, "banana", Eigen::Vector2d(0.55, 0.9), 0.3);
    QVERIFY(off.onFloor);
    QVERIFY(onFloor(w, "banana"));
    QVERIFY(supported(w, "banana"));
    QVERIFY(!w.isOn("banana", "table"));
    SimulatedArm a(w, test::armModel());
    const PrimitiveResult r = run(a, "GRASP banana");
    QCOMPARE(r.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(r.message.find("floor") != std::string::npos, r.message.c_str());
}

void TestMishaps::aDroppedObjectLiesWhereItFell() {
    Mishaps m;
    m.drop = 1.0;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        Scene s = test::shippedScene("task5_fruit_drawer");
        World& w = s.world;
        w.setOpen("drawer_red", true);
        SimulatedArmOptions o = only(m);
        o.seed = seed;
        SimulatedArm a(w, test::armModel(), o);
        QCOMPARE(run(a, "GRASP banana").outcome, PrimitiveOutcome::Succeeded);
        const PrimitiveResult r = run(a, "PLACE banana in drawer_red");
        // The gripper feels the loss: the step failed, nothing is held, the object rests on
        // what was under it when it slipped.
        QCOMPARE(r.outcome, PrimitiveOutcome::Failed);
        QVERIFY2(r.message.find("lost banana") != std::string::npos, r.message.c_str());
        QVERIFY(r.injectedFailure);
        QCOMPARE(r.injectedKind, std::string("drop"));
        QVERIFY(w.held().empty());
        QVERIFY(!a.state().holding);
        QVERIFY2(supported(w, "banana"), r.injectedDetail.c_str());
        const Object& b = w.get("banana");
        QVERIFY2(r.injectedDetail.find(b.placement.parent.empty() ? "floor" : b.placement.parent) !=
                     std::string::npos,
                 r.injectedDetail.c_str());
        // Short of its target, by the profile's 5 to 25 cm.
        const double d =
            (w.box("banana").center().head<2>() - w.interior("drawer_red").center().head<2>())
                .norm();
        QVERIFY2(d > 0.02 && d < 0.45, r.injectedDetail.c_str());
    }
}

void TestMishaps::aPlaceLetGoOffItsSpotFallsOffItsSupport() {
    // Task 2's plate: the bread let go 20 cm off the plate's middle is past its rim.
    Mishaps m;
    m.placeOffset = 1.0;
    m.offsetMin = m.offsetMax = 0.20;
    Scene s = test::shippedScene("task2_bread_plate");
    World& w = s.world;
    SimulatedArm a(w, test::armModel(), only(m));
    QCOMPARE(run(a, "GRASP eggplant").outcome, PrimitiveOutcome::Succeeded);
    QCOMPARE(run(a, "PLACE eggplant on table").outcome, PrimitiveOutcome::Succeeded);
    QVERIFY(supported(w, "eggplant"));
    QCOMPARE(run(a, "GRASP bread").outcome, PrimitiveOutcome::Succeeded);
    const PrimitiveResult r = run(a, "PLACE bread on plate");
    // The arm let go where it meant to: it reports success; the true state says otherwise.
    QCOMPARE(r.outcome, PrimitiveOutcome::Succeeded);
    QCOMPARE(r.injectedKind, std::string("place_offset"));
    QVERIFY(!w.isOn("bread", "plate"));
    QVERIFY(!r.injectedHarmless);
    QVERIFY2(supported(w, "bread"), r.injectedDetail.c_str());
    QVERIFY2(r.injectedDetail.find("20 cm") != std::string::npos, r.injectedDetail.c_str());

    // A few centimetres off, into a drawer: the walls keep it inside.
    Mishaps small;
    small.placeOffset = 1.0;
    Scene t = test::shippedScene("task5_fruit_drawer");
    t.world.setOpen("drawer_red", true);
    SimulatedArm b(t.world, test::armModel(), only(small));
    QCOMPARE(run(b, "GRASP banana").outcome, PrimitiveOutcome::Succeeded);
    const PrimitiveResult in = run(b, "PLACE banana in drawer_red");
    QCOMPARE(in.outcome, PrimitiveOutcome::Succeeded);
    QCOMPARE(in.injectedKind, std::string("place_offset"));
    QVERIFY(t.world.isIn("banana", "drawer_red"));
    QVERIFY(in.injectedHarmless); // in the drawer all the same: no validator should say no
    QVERIFY(supported(t.world, "banana"));
}

void TestMishaps::theFingersMayTakeTheNeighbour() {
    Mishaps m;
    m.wrongObject = 1.0;
    Scene s = test::shippedScene("task5_fruit_drawer");
    World& w = s.world;
    w.add(lemonBeside(w, "banana", 0.07));
    const Eigen::Vector2d lemonWas = w.box("lemon").center().head<2>();
    SimulatedArm a(w, test::armModel(), only(m));
    const PrimitiveResult r = run(a, "GRASP banana");
    // The gripper feels an object and reports the step done; it holds the lemon.
    QCOMPARE(r.outcome, PrimitiveOutcome::Succeeded);
    QCOMPARE(r.injectedKind, std::string("wrong_object"));
    QVERIFY(!r.injectedHarmless);
    QCOMPARE(w.held(), std::string("lemon"));
    QVERIFY(w.isOn("banana", "table"));
    QVERIFY(a.state().holding);
    // Caught by its edge nearest the fingers and held by it, not by its middle (a tray taken
    // so swept the drawer beside it).
    const Eigen::Vector2d banana = w.box("banana").center().head<2>();
    const Eigen::Vector2d offset = w.get("lemon").placement.offset;
    QVERIFY2(offset.norm() > 0.02 && offset.dot(lemonWas - banana) > 0,
             QByteArray::number(offset.norm()).constData());
    // What it places is what it holds.
    QCOMPARE(run(a, "PLACE banana on table").outcome, PrimitiveOutcome::Succeeded);
    QVERIFY(w.isOn("lemon", "table") && w.held().empty());
    // A neighbour that carries something (the cardboard box under the shoe box) has that
    // between the fingers, not itself: it is never the one taken.
    Scene stack = test::shippedScene("s14_box_stack");
    SimulatedArm c(stack.world, test::armModel(), only(Mishaps{}));
    QCOMPARE(run(c, "GRASP shoe_box").outcome, PrimitiveOutcome::Succeeded);
    run(c, "PLACE shoe_box on cardboard_box");
    QVERIFY(stack.world.isOn("shoe_box", "cardboard_box"));
    QVERIFY(neighbourOf(stack.world, "tissue_box", 0.3) !=
            std::optional<std::string>("cardboard_box"));
    c.setOptions(only(m));
    run(c, "GRASP tissue_box");
    QVERIFY2(stack.world.held() != "cardboard_box", stack.world.held().c_str());
    // With no neighbour near, nothing is drawn and the object asked for is taken.
    Scene lone = test::shippedScene("task5_fruit_drawer");
    SimulatedArm b(lone.world, test::armModel(), only(m));
    const PrimitiveResult alone = run(b, "GRASP banana");
    QCOMPARE(alone.outcome, PrimitiveOutcome::Succeeded);
    QVERIFY(!alone.injectedFailure);
    QCOMPARE(lone.world.held(), std::string("banana"));
}

void TestMishaps::aDoorLetGoSwingsShut() {
    Mishaps m;
    m.doorSwingsBack = 1.0;
    Scene s = test::shippedScene("task3_pepsi_fridge");
    World& w = s.world;
    std::string door;
    std::string drawer;
    for (const Object& o : w.objects()) {
        if (o.mechanism == Mechanism::DoorHingeLeft || o.mechanism == Mechanism::DoorHingeRight) {
            door = o.id;
        }
    }
    QVERIFY(!door.empty());
    SimulatedArm a(w, test::armModel(), only(m));
    const PrimitiveResult r = a.execute(parseAction("OPEN " + door));
    QCOMPARE(r.outcome, PrimitiveOutcome::Succeeded);
    QCOMPARE(r.injectedKind, std::string("door_swings_back"));
    QVERIFY(w.isClosed(door));
    // A drawer has no swing: it stays where it was pulled.
    Scene t = test::shippedScene("task5_fruit_drawer");
    SimulatedArm b(t.world, test::armModel(), only(m));
    const PrimitiveResult d = run(b, "OPEN drawer_red");
    QCOMPARE(d.outcome, PrimitiveOutcome::Succeeded);
    QVERIFY(!d.injectedFailure);
    QVERIFY(t.world.isOpen("drawer_red"));
}

void TestMishaps::thePaperProfileDrawsAsBefore() {
    // The lab's mishaps draw from their own stream: adding them leaves every paper draw as it
    // was, so a seed's GRASP and OPEN failures are the same under either profile.
    auto outcomes = [](const Mishaps& m) {
        Scene s = test::shippedScene("task5_fruit_drawer");
        s.world.add(lemonBeside(s.world, "cup", 0.075));
        SimulatedArmOptions o = only(m);
        o.graspFailureRate = o.openFailureRate = 0.5;
        SimulatedArm a(s.world, test::armModel(), o);
        std::string out;
        for (int i = 0; i < 12; ++i) {
            const PrimitiveResult g = run(a, "GRASP cup");
            out += g.injectedKind == "grasp_miss" ? 'g' : '.';
            if (!s.world.held().empty()) {
                a.execute(parseAction("PLACE " + s.world.held() + " on table"));
                if (!s.world.held().empty()) {
                    return std::string("stuck");
                }
            }
            const PrimitiveResult o2 = run(a, "OPEN drawer_red");
            out += o2.injectedKind == "handle_slip" ? 'o' : '.';
            if (s.world.isOpen("drawer_red")) {
                run(a, "CLOSE drawer_red");
            }
        }
        return out;
    };
    Mishaps lab = failureProfile("lab").mishaps;
    // A drop or an offset would leave the cup elsewhere, where an OPEN may then be blocked; the
    // fingers taking the lemon instead leave the paper's draws as they were.
    lab.drop = lab.placeOffset = 0;
    lab.wrongObject = 0.5;
    QCOMPARE(outcomes(lab), outcomes(Mishaps{}));
    QVERIFY(outcomes(Mishaps{}).find('g') != std::string::npos);
}

void TestMishaps::theHandKnocksOverABottleBeside() {
    // The hand coming down on the banana brushes the bottle 12 cm beside it: the GRASP goes on
    // and succeeds (the arm feels nothing), the bottle lies on the table, its length away from
    // the hand, where it fell; the step records the mishap.
    Mishaps m;
    m.knockOver = 1.0;
    Scene s = test::shippedScene("task5_fruit_drawer");
    World& w = s.world;
    w.add(bottleBeside(w, "banana", 0.12));
    QVERIFY(w.problems().empty());
    const Eigen::Vector3d stood = w.box("bottle").center();
    SimulatedArm a(w, test::armModel(), only(m));
    const PrimitiveResult r = run(a, "GRASP banana");
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    QCOMPARE(w.held(), std::string("banana"));
    QCOMPARE(r.injectedKind, std::string("knocked_over"));
    QVERIFY2(r.injectedDetail.find("bottle") != std::string::npos &&
                 r.injectedDetail.find("knocked it over") != std::string::npos,
             r.injectedDetail.c_str());
    const Object& b = w.get("bottle");
    QVERIFY(b.lying());
    QVERIFY(w.isOn("bottle", "table"));
    QVERIFY2(supported(w, "bottle"), r.injectedDetail.c_str());
    QVERIFY(w.box("bottle").sizes().z() < 0.08);
    // Away from the hand: it fell toward +y, its middle farther out than where it stood.
    QVERIFY2(w.box("bottle").center().y() > stood.y() + 0.03, r.injectedDetail.c_str());
    QVERIFY(std::abs(std::cos(b.yaw)) < 0.3);
    QVERIFY(w.problems().empty());
    // What does not topple (the squat cup) is not knocked over; nothing is drawn.
    Scene t = test::shippedScene("task5_fruit_drawer");
    Object cup = t.world.get("cup");
    t.world.find("cup")->placement.offset = lemonBeside(t.world, "banana", 0.12).placement.offset;
    SimulatedArm c(t.world, test::armModel(), only(m));
    const PrimitiveResult q = run(c, "GRASP banana");
    QCOMPARE(q.outcome, PrimitiveOutcome::Succeeded);
    QVERIFY2(!q.injectedFailure, q.injectedDetail.c_str());
    QVERIFY(!t.world.get("cup").lying());
}

void TestMishaps::aDrawerSticksPartWay() {
    // Pulled, the red drawer catches 30-35 % of its travel out: the arm felt it come as far as
    // it would (the OPEN succeeded), it is neither open nor closed, and a banana does not go
    // through the gap. Pulled again, it comes the rest of the way; a stuck drawer also closes.
    Mishaps m;
    m.drawerSticks = 1.0;
    m.stuckMin = 0.30;
    m.stuckMax = 0.35;
    Scene s = test::shippedScene("task5_fruit_drawer");
    World& w = s.world;
    SimulatedArm a(w, test::armModel(), only(m));
    const PrimitiveResult r = run(a, "OPEN drawer_red");
    QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    QCOMPARE(r.injectedKind, std::string("drawer_stuck"));
    QVERIFY2(r.injectedDetail.find("drawer_red stuck") != std::string::npos,
             r.injectedDetail.c_str());
    const double stuck = w.get("drawer_red").openFraction;
    QVERIFY(stuck >= 0.30 && stuck <= 0.35);
    QVERIFY(!w.isOpen("drawer_red") && !w.isClosed("drawer_red"));
    QVERIFY(run(a, "GRASP banana").outcome == PrimitiveOutcome::Succeeded);
    const PrimitiveResult no = run(a, "PLACE banana in drawer_red");
    QCOMPARE(no.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(no.message.find("open only 6 cm") != std::string::npos ||
                 no.message.find("open only 5 cm") != std::string::npos,
             no.message.c_str());
    QVERIFY(w.isHeld("banana"));
    QVERIFY(run(a, "PLACE banana on table").outcome == PrimitiveOutcome::Succeeded);
    a.setOptions(only(Mishaps{}));
    const PrimitiveResult again = run(a, "OPEN drawer_red");
    QVERIFY2(again.outcome == PrimitiveOutcome::Succeeded, again.message.c_str());
    QVERIFY(!again.injectedFailure);
    QVERIFY(w.isOpen("drawer_red"));
    QVERIFY(run(a, "GRASP banana").outcome == PrimitiveOutcome::Succeeded);
    QVERIFY(run(a, "PLACE banana in drawer_red").outcome == PrimitiveOutcome::Succeeded);
    // Stuck part way, a drawer still closes.
    Scene t = test::shippedScene("task5_fruit_drawer");
    SimulatedArm b(t.world, test::armModel(), only(m));
    QVERIFY(run(b, "OPEN drawer_red").outcome == PrimitiveOutcome::Succeeded);
    const PrimitiveResult shut = run(b, "CLOSE drawer_red");
    QVERIFY2(shut.outcome == PrimitiveOutcome::Succeeded, shut.message.c_str());
    QVERIFY(t.world.isClosed("drawer_red"));
    // The profile's figures read and write.
    const auto read = readFailureProfile(
        nlohmann::json::parse(R"({"drawer_sticks": 0.2, "stuck_travel": [0.2, 0.5]})"));
    QCOMPARE(read.mishaps.drawerSticks, 0.2);
    QCOMPARE(read.mishaps.stuckMax, 0.5);
    QCOMPARE(readFailureProfile(toJson(read)), read);
}

void TestMishaps::whatTopplesFallsOverWhenStruckOrDropped() {
    Scene s = test::shippedScene("task5_fruit_drawer");
    World& w = s.world;
    w.add(bottleBeside(w, "banana", 0.12));
    QVERIFY(topples(w, w.get("bottle")));
    QVERIFY(!topples(w, w.get("cup")));    // 10 cm on 8: squat
    QVERIFY(!topples(w, w.get("banana"))); // has no base to stand on
    // Struck by the arm going -x, it falls that way and lies along x.
    const std::string struck = pushedBy(w, "bottle", {-1, 0});
    QVERIFY2(struck.find("knocked it over") != std::string::npos, struck.c_str());
    QVERIFY(w.get("bottle").lying());
    QVERIFY(std::abs(std::abs(std::cos(w.get("bottle").yaw)) - 1) < 1e-9);
    QVERIFY(w.box("bottle").sizes().x() > 0.24);
    QVERIFY(supported(w, "bottle"));
    // Lying, it does not topple again: a second blow slides it.
    QVERIFY(pushedBy(w, "bottle", {-1, 0}).find("knocked") == std::string::npos);
    // Dropped from the carrying height, a bottle lands on its side; a cup lands standing.
    Scene t = test::shippedScene("task5_fruit_drawer");
    t.world.add(bottleBeside(t.world, "banana", 0.12));
    t.world.pickUp("bottle");
    const Landing l = drop(t.world, "bottle", {0.35, 0.2}, 0.25, {0, 1});
    QVERIFY2(t.world.get("bottle").lying() && l.where.find("fallen over") != std::string::npos,
             l.where.c_str());
    QVERIFY(supported(t.world, "bottle"));
    t.world.pickUp("cup");
    drop(t.world, "cup", {0.35, -0.15}, 0.25);
    QVERIFY(!t.world.get("cup").lying());
}

QTEST_GUILESS_MAIN(TestMishaps)
#include "tst_mishaps.moc"
