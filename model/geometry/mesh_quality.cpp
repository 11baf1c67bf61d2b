#include "geometry/mesh_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace drapery {

MeshQuality measureQuality(const ClothMesh& mesh, double L) {
    MeshQuality q;
    if (mesh.n_edges() == 0) return q;
    double sum = 0;
    size_t inRange = 0, shorter = 0, longer = 0;
    q.minEdge = std::numeric_limits<double>::infinity();
    for (auto e : mesh.edges()) {
        const double len = mesh.calc_edge_length(e);
        sum += len;
        q.minEdge = std::min(q.minEdge, len);
        q.maxEdge = std::max(q.maxEdge, len);
        if (len < 0.8 * L)
            ++shorter;
        else if (len > 4.0 / 3.0 * L)
            ++longer;
        else
            ++inRange;
    }
    q.meanEdge = sum / double(mesh.n_edges());
    q.shareInRange = double(inRange) / double(mesh.n_edges());
    q.shareShort = double(shorter) / double(mesh.n_edges());
    q.shareLong = double(longer) / double(mesh.n_edges());
    q.minAngle = 180;
    size_t good = 0;
    for (auto f : mesh.faces()) {
        double fmin = 180;
        for (auto h : mesh.fh_range(f))
            fmin = std::min(fmin, mesh.calc_sector_angle(h) * 180.0 / M_PI);
        if (!(mesh.calc_face_area(f) > 0)) ++q.degenerateFaces;
        q.minAngle = std::min(q.minAngle, fmin);
        if (fmin >= 20.0) ++good;
    }
    q.shareAngleAbove20 = mesh.n_faces() ? double(good) / double(mesh.n_faces()) : 0;
    size_t interior = 0, six = 0;
    for (auto v : mesh.vertices()) {
        if (mesh.is_boundary(v)) continue;
        ++interior;
        if (mesh.valence(v) == 6) ++six;
    }
    q.valence6Share = interior ? double(six) / double(interior) : 0;
    return q;
}

double hausdorffTo(const ClothMesh& mesh, const TriangleBvh& reference) {
    double worst = 0;
    for (auto v : mesh.vertices())
        worst = std::max(worst, reference.closest(mesh.point(v)).distance);
    for (auto f : mesh.faces())
        worst = std::max(worst, reference.closest(mesh.calc_face_centroid(f)).distance);
    return worst;
}

}  // namespace drapery
