// The console's panels on their own, with engine values made by hand: the feedback table's
// filter and copy, the plan's placeholders and current step, the scene graph's layout at 30+
// objects and its change marks, the camera's labels, the prompt editor (an edit takes effect at
// the next VLM call), the settings dialog (the key masked) and the restored layout.

#include "engine/vlm/vlmmodules.h"
#include "tests/httpserver.h"
#include "widgets/approvalpanel.h"
#include "widgets/cameraview.h"
#include "widgets/consolesettings.h"
#include "widgets/feedbackview.h"
#include "widgets/graphview.h"
#include "widgets/mainwindow.h"
#include "widgets/planview.h"
#include "widgets/prompteditor.h"
#include "widgets/resultswindow.h"
#include "widgets/settingsdialog.h"

#include <QComboBox>
#include <QDockWidget>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QSlider>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QTextBrowser>
#include <QTreeWidget>

#include <nlohmann/json.hpp>

using namespace evlm;
using namespace evlm::widgets;

namespace {

StepRecord record(int index, const char* step, bool yes, const char* text) {
    StepRecord r;
    r.index = index;
    r.step = parseAction(step);
    r.stage = StageKind::Complete;
    r.decision = StepDecision::Approve;
    r.result = {PrimitiveOutcome::Succeeded, "ok", 1.5, false};
    r.feedback =
        yes ? Feedback::yes(true, text) : Feedback::no(ReasonCategory::PrimitiveFailed, text);
    return r;
}

/// A table with `n` objects on it, a drawer holding two more, and neighbour relations.
SceneGraph crowded(int n) {
    SceneGraph g;
    g.nodes.push_back({.id = "table", .category = "table"});
    g.nodes.push_back(
        {.id = "drawer", .category = "drawer", .color = "blue", .state = PartState::Open});
    g.edges.push_back({"drawer", Relation::On, "table"});
    for (int i = 0; i < n; ++i) {
        const std::string id = "object_" + std::to_string(i);
        g.nodes.push_back({.id = id, .category = "cup", .color = "red"});
        g.edges.push_back({id, Relation::On, "table"});
        if (i > 0) {
            g.edges.push_back({id, Relation::Left, "object_" + std::to_string(i - 1)});
        }
    }
    for (const char* id : {"apple", "pear"}) {
        g.nodes.push_back({.id = id, .category = id, .color = "green"});
        g.edges.push_back({id, Relation::Inside, "drawer"});
    }
    return g;
}

} // namespace

class TestViews : public QObject {
    Q_OBJECT

private slots:
    void initTestCase();
    void feedbackFilterAndCopy();
    void planMarksPlaceholdersAndTheCurrentStep();
    void graphLayoutStaysReadableAt30Objects();
    void graphMarksWhatChanged();
    void graphDrawsRememberedNodesApart();
    void cameraLabelsDetectionsWithIds();
    void promptEditTakesEffectAtTheNextCall();
    void settingsDialogMasksTheKey();
    void theRigIsReadInTheFactorysWordsWhateverTheFileSays();
    void layoutIsRestored();
    void resultsWindowShowsTablesAndCharts();
    void approvalShowsTheTwinsPreview();

private:
    QTemporaryDir m_home;
};

void TestViews::initTestCase() {
    QCoreApplication::setOrganizationName(QStringLiteral("ExploreVLM-test"));
    QSettings::setDefaultFormat(QSettings::IniFormat);
    QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, m_home.path());
}

void TestViews::feedbackFilterAndCopy() {
    FeedbackView v;
    v.addStep(record(1, "GRASP cup", true, "cup is held"));
    v.addStep(record(2, "OPEN drawer_blue", false, "drawer_blue is still closed"));
    v.addStep(record(3, "GRASP banana", true, "banana is held"));
    QCOMPARE(v.rowCount(), 3);
    v.setVerdictFilter(QStringLiteral("no"));
    QCOMPARE(v.visibleRowCount(), 1);
    const QString copied = v.copyRows();
    QVERIFY(copied.startsWith(QStringLiteral("#\tStage\tStep")));
    QVERIFY2(
        copied.contains(QStringLiteral("2\tcomplete\tOPEN drawer_blue\tapprove\tsucceeded\tno\t"
                                       "primitive_failed\tdrawer_blue is still closed\t1.50")),
        qPrintable(copied));
    QCOMPARE(copied.count(QLatin1Char('\n')), 2);
    v.setVerdictFilter(QString());
    v.setTextFilter(QStringLiteral("banana"));
    QCOMPARE(v.visibleRowCount(), 1);
    v.setTextFilter(QString());
    QCOMPARE(v.visibleRowCount(), 3);
}

void TestViews::planMarksPlaceholdersAndTheCurrentStep() {
    PlanView v;
    PlanSnapshot s;
    s.output.plan.reasoning = "The banana's drawer is unknown: look first.";
    s.output.plan.explore =
        StagePlan{"find the drawer with only fruits",
                  {parseAction("OPEN drawer_blue"), parseAction("OPEN drawer_red")}};
    s.output.plan.complete =
        StagePlan{"banana in that drawer",
                  {parseAction("GRASP banana"),
                   Action::place(ObjectRef::node("banana"), PlaceRelation::In,
                                 ObjectRef::waiting("the drawer containing only fruits"))}};
    s.findings = {{VerifierRule::LeftOpen, StageKind::Explore, 1, "drawer_red is left open"}};
    v.setPlan(s);
    QTreeWidget* t = v.tree();
    QCOMPARE(t->topLevelItemCount(), 2);
    QVERIFY(t->topLevelItem(0)->text(0).contains(QStringLiteral("find the drawer")));
    QCOMPARE(v.currentStepText(), QStringLiteral("OPEN drawer_blue"));
    QTreeWidgetItem* placeholder = t->topLevelItem(1)->child(1);
    QVERIFY(placeholder->font(0).italic());
    QVERIFY(placeholder->text(0).contains(QStringLiteral("the drawer containing only fruits")));
    QVERIFY(t->topLevelItem(0)->child(1)->text(1).contains(QStringLiteral("left open")));
    QVERIFY(!v.reasoningVisible()); // folded until asked for
}

void TestViews::graphLayoutStaysReadableAt30Objects() {
    SceneGraphView v;
    v.resize(800, 600);
    const SceneGraph g = crowded(32);
    v.setGraph(g);
    std::vector<QRectF> rects;
    for (const auto& n : g.nodes) {
        const QRectF r = v.nodeRect(n.id);
        QVERIFY2(!r.isNull(), n.id.c_str());
        rects.push_back(r);
    }
    for (std::size_t i = 0; i < rects.size(); ++i) {
        for (std::size_t j = i + 1; j < rects.size(); ++j) {
            QVERIFY2(!rects[i].intersects(rects[j]),
                     (g.nodes[i].id + " overlaps " + g.nodes[j].id).c_str());
        }
    }
    // Objects sit above what supports them; rows wrap, so the graph is not one long line.
    QVERIFY(v.nodeRect("object_0").bottom() < v.nodeRect("table").top());
    QVERIFY(v.nodeRect("apple").bottom() < v.nodeRect("drawer").top());
    QRectF all;
    for (const auto& r : rects) {
        all = all.united(r);
    }
    QVERIFY2(all.width() < 3.0 * all.height() + 1500, "the layout is a single long row");
}

void TestViews::graphMarksWhatChanged() {
    SceneGraphView v;
    SceneGraph g = crowded(3);
    v.setGraph(g);
    QVERIFY(v.changedNodes().empty()); // the first graph: nothing to compare with
    g.node("drawer")->state = PartState::Closed;
    g.nodes.push_back({.id = "banana", .category = "banana", .color = "yellow"});
    v.setGraph(g);
    QCOMPARE(v.changedNodes(), (std::set<std::string>{"banana", "drawer"}));
    v.replaceGraph(g); // a correction redraws without new marks
    QCOMPARE(v.changedNodes(), (std::set<std::string>{"banana", "drawer"}));
}

void TestViews::graphDrawsRememberedNodesApart() {
    // The belief's graph: the apple is not in this frame, the belief keeps it where it was.
    SceneGraphView v;
    SceneGraph g = crowded(3);
    SceneNode apple{.id = "apple_2", .category = "apple", .color = "red"};
    apple.attributes = {{"seen", "remembered"},
                        {"last_seen", "4"},
                        {"material", "wax"},
                        {"why_unseen", "missed by the detector; its place still shows something"}};
    apple.size = Extent3{0.08, 0.08, 0.08};
    g.nodes.push_back(apple);
    g.edges.push_back({"apple_2", Relation::On, "table"});
    v.setGraph(g);
    QCOMPARE(v.rememberedNodes(), (std::set<std::string>{"apple_2"}));
    const QString tip = v.nodeToolTip("apple_2");
    QVERIFY2(tip.contains(QStringLiteral("Remembered, not seen now; last seen in frame 4")) &&
                 tip.contains(QStringLiteral("missed by the detector")) &&
                 tip.contains(QStringLiteral("material=wax")) &&
                 !tip.contains(QStringLiteral("seen=")),
             qPrintable(tip));
    QVERIFY(!v.nodeToolTip("table").contains(QStringLiteral("Remembered")));
    // Seen again: drawn as a sight.
    g.node("apple_2")->attributes.clear();
    v.setGraph(g);
    QVERIFY(v.rememberedNodes().empty());
}

void TestViews::cameraLabelsDetectionsWithIds() {
    CameraView v;
    FrameSnapshot f;
    f.frame.rgb = cv::Mat(120, 160, CV_8UC3, cv::Scalar(90, 90, 90));
    Detection cup{"cup", 0.9, {10, 10, 30, 30}, cv::Mat::zeros(120, 160, CV_8UC1)};
    cup.mask(cv::Rect(10, 10, 30, 30)).setTo(255);
    Detection drawer{"drawer", 0.8, {60, 40, 50, 40}, cv::Mat::zeros(120, 160, CV_8UC1)};
    drawer.mask(cv::Rect(60, 40, 50, 40)).setTo(255);
    f.detections = {cup, drawer};
    v.setFrame(f);
    QCOMPARE(v.detectionCount(), 2);
    QCOMPARE(v.labels(), (QStringList{"cup", "drawer"}));
    SceneGraph g;
    g.nodes = {{"cup", "cup", "", {}, {}, {}, "detection:0", {}},
               {.id = "drawer_blue", .category = "drawer", .color = "blue", .mask = "detection:1"}};
    v.setGraph(g);
    QCOMPARE(v.labels(), (QStringList{"cup", "drawer_blue"}));
    v.resize(320, 240);
    QImage shown = v.grab().toImage();
    QVERIFY(!shown.isNull());
    v.setShowMasks(false);
    v.setShowBoxes(false);
    v.setShowLabels(false);
    QVERIFY(v.grab().toImage() != shown); // the overlays were drawn, and now are not
    v.setZoom(100);
    QCOMPARE(v.zoom(), 8.0);
}

void TestViews::promptEditTakesEffectAtTheNextCall() {
    QTemporaryDir user;
    const QString builtIn = QStringLiteral(EVLM_SOURCE_DIR "/prompts");
    PromptEditor editor(builtIn, user.path());
    editor.select(QStringLiteral("validator"));
    QVERIFY(editor.diffText().isEmpty());
    editor.editor()->setPlainText(
        QStringLiteral("Judge {{step}} for {{sub_goal}} with care. {{weather}}"));
    QVERIFY2(editor.statusText().contains(QStringLiteral("Unknown placeholders: weather")),
             qPrintable(editor.statusText()));
    editor.editor()->setPlainText(
        QStringLiteral("Judge {{step}} for {{sub_goal}} with care.\n"
                       "Before: {{graph_before}}\nAfter: {{graph_after}}"));
    QVERIFY(
        editor.diffText().contains(QStringLiteral("+ Judge {{step}} for {{sub_goal}} with care.")));
    QVERIFY(editor.save());
    QVERIFY(editor.isOverridden(QStringLiteral("validator")));

    test::HttpServer server;
    const std::string yes = nlohmann::json{
        {"verdict", "yes"},
        {"primitive_succeeded", true},
        {"sub_goal_reached", true},
        {"reason", nullptr},
        {"text", "held"}}.dump();
    const std::string body =
        nlohmann::json{{"choices", {{{"message", {{"role", "assistant"}, {"content", yes}}}}}}}
            .dump();
    server.push({200, body, {}, 0, false});
    server.push({200, body, {}, 0, false});
    vlm::EndpointConfig config;
    config.baseUrl = server.baseUrl();
    config.apiKey = "sk-test";
    vlm::ChatClient client(config);
    vlm::PromptLibrary prompts(builtIn.toStdString(), user.path().toStdString());
    vlm::VlmSession session(client, prompts);
    vlm::VlmValidator validator(session);
    ValidationInput in;
    in.step = parseAction("GRASP cup");
    in.subGoal = "cup off the drawer's front";
    QCOMPARE(validator.validate(in).verdict, Verdict::Yes);
    auto prompt = [&](std::size_t i) {
        return nlohmann::json::parse(server.requests().at(i).body)["messages"][0]["content"]
            .get<std::string>();
    };
    QVERIFY2(prompt(0).rfind("Judge GRASP cup for cup off the drawer's front with care.", 0) == 0,
             prompt(0).c_str());
    editor.resetToDefault();
    QVERIFY(!editor.isOverridden(QStringLiteral("validator")));
    validator.validate(in);
    QVERIFY(prompt(1).rfind("You are the execution validator", 0) == 0);
}

void TestViews::theRigIsReadInTheFactorysWordsWhateverTheFileSays() {
    // A settings file from before the rig was one description: the console's own spellings,
    // a speed out of range, an empty profile.
    QSettings store;
    store.clear();
    store.setValue(QStringLiteral("robot/kind"), QStringLiteral("ur5"));
    store.setValue(QStringLiteral("robot/address"), QStringLiteral(" 192.168.1.10 "));
    store.setValue(QStringLiteral("robot/speed"), 7.0);
    store.setValue(QStringLiteral("camera/kind"), QStringLiteral("simulated"));
    store.setValue(QStringLiteral("detector/kind"), QStringLiteral("simulated"));
    store.setValue(QStringLiteral("detector/url"), QStringLiteral("http://gpu-box:8000/detect"));
    store.setValue(QStringLiteral("sim/failureProfile"), QString());
    const ConsoleSettings c = ConsoleSettings::load(store);
    QCOMPARE(c.rig.robot, std::string("ur"));
    QCOMPARE(c.rig.robotAddress, std::string("192.168.1.10"));
    QCOMPARE(c.rig.robotSpeed, 1.0);
    QCOMPARE(c.rig.camera, std::string("sim"));
    QCOMPARE(c.rig.detector, std::string("sim"));
    QCOMPARE(c.rig.detectorEndpoint, std::string("http://gpu-box:8000/detect"));
    QCOMPARE(c.rig.failureProfile, std::string("paper"));
    QCOMPARE(c.rig.timeScale, 0.3); // the console's own default, not the runner's
    // The dialog shows the kinds so read, and gives them back in the same words.
    SettingsDialog d(c);
    const ConsoleSettings out = d.settings();
    QVERIFY(out.rig.sameDevices(c.rig));
    QCOMPARE(out.rig, c.rig);
    // Saved and read again: the same description, compared whole.
    ConsoleSettings changed = out;
    changed.rig.robotPortOffset = 1500;
    changed.rig.detectorKeyEnv = "ROBOFLOW_API_KEY";
    changed.rig.detectorApiKey = "never-saved";
    changed.save(store);
    ConsoleSettings back = ConsoleSettings::load(store);
    QVERIFY(back.rig.detectorApiKey.empty());
    back.rig.detectorApiKey = changed.rig.detectorApiKey;
    QCOMPARE(back.rig, changed.rig);
    QVERIFY(!back.rig.sameDevices(out.rig));
    back.rig.timeScale = 1.0; // the world's speed changes no device
    back.rig.robotPortOffset = 0;
    back.rig.detectorKeyEnv.clear();
    back.rig.detectorApiKey.clear();
    QVERIFY(back.rig.sameDevices(out.rig));
    store.clear();
}

void TestViews::settingsDialogMasksTheKey() {
    ConsoleSettings s;
    s.apiKey = QStringLiteral("sk-secret-1234567890");
    SettingsDialog d(s);
    QCOMPARE(d.apiKeyEdit()->echoMode(), QLineEdit::Password);
    d.plannerBox()->setCurrentIndex(d.plannerBox()->findData(QStringLiteral("vlm")));
    d.perceptionBox()->setCurrentIndex(d.perceptionBox()->findData(QStringLiteral("vlm")));
    d.serverBox()->setCurrentIndex(d.serverBox()->findData(QStringLiteral("vllm")));
    d.urlEdit()->setText(QStringLiteral("http://127.0.0.1:8000/v1"));
    d.modelEdit()->setText(QStringLiteral("Qwen/Qwen2.5-VL-7B-Instruct"));
    auto* noise = d.findChild<QComboBox*>(QStringLiteral("perceptionNoise"));
    QVERIFY(noise && noise->isEnabled()); // the simulated camera is chosen
    noise->setCurrentText(QStringLiteral("d435"));
    const ConsoleSettings out = d.settings();
    QCOMPARE(out.rig.perceptionNoise, std::string("d435"));
    QCOMPARE(out.backends.planner, PlannerBackend::Vlm);
    QCOMPARE(out.backends.perception, PerceptionBackend::Vlm);
    QCOMPARE(out.backends.validator, ValidatorBackend::Offline); // mixed, as chosen
    QCOMPARE(out.server, vlm::ServerKind::VLLM);
    QVERIFY(out.vlmProblem().isEmpty());
    const QString status = d.findChild<QLabel*>(QStringLiteral("settingsStatus"))->text();
    QVERIFY2(status.contains(QStringLiteral("sk-…")), qPrintable(status));
    QVERIFY(!status.contains(QStringLiteral("secret")));
    QSettings store;
    out.save(store);
    const ConsoleSettings back = ConsoleSettings::load(store);
    QCOMPARE(back.backends.planner, PlannerBackend::Vlm);
    QCOMPARE(back.baseUrl, QStringLiteral("http://127.0.0.1:8000/v1"));
    QCOMPARE(back.apiKey, s.apiKey);
    QCOMPARE(back.rig, out.rig); // the whole rig description, one field at a time
    QVERIFY(QFile::permissions(store.fileName()) ==
            (QFileDevice::ReadOwner | QFileDevice::WriteOwner | QFileDevice::ReadUser |
             QFileDevice::WriteUser));
    ConsoleSettings openai;
    openai.backends.planner = PlannerBackend::Vlm;
    openai.apiKeyEnv = QStringLiteral("EVLM_NO_SUCH_VARIABLE");
    QVERIFY(openai.vlmProblem().contains(QStringLiteral("API key")));
}

void TestViews::layoutIsRestored() {
    {
        MainWindow w;
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        w.findChild<QDockWidget*>(QStringLiteral("dockFeedback"))->hide();
        w.saveLayout();
    }
    MainWindow again;
    again.show();
    QVERIFY(QTest::qWaitForWindowExposed(&again));
    QVERIFY(!again.findChild<QDockWidget*>(QStringLiteral("dockFeedback"))->isVisible());
    QVERIFY(again.findChild<QDockWidget*>(QStringLiteral("dockGraph"))->isVisible());
}

void TestViews::resultsWindowShowsTablesAndCharts() {
    // A bench tables folder as the runner writes it: the Markdown names its chart beside it.
    QTemporaryDir dir;
    QImage chart(200, 100, QImage::Format_RGB32);
    chart.fill(Qt::blue);
    QVERIFY(chart.save(dir.filePath("table1.png")));
    QFile md(dir.filePath("tables.md"));
    QVERIFY(md.open(QIODevice::WriteOnly));
    md.write("# Results\n\n## Table I: results of comparative studies\n\n| Task | ExploreVLM |\n"
             "|---|---|\n| task2_bread_plate | 100 % [72–100] (100 %) |\n\n"
             "![Table I](table1.png)\n");
    md.close();
    QFile json(dir.filePath("tables.json"));
    QVERIFY(json.open(QIODevice::WriteOnly));
    json.write(R"({"settings": {"trials": 10}, "missing_trials": 4, "cells": [
        {"table": "table1", "task": "task2_bread_plate", "method": "explorevlm",
         "ablation": "none", "trials": 10, "success_rate": 1.0, "interval95": [0.72, 1.0],
         "paper": 1.0, "mean_steps": 5.3, "planner_calls": 6.3, "validator_calls": 5.3,
         "wall_s_per_trial": 0.1}]})");
    json.close();
    MainWindow window;
    QVERIFY(window.openResults(dir.path()));
    ResultsWindow* r = window.resultsWindow();
    QVERIFY(r && r->isVisible());
    QVERIFY(r->tablesView()->toPlainText().contains("Table I: results of comparative studies"));
    const QVariant image =
        r->tablesView()->document()->resource(QTextDocument::ImageResource, QUrl("table1.png"));
    QVERIFY2(image.isValid() && !image.value<QImage>().isNull(), "the chart did not load");
    QCOMPARE(r->cellsView()->rowCount(), 1);
    QCOMPARE(r->cellsView()->item(0, 1)->text(), QStringLiteral("task2_bread_plate"));
    QVERIFY(r->findChild<QLabel*>("resultsStatus")->text().contains("4 trials are still missing"));
    // A folder of something else says what to open instead.
    QTemporaryDir empty;
    QVERIFY(!window.openResults(empty.path()));
    QVERIFY(r->problem().contains("bench tables --out"));
}

// The approval panel names what the twin foresees before the operator decides: an unreachable
// step is marked (and can still be edited), collisions are listed, and the preview replays and
// scrubs as poses for the 3D view; a clear step says so; nothing waiting clears the preview.
void TestViews::approvalShowsTheTwinsPreview() {
    ApprovalPanel panel;
    QSignalSpy poses(&panel, &ApprovalPanel::previewPose);
    QSignalSpy cleared(&panel, &ApprovalPanel::previewCleared);
    StepProposal p{1, parseAction("GRASP apple"), StageKind::Complete, "take it", {}, 7, {}};
    TwinForecast f;
    f.ran = true;
    f.reachable = false;
    f.message = "GRASP apple: the pose at (1.15, 0.00, 0.04) is out of the arm's reach";
    p.twin = f;
    panel.showProposal(p, {});
    auto* summary = panel.findChild<QLabel*>(QStringLiteral("twinSummary"));
    auto* problems = panel.findChild<QListWidget*>(QStringLiteral("twinProblems"));
    QVERIFY(summary && problems);
    QVERIFY2(summary->text().contains(QStringLiteral("UNREACHABLE")), qPrintable(summary->text()));
    QCOMPARE(problems->count(), 1);
    QVERIFY(problems->item(0)->text().contains(QStringLiteral("out of the arm's reach")));
    QVERIFY(panel.editAction()->isEnabled());       // the operator can still edit it
    QVERIFY(!panel.previewScrubber()->isEnabled()); // no path to replay
    QVERIFY(!cleared.isEmpty());

    // A reachable step with a collision: listed, and its path replays and scrubs.
    f = TwinForecast{};
    f.ran = true;
    f.succeeds = true;
    f.holdsAfter = "mug";
    f.collisions = {{"gripper", "shelf", 1.2}};
    for (int i = 0; i < 20; ++i) {
        f.path.push_back({i * 0.02, {0.01 * i, -1.9, 1.9, -1.571, -1.571, 0.0}, 0.0});
    }
    p.twin = f;
    p.serial = 8;
    poses.clear();
    panel.showProposal(p, {});
    QVERIFY(summary->text().contains(QStringLiteral("COLLISION")));
    QVERIFY(problems->item(0)->text().contains(QStringLiteral("gripper would hit shelf")));
    QVERIFY(panel.isReplaying());
    QTRY_VERIFY(!panel.isReplaying());
    QVERIFY(poses.size() >= 5);
    QCOMPARE(poses.at(poses.size() - 2).at(0).value<TwinPose>(), f.path.back());
    // and it rests where the gripper acts (here, nowhere: the middle of the path).
    QCOMPARE(poses.last().at(0).value<TwinPose>(), f.path[10]);
    QVERIFY(poses.last().at(1).toBool()); // drawn as colliding
    poses.clear();
    panel.previewScrubber()->setValue(3);
    QCOMPARE(poses.size(), 1);
    QCOMPARE(poses.first().at(0).value<TwinPose>(), f.path[3]);
    auto* replay = panel.findChild<QPushButton*>(QStringLiteral("twinReplay"));
    QVERIFY(replay && replay->isEnabled());
    replay->click();
    QVERIFY(panel.isReplaying());

    // Clear: said so, green.
    f.collisions.clear();
    p.twin = f;
    panel.showProposal(p, {});
    QVERIFY(summary->text().contains(QStringLiteral("no collision")));
    QVERIFY(summary->text().contains(QStringLiteral("mug")));
    QCOMPARE(problems->count(), 0);

    cleared.clear();
    panel.clearProposal();
    QCOMPARE(cleared.size(), 1);
    QVERIFY(!panel.isReplaying());
}

QTEST_MAIN(TestViews)
#include "tst_views.moc"
