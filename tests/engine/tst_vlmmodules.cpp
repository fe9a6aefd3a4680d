// The VLM planner (with self-reflection) and validator against a scripted server on 127.0.0.1:
// good answers, malformed JSON, unknown ids, a plan that breaks the verifier; and the prompt
// library's overrides and live reload.

#include "engine/knowledgebase.h"
#include "engine/vlm/vlmmodules.h"
#include "tests/httpserver.h"
#include "tests/testsupport.h"

#include <QTemporaryDir>
#include <QTest>

#include <fstream>
#include <thread>

using namespace evlm;
using namespace evlm::vlm;
using evlm::test::HttpResponse;
using evlm::test::HttpServer;

namespace {

std::string completion(const std::string& content) {
    return nlohmann::json{
        {"choices", {{{"message", {{"role", "assistant"}, {"content", content}}}}}},
        {"usage", {{"prompt_tokens", 900}, {"completion_tokens", 80}, {"total_tokens", 980}}}}
        .dump();
}

HttpResponse answer(const std::string& content) {
    return {200, completion(content), {}, 0, false};
}

SceneGraph drawers() {
    SceneGraph g;
    g.nodes = {{"table", "table", "", {}, {}, {}, {}, {}},
               {"drawer_blue", "drawer", "blue", {}, PartState::Closed, {}, {}, {}},
               {"cup", "cup", "green", {}, {}, {}, {}, {}},
               {.id = "banana", .category = "banana", .color = "yellow"}};
    g.edges = {{"cup", Relation::On, "table"},
               {"banana", Relation::On, "table"},
               {"cup", Relation::Front, "drawer_blue"}};
    return g;
}

std::string userPrompt(const test::HttpRequest& r, std::size_t message = 0) {
    return nlohmann::json::parse(r.body)["messages"][message]["content"].get<std::string>();
}

struct Fixture {
    HttpServer server;
    EndpointConfig config = [&] {
        EndpointConfig c;
        c.baseUrl = server.baseUrl();
        c.apiKey = "sk-test";
        c.backoffBaseSeconds = 0.01;
        return c;
    }();
    ChatClient client{config};
    PromptLibrary prompts{EVLM_SOURCE_DIR "/prompts"};
    VlmSession session{client, prompts};
};

const char* kGoodPlan = R"({"reasoning": "The cup blocks the drawer.", "missing_information": false,
  "explore": null,
  "complete": {"sub_goal": "banana in the blue drawer", "steps": [
    {"primitive": "GRASP", "object": "cup", "target": null, "relation": null},
    {"primitive": "PLACE", "object": "cup", "target": "table", "relation": "on"},
    {"primitive": "OPEN", "object": "drawer_blue", "target": null, "relation": null},
    {"primitive": "GRASP", "object": "banana", "target": null, "relation": null},
    {"primitive": "PLACE", "object": "banana", "target": "drawer_blue", "relation": "in"},
    {"primitive": "CLOSE", "object": "drawer_blue", "target": null, "relation": null}]},
  "impossible": null})";

} // namespace

class TestVlmModules : public QObject {
    Q_OBJECT

private slots:
    void validatorGoodAnswer();
    void validatorAsksAgainOnceThenFails();
    void validatorHearsTheRobotsOwnReport();
    void plannerGoodPlan();
    void plannerUnknownIdAskedAgain();
    void plannerSelfReflectionFixesTheVerifiersFindings();
    void plannerErrorsReachTheOperator();
    void promptOverridesAndLiveReload();
};

void TestVlmModules::validatorGoodAnswer() {
    Fixture f;
    f.server.push(
        answer(R"({"verdict": "no", "primitive_succeeded": false, "sub_goal_reached": false,
                             "reason": "obstacle", "text": "the cup is in the way"})"));
    VlmValidator v(f.session);
    const Feedback fb = v.validate({drawers(),
                                    drawers(),
                                    parseAction("OPEN drawer_blue"),
                                    "look into the drawer",
                                    StageKind::Explore,
                                    {},
                                    false});
    QCOMPARE(fb.verdict, Verdict::No);
    QCOMPARE(fb.reason, std::optional(ReasonCategory::Obstacle));
    const auto req = f.server.requests().at(0);
    const std::string prompt = userPrompt(req);
    QVERIFY(prompt.find("The step: OPEN drawer_blue") != std::string::npos);
    QVERIFY(prompt.find("The gripper's own sensor after the step: it holds nothing") !=
            std::string::npos);
    QVERIFY(prompt.find("\"from\":\"cup\",\"relation\":\"front\",\"to\":\"drawer_blue\"") !=
            std::string::npos);
    QVERIFY(prompt.find("{{") == std::string::npos); // every placeholder filled
    const auto schema = nlohmann::json::parse(req.body)["response_format"]["json_schema"]["schema"];
    QVERIFY(schema == f.prompts.get("validator").schema);
    QCOMPARE(f.session.calls().size(), std::size_t(1));
    QCOMPARE(f.session.calls()[0].usage.prompt, 900);
    QCOMPARE(f.session.calls()[0].templateHash, f.prompts.get("validator").hash);
}

void TestVlmModules::validatorHearsTheRobotsOwnReport() {
    // The 2F-85 felt the banana go on the way: the VLM is told, in the robot's words.
    Fixture f;
    f.server.push(
        answer(R"({"verdict": "no", "primitive_succeeded": false, "sub_goal_reached": false,
                   "reason": "primitive_failed", "text": "it fell"})"));
    VlmValidator v(f.session);
    ValidationInput in{drawers(), drawers(),           parseAction("PLACE banana in drawer_blue"),
                       "g",       StageKind::Complete, {},
                       false};
    in.robotSucceeded = false;
    in.robotReport = "the gripper lost banana on the way (the fingers closed on nothing)";
    QCOMPARE(v.validate(in).verdict, Verdict::No);
    const auto prompt = nlohmann::json::parse(f.server.requests().at(0).body)["messages"].dump();
    QVERIFY2(prompt.find("it failed: the gripper lost banana on the way") != std::string::npos,
             prompt.c_str());
}

void TestVlmModules::validatorAsksAgainOnceThenFails() {
    Fixture f;
    f.server.push(answer("yes, it worked"));
    f.server.push(
        answer(R"({"verdict": "yes", "primitive_succeeded": true, "sub_goal_reached": true,
                             "reason": null, "text": "open"})"));
    VlmValidator v(f.session);
    const ValidationInput in{
        drawers(), drawers(), parseAction("OPEN drawer_blue"), "g", StageKind::Explore, {}, {}};
    QCOMPARE(v.validate(in).verdict, Verdict::Yes);
    const auto second = nlohmann::json::parse(f.server.requests().at(1).body)["messages"];
    QCOMPARE(second.size(), std::size_t(3)); // the prompt, the bad answer, the correction
    QVERIFY(second[2]["content"].get<std::string>().find("the answer is not JSON") !=
            std::string::npos);
    // Bad twice: no judgement at all (neither yes nor no), with the reason spelled out; the
    // loop ends the run on it before anything else moves.
    f.server.push(answer("{}"));
    f.server.push(answer(R"({"verdict": "maybe"})"));
    try {
        v.validate(in);
        QFAIL("a validator that could not judge gave a verdict");
    } catch (const std::runtime_error& e) {
        const QString what = QString::fromUtf8(e.what());
        QVERIFY2(what.contains("could not judge OPEN drawer_blue") &&
                     what.contains("answered badly twice") && what.contains("verdict"),
                 e.what());
    }
}

void TestVlmModules::plannerGoodPlan() {
    Fixture f;
    f.server.push(answer(kGoodPlan));
    VlmPlanner p(f.session);
    const PlannerOutput out =
        p.plan({drawers(), "Put the banana into the blue drawer.", "", {}, {}, {}, {}, {}});
    QCOMPARE(out.plan.complete->steps.size(), std::size_t(6));
    QVERIFY(verifyPlan(drawers(), "", out.plan).empty());
    QCOMPARE(f.server.requests().size(), std::size_t(1)); // valid: no self-reflection round
    QVERIFY(userPrompt(f.server.requests()[0]).find("Goal: Put the banana into the blue drawer.") !=
            std::string::npos);
}

void TestVlmModules::plannerUnknownIdAskedAgain() {
    Fixture f;
    std::string wrong = kGoodPlan;
    wrong.replace(wrong.find("\"banana\", \"target\": null"), 8, "\"apple\"");
    f.server.push(answer(wrong));
    f.server.push(answer(kGoodPlan));
    VlmPlanner p(f.session);
    p.plan({drawers(), "goal", "", {}, {}, {}, {}, {}});
    const auto second = nlohmann::json::parse(f.server.requests().at(1).body)["messages"];
    QVERIFY2(second[2]["content"].get<std::string>().find(
                 "names \"apple\", which is not in the scene graph") != std::string::npos,
             second.dump().c_str());
}

void TestVlmModules::plannerSelfReflectionFixesTheVerifiersFindings() {
    Fixture f;
    // The paper's figure 4 before self-reflection: no obstacle handling, no GRASP before PLACE.
    f.server.push(answer(R"({"reasoning": "r", "missing_information": false, "explore": null,
      "complete": {"sub_goal": "g", "steps": [
        {"primitive": "OPEN", "object": "drawer_blue", "target": null, "relation": null},
        {"primitive": "PLACE", "object": "banana", "target": "drawer_blue", "relation": "in"},
        {"primitive": "CLOSE", "object": "drawer_blue", "target": null, "relation": null}]},
      "impossible": null})"));
    f.server.push(answer(kGoodPlan));
    VlmPlanner p(f.session);
    const PlannerOutput out = p.plan({drawers(), "goal", "", {}, {}, {}, {}, {}});
    QVERIFY(verifyPlan(drawers(), "", out.plan).empty());
    const auto requests = f.server.requests();
    QCOMPARE(requests.size(), std::size_t(2));
    const std::string reflection = userPrompt(requests[1]);
    QVERIFY(reflection.find("self-reflection") != std::string::npos);
    QVERIFY2(reflection.find("cup is in front of drawer_blue") != std::string::npos,
             reflection.c_str());
    QVERIFY(reflection.find("the gripper is empty at this point") != std::string::npos);
    QCOMPARE(f.session.calls()[1].module, std::string("reflection"));
}

void TestVlmModules::plannerErrorsReachTheOperator() {
    Fixture f;
    for (int i = 0; i < 2; ++i) {
        f.server.push(answer(R"({"reasoning": "r", "explore": "open the drawers"})"));
    }
    VlmPlanner p(f.session);
    try {
        p.plan({drawers(), "goal", "", {}, {}, {}, {}, {}});
        QFAIL("a malformed plan was accepted");
    } catch (const std::runtime_error& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains("answered badly twice") &&
                     QString::fromUtf8(e.what()).contains("explore: expected an object"),
                 e.what());
    }
    f.server.push({500, R"({"error": {"message": "boom"}})", {}, 0, false});
    EndpointConfig once = f.config;
    once.maxAttempts = 1;
    ChatClient client(once);
    VlmSession session(client, f.prompts);
    VlmPlanner q(session);
    try {
        q.plan({drawers(), "goal", "", {}, {}, {}, {}, {}});
        QFAIL("a failed call returned a plan");
    } catch (const std::runtime_error& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains("HTTP 500: boom"), e.what());
    }
}

void TestVlmModules::promptOverridesAndLiveReload() {
    QTemporaryDir user;
    PromptLibrary lib(EVLM_SOURCE_DIR "/prompts", user.path().toStdString());
    const PromptTemplate builtIn = lib.get("validator");
    QVERIFY(builtIn.source.find("/prompts/validator.txt") != std::string::npos);
    QVERIFY(!builtIn.schema.is_null());
    const auto names = PromptLibrary::placeholders(builtIn.text);
    QVERIFY(std::find(names.begin(), names.end(), "graph_before") != names.end());
    { std::ofstream(user.filePath("validator.txt").toStdString()) << "Judge {{step}} briefly."; }
    const PromptTemplate edited = lib.get("validator");
    QCOMPARE(edited.text, std::string("Judge {{step}} briefly."));
    QVERIFY(edited.hash != builtIn.hash);
    QVERIFY(edited.schema == builtIn.schema); // the schema still comes from prompts/
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    { std::ofstream(user.filePath("validator.txt").toStdString()) << "Judge {{step}} carefully."; }
    QCOMPARE(lib.get("validator").text, std::string("Judge {{step}} carefully."));
    QCOMPARE(PromptLibrary::render("Judge {{step}}.", {{"step", "GRASP cup"}}),
             std::string("Judge GRASP cup."));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, PromptLibrary::render("{{nope}}", {}));
    QVERIFY_THROWS_EXCEPTION(std::runtime_error, lib.get("no_such_module"));
}

QTEST_GUILESS_MAIN(TestVlmModules)
#include "tst_vlmmodules.moc"
