#include "robot/sim/calibrationboard.h"

namespace evlm::sim {

Eigen::Isometry3d boardOnTool(const camera::Board& b) {
    // The board's frame: x along the tool's x, y along the tool's y, its front facing -z of the
    // tool (towards the camera when the tool looks away from it); its first inner corner
    // offset so that the board's middle is on the tool's axis.
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() =
        Eigen::Vector3d(-(b.cols - 1) * b.square / 2.0, -(b.rows - 1) * b.square / 2.0, -0.03);
    return t;
}

std::vector<ExtraBox> boardBoxes(const camera::Board& b, const Eigen::Isometry3d& boardInBase) {
    std::vector<ExtraBox> out;
    const Eigen::Matrix3d R = boardInBase.linear();
    // The plate, 2 mm thick, just behind the squares (+z of the board is away from its front).
    ExtraBox plate;
    plate.size = Eigen::Vector3d((b.cols + 3) * b.square, (b.rows + 3) * b.square, 0.002);
    plate.centre = boardInBase * Eigen::Vector3d((b.cols - 1) * b.square / 2.0,
                                                 (b.rows - 1) * b.square / 2.0, 0.0015);
    plate.rotation = R;
    plate.rgb = {0.95f, 0.95f, 0.95f};
    out.push_back(plate);
    // (cols + 1) x (rows + 1) squares; the black ones drawn, 1 mm proud of the plate.
    for (int j = 0; j <= b.rows; ++j) {
        for (int i = 0; i <= b.cols; ++i) {
            if ((i + j) % 2 != 0)
                continue;
            ExtraBox s;
            s.size = Eigen::Vector3d(b.square, b.square, 0.001);
            s.centre =
                boardInBase * Eigen::Vector3d((i - 0.5) * b.square, (j - 0.5) * b.square, 0.0);
            s.rotation = R;
            s.rgb = {0.03f, 0.03f, 0.03f};
            out.push_back(s);
        }
    }
    return out;
}

} // namespace evlm::sim
