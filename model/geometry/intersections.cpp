#include "geometry/intersections.h"

#include <algorithm>
#include <limits>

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

bool segmentTouchesTriangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                            const Vec3& c) {
    const Vec3 n = (b - a) % (c - a);
    const double dp = (p - a) | n, dq = (q - a) | n;
    if (!(dp * dq <= 0) || dp == dq) return false;
    const Vec3 x = p + (q - p) * (dp / (dp - dq));
    // Within a hair of the edges counts: a crossing point computed on an edge may land either
    // side of it.
    const double slack = -1e-9 * n.sqrnorm();
    return (((b - a) % (x - a)) | n) >= slack && (((c - b) % (x - b)) | n) >= slack &&
           (((a - c) % (x - c)) | n) >= slack;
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

FaceIntersections::FaceIntersections(const ClothMesh& mesh, const std::vector<char>* include,
                                     const std::vector<Vec3>* positions)
    : m_mesh(mesh), m_positions(positions) {
    std::vector<Vec3> points(mesh.n_vertices());
    for (auto v : mesh.vertices()) points[size_t(v.idx())] = point(v);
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
    auto skipped = [&](int v) { return std::find(skip.begin(), skip.end(), v) != skip.end(); };
    m_bvh.overlapping(lo - grow, hi + grow, [&](uint32_t t) {
        const FaceHandle f(m_face[t]);
        Vec3 q[3];
        int k = 0;
        if (m_positions) {
            // Positions given: the topology is as built (see the constructor).
            const auto& c = m_bvh.triangle(int(t));
            for (uint32_t v : c) {
                if (skipped(int(v))) return;
                q[k++] = (*m_positions)[v];
            }
        } else {
            if (m_mesh.status(f).deleted()) return;
            for (auto v : m_mesh.fv_range(f)) {
                if (k == 3 || skipped(v.idx())) return;
                q[k++] = point(v);
            }
            if (k != 3) return;
        }
        // The face as it is now against the triangle's own box.
        for (int a = 0; a < 3; ++a)
            if (std::max({q[0][a], q[1][a], q[2][a]}) < lo[a] ||
                std::min({q[0][a], q[1][a], q[2][a]}) > hi[a])
                return;
        if (trianglesIntersect(p0, p1, p2, q[0], q[1], q[2])) out.push_back(f.idx());
    });
    return out;
}

bool FaceIntersections::anyCrossing(std::span<const Query> queries, double slack) const {
    if (queries.empty()) return false;
    struct Box {
        Vec3 lo, hi;
    };
    std::vector<Box> boxes(queries.size());
    Vec3 lo = queries[0].p[0], hi = lo;
    for (size_t i = 0; i < queries.size(); ++i) {
        Box& b = boxes[i];
        b.lo = b.hi = queries[i].p[0];
        for (const Vec3& q : queries[i].p) {
            b.lo.minimize(q);
            b.hi.maximize(q);
        }
        lo.minimize(b.lo);
        hi.maximize(b.hi);
    }
    const Vec3 grow(slack, slack, slack);
    bool hit = false;
    m_bvh.overlapping(lo - grow, hi + grow, [&](uint32_t t) {
        const FaceHandle f(m_face[t]);
        Vec3 q[3];
        int ids[3], k = 0;
        if (m_positions) {
            for (uint32_t v : m_bvh.triangle(int(t))) {
                ids[k] = int(v);
                q[k++] = (*m_positions)[v];
            }
        } else {
            if (m_mesh.status(f).deleted()) return false;
            for (auto v : m_mesh.fv_range(f)) {
                if (k == 3) return false;
                ids[k] = v.idx();
                q[k++] = point(v);
            }
            if (k != 3) return false;
        }
        Vec3 flo = q[0], fhi = q[0];
        for (const Vec3& c : q) {
            flo.minimize(c);
            fhi.maximize(c);
        }
        for (size_t i = 0; i < queries.size() && !hit; ++i) {
            const Query& query = queries[i];
            bool shares = false;
            for (int id : ids)
                shares = shares ||
                         std::find(query.skip.begin(), query.skip.end(), id) != query.skip.end();
            if (shares) continue;
            const Box& b = boxes[i];
            if (fhi[0] < b.lo[0] || fhi[1] < b.lo[1] || fhi[2] < b.lo[2] || flo[0] > b.hi[0] ||
                flo[1] > b.hi[1] || flo[2] > b.hi[2])
                continue;
            hit = trianglesIntersect(query.p[0], query.p[1], query.p[2], q[0], q[1], q[2]);
        }
        return hit;
    });
    return hit;
}

std::vector<std::pair<int, int>> FaceIntersections::pairs() const {
    std::vector<std::pair<int, int>> out;
    for (int face : m_face) {
        int c[3], k = 0;
        Vec3 p[3];
        for (auto v : m_mesh.fv_range(FaceHandle(face))) {
            if (k == 3) break;
            c[k] = v.idx();
            p[k++] = point(v);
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

namespace {

bool faceCorners(const ClothMesh& mesh, FaceHandle f, int c[3]) {
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
        if (k == 3) return false;
        c[k++] = v.idx();
    }
    return k == 3;
}

// The corners of the face pairs that pass through each other at `after` and did not at the
// mesh's positions, where a face of the pair has a vertex marked in `moved` (each pair's six
// corners in turn). The faces with a moved vertex are tested against the faces near them:
// around every vertex within their box grown by their longest edge (what they can reach), so a
// local move costs local work.
std::vector<int> newCrossingCorners(const ClothMesh& mesh, const std::vector<Vec3>& after,
                                    const std::vector<char>& moved) {
    Vec3 lo(std::numeric_limits<double>::infinity()), hi = -lo;
    std::vector<char> movedFace(mesh.n_faces(), 0), near(mesh.n_faces(), 0);
    double longest = 0;
    for (auto v : mesh.vertices()) {
        if (!moved[size_t(v.idx())]) continue;
        for (auto f : mesh.vf_range(v)) {
            if (movedFace[size_t(f.idx())]) continue;
            int c[3];
            if (!faceCorners(mesh, f, c)) continue;
            movedFace[size_t(f.idx())] = 1;
            for (int k = 0; k < 3; ++k) {
                lo.minimize(after[size_t(c[k])]);
                hi.maximize(after[size_t(c[k])]);
                longest =
                    std::max(longest, (after[size_t(c[k])] - after[size_t(c[(k + 1) % 3])]).norm());
            }
        }
    }
    lo -= Vec3(longest, longest, longest);
    hi += Vec3(longest, longest, longest);
    for (auto v : mesh.vertices()) {
        const Vec3& q = after[size_t(v.idx())];
        if (q[0] < lo[0] || q[1] < lo[1] || q[2] < lo[2] || q[0] > hi[0] || q[1] > hi[1] ||
            q[2] > hi[2])
            continue;
        for (auto f : mesh.vf_range(v)) near[size_t(f.idx())] = 1;
    }
    const FaceIntersections faces(mesh, &near, &after);
    std::vector<int> corners;
    for (auto f : mesh.faces()) {
        int c[3];
        if (!movedFace[size_t(f.idx())] || !faceCorners(mesh, f, c)) continue;
        const Vec3 &p0 = after[size_t(c[0])], &p1 = after[size_t(c[1])], &p2 = after[size_t(c[2])];
        for (int g : faces.crossing(p0, p1, p2, std::span<const int>(c, 3))) {
            int d[3];
            if (!faceCorners(mesh, FaceHandle(g), d)) continue;
            // Already through each other before the move: not the move's doing.
            const VertexHandle a(c[0]), b(c[1]), e(c[2]), x(d[0]), y(d[1]), z(d[2]);
            if (trianglesIntersect(mesh.point(a), mesh.point(b), mesh.point(e), mesh.point(x),
                                   mesh.point(y), mesh.point(z)))
                continue;
            corners.insert(corners.end(), c, c + 3);
            corners.insert(corners.end(), d, d + 3);
        }
    }
    return corners;
}

// Marks the vertices whose position in `after` differs from the mesh's; false when none does.
bool markMoved(const ClothMesh& mesh, const std::vector<Vec3>& after, std::vector<char>& moved) {
    moved.assign(mesh.n_vertices(), 0);
    bool any = false;
    for (auto v : mesh.vertices()) {
        const size_t i = size_t(v.idx());
        moved[i] = after[i] != mesh.point(v);
        any = any || moved[i];
    }
    return any;
}

}  // namespace

bool makesNewCrossing(const ClothMesh& mesh, const std::vector<Vec3>& after) {
    std::vector<char> moved;
    if (after.size() != mesh.n_vertices() || !markMoved(mesh, after, moved)) return false;
    return !newCrossingCorners(mesh, after, moved).empty();
}

size_t keepFromCrossing(const ClothMesh& mesh, std::vector<Vec3>& after) {
    std::vector<char> moved;
    if (after.size() != mesh.n_vertices() || !markMoved(mesh, after, moved)) return 0;
    size_t back = 0;
    for (int round = 0; round < 16; ++round) {
        bool undone = false;
        for (int i : newCrossingCorners(mesh, after, moved)) {
            if (!moved[size_t(i)]) continue;
            after[size_t(i)] = mesh.point(VertexHandle(i));
            moved[size_t(i)] = 0;
            undone = true;
            ++back;
        }
        if (!undone) break;
    }
    return back;
}

}  // namespace drapery
