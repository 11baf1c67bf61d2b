#pragma once
// Plane polylines (screen strokes, traced drawings).

#include <array>
#include <vector>

namespace drapery {

// Resamples a polyline at equal arc-length steps (its ends kept), for projecting onto the cloth.
std::vector<std::array<double, 2>> resamplePolyline(
    const std::vector<std::array<double, 2>>& points, double spacing);

}  // namespace drapery
