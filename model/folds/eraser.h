#pragma once
// The fold eraser (paper §3.2.1, Algorithm 1): the selected faces are deleted and each resulting
// hole is filled by the minimum-angle advancing front — repeatedly take the smallest inner angle
// of the hole's loop; below π/2 join its two neighbours into a triangle, otherwise put a new
// vertex on the angle's bisector, at the mean of the two adjacent edge lengths, and make two
// triangles (the listing's "2/π" is read as π/2) — then the patch is remeshed locally twice and
// Taubin-smoothed once, with its border ring fixed.
//
// Angles and bisectors are measured in the plane of the hole (the area-weighted normal of the
// faces removed from it). A selection that reaches the cloth's boundary is filled up to it, and
// the boundary edges it removed become boundary again, so hems and openings stay open. An
// unselected island inside a selected area is erased with it (it would otherwise float). Pins in
// the area are dropped; folds with vertices in the area leave the fold list; folds next to it are
// baked.
//
// Cost: O(F) for the rebuild, O(h^2) per hole of h boundary vertices for the front, plus the
// local remesh of the patch.

#include <vector>

#include "project_state.h"

namespace drapery {

struct EraseParams {
    int remeshPasses = 2;  // local remeshing iterations on the patch (the paper: twice)
    int smoothPasses = 1;  // Taubin iterations on the patch (the paper: once)
    // Beyond the paper: after the remesh, fair the patch — a thin-plate (bi-Laplacian, uniform
    // weights) solve with the two rings around it fixed, so it continues the surrounding
    // curvature instead of spanning the hole's plane. Replaces the Taubin pass. The default: on a
    // curved sheet it lands within 3.5% of the fold height of the pre-fold surface where the
    // paper's fill stays 83% away (tests/model/test_eraser.cpp); false gives Algorithm 1 as
    // published.
    bool fair = true;
};

struct EraseReport {
    size_t holes = 0;
    size_t facesRemoved = 0, facesAdded = 0;
    size_t pinsDropped = 0;
    // Folds erased whole, baked, and cut short (the part left stays editable).
    std::vector<int32_t> foldsRemoved, foldsBaked, foldsShortened;
    double minAngle = 0;   // smallest angle of the patch's faces, degrees
    double deviation = 0;  // largest distance of a patch vertex from the plane of its hole's ring
    size_t islandsErased = 0;
};

// faces: indices into the garbage-collected mesh (duplicates ignored). Throws InvalidInputError
// (empty selection, out-of-range index, a selection of every face, a pinched area whose boundary
// touches itself at a vertex) with the mesh and folds untouched.
EraseReport eraseFaces(ClothMesh& mesh, std::vector<Fold>& folds, const std::vector<int>& faces,
                       const EraseParams& params = {});

// Faces whose centroid lies inside the sphere (for the CLI's --sphere and tests).
std::vector<int> facesInSphere(const ClothMesh& mesh, const Vec3& centre, double radius);

// Faces whose centroid projects inside the closed screen polygon (pixels, viewport-sized) and is
// the first surface hit along its camera ray: what a lasso selects of the visible cloth.
std::vector<int> facesInLasso(const ClothMesh& mesh, const CameraState& camera,
                              double viewportWidth, double viewportHeight,
                              const std::vector<std::array<double, 2>>& polygon);

}  // namespace drapery
