#pragma once
// Summary figures of a mesh, as `drapery-cli info` and the status bar report them. O(V + F).

#include <vector>

#include "mesh/cloth_mesh.h"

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

// The length units a mesh may come in (the simulation converts them to metres).
struct LengthUnit {
    const char* symbol;  // "m", "cm", "mm", "in"
    const char* name;    // "metres", ...
    double metres;       // metres per unit
};
const std::vector<LengthUnit>& lengthUnits();
// The unit whose metres match (within 1e-9 relative), or nullptr.
const LengthUnit* findLengthUnit(double metresPerUnit);

// The unit a mesh from another tool was most likely modelled in, judged by its largest
// bounding-box side, as cloth models are 0.1-10 m: metres up to 10 units, centimetres up to 400,
// millimetres beyond (inches cannot be told from centimetres by size: the user picks them).
const LengthUnit& guessLengthUnit(const MeshStats& stats);

// Each boundary loop as the ordered list of its vertices (following boundary halfedges).
std::vector<std::vector<VertexHandle>> boundaryLoops(const ClothMesh& mesh);

}  // namespace drapery
