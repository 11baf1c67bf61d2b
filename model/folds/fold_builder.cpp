#include "folds/fold_builder.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "errors.h"
#include "geometry/intersections.h"
#include "geometry/mesh_quality.h"
#include "geometry/remeshing.h"

namespace drapery {

namespace {
// placeWithoutCrossing: halvings of the height's share (to 0.4% of the height), and the least
// share of the asked height a fold may be lowered to before it is refused.
constexpr int kHeightHalvings = 8;
constexpr double kLeastHeightShare = 0.05;
}  // namespace

namespace {

// A slide (see Builder::slide) may not leave a face with a smallest angle under 5° (this is its
// sine²) unless it already had one: repeated slides each allowed a face a quarter of its area
// and squeezed triangles beside the fold to 0.65°.
constexpr double kSlideFloorSin2 = 0.007596123493895969;  // sin²(5°)
// The band is refined when the mesh under the stroke is coarser than this many times the fold's
// own edge length (a little slack, so a mesh that is nearly fine enough is left as it is).
constexpr double kRefineSlack = 1.2;
// How fast the refinement's edge length grows away from the fold (per unit of distance): 0.4
// keeps neighbouring triangles within about a third of each other's size.
constexpr double kGrading = 0.4;
// The finest the band is refined to, relative to the mesh under the stroke (64 times the faces).
constexpr double kMaxRefinement = 8.0;

double diagonal(const ClothMesh& mesh) {
    if (mesh.n_vertices() == 0) return 0;
    Vec3 lo = mesh.point(VertexHandle(0)), hi = lo;
    for (auto v : mesh.vertices()) {
        lo.minimize(mesh.point(v));
        hi.maximize(mesh.point(v));
    }
    return (hi - lo).norm();
}

double smoothstep(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3 - 2 * x);
}

double polylineLength(const std::vector<Vec3>& line) {
    double s = 0;
    for (size_t i = 1; i < line.size(); ++i) s += (line[i] - line[i - 1]).norm();
    return s;
}

// The nearest point of a polyline: its segment, the parameter on it and the distance.
struct LinePoint {
    size_t segment = 0;
    double t = 0, distance = std::numeric_limits<double>::infinity();
};

LinePoint nearestOnSegments(const std::vector<Vec3>& line, const Vec3& p, size_t first,
                            size_t last) {
    LinePoint best;
    if (line.size() == 1) {
        best.distance = (p - line[0]).norm();
        return best;
    }
    last = std::min(last, line.size() - 1);
    for (size_t i = first; i < last; ++i) {
        const double t = closestOnSegment(p, line[i], line[i + 1]);
        const double d = (line[i] + t * (line[i + 1] - line[i]) - p).sqrnorm();
        if (d < best.distance) {
            best.distance = d;
            best.segment = i;
            best.t = t;
        }
    }
    best.distance = std::sqrt(best.distance);
    return best;
}

// The nearest point, searched from a segment hint outward: a window around it, widened while the
// best lies on the window's edge (a vertex's nearest segment is its neighbour's, give or take a
// few, as the band is walked from the ridge).
LinePoint nearestNear(const std::vector<Vec3>& line, const Vec3& p, size_t hint) {
    constexpr size_t kWindow = 8;
    const size_t segments = line.size() > 1 ? line.size() - 1 : 1;
    size_t lo = hint > kWindow ? hint - kWindow : 0, hi = std::min(segments, hint + kWindow + 1);
    LinePoint best = nearestOnSegments(line, p, lo, hi);
    while (true) {
        const bool atLo = best.segment == lo && lo > 0,
                   atHi = best.segment + 1 == hi && hi < segments;
        if (!atLo && !atHi) return best;
        lo = atLo ? (lo > kWindow ? lo - kWindow : 0) : lo;
        hi = atHi ? std::min(segments, hi + kWindow) : hi;
        best = nearestOnSegments(line, p, lo, hi);
    }
}

// Distances to a polyline up to a radius, through a hash grid of its segments (cell = radius):
// the refinement asks for one at every edge midpoint of every pass.
class LineDistance {
public:
    LineDistance(const std::vector<Vec3>& line, double radius) : m_line(line), m_cell(radius) {
        for (size_t i = 0; i + 1 < std::max<size_t>(line.size(), 2); ++i) {
            const Vec3 a = line[i], b = line.size() > 1 ? line[i + 1] : line[i];
            Vec3 lo = a, hi = a;
            lo.minimize(b);
            hi.maximize(b);
            m_boxes.push_back(
                {lo - Vec3(radius, radius, radius), hi + Vec3(radius, radius, radius)});
            const auto l = cellOf(lo), h = cellOf(hi);
            for (int64_t x = l[0]; x <= h[0]; ++x)
                for (int64_t y = l[1]; y <= h[1]; ++y)
                    for (int64_t z = l[2]; z <= h[2]; ++z) m_cells[key({x, y, z})].push_back(i);
        }
    }
    // The distance, or the radius when it is farther.
    double operator()(const Vec3& p) const {
        double best = m_cell * m_cell;
        // A short line is quicker to scan whole than through 27 hash lookups.
        if (m_line.size() <= kScanWhole) {
            for (size_t i = 0; i + 1 < m_line.size(); ++i) {
                const auto& box = m_boxes[i];
                if (p[0] < box[0][0] || p[0] > box[1][0] || p[1] < box[0][1] || p[1] > box[1][1] ||
                    p[2] < box[0][2] || p[2] > box[1][2])
                    continue;  // farther than the radius
                const Vec3 a = m_line[i], b = m_line[i + 1];
                const double t = closestOnSegment(p, a, b);
                best = std::min(best, (a + t * (b - a) - p).sqrnorm());
            }
            return std::sqrt(m_line.size() == 1 ? std::min(best, (m_line[0] - p).sqrnorm()) : best);
        }
        const auto c = cellOf(p);
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    const auto it = m_cells.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
                    if (it == m_cells.end()) continue;
                    for (size_t i : it->second) {
                        const Vec3 a = m_line[i], b = m_line.size() > 1 ? m_line[i + 1] : a;
                        const double t = closestOnSegment(p, a, b);
                        best = std::min(best, (a + t * (b - a) - p).sqrnorm());
                    }
                }
        return std::sqrt(best);
    }

private:
    static constexpr size_t kScanWhole = 64;
    std::array<int64_t, 3> cellOf(const Vec3& p) const {
        return {int64_t(std::floor(p[0] / m_cell)), int64_t(std::floor(p[1] / m_cell)),
                int64_t(std::floor(p[2] / m_cell))};
    }
    static uint64_t key(const std::array<int64_t, 3>& c) {
        return (uint64_t(c[0] & 0x1fffff) << 42) | (uint64_t(c[1] & 0x1fffff) << 21) |
               uint64_t(c[2] & 0x1fffff);
    }
    const std::vector<Vec3>& m_line;
    std::vector<std::array<Vec3, 2>> m_boxes;  // each segment's box grown by the radius
    double m_cell;
    std::unordered_map<uint64_t, std::vector<size_t>> m_cells;
};

// Evenly spaced points along a polyline (h apart at most), with a value carried along each.
void resample(const std::vector<Vec3>& line, const std::vector<double>& values, double h,
              std::vector<Vec3>& out, std::vector<double>& outValues) {
    const double S = polylineLength(line);
    const size_t n = std::max<size_t>(2, size_t(std::ceil(S / h)) + 1);
    out.clear();
    outValues.clear();
    out.reserve(n);
    size_t seg = 0;
    double segStart = 0;
    for (size_t k = 0; k < n; ++k) {
        const double s = S * double(k) / double(n - 1);
        while (seg + 2 < line.size() && segStart + (line[seg + 1] - line[seg]).norm() < s) {
            segStart += (line[seg + 1] - line[seg]).norm();
            ++seg;
        }
        if (line.size() == 1) {
            out.push_back(line[0]);
            outValues.push_back(values[0]);
            continue;
        }
        const double len = (line[seg + 1] - line[seg]).norm();
        const double t = len > 0 ? std::clamp((s - segStart) / len, 0.0, 1.0) : 0.0;
        out.push_back(line[seg] + t * (line[seg + 1] - line[seg]));
        outValues.push_back(values[seg] + t * (values[seg + 1] - values[seg]));
    }
}

bool overlaps(const Fold& f, const std::unordered_set<uint32_t>& touched) {
    return std::any_of(f.band.begin(), f.band.end(), [&](uint32_t v) { return touched.count(v); });
}

void bakeOverlapping(std::vector<Fold>& folds, const std::unordered_set<uint32_t>& touched,
                     std::vector<int32_t>* baked, int32_t by) {
    for (Fold& f : folds) {
        if (!f.editable() || f.id == by || !overlaps(f, touched)) continue;
        bakeFold(f, "fold " + std::to_string(by) + " was drawn over it");
        if (baked) baked->push_back(f.id);
    }
}

class Builder {
public:
    Builder(ClothMesh& mesh, std::vector<Fold>& folds, const FoldParams& params, int32_t id)
        : m(mesh), m_folds(folds), p(params), m_id(id) {}

    FoldReport run(const std::vector<Vec3>& stroke, const Vec3* viewer, const TriangleBvh* given) {
        validate(stroke);
        m_report.id = m_id;
        const size_t verticesBefore = m.n_vertices();
        std::unique_ptr<TriangleBvh> own;
        if (!given) own = std::make_unique<TriangleBvh>(m);
        const TriangleBvh* bvhp = given ? given : own.get();
        std::vector<Vec3> line;
        std::vector<double> pressure;
        projectLine(*bvhp, stroke, line, pressure);
        m_localL = localEdgeLength(*bvhp, line);
        m_width = p.width > 0 ? p.width : 2 * m_localL;
        // At most kMaxRefinement times finer than the mesh (a fold far narrower than one edge
        // gets fewer edges across rather than a mesh of millions of triangles).
        const double fine = std::max(m_width / kFoldEdgesAcross, m_localL / kMaxRefinement);
        if (m_localL > kRefineSlack * fine) {
            refineBand(line, fine);
            own = std::make_unique<TriangleBvh>(m);
            bvhp = own.get();
            projectLine(*bvhp, stroke, line, pressure);
            m_localL = localEdgeLength(*bvhp, line);
        }
        m_report.edgeLength = m_localL;
        const TriangleBvh& bvh = *bvhp;
        const double strokeLength = polylineLength(line);
        if (strokeLength < 1e-12 * std::max(1.0, diagonal(m)))
            throw InvalidInputError(
                "the stroke is a single point; drag across the cloth to draw a fold");
        const bool closed =
            line.size() > 3 && strokeLength > 6 * m_localL &&
            (line.front() - line.back()).norm() < std::max(1.5 * m_localL, 0.05 * strokeLength);
        if (closed) {
            line.push_back(line.front());
            pressure.push_back(pressure.front());
        }
        std::vector<Vec3> samples;
        std::vector<double> samplePressure;
        resample(line, pressure, m_localL / 4, samples, samplePressure);
        buildChain(bvh, samples, closed);
        snapChain(samples);
        relaxBesideChain(bvh);
        if (m_chain.size() < 3)
            throw InvalidInputError(
                "the stroke is too short for a fold: draw it across at least three mesh vertices");
        record(bvh, samples, samplePressure, viewer);
        m_report.addedVertices = m.n_vertices() - verticesBefore;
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
        if (!(p.taper >= 0 && p.taper <= 0.5))
            throw InvalidInputError("the fold taper must lie between 0 and 0.5 of the stroke");
        if (!p.pressure.empty() && p.pressure.size() != stroke.size())
            throw InvalidInputError("the stroke has " + std::to_string(stroke.size()) +
                                    " points but " + std::to_string(p.pressure.size()) +
                                    " pressure values");
        for (double v : p.pressure)
            if (!(v > 0 && v <= 1))
                throw InvalidInputError("pen pressure values must lie in (0, 1]");
        validateProfile(p.profile);
        for (const Fold& f : m_folds)
            if (f.id == m_id) throw std::logic_error("fold id already in use");
        m_height = p.height > 0 ? p.height : defaultFoldHeight(m);
    }

    // The stroke on the surface, without repeated points, with each point's pen pressure.
    void projectLine(const TriangleBvh& bvh, const std::vector<Vec3>& stroke,
                     std::vector<Vec3>& line, std::vector<double>& pressure) const {
        line.clear();
        pressure.clear();
        // A stroke is drawn on the cloth (a screen stroke is cast onto it; a file's points lie
        // on it up to round-off or a small offset): one farther off than a tenth of the cloth's
        // size was drawn for another mesh, and would collapse onto its nearest spot.
        const double reach = 0.1 * diagonal(m);
        for (size_t i = 0; i < stroke.size(); ++i) {
            const Vec3 s = bvh.closest(stroke[i]).point;
            if ((s - stroke[i]).norm() > reach)
                throw InvalidInputError(
                    "the stroke lies off the cloth: its point " + std::to_string(i + 1) + " is " +
                    messageNumber((s - stroke[i]).norm()) + " m from the surface (more than a " +
                    "tenth of the cloth's size); draw the stroke on the cloth");
            if (!line.empty() && !((s - line.back()).norm() > 0)) continue;
            line.push_back(s);
            pressure.push_back(p.pressure.empty() ? 1.0 : p.pressure[i]);
        }
    }

    // Mean edge length of the faces under the stroke.
    double localEdgeLength(const TriangleBvh& bvh, const std::vector<Vec3>& line) const {
        double sum = 0;
        size_t n = 0;
        const size_t step = std::max<size_t>(1, line.size() / 256);
        for (size_t i = 0; i < line.size(); i += step) {
            const auto hit = bvh.closest(line[i]);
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

    // Remeshes the band around the stroke to the fold's own edge length, graded out to the
    // mesh's length, following the vertices through the renumbering so other folds keep valid
    // indices (those in the band are baked: their vertices move).
    void refineBand(const std::vector<Vec3>& line, double fine) {
        const double coarse = m_localL;
        const double inner = 0.5 * m_width + fine;
        const double reach = inner + (coarse - fine) / kGrading + coarse;
        // The line in pieces a third of the reach long is plenty for a sizing field (a stroke
        // bending at a fold's width strays a few hundredths of the reach from such a chord), and
        // keeps each cell of the distance grid to a few segments.
        std::vector<Vec3> sparse;
        std::vector<double> unused, ones(line.size(), 1.0);
        resample(line, ones, std::max(fine, reach / 3), sparse, unused);
        const LineDistance distance(sparse, reach);
        std::vector<char> near(m.n_vertices(), 0);
        for (auto v : m.vertices()) near[size_t(v.idx())] = distance(m.point(v)) < reach;
        std::vector<int> region;
        std::unordered_set<uint32_t> touched;
        for (auto f : m.faces()) {
            bool in = false;
            for (auto v : m.fv_range(f)) in = in || near[size_t(v.idx())];
            if (!in) continue;
            region.push_back(f.idx());
            for (auto v : m.fv_range(f)) touched.insert(uint32_t(v.idx()));
        }
        if (region.empty()) return;
        for (Fold& f : m_folds) {
            if (!f.editable() || !overlaps(f, touched)) continue;
            bakeFold(f, "fold " + std::to_string(m_id) + " refined the cloth under it");
            m_report.baked.push_back(f.id);
        }
        OpenMesh::VPropHandleT<int> tag;
        m.add_property(tag);
        for (auto v : m.vertices()) m.property(tag, v) = v.idx() + 1;  // 0 marks new vertices
        const size_t before = m.n_vertices();
        RemeshParams rp;
        rp.edgeLength = coarse;
        rp.iterations = 4;
        rp.sizing = [&](const Vec3& q) {
            return std::clamp(fine + kGrading * (distance(q) - inner), fine, coarse);
        };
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
        remapFolds(m_folds, oldToNew, "fold " + std::to_string(m_id) + " refined the cloth");
        m_report.refined = true;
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
        if (closed && chain.size() > 2) appendJoined(chain, chain.front());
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
        // The chain runs along the samples: each vertex's nearest segment is found near the
        // last one's (one full search first).
        size_t hint = SIZE_MAX;
        m_chainSegment.assign(m_chain.size(), 0);
        for (size_t i = 0; i < m_chain.size(); ++i) {
            const VertexHandle v = m_chain[i];
            const LinePoint q = hint == SIZE_MAX
                                    ? nearestOnSegments(samples, m.point(v), 0, SIZE_MAX)
                                    : nearestNear(samples, m.point(v), hint);
            hint = m_chainSegment[i] = q.segment;
            if (m.is_boundary(v) || m.pinned(v)) continue;
            const Vec3 target =
                samples[q.segment] +
                q.t * (samples[std::min(q.segment + 1, samples.size() - 1)] - samples[q.segment]);
            if (q.distance > 0.75 * m_localL) continue;
            slide(v, target);
        }
    }

    // The chain's slides squeeze the triangles beside it (down to kSlideFloorSin2); a few rounds
    // of tangential relaxation of the two rings around it, each vertex kept on the surface and
    // moved only as far as slide allows, even them out again.
    void relaxBesideChain(const TriangleBvh& bvh) {
        std::unordered_set<int> chain, ring;
        for (VertexHandle v : m_chain) chain.insert(v.idx());
        std::vector<VertexHandle> front(m_chain.begin(), m_chain.end()), next;
        for (int depth = 0; depth < 2; ++depth) {
            next.clear();
            for (VertexHandle v : front)
                for (auto w : m.vv_range(v))
                    if (!chain.count(w.idx()) && ring.insert(w.idx()).second) next.push_back(w);
            front = next;
        }
        for (int round = 0; round < 3; ++round)
            for (int vi : ring) {
                const VertexHandle v(vi);
                if (m.is_boundary(v) || m.pinned(v)) continue;
                Vec3 c(0, 0, 0);
                int n = 0;
                for (auto w : m.vv_range(v)) {
                    c += m.point(w);
                    ++n;
                }
                if (n == 0) continue;
                slide(v, bvh.closest(c / double(n)).point);
            }
    }

    // Unit normals of the surface at the samples, smoothed along the stroke over about a fold
    // width (so the fold rises in one direction, not the facets' own), and turned toward the
    // viewer when there is one.
    std::vector<Vec3> sampleNormals(const TriangleBvh& bvh, const std::vector<Vec3>& samples,
                                    const Vec3* viewer) {
        const size_t n = samples.size();
        std::vector<Vec3> raw(n);
        const auto& P = bvh.points();
        for (size_t i = 0; i < n; ++i) {
            const auto& t = bvh.triangle(bvh.closest(samples[i]).triangle);
            raw[i] = (P[t[1]] - P[t[0]]) % (P[t[2]] - P[t[0]]);
            if (raw[i].norm() > 0) raw[i].normalize();
        }
        const double spacing = n > 1 ? polylineLength(samples) / double(n - 1) : 1.0;
        const long half = long(std::ceil(0.5 * m_width / std::max(spacing, 1e-300)));
        std::vector<Vec3> normals(n);
        for (size_t i = 0; i < n; ++i) {
            Vec3 s(0, 0, 0);
            for (long k = -half; k <= half; ++k) {
                long j = long(i) + k;
                if (m_closed)
                    j = ((j % long(n - 1)) + long(n - 1)) % long(n - 1);
                else
                    j = std::clamp(j, 0L, long(n) - 1);
                s += raw[size_t(j)];
            }
            normals[i] =
                s.norm() > 0 ? s.normalized() : (raw[i].norm() > 0 ? raw[i] : Vec3(0, 0, 1));
        }
        bool flip = p.flipNormal;
        if (viewer) {
            size_t away = 0;
            for (size_t i = 0; i < n; ++i)
                if ((normals[i] | (*viewer - samples[i])) < 0) ++away;
            flip = 2 * away > n;
        }
        m_flip = flip;
        if (flip)
            for (Vec3& v : normals) v = -v;
        return normals;
    }

    // The band: walked over the surface from the chain, every vertex nearer the stroke than
    // half the width, with its place along and across the stroke and its lift direction.
    void record(const TriangleBvh& bvh, const std::vector<Vec3>& samples,
                const std::vector<double>& pressure, const Vec3* viewer) {
        const std::vector<Vec3> normals = sampleNormals(bvh, samples, viewer);
        std::vector<double> arc(samples.size(), 0.0);
        for (size_t i = 1; i < samples.size(); ++i)
            arc[i] = arc[i - 1] + (samples[i] - samples[i - 1]).norm();
        Fold& f = m_fold;
        f.id = m_id;
        f.closed = m_closed;
        f.convex = p.convex;
        f.height = m_height;
        f.width = m_width;
        f.taper = p.taper;
        f.profile = p.profile;
        f.flipNormal = m_flip;
        f.pressureWidth = p.pressureWidth;
        f.length = arc.back();
        for (VertexHandle v : m_chain) f.chain.push_back(uint32_t(v.idx()));

        const double half = 0.5 * m_width;
        std::vector<int> hint(m.n_vertices(), -1);
        std::queue<VertexHandle> queue;
        for (size_t i = 0; i < m_chain.size(); ++i) {
            hint[size_t(m_chain[i].idx())] = int(m_chainSegment[i]);
            queue.push(m_chain[i]);
        }
        while (!queue.empty()) {
            const VertexHandle v = queue.front();
            queue.pop();
            const Vec3 q = m.point(v);
            const LinePoint at = nearestNear(samples, q, size_t(hint[size_t(v.idx())]));
            if (!(at.distance < half)) continue;
            if (!m.pinned(v)) {
                const size_t j = at.segment, k = std::min(j + 1, samples.size() - 1);
                Vec3 n = normals[j] * (1 - at.t) + normals[k] * at.t;
                n = n.norm() > 0 ? n.normalized() : normals[j];
                f.band.push_back(uint32_t(v.idx()));
                f.origins.push_back(q);
                f.normals.push_back(n);
                f.along.push_back(arc[j] + at.t * (arc[k] - arc[j]));
                f.across.push_back(at.distance);
                const Vec3 off = q - (samples[j] + at.t * (samples[k] - samples[j]));
                f.sides.push_back(at.distance > 0 ? off / at.distance : Vec3(0, 0, 0));
                f.pressure.push_back(pressure[j] + at.t * (pressure[k] - pressure[j]));
            }
            for (auto w : m.vv_range(v)) {
                if (hint[size_t(w.idx())] >= 0) continue;
                hint[size_t(w.idx())] = int(at.segment);
                queue.push(w);
            }
        }
        // Only pen strokes keep their pressure: a mouse's constant 1 needs no record.
        if (std::all_of(f.pressure.begin(), f.pressure.end(), [](double v) { return v == 1.0; }))
            f.pressure.clear();

        std::vector<Vec3> P(m.n_vertices());
        for (auto v : m.vertices()) P[size_t(v.idx())] = m.point(v);
        const double requested = f.height;
        const std::vector<Vec3> before = P;
        if (placeWithoutCrossing(m, f, before, before, P) < 1) m_report.requestedHeight = requested;
        std::unordered_set<uint32_t> touched(f.band.begin(), f.band.end());
        for (uint32_t v : f.band) {
            m.set_point(VertexHandle(int(v)), P[v]);
            m.setFold(VertexHandle(int(v)), m_id);
        }
        bakeOverlapping(m_folds, touched, &m_report.baked, m_id);
        m_report.chainVertices = f.chain.size();
        m_report.bandVertices = f.band.size();
        m_report.measuredHeight = measuredFoldHeight(f, P);
        m_folds.push_back(std::move(m_fold));
    }

    ClothMesh& m;
    std::vector<Fold>& m_folds;
    const FoldParams& p;
    int32_t m_id;
    double m_height = 0, m_localL = 0, m_width = 0;
    std::vector<VertexHandle> m_chain;
    std::vector<size_t> m_chainSegment;  // each chain vertex's nearest segment of the samples
    std::unordered_set<uint64_t> m_chainEdges;
    bool m_closed = false, m_gap = false, m_flip = false;
    Fold m_fold;
    FoldReport m_report;
};

// Fritsch and Carlson's slopes for a monotone cubic at an interior knot: zero at a local extremum,
// else a weighted harmonic mean of the two secants.
double interiorSlope(double h0, double h1, double d0, double d1) {
    if (d0 * d1 <= 0) return 0;
    const double w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
    return (w1 + w2) / (w1 / d0 + w2 / d1);
}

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

ProfileCurve::ProfileCurve(const FoldProfile& profile) {
    m_x.push_back(0);
    m_y.push_back(1);
    for (const auto& c : profile.controls) {
        m_x.push_back(c[1]);
        m_y.push_back(c[0]);
    }
    m_x.push_back(1);
    m_y.push_back(0);
    const size_t n = m_x.size();
    std::vector<double> h(n - 1), d(n - 1);
    for (size_t i = 0; i + 1 < n; ++i) {
        h[i] = m_x[i + 1] - m_x[i];
        d[i] = (m_y[i + 1] - m_y[i]) / h[i];
    }
    m_slope.assign(n, 0.0);
    for (size_t i = 1; i + 1 < n; ++i) m_slope[i] = interiorSlope(h[i - 1], h[i], d[i - 1], d[i]);
    // At the ridge the three-point end slope, kept from overshooting (Moler, "Numerical
    // Computing with MATLAB", pchip): a straight first span stays straight, a flat one gives a
    // round crest. At the base, flat.
    if (n > 2) {
        double s = ((2 * h[0] + h[1]) * d[0] - h[0] * d[1]) / (h[0] + h[1]);
        if (s * d[0] <= 0)
            s = 0;
        else if (d[0] * d[1] <= 0 && std::abs(s) > std::abs(3 * d[0]))
            s = 3 * d[0];
        m_slope[0] = s;
    } else {
        m_slope[0] = d[0];
    }
    m_slope[n - 1] = 0;
}

double ProfileCurve::operator()(double t) const {
    if (!(t >= 0)) t = 0;
    if (t >= 1) return 0;
    size_t k = 0;
    while (k + 2 < m_x.size() && t > m_x[k + 1]) ++k;
    const double h = m_x[k + 1] - m_x[k], s = (t - m_x[k]) / h, s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * m_y[k] + (s3 - 2 * s2 + s) * h * m_slope[k] +
           (-2 * s3 + 3 * s2) * m_y[k + 1] + (s3 - s2) * h * m_slope[k + 1];
}

double foldTaper(const Fold& f, double s) {
    if (f.closed || !(f.taper > 0) || !(f.length > 0)) return 1.0;
    return smoothstep(std::min(s, f.length - s) / (f.taper * f.length));
}

namespace {

// Where the cloth at a share u of the half-width lands when it is gathered over the profile
// scaled to `aspect` (height over half-width): the x whose arc length along the profile, from the
// ridge, is u of the whole. A table over aspects and x, built once per placement.
class GatherTable {
public:
    GatherTable(const ProfileCurve& curve, double maxAspect) : m_max(std::max(maxAspect, 1e-9)) {
        std::array<double, kX + 1> y;
        for (int k = 0; k <= kX; ++k) y[size_t(k)] = curve(double(k) / kX);
        for (int j = 0; j <= kA; ++j) {
            const double a = m_max * j / kA;
            auto& row = m_share[size_t(j)];
            row[0] = 0;
            for (int k = 1; k <= kX; ++k) {
                const double dy = a * (y[size_t(k)] - y[size_t(k - 1)]);
                row[size_t(k)] = row[size_t(k - 1)] + std::sqrt(1.0 / (kX * kX) + dy * dy);
            }
            for (double& v : row) v /= row[kX];
        }
    }
    double operator()(double u, double aspect) const {
        const double ja = std::clamp(aspect / m_max, 0.0, 1.0) * kA;
        const int j = std::min(int(ja), kA - 1);
        const double w = ja - j;
        return (1 - w) * invert(m_share[size_t(j)], u) + w * invert(m_share[size_t(j + 1)], u);
    }

private:
    static constexpr int kA = 32, kX = 64;
    static double invert(const std::array<double, kX + 1>& row, double u) {
        const auto it = std::lower_bound(row.begin(), row.end(), u);
        if (it == row.begin()) return 0;
        if (it == row.end()) return 1;
        const size_t k = size_t(it - row.begin());
        const double span = row[k] - row[k - 1];
        return (double(k - 1) + (span > 0 ? (u - row[k - 1]) / span : 0)) / kX;
    }
    double m_max;
    std::array<std::array<double, kX + 1>, kA + 1> m_share{};
};

}  // namespace

double placeWithoutCrossing(const ClothMesh& mesh, Fold& fold, const std::vector<Vec3>& before,
                            const std::vector<Vec3>& reference, std::vector<Vec3>& after) {
    const double height = fold.height;
    std::vector<Vec3> placed = reference;
    auto place = [&](double share) {
        fold.height = share * height;
        placeFold(fold, placed);
        after = before;
        for (uint32_t v : fold.band) after[v] = before[v] + (placed[v] - reference[v]);
        return !makesNewCrossing(mesh, after);
    };
    if (place(1.0)) return 1.0;
    double free = 0, blocked = 1;
    for (int i = 0; i < kHeightHalvings; ++i) {
        const double mid = 0.5 * (free + blocked);
        (place(mid) ? free : blocked) = mid;
    }
    const bool ok = place(free);
    if (!ok || free < kLeastHeightShare) {
        fold.height = height;
        throw InvalidInputError(
            "the fold would pass through the cloth next to it (another layer closer than its "
            "height); lower it or sketch it further from the other layer");
    }
    return free;
}

void placeFold(const Fold& f, std::vector<Vec3>& P) {
    const double sign = f.convex ? 1.0 : -1.0;
    const ProfileCurve curve(f.profile);
    const bool pen = f.pressure.size() == f.band.size();
    const bool gather = f.sides.size() == f.band.size();
    auto halfWidth = [&](double rise, double pressure) {
        // The width narrows with the height toward a tapered end, a little later (the 3/4 power
        // keeps its slope continuous where it reaches zero), so the tip stays a fold, not a cone.
        return 0.5 * f.width * std::pow(rise, 0.75) * (f.pressureWidth ? pressure : 1);
    };
    // The steepest the profile is scaled anywhere along the fold, for the gathering table.
    double maxAspect = 0;
    for (size_t i = 0; i < f.band.size(); ++i) {
        const double rise = foldTaper(f, f.along[i]), pressure = pen ? f.pressure[i] : 1.0;
        const double half = halfWidth(rise, pressure);
        if (half > 0) maxAspect = std::max(maxAspect, f.height * rise * pressure / half);
    }
    const GatherTable table(curve, maxAspect);
    for (size_t i = 0; i < f.band.size(); ++i) {
        const double rise = foldTaper(f, f.along[i]), pressure = pen ? f.pressure[i] : 1.0;
        const double half = halfWidth(rise, pressure), lift = f.height * rise * pressure;
        if (!(half > 0) || f.across[i] >= half) {
            P[f.band[i]] = f.origins[i];
            continue;
        }
        // Gathered, not stretched: the band's cloth is spread evenly along the cross-section
        // (it slides toward the ridge in its own plane), so the flanks are not made of a few
        // long, thin triangles while the ridge keeps short ones.
        const double x = gather ? half * table(f.across[i] / half, lift / half) : f.across[i];
        const Vec3 side = gather ? f.sides[i] : Vec3(0, 0, 0);
        P[f.band[i]] = f.origins[i] + (x - f.across[i]) * side +
                       (sign * lift * curve(x / half)) * f.normals[i];
    }
}

double measuredFoldHeight(const Fold& f, const std::vector<Vec3>& P) {
    double h = 0;
    for (size_t i = 0; i < f.band.size(); ++i)
        h = std::max(h, std::abs((P[f.band[i]] - f.origins[i]) | f.normals[i]));
    return h;
}

void keepRecordEntries(Fold& f, const std::function<bool(uint32_t)>& keep) {
    size_t n = 0;
    for (size_t i = 0; i < f.band.size(); ++i) {
        if (!keep(f.band[i])) continue;
        f.band[n] = f.band[i];
        f.origins[n] = f.origins[i];
        f.normals[n] = f.normals[i];
        f.along[n] = f.along[i];
        f.across[n] = f.across[i];
        if (i < f.sides.size()) f.sides[n] = f.sides[i];
        if (i < f.pressure.size()) f.pressure[n] = f.pressure[i];
        ++n;
    }
    f.band.resize(n);
    f.origins.resize(n);
    f.normals.resize(n);
    f.along.resize(n);
    f.across.resize(n);
    f.sides.resize(std::min(n, f.sides.size()));
    f.pressure.resize(std::min(n, f.pressure.size()));
    f.chain.erase(
        std::remove_if(f.chain.begin(), f.chain.end(), [&](uint32_t v) { return !keep(v); }),
        f.chain.end());
}

void bakeFold(Fold& f, const std::string& why) {
    if (!f.baked) f.bakedBy = why;
    f.baked = true;
    keepRecordEntries(f, [](uint32_t) { return false; });
    f.length = 0;
}

void remapFolds(std::vector<Fold>& folds, const std::vector<int>& oldToNew,
                const std::string& why) {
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
        for (auto& v : f.band) map(v);
        if (lost) bakeFold(f, why);
    }
}

void carryFolds(std::vector<Fold>& folds, const ClothMesh& mesh, const std::vector<Vec3>& before,
                const std::vector<Vec3>& after, const std::string& why) {
    for (Fold& f : folds) {
        if (!f.editable()) continue;
        const bool fits = before.size() == after.size() && before.size() == mesh.n_vertices() &&
                          std::all_of(f.band.begin(), f.band.end(),
                                      [&](uint32_t v) { return v < before.size(); });
        if (!fits) {
            bakeFold(f, why);
            continue;
        }
        // Stretches of half a width along the ridge; each is turned by the fit over it and its
        // two neighbours.
        const double bin = std::max(0.5 * f.width, 1e-12);
        const size_t bins = size_t(std::floor(f.length / bin)) + 1;
        std::vector<std::vector<size_t>> members(bins);
        for (size_t i = 0; i < f.band.size(); ++i)
            members[std::min(bins - 1, size_t(std::max(0.0, f.along[i]) / bin))].push_back(i);
        std::vector<Eigen::Matrix3d> turn(bins, Eigen::Matrix3d::Identity());
        for (size_t b = 0; b < bins; ++b) {
            Eigen::Vector3d c0 = Eigen::Vector3d::Zero(), c1 = Eigen::Vector3d::Zero();
            size_t n = 0;
            for (size_t k = b > 0 ? b - 1 : 0; k <= std::min(bins - 1, b + 1); ++k)
                for (size_t i : members[k]) {
                    const Vec3 p = before[f.band[i]], q = after[f.band[i]];
                    c0 += Eigen::Vector3d(p[0], p[1], p[2]);
                    c1 += Eigen::Vector3d(q[0], q[1], q[2]);
                    ++n;
                }
            if (n < 3) continue;
            c0 /= double(n);
            c1 /= double(n);
            Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
            for (size_t k = b > 0 ? b - 1 : 0; k <= std::min(bins - 1, b + 1); ++k)
                for (size_t i : members[k]) {
                    const Vec3 p = before[f.band[i]], q = after[f.band[i]];
                    cov += (Eigen::Vector3d(q[0], q[1], q[2]) - c1) *
                           (Eigen::Vector3d(p[0], p[1], p[2]) - c0).transpose();
                }
            const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov,
                                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
            Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
            if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
            turn[b] = svd.matrixU() * d * svd.matrixV().transpose();
        }
        auto rotate = [](const Eigen::Matrix3d& r, const Vec3& v) {
            const Eigen::Vector3d w = r * Eigen::Vector3d(v[0], v[1], v[2]);
            return Vec3(w[0], w[1], w[2]);
        };
        for (size_t b = 0; b < bins; ++b)
            for (size_t i : members[b]) {
                const uint32_t v = f.band[i];
                const Vec3 offset = before[v] - f.origins[i];
                f.origins[i] = after[v] - rotate(turn[b], offset);
                f.normals[i] = rotate(turn[b], f.normals[i]).normalized();
                if (i < f.sides.size()) f.sides[i] = rotate(turn[b], f.sides[i]);
            }
        // Fair the origins: each moves to the mean of its neighbours' (a neighbour off the band
        // is where the run left it). Jacobi rounds settle slowly, as the square of the band's
        // width in edges: 16 rounds left the draped fold's ridge at 82% of its height after a
        // Delete, 64 at 17%.
        std::unordered_map<uint32_t, size_t> slot;
        for (size_t i = 0; i < f.band.size(); ++i) slot[f.band[i]] = i;
        const int rounds = 8 * int(kFoldEdgesAcross);
        for (int round = 0; round < rounds; ++round) {
            std::vector<Vec3> next = f.origins;
            for (size_t i = 0; i < f.band.size(); ++i) {
                const VertexHandle v(int(f.band[i]));
                if (mesh.is_boundary(v)) continue;
                Vec3 sum(0, 0, 0);
                int n = 0;
                for (auto w : mesh.vv_range(v)) {
                    const auto it = slot.find(uint32_t(w.idx()));
                    sum += it == slot.end() ? after[size_t(w.idx())] : f.origins[it->second];
                    ++n;
                }
                if (n > 0) next[i] = sum / double(n);
            }
            f.origins = std::move(next);
        }
    }
}

FoldParams foldParams(const Fold& f) {
    FoldParams p;
    p.convex = f.convex;
    p.height = f.height;
    p.width = f.width;
    p.taper = f.taper;
    p.profile = f.profile;
    p.flipNormal = f.flipNormal;
    p.pressureWidth = f.pressureWidth;
    p.pressure = f.strokePressure;
    return p;
}

namespace {

// A stroke of more points than this is thinned first (thinStroke).
constexpr size_t kMaxStrokePoints = 5000;

// A stroke of very many points (a file's or a fast pen's: a million took 15 s and 700 MB, most of
// it projecting and recording points far closer together than any edge) keeps a point where it
// lies at least length / kMaxStrokePoints along the stroke from the last one kept, and its last
// point, with their pressures. Strokes up to kMaxStrokePoints, and strokes with a non-finite
// point (refused later, by name), are left as they are.
void thinStroke(std::vector<Vec3>& stroke, std::vector<double>& pressure) {
    if (stroke.size() <= kMaxStrokePoints ||
        !std::all_of(stroke.begin(), stroke.end(), [](const Vec3& q) { return finite(q); }) ||
        (!pressure.empty() && pressure.size() != stroke.size()))
        return;
    const double spacing = polylineLength(stroke) / double(kMaxStrokePoints);
    std::vector<Vec3> points{stroke.front()};
    std::vector<double> weights;
    if (!pressure.empty()) weights.push_back(pressure.front());
    double travelled = 0;
    for (size_t i = 1; i < stroke.size(); ++i) {
        travelled += (stroke[i] - stroke[i - 1]).norm();
        if (travelled < spacing && i + 1 < stroke.size()) continue;
        travelled = 0;
        points.push_back(stroke[i]);
        if (!pressure.empty()) weights.push_back(pressure[i]);
    }
    stroke.swap(points);
    pressure.swap(weights);
}

}  // namespace

FoldReport buildFold(ClothMesh& mesh, std::vector<Fold>& folds, const std::vector<Vec3>& given,
                     const FoldParams& givenParams, int32_t id, const Vec3* viewer,
                     const TriangleBvh* bvh) {
    std::vector<Vec3> stroke = given;
    FoldParams params = givenParams;
    thinStroke(stroke, params.pressure);
    // The mesh is edited in place (the refinement, chain flips and slides, the lift); a refusal
    // puts it back from this snapshot, bit for bit, which is cheaper than working on a copy.
    const MeshSnapshot original = takeSnapshot(mesh);
    std::vector<Fold> workFolds = folds;
    FoldReport report;
    try {
        Builder b(mesh, workFolds, params, id);
        report = b.run(stroke, viewer, bvh);
    } catch (...) {
        restoreSnapshot(mesh, original);
        throw;
    }
    Fold& built = workFolds.back();
    built.stroke = std::move(stroke);
    // The pen's pressure per stroke point stays with the stroke, for a rebuild.
    built.strokePressure = params.pressure;
    folds = std::move(workFolds);
    return report;
}

void removeFold(ClothMesh& mesh, std::vector<Fold>& folds, int32_t id) {
    auto it = std::find_if(folds.begin(), folds.end(), [&](const Fold& f) { return f.id == id; });
    if (it == folds.end()) throw InvalidInputError("there is no fold " + std::to_string(id));
    if (it->editable()) {
        for (uint32_t v : it->band)
            if (v >= mesh.n_vertices())
                throw TopologyError("fold " + std::to_string(id) +
                                    " refers to vertices the mesh no longer has");
        for (size_t i = 0; i < it->band.size(); ++i) {
            const VertexHandle v(int(it->band[i]));
            mesh.set_point(v, it->origins[i]);
            if (mesh.fold(v) == id) mesh.setFold(v, kNoFold);
        }
    }
    folds.erase(it);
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
    fp.pressure = it->strokePressure;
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
