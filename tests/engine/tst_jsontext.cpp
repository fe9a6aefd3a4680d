#include "engine/jsontext.h"
#include "engine/scenegraph.h"
#include "tests/testsupport.h"

#include <QTemporaryDir>
#include <QTest>

#include <fstream>

using namespace evlm;

class TestJsonText : public QObject {
    Q_OBJECT

private slots:
    void syntaxErrorsGiveLineAndColumn();
    void filesNameThemselves();
};

void TestJsonText::syntaxErrorsGiveLineAndColumn() {
    try {
        parseJsonText("{\n  \"nodes\": [\n    {\"id\": tru}\n]}");
        QFAIL("accepted broken JSON");
    } catch (const JsonError& e) {
        QVERIFY2(QString::fromStdString(e.problem()).startsWith("not valid JSON: line 3, column"),
                 e.what());
        QVERIFY(!QString::fromUtf8(e.what()).contains("json.exception"));
    }
}

void TestJsonText::filesNameThemselves() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const std::string missing = dir.filePath("missing.json").toStdString();
    try {
        readJsonFile(missing);
        QFAIL("read a missing file");
    } catch (const JsonError& e) {
        QCOMPARE(e.path(), missing);
        QVERIFY(QString::fromStdString(e.problem()).contains("cannot open"));
    }

    const std::string bad = dir.filePath("graph.json").toStdString();
    std::ofstream(bad) << R"({"nodes": [{"id": "a", "category": "x", "state": "ajar"}]})";
    try {
        readJsonFileAs<SceneGraph>(bad);
        QFAIL("accepted a bad state");
    } catch (const JsonError& e) {
        QCOMPARE(QString::fromUtf8(e.what()),
                 QString::fromStdString(bad) +
                     ": nodes[0].state: unknown state \"ajar\"; use open or closed, or leave it "
                     "out");
    }

    std::ofstream(bad, std::ios::trunc) << R"({"nodes": [)";
    try {
        readJsonFileAs<SceneGraph>(bad);
        QFAIL("accepted broken JSON");
    } catch (const JsonError& e) {
        QCOMPARE(e.path(), bad);
        QVERIFY(QString::fromStdString(e.problem()).startsWith("not valid JSON"));
    }
}

QTEST_GUILESS_MAIN(TestJsonText)
#include "tst_jsontext.moc"
