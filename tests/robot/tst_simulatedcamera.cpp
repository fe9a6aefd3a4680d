#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "robot/camera/robotmask.h"
#include "robot/rig.h"
#include "robot/sim/scenefile.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "tests/simsupport.h"

#include <QTest>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

using namespace evlm;
using namespace evlm::sim;

namespace {

const robot::ArmModel& arm() {
    return test::armModel();
}

std::shared_ptr<SceneRenderer> renderer() {
    return test::sharedRenderer();
}

/// The world objects the detector found, matched to the truth by the ids under each mask.
std::set<std::string> seen(World& world) {
    SimulatedCamera camera(world, {}, renderer());
    SimulatedDetector detector(camera);
    const Frame frame = camera.capture();
    std::set<std::string> out;
    for (const auto& d : detector.detect(frame)) {
        std::map<int, int> votes;
        for (int y = d.box.y; y < d.box.y + d.box.height; ++y) {
            for (int x = d.box.x; x < d.box.x + d.box.width; ++x) {
                if (d.mask.at<std::uint8_t>(y, x)) {
                    ++votes[camera.lastTruth().ids.at<std::uint16_t>(y, x)];
                }
            }
        }
        const int k = std::max_element(votes.begin(), votes.end(), [](auto a, auto b) {
                          return a.second < b.second;
                      })->first;
        out.insert(camera.lastTruth().objectIds[static_cast<std::size_t>(k - 1)]);
    }
    return out;
}

Scene load(const std::string& name) {
    return test::shippedScene(name);
}

void apply(Scene& s, const char* steps) {
    SimulatedArm a(s.world, arm());
    for (const auto& step : parseActions(steps)) {
        const auto r = a.execute(step);
        QVERIFY2(r.outcome == PrimitiveOutcome::Succeeded, r.message.c_str());
    }
}

} // namespace

class TestSimulatedCamera : public QObject {
    Q_OBJECT

private slots:
    void initTestCase();
    void whatTheCameraSees_data();
    void whatTheCameraSees();
    void depthBackProjectsIntoTheObject();
    void theFramesLightingIsTheLightItWasDrawnIn();
    void idsAreExactAndRepeatable();
    void detectorRefusesOldFrames();
    void renderingRunsBelowTheRobotsPriority();
    void perceptionFindsTheHandles_data();
    void perceptionFindsTheHandles();
    void theArmIsInTheImageAndInNoObject();
    void perceptionSeesWhatLiesAndWhichWay();
};

void TestSimulatedCamera::initTestCase() {
    try {
        qInfo("renderer: %s", renderer()->glDescription().c_str());
    } catch (const RenderError& e) {
        if (qEnvironmentVariableIntValue("EVLM_ALLOW_NO_GL") == 1) {
            QSKIP(e.what());
        }
        QFAIL(qPrintable(QString::fromUtf8(e.what()) +
                         " (set EVLM_ALLOW_NO_GL=1 to skip on a machine without GL)"));
    }
}

void TestSimulatedCamera::whatTheCameraSees_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<QString>("steps");
    QTest::addColumn<QStringList>("hiddenBefore"); // not seen before, seen after the steps
    QTest::addColumn<QStringList>("alwaysSeen");
    QTest::newRow("task 1: lift the towel")
        << "task1_carton_towel"
        << "GRASP towel; PLACE towel on table" << QStringList{"toy_duck"}
        << QStringList{"apple", "sponge", "carton", "towel"};
    QTest::newRow("task 2: nothing hidden")
        << "task2_bread_plate"
        << "GRASP eggplant; PLACE eggplant on table" << QStringList{}
        << QStringList{"plate", "eggplant", "bread", "mug", "handover_zone"};
    QTest::newRow("task 3: open the fridge")
        << "task3_pepsi_fridge"
        << "OPEN fridge" << QStringList{"pepsi_can", "juice_box"}
        << QStringList{"fridge", "cabinet", "sprite_can"};
    QTest::newRow("task 3: open the cabinet") << "task3_pepsi_fridge"
                                              << "OPEN cabinet" << QStringList{"cookies"}
                                              << QStringList{"fridge", "cabinet", "sprite_can"};
    QTest::newRow("task 4: open the cabinet") << "task4_refrigerate"
                                              << "OPEN cabinet" << QStringList{"milk", "cookies"}
                                              << QStringList{"cabinet", "fridge", "cereal_box"};
    QTest::newRow("task 5: open the red drawer")
        << "task5_fruit_drawer"
        << "OPEN drawer_red" << QStringList{"marker", "tape"}
        << QStringList{"drawer_blue", "drawer_red", "cup", "banana"};
    QTest::newRow("task 5: clear the cup, open the blue drawer")
        << "task5_fruit_drawer"
        << "GRASP cup; PLACE cup on table; OPEN drawer_blue" << QStringList{"apple", "peach"}
        << QStringList{"drawer_blue", "cup", "banana"};
}

void TestSimulatedCamera::whatTheCameraSees() {
    QFETCH(QString, scene);
    QFETCH(QString, steps);
    QFETCH(QStringList, hiddenBefore);
    QFETCH(QStringList, alwaysSeen);
    Scene s = load(scene.toStdString());
    const auto before = seen(s.world);
    apply(s, steps.toUtf8().constData());
    const auto after = seen(s.world);
    for (const auto& id : hiddenBefore) {
        QVERIFY2(!before.count(id.toStdString()), qPrintable(id + " is seen before"));
        QVERIFY2(after.count(id.toStdString()), qPrintable(id + " is not seen after " + steps));
    }
    for (const auto& id : alwaysSeen) {
        QVERIFY2(before.count(id.toStdString()) && after.count(id.toStdString()),
                 qPrintable(id + " is not seen"));
    }
}

// Pixels of an object's mask, lifted to 3D with the depth image, the intrinsics and the
// camera's pose, land on the object: what perception will rely on.
void TestSimulatedCamera::depthBackProjectsIntoTheObject() {
    Scene s = load("task5_fruit_drawer");
    SimulatedCamera camera(s.world, {}, renderer());
    const Frame f = camera.capture();
    const auto& truth = camera.lastTruth();
    for (const char* id : {"banana", "cup", "dresser", "table"}) {
        const auto k = static_cast<std::uint16_t>(
            std::find(truth.objectIds.begin(), truth.objectIds.end(), id) -
            truth.objectIds.begin() + 1);
        Eigen::AlignedBox3d box = s.world.box(id);
        box.min().array() -= 0.005;
        box.max().array() += 0.005;
        int inside = 0, total = 0;
        for (int v = 0; v < f.depth.rows; v += 2) {
            for (int u = 0; u < f.depth.cols; u += 2) {
                if (truth.ids.at<std::uint16_t>(v, u) != k) {
                    continue;
                }
                const double z = f.depth.at<float>(v, u);
                QVERIFY(z > 0.1 && z < 3.0);
                const Eigen::Vector3d ray((u - f.intrinsics.cx) / f.intrinsics.fx,
                                          (v - f.intrinsics.cy) / f.intrinsics.fy, 1.0);
                const Eigen::Vector3d p = f.cameraToBase * (ray * z);
                inside += box.contains(p) ? 1 : 0;
                ++total;
            }
        }
        QVERIFY2(total > 20, id);
        QVERIFY2(inside >= total * 0.99,
                 qPrintable(QString("%1: %2 of %3").arg(id).arg(inside).arg(total)));
    }
}

void TestSimulatedCamera::theFramesLightingIsTheLightItWasDrawnIn() {
    // Perception divides the shading out by the frame's lighting: on each face of the dresser
    // (its top, its front) the pixels read its colour times what the lighting says that face
    // receives, so the lighting is the renderer's own and in the frame it claims.
    Scene s = load("task5_fruit_drawer");
    SimulatedCamera camera(s.world, {}, renderer());
    const Frame f = camera.capture();
    QVERIFY(f.lighting);
    const auto& truth = camera.lastTruth();
    const auto k = static_cast<std::uint16_t>(
        std::find(truth.objectIds.begin(), truth.objectIds.end(), "dresser") -
        truth.objectIds.begin() + 1);
    const Eigen::AlignedBox3d box = s.world.box("dresser");
    const Eigen::Vector3d albedo = s.world.find("dresser")->rgb.cast<double>();
    const Eigen::Matrix3d toCamera = truth.cameraToBase.linear().transpose();
    struct Face {
        const char* name;
        Eigen::Vector3d normal; // base frame
        std::vector<double> red, green, blue;
    };
    std::vector<Face> faces = {{"top", Eigen::Vector3d::UnitZ(), {}, {}, {}},
                               {"front", -Eigen::Vector3d::UnitX(), {}, {}, {}}};
    for (int v = 0; v < f.rgb.rows; ++v) {
        for (int u = 0; u < f.rgb.cols; ++u) {
            if (truth.ids.at<std::uint16_t>(v, u) != k) {
                continue;
            }
            const double z = f.depth.at<float>(v, u);
            const Eigen::Vector3d ray((u - f.intrinsics.cx) / f.intrinsics.fx,
                                      (v - f.intrinsics.cy) / f.intrinsics.fy, 1.0);
            const Eigen::Vector3d p = truth.cameraToBase * (ray * z);
            Face* face = std::abs(p.z() - box.max().z()) < 0.002   ? &faces[0]
                         : std::abs(p.x() - box.min().x()) < 0.002 ? &faces[1]
                                                                   : nullptr;
            if (face) {
                const cv::Vec3b px = f.rgb.at<cv::Vec3b>(v, u);
                face->red.push_back(px[0]);
                face->green.push_back(px[1]);
                face->blue.push_back(px[2]);
            }
        }
    }
    for (Face& face : faces) {
        QVERIFY2(face.red.size() > 200, face.name);
        const Eigen::Vector3d n = toCamera * face.normal;
        const Eigen::Vector3d gain =
            f.lighting->ambient +
            f.lighting->diffuse * std::max(0.0, n.dot(f.lighting->towardLight));
        const Eigen::Vector3d expected = albedo.cwiseProduct(gain) * 255.0;
        const auto median = [](std::vector<double>& values) {
            std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
            return values[values.size() / 2];
        };
        const Eigen::Vector3d seen(median(face.red), median(face.green), median(face.blue));
        QVERIFY2((seen - expected).cwiseAbs().maxCoeff() < 8.0,
                 qPrintable(QString("%1: seen %2 %3 %4, the lighting says %5 %6 %7")
                                .arg(face.name)
                                .arg(seen.x())
                                .arg(seen.y())
                                .arg(seen.z())
                                .arg(expected.x())
                                .arg(expected.y())
                                .arg(expected.z())));
    }
}

void TestSimulatedCamera::idsAreExactAndRepeatable() {
    Scene s = load("task3_pepsi_fridge");
    SimulatedCamera camera(s.world, {}, renderer());
    const Frame a = camera.capture();
    const cv::Mat idsA = camera.lastTruth().ids.clone();
    const Frame b = camera.capture();
    QCOMPARE(cv::countNonZero(idsA != camera.lastTruth().ids), 0);
    double maxId = 0;
    cv::minMaxLoc(idsA, nullptr, &maxId);
    QVERIFY(maxId <= static_cast<double>(s.world.objects().size()));
    QCOMPARE(a.rgb.type(), CV_8UC3);
    QCOMPARE(a.rgb.cols, 640);
    QCOMPARE(a.depth.type(), CV_32FC1);
    QVERIFY(b.sequence == a.sequence + 1);
    // Lit colours follow the scene's colours: the Sprite is green.
    const auto sprite =
        static_cast<std::uint16_t>(std::find(camera.lastTruth().objectIds.begin(),
                                             camera.lastTruth().objectIds.end(), "sprite_can") -
                                   camera.lastTruth().objectIds.begin() + 1);
    const cv::Scalar mean = cv::mean(b.rgb, camera.lastTruth().ids == sprite);
    QVERIFY2(mean[1] > mean[0] * 1.5 && mean[1] > mean[2] * 1.5, "the Sprite is not green");
}

void TestSimulatedCamera::detectorRefusesOldFrames() {
    Scene s = load("task1_carton_towel");
    SimulatedCamera camera(s.world, {}, renderer());
    SimulatedDetector detector(camera);
    const Frame old = camera.capture();
    camera.capture();
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, detector.detect(old));
}

// Software rendering takes every core for a moment at each frame; its threads run at a lower
// priority (nice +10) so that the robot's I/O (the RTDE stream, an emulator's control cycle)
// never waits behind them: ten steps nicer than the thread that made them.
void TestSimulatedCamera::renderingRunsBelowTheRobotsPriority() {
    World world(KnowledgeBase::builtIn());
    SimulatedCamera camera(world, {}, renderer());
    (void)camera.capture();
    auto niceOf = [](const std::string& stat) {
        // Field 19 of /proc/.../stat, counted after the command name's closing parenthesis.
        std::istringstream in(stat.substr(stat.rfind(')') + 2));
        std::string field;
        for (int i = 3; i <= 19 && in >> field; ++i) {
        }
        return std::stoi(field);
    };
    std::ifstream self("/proc/thread-self/stat");
    std::string own;
    std::getline(self, own);
    const int lowest = std::min(niceOf(own) + 10, 19); // what the renderer's threads must be at
    int rasterizers = 0;
    for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
        std::ifstream comm(task.path() / "comm");
        std::string name;
        std::getline(comm, name);
        std::ifstream statFile(task.path() / "stat");
        std::string stat;
        std::getline(statFile, stat);
        if (name.rfind("llvmpipe", 0) == 0) {
            ++rasterizers;
            QVERIFY2(niceOf(stat) >= lowest,
                     qPrintable(QString::fromStdString(name + ": " + stat)));
        }
    }
    if (rasterizers == 0) {
        QSKIP("no llvmpipe threads: the renderer is not Mesa's software rasterizer here");
    }
}

void TestSimulatedCamera::perceptionFindsTheHandles_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<QString>("steps");
    QTest::newRow("task4: a cabinet and a fridge, doors shut") << "task4_refrigerate"
                                                               << "";
    QTest::newRow("task3: doors hinged left and right") << "task3_pepsi_fridge"
                                                        << "";
    QTest::newRow("task5: two drawers") << "task5_fruit_drawer"
                                        << "";
    QTest::newRow("scene8: three drawers, one open") << "scene8_three_drawers"
                                                     << "OPEN drawer_blue";
    QTest::newRow("scene9: a fridge") << "scene9_dairy_fridge"
                                      << "";
}

// Every closed drawer and door the camera sees has its handle in the scene graph (attribute
// "handle", x y z in the base frame), within 2 cm of where the world has it: what the UR's
// OPEN grasps, and what tells a door's hinge side from its free edge.
void TestSimulatedCamera::perceptionFindsTheHandles() {
    QFETCH(QString, scene);
    QFETCH(QString, steps);
    Scene s = load(scene.toStdString());
    apply(s, steps.toUtf8().constData());
    SimulatedCamera camera(s.world, {}, renderer());
    SimulatedDetector detector(camera);
    const Frame frame = camera.capture();
    GeometricPerception perception(KnowledgeBase::builtIn());
    const SceneGraph g = perception.perceive(frame, detector.detect(frame), s.goal);
    int checked = 0;
    for (const Object& o : s.world.objects()) {
        if (!o.isOpenable() || o.open) {
            continue;
        }
        const SceneNode* node = nullptr;
        double nearest = 1e9;
        for (const SceneNode& n : g.nodes) {
            if (n.category != o.category || !n.position) {
                continue;
            }
            const Eigen::Vector3d p(n.position->x, n.position->y, n.position->z);
            if (const double d = (p - s.world.box(o.id).center()).norm(); d < nearest) {
                nearest = d;
                node = &n;
            }
        }
        QVERIFY2(node, qPrintable(QString::fromStdString(o.id + " is not perceived")));
        QVERIFY2(node->handle,
                 qPrintable(QString::fromStdString(o.id + " has no handle in the graph")));
        const Eigen::Vector3d h(node->handle->x, node->handle->y, node->handle->z);
        const double error = (h - s.world.handle(o.id)->centre).norm();
        QVERIFY2(error < 0.02, qPrintable(QStringLiteral("%1's handle %2 m off")
                                              .arg(QString::fromStdString(o.id))
                                              .arg(error)));
        ++checked;
    }
    QVERIFY(checked > 0);
}

// The rig's camera draws the arm where it is: parked between primitives it is out of view;
// over the cup it shows in the image (instance kArmInstance, the frame's robot mask), hides
// part of the cup, and no detection and no scene-graph node takes its pixels.
void TestSimulatedCamera::theArmIsInTheImageAndInNoObject() {
    robot::RigConfig c;
    c.scene = "task5_fruit_drawer";
    c.failureRate = 0.0;
    auto rig = robot::makeRig(c);
    SimulatedCamera& camera = rig->simulation()->simulatedCamera();
    auto armPixels = [](const cv::Mat& ids) {
        return cv::countNonZero(ids == kArmInstance);
    };

    // Parked, at most a sliver of a joint at the image's edge (under 0.1 % of it).
    const Frame parked = camera.capture();
    const int parkedArm = armPixels(camera.lastTruth().ids);
    QVERIFY2(static_cast<std::size_t>(parkedArm) < parked.rgb.total() / 1000,
             qPrintable(QString::number(parkedArm)));
    QCOMPARE(cv::countNonZero(parked.robotMask), parkedArm);
    const std::vector<int> before = camera.lastTruth().pixelsPerInstance();
    const auto& ids = camera.lastTruth().objectIds;
    const std::size_t cup = static_cast<std::size_t>(
        std::find(ids.begin(), ids.end(), std::string("cup")) - ids.begin() + 1);
    QVERIFY(cup <= ids.size());

    // The tool 12 cm over the cup, pointing down: between the camera and the cup.
    const Eigen::AlignedBox3d box = rig->simulation()->world().box("cup");
    Eigen::Isometry3d over = Eigen::Isometry3d::Identity();
    over.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    over.translation() = box.center() + Eigen::Vector3d(-0.04, 0, box.sizes().z() / 2 + 0.12);
    QCOMPARE(rig->robot().moveTool(over).outcome, PrimitiveOutcome::Succeeded);
    const Frame seen = camera.capture();
    const int arm = armPixels(camera.lastTruth().ids);
    QVERIFY2(arm > 2000, qPrintable(QString::number(arm)));
    QCOMPARE(cv::countNonZero(seen.robotMask), arm);
    QVERIFY(cv::norm(seen.rgb, parked.rgb, cv::NORM_L1) > 0);
    const std::vector<int> after = camera.lastTruth().pixelsPerInstance();
    QVERIFY2(after[cup] < before[cup], "the arm hides part of the cup");

    // On a lab camera the same mask comes from the arm's pose, its model and the camera's pose:
    // it covers what the renderer drew (its boxes' hulls err on the robot's side).
    const cv::Mat projected = camera::robotMask(seen, test::armModel(), rig->robot().state());
    cv::Mat covered;
    cv::bitwise_and(projected, seen.robotMask, covered);
    QVERIFY2(cv::countNonZero(covered) >= 0.97 * arm,
             qPrintable(QStringLiteral("%1 of %2").arg(cv::countNonZero(covered)).arg(arm)));
    QVERIFY(cv::countNonZero(projected) < 2 * arm);

    SimulatedDetector detector(camera);
    const std::vector<Detection> detections = detector.detect(seen);
    QVERIFY(!detections.empty());
    for (const Detection& d : detections) {
        cv::Mat both;
        cv::bitwise_and(d.mask, seen.robotMask, both);
        QCOMPARE(cv::countNonZero(both), 0);
    }
    // A detector that takes the arm into a mask (a real one might): perception leaves its
    // pixels out, and the cup stays where it is.
    GeometricPerception perception(KnowledgeBase::builtIn());
    const SceneGraph exact = perception.perceive(seen, detections, "");
    std::vector<Detection> greedy = detections;
    for (Detection& d : greedy) {
        if (d.label == "cup") {
            d.mask.setTo(255, seen.robotMask);
            const cv::Rect r = cv::boundingRect(d.mask);
            d.box = ImageBox{r.x, r.y, r.width, r.height};
        }
    }
    const SceneGraph withArm = perception.perceive(seen, greedy, "");
    QVERIFY(exact.node("cup") && withArm.node("cup"));
    QVERIFY(exact.node("cup")->position && withArm.node("cup")->position);
    const Position3 a = *exact.node("cup")->position, b = *withArm.node("cup")->position;
    QVERIFY2(std::hypot(a.x - b.x, a.y - b.y, a.z - b.z) < 0.01,
             qPrintable(QStringLiteral("%1 %2 %3 vs %4 %5 %6")
                            .arg(a.x)
                            .arg(a.y)
                            .arg(a.z)
                            .arg(b.x)
                            .arg(b.y)
                            .arg(b.z)));
}

// A kind that stands on its base, seen on its side, is reported lying along the direction of
// its length (attributes "pose" and "axis", degrees from +x), from depth alone: the fingers
// close across that. Standing, and for a kind that has no base (a banana), nothing is said.
void TestSimulatedCamera::perceptionSeesWhatLiesAndWhichWay() {
    Scene s = load("task5_fruit_drawer");
    auto bottle = [&](const std::string& id, Eigen::Vector2d at, Pose pose, double degrees) {
        Object o;
        o.id = id;
        o.category = "wine_bottle";
        o.color = "green";
        o.rgb = {0.1f, 0.5f, 0.2f};
        o.shape = Shape::Cylinder;
        o.size = {0.07, 0.07, 0.25};
        o.placement = {Placement::Kind::On, "table", at, {0, 0, 0}};
        o.pose = pose;
        o.yaw = degrees * M_PI / 180.0;
        s.world.add(o);
    };
    bottle("across", {-0.1, 0.4}, Pose::Lying, 90);
    bottle("slanted", {-0.15, -0.15}, Pose::Lying, 30);
    bottle("standing", {-0.1, 0.17}, Pose::Upright, 0);
    const std::vector<std::string> problems = s.world.problems();
    QVERIFY2(problems.empty(), problems.empty() ? "" : problems.front().c_str());
    SimulatedCamera camera(s.world, {}, renderer());
    SimulatedDetector detector(camera);
    const Frame frame = camera.capture();
    GeometricPerception perception(KnowledgeBase::builtIn());
    const SceneGraph g = perception.perceive(frame, detector.detect(frame), s.goal);
    auto nodeOf = [&](const std::string& id) -> const SceneNode* {
        const SceneNode* best = nullptr;
        double nearest = 0.06;
        for (const SceneNode& n : g.nodes) {
            if (!n.position) {
                continue;
            }
            const Eigen::Vector3d p(n.position->x, n.position->y, n.position->z);
            if (const double d = (p - s.world.box(id).center()).norm(); d < nearest) {
                nearest = d;
                best = &n;
            }
        }
        return best;
    };
    for (const auto& [id, degrees] : {std::pair{std::string("across"), 90.0}, {"slanted", 30.0}}) {
        const SceneNode* n = nodeOf(id);
        QVERIFY2(n, (id + " is not perceived").c_str());
        QVERIFY2(n->lyingAxis, (id + " is not seen lying: " + compactText(g)).c_str());
        QVERIFY2(std::abs(*n->lyingAxis - degrees) < 10,
                 (id + " seen along " + std::to_string(*n->lyingAxis) + " degrees").c_str());
    }
    for (const std::string id : {"standing", "banana", "cup"}) {
        const SceneNode* n = nodeOf(id);
        QVERIFY2(n, (id + " is not perceived").c_str());
        QVERIFY2(!n->lyingAxis, (id + " is seen lying: " + compactText(g)).c_str());
    }
}

QTEST_GUILESS_MAIN(TestSimulatedCamera)
#include "tst_simulatedcamera.moc"
