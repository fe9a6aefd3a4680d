#pragma once

// A camera that replays recorded RGB-D frames (engine/framefiles.h): the folder
// `explorevlm-cli render` writes (rgb.png, depth.png, camera.json: one still frame, given again
// at every capture), or a session's frames/ folder (000003.png, 000003_depth.png, camera.json:
// every frame once, in order). A lab's recorded frames become perception's test input.

#include "engine/camera.h"
#include "engine/framefiles.h"

#include <string>
#include <vector>

namespace evlm::camera {

class FolderCamera : public Camera {
public:
    /// Reads the folder's list of frames and its camera.json; throws std::runtime_error naming
    /// the folder and what it lacks.
    explicit FolderCamera(std::string folder);

    std::string description() const override;
    /// The next frame; a still folder gives its one frame every time, a recording ends with an
    /// error after its last one (nothing is made up).
    Frame capture() override;

    std::size_t frameCount() const { return m_frames.size(); }

private:
    struct Files {
        std::string rgb;
        std::string depth; ///< empty when the recording has none
    };
    std::string m_folder;
    CameraFile m_camera;
    std::vector<Files> m_frames;
    std::size_t m_next = 0;
    std::int64_t m_sequence = 0;
};

} // namespace evlm::camera
