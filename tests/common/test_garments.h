#pragma once
// Garments built in code with the properties of real exports from cloth tools (issue 27, part 6):
// a coarse T-shirt sewn from a front and a back panel cut on a grid of cell h, with
//   - sleeves that are tubes of a given radius (in h), round in section;
//   - a torso whose front and back lie a given gap apart (in h), as a garment laid flat, joined
//     at the side seams by a sharp fold;
//   - a scooped neck with a flared collar standing on it (a long, sharp designed crease);
//   - armpits where the underarm and side seams meet;
//   - faceted surfaces (a few edges round a sleeve) and, when jittered, irregular triangles with
//     slivers, from a fixed seed;
//   - in the model's units (metres, centimetres, millimetres: h given in them) and Z up (front
//     toward -y) or Y up (front toward +z).
// The panels share their seam vertices, so the garment is one manifold with four openings
// (waist, neck through the collar's rim, two cuffs).

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "mesh/cloth_mesh.h"

namespace drapery::test {

struct GarmentSpec {
    double h = 4.0;             // the panel grid's cell, in the model's units
    int bodyHalfWidth = 5;      // cells either side of the middle
    int bodyHeight = 12;        // cells from the waist to the shoulder
    int sleeveLength = 5;       // cells
    double sleeveRadius = 2.0;  // in h: 1.5-3 for real exports
    double layerGap = 0.5;      // front to back across the torso, in h: 0.3-1
    int neckHalfWidth = 2;      // cells
    double neckDepth = 1.6;     // the front neck's scoop, in cells (the back's is 0.4 of it)
    int collarRows = 2;         // 0 for none
    double jitter = 0.0;        // panel vertices moved by up to this share of h
    bool zUp = true;
    unsigned seed = 2027;
};

// Where the garment's designed creases and its facets are, by vertex index.
struct GarmentParts {
    std::vector<char> sideSeam;    // on a side seam below the armpit (front and back fold there)
    std::vector<char> collarFoot;  // on the neck's rim, where the collar stands
    std::vector<char> sleeve;      // on a sleeve, beyond the armhole's blend (2 cells out)
};

inline ClothMesh sewnGarment(const GarmentSpec& s, GarmentParts* parts = nullptr) {
    const int bw = s.bodyHalfWidth, bh = s.bodyHeight, sl = s.sleeveLength;
    const int sw = std::max(2, int(std::lround(2 * s.sleeveRadius)));  // sleeve cells across
    const int nw = s.neckHalfWidth;
    const double h = s.h;
    auto inT = [&](int i, int j) {  // the cell with lower-left corner (i, j)
        if (j < 0 || j >= bh) return false;
        if (i >= -bw && i < bw) return true;
        return std::abs(i + 0.5) < bw + sl && j >= bh - sw;
    };
    auto used = [&](int i, int j) {
        return inT(i, j) || inT(i - 1, j) || inT(i, j - 1) || inT(i - 1, j - 1);
    };
    // Outline points that the two panels share: every outline point except those only on the
    // waist, the cuffs and the neck (their ends are shared).
    auto outline = [&](int i, int j) {
        int n = 0;
        for (int di = -1; di <= 0; ++di)
            for (int dj = -1; dj <= 0; ++dj) n += inT(i + di, j + dj);
        return n > 0 && n < 4;
    };
    auto onSeam = [&](int i, int j) {
        if (!outline(i, j)) return false;
        const bool waist = j == 0, cuff = std::abs(i) == bw + sl;
        const bool neck = j == bh && std::abs(i) < nw;
        if (neck) return false;
        if (waist) return std::abs(i) == bw;
        if (cuff) return j == bh || j == bh - sw;
        return true;
    };

    unsigned seed = s.seed;
    auto rnd = [&]() {
        seed = seed * 1103515245u + 12345u;
        return double((seed >> 8) & 0xffff) / 65535.0 - 0.5;
    };
    // Panel coordinates of every used point, jittered: interior points freely, outline points
    // along their line, corners of the outline not at all.
    struct Point {
        double x, y;
    };
    std::map<std::pair<int, int>, Point> panel;
    for (int j = 0; j <= bh; ++j)
        for (int i = -bw - sl; i <= bw + sl; ++i) {
            if (!used(i, j)) continue;
            double dx = s.jitter * rnd(), dy = s.jitter * rnd();
            if (outline(i, j)) {
                // On a straight stretch of the outline (two cells, side by side along it) a point
                // slides along it; at a corner of the outline (one or three cells) it stays.
                const bool ll = inT(i - 1, j - 1), lr = inT(i, j - 1), ul = inT(i - 1, j),
                           ur = inT(i, j);
                const int cells = ll + lr + ul + ur;
                const bool alongX = cells == 2 && ((ll && lr) || (ul && ur));
                const bool alongY = cells == 2 && ((ll && ul) || (lr && ur));
                if (alongX)
                    dy = 0;
                else if (alongY)
                    dx = 0;
                else
                    dx = dy = 0;
            }
            panel[{i, j}] = {i + dx, j + dy};
        }

    // The section: a point's distance to the nearest seam (in cells) sets how far its panel
    // stands off the middle plane, a circle of radius R from the seam, R the sleeve's radius in
    // the sleeves and half the layer gap in the torso, blended across the armhole.
    std::vector<std::pair<Point, Point>> seams;
    auto addSeam = [&](Point a, Point b) { seams.push_back({a, b}); };
    for (int side : {-1, 1}) {
        addSeam({side * double(bw), 0}, {side * double(bw), double(bh - sw)});  // side seam
        addSeam({side * double(bw), double(bh - sw)},
                {side * double(bw + sl), double(bh - sw)});                              // underarm
        addSeam({side * double(nw), double(bh)}, {side * double(bw + sl), double(bh)});  // top
    }
    auto seamDistance = [&](double x, double y) {
        double best = 1e9;
        for (const auto& [a, b] : seams) {
            const double ux = b.x - a.x, uy = b.y - a.y;
            const double t =
                std::clamp(((x - a.x) * ux + (y - a.y) * uy) / (ux * ux + uy * uy), 0.0, 1.0);
            best = std::min(best, std::hypot(x - a.x - t * ux, y - a.y - t * uy));
        }
        return best;
    };
    auto standOff = [&](double x, double y) {
        const double into = std::clamp((std::abs(x) - (bw - 1.0)) / 2.0, 0.0, 1.0);
        const double blend = into * into * (3 - 2 * into);
        const double r = (0.5 * s.layerGap) * (1 - blend) + (0.5 * sw) * blend;
        const double t = std::min(seamDistance(x, y) / r, 1.0);
        return r * std::sqrt(std::max(0.0, 1 - (1 - t) * (1 - t)));
    };
    // The neck's scoop: the body's columns within the neck are drawn down toward the top.
    auto scooped = [&](Point p, bool front) {
        const double u = p.x / nw;
        const double dip = std::abs(u) < 1 ? s.neckDepth * (front ? 1.0 : 0.4) * (1 - u * u) : 0;
        const double t = p.y / bh;
        return Point{p.x, p.y - dip * t * t};
    };
    auto place = [&](Point p, bool front) {
        const Point q = scooped(p, front);
        const double z = (front ? 1 : -1) * standOff(p.x, p.y);
        const Vec3 yUp(q.x * h, q.y * h, z * h);
        return s.zUp ? Vec3(yUp[0], -yUp[2], yUp[1]) : yUp;
    };

    ClothMesh m;
    std::map<std::pair<int, int>, VertexHandle> front, back;
    GarmentParts found;
    auto mark = [&](VertexHandle v, int i, int j) {
        found.sideSeam.resize(m.n_vertices(), 0);
        found.collarFoot.resize(m.n_vertices(), 0);
        found.sleeve.resize(m.n_vertices(), 0);
        const size_t k = size_t(v.idx());
        found.sideSeam[k] = std::abs(i) == bw && j < bh - sw;
        found.collarFoot[k] = j == bh && std::abs(i) <= nw && s.collarRows > 0;
        found.sleeve[k] = std::abs(i) > bw + 1;
    };
    for (const auto& [key, p] : panel) {
        front[key] = m.add_vertex(place(p, true));
        mark(front[key], key.first, key.second);
        back[key] = onSeam(key.first, key.second) ? front[key] : m.add_vertex(place(p, false));
        mark(back[key], key.first, key.second);
    }
    for (int j = 0; j < bh; ++j)
        for (int i = -bw - sl; i < bw + sl; ++i) {
            if (!inT(i, j)) continue;
            const bool diagonalUp = s.jitter > 0 ? rnd() < 0 : ((i + j) & 1) == 0;
            for (int layer = 0; layer < 2; ++layer) {
                auto& v = layer == 0 ? front : back;
                const VertexHandle a = v[{i, j}], b = v[{i + 1, j}], c = v[{i + 1, j + 1}],
                                   d = v[{i, j + 1}];
                std::array<std::array<VertexHandle, 3>, 2> tri =
                    diagonalUp ? std::array<std::array<VertexHandle, 3>, 2>{{{a, b, c}, {a, c, d}}}
                               : std::array<std::array<VertexHandle, 3>, 2>{{{a, b, d}, {b, c, d}}};
                for (auto t : tri) {
                    if (layer == 1) std::swap(t[1], t[2]);
                    m.add_face(t[0], t[1], t[2]);
                }
            }
        }

    // The collar: rows standing on the neck's rim, each up 0.9 h and out 0.45 h from the neck's
    // middle, which makes a sharp line all round where it meets the panels.
    if (s.collarRows > 0) {
        HalfedgeHandle start;
        for (auto he : m.halfedges())
            if (m.is_boundary(he) && m.from_vertex_handle(he) == front[{0, bh}]) start = he;
        std::vector<VertexHandle> rim;
        for (HalfedgeHandle he = start; rim.empty() || he != start; he = m.next_halfedge_handle(he))
            rim.push_back(m.from_vertex_handle(he));
        const Vec3 up = s.zUp ? Vec3(0, 0, 1) : Vec3(0, 1, 0);
        Vec3 middle(0, 0, 0);
        for (auto v : rim) middle += m.point(v);
        middle /= double(rim.size());
        std::vector<VertexHandle> row = rim;
        for (int k = 1; k <= s.collarRows; ++k) {
            std::vector<VertexHandle> next;
            for (auto v : rim) {
                Vec3 out = m.point(v) - middle;
                out -= (out | up) * up;
                const double len = out.norm();
                if (len > 0) out /= len;
                next.push_back(m.add_vertex(m.point(v) + k * h * (0.9 * up + 0.45 * out)));
            }
            const size_t n = rim.size();
            for (size_t i = 0; i < n; ++i) {
                const size_t i1 = (i + 1) % n;
                m.add_face(row[i], row[i1], next[i1]);
                m.add_face(row[i], next[i1], next[i]);
            }
            row = next;
        }
    }
    m.setRestFromCurrent();
    for (auto vh : m.vertices()) m.setFold(vh, kNoFold);
    m.update_normals();
    if (parts) {
        found.sideSeam.resize(m.n_vertices(), 0);
        found.collarFoot.resize(m.n_vertices(), 0);
        found.sleeve.resize(m.n_vertices(), 0);
        *parts = std::move(found);
    }
    return m;
}

}  // namespace drapery::test
