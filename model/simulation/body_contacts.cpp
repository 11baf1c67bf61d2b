#include "simulation/body_contacts.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "mesh/mesh_stats.h"
#include "simulation/contact.h"

namespace drapery {

using namespace contact;

namespace {

// Passes over the candidates per check at most (they end early once none acts): a vertex held
// by a body's corner and a face at once needs a few Gauss-Seidel rounds to satisfy both.
constexpr int kPasses = 4;
// Body faces whose distance grid is off by more than this share of the thickness get the exact
// contacts; elsewhere the grid's push-out holds the cloth within a fraction of the thickness.
constexpr double kGridTolerance = 0.25;
// A cloth triangle found this many mean edges clear of the bodies skips the search until it has
// moved that far.
constexpr double kSkin = 1.0;

P3 toP3(const Vec3& v) {
    return {v[0], v[1], v[2]};
}

}  // namespace

BodyContacts::BodyContacts(const ClothMesh& mesh, const std::vector<Collider>& colliders,
                           const ColliderSet& grids, double h)
    : m_n(mesh.n_vertices()) {
    // The bodies merged into one soup; each face remembers its body (for its grid).
    uint32_t ordinal = 0;
    for (const Collider& c : colliders) {
        if (!c.enabled || c.type != ColliderType::Mesh) continue;
        const uint32_t base = uint32_t(m_points.size());
        m_points.insert(m_points.end(), c.points.begin(), c.points.end());
        for (const auto& f : c.faces) {
            m_faces.push_back({f[0] + base, f[1] + base, f[2] + base});
            m_faceBody.push_back(ordinal);
        }
        ++ordinal;
    }
    if (m_faces.empty()) return;
    const size_t nb = m_faces.size();
    m_faceNormal.resize(nb);
    m_vertexNormal.assign(m_points.size(), Vec3(0, 0, 0));
    m_bodyTriEdges.resize(nb);
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> edgeOf;
    std::vector<Vec3> edgeSum;
    for (size_t t = 0; t < nb; ++t) {
        const auto& f = m_faces[t];
        const Vec3 n = (m_points[f[1]] - m_points[f[0]]) % (m_points[f[2]] - m_points[f[0]]);
        const double len = n.norm();
        m_faceNormal[t] = len > 0 ? n / len : Vec3(0, 0, 0);
        for (int c = 0; c < 3; ++c) {
            const uint32_t a = f[size_t(c)], b = f[size_t(c + 1) % 3];
            m_vertexNormal[a] += n;
            const auto key = std::minmax(a, b);
            auto [it, added] = edgeOf.emplace(key, uint32_t(m_bodyEdges.size()));
            if (added) {
                m_bodyEdges.push_back({key.first, key.second});
                edgeSum.emplace_back(0, 0, 0);
            }
            edgeSum[it->second] += m_faceNormal[t];
            m_bodyTriEdges[t][size_t(c)] = it->second;
        }
    }
    for (Vec3& n : m_vertexNormal) {
        const double len = n.norm();
        n = len > 0 ? n / len : Vec3(0, 0, 0);
    }
    m_edgeNormal.resize(edgeSum.size());
    for (size_t e = 0; e < edgeSum.size(); ++e) {
        const double len = edgeSum[e].norm();
        m_edgeNormal[e] = len > 0 ? edgeSum[e] / len : Vec3(0, 0, 0);
    }
    // How far each face's grid is off at its corners, edge midpoints and centroid (0 on the
    // surface where the grid is exact).
    m_gridError.resize(nb);
    for (size_t t = 0; t < nb; ++t) {
        const auto& f = m_faces[t];
        const Vec3 &a = m_points[f[0]], &b = m_points[f[1]], &c = m_points[f[2]];
        double worst = 0;
        for (const Vec3& q :
             {a, b, c, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5, (a + b + c) / 3.0})
            worst = std::max(worst, std::abs(grids.meshGridDistance(m_faceBody[t], q)));
        m_gridError[t] = worst;
    }
    m_start.assign(4 * m_n, 0.0);
    setThickness(h);

    // The cloth.
    m_vertexOwner.assign(m_n, UINT32_MAX);
    m_edgeOwner.assign(mesh.n_edges(), UINT32_MAX);
    for (auto e : mesh.edges()) {
        const auto h = mesh.halfedge_handle(e, 0);
        m_edges.push_back(uint32_t(mesh.from_vertex_handle(h).idx()));
        m_edges.push_back(uint32_t(mesh.to_vertex_handle(h).idx()));
    }
    for (auto f : mesh.faces()) {
        const uint32_t t = uint32_t(m_tris.size() / 3);
        for (auto v : mesh.fv_range(f)) {
            m_tris.push_back(uint32_t(v.idx()));
            if (m_vertexOwner[size_t(v.idx())] == UINT32_MAX) m_vertexOwner[size_t(v.idx())] = t;
        }
        for (auto e : mesh.fe_range(f)) {
            m_triEdges.push_back(uint32_t(e.idx()));
            if (m_edgeOwner[size_t(e.idx())] == UINT32_MAX) m_edgeOwner[size_t(e.idx())] = t;
        }
    }
    m_meanEdge = computeStats(mesh).meanEdgeLength;
    for (auto v : mesh.vertices())
        for (int k = 0; k < 3; ++k) m_start[4 * size_t(v.idx()) + size_t(k)] = mesh.point(v)[k];
}

void BodyContacts::setThickness(double h) {
    if (m_faces.empty() || h == m_selectedFor) return;
    m_selectedFor = h;
    // The faces whose grid is off by more than a share of the thickness: sharp corners and
    // edges the grid rounds off, features thinner than a cell that it misses.
    std::vector<std::array<uint32_t, 3>> sharp;
    m_sharp.clear();
    for (size_t t = 0; t < m_faces.size(); ++t)
        if (!(m_gridError[t] <= kGridTolerance * h)) {
            m_sharp.push_back(uint32_t(t));
            sharp.push_back(m_faces[t]);
        }
    // Owners among them: a sharp face each for the vertices and edges they hold.
    m_bodyVertexOwner.assign(m_points.size(), UINT32_MAX);
    m_bodyEdgeOwner.assign(m_bodyEdges.size(), UINT32_MAX);
    for (size_t j = 0; j < m_sharp.size(); ++j)
        for (int c = 0; c < 3; ++c) {
            uint32_t& v = m_bodyVertexOwner[m_faces[m_sharp[j]][size_t(c)]];
            if (v == UINT32_MAX) v = uint32_t(j);
            uint32_t& e = m_bodyEdgeOwner[m_bodyTriEdges[m_sharp[j]][size_t(c)]];
            if (e == UINT32_MAX) e = uint32_t(j);
        }
    m_bvh = TriangleBvh(m_points, std::move(sharp));
    m_clear.clear();
}

void BodyContacts::restart(const double* x) {
    if (m_start.empty()) return;
    std::copy(x, x + 4 * m_n, m_start.begin());
}

size_t BodyContacts::solve(double* x, double* prev, const double* invMass, double h, double mu,
                           int substeps) {
    if (empty()) return 0;
    const double* start = m_start.data();
    const std::vector<Vec3>& bp = m_bvh.points();
    m_motion.resize(m_n);
    for (size_t i = 0; i < m_n; ++i) {
        const P3 d = at(x, uint32_t(i)) - at(start, uint32_t(i));
        m_motion[i] = std::sqrt(dot(d, d));
    }
    // Candidates: every cloth triangle's box over the interval, grown by the thickness, against
    // the body triangles' boxes; then the exact distances within the thickness plus the motion.
    m_vt.clear();
    m_tv.clear();
    m_ee.clear();
    const size_t nt = m_tris.size() / 3;
    // A cloth triangle found clear of the bodies by the skin beyond the reach skips the search
    // until one of its corners has moved the skin since.
    const double skin = kSkin * m_meanEdge;
    m_clearAt.resize(9 * nt);
    m_clear.resize(nt, 0);
    for (size_t t = 0; t < nt; ++t) {
        const uint32_t* tv = m_tris.data() + 3 * t;
        double* ref = m_clearAt.data() + 9 * t;
        if (m_clear[t]) {
            double moved = 0;
            for (int c = 0; c < 3; ++c) {
                const P3 d = at(x, tv[c]) - P3{ref[3 * c], ref[3 * c + 1], ref[3 * c + 2]};
                moved = std::max(moved, dot(d, d));
            }
            if (moved < skin * skin) continue;
            m_clear[t] = 0;
        }
        Vec3 lo(std::numeric_limits<double>::infinity()), hi = -lo;
        double triMotion = 0;
        for (int c = 0; c < 3; ++c) {
            for (const double* p : {static_cast<const double*>(x), start}) {
                const Vec3 q(p[4 * size_t(tv[c])], p[4 * size_t(tv[c]) + 1],
                             p[4 * size_t(tv[c]) + 2]);
                lo.minimize(q);
                hi.maximize(q);
            }
            triMotion = std::max(triMotion, m_motion[tv[c]]);
        }
        const Vec3 wide = Vec3(h + skin, h + skin, h + skin);
        const Vec3 reachLo = lo - Vec3(h, h, h), reachHi = hi + Vec3(h, h, h);
        const P3 a = at(x, tv[0]), b = at(x, tv[1]), c = at(x, tv[2]);
        bool any = false;
        m_bvh.overlapping(lo - wide, hi + wide, [&](uint32_t bt) {
            any = true;
            const auto& f = m_bvh.triangle(int(bt));
            Vec3 blo = bp[f[0]], bhi = blo;
            for (int k = 1; k < 3; ++k) {
                blo.minimize(bp[f[size_t(k)]]);
                bhi.maximize(bp[f[size_t(k)]]);
            }
            for (int k = 0; k < 3; ++k)
                if (blo[k] > reachHi[k] || bhi[k] < reachLo[k]) return;
            const P3 A = toP3(bp[f[0]]), B = toP3(bp[f[1]]), C = toP3(bp[f[2]]);
            for (int k = 0; k < 3; ++k) {
                const uint32_t v = tv[k];
                if (m_vertexOwner[v] != t) continue;
                const double r = h + m_motion[v];
                if (pointTriangleDistance2(at(x, v), A, B, C) < r * r) m_vt.emplace_back(v, bt);
            }
            const double r = h + triMotion;
            for (int k = 0; k < 3; ++k) {
                const uint32_t w = f[size_t(k)];
                if (m_bodyVertexOwner[w] != bt) continue;
                if (pointTriangleDistance2(toP3(bp[w]), a, b, c) < r * r)
                    m_tv.emplace_back(w, uint32_t(t));
            }
            for (int k = 0; k < 3; ++k) {
                const uint32_t e = m_triEdges[3 * t + size_t(k)];
                if (m_edgeOwner[e] != t) continue;
                const uint32_t i0 = m_edges[2 * size_t(e)], i1 = m_edges[2 * size_t(e) + 1];
                const double re = h + std::max(m_motion[i0], m_motion[i1]);
                for (int l = 0; l < 3; ++l) {
                    const uint32_t g = m_bodyTriEdges[m_sharp[bt]][size_t(l)];
                    if (m_bodyEdgeOwner[g] != bt) continue;
                    const auto& be = m_bodyEdges[g];
                    if (segmentDistance2(at(x, i0), at(x, i1), toP3(bp[be[0]]), toP3(bp[be[1]])) <
                        re * re)
                        m_ee.emplace_back(e, g);
                }
            }
        });
        if (!any) {
            m_clear[t] = 1;
            for (int k = 0; k < 3; ++k)
                for (int d = 0; d < 3; ++d) ref[3 * k + d] = x[4 * size_t(tv[k]) + size_t(d)];
        }
    }
    m_stats.candidates = m_vt.size() + m_tv.size() + m_ee.size();
    return enforce(x, prev, invMass, h, mu, substeps);
}

size_t BodyContacts::enforce(double* x, double* prev, const double* invMass, double h, double mu,
                             int substeps) {
    if (empty()) return 0;
    const double* start = m_start.data();
    const std::vector<Vec3>& bp = m_bvh.points();
    const Response resolve{x, prev, invMass, mu, 1.0 / std::max(1, substeps)};
    // A cloth vertex against a body triangle: kept on the face's outer side.
    auto vertexFaces = [&]() {
        size_t now = 0;
        for (const auto& [v, bt] : m_vt) {
            const auto& f = m_bvh.triangle(int(bt));
            const P3 A = toP3(bp[f[0]]), B = toP3(bp[f[1]]), C = toP3(bp[f[2]]);
            const P3 n = toP3(m_faceNormal[m_sharp[bt]]);
            const P3 p = at(x, v), p0 = at(start, v);
            const double d = dot(p - A, n), d0 = dot(p0 - A, n);
            double w[3];
            bool crossed = false;
            if (d0 >= 0 && d < 0) {
                crossed = barycentric(lerp(p0, p, d0 / (d0 - d)), A, B, C, w) && w[0] >= -kInside &&
                          w[1] >= -kInside && w[2] >= -kInside;
            }
            if (!crossed) {
                if (d < 0 || d >= h) continue;
                if (!barycentric(p, A, B, C, w)) continue;
                if (w[0] < -kInside || w[1] < -kInside || w[2] < -kInside) continue;
            }
            if (h - d <= kSlack * h) continue;
            const uint32_t ids[1] = {v};
            const double g[1] = {1.0};
            now += resolve(ids, g, 1, n, h - d, h - d0) ? 1 : 0;
        }
        return now;
    };
    // A body vertex against a cloth triangle: the cloth kept on the vertex's outer side.
    auto cornerFaces = [&]() {
        size_t now = 0;
        for (const auto& [w, t] : m_tv) {
            const uint32_t* tv = m_tris.data() + 3 * size_t(t);
            const P3 P = toP3(bp[w]), N = toP3(m_vertexNormal[w]);
            const P3 a = at(x, tv[0]), b = at(x, tv[1]), c = at(x, tv[2]);
            const P3 a0 = at(start, tv[0]), b0 = at(start, tv[1]), c0 = at(start, tv[2]);
            P3 n = cross(b - a, c - a), n0 = cross(b0 - a0, c0 - a0);
            const double len = std::sqrt(dot(n, n)), len0 = std::sqrt(dot(n0, n0));
            if (!(len > 0) || !(len0 > 0)) continue;
            n = (dot(n, N) >= 0 ? 1.0 : -1.0) / len * n;      // outward
            n0 = (dot(n0, n) >= 0 ? 1.0 : -1.0) / len0 * n0;  // the same side at the start
            const double s = dot(a - P, n), s0 = dot(a0 - P, n0);
            // The triangle moves, so its plane's crossing time is only estimated (linearly):
            // the corner also counts as through when it is under the triangle's inside now,
            // beyond its plane, having started outside (it came in through a neighbour whose
            // own test the estimate missed, or through an edge).
            double wt[3];
            const bool over = barycentric(P, a, b, c, wt) && wt[0] >= -kInside &&
                              wt[1] >= -kInside && wt[2] >= -kInside;
            bool crossed = false;
            if (s0 >= 0 && s < 0) {
                const double tau = s0 / (s0 - s);
                double wm[3];
                crossed = over || (barycentric(P, lerp(a0, a, tau), lerp(b0, b, tau),
                                               lerp(c0, c, tau), wm) &&
                                   wm[0] >= -kInside && wm[1] >= -kInside && wm[2] >= -kInside);
            }
            if (!crossed && (s < 0 || s >= h || !over)) continue;
            if (!over && !barycentric(P, a, b, c, wt)) continue;
            const double g[3] = {std::clamp(wt[0], 0.0, 1.0), std::clamp(wt[1], 0.0, 1.0),
                                 std::clamp(wt[2], 0.0, 1.0)};
            if (h - s <= kSlack * h) continue;
            now += resolve(tv, g, 3, n, h - s, h - s0) ? 1 : 0;
        }
        return now;
    };
    // A cloth edge against a body edge: kept on the body edge's outer side.
    auto edgeEdges = [&]() {
        size_t now = 0;
        for (const auto& [e, g] : m_ee) {
            const uint32_t i0 = m_edges[2 * size_t(e)], i1 = m_edges[2 * size_t(e) + 1];
            const P3 P0 = toP3(bp[m_bodyEdges[g][0]]), P1 = toP3(bp[m_bodyEdges[g][1]]);
            const P3 N = toP3(m_edgeNormal[g]);
            const P3 p0 = at(x, i0), p1 = at(x, i1), s0 = at(start, i0), s1 = at(start, i1);
            // The lines' common normal, outward, now and at the start.
            P3 n = cross(p1 - p0, P1 - P0), n0 = cross(s1 - s0, P1 - P0);
            const double nl = std::sqrt(dot(n, n)), nl0 = std::sqrt(dot(n0, n0));
            if (!(nl > 0) || !(nl0 > 0)) continue;
            n = (dot(n, N) >= 0 ? 1.0 : -1.0) / nl * n;
            n0 = (dot(n0, n) >= 0 ? 1.0 : -1.0) / nl0 * n0;
            const double v1 = dot(p0 - P0, n), v0 = dot(s0 - P0, n0);
            double s, u;
            if (!closestOnSegments(p0, p1, P0, P1, s, u)) continue;
            if (s <= 0 || s >= 1 || u <= 0 || u >= 1) continue;  // an end: the vertex tests'
            const P3 gap = ((1 - s) * p0 + s * p1) - ((1 - u) * P0 + u * P1);
            const double gl = std::sqrt(dot(gap, gap));
            // Crossed: the lines passed through each other and the edges met where they did
            // (estimated linearly: the cloth edge turns) or meet now, within the thickness.
            bool crossed = false;
            if (v0 >= 0 && v1 < 0) {
                crossed = gl < h;
                const double tau = v0 / (v0 - v1);
                const P3 c0 = lerp(s0, p0, tau), c1 = lerp(s1, p1, tau);
                double sm, um;
                if (!crossed && closestOnSegments(c0, c1, P0, P1, sm, um) && sm > 0 && sm < 1 &&
                    um > 0 && um < 1) {
                    const P3 g = ((1 - sm) * c0 + sm * c1) - ((1 - um) * P0 + um * P1);
                    crossed = dot(g, g) < h * h;
                }
            }
            P3 dir;
            double pen, old;
            if (crossed) {
                dir = n;
                pen = h - dot(gap, n);
                old = h - v0;
            } else {
                if (gl >= h || !(gl > 1e-12 * h) || dot(gap, N) <= 0) continue;
                dir = (1.0 / gl) * gap;
                pen = h - gl;
                const P3 g0 = ((1 - s) * s0 + s * s1) - ((1 - u) * P0 + u * P1);
                old = h - std::sqrt(dot(g0, g0));
            }
            if (pen <= kSlack * h) continue;
            const uint32_t ids[2] = {i0, i1};
            const double wts[2] = {1 - s, s};
            now += resolve(ids, wts, 2, dir, pen, old) ? 1 : 0;
        }
        return now;
    };
    size_t acted = 0;
    for (int pass = 0; pass < kPasses; ++pass) {
        const size_t now = vertexFaces() + cornerFaces() + edgeEdges();
        acted += now;
        if (now == 0) break;
    }
    m_stats.contacts += (long long)acted;
    return acted;
}

}  // namespace drapery
