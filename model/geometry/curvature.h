#pragma once
// Principal curvatures and directions per vertex, and the crest lines of a surface: the ridges
// and valleys a drape's folds make, whether or not anyone sketched them.
//
// Curvature: Rusinkiewicz 2004, "Estimating curvatures and their derivatives on triangle meshes":
// per face, the second fundamental form that best maps the face's edges to the change of the
// vertex normals along them (least squares, three unknowns from six equations), carried into
// each corner's tangent frame and averaged with a third of the face's area as weight. The tensor
// is then averaged over one-rings `smoothing` times (as a 3 × 3 tensor, free of frames), which
// the noise of a simulated mesh needs. Signs follow the mesh's normals: a sphere whose normals
// point out has positive curvature (convex), a crease folded toward the back negative.
//
// Crest lines (after Ohtake, Belyaev and Seidel 2004, "Ridge-valley lines on meshes via implicit
// surface fitting", on the discrete estimate above): a ridge is where the larger principal
// curvature k1 is positive, dominates |k2|, is at least twice k2 (where the two are alike, as on
// a sphere, the direction is noise), and is maximal along its own direction d1, that is
// where e1 = ∇k1 · d1 changes sign from + to − along d1; valleys likewise for k2 < 0, minimal
// along d2. The gradient is a least-squares fit over each vertex's one-ring; the zero crossings
// of e on edges (with d oriented alike at both ends) are joined across each face where e,
// interpolated over the face, falls along d (rises, for a valley) into polylines, which are kept
// by their strength (curvature integrated along the line, the line's length over the fold's
// radius) and smoothed. The slope is taken over the face, not the edge, so that a crest running
// along the mesh's edges (a sketched fold's ridge, on its chain) is one line and not pieces.
//
// Cost: O(V + F) for both.

#include <vector>

#include "mesh/cloth_mesh.h"

namespace drapery {

struct PrincipalCurvature {
    double k1 = 0, k2 = 0;  // k1 >= k2
    Vec3 d1{0, 0, 0}, d2{0, 0, 0};
};

std::vector<PrincipalCurvature> principalCurvatures(const ClothMesh& mesh, int smoothing = 1);

struct CrestParams {
    int smoothing = 2;
    // A crest counts where |k| is at least this many times 1 / (mean edge length) (a fold of a
    // radius under 1 / minCurvature edges) ...
    double minCurvature = 0.08;
    // ... and the whole line is at least this long (in mean edges) and strong (∫|k| ds).
    double minLength = 4;
    double minStrength = 2.5;
    int smoothPasses = 3;
};

struct CrestLine {
    std::vector<Vec3> points;
    std::vector<double> curvature;  // |k| at each point
    bool ridge = true;              // convex (toward the normals); false: a valley
    bool closed = false;
    double strength = 0;  // ∫|k| ds
};

std::vector<CrestLine> crestLines(const ClothMesh& mesh, const CrestParams& params = {});

}  // namespace drapery
