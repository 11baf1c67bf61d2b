#pragma once
// Seams left open by another tool: panels whose edges meet with different vertex counts on the
// two sides (T-junctions: a vertex of one side lies on an edge of the other) or with a small gap
// between them. The weld of buildClothMesh joins only coincident vertices, so such a garment
// falls apart at its seams in the simulation. Zipping joins them:
//   - a boundary vertex within reach of another boundary edge's interior splits that edge there,
//     and the vertex and the split point become one;
//   - a boundary vertex within reach of another boundary vertex becomes one with it;
// each joined pair at its midpoint, so a gap closes from both sides. Reach is a tenth of the
// shorter of the two sides' local edge lengths: far below the 0.3 to 1 edge length at which
// garment layers (a front and a back panel, a sleeve's two sides) lie apart, so layers stay
// layers. A gap wider than that is left open (the mesh reports its boundary loops).
//
// Cost: O(B) in the number of boundary edges, through a hashed grid (a hostile crowd of edges in
// one cell is walked only so far).

#include <cstddef>
#include <optional>

#include "io/mesh_io.h"

namespace drapery {

struct SeamZip {
    PolygonSoup soup;       // the mesh's triangles with the seams zipped
    size_t tJunctions = 0;  // vertices joined to another side's edge
    size_t gaps = 0;        // vertices joined to another side's vertex
    double widestGap = 0;   // the largest distance closed, in the mesh's units
};

// The zipped mesh as a soup (for buildClothMesh to build again), or nullopt when no seam needs
// zipping. \pre mesh has no deleted elements.
std::optional<SeamZip> zipSeams(const ClothMesh& mesh);

}  // namespace drapery
