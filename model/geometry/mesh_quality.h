#pragma once
// Quality figures of a triangle mesh against a target edge length, as the remeshing tests and
// `drapery-cli remesh --json` report them. O(V + F) plus a BVH query per vertex for Hausdorff.

#include "geometry/triangle_bvh.h"
#include "mesh/cloth_mesh.h"

namespace drapery {

struct MeshQuality {
    double meanEdge = 0, minEdge = 0, maxEdge = 0;
    double shareInRange = 0;      // edges within [4/5 L, 4/3 L]
    double shareShort = 0, shareLong = 0;  // below 4/5 L, above 4/3 L
    double minAngle = 0;          // degrees
    double shareAngleAbove20 = 0; // faces whose smallest angle is at least 20 degrees
    double valence6Share = 0;     // interior vertices of valence 6
    size_t degenerateFaces = 0;   // zero area
};

MeshQuality measureQuality(const ClothMesh& mesh, double targetEdgeLength);

// One-sided Hausdorff distance: the largest distance from a vertex or face centroid of `mesh`
// to the surface in `reference`.
double hausdorffTo(const ClothMesh& mesh, const TriangleBvh& reference);

}  // namespace drapery
