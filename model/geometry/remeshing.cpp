#include "geometry/remeshing.h"

#include "errors.h"
#include "geometry/triangle_bvh.h"
#include "mesh/mesh_stats.h"

#include <algorithm>
#include <cmath>

namespace drapery {

namespace {

struct Segment {
    Vec3 a, b, restA, restB;
};

class Remesher {
public:
    Remesher(ClothMesh& mesh, const RemeshParams& params, const std::vector<int>* region)
        : m(mesh), p(params) {
        m.add_property(m_inRegion);
        m.add_property(m_locked);
        const bool local = region != nullptr;
        for (auto f : m.faces()) m.property(m_inRegion, f) = !local;
        if (local) {
            for (int fi : *region) {
                if (fi < 0 || size_t(fi) >= m.n_faces())
                    throw InvalidInputError("remesh region names face " + std::to_string(fi) +
                                            " of " + std::to_string(m.n_faces()));
                m.property(m_inRegion, FaceHandle(fi)) = 1;
            }
        }
        buildReference();
        for (auto v : m.vertices()) m.property(m_locked, v) = lockedInitially(v);
    }
    ~Remesher() {
        m.remove_property(m_inRegion);
        m.remove_property(m_locked);
    }

    RemeshReport run(double L) {
        RemeshReport r;
        r.edgeLength = L;
        m_high = 4.0 / 3.0 * L;
        m_low = 4.0 / 5.0 * L;
        for (int it = 0; it < p.iterations; ++it) {
            if (p.progress && !p.progress(double(it) / p.iterations)) throw OperationCancelled();
            r.splits += splitLong();
            r.collapses += collapseShort();
            m.garbage_collection();
            r.flips += equalizeValences();
            m.update_normals();
            relaxAndProject();
        }
        // Relaxation moves lengths off the band; a last split/collapse/flip pass restores it
        // (midpoints are then projected onto the input so the surface error stays small).
        if (p.iterations > 0) {
            const size_t before = m.n_vertices();
            r.splits += splitLong();
            r.collapses += collapseShort();
            m.garbage_collection();
            r.flips += equalizeValences();
            m.update_normals();
            projectNewVertices(before);
        }
        m.garbage_collection();
        m.update_normals();
        return r;
    }

    void projectNewVertices(size_t firstNew) {
        for (auto v : m.vertices())
            if (size_t(v.idx()) >= firstNew && !m.property(m_locked, v)) project(v, m.point(v));
    }

    // Moves v to the input surface point closest to target (the input boundary for boundary
    // vertices) and carries the rest position there.
    void project(VertexHandle v, const Vec3& target) {
        Vec3 rest;
        if (m.is_boundary(v) && !m_boundary.empty()) {
            m.set_point(v, projectBoundary(target, rest));
        } else {
            const auto hit = m_bvh.closest(target);
            if (hit.triangle < 0) return;
            const auto& t = m_refTris[size_t(hit.triangle)];
            rest = m_refRest[t[0]] * (1 - hit.u - hit.v) + m_refRest[t[1]] * hit.u + m_refRest[t[2]] * hit.v;
            m.set_point(v, hit.point);
        }
        m.rest(v) = rest;
    }

private:
    bool faceIn(FaceHandle f) const { return f.is_valid() && m.property(m_inRegion, f); }

    // Every face around v is in the region (boundary gaps are allowed: they are the mesh's own).
    bool vertexInside(VertexHandle v) const {
        for (auto h : m.voh_range(v)) {
            const auto f = m.face_handle(h);
            if (f.is_valid() && !m.property(m_inRegion, f)) return false;
        }
        return true;
    }

    bool edgeEditable(EdgeHandle e) const {
        const auto h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
        const auto f0 = m.face_handle(h0), f1 = m.face_handle(h1);
        if (f0.is_valid() && !m.property(m_inRegion, f0)) return false;
        if (f1.is_valid() && !m.property(m_inRegion, f1)) return false;
        return true;
    }

    bool lockedInitially(VertexHandle v) const {
        if (m.pinned(v) || !vertexInside(v)) return true;
        if (!m.is_boundary(v)) return false;
        if (!m.is_manifold(v)) return true;
        // Boundary corner: the turn between the two boundary edges.
        HalfedgeHandle out;
        for (auto h : m.voh_range(v))
            if (m.is_boundary(h)) out = h;
        if (!out.is_valid()) return true;
        const auto in = m.prev_halfedge_handle(out);
        const Vec3 a = (m.point(v) - m.point(m.from_vertex_handle(in))).normalized();
        const Vec3 b = (m.point(m.to_vertex_handle(out)) - m.point(v)).normalized();
        const double turn = std::acos(std::clamp(a | b, -1.0, 1.0)) * 180.0 / M_PI;
        return turn > p.featureAngle;
    }

    void buildReference() {
        std::vector<Vec3> pts;
        std::vector<std::array<uint32_t, 3>> tris;
        pts.reserve(m.n_vertices());
        for (auto v : m.vertices()) {
            pts.push_back(m.point(v));
            m_refRest.push_back(m.rest(v));
        }
        for (auto f : m.faces()) {
            if (!m.property(m_inRegion, f)) continue;
            std::array<uint32_t, 3> t{};
            int k = 0;
            for (auto v : m.fv_range(f)) t[size_t(k++)] = uint32_t(v.idx());
            tris.push_back(t);
        }
        m_refTris = tris;
        m_bvh = TriangleBvh(std::move(pts), std::move(tris));
        for (auto e : m.edges()) {
            if (!m.is_boundary(e)) continue;
            const auto h = m.halfedge_handle(e, 0);
            const auto a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
            m_boundary.push_back({m.point(a), m.point(b), m.rest(a), m.rest(b)});
        }
    }

    size_t splitLong() {
        size_t count = 0;
        bool any = true;
        for (int pass = 0; any && pass < 10; ++pass) {
            any = false;
            const size_t ne = m.n_edges();
            for (size_t i = 0; i < ne; ++i) {
                const EdgeHandle e{int(i)};
                if (m.status(e).deleted() || !edgeEditable(e)) continue;
                if (m.calc_edge_length(e) <= m_high) continue;
                const auto h = m.halfedge_handle(e, 0);
                const auto a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
                const auto v = m.add_vertex((m.point(a) + m.point(b)) * 0.5);
                m.rest(v) = (m.rest(a) + m.rest(b)) * 0.5;
                m.setPinned(v, m.pinned(a) && m.pinned(b));
                m.setFold(v, m.fold(a) == m.fold(b) ? m.fold(a) : kNoFold);
                m.split_copy(e, v);
                // A midpoint between two locked border vertices of a region is on the border too.
                m.property(m_locked, v) = m.pinned(v) || !vertexInside(v);
                ++count;
                any = true;
            }
        }
        return count;
    }

    // Where v0 -> v1 may collapse to: the edge midpoint when v1 may move too (as in Botsch and
    // Kobbelt), else v1's own position. False when the collapse is not allowed.
    bool collapseTarget(HalfedgeHandle h, Vec3& target) const {
        const auto v0 = m.from_vertex_handle(h), v1 = m.to_vertex_handle(h);
        if (m.property(m_locked, v0)) return false;
        const bool edgeOnBoundary = m.is_boundary(m.edge_handle(h));
        if (m.is_boundary(v0) && !edgeOnBoundary) return false;
        if (!m.is_collapse_ok(h)) return false;
        const bool v1Free = !m.property(m_locked, v1) && (edgeOnBoundary || !m.is_boundary(v1));
        if (v1Free && targetOk(v0, v1, (m.point(v0) + m.point(v1)) * 0.5, true)) {
            target = (m.point(v0) + m.point(v1)) * 0.5;
            return true;
        }
        if (targetOk(v0, v1, m.point(v1), false)) {
            target = m.point(v1);
            return true;
        }
        return false;
    }

    // No edge of the merged vertex may exceed 4/3 L, and no face around a moved end may flip or
    // degenerate.
    bool targetOk(VertexHandle v0, VertexHandle v1, const Vec3& target, bool v1Moves) const {
        for (auto v : {v0, v1}) {
            if (v == v1 && !v1Moves) break;
            for (auto w : m.vv_range(v))
                if (w != v0 && w != v1 && (m.point(w) - target).norm() > m_high) return false;
            for (auto f : m.vf_range(v)) {
                bool both = false;
                Vec3 q[3];
                int k = 0;
                for (auto fv : m.fv_range(f)) {
                    if (fv == (v == v0 ? v1 : v0)) both = true;
                    q[k++] = (fv == v0 || fv == v1) ? target : m.point(fv);
                }
                if (both) continue;
                const Vec3 n0 = m.calc_face_normal(f);
                const Vec3 n1 = (q[1] - q[0]) % (q[2] - q[0]);
                const double len = n1.norm();
                if (len < 1e-12 * m_high * m_high || (n0 | (n1 / len)) < 0.5) return false;
            }
        }
        return true;
    }

    size_t collapseShort() {
        size_t count = 0;
        const size_t ne = m.n_edges();
        for (size_t i = 0; i < ne; ++i) {
            const EdgeHandle e{int(i)};
            if (m.status(e).deleted() || !edgeEditable(e)) continue;
            if (m.calc_edge_length(e) >= m_low) continue;
            auto h = m.halfedge_handle(e, 0);
            Vec3 target;
            if (!collapseTarget(h, target)) {
                h = m.halfedge_handle(e, 1);
                if (!collapseTarget(h, target)) continue;
            }
            const auto v0 = m.from_vertex_handle(h), v1 = m.to_vertex_handle(h);
            const Vec3 rest = target == m.point(v1) ? m.rest(v1) : (m.rest(v0) + m.rest(v1)) * 0.5;
            m.collapse(h);
            m.set_point(v1, target);
            m.rest(v1) = rest;
            ++count;
        }
        return count;
    }

    int targetValence(VertexHandle v) const { return m.is_boundary(v) ? 4 : 6; }

    size_t equalizeValences() {
        size_t count = 0;
        for (auto e : m.edges()) {
            if (m.is_boundary(e) || !edgeEditable(e) || !m.is_flip_ok(e)) continue;
            const auto h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
            const auto a = m.to_vertex_handle(h0), b = m.to_vertex_handle(h1);
            const auto c = m.to_vertex_handle(m.next_halfedge_handle(h0));
            const auto d = m.to_vertex_handle(m.next_halfedge_handle(h1));
            auto dev = [&](VertexHandle v, int delta) {
                return std::abs(int(m.valence(v)) + delta - targetValence(v));
            };
            const int before = dev(a, 0) + dev(b, 0) + dev(c, 0) + dev(d, 0);
            const int after = dev(a, -1) + dev(b, -1) + dev(c, 1) + dev(d, 1);
            if (after >= before) continue;
            // Face(h0) is b-a-c and face(h1) a-b-d; after the flip they are a-c-d and c-b-d, which
            // must keep the surface's orientation and not degenerate.
            const Vec3 n0 = m.calc_face_normal(m.face_handle(h0));
            const Vec3 n1 = m.calc_face_normal(m.face_handle(h1));
            const Vec3 pa = m.point(a), pb = m.point(b), pc = m.point(c), pd = m.point(d);
            const Vec3 t0 = (pc - pa) % (pd - pa), t1 = (pb - pc) % (pd - pc);
            const Vec3 avg = n0 + n1;
            if ((t0 | avg) <= 0 || (t1 | avg) <= 0) continue;
            if (t0.norm() < 1e-12 * m_high * m_high || t1.norm() < 1e-12 * m_high * m_high) continue;
            m.flip(e);
            ++count;
        }
        return count;
    }

    // Closest point on the input boundary polyline, with the interpolated rest position.
    Vec3 projectBoundary(const Vec3& q, Vec3& rest) const {
        double best = std::numeric_limits<double>::infinity();
        Vec3 out = q;
        for (const Segment& s : m_boundary) {
            const Vec3 ab = s.b - s.a;
            const double len2 = ab.sqrnorm();
            const double t = len2 > 0 ? std::clamp(((q - s.a) | ab) / len2, 0.0, 1.0) : 0.0;
            const Vec3 c = s.a + ab * t;
            const double d = (c - q).sqrnorm();
            if (d < best) {
                best = d;
                out = c;
                rest = s.restA + (s.restB - s.restA) * t;
            }
        }
        return out;
    }

    void relaxAndProject() {
        const size_t nv = m.n_vertices();
        std::vector<Vec3> target(nv);
        std::vector<char> moves(nv, 0);
        for (auto v : m.vertices()) {
            if (m.property(m_locked, v)) continue;
            Vec3 q(0, 0, 0);
            int n = 0;
            if (m.is_boundary(v)) {
                for (auto w : m.vv_range(v)) {
                    if (!m.is_boundary(m.find_halfedge(v, w)) && !m.is_boundary(m.find_halfedge(w, v)))
                        continue;
                    q += m.point(w);
                    ++n;
                }
                if (n != 2) continue;
                target[size_t(v.idx())] = q / 2.0;
            } else {
                for (auto w : m.vv_range(v)) {
                    q += m.point(w);
                    ++n;
                }
                if (n == 0) continue;
                q /= double(n);
                const Vec3 nrm = m.normal(v);
                target[size_t(v.idx())] = q + nrm * (nrm | (m.point(v) - q));
            }
            moves[size_t(v.idx())] = 1;
        }
        for (auto v : m.vertices())
            if (moves[size_t(v.idx())]) project(v, target[size_t(v.idx())]);
    }

    ClothMesh& m;
    const RemeshParams& p;
    OpenMesh::FPropHandleT<char> m_inRegion;
    OpenMesh::VPropHandleT<char> m_locked;
    TriangleBvh m_bvh;
    std::vector<std::array<uint32_t, 3>> m_refTris;
    std::vector<Vec3> m_refRest;
    std::vector<Segment> m_boundary;
    double m_high = 0, m_low = 0;
};

double surfaceArea(const ClothMesh& mesh) {
    double area = 0;
    for (auto f : mesh.faces()) area += mesh.calc_face_area(f);
    return area;
}

void checkTarget(const ClothMesh& mesh, double L) {
    if (!std::isfinite(L) || L <= 0) throw InvalidInputError("the target edge length must be a positive number");
    const double faces = surfaceArea(mesh) / (std::sqrt(3.0) / 4.0 * L * L);
    if (faces > 2e7)
        throw InvalidInputError("an edge length of " + std::to_string(L) + " would make about " +
                                std::to_string(size_t(faces)) + " faces; choose a longer one");
}

RemeshReport runRemesh(ClothMesh& mesh, const RemeshParams& params, const std::vector<int>* region) {
    if (mesh.n_faces() == 0) throw InvalidInputError("the mesh is empty");
    if (params.iterations < 0 || params.iterations > 100)
        throw InvalidInputError("iterations must be between 0 and 100");
    const double L = resolveEdgeLength(mesh, params);
    checkTarget(mesh, L);
    ClothMesh work = mesh;  // the caller's mesh changes only on success
    RemeshReport report;
    {
        Remesher r(work, params, region);
        report = r.run(L);
    }
    mesh = std::move(work);
    return report;
}

}  // namespace

double edgeLengthForFaceCount(const ClothMesh& mesh, size_t faces) {
    if (faces == 0) throw InvalidInputError("the target face count must be positive");
    return std::sqrt(4.0 * surfaceArea(mesh) / (std::sqrt(3.0) * double(faces)));
}

double resolveEdgeLength(const ClothMesh& mesh, const RemeshParams& params) {
    if (!(params.edgeLength >= 0)) throw InvalidInputError("the target edge length must be a positive number");
    if (params.edgeLength > 0) return params.edgeLength;
    if (params.targetFaces > 0) return edgeLengthForFaceCount(mesh, params.targetFaces);
    return computeStats(mesh).meanEdgeLength;
}

RemeshReport remeshIsotropic(ClothMesh& mesh, const RemeshParams& params) {
    return runRemesh(mesh, params, nullptr);
}

RemeshReport remeshRegion(ClothMesh& mesh, const std::vector<int>& faces, const RemeshParams& params) {
    if (faces.empty()) throw InvalidInputError("the remesh region is empty");
    return runRemesh(mesh, params, &faces);
}

}  // namespace drapery
