#include "folds/fold_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "errors.h"
#include "geometry/mesh_quality.h"
#include "geometry/remeshing.h"

namespace drapery {

namespace {

using Tri = std::array<uint32_t, 3>;

// A slide (see FoldBuilder::slide) may not leave a face with a smallest angle under 5° (this is
// its sine²) unless it already had one: repeated slides each allowed a face a quarter of its area
// and squeezed triangles beside the fold's base to 0.65°.
constexpr double kSlideFloorSin2 = 0.007596123493895969;  // sin²(5°)

double diagonal(const ClothMesh& mesh) {
    if (mesh.n_vertices() == 0) return 0;
    Vec3 lo = mesh.point(VertexHandle(0)), hi = lo;
    for (auto v : mesh.vertices()) {
        lo.minimize(mesh.point(v));
        hi.maximize(mesh.point(v));
    }
    return (hi - lo).norm();
}

// Rotates a triangle so its smallest index comes first (orientation kept), for set comparisons.
Tri canonical(Tri t) {
    while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
    return t;
}

std::vector<Tri> sortedCanonical(const std::vector<Tri>& faces) {
    std::vector<Tri> out;
    out.reserve(faces.size());
    for (const Tri& t : faces) out.push_back(canonical(t));
    std::sort(out.begin(), out.end());
    return out;
}

double smoothstep(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3 - 2 * x);
}

// Closest point to p on segments [first, last) of the polyline (all of them by default), by brute
// force (strokes are short); `segment` gets the index of the segment it lies on.
Vec3 closestOnPolyline(const std::vector<Vec3>& line, const Vec3& p, size_t* segment = nullptr,
                       size_t first = 0, size_t last = SIZE_MAX) {
    if (line.size() == 1) return line[0];
    Vec3 best = line[0];
    double bestD = std::numeric_limits<double>::infinity();
    for (size_t i = first; i + 1 < line.size() && i < last; ++i) {
        const Vec3 a = line[i], d = line[i + 1] - a;
        const Vec3 q = a + closestOnSegment(p, a, line[i + 1]) * d;
        const double dist = (q - p).sqrnorm();
        if (dist < bestD) {
            bestD = dist;
            best = q;
            if (segment) *segment = i;
        }
    }
    return best;
}

double polylineLength(const std::vector<Vec3>& line) {
    double s = 0;
    for (size_t i = 1; i < line.size(); ++i) s += (line[i] - line[i - 1]).norm();
    return s;
}

// Vertices of a fold's added faces: the part of the mesh the fold owns.
std::unordered_set<uint32_t> footprint(const Fold& f) {
    std::unordered_set<uint32_t> s;
    for (const Tri& t : f.addedFaces) s.insert(t.begin(), t.end());
    for (uint32_t v : f.chain) s.insert(v);
    return s;
}

void bakeOverlapping(std::vector<Fold>& folds, const std::unordered_set<uint32_t>& touched,
                     std::vector<int32_t>* baked) {
    for (Fold& f : folds) {
        if (!f.editable()) continue;
        const auto mine = footprint(f);
        const bool overlaps =
            std::any_of(mine.begin(), mine.end(), [&](uint32_t v) { return touched.count(v); });
        if (!overlaps) continue;
        bakeFold(f);
        if (baked) baked->push_back(f.id);
    }
}

class Builder {
public:
    Builder(ClothMesh& mesh, std::vector<Fold>& folds, const FoldParams& params, int32_t id)
        : m(mesh), m_folds(folds), p(params), m_id(id) {}

    FoldReport run(const std::vector<Vec3>& stroke, const Vec3* viewer, const TriangleBvh* given,
                   const MeshSnapshot& original) {
        validate(stroke);
        m_report.id = m_id;
        std::unique_ptr<TriangleBvh> own;
        if (!given) own = std::make_unique<TriangleBvh>(m);
        const TriangleBvh* bvhp = given ? given : own.get();
        std::vector<Vec3> line = projectLine(*bvhp, stroke);
        m_localL = localEdgeLength(*bvhp, line);
        if (p.width > 0 && std::abs(2 * m_localL - p.width) > 0.3 * p.width) {
            remeshBand(line, p.width);
            own = std::make_unique<TriangleBvh>(m);
            bvhp = own.get();
            line = projectLine(*bvhp, stroke);
            m_localL = localEdgeLength(*bvhp, line);
            m_ownBaseline = takeSnapshot(m);
            m_baseline = &m_ownBaseline;
        } else {
            m_baseline = &original;
        }
        const TriangleBvh& bvh = *bvhp;
        const double strokeLength = polylineLength(line);
        if (strokeLength < 1e-12 * std::max(1.0, diagonal(m)))
            throw InvalidInputError(
                "the stroke is a single point; drag across the cloth to draw a fold");
        const bool closed =
            line.size() > 3 && strokeLength > 6 * m_localL &&
            (line.front() - line.back()).norm() < std::max(1.5 * m_localL, 0.05 * strokeLength);
        const std::vector<Vec3> samples = resample(line, m_localL / 4);
        buildChain(bvh, samples, closed);
        snapChain(samples);
        evenBase(samples, closed);
        computeLift(viewer);
        retriangulate();
        return m_report;
    }

private:
    void validate(const std::vector<Vec3>& stroke) {
        if (m.n_faces() == 0) throw InvalidInputError("the mesh has no faces to draw on");
        if (stroke.empty()) throw InvalidInputError("the stroke has no points on the cloth");
        for (const Vec3& q : stroke)
            if (!finite(q)) throw InvalidInputError("the stroke has a non-finite point");
        if (!std::isfinite(p.height) || p.height < 0)
            throw InvalidInputError("the fold height must be a non-negative number");
        if (!std::isfinite(p.width) || p.width < 0)
            throw InvalidInputError("the fold width must be a non-negative number");
        validateProfile(p.profile);
        for (const Fold& f : m_folds)
            if (f.id == m_id) throw std::logic_error("fold id already in use");
        m_height = p.height > 0 ? p.height : defaultFoldHeight(m);
    }

    std::vector<Vec3> projectLine(const TriangleBvh& bvh, const std::vector<Vec3>& stroke) const {
        std::vector<Vec3> line;
        for (const Vec3& q : stroke) {
            const Vec3 s = bvh.closest(q).point;
            if (line.empty() || (s - line.back()).norm() > 0) line.push_back(s);
        }
        return line;
    }

    // Mean edge length of the faces under the stroke.
    double localEdgeLength(const TriangleBvh& bvh, const std::vector<Vec3>& line) const {
        double sum = 0;
        size_t n = 0;
        for (const Vec3& q : line) {
            const auto hit = bvh.closest(q);
            const auto& t = bvh.triangle(hit.triangle);
            const auto& P = bvh.points();
            sum += (P[t[0]] - P[t[1]]).norm() + (P[t[1]] - P[t[2]]).norm() +
                   (P[t[2]] - P[t[0]]).norm();
            n += 3;
        }
        const double L = n ? sum / double(n) : 0;
        if (!(L > 0)) throw InvalidInputError("the faces under the stroke are degenerate");
        return L;
    }

    // Remeshes the faces within one width of the stroke to edge length width / 2, following the
    // vertices through the renumbering so the other folds keep valid indices.
    void remeshBand(const std::vector<Vec3>& line, double width) {
        std::vector<int> region;
        std::unordered_set<uint32_t> touched;
        for (auto f : m.faces()) {
            bool near = false;
            for (auto v : m.fv_range(f))
                if ((closestOnPolyline(line, m.point(v)) - m.point(v)).norm() < width) near = true;
            if (!near) continue;
            region.push_back(f.idx());
            for (auto v : m.fv_range(f)) touched.insert(uint32_t(v.idx()));
        }
        if (region.empty()) return;
        bakeOverlapping(m_folds, touched, &m_report.baked);
        OpenMesh::VPropHandleT<int> tag;
        m.add_property(tag);
        for (auto v : m.vertices()) m.property(tag, v) = v.idx() + 1;  // 0 marks new vertices
        const size_t before = m.n_vertices();
        RemeshParams rp;
        rp.edgeLength = width / 2;
        rp.iterations = 3;
        try {
            remeshRegion(m, region, rp);
        } catch (...) {
            m.remove_property(tag);
            throw;
        }
        std::vector<int> oldToNew(before, -1);
        for (auto v : m.vertices()) {
            const int old = m.property(tag, v) - 1;
            if (old >= 0 && size_t(old) < before) oldToNew[size_t(old)] = v.idx();
        }
        m.remove_property(tag);
        remapFolds(m_folds, oldToNew);
        m_report.remeshed = true;
    }

    static std::vector<Vec3> resample(const std::vector<Vec3>& line, double h) {
        const double S = polylineLength(line);
        const size_t n = std::max<size_t>(2, size_t(std::ceil(S / h)) + 1);
        std::vector<Vec3> out;
        out.reserve(n);
        size_t seg = 0;
        double segStart = 0;
        for (size_t k = 0; k < n; ++k) {
            const double s = S * double(k) / double(n - 1);
            while (seg + 2 < line.size() && segStart + (line[seg + 1] - line[seg]).norm() < s) {
                segStart += (line[seg + 1] - line[seg]).norm();
                ++seg;
            }
            const double len = line.size() > 1 ? (line[seg + 1] - line[seg]).norm() : 0.0;
            const double t = len > 0 ? std::clamp((s - segStart) / len, 0.0, 1.0) : 0.0;
            out.push_back(line.size() > 1 ? line[seg] + t * (line[seg + 1] - line[seg]) : line[0]);
        }
        return out;
    }

    bool adjacent(VertexHandle a, VertexHandle b) const {
        for (auto w : m.vv_range(a))
            if (w == b) return true;
        return false;
    }

    // Joins a to b when they face each other across one edge, by flipping that edge (Fig. 5(c)).
    bool joinByFlip(VertexHandle a, VertexHandle b) {
        for (auto h : m.voh_range(a)) {
            // The face a-c-d opposite edge c-d; b must be across that edge.
            if (m.is_boundary(h)) continue;
            const auto cd = m.next_halfedge_handle(h);
            const auto opp = m.opposite_halfedge_handle(cd);
            if (m.is_boundary(opp)) continue;
            if (m.to_vertex_handle(m.next_halfedge_handle(opp)) != b) continue;
            const auto e = m.edge_handle(cd);
            const auto c = m.from_vertex_handle(cd), d = m.to_vertex_handle(cd);
            if (m_chainEdges.count(edgeKey(uint32_t(c.idx()), uint32_t(d.idx()))) ||
                !m.is_flip_ok(e))
                return false;
            // Only when the quad is convex enough that both new triangles face the old way.
            const Vec3 pa = m.point(a), pb = m.point(b), pc = m.point(c), pd = m.point(d);
            const Vec3 nOld = ((pc - pa) % (pd - pa)) + ((pd - pb) % (pc - pb));
            const Vec3 n1 = (pb - pa) % (pd - pa), n2 = (pc - pa) % (pb - pa);
            const double scale = (pb - pa).sqrnorm() + (pd - pc).sqrnorm();
            if ((n1 | nOld) <= 0 || (n2 | nOld) <= 0 || n1.norm() < 0.02 * scale ||
                n2.norm() < 0.02 * scale)
                return false;
            m.flip(e);
            ++m_report.flips;
            for (auto v : {a, b, c, d}) m_touched.insert(uint32_t(v.idx()));
            return true;
        }
        return false;
    }

    // The straightest short edge path from a to b: Dijkstra on edge length plus distance from
    // the segment a-b, within a ball around the segment.
    std::vector<VertexHandle> edgePath(VertexHandle a, VertexHandle b) const {
        const Vec3 pa = m.point(a), pb = m.point(b), ab = pb - pa;
        const double len2 = std::max(ab.sqrnorm(), 1e-300);
        const double radius = 2.0 * std::sqrt(len2) + 3 * m_localL;
        auto offSegment = [&](const Vec3& q) {
            const double t = std::clamp(((q - pa) | ab) / len2, 0.0, 1.0);
            return (pa + t * ab - q).norm();
        };
        std::unordered_map<int, double> dist;
        std::unordered_map<int, int> from;
        using Item = std::pair<double, int>;
        std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
        dist[a.idx()] = 0;
        queue.push({0, a.idx()});
        while (!queue.empty()) {
            const auto [d, vi] = queue.top();
            queue.pop();
            if (vi == b.idx()) break;
            if (d > dist[vi]) continue;
            const VertexHandle v(vi);
            for (auto w : m.vv_range(v)) {
                const Vec3 pw = m.point(w);
                if ((pw - pa).norm() > radius && (pw - pb).norm() > radius) continue;
                const double nd = d + (pw - m.point(v)).norm() + 2 * offSegment(pw);
                auto it = dist.find(w.idx());
                if (it == dist.end() || nd < it->second) {
                    dist[w.idx()] = nd;
                    from[w.idx()] = vi;
                    queue.push({nd, w.idx()});
                }
            }
        }
        if (!from.count(b.idx())) return {};
        std::vector<VertexHandle> path;
        for (int v = b.idx(); v != a.idx(); v = from[v]) path.push_back(VertexHandle(v));
        std::reverse(path.begin(), path.end());
        return path;  // excludes a, ends with b
    }

    void appendJoined(std::vector<VertexHandle>& chain, VertexHandle b) {
        const VertexHandle a = chain.back();
        if (a == b) return;
        if (adjacent(a, b) || joinByFlip(a, b)) {
            chain.push_back(b);
        } else {
            const auto path = edgePath(a, b);
            if (path.empty()) {
                m_gap = true;
                chain.push_back(b);  // marks a break, split below
                return;
            }
            for (auto v : path) {
                m_chainEdges.insert(edgeKey(uint32_t(chain.back().idx()), uint32_t(v.idx())));
                chain.push_back(v);
            }
            return;
        }
        m_chainEdges.insert(edgeKey(uint32_t(a.idx()), uint32_t(b.idx())));
    }

    void buildChain(const TriangleBvh& bvh, const std::vector<Vec3>& samples, bool closed) {
        std::vector<VertexHandle> candidates;
        for (const Vec3& s : samples) {
            const auto hit = bvh.closest(s);
            const auto& t = bvh.triangle(hit.triangle);
            int best = int(t[0]);
            for (uint32_t c : t)
                if ((m.point(VertexHandle(int(c))) - s).sqrnorm() <
                    (m.point(VertexHandle(best)) - s).sqrnorm())
                    best = int(c);
            if (candidates.empty() || candidates.back().idx() != best)
                candidates.push_back(VertexHandle(best));
        }
        std::vector<VertexHandle> chain{candidates.front()};
        for (size_t i = 1; i < candidates.size(); ++i) appendJoined(chain, candidates[i]);
        for (auto v : chain) m_touched.insert(uint32_t(v.idx()));
        if (closed && chain.size() > 2) appendJoined(chain, chain.front());
        for (auto v : chain) m_touched.insert(uint32_t(v.idx()));
        if (m_gap) chain = longestConnectedPiece(chain);

        // Remove loops: on meeting a vertex already in the chain, cut back to it.
        std::vector<VertexHandle> clean;
        std::unordered_map<int, size_t> at;
        for (size_t i = 0; i < chain.size(); ++i) {
            const VertexHandle v = chain[i];
            const bool closing = closed && i + 1 == chain.size() && v == chain.front();
            auto it = at.find(v.idx());
            if (it != at.end() && !closing) {
                for (size_t k = it->second + 1; k < clean.size(); ++k) at.erase(clean[k].idx());
                clean.resize(it->second + 1);
                continue;
            }
            at[v.idx()] = clean.size();
            clean.push_back(v);
        }
        m_closed = closed && clean.size() > 3 && clean.back() == clean.front();
        if (m_closed) clean.pop_back();
        // Remove zig-zags: a vertex whose two chain neighbours are adjacent is a detour.
        for (bool changed = true; changed;) {
            changed = false;
            const size_t k = clean.size();
            if (k <= (m_closed ? 4u : 2u)) break;
            for (size_t i = m_closed ? 0 : 1; i < (m_closed ? k : k - 1); ++i) {
                if (adjacent(clean[(i + k - 1) % k], clean[(i + 1) % k])) {
                    clean.erase(clean.begin() + long(i));
                    changed = true;
                    break;
                }
            }
        }
        m_chain = std::move(clean);
    }

    // After a join failed (the stroke crossed a gap between pieces of cloth), keeps the longest
    // stretch whose consecutive vertices are adjacent.
    std::vector<VertexHandle> longestConnectedPiece(const std::vector<VertexHandle>& chain) const {
        size_t bestStart = 0, bestLen = 0, start = 0;
        for (size_t i = 1; i <= chain.size(); ++i) {
            if (i == chain.size() || !adjacent(chain[i - 1], chain[i])) {
                if (i - start > bestLen) {
                    bestLen = i - start;
                    bestStart = start;
                }
                start = i;
            }
        }
        return {chain.begin() + long(bestStart), chain.begin() + long(bestStart + bestLen)};
    }

    // Moves a vertex toward target as far as (all, half, none) keeps its faces from turning over
    // or squeezing (kSlideFloorSin2).
    void slide(VertexHandle v, const Vec3& target) {
        const Vec3 old = m.point(v);
        for (double f : {1.0, 0.5}) {
            const Vec3 q = old + f * (target - old);
            bool ok = true;
            for (auto fh : m.vf_range(v)) {
                Vec3 c[3];
                Vec3 cn[3];
                int k = 0;
                for (auto w : m.fv_range(fh)) {
                    c[k] = m.point(w);
                    cn[k] = w == v ? q : c[k];
                    ++k;
                }
                const Vec3 n0 = (c[1] - c[0]) % (c[2] - c[0]),
                           n1 = (cn[1] - cn[0]) % (cn[2] - cn[0]);
                const double thin = smallestAngleSin2(cn[0], cn[1], cn[2]);
                if ((n1 | n0) < 0.5 * n0.norm() * n1.norm() || n1.norm() < 0.25 * n0.norm() ||
                    (thin < kSlideFloorSin2 && thin < smallestAngleSin2(c[0], c[1], c[2]))) {
                    ok = false;
                    break;
                }
            }
            if (ok) {
                m.set_point(v, q);
                return;
            }
        }
    }

    void snapChain(const std::vector<Vec3>& samples) {
        for (VertexHandle v : m_chain) {
            if (m.is_boundary(v) || m.pinned(v)) continue;
            const Vec3 target = closestOnPolyline(samples, m.point(v));
            if ((target - m.point(v)).norm() > 0.6 * m_localL) continue;
            slide(v, target);
        }
    }

    // The fold's base is the chain's ring of neighbours. The chain is a path of mesh edges that
    // steps from one row of the mesh to the next wherever the stroke crosses the rows at a slant,
    // so its ring lies nearer the stroke on one side and farther on the other, and the fold's
    // flanks changed slope at every step (a ridge in offset segments, the notches plain to see in
    // any close-up). The ring vertices slide, across the stroke only and as far as their faces
    // allow (slide), to half the fold's width from it: the base becomes two even curves. A
    // vertex past an open stroke's ends, or nearly on the stroke, stays.
    // Vertices of other editable folds' records (chains, bases, intermediate points) stay, so
    // those records still describe the mesh.
    void evenBase(const std::vector<Vec3>& samples, bool closed) {
        const double half = p.width > 0 ? 0.5 * p.width : m_localL;
        std::unordered_set<int> keep;
        for (VertexHandle v : m_chain) keep.insert(v.idx());
        for (const Fold& f : m_folds) {
            if (!f.editable()) continue;
            for (uint32_t v : f.chain) keep.insert(int(v));
            for (uint32_t v : f.evened) keep.insert(int(v));
            for (const FoldSpoke& sp : f.spokes) {
                keep.insert(int(sp.ring));
                for (uint32_t v : sp.points) keep.insert(int(v));
            }
        }
        // The base, once each, in chain order.
        std::vector<VertexHandle> base;
        std::unordered_set<int> seen;
        for (VertexHandle c : m_chain)
            for (auto r : m.vv_range(c))
                if (!keep.count(r.idx()) && !m.is_boundary(r) && !m.pinned(r) &&
                    seen.insert(r.idx()).second)
                    base.push_back(r);
        std::unordered_map<int, Vec3> from;
        // A few passes: a vertex its faces hold back may go on once its neighbours have moved.
        // Moving across the stroke, a vertex keeps its closest segment, give or take a few: the
        // later passes look only near the one the first found.
        std::vector<size_t> segment(base.size(), 0);
        for (int pass = 0; pass < 3; ++pass)
            for (size_t i = 0; i < base.size(); ++i) {
                const VertexHandle r = base[i];
                const Vec3 q = m.point(r);
                const size_t from0 = pass == 0 ? 0 : segment[i] - std::min<size_t>(segment[i], 8);
                const size_t to = pass == 0 ? SIZE_MAX : segment[i] + 9;
                const Vec3 on = closestOnPolyline(samples, q, &segment[i], from0, to);
                if (!closed &&
                    ((on - samples.front()).sqrnorm() == 0 || (on - samples.back()).sqrnorm() == 0))
                    continue;
                const Vec3 across = q - on;
                const double d = across.norm();
                if (d < 0.25 * half || std::abs(d - half) < 1e-3 * half) continue;
                // In the vertex's tangent plane, so the surface stays where it is.
                Vec3 n(0, 0, 0);
                for (auto f : m.vf_range(r)) n += m.calc_face_normal(f);
                if (!(n.norm() > 0)) continue;
                n.normalize();
                Vec3 target = on + across * (half / d);
                target -= n * ((target - q) | n);
                slide(r, target);
                if (m.point(r) != q) from.emplace(r.idx(), q);
            }
        for (VertexHandle r : base) {
            const auto it = from.find(r.idx());
            if (it == from.end()) continue;
            m_fold.evened.push_back(uint32_t(r.idx()));
            m_fold.evenedFrom.push_back(it->second);
        }
    }

    void computeLift(const Vec3* viewer) {
        const size_t n = m_chain.size();
        if (n < 3)
            throw InvalidInputError(
                "the stroke is too short for a fold: draw it across at least three mesh vertices");
        m_fold.id = m_id;
        m_fold.closed = m_closed;
        m_fold.convex = p.convex;
        m_fold.height = m_height;
        m_fold.width = p.width;
        m_fold.profile = p.profile;
        for (VertexHandle v : m_chain) {
            m_fold.chain.push_back(uint32_t(v.idx()));
            m_fold.origins.push_back(m.point(v));
            m_fold.original.push_back(m_baseline->points[size_t(v.idx())]);
        }
        // Normals: area-weighted face normals, then smoothed along the chain.
        std::vector<Vec3> normals(n);
        for (size_t i = 0; i < n; ++i) {
            Vec3 sum(0, 0, 0);
            for (auto f : m.vf_range(m_chain[i])) {
                std::array<Vec3, 3> c;
                int k = 0;
                for (auto w : m.fv_range(f)) c[size_t(k++)] = m.point(w);
                sum += (c[1] - c[0]) % (c[2] - c[0]);
            }
            normals[i] = sum.norm() > 0 ? sum.normalized() : Vec3(0, 0, 1);
        }
        bool flip = p.flipNormal;
        if (viewer) {
            size_t away = 0;
            for (size_t i = 0; i < n; ++i)
                if ((normals[i] | (*viewer - m_fold.origins[i])) < 0) ++away;
            flip = 2 * away > n;
        }
        m_fold.flipNormal = flip;
        for (int pass = 0; pass < 2; ++pass) {
            std::vector<Vec3> next(n);
            for (size_t i = 0; i < n; ++i) {
                const bool hasPrev = m_closed || i > 0, hasNext = m_closed || i + 1 < n;
                Vec3 s = 2 * normals[i];
                if (hasPrev) s += normals[(i + n - 1) % n];
                if (hasNext) s += normals[(i + 1) % n];
                next[i] = s.norm() > 0 ? s.normalized() : normals[i];
            }
            normals = std::move(next);
        }
        for (auto& nv : normals) m_fold.normals.push_back(flip ? -nv : nv);
        // Weights: a smooth taper over about a fold width at each open end.
        std::vector<double> s(n, 0.0);
        for (size_t i = 1; i < n; ++i)
            s[i] = s[i - 1] + (m_fold.origins[i] - m_fold.origins[i - 1]).norm();
        const double S = s.back();
        const double width = p.width > 0 ? p.width : 2 * m_localL;
        const double taper = std::min(0.5 * S, std::max(1.5 * width, 2 * m_localL));
        for (size_t i = 0; i < n; ++i)
            m_fold.weights.push_back(m_closed ? 1.0 : smoothstep(std::min(s[i], S - s[i]) / taper));
        if (std::none_of(m_fold.weights.begin(), m_fold.weights.end(),
                         [](double w) { return w > 1e-6; }))
            throw InvalidInputError(
                "the stroke is too short for a fold: draw it across at least three mesh vertices");
    }

    void retriangulate() {
        MeshSnapshot s = takeSnapshot(m);
        const size_t nv = s.points.size();
        std::vector<int> lifted(nv, -1);
        for (size_t i = 0; i < m_fold.chain.size(); ++i)
            if (m_fold.weights[i] > 1e-6) lifted[m_fold.chain[i]] = int(i);
        const size_t nc = p.profile.controls.size();

        // Spokes: one per (lifted vertex, unlifted neighbour) edge, with nc new vertices each.
        std::unordered_map<uint64_t, uint32_t> spokeOf;  // (chain index, ring) -> spoke
        for (size_t i = 0; i < m_fold.chain.size(); ++i) {
            if (m_fold.weights[i] <= 1e-6) continue;
            const VertexHandle vi(int(m_fold.chain[i]));
            for (auto vj : m.vv_range(vi)) {
                if (lifted[size_t(vj.idx())] >= 0) continue;
                FoldSpoke sp;
                sp.chainIndex = uint32_t(i);
                sp.ring = uint32_t(vj.idx());
                for (size_t k = 0; k < nc; ++k) {
                    const double t = double(k + 1) / double(nc + 1);
                    sp.points.push_back(uint32_t(s.points.size()));
                    s.points.push_back(m.point(vi));
                    s.rest.push_back(s.rest[size_t(vi.idx())] * (1 - t) +
                                     s.rest[size_t(vj.idx())] * t);
                    s.pinned.push_back(0);
                    s.fold.push_back(m_id);
                }
                spokeOf[edgeKey(uint32_t(vi.idx()), uint32_t(vj.idx()))] =
                    uint32_t(m_fold.spokes.size());
                m_fold.spokes.push_back(std::move(sp));
            }
        }
        for (uint32_t v : m_fold.chain) s.fold[v] = m_id;
        auto spoke = [&](uint32_t a, uint32_t b) -> const std::vector<uint32_t>& {
            return m_fold.spokes[spokeOf.at(edgeKey(uint32_t(a), uint32_t(b)))].points;
        };

        std::vector<Tri> faces;
        faces.reserve(s.faces.size() + m_fold.spokes.size() * (2 * nc + 2));
        for (const Tri& t : s.faces) {
            const int count = (lifted[t[0]] >= 0) + (lifted[t[1]] >= 0) + (lifted[t[2]] >= 0);
            if (count == 0 || count == 3 || nc == 0) {
                faces.push_back(t);
                continue;
            }
            if (count == 1) {
                int r = 0;
                while (lifted[t[size_t(r)]] < 0) ++r;
                const uint32_t i = t[size_t(r)], j1 = t[size_t((r + 1) % 3)],
                               j2 = t[size_t((r + 2) % 3)];
                const auto& a = spoke(i, j1);
                const auto& b = spoke(i, j2);
                faces.push_back({i, a[0], b[0]});
                for (size_t k = 0; k + 1 < nc; ++k) {
                    faces.push_back({a[k], a[k + 1], b[k + 1]});
                    faces.push_back({a[k], b[k + 1], b[k]});
                }
                faces.push_back({a[nc - 1], j1, j2});
                faces.push_back({a[nc - 1], j2, b[nc - 1]});
            } else {
                int r = 0;
                while (lifted[t[size_t(r)]] >= 0) ++r;  // the unlifted corner
                const uint32_t j = t[size_t(r)], i1 = t[size_t((r + 1) % 3)],
                               i2 = t[size_t((r + 2) % 3)];
                const auto& a = spoke(i1, j);
                const auto& b = spoke(i2, j);
                faces.push_back({i1, i2, b[0]});
                faces.push_back({i1, b[0], a[0]});
                for (size_t k = 0; k + 1 < nc; ++k) {
                    faces.push_back({a[k], b[k], b[k + 1]});
                    faces.push_back({a[k], b[k + 1], a[k + 1]});
                }
                faces.push_back({a[nc - 1], b[nc - 1], j});
            }
        }
        s.faces = std::move(faces);

        placeFold(m_fold, s.points);
        // The faces the fold replaced and added, against the mesh before the chain was made. Only
        // faces around vertices the chain, a flip or a new vertex touched can differ.
        auto nearChange = [&](const std::vector<Tri>& faces) {
            std::vector<Tri> out;
            for (const Tri& t : faces)
                for (uint32_t v : t)
                    if (v >= nv || m_touched.count(v)) {
                        out.push_back(t);
                        break;
                    }
            return sortedCanonical(out);
        };
        const auto before = nearChange(m_baseline->faces), after = nearChange(s.faces);
        std::set_difference(before.begin(), before.end(), after.begin(), after.end(),
                            std::back_inserter(m_fold.replacedFaces));
        std::set_difference(after.begin(), after.end(), before.begin(), before.end(),
                            std::back_inserter(m_fold.addedFaces));
        restoreSnapshot(m, s);

        std::unordered_set<uint32_t> touched(m_fold.chain.begin(), m_fold.chain.end());
        for (const Tri& t : m_fold.replacedFaces) touched.insert(t.begin(), t.end());
        for (const Tri& t : m_fold.addedFaces) touched.insert(t.begin(), t.end());
        bakeOverlapping(m_folds, touched, &m_report.baked);
        m_report.chainVertices = m_fold.chain.size();
        m_report.liftedVertices = size_t(std::count_if(m_fold.weights.begin(), m_fold.weights.end(),
                                                       [](double w) { return w > 1e-6; }));
        m_report.addedVertices = s.points.size() - nv;
        m_report.addedFaces = m_fold.addedFaces.size();
        m_report.removedFaces = m_fold.replacedFaces.size();
        m_report.measuredHeight = measuredFoldHeight(m_fold, s.points);
        m_folds.push_back(std::move(m_fold));
    }

    ClothMesh& m;
    std::vector<Fold>& m_folds;
    const FoldParams& p;
    int32_t m_id;
    double m_height = 0, m_localL = 0;
    MeshSnapshot m_ownBaseline;
    const MeshSnapshot* m_baseline = nullptr;  // the mesh before the chain was made
    std::vector<VertexHandle> m_chain;
    std::unordered_set<uint64_t> m_chainEdges;
    std::unordered_set<uint32_t>
        m_touched;  // vertices whose faces the chain making may have changed
    bool m_closed = false, m_gap = false;
    Fold m_fold;
    FoldReport m_report;
};

}  // namespace

double defaultFoldHeight(const ClothMesh& mesh) {
    return 0.012 * diagonal(mesh);
}
double defaultFoldWidth(const ClothMesh& mesh) {
    return 0.025 * diagonal(mesh);
}

FoldProfile profilePreset(const std::string& name, int controls) {
    if (controls < 1 || controls > 8)
        throw InvalidInputError("a fold profile has 1 to 8 control points");
    FoldProfile p;
    p.preset = name;
    p.controls.clear();
    for (int k = 1; k <= controls; ++k) {
        const double t =
            double(k) / double(controls + 1);  // along the base, from the lifted vertex
        double r1;
        if (name == "triangle")
            r1 = 1 - t;
        else if (name == "round")
            r1 = 1 - t * t;
        else if (name == "slim")
            r1 = (1 - t) * (1 - t);
        else
            throw InvalidInputError("unknown fold profile '" + name + "' (triangle, round, slim)");
        p.controls.push_back({r1, t});
    }
    return p;
}

FoldProfile parseProfile(const std::string& text) {
    if (text == "triangle" || text == "round" || text == "slim") return profilePreset(text, 2);
    FoldProfile p;
    p.preset = "custom";
    p.controls.clear();
    size_t pos = 0;
    while (pos <= text.size()) {
        const size_t end = std::min(text.find(',', pos), text.size());
        const std::string item = text.substr(pos, end - pos);
        const size_t colon = item.find(':');
        if (colon == std::string::npos)
            throw InvalidInputError("profile '" + text +
                                    "': expected triangle, round, slim or r1:r2,r1:r2,...");
        try {
            size_t used1 = 0, used2 = 0;
            const double r1 = std::stod(item.substr(0, colon), &used1);
            const double r2 = std::stod(item.substr(colon + 1), &used2);
            if (used1 != colon || used2 != item.size() - colon - 1)
                throw std::invalid_argument("trailing");
            p.controls.push_back({r1, r2});
        } catch (const std::logic_error&) {
            throw InvalidInputError("profile '" + text + "': '" + item + "' is not r1:r2");
        }
        pos = end + 1;
    }
    validateProfile(p);
    return p;
}

void validateProfile(const FoldProfile& profile) {
    const auto& c = profile.controls;
    if (c.empty() || c.size() > 8)
        throw InvalidInputError("a fold profile has 1 to 8 control points");
    double last = 0;
    for (size_t k = 0; k < c.size(); ++k) {
        if (!std::isfinite(c[k][0]) || !std::isfinite(c[k][1]))
            throw InvalidInputError("fold profile point " + std::to_string(k + 1) +
                                    " is not finite");
        if (c[k][0] < -1 || c[k][0] > 3)
            throw InvalidInputError("fold profile point " + std::to_string(k + 1) +
                                    ": r1 must lie in [-1, 3]");
        if (!(c[k][1] > last && c[k][1] < 1))
            throw InvalidInputError("fold profile point " + std::to_string(k + 1) +
                                    ": r2 must increase from point to point inside (0, 1)");
        last = c[k][1];
    }
}

void placeFold(const Fold& f, std::vector<Vec3>& P) {
    const double sign = f.convex ? 1.0 : -1.0;
    for (size_t i = 0; i < f.chain.size(); ++i)
        P[f.chain[i]] = f.origins[i] + (sign * f.height * f.weights[i]) * f.normals[i];
    for (const FoldSpoke& s : f.spokes) {
        const Vec3 o = f.origins[s.chainIndex];
        const Vec3 lift = P[f.chain[s.chainIndex]] - o, base = P[s.ring] - o;
        for (size_t k = 0; k < s.points.size(); ++k) {
            const auto& r = f.profile.controls[k];
            P[s.points[k]] = o + r[0] * lift + r[1] * base;
        }
    }
}

double measuredFoldHeight(const Fold& f, const std::vector<Vec3>& P) {
    double h = 0;
    for (size_t i = 0; i < f.chain.size(); ++i)
        h = std::max(h, std::abs((P[f.chain[i]] - f.origins[i]) | f.normals[i]));
    return h;
}

void bakeFold(Fold& f) {
    f.baked = true;
    f.chain.clear();
    f.weights.clear();
    f.origins.clear();
    f.normals.clear();
    f.original.clear();
    f.spokes.clear();
    f.evened.clear();
    f.evenedFrom.clear();
    f.replacedFaces.clear();
    f.addedFaces.clear();
}

void remapFolds(std::vector<Fold>& folds, const std::vector<int>& oldToNew) {
    for (Fold& f : folds) {
        if (!f.editable()) continue;
        bool lost = false;
        auto map = [&](uint32_t& v) {
            if (v >= oldToNew.size() || oldToNew[v] < 0)
                lost = true;
            else
                v = uint32_t(oldToNew[v]);
        };
        for (auto& v : f.chain) map(v);
        for (auto& s : f.spokes) {
            map(s.ring);
            for (auto& v : s.points) map(v);
        }
        for (auto& v : f.evened) map(v);
        for (auto& t : f.replacedFaces)
            for (auto& v : t) map(v);
        for (auto& t : f.addedFaces) {
            for (auto& v : t) map(v);
            t = canonical(t);
        }
        for (auto& t : f.replacedFaces) t = canonical(t);
        if (lost) bakeFold(f);
    }
}

FoldReport buildFold(ClothMesh& mesh, std::vector<Fold>& folds, const std::vector<Vec3>& stroke,
                     const FoldParams& params, int32_t id, const Vec3* viewer,
                     const TriangleBvh* bvh) {
    // The mesh is edited in place (chain flips, then the rebuild); a refusal puts it back from
    // this snapshot, bit for bit, which is cheaper than working on a copy every time.
    const MeshSnapshot original = takeSnapshot(mesh);
    std::vector<Fold> workFolds = folds;
    FoldReport report;
    try {
        Builder b(mesh, workFolds, params, id);
        report = b.run(stroke, viewer, bvh, original);
    } catch (...) {
        restoreSnapshot(mesh, original);
        throw;
    }
    workFolds.back().stroke = stroke;
    folds = std::move(workFolds);
    return report;
}

void removeFold(ClothMesh& mesh, std::vector<Fold>& folds, int32_t id) {
    auto it = std::find_if(folds.begin(), folds.end(), [&](const Fold& f) { return f.id == id; });
    if (it == folds.end()) throw InvalidInputError("there is no fold " + std::to_string(id));
    if (!it->editable()) {
        folds.erase(it);
        return;
    }
    const Fold fold = *it;
    MeshSnapshot s = takeSnapshot(mesh);
    const size_t nv = s.points.size();
    auto inRange = [&](uint32_t v) { return v < nv; };
    for (const Tri& t : fold.addedFaces)
        if (!std::all_of(t.begin(), t.end(), inRange))
            throw TopologyError("fold " + std::to_string(id) +
                                " refers to vertices the mesh no longer has");

    // Faces: drop the added ones, put the replaced ones back.
    const auto added = sortedCanonical(fold.addedFaces);
    std::vector<Tri> faces;
    faces.reserve(s.faces.size());
    size_t dropped = 0;
    for (const Tri& t : s.faces) {
        if (std::binary_search(added.begin(), added.end(), canonical(t))) {
            ++dropped;
            continue;
        }
        faces.push_back(t);
    }
    if (dropped != added.size())
        throw TopologyError("fold " + std::to_string(id) +
                            " was changed by another edit and cannot be removed");
    faces.insert(faces.end(), fold.replacedFaces.begin(), fold.replacedFaces.end());
    for (size_t i = 0; i < fold.chain.size(); ++i) {
        s.points[fold.chain[i]] = fold.original[i];
        if (s.fold[fold.chain[i]] == id) s.fold[fold.chain[i]] = kNoFold;
    }
    for (size_t i = 0; i < fold.evened.size(); ++i) s.points[fold.evened[i]] = fold.evenedFrom[i];
    // Vertices: drop the intermediate ones and renumber the rest.
    std::vector<char> drop(nv, 0);
    for (const FoldSpoke& sp : fold.spokes)
        for (uint32_t v : sp.points) drop[v] = 1;
    std::vector<int> oldToNew;
    MeshSnapshot out = keepVertices(s, drop, oldToNew);
    out.faces.reserve(faces.size());
    for (const Tri& t : faces) {
        Tri r;
        for (int k = 0; k < 3; ++k) {
            const int n = oldToNew[t[size_t(k)]];
            if (n < 0)
                throw TopologyError("fold " + std::to_string(id) +
                                    " shares vertices with another edit");
            r[size_t(k)] = uint32_t(n);
        }
        out.faces.push_back(r);
    }
    ClothMesh rebuilt;
    restoreSnapshot(rebuilt, out);
    std::vector<Fold> rest;
    for (const Fold& f : folds)
        if (f.id != id) rest.push_back(f);
    remapFolds(rest, oldToNew);
    mesh = std::move(rebuilt);
    folds = std::move(rest);
}

FoldReport rebuildFold(ClothMesh& mesh, std::vector<Fold>& folds, int32_t id,
                       const FoldParams& params) {
    auto it = std::find_if(folds.begin(), folds.end(), [&](const Fold& f) { return f.id == id; });
    if (it == folds.end()) throw InvalidInputError("there is no fold " + std::to_string(id));
    if (!it->editable())
        throw InvalidInputError("fold " + std::to_string(id) + " is baked and cannot be rebuilt");
    const std::vector<Vec3> stroke = it->stroke;
    FoldParams fp = params;
    fp.flipNormal = it->flipNormal;
    ClothMesh work = mesh;
    std::vector<Fold> workFolds = folds;
    removeFold(work, workFolds, id);
    FoldReport report = buildFold(work, workFolds, stroke, fp, id, nullptr);
    // Keep the fold's place in the list.
    const auto pos =
        std::find_if(folds.begin(), folds.end(), [&](const Fold& f) { return f.id == id; }) -
        folds.begin();
    std::rotate(workFolds.begin() + pos, workFolds.end() - 1, workFolds.end());
    mesh = std::move(work);
    folds = std::move(workFolds);
    return report;
}

}  // namespace drapery
