#include "robot/camera/foldercamera.h"

#include "engine/jsonerror.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <regex>

namespace evlm::camera {

namespace fs = std::filesystem;

FolderCamera::FolderCamera(std::string folder)
    : m_folder(std::move(folder)) {
    std::error_code ec;
    fs::path dir(m_folder);
    if (!fs::is_directory(dir, ec))
        throw std::runtime_error("the camera folder " + m_folder + " does not exist");
    if (!fs::exists(dir / "rgb.png", ec) && fs::is_directory(dir / "frames", ec))
        dir /= "frames"; // a session folder
    if (fs::exists(dir / "rgb.png", ec)) {
        m_frames.push_back({(dir / "rgb.png").string(), fs::exists(dir / "depth.png", ec)
                                                            ? (dir / "depth.png").string()
                                                            : std::string()});
    } else {
        static const std::regex numbered(R"((\d+)\.png)");
        std::vector<std::pair<long long, fs::path>> found;
        for (const auto& entry : fs::directory_iterator(dir, ec)) {
            std::smatch m;
            const std::string name = entry.path().filename().string();
            if (std::regex_match(name, m, numbered))
                found.emplace_back(std::stoll(m[1].str().substr(0, 18)), entry.path());
        }
        std::sort(found.begin(), found.end());
        for (const auto& [n, path] : found) {
            const fs::path depth = path.parent_path() / (path.stem().string() + "_depth.png");
            m_frames.push_back(
                {path.string(), fs::exists(depth, ec) ? depth.string() : std::string()});
        }
    }
    if (m_frames.empty()) {
        throw std::runtime_error("the camera folder " + dir.string() +
                                 " holds no frames: rgb.png (with depth.png), or numbered "
                                 "frames 000001.png (with 000001_depth.png) as sessions write");
    }
    try {
        m_camera = readCameraFile((dir / "camera.json").string());
    } catch (const JsonError& e) {
        throw std::runtime_error(e.what());
    }
    m_folder = dir.string();
}

std::string FolderCamera::description() const {
    return "recorded frames in " + m_folder + " (" + std::to_string(m_frames.size()) +
           (m_frames.size() == 1 ? " still frame)" : " frames)");
}

Frame FolderCamera::capture() {
    if (m_next >= m_frames.size()) {
        if (m_frames.size() > 1) {
            throw std::runtime_error("the recorded frames in " + m_folder + " ran out after " +
                                     std::to_string(m_frames.size()) +
                                     " (a recording has no frame of what came after it)");
        }
        m_next = 0; // a still folder: the same frame again
    }
    const Files& files = m_frames[m_next++];
    const cv::Mat bgr = cv::imread(files.rgb, cv::IMREAD_COLOR);
    if (bgr.empty())
        throw std::runtime_error(files.rgb + " cannot be read as an image");
    Frame f;
    cv::cvtColor(bgr, f.rgb, cv::COLOR_BGR2RGB);
    f.intrinsics = m_camera.intrinsics;
    f.cameraToBase = m_camera.cameraToBase;
    f.lighting = m_camera.lighting;
    f.sequence = ++m_sequence;
    if (f.rgb.cols != f.intrinsics.width || f.rgb.rows != f.intrinsics.height) {
        throw std::runtime_error(files.rgb + " is " + std::to_string(f.rgb.cols) + "x" +
                                 std::to_string(f.rgb.rows) + " but camera.json's intrinsics are " +
                                 std::to_string(f.intrinsics.width) + "x" +
                                 std::to_string(f.intrinsics.height));
    }
    if (files.depth.empty()) {
        f.depth = cv::Mat::zeros(f.rgb.size(), CV_32FC1);
    } else {
        f.depth = readDepthPng(files.depth, m_camera.depthScale);
        if (f.depth.size() != f.rgb.size())
            throw std::runtime_error(files.depth + " is not the size of " + files.rgb);
    }
    return f;
}

} // namespace evlm::camera
