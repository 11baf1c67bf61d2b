#include "geometry/shadows.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "parallel.h"

namespace drapery {

namespace {

// One chunk per core; under 20,000 rays of work, one thread.
template <class Range>
void splitOverCores(size_t count, size_t raysPerItem, int threads, const Range& range) {
    parallelChunks(count, count * raysPerItem, 20000, threads, range);
}

}  // namespace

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

namespace {

// Where a point's rays start: its footprint. Point i's are samples[first[i] .. first[i + 1]).
struct Footprints {
    std::vector<uint32_t> first{0};
    std::vector<Vec3> samples;
    void add(const Vec3& p) {
        samples.push_back(p);
        first.push_back(uint32_t(samples.size()));
    }
};

// The fraction of each point's rays that reach the light. A point with k footprint samples and n
// light directions sends max(k, n) rays, the r-th from sample r mod k toward direction r mod n: the
// value is then an average over the point's patch of surface as well as over the light's disc.
std::vector<float> visibilityOver(const TriangleBvh& occluders, const Footprints& footprints,
                                  const Vec3& toLight, double bias, const ShadowParams& params) {
    const size_t count = footprints.first.size() - 1;
    std::vector<float> out(count, 1.0f);
    if (occluders.empty() || count == 0 || !(toLight.norm() > 0)) return out;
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
    const auto range = [&](size_t first, size_t last) {
        for (size_t i = first; i < last; ++i) {
            const uint32_t s0 = footprints.first[i], k = footprints.first[i + 1] - s0;
            const Vec3* from = footprints.samples.data() + s0;
            if (k == 0 || !std::isfinite(from[0][0]) || !std::isfinite(from[0][1]) ||
                !std::isfinite(from[0][2]))
                continue;
            const size_t rays = std::max<size_t>(k, size_t(n));
            size_t lit = 0;
            for (size_t r = 0; r < rays; ++r) {
                const Vec3& d = dirs[r % size_t(n)];
                if (!occluders.occluded(from[r % k] + d * bias, d, 0.0, inf)) ++lit;
            }
            out[i] = float(double(lit) / double(rays));
        }
    };
    splitOverCores(count, size_t(n), params.threads, range);
    return out;
}

}  // namespace

std::vector<float> lightVisibility(const TriangleBvh& occluders, const std::vector<Vec3>& points,
                                   const Vec3& toLight, double bias, const ShadowParams& params) {
    Footprints footprints;
    for (const Vec3& p : points) footprints.add(p);
    return visibilityOver(occluders, footprints, toLight, bias, params);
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

namespace {

// One BVH over every casting surface of a scene.
TriangleBvh sceneOccluders(const std::vector<ShadowSurface>& surfaces) {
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
    return TriangleBvh(std::move(points), std::move(triangles));
}

double meanEdgeLength(const ShadowSurface& s) {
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
    return count ? sum / double(count) : 0.0;
}

// Area-weighted vertex normals (zero where a vertex has no finite triangle).
std::vector<Vec3> vertexNormals(const ShadowSurface& s) {
    std::vector<Vec3> n(s.points->size(), Vec3(0, 0, 0));
    if (!s.triangles) return n;
    for (const auto& t : *s.triangles) {
        if (t[0] >= n.size() || t[1] >= n.size() || t[2] >= n.size()) continue;
        const Vec3& a = (*s.points)[t[0]];
        const Vec3 c = ((*s.points)[t[1]] - a) % ((*s.points)[t[2]] - a);
        if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) continue;
        for (uint32_t v : t) n[v] += c;
    }
    for (Vec3& v : n) {
        const double l = v.norm();
        v = l > 0 ? v / l : Vec3(0, 0, 0);
    }
    return n;
}

// Each point's footprint: the point, then a point two thirds of the way to the centroid of each
// triangle around it.
Footprints patchFootprints(const std::vector<Vec3>& points,
                           const std::vector<std::array<uint32_t, 3>>& triangles) {
    const size_t n = points.size();
    std::vector<uint32_t> degree(n + 1, 0);
    for (const auto& t : triangles)
        if (t[0] < n && t[1] < n && t[2] < n)
            for (uint32_t v : t) ++degree[v + 1];
    std::vector<uint32_t> start(n + 1, 0);
    for (size_t i = 0; i < n; ++i) start[i + 1] = start[i] + degree[i + 1];
    std::vector<uint32_t> fill(start.begin(), start.end() - 1), ring(start[n]);
    for (uint32_t t = 0; t < triangles.size(); ++t) {
        const auto& tri = triangles[t];
        if (tri[0] < n && tri[1] < n && tri[2] < n)
            for (uint32_t v : tri) ring[fill[v]++] = t;
    }
    Footprints out;
    out.samples.reserve(n + ring.size());
    for (size_t i = 0; i < n; ++i) {
        out.samples.push_back(points[i]);
        for (uint32_t k = start[i]; k < start[i + 1]; ++k) {
            const auto& tri = triangles[ring[k]];
            const Vec3 c = (points[tri[0]] + points[tri[1]] + points[tri[2]]) / 3.0;
            out.samples.push_back(points[i] + (c - points[i]) * (2.0 / 3.0));
        }
        out.first.push_back(uint32_t(out.samples.size()));
    }
    return out;
}

}  // namespace

std::vector<std::vector<float>> sceneLightVisibility(const std::vector<ShadowSurface>& surfaces,
                                                     const Vec3& toLight,
                                                     const ShadowParams& params) {
    const TriangleBvh occluders = sceneOccluders(surfaces);
    std::vector<std::vector<float>> out;
    out.reserve(surfaces.size());
    for (const ShadowSurface& s : surfaces) {
        if (!s.points) {
            out.emplace_back();
            continue;
        }
        const double bias = 0.5 * meanEdgeLength(s);
        // With several rays per vertex, their starts spread over the vertex's patch (the vertex
        // and points two thirds of the way to its triangles' centroids): the value is then the
        // lit share of the patch, and a shadow edge crossing a triangle falls where it really is
        // instead of on the triangle's edges (which drew the edge as a zig-zag along the mesh).
        Footprints footprints;
        if (params.samples > 1 && s.triangles)
            footprints = patchFootprints(*s.points, *s.triangles);
        else
            for (const Vec3& p : *s.points) footprints.add(p);
        out.push_back(visibilityOver(occluders, footprints, toLight, bias, params));
        if (s.triangles && params.softness > 0)
            smoothOverSurface(out.back(), *s.triangles, s.twoSided ? 6 : 2);
    }
    return out;
}

std::vector<SurfaceOcclusion> sceneAmbientOcclusion(const std::vector<ShadowSurface>& surfaces,
                                                    const OcclusionParams& params) {
    std::vector<SurfaceOcclusion> out(surfaces.size());
    double radius = params.radius;
    if (!(radius > 0) && !surfaces.empty() && surfaces[0].points && !surfaces[0].points->empty()) {
        Vec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
        for (const Vec3& p : *surfaces[0].points)
            if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))
                lo.minimize(p), hi.maximize(p);
        radius = hi[0] >= lo[0] ? 0.08 * (hi - lo).norm() : 0.0;
    }
    const TriangleBvh occluders = sceneOccluders(surfaces);
    // The hemisphere pattern about +z: a Vogel spiral over the disc, lifted (Malley's method
    // gives cosine-weighted directions from evenly spread disc points).
    const int n = std::max(1, params.samples);
    std::vector<Vec3> pattern;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
        const double r = std::sqrt((i + 0.5) / n), a = i * golden;
        pattern.emplace_back(r * std::cos(a), r * std::sin(a), std::sqrt(std::max(0.0, 1 - r * r)));
    }
    for (size_t si = 0; si < surfaces.size(); ++si) {
        const ShadowSurface& s = surfaces[si];
        if (!s.points) continue;
        const std::vector<Vec3> normals = vertexNormals(s);
        const double bias = 0.25 * meanEdgeLength(s);
        const int sides = s.twoSided ? 2 : 1;
        SurfaceOcclusion& o = out[si];
        o.front.assign(s.points->size(), 1.0f);
        o.back.assign(s.points->size(), 1.0f);
        if (occluders.empty() || !(radius > 0)) continue;
        const auto range = [&](size_t first, size_t last) {
            for (size_t i = first; i < last; ++i) {
                const Vec3& p = (*s.points)[i];
                if (normals[i].norm() == 0 || !std::isfinite(p[0]) || !std::isfinite(p[1]) ||
                    !std::isfinite(p[2]))
                    continue;
                for (int side = 0; side < sides; ++side) {
                    const Vec3 w = side == 0 ? normals[i] : -normals[i];
                    const Vec3 helper = std::abs(w[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
                    Vec3 u = w % helper;
                    u /= u.norm();
                    const Vec3 v = w % u;
                    const Vec3 origin = p + w * bias;
                    double closed = 0;
                    for (const Vec3& d : pattern) {
                        const Vec3 dir = u * d[0] + v * d[1] + w * d[2];
                        const auto hit = occluders.raycast(origin, dir, 0.0, radius);
                        if (hit.triangle >= 0) closed += 1.0 - hit.t / radius;
                    }
                    (side == 0 ? o.front : o.back)[i] = float(1.0 - closed / n);
                }
            }
        };
        splitOverCores(s.points->size(), size_t(n * sides), params.threads, range);
        if (s.triangles) {
            smoothOverSurface(o.front, *s.triangles, 2);
            if (s.twoSided) smoothOverSurface(o.back, *s.triangles, 2);
        }
        if (!s.twoSided) o.back = o.front;
    }
    return out;
}

}  // namespace drapery
