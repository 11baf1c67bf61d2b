#include "simulation/colliders.h"

#include "errors.h"
#include "geometry/triangle_bvh.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace drapery {

namespace {

bool finite(const Vec3& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

}  // namespace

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
            if (c.b.norm() <= 0) throw InvalidInputError(what + ": a plane needs a non-zero normal");
            b.b = c.b.normalized();
            break;
        case ColliderType::Sphere:
        case ColliderType::Capsule:
            if (!(c.radius > 0)) throw InvalidInputError(what + " needs a positive radius");
            break;
        case ColliderType::Mesh: {
            if (c.faces.empty() || c.points.empty()) throw InvalidInputError(what + " has no faces");
            for (const Vec3& p : c.points)
                if (!finite(p)) throw InvalidInputError(what + " has a non-finite point");
            for (const auto& f : c.faces)
                for (uint32_t v : f)
                    if (v >= c.points.size()) throw InvalidInputError(what + " has a face with a missing vertex");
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
                        const Vec3 n = (c.points[t[1]] - c.points[t[0]]) % (c.points[t[2]] - c.points[t[0]]);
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
        const Vec3 ab = b.b - b.a;
        const double len2 = ab.sqrnorm();
        const double t = len2 > 0 ? std::clamp(((p - b.a) | ab) / len2, 0.0, 1.0) : 0.0;
        const Vec3 d = p - (b.a + t * ab);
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
        if (b.bounded && (p[0] < b.lo[0] - thickness || p[1] < b.lo[1] - thickness || p[2] < b.lo[2] - thickness ||
                          p[0] > b.hi[0] + thickness || p[1] > b.hi[1] + thickness || p[2] > b.hi[2] + thickness))
            continue;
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

}  // namespace drapery
