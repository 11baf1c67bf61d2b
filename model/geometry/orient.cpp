#include "geometry/orient.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "mesh/mesh_stats.h"

namespace drapery {

Vec3 quarterTurn(const Vec3& v, Axis axis, int quarterTurns) {
    Vec3 p = v;
    for (int n = ((quarterTurns % 4) + 4) % 4; n > 0; --n) {
        switch (axis) {
            case Axis::X:
                p = Vec3(p[0], -p[2], p[1]);
                break;
            case Axis::Y:
                p = Vec3(p[2], p[1], -p[0]);
                break;
            case Axis::Z:
                p = Vec3(-p[1], p[0], p[2]);
                break;
        }
    }
    return p;
}

std::string UpAxis::name() const {
    return std::string(negative ? "-" : "+") + (axis == Axis::X   ? "x"
                                                : axis == Axis::Y ? "y"
                                                                  : "z");
}

Axis UpAxis::turnAxis() const {
    return axis == Axis::X ? Axis::Z : Axis::X;
}

int UpAxis::turns() const {
    // +z → +y: -90° about x; -z: +90°; +x: +90° about z; -x: -90°; -y: 180° about x.
    switch (axis) {
        case Axis::X:
            return negative ? -1 : 1;
        case Axis::Y:
            return negative ? 2 : 0;
        case Axis::Z:
            return negative ? 1 : -1;
    }
    return 0;
}

std::optional<UpAxis> parseUpAxis(const std::string& text) {
    std::string t;
    for (char c : text) t += char(std::tolower(static_cast<unsigned char>(c)));
    bool negative = false;
    if (!t.empty() && (t[0] == '+' || t[0] == '-')) {
        negative = t[0] == '-';
        t.erase(0, 1);
    }
    if (t == "x") return UpAxis{Axis::X, negative};
    if (t == "y") return UpAxis{Axis::Y, negative};
    if (t == "z") return UpAxis{Axis::Z, negative};
    return std::nullopt;
}

const std::vector<UpAxis>& allUpAxes() {
    static const std::vector<UpAxis> all{{Axis::Y, false}, {Axis::Z, false}, {Axis::X, false},
                                         {Axis::Y, true},  {Axis::Z, true},  {Axis::X, true}};
    return all;
}

std::optional<UpAxis> guessUpAxis(const ClothMesh& mesh) {
    // Each boundary loop's vector area (half the sum of p_i × p_i+1) is normal to the loop's best
    // plane and as long as the area it spans.
    std::vector<char> seen(mesh.n_halfedges(), 0);
    Vec3 bestArea(0, 0, 0), bestCentre(0, 0, 0);
    for (auto start : mesh.halfedges()) {
        if (!mesh.is_boundary(start) || seen[size_t(start.idx())]) continue;
        Vec3 area(0, 0, 0), centre(0, 0, 0);
        size_t n = 0;
        auto h = start;
        do {
            seen[size_t(h.idx())] = 1;
            const Vec3& a = mesh.point(mesh.from_vertex_handle(h));
            const Vec3& b = mesh.point(mesh.to_vertex_handle(h));
            area += 0.5 * (a % b);
            centre += a;
            ++n;
            h = mesh.next_halfedge_handle(h);
        } while (h != start && n <= mesh.n_halfedges());
        if (area.norm() > bestArea.norm()) {
            bestArea = area;
            bestCentre = centre / double(n);
        }
    }
    const double length = bestArea.norm();
    if (!(length > 0)) return std::nullopt;
    const Vec3 normal = bestArea / length;
    int k = 0;
    for (int c = 1; c < 3; ++c)
        if (std::abs(normal[c]) > std::abs(normal[k])) k = c;
    if (std::abs(normal[k]) < std::cos(30.0 * M_PI / 180.0)) return std::nullopt;
    // Up points from that opening toward the rest of the cloth.
    Vec3 mean(0, 0, 0);
    for (auto v : mesh.vertices()) mean += mesh.point(v);
    mean /= double(std::max<size_t>(1, mesh.n_vertices()));
    const bool negative = mean[k] < bestCentre[k];
    return UpAxis{k == 0 ? Axis::X : k == 1 ? Axis::Y : Axis::Z, negative};
}

void turnMesh(ClothMesh& mesh, Axis axis, int quarterTurns) {
    for (auto v : mesh.vertices()) {
        mesh.point(v) = quarterTurn(mesh.point(v), axis, quarterTurns);
        mesh.rest(v) = quarterTurn(mesh.rest(v), axis, quarterTurns);
    }
    mesh.update_normals();
}

OrientedDocument orientDocument(const ClothMesh& mesh, const ProjectState& state, Axis axis,
                                int quarterTurns) {
    const MeshStats stats = computeStats(mesh);
    const Vec3 c = 0.5 * (stats.bboxMin + stats.bboxMax);
    const auto point = [&](const Vec3& p) { return c + quarterTurn(p - c, axis, quarterTurns); };
    const auto direction = [&](const Vec3& d) { return quarterTurn(d, axis, quarterTurns); };
    OrientedDocument out;
    out.mesh = takeSnapshot(mesh);
    for (auto& p : out.mesh.points) p = point(p);
    for (auto& p : out.mesh.rest) p = point(p);
    out.folds = state.folds;
    for (Fold& f : out.folds) {
        for (auto& p : f.stroke) p = point(p);
        for (auto& p : f.origins) p = point(p);
        for (auto& d : f.normals) d = direction(d);
        for (auto& d : f.sides) d = direction(d);
    }
    out.colliders = state.colliders;
    for (Collider& b : out.colliders) {
        if (b.type == ColliderType::Plane) continue;
        b.a = point(b.a);
        b.b = point(b.b);
        for (auto& p : b.points) p = point(p);
    }
    out.bookmarks = state.bookmarks;
    for (CameraBookmark& m : out.bookmarks) {
        m.camera.position = point(m.camera.position);
        m.camera.focalPoint = point(m.camera.focalPoint);
        m.camera.viewUp = direction(m.camera.viewUp);
    }
    return out;
}

}  // namespace drapery
