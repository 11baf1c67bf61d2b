#include "geometry/shadows.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <thread>

namespace drapery {

Vec3 keyLightDirection(const CameraState& camera, double azimuthDeg, double elevationDeg) {
    // VTK camera-light coordinates: x right, y up, z from the focal point toward the camera.
    Vec3 back = camera.position - camera.focalPoint;
    back = back.norm() > 0 ? back / back.norm() : Vec3(0, 0, 1);
    Vec3 up = camera.viewUp - back * (camera.viewUp | back);
    if (up.norm() < 1e-12)
        up = std::abs(back[1]) < 0.9 ? Vec3(0, 1, 0) - back * back[1]
                                     : Vec3(1, 0, 0) - back * back[0];
    up /= up.norm();
    const Vec3 right = up % back;
    const double az = azimuthDeg * M_PI / 180, el = elevationDeg * M_PI / 180;
    Vec3 d = right * (std::sin(az) * std::cos(el)) + up * std::sin(el) +
             back * (std::cos(az) * std::cos(el));
    return d / d.norm();
}

std::vector<float> lightVisibility(const TriangleBvh& occluders, const std::vector<Vec3>& points,
                                   const Vec3& toLight, double bias, const ShadowParams& params) {
    std::vector<float> out(points.size(), 1.0f);
    if (occluders.empty() || points.empty() || !(toLight.norm() > 0)) return out;
    const Vec3 l = toLight / toLight.norm();
    // Directions over the light's disc: a sunflower (Vogel) spiral, the same for every vertex so
    // neighbouring vertices see the same pattern and the penumbra has no noise.
    const int n = std::max(1, params.samples);
    const double spread = std::tan(std::clamp(params.softness, 0.0, 30.0) * M_PI / 180);
    const Vec3 helper = std::abs(l[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    Vec3 u = l % helper;
    u /= u.norm();
    const Vec3 v = l % u;
    std::vector<Vec3> dirs;
    dirs.reserve(size_t(n));
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
        const double r = n == 1 ? 0.0 : spread * std::sqrt((i + 0.5) / n);
        const double a = i * golden;
        Vec3 d = l + u * (r * std::cos(a)) + v * (r * std::sin(a));
        dirs.push_back(d / d.norm());
    }
    const double inf = std::numeric_limits<double>::infinity();
    const float share = 1.0f / float(n);
    const auto range = [&](size_t first, size_t last) {
        for (size_t i = first; i < last; ++i) {
            const Vec3& p = points[i];
            if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
            float lit = 0.0f;
            for (const Vec3& d : dirs)
                if (!occluders.occluded(p + d * bias, d, 0.0, inf)) lit += share;
            out[i] = std::min(1.0f, lit);
        }
    };
    // Every point is independent: split them over the cores (the result does not depend on how).
    const size_t work = points.size() * size_t(n);
    const size_t cores =
        params.threads > 0 ? size_t(params.threads) : std::thread::hardware_concurrency();
    const size_t threads = work < 20000 ? 1 : std::clamp<size_t>(cores, 1, 8);
    std::vector<std::thread> pool;
    const size_t chunk = (points.size() + threads - 1) / threads;
    for (size_t t = 1; t < threads; ++t)
        pool.emplace_back(range, std::min(points.size(), t * chunk),
                          std::min(points.size(), (t + 1) * chunk));
    range(0, std::min(points.size(), chunk));
    for (auto& t : pool) t.join();
    return out;
}

namespace {

// Per-vertex visibility interpolated across triangles turns a shadow edge narrower than a
// triangle (a fold's own shadow has a penumbra of millimetres) into a saw-tooth along the
// triangles. Averaging each vertex with its neighbours a few times widens every edge to about
// `passes` triangles, the least the mesh can show without teeth; regions fully lit or fully
// dark keep exactly 1 and 0.
void smoothOverSurface(std::vector<float>& value,
                       const std::vector<std::array<uint32_t, 3>>& triangles, int passes) {
    const size_t n = value.size();
    std::vector<float> sum(n), next(n);
    std::vector<uint32_t> count(n);
    for (int pass = 0; pass < passes; ++pass) {
        std::fill(sum.begin(), sum.end(), 0.0f);
        std::fill(count.begin(), count.end(), 0u);
        for (const auto& t : triangles) {
            if (t[0] >= n || t[1] >= n || t[2] >= n) continue;
            for (int k = 0; k < 3; ++k) {
                const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
                sum[a] += value[b], ++count[a];
                sum[b] += value[a], ++count[b];
            }
        }
        for (size_t i = 0; i < n; ++i)
            next[i] = count[i] ? 0.5f * value[i] + 0.5f * sum[i] / float(count[i]) : value[i];
        value.swap(next);
    }
}

}  // namespace

std::vector<std::vector<float>> sceneLightVisibility(const std::vector<ShadowSurface>& surfaces,
                                                     const Vec3& toLight,
                                                     const ShadowParams& params) {
    std::vector<Vec3> points;
    std::vector<std::array<uint32_t, 3>> triangles;
    for (const ShadowSurface& s : surfaces) {
        if (!s.casts || !s.points || !s.triangles) continue;
        const uint32_t base = uint32_t(points.size());
        points.insert(points.end(), s.points->begin(), s.points->end());
        for (const auto& t : *s.triangles)
            if (t[0] < s.points->size() && t[1] < s.points->size() && t[2] < s.points->size())
                triangles.push_back({base + t[0], base + t[1], base + t[2]});
    }
    const TriangleBvh occluders(std::move(points), std::move(triangles));
    std::vector<std::vector<float>> out;
    out.reserve(surfaces.size());
    for (const ShadowSurface& s : surfaces) {
        if (!s.points) {
            out.emplace_back();
            continue;
        }
        double sum = 0;
        size_t count = 0;
        if (s.triangles)
            for (const auto& t : *s.triangles)
                for (int k = 0; k < 3; ++k) {
                    const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
                    if (a >= s.points->size() || b >= s.points->size()) continue;
                    const double l = ((*s.points)[a] - (*s.points)[b]).norm();
                    if (std::isfinite(l)) sum += l, ++count;
                }
        const double bias = count ? 0.5 * sum / double(count) : 0.0;
        out.push_back(lightVisibility(occluders, *s.points, toLight, bias, params));
        if (s.triangles && params.softness > 0) smoothOverSurface(out.back(), *s.triangles, 2);
    }
    return out;
}

}  // namespace drapery
