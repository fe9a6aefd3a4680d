// The belief: tracks kept through detector misses and occlusion, moved by the system's own
// steps, dropped only when a view shows their place empty. Frames here are drawn by hand: a
// camera 1 m above a table looking straight down, the depth of each box worked out exactly.

#include "engine/belief.h"
#include "engine/knowledgebase.h"
#include "engine/unexplained.h"

#include <QtTest>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <Eigen/Geometry>

using namespace evlm;

namespace {

struct Box {
    Eigen::Vector3d centre;
    Eigen::Vector3d size;
};

/// A frame from a camera at (0, 0, 1) looking down: image x along base x, image y along -y.
/// The table is the plane z = 0; each box shows its top.
Frame topDown(const std::vector<Box>& boxes, double occluderHeight = 0.0, cv::Rect occluder = {}) {
    Frame f;
    f.intrinsics = CameraIntrinsics{};
    f.intrinsics.fx = f.intrinsics.fy = 600.0;
    f.intrinsics.cx = 320.0;
    f.intrinsics.cy = 240.0;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d r;
    r << 1, 0, 0, 0, -1, 0, 0, 0, -1; // camera z down, camera y toward base -y
    pose.linear() = r;
    pose.translation() = Eigen::Vector3d(0, 0, 1);
    f.cameraToBase = pose;
    f.depth = cv::Mat(480, 640, CV_32FC1);
    for (int v = 0; v < 480; ++v) {
        for (int u = 0; u < 640; ++u) {
            const Eigen::Vector3d ray((u - 320.0) / 600.0, (v - 240.0) / 600.0, 1.0);
            double top = 0.0;
            // The ray reaches height h at depth 1 - h: it meets the box's top when it is over it.
            for (const Box& b : boxes) {
                const double h = b.centre.z() + b.size.z() / 2;
                const Eigen::Vector3d at = pose * (ray * (1.0 - h));
                if (std::abs(at.x() - b.centre.x()) <= b.size.x() / 2 &&
                    std::abs(at.y() - b.centre.y()) <= b.size.y() / 2) {
                    top = std::max(top, h);
                }
            }
            if (occluder.contains(cv::Point(u, v))) {
                top = std::max(top, occluderHeight);
            }
            f.depth.at<float>(v, u) = static_cast<float>(1.0 - top);
        }
    }
    f.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
    return f;
}

/// Paints the top of `b` in the frame's image (the camera of topDown).
void paint(Frame& f, const Box& b, const cv::Vec3b& rgb) {
    const double h = b.centre.z() + b.size.z() / 2;
    for (int v = 0; v < f.rgb.rows; ++v) {
        for (int u = 0; u < f.rgb.cols; ++u) {
            const Eigen::Vector3d ray((u - 320.0) / 600.0, (v - 240.0) / 600.0, 1.0);
            const Eigen::Vector3d at = f.cameraToBase * (ray * (1.0 - h));
            if (std::abs(at.x() - b.centre.x()) <= b.size.x() / 2 &&
                std::abs(at.y() - b.centre.y()) <= b.size.y() / 2) {
                f.rgb.at<cv::Vec3b>(v, u) = rgb;
            }
        }
    }
}

SceneNode nodeAt(const std::string& id, const std::string& category, const Box& b) {
    SceneNode n;
    n.id = id;
    n.category = category;
    n.position = Position3{b.centre.x(), b.centre.y(), b.centre.z()};
    n.size = extentToMm(b.size.x(), b.size.y(), b.size.z());
    return n;
}

SceneNode table() {
    SceneNode n;
    n.id = "table";
    n.category = "table";
    return n;
}

const Box kApple{{0.05, 0.02, 0.04}, {0.08, 0.08, 0.08}};
// Two white mugs 25 cm apart and a basket beside them.
const Box kFrontMug{{-0.1, 0.1, 0.05}, {0.08, 0.08, 0.1}};
const Box kBackMug{{0.15, 0.1, 0.05}, {0.08, 0.08, 0.1}};
const Box kBasket{{0.0, -0.25, 0.06}, {0.3, 0.25, 0.12}};
const Box kMugInBasket{{0.0, -0.25, 0.07}, {0.08, 0.08, 0.1}};
const Box kPlate{{-0.1, -0.05, 0.01}, {0.2, 0.2, 0.02}};

SceneGraph graphOf(std::vector<SceneNode> nodes) {
    SceneGraph g;
    g.nodes.push_back(table());
    for (auto& n : nodes) {
        g.edges.push_back({n.id, Relation::On, "table"});
        g.nodes.push_back(std::move(n));
    }
    return g;
}

} // namespace

class TestBelief : public QObject {
    Q_OBJECT

private slots:
    void aPlaceIsSeenEmptyOccupiedHiddenOrOutOfView();
    void aMissedObjectIsRememberedWhereItStillShows();
    void anObjectWhosePlaceIsSeenEmptyIsDropped();
    void aBoxSeenInOneFrameOnlyIsNotBelieved();
    void aLabelTheDetectorConfusedKeepsTheTrack();
    void itsOwnPlaceIsBelievedWhereTheCameraCannotSee();
    void whatAClosedContainerHoldsIsKept();
    void aDrawerNeverRestsOnWhatItHolds();
    void aBoxOfNothingIsNotGraspedForever();
    void anObjectSeenOnceInAContainerIsADoubtUntilALookSettlesIt();
    void theInsideOfAnOpenContainerShowsWhatNoNodeExplains();
    void anObjectNoDetectionNamesIsAnUnnamedDoubt();
    void aLabelGivenOnceIsTheObjectSeenThereSinceAndBefore();
    void aRenamedObjectIsNotRememberedTwice();
    void theHeldObjectIsMarkedHeld();
    void aTwinGivenTheHeldObjectsIdIsAnotherObject();
    void anObjectNoStepMovedKeepsItsIdWherePerceptionSwapsIt();
    void theObjectPutIsTheOneSeenWhereItWasPut();
    void theObjectPutOnItsOwnSupportIsNotATwinThatJumped();
    void aPlateFoundInEveryOtherFrameIsKept();
    void aFlatObjectLostInTheDepthIsKeptWhereItsColourShows();
    void twoGraspsOnNothingDropAPhantom();
    void withoutDepthNothingIsBelievedUnseen();
    void whatHoldsASeenObjectIsKeptWhenTheFrameMissesIt();
};

void TestBelief::aPlaceIsSeenEmptyOccupiedHiddenOrOutOfView() {
    QCOMPARE(viewOfPlace(topDown({kApple}), kApple.centre, kApple.size), PlaceView::Occupied);
    QCOMPARE(viewOfPlace(topDown({}), kApple.centre, kApple.size), PlaceView::Empty);
    // A flat plate: a few millimetres above the table are enough to tell.
    QCOMPARE(viewOfPlace(topDown({kPlate}), kPlate.centre, kPlate.size), PlaceView::Occupied);
    QCOMPARE(viewOfPlace(topDown({}), kPlate.centre, kPlate.size), PlaceView::Empty);
    // A shelf 40 cm up over the whole image hides the table.
    QCOMPARE(viewOfPlace(topDown({}, 0.4, cv::Rect(0, 0, 640, 480)), kApple.centre, kApple.size),
             PlaceView::Hidden);
    // Far outside the image, or with no depth at all, a view says nothing.
    QCOMPARE(viewOfPlace(topDown({}), Eigen::Vector3d(3, 0, 0.04), kApple.size),
             PlaceView::OutOfView);
    Frame blind = topDown({});
    blind.depth = cv::Mat();
    QCOMPARE(viewOfPlace(blind, kApple.centre, kApple.size), PlaceView::OutOfView);
    // The robot's own pixels are no view of the place.
    Frame arm = topDown({});
    arm.robotMask = cv::Mat(480, 640, CV_8UC1, cv::Scalar(255));
    QCOMPARE(viewOfPlace(arm, kApple.centre, kApple.size), PlaceView::Hidden);
}

void TestBelief::aMissedObjectIsRememberedWhereItStillShows() {
    Belief b(KnowledgeBase::builtIn());
    const SceneGraph both = graphOf({nodeAt("apple", "apple", kApple)});
    const Frame frame = topDown({kApple});
    b.observe(both, frame, "");
    b.observe(both, frame, "");
    // The detector misses the apple; the depth still shows it there.
    b.observe(graphOf({}), frame, "");
    const SceneGraph g = b.graph();
    const SceneNode* apple = g.node("apple");
    QVERIFY(apple);
    QVERIFY(Belief::isRemembered(*apple));
    QCOMPARE(Belief::lastSeenOf(*apple), 2);
    QVERIFY(g.hasRelation("apple", Relation::On, "table"));
    const Track& t = b.tracks().at("apple");
    QCOMPARE(t.detections, 2);
    QCOMPARE(t.missesInView, 1);
    QCOMPARE(t.confidence(), 2.0 / 3.0);
    QVERIFY2(t.keptBecause.find("missed by the detector") != std::string::npos,
             t.keptBecause.c_str());
    QVERIFY(g.problems().empty());
    // Seen again: a sight, not a memory.
    b.observe(both, frame, "");
    QVERIFY(!Belief::isRemembered(*b.graph().node("apple")));
}

void TestBelief::anObjectWhosePlaceIsSeenEmptyIsDropped() {
    Belief b(KnowledgeBase::builtIn());
    const SceneGraph both = graphOf({nodeAt("apple", "apple", kApple)});
    b.observe(both, topDown({kApple}), "");
    b.observe(both, topDown({kApple}), "");
    b.observe(graphOf({}), topDown({}), "");
    QVERIFY(!b.graph().contains("apple"));
    QVERIFY(!b.tracks().count("apple"));
}

void TestBelief::aBoxSeenInOneFrameOnlyIsNotBelieved() {
    // A label the detector gave once (the toy duck called a toy car when the towel came off):
    // the next frame sees another object just there, so the one-frame box is no object.
    Belief b(KnowledgeBase::builtIn());
    b.observe(graphOf({nodeAt("toy_car", "toy_car", kApple)}), topDown({kApple}), "");
    b.observe(graphOf({nodeAt("toy_duck", "toy_duck", kApple)}), topDown({kApple}), "");
    QVERIFY(!b.graph().contains("toy_car"));
    QVERIFY(b.graph().contains("toy_duck"));
    // A box of nothing over something real (a false positive): one detection, then none where
    // it was.
    Belief c(KnowledgeBase::builtIn());
    c.observe(graphOf({nodeAt("bowl", "bowl", kApple)}), topDown({kApple}), "");
    c.observe(graphOf({}), topDown({kApple}), "");
    QVERIFY(!c.graph().contains("bowl"));
}

void TestBelief::aLabelTheDetectorConfusedKeepsTheTrack() {
    // The bread, seen twice, called eggs in the third frame where it lies: still the bread.
    Belief b(KnowledgeBase::builtIn());
    const SceneGraph bread = graphOf({nodeAt("bread", "bread", kApple)});
    b.observe(bread, topDown({kApple}), "");
    b.observe(bread, topDown({kApple}), "");
    b.observe(graphOf({nodeAt("eggs", "eggs", kApple)}), topDown({kApple}), "");
    const SceneGraph g = b.graph();
    QVERIFY(!g.contains("eggs"));
    QVERIFY(g.node("bread") && !Belief::isRemembered(*g.node("bread")));
    QCOMPARE(g.node("bread")->category, std::string("bread"));
    QVERIFY(g.hasRelation("bread", Relation::On, "table"));
    // Another size is another object.
    Box big = kApple;
    big.size = {0.2, 0.2, 0.08};
    b.observe(graphOf({nodeAt("eggs", "eggs", big)}), topDown({big}), "");
    QVERIFY(b.graph().contains("eggs"));
}

void TestBelief::itsOwnPlaceIsBelievedWhereTheCameraCannotSee() {
    Belief b(KnowledgeBase::builtIn());
    SceneNode drawer = nodeAt("drawer_low", "drawer", {{0.3, 0, 0.1}, {0.3, 0.3, 0.1}});
    drawer.state = PartState::Open;
    SceneGraph g = graphOf({nodeAt("apple", "apple", kApple), drawer});
    b.observe(g, topDown({kApple}), "");
    b.observe(graphOf({drawer}), topDown({}), "apple"); // lifted out of view
    QVERIFY(b.graph().node("apple"));
    QCOMPARE(b.graph().node("apple")->attributes.at("seen"), std::string("held"));
    const Action place =
        Action::place(ObjectRef::node("apple"), PlaceRelation::In, ObjectRef::node("drawer_low"));
    // Put into the drawer, out of the camera's sight (its old place on the table is empty).
    b.observe(graphOf({drawer}), topDown({}), "", BeliefStep{place, true});
    const SceneGraph after = b.graph();
    QVERIFY(after.node("apple"));
    QVERIFY(after.hasRelation("apple", Relation::Inside, "drawer_low"));
    QVERIFY(b.tracks().at("apple").placedUnseen);
    // A PLACE that failed puts nothing anywhere: its old place is seen empty.
    Belief c(KnowledgeBase::builtIn());
    c.observe(g, topDown({kApple}), "");
    c.observe(graphOf({drawer}), topDown({}), "apple");
    c.observe(graphOf({drawer}), topDown({}), "", BeliefStep{place, false});
    QVERIFY(!c.graph().hasRelation("apple", Relation::Inside, "drawer_low"));
}

void TestBelief::anObjectSeenOnceInAContainerIsADoubtUntilALookSettlesIt() {
    // The milk seen once in the open drawer, missed by the next view although its place shows
    // something: not believed, but a doubt, kept while the drawer is closed (no view can settle
    // it) and settled by a view of its place: found there, or seen empty.
    SceneNode drawer = nodeAt("drawer_low", "drawer", {{0.05, 0.02, 0.05}, {0.3, 0.3, 0.1}});
    drawer.state = PartState::Open;
    const auto inDrawer = [&](std::vector<SceneNode> extra) {
        std::vector<SceneNode> nodes{drawer};
        for (auto& n : extra) {
            nodes.push_back(n);
        }
        SceneGraph g = graphOf(nodes);
        for (auto& e : g.edges) {
            if (e.from != "drawer_low") {
                e.relation = Relation::Inside;
                e.to = "drawer_low";
            }
        }
        return g;
    };
    Belief b(KnowledgeBase::builtIn());
    b.observe(inDrawer({}), topDown({kApple}), "");
    b.observe(inDrawer({nodeAt("milk", "milk", kApple)}), topDown({kApple}), "");
    b.observe(inDrawer({}), topDown({kApple}), "");
    QVERIFY(!b.graph().contains("milk"));
    QCOMPARE(b.doubts().size(), std::size_t(1));
    QCOMPARE(b.doubts().front().node.id, std::string("milk"));
    QCOMPARE(b.doubts().front().support, std::string("drawer_low"));
    drawer.state = PartState::Closed;
    for (int i = 0; i < 3; ++i) {
        b.observe(inDrawer({}), topDown({}), "");
    }
    QCOMPARE(b.doubts().size(), std::size_t(1)); // nothing shows inside a closed drawer
    drawer.state = PartState::Open;
    b.observe(inDrawer({}), topDown({}), ""); // opened again: the milk's place is bare
    QVERIFY(b.doubts().empty());
    // Found again where it was seen: no longer a doubt, a track.
    Belief c(KnowledgeBase::builtIn());
    c.observe(inDrawer({nodeAt("milk", "milk", kApple)}), topDown({kApple}), "");
    c.observe(inDrawer({}), topDown({kApple}), "");
    QCOMPARE(c.doubts().size(), std::size_t(1));
    c.observe(inDrawer({nodeAt("milk_2", "milk", kApple)}), topDown({kApple}), "");
    QVERIFY(c.doubts().empty());
    QVERIFY(c.graph().contains("milk_2"));
}

namespace {

SceneNode openDrawer() {
    SceneNode drawer = nodeAt("drawer_low", "drawer", {{0.05, 0.02, 0.06}, {0.3, 0.3, 0.12}});
    drawer.state = PartState::Open;
    return drawer;
}

/// The open drawer and what the detector named in it, each inside it.
SceneGraph inOpenDrawer(const SceneNode& drawer, const std::vector<SceneNode>& named) {
    SceneGraph g;
    g.nodes.push_back(drawer);
    for (const SceneNode& n : named) {
        g.nodes.push_back(n);
        g.edges.push_back({n.id, Relation::Inside, drawer.id});
    }
    return g;
}

} // namespace

void TestBelief::theInsideOfAnOpenContainerShowsWhatNoNodeExplains() {
    // The apple in the open drawer, which the detector missed: the depth shows it above the
    // drawer's floor. Named, its box explains it. A wall seen edge on, a speck, a sheet lying
    // on the floor and a shelf are no object.
    const SceneNode drawer = openDrawer();
    auto patches = unexplainedInside(topDown({kApple}), drawer, inOpenDrawer(drawer, {}),
                                     KnowledgeBase::builtIn());
    QCOMPARE(patches.size(), std::size_t(1));
    QVERIFY((patches.front().centre - Eigen::Vector3d(0.05, 0.02, 0.08)).norm() < 0.03);
    QVERIFY(patches.front().size.x() > 0.05 && patches.front().size.y() > 0.05);
    QVERIFY(unexplainedInside(topDown({kApple}), drawer,
                              inOpenDrawer(drawer, {nodeAt("apple", "apple", kApple)}),
                              KnowledgeBase::builtIn())
                .empty());
    const Box wall{{0.05, 0.14, 0.05}, {0.25, 0.008, 0.1}};
    const Box speck{{-0.05, -0.05, 0.05}, {0.008, 0.008, 0.1}};
    const Box sheet{{0.05, -0.05, 0.005}, {0.1, 0.1, 0.01}};
    QVERIFY(unexplainedInside(topDown({wall, speck, sheet}), drawer, inOpenDrawer(drawer, {}),
                              KnowledgeBase::builtIn())
                .empty());
    const Box shelf{{0.05, 0.02, 0.06}, {0.24, 0.24, 0.02}};
    QVERIFY(unexplainedInside(topDown({shelf}), drawer, inOpenDrawer(drawer, {}),
                              KnowledgeBase::builtIn())
                .empty());
    // Corrected by the operator without a size: its position still explains what is around it.
    // Put inside by the operator with no position at all: it may be what shows.
    SceneNode unsizedApple = nodeAt("apple", "apple", kApple);
    unsizedApple.size.reset();
    QVERIFY(unexplainedInside(topDown({kApple}), drawer, inOpenDrawer(drawer, {unsizedApple}),
                              KnowledgeBase::builtIn())
                .empty());
    unsizedApple.position.reset();
    QVERIFY(unexplainedInside(topDown({kApple}), drawer, inOpenDrawer(drawer, {unsizedApple}),
                              KnowledgeBase::builtIn())
                .empty());
    // A cabinet whose box took its open door in (perception did not see the panel apart): the
    // panel, from the front inward, is no object; in a drawer's box the same would be one.
    SceneNode cabinet = nodeAt("cabinet", "cabinet", {{0.05, 0.02, 0.1}, {0.3, 0.3, 0.2}});
    cabinet.state = PartState::Open;
    const Box panel{{-0.03, -0.09, 0.08}, {0.12, 0.04, 0.14}};
    QVERIFY(unexplainedInside(topDown({panel}), cabinet, inOpenDrawer(cabinet, {}),
                              KnowledgeBase::builtIn())
                .empty());
    SceneNode wide = cabinet;
    wide.category = "drawer";
    QCOMPARE(
        unexplainedInside(topDown({panel}), wide, inOpenDrawer(wide, {}), KnowledgeBase::builtIn())
            .size(),
        std::size_t(1));
    // Without a box of its own, a container's inside is nowhere.
    SceneNode unsized = drawer;
    unsized.size.reset();
    QVERIFY(unexplainedInside(topDown({kApple}), unsized, inOpenDrawer(unsized, {}),
                              KnowledgeBase::builtIn())
                .empty());
}

void TestBelief::anObjectNoDetectionNamesIsAnUnnamedDoubt() {
    // The detector misses the apple in the open drawer in every view: an unnamed doubt inside
    // the drawer, one more look for each view that still shows it, kept while the drawer is
    // closed, and settled once a view of the open drawer no longer shows it unexplained.
    SceneNode drawer = openDrawer();
    Belief b(KnowledgeBase::builtIn());
    b.observe(inOpenDrawer(drawer, {}), topDown({kApple}), "");
    QCOMPARE(b.doubts().size(), std::size_t(1));
    const Doubt first = b.doubts().front();
    QVERIFY(first.unnamed);
    QCOMPARE(first.support, std::string("drawer_low"));
    QCOMPARE(first.relation, Relation::Inside);
    QCOMPARE(first.looks, 0);
    QVERIFY(!b.graph().contains(first.node.id)); // a doubt is not believed
    b.observe(inOpenDrawer(drawer, {}), topDown({kApple}), "");
    b.observe(inOpenDrawer(drawer, {}), topDown({kApple}), "");
    QCOMPARE(b.doubts().size(), std::size_t(1));
    QCOMPARE(b.doubts().front().looks, 2);
    drawer.state = PartState::Closed;
    b.observe(inOpenDrawer(drawer, {}), topDown({}), "");
    QCOMPARE(b.doubts().size(), std::size_t(1));
    QCOMPARE(b.doubts().front().looks, 2);
    // Opened again, the detector names it: the doubt is settled, the apple a track.
    drawer.state = PartState::Open;
    b.observe(inOpenDrawer(drawer, {nodeAt("apple", "apple", kApple)}), topDown({kApple}), "");
    QVERIFY(b.doubts().empty());
    QVERIFY(b.graph().contains("apple"));
    // And one whose place the next view shows bare is settled too.
    Belief c(KnowledgeBase::builtIn());
    c.observe(inOpenDrawer(drawer, {}), topDown({kApple}), "");
    QCOMPARE(c.doubts().size(), std::size_t(1));
    c.observe(inOpenDrawer(drawer, {}), topDown({}), "");
    QVERIFY(c.doubts().empty());
}

void TestBelief::aBoxOfNothingIsNotGraspedForever() {
    // A towel the detector saw once on the bare table; the GRASP of it closed on
    // nothing and the next view shows no towel: it is not believed (the planner would grasp
    // it again and again). A real towel the GRASP missed, seen twice before and still showing
    // in depth where the detector missed it, is kept.
    const Box towelBox{{-0.15, 0.12, 0.02}, {0.06, 0.04, 0.04}};
    const Action grasp = Action::grasp(ObjectRef::node("towel"));
    Belief b(KnowledgeBase::builtIn());
    b.observe(graphOf({nodeAt("apple", "apple", kApple)}), topDown({kApple}), "");
    b.observe(graphOf({nodeAt("apple", "apple", kApple), nodeAt("towel", "towel", towelBox)}),
              topDown({kApple}), "");
    b.observe(graphOf({nodeAt("apple", "apple", kApple)}), topDown({kApple}), "",
              BeliefStep{grasp, false});
    QVERIFY(!b.graph().contains("towel"));
    Belief c(KnowledgeBase::builtIn());
    const SceneGraph both =
        graphOf({nodeAt("apple", "apple", kApple), nodeAt("towel", "towel", towelBox)});
    c.observe(both, topDown({kApple, towelBox}), "");
    c.observe(both, topDown({kApple, towelBox}), "");
    c.observe(graphOf({nodeAt("apple", "apple", kApple)}), topDown({kApple, towelBox}), "",
              BeliefStep{grasp, false});
    QVERIFY(c.graph().contains("towel"));
}

void TestBelief::aDrawerNeverRestsOnWhatItHolds() {
    // The apple put into the open drawer unseen; the drawer closed, its front a few
    // centimetres on, and the frame gives it no support. What the drawer holds is not what
    // holds the drawer (the planner would clear the apple "off" the drawer by grasping it).
    Belief b(KnowledgeBase::builtIn());
    SceneNode drawer = nodeAt("drawer_low", "drawer", {{0.3, 0, 0.1}, {0.3, 0.3, 0.1}});
    drawer.state = PartState::Open;
    b.observe(graphOf({nodeAt("apple", "apple", kApple), drawer}), topDown({kApple}), "");
    b.observe(graphOf({drawer}), topDown({}), "apple");
    const Action place =
        Action::place(ObjectRef::node("apple"), PlaceRelation::In, ObjectRef::node("drawer_low"));
    b.observe(graphOf({drawer}), topDown({}), "", BeliefStep{place, true});
    QVERIFY(b.graph().hasRelation("apple", Relation::Inside, "drawer_low"));
    SceneNode closed = nodeAt("drawer_low", "drawer", {{0.32, 0, 0.16}, {0.02, 0.3, 0.1}});
    closed.state = PartState::Closed;
    SceneGraph frame;
    frame.nodes = {table(), closed};
    const Action close = Action::close(ObjectRef::node("drawer_low"));
    b.observe(frame, topDown({}), "", BeliefStep{close, true});
    const SceneGraph g = b.graph();
    QVERIFY(g.hasRelation("apple", Relation::Inside, "drawer_low"));
    QVERIFY(!g.hasRelation("drawer_low", Relation::On, "apple"));
    QVERIFY(g.problems().empty());
}

void TestBelief::aLabelGivenOnceIsTheObjectSeenThereSinceAndBefore() {
    // The tape, seen twice; then its mask called a tablecloth, its depth read short (a third
    // of its height): the same pixels are the same object, still the tape.
    const auto tapeAt = [](const std::string& id, const std::string& category, Box b,
                           ImageBox box) {
        SceneNode n = nodeAt(id, category, b);
        n.box = box;
        return n;
    };
    const ImageBox pixels{300, 200, 49, 32};
    Box flat = kApple;
    flat.size.z() = 0.02;
    {
        Belief b(KnowledgeBase::builtIn());
        b.observe(graphOf({tapeAt("tape", "tape", kApple, pixels)}), topDown({kApple}), "");
        b.observe(graphOf({tapeAt("tape", "tape", flat, pixels)}), topDown({kApple}), "");
        b.observe(graphOf({tapeAt("tablecloth", "tablecloth", kApple, pixels)}), topDown({kApple}),
                  "");
        QVERIFY(!b.graph().contains("tablecloth"));
        QVERIFY(b.graph().node("tape") && !Belief::isRemembered(*b.graph().node("tape")));
    }
    // Its pixels elsewhere too (a box drawn a little off): a tablecloth for one frame, then
    // the tape where it stood again. The tablecloth was the tape.
    Belief b(KnowledgeBase::builtIn());
    b.observe(graphOf({tapeAt("tape", "tape", flat, pixels)}), topDown({kApple}), "");
    b.observe(graphOf({tapeAt("tape", "tape", flat, pixels)}), topDown({kApple}), "");
    b.observe(graphOf({tapeAt("tablecloth", "tablecloth", kApple, {290, 190, 70, 50})}),
              topDown({kApple}), "");
    b.observe(graphOf({tapeAt("tape", "tape", flat, pixels)}), topDown({kApple}), "");
    QVERIFY(!b.graph().contains("tablecloth"));
    QVERIFY(b.graph().contains("tape"));
}

void TestBelief::whatAClosedContainerHoldsIsKept() {
    Belief b(KnowledgeBase::builtIn());
    SceneNode drawer = nodeAt("drawer_low", "drawer", {{0.05, 0.02, 0.05}, {0.3, 0.3, 0.1}});
    drawer.state = PartState::Open;
    SceneGraph open = graphOf({drawer, nodeAt("apple", "apple", kApple)});
    std::erase_if(open.edges, [](const SceneEdge& e) { return e.from == "apple"; });
    open.edges.push_back({"apple", Relation::Inside, "drawer_low"});
    b.observe(open, topDown({kApple}), "");
    drawer.state = PartState::Closed;
    // Closed, the drawer's front is all the camera sees: the apple's place shows nothing of it.
    b.observe(graphOf({drawer}), topDown({}), "");
    QVERIFY(b.graph().hasRelation("apple", Relation::Inside, "drawer_low"));
    QVERIFY2(b.tracks().at("apple").keptBecause.find("closed") != std::string::npos,
             b.tracks().at("apple").keptBecause.c_str());
}

void TestBelief::aRenamedObjectIsNotRememberedTwice() {
    Belief b(KnowledgeBase::builtIn());
    b.observe(graphOf({nodeAt("apple", "apple", kApple)}), topDown({kApple}), "");
    b.observe(graphOf({nodeAt("apple", "apple", kApple)}), topDown({kApple}), "");
    Box moved = kApple;
    moved.centre.x() += 0.03;
    b.observe(graphOf({nodeAt("apple_2", "apple", moved)}), topDown({moved}), "");
    QVERIFY(!b.graph().contains("apple"));
    QVERIFY(b.graph().contains("apple_2"));
}

void TestBelief::theHeldObjectIsMarkedHeld() {
    Belief b(KnowledgeBase::builtIn());
    b.observe(graphOf({nodeAt("apple", "apple", kApple)}), topDown({kApple}), "");
    b.observe(graphOf({}), topDown({}), "apple");
    const SceneGraph believed = b.graph(); // by value: keep it alive while its nodes are read
    const SceneNode* apple = believed.node("apple");
    QVERIFY(apple);
    QCOMPARE(apple->attributes.at("seen"), std::string("held"));
    QVERIFY(!believed.hasRelation("apple", Relation::On, "table"));
}

void TestBelief::aTwinGivenTheHeldObjectsIdIsAnotherObject() {
    // Two white mugs, the back one missed by the detector at first. The front one is grasped
    // and lifted out of view; the next frame shows the back one, and perception, which does
    // not know what the gripper holds, gives it the only mug id it knows. The gripper holds
    // that mug: the one standing 25 cm away is another, under an id of its own, and stays so
    // after the held one is put down (in view, under a new perception id, where the step put
    // it: it is the held one's track).
    const Box& front = kFrontMug;
    const Box& back = kBackMug;
    const Box& basket = kBasket;
    const Box& inBasket = kMugInBasket;
    SceneNode bin = nodeAt("basket", "basket", basket);
    Belief b(KnowledgeBase::builtIn());
    b.observe(graphOf({nodeAt("mug", "mug", front), bin}), topDown({front, basket}), "");
    b.observe(graphOf({nodeAt("mug", "mug", back), bin}), topDown({back, basket}), "mug");
    SceneGraph g = b.graph();
    QVERIFY(g.node("mug"));
    QVERIFY2(g.node("mug")->attributes.count("seen") &&
                 g.node("mug")->attributes.at("seen") == "held",
             nlohmann::json(g).dump().c_str());
    const auto others = [](const SceneGraph& graph) {
        std::vector<std::string> out;
        for (const auto& n : graph.nodes) {
            if (n.category == "mug" && n.id != "mug") {
                out.push_back(n.id);
            }
        }
        return out;
    };
    QCOMPARE(others(g).size(), std::size_t{1});
    const std::string twin = others(g).front();
    QVERIFY(std::abs(g.node(twin)->position->x - 0.15) < 0.01);

    const Action place =
        Action::place(ObjectRef::node("mug"), PlaceRelation::In, ObjectRef::node("basket"));
    SceneGraph after =
        graphOf({nodeAt("mug", "mug", back), bin, nodeAt("mug_white", "mug", inBasket)});
    after.edges.back() = {"mug_white", Relation::Inside, "basket"};
    b.observe(after, topDown({back, basket, inBasket}), "", BeliefStep{place, true});
    g = b.graph();
    QVERIFY2(g.hasRelation("mug", Relation::Inside, "basket"), nlohmann::json(g).dump().c_str());
    QVERIFY(std::abs(g.node(twin)->position->x - 0.15) < 0.01);
    QCOMPARE(others(g), std::vector<std::string>{twin});
}

void TestBelief::anObjectNoStepMovedKeepsItsIdWherePerceptionSwapsIt() {
    // Two white plates, the right one missed on the first frames. On the third the left one
    // is missed, and perception, which keeps ids from one frame to the next only, gives the
    // right one the only plate id it knows. No step moved a plate: the left plate is where it
    // was (missed), the right one is another under an id of its own. On the fourth frame the
    // left plate is back under a new perception id: it is the left plate's track again.
    const Box left{{0.0, 0.2, 0.01}, {0.2, 0.2, 0.02}}, right{{0.0, -0.15, 0.01}, {0.2, 0.2, 0.02}};
    Belief b(KnowledgeBase::builtIn());
    for (int frame = 0; frame < 2; ++frame) {
        b.observe(graphOf({nodeAt("plate", "plate", left)}), topDown({left, right}), "",
                  std::vector<BeliefStep>{});
    }
    b.observe(graphOf({nodeAt("plate", "plate", right)}), topDown({left, right}), "",
              std::vector<BeliefStep>{});
    SceneGraph g = b.graph();
    QVERIFY2(g.node("plate") && std::abs(g.node("plate")->position->y - 0.2) < 0.01,
             nlohmann::json(g).dump().c_str());
    QVERIFY(Belief::isRemembered(*g.node("plate")));
    std::string other;
    for (const auto& n : g.nodes) {
        other = n.category == "plate" && n.id != "plate" ? n.id : other;
    }
    QVERIFY2(!other.empty() && std::abs(g.node(other)->position->y + 0.15) < 0.01,
             nlohmann::json(g).dump().c_str());
    b.observe(graphOf({nodeAt("plate", "plate", right), nodeAt("plate_white", "plate", left)}),
              topDown({left, right}), "", std::vector<BeliefStep>{});
    g = b.graph();
    QVERIFY2(g.node("plate") && !Belief::isRemembered(*g.node("plate")) &&
                 std::abs(g.node("plate")->position->y - 0.2) < 0.01,
             nlohmann::json(g).dump().c_str());
    QVERIFY(g.node(other) && std::abs(g.node(other)->position->y + 0.15) < 0.01);
    QVERIFY(!g.contains("plate_white"));
}

void TestBelief::theObjectPutIsTheOneSeenWhereItWasPut() {
    // The back mug is grasped and put into the basket while the front one is missed: the
    // mug in the basket gets the front one's id from perception (the only mug id it has
    // left). The system's own PLACE put the back mug there: it is that one, and the front mug
    // is still where it stood.
    const Box& front = kFrontMug;
    const Box& back = kBackMug;
    const Box& basket = kBasket;
    const Box& inBasket = kMugInBasket;
    SceneNode bin = nodeAt("basket", "basket", basket);
    Belief b(KnowledgeBase::builtIn());
    b.observe(graphOf({nodeAt("mug", "mug", front), nodeAt("mug_2", "mug", back), bin}),
              topDown({front, back, basket}), "", std::vector<BeliefStep>{});
    const Action grasp = Action::grasp(ObjectRef::node("mug_2"));
    b.observe(graphOf({nodeAt("mug", "mug", front), bin}), topDown({front, basket}), "mug_2",
              std::vector<BeliefStep>{{grasp, true}});
    const Action place =
        Action::place(ObjectRef::node("mug_2"), PlaceRelation::In, ObjectRef::node("basket"));
    SceneGraph after = graphOf({bin, nodeAt("mug", "mug", inBasket)});
    after.edges.back() = {"mug", Relation::Inside, "basket"};
    b.observe(after, topDown({front, basket, inBasket}), "",
              std::vector<BeliefStep>{{place, true}});
    const SceneGraph g = b.graph();
    QVERIFY2(g.hasRelation("mug_2", Relation::Inside, "basket"), nlohmann::json(g).dump().c_str());
    QVERIFY2(g.node("mug") && std::abs(g.node("mug")->position->x + 0.1) < 0.01 &&
                 Belief::isRemembered(*g.node("mug")),
             nlohmann::json(g).dump().c_str());
}

void TestBelief::theObjectPutOnItsOwnSupportIsNotATwinThatJumped() {
    // The front mug is grasped; the next frame shows the back one, missed till then, under the
    // id perception gave the front one (so the belief names it mug_b). The held mug is put on
    // the table elsewhere, and the next frame misses the back mug again: the one seen, under
    // the id that meant mug_b, is the one put, on the table like its twin (it took mug_b's
    // track, jumped 30 cm by no step and went under a third id, and the planner then put
    // "the back mug", that was the front one, on the plate). Seen again, the twin is mug_b.
    const Box& front = kFrontMug;
    const Box& back = kBackMug;
    const Box put{{0.0, -0.25, 0.05}, {0.08, 0.08, 0.1}};
    const auto mugs = [](const SceneGraph& g) {
        std::map<std::string, double> out;
        for (const auto& n : g.nodes) {
            if (n.category == "mug") {
                out[n.id] = n.position->y;
            }
        }
        return out;
    };
    Belief b(KnowledgeBase::builtIn());
    for (int frame = 0; frame < 2; ++frame) {
        b.observe(graphOf({nodeAt("mug", "mug", front)}), topDown({front}), "",
                  std::vector<BeliefStep>{});
    }
    const Action grasp = Action::grasp(ObjectRef::node("mug"));
    b.observe(graphOf({nodeAt("mug", "mug", back)}), topDown({back}), "mug",
              std::vector<BeliefStep>{{grasp, true}});
    const Action place =
        Action::place(ObjectRef::node("mug"), PlaceRelation::On, ObjectRef::node("table"));
    std::string twin;
    for (const auto& [id, y] : mugs(b.graph())) {
        twin = id != "mug" ? id : twin;
    }
    b.observe(graphOf({nodeAt("mug", "mug", put)}), topDown({back, put}), "",
              std::vector<BeliefStep>{{place, true}});
    SceneGraph g = b.graph();
    auto seen = mugs(g);
    QVERIFY2(seen.count("mug") && std::abs(seen["mug"] + 0.25) < 0.01,
             nlohmann::json(g).dump().c_str());
    // The twin seen once and missed now is a doubt, not a track that jumped.
    QVERIFY2(seen.size() == 1 || (seen.size() == 2 && std::abs(seen[twin] - 0.1) < 0.01),
             nlohmann::json(g).dump().c_str());
    // Both seen: each keeps its id.
    b.observe(graphOf({nodeAt("mug", "mug", put), nodeAt("mug_2", "mug", back)}),
              topDown({back, put}), "", std::vector<BeliefStep>{});
    g = b.graph();
    seen = mugs(g);
    QVERIFY2(seen.size() == 2 && std::abs(seen["mug"] + 0.25) < 0.01 && seen.count(twin) &&
                 std::abs(seen[twin] - 0.1) < 0.01,
             nlohmann::json(g).dump().c_str());
}

void TestBelief::aPlateFoundInEveryOtherFrameIsKept() {
    // A flat plate half hidden by what lies on it: the detector finds it in every other frame.
    // Seen once and missed by the next view it is doubted (a phantom, maybe); found there again,
    // the earlier sight confirms it, so the next miss keeps it (the goal naming the plate was
    // "impossible" whenever a frame missed it).
    const Box plate{{0.05, 0.02, 0.01}, {0.2, 0.2, 0.02}};
    const Frame view = topDown({plate});
    Belief b(KnowledgeBase::builtIn());
    b.observe(graphOf({nodeAt("plate", "plate", plate)}), view, "", std::vector<BeliefStep>{});
    b.observe(graphOf({}), view, "", std::vector<BeliefStep>{});
    QVERIFY(!b.graph().contains("plate"));
    QCOMPARE(b.doubts().size(), std::size_t{1});
    b.observe(graphOf({nodeAt("plate", "plate", plate)}), view, "", std::vector<BeliefStep>{});
    b.observe(graphOf({}), view, "", std::vector<BeliefStep>{});
    QVERIFY2(b.graph().contains("plate"), nlohmann::json(b.graph()).dump().c_str());
}

void TestBelief::aFlatObjectLostInTheDepthIsKeptWhereItsColourShows() {
    // A white plate on a gray table. The detector misses it, and the depth, noisy by a
    // centimetre on a poor day, shows nothing of its 2 cm above the table: by depth alone its
    // place is empty, and the goal naming the plate became "impossible". The image still shows
    // white there: it is kept. Once the table's own colour shows there, it is gone.
    SceneNode plate = nodeAt("plate", "plate", kPlate);
    plate.color = "white";
    Frame seen = topDown({kPlate});
    paint(seen, kPlate, {250, 250, 250});
    Belief b(KnowledgeBase::builtIn());
    for (int frame = 0; frame < 2; ++frame) {
        b.observe(graphOf({plate}), seen, "", std::vector<BeliefStep>{});
    }
    Frame lost = topDown({});
    paint(lost, kPlate, {250, 250, 250});
    b.observe(graphOf({}), lost, "", std::vector<BeliefStep>{});
    const SceneGraph g = b.graph();
    QVERIFY2(g.node("plate") && Belief::isRemembered(*g.node("plate")),
             nlohmann::json(g).dump().c_str());
    QVERIFY2(b.tracks().at("plate").keptBecause.find("colour") != std::string::npos,
             b.tracks().at("plate").keptBecause.c_str());
    b.observe(graphOf({}), topDown({}), "", std::vector<BeliefStep>{});
    QVERIFY2(!b.graph().contains("plate"), nlohmann::json(b.graph()).dump().c_str());
}

void TestBelief::twoGraspsOnNothingDropAPhantom() {
    // A detector's blob named "towel", seen twice where a box stands: the planner lifts it to
    // look under it, and the gripper closes on nothing. Once may be a grasp that slipped; twice,
    // with no frame showing the towel meanwhile, it is not there (the planner tried it twelve
    // times and gave up).
    const Box box{{0.05, 0.02, 0.05}, {0.1, 0.1, 0.1}};
    const Frame view = topDown({box});
    Belief b(KnowledgeBase::builtIn());
    SceneGraph seen = graphOf({nodeAt("box", "box", box), nodeAt("towel", "towel", box)});
    b.observe(seen, view, "", std::vector<BeliefStep>{});
    b.observe(seen, view, "", std::vector<BeliefStep>{});
    const Action grasp = Action::grasp(ObjectRef::node("towel"));
    const SceneGraph without = graphOf({nodeAt("box", "box", box)});
    b.observe(without, view, "", std::vector<BeliefStep>{{grasp, false}});
    QVERIFY(b.graph().contains("towel"));
    b.observe(without, view, "", std::vector<BeliefStep>{{grasp, false}});
    QVERIFY2(!b.graph().contains("towel"), nlohmann::json(b.graph()).dump().c_str());
}

void TestBelief::withoutDepthNothingIsBelievedUnseen() {
    // A camera without depth (a webcam) cannot show a place empty: the track is kept for its
    // id, but the graph says only what the frame shows.
    Belief b(KnowledgeBase::builtIn());
    Frame flat = topDown({kApple});
    flat.depth = cv::Mat();
    b.observe(graphOf({nodeAt("apple", "apple", kApple)}), flat, "");
    b.observe(graphOf({}), flat, "");
    QVERIFY(!b.graph().contains("apple"));
    QVERIFY(b.tracks().count("apple"));
    QVERIFY(!b.tracks().at("apple").believed);
}

void TestBelief::whatHoldsASeenObjectIsKeptWhenTheFrameMissesIt() {
    // An open drawer the detector finds in one frame and misses in the next: the apple in it is
    // still in it (not loose on nothing, which would send it into the drawer again), and an
    // apple first seen while the drawer is missed is in it too.
    const Box tray{{0.05, 0.02, 0.05}, {0.3, 0.3, 0.1}};
    SceneNode drawer = nodeAt("drawer_low", "drawer", tray);
    drawer.state = PartState::Open;
    SceneGraph both = graphOf({drawer, nodeAt("apple", "apple", kApple)});
    std::erase_if(both.edges, [](const SceneEdge& e) { return e.from == "apple"; });
    both.edges.push_back({"apple", Relation::Inside, "drawer_low"});
    Belief b(KnowledgeBase::builtIn());
    b.observe(both, topDown({tray, kApple}), "");
    SceneGraph missed = graphOf({nodeAt("apple", "apple", kApple)});
    std::erase_if(missed.edges, [](const SceneEdge& e) { return e.from == "apple"; });
    b.observe(missed, topDown({tray, kApple}), "");
    QVERIFY(b.graph().hasRelation("apple", Relation::Inside, "drawer_low"));
    QVERIFY(b.graph().problems().empty());
    // First seen while the drawer is missed.
    Belief c(KnowledgeBase::builtIn());
    c.observe(graphOf({drawer}), topDown({tray}), "");
    c.observe(graphOf({drawer}), topDown({tray}), "");
    c.observe(missed, topDown({tray, kApple}), "");
    QVERIFY(c.graph().hasRelation("apple", Relation::Inside, "drawer_low"));
}

QTEST_GUILESS_MAIN(TestBelief)
#include "tst_belief.moc"
