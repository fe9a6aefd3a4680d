// The detector clients against servers played on 127.0.0.1: a GroundedSAM2-style server,
// Roboflow Inference (Grounding DINO + SAM 2) and VLM grounding (Qwen2.5-VL, Qwen2-VL), with
// good answers and every way an answer goes wrong; COCO RLE against masks worked out by hand;
// masks from box and depth; the prompt built from the goal; and the closed loop on paper
// task 5 through the detection server stand-in, to the goal.

#include "engine/http.h"
#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "engine/offline/graphvalidator.h"
#include "engine/offline/symbolicplanner.h"
#include "engine/taskloop.h"
#include "robot/detect/detections.h"
#include "robot/detect/detectorclients.h"
#include "robot/detect/detectserver.h"
#include "robot/detect/scenedetector.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "tests/httpserver.h"
#include "tests/simsupport.h"

#include <QByteArray>
#include <QTest>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <mutex>

using namespace evlm;
using namespace evlm::detect;
using nlohmann::json;

namespace {

/// A frame with a table plane at 1 m and a box-shaped object at 0.8 m in front of it.
Frame syntheticFrame() {
    Frame f;
    f.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
    f.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(1.0f));
    f.rgb(cv::Rect(200, 150, 100, 80)).setTo(cv::Scalar(230, 200, 20));
    f.depth(cv::Rect(200, 150, 100, 80)).setTo(0.8f);
    f.sequence = 7;
    return f;
}

cv::Mat rectMask(cv::Rect r, cv::Size size = {640, 480}) {
    cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
    m(r).setTo(255);
    return m;
}

json annotation(const std::string& label, cv::Rect r, double score, const cv::Mat& mask) {
    return {{"class_name", label},
            {"bbox", {r.x, r.y, r.x + r.width, r.y + r.height}},
            {"score", score},
            {"segmentation", encodeCocoRle(mask)}};
}

DetectorSettings settingsFor(const std::string& kind, const std::string& url) {
    DetectorSettings s;
    s.kind = kind;
    s.url = url;
    s.timeoutSeconds = 2.0;
    s.connectTimeoutSeconds = 1.0;
    return s;
}

std::string serverUrl(const test::HttpServer& server, const std::string& path) {
    return "http://127.0.0.1:" + std::to_string(server.port()) + path;
}

cv::Mat decodedImage(const std::string& base64) {
    const QByteArray bytes = QByteArray::fromBase64(QByteArray::fromStdString(base64));
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    return cv::imdecode(raw, cv::IMREAD_COLOR);
}

std::string messageOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const DetectorError& e) {
        return e.what();
    }
    return "(no DetectorError)";
}

} // namespace

class TestDetectors : public QObject {
    Q_OBJECT

private slots:
    void cocoRleAgainstAMaskWorkedOutByHand();
    void cocoRleRoundTripsAndRefusesBrokenCounts();
    void thePromptPutsTheGoalFirstAndEndsWithTheParts();
    void labelsAreMappedOntoThePhrasesAsked();
    void masksFromBoxAndDepthFollowTheObject();
    void groundedSamAnswerIsCheckedAndCompleted();
    void stackedObjectsAreNotDuplicates();
    void groundedSamFailuresNameTheServersAnswer_data();
    void groundedSamFailuresNameTheServersAnswer();
    void roboflowBoxesThenSam2Polygons();
    void vlmGroundingInBothCoordinateConventions();
    void qwenResizeIsMultiplesOf28();
    void theServerRefusesBadRequestsAndStrangeImages();
    void theLoopReachesTask5ThroughTheDetectionServer();
    void aFailingDetectorEndsTheRunBeforeAnythingMoves();
};

void TestDetectors::cocoRleAgainstAMaskWorkedOutByHand() {
    // 3 rows, 4 columns:      column-major: 000 110 100 001
    //   0 1 1 0               runs: 3 zeros, 2 ones, 1 zero, 1 one, 4 zeros, 1 one
    //   0 1 0 0               compressed: 3, 2, 1, then differences to the run two before:
    //   0 0 0 1               1-2 = -1 -> 'O' (31+48), 4-1 = 3 -> '3', 1-1 = 0 -> '0'
    cv::Mat expected = (cv::Mat_<std::uint8_t>(3, 4) << 0, 255, 255, 0, 0, 255, 0, 0, 0, 0, 0, 255);
    const json compressed = {{"size", {3, 4}}, {"counts", "321O30"}};
    const cv::Mat decoded = decodeCocoRle(compressed);
    QCOMPARE(decoded.rows, 3);
    QCOMPARE(decoded.cols, 4);
    QCOMPARE(cv::countNonZero(decoded != expected), 0);
    const json uncompressed = {{"size", {3, 4}}, {"counts", {3, 2, 1, 1, 4, 1}}};
    QCOMPARE(cv::countNonZero(decodeCocoRle(uncompressed) != expected), 0);
    QCOMPARE(encodeCocoRle(expected)["counts"].get<std::string>(), std::string("321O30"));
}

void TestDetectors::cocoRleRoundTripsAndRefusesBrokenCounts() {
    cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
    cv::circle(mask, {320, 240}, 90, cv::Scalar(255), cv::FILLED);
    cv::rectangle(mask, cv::Rect(10, 400, 600, 30), cv::Scalar(255), cv::FILLED);
    const cv::Mat back = decodeCocoRle(encodeCocoRle(mask));
    QCOMPARE(cv::countNonZero(back != mask), 0);
    QCOMPARE(cv::countNonZero(decodeCocoRle(encodeCocoRle(cv::Mat::zeros(5, 7, CV_8UC1)))), 0);

    const auto refused = [](const json& seg) {
        return messageOf([&] { decodeCocoRle(seg); });
    };
    QVERIFY(refused({{"size", {3, 4}}, {"counts", "321O3"}}).find("covers 11 pixels") !=
            std::string::npos);
    QVERIFY(refused({{"size", {3, 4}}, {"counts", "32~"}}).find("alphabet") != std::string::npos);
    QVERIFY(refused({{"size", {3}}, {"counts", "0"}}).find("size") != std::string::npos);
    QVERIFY(refused({{"size", {0, 4}}, {"counts", ""}}).find("no image size") != std::string::npos);
    QVERIFY(refused({{"size", {3, 4}}, {"counts", {3, -2, 11}}}).find("negative") !=
            std::string::npos);
    QVERIFY(refused({{"size", {3, 4}}, {"counts", "3_"}}).find("ends inside") != std::string::npos);
    QVERIFY(refused(json::array()).find("not an object") != std::string::npos);
}

void TestDetectors::thePromptPutsTheGoalFirstAndEndsWithTheParts() {
    const KnowledgeBase& kb = KnowledgeBase::builtIn();
    const DetectorPrompt p =
        detectorPrompt("Put the fruits into the drawer containing only fruits", kb);
    // Every fruit of the knowledge base and the drawer come first.
    const auto at = [&](const std::string& phrase) {
        return std::find(p.phrases.begin(), p.phrases.end(), phrase) - p.phrases.begin();
    };
    const std::ptrdiff_t furnitureStart = at("basket");
    for (const char* fruit : {"apple", "banana", "orange", "pear", "peach", "drawer"}) {
        QVERIFY2(at(fruit) < furnitureStart, fruit);
    }
    QVERIFY(at("pepsi can") < static_cast<std::ptrdiff_t>(p.phrases.size())); // everything else
    QCOMPARE(p.phrases[p.phrases.size() - 2], std::string("handle"));
    QCOMPARE(p.phrases.back(), std::string("door"));
    QVERIFY(p.text().ends_with("handle. door."));
    // A cut list keeps the goal's phrases and the parts.
    const DetectorPrompt cut = detectorPrompt("Put the pepsi can into the fridge", kb, 8);
    QCOMPARE(cut.phrases.size(), std::size_t{8});
    QCOMPARE(cut.phrases[0], std::string("fridge"));
    QVERIFY(std::find(cut.phrases.begin(), cut.phrases.end(), "pepsi can") != cut.phrases.end());
    QCOMPARE(cut.phrases.back(), std::string("door"));
}

void TestDetectors::labelsAreMappedOntoThePhrasesAsked() {
    DetectorPrompt p;
    p.phrases = {"water bottle", "banana", "drawer", "pepsi can", "coke can", "handle"};
    QCOMPARE(p.phraseFor("banana"), std::string("banana"));
    QCOMPARE(p.phraseFor("Bananas"), std::string("banana"));
    QCOMPARE(p.phraseFor("bottle"), std::string("water bottle")); // a part of one phrase
    QCOMPARE(p.phraseFor("water_bottle"), std::string("water bottle"));
    QCOMPARE(p.phraseFor("can"), std::string());   // a part of two: it stands for neither
    QCOMPARE(p.phraseFor("chair"), std::string()); // not asked for
    QCOMPARE(p.phraseFor(""), std::string());
}

void TestDetectors::masksFromBoxAndDepthFollowTheObject() {
    const Frame f = syntheticFrame();
    // A box a little larger than the object: the table around it is left out.
    const cv::Mat mask = maskFromBox(f, cv::Rect(190, 140, 120, 100));
    const cv::Mat truth = rectMask(cv::Rect(200, 150, 100, 80));
    const double inter = cv::countNonZero(mask & truth);
    const double uni = cv::countNonZero(mask | truth);
    QVERIFY2(inter / uni > 0.95, qPrintable(QString::number(inter / uni)));
    // Without depth the box is the mask.
    Frame flat = f;
    flat.depth.release();
    QCOMPARE(cv::countNonZero(maskFromBox(flat, cv::Rect(190, 140, 120, 100))), 120 * 100);
    // A box reaching outside the image is cut to it.
    QCOMPARE(cv::countNonZero(maskFromBox(flat, cv::Rect(600, 440, 100, 100))), 40 * 40);
}

void TestDetectors::groundedSamAnswerIsCheckedAndCompleted() {
    test::HttpServer server;
    const cv::Rect drawer(100, 200, 200, 100), handle(180, 240, 40, 12), banana(400, 100, 80, 40);
    json annotations = json::array();
    annotations.push_back(annotation("drawer", drawer, 0.9, rectMask(drawer)));
    annotations.push_back(annotation("handle", handle, 0.6, rectMask(handle)));
    annotations.push_back(annotation("banana", banana, 0.8, rectMask(banana)));
    // The same banana under a second label, worse scored: suppressed whatever its label.
    annotations.push_back(annotation("apple", banana, 0.5, rectMask(banana)));
    annotations.push_back(annotation("giraffe", cv::Rect(10, 10, 50, 50), 0.9,
                                     rectMask(cv::Rect(10, 10, 50, 50)))); // not asked for
    annotations.push_back(annotation("orange", cv::Rect(300, 50, 40, 40), 0.2,
                                     rectMask(cv::Rect(300, 50, 40, 40)))); // below threshold
    // A box past the image's edge, clamped; its mask comes from box and depth.
    annotations.push_back({{"class_name", "cup"}, {"bbox", {600, 420, 700, 520}}, {"score", 0.7}});
    server.push(
        {200, json{{"annotations", annotations}, {"box_format", "xyxy"}}.dump(), {}, 0, false});

    GroundedSamDetector detector(settingsFor("groundedsam2", serverUrl(server, "/detect")));
    detector.setGoal("Put the banana into the drawer");
    const Frame frame = syntheticFrame();
    const std::vector<Detection> found = detector.detect(frame);

    const auto requests = server.requests();
    QCOMPARE(requests.size(), std::size_t{1});
    QCOMPARE(requests[0].method, std::string("POST"));
    QCOMPARE(requests[0].path, std::string("/detect"));
    const json sent = json::parse(requests[0].body);
    QVERIFY(sent["text_prompt"].get<std::string>().rfind("banana. drawer.", 0) == 0);
    QCOMPARE(sent["box_threshold"].get<double>(), 0.35);
    QCOMPARE(sent["text_threshold"].get<double>(), 0.25);
    const cv::Mat image = decodedImage(sent["image"].get<std::string>());
    QCOMPARE(image.cols, 640);
    QCOMPARE(image.rows, 480);
    cv::Mat rgb;
    cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
    QCOMPARE(cv::norm(rgb, frame.rgb, cv::NORM_L1), 0.0); // the image, lossless

    QCOMPARE(found.size(), std::size_t{3});
    QCOMPARE(found[0].label, std::string("drawer"));
    QCOMPARE(found[1].label, std::string("banana"));
    QCOMPARE(found[2].label, std::string("cup"));
    QCOMPARE(found[0].mask.size(), frame.rgb.size());
    QCOMPARE(cv::countNonZero(found[0].mask), drawer.area()); // the handle within it
    QCOMPARE(found[2].box.x + found[2].box.width, 640);
    QCOMPARE(found[2].box.y + found[2].box.height, 480);
    const DetectorExchange last = detector.lastExchange();
    QCOMPARE(last.detections.size(), std::size_t{3});
    const auto noted = [&](const std::string& what) {
        return std::any_of(last.report.notes.begin(), last.report.notes.end(),
                           [&](const std::string& n) { return n.find(what) != std::string::npos; });
    };
    QVERIFY(noted("'giraffe': not a phrase of the prompt"));
    QVERIFY(noted("'orange': score"));
    QVERIFY(noted("'apple': the same box as 'banana'"));
    QVERIFY(noted("clamped the box of 'cup'"));
    QVERIFY(last.answer.find("annotations") != std::string::npos);
    QCOMPARE(last.frameSequence, std::int64_t{7});

    // Nothing found is an answer, not an error.
    server.push({200, R"({"annotations": []})", {}, 0, false});
    QVERIFY(detector.detect(frame).empty());
}

void TestDetectors::stackedObjectsAreNotDuplicates() {
    // A loaf on a plate: nearly the plate's box, not its mask. Found by bench-detect, where the
    // plate vanished from the graph over HTTP.
    const Frame frame = syntheticFrame();
    const cv::Rect plate(100, 100, 200, 100), bread(110, 100, 185, 95);
    cv::Mat plateMask = rectMask(plate);
    plateMask(bread).setTo(0);
    DetectorPrompt p;
    p.phrases = {"plate", "bread"};
    std::vector<RawInstance> raw{
        {"plate", 0.8, 100, 100, 300, 200, plateMask},
        {"bread", 0.9, 110, 100, 295, 195, rectMask(bread)},
    };
    QVERIFY(iou(plate, bread) > 0.8);
    QCOMPARE(checkedDetections(raw, frame, p, {}, "test").size(), std::size_t{2});
    // Without masks such boxes are still two objects; boxes that coincide are one.
    raw[0].mask.release();
    raw[1].mask.release();
    QCOMPARE(checkedDetections(raw, frame, p, {}, "test").size(), std::size_t{2});
    raw[0].x0 = 110, raw[0].y0 = 100, raw[0].x1 = 296, raw[0].y1 = 196;
    CheckReport report;
    QCOMPARE(checkedDetections(raw, frame, p, {}, "test", &report).size(), std::size_t{1});
    QCOMPARE(report.notes.back(), std::string("dropped 'plate': the same box as 'bread'"));
}

void TestDetectors::groundedSamFailuresNameTheServersAnswer_data() {
    QTest::addColumn<int>("status");
    QTest::addColumn<QString>("body");
    QTest::addColumn<int>("delayMs");
    QTest::addColumn<QString>("expected");
    const std::string wrongSize =
        json{
            {"annotations",
             {annotation("banana", cv::Rect(1, 1, 5, 5), 0.9, rectMask({1, 1, 5, 5}, {320, 240}))}}}
            .dump();
    QTest::newRow("HTTP 500") << 500 << R"({"detail": "CUDA out of memory"})" << 0
                              << "answered HTTP 500: {\"detail\": \"CUDA out of memory\"}";
    QTest::newRow("not JSON") << 200 << "<html>502 Bad Gateway</html>" << 0
                              << "is not JSON: <html>502 Bad Gateway</html>";
    QTest::newRow("no annotations")
        << 200 << R"({"results": []})" << 0 << "has no list 'annotations'";
    QTest::newRow("box not four numbers")
        << 200 << R"({"annotations": [{"class_name": "banana", "bbox": [1, 2, 3]}]})" << 0
        << "annotations[0].bbox is not four numbers";
    QTest::newRow("no label") << 200 << R"({"annotations": [{"bbox": [1, 2, 3, 4]}]})" << 0
                              << "annotations[0].class_name is missing";
    QTest::newRow("broken RLE")
        << 200
        << R"({"annotations": [{"class_name": "banana", "bbox": [1, 2, 3, 4], "segmentation": {"size": [480, 640], "counts": "0"}}]})"
        << 0 << "annotations[0].segmentation.counts covers 0 pixels";
    QTest::newRow("mask of another size")
        << 200 << QString::fromStdString(wrongSize) << 0
        << "segmentation.size is [240, 320] for an image of [480, 640]";
    QTest::newRow("boxes of another format")
        << 200 << R"({"annotations": [], "box_format": "xywh"})" << 0 << "xywh";
    QTest::newRow("timeout") << 200 << R"({"annotations": []})" << 3000 << "did not answer within";
}

void TestDetectors::groundedSamFailuresNameTheServersAnswer() {
    QFETCH(int, status);
    QFETCH(QString, body);
    QFETCH(int, delayMs);
    QFETCH(QString, expected);
    test::HttpServer server;
    server.push({status, body.toStdString(), {}, delayMs, false});
    DetectorSettings s = settingsFor("groundedsam2", serverUrl(server, "/detect"));
    s.timeoutSeconds = 1.0;
    GroundedSamDetector detector(s);
    const std::string message = messageOf([&] { detector.detect(syntheticFrame()); });
    QVERIFY2(message.find(expected.toStdString()) != std::string::npos, message.c_str());
    QVERIFY2(message.find("127.0.0.1:" + std::to_string(server.port())) != std::string::npos,
             message.c_str());
    // The failure is kept for the console to show.
    QVERIFY(!detector.lastExchange().report.notes.empty());
}

void TestDetectors::roboflowBoxesThenSam2Polygons() {
    test::HttpServer server;
    server.setResponder([](const test::HttpRequest& r) -> test::HttpResponse {
        if (r.path.rfind("/grounding_dino/infer", 0) == 0) {
            // x, y the box's centre.
            return {200,
                    R"({"predictions": [
                        {"x": 250, "y": 190, "width": 100, "height": 80, "confidence": 0.8,
                         "class": "banana", "class_id": 0},
                        {"x": 500, "y": 300, "width": 60, "height": 60, "confidence": 0.6,
                         "class": "apple", "class_id": 1}],
                        "image": {"width": 640, "height": 480}})",
                    {},
                    0,
                    false};
        }
        if (r.path.rfind("/sam2/segment_image", 0) == 0) {
            const json req = json::parse(r.body);
            const json box = req["prompts"]["prompts"][0]["box"];
            const double x0 = box["x"].get<double>() - box["width"].get<double>() / 2;
            const double y0 = box["y"].get<double>() - box["height"].get<double>() / 2;
            if (x0 > 400) {
                return {200, R"({"predictions": []})", {}, 0, false}; // SAM found nothing
            }
            // A triangle in the box's top-left half.
            const json poly = {{x0, y0}, {x0 + 100, y0}, {x0, y0 + 80}};
            return {200,
                    json{{"predictions", {{{"masks", {poly}}, {"confidence", 0.95}}}}}.dump(),
                    {},
                    0,
                    false};
        }
        return {404, R"({"message": "no such route"})", {}, 0, false};
    });
    DetectorSettings s =
        settingsFor("roboflow", "http://127.0.0.1:" + std::to_string(server.port()));
    s.apiKey = "rf-secret-key";
    RoboflowDetector detector(s);
    detector.setGoal("Put the banana and the apple on the plate");
    const std::vector<Detection> found = detector.detect(syntheticFrame());
    QCOMPARE(found.size(), std::size_t{2});
    QCOMPARE(found[0].label, std::string("banana"));
    QCOMPARE(found[0].box.x, 200);
    QCOMPARE(found[0].box.y, 150);
    const int triangle = cv::countNonZero(found[0].mask);
    QVERIFY2(triangle > 3600 && triangle < 4400, qPrintable(QString::number(triangle)));
    QCOMPARE(found[1].label, std::string("apple"));
    QVERIFY(cv::countNonZero(found[1].mask) > 0); // from box and depth when SAM gives none
    const auto requests = server.requests();
    QCOMPARE(requests.size(), std::size_t{3});
    const json first = json::parse(requests[0].body);
    QCOMPARE(first["image"]["type"].get<std::string>(), std::string("base64"));
    QCOMPARE(first["text"][0].get<std::string>(), std::string("apple")); // the goal's, first
    QVERIFY(requests[0].path.find("api_key=rf-secret-key") != std::string::npos);
    // The key never reaches a message.
    server.push({500, "boom", {}, 0, false});
    const std::string message = messageOf([&] { detector.detect(syntheticFrame()); });
    QVERIFY2(message.find("HTTP 500") != std::string::npos, message.c_str());
    QVERIFY2(message.find("rf-secret-key") == std::string::npos, message.c_str());
    QVERIFY2(message.find("api_key=***") != std::string::npos, message.c_str());
}

void TestDetectors::vlmGroundingInBothCoordinateConventions() {
    test::HttpServer server;
    std::string content;
    server.setResponder([&](const test::HttpRequest&) -> test::HttpResponse {
        const json reply = {
            {"choices", {{{"message", {{"role", "assistant"}, {"content", content}}}}}},
            {"usage", {{"prompt_tokens", 900}, {"completion_tokens", 40}, {"total_tokens", 940}}}};
        return {200, reply.dump(), {}, 0, false};
    });
    // Qwen2.5-VL: pixels of the 644x476 image the model saw, in a ```json fence.
    content = "```json\n[{\"bbox_2d\": [201, 149, 302, 228], \"label\": \"banana\"},"
              " {\"bbox_2d\": [0, 0, 10, 10], \"label\": \"spaceship\"}]\n```";
    DetectorSettings s = settingsFor("vlm", server.baseUrl());
    s.model = "Qwen/Qwen2.5-VL-7B-Instruct";
    s.grounding = GroundingFormat::Qwen25Absolute;
    std::unique_ptr<NetworkDetector> qwen25 = makeNetworkDetector(s);
    qwen25->setGoal("Put the banana in the basket");
    std::vector<Detection> found = qwen25->detect(syntheticFrame());
    QCOMPARE(found.size(), std::size_t{1});
    QCOMPARE(found[0].label, std::string("banana"));
    // 201 * 640/644 = 199.8, 228 * 480/476 = 229.9; the mask (box and depth) is the object.
    QVERIFY(std::abs(found[0].box.x - 200) <= 1 && std::abs(found[0].box.y - 150) <= 1);
    QVERIFY(std::abs(cv::countNonZero(found[0].mask) - 100 * 80) < 300);
    const json sent = json::parse(server.requests().back().body);
    QCOMPARE(sent["model"].get<std::string>(), s.model);
    const std::string prompt = sent["messages"][0]["content"][0]["text"].get<std::string>();
    QVERIFY2(prompt.find("banana, basket") != std::string::npos, prompt.c_str());
    QVERIFY2(prompt.find("644x476") != std::string::npos, prompt.c_str());

    // Qwen2-VL / Qwen3-VL: 0..1000 on both axes.
    content = R"({"objects": [{"bbox_2d": [312, 312, 470, 479], "label": "banana"}]})";
    s.grounding = GroundingFormat::Normalised1000;
    std::unique_ptr<NetworkDetector> qwen2 = makeNetworkDetector(s);
    qwen2->setGoal("Put the banana in the basket");
    found = qwen2->detect(syntheticFrame());
    QCOMPARE(found.size(), std::size_t{1});
    QVERIFY(std::abs(found[0].box.x - 200) <= 1 && std::abs(found[0].box.y - 150) <= 1);
    QVERIFY(server.requests().back().body.find("0 to 1000") != std::string::npos);

    content = "I see a banana on the table.";
    const std::string message = messageOf([&] { qwen2->detect(syntheticFrame()); });
    QVERIFY2(message.find("holds no JSON list of boxes: I see a banana") != std::string::npos,
             message.c_str());
}

void TestDetectors::qwenResizeIsMultiplesOf28() {
    QCOMPARE(qwenResize({640, 480}), cv::Size(644, 476));
    QCOMPARE(qwenResize({1280, 720}), cv::Size(1288, 728));
    const cv::Size big = qwenResize({8000, 6000});
    QCOMPARE(big.width % 28, 0);
    QCOMPARE(big.height % 28, 0);
    QVERIFY(big.area() <= 16384 * 28 * 28);
    QCOMPARE(qwenResize({20, 20}), cv::Size(56, 56));
}

void TestDetectors::theServerRefusesBadRequestsAndStrangeImages() {
    const sim::Scene scene = test::shippedScene("task5_fruit_drawer");
    SceneDetectSource source(scene.world);
    DetectServer server([&](const DetectRequest& r) { return source(r); });

    GroundedSamDetector detector(settingsFor("groundedsam2", server.url()));
    detector.setGoal("Put the fruits into the drawer containing only fruits");
    sim::SimulatedCamera camera(scene.world, {}, robot::sharedSceneRenderer());
    const Frame frame = camera.capture();
    const std::vector<Detection> found = detector.detect(frame);
    QVERIFY(found.size() >= 4);
    QVERIFY(std::any_of(found.begin(), found.end(),
                        [](const Detection& d) { return d.label == "drawer"; }));
    QCOMPARE(server.requestsServed(), 1);

    // An image of something else is refused, with the reason.
    Frame other = frame;
    other.rgb = frame.rgb.clone();
    cv::rectangle(other.rgb, cv::Rect(100, 100, 200, 150), cv::Scalar(255, 0, 255), cv::FILLED);
    std::string message = messageOf([&] { detector.detect(other); });
    QVERIFY2(message.find("HTTP 409") != std::string::npos &&
                 message.find("not the scene as this server renders it") != std::string::npos,
             message.c_str());
    // Requests the server cannot read.
    const auto postRaw = [&](const std::string& body) {
        http::Request r;
        r.url = server.url();
        r.body = body;
        return http::post(r, r.url);
    };
    http::Reply reply = postRaw("{");
    QCOMPARE(reply.status, 400L);
    reply = postRaw(R"({"image": "!!!", "text_prompt": "banana."})");
    QCOMPARE(reply.status, 400L);
    QVERIFY(reply.body.find("not base64") != std::string::npos);
    reply = postRaw(R"({"image": "aGVsbG8=", "text_prompt": "banana."})");
    QVERIFY(reply.body.find("no PNG or JPEG") != std::string::npos);
    QVERIFY_THROWS_EXCEPTION(BadRequest, parseDetectRequest(R"({"image": "aGVsbG8="})"));
}

namespace {

/// The arm holds the world's lock while it moves: the server's thread renders the same world,
/// and a socket between them is no synchronisation ThreadSanitizer can see.
class LockedRobot : public test::ForwardingRobot {
public:
    LockedRobot(Robot& inner, std::mutex& world)
        : ForwardingRobot(inner)
        , m_world(world) {}
    PrimitiveResult execute(const PrimitiveRequest& r) override {
        std::lock_guard lock(m_world);
        return m_inner.execute(r);
    }

private:
    std::mutex& m_world;
};

/// Paper task 5 with the simulated arm and camera, and the GroundedSAM2 client asking the
/// detection server stand-in over HTTP.
struct ServerRig {
    explicit ServerRig(const std::string& name)
        : scene(test::shippedScene(name))
        , arm(scene.world, test::armModel(), {})
        , robot(arm, worldMutex)
        , camera(scene.world, {}, robot::sharedSceneRenderer())
        , source(scene.world)
        , server([this](const DetectRequest& r) {
            std::lock_guard lock(worldMutex);
            return source(r);
        })
        , detector(settingsFor("groundedsam2", server.url()))
        , perception(KnowledgeBase::builtIn())
        , planner(KnowledgeBase::builtIn(), {{scene.goal, scene.formalGoal}})
        , validator(KnowledgeBase::builtIn()) {}
    TaskLoop loop(Robot* r = nullptr) {
        return TaskLoop({&camera, &detector, &perception, &planner, &validator, r ? r : &robot,
                         nullptr,
                         [this] {
                             return planner.believedGraph();
                         }},
                        LoopConfig{});
    }
    std::mutex worldMutex;
    sim::Scene scene;
    sim::SimulatedArm arm;
    LockedRobot robot;
    sim::SimulatedCamera camera;
    SceneDetectSource source;
    DetectServer server;
    GroundedSamDetector detector;
    GeometricPerception perception;
    SymbolicPlanner planner;
    GraphValidator validator;
};

class CountingRobot : public test::ForwardingRobot {
public:
    using ForwardingRobot::ForwardingRobot;
    PrimitiveResult execute(const PrimitiveRequest& r) override {
        ++count;
        return m_inner.execute(r);
    }
    int count = 0;
};

} // namespace

void TestDetectors::theLoopReachesTask5ThroughTheDetectionServer() {
    ServerRig rig("task5_fruit_drawer");
    TaskLoop loop = rig.loop();
    const RunResult r = loop.run(rig.scene.goal);
    QVERIFY2(r.outcome == RunOutcome::Success, r.message.c_str());
    QVERIFY(rig.scene.goalReached());
    // A frame before and after each step, and a second look before the goal is claimed.
    QCOMPARE(rig.server.requestsServed(), r.perceptionCalls);
    QCOMPARE(r.perceptionCalls, r.steps + 2);
    // What went over the wire was asked for by the goal, and answered with masks.
    const DetectorExchange last = rig.detector.lastExchange();
    QVERIFY(last.prompt.find("banana.") != std::string::npos);
    QVERIFY(last.answer.find("\"counts\"") != std::string::npos);
}

void TestDetectors::aFailingDetectorEndsTheRunBeforeAnythingMoves() {
    test::HttpServer broken;
    broken.setResponder([](const test::HttpRequest&) -> test::HttpResponse {
        return {200, R"({"annotations": "none"})", {}, 0, false};
    });
    ServerRig rig("task5_fruit_drawer");
    GroundedSamDetector bad(settingsFor("groundedsam2", serverUrl(broken, "/detect")));
    CountingRobot counting(rig.arm);
    TaskLoop loop({&rig.camera, &bad, &rig.perception, &rig.planner, &rig.validator, &counting,
                   nullptr,
                   [&] {
                       return rig.planner.believedGraph();
                   }},
                  LoopConfig{});
    const RunResult r = loop.run(rig.scene.goal);
    QCOMPARE(r.outcome, RunOutcome::PerceptionError);
    QVERIFY2(r.message.find("has no list 'annotations'") != std::string::npos, r.message.c_str());
    QCOMPARE(counting.count, 0);
}

QTEST_GUILESS_MAIN(TestDetectors)
#include "tst_detectors.moc"
