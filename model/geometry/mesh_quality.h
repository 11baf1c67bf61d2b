#pragma once
// Quality figures of a triangle mesh against a target edge length, as the remeshing tests and
// `drapery-cli remesh --json` report them. O(V + F) plus a BVH query per vertex for Hausdorff.

#include <algorithm>

#include "geometry/triangle_bvh.h"
#include "mesh/cloth_mesh.h"

namespace drapery {

struct MeshQuality {
    double meanEdge = 0, minEdge = 0, maxEdge = 0;
    double shareInRange = 0;               // edges within [4/5 L, 4/3 L]
    double shareShort = 0, shareLong = 0;  // below 4/5 L, above 4/3 L
    double minAngle = 0;                   // degrees
    double shareAngleAbove20 = 0;          // faces whose smallest angle is at least 20 degrees
    double valence6Share = 0;              // interior vertices of valence 6
    size_t degenerateFaces = 0;            // zero area
};

MeshQuality measureQuality(const ClothMesh& mesh, double targetEdgeLength);

// sin² of the triangle's smallest angle (the one between its two longest edges): 0 for a
// degenerate triangle, 3/4 for an equilateral one. No square root, in plain doubles, for the
// loops that guard every move (remeshing, fold building).
inline double smallestAngleSin2(const Vec3& a, const Vec3& b, const Vec3& c) {
    const double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
    const double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
    const double wx = c[0] - b[0], wy = c[1] - b[1], wz = c[2] - b[2];
    const double lu = ux * ux + uy * uy + uz * uz, lv = vx * vx + vy * vy + vz * vz;
    const double lw = wx * wx + wy * wy + wz * wz;
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    // The product of the two longest squared lengths: all three over the shortest.
    const double shortest = std::min({lu, lv, lw});
    const double d = shortest > 0 ? lu * lv * lw / shortest : 0.0;
    return d > 0 ? (nx * nx + ny * ny + nz * nz) / d : 0.0;
}

// One-sided Hausdorff distance: the largest distance from a vertex or face centroid of `mesh`
// to the surface in `reference`.
double hausdorffTo(const ClothMesh& mesh, const TriangleBvh& reference);

}  // namespace drapery
