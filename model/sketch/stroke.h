#pragma once
// Strokes on the cloth surface: screen samples become surface points by casting rays from the
// camera (the same pinhole model VTK renders with: vertical view angle, square pixels) against a
// TriangleBvh of the mesh, so the CLI and the tests need no VTK. World-space strokes are moved to
// their closest surface points. Samples that miss are dropped; when the surviving samples fall into
// several runs (the pen left the cloth, or jumped to another layer of it), the longest run is kept.
//
// Cost: O(n log F) for n samples.

#include <array>
#include <vector>

#include "geometry/camera.h"
#include "geometry/triangle_bvh.h"
#include "project_state.h"

namespace drapery {

struct StrokeProjection {
    std::vector<Vec3> points;    // on the surface, in stroke order
    std::vector<size_t> source;  // the sample each point came from (to carry pen pressure)
    size_t missed = 0;           // samples that hit nothing
    size_t discarded = 0;        // hits dropped because they belonged to a shorter run
};

StrokeProjection projectScreenStroke(const TriangleBvh& bvh, const CameraState& camera,
                                     double viewportWidth, double viewportHeight,
                                     const std::vector<std::array<double, 2>>& screen);
// World points: each moved to the closest surface point; non-finite points count as missed.
StrokeProjection projectWorldStroke(const TriangleBvh& bvh, const std::vector<Vec3>& points);

}  // namespace drapery
