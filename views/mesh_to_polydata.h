#pragma once
// The one adapter from the model to VTK (F3D's lesson): a vtkPolyData mirroring a ClothMesh.
// On a geometry change only the point and normal buffers are rewritten and marked modified; on a
// topology change the cells are rebuilt too. Never rebuild the pipeline for a vertex move.

#include <vtkSmartPointer.h>

#include "mesh/cloth_mesh.h"

class vtkPolyData;
class vtkPoints;

namespace drapery {

class MeshPolyData {
public:
    MeshPolyData();
    vtkPolyData* polyData() const { return m_poly; }
    void rebuild(const ClothMesh& mesh);         // topology and geometry
    void updateGeometry(const ClothMesh& mesh);  // \pre same vertex count as the last rebuild
    // Positions not (yet) in the document, e.g. a running simulation's frames; normals are
    // computed from the faces of the last rebuild. \pre positions.size() == that vertex count.
    void updateGeometry(const std::vector<Vec3>& positions);
    // Vertex indices, 3 per face, of the last rebuild.
    const std::vector<uint32_t>& triangles() const { return m_tris; }

private:
    vtkSmartPointer<vtkPolyData> m_poly;
    std::vector<uint32_t> m_tris;  // 3 per face, from the last rebuild
    std::vector<double> m_normalScratch;
};

// Positions and pin flags as a point cloud (for the pin markers).
vtkSmartPointer<vtkPolyData> pinnedPoints(const ClothMesh& mesh);

}  // namespace drapery
