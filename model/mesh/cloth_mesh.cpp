#include "mesh/cloth_mesh.h"

#include <cstring>
#include <string>

#include "errors.h"

namespace drapery {

ClothMesh::ClothMesh() {
    addProperties();
}

ClothMesh::ClothMesh(const ClothMesh& other) : TriMeshBase(other) {
    // The base copy brings the property containers; the handles are plain indices into them.
    m_rest = other.m_rest;
    m_pinned = other.m_pinned;
    m_fold = other.m_fold;
}

ClothMesh& ClothMesh::operator=(const ClothMesh& other) {
    if (this != &other) {
        TriMeshBase::operator=(other);
        m_rest = other.m_rest;
        m_pinned = other.m_pinned;
        m_fold = other.m_fold;
    }
    return *this;
}

void ClothMesh::addProperties() {
    add_property(m_rest, "drapery:rest");
    add_property(m_pinned, "drapery:pinned");
    add_property(m_fold, "drapery:fold");
}

void ClothMesh::setRestFromCurrent() {
    for (auto v : vertices()) rest(v) = point(v);
}

size_t ClothMesh::pinnedCount() const {
    size_t n = 0;
    for (auto v : vertices()) n += pinned(v) ? 1 : 0;
    return n;
}

size_t MeshSnapshot::byteSize() const {
    return points.size() * sizeof(Vec3) * 2 + faces.size() * sizeof(faces[0]) + pinned.size() +
           fold.size() * sizeof(int32_t);
}

MeshSnapshot takeSnapshot(const ClothMesh& mesh) {
    MeshSnapshot s;
    const size_t nv = mesh.n_vertices();
    s.points.reserve(nv);
    s.rest.reserve(nv);
    s.pinned.reserve(nv);
    s.fold.reserve(nv);
    for (auto v : mesh.vertices()) {
        s.points.push_back(mesh.point(v));
        s.rest.push_back(mesh.rest(v));
        s.pinned.push_back(mesh.pinned(v) ? 1 : 0);
        s.fold.push_back(mesh.fold(v));
    }
    s.faces.reserve(mesh.n_faces());
    for (auto f : mesh.faces()) {
        std::array<uint32_t, 3> tri{};
        int k = 0;
        for (auto v : mesh.fv_range(f)) {
            if (k < 3) tri[k] = static_cast<uint32_t>(v.idx());
            ++k;
        }
        s.faces.push_back(tri);
    }
    return s;
}

namespace {

// The halfedge structure of a manifold, consistently oriented triangle list, computed on plain
// arrays in O(V + F): edges in the same order and orientation as face-by-face add_face would
// create them (first use, oriented as that face), each face's halfedge where add_face puts it (so
// the snapshot round-trips), every boundary vertex's outgoing halfedge on the boundary. Halfedge
// 2e runs along edge e as created, 2e + 1 against it.
struct HalfedgePlan {
    std::vector<std::array<uint32_t, 2>> edges;
    std::vector<int> next, face, vertexOut;
    std::vector<int> faceHalfedge;
};

// False when the faces are not such a list (a bad index, a repeated or unmatched directed edge, a
// vertex with two fans); the caller then takes the checked face-by-face path, which names the
// problem. add_face spent most of its time finding existing edges by circulating and relinking
// fans; a per-vertex table of outgoing corners answers that here.
bool planHalfedges(const MeshSnapshot& s, HalfedgePlan& plan) {
    const size_t nv = s.points.size(), nf = s.faces.size();
    std::vector<uint32_t> start(nv + 1, 0);
    for (const auto& t : s.faces) {
        if (t[0] >= nv || t[1] >= nv || t[2] >= nv || t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
            return false;
        for (uint32_t c : t) ++start[c + 1];
    }
    for (size_t i = 0; i < nv; ++i) start[i + 1] += start[i];
    // Outgoing directed edges per vertex: target vertex, and which face corner made the entry.
    std::vector<uint32_t> target(start.back()), fill(start.begin(), start.end() - 1),
        corner(3 * nf);
    for (size_t fi = 0; fi < nf; ++fi)
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = s.faces[fi][size_t(k)];
            corner[3 * fi + size_t(k)] = fill[a];
            target[fill[a]++] = s.faces[fi][size_t((k + 1) % 3)];
        }
    // A directed edge twice: two faces on the same side of an edge (non-manifold or flipped).
    for (size_t a = 0; a < nv; ++a)
        for (uint32_t i = start[a]; i < start[a + 1]; ++i)
            for (uint32_t j = i + 1; j < start[a + 1]; ++j)
                if (target[i] == target[j]) return false;
    auto find = [&](uint32_t a, uint32_t b) -> int {
        for (uint32_t i = start[a]; i < start[a + 1]; ++i)
            if (target[i] == b) return int(i);
        return -1;
    };
    std::vector<int> halfedge(start.back(), -1);  // per entry
    std::vector<int> boundary;                    // halfedges without a face
    plan.edges.clear();
    plan.edges.reserve(nf * 3 / 2 + nv);
    for (size_t fi = 0; fi < nf; ++fi)
        for (int k = 0; k < 3; ++k) {
            const uint32_t ab = corner[3 * fi + size_t(k)];
            if (halfedge[ab] >= 0) continue;
            const uint32_t a = s.faces[fi][size_t(k)], b = s.faces[fi][size_t((k + 1) % 3)];
            const int e = int(plan.edges.size());
            plan.edges.push_back({a, b});
            halfedge[ab] = 2 * e;
            const int ba = find(b, a);
            if (ba >= 0)
                halfedge[size_t(ba)] = 2 * e + 1;
            else
                boundary.push_back(2 * e + 1);
        }
    const size_t nh = 2 * plan.edges.size();
    auto to = [&](int h) { return plan.edges[size_t(h) / 2][(h & 1) ? 0 : 1]; };
    plan.next.assign(nh, -1);
    plan.face.assign(nh, -1);
    plan.faceHalfedge.resize(nf);
    for (size_t fi = 0; fi < nf; ++fi) {
        int h[3];
        for (int k = 0; k < 3; ++k) h[k] = halfedge[corner[3 * fi + size_t(k)]];
        plan.faceHalfedge[fi] = h[2];
        for (int k = 0; k < 3; ++k) {
            plan.face[size_t(h[k])] = int(fi);
            plan.next[size_t(h[k])] = h[(k + 1) % 3];
        }
    }
    // At a manifold vertex exactly one boundary halfedge leaves and one arrives.
    plan.vertexOut.assign(nv, -1);
    std::vector<int> boundaryOut(nv, -1);
    for (int g : boundary) {
        const uint32_t from = to(g ^ 1);
        if (boundaryOut[from] >= 0) return false;  // two gaps at one vertex
        boundaryOut[from] = g;
    }
    for (int g : boundary) {
        const int next = boundaryOut[to(g)];
        if (next < 0) return false;
        plan.next[size_t(g)] = next;
    }
    // Vertex halfedges: the boundary one, else the first corner's outgoing edge; every fan must be
    // one cycle covering all of the vertex's faces.
    for (size_t v = 0; v < nv; ++v) {
        int h = boundaryOut[v];
        if (h < 0 && start[v] < start[v + 1]) h = halfedge[start[v]];
        if (h < 0) continue;  // isolated vertex
        plan.vertexOut[v] = h;
        const size_t faces = start[v + 1] - start[v];
        size_t seen = 0;
        int g = h;
        do {
            if (plan.face[size_t(g)] >= 0) ++seen;
            g = plan.next[size_t(g ^ 1)];
        } while (g != h && seen <= faces);
        if (seen != faces) return false;
    }
    return true;
}

// Writes a checked plan into the mesh (cleared first): the kernel is sized once instead of growing
// every property element by element; normals as OpenMesh computes them, the vertex sums taken in
// face order.
void applyPlan(ClothMesh& mesh, const MeshSnapshot& s, const HalfedgePlan& plan) {
    const size_t nv = s.points.size(), nf = s.faces.size();
    mesh.clean_keep_reservation();
    mesh.resize(nv, plan.edges.size(), nf);
    for (size_t i = 0; i < nv; ++i) {
        const VertexHandle v{int(i)};
        mesh.set_point(v, s.points[i]);
        mesh.rest(v) = i < s.rest.size() ? s.rest[i] : s.points[i];
        mesh.setPinned(v, i < s.pinned.size() && s.pinned[i] != 0);
        mesh.setFold(v, i < s.fold.size() ? s.fold[i] : kNoFold);
        if (plan.vertexOut[i] >= 0) mesh.set_halfedge_handle(v, HalfedgeHandle{plan.vertexOut[i]});
    }
    for (size_t e = 0; e < plan.edges.size(); ++e) {
        mesh.set_vertex_handle(HalfedgeHandle{int(2 * e)}, VertexHandle{int(plan.edges[e][1])});
        mesh.set_vertex_handle(HalfedgeHandle{int(2 * e + 1)}, VertexHandle{int(plan.edges[e][0])});
    }
    for (size_t h = 0; h < plan.next.size(); ++h) {
        const HalfedgeHandle hh{int(h)};
        if (plan.face[h] >= 0) mesh.set_face_handle(hh, FaceHandle{plan.face[h]});
        mesh.set_next_halfedge_handle(hh, HalfedgeHandle{plan.next[h]});
    }
    std::vector<Vec3> sum(nv, Vec3(0, 0, 0));
    for (size_t fi = 0; fi < nf; ++fi) {
        const FaceHandle f{int(fi)};
        mesh.set_halfedge_handle(f, HalfedgeHandle{plan.faceHalfedge[fi]});
        const auto& t = s.faces[fi];  // the face's corners in circulation order
        const Vec3 n = mesh.TriMeshBase::PolyMesh::calc_face_normal(s.points[t[0]], s.points[t[1]],
                                                                    s.points[t[2]]);
        mesh.set_normal(f, n);
        for (uint32_t c : t) sum[c] += n;
    }
    for (size_t i = 0; i < nv; ++i) {
        const double len = sum[i].norm();
        mesh.set_normal(VertexHandle{int(i)}, len != 0.0 ? sum[i] * (1.0 / len) : sum[i]);
    }
}

}  // namespace

void restoreSnapshot(ClothMesh& mesh, const MeshSnapshot& s) {
    {
        HalfedgePlan plan;
        if (planHalfedges(s, plan)) {
            applyPlan(mesh, s, plan);  // nothing above touched the mesh; this only writes it
            return;
        }
    }
    ClothMesh rebuilt;
    rebuilt.reserve(s.points.size(), s.faces.size() * 3 / 2 + s.points.size(), s.faces.size());
    for (size_t i = 0; i < s.points.size(); ++i) {
        auto v = rebuilt.add_vertex(s.points[i]);
        rebuilt.rest(v) = i < s.rest.size() ? s.rest[i] : s.points[i];
        rebuilt.setPinned(v, i < s.pinned.size() && s.pinned[i] != 0);
        rebuilt.setFold(v, i < s.fold.size() ? s.fold[i] : kNoFold);
    }
    const auto nv = s.points.size();
    for (size_t i = 0; i < s.faces.size(); ++i) {
        const auto& t = s.faces[i];
        if (t[0] >= nv || t[1] >= nv || t[2] >= nv)
            throw TopologyError("snapshot face " + std::to_string(i) +
                                " refers to a missing vertex");
        const VertexHandle a{int(t[0])}, b{int(t[1])}, c{int(t[2])};
        if (!canAddTriangle(rebuilt, a, b, c) || !rebuilt.add_face(a, b, c).is_valid())
            throw TopologyError("snapshot face " + std::to_string(i) + " is not manifold");
    }
    rebuilt.update_normals();
    mesh = std::move(rebuilt);
}

bool canAddTriangle(const ClothMesh& m, VertexHandle a, VertexHandle b, VertexHandle c) {
    const VertexHandle v[3] = {a, b, c};
    if (a == b || b == c || a == c) return false;
    for (VertexHandle x : v)
        if (!x.is_valid() || size_t(x.idx()) >= m.n_vertices() || !m.is_boundary(x)) return false;
    HalfedgeHandle h[3];
    for (int i = 0; i < 3; ++i) {
        h[i] = m.find_halfedge(v[i], v[(i + 1) % 3]);
        if (h[i].is_valid() && !m.is_boundary(h[i])) return false;  // that side is taken
    }
    for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3;
        // Both edges at corner v[j] exist but do not follow each other: the faces between them
        // must move to another free gap around v[j].
        if (!h[i].is_valid() || !h[j].is_valid() || m.next_halfedge_handle(h[i]) == h[j]) continue;
        const size_t limit = m.valence(v[j]) + 2;
        HalfedgeHandle gap = m.opposite_halfedge_handle(h[j]);
        size_t steps = 0;
        do {
            gap = m.opposite_halfedge_handle(m.next_halfedge_handle(gap));
            if (++steps > limit || !gap.is_valid()) return false;
        } while (!m.is_boundary(gap) || gap == h[i]);
        if (m.next_halfedge_handle(gap) == h[j]) return false;
    }
    return true;
}

namespace {
template <typename T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
}  // namespace

bool bitIdentical(const MeshSnapshot& a, const MeshSnapshot& b) {
    return sameBytes(a.points, b.points) && sameBytes(a.faces, b.faces) &&
           sameBytes(a.rest, b.rest) && sameBytes(a.pinned, b.pinned) && sameBytes(a.fold, b.fold);
}

MeshSnapshot keepVertices(const MeshSnapshot& s, const std::vector<char>& drop,
                          std::vector<int>& oldToNew) {
    const size_t nv = s.points.size();
    oldToNew.assign(nv, -1);
    MeshSnapshot out;
    out.points.reserve(nv);
    for (size_t v = 0; v < nv; ++v) {
        if (v < drop.size() && drop[v]) continue;
        oldToNew[v] = int(out.points.size());
        out.points.push_back(s.points[v]);
        out.rest.push_back(v < s.rest.size() ? s.rest[v] : s.points[v]);
        out.pinned.push_back(v < s.pinned.size() ? s.pinned[v] : 0);
        out.fold.push_back(v < s.fold.size() ? s.fold[v] : kNoFold);
    }
    return out;
}

std::vector<Vec3> positions(const ClothMesh& mesh) {
    std::vector<Vec3> p;
    p.reserve(mesh.n_vertices());
    for (auto v : mesh.vertices()) p.push_back(mesh.point(v));
    return p;
}

void setPositions(ClothMesh& mesh, const std::vector<Vec3>& points) {
    size_t i = 0;
    for (auto v : mesh.vertices()) mesh.set_point(v, points[i++]);
    mesh.update_normals();
}

}  // namespace drapery
