#include "simulation/colliders.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "errors.h"
#include "geometry/triangle_bvh.h"

namespace drapery {

ColliderSet::ColliderSet(const std::vector<Collider>& colliders, int G) {
    for (const Collider& c : colliders) {
        if (!c.enabled) continue;
        Body b;
        b.type = c.type;
        b.a = c.a;
        b.b = c.b;
        b.radius = c.radius;
        const std::string what = "body '" + c.name + "'";
        if (!finite(c.a) || !finite(c.b) || !std::isfinite(c.radius))
            throw InvalidInputError(what + " has non-finite values");
        switch (c.type) {
            case ColliderType::Plane:
                if (c.b.norm() <= 0)
                    throw InvalidInputError(what + ": a plane needs a non-zero normal");
                b.b = c.b.normalized();
                break;
            case ColliderType::Sphere:
            case ColliderType::Capsule:
                if (!(c.radius > 0)) throw InvalidInputError(what + " needs a positive radius");
                break;
            case ColliderType::Mesh: {
                if (c.faces.empty() || c.points.empty())
                    throw InvalidInputError(what + " has no faces");
                for (const Vec3& p : c.points)
                    if (!finite(p)) throw InvalidInputError(what + " has a non-finite point");
                for (const auto& f : c.faces)
                    for (uint32_t v : f)
                        if (v >= c.points.size())
                            throw InvalidInputError(what + " has a face with a missing vertex");
                const TriangleBvh bvh(c.points, c.faces);
                Vec3 lo = c.points[0], hi = lo;
                for (const Vec3& p : c.points) {
                    lo.minimize(p);
                    hi.maximize(p);
                }
                const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-9});
                b.cell = extent / double(G - 5);
                b.origin = lo - Vec3(2, 2, 2) * b.cell;
                for (int k = 0; k < 3; ++k) b.n[k] = int(std::ceil((hi[k] - lo[k]) / b.cell)) + 5;
                b.sdf.resize(size_t(b.n[0]) * size_t(b.n[1]) * size_t(b.n[2]));
                size_t i = 0;
                for (int z = 0; z < b.n[2]; ++z)
                    for (int y = 0; y < b.n[1]; ++y)
                        for (int x = 0; x < b.n[0]; ++x, ++i) {
                            const Vec3 p = b.origin + Vec3(x, y, z) * b.cell;
                            const auto hit = bvh.closest(p);
                            const auto& t = bvh.triangle(hit.triangle);
                            const Vec3 n = (c.points[t[1]] - c.points[t[0]]) %
                                           (c.points[t[2]] - c.points[t[0]]);
                            const double side = (p - hit.point) | n;
                            b.sdf[i] = float(side < 0 ? -hit.distance : hit.distance);
                        }
                break;
            }
        }
        if (b.type == ColliderType::Sphere) {
            b.bounded = true;
            b.lo = b.a - Vec3(1, 1, 1) * b.radius;
            b.hi = b.a + Vec3(1, 1, 1) * b.radius;
        } else if (b.type == ColliderType::Capsule) {
            b.bounded = true;
            b.lo = b.a;
            b.lo.minimize(b.b);
            b.hi = b.a;
            b.hi.maximize(b.b);
            b.lo -= Vec3(1, 1, 1) * b.radius;
            b.hi += Vec3(1, 1, 1) * b.radius;
        } else if (b.type == ColliderType::Mesh) {
            b.bounded = true;
            b.lo = b.origin;
            b.hi = b.origin + Vec3(b.n[0] - 1, b.n[1] - 1, b.n[2] - 1) * b.cell;
        }
        m_bodies.push_back(std::move(b));
    }
}

double ColliderSet::gridDistance(const Body& b, const Vec3& p, Vec3* gradient) {
    const Vec3 g = (p - b.origin) / b.cell;
    int i[3];
    double f[3];
    for (int k = 0; k < 3; ++k) {
        if (!(g[k] >= 0 && g[k] < b.n[k] - 1)) {
            if (gradient) *gradient = Vec3(0, 0, 0);
            return std::numeric_limits<double>::infinity();  // outside the grid: clear of the body
        }
        i[k] = int(g[k]);
        f[k] = g[k] - i[k];
    }
    auto at = [&](int x, int y, int z) {
        return double(b.sdf[(size_t(z) * size_t(b.n[1]) + size_t(y)) * size_t(b.n[0]) + size_t(x)]);
    };
    double c[2][2][2];
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) c[dz][dy][dx] = at(i[0] + dx, i[1] + dy, i[2] + dz);
    auto lerp = [](double a, double bb, double t) { return a + (bb - a) * t; };
    const double x00 = lerp(c[0][0][0], c[0][0][1], f[0]), x10 = lerp(c[0][1][0], c[0][1][1], f[0]);
    const double x01 = lerp(c[1][0][0], c[1][0][1], f[0]), x11 = lerp(c[1][1][0], c[1][1][1], f[0]);
    const double y0 = lerp(x00, x10, f[1]), y1 = lerp(x01, x11, f[1]);
    if (gradient) {
        // Derivatives of the trilinear interpolant.
        const double dx = lerp(lerp(c[0][0][1] - c[0][0][0], c[0][1][1] - c[0][1][0], f[1]),
                               lerp(c[1][0][1] - c[1][0][0], c[1][1][1] - c[1][1][0], f[1]), f[2]);
        const double dy = lerp(x10 - x00, x11 - x01, f[2]);
        const double dz = y1 - y0;
        *gradient = Vec3(dx, dy, dz);
    }
    return lerp(y0, y1, f[2]);
}

double ColliderSet::bodyDistance(const Body& b, const Vec3& p, Vec3* gradient) {
    switch (b.type) {
        case ColliderType::Plane: {
            if (gradient) *gradient = b.b;
            return (p - b.a) | b.b;
        }
        case ColliderType::Sphere: {
            const Vec3 d = p - b.a;
            const double len = d.norm();
            if (gradient) *gradient = len > 0 ? d / len : Vec3(0, 1, 0);
            return len - b.radius;
        }
        case ColliderType::Capsule: {
            const Vec3 d = p - (b.a + closestOnSegment(p, b.a, b.b) * (b.b - b.a));
            const double len = d.norm();
            if (gradient) *gradient = len > 0 ? d / len : Vec3(0, 1, 0);
            return len - b.radius;
        }
        case ColliderType::Mesh:
            return gridDistance(b, p, gradient);
    }
    return std::numeric_limits<double>::infinity();
}

bool ColliderSet::resolve(const Vec3& p, double thickness, Vec3& normal, double& depth) const {
    bool hit = false;
    depth = 0;
    for (const Body& b : m_bodies) {
        // Cheap rejection: outside the body's box grown by the thickness.
        if (b.bounded && (p[0] < b.lo[0] - thickness || p[1] < b.lo[1] - thickness ||
                          p[2] < b.lo[2] - thickness || p[0] > b.hi[0] + thickness ||
                          p[1] > b.hi[1] + thickness || p[2] > b.hi[2] + thickness))
            continue;
        // Spheres and capsules: clear unless within radius + thickness of the centre or axis,
        // tested on the squared distance (most cloth vertices near a body are clear of it, and
        // then no square root or normalisation is spent).
        if (b.type == ColliderType::Sphere || b.type == ColliderType::Capsule) {
            Vec3 core = b.a;
            if (b.type == ColliderType::Capsule) {
                core += closestOnSegment(p, b.a, b.b) * (b.b - b.a);
            }
            const double reach = b.radius + thickness;
            if ((p - core).sqrnorm() >= reach * reach) continue;
        }
        Vec3 g;
        const double d = bodyDistance(b, p, &g) - thickness;
        if (d >= 0 || -d <= depth) continue;
        const double gn = g.norm();
        if (gn <= 0) continue;
        hit = true;
        depth = -d;
        normal = g / gn;
    }
    return hit;
}

double ColliderSet::distance(const Vec3& p) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Body& b : m_bodies) best = std::min(best, bodyDistance(b, p, nullptr));
    return best;
}

double ColliderSet::meshGridDistance(size_t i, const Vec3& p) const {
    for (const Body& b : m_bodies)
        if (b.type == ColliderType::Mesh && i-- == 0) return gridDistance(b, p, nullptr);
    return std::numeric_limits<double>::infinity();
}

}  // namespace drapery

namespace drapery {

namespace {

// Two unit vectors completing n (unit) to a right-handed frame (u, v, n).
void completeFrame(const Vec3& n, Vec3& u, Vec3& v) {
    const Vec3 helper = std::abs(n[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    u = helper % n;
    u /= u.norm();
    v = n % u;
}

}  // namespace

ColliderSurface colliderSurface(const Collider& c, double planeHalfSize) {
    ColliderSurface s;
    constexpr int around = 48, cells = 128;
    auto quad = [&](uint32_t a, uint32_t b, uint32_t cc, uint32_t d) {  // a-b-c-d counter-clockwise
        s.triangles.push_back({a, b, cc});
        s.triangles.push_back({a, cc, d});
    };
    if (c.type == ColliderType::Plane) {
        Vec3 n = c.b.norm() > 0 ? c.b / c.b.norm() : Vec3(0, 1, 0), u, v;
        completeFrame(n, u, v);
        const int g = cells;
        for (int j = 0; j <= g; ++j)
            for (int i = 0; i <= g; ++i) {
                const double x = (2.0 * i / g - 1.0) * planeHalfSize,
                             y = (2.0 * j / g - 1.0) * planeHalfSize;
                s.points.push_back(c.a + u * x + v * y);
                s.normals.push_back(n);
            }
        for (int j = 0; j < g; ++j)
            for (int i = 0; i < g; ++i) {
                const auto at = [&](int ii, int jj) { return uint32_t(jj * (g + 1) + ii); };
                quad(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            }
        return s;
    }
    if (c.type == ColliderType::Mesh) {
        s.points = c.points;
        s.triangles = c.faces;
        s.normals.assign(s.points.size(), Vec3(0, 0, 0));
        for (const auto& t : s.triangles) {
            if (t[0] >= s.points.size() || t[1] >= s.points.size() || t[2] >= s.points.size())
                continue;
            const Vec3 fn = (s.points[t[1]] - s.points[t[0]]) % (s.points[t[2]] - s.points[t[0]]);
            for (uint32_t k : t) s.normals[k] += fn;
        }
        for (Vec3& n : s.normals) n = n.norm() > 0 ? n / n.norm() : Vec3(0, 1, 0);
        return s;
    }
    // Sphere and capsule: rings of latitude over two hemispheres, the capsule's pulled apart
    // along its axis (a sphere is a capsule of zero length).
    const Vec3 axisVec = c.type == ColliderType::Capsule ? c.b - c.a : Vec3(0, 0, 0);
    const double length = axisVec.norm();
    const Vec3 axis = length > 0 ? axisVec / length : Vec3(0, 1, 0);
    const Vec3 bottom = c.a, top = c.type == ColliderType::Capsule ? c.b : c.a;
    Vec3 u, v;
    completeFrame(axis, u, v);
    constexpr int half = around / 4;  // rings per hemisphere
    const double pi = std::acos(-1.0);
    // Ring k = 0 is the top pole's first ring, down to the bottom pole; poles separately.
    s.points.push_back(top + axis * c.radius);
    s.normals.push_back(axis);
    for (int k = 1; k <= 2 * half - 1; ++k) {
        // Polar angle from the top; rings at or above the equator belong to the top cap.
        const double phi = pi * k / (2 * half);
        const Vec3 centre = k <= half ? top : bottom;
        for (int i = 0; i < around; ++i) {
            const double theta = 2 * pi * i / around;
            const Vec3 n =
                axis * std::cos(phi) + (u * std::cos(theta) + v * std::sin(theta)) * std::sin(phi);
            s.points.push_back(centre + n * c.radius);
            s.normals.push_back(n);
        }
        if (k == half && length > 0) {  // the equator again at the bottom end: the cylinder
            for (int i = 0; i < around; ++i) {
                const double theta = 2 * pi * i / around;
                const Vec3 n = u * std::cos(theta) + v * std::sin(theta);
                s.points.push_back(bottom + n * c.radius);
                s.normals.push_back(n);
            }
        }
    }
    s.points.push_back(bottom - axis * c.radius);
    s.normals.push_back(-axis);
    const int rings = 2 * half - 1 + (length > 0 ? 1 : 0);
    const auto ring = [&](int r, int i) { return uint32_t(1 + r * around + (i % around)); };
    for (int i = 0; i < around; ++i) s.triangles.push_back({0, ring(0, i), ring(0, i + 1)});
    for (int r = 0; r + 1 < rings; ++r)
        for (int i = 0; i < around; ++i)
            quad(ring(r, i), ring(r + 1, i), ring(r + 1, i + 1), ring(r, i + 1));
    const uint32_t last = uint32_t(s.points.size() - 1);
    for (int i = 0; i < around; ++i)
        s.triangles.push_back({last, ring(rings - 1, i + 1), ring(rings - 1, i)});
    return s;
}

}  // namespace drapery
