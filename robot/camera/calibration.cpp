#include "robot/camera/calibration.h"

#include "engine/jsonerror.h"

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace evlm::camera {

using nlohmann::json;

namespace {

json intrinsicsJson(const CameraIntrinsics& k) {
    return {{"width", k.width}, {"height", k.height}, {"fx", k.fx},
            {"fy", k.fy},       {"cx", k.cx},         {"cy", k.cy}};
}

json measurementJson(const Measurement& m) {
    return m.known() ? json{{"when", m.when}, {"how", m.how}} : json(nullptr);
}

json matrixJson(const Eigen::Isometry3d& t) {
    json rows = json::array();
    for (int r = 0; r < 4; ++r)
        rows.push_back({t(r, 0), t(r, 1), t(r, 2), t(r, 3)});
    return rows;
}

struct Reader {
    std::string path;
    JsonError fail(const std::string& field, const std::string& problem) const {
        return JsonError(path.empty() ? field : path + ": " + field, problem);
    }
    const json& object(const json& j, const char* key, const std::string& where) const {
        const auto it = j.find(key);
        if (it == j.end() || !it->is_object())
            throw fail(where + key, "is missing or not an object");
        return *it;
    }
    double number(const json& j, const char* key, const std::string& where, double low,
                  double high) const {
        const auto it = j.find(key);
        if (it == j.end() || !it->is_number() || !std::isfinite(it->get<double>()))
            throw fail(where + key, "is missing or not a number");
        const double v = it->get<double>();
        if (v < low || v > high)
            throw fail(where + key, "is out of range (" + std::to_string(v) + ")");
        return v;
    }
    CameraIntrinsics intrinsics(const json& j, const std::string& where) const {
        CameraIntrinsics k;
        k.width = static_cast<int>(number(j, "width", where, 1, 16384));
        k.height = static_cast<int>(number(j, "height", where, 1, 16384));
        k.fx = number(j, "fx", where, 1, 1e6);
        k.fy = number(j, "fy", where, 1, 1e6);
        k.cx = number(j, "cx", where, -1e5, 1e5);
        k.cy = number(j, "cy", where, -1e5, 1e5);
        return k;
    }
    Measurement measurement(const json& j, const std::string& where) const {
        const auto it = j.find("measured");
        if (it == j.end() || it->is_null())
            return {};
        if (!it->is_object() || !it->contains("when") || !(*it)["when"].is_string())
            throw fail(where + "measured", "is not {when, how}");
        Measurement m;
        m.when = (*it)["when"].get<std::string>();
        if (it->contains("how") && (*it)["how"].is_string())
            m.how = (*it)["how"].get<std::string>();
        return m;
    }
    Eigen::Isometry3d matrix(const json& j, const std::string& where) const {
        const auto it = j.find("matrix");
        if (it == j.end() || !it->is_array() || it->size() != 4)
            throw fail(where + "matrix", "is missing or not 4 rows");
        Eigen::Matrix4d m;
        for (std::size_t r = 0; r < 4; ++r) {
            const json& row = (*it)[r];
            if (!row.is_array() || row.size() != 4)
                throw fail(where + "matrix[" + std::to_string(r) + "]", "is not 4 numbers");
            for (std::size_t c = 0; c < 4; ++c) {
                if (!row[c].is_number() || !std::isfinite(row[c].get<double>()))
                    throw fail(where + "matrix[" + std::to_string(r) + "][" + std::to_string(c) +
                                   "]",
                               "is not a number");
                m(static_cast<int>(r), static_cast<int>(c)) = row[c].get<double>();
            }
        }
        const Eigen::Matrix3d R = m.block<3, 3>(0, 0);
        if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0)
            throw fail(where + "matrix", "its rotation is not a rotation (orthonormal, det +1)");
        Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
        t.linear() = R;
        t.translation() = m.block<3, 1>(0, 3);
        return t;
    }
    std::vector<double> numbers(const json& j, const char* key, const std::string& where) const {
        std::vector<double> out;
        const auto it = j.find(key);
        if (it == j.end() || it->is_null())
            return out;
        if (!it->is_array())
            throw fail(where + key, "is not a list of numbers");
        for (const json& v : *it) {
            if (!v.is_number() || !std::isfinite(v.get<double>()))
                throw fail(where + key, "holds something other than numbers");
            out.push_back(v.get<double>());
        }
        return out;
    }
};

std::time_t parseIso(const std::string& iso) {
    std::tm tm{};
    std::istringstream in(iso);
    in >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
    if (in.fail())
        return -1;
    return timegm(&tm);
}

double angleDeg(const Eigen::Matrix3d& R) {
    return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI;
}

} // namespace

json toJson(const Calibration& c) {
    json j = {{"format", "explorevlm-calibration"},
              {"version", Calibration::kVersion},
              {"rig", c.rig},
              {"colour",
               {{"intrinsics", intrinsicsJson(c.colour)},
                {"distortion", c.colourDistortion},
                {"rms_px", c.colourRmsPixels},
                {"measured", measurementJson(c.colourMeasured)}}},
              {"depth_to_colour",
               {{"matrix", matrixJson(c.depthToColour)},
                {"measured", measurementJson(c.extrinsicMeasured)}}},
              {"camera_to_base",
               {{"matrix", matrixJson(c.cameraToBase)},
                {"measured", measurementJson(c.handEyeMeasured)},
                {"residual_rotation_deg", c.handEyeRotationDeg},
                {"residual_translation_mm", c.handEyeTranslationMm}}}};
    j["depth"] = c.depth ? json{{"intrinsics", intrinsicsJson(*c.depth)},
                                {"measured", measurementJson(c.depthMeasured)}}
                         : json(nullptr);
    return j;
}

Calibration calibrationFromJson(const json& j) {
    return [&] {
        Reader r;
        if (!j.is_object())
            throw r.fail("(top)", "is not a JSON object");
        if (!j.contains("version") || !j["version"].is_number_integer())
            throw r.fail("version", "is missing; this build reads calibration files of version 1");
        if (j["version"].get<long long>() != Calibration::kVersion)
            throw r.fail("version", "is " + std::to_string(j["version"].get<long long>()) +
                                        "; this build reads version 1");
        Calibration c;
        if (j.contains("rig") && j["rig"].is_string())
            c.rig = j["rig"].get<std::string>();
        const json& colour = r.object(j, "colour", "");
        c.colour = r.intrinsics(r.object(colour, "intrinsics", "colour."), "colour.intrinsics.");
        c.colourDistortion = r.numbers(colour, "distortion", "colour.");
        if (!c.colourDistortion.empty() && c.colourDistortion.size() != 4 &&
            c.colourDistortion.size() != 5 && c.colourDistortion.size() != 8)
            throw r.fail("colour.distortion", "must hold 4, 5 or 8 coefficients (OpenCV's order)");
        if (colour.contains("rms_px") && colour["rms_px"].is_number())
            c.colourRmsPixels = colour["rms_px"].get<double>();
        c.colourMeasured = r.measurement(colour, "colour.");
        if (j.contains("depth") && !j["depth"].is_null()) {
            const json& depth = r.object(j, "depth", "");
            c.depth = r.intrinsics(r.object(depth, "intrinsics", "depth."), "depth.intrinsics.");
            c.depthMeasured = r.measurement(depth, "depth.");
        }
        if (j.contains("depth_to_colour") && !j["depth_to_colour"].is_null()) {
            const json& e = r.object(j, "depth_to_colour", "");
            c.depthToColour = r.matrix(e, "depth_to_colour.");
            c.extrinsicMeasured = r.measurement(e, "depth_to_colour.");
        }
        const json& he = r.object(j, "camera_to_base", "");
        c.cameraToBase = r.matrix(he, "camera_to_base.");
        c.handEyeMeasured = r.measurement(he, "camera_to_base.");
        c.handEyeRotationDeg = r.numbers(he, "residual_rotation_deg", "camera_to_base.");
        c.handEyeTranslationMm = r.numbers(he, "residual_translation_mm", "camera_to_base.");
        return c;
    }();
}

Calibration readCalibration(const std::string& path) {
    std::ifstream in(path);
    if (!in)
        throw JsonError(path, "cannot be read; calibrate the rig (Tools › Calibrate) or give "
                              "its calibration file");
    std::stringstream text;
    text << in.rdbuf();
    const json j = json::parse(text.str(), nullptr, false);
    if (j.is_discarded())
        throw JsonError(path, "is not valid JSON");
    try {
        return calibrationFromJson(j);
    } catch (const JsonError& e) {
        throw JsonError(path + ": " + e.path(), e.problem());
    }
}

bool writeCalibration(const std::string& path, const Calibration& c) {
    const std::string temporary = path + ".part";
    {
        std::ofstream out(temporary);
        if (!out)
            return false;
        out << toJson(c).dump(2) << "\n";
        if (!out)
            return false;
    }
    std::error_code ec;
    std::filesystem::rename(temporary, path, ec);
    return !ec;
}

Calibration typicalD435() {
    Calibration c;
    c.rig = "typical RealSense D435 (not measured)";
    c.colour = CameraIntrinsics{}; // the reference's 612 / 611 / 314 / 238
    c.depth = CameraIntrinsics{640, 480, 384.0, 384.0, 320.0, 236.0};
    c.depthToColour.translation() = Eigen::Vector3d(0.015, 0.0, 0.0); // the D435's baseline
    return c;
}

std::string nowIso() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buffer[32];
    std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buffer;
}

std::vector<std::string> calibrationWarnings(const Calibration& c, const std::string& now,
                                             int maxAgeDays) {
    std::vector<std::string> out;
    const std::time_t nowT = parseIso(now);
    const auto check = [&](const Measurement& m, const std::string& what) {
        if (!m.known()) {
            out.push_back(what + " was never measured");
            return;
        }
        const std::time_t then = parseIso(m.when);
        if (then < 0) {
            out.push_back(what + " has no readable date (" + m.when + ")");
        } else if (nowT >= 0 && nowT - then > static_cast<std::time_t>(maxAgeDays) * 86400) {
            out.push_back(what + " is " + std::to_string((nowT - then) / 86400) +
                          " days old; measure it again");
        }
    };
    check(c.colourMeasured, "the colour camera's intrinsics");
    check(c.handEyeMeasured, "the camera's pose on the robot (hand-eye)");
    if (c.depth)
        check(c.extrinsicMeasured, "depth → colour");
    return out;
}

// ------------------------------------------------------------------------------------------

std::vector<cv::Point3f> Board::corners() const {
    std::vector<cv::Point3f> out;
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
            out.emplace_back(static_cast<float>(c * square), static_cast<float>(r * square), 0.f);
    return out;
}

std::vector<cv::Point2f> findBoard(const cv::Mat& rgb, const Board& board) {
    if (rgb.empty())
        return {};
    cv::Mat grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    std::vector<cv::Point2f> corners;
    const bool found = cv::findChessboardCorners(
        grey, cv::Size(board.cols, board.rows), corners,
        cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
    if (!found)
        return {};
    cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
    return corners;
}

IntrinsicsResult calibrateIntrinsics(const std::vector<std::vector<cv::Point2f>>& views,
                                     const Board& board, cv::Size image, bool withDistortion) {
    if (views.size() < 3) {
        throw std::invalid_argument(
            "intrinsics need at least 3 views of the board (" + std::to_string(views.size()) +
            " so far); 10 or more, tilted different ways, give a focal length to a fraction of a "
            "pixel");
    }
    std::vector<std::vector<cv::Point3f>> objects(views.size(), board.corners());
    cv::Mat K =
        (cv::Mat_<double>(3, 3) << 600, 0, image.width / 2.0, 0, 600, image.height / 2.0, 0, 0, 1);
    cv::Mat dist = cv::Mat::zeros(5, 1, CV_64F);
    std::vector<cv::Mat> rvecs, tvecs;
    int flags = cv::CALIB_USE_INTRINSIC_GUESS;
    if (!withDistortion)
        flags |=
            cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3;
    IntrinsicsResult out;
    out.rmsPixels = cv::calibrateCamera(objects, views, image, K, dist, rvecs, tvecs, flags);
    out.intrinsics.width = image.width;
    out.intrinsics.height = image.height;
    out.intrinsics.fx = K.at<double>(0, 0);
    out.intrinsics.fy = K.at<double>(1, 1);
    out.intrinsics.cx = K.at<double>(0, 2);
    out.intrinsics.cy = K.at<double>(1, 2);
    if (withDistortion)
        out.distortion.assign(dist.begin<double>(), dist.end<double>());
    for (std::size_t i = 0; i < views.size(); ++i) {
        std::vector<cv::Point2f> projected;
        cv::projectPoints(objects[i], rvecs[i], tvecs[i], K, dist, projected);
        double sum = 0;
        for (std::size_t k = 0; k < projected.size(); ++k) {
            const cv::Point2f d = projected[k] - views[i][k];
            sum += d.dot(d);
        }
        out.perViewPixels.push_back(std::sqrt(sum / std::max<std::size_t>(1, projected.size())));
    }
    return out;
}

std::optional<Eigen::Isometry3d> boardInCamera(const std::vector<cv::Point2f>& corners,
                                               const Board& board, const CameraIntrinsics& k,
                                               const std::vector<double>& distortion) {
    if (corners.size() != static_cast<std::size_t>(board.cols * board.rows))
        return std::nullopt;
    const cv::Mat K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    cv::Mat dist = distortion.empty() ? cv::Mat() : cv::Mat(distortion).clone();
    cv::Mat rvec, tvec;
    if (!cv::solvePnP(board.corners(), corners, K, dist, rvec, tvec, false, cv::SOLVEPNP_IPPE))
        return std::nullopt;
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    Eigen::Matrix3d Re;
    cv::cv2eigen(R, Re);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Re;
    t.translation() = Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    return t;
}

HandEyeResult calibrateHandEye(const std::vector<Eigen::Isometry3d>& toolInBase,
                               const std::vector<Eigen::Isometry3d>& boardInCamera) {
    if (toolInBase.size() != boardInCamera.size())
        throw std::invalid_argument("hand-eye needs a tool pose for every view of the board");
    if (toolInBase.size() < 3)
        throw std::invalid_argument("hand-eye needs at least 3 poses (" +
                                    std::to_string(toolInBase.size()) +
                                    " so far); 10 or more, turned about different axes");
    // Eye-to-hand: give OpenCV base → tool where it expects tool → base; it then returns
    // camera → base where it would return camera → tool.
    std::vector<cv::Mat> Rg, tg, Rt, tt;
    for (std::size_t i = 0; i < toolInBase.size(); ++i) {
        const Eigen::Isometry3d baseInTool = toolInBase[i].inverse();
        cv::Mat R, t;
        cv::eigen2cv(Eigen::Matrix3d(baseInTool.linear()), R);
        cv::eigen2cv(Eigen::Vector3d(baseInTool.translation()), t);
        Rg.push_back(R);
        tg.push_back(t);
        cv::Mat Rb, tb;
        cv::eigen2cv(Eigen::Matrix3d(boardInCamera[i].linear()), Rb);
        cv::eigen2cv(Eigen::Vector3d(boardInCamera[i].translation()), tb);
        Rt.push_back(Rb);
        tt.push_back(tb);
    }
    cv::Mat R, t;
    cv::calibrateHandEye(Rg, tg, Rt, tt, R, t, cv::CALIB_HAND_EYE_PARK);
    HandEyeResult out;
    Eigen::Matrix3d Re;
    Eigen::Vector3d te;
    cv::cv2eigen(R, Re);
    cv::cv2eigen(t, te);
    out.cameraToBase.linear() = Re;
    out.cameraToBase.translation() = te;
    // The board on the tool, as each pose sees it; their spread is the residual.
    std::vector<Eigen::Isometry3d> boardOnTool;
    Eigen::Vector3d meanT = Eigen::Vector3d::Zero();
    Eigen::Vector4d meanQ = Eigen::Vector4d::Zero();
    for (std::size_t i = 0; i < toolInBase.size(); ++i) {
        const Eigen::Isometry3d b = toolInBase[i].inverse() * out.cameraToBase * boardInCamera[i];
        boardOnTool.push_back(b);
        meanT += b.translation();
        Eigen::Quaterniond q(b.linear());
        if (i > 0 && q.coeffs().dot(meanQ) < 0)
            q.coeffs() *= -1;
        meanQ += q.coeffs();
    }
    meanT /= static_cast<double>(boardOnTool.size());
    Eigen::Quaterniond mean(meanQ.normalized());
    out.boardToTool.linear() = mean.toRotationMatrix();
    out.boardToTool.translation() = meanT;
    for (const Eigen::Isometry3d& b : boardOnTool) {
        out.rotationDeg.push_back(angleDeg(out.boardToTool.linear().transpose() * b.linear()));
        out.translationMm.push_back((b.translation() - meanT).norm() * 1000.0);
    }
    std::vector<double> sorted = out.translationMm;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    for (std::size_t i = 0; i < out.translationMm.size(); ++i) {
        if (out.translationMm[i] > std::max(3.0 * median, 5.0) || out.rotationDeg[i] > 2.0)
            out.outliers.push_back(i);
    }
    return out;
}

Eigen::Vector3d boardLookAt(const Eigen::Isometry3d& cameraToBase) {
    return cameraToBase.translation() + 0.75 * cameraToBase.linear().col(2);
}

std::vector<Eigen::Isometry3d> proposeBoardPoses(const Eigen::Isometry3d& cameraToBase,
                                                 const Eigen::Vector3d& lookAt, int count,
                                                 double tiltDeg) {
    std::vector<Eigen::Isometry3d> out;
    const Eigen::Vector3d eye = cameraToBase.translation();
    for (int i = 0; i < count; ++i) {
        // Spread over a small patch around lookAt, tilted about alternating axes.
        const double a = 2.0 * M_PI * i / std::max(1, count);
        // Across the camera's view (to its left and right, nearer and farther), so that the
        // board covers different parts of the image.
        const double reach = (eye - lookAt).norm();
        const Eigen::Vector3d right = cameraToBase.linear().col(0);
        const Eigen::Vector3d down = cameraToBase.linear().col(1);
        const Eigen::Vector3d ahead = cameraToBase.linear().col(2);
        const double r = (i % 2 == 0) ? 1.0 : 0.55;
        const Eigen::Vector3d centre =
            lookAt + reach * (0.22 * r * std::cos(a) * right + 0.16 * r * std::sin(a) * down +
                              0.12 * std::sin(2 * a + 0.5) * ahead);
        // The board faces the camera: the tool's z axis points from the board to the camera's
        // eye... the board's front faces along -z of the tool (the tool looks away from it).
        const Eigen::Vector3d toCamera = (eye - centre).normalized();
        Eigen::Vector3d z = -toCamera;
        // Foreshortening fixes the focal length: every view tilted well away from facing the
        // camera, by 60 to 100 % of the limit.
        const double tilt = tiltDeg * M_PI / 180.0 * (0.6 + 0.2 * (i % 3));
        const Eigen::Vector3d axis =
            Eigen::Vector3d(std::cos(a * 1.7), std::sin(a * 1.7), 0.3).cross(z).normalized();
        z = Eigen::AngleAxisd(tilt, axis) * z;
        Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z);
        if (x.norm() < 1e-6)
            x = Eigen::Vector3d::UnitX();
        x.normalize();
        x = Eigen::AngleAxisd(0.3 * std::sin(a * 3.0), z) * x;
        const Eigen::Vector3d y = z.cross(x);
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.linear().col(0) = x;
        pose.linear().col(1) = y;
        pose.linear().col(2) = z;
        pose.translation() = centre;
        out.push_back(pose);
    }
    return out;
}

} // namespace evlm::camera
