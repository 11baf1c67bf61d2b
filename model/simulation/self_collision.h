#pragma once
// Cloth–cloth contact for the solver: the cloth keeps a thickness between any two of its parts
// that are not neighbours, and a cloth that already passes through itself is pulled apart.
//
// Proximity (Bridson, Fedkiw and Anderson 2002, "Robust treatment of collisions, contact and
// friction for cloth animation"): vertex–triangle pairs (the vertex over the triangle's inside)
// and edge–edge pairs (closest points inside both edges) nearer than the thickness are pushed
// apart to it, as position constraints weighted by the inverse masses (Provot 1997's response in
// position form). What the interval brought into contact is pushed out as velocity, its parting
// speed spread over the interval (an inelastic contact); an overlap there from the start is moved
// out without a kick; the tangential velocity is cut by Coulomb friction. A pair that crossed
// within the interval since the last check (its signed distance changed sign where, with the
// motion taken as linear, the vertex was over the triangle or the edges met) is put back on the
// side it started on: the continuous part of the test. Triangles that share a corner keep only
// half the thickness (a crease may close, not fold through), and where the mesh is finer
// than its mean the thickness shrinks with its edges (a fold built at its own resolution).
//
// Broad phase: a bounding-volume hierarchy over the triangles, built once on the rest shape and
// refitted at every check with the boxes swept over the interval and each node's cone of
// normals. A connected part of the surface whose normals all lie within 90° of one direction
// cannot touch itself (Volino and Magnenat-Thalmann 1994, "Efficient self-collision detection on
// smoothly discretized surface animations using geometrical shape regularity"), so the smooth
// parts of a drape are skipped whole and only folds and layers cost anything.
//
// Untangling: where two triangles intersect (an imported garment, an old project), the side
// memory would lock the intersection in. Those pairs are searched for every few frames (every
// frame while some are found); the smaller region
// the crossing edges cut off (Baraff, Witkin and Kass 2003, "Untangling cloth": a flood fill over
// the surface bounded by the edges that pierce it) is marked and left out of the proximity
// tests, and each crossing edge's end in it is drawn back through the triangle it pierces, so
// the region returns over the following frames.
//
// Deterministic: the traversal and the contacts run in a fixed order.
// Cost per check: O(F) to refit, plus the pairs near folds and layers.

#include <cstdint>
#include <vector>

#include "mesh/cloth_mesh.h"
#include "simulation/lanes.h"

namespace drapery {

struct SelfCollisionStats {
    size_t vertexTriangle = 0;  // candidate pairs at the last check
    size_t edgeEdge = 0;
    long long checks = 0;     // checks since the start
    long long contacts = 0;   // constraints that acted, since the start
    size_t intersecting = 0;  // intersecting triangle pairs at the last search (untangling)
};

class SelfCollision {
public:
    SelfCollision() = default;
    // The cloth's topology, its rest shape (the hierarchy's grouping) and its positions now (the
    // start of the first interval). thickness > 0 in model units.
    SelfCollision(const ClothMesh& mesh, double thickness);

    bool empty() const { return m_tris.empty(); }
    double thickness() const { return m_thickness; }
    // The lanes its refit, traversal and exact tests run in (none: one after the other here);
    // the results are the same either way.
    void setLanes(Lanes* lanes) { m_lanes = lanes; }
    void setThickness(double thickness) { m_thickness = thickness; }

    // The next interval starts at x (4 doubles a vertex), e.g. when self-collision is turned on.
    void restart(const double* x);

    // Ends the interval (`substeps` sub-steps long) at positions x with the Verlet history prev
    // (4 doubles a vertex): finds and resolves the contacts, then starts the next interval at
    // the result. Pinned vertices have inverse mass 0; mu: friction, 0..1. Returns the
    // constraints that acted.
    size_t solve(double* x, double* prev, const double* invMass, double mu, int substeps);

    // Finds the triangle pairs that intersect at x and what untangling needs (see the header).
    // Call once a frame, at an interval's start; returns the pairs.
    size_t findIntersections(const double* x);

    const SelfCollisionStats& stats() const { return m_stats; }

private:
    struct Box {
        double lo[3], hi[3];
    };
    struct Node {
        Box rest, box;
        double axis[3];  // the area-weighted normal sum (not unit)
        double unit[3];  // the same, unit (0 when the sum is 0)
        double cosHalf;  // the cone's half-angle cosine; <= 0: not flat (90° or more)
        double sinHalf;
        uint32_t first, count;  // the node's triangles: m_order[first, first + count)
        int left = -1, right = -1;
        bool connected = false;      // its triangles form one connected piece of surface
        bool childrenTouch = false;  // its two children share a vertex
    };
    using Pairs = std::vector<std::pair<uint32_t, uint32_t>>;
    struct Job {
        int a, b;
        bool self, touching;  // a against itself, or a against b
    };
    // One lane's contact candidates (candidates() merges the two).
    struct LaneContacts {
        Pairs vt, ee, vtNear, eeNear;
    };
    int build(uint32_t first, uint32_t count, const std::vector<Vec3>& centroid);
    void refit(const double* x, const double* start, double grow);
    void refitTriangles(const double* x, const double* start, double half, size_t first,
                        size_t last);
    void refitNodes(size_t first, size_t last);
    bool flat(const Node& n) const;
    bool flatTogether(const Node& a, const Node& b) const;
    static void coneOver(Node& node, const Node& l, const Node& r);
    void selfPairs(int node, Pairs& out) const;
    void pairPairs(int a, int b, bool siblings, Pairs& out) const;
    void leafPairs(const Node& a, const Node& b, Pairs& out) const;
    void traversalJobs(int node, int depth);
    // The triangle pairs whose boxes overlap, into m_pairs (in no particular order).
    void boxPairs();
    void candidates(const double* x, const double* start, double reach);
    // The exact proximity tests of m_pairs[first, last) (candidates()).
    void closePairs(const double* x, const double* start, double reach, size_t first, size_t last,
                    LaneContacts& out) const;

    size_t m_n = 0;
    double m_thickness = 0;
    double m_meanEdge = 0;
    std::vector<uint32_t> m_tris;      // 3 per triangle
    std::vector<uint32_t> m_edges;     // 2 per edge
    std::vector<uint32_t> m_triEdges;  // 3 per triangle
    std::vector<uint32_t> m_order;     // triangles in hierarchy order
    std::vector<Node> m_nodes;
    std::vector<Box> m_triBox;        // per triangle, grown by the reach (refit)
    std::vector<double> m_triNormal;  // per triangle, area-weighted then unit (6 each, refit)
    std::vector<double> m_start;      // the interval's start, 4 doubles a vertex
    std::vector<double> m_motion;     // per vertex, over the interval (candidates)
    // Found by the traversal: triangle pairs whose boxes overlap, then the contact candidates.
    std::vector<std::pair<uint32_t, uint32_t>> m_pairs, m_vt, m_ee;
    // The same from triangles that share a corner (kept apart by half the thickness).
    std::vector<std::pair<uint32_t, uint32_t>> m_vtNear, m_eeNear, m_scratchPairs;
    // Untangling: vertices left out of the proximity tests (1), and the crossing edges to draw
    // back: the mover goes through the triangle to the keeper's side.
    std::vector<double> m_scale;  // per vertex: its edges' mean over the mesh's, at most 1
    std::vector<uint8_t> m_tangled;
    bool m_anyTangled = false;
    struct Crossing {
        uint32_t mover, keeper, triangle;
    };
    std::vector<Crossing> m_crossings;
    // Vertex to edge adjacency (CSR) and the cloth's connected pieces.
    std::vector<uint32_t> m_adjacencyStart, m_adjacency;
    std::vector<int> m_piece;
    int m_pieceCount = 0;
    SelfCollisionStats m_stats;
    Lanes* m_lanes = nullptr;
    std::vector<Job> m_jobs;
    Pairs m_lanePairs[2];
    LaneContacts m_laneContacts[2];
};

}  // namespace drapery
