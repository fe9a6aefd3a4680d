#pragma once

// The colour of an object's own surface, as a detection's mask and the frame show it, named in
// a small palette ("white", "dark_green", ...), with how sure the naming is.

#include "engine/camera.h"

#include <string>

namespace evlm {

struct SurfaceColour {
    std::string name; ///< palette name; empty without pixels
    /// The share of the surface's pixels whose own colour has that name (0..1): near 1 for an
    /// object of one clear colour, low for one on the border between two names.
    double confidence = 0.0;
};

/// The colour of the surface under `d`'s mask. Pixels near the mask's edge (where a detector's
/// mask strays onto the background or a neighbour) and on the robot are left out. With the
/// frame's lighting and depth, each pixel's shading (from its normal in depth) is divided out
/// and the well-lit pixels decide: a white box's shaded side reads white, not gray. Without
/// them, the brighter half of the pixels decides. The brightest few (highlights) never do.
/// `step` samples every step-th pixel in each direction.
SurfaceColour surfaceColour(const Frame& frame, const Detection& d, int step = 1);

/// The name of a colour for an average RGB (0-255): "red", "dark_green", "white", ...
std::string colorName(double r, double g, double b);

} // namespace evlm
