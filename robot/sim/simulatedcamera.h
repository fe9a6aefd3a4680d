#pragma once

// The simulated D435 and the simulated detector (the stand-in for GroundedSAM2). The camera
// renders the world; the detector turns the exact instance image into masks, boxes and labels
// of what is visible in it, so hidden objects (in a closed drawer, under a towel) are not found,
// just as in the lab.

#include "engine/camera.h"
#include "robot/sim/perceptionnoise.h"
#include "robot/sim/renderer.h"

#include <functional>
#include <map>
#include <memory>

namespace evlm::sim {

class SimulatedCamera : public Camera {
public:
    /// `renderer` may be shared between cameras; one is made when none is given.
    explicit SimulatedCamera(const World& world, CameraSetup setup = {},
                             std::shared_ptr<SceneRenderer> renderer = {});

    std::string description() const override { return "simulated RealSense D435"; }
    Frame capture() override;

    const CameraSetup& setup() const { return m_setup; }
    const World& world() const { return m_world; }

    /// How far the camera and its detector fall short of perfect (none by default), and the
    /// seed of their noise: depth noise and the calibration error are the camera's, the
    /// detector's mistakes are drawn by SimulatedDetector from the same profile and seed.
    void setNoise(PerceptionNoise noise, std::uint64_t seed);
    const PerceptionNoise& noise() const { return m_noise; }
    std::uint64_t noiseSeed() const { return m_noiseSeed; }
    /// "Mesa llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5"
    std::string rendererDescription() const { return m_renderer->glDescription(); }

    /// The ground truth behind the last frame: which world object each instance id is. Only
    /// the simulated detector and tests read it; perception never does.
    struct Truth {
        std::int64_t sequence = -1;
        cv::Mat ids;                         ///< CV_16UC1, as RenderedImages::ids
        std::vector<std::string> objectIds;  ///< [k - 1] is instance k
        std::vector<std::string> categories; ///< [k - 1] is instance k's category
        /// [k - 1]: the pixels instance k's box would cover with nothing in front of it (the
        /// hull of its corners in the image), to tell how much of it is hidden.
        std::vector<double> silhouettePixels;
        Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity(); ///< the true pose
        /// [k]: how many pixels instance k shows ([0]: the background).
        std::vector<int> pixelsPerInstance() const;
    };
    const Truth& lastTruth() const { return m_truth; }

    /// Boxes drawn beside the world at each capture (the calibration board the simulated
    /// gripper holds); asked for on the capturing thread. Empty: none.
    void setExtras(std::function<std::vector<ExtraBox>()> extras) { m_extras = std::move(extras); }
    /// The arm as the camera sees it, asked for at each capture (on the capturing thread): its
    /// shapes at the robot's pose (armShapes), drawn with instance id kArmInstance so the
    /// detector leaves them out. Empty: no arm in view. Not drawn while extras are (the board).
    void setArm(std::function<std::vector<ExtraBox>()> arm) { m_arm = std::move(arm); }

private:
    const World& m_world;
    CameraSetup m_setup;
    std::shared_ptr<SceneRenderer> m_renderer;
    std::int64_t m_sequence = 0;
    Truth m_truth;
    std::function<std::vector<ExtraBox>()> m_extras;
    std::function<std::vector<ExtraBox>()> m_arm;
    PerceptionNoise m_noise;
    std::uint64_t m_noiseSeed = 1;
};

class SimulatedDetector : public Detector {
public:
    /// Objects with fewer visible pixels than `minPixels` go undetected, as small slivers do.
    explicit SimulatedDetector(const SimulatedCamera& camera, int minPixels = 40);

    /// Detects in a frame the camera just captured; throws std::invalid_argument for a frame
    /// that is not the camera's last (the truth behind it is gone).
    std::vector<Detection> detect(const Frame& frame) override;

private:
    std::vector<Detection> perturbed(std::vector<Detection> exact, const std::vector<int>& pixels,
                                     const std::vector<std::size_t>& instances,
                                     std::int64_t sequence);
    const std::vector<std::string>& similarTo(const std::string& category);

    const SimulatedCamera& m_camera;
    int m_minPixels;
    std::map<std::string, std::vector<std::string>> m_similar;
};

/// The detector's phrase for a category: "pepsi_can" becomes "pepsi can".
std::string detectorLabel(const std::string& category);

} // namespace evlm::sim
