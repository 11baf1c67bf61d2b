#pragma once
// TriangleBvh: a bounding-volume hierarchy over a triangle soup, built once (median split on the
// longest axis, O(n log n)) and queried for the closest surface point (branch and bound) and for
// the first hit of a ray. Used by remeshing (projection onto the input surface) and by sketching
// (rays from the camera). Flat arrays, no OpenMesh types in the hot paths.

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "mesh/cloth_mesh.h"

namespace drapery {

class TriangleBvh {
public:
    struct ClosestHit {
        Vec3 point{0, 0, 0};
        double distance = std::numeric_limits<double>::infinity();
        int triangle = -1;
        double u = 0, v = 0;  // barycentric weights of corners 1 and 2 (corner 0 gets 1 - u - v)
    };
    struct RayHit {
        Vec3 point{0, 0, 0};
        double t = std::numeric_limits<double>::infinity();
        int triangle = -1;
        double u = 0, v = 0;
    };

    TriangleBvh() = default;
    TriangleBvh(std::vector<Vec3> points, std::vector<std::array<uint32_t, 3>> triangles);
    // Over the faces of a garbage-collected mesh; triangle i is face i.
    explicit TriangleBvh(const ClothMesh& mesh);

    bool empty() const { return m_tris.empty(); }
    // Closest point of the surface to p; triangle -1 when the tree is empty. A hint (a triangle
    // likely to be near, e.g. the one found for the same vertex last time) bounds the search from
    // the start, so a point that moved a little costs a few node visits instead of a descent.
    ClosestHit closest(const Vec3& p, int hint = -1) const;
    // First intersection of the ray origin + t * dir, t in [tMin, tMax]; triangle -1 if none.
    RayHit raycast(const Vec3& origin, const Vec3& dir, double tMin = 0.0,
                   double tMax = std::numeric_limits<double>::infinity()) const;

    // Whether anything lies on the ray within [tMin, tMax] (stops at the first hit found).
    bool occluded(const Vec3& origin, const Vec3& dir, double tMin, double tMax) const;

    // Calls visit(triangle) for each triangle whose bounding box overlaps the box [lo, hi], in
    // the tree's fixed order. A visitor that returns bool stops the walk by returning true.
    template <class Visit>
    void overlapping(const Vec3& lo, const Vec3& hi, Visit&& visit) const;

    const std::vector<Vec3>& points() const { return m_points; }
    size_t size() const { return m_tris.size(); }
    const std::array<uint32_t, 3>& triangle(int i) const { return m_tris[size_t(i)]; }

private:
    struct Node {
        Vec3 lo, hi;
        int32_t left = -1;  // child index, or -1 for a leaf
        int32_t right = -1;
        uint32_t first = 0;  // leaf: range in m_order
        uint32_t count = 0;
    };
    void build();
    RayHit trace(const Vec3& origin, const Vec3& dir, double tMin, double tMax, bool anyHit) const;
    int32_t buildNode(uint32_t first, uint32_t count, std::vector<Vec3>& centroids, int depth);

    std::vector<Vec3> m_points;
    std::vector<std::array<uint32_t, 3>> m_tris;
    std::vector<uint32_t> m_order;
    std::vector<Node> m_nodes;
};

template <class Visit>
void TriangleBvh::overlapping(const Vec3& lo, const Vec3& hi, Visit&& visit) const {
    if (m_nodes.empty()) return;
    auto apart = [&](const Vec3& a, const Vec3& b) {
        return a[0] > hi[0] || a[1] > hi[1] || a[2] > hi[2] || b[0] < lo[0] || b[1] < lo[1] ||
               b[2] < lo[2];
    };
    int32_t stack[128];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const Node& n = m_nodes[size_t(stack[--sp])];
        if (apart(n.lo, n.hi)) continue;
        if (n.left >= 0) {
            // Depth is capped at 61 when the tree is built, so the stack cannot overflow.
            stack[sp++] = n.right;
            stack[sp++] = n.left;
            continue;
        }
        for (uint32_t i = n.first; i < n.first + n.count; ++i) {
            const auto& t = m_tris[m_order[i]];
            Vec3 a = m_points[t[0]], b = a;
            for (int c = 1; c < 3; ++c) {
                a.minimize(m_points[t[size_t(c)]]);
                b.maximize(m_points[t[size_t(c)]]);
            }
            if (apart(a, b)) continue;
            if constexpr (std::is_same_v<decltype(visit(m_order[i])), bool>) {
                if (visit(m_order[i])) return;
            } else {
                visit(m_order[i]);
            }
        }
    }
}

// The closest point to p on segment a-b, as its parameter t in [0, 1] (0 for a segment of length
// zero).
inline double closestOnSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
    const Vec3 ab = b - a;
    const double len2 = ab | ab;
    return len2 > 0 ? std::clamp(((p - a) | ab) / len2, 0.0, 1.0) : 0.0;
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, §5.1.5), with the
// barycentric weights of b and c.
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double& u,
                            double& v);

}  // namespace drapery
