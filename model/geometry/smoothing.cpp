#include "geometry/smoothing.h"

#include <cmath>

#include "errors.h"

namespace drapery {

namespace {

struct Csr {
    std::vector<uint32_t> start, neighbor;
    std::vector<double> weight;  // normalized per row
};

// Cotangent weights, clamped to be non-negative (obtuse triangles would otherwise push vertices
// outward), and normalized per vertex.
Csr buildAdjacency(const ClothMesh& mesh, SmoothParams::Weights weights) {
    Csr c;
    const size_t nv = mesh.n_vertices();
    c.start.resize(nv + 1, 0);
    for (auto v : mesh.vertices()) c.start[size_t(v.idx()) + 1] = uint32_t(mesh.valence(v));
    for (size_t i = 0; i < nv; ++i) c.start[i + 1] += c.start[i];
    c.neighbor.resize(c.start[nv]);
    c.weight.resize(c.start[nv]);
    for (auto v : mesh.vertices()) {
        uint32_t k = c.start[size_t(v.idx())];
        double total = 0;
        for (auto h : mesh.voh_range(v)) {
            double w = 1.0;
            if (weights == SmoothParams::Weights::Cotangent) {
                w = 0;
                for (auto hh : {h, mesh.opposite_halfedge_handle(h)}) {
                    if (mesh.is_boundary(hh)) continue;
                    const auto o = mesh.to_vertex_handle(mesh.next_halfedge_handle(hh));
                    const Vec3 a = mesh.point(mesh.from_vertex_handle(hh)) - mesh.point(o);
                    const Vec3 b = mesh.point(mesh.to_vertex_handle(hh)) - mesh.point(o);
                    const double s = (a % b).norm();
                    if (s > 1e-300) w += 0.5 * (a | b) / s;
                }
                w = std::max(w, 1e-6);
            }
            c.neighbor[k] = uint32_t(mesh.to_vertex_handle(h).idx());
            c.weight[k] = w;
            total += w;
            ++k;
        }
        for (uint32_t j = c.start[size_t(v.idx())]; j < k; ++j) c.weight[j] /= total;
    }
    return c;
}

}  // namespace

std::vector<Vec3> smoothTaubin(const ClothMesh& mesh, const SmoothParams& params,
                               const std::vector<char>& selection) {
    if (!(params.lambda > 0 && params.lambda < 1))
        throw InvalidInputError("lambda must lie in (0, 1)");
    if (!(params.mu < -params.lambda && params.mu > -1))
        throw InvalidInputError("mu must lie in (-1, -lambda) so that smoothing does not shrink");
    if (params.iterations < 0 || params.iterations > 10000)
        throw InvalidInputError("iterations must be between 0 and 10000");
    const size_t nv = mesh.n_vertices();
    if (!selection.empty() && selection.size() != nv)
        throw InvalidInputError("the selection does not match the mesh");

    std::vector<Vec3> pos(nv), tmp(nv);
    std::vector<uint32_t> movable;
    for (auto v : mesh.vertices()) {
        const size_t i = size_t(v.idx());
        pos[i] = mesh.point(v);
        const bool selected = selection.empty() || selection[i];
        if (selected && !mesh.is_boundary(v) && !mesh.pinned(v) && !mesh.is_isolated(v))
            movable.push_back(uint32_t(i));
    }
    const Csr adj = buildAdjacency(mesh, params.weights);
    // Fixed vertices are equal in both buffers, so each step writes only the movable ones.
    tmp = pos;
    const uint32_t* start = adj.start.data();
    const uint32_t* nb = adj.neighbor.data();
    const double* wt = adj.weight.data();
    auto step = [&](double factor) {
        const double* src = pos.data()->data();
        double* dst = tmp.data()->data();
        for (uint32_t i : movable) {
            double x = 0, y = 0, z = 0;
            for (uint32_t k = start[i]; k < start[i + 1]; ++k) {
                const double* q = src + size_t(nb[k]) * 3;
                x += q[0] * wt[k];
                y += q[1] * wt[k];
                z += q[2] * wt[k];
            }
            const double* p = src + size_t(i) * 3;
            double* o = dst + size_t(i) * 3;
            o[0] = p[0] + (x - p[0]) * factor;
            o[1] = p[1] + (y - p[1]) * factor;
            o[2] = p[2] + (z - p[2]) * factor;
        }
        pos.swap(tmp);
    };
    for (int it = 0; it < params.iterations; ++it) {
        step(params.lambda);
        step(params.mu);
    }
    return pos;
}

}  // namespace drapery
