#include "engine/knowledgebase.h"
#include "tests/testsupport.h"

#include <QTest>

using namespace evlm;

class TestKnowledgeBase : public QObject {
    Q_OBJECT

private slots:
    void shippedKnowledge();
    void roundTrip();
    void malformed_data();
    void malformed();
};

void TestKnowledgeBase::shippedKnowledge() {
    const KnowledgeBase& kb = KnowledgeBase::builtIn();
    QVERIFY(kb.categories().size() >= 50);
    QVERIFY(kb.isA("banana", "fruit"));
    QVERIFY(kb.isA("banana", "food")); // through fruit's own kinds
    QVERIFY(kb.isA("banana", "graspable"));
    QVERIFY(!kb.isA("banana", "vegetable"));
    QVERIFY(kb.isA("eggplant", "vegetable"));
    QVERIFY(kb.isA("pepsi_can", "pepsi"));
    QVERIFY(!kb.isA("sprite_can", "pepsi"));
    QVERIFY(kb.isA("milk", "needs_refrigeration"));
    QVERIFY(!kb.isA("cookies", "needs_refrigeration"));
    QVERIFY(kb.isA("croissant", "bread"));
    QVERIFY(kb.isA("drawer", "openable") && kb.isA("fridge", "container"));
    QVERIFY(kb.isA("towel", "cover") && kb.isA("plate", "surface"));
    // Unknown to it, a detector's label is a generic graspable object, and nothing more.
    QVERIFY(kb.isA("gizmo", "graspable"));
    QVERIFY(!kb.isA("gizmo", "container") && !kb.isA("gizmo", "fruit"));
    QVERIFY(!kb.isA("", "graspable"));
    QVERIFY(!kb.isA("food", "graspable")); // a kind, not an object
    QVERIFY(kb.knowsTerm("needs_refrigeration") && !kb.knowsTerm("spaceship"));
}

void TestKnowledgeBase::roundTrip() {
    const KnowledgeBase& kb = KnowledgeBase::builtIn();
    QVERIFY(nlohmann::json(kb).get<KnowledgeBase>() == kb);
}

void TestKnowledgeBase::malformed_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("path");
    QTest::addColumn<QString>("problem");
    QTest::newRow("no categories") << "{}"
                                   << "categories"
                                   << "required field is missing";
    QTest::newRow("list") << R"({"categories": []})"
                          << "categories"
                          << "expected an object";
    QTest::newRow("bad name") << R"({"categories": {"pepsi can": {}}})"
                              << "categories.pepsi can"
                              << "one word";
    QTest::newRow("typo") << R"({"categories": {"pear": {"kind": ["fruit"]}}})"
                          << "categories.pear.kind"
                          << "unknown field";
    QTest::newRow("kinds text") << R"({"categories": {"pear": {"kinds": "fruit"}}})"
                                << "categories.pear.kinds"
                                << "expected an array";
    QTest::newRow("property number") << R"({"categories": {"pear": {"properties": [3]}}})"
                                     << "categories.pear.properties[0]"
                                     << "expected a string";
}

void TestKnowledgeBase::malformed() {
    QFETCH(QString, text);
    QFETCH(QString, path);
    QFETCH(QString, problem);
    expectJsonError<KnowledgeBase>(text, path, problem);
}

QTEST_GUILESS_MAIN(TestKnowledgeBase)
#include "tst_knowledgebase.moc"
