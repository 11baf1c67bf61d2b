#pragma once
// Stroke files for drapery-cli fold: JSON with either world-space points
//   {"points": [[x, y, z], ...]}
// or a camera (in the project file's camera format), its viewport in pixels and screen samples
// in pixels from the viewport's top-left corner
//   {"camera": {...}, "viewport": [width, height], "screen": [[u, v], ...]},
// either with an optional "pressure": [p, ...], a pen's pressure in (0, 1] per sample.

#include <array>
#include <string>
#include <vector>

#include "geometry/triangle_bvh.h"
#include "project_state.h"
#include "sketch/stroke.h"

namespace drapery {

struct StrokeFile {
    std::vector<Vec3> points;
    bool screen = false;
    CameraState camera;
    double viewportWidth = 0, viewportHeight = 0;
    std::vector<std::array<double, 2>> screenPoints;
    std::vector<double> pressure;  // "pressure": one value in (0, 1] per sample, or none
};

// Throws FileFormatError naming the offending entry.
StrokeFile parseStrokeFile(const std::string& json, const std::string& what);
StrokeFile readStrokeFile(const std::string& path);

// The stroke on the surface; for a screen stroke, viewer receives the camera position.
StrokeProjection projectStrokeFile(const StrokeFile& stroke, const TriangleBvh& bvh, Vec3* viewer);

}  // namespace drapery
