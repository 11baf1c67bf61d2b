#include "geometry/camera.h"

#include <algorithm>
#include <cmath>

#include "errors.h"

namespace drapery {

Ray cameraRay(const CameraState& c, double width, double height, double x, double y) {
    if (!(width >= 1 && height >= 1) || !std::isfinite(width) || !std::isfinite(height))
        throw InvalidInputError("the viewport must be at least one pixel wide and high");
    if (!finite(c.position) || !finite(c.focalPoint) || !finite(c.viewUp) ||
        !std::isfinite(c.viewAngle) || c.viewAngle <= 0 || c.viewAngle >= 180)
        throw InvalidInputError(
            "the camera has non-finite values or a view angle outside (0, 180)");
    Vec3 forward = c.focalPoint - c.position;
    if (forward.norm() <= 0)
        throw InvalidInputError("the camera's position equals its focal point");
    forward.normalize();
    Vec3 right = forward % c.viewUp;
    if (right.norm() < 1e-12)
        throw InvalidInputError("the camera's view-up is parallel to its view direction");
    right.normalize();
    const Vec3 up = right % forward;
    const double t = std::tan(c.viewAngle * M_PI / 360.0);
    const double nx = (2.0 * x / width - 1.0) * t * (width / height);
    const double ny = (1.0 - 2.0 * y / height) * t;
    Ray r;
    r.origin = c.position;
    r.direction = (forward + nx * right + ny * up).normalized();
    return r;
}

bool projectToScreen(const CameraState& c, double width, double height, const Vec3& p, double& x,
                     double& y) {
    // The inverse of cameraRay.
    const Ray centre = cameraRay(c, width, height, width / 2, height / 2);
    const Vec3 forward = centre.direction;
    const Vec3 right = (forward % c.viewUp).normalized();
    const Vec3 up = right % forward;
    const Vec3 d = p - c.position;
    const double z = d | forward;
    if (z <= 0) return false;
    const double t = std::tan(c.viewAngle * M_PI / 360.0);
    const double nx = (d | right) / (z * t * (width / height)), ny = (d | up) / (z * t);
    x = (nx + 1) / 2 * width;
    y = (1 - ny) / 2 * height;
    return true;
}

CameraState fitCamera(const ClothMesh& mesh, const Vec3& toViewer, const Vec3& up, double viewAngle,
                      double aspect) {
    if (mesh.n_vertices() == 0)
        throw InvalidInputError("the mesh is empty; there is nothing to frame");
    if (!(toViewer.norm() > 0) || !(viewAngle > 0 && viewAngle < 180))
        throw InvalidInputError("the view direction is zero or the view angle is outside (0, 180)");
    if (!(aspect > 0) || !std::isfinite(aspect))
        throw InvalidInputError("the viewport's aspect must be a positive number");
    const Vec3 back = toViewer.normalized();
    Vec3 right = (-back) % up;
    if (right.norm() < 1e-12) right = (-back) % Vec3(0, 0, 1);  // looking along the up vector
    right.normalize();
    const Vec3 upward = right % (-back);
    Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
    for (auto v : mesh.vertices()) {
        lo.minimize(mesh.point(v));
        hi.maximize(mesh.point(v));
    }
    const Vec3 centre = (lo + hi) * 0.5;
    // The nearest camera position on the axis from which every vertex lies within the middle
    // of the picture both ways: a vertex at lateral offsets (x, y) and depth offset z towards the
    // camera needs distance z + x / (tan_h m) and z + y / (tan_v m).
    const double margin = 0.85;
    const double tanV = std::tan(viewAngle * M_PI / 360.0), tanH = tanV * aspect;
    double distance = 0, extent = 0;
    for (auto v : mesh.vertices()) {
        const Vec3 o = mesh.point(v) - centre;
        const double z = o | back;
        distance = std::max({distance, z + std::abs(o | right) / (tanH * margin),
                             z + std::abs(o | upward) / (tanV * margin)});
        extent = std::max(extent, o.norm());
    }
    if (!(distance > 0)) distance = extent > 0 ? 2 * extent : 1;  // a single point
    CameraState c;
    c.valid = true;
    c.focalPoint = centre;
    c.position = centre + back * distance;
    c.viewUp = upward;
    c.viewAngle = viewAngle;
    return c;
}

}  // namespace drapery
