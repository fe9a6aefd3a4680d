// The VLM backends in the closed loop on the simulated world, against a scripted server on
// 127.0.0.1 that plays the model: VLM perception (the annotated image and the detections'
// summary in, the graph out; bad answers asked again, then the run ends before anything moves)
// and the paper's baselines as planner modes, VILA-like and ReplanVLM-like.

#include "engine/knowledgebase.h"
#include "engine/loopworker.h"
#include "engine/modulestack.h"
#include "engine/offline/geometricperception.h"
#include "engine/vlm/chatclient.h"
#include "engine/vlm/vlmperception.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "tests/httpserver.h"
#include "tests/queuedspy.h"
#include "tests/simsupport.h"
#include "tests/testsupport.h"

#include <QByteArray>
#include <QElapsedTimer>
#include <QTest>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <deque>
#include <mutex>

using namespace evlm;
using namespace evlm::sim;
using evlm::test::HttpRequest;
using evlm::test::HttpResponse;
using evlm::test::HttpServer;

namespace {

HttpResponse answer(const nlohmann::json& content) {
    return {200,
            nlohmann::json{
                {"choices", {{{"message", {{"role", "assistant"}, {"content", content.dump()}}}}}},
                {"usage", {{"prompt_tokens", 1200}, {"completion_tokens", 150}}}}
                .dump(),
            {},
            0,
            false};
}

std::string schemaOf(const HttpRequest& r) {
    const auto j = nlohmann::json::parse(r.body);
    return j["response_format"]["json_schema"]["name"].get<std::string>();
}

nlohmann::json userContent(const HttpRequest& r) {
    return nlohmann::json::parse(r.body)["messages"][0]["content"];
}

std::string promptText(const HttpRequest& r) {
    for (const auto& part : userContent(r)) {
        if (part["type"] == "text") {
            return part["text"].get<std::string>();
        }
    }
    return {};
}

/// The graph as a perception answer, to the schema in prompts/perception.schema.json.
nlohmann::json perceptionAnswer(const SceneGraph& g) {
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& n : g.nodes) {
        objects.push_back({{"id", n.id},
                           {"category", n.category},
                           {"color", n.color},
                           {"state", n.state ? nlohmann::json(std::string(nameOf(*n.state)))
                                             : nlohmann::json(nullptr)},
                           {"attributes", nlohmann::json::array()}});
    }
    nlohmann::json relations = nlohmann::json::array();
    for (const auto& e : g.edges) {
        relations.push_back(
            {{"from", e.from}, {"relation", std::string(nameOf(e.relation))}, {"to", e.to}});
    }
    return {{"objects", objects}, {"relations", relations}};
}

nlohmann::json step(const std::string& text) {
    const Action a = parseAction(text);
    nlohmann::json j = a;
    return j;
}

/// A model that sees what geometry sees: before each VLM perception call, the same frame goes
/// through a geometric perception of its own, whose graph becomes the answer.
class Oracle : public ScenePerception {
public:
    explicit Oracle(ScenePerception& inner)
        : m_inner(inner)
        , m_geometry(KnowledgeBase::builtIn()) {}
    SceneGraph perceive(const Frame& f, const std::vector<Detection>& d,
                        const std::string& goal) override {
        {
            std::lock_guard lock(mutex);
            expected = m_geometry.perceive(f, d, goal);
        }
        return m_inner.perceive(f, d, goal);
    }
    std::mutex mutex;
    SceneGraph expected;

private:
    ScenePerception& m_inner;
    GeometricPerception m_geometry;
};

/// Counts primitives, and fails the n-th one as a slipping grasp would.
class CountingRobot : public test::ForwardingRobot {
public:
    CountingRobot(Robot& inner, int failAt = 0)
        : ForwardingRobot(inner)
        , m_failAt(failAt) {}
    PrimitiveResult execute(const PrimitiveRequest& r) override {
        if (++executed == m_failAt) {
            return {PrimitiveOutcome::Failed, "the object slipped from the gripper", 0, false};
        }
        return m_inner.execute(r);
    }
    int executed = 0;

private:
    int m_failAt;
};

struct Rig {
    explicit Rig(const std::string& name, BackendChoice choice, int failAt = 0)
        : scene(test::shippedScene(name))
        , arm(scene.world, test::armModel(), noFailures())
        , robot(arm, failAt)
        , camera(scene.world, {}, test::sharedRenderer())
        , detector(camera)
        , modules(choice, KnowledgeBase::builtIn(), {{scene.goal, scene.formalGoal}}, &client,
                  &prompts) {}
    static SimulatedArmOptions noFailures() {
        SimulatedArmOptions o;
        o.graspFailureRate = 0;
        o.openFailureRate = 0;
        return o;
    }
    RunResult run(Oracle* oracle = nullptr) {
        LoopParts parts{&camera, &detector, nullptr, nullptr, nullptr, &robot, nullptr, {}};
        modules.fill(parts);
        if (oracle) {
            parts.perception = oracle;
        }
        LoopConfig config;
        config.maxSteps = 20;
        modules.adjust(config);
        TaskLoop loop(parts, config);
        return loop.run(scene.goal);
    }
    HttpServer server;
    vlm::ChatClient client{[this] {
        vlm::EndpointConfig c;
        c.baseUrl = server.baseUrl();
        c.apiKey = "sk-test";
        c.backoffBaseSeconds = 0.01;
        return c;
    }()};
    vlm::PromptLibrary prompts{EVLM_SOURCE_DIR "/prompts"};
    Scene scene;
    SimulatedArm arm;
    CountingRobot robot;
    SimulatedCamera camera;
    SimulatedDetector detector;
    ModuleStack modules;
};

BackendChoice perceptionOnly() {
    return {PerceptionBackend::Vlm, PlannerBackend::Offline, ValidatorBackend::Offline};
}

} // namespace

class TestVlmLoop : public QObject {
    Q_OBJECT

private slots:
    void perceptionSeesTheAnnotatedImage();
    void perceptionRefusesInventedAndMissingObjects();
    void perceptionFailureStopsBeforeAnythingMoves();
    void vlmPerceptionReachesTheGoal();
    void vilaReplansAfterEveryStep();
    void replanVlmChecksAtTheEndAndReplans();
    void baselinesRefuseUnknownObjects();
    void workerStopCancelsTheCallInFlight();
    void aValidatorThatFailsStopsTheRun();
    void aPlanToGraspFurnitureNeverReachesTheArm();
};

void TestVlmLoop::perceptionSeesTheAnnotatedImage() {
    Rig rig("task5_fruit_drawer", perceptionOnly());
    const Frame frame = rig.camera.capture();
    const auto detections = rig.detector.detect(frame);
    const SceneGraph measured =
        GeometricPerception(KnowledgeBase::builtIn()).perceive(frame, detections, "");
    rig.server.push(answer(perceptionAnswer(measured)));
    vlm::VlmPerception p(*rig.modules.session(), KnowledgeBase::builtIn());
    const SceneGraph g = p.perceive(frame, detections, rig.scene.goal);
    QVERIFY(g == measured);

    const auto requests = rig.server.requests();
    QCOMPARE(requests.size(), std::size_t(1));
    QCOMPARE(schemaOf(requests[0]), std::string("perception"));
    const std::string prompt = promptText(requests[0]);
    QVERIFY(prompt.find("Goal: " + rig.scene.goal) != std::string::npos);
    QVERIFY2(prompt.find("- drawer_blue: detected as \"drawer\"") != std::string::npos,
             prompt.c_str());
    // The image part: a PNG of the camera's size, with the detections drawn over it.
    std::string url;
    for (const auto& part : userContent(requests[0])) {
        if (part["type"] == "image_url") {
            url = part["image_url"]["url"].get<std::string>();
        }
    }
    const std::string prefix = "data:image/png;base64,";
    QVERIFY(url.rfind(prefix, 0) == 0);
    const QByteArray png =
        QByteArray::fromBase64(QByteArray::fromStdString(url.substr(prefix.size())));
    const cv::Mat image =
        cv::imdecode(std::vector<unsigned char>(png.begin(), png.end()), cv::IMREAD_COLOR);
    QCOMPARE(image.cols, frame.rgb.cols);
    QCOMPARE(image.rows, frame.rgb.rows);
    cv::Mat bgr;
    cv::cvtColor(frame.rgb, bgr, cv::COLOR_RGB2BGR);
    QVERIFY2(cv::norm(image, bgr, cv::NORM_L1) > 1000.0, "the annotations are missing");
}

void TestVlmLoop::perceptionRefusesInventedAndMissingObjects() {
    Rig rig("task5_fruit_drawer", perceptionOnly());
    const Frame frame = rig.camera.capture();
    const auto detections = rig.detector.detect(frame);
    const SceneGraph measured =
        GeometricPerception(KnowledgeBase::builtIn()).perceive(frame, detections, "");
    nlohmann::json invented = perceptionAnswer(measured);
    invented["objects"][0]["id"] = "spoon";
    rig.server.push(answer(invented));
    rig.server.push(answer(perceptionAnswer(measured)));
    vlm::VlmPerception p(*rig.modules.session(), KnowledgeBase::builtIn());
    QVERIFY(p.perceive(frame, detections, rig.scene.goal) == measured);
    const auto second = nlohmann::json::parse(rig.server.requests().at(1).body)["messages"];
    QVERIFY2(second.dump().find("names \\\"spoon\\\", which is not one of the detected objects") !=
                 std::string::npos,
             second.dump().c_str());

    // Read directly: an object left out, a relation misspelt, an object related to itself.
    SceneGraph out;
    nlohmann::json missing = perceptionAnswer(measured);
    missing["objects"].erase(missing["objects"].begin());
    QVERIFY(vlm::readPerceptionAnswer(missing.dump(), measured, out).find("is missing from") !=
            std::string::npos);
    nlohmann::json badRelation = perceptionAnswer(measured);
    badRelation["relations"][0]["relation"] = "under";
    QVERIFY(vlm::readPerceptionAnswer(badRelation.dump(), measured, out)
                .find("has the relation \"under\"") != std::string::npos);
    nlohmann::json self = perceptionAnswer(measured);
    self["relations"][0]["to"] = self["relations"][0]["from"];
    QVERIFY(vlm::readPerceptionAnswer(self.dump(), measured, out).find("to itself") !=
            std::string::npos);
    QVERIFY(!vlm::readPerceptionAnswer("[]", measured, out).empty());
}

void TestVlmLoop::perceptionFailureStopsBeforeAnythingMoves() {
    Rig rig("task2_bread_plate", perceptionOnly());
    rig.server.push(answer({{"objects", nlohmann::json::array()}, {"relations", {}}}));
    rig.server.push(answer({{"objects", nlohmann::json::array()}, {"relations", {}}}));
    const RunResult r = rig.run();
    QCOMPARE(r.outcome, RunOutcome::PerceptionError);
    QVERIFY2(r.message.find("answered badly twice") != std::string::npos, r.message.c_str());
    QCOMPARE(rig.robot.executed, 0);
    QCOMPARE(r.plannerCalls, 0);
}

void TestVlmLoop::vlmPerceptionReachesTheGoal() {
    Rig rig("task5_fruit_drawer", perceptionOnly());
    ScenePerception* vlmPerception = nullptr;
    {
        LoopParts parts;
        rig.modules.fill(parts);
        vlmPerception = parts.perception;
    }
    Oracle oracle(*vlmPerception);
    rig.server.setResponder([&](const HttpRequest& req) {
        std::lock_guard lock(oracle.mutex);
        return schemaOf(req) == "perception"
                   ? answer(perceptionAnswer(oracle.expected))
                   : HttpResponse{400, R"({"error": {"message": "unexpected"}})", {}, 0, false};
    });
    const RunResult r = rig.run(&oracle);
    QVERIFY2(r.outcome == RunOutcome::Success, r.message.c_str());
    QVERIFY(rig.scene.goalReached());
    QCOMPARE(r.steps, 8);
    QCOMPARE(rig.server.requests().size(), static_cast<std::size_t>(r.perceptionCalls));
    const auto& calls = rig.modules.session()->calls();
    QCOMPARE(calls.size(), static_cast<std::size_t>(r.perceptionCalls));
    QCOMPARE(calls.front().usage.prompt, 1200);
}

void TestVlmLoop::vilaReplansAfterEveryStep() {
    Rig rig("task2_bread_plate",
            {PerceptionBackend::Offline, PlannerBackend::Vila, ValidatorBackend::Vlm});
    const std::vector<std::string> solution = {"GRASP eggplant", "PLACE eggplant on table",
                                               "GRASP bread", "PLACE bread on plate"};
    std::size_t call = 0;
    rig.server.setResponder([&](const HttpRequest& req) {
        if (schemaOf(req) != "vila") {
            return HttpResponse{400, R"({"error": {"message": "unexpected"}})", {}, 0, false};
        }
        nlohmann::json steps = nlohmann::json::array();
        for (std::size_t i = call; i < solution.size(); ++i) {
            steps.push_back(step(solution[i]));
        }
        const bool done = call++ >= solution.size();
        return answer({{"reasoning", "from the image"}, {"done", done}, {"steps", steps}});
    });
    const RunResult r = rig.run();
    QVERIFY2(r.outcome == RunOutcome::Success, r.message.c_str());
    QVERIFY(rig.scene.goalReached());
    QCOMPARE(r.steps, 4);
    QCOMPARE(r.plannerCalls, 5);   // after every step, with a new image
    QCOMPARE(r.validatorCalls, 0); // VILA has no validator, whatever the choice says
    const auto requests = rig.server.requests();
    QCOMPARE(requests.size(), std::size_t(5));
    for (const auto& req : requests) {
        QVERIFY(userContent(req).size() == 2); // the text and the annotated image
        QVERIFY(promptText(req).find("\"from\"") == std::string::npos); // no graph
    }
    QVERIFY2(promptText(requests[2])
                     .find("Steps executed so far: GRASP eggplant; PLACE eggplant on "
                           "table") != std::string::npos,
             promptText(requests[2]).c_str());
}

void TestVlmLoop::replanVlmChecksAtTheEndAndReplans() {
    // GRASP bread slips; ReplanVLM does not notice until its whole plan has run.
    Rig rig("task2_bread_plate",
            {PerceptionBackend::Offline, PlannerBackend::ReplanVlm, ValidatorBackend::Offline}, 3);
    std::deque<nlohmann::json> script = {
        {{"reasoning", "clear the plate, then the bread"},
         {"goal_reached", false},
         {"steps",
          {step("GRASP eggplant"), step("PLACE eggplant on table"), step("GRASP bread"),
           step("PLACE bread on plate")}}},
        {{"reasoning", "the bread is still on the table"},
         {"goal_reached", false},
         {"steps", {step("GRASP bread"), step("PLACE bread on plate")}}},
        {{"reasoning", "only bread on the plate"},
         {"goal_reached", true},
         {"steps", nlohmann::json::array()}}};
    for (auto& s : script) {
        rig.server.push(answer(s));
    }
    const RunResult r = rig.run();
    QVERIFY2(r.outcome == RunOutcome::Success, r.message.c_str());
    QVERIFY(rig.scene.goalReached());
    QCOMPARE(r.plannerCalls, 3);
    QCOMPARE(r.validatorCalls, 0);
    // The PLACE after the slipped GRASP would place with an empty gripper: the plan verifier
    // refuses it before it reaches the arm, baseline or not (it is no step the arm ran).
    QCOMPARE(r.steps, 5);
    QCOMPARE(rig.robot.executed, 5);
    const auto refused = std::find_if(r.history.begin(), r.history.end(), [](const StepRecord& h) {
        return h.decision == StepDecision::Refused;
    });
    QVERIFY(refused != r.history.end());
    QCOMPARE(toText(refused->step), std::string("PLACE bread on plate"));
    QVERIFY2(refused->result.message.find("the gripper is empty") != std::string::npos,
             refused->result.message.c_str());
    const auto requests = rig.server.requests();
    QVERIFY2(promptText(requests[1])
                     .find("The previous plan, executed to its end: GRASP "
                           "eggplant; PLACE eggplant on table; GRASP bread; PLACE "
                           "bread on plate") != std::string::npos,
             promptText(requests[1]).c_str());
}

void TestVlmLoop::baselinesRefuseUnknownObjects() {
    Rig rig("task2_bread_plate",
            {PerceptionBackend::Offline, PlannerBackend::Vila, ValidatorBackend::Offline});
    const nlohmann::json bad = {
        {"reasoning", "x"}, {"done", false}, {"steps", {step("GRASP croissant")}}};
    rig.server.push(answer(bad));
    rig.server.push(answer(bad));
    const RunResult r = rig.run();
    QCOMPARE(r.outcome, RunOutcome::PlannerError);
    QVERIFY2(r.message.find("\"croissant\", which is not one of the detected objects") !=
                 std::string::npos,
             r.message.c_str());
    QCOMPARE(rig.robot.executed, 0);
}

QTEST_GUILESS_MAIN(TestVlmLoop)
void TestVlmLoop::workerStopCancelsTheCallInFlight() {
    // The planner's endpoint takes 30 s to answer. The worker's own stop() (not the console's
    // separate cancel) ends the run within a second, stopped, with nothing moved.
    Rig rig("task5_fruit_drawer",
            {PerceptionBackend::Offline, PlannerBackend::Vlm, ValidatorBackend::Offline});
    rig.server.setResponder([](const evlm::test::HttpRequest&) {
        HttpResponse r = answer(
            nlohmann::json::parse(R"({"reasoning": "", "explore": null, "complete": null})"));
        r.delayMs = 30000;
        return r;
    });
    LoopParts parts{&rig.camera, &rig.detector, nullptr, nullptr, nullptr, &rig.robot, nullptr, {}};
    rig.modules.fill(parts);
    LoopConfig config;
    rig.modules.adjust(config);
    LoopWorker worker(parts, config);
    std::atomic<bool> asked{false};
    rig.modules.session()->setCallStartObserver([&](const std::string&) { asked = true; });
    QueuedSpy finished(&worker, &LoopWorker::finished);
    QVERIFY(worker.start(QString::fromStdString(rig.scene.goal)));
    QTRY_VERIFY_WITH_TIMEOUT(asked.load(), 10000);
    QTest::qWait(100); // the request is on the wire
    QElapsedTimer clock;
    clock.start();
    worker.stop();
    QVERIFY(worker.wait(5000));
    const qint64 ms = clock.elapsed();
    QTRY_COMPARE(finished.count(), 1);
    const auto result = finished.at(0).at(0).value<RunResult>();
    QCOMPARE(result.outcome, RunOutcome::Stopped);
    QCOMPARE(rig.robot.executed, 0);
    QVERIFY2(ms < 5000, qPrintable(QString::number(ms))); // not the 30 s of the answer
}

void TestVlmLoop::aValidatorThatFailsStopsTheRun() {
    // Issue 11: with a validator endpoint answering 401 on every call, ten primitives ran and
    // the run was called a success. An error is no verdict: the first step is recorded as it
    // ran, and nothing moves after it.
    Rig rig("task2_bread_plate",
            {PerceptionBackend::Offline, PlannerBackend::Offline, ValidatorBackend::Vlm});
    rig.server.setResponder([](const evlm::test::HttpRequest&) {
        return HttpResponse{
            401,
            R"({"error": {"message": "Incorrect API key", "type": "invalid_request_error"}})",
            {},
            0,
            false};
    });
    const RunResult r = rig.run();
    QCOMPARE(r.outcome, RunOutcome::ValidatorError);
    QCOMPARE(r.steps, 1);
    QCOMPARE(rig.robot.executed, 1);
    QCOMPARE(r.history.size(), std::size_t(1));
    QVERIFY(!r.history[0].feedback); // no verdict was made up
    QVERIFY2(r.message.find("could not judge GRASP eggplant") != std::string::npos &&
                 r.message.find("401") != std::string::npos,
             r.message.c_str());
    QVERIFY(r.message.find("sk-test") == std::string::npos);
}

void TestVlmLoop::aPlanToGraspFurnitureNeverReachesTheArm() {
    // Issue 11: "GRASP table" reached the simulated arm with the VLM planner and the verifier
    // on. The model insists (self-reflection cannot talk it out of it): the run ends as a
    // planner error and the arm never moves.
    Rig rig("task2_bread_plate",
            {PerceptionBackend::Offline, PlannerBackend::Vlm, ValidatorBackend::Offline});
    rig.server.setResponder([](const evlm::test::HttpRequest&) {
        return answer(
            nlohmann::json{{"reasoning", "move the table out of the way"},
                           {"missing_information", false},
                           {"explore", nullptr},
                           {"complete",
                            {{"sub_goal", "the table moved"},
                             {"steps", {step("GRASP table"), step("PLACE table on plate")}}}}});
    });
    const auto joints = rig.arm.state().joints;
    const RunResult r = rig.run();
    QCOMPARE(r.outcome, RunOutcome::PlannerError);
    QCOMPARE(rig.robot.executed, 0);
    QVERIFY(rig.arm.state().joints == joints);
    QVERIFY2(r.message.find("cannot pick up") != std::string::npos, r.message.c_str());
}

#include "tst_vlmloop.moc"
