#include "engine/framefiles.h"

#include "engine/jsonerror.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace evlm {

nlohmann::json cameraJson(const Frame& frame) {
    const CameraIntrinsics& k = frame.intrinsics;
    nlohmann::json pose = nlohmann::json::array();
    const Eigen::Matrix4d m = frame.cameraToBase.matrix();
    for (int r = 0; r < 4; ++r) {
        pose.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
    }
    nlohmann::json out = {{"format", "explorevlm-camera"},
                          {"version", 1},
                          {"intrinsics",
                           {{"width", k.width},
                            {"height", k.height},
                            {"fx", k.fx},
                            {"fy", k.fy},
                            {"cx", k.cx},
                            {"cy", k.cy}}},
                          {"camera_to_base", pose},
                          {"depth_scale_m", 0.001}};
    if (frame.lighting) {
        const auto triple = [](const Eigen::Vector3d& v) {
            return nlohmann::json::array({v.x(), v.y(), v.z()});
        };
        out["lighting"] = {{"toward_light", triple(frame.lighting->towardLight)},
                           {"ambient", triple(frame.lighting->ambient)},
                           {"diffuse", triple(frame.lighting->diffuse)}};
    }
    return out;
}

namespace {

Lighting lightingFromJson(const nlohmann::json& j, const std::string& where) {
    const auto fail = [&](const std::string& field, const std::string& problem) {
        return JsonError(where + ": lighting" + (field.empty() ? "" : "." + field), problem);
    };
    if (!j.is_object())
        throw fail("", "is not an object {toward_light, ambient, diffuse}");
    const auto triple = [&](const char* key, double low, double high) {
        const auto it = j.find(key);
        if (it == j.end() || !it->is_array() || it->size() != 3)
            throw fail(key, "is missing or not three numbers");
        Eigen::Vector3d v;
        for (std::size_t i = 0; i < 3; ++i) {
            const auto& x = (*it)[i];
            if (!x.is_number() || !std::isfinite(x.get<double>()) || x.get<double>() < low ||
                x.get<double>() > high)
                throw fail(std::string(key) + "[" + std::to_string(i) + "]",
                           "is not a number from " + std::to_string(static_cast<int>(low)) +
                               " to " + std::to_string(static_cast<int>(high)));
            v[static_cast<int>(i)] = x.get<double>();
        }
        return v;
    };
    Lighting l;
    l.towardLight = triple("toward_light", -1e3, 1e3);
    if (l.towardLight.norm() < 1e-6)
        throw fail("toward_light", "is a direction, not a zero vector");
    l.towardLight.normalize();
    l.ambient = triple("ambient", 0, 10);
    l.diffuse = triple("diffuse", 0, 10);
    if ((l.ambient + l.diffuse).minCoeff() <= 0)
        throw fail("", "lights nothing: ambient plus diffuse is 0 in a channel");
    return l;
}

} // namespace

CameraFile cameraFileFromJson(const nlohmann::json& j, const std::string& where) {
    const auto fail = [&](const std::string& field, const std::string& problem) {
        return JsonError(where + (field.empty() ? "" : ": " + field), problem);
    };
    if (!j.is_object())
        throw fail("", "is not a JSON object with intrinsics and camera_to_base");
    if (j.contains("version") && (!j["version"].is_number_integer() || j["version"] != 1))
        throw fail("version", "this build reads camera files of version 1");
    CameraFile out;
    const auto in = j.find("intrinsics");
    if (in == j.end() || !in->is_object())
        throw fail("intrinsics", "is missing: {width, height, fx, fy, cx, cy}");
    const auto number = [&](const char* key, double low, double high) {
        const auto it = in->find(key);
        if (it == in->end() || !it->is_number())
            throw fail(std::string("intrinsics.") + key, "is missing or not a number");
        const double v = it->get<double>();
        if (!std::isfinite(v) || v < low || v > high)
            throw fail(std::string("intrinsics.") + key,
                       "must be from " + std::to_string(static_cast<long long>(low)) + " to " +
                           std::to_string(static_cast<long long>(high)));
        return v;
    };
    out.intrinsics.width = static_cast<int>(number("width", 1, 16384));
    out.intrinsics.height = static_cast<int>(number("height", 1, 16384));
    out.intrinsics.fx = number("fx", 1, 1e6);
    out.intrinsics.fy = number("fy", 1, 1e6);
    out.intrinsics.cx = number("cx", -1e5, 1e5);
    out.intrinsics.cy = number("cy", -1e5, 1e5);
    const auto pose = j.find("camera_to_base");
    if (pose == j.end() || !pose->is_array() || pose->size() < 3 || pose->size() > 4)
        throw fail("camera_to_base", "is missing or not a 4x4 matrix (rows)");
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    for (std::size_t r = 0; r < pose->size(); ++r) {
        const auto& row = (*pose)[r];
        if (!row.is_array() || row.size() != 4)
            throw fail("camera_to_base[" + std::to_string(r) + "]", "is not a row of 4 numbers");
        for (std::size_t c = 0; c < 4; ++c) {
            if (!row[c].is_number() || !std::isfinite(row[c].get<double>()))
                throw fail("camera_to_base[" + std::to_string(r) + "][" + std::to_string(c) + "]",
                           "is not a number");
            m(static_cast<int>(r), static_cast<int>(c)) = row[c].get<double>();
        }
    }
    const Eigen::Matrix3d R = m.block<3, 3>(0, 0);
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0)
        throw fail("camera_to_base", "its rotation is not a rotation (orthonormal, det +1)");
    out.cameraToBase.matrix() = m;
    out.cameraToBase.matrix().row(3) << 0, 0, 0, 1;
    if (j.contains("depth_scale_m")) {
        if (!j["depth_scale_m"].is_number() || !(j["depth_scale_m"].get<double>() > 0) ||
            j["depth_scale_m"].get<double>() > 1)
            throw fail("depth_scale_m", "must be metres per depth unit, above 0 and at most 1");
        out.depthScale = j["depth_scale_m"].get<double>();
    }
    if (j.contains("lighting")) {
        out.lighting = lightingFromJson(j["lighting"], where);
    }
    return out;
}

CameraFile readCameraFile(const std::string& path) {
    std::ifstream in(path);
    if (!in)
        throw JsonError(path, "cannot be read; a folder of frames needs its camera.json");
    std::stringstream text;
    text << in.rdbuf();
    const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
    if (j.is_discarded())
        throw JsonError(path, "is not valid JSON");
    return cameraFileFromJson(j, path);
}

bool writeDepthPng(const std::string& path, const cv::Mat& depthMetres) {
    if (depthMetres.empty())
        return false;
    cv::Mat mm;
    depthMetres.convertTo(mm, CV_16UC1, 1000.0);
    return cv::imwrite(path, mm);
}

cv::Mat readDepthPng(const std::string& path, double scale) {
    const cv::Mat raw = cv::imread(path, cv::IMREAD_ANYDEPTH);
    if (raw.empty())
        throw std::runtime_error(path + " cannot be read as an image");
    if (raw.type() != CV_16UC1)
        throw std::runtime_error(path + " is not a 16-bit depth image (millimetres)");
    cv::Mat out;
    raw.convertTo(out, CV_32FC1, scale);
    return out;
}

} // namespace evlm
