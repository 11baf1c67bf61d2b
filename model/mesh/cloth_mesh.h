#pragma once
// ClothMesh: the OpenMesh triangle mesh every Drapery algorithm works on, with the per-vertex
// properties later stages need (rest position, pin flag, fold membership), and exact snapshots
// that undo stores in place of handles (handles do not survive garbage collection).

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace drapery {

struct ClothTraits : public OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;
    using Normal = OpenMesh::Vec3d;
    VertexAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
    FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
    EdgeAttributes(OpenMesh::Attributes::Status);
    HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
};

using TriMeshBase = OpenMesh::TriMesh_ArrayKernelT<ClothTraits>;
using Vec3 = OpenMesh::Vec3d;

// Whether every coordinate is a finite number.
inline bool finite(const Vec3& p) {
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}
using VertexHandle = TriMeshBase::VertexHandle;
using FaceHandle = TriMeshBase::FaceHandle;
using EdgeHandle = TriMeshBase::EdgeHandle;
using HalfedgeHandle = TriMeshBase::HalfedgeHandle;

inline constexpr int32_t kNoFold = -1;

class ClothMesh : public TriMeshBase {
public:
    ClothMesh();
    ClothMesh(const ClothMesh& other);
    ClothMesh& operator=(const ClothMesh& other);

    const Vec3& rest(VertexHandle v) const { return property(m_rest, v); }
    Vec3& rest(VertexHandle v) { return property(m_rest, v); }
    bool pinned(VertexHandle v) const { return property(m_pinned, v) != 0; }
    void setPinned(VertexHandle v, bool on) { property(m_pinned, v) = on ? 1 : 0; }
    // Id of the fold whose construction created or moved this vertex, or kNoFold.
    int32_t fold(VertexHandle v) const { return property(m_fold, v); }
    void setFold(VertexHandle v, int32_t id) { property(m_fold, v) = id; }

    // Copies the current positions into the rest positions.
    void setRestFromCurrent();
    size_t pinnedCount() const;

private:
    void addProperties();

    OpenMesh::VPropHandleT<Vec3> m_rest;
    OpenMesh::VPropHandleT<uint8_t> m_pinned;
    OpenMesh::VPropHandleT<int32_t> m_fold;
};

// An exact, compact copy of a garbage-collected mesh: positions, faces in storage order with each
// face's vertices in its circulation order, and the per-vertex properties. restore(snapshot(m))
// rebuilds a mesh whose snapshot is bit-identical to the first.
struct MeshSnapshot {
    std::vector<Vec3> points;
    std::vector<std::array<uint32_t, 3>> faces;
    std::vector<Vec3> rest;
    std::vector<uint8_t> pinned;
    std::vector<int32_t> fold;

    size_t byteSize() const;
};

// \pre mesh has no deleted elements (call garbage_collection() first).
MeshSnapshot takeSnapshot(const ClothMesh& mesh);
// Rebuilds the mesh from a snapshot. Throws TopologyError if the faces do not form a manifold
// (only possible with a snapshot that did not come from takeSnapshot).
void restoreSnapshot(ClothMesh& mesh, const MeshSnapshot& snapshot);

// Whether OpenMesh's add_face(a, b, c) can insert this triangle. It refuses some impossible faces
// by returning an invalid handle, but for others (two existing edges at a corner whose one-ring
// has no free gap to relink into) it trips an assertion, which Debian's build keeps: this checks
// every condition first (free or boundary corners, free directed edges, a gap to relink into).
// Found by fuzzing project and mesh files; call it before any add_face on untrusted topology.
bool canAddTriangle(const ClothMesh& mesh, VertexHandle a, VertexHandle b, VertexHandle c);
// A key for the undirected edge between vertex ids a and b, for hash sets of edges.
inline uint64_t edgeKey(uint32_t a, uint32_t b) {
    return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a;
}
// Compares every double by its bit pattern (so -0.0 != 0.0 and NaN == the same NaN).
bool bitIdentical(const MeshSnapshot& a, const MeshSnapshot& b);

// The vertices of s without those marked in drop, in order, with their properties; faces are left
// to the caller. oldToNew[v] is v's new index, or -1 for a dropped vertex.
MeshSnapshot keepVertices(const MeshSnapshot& s, const std::vector<char>& drop,
                          std::vector<int>& oldToNew);

std::vector<Vec3> positions(const ClothMesh& mesh);
// \pre points.size() == mesh.n_vertices()
void setPositions(ClothMesh& mesh, const std::vector<Vec3>& points);

}  // namespace drapery
