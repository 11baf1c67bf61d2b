#include "stroke.h"

#include <algorithm>
#include <cmath>

#include "errors.h"

namespace drapery {

namespace {

bool finite(const Vec3& p) {
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// Splits hits into runs at misses and at jumps much longer than the typical sample step (the ray
// slid off one layer of cloth onto another), and keeps the longest run by arc length.
StrokeProjection keepLongestRun(const std::vector<Vec3>& hits, const std::vector<char>& hit,
                                bool splitJumps) {
    StrokeProjection out;
    std::vector<double> steps;
    for (size_t i = 1; i < hits.size(); ++i)
        if (hit[i] && hit[i - 1]) steps.push_back((hits[i] - hits[i - 1]).norm());
    double typical = 0;
    if (!steps.empty()) {
        std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
        typical = steps[steps.size() / 2];
    }
    std::vector<std::pair<size_t, size_t>> runs;  // [first, last] sample indices
    double bestLength = -1;
    size_t best = 0;
    size_t start = SIZE_MAX, prev = SIZE_MAX;
    double length = 0;
    auto close = [&](size_t last) {
        if (start == SIZE_MAX) return;
        runs.emplace_back(start, last);
        if (length > bestLength) {
            bestLength = length;
            best = runs.size() - 1;
        }
        start = SIZE_MAX;
        length = 0;
    };
    for (size_t i = 0; i < hits.size(); ++i) {
        if (!hit[i]) {
            ++out.missed;
            continue;
        }
        if (start != SIZE_MAX) {
            const double step = (hits[i] - hits[prev]).norm();
            // A miss in between always splits; a jump splits when it is far beyond the typical
            // step.
            if (prev + 1 != i || (splitJumps && typical > 0 && step > 12 * typical)) {
                close(prev);
            } else {
                length += step;
            }
        }
        if (start == SIZE_MAX) start = i;
        prev = i;
    }
    close(prev);
    if (runs.empty()) return out;
    size_t kept = 0;
    for (size_t i = runs[best].first; i <= runs[best].second; ++i)
        if (hit[i]) {
            out.points.push_back(hits[i]);
            ++kept;
        }
    size_t total = 0;
    for (char h : hit) total += h ? 1 : 0;
    out.discarded = total - kept;
    return out;
}

}  // namespace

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

CameraState fitCamera(const ClothMesh& mesh, const Vec3& toViewer, const Vec3& up,
                      double viewAngle) {
    if (mesh.n_vertices() == 0)
        throw InvalidInputError("the mesh is empty; there is nothing to frame");
    if (!(toViewer.norm() > 0) || !(viewAngle > 0 && viewAngle < 180))
        throw InvalidInputError("the view direction is zero or the view angle is outside (0, 180)");
    Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
    for (auto v : mesh.vertices()) {
        lo.minimize(mesh.point(v));
        hi.maximize(mesh.point(v));
    }
    const Vec3 centre = (lo + hi) * 0.5;
    double radius = (hi - lo).norm() * 0.5;
    if (radius == 0) radius = 1;
    const double distance = radius / std::sin(viewAngle * M_PI / 360.0) / 1.25;
    CameraState c;
    c.valid = true;
    c.focalPoint = centre;
    c.position = centre + toViewer.normalized() * distance;
    c.viewUp = up;
    c.viewAngle = viewAngle;
    return c;
}

StrokeProjection projectScreenStroke(const TriangleBvh& bvh, const CameraState& camera,
                                     double width, double height,
                                     const std::vector<std::array<double, 2>>& screen) {
    std::vector<Vec3> hits(screen.size());
    std::vector<char> hit(screen.size(), 0);
    for (size_t i = 0; i < screen.size(); ++i) {
        if (!std::isfinite(screen[i][0]) || !std::isfinite(screen[i][1])) continue;
        const Ray r = cameraRay(camera, width, height, screen[i][0], screen[i][1]);
        const auto h = bvh.raycast(r.origin, r.direction);
        if (h.triangle < 0) continue;
        hits[i] = h.point;
        hit[i] = 1;
    }
    return keepLongestRun(hits, hit, true);
}

StrokeProjection projectWorldStroke(const TriangleBvh& bvh, const std::vector<Vec3>& points) {
    std::vector<Vec3> hits(points.size());
    std::vector<char> hit(points.size(), 0);
    for (size_t i = 0; i < points.size(); ++i) {
        if (!finite(points[i])) continue;
        const auto h = bvh.closest(points[i]);
        if (h.triangle < 0) continue;
        hits[i] = h.point;
        hit[i] = 1;
    }
    return keepLongestRun(hits, hit, false);
}

}  // namespace drapery
