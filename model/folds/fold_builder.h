#pragma once
// Sketched folds (paper §3.2.2, Fig. 5 and Algorithm 2).
//
// buildFold turns a stroke on the surface into an editable fold:
//  1. the stroke is resampled and each sample snaps to the nearest corner of the face it lies on;
//     consecutive vertices are joined by flipping the edge between them when they face each other
//     across one (Fig. 5(c)), else by the straightest short edge path; loops and zig-zags (a vertex
//     whose two chain neighbours are adjacent) are removed and the chain vertices slide onto the
//     stroke where that cannot fold a triangle over;
//  2. the chain is lifted along the (smoothed) surface normal by the height, tapering smoothly to
//     zero at an open chain's ends;
//  3. Algorithm 2: every edge from a lifted vertex v_i to a first-ring neighbour v_j that is not
//     lifted gets n_c intermediate vertices at v_i,origin + r1 (v_i - v_i,origin) + r2 (v_j -
//     v_i,origin), and every face around the chain is re-triangulated into a cap at the lifted
//     vertex, strips between neighbouring spokes and a base row on the unlifted edge (the paper's
//     steps 17-18 name the base triangles inconsistently; the strip here closes the quad
//     (p_ij1,nc, v_j1, v_j2, p_ij2,nc)). Faces with two lifted corners become a fan of strips
//     converging on their unlifted corner. The result is manifold and keeps the orientation.
// A requested width makes the chain's first ring span it: the band around the stroke is first
// remeshed locally to edge length width / 2 when the mesh there is more than 30% off.
//
// The fold's record (chain, origins, normals, weights, spokes and the faces it replaced) lets
// placeFold re-place it for a new height or profile without touching topology, and removeFold
// restore the surface it replaced. Cost: O(F) per build or removal (one mesh rebuild), O(spokes)
// per placement.

#include <string>
#include <vector>

#include "geometry/triangle_bvh.h"
#include "project_state.h"

namespace drapery {

struct FoldParams {
    bool convex = true;
    double height = 0.0;  // 0: defaultFoldHeight
    double width = 0.0;   // 0: the chain's first ring as the mesh has it
    FoldProfile profile;
    // Lift against the surface normal. Ignored when a viewer position is given: the fold then
    // rises toward the side the user looked at.
    bool flipNormal = false;
};

struct FoldReport {
    int32_t id = 0;
    size_t chainVertices = 0, liftedVertices = 0, addedVertices = 0, addedFaces = 0,
           removedFaces = 0;
    size_t flips = 0;
    double measuredHeight = 0;   // largest lift of a chain vertex along its normal
    bool remeshed = false;       // the band was remeshed for the requested width
    std::vector<int32_t> baked;  // other folds this one overlapped, now baked
};

// Sensible defaults relative to the model's size (its bounding-box diagonal).
double defaultFoldHeight(const ClothMesh& mesh);
double defaultFoldWidth(const ClothMesh& mesh);

// The paper's Fig. 7 shapes with n control points (1..8): "triangle" on the straight line from
// the lifted vertex to its neighbour, "round" bulging outward, "slim" pulled in toward the base.
// Throws InvalidInputError for another name or count.
FoldProfile profilePreset(const std::string& name, int controls);
// Parses "triangle", "round", "slim" or "r1:r2,r1:r2,..." (a custom profile).
FoldProfile parseProfile(const std::string& text);
// Throws InvalidInputError unless 1..8 points with finite r1 in [-1, 3] and r2 strictly
// increasing inside (0, 1).
void validateProfile(const FoldProfile& profile);

// Builds a fold with the given id along the stroke (points on or near the surface, in order) and
// appends its record to folds; folds it overlaps become baked, and every fold's vertex indices
// stay valid. viewer, when given, is the camera position the stroke was drawn from; bvh, when
// given, indexes the mesh as it is (saves building one).
// \pre mesh has no deleted elements. Throws InvalidInputError (stroke too short, off the mesh,
// bad parameters) with the mesh and folds as they were, bit for bit.
FoldReport buildFold(ClothMesh& mesh, std::vector<Fold>& folds, const std::vector<Vec3>& stroke,
                     const FoldParams& params, int32_t id, const Vec3* viewer = nullptr,
                     const TriangleBvh* bvh = nullptr);

// Positions of the fold's chain and intermediate vertices for its current height, polarity and
// profile, written into positions (the mesh's vertex array). \pre fold.editable(), the profile
// has as many controls as the fold's spokes have points.
void placeFold(const Fold& fold, std::vector<Vec3>& positions);

// Removes the fold. An editable fold gives back the surface it replaced (its intermediate vertices
// go, its chain returns to where it was); a baked one only leaves the list. Vertex indices of the
// other folds are remapped. Throws TopologyError if the fold's faces are no longer in the mesh.
void removeFold(ClothMesh& mesh, std::vector<Fold>& folds, int32_t id);

// Rebuilds an editable fold from its stroke with new parameters (width or control count
// changes need new topology): removeFold, then buildFold with the same id.
FoldReport rebuildFold(ClothMesh& mesh, std::vector<Fold>& folds, int32_t id,
                       const FoldParams& params);

// Marks a fold baked and drops its construction record.
void bakeFold(Fold& fold);
// After vertices were renumbered (oldToNew[old] = new index or -1): remaps every editable fold,
// baking those that lost a vertex.
void remapFolds(std::vector<Fold>& folds, const std::vector<int>& oldToNew);

// The largest distance of a lifted chain vertex from its origin along its normal.
double measuredFoldHeight(const Fold& fold, const std::vector<Vec3>& positions);

}  // namespace drapery
