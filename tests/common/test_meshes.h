#pragma once
// Small meshes built in code for tests.

#include <cmath>
#include <vector>

#include "mesh/cloth_mesh.h"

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

#include <map>

namespace drapery::test {

// A unit-radius icosphere with `levels` rounds of 4:1 subdivision (10 * 4^levels + 2 vertices).
inline ClothMesh makeIcosphere(int levels, double radius = 1.0) {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Vec3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                           {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                           {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::array<int, 3>> f = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (auto& q : p) q.normalize();
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<int, int>, int> mid;
        auto midpoint = [&](int a, int b) {
            auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            p.push_back(((p[size_t(a)] + p[size_t(b)]) * 0.5).normalized());
            return mid[key] = int(p.size() - 1);
        };
        std::vector<std::array<int, 3>> next;
        for (auto& tri : f) {
            const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                      c = midpoint(tri[2], tri[0]);
            next.push_back({tri[0], a, c});
            next.push_back({tri[1], b, a});
            next.push_back({tri[2], c, b});
            next.push_back({a, b, c});
        }
        f.swap(next);
    }
    ClothMesh m;
    for (auto& q : p) m.add_vertex(q * radius);
    for (auto& tri : f)
        m.add_face(VertexHandle(tri[0]), VertexHandle(tri[1]), VertexHandle(tri[2]));
    m.setRestFromCurrent();
    for (auto vh : m.vertices()) m.setFold(vh, kNoFold);
    m.update_normals();
    return m;
}

// A grid bent into a quarter cylinder of radius r around the y axis (curved, with boundary).
inline ClothMesh makeCurvedSheet(int n, double r) {
    ClothMesh m = makeGrid(n, 1.0 / n);
    for (auto v : m.vertices()) {
        const Vec3 q = m.point(v);
        const double a = q[0] * M_PI / 2;
        m.set_point(v, Vec3(r * std::sin(a), q[1] * r, r * std::cos(a)));
    }
    m.setRestFromCurrent();
    m.update_normals();
    return m;
}

// A closed flattened tube hanging from its top ring: front (z = +gap/2) and back (z = -gap/2)
// layers of `across` edges of length h, joined at the two sides by one short edge of the gap,
// `rows` rows of h high; returns which vertices are on the front (1) and back (2) faces away
// from the sides.
inline ClothMesh flattenedTube(int across, int rows, double h, double gap,
                               std::vector<int>* layer) {
    ClothMesh m;
    std::vector<Vec3> ring;
    for (int i = 0; i <= across; ++i) ring.push_back(Vec3(i * h, 0, gap / 2));
    for (int i = across; i >= 0; --i) ring.push_back(Vec3(i * h, 0, -gap / 2));
    const int n = int(ring.size());
    std::vector<VertexHandle> v;
    for (int j = 0; j <= rows; ++j)
        for (int i = 0; i < n; ++i) {
            v.push_back(m.add_vertex(ring[size_t(i)] + Vec3(0, -j * h, 0)));
            if (layer) {
                const bool inner = i >= 2 && i <= across - 2;
                const bool innerBack = i >= across + 3 && i <= 2 * across - 1;
                layer->push_back(inner ? 1 : innerBack ? 2 : 0);
            }
        }
    auto at = [&](int i, int j) { return v[size_t(j * n + (i % n))]; };
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < n; ++i) {
            m.add_face(at(i, j), at(i, j + 1), at(i + 1, j + 1));
            m.add_face(at(i, j), at(i + 1, j + 1), at(i + 1, j));
        }
    for (int i = 0; i < n; ++i) m.setPinned(at(i, 0), true);
    m.setRestFromCurrent();
    for (auto vh : m.vertices()) m.setFold(vh, kNoFold);
    m.update_normals();
    return m;
}

// Two layers a gap apart along z (the xy grid's rows and columns of spacing h, nx by ny), as
// separate sheets, or joined along x = nx h by a half-round fold of the gap's diameter (a sheet
// folded over).
inline ClothMesh twoLayers(int nx, int ny, double h, double gap, bool joined) {
    ClothMesh m;
    std::vector<Vec3> ring;
    for (int i = 0; i <= nx; ++i) ring.push_back(Vec3(i * h, 0, gap / 2));
    if (joined)
        for (int a = 1; a < 6; ++a) {
            const double t = M_PI / 2 - M_PI * a / 6;
            ring.push_back(Vec3(nx * h + gap / 2 * std::cos(t), 0, gap / 2 * std::sin(t)));
        }
    const int front = nx + 1;
    for (int i = nx; i >= 0; --i) ring.push_back(Vec3(i * h, 0, -gap / 2));
    const int n = int(ring.size());
    std::vector<VertexHandle> v;
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i < n; ++i) v.push_back(m.add_vertex(ring[size_t(i)] + Vec3(0, -j * h, 0)));
    auto at = [&](int i, int j) { return v[size_t(j * n + i)]; };
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i + 1 < n; ++i) {
            if (!joined && i + 1 == front) continue;
            m.add_face(at(i, j), at(i, j + 1), at(i + 1, j + 1));
            m.add_face(at(i, j), at(i + 1, j + 1), at(i + 1, j));
        }
    m.setRestFromCurrent();
    m.update_normals();
    return m;
}

// A coarse sleeve: a tube of elliptic section (semi-axes a across, b front to back), `around`
// vertices round (every other row turned half a step), `rows` rows `step` apart; jitter moves
// each vertex by up to that share of a step, from a fixed seed.
inline ClothMesh coarseSleeve(int around, int rows, double a, double b, double step,
                              double jitter) {
    ClothMesh m;
    std::vector<VertexHandle> v;
    unsigned seed = 12345;
    auto rnd = [&]() {
        seed = seed * 1103515245u + 12345u;
        return double((seed >> 8) & 0xffff) / 65535.0 - 0.5;
    };
    for (int j = 0; j <= rows; ++j)
        for (int i = 0; i < around; ++i) {
            const double t = 2 * M_PI * (i + (j % 2) * 0.5 + jitter * rnd()) / around;
            const double y = -j * step + jitter * step * 0.3 * rnd();
            v.push_back(m.add_vertex(Vec3(a * std::cos(t), y, b * std::sin(t))));
        }
    auto at = [&](int i, int j) { return v[size_t(j * around + (i % around))]; };
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < around; ++i) {
            m.add_face(at(i, j), at(i, j + 1), at(i + 1, j + 1));
            m.add_face(at(i, j), at(i + 1, j + 1), at(i + 1, j));
        }
    m.setRestFromCurrent();
    m.update_normals();
    return m;
}

}  // namespace drapery::test
