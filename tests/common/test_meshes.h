#pragma once
// Small meshes built in code for tests.

#include "mesh/cloth_mesh.h"

#include <cmath>

namespace drapery::test {

// An n x n grid of squares (2 triangles each) in the xy plane, spacing h, z = 0.
inline ClothMesh makeGrid(int n, double h = 1.0) {
    ClothMesh m;
    std::vector<VertexHandle> v;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) v.push_back(m.add_vertex(Vec3(i * h, j * h, 0)));
    auto at = [&](int i, int j) { return v[size_t(j * (n + 1) + i)]; };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
            m.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
        }
    m.setRestFromCurrent();
    for (auto vh : m.vertices()) m.setFold(vh, kNoFold);
    m.update_normals();
    return m;
}

}  // namespace drapery::test
