#include "geometry/intersections.h"

#include <algorithm>

namespace drapery {

bool segmentMeetsTriangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                          const Vec3& c) {
    const Vec3 n = (b - a) % (c - a);
    const double dp = (p - a) | n, dq = (q - a) | n;
    if (!(dp * dq < 0)) return false;
    const Vec3 x = p + (q - p) * (dp / (dp - dq));
    return (((b - a) % (x - a)) | n) > 0 && (((c - b) % (x - b)) | n) > 0 &&
           (((a - c) % (x - c)) | n) > 0;
}

bool trianglesIntersect(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0,
                        const Vec3& b1, const Vec3& b2) {
    // All of one triangle strictly on one side of the other's plane: apart (Möller 1997's
    // first rejection, which settles most pairs).
    auto oneSide = [](const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& q0,
                      const Vec3& q1, const Vec3& q2) {
        const Vec3 n = (p1 - p0) % (p2 - p0);
        const double d0 = (q0 - p0) | n, d1 = (q1 - p0) | n, d2 = (q2 - p0) | n;
        return (d0 > 0 && d1 > 0 && d2 > 0) || (d0 < 0 && d1 < 0 && d2 < 0);
    };
    if (oneSide(a0, a1, a2, b0, b1, b2) || oneSide(b0, b1, b2, a0, a1, a2)) return false;
    // Two triangles not in one plane meet along a segment whose ends lie on edges of one or
    // the other: some edge passes through the other triangle.
    return segmentMeetsTriangle(a0, a1, b0, b1, b2) || segmentMeetsTriangle(a1, a2, b0, b1, b2) ||
           segmentMeetsTriangle(a2, a0, b0, b1, b2) || segmentMeetsTriangle(b0, b1, a0, a1, a2) ||
           segmentMeetsTriangle(b1, b2, a0, a1, a2) || segmentMeetsTriangle(b2, b0, a0, a1, a2);
}

FaceIntersections::FaceIntersections(const ClothMesh& mesh, const std::vector<char>* include)
    : m_mesh(mesh) {
    std::vector<Vec3> points(mesh.n_vertices());
    for (auto v : mesh.vertices()) points[size_t(v.idx())] = mesh.point(v);
    std::vector<std::array<uint32_t, 3>> tris;
    for (auto f : mesh.faces()) {
        if (include && !(*include)[size_t(f.idx())]) continue;
        std::array<uint32_t, 3> c{};
        int k = 0;
        for (auto v : mesh.fv_range(f)) {
            if (k == 3) break;
            c[size_t(k++)] = uint32_t(v.idx());
        }
        if (k != 3) continue;
        m_face.push_back(f.idx());
        tris.push_back(c);
    }
    m_bvh = TriangleBvh(std::move(points), std::move(tris));
}

std::vector<int> FaceIntersections::crossing(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                             std::span<const int> skip, double slack) const {
    std::vector<int> out;
    Vec3 lo = p0, hi = p0;
    lo.minimize(p1), lo.minimize(p2), hi.maximize(p1), hi.maximize(p2);
    const Vec3 grow(slack, slack, slack);
    m_bvh.overlapping(lo - grow, hi + grow, [&](uint32_t t) {
        const FaceHandle f(m_face[t]);
        if (m_mesh.status(f).deleted()) return;
        Vec3 q[3];
        int k = 0;
        for (auto v : m_mesh.fv_range(f)) {
            if (k == 3) return;
            if (std::find(skip.begin(), skip.end(), v.idx()) != skip.end()) return;
            q[k++] = m_mesh.point(v);
        }
        if (k != 3) return;
        // The face as it is now against the triangle's own box.
        for (int a = 0; a < 3; ++a)
            if (std::max({q[0][a], q[1][a], q[2][a]}) < lo[a] ||
                std::min({q[0][a], q[1][a], q[2][a]}) > hi[a])
                return;
        if (trianglesIntersect(p0, p1, p2, q[0], q[1], q[2])) out.push_back(f.idx());
    });
    return out;
}

std::vector<std::pair<int, int>> FaceIntersections::pairs() const {
    std::vector<std::pair<int, int>> out;
    for (int face : m_face) {
        int c[3], k = 0;
        Vec3 p[3];
        for (auto v : m_mesh.fv_range(FaceHandle(face))) {
            if (k == 3) break;
            c[k] = v.idx();
            p[k++] = m_mesh.point(v);
        }
        for (int g : crossing(p[0], p[1], p[2], std::span<const int>(c, 3)))
            if (face < g) out.emplace_back(face, g);
    }
    std::sort(out.begin(), out.end());
    return out;
}

size_t countIntersectingPairs(const ClothMesh& mesh) {
    return FaceIntersections(mesh).pairs().size();
}

}  // namespace drapery
