#pragma once
// Summary figures of a mesh, as `drapery-cli info` and the status bar report them. O(V + F).

#include "mesh/cloth_mesh.h"

#include <vector>

namespace drapery {

struct MeshStats {
    size_t vertices = 0;
    size_t faces = 0;
    size_t edges = 0;
    size_t boundaryLoops = 0;
    size_t nonManifoldVertices = 0;
    size_t pinned = 0;
    Vec3 bboxMin{0, 0, 0};
    Vec3 bboxMax{0, 0, 0};
    double meanEdgeLength = 0;
    double minEdgeLength = 0;
    double maxEdgeLength = 0;
    double diagonal() const { return (bboxMax - bboxMin).norm(); }
};

MeshStats computeStats(const ClothMesh& mesh);

// Each boundary loop as the ordered list of its vertices (following boundary halfedges).
std::vector<std::vector<VertexHandle>> boundaryLoops(const ClothMesh& mesh);

}  // namespace drapery
