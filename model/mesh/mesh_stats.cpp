#include "mesh/mesh_stats.h"

#include <algorithm>
#include <limits>

namespace drapery {

std::vector<std::vector<VertexHandle>> boundaryLoops(const ClothMesh& mesh) {
    std::vector<std::vector<VertexHandle>> loops;
    std::vector<char> visited(mesh.n_halfedges(), 0);
    for (auto h : mesh.halfedges()) {
        if (!mesh.is_boundary(h) || visited[h.idx()]) continue;
        std::vector<VertexHandle> loop;
        auto cur = h;
        // A non-manifold vertex can make a loop revisit itself; the visited flags end it.
        while (!visited[cur.idx()]) {
            visited[cur.idx()] = 1;
            loop.push_back(mesh.from_vertex_handle(cur));
            cur = mesh.next_halfedge_handle(cur);
        }
        loops.push_back(std::move(loop));
    }
    return loops;
}

MeshStats computeStats(const ClothMesh& mesh) {
    MeshStats s;
    s.vertices = mesh.n_vertices();
    s.faces = mesh.n_faces();
    s.edges = mesh.n_edges();
    s.boundaryLoops = boundaryLoops(mesh).size();
    s.pinned = mesh.pinnedCount();
    if (s.vertices == 0) return s;
    constexpr double inf = std::numeric_limits<double>::infinity();
    s.bboxMin = Vec3(inf, inf, inf);
    s.bboxMax = Vec3(-inf, -inf, -inf);
    for (auto v : mesh.vertices()) {
        s.bboxMin.minimize(mesh.point(v));
        s.bboxMax.maximize(mesh.point(v));
        if (!mesh.is_manifold(v)) ++s.nonManifoldVertices;
    }
    double sum = 0;
    s.minEdgeLength = inf;
    for (auto e : mesh.edges()) {
        const double len = mesh.calc_edge_length(e);
        sum += len;
        s.minEdgeLength = std::min(s.minEdgeLength, len);
        s.maxEdgeLength = std::max(s.maxEdgeLength, len);
    }
    if (s.edges) s.meanEdgeLength = sum / double(s.edges);
    else s.minEdgeLength = 0;
    return s;
}

}  // namespace drapery
