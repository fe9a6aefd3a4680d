#include "engine/feedback.h"
#include "engine/jsontext.h"
#include "tests/testsupport.h"

#include <QTest>

using namespace evlm;
using nlohmann::json;

Q_DECLARE_METATYPE(evlm::Feedback)

class TestFeedback : public QObject {
    Q_OBJECT

private slots:
    void roundTrip_data();
    void roundTrip();
    void reasonNames();
    void malformed_data();
    void malformed();
};

void TestFeedback::roundTrip_data() {
    QTest::addColumn<Feedback>("feedback");
    QTest::newRow("yes, sub-goal reached") << Feedback::yes(true, "the banana is in drawer_blue");
    QTest::newRow("yes, more to do") << Feedback::yes(false);
    QTest::newRow("primitive failed")
        << Feedback::no(ReasonCategory::PrimitiveFailed, "the banana is still on the table");
    QTest::newRow("more steps") << Feedback::no(ReasonCategory::MoreStepsNeeded,
                                                "drawer_red holds no fruit", true);
    QTest::newRow("plan logic") << Feedback::no(ReasonCategory::PlanLogic,
                                                "placed into a closed drawer", true);
    QTest::newRow("obstacle") << Feedback::no(ReasonCategory::Obstacle,
                                              "the cup blocks the drawer");
    QTest::newRow("other") << Feedback::no(ReasonCategory::Other, "the camera view is blocked");
}

void TestFeedback::roundTrip() {
    QFETCH(Feedback, feedback);
    QVERIFY(feedback.problems().empty());
    const json j = feedback;
    QCOMPARE(j.get<Feedback>(), feedback);
    QCOMPARE(fromJsonText<Feedback>(j.dump()), feedback);
}

void TestFeedback::reasonNames() {
    for (auto r : {ReasonCategory::PrimitiveFailed, ReasonCategory::MoreStepsNeeded,
                   ReasonCategory::PlanLogic, ReasonCategory::Obstacle, ReasonCategory::Other}) {
        QCOMPARE(reasonCategoryFromString(nameOf(r)), std::optional<ReasonCategory>(r));
    }
    QVERIFY(!reasonCategoryFromString("bad luck"));
}

void TestFeedback::malformed_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("path");
    QTest::addColumn<QString>("problem");
    const QString base = R"("primitive_succeeded": true, "sub_goal_reached": false)";
    QTest::newRow("not object") << "\"yes\""
                                << ""
                                << "expected an object";
    QTest::newRow("verdict missing") << "{" + base + "}"
                                     << "verdict"
                                     << "required field is missing";
    QTest::newRow("verdict maybe") << R"({"verdict": "maybe", )" + base + "}"
                                   << "verdict"
                                   << "unknown verdict \"maybe\"";
    QTest::newRow("verdict bool") << R"({"verdict": true, )" + base + "}"
                                  << "verdict"
                                  << "expected a string";
    QTest::newRow("flag missing") << R"({"verdict": "yes", "primitive_succeeded": true})"
                                  << "sub_goal_reached"
                                  << "required field is missing";
    QTest::newRow("flag as text")
        << R"({"verdict": "yes", "primitive_succeeded": "yes", "sub_goal_reached": true})"
        << "primitive_succeeded"
        << "expected true or false";
    QTest::newRow("no without reason") << R"({"verdict": "no", )" + base + "}"
                                       << "reason"
                                       << "a no needs a reason";
    QTest::newRow("yes with reason") << R"({"verdict": "yes", "reason": "obstacle", )" + base + "}"
                                     << "reason"
                                     << "a yes carries no reason";
    QTest::newRow("yes but failed")
        << R"({"verdict": "yes", "primitive_succeeded": false, "sub_goal_reached": false})"
        << "primitive_succeeded"
        << "a yes for a primitive that failed";
    QTest::newRow("unknown reason") << R"({"verdict": "no", "reason": "bad luck", )" + base + "}"
                                    << "reason"
                                    << "unknown reason \"bad luck\"";
    QTest::newRow("extra") << R"({"verdict": "yes", "confidence": 0.9, )" + base + "}"
                           << "confidence"
                           << "unknown field";
}

void TestFeedback::malformed() {
    QFETCH(QString, text);
    QFETCH(QString, path);
    QFETCH(QString, problem);
    expectJsonError<Feedback>(text, path, problem);
}

QTEST_GUILESS_MAIN(TestFeedback)
#include "tst_feedback.moc"
