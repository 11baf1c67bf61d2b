#pragma once
// Where a triangle mesh passes through itself: pairs of faces that share no vertex and whose
// triangles intersect (an edge of one through the inside of the other). Faces that share a
// vertex or an edge are left out: they meet there by construction, and a fold through a shared
// vertex is what the remesher's own angle and normal checks are for.
//
// Used by the operations that must not create intersections (remeshing: a step that would is
// refused) and by tests. A bounding-volume hierarchy over the faces, O(F log F) to build; a
// query for one face's partners costs O(log F) plus the faces near it.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/triangle_bvh.h"
#include "mesh/cloth_mesh.h"

namespace drapery {

// Whether segment pq passes through the inside of triangle abc (its ends on opposite sides of
// the plane, the crossing point strictly inside).
bool segmentMeetsTriangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                          const Vec3& c);

// The same, closed: an end on the plane, or a crossing point on an edge or a corner, counts (the
// other layer of a garment whose front and back panels were cut alike lies straight across from
// each vertex, so a segment along a normal meets it at a corner).
bool segmentTouchesTriangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                            const Vec3& c);

// Whether triangles (a0, a1, a2) and (b0, b1, b2) intersect, touching included only where an
// edge passes through the other's inside (coplanar overlaps are not counted). The caller leaves
// out pairs that share a vertex.
bool trianglesIntersect(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0,
                        const Vec3& b1, const Vec3& b2);

class FaceIntersections {
public:
    // Over the mesh's faces now (deleted ones skipped; with `include`, by face index, only
    // those it marks), at the mesh's positions or at `positions` (by vertex index). The mesh
    // and the positions must outlive it. With positions, the faces are read from those and the
    // topology as it was built (it may not change); without, from the mesh live (below).
    explicit FaceIntersections(const ClothMesh& mesh, const std::vector<char>* include = nullptr,
                               const std::vector<Vec3>* positions = nullptr);

    // The faces that intersect the triangle (p0, p1, p2) and have none of the vertices `skip`
    // (its own corners, and any that will be merged with them). The faces are read from the mesh as
    // it is now, so the mesh may have changed since (vertices moved, edges flipped or collapsed:
    // the face handles stay); `slack` bounds how far any face has moved from where it was when this
    // was built (the hierarchy's boxes are that old), and faces deleted since are skipped. A face
    // added since is not seen.
    std::vector<int> crossing(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                              std::span<const int> skip, double slack = 0) const;

    // Whether any of these triangles intersects a face that has none of its own `skip` vertices
    // (-1 for none), the faces read as `crossing` reads them. One walk of the hierarchy for all
    // (over the union of their boxes), each face near them read once: a collapse asks this of
    // every face of its fan, and their boxes overlap.
    struct Query {
        Vec3 p[3];
        std::array<int, 4> skip;
    };
    bool anyCrossing(std::span<const Query> queries, double slack = 0) const;

    // All intersecting pairs, each once (lower face index first), for an unchanged mesh.
    std::vector<std::pair<int, int>> pairs() const;

private:
    const Vec3& point(VertexHandle v) const {
        return m_positions ? (*m_positions)[size_t(v.idx())] : m_mesh.point(v);
    }
    const ClothMesh& m_mesh;
    const std::vector<Vec3>* m_positions;
    TriangleBvh m_bvh;
    std::vector<int> m_face;  // the hierarchy's triangle i is face m_face[i]
};

// The intersecting face pairs of a mesh (deleted faces skipped).
size_t countIntersectingPairs(const ClothMesh& mesh);

// After a move of some vertices, from the mesh's positions to `after` (by vertex index): puts
// the moved vertices of every face that now passes through a face it did not pass through
// before back where they were (both faces' moved vertices), in rounds until none does, so the
// move makes no new intersection. Returns how many vertices went back. Cost: a hierarchy over
// the faces near the moved ones, once a round, and a query per moved face.
size_t keepFromCrossing(const ClothMesh& mesh, std::vector<Vec3>& after);

// Whether moving the mesh's vertices to `after` (by vertex index) makes a face pass through a face
// it did not pass through before (the same local search as keepFromCrossing's).
bool makesNewCrossing(const ClothMesh& mesh, const std::vector<Vec3>& after);

}  // namespace drapery
