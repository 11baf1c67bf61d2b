#include "io/seam_zip.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <unordered_map>
#include <vector>

namespace drapery {

namespace {

// A boundary edge a → b (the boundary halfedge's direction), the face on its inner side, and that
// face's third corner.
struct BoundaryEdge {
    int a, b, face, c;
    double length;
};

// How far a walk through one grid cell goes, and how many cells one edge may fill: a hostile
// file's crowd of edges costs bounded work (and an edge too long for the grid is no seam).
constexpr int kMaxWalk = 256;
constexpr int64_t kMaxCellsPerEdge = 512;
// The reach, as a share of the local edge length (see the header).
constexpr double kReach = 0.1;

struct UnionFind {
    std::vector<int> parent;
    explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
    int find(int x) {
        while (parent[size_t(x)] != x) x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
        return x;
    }
    bool join(int x, int y) {
        x = find(x);
        y = find(y);
        if (x == y) return false;
        parent[size_t(std::max(x, y))] = std::min(x, y);
        return true;
    }
};

}  // namespace

std::optional<SeamZip> zipSeams(const ClothMesh& mesh) {
    std::vector<BoundaryEdge> edges;
    for (auto h : mesh.halfedges()) {
        if (!mesh.is_boundary(h)) continue;
        const auto inner = mesh.opposite_halfedge_handle(h);
        const int a = mesh.from_vertex_handle(h).idx(), b = mesh.to_vertex_handle(h).idx();
        const int c = mesh.to_vertex_handle(mesh.next_halfedge_handle(inner)).idx();
        const double length = (mesh.point(VertexHandle(a)) - mesh.point(VertexHandle(b))).norm();
        edges.push_back({a, b, mesh.face_handle(inner).idx(), c, length});
    }
    if (edges.empty()) return std::nullopt;

    // Each boundary vertex's local edge length: the mean of its boundary edges.
    std::unordered_map<int, std::pair<double, int>> local;
    for (const BoundaryEdge& e : edges)
        for (int v : {e.a, e.b}) {
            auto& [sum, count] = local[v];
            sum += e.length;
            ++count;
        }
    std::vector<double> lengths;
    lengths.reserve(edges.size());
    for (const BoundaryEdge& e : edges) lengths.push_back(e.length);
    std::nth_element(lengths.begin(), lengths.begin() + ptrdiff_t(lengths.size() / 2),
                     lengths.end());
    const double cell = lengths[lengths.size() / 2];
    if (!(cell > 0) || !std::isfinite(cell)) return std::nullopt;

    // Every edge in each cell its box, grown by its reach, meets: a vertex then finds every edge
    // that could reach it in its own cell.
    Vec3 origin = mesh.point(VertexHandle(edges[0].a));
    for (const BoundaryEdge& e : edges) origin.minimize(mesh.point(VertexHandle(e.a)));
    auto cellOf = [&](const Vec3& p) {
        std::array<int64_t, 3> c{};
        for (int k = 0; k < 3; ++k) c[size_t(k)] = int64_t(std::floor((p[k] - origin[k]) / cell));
        return c;
    };
    auto key = [](int64_t x, int64_t y, int64_t z) {
        return uint64_t(x) * 73856093u ^ uint64_t(y) * 19349663u ^ uint64_t(z) * 83492791u;
    };
    std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
    for (size_t i = 0; i < edges.size(); ++i) {
        const Vec3 &p = mesh.point(VertexHandle(edges[i].a)),
                   &q = mesh.point(VertexHandle(edges[i].b));
        Vec3 lo = p, hi = p;
        lo.minimize(q);
        hi.maximize(q);
        const Vec3 grow(kReach * edges[i].length, kReach * edges[i].length,
                        kReach * edges[i].length);
        const auto c0 = cellOf(lo - grow), c1 = cellOf(hi + grow);
        if ((c1[0] - c0[0] + 1) * (c1[1] - c0[1] + 1) * (c1[2] - c0[2] + 1) > kMaxCellsPerEdge)
            continue;
        for (int64_t x = c0[0]; x <= c1[0]; ++x)
            for (int64_t y = c0[1]; y <= c1[1]; ++y)
                for (int64_t z = c0[2]; z <= c1[2]; ++z) grid[key(x, y, z)].push_back(uint32_t(i));
    }

    const size_t n = mesh.n_vertices();
    struct Split {
        double t;
        int vertex;
    };
    std::map<uint32_t, std::vector<Split>> splits;  // by edge
    std::vector<std::pair<int, int>> merges;
    double widest = 0;
    std::vector<int> boundary;
    for (const auto& [v, sum] : local) boundary.push_back(v);
    std::sort(boundary.begin(), boundary.end());  // the same result whatever the hashing
    for (const int v : boundary) {
        const Vec3& p = mesh.point(VertexHandle(v));
        const double lv = local[v].first / local[v].second;
        const auto c = cellOf(p);
        const auto it = grid.find(key(c[0], c[1], c[2]));
        if (it == grid.end()) continue;
        // Every vertex within reach is joined; else the nearest edge within reach is split.
        int best = -1;
        double bestD = 0, bestT = 0;
        bool merged = false;
        int walked = 0;
        for (const uint32_t i : it->second) {
            if (++walked > kMaxWalk) break;
            const BoundaryEdge& e = edges[i];
            // Its own edges, and the edge facing it across its own face (a sliver), are no seam.
            if (e.a == v || e.b == v || e.c == v) continue;
            const Vec3 &a = mesh.point(VertexHandle(e.a)), &b = mesh.point(VertexHandle(e.b));
            const Vec3 ab = b - a;
            const double t = std::clamp(((p - a) | ab) / ab.sqrnorm(), 0.0, 1.0);
            const double d = (p - (a + t * ab)).norm();
            const double reach = kReach * std::min(lv, e.length);
            if (d > reach) continue;
            if (t * e.length <= reach || (1 - t) * e.length <= reach) {
                // Beside an end of the edge: the two vertices are one.
                const int other = t < 0.5 ? e.a : e.b;
                merges.push_back({v, other});
                widest = std::max(widest, (p - mesh.point(VertexHandle(other))).norm());
                merged = true;
                continue;
            }
            if (best >= 0 && (d > bestD || (d == bestD && int(i) > best))) continue;
            best = int(i);
            bestD = d;
            bestT = t;
        }
        if (best < 0 || merged) continue;
        splits[uint32_t(best)].push_back({bestT, v});
        widest = std::max(widest, bestD);
    }
    if (splits.empty() && merges.empty()) return std::nullopt;

    // The split points follow the mesh's own points; each joins its vertex.
    std::vector<Vec3> points;
    points.reserve(n);
    for (size_t i = 0; i < n; ++i) points.push_back(mesh.point(VertexHandle(int(i))));
    size_t splitCount = 0;
    for (auto& [edge, list] : splits) {
        std::sort(list.begin(), list.end(),
                  [](const Split& x, const Split& y) { return x.t < y.t; });
        splitCount += list.size();
    }
    std::vector<std::array<int, 3>> tris;
    tris.reserve(mesh.n_faces() + splitCount);
    std::vector<std::vector<size_t>> faceTris(mesh.n_faces());
    for (auto f : mesh.faces()) {
        std::array<int, 3> t{};
        int k = 0;
        for (auto v : mesh.fv_range(f)) t[size_t(k++)] = v.idx();
        faceTris[size_t(f.idx())].push_back(tris.size());
        tris.push_back(t);
    }
    std::vector<std::pair<int, int>> joins;  // each split point and its vertex
    for (const auto& [edgeIndex, list] : splits) {
        const BoundaryEdge& e = edges[edgeIndex];
        const Vec3 a = points[size_t(e.a)], b = points[size_t(e.b)];  // copies: points grows
        // The inner face runs b → a; points are ordered from a to b.
        std::vector<int> along;
        for (const Split& s : list) {
            along.push_back(int(points.size()));
            points.push_back(a + s.t * (b - a));
            joins.push_back({s.vertex, along.back()});
        }
        // The sub-triangle of the face that still holds the directed edge b → a, fanned to c.
        for (size_t ti : faceTris[size_t(e.face)]) {
            const auto t = tris[ti];
            int k = 0;
            while (k < 3 && !(t[size_t(k)] == e.b && t[size_t((k + 1) % 3)] == e.a)) ++k;
            if (k == 3) continue;
            const int c = t[size_t((k + 2) % 3)];
            std::vector<int> chain{e.b};
            for (auto it = along.rbegin(); it != along.rend(); ++it) chain.push_back(*it);
            chain.push_back(e.a);
            tris[ti] = {chain[0], chain[1], c};
            for (size_t j = 1; j + 1 < chain.size(); ++j) {
                faceTris[size_t(e.face)].push_back(tris.size());
                tris.push_back({chain[j], chain[j + 1], c});
            }
            break;
        }
    }

    // A pair of vertices across a gap finds itself from both sides: counted once.
    UnionFind groups(points.size());
    size_t gapCount = 0;
    for (const auto& [x, y] : merges) gapCount += groups.join(x, y) ? 1 : 0;
    for (const auto& [x, y] : joins) groups.join(x, y);
    // Each group at the mean of its members.
    std::vector<Vec3> sum(points.size(), Vec3(0, 0, 0));
    std::vector<int> members(points.size(), 0), index(points.size(), -1);
    for (size_t i = 0; i < points.size(); ++i) {
        const int r = groups.find(int(i));
        sum[size_t(r)] += points[i];
        ++members[size_t(r)];
    }
    SeamZip zip;
    for (size_t i = 0; i < points.size(); ++i) {
        if (groups.find(int(i)) != int(i)) continue;
        index[i] = int(zip.soup.points.size());
        zip.soup.points.push_back(sum[i] / double(members[i]));
    }
    zip.soup.reserveFaces(tris.size());
    for (const auto& t : tris) {
        const int64_t a = index[size_t(groups.find(t[0]))], b = index[size_t(groups.find(t[1]))],
                      c = index[size_t(groups.find(t[2]))];
        if (a == b || b == c || a == c) continue;  // a sliver between the two sides, closed
        zip.soup.addFace({a, b, c});
    }
    zip.tJunctions = splitCount;
    zip.gaps = gapCount;
    zip.widestGap = widest;
    return zip;
}

}  // namespace drapery
