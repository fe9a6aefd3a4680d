// The loop gets back on track from each of the lab's failures (robot/sim/failureprofile.h): a
// mishap injected at a known step, its aftermath in the true state, and the run's recovery to
// the goal through the validator's feedback alone.

#include "engine/knowledgebase.h"
#include "robot/sim/digitaltwin.h"
#include "robot/sim/landing.h"
#include "tests/robot/looprig.h"
#include "tests/simsupport.h"

#include <QTest>

using namespace evlm;
using namespace evlm::sim;

namespace {

/// The simulated arm with one mishap certain on the first step whose text begins with `at`,
/// and none on any other: the lab's failure at a known step.
class MishapAt : public test::ForwardingRobot {
public:
    MishapAt(SimulatedArm& arm, std::string at, Mishaps mishap)
        : ForwardingRobot(arm)
        , m_arm(arm)
        , m_at(std::move(at))
        , m_mishap(mishap) {}
    PrimitiveResult execute(const PrimitiveRequest& r) override {
        const bool now = !m_done && toText(r.action).rfind(m_at, 0) == 0;
        SimulatedArmOptions o = m_arm.options();
        o.mishaps = now ? m_mishap : Mishaps{};
        m_arm.setOptions(o);
        PrimitiveResult result = m_inner.execute(r);
        if (now) {
            m_done = true;
            injected = result;
        }
        return result;
    }
    PrimitiveResult injected; ///< what the arm reported at the mishap

private:
    SimulatedArm& m_arm;
    std::string m_at;
    Mishaps m_mishap;
    bool m_done = false;
};

SimulatedArmOptions noPaperFailures() {
    SimulatedArmOptions o;
    o.graspFailureRate = o.openFailureRate = 0.0;
    o.seed = 3;
    return o;
}

/// The index in the run's history of the step the mishap was injected at (-1: none).
int injectedAt(const RunResult& r, const std::string& kind) {
    for (std::size_t i = 0; i < r.history.size(); ++i) {
        if (r.history[i].result.injectedKind == kind) {
            return static_cast<int>(i);
        }
    }
    return -1;
}

std::string steps(const RunResult& r) {
    std::string out;
    for (const auto& h : r.history) {
        out += toText(h.step) + (h.feedback ? " (" + h.feedback->text + ")" : std::string()) +
               (h.result.injectedDetail.empty() ? "" : " [" + h.result.injectedDetail + "]") +
               (h.result.contactDetail.empty() ? "" : " {" + h.result.contactDetail + "}") + "; ";
    }
    return out + r.message;
}

} // namespace

class TestRecovery : public QObject {
    Q_OBJECT

private slots:
    void aDroppedObjectIsPickedUpWhereItFell();
    void aPlaceThatFellOffItsSupportIsMadeAgain();
    void theNeighbourTakenIsPutDownFirst();
    void aDoorThatSwungShutIsOpenedAgain();
    void aBottleKnockedOverIsTakenLying();
    void aDrawerStuckPartWayIsOpenedTheRestOfTheWay();
    void whatFellToTheFloorIsNotClaimed();
    void anObjectTheCameraCannotSeeOutlastsTwoMissedGrasps();
    void aProtectiveStopIsPlannedAround();
    void aStepTriedAgainGoesWiderOfTheDoorItMet();
    void aProtectiveStopTheGraphCannotExplainEndsTheRun();
    void aWayMetTwiceIsGivenUp();
    void oneStopTheGraphCannotExplainIsLookedAtAgain();
};

void TestRecovery::aDroppedObjectIsPickedUpWhereItFell() {
    test::Rig rig("task5_fruit_drawer", noPaperFailures());
    Mishaps drop;
    drop.drop = 1.0;
    MishapAt arm(rig.robot, "PLACE banana", drop);
    TaskLoop loop = rig.loop(&arm);
    const RunResult r = loop.run(rig.scene.goal);
    const int at = injectedAt(r, "drop");
    QVERIFY2(at >= 0, steps(r).c_str());
    // The gripper felt it go: the step failed, and the validator said no on it.
    QCOMPARE(r.history[at].result.outcome, PrimitiveOutcome::Failed);
    QVERIFY(r.history[at].feedback && r.history[at].feedback->verdict == Verdict::No);
    // Then the banana was taken again from where it lay, and put where the goal wants it.
    bool again = false;
    for (std::size_t i = at + 1; i < r.history.size(); ++i) {
        again = again || toText(r.history[i].step) == "GRASP banana";
    }
    QVERIFY2(again, steps(r).c_str());
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(rig.scene.goalReached());
}

void TestRecovery::aPlaceThatFellOffItsSupportIsMadeAgain() {
    test::Rig rig("task2_bread_plate", noPaperFailures());
    Mishaps off;
    off.placeOffset = 1.0;
    off.offsetMin = off.offsetMax = 0.20;
    MishapAt arm(rig.robot, "PLACE bread", off);
    TaskLoop loop = rig.loop(&arm);
    const RunResult r = loop.run(rig.scene.goal);
    const int at = injectedAt(r, "place_offset");
    QVERIFY2(at >= 0, steps(r).c_str());
    // The arm reported it done; the camera showed the bread beside the plate.
    QCOMPARE(r.history[at].result.outcome, PrimitiveOutcome::Succeeded);
    QVERIFY2(r.history[at].feedback && r.history[at].feedback->verdict == Verdict::No,
             steps(r).c_str());
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(rig.scene.goalReached());
    QVERIFY(rig.scene.world.isOn("bread", "plate"));
}

void TestRecovery::theNeighbourTakenIsPutDownFirst() {
    // Task 4: the milk stands in the cabinet beside the cookies.
    test::Rig rig("task4_refrigerate", noPaperFailures());
    Mishaps wrong;
    wrong.wrongObject = 1.0;
    wrong.neighbourReach = 0.2;
    MishapAt arm(rig.robot, "GRASP milk", wrong);
    TaskLoop loop = rig.loop(&arm);
    const RunResult r = loop.run(rig.scene.goal);
    const int at = injectedAt(r, "wrong_object");
    QVERIFY2(at >= 0, steps(r).c_str());
    QCOMPARE(r.history[at].result.outcome, PrimitiveOutcome::Succeeded);
    const std::string took = r.history[at].result.injectedDetail;
    const std::string neighbour =
        took.substr(took.find("took ") + 5, took.find(" instead") - 5 - took.find("took "));
    // The validator says what the gripper holds; the next step puts that down, then the milk
    // is taken.
    const auto& f = r.history[at].feedback;
    QVERIFY(f && f->verdict == Verdict::No);
    QVERIFY2(f->text.find("the gripper holds " + neighbour + " instead") != std::string::npos,
             f->text.c_str());
    QVERIFY2(r.history.size() > std::size_t(at + 2), steps(r).c_str());
    // Put back where it was taken from: in the cabinet.
    QCOMPARE(toText(r.history[at + 1].step), "PLACE " + neighbour + " in cabinet");
    QCOMPARE(toText(r.history[at + 2].step), std::string("GRASP milk"));
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(rig.scene.goalReached());
    QVERIFY(rig.scene.world.held().empty());
    QVERIFY(rig.scene.world.isIn(neighbour, "cabinet"));
}

void TestRecovery::aDoorThatSwungShutIsOpenedAgain() {
    test::Rig rig("task3_pepsi_fridge", noPaperFailures());
    Mishaps swing;
    swing.doorSwingsBack = 1.0;
    MishapAt arm(rig.robot, "OPEN", swing);
    TaskLoop loop = rig.loop(&arm);
    const RunResult r = loop.run(rig.scene.goal);
    const int at = injectedAt(r, "door_swings_back");
    QVERIFY2(at >= 0, steps(r).c_str());
    QCOMPARE(r.history[at].result.outcome, PrimitiveOutcome::Succeeded);
    QVERIFY(r.history[at].feedback && r.history[at].feedback->verdict == Verdict::No);
    QVERIFY2(r.history.size() > std::size_t(at + 1), steps(r).c_str());
    QCOMPARE(r.history[at + 1].step, r.history[at].step); // opened again
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(rig.scene.goalReached());
}

void TestRecovery::aBottleKnockedOverIsTakenLying() {
    // Taking the ketchup, the hand brushes the salad dressing over: the GRASP succeeds, the
    // camera shows the dressing lying, the belief keeps it where it now lies, and it is taken
    // lying (across its length) and put on the board standing no longer.
    test::Rig rig("s14_condiments_cutting_board", noPaperFailures());
    Mishaps knock;
    knock.knockOver = 1.0;
    knock.neighbourReach = 0.2;
    MishapAt arm(rig.robot, "GRASP ketchup", knock);
    TaskLoop loop = rig.loop(&arm);
    struct SeenLying : LoopObserver {
        void onGraph(const SceneGraph& g) override {
            for (const SceneNode& n : g.nodes) {
                lying = lying || (n.category == "salad_dressing" && n.lyingAxis);
            }
        }
        bool lying = false;
    } seen;
    loop.addObserver(&seen);
    const RunResult r = loop.run(rig.scene.goal);
    const int at = injectedAt(r, "knocked_over");
    QVERIFY2(at >= 0, steps(r).c_str());
    QCOMPARE(r.history[at].result.outcome, PrimitiveOutcome::Succeeded);
    QVERIFY2(r.history[at].result.injectedDetail.find("salad_dressing") != std::string::npos,
             steps(r).c_str());
    // A graph saw it lying.
    QVERIFY2(seen.lying, steps(r).c_str());
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(rig.scene.goalReached());
    QVERIFY(rig.scene.world.get("salad_dressing").lying());
}

void TestRecovery::aDrawerStuckPartWayIsOpenedTheRestOfTheWay() {
    // The blue drawer catches a third of the way out. The camera sees it hardly open (closed,
    // or open too little for the banana: perception's "opening"); the planner pulls it again.
    test::Rig rig("task5_fruit_drawer", noPaperFailures());
    Mishaps stuck;
    stuck.drawerSticks = 1.0;
    stuck.stuckMin = 0.30;
    stuck.stuckMax = 0.35;
    MishapAt arm(rig.robot, "OPEN drawer_blue", stuck);
    TaskLoop loop = rig.loop(&arm);
    const RunResult r = loop.run(rig.scene.goal);
    const int at = injectedAt(r, "drawer_stuck");
    QVERIFY2(at >= 0, steps(r).c_str());
    QCOMPARE(r.history[at].result.outcome, PrimitiveOutcome::Succeeded);
    int opens = 0;
    for (const auto& h : r.history) {
        opens += toText(h.step) == "OPEN drawer_blue" ? 1 : 0;
    }
    QVERIFY2(opens >= 2, steps(r).c_str());
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(rig.scene.goalReached());
}

void TestRecovery::whatFellToTheFloorIsNotClaimed() {
    // The banana slips out on its way to the drawer and rolls off the table's edge: it lies on
    // the floor, out of reach and out of view. The run must not end claiming the goal.
    test::Rig rig("task5_fruit_drawer", noPaperFailures());
    class OffTheEdge : public test::ForwardingRobot {
    public:
        OffTheEdge(Robot& inner, World& world)
            : ForwardingRobot(inner)
            , m_world(world) {}
        PrimitiveResult execute(const PrimitiveRequest& r) override {
            if (toText(r.action).rfind("PLACE banana", 0) != 0 || m_world.held() != "banana") {
                return m_inner.execute(r);
            }
            drop(m_world, "banana", Eigen::Vector2d(0.55, -0.9), 0.3);
            PrimitiveResult lost(PrimitiveOutcome::Failed,
                                 "the gripper lost banana on the way (the fingers closed on "
                                 "nothing)");
            lost.injectedFailure = true;
            lost.injectedKind = "drop";
            return lost;
        }
        ArmState state() const override {
            ArmState a = m_inner.state();
            a.holding = !m_world.held().empty(); // the fingers closed on nothing
            return a;
        }

    private:
        World& m_world;
    };
    OffTheEdge arm(rig.robot, rig.scene.world);
    TaskLoop loop = rig.loop(&arm);
    const RunResult r = loop.run(rig.scene.goal);
    QVERIFY2(injectedAt(r, "drop") >= 0, steps(r).c_str());
    QVERIFY(onFloor(rig.scene.world, "banana"));
    QVERIFY2(r.outcome == RunOutcome::Impossible || r.outcome == RunOutcome::GaveUp,
             steps(r).c_str());
    QVERIFY(!rig.scene.goalReached());
}

void TestRecovery::anObjectTheCameraCannotSeeOutlastsTwoMissedGrasps() {
    // The marker in the lower drawer, under the open upper one: the camera cannot see it, and
    // the paper's injection makes the fingers close on nothing there three times (seed 5). That
    // is no evidence it is a detector's phantom: it stays believed and is taken on the fourth.
    SimulatedArmOptions o;
    o.graspFailureRate = o.openFailureRate = 0.5;
    o.seed = 5;
    test::Rig rig("s14_described_drawers", o);
    TaskLoop loop = rig.loop();
    const RunResult r = loop.run(rig.scene.goal);
    int misses = 0;
    for (const auto& h : r.history) {
        misses += h.result.injectedKind == "grasp_miss" && h.step.object.id == "marker";
    }
    QVERIFY2(misses >= 2, steps(r).c_str());
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(rig.scene.goalReached());
}

void TestRecovery::aProtectiveStopIsPlannedAround() {
    // The upper drawer pulled out: reaching down to the lower one's handle, the arm meets it.
    test::Rig rig("s14_spoon_lower_drawer_upper_open", noPaperFailures());
    rig.scene.world.setOpen("drawer_blue", true);
    TaskLoop loop = rig.loop();
    const RunResult r = loop.run(rig.scene.goal);
    int stops = 0;
    int at = -1;
    for (std::size_t i = 0; i < r.history.size(); ++i) {
        if (r.history[i].result.stoppedAt) {
            ++stops;
            at = at < 0 ? static_cast<int>(i) : at;
        }
    }
    QVERIFY2(stops == 1, steps(r).c_str());
    const StepRecord& stopped = r.history[at];
    QCOMPARE(toText(stopped.step), std::string("OPEN drawer_red"));
    // The step failed with its cause, and the feedback says so.
    QCOMPARE(stopped.result.outcome, PrimitiveOutcome::Failed);
    QVERIFY2(stopped.result.message.find("protective stop") != std::string::npos &&
                 stopped.result.message.find("met drawer_blue") != std::string::npos,
             stopped.result.message.c_str());
    QVERIFY(stopped.feedback && stopped.feedback->verdict == Verdict::No);
    QVERIFY2(stopped.feedback->text.find("protective stop") != std::string::npos,
             stopped.feedback->text.c_str());
    // The next step clears the way: the upper drawer is closed before the lower one is opened.
    QVERIFY2(std::size_t(at + 1) < r.history.size() &&
                 toText(r.history[at + 1].step) == "CLOSE drawer_blue",
             steps(r).c_str());
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(rig.scene.goalReached());
}

void TestRecovery::aStepTriedAgainGoesWiderOfTheDoorItMet() {
    // The eggs are in the fridge; the camera sees its open door a few centimetres off where it
    // stands, so the arm's first way in meets it. Every step reaches the arm with the scene graph
    // it was planned on; the GRASP tried again names the fridge to keep clear of, goes wider,
    // and the eggs are taken: the run reaches the goal.
    test::Rig rig("s14_pan_on_stove_eggs_hidden", noPaperFailures());
    class Recording : public test::ForwardingRobot {
    public:
        using ForwardingRobot::ForwardingRobot;
        PrimitiveResult execute(const PrimitiveRequest& r) override {
            requests.push_back(r);
            return m_inner.execute(r);
        }
        std::vector<PrimitiveRequest> requests;
    };
    Recording arm(rig.robot);
    TaskLoop loop = rig.loop(&arm);
    const RunResult r = loop.run(rig.scene.goal);
    QVERIFY(!arm.requests.empty());
    for (const PrimitiveRequest& q : arm.requests) {
        QVERIFY2(q.scene && q.scene->contains("table"), toText(q.action).c_str());
    }
    std::size_t stop = r.history.size();
    for (std::size_t i = 0; i < r.history.size(); ++i) {
        if (r.history[i].result.stoppedAt && stop == r.history.size()) {
            stop = i;
        }
    }
    QVERIFY2(stop + 1 < r.history.size(), steps(r).c_str());
    QCOMPARE(toText(r.history[stop].step), std::string("GRASP eggs"));
    QCOMPARE(toText(r.history[stop + 1].step), std::string("GRASP eggs"));
    std::vector<std::string> keepClear; // of each GRASP of the eggs the arm was sent
    for (const PrimitiveRequest& q : arm.requests) {
        if (toText(q.action) == "GRASP eggs") {
            keepClear.push_back(q.keepClearOf);
        }
    }
    QCOMPARE(keepClear, (std::vector<std::string>{"", "fridge"}));
    QCOMPARE(r.history[stop + 1].result.outcome, PrimitiveOutcome::Succeeded);
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(rig.scene.goalReached());
}

void TestRecovery::aProtectiveStopTheGraphCannotExplainEndsTheRun() {
    // Without a twin the loop cannot tell what the arm met: it does not send it again.
    test::Rig rig("s14_spoon_lower_drawer_upper_open", noPaperFailures());
    rig.scene.world.setOpen("drawer_blue", true);
    rig.twin = nullptr;
    TaskLoop loop = rig.loop();
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::RobotFault);
    QVERIFY2(r.message.find("inspect the arm and the scene") != std::string::npos,
             r.message.c_str());
    QVERIFY(!r.history.empty() && r.history.back().result.stoppedAt);
    QCOMPARE(r.history.size(), std::size_t(1)); // nothing more was sent
    QVERIFY(rig.scene.world.isClosed("drawer_red"));
}

void TestRecovery::aWayMetTwiceIsGivenUp() {
    // As above, but the arm does not go wider the second time (it ignores what to keep clear
    // of): it meets the fridge's door again. The arm is sound and backed off; the planner could
    // not clear the way: the run gives up on the step, and the arm is not sent a third time.
    test::Rig rig("s14_pan_on_stove_eggs_hidden", noPaperFailures());
    class Straight : public test::ForwardingRobot {
    public:
        using ForwardingRobot::ForwardingRobot;
        PrimitiveResult execute(const PrimitiveRequest& r) override {
            PrimitiveRequest same = r;
            same.keepClearOf.clear();
            return m_inner.execute(same);
        }
    };
    Straight arm(rig.robot);
    TaskLoop loop = rig.loop(&arm);
    const RunResult r = loop.run(rig.scene.goal);
    int stops = 0;
    for (const StepRecord& s : r.history) {
        stops += s.result.stoppedAt ? 1 : 0;
    }
    QVERIFY2(stops == 2, steps(r).c_str());
    QVERIFY(r.history.back().result.stoppedAt);
    QCOMPARE(r.outcome, RunOutcome::GaveUp);
    QVERIFY2(r.message.find("a second time") != std::string::npos &&
                 r.message.find("fridge") != std::string::npos,
             r.message.c_str());
    QVERIFY(!rig.scene.goalReached());
}

void TestRecovery::oneStopTheGraphCannotExplainIsLookedAtAgain() {
    // The arm stops where the scene graph shows nothing (it held a neighbour by its edge, say):
    // with a twin, the camera looks again and the run goes on; a second such stop ends the run,
    // and nothing more is sent.
    class Stopping : public test::ForwardingRobot {
    public:
        Stopping(Robot& inner, int stops)
            : ForwardingRobot(inner)
            , m_stops(stops) {}
        PrimitiveResult execute(const PrimitiveRequest& r) override {
            ++sent;
            if (r.action.primitive == Primitive::Grasp && m_stops-- > 0) {
                PrimitiveResult p{PrimitiveOutcome::Failed,
                                  toText(r.action) +
                                      ": protective stop: the arm met resistance and stopped; "
                                      "it backed off the way it came",
                                  0.0, false};
                p.stoppedAt = state().joints; // parked: nothing near
                return p;
            }
            return m_inner.execute(r);
        }
        int sent = 0;

    private:
        int m_stops;
    };
    test::Rig once("task5_fruit_drawer", noPaperFailures());
    Stopping one(once.robot, 1);
    TaskLoop loop = once.loop(&one);
    const RunResult r = loop.run(once.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::Success);
    QVERIFY(once.scene.goalReached());
    QVERIFY2(r.history.front().result.message.find("looks again") != std::string::npos,
             r.history.front().result.message.c_str());
    QVERIFY(r.history.front().feedback && r.history.front().feedback->verdict == Verdict::No);

    test::Rig twice("task5_fruit_drawer", noPaperFailures());
    Stopping two(twice.robot, 2);
    TaskLoop again = twice.loop(&two);
    const RunResult t = again.run(twice.scene.goal);
    QCOMPARE(t.outcome, RunOutcome::RobotFault);
    QVERIFY2(t.message.find("a second time") != std::string::npos &&
                 t.message.find("inspect the arm") != std::string::npos,
             t.message.c_str());
    QCOMPARE(two.sent, 2);
}

QTEST_GUILESS_MAIN(TestRecovery)
#include "tst_recovery.moc"
