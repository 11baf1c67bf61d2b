#pragma once
// Exact contacts between the cloth and the triangles of body meshes, for what a body's distance
// grid (simulation/colliders.h) cannot hold: features thinner than a grid cell (fingers, a fin,
// the edge of a shoulder) and a body's corners and edges poking between the cloth's vertices.
// The grid samples the body at 64 cells across its longest side, so a feature under a cell is
// rounded off or lost; and it is queried only at the cloth's vertices, so a corner of the body
// can pass through the inside of a cloth triangle without any vertex noticing.
//
// The same three tests as self-collision (Bridson, Fedkiw and Anderson 2002), with the body
// fixed: a cloth vertex against a body triangle, a body vertex against a cloth triangle, and a
// cloth edge against a body edge. A pair nearer than the thickness is parted to it along the
// body's outward side; a pair that crossed since the last check (the signed distance changed
// sign where, with the cloth's motion taken as linear, the two met, or where they meet now) is
// put back outside. Only
// the cloth moves, so the response (contact.h) weighs the cloth's points alone. Which side is
// outside comes from the body's orientation (a closed mesh, faces counter-clockwise seen from
// outside) and, for a pair already closer than the thickness on the inner side, from where the
// pair started: a thin plate's far face never pulls the cloth lying on its near face through it.
//
// Which faces: only those whose grid is off, somewhere on them (corners, edge midpoints,
// centroid), by more than a quarter of the thickness. On a smooth body with triangles larger
// than the grid's error the grid alone holds the cloth and this costs nothing; the corners and
// edges the grid rounds off and the features it misses get the exact tests.
//
// When: the pairs are found at the self-collision checks (about every 16 sub-steps), and parted
// again after every sub-step in between, and after the check's own Provot sweeps: a cloth held
// up on a corner is pulled back through it by those sweeps within a few sub-steps, as its
// springs carry the weight hanging from it.
//
// Broad phase: a TriangleBvh over those faces, queried with each cloth triangle's box swept
// over the interval and grown by the thickness. Each cloth vertex and edge is tested from one
// triangle of its own (its owner), and each body vertex and edge from one of the body's, so no
// pair is found twice and no list needs sorting: a vertex within reach of a body triangle lies
// in every one of its triangles' boxes. A cloth triangle found a mean edge clear of every such
// face skips the search until it has moved a mean edge.
//
// Deterministic: the candidates and the contacts run in a fixed order.
// Cost per check: O(F log B) for F cloth triangles near B selected body faces, plus the pairs
// in contact; per sub-step, the pairs.

#include <cstdint>
#include <vector>

#include "geometry/triangle_bvh.h"
#include "mesh/cloth_mesh.h"
#include "project_state.h"
#include "simulation/colliders.h"

namespace drapery {

struct BodyContactStats {
    size_t candidates = 0;   // pairs at the last check
    long long contacts = 0;  // constraints that acted, since the start
};

class BodyContacts {
public:
    BodyContacts() = default;
    // The cloth's topology and its positions now (the first interval's start), the enabled mesh
    // bodies among colliders and their distance grids (grids, built from the same colliders),
    // and the thickness h.
    BodyContacts(const ClothMesh& mesh, const std::vector<Collider>& colliders,
                 const ColliderSet& grids, double h);

    // Nothing to do: no mesh bodies, or none whose grid is off by more than a share of the
    // thickness anywhere (a smooth body, coarse triangles: the grid holds it).
    bool empty() const { return m_bvh.empty(); }
    // Which body faces need the exact contacts depends on the thickness.
    void setThickness(double h);
    size_t sharpFaces() const { return m_sharp.size(); }

    // The next interval starts at x (4 doubles a vertex).
    void restart(const double* x);

    // Ends the interval (`substeps` sub-steps long) at positions x with the Verlet history prev:
    // finds the pairs and parts the cloth from the bodies to thickness h (model units). Pinned
    // vertices have inverse mass 0; mu: friction, 0..1. Returns the constraints that acted. The
    // interval goes on until restart.
    size_t solve(double* x, double* prev, const double* invMass, double h, double mu, int substeps);
    // The same pairs parted again, after something else moved the cloth (Provot's sweeps pull a
    // cloth held up on a corner back through it).
    size_t enforce(double* x, double* prev, const double* invMass, double h, double mu,
                   int substeps);

    const BodyContactStats& stats() const { return m_stats; }

private:
    size_t m_n = 0;
    // The cloth: triangles (3 each), edges (2 each), each triangle's edges, and the owners.
    std::vector<uint32_t> m_tris, m_edges, m_triEdges;
    std::vector<uint32_t> m_vertexOwner, m_edgeOwner;  // a cloth triangle each
    // The bodies, merged.
    std::vector<Vec3> m_points;
    std::vector<std::array<uint32_t, 3>> m_faces;
    std::vector<uint32_t> m_faceBody;                  // its mesh body's ordinal
    std::vector<double> m_gridError;                   // how far its grid is off on it
    std::vector<Vec3> m_faceNormal;                    // unit, outward
    std::vector<Vec3> m_vertexNormal;                  // unit, outward (area-weighted)
    std::vector<std::array<uint32_t, 2>> m_bodyEdges;  // body vertex pairs
    std::vector<Vec3> m_edgeNormal;                    // unit, the sum of its faces' normals
    std::vector<std::array<uint32_t, 3>> m_bodyTriEdges;
    // The faces that get the exact contacts (setThickness), in a hierarchy whose triangle j is
    // face m_sharp[j]; the owners are such j.
    double m_selectedFor = -1;
    std::vector<uint32_t> m_sharp;
    TriangleBvh m_bvh;
    std::vector<uint32_t> m_bodyVertexOwner, m_bodyEdgeOwner;
    double m_meanEdge = 0;
    std::vector<double> m_start;   // the interval's start
    std::vector<double> m_motion;  // per vertex, over the interval
    // The candidates: (cloth vertex, body triangle), (body vertex, cloth triangle),
    // (cloth edge, body edge).
    std::vector<std::pair<uint32_t, uint32_t>> m_vt, m_tv, m_ee;
    // Cloth triangles found clear of the bodies by a skin, and their corners then (9 each).
    std::vector<uint8_t> m_clear;
    std::vector<double> m_clearAt;
    BodyContactStats m_stats;
};

}  // namespace drapery
