#include "mesh/mesh_stats.h"

#include <algorithm>
#include <cmath>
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
    if (s.edges)
        s.meanEdgeLength = sum / double(s.edges);
    else
        s.minEdgeLength = 0;
    return s;
}

const std::vector<LengthUnit>& lengthUnits() {
    static const std::vector<LengthUnit> units{{"m", "metres", 1.0},
                                               {"cm", "centimetres", 0.01},
                                               {"mm", "millimetres", 0.001},
                                               {"in", "inches", 0.0254}};
    return units;
}

const LengthUnit* findLengthUnit(double metresPerUnit) {
    for (const LengthUnit& u : lengthUnits())
        if (std::abs(u.metres - metresPerUnit) <= 1e-9 * u.metres) return &u;
    return nullptr;
}

const LengthUnit& guessLengthUnit(const MeshStats& stats) {
    const Vec3 size = stats.bboxMax - stats.bboxMin;
    const double largest = std::max({size[0], size[1], size[2]});
    const auto& units = lengthUnits();
    if (largest <= 10) return units[0];
    if (largest <= 400) return units[1];
    return units[2];
}

}  // namespace drapery
