#pragma once
// The pinhole camera Drapery renders with (VTK's model: a vertical view angle, square pixels, the
// viewport's top-left pixel at (0, 0)), without VTK: rays through pixels, the inverse projection,
// and the framing the view's "fit" gives. The CLI, the tools and the tests pick and project
// through it, so a stroke drawn in the editor and one given to drapery-cli meet the same surface.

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

// The camera that frames the mesh, as the view's "fit" does: looking at its bounding box's
// centre from `toViewer`, at the nearest distance from which every vertex stands within the middle
// 85% of a viewport of this aspect (width / height) both ways, however wide or tall the cloth is.
// The view and the tools without a view (the CLI) frame alike through it.
CameraState fitCamera(const ClothMesh& mesh, const Vec3& toViewer = Vec3(0, 0, 1),
                      const Vec3& up = Vec3(0, 1, 0), double viewAngle = 30.0, double aspect = 1.0);

}  // namespace drapery
