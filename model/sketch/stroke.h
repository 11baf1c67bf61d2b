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

#include "geometry/triangle_bvh.h"
#include "project_state.h"

namespace drapery {

struct Ray {
    Vec3 origin{0, 0, 0};
    Vec3 direction{0, 0, -1};  // unit
};

// The ray through pixel (x, y) of a viewport of the given size, (0, 0) at its top-left corner.
// Throws InvalidInputError for an invalid camera or an empty viewport.
Ray cameraRay(const CameraState& camera, double viewportWidth, double viewportHeight, double x,
              double y);

// The pixel (x, y) of a world point in that viewport; false when it is behind the camera.
bool projectToScreen(const CameraState& camera, double viewportWidth, double viewportHeight,
                     const Vec3& p, double& x, double& y);

// The camera the view's "fit" gives (VTK's ResetCamera on the mesh's bounding box, then a 1.25
// dolly): looking at the box's centre from `toViewer`, far enough that the bounding sphere fills
// the vertical view angle. For tools without a view (the CLI) to match the editor's framing.
CameraState fitCamera(const ClothMesh& mesh, const Vec3& toViewer = Vec3(0, 0, 1),
                      const Vec3& up = Vec3(0, 1, 0), double viewAngle = 30.0);

struct StrokeProjection {
    std::vector<Vec3> points;  // on the surface, in stroke order
    size_t missed = 0;         // samples that hit nothing
    size_t discarded = 0;      // hits dropped because they belonged to a shorter run
};

StrokeProjection projectScreenStroke(const TriangleBvh& bvh, const CameraState& camera,
                                     double viewportWidth, double viewportHeight,
                                     const std::vector<std::array<double, 2>>& screen);
// World points: each moved to the closest surface point; non-finite points count as missed.
StrokeProjection projectWorldStroke(const TriangleBvh& bvh, const std::vector<Vec3>& points);

}  // namespace drapery
