// The simulated camera's and detector's noise profiles, and the scene-graph accuracy measured
// against the true state.

#include "engine/jsonerror.h"
#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "robot/rig.h"
#include "robot/sim/graphaccuracy.h"
#include "robot/sim/perceptionnoise.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "tests/simsupport.h"

#include <QTemporaryDir>
#include <QTest>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <set>

using namespace evlm;
using namespace evlm::sim;

namespace {

/// The standard deviation of the non-zero pixels of a depth image around `mean`.
double spread(const cv::Mat& depth, double mean) {
    double sum = 0;
    int n = 0;
    for (int y = 0; y < depth.rows; ++y) {
        for (int x = 0; x < depth.cols; ++x) {
            const float z = depth.at<float>(y, x);
            if (z > 0) {
                sum += (z - mean) * (z - mean);
                ++n;
            }
        }
    }
    return n ? std::sqrt(sum / n) : 0.0;
}

double holes(const cv::Mat& depth, cv::Rect area) {
    const cv::Mat part = depth(area);
    return 1.0 - cv::countNonZero(part) / static_cast<double>(part.total());
}

bool sameDetections(const std::vector<Detection>& a, const std::vector<Detection>& b) {
    if (a.size() != b.size()) {
        return false;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (a[i].label != b[i].label || a[i].score != b[i].score ||
            cv::countNonZero(a[i].mask != b[i].mask) != 0) {
            return false;
        }
    }
    return true;
}

} // namespace

class TestPerceptionNoise : public QObject {
    Q_OBJECT

private slots:
    void profilesAreNamed() {
        QVERIFY(perceptionNoiseProfile("none").isNone());
        QVERIFY(!perceptionNoiseProfile("d435").isNone());
        QVERIFY(!perceptionNoiseProfile("harsh").isNone());
        QCOMPARE(perceptionNoiseProfile("d435").name, std::string("d435"));
        // Harsher in every figure that says how bad it is.
        const auto d = perceptionNoiseProfile("d435");
        const auto h = perceptionNoiseProfile("harsh");
        QVERIFY(h.depth.sigmaAtOneMetre > d.depth.sigmaAtOneMetre);
        QVERIFY(h.detector.missRate > d.detector.missRate);
        QVERIFY(h.calibration.rotationDegrees > d.calibration.rotationDegrees);
        try {
            perceptionNoiseProfile("d455");
            QFAIL("an unknown profile was accepted");
        } catch (const std::invalid_argument& e) {
            QVERIFY2(std::string(e.what()).find("none, d435, harsh") != std::string::npos,
                     e.what());
        }
    }

    void profileFilesNameTheirMistakes() {
        const auto base =
            readPerceptionNoise(nlohmann::json::parse(R"({"name": "glare", "base": "d435",
                                      "depth": {"shiny_hole_rate": 0.9},
                                      "calibration": {"translation": 0.005}})"));
        QCOMPARE(base.name, std::string("glare"));
        QCOMPARE(base.depth.shinyHoleRate, 0.9);
        QCOMPARE(base.calibration.translation, 0.005);
        QCOMPARE(base.detector, perceptionNoiseProfile("d435").detector);
        // What toJson writes reads back the same.
        const auto harsh = perceptionNoiseProfile("harsh");
        QVERIFY(readPerceptionNoise(toJson(harsh)) == harsh);

        const std::pair<const char*, const char*> bad[] = {
            {R"({"detector": {"mis_rate": 0.1}})", "detector.mis_rate"},
            {R"({"depth": {"edge_hole_rate": 1.5}})", "depth.edge_hole_rate"},
            {R"({"depth": {"edge_width": -1}})", "depth.edge_width"},
            {R"({"base": "d455"})", "base"},
            {R"({"calibration": {"translation": "3 mm"}})", "calibration.translation"},
            {R"([1, 2])", "expected an object"},
        };
        for (const auto& [text, named] : bad) {
            try {
                readPerceptionNoise(nlohmann::json::parse(text));
                QFAIL(text);
            } catch (const JsonError& e) {
                QVERIFY2(std::string(e.what()).find(named) != std::string::npos, e.what());
            }
        }
        QTemporaryDir dir;
        const std::string file = dir.filePath(QStringLiteral("mine.json")).toStdString();
        std::ofstream(file) << R"({"base": "none", "detector": {"miss_rate": 0.5}})";
        QCOMPARE(loadPerceptionNoise(file).detector.missRate, 0.5);
        std::ofstream(file) << R"({"base": "none", "detector": {"miss_rate": 2}})";
        try {
            loadPerceptionNoise(file);
            QFAIL("a rate of 2 was accepted");
        } catch (const JsonError& e) {
            QVERIFY2(std::string(e.what()).find("mine.json: detector.miss_rate") !=
                         std::string::npos,
                     e.what());
        }
        try {
            loadPerceptionNoise("no-such-profile");
            QFAIL("a missing file was accepted");
        } catch (const JsonError& e) {
            QVERIFY2(std::string(e.what()).find("neither a perception noise profile") !=
                         std::string::npos,
                     e.what());
        }
    }

    void depthNoiseGrowsWithTheSquareOfTheDistance() {
        DepthNoise n;
        n.sigmaAtOneMetre = 0.0026;
        n.quantum = 0.001;
        n.minRange = 0.175;
        std::mt19937_64 random(3);
        const cv::Mat rgb(200, 200, CV_8UC3, cv::Scalar(128, 128, 128));
        cv::Mat near(200, 200, CV_32FC1, cv::Scalar(1.0f));
        cv::Mat far(200, 200, CV_32FC1, cv::Scalar(2.0f));
        addDepthNoise(near, rgb, n, random);
        addDepthNoise(far, rgb, n, random);
        const double atOne = spread(near, 1.0);
        const double atTwo = spread(far, 2.0);
        QVERIFY2(std::abs(atOne - 0.0026) < 0.0004, qPrintable(QString::number(atOne)));
        QVERIFY2(std::abs(atTwo / atOne - 4.0) < 0.4, qPrintable(QString::number(atTwo / atOne)));
        // Whole millimetres.
        for (int i = 0; i < 50; ++i) {
            const float z = near.at<float>(i, 2 * i);
            QVERIFY(std::abs(z * 1000 - std::round(z * 1000)) < 1e-3);
        }
        // Nearer than the minimum range reads nothing.
        cv::Mat tooNear(20, 20, CV_32FC1, cv::Scalar(0.1f));
        addDepthNoise(tooNear, cv::Mat(20, 20, CV_8UC3, cv::Scalar(128, 128, 128)), n, random);
        QCOMPARE(cv::countNonZero(tooNear), 0);
    }

    void depthHasHolesAtEdgesAndOnDarkOrShinySurfaces() {
        DepthNoise n;
        n.edgeWidth = 2;
        n.edgeHoleRate = 1.0;
        n.darkHoleRate = 0.5;
        n.shinyHoleRate = 1.0;
        cv::Mat depth(100, 300, CV_32FC1, cv::Scalar(1.0f));
        depth(cv::Rect(50, 0, 50, 100)).setTo(0.8f); // a box standing 20 cm out
        cv::Mat rgb(100, 300, CV_8UC3, cv::Scalar(128, 128, 128));
        rgb(cv::Rect(150, 0, 50, 100)).setTo(cv::Scalar(5, 5, 5));       // black
        rgb(cv::Rect(230, 0, 50, 100)).setTo(cv::Scalar(250, 250, 250)); // glare
        std::mt19937_64 random(5);
        addDepthNoise(depth, rgb, n, random);
        QCOMPARE(holes(depth, cv::Rect(48, 0, 4, 100)), 1.0);   // at the edge
        QCOMPARE(holes(depth, cv::Rect(60, 0, 30, 100)), 0.0);  // on the box's face
        QCOMPARE(holes(depth, cv::Rect(110, 0, 30, 100)), 0.0); // grey, flat
        const double dark = holes(depth, cv::Rect(150, 0, 50, 100));
        QVERIFY2(dark > 0.4 && dark < 0.6, qPrintable(QString::number(dark)));
        QCOMPARE(holes(depth, cv::Rect(230, 0, 50, 100)), 1.0);
    }

    void calibrationErrorHasTheProfilesSize() {
        CalibrationNoise n{0.003, 0.2};
        const Eigen::Isometry3d truth = CameraSetup{}.cameraToBase();
        const Eigen::Isometry3d a = miscalibrated(truth, n, 1);
        const Eigen::Isometry3d b = miscalibrated(truth, n, 2);
        QVERIFY(std::abs((a.translation() - truth.translation()).norm() - 0.003) < 1e-9);
        const double angle =
            Eigen::AngleAxisd(a.linear() * truth.linear().transpose()).angle() * 180 / M_PI;
        QVERIFY2(std::abs(angle - 0.2) < 1e-6, qPrintable(QString::number(angle)));
        QVERIFY(miscalibrated(truth, n, 1).isApprox(a));
        QVERIFY(!b.isApprox(a)); // another seed, another direction
        QVERIFY(miscalibrated(truth, {}, 1).isApprox(truth));
    }

    void theCameraAndDetectorDrawTheirNoiseFromTheSeed() {
        Scene scene = test::shippedScene("task5_fruit_drawer");
        SimulatedCamera exact(scene.world, {}, test::sharedRenderer());
        SimulatedCamera one(scene.world, {}, test::sharedRenderer());
        SimulatedCamera same(scene.world, {}, test::sharedRenderer());
        SimulatedCamera other(scene.world, {}, test::sharedRenderer());
        one.setNoise(perceptionNoiseProfile("harsh"), 11);
        same.setNoise(perceptionNoiseProfile("harsh"), 11);
        other.setNoise(perceptionNoiseProfile("harsh"), 12);
        SimulatedDetector dExact(exact), dOne(one), dSame(same), dOther(other);
        const Frame fe = exact.capture(), f1 = one.capture(), fs = same.capture(),
                    fo = other.capture();
        QVERIFY(fe.cameraToBase.isApprox(exact.lastTruth().cameraToBase));
        QVERIFY(!f1.cameraToBase.isApprox(one.lastTruth().cameraToBase));
        QVERIFY(cv::countNonZero(f1.depth != fe.depth) > 1000);
        QCOMPARE(cv::countNonZero(f1.depth != fs.depth), 0);
        QVERIFY(cv::countNonZero(f1.depth != fo.depth) > 1000);
        // The colour image is the camera's as it is: noise is in depth, pose and detections.
        QCOMPARE(cv::countNonZero(f1.rgb.reshape(1) != fe.rgb.reshape(1)), 0);
        QVERIFY(sameDetections(dOne.detect(f1), dSame.detect(fs)));
        QVERIFY(sameDetections(dExact.detect(fe), SimulatedDetector(exact).detect(fe)));
    }

    void theDetectorMakesAGroundedSamsMistakes() {
        // Over many frames of the harsh profile every kind of mistake shows, and each detection
        // stays well formed: its box is its mask's, its score above the box threshold.
        Scene scene = test::shippedScene("task5_fruit_drawer");
        SimulatedCamera camera(scene.world, {}, test::sharedRenderer());
        camera.setNoise(perceptionNoiseProfile("harsh"), 3);
        SimulatedDetector detector(camera);
        SimulatedCamera exactCamera(scene.world, {}, test::sharedRenderer());
        SimulatedDetector exact(exactCamera);
        std::multiset<std::string> truthLabels;
        for (const auto& d : exact.detect(exactCamera.capture())) {
            truthLabels.insert(d.label);
        }
        int missed = 0, extra = 0, relabelled = 0;
        for (int i = 0; i < 40; ++i) {
            const Frame f = camera.capture();
            std::multiset<std::string> labels;
            for (const Detection& d : detector.detect(f)) {
                QVERIFY(d.score >= 0.35 && d.score <= 1.0);
                const cv::Rect r = cv::boundingRect(d.mask);
                QCOMPARE(d.box.x, r.x);
                QCOMPARE(d.box.width, r.width);
                QVERIFY(r.area() > 0);
                labels.insert(d.label);
                relabelled += truthLabels.count(d.label) ? 0 : 1;
            }
            for (const auto& l : truthLabels) {
                missed += labels.count(l) < truthLabels.count(l) ? 1 : 0;
                extra += labels.count(l) > truthLabels.count(l) ? 1 : 0;
            }
        }
        QVERIFY2(missed > 0, "no object was ever missed");
        QVERIFY2(extra > 0, "no object was ever found twice");
        QVERIFY2(relabelled > 0, "no false positive or confused label in 40 frames");
    }

    void theTruthGraphIsWhatIsInView() {
        Scene scene = test::shippedScene("task5_fruit_drawer");
        SimulatedCamera camera(scene.world, {}, test::sharedRenderer());
        camera.capture();
        const SceneGraph truth = visibleTruthGraph(scene.world, camera.lastTruth());
        // What the closed drawers hold is not in view; the table, the dresser and its drawers
        // are.
        for (const auto& o : scene.world.objects()) {
            if (scene.world.closedContainerAround(o.id)) {
                QVERIFY2(!truth.contains(o.id), o.id.c_str());
            }
        }
        for (const char* id : {"table", "dresser", "drawer_blue", "drawer_red", "cup", "banana"}) {
            QVERIFY2(truth.contains(id), id);
        }
        for (const auto& o : scene.world.objects()) {
            if (o.placement.kind == Placement::Kind::On && truth.contains(o.id)) {
                QVERIFY2(std::find(truth.edges.begin(), truth.edges.end(),
                                   SceneEdge{o.id, Relation::On, o.placement.parent}) !=
                             truth.edges.end(),
                         o.id.c_str());
            }
        }
    }

    void accuracyCountsWhatPerceptionGotWrong() {
        Scene scene = test::shippedScene("task2_bread_plate");
        SimulatedCamera camera(scene.world, {}, test::sharedRenderer());
        SimulatedDetector detector(camera);
        const Frame frame = camera.capture();
        const auto detections = detector.detect(frame);
        GeometricPerception perception(KnowledgeBase::builtIn());
        SceneGraph perceived = perception.perceive(frame, detections, scene.goal);
        const SceneGraph truth = visibleTruthGraph(scene.world, camera.lastTruth());
        const GraphAccuracy exact =
            compareGraphs(truth, perceived, detections, camera.lastTruth(), scene.world);
        QCOMPARE(exact.matchedNodes, exact.truthNodes);
        QCOMPARE(exact.perceivedNodes, exact.truthNodes);
        QCOMPARE(exact.categoriesRight, exact.matchedNodes);
        QVERIFY(exact.allRelations().truePositives > 0);

        // One relation dropped, one invented, one category wrong: each is counted.
        QVERIFY(!perceived.edges.empty());
        const SceneEdge dropped = perceived.edges.front();
        const bool wasRight =
            std::find(truth.edges.begin(), truth.edges.end(), dropped) != truth.edges.end();
        perceived.edges.erase(perceived.edges.begin());
        perceived.edges.push_back({perceived.nodes[0].id, Relation::Above, perceived.nodes[1].id});
        perceived.nodes[0].category = "pumpkin";
        const GraphAccuracy worse =
            compareGraphs(truth, perceived, detections, camera.lastTruth(), scene.world);
        QCOMPARE(worse.categoriesRight, exact.categoriesRight - 1);
        QCOMPARE(worse.allRelations().falsePositives, exact.allRelations().falsePositives + 1);
        QCOMPARE(worse.allRelations().truePositives,
                 exact.allRelations().truePositives - (wasRight ? 1 : 0));
        // A node no object lies under is a false one.
        Detection ghost;
        ghost.mask = cv::Mat::zeros(frame.rgb.size(), CV_8UC1);
        auto withGhost = detections;
        withGhost.push_back(ghost);
        SceneNode g;
        g.id = "ghost";
        g.category = "apple";
        g.mask = "detection:" + std::to_string(withGhost.size() - 1);
        perceived.nodes.push_back(g);
        const GraphAccuracy ghosted =
            compareGraphs(truth, perceived, withGhost, camera.lastTruth(), scene.world);
        QCOMPARE(ghosted.nodes().falsePositives, 1);
        QCOMPARE(ghosted.nodes().falseNegatives, 0);
    }

    void theRigTakesAProfileOnlyForTheSimulatedCamera() {
        robot::RigConfig c;
        c.scene = "task2_bread_plate";
        c.perceptionNoise = "d435";
        auto rig = robot::makeRig(c);
        QCOMPARE(rig->simulation()->simulatedCamera().noise().name, std::string("d435"));
        c.camera = "folder";
        c.cameraDevice = "/tmp";
        const auto problem = robot::rigProblem(c);
        QVERIFY(problem && problem->find("perception-noise 'd435'") != std::string::npos);
        c.camera = "sim";
        c.perceptionNoise = "/no/such/profile.json";
        try {
            robot::makeRig(c);
            QFAIL("a missing profile file was accepted");
        } catch (const robot::RigError& e) {
            QVERIFY2(std::string(e.what()).find("/no/such/profile.json") != std::string::npos,
                     e.what());
        }
    }
};

QTEST_GUILESS_MAIN(TestPerceptionNoise)
#include "tst_perceptionnoise.moc"
