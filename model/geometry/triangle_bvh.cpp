#include "geometry/triangle_bvh.h"

#include <algorithm>
#include <cmath>

namespace drapery {

namespace {

constexpr uint32_t kLeafSize = 4;

double boxDistance2(const Vec3& p, const Vec3& lo, const Vec3& hi) {
    double d = 0;
    for (int i = 0; i < 3; ++i) {
        const double e = p[i] < lo[i] ? lo[i] - p[i] : (p[i] > hi[i] ? p[i] - hi[i] : 0.0);
        d += e * e;
    }
    return d;
}

// Slab test; returns the entry distance or +inf when the ray misses the box within [t0, t1].
double rayBox(const Vec3& o, const Vec3& inv, const Vec3& lo, const Vec3& hi, double t0,
              double t1) {
    for (int i = 0; i < 3; ++i) {
        double a = (lo[i] - o[i]) * inv[i], b = (hi[i] - o[i]) * inv[i];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
        if (t0 > t1) return std::numeric_limits<double>::infinity();
    }
    return t0;
}

}  // namespace

namespace {

// A triangle without an interior (a corner on another, or the three on a line): the closest of
// its three edges' closest points.
Vec3 closestOnDegenerate(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double& u,
                         double& v) {
    const double tab = closestOnSegment(p, a, b), tac = closestOnSegment(p, a, c),
                 tbc = closestOnSegment(p, b, c);
    const Vec3 qab = a + (b - a) * tab, qac = a + (c - a) * tac, qbc = b + (c - b) * tbc;
    const double eab = (qab - p).sqrnorm(), eac = (qac - p).sqrnorm(), ebc = (qbc - p).sqrnorm();
    if (eab <= eac && eab <= ebc) return u = tab, v = 0, qab;
    if (eac <= ebc) return u = 0, v = tac, qac;
    return u = 1 - tbc, v = tbc, qbc;
}

}  // namespace

// Ericson's regions (Real-Time Collision Detection, 5.1.5). Each division's denominator is zero
// only on a degenerate triangle, which goes to closestOnDegenerate instead: a zero-area triangle
// left by an edit gave 0 / 0 here, and the NaN then spread through a whole remesh.
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double& u,
                            double& v) {
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab | ap, d2 = ac | ap;
    if (d1 <= 0 && d2 <= 0) return u = 0, v = 0, a;
    const Vec3 bp = p - b;
    const double d3 = ab | bp, d4 = ac | bp;
    if (d3 >= 0 && d4 <= d3) return u = 1, v = 0, b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        if (!(d1 - d3 > 0)) return closestOnDegenerate(p, a, b, c, u, v);
        const double t = d1 / (d1 - d3);
        return u = t, v = 0, a + ab * t;
    }
    const Vec3 cp = p - c;
    const double d5 = ab | cp, d6 = ac | cp;
    if (d6 >= 0 && d5 <= d6) return u = 0, v = 1, c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        if (!(d2 - d6 > 0)) return closestOnDegenerate(p, a, b, c, u, v);
        const double t = d2 / (d2 - d6);
        return u = 0, v = t, a + ac * t;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        if (!((d4 - d3) + (d5 - d6) > 0)) return closestOnDegenerate(p, a, b, c, u, v);
        const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return u = 1 - t, v = t, b + (c - b) * t;
    }
    const double sum = va + vb + vc;  // the squared cross product: zero without an interior
    if (!(sum > 0)) return closestOnDegenerate(p, a, b, c, u, v);
    const double denom = 1.0 / sum;
    u = vb * denom;
    v = vc * denom;
    return a + ab * u + ac * v;
}

TriangleBvh::TriangleBvh(std::vector<Vec3> points, std::vector<std::array<uint32_t, 3>> triangles)
    : m_points(std::move(points)), m_tris(std::move(triangles)) {
    build();
}

TriangleBvh::TriangleBvh(const ClothMesh& mesh) {
    m_points.reserve(mesh.n_vertices());
    for (auto v : mesh.vertices()) m_points.push_back(mesh.point(v));
    m_tris.reserve(mesh.n_faces());
    for (auto f : mesh.faces()) {
        std::array<uint32_t, 3> t{};
        int k = 0;
        for (auto v : mesh.fv_range(f)) t[size_t(k++)] = uint32_t(v.idx());
        m_tris.push_back(t);
    }
    build();
}

void TriangleBvh::build() {
    m_order.resize(m_tris.size());
    for (uint32_t i = 0; i < m_order.size(); ++i) m_order[i] = i;
    m_nodes.clear();
    if (m_tris.empty()) return;
    m_nodes.reserve(2 * m_tris.size() / kLeafSize + 2);
    std::vector<Vec3> centroids(m_tris.size());
    for (size_t i = 0; i < m_tris.size(); ++i) {
        const auto& t = m_tris[i];
        centroids[i] = (m_points[t[0]] + m_points[t[1]] + m_points[t[2]]) / 3.0;
    }
    buildNode(0, uint32_t(m_tris.size()), centroids, 0);
}

int32_t TriangleBvh::buildNode(uint32_t first, uint32_t count, std::vector<Vec3>& centroids,
                               int depth) {
    const int32_t index = int32_t(m_nodes.size());
    m_nodes.emplace_back();
    constexpr double inf = std::numeric_limits<double>::infinity();
    Vec3 lo(inf, inf, inf), hi(-inf, -inf, -inf), clo = lo, chi = hi;
    for (uint32_t i = first; i < first + count; ++i) {
        const auto& t = m_tris[m_order[i]];
        for (auto c : t) {
            lo.minimize(m_points[c]);
            hi.maximize(m_points[c]);
        }
        clo.minimize(centroids[m_order[i]]);
        chi.maximize(centroids[m_order[i]]);
    }
    m_nodes[size_t(index)].lo = lo;
    m_nodes[size_t(index)].hi = hi;
    if (count <= kLeafSize || depth > 60) {
        m_nodes[size_t(index)].first = first;
        m_nodes[size_t(index)].count = count;
        return index;
    }
    const Vec3 ext = chi - clo;
    const int axis = ext[0] > ext[1] ? (ext[0] > ext[2] ? 0 : 2) : (ext[1] > ext[2] ? 1 : 2);
    const uint32_t mid = first + count / 2;
    std::nth_element(
        m_order.begin() + first, m_order.begin() + mid, m_order.begin() + first + count,
        [&](uint32_t a, uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
    const int32_t left = buildNode(first, mid - first, centroids, depth + 1);
    const int32_t right = buildNode(mid, first + count - mid, centroids, depth + 1);
    m_nodes[size_t(index)].left = left;
    m_nodes[size_t(index)].right = right;
    return index;
}

TriangleBvh::ClosestHit TriangleBvh::closest(const Vec3& p, int hint) const {
    ClosestHit best;
    if (m_nodes.empty()) return best;
    double best2 = std::numeric_limits<double>::infinity();
    if (hint >= 0 && size_t(hint) < m_tris.size()) {
        const auto& t = m_tris[size_t(hint)];
        best.point = closestPointOnTriangle(p, m_points[t[0]], m_points[t[1]], m_points[t[2]],
                                            best.u, best.v);
        best.triangle = hint;
        best2 = (best.point - p).sqrnorm();
    }
    int32_t stack[128];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const Node& n = m_nodes[size_t(stack[--sp])];
        if (boxDistance2(p, n.lo, n.hi) >= best2) continue;
        if (n.left < 0) {
            for (uint32_t i = n.first; i < n.first + n.count; ++i) {
                const auto& t = m_tris[m_order[i]];
                double u, v;
                const Vec3 q =
                    closestPointOnTriangle(p, m_points[t[0]], m_points[t[1]], m_points[t[2]], u, v);
                const double d2 = (q - p).sqrnorm();
                if (d2 < best2) {
                    best2 = d2;
                    best.point = q;
                    best.triangle = int(m_order[i]);
                    best.u = u;
                    best.v = v;
                }
            }
            continue;
        }
        // Visit the nearer child first so the bound tightens early.
        const Node& l = m_nodes[size_t(n.left)];
        const Node& r = m_nodes[size_t(n.right)];
        const double dl = boxDistance2(p, l.lo, l.hi), dr = boxDistance2(p, r.lo, r.hi);
        if (sp + 2 > 128) continue;
        if (dl < dr) {
            stack[sp++] = n.right;
            stack[sp++] = n.left;
        } else {
            stack[sp++] = n.left;
            stack[sp++] = n.right;
        }
    }
    best.distance = std::sqrt(best2);
    return best;
}

TriangleBvh::RayHit TriangleBvh::raycast(const Vec3& o, const Vec3& d, double tMin,
                                         double tMax) const {
    return trace(o, d, tMin, tMax, false);
}

bool TriangleBvh::occluded(const Vec3& o, const Vec3& d, double tMin, double tMax) const {
    return trace(o, d, tMin, tMax, true).triangle >= 0;
}

TriangleBvh::RayHit TriangleBvh::trace(const Vec3& o, const Vec3& d, double tMin, double tMax,
                                       bool anyHit) const {
    RayHit hit;
    if (m_nodes.empty()) return hit;
    const Vec3 inv(1.0 / d[0], 1.0 / d[1], 1.0 / d[2]);
    double bestT = tMax;
    int32_t stack[128];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const Node& n = m_nodes[size_t(stack[--sp])];
        if (rayBox(o, inv, n.lo, n.hi, tMin, bestT) == std::numeric_limits<double>::infinity())
            continue;
        if (n.left < 0) {
            for (uint32_t i = n.first; i < n.first + n.count; ++i) {
                // Moeller-Trumbore, both sides.
                const auto& t = m_tris[m_order[i]];
                const Vec3& a = m_points[t[0]];
                const Vec3 e1 = m_points[t[1]] - a, e2 = m_points[t[2]] - a;
                const Vec3 pv = d % e2;
                const double det = e1 | pv;
                if (std::abs(det) < 1e-300) continue;
                const double invDet = 1.0 / det;
                const Vec3 tv = o - a;
                const double u = (tv | pv) * invDet;
                if (u < 0 || u > 1) continue;
                const Vec3 qv = tv % e1;
                const double v = (d | qv) * invDet;
                if (v < 0 || u + v > 1) continue;
                const double tt = (e2 | qv) * invDet;
                if (tt >= tMin && tt < bestT) {
                    bestT = tt;
                    hit.t = tt;
                    hit.triangle = int(m_order[i]);
                    hit.u = u;
                    hit.v = v;
                    hit.point = o + d * tt;
                    if (anyHit) return hit;
                }
            }
            continue;
        }
        if (sp + 2 > 128) continue;
        stack[sp++] = n.left;
        stack[sp++] = n.right;
    }
    return hit;
}

}  // namespace drapery
