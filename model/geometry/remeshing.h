#pragma once
// Isotropic remeshing (Botsch & Kobbelt, "A Remeshing Approach to Multiresolution Modeling",
// SGP 2004; the paper's reference [10]): per iteration, split edges longer than 4/3 L, collapse
// edges shorter than 4/5 L, flip edges toward valence 6 (4 on the boundary), relax vertices
// tangentially and project them back onto the input surface (closest point through a BVH built
// once per call). Boundary vertices slide along the input boundary polyline and boundary corners
// sharper than featureAngle stay put, so hems and openings keep their shape and loop count.
// Creases (runs of interior edges sharper than creaseAngle, at least 4 L long, that turn alone:
// not the facets of a coarse curved surface) are kept the same way, so no triangle cuts across
// a pleat or a waistband's edge.
// Pinned vertices never move and are never removed. Rest positions are carried by barycentric
// interpolation on the input; pins and fold ids pass to split midpoints whose two ends share them.
//
// Cost: O(k (V + F) log F) for k iterations. Invalidates all handles (garbage-collects).

#include <functional>
#include <vector>

#include "mesh/cloth_mesh.h"

namespace drapery {

struct RemeshParams {
    double edgeLength =
        0.0;  // target L; when 0, derived from targetFaces, else the mean edge length
    size_t targetFaces = 0;
    int iterations = 5;
    double featureAngle =
        30.0;  // degrees of turning that make a fixed corner of a boundary or crease
    // Interior edges whose two faces' normals differ by more than this (degrees) are creases:
    // kept as curves like the boundary (their vertices slide along them, they are never flipped
    // or collapsed across). 180 keeps none.
    double creaseAngle = 15.0;
    // A graded target: the edge length wanted at a point (finite, positive, model units),
    // instead of one L everywhere; edgeLength is then its largest value (used for the bounds).
    // Splits and collapses compare each edge with the field at its midpoint.
    std::function<double(const Vec3&)> sizing;
    // Edge lengths adapted to the input's curvature instead of one L (Dunyach, Vanderhaeghe,
    // Barthe and Botsch 2013, "Adaptive remeshing for real-time mesh deformation"): where the
    // larger principal curvature is k, a length in proportion to 1 / sqrt(k), the length at which
    // a chord strays from an arc by a fixed share of it; within [adaptiveMin, adaptiveMax] times
    // L, graded so that neighbours differ by at most half their distance. L (or the face count)
    // sets the field's scale: the field has the face count one L would give. Ignored when
    // `sizing` is given, and by region remeshes.
    bool adaptive = false;
    double adaptiveMin = 0.3, adaptiveMax = 2.5;
    // Called after every phase of every iteration with the fraction done (from any thread the
    // remesh runs on); returning false cancels (throws
    // OperationCancelled, the mesh untouched).
    std::function<bool(double)> progress;
};

struct RemeshReport {
    double edgeLength = 0;
    size_t splits = 0, collapses = 0, flips = 0;
};

// The edge length of an equilateral triangulation of the mesh's area with `faces` faces (the
// first guess of a remesh to a face count, which then corrects itself).
double edgeLengthForFaceCount(const ClothMesh& mesh, size_t faces);
// About how many faces a remesh at target L makes: the area over equilateral triangles of the
// remesh's typical mean edge, 1.045 L (the skirt at its mean length: 12,470 for 12,544 made).
double faceCountForEdgeLength(const ClothMesh& mesh, double L);
// A resolution fit for simulating the mesh: the edge length that gives about 6000 vertices for its
// area (the paper's models have about 6,000), and never a coarser mesh than it is (the mean edge
// length at most). What the editor offers an imported mesh of poor triangles.
inline constexpr size_t kSimulationVertices = 6000;
RemeshParams simulationRemeshParams(const ClothMesh& mesh);
// The resolved target length for these parameters on this mesh.
double resolveEdgeLength(const ClothMesh& mesh, const RemeshParams& params);

// Throws InvalidInputError (empty mesh, non-finite or absurd L: more than 20 million faces).
// The mesh is only modified on success.
RemeshReport remeshIsotropic(ClothMesh& mesh, const RemeshParams& params);

// The same, restricted to the given faces (by index): only edges whose faces all lie in the
// region change, and every vertex on the region's border stays fixed, so nothing outside the
// region (and its border ring) moves. Returns the report; the region's new faces are those with
// a vertex that was not there before or that moved.
// Copy (the default) works on a copy and changes the mesh only on success; InPlace skips the copy
// for a caller that discards the mesh when this throws (the fold eraser's private patch).
enum class RegionMode { Copy, InPlace };
RemeshReport remeshRegion(ClothMesh& mesh, const std::vector<int>& faces,
                          const RemeshParams& params, RegionMode mode = RegionMode::Copy);

// The interior edges (by edge index) a remesh with these parameters keeps as creases: sharper
// than creaseAngle, turning alone (a coarse mesh's facets, whose neighbours beside them turn as
// much, are not creases), in runs at least 4 L long.
std::vector<char> keptCreases(const ClothMesh& mesh, const RemeshParams& params);

// Flips each interior edge between two faces marked in editable (by face index) when that
// raises the smaller of the two faces' smallest angles, pass after pass until none does or
// `passes` are done; never an edge whose flip would fold the surface or exists already. Returns
// the flips made. Vertices do not move.
size_t flipForAngles(ClothMesh& mesh, const std::vector<char>& editable, int passes = 8);

}  // namespace drapery
