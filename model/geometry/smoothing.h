#pragma once
// Taubin lambda|mu smoothing (Taubin, "A Signal Processing Approach to Fair Surface Design",
// SIGGRAPH 1995; the paper's reference [11]): each iteration is a shrinking Laplacian step with
// lambda > 0 followed by an inflating one with mu < -lambda, which removes high-frequency noise
// without the shrinkage of plain Laplacian smoothing. Boundary and pinned vertices, and vertices
// outside the selection, stay fixed. Runs on flat arrays (CSR adjacency), O(iterations * E).

#include <vector>

#include "mesh/cloth_mesh.h"

namespace drapery {

struct SmoothParams {
    int iterations = 10;
    double lambda = 0.5;
    double mu = -0.53;
    enum class Weights { Uniform, Cotangent } weights = Weights::Uniform;
    bool operator==(const SmoothParams&) const = default;
};

// The new positions (the mesh is not changed), so a command can keep old and new arrays.
// `selection`, when not empty, holds one flag per vertex: only flagged vertices move.
// Throws InvalidInputError for parameters that would not smooth (lambda <= 0, mu >= -lambda...).
std::vector<Vec3> smoothTaubin(const ClothMesh& mesh, const SmoothParams& params,
                               const std::vector<char>& selection = {});

}  // namespace drapery
