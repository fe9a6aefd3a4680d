// The lab's camera without hardware: V4L2 frames built by hand (YUYV, MJPG, Z16 with known
// intrinsics) for decoding, pairing and depth → colour registration; the folder camera on the
// frames `render` and sessions write; the calibration file; and calibration on the simulated
// rig: the wizard's session recovers the simulated camera's true intrinsics and pose from the
// board the simulated gripper holds.

#include "engine/framefiles.h"
#include "engine/jsonerror.h"
#include "robot/camera/calibration.h"
#include "robot/camera/calibrationrun.h"
#include "robot/camera/foldercamera.h"
#include "robot/camera/v4l2.h"
#include "robot/camera/v4l2camera.h"
#include "robot/rig.h"
#include "robot/sim/calibrationboard.h"
#include "robot/sim/simulatedarm.h"
#include "robot/sim/simulatedcamera.h"
#include "tests/simsupport.h"

#include <QTemporaryDir>
#include <QTest>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>

using namespace evlm;
using namespace evlm::camera;

namespace {

RawFrame z16Frame(const cv::Mat& depth16, int padding = 0) {
    RawFrame f;
    f.width = depth16.cols;
    f.height = depth16.rows;
    f.bytesPerLine = depth16.cols * 2 + padding;
    f.pixelFormat = fourcc("Z16 ");
    f.data.assign(static_cast<std::size_t>(f.bytesPerLine) * f.height, 0xAB);
    for (int v = 0; v < depth16.rows; ++v) {
        for (int u = 0; u < depth16.cols; ++u) {
            const std::uint16_t z = depth16.at<std::uint16_t>(v, u);
            f.data[static_cast<std::size_t>(v) * f.bytesPerLine + 2 * u] = z & 0xff;
            f.data[static_cast<std::size_t>(v) * f.bytesPerLine + 2 * u + 1] = z >> 8;
        }
    }
    return f;
}

double angleBetweenDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI;
}

} // namespace

class TestCameras : public QObject {
    Q_OBJECT

private slots:
    void initTestCase();
    void fourccsAndRoles();
    void yuyvAndMjpgBecomeRgb();
    void z16IsReadLittleEndianWithItsStride();
    void shortFramesAreRefused();
    void depthIsRegisteredToColour();
    void framesArePairedByTimestamp();
    void theFolderCameraReplaysWhatRenderWrites();
    void theFolderCameraReplaysASessionInOrder();
    void theFolderCameraNamesWhatIsMissing();
    void calibrationFilesRoundTripAndNameTheirFaults();
    void staleAndMissingCalibrationIsNamed();
    void theWizardRecoversTheSimulatedCamera();
    void rigsRefuseAnUncalibratedLabCamera();

private:
    QTemporaryDir m_dir;
};

void TestCameras::initTestCase() {
    QVERIFY(m_dir.isValid());
}

void TestCameras::fourccsAndRoles() {
    QCOMPARE(fourccText(fourcc("YUYV")), std::string("YUYV"));
    QCOMPARE(fourcc("Z16 "), 0x2036315Au);
    VideoDevice colour{"/dev/video4", "Intel(R) RealSense(TM) Depth Camera 435 ",
                       "uvcvideo",    "usb",
                       true,          {{fourcc("YUYV"), "YUYV 4:2:2", {{640, 480}}}}};
    VideoDevice depth{"/dev/video2", "Intel(R) RealSense(TM) Depth Camera 435 ",
                      "uvcvideo",    "usb",
                      true,          {{fourcc("Z16 "), "16-bit Depth", {{640, 480}}}}};
    VideoDevice ir{"/dev/video3", "Intel(R) RealSense(TM) Depth Camera 435 ", "uvcvideo", "usb",
                   true,          {{fourcc("GREY"), "8-bit Greyscale", {}}}};
    VideoDevice webcam{"/dev/video0", "HD Webcam", "uvcvideo",
                       "usb",         true,        {{fourcc("MJPG"), "Motion-JPEG", {}}}};
    VideoDevice metadata{"/dev/video1", "HD Webcam", "uvcvideo", "usb", false, {}};
    QCOMPARE(colour.role(), std::string("D435 colour"));
    QCOMPARE(depth.role(), std::string("D435 depth"));
    QCOMPARE(ir.role(), std::string("D435 infrared"));
    QCOMPARE(webcam.role(), std::string("webcam"));
    QCOMPARE(metadata.role(), std::string());
    const V4l2CameraOptions found = findD435({webcam, metadata, ir, depth, colour});
    QCOMPARE(found.colourDevice, std::string("/dev/video4"));
    QCOMPARE(found.depthDevice, std::string("/dev/video2"));
    const V4l2CameraOptions onlyWebcam = findD435({metadata, webcam});
    QCOMPARE(onlyWebcam.colourDevice, std::string("/dev/video0"));
    QVERIFY(onlyWebcam.depthDevice.empty());
    QVERIFY_THROWS_EXCEPTION(V4l2Error, findD435({metadata}));
    // This machine has no camera: the list is empty, not an error.
    QVERIFY(listVideoDevices(m_dir.path().toStdString()).empty());
}

void TestCameras::yuyvAndMjpgBecomeRgb() {
    // A YUYV pair of pure red-ish pixels: Y 76, U 84, V 255 is (255, 0, 0) within rounding.
    RawFrame f;
    f.width = 4;
    f.height = 2;
    f.pixelFormat = fourcc("YUYV");
    f.bytesPerLine = 8;
    for (int i = 0; i < 4; ++i) {
        const std::uint8_t quad[4] = {76, 84, 76, 255};
        f.data.insert(f.data.end(), quad, quad + 4);
    }
    const cv::Mat rgb = colourImage(f);
    QCOMPARE(rgb.size(), cv::Size(4, 2));
    const cv::Vec3b px = rgb.at<cv::Vec3b>(1, 3);
    QVERIFY2(px[0] > 240 && px[1] < 15 && px[2] < 15,
             qPrintable(QString("%1 %2 %3").arg(px[0]).arg(px[1]).arg(px[2])));
    // MJPG: a JPEG of a green image.
    cv::Mat bgr(48, 64, CV_8UC3, cv::Scalar(0, 200, 0));
    std::vector<unsigned char> jpeg;
    QVERIFY(cv::imencode(".jpg", bgr, jpeg));
    RawFrame m;
    m.width = 64;
    m.height = 48;
    m.pixelFormat = fourcc("MJPG");
    m.data = jpeg;
    const cv::Mat green = colourImage(m);
    QCOMPARE(green.size(), cv::Size(64, 48));
    QVERIFY(green.at<cv::Vec3b>(20, 20)[1] > 180 && green.at<cv::Vec3b>(20, 20)[0] < 20);
}

void TestCameras::z16IsReadLittleEndianWithItsStride() {
    cv::Mat depth(3, 5, CV_16UC1);
    for (int v = 0; v < 3; ++v)
        for (int u = 0; u < 5; ++u)
            depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(1000 + 257 * (v * 5 + u));
    depth.at<std::uint16_t>(1, 1) = 0; // invalid stays 0
    const cv::Mat back = depthImage(z16Frame(depth, 6));
    QCOMPARE(cv::countNonZero(back != depth), 0);
    QCOMPARE(back.at<std::uint16_t>(2, 4), static_cast<std::uint16_t>(1000 + 257 * 14));
}

void TestCameras::shortFramesAreRefused() {
    RawFrame f = z16Frame(cv::Mat(4, 4, CV_16UC1, cv::Scalar(500)));
    f.data.resize(f.data.size() - 1);
    QVERIFY_THROWS_EXCEPTION(V4l2Error, depthImage(f));
    RawFrame y;
    y.width = 4;
    y.height = 4;
    y.pixelFormat = fourcc("YUYV");
    y.data.assign(10, 0);
    QVERIFY_THROWS_EXCEPTION(V4l2Error, colourImage(y));
    RawFrame j;
    j.pixelFormat = fourcc("MJPG");
    j.data = {0xff, 0xd8, 0x00};
    QVERIFY_THROWS_EXCEPTION(V4l2Error, colourImage(j));
    RawFrame other;
    other.pixelFormat = fourcc("NV12");
    QVERIFY_THROWS_EXCEPTION(V4l2Error, colourImage(other));
    QVERIFY_THROWS_EXCEPTION(V4l2Error, depthImage(other));
}

void TestCameras::depthIsRegisteredToColour() {
    // A wall at 1.2 m with a box 0.9 m away; the depth camera 15 mm to the colour camera's
    // left, with the D435's own intrinsics on each side.
    const CameraIntrinsics dk{640, 480, 384.0, 384.0, 320.0, 236.0};
    const CameraIntrinsics ck{640, 480, 612.0, 611.0, 314.0, 238.0};
    Eigen::Isometry3d depthToColour = Eigen::Isometry3d::Identity();
    depthToColour.translation() = Eigen::Vector3d(-0.015, 0.0, 0.0);
    // A point of the box's face in the colour camera: X = 0.05, Y = -0.02 at Z = 0.9.
    const Eigen::Vector3d boxPoint(0.05, -0.02, 0.9);
    cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(1200));
    // The box as the depth camera sees it: |X_d| < 0.1, |Y_d| < 0.08 at 0.9 m in its frame.
    for (int v = 0; v < 480; ++v) {
        for (int u = 0; u < 640; ++u) {
            const double x = (u - dk.cx) / dk.fx * 0.9, y = (v - dk.cy) / dk.fy * 0.9;
            if (std::abs(x - 0.05 - 0.015) < 0.1 && std::abs(y + 0.02) < 0.08)
                depth.at<std::uint16_t>(v, u) = 900;
        }
    }
    depth.at<std::uint16_t>(10, 10) = 0;
    const cv::Mat aligned = alignDepthToColour(depth, dk, ck, depthToColour);
    QCOMPARE(aligned.size(), cv::Size(640, 480));
    QCOMPARE(aligned.type(), CV_32FC1);
    // The box's point lands where the colour camera projects it, at its depth.
    const int u = static_cast<int>(std::lround(ck.fx * boxPoint.x() / boxPoint.z() + ck.cx));
    const int v = static_cast<int>(std::lround(ck.fy * boxPoint.y() / boxPoint.z() + ck.cy));
    QVERIFY(std::abs(aligned.at<float>(v, u) - 0.9f) < 1e-4f);
    // The box's edge in colour: X = 0.05 + 0.1 = 0.15 at 0.9 m; beyond it the wall.
    const int edge = static_cast<int>(std::lround(ck.fx * 0.15 / 0.9 + ck.cx));
    QVERIFY(std::abs(aligned.at<float>(v, edge - 3) - 0.9f) < 1e-4f);
    QVERIFY(std::abs(aligned.at<float>(v, edge + 3) - 1.2f) < 1e-4f);
    // Coarser depth leaves no holes in the wall (the colour camera's field is narrower); only
    // beside the box's upright edges does the colour camera see wall the depth camera cannot
    // (the baseline's shadow, 612 * 0.015 * (1/0.9 - 1/1.2) = 2.6 px wide), left unknown.
    int holes = 0, shadow = 0;
    for (int y = 60; y < 420; ++y) {
        for (int x = 60; x < 580; ++x) {
            const bool nearEdge = x >= 270 && x <= 430;
            (nearEdge ? shadow : holes) += aligned.at<float>(y, x) == 0.0f;
        }
    }
    QCOMPARE(holes, 0);
    QVERIFY2(shadow > 150 && shadow < 400, qPrintable(QString::number(shadow)));
}

void TestCameras::framesArePairedByTimestamp() {
    using us = std::chrono::microseconds;
    const std::vector<us> depth{us(1000), us(34000), us(67000)};
    QCOMPARE(nearestInTime(us(36000), depth, us(20000)), std::optional<std::size_t>(1));
    QCOMPARE(nearestInTime(us(60000), depth, us(20000)), std::optional<std::size_t>(2));
    QCOMPARE(nearestInTime(us(200000), depth, us(20000)), std::nullopt);
    QCOMPARE(nearestInTime(us(0), {}, us(20000)), std::nullopt);
}

void TestCameras::theFolderCameraReplaysWhatRenderWrites() {
    // A frame as render writes it: rgb.png, depth.png (mm), camera.json.
    const sim::Scene scene = test::shippedScene("task5_fruit_drawer");
    sim::SimulatedCamera sim(scene.world, {}, robot::sharedSceneRenderer());
    const Frame original = sim.capture();
    const std::string dir = m_dir.filePath("render").toStdString();
    std::filesystem::create_directories(dir);
    cv::Mat bgr;
    cv::cvtColor(original.rgb, bgr, cv::COLOR_RGB2BGR);
    QVERIFY(cv::imwrite(dir + "/rgb.png", bgr));
    QVERIFY(writeDepthPng(dir + "/depth.png", original.depth));
    std::ofstream(dir + "/camera.json") << cameraJson(original).dump(2);

    FolderCamera camera(dir);
    QCOMPARE(camera.frameCount(), std::size_t{1});
    for (int i = 0; i < 2; ++i) { // a still frame, given again
        const Frame f = camera.capture();
        QCOMPARE(cv::norm(f.rgb, original.rgb, cv::NORM_INF), 0.0);
        QVERIFY(cv::norm(f.depth, original.depth, cv::NORM_INF) <= 0.0006); // 1 mm steps
        QCOMPARE(f.intrinsics.fx, original.intrinsics.fx);
        QVERIFY(f.cameraToBase.isApprox(original.cameraToBase, 1e-9));
        QCOMPARE(f.sequence, std::int64_t{i + 1});
        // The lighting goes with the frame: a replay names colours as the live run did.
        QVERIFY(f.lighting && original.lighting);
        QVERIFY(f.lighting->towardLight.isApprox(original.lighting->towardLight, 1e-9));
        QVERIFY(f.lighting->ambient.isApprox(original.lighting->ambient, 1e-9));
        QVERIFY(f.lighting->diffuse.isApprox(original.lighting->diffuse, 1e-9));
    }
    // A lighting that cannot be is named, field and all.
    nlohmann::json j = cameraJson(original);
    j["lighting"]["diffuse"] = {0.7, "bright", 0.7};
    std::ofstream(dir + "/camera.json") << j.dump(2);
    try {
        FolderCamera broken(dir);
        QFAIL("a camera.json with a broken lighting was read");
    } catch (const std::runtime_error& e) {
        QVERIFY2(std::string(e.what()).find("lighting.diffuse[1]") != std::string::npos, e.what());
    }
}

void TestCameras::theFolderCameraReplaysASessionInOrder() {
    const std::string dir = m_dir.filePath("session/frames").toStdString();
    std::filesystem::create_directories(dir);
    Frame f;
    f.rgb = cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 0));
    f.intrinsics = CameraIntrinsics{64, 48, 60, 60, 32, 24};
    std::ofstream(dir + "/camera.json") << cameraJson(f).dump();
    for (int n : {3, 1, 12}) { // written in any order, played by number
        char name[32];
        std::snprintf(name, sizeof name, "/%06d", n);
        cv::Mat img(48, 64, CV_8UC3, cv::Scalar(n * 10, 0, 0));
        QVERIFY(cv::imwrite(dir + name + ".png", img));
        cv::imwrite(dir + name + "_mask00.png", cv::Mat::zeros(48, 64, CV_8UC1));
        if (n != 3)
            QVERIFY(writeDepthPng(dir + name + "_depth.png",
                                  cv::Mat(48, 64, CV_32FC1, cv::Scalar(0.5 + n / 100.0))));
    }
    FolderCamera camera(m_dir.filePath("session").toStdString()); // the session folder itself
    QCOMPARE(camera.frameCount(), std::size_t{3});
    const Frame a = camera.capture();
    const Frame b = camera.capture();
    const Frame c = camera.capture();
    QCOMPARE(int(a.rgb.at<cv::Vec3b>(0, 0)[2]), 10); // written as BGR, read as RGB
    QCOMPARE(int(b.rgb.at<cv::Vec3b>(0, 0)[2]), 30);
    QCOMPARE(int(c.rgb.at<cv::Vec3b>(0, 0)[2]), 120);
    QVERIFY(std::abs(a.depth.at<float>(5, 5) - 0.51f) < 0.001f);
    QCOMPARE(cv::countNonZero(b.depth), 0); // frame 3 has no depth
    try {
        camera.capture();
        QFAIL("a recording went on past its last frame");
    } catch (const std::runtime_error& e) {
        QVERIFY2(std::string(e.what()).find("ran out after 3") != std::string::npos, e.what());
    }
}

void TestCameras::theFolderCameraNamesWhatIsMissing() {
    const auto message = [](const std::string& dir) -> std::string {
        try {
            FolderCamera c(dir);
        } catch (const std::runtime_error& e) {
            return e.what();
        }
        return "(built)";
    };
    QVERIFY(message(m_dir.filePath("nowhere").toStdString()).find("does not exist") !=
            std::string::npos);
    const std::string empty = m_dir.filePath("empty").toStdString();
    std::filesystem::create_directories(empty);
    QVERIFY(message(empty).find("holds no frames") != std::string::npos);
    cv::imwrite(empty + "/rgb.png", cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
    QVERIFY2(message(empty).find("camera.json") != std::string::npos, message(empty).c_str());
    std::ofstream(empty + "/camera.json") << R"({"intrinsics": {"width": 4}})";
    QVERIFY2(message(empty).find("intrinsics.height") != std::string::npos, message(empty).c_str());
    std::ofstream(empty + "/camera.json")
        << R"({"intrinsics": {"width": 8, "height": 8, "fx": 5, "fy": 5, "cx": 4, "cy": 4},
              "camera_to_base": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]})";
    FolderCamera wrongSize(empty);
    QVERIFY_THROWS_EXCEPTION(std::runtime_error, wrongSize.capture());
}

void TestCameras::calibrationFilesRoundTripAndNameTheirFaults() {
    Calibration c = typicalD435();
    c.rig = "cell 2";
    c.colourDistortion = {0.01, -0.02, 0.0, 0.0, 0.003};
    c.colourRmsPixels = 0.21;
    c.colourMeasured = {"2026-12-01T09:00:00Z", "chessboard 8x5, 25 mm, 14 views"};
    c.cameraToBase.linear() =
        Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
    c.cameraToBase.translation() = Eigen::Vector3d(-0.15, 0.02, 0.9);
    c.handEyeMeasured = {"2026-12-01T09:30:00Z", "cv::calibrateHandEye (Park), 12 poses"};
    c.handEyeRotationDeg = {0.1, 0.2};
    c.handEyeTranslationMm = {0.8, 1.1};
    const std::string path = m_dir.filePath("rig.json").toStdString();
    QVERIFY(writeCalibration(path, c));
    const Calibration back = readCalibration(path);
    QCOMPARE(back.rig, c.rig);
    QCOMPARE(back.colour.fx, c.colour.fx);
    QCOMPARE(back.colourDistortion, c.colourDistortion);
    QVERIFY(back.depth.has_value());
    QCOMPARE(back.depth->fx, 384.0);
    QVERIFY(back.cameraToBase.isApprox(c.cameraToBase, 1e-12));
    QVERIFY(back.depthToColour.isApprox(c.depthToColour, 1e-12));
    QCOMPARE(back.handEyeMeasured.how, c.handEyeMeasured.how);
    QCOMPARE(back.handEyeTranslationMm, c.handEyeTranslationMm);

    const auto fault = [&](const std::string& text) -> std::string {
        std::ofstream(path) << text;
        try {
            readCalibration(path);
        } catch (const JsonError& e) {
            return e.what();
        }
        return "(read)";
    };
    nlohmann::json j = toJson(c);
    j["version"] = 2;
    QVERIFY(fault(j.dump()).find("version") != std::string::npos);
    j = toJson(c);
    j["camera_to_base"]["matrix"][0][0] = 3.0;
    QVERIFY(fault(j.dump()).find("camera_to_base.matrix") != std::string::npos);
    j = toJson(c);
    j["colour"]["intrinsics"].erase("fy");
    QVERIFY(fault(j.dump()).find("colour.intrinsics.fy") != std::string::npos);
    j = toJson(c);
    j["colour"]["distortion"] = {1, 2, 3};
    QVERIFY(fault(j.dump()).find("colour.distortion") != std::string::npos);
    QVERIFY(fault("{").find("not valid JSON") != std::string::npos);
}

void TestCameras::staleAndMissingCalibrationIsNamed() {
    Calibration c = typicalD435();
    std::vector<std::string> w = calibrationWarnings(c, "2026-12-15T10:00:00Z");
    QCOMPARE(w.size(), std::size_t{3});
    QVERIFY(w[1].find("hand-eye") != std::string::npos && w[1].find("never") != std::string::npos);
    c.colourMeasured = {"2026-12-01T09:00:00Z", "x"};
    c.handEyeMeasured = {"2026-06-01T09:00:00Z", "y"};
    c.extrinsicMeasured = {"2026-12-10T09:00:00Z", "z"};
    w = calibrationWarnings(c, "2026-12-15T10:00:00Z");
    QCOMPARE(w.size(), std::size_t{1});
    QVERIFY2(w[0].find("197 days old") != std::string::npos, w[0].c_str());
}

void TestCameras::theWizardRecoversTheSimulatedCamera() {
    // The simulated arm holds the board in front of the simulated D435, moved through the
    // poses the wizard proposes; intrinsics and hand-eye come back from the images alone.
    sim::Scene scene = test::shippedScene("task2_bread_plate");
    sim::SimulatedArm arm(scene.world, test::armModel(), {});
    sim::SimulatedCamera camera(scene.world, {}, robot::sharedSceneRenderer());
    const Board board;
    camera.setExtras(
        [&] { return sim::boardBoxes(board, *arm.toolPose() * sim::boardOnTool(board)); });
    const CameraIntrinsics truth = camera.setup().intrinsics;
    const Eigen::Isometry3d truePose = camera.setup().cameraToBase();
    const std::vector<Eigen::Isometry3d> poses =
        proposeBoardPoses(truePose, boardLookAt(truePose), 20);
    CalibrationSession session(board);
    std::atomic<bool> stop{false};
    std::vector<std::string> log;
    const std::size_t added = runPoses(arm, camera, session, poses, stop,
                                       [&](const PoseRunProgress& p) { log.push_back(p.message); });
    QString all;
    for (const auto& l : log)
        all += QString::fromStdString(l) + "\n";
    QVERIFY2(added >= 10, qPrintable(all));

    // Stated tolerances: focal lengths within 0.5 %, principal point within 2 px, the camera's
    // position within 5 mm and its orientation within 0.3°.
    Calibration result;
    session.solveInto(result, false, true);
    QVERIFY2(result.colourRmsPixels < 0.5, qPrintable(QString::number(result.colourRmsPixels)));
    QVERIFY2(std::abs(result.colour.fx - truth.fx) / truth.fx < 0.005,
             qPrintable(QString::number(result.colour.fx)));
    QVERIFY2(std::abs(result.colour.fy - truth.fy) / truth.fy < 0.005,
             qPrintable(QString::number(result.colour.fy)));
    QVERIFY2(std::abs(result.colour.cx - truth.cx) < 2.0,
             qPrintable(QString::number(result.colour.cx)));
    QVERIFY2(std::abs(result.colour.cy - truth.cy) < 2.0,
             qPrintable(QString::number(result.colour.cy)));
    const double positionMm =
        (result.cameraToBase.translation() - truePose.translation()).norm() * 1000;
    const double angle = angleBetweenDeg(result.cameraToBase.linear(), truePose.linear());
    QVERIFY2(positionMm < 5.0, qPrintable(QString::number(positionMm)));
    QVERIFY2(angle < 0.3, qPrintable(QString::number(angle)));
    QCOMPARE(result.handEyeTranslationMm.size(), added);
    QVERIFY(result.handEyeMeasured.how.find("eye-to-hand") != std::string::npos);
    qInfo("recovered fx %.2f (true %.1f), fy %.2f (%.1f), cx %.2f (%.1f), cy %.2f (%.1f), rms "
          "%.3f px; camera position off by %.2f mm, orientation by %.3f deg, from %zu of %zu "
          "poses",
          result.colour.fx, truth.fx, result.colour.fy, truth.fy, result.colour.cx, truth.cx,
          result.colour.cy, truth.cy, result.colourRmsPixels, positionMm, angle, added,
          poses.size());

    // A view without the board is refused with the reason, and nothing is kept.
    camera.setExtras({});
    QVERIFY(session.addView(camera.capture(), arm.toolPose()).find("not in view") !=
            std::string::npos);
    QCOMPARE(session.views().size(), added);
}

void TestCameras::rigsRefuseAnUncalibratedLabCamera() {
    robot::RigConfig c;
    c.camera = "folder";
    QVERIFY(robot::rigProblem(c)->find("--camera-device") != std::string::npos);
    c.cameraDevice = m_dir.path().toStdString();
    QVERIFY(robot::rigProblem(c)->find("simulated detector sees only") != std::string::npos);
    c.detector = "http://127.0.0.1:9/detect";
    c.robot = "ur";
    c.robotAddress = "127.0.0.1";
    QVERIFY(robot::rigProblem(c)->find("cannot watch a live UR") != std::string::npos);
    c.camera = "realsense";
    // No calibration file: the UR must not move on what an unplaced camera sees.
    try {
        robot::makeRig(c);
        QFAIL("a lab rig was built without a hand-eye calibration");
    } catch (const robot::RigError& e) {
        QVERIFY2(std::string(e.what()).find("never measured") != std::string::npos, e.what());
    }
}

QTEST_GUILESS_MAIN(TestCameras)
#include "tst_cameras.moc"
