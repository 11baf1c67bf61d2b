#include "mesh_to_polydata.h"

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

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
    for (auto fh : mesh.faces()) {
        offsets->SetValue(f++, k);
        for (auto v : mesh.fv_range(fh)) conn->SetValue(k++, v.idx());
    }
    offsets->SetValue(f, k);
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    cells->SetData(offsets, conn);
    m_poly->SetPolys(cells);
    m_poly->Modified();
}

void MeshPolyData::updateGeometry(const ClothMesh& mesh) { fillPointsAndNormals(m_poly, mesh); }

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
