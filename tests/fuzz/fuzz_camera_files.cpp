// The readers of the camera's outside input on arbitrary bytes (the first byte picks the
// reader): a calibration file and a camera.json (only JsonError may leave them), and V4L2
// frames as a driver hands them over, YUYV, MJPG and Z16 (only V4l2Error may leave those).

#include "engine/framefiles.h"
#include "engine/jsonerror.h"
#include "robot/camera/calibration.h"
#include "robot/camera/v4l2.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 3) {
        return 0;
    }
    const std::string text(reinterpret_cast<const char*>(data) + 3, size - 3);
    try {
        switch (data[0] % 5) {
        case 0: {
            const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
            if (!j.is_discarded()) {
                const auto c = evlm::camera::calibrationFromJson(j);
                (void)evlm::camera::toJson(c);
                (void)evlm::camera::calibrationWarnings(c, "2026-12-15T10:00:00Z");
            }
            break;
        }
        case 1: {
            const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
            if (!j.is_discarded()) {
                (void)evlm::cameraFileFromJson(j, "camera.json");
            }
            break;
        }
        default: {
            // A frame of the size the next two bytes give, with the rest as its bytes.
            evlm::camera::RawFrame f;
            f.width = 1 + data[1] % 64;
            f.height = 1 + data[2] % 48;
            f.bytesPerLine = (data[1] & 0x80) ? 0 : f.width * 2 + (data[2] & 7);
            f.data.assign(text.begin(), text.end());
            const char* codes[] = {"YUYV", "MJPG", "Z16 "};
            f.pixelFormat = evlm::camera::fourcc(codes[data[0] % 5 - 2]);
            if (f.pixelFormat == evlm::camera::fourcc("Z16 ")) {
                const cv::Mat depth = evlm::camera::depthImage(f);
                const evlm::CameraIntrinsics k{f.width, f.height,      30.0,
                                               30.0,    f.width / 2.0, f.height / 2.0};
                Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
                t.translation() = Eigen::Vector3d(0.015, 0.0, 0.0);
                (void)evlm::camera::alignDepthToColour(depth, k, k, t);
            } else {
                (void)evlm::camera::colourImage(f);
            }
            break;
        }
        }
    } catch (const evlm::JsonError&) {
    } catch (const evlm::camera::V4l2Error&) {
    }
    return 0;
}
