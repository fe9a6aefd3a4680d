// Offline perception on hand-made depth maps and masks: a small ray caster below draws boxes,
// so these tests need neither the simulator nor a GPU, and pass the same data a RealSense and
// GroundedSAM2 would (depth in metres, one mask per instance, a label).

#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "engine/offline/surfacecolour.h"
#include "engine/placespot.h"
#include "tests/testsupport.h"

#include <QTest>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <optional>
#include <tuple>

using namespace evlm;

namespace {

struct Part {
    Eigen::Vector3d min, max;
};

struct Thing {
    std::string label;
    cv::Vec3b rgb;
    std::vector<Part> parts;
};

Eigen::Isometry3d cameraPose() {
    const Eigen::Vector3d eye(-0.15, 0.0, 0.9), target(0.62, 0.0, 0.05);
    const Eigen::Vector3d f = (target - eye).normalized();
    const Eigen::Vector3d r = f.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear().col(0) = r;
    t.linear().col(1) = f.cross(r);
    t.linear().col(2) = f;
    t.translation() = eye;
    return t;
}

/// Casts one ray per pixel; the nearest box hit gives depth, colour and instance. With a
/// lighting, each face is shaded by it (and the frame says so).
std::pair<Frame, std::vector<Detection>> draw(const std::vector<Thing>& things,
                                              const std::optional<Lighting>& lighting = {}) {
    Frame f;
    f.lighting = lighting;
    f.cameraToBase = cameraPose();
    const auto& k = f.intrinsics;
    f.rgb = cv::Mat(k.height, k.width, CV_8UC3, cv::Scalar(200, 200, 200));
    f.depth = cv::Mat::zeros(k.height, k.width, CV_32FC1);
    std::vector<Detection> detections(things.size());
    for (std::size_t i = 0; i < things.size(); ++i) {
        detections[i].label = things[i].label;
        detections[i].mask = cv::Mat::zeros(k.height, k.width, CV_8UC1);
    }
    const Eigen::Vector3d origin = f.cameraToBase.translation();
    for (int v = 0; v < k.height; ++v) {
        for (int u = 0; u < k.width; ++u) {
            const Eigen::Vector3d d =
                f.cameraToBase.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1);
            double best = 1e9;
            int hit = -1;
            int face = 0; // the axis whose slab the ray entered last: the face it hit
            for (std::size_t i = 0; i < things.size(); ++i) {
                for (const auto& p : things[i].parts) {
                    double t0 = 0, t1 = 1e9;
                    int entered = 0;
                    for (int a = 0; a < 3; ++a) {
                        const double inv = 1.0 / d[a];
                        double ta = (p.min[a] - origin[a]) * inv, tb = (p.max[a] - origin[a]) * inv;
                        if (ta > tb) {
                            std::swap(ta, tb);
                        }
                        if (ta > t0) {
                            t0 = ta;
                            entered = a;
                        }
                        t1 = std::min(t1, tb);
                    }
                    if (t0 <= t1 && t0 < best) {
                        best = t0;
                        hit = static_cast<int>(i);
                        face = entered;
                    }
                }
            }
            if (hit >= 0) {
                f.depth.at<float>(v, u) = static_cast<float>(best); // d has z = 1 in the camera
                cv::Vec3b rgb = things[static_cast<std::size_t>(hit)].rgb;
                if (lighting) {
                    Eigen::Vector3d n = Eigen::Vector3d::Zero();
                    n[face] = d[face] > 0 ? -1.0 : 1.0;
                    const Eigen::Vector3d gain =
                        lighting->ambient +
                        lighting->diffuse * std::max(0.0, (f.cameraToBase.linear().transpose() * n)
                                                              .dot(lighting->towardLight));
                    for (int c = 0; c < 3; ++c) {
                        rgb[c] = cv::saturate_cast<std::uint8_t>(rgb[c] * gain[c]);
                    }
                }
                f.rgb.at<cv::Vec3b>(v, u) = rgb;
                detections[static_cast<std::size_t>(hit)].mask.at<std::uint8_t>(v, u) = 255;
            }
        }
    }
    std::vector<Detection> seen;
    for (auto& d : detections) {
        const cv::Rect r = cv::boundingRect(d.mask);
        if (r.area() > 0) {
            d.box = {r.x, r.y, r.width, r.height};
            seen.push_back(std::move(d));
        }
    }
    return {f, seen};
}

Part box(double x0, double x1, double y0, double y1, double z0, double z1) {
    return {{x0, y0, z0}, {x1, y1, z1}};
}

const Thing kTable{"table", {190, 170, 130}, {box(0.15, 0.95, -0.7, 0.7, -0.04, 0.0)}};
const Thing kDresser{"dresser", {110, 70, 30}, {box(0.57, 0.87, -0.12, 0.34, 0.0, 0.16)}};
const Thing kCup{"cup", {30, 160, 40}, {box(0.42, 0.50, -0.04, 0.04, 0.0, 0.10)}};
const Thing kBanana{"banana", {230, 210, 40}, {box(0.31, 0.49, -0.345, -0.295, 0.0, 0.04)}};

/// The id of the drawer whose centre is within `tolerance` of height z; empty when none is.
std::string drawerIdAt(const SceneGraph& g, double z, double tolerance) {
    for (const auto& n : g.nodes) {
        if (n.category == "drawer" && n.position && std::abs(n.position->z - z) < tolerance) {
            return n.id;
        }
    }
    return std::string();
}

Thing drawer(const char* color, cv::Vec3b rgb, double y, bool open) {
    const double dx = open ? -0.18 : 0.0;
    Thing t{std::string("drawer"), rgb, {}};
    (void)color;
    // A tray: front panel, floor, side walls; closed, only the front panel shows.
    t.parts = {box(0.555 + dx, 0.565 + dx, y - 0.1, y + 0.1, 0.02, 0.14),
               box(0.555 + dx, 0.855 + dx, y - 0.1, y + 0.1, 0.02, 0.03),
               box(0.555 + dx, 0.855 + dx, y - 0.1, y - 0.09, 0.02, 0.14),
               box(0.555 + dx, 0.855 + dx, y + 0.09, y + 0.1, 0.02, 0.14)};
    return t;
}

SceneGraph perceive(GeometricPerception& p, const std::vector<Thing>& things) {
    const auto [frame, detections] = draw(things);
    return p.perceive(frame, detections, "");
}

} // namespace

class TestGeometricPerception : public QObject {
    Q_OBJECT

private slots:
    void whatSticksOutOfAnOpenContainerIsInIt();
    void relationsOnTheTable();
    void openDrawerAndItsContents();
    void positionsAreInTheBaseFrame();
    void idsStayFromFrameToFrame();
    void heldObjectRestsOnNothing();
    void maskNamesTheDetection();
    void colourNames_data();
    void colourNames();
    void nothingLargerThanAContainerIsInsideIt();
    void colourComesFromTheLitSurfaceInsideTheMask();
    void theShadingIsDividedOutOfTheColour();
    void drawersAlikeKeepTheirIdsWhenOneChangesColour();
    void aDrawerSlidOutKeepsItsIdWhenItsNeighbourIsSeenAskew();
    void theNearerKeepsTheIdWhenATwinAppears();
    void aDrawerNeverTakesTheIdOfTheOneAboveIt();
    void aStripOfADrawerTakesNoHandleFromWhatIsInFront();
    void aStripOfADrawerIsOpenWhenItsFrontIsOutOfItsDresser();
    void anOpenedDrawerKeepsTheIdOfTheDrawerInItsLane();
    void anOpenDoorIsSeenApartFromItsBody();
    void aDrawerIsAtItsHandlesHeightNotItsMergedBoxs();
    void whatStandsOverASheetStandsOnIt();
    void aSurfaceNoLightReachesHasNoColour();
};

void TestGeometricPerception::relationsOnTheTable() {
    GeometricPerception p(KnowledgeBase::builtIn());
    const SceneGraph g =
        perceive(p, {kTable, kDresser, drawer("blue", {40, 70, 180}, 0.0, false), kCup, kBanana});
    QVERIFY2(g.problems().empty(), g.problems().empty() ? "" : g.problems().front().c_str());
    QVERIFY(g.hasRelation("cup", Relation::On, "table"));
    QVERIFY(g.hasRelation("banana", Relation::On, "table"));
    QVERIFY2(g.hasRelation("cup", Relation::Front, "drawer"), nlohmann::json(g).dump().c_str());
    QVERIFY(!g.hasRelation("banana", Relation::Front, "drawer")); // off to the side
    QVERIFY(!g.hasRelation("cup", Relation::Left, "banana"));     // 25 cm apart: not neighbours
    QCOMPARE(g.node("drawer")->state, std::optional(PartState::Closed));
    QCOMPARE(g.node("cup")->color, std::string("green"));
    QCOMPARE(g.node("banana")->color, std::string("yellow"));
    QVERIFY(!g.node("cup")->state); // a cup has no open or closed
    QVERIFY(!g.node("cup")->attributes.count("notice"));

    // A label the knowledge base does not know: an object all the same, with a notice.
    auto [frame, detections] = draw({kTable, kCup});
    detections[1].label = "gizmo";
    GeometricPerception fresh(KnowledgeBase::builtIn());
    const SceneGraph unknown = fresh.perceive(frame, detections, "");
    QVERIFY(unknown.contains("gizmo"));
    QVERIFY(unknown.hasRelation("gizmo", Relation::On, "table"));
    QVERIFY2(unknown.node("gizmo")->attributes.at("notice").find("generic graspable") !=
                 std::string::npos,
             unknown.node("gizmo")->attributes.at("notice").c_str());
    QVERIFY(KnowledgeBase::builtIn().isA("gizmo", "graspable"));
    QVERIFY(g.node("cup")->box.has_value());
}

void TestGeometricPerception::openDrawerAndItsContents() {
    GeometricPerception p(KnowledgeBase::builtIn());
    const Thing apple{"apple", {200, 30, 30}, {box(0.43, 0.50, -0.05, 0.02, 0.03, 0.10)}};
    const SceneGraph g =
        perceive(p, {kTable, kDresser, drawer("blue", {40, 70, 180}, 0.0, true), apple, kBanana});
    QCOMPARE(g.node("drawer")->state, std::optional(PartState::Open));
    QVERIFY2(g.hasRelation("apple", Relation::Inside, "drawer"), nlohmann::json(g).dump().c_str());
    QVERIFY(!g.hasRelation("apple", Relation::On, "table"));
    QCOMPARE(g.node("apple")->color, std::string("red"));
}

void TestGeometricPerception::positionsAreInTheBaseFrame() {
    GeometricPerception p(KnowledgeBase::builtIn());
    const SceneGraph g = perceive(p, {kTable, kCup});
    const Position3 c = *g.node("cup")->position;
    // The visible part of the cup (its top and front) lies within its box.
    QVERIFY(c.x > 0.42 && c.x < 0.50);
    QVERIFY(std::abs(c.y) < 0.01);
    QVERIFY(c.z > 0.0 && c.z <= 0.10);
}

void TestGeometricPerception::idsStayFromFrameToFrame() {
    GeometricPerception p(KnowledgeBase::builtIn());
    const auto two = [&](bool open) {
        return perceive(p, {kTable, kDresser, drawer("blue", {40, 70, 180}, 0.0, open),
                            drawer("red", {180, 30, 30}, 0.22, false), kCup});
    };
    const SceneGraph first = two(false);
    QVERIFY2(first.contains("drawer_blue") && first.contains("drawer_red"),
             nlohmann::json(first.ids()).dump().c_str());
    QVERIFY(first.hasRelation("drawer_red", Relation::Left, "drawer_blue")); // +y, side by side
    // The blue drawer slides out 18 cm: still drawer_blue.
    const SceneGraph second = two(true);
    QVERIFY(second.contains("drawer_blue") && second.contains("drawer_red"));
    QCOMPARE(second.node("drawer_blue")->state, std::optional(PartState::Open));
    p.reset();
    QVERIFY(perceive(p, {kTable, kCup}).contains("cup"));
}

void TestGeometricPerception::maskNamesTheDetection() {
    // A detection without depth makes no node; the nodes after it still name their own
    // detection, so a module that reads masks (the VLM perception) finds the right one.
    GeometricPerception p(KnowledgeBase::builtIn());
    auto [frame, detections] = draw({kTable, kCup, kBanana});
    Detection ghost;
    ghost.label = "reflection";
    ghost.mask = cv::Mat::zeros(frame.depth.size(), CV_8UC1);
    ghost.mask(cv::Rect(0, 0, 4, 4)).setTo(255); // a corner with no depth
    ghost.box = {0, 0, 4, 4};
    frame.depth(cv::Rect(0, 0, 4, 4)).setTo(0);
    detections.insert(detections.begin(), ghost);
    const SceneGraph g = p.perceive(frame, detections, "");
    QVERIFY(!g.contains("reflection"));
    QVERIFY(g.contains("table") && g.contains("cup") && g.contains("banana"));
    QCOMPARE(g.node("table")->mask, std::string("detection:1"));
    QCOMPARE(g.node("cup")->mask, std::string("detection:2"));
    QCOMPARE(g.node("banana")->mask, std::string("detection:3"));
}

void TestGeometricPerception::heldObjectRestsOnNothing() {
    GeometricPerception p(KnowledgeBase::builtIn());
    const Thing held{"banana", {230, 210, 40}, {box(0.30, 0.48, -0.03, 0.02, 0.35, 0.39)}};
    const SceneGraph g = perceive(p, {kTable, held});
    for (const auto& e : g.edges) {
        QVERIFY2(
            !(e.from == "banana" && (e.relation == Relation::On || e.relation == Relation::Inside)),
            toText(e).c_str());
    }
    QVERIFY(g.hasRelation("banana", Relation::Above, "table"));
}

void TestGeometricPerception::colourComesFromTheLitSurfaceInsideTheMask() {
    // A white cup as a lab camera shows it: its side in shadow reads gray, and the detector's
    // mask spills a few pixels onto the table around it. The cup is still white.
    const Thing white{"cup", {240, 240, 240}, {box(0.42, 0.50, -0.04, 0.04, 0.0, 0.10)}};
    auto [frame, detections] = draw({kTable, white});
    Detection& cup = detections[1];
    const int shadeFrom = cup.box.y + cup.box.height * 45 / 100;
    for (int v = shadeFrom; v < cup.box.y + cup.box.height; ++v) {
        for (int u = cup.box.x; u < cup.box.x + cup.box.width; ++u) {
            if (cup.mask.at<std::uint8_t>(v, u)) {
                frame.rgb.at<cv::Vec3b>(v, u) = {115, 115, 118};
            }
        }
    }
    cv::dilate(cup.mask, cup.mask, cv::Mat(), cv::Point(-1, -1), 3);
    const cv::Rect r = cv::boundingRect(cup.mask);
    cup.box = {r.x, r.y, r.width, r.height};
    GeometricPerception p(KnowledgeBase::builtIn());
    const SceneGraph g = p.perceive(frame, detections, "");
    QVERIFY(g.node("cup"));
    QCOMPARE(g.node("cup")->color, std::string("white"));
    // A gray cup in the same light stays gray.
    auto [frame2, detections2] = draw({kTable, Thing{"cup", {128, 128, 130}, white.parts}});
    GeometricPerception q(KnowledgeBase::builtIn());
    QCOMPARE(q.perceive(frame2, detections2, "").node("cup")->color, std::string("gray"));
}

void TestGeometricPerception::theShadingIsDividedOutOfTheColour() {
    // One light from above the camera's left, as the simulator's: a top face receives 85 % of
    // it, a front face turned toward the camera 40 %. A silver can (palette white) and a wooden
    // cabinet seen from the front (palette orange) read gray and brown as the pixels are; with
    // the lighting known, their own colours. A gray can stays gray.
    Lighting light;
    light.towardLight = Eigen::Vector3d(-0.45, -0.35, -1.0).normalized();
    light.ambient = Eigen::Vector3d::Constant(0.22);
    light.diffuse = Eigen::Vector3d::Constant(0.72);
    const Thing silver{"tuna_can", {191, 194, 199}, {box(0.42, 0.50, -0.04, 0.04, 0.0, 0.04)}};
    const Thing gray{"tuna_can", {128, 128, 133}, silver.parts};
    // Its front only: the top is above the camera's view of it.
    const Thing wood{"cabinet", {179, 133, 82}, {box(0.50, 0.80, -0.30, 0.00, 0.0, 0.90)}};
    for (const auto& [thing, name, asPixels] :
         {std::tuple{silver, "white", "gray"}, std::tuple{gray, "gray", "gray"},
          std::tuple{wood, "orange", "brown"}}) {
        auto [frame, detections] = draw({kTable, thing}, light);
        QCOMPARE(detections.size(), std::size_t(2));
        const SurfaceColour c = surfaceColour(frame, detections[1]);
        QCOMPARE(c.name, std::string(name));
        QVERIFY2(c.confidence > 0.9, thing.label.c_str());
        frame.lighting.reset();
        QCOMPARE(surfaceColour(frame, detections[1]).name, std::string(asPixels));
    }
}

void TestGeometricPerception::aSurfaceNoLightReachesHasNoColour() {
    // A lighting from behind the scene and no ambient light (a camera.json may say so): every
    // face the camera sees is turned from the light. No colour can be told; none is made up.
    Lighting behind;
    behind.towardLight = Eigen::Vector3d::UnitZ(); // away from the camera
    behind.ambient = Eigen::Vector3d::Zero();
    auto [frame, detections] = draw({kTable, kCup});
    frame.lighting = behind;
    QCOMPARE(detections.size(), std::size_t(2));
    const SurfaceColour c = surfaceColour(frame, detections[1]);
    QVERIFY2(c.name.empty(), c.name.c_str());
}

void TestGeometricPerception::drawersAlikeKeepTheirIdsWhenOneChangesColour() {
    // Two drawers of one wood, one above the other. Opened, the lower one shows its inside and
    // its colour is named otherwise: it is still the lower drawer, and the upper one keeps
    // its id (by colour alone the ids would trade places).
    const auto drawerAt = [](double z, cv::Vec3b rgb) {
        return Thing{"drawer", rgb, {box(0.555, 0.565, -0.1, 0.1, z, z + 0.1)}};
    };
    const cv::Vec3b brown{110, 70, 30}, orange{230, 140, 30};
    GeometricPerception p(KnowledgeBase::builtIn());
    const SceneGraph before = perceive(p, {kTable, drawerAt(0.02, brown), drawerAt(0.14, orange)});
    const auto idAt = [](const SceneGraph& g, double z) {
        return drawerIdAt(g, z, 0.04);
    };
    const std::string lower = idAt(before, 0.07), upper = idAt(before, 0.19);
    QVERIFY(!lower.empty() && !upper.empty() && lower != upper);
    const SceneGraph after = perceive(p, {kTable, drawerAt(0.02, orange), drawerAt(0.14, orange)});
    QCOMPARE(idAt(after, 0.07), lower);
    QCOMPARE(idAt(after, 0.19), upper);
}

void TestGeometricPerception::aDrawerSlidOutKeepsItsIdWhenItsNeighbourIsSeenAskew() {
    // Under a lab's noise: the middle of three wooden drawers is opened and now reads the
    // colour the bottom one read; the bottom one's box comes out 10 cm off to the side (a
    // mask bled into the cabinet). A drawer slides along its own axis only: the one pulled
    // out at the middle's height and across is the middle drawer, and the bottom keeps its id
    // (by colour and distance the opened drawer took the bottom's id, and the plan then
    // opened the drawer it believed closed).
    // Each has a handle; pulled out, its floor and sides show (its box sinks and grows).
    const auto drawerAt = [](double x, double y, double z, cv::Vec3b rgb, bool open = false) {
        Thing t{"drawer",
                rgb,
                {box(x, x + 0.01, y - 0.1, y + 0.1, z, z + 0.08),
                 box(x - 0.02, x, y - 0.04, y + 0.04, z + 0.05, z + 0.06)}};
        if (open) {
            t.parts.push_back(box(x, x + 0.25, y - 0.1, y + 0.1, z - 0.1, z - 0.09));
            t.parts.push_back(box(x, x + 0.25, y - 0.1, y - 0.09, z - 0.1, z + 0.02));
        }
        return t;
    };
    const cv::Vec3b brown{110, 70, 30}, orange{230, 140, 30};
    GeometricPerception p(KnowledgeBase::builtIn());
    const SceneGraph before = perceive(
        p, {kTable, drawerAt(0.555, -0.23, 0.02, orange), drawerAt(0.555, -0.23, 0.12, brown)});
    QVERIFY(before.nodes.size() == 3 && before.nodes[1].handle);
    const auto idAt = [](const SceneGraph& g, double z) {
        return drawerIdAt(g, z, 0.03);
    };
    const std::string bottom = idAt(before, 0.06), middle = idAt(before, 0.16);
    QVERIFY(!bottom.empty() && !middle.empty() && bottom != middle);
    const SceneGraph after = perceive(p, {kTable, drawerAt(0.555, -0.12, 0.02, brown),
                                          drawerAt(0.465, -0.23, 0.12, orange, true),
                                          drawerAt(0.555, -0.23, 0.22, brown)});
    const auto opened = std::find_if(after.nodes.begin(), after.nodes.end(),
                                     [](const SceneNode& n) { return n.state == PartState::Open; });
    QVERIFY2(opened != after.nodes.end(), nlohmann::json(after).dump().c_str());
    QCOMPARE(opened->id, middle);
    QCOMPARE(idAt(after, 0.06), bottom);
    const std::string top = idAt(after, 0.26);
    QVERIFY(!top.empty() && top != middle && top != bottom);
}

void TestGeometricPerception::aDrawerNeverTakesTheIdOfTheOneAboveIt() {
    // Three closed drawers alike: the detector misses the middle one, then the top one. The
    // middle one, seen at last, is 10 cm below where the top one was and of its colour: by
    // distance and colour it took the top one's id, and "the middle drawer" became the top
    // one. Their handles are a drawer's height apart: it is a drawer of its own.
    const auto drawerAt = [](double z) {
        return Thing{"drawer",
                     {110, 70, 30},
                     {box(0.555, 0.565, -0.33, -0.13, z, z + 0.08),
                      box(0.535, 0.555, -0.27, -0.19, z + 0.05, z + 0.06)}};
    };
    GeometricPerception p(KnowledgeBase::builtIn());
    const SceneGraph first = perceive(p, {kTable, drawerAt(0.02), drawerAt(0.22)});
    const std::string top = drawerIdAt(first, 0.26, 0.03);
    QVERIFY2(!top.empty() && first.node(top)->handle, nlohmann::json(first).dump().c_str());
    const SceneGraph next = perceive(p, {kTable, drawerAt(0.02), drawerAt(0.12)});
    const std::string middle = drawerIdAt(next, 0.16, 0.03);
    QVERIFY2(!middle.empty() && middle != top, nlohmann::json(next).dump().c_str());
}

void TestGeometricPerception::aStripOfADrawerTakesNoHandleFromWhatIsInFront() {
    // The drawer above is pulled out: of the middle drawer only a strip of its front shows
    // beside it, and the strip's mask takes in a corner of the open drawer, 3 cm nearer the
    // camera and above the strip. That corner stands out of the front like a handle, but a
    // handle is on the front it stands out of: the strip has none (it had one 8 cm above its
    // top, and by it the middle drawer lost its id to a drawer of its own).
    const Thing strip{
        "drawer",
        {110, 70, 30},
        {box(0.555, 0.565, -0.33, -0.31, 0.12, 0.20), box(0.525, 0.54, -0.33, -0.31, 0.26, 0.275)}};
    GeometricPerception p(KnowledgeBase::builtIn());
    const SceneGraph g = perceive(p, {kTable, strip});
    const SceneNode* d = g.node("drawer");
    QVERIFY2(d, nlohmann::json(g).dump().c_str());
    QVERIFY2(!d->handle, nlohmann::json(g).dump().c_str());
}

void TestGeometricPerception::aStripOfADrawerIsOpenWhenItsFrontIsOutOfItsDresser() {
    // Under an open drawer only a strip of the one below shows, and its mask takes in a strip
    // of the open drawer's side: its box runs 10 cm deep, and by that alone a closed drawer
    // read "open" (a failed OPEN was taken for a success: a false success). What tells is where
    // the strip's front stands: flush with the dresser's front, closed; pulled out of it, open.
    const auto strip = [](double front) {
        return Thing{"drawer",
                     {110, 70, 30},
                     {box(front, front + 0.01, 0.30, 0.32, 0.02, 0.1),
                      box(front - 0.12, front - 0.02, 0.30, 0.32, 0.105, 0.115)}};
    };
    GeometricPerception closed(KnowledgeBase::builtIn());
    const SceneGraph in = perceive(closed, {kTable, kDresser, strip(0.56)});
    QVERIFY2(in.node("drawer") && in.node("drawer")->state == PartState::Closed,
             nlohmann::json(in).dump().c_str());
    GeometricPerception open(KnowledgeBase::builtIn());
    const SceneGraph out = perceive(open, {kTable, kDresser, strip(0.40)});
    QVERIFY2(out.node("drawer") && out.node("drawer")->state == PartState::Open,
             nlohmann::json(out).dump().c_str());
}

void TestGeometricPerception::anOpenedDrawerKeepsTheIdOfTheDrawerInItsLane() {
    // A closed drawer, and a box the detector called a drawer 3 cm higher and 17 cm nearer the
    // robot (two drawers merged, pulled out). The closed one is opened and the box is gone: the
    // drawer seen pulled out is the one that was closed in its lane, however near in x the
    // other box was (it took that box's id, and the drawer opened was "not seen after the
    // step" twelve times).
    const Thing closedFront{"drawer", {110, 70, 30}, {box(0.555, 0.565, -0.33, -0.13, 0.02, 0.1)}};
    const Thing merged{
        "drawer",
        {110, 70, 30},
        {box(0.385, 0.395, -0.33, -0.13, 0.05, 0.13), box(0.395, 0.6, -0.33, -0.13, 0.05, 0.06)}};
    const Thing opened{
        "drawer",
        {110, 70, 30},
        {box(0.375, 0.385, -0.33, -0.13, 0.02, 0.1), box(0.385, 0.6, -0.33, -0.13, 0.02, 0.03)}};
    GeometricPerception p(KnowledgeBase::builtIn());
    const SceneGraph first = perceive(p, {kTable, closedFront, merged});
    std::string lane;
    for (const auto& n : first.nodes) {
        lane = n.category == "drawer" && n.position->x > 0.5 ? n.id : lane;
    }
    QVERIFY2(!lane.empty(), nlohmann::json(first).dump().c_str());
    const SceneGraph next = perceive(p, {kTable, opened});
    const std::string id = drawerIdAt(next, 0.06, 0.03);
    QVERIFY2(id == lane, nlohmann::json(next).dump().c_str());
}

void TestGeometricPerception::anOpenDoorIsSeenApartFromItsBody() {
    // A cabinet with its door swung open toward the robot: the door is a panel at the body's
    // side, 20 cm before its front. The cabinet's box is its body (with the door in it, the box
    // ran 20 cm nearer the robot, and the cabinet was "left of" a mug beside the door); the
    // panel is said apart, for the twin to keep the arm clear of it.
    const Thing cabinet{
        "cabinet",
        {150, 110, 70},
        {box(0.63, 0.93, 0.05, 0.35, 0.0, 0.3), box(0.43, 0.63, 0.33, 0.35, 0.0, 0.3)}};
    GeometricPerception p(KnowledgeBase::builtIn());
    const SceneGraph g = perceive(p, {kTable, cabinet});
    const SceneNode* c = g.node("cabinet");
    QVERIFY2(c && c->state == PartState::Open, nlohmann::json(g).dump().c_str());
    const auto size = nodeSize(*c);
    QVERIFY2(size && (*size)[0] < 0.32 && c->position->x > 0.7, nlohmann::json(g).dump().c_str());
    const auto door = nodeDoor(*c);
    QVERIFY2(door && door->max[0] < 0.64 && door->min[0] < 0.46 && door->min[1] > 0.31,
             nlohmann::json(g).dump().c_str());
}

void TestGeometricPerception::aDrawerIsAtItsHandlesHeightNotItsMergedBoxs() {
    // The detector's box of a drawer takes in the one below it (their fronts meet): its centre
    // comes out 5 cm low, its handle where it is. The next frame shows the drawer below alone,
    // without a handle: it is at the height of the merged box's centre, not of the handle, and
    // took the id of the drawer above (which, opened, then came under an id of its own).
    const Thing merged{"drawer",
                       {110, 70, 30},
                       {box(0.555, 0.565, -0.33, -0.13, 0.02, 0.2),
                        box(0.535, 0.555, -0.27, -0.19, 0.155, 0.165)}};
    const Thing below{"drawer", {110, 70, 30}, {box(0.555, 0.565, -0.33, -0.13, 0.05, 0.13)}};
    GeometricPerception p(KnowledgeBase::builtIn());
    const SceneGraph first = perceive(p, {kTable, merged});
    QVERIFY2(first.node("drawer") && first.node("drawer")->handle,
             nlohmann::json(first).dump().c_str());
    const SceneGraph next = perceive(p, {kTable, below});
    QVERIFY2(!next.contains("drawer"), nlohmann::json(next).dump().c_str());
}

void TestGeometricPerception::whatStandsOverASheetStandsOnIt() {
    // A plate on a 5 mm handover zone on the table, boxes as a poor day's depth gives them: the
    // zone's top comes out below the table's, the plate's bottom sunk 2 cm under both. The
    // plate stands on the zone (it was "on the table", so the plate was carried to the zone it
    // stood on again and again).
    const std::vector<ObjectBox> boxes = {
        {"table", "table", {0.15, -0.7, -0.03}, {0.95, 0.7, 0.012}, false},
        {"handover_zone", "handover_zone", {0.2, -0.5, -0.012}, {0.5, -0.2, 0.008}, false},
        {"plate", "plate", {0.25, -0.45, -0.015}, {0.45, -0.25, 0.03}, false},
        {"mug", "mug", {0.6, 0.1, 0.0}, {0.68, 0.18, 0.1}, false}};
    const std::vector<SceneEdge> edges = relationsOfBoxes(boxes, KnowledgeBase::builtIn());
    const auto has = [&](const char* a, const char* b) {
        return std::any_of(edges.begin(), edges.end(), [&](const SceneEdge& e) {
            return e.from == a && e.relation == Relation::On && e.to == b;
        });
    };
    QVERIFY(has("plate", "handover_zone"));
    QVERIFY(!has("plate", "table"));
    QVERIFY(has("handover_zone", "table"));
    QVERIFY(has("mug", "table")); // beside the zone: on the table
}

void TestGeometricPerception::theNearerKeepsTheIdWhenATwinAppears() {
    // A black bowl seen in the lower drawer; the drawer above is opened and shows its twin,
    // 14 cm higher, while the lower bowl's box comes out 5 cm off. The bowl that stayed keeps
    // its id; the new one is new (first come in the detections, the twin took the id, and
    // "the bowl in the top drawer" then named the bowl in the lower one).
    const auto bowlAt = [](double x, double z) {
        return Thing{"bowl", {20, 20, 20}, {box(x, x + 0.12, -0.06, 0.06, z, z + 0.06)}};
    };
    GeometricPerception p(KnowledgeBase::builtIn());
    const SceneGraph before = perceive(p, {kTable, bowlAt(0.45, 0.05)});
    const SceneNode* first = before.node("bowl");
    QVERIFY2(first && first->position, nlohmann::json(before).dump().c_str());
    const double z = first->position->z;
    const SceneGraph after = perceive(p, {kTable, bowlAt(0.45, 0.19), bowlAt(0.40, 0.04)});
    const SceneNode* kept = after.node("bowl");
    QVERIFY2(kept && kept->position, nlohmann::json(after).dump().c_str());
    QVERIFY2(std::abs(kept->position->z - z) < 0.03, nlohmann::json(after).dump().c_str());
}

void TestGeometricPerception::colourNames_data() {
    QTest::addColumn<int>("r");
    QTest::addColumn<int>("g");
    QTest::addColumn<int>("b");
    QTest::addColumn<QString>("name");
    QTest::newRow("red") << 200 << 30 << 30 << "red";
    QTest::newRow("dark red is red") << 110 << 15 << 15 << "red";
    QTest::newRow("green") << 40 << 160 << 50 << "green";
    QTest::newRow("blue") << 40 << 70 << 190 << "blue";
    QTest::newRow("yellow") << 230 << 210 << 40 << "yellow";
    QTest::newRow("orange") << 240 << 140 << 30 << "orange";
    QTest::newRow("brown") << 110 << 70 << 30 << "brown";
    QTest::newRow("white") << 235 << 235 << 230 << "white";
    QTest::newRow("gray") << 128 << 128 << 132 << "gray";
    QTest::newRow("black") << 20 << 20 << 25 << "black";
    QTest::newRow("beige") << 225 << 205 << 165 << "beige";
    QTest::newRow("purple") << 115 << 50 << 140 << "purple";
}

void TestGeometricPerception::colourNames() {
    QFETCH(int, r);
    QFETCH(int, g);
    QFETCH(int, b);
    QFETCH(QString, name);
    QCOMPARE(QString::fromStdString(colorName(r, g, b)), name);
}

void TestGeometricPerception::nothingLargerThanAContainerIsInsideIt() {
    // A deep basket over the middle of the table: the table's top (a box without height, its
    // centre within the basket's footprint) must not become "inside the basket", or everything
    // on the table would be in the basket through it (a false success on "put X in the
    // basket" found by an imported BDDL task).
    const std::vector<ObjectBox> boxes = {
        {"table", "table", {0.19, -0.53, 0.0}, {0.91, 0.53, 0.0}, false},
        {"basket", "basket", {0.46, -0.01, 0.0}, {0.76, 0.25, 0.19}, false},
        {"alphabet_soup", "alphabet_soup", {0.48, 0.05, 0.01}, {0.54, 0.11, 0.11}, false},
        {"ketchup", "ketchup", {0.37, -0.3, 0.0}, {0.43, -0.24, 0.17}, false}};
    const auto edges = relationsOfBoxes(boxes, KnowledgeBase::builtIn());
    SceneGraph g;
    for (const auto& b : boxes) {
        SceneNode n;
        n.id = b.id;
        n.category = b.category;
        g.nodes.push_back(n);
    }
    g.edges = edges;
    const std::string dump = nlohmann::json(g).dump();
    QVERIFY2(!g.hasRelation("table", Relation::Inside, "basket"), dump.c_str());
    QVERIFY2(g.hasRelation("basket", Relation::On, "table"), dump.c_str());
    QVERIFY2(g.hasRelation("alphabet_soup", Relation::Inside, "basket"), dump.c_str());
    QVERIFY2(g.hasRelation("ketchup", Relation::On, "table"), dump.c_str());
}

void TestGeometricPerception::whatSticksOutOfAnOpenContainerIsInIt() {
    // A book stood on its edge in a 10 cm caddy stands 7 cm above the rim, as depth saw it
    // (issue 27): in the caddy, not on the table. A bottle standing as high above an open
    // drawer's front is not in it (a drawer closes over what it holds), nor is a cup standing
    // on a box's lid.
    const std::vector<ObjectBox> boxes = {
        {"table", "table", {0.19, -0.53, 0.0}, {0.91, 0.53, 0.0}, false},
        {"caddy", "caddy", {0.49, 0.13, 0.005}, {0.74, 0.28, 0.1}, false},
        {"book", "book", {0.51, 0.25, 0.019}, {0.72, 0.28, 0.17}, false},
        {"drawer", "drawer", {0.3, -0.4, 0.02}, {0.6, -0.16, 0.14}, true},
        {"bottle", "wine_bottle", {0.4, -0.32, 0.03}, {0.47, -0.25, 0.33}, false},
        {"shoe_box", "shoe_box", {0.2, -0.1, 0.0}, {0.4, 0.1, 0.12}, false},
        {"cup", "cup", {0.26, -0.04, 0.12}, {0.34, 0.04, 0.22}, false}};
    const auto edges = relationsOfBoxes(boxes, KnowledgeBase::builtIn());
    SceneGraph g;
    g.edges = edges;
    for (const auto& b : boxes) {
        g.nodes.push_back(SceneNode{.id = b.id, .category = b.category});
    }
    const std::string dump = nlohmann::json(g).dump();
    QVERIFY2(g.hasRelation("book", Relation::Inside, "caddy"), dump.c_str());
    QVERIFY2(!g.hasRelation("book", Relation::On, "table"), dump.c_str());
    QVERIFY2(!g.hasRelation("bottle", Relation::Inside, "drawer"), dump.c_str());
    QVERIFY2(!g.hasRelation("cup", Relation::Inside, "shoe_box"), dump.c_str());
}

QTEST_GUILESS_MAIN(TestGeometricPerception)
#include "tst_geometricperception.moc"
