#include "mesh_to_polydata.h"

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

#include <cmath>

namespace drapery {

namespace {

void fillPointsAndNormals(vtkPolyData* poly, const ClothMesh& mesh) {
    vtkPoints* points = poly->GetPoints();
    auto* coords = vtkDoubleArray::SafeDownCast(points->GetData());
    auto* normals = vtkDoubleArray::SafeDownCast(poly->GetPointData()->GetNormals());
    const vtkIdType n = vtkIdType(mesh.n_vertices());
    coords->SetNumberOfTuples(n);
    normals->SetNumberOfTuples(n);
    double* c = coords->GetPointer(0);
    double* nn = normals->GetPointer(0);
    for (auto v : mesh.vertices()) {
        const auto& p = mesh.point(v);
        const auto& q = mesh.normal(v);
        const size_t i = size_t(v.idx()) * 3;
        c[i] = p[0], c[i + 1] = p[1], c[i + 2] = p[2];
        nn[i] = q[0], nn[i + 1] = q[1], nn[i + 2] = q[2];
    }
    coords->Modified();
    normals->Modified();
    points->Modified();
    poly->Modified();
}

}  // namespace

MeshPolyData::MeshPolyData() : m_poly(vtkSmartPointer<vtkPolyData>::New()) {
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataTypeToDouble();
    m_poly->SetPoints(points);
    auto normals = vtkSmartPointer<vtkDoubleArray>::New();
    normals->SetNumberOfComponents(3);
    normals->SetName("Normals");
    m_poly->GetPointData()->SetNormals(normals);
    m_poly->SetPolys(vtkSmartPointer<vtkCellArray>::New());
}

void MeshPolyData::rebuild(const ClothMesh& mesh) {
    fillPointsAndNormals(m_poly, mesh);
    auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
    auto conn = vtkSmartPointer<vtkIdTypeArray>::New();
    offsets->SetNumberOfValues(vtkIdType(mesh.n_faces()) + 1);
    conn->SetNumberOfValues(vtkIdType(mesh.n_faces()) * 3);
    vtkIdType k = 0, f = 0;
    m_tris.clear();
    m_tris.reserve(mesh.n_faces() * 3);
    for (auto fh : mesh.faces()) {
        offsets->SetValue(f++, k);
        for (auto v : mesh.fv_range(fh)) {
            conn->SetValue(k++, v.idx());
            m_tris.push_back(uint32_t(v.idx()));
        }
    }
    offsets->SetValue(f, k);
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    cells->SetData(offsets, conn);
    m_poly->SetPolys(cells);
    m_poly->Modified();
}

void MeshPolyData::updateGeometry(const ClothMesh& mesh) {
    fillPointsAndNormals(m_poly, mesh);
}

void MeshPolyData::updateGeometry(const std::vector<Vec3>& positions) {
    auto* coords = vtkDoubleArray::SafeDownCast(m_poly->GetPoints()->GetData());
    auto* normals = vtkDoubleArray::SafeDownCast(m_poly->GetPointData()->GetNormals());
    if (vtkIdType(positions.size()) != coords->GetNumberOfTuples()) return;
    double* c = coords->GetPointer(0);
    for (size_t i = 0; i < positions.size(); ++i)
        for (int k = 0; k < 3; ++k) c[3 * i + size_t(k)] = positions[i][k];
    m_normalScratch.assign(positions.size() * 3, 0.0);
    double* n = m_normalScratch.data();
    for (size_t t = 0; t + 2 < m_tris.size(); t += 3) {
        const Vec3& a = positions[m_tris[t]];
        const Vec3 fn = (positions[m_tris[t + 1]] - a) % (positions[m_tris[t + 2]] - a);
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) n[3 * size_t(m_tris[t + size_t(j)]) + size_t(k)] += fn[k];
    }
    double* out = normals->GetPointer(0);
    for (size_t i = 0; i < positions.size(); ++i) {
        const double len = std::sqrt(n[3 * i] * n[3 * i] + n[3 * i + 1] * n[3 * i + 1] +
                                     n[3 * i + 2] * n[3 * i + 2]);
        for (size_t k = 0; k < 3; ++k) out[3 * i + k] = len > 0 ? n[3 * i + k] / len : 0.0;
    }
    coords->Modified();
    normals->Modified();
    m_poly->GetPoints()->Modified();
    m_poly->Modified();
}

vtkSmartPointer<vtkPolyData> pinnedPoints(const ClothMesh& mesh) {
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    auto points = vtkSmartPointer<vtkPoints>::New();
    auto verts = vtkSmartPointer<vtkCellArray>::New();
    for (auto v : mesh.vertices()) {
        if (!mesh.pinned(v)) continue;
        const auto& p = mesh.point(v);
        vtkIdType id = points->InsertNextPoint(p[0], p[1], p[2]);
        verts->InsertNextCell(1, &id);
    }
    poly->SetPoints(points);
    poly->SetVerts(verts);
    return poly;
}

}  // namespace drapery
