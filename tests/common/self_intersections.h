#pragma once
// The independent oracle for "the cloth does not pass through itself": CGAL's count of
// intersecting triangle pairs (Polygon_mesh_processing::self_intersections; faces that share a
// vertex or an edge count only when they overlap beyond it).

#include <cstddef>

#include "mesh/cloth_mesh.h"

namespace drapery::test {

size_t selfIntersectingPairs(const ClothMesh& mesh);

}  // namespace drapery::test
