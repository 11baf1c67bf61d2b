#include "self_intersections.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <iterator>
#include <vector>

namespace drapery::test {

size_t selfIntersectingPairs(const ClothMesh& mesh) {
    using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
    using Surface = CGAL::Surface_mesh<Kernel::Point_3>;
    Surface s;
    std::vector<Surface::Vertex_index> index;
    index.reserve(mesh.n_vertices());
    for (auto v : mesh.vertices()) {
        const Vec3 p = mesh.point(v);
        index.push_back(s.add_vertex(Kernel::Point_3(p[0], p[1], p[2])));
    }
    for (auto f : mesh.faces()) {
        std::vector<Surface::Vertex_index> corners;
        for (auto v : mesh.fv_range(f)) corners.push_back(index[size_t(v.idx())]);
        s.add_face(corners[0], corners[1], corners[2]);
    }
    std::vector<std::pair<Surface::Face_index, Surface::Face_index>> pairs;
    CGAL::Polygon_mesh_processing::self_intersections(s, std::back_inserter(pairs));
    return pairs.size();
}

}  // namespace drapery::test
