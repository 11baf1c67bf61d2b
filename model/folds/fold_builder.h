#pragma once
// Sketched folds (paper §3.2.2, Fig. 5 and 7, Algorithm 2), built at their own resolution.
//
// buildFold turns a stroke on the surface into an editable fold:
//  1. Resolution. A fold narrower than kFoldEdgesAcross edges of the mesh under it is built on a
//     local refinement: the band around the stroke is remeshed (remeshRegion) with a graded
//     target, width / kFoldEdgesAcross within the fold growing to the mesh's own length a few
//     widths away, so its cross-section has vertices enough to show the profile. The paper lifts
//     one edge chain and inserts n_c intermediate vertices on the edges to its first ring
//     (Algorithm 2), so a fold was two or three edges wide and the three presets looked the same;
//     here the refinement's vertices play the intermediate vertices' part.
//  2. The ridge on the stroke. The stroke is resampled; each sample snaps to the nearest corner of
//     its face, consecutive corners are joined by flipping the edge between them (Fig. 5(c)) or by
//     the straightest short edge path, loops and zig-zags are removed, and the chain's vertices
//     slide onto the stroke where that folds no triangle over: the ridge is the stroke, not the
//     mesh's rows.
//  3. The band: every vertex within half the width of the stroke (found by walking the surface
//     from the chain, so another layer of cloth close by is not taken) records its origin, the
//     stroke's smoothed normal there, and its place along and across the stroke.
//  4. placeFold lifts each band vertex along its normal by height × taper(along) × profile(across
//     / half-width(along)), the profile being the smooth curve through the control points
//     (profileHeight). Height, profile, polarity and taper are edits of positions only. A lift
//     that would take the band through another layer of cloth is lowered until it does not
//     (placeWithoutCrossing), and the report says so.
// Cost: the refinement (a few thousand faces for a fold across the default skirt) and one walk of
// the band; placement O(band).

#include <functional>
#include <string>
#include <vector>

#include "geometry/triangle_bvh.h"
#include "project_state.h"

namespace drapery {

// Edges across a fold's width its band is refined to.
inline constexpr double kFoldEdgesAcross = 8.0;

struct FoldParams {
    bool convex = true;
    double height = 0.0;               // 0: defaultFoldHeight
    double width = 0.0;                // base to base; 0: two of the mesh's edges under the stroke
    double taper = kDefaultFoldTaper;  // share of the stroke each open end rises over, [0, 0.5]
    FoldProfile profile;
    // Lift against the surface normal. Ignored when a viewer position is given: the fold then
    // rises toward the side the user looked at.
    bool flipNormal = false;
    // Pen pressure per stroke point, in (0, 1] (empty: constant); scales the height, and the
    // width too when pressureWidth.
    std::vector<double> pressure;
    bool pressureWidth = false;
};

struct FoldReport {
    int32_t id = 0;
    size_t chainVertices = 0, bandVertices = 0, addedVertices = 0;
    double measuredHeight = 0;  // largest lift of a band vertex along its normal
    // > 0: the height asked for, lowered (to the fold's height) so that the fold does not pass
    // through the cloth next to it (placeWithoutCrossing).
    double requestedHeight = 0;
    bool refined = false;        // the band was remeshed to the fold's resolution
    double edgeLength = 0;       // mean edge length under the stroke the fold was built on
    std::vector<int32_t> baked;  // other folds this one overlapped, now baked
};

// Sensible defaults relative to the model's size (its bounding-box diagonal).
double defaultFoldHeight(const ClothMesh& mesh);
double defaultFoldWidth(const ClothMesh& mesh);

// The paper's Fig. 7 shapes with n control points (1..8): "triangle" on the straight line from
// the ridge to the base, "round" bulging outward, "slim" pulled in toward the base.
// Throws InvalidInputError for another name or count.
FoldProfile profilePreset(const std::string& name, int controls);
// Parses "triangle", "round", "slim" or "r1:r2,r1:r2,..." (a custom profile).
FoldProfile parseProfile(const std::string& text);
// Throws InvalidInputError unless 1..8 points with finite r1 in [-1, 3] and r2 strictly
// increasing inside (0, 1).
void validateProfile(const FoldProfile& profile);

// The cross-section through the control points: t = 0 on the ridge, 1 at the base; the share of
// the height there. A monotone piecewise cubic (Fritsch and Carlson 1980) through (0, 1), the
// control points and (1, 0): it never overshoots between points, follows a straight line where
// the points are on one (the triangle's flanks), and is flat at the base, so the flanks meet the
// cloth without a crease. 0 past the base.
class ProfileCurve {
public:
    explicit ProfileCurve(const FoldProfile& profile);
    double operator()(double t) const;

private:
    std::vector<double> m_x, m_y, m_slope;
};

// The share of the full height at arc length s along the fold's ridge line (1 for a closed fold
// or no taper; a smoothstep over taper × length at each open end).
double foldTaper(const Fold& fold, double s);

// Builds a fold with the given id along the stroke (points on or near the surface, in order) and
// appends its record to folds; folds it overlaps become baked, and every fold's vertex indices
// stay valid. viewer, when given, is the camera position the stroke was drawn from; bvh, when
// given, indexes the mesh as it is (saves building one).
// A stroke of more than 5000 points is thinned to about that many along its length first (its
// record keeps the thinned stroke).
// \pre mesh has no deleted elements. Throws InvalidInputError (stroke too short, off the mesh,
// bad parameters) with the mesh and folds as they were, bit for bit.
FoldReport buildFold(ClothMesh& mesh, std::vector<Fold>& folds, const std::vector<Vec3>& stroke,
                     const FoldParams& params, int32_t id, const Vec3* viewer = nullptr,
                     const TriangleBvh* bvh = nullptr);

// Positions of the fold's band for its current height, width (up to the width it was built
// with), taper, polarity and profile, written into positions (the mesh's vertex array).
// \pre fold.editable().
void placeFold(const Fold& fold, std::vector<Vec3>& positions);

// Places the fold over `before`: each band vertex moves by its placement minus its position in
// `reference` (the placement being replaced; for a fold being built, `before` itself), into
// `after`. Where that makes the cloth pass through itself (a layer closer behind or in front of
// the band than the fold's height: the mesh's positions must be `before`), the fold's height is
// lowered, by bisection, to the largest share of it that does not, and the share is returned (1:
// the full height). Throws InvalidInputError, with the fold as it was, when under 5% of the
// height is free.
double placeWithoutCrossing(const ClothMesh& mesh, Fold& fold, const std::vector<Vec3>& before,
                            const std::vector<Vec3>& reference, std::vector<Vec3>& after);

// Removes the fold. An editable fold gives back the surface it lifted (its band returns to its
// origins; the refined triangles stay, on the same surface); a baked one only leaves the list.
void removeFold(ClothMesh& mesh, std::vector<Fold>& folds, int32_t id);

// Rebuilds an editable fold from its stroke with new parameters (a wider band needs new
// vertices): removeFold, then buildFold with the same id, in the same place in the list.
FoldReport rebuildFold(ClothMesh& mesh, std::vector<Fold>& folds, int32_t id,
                       const FoldParams& params);

// The parameters a fold was built with (for a rebuild or the shape panel).
FoldParams foldParams(const Fold& fold);

// Keeps the entries of the fold's record (band and ridge) whose vertex `keep` accepts.
void keepRecordEntries(Fold& fold, const std::function<bool(uint32_t)>& keep);

// Marks a fold baked (why: shown in the Folds list) and drops its construction record.
void bakeFold(Fold& fold, const std::string& why);
// After vertices were renumbered (oldToNew[old] = new index or -1): remaps every editable fold,
// baking those that lost a vertex.
void remapFolds(std::vector<Fold>& folds, const std::vector<int>& oldToNew, const std::string& why);

// After the cloth moved as a whole (a simulation run, from `before` to `after`, same vertices):
// every editable fold's record follows the cloth, so the fold stays editable and Delete gives
// back the moved cloth without it. Each band vertex's offset from its origin (lift and gather)
// turns with the rotation that best maps its stretch of the fold, the band vertices within about
// a width along the ridge, from before to after (Kabsch's fit, by SVD); its origin, normal and
// side go with it. The carried origins are then faired (Laplacian rounds over the band, the
// cloth around it fixed): the run moved the cloth around the fold too, and the cloth without
// the fold is the smooth surface under it, not a copy of the fold's dent or bulge. A record that
// does not fit the mesh is baked.
void carryFolds(std::vector<Fold>& folds, const ClothMesh& mesh, const std::vector<Vec3>& before,
                const std::vector<Vec3>& after, const std::string& why);

// The largest distance of a band vertex from its origin along its normal.
double measuredFoldHeight(const Fold& fold, const std::vector<Vec3>& positions);

}  // namespace drapery
