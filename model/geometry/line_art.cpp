#include "line_art.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <tuple>
#include <unordered_map>

#include "errors.h"
#include "geometry/camera.h"
#include "mesh/mesh_stats.h"

namespace drapery {

namespace {

Vec3 faceNormal(const ClothMesh& m, FaceHandle f) {
    auto it = m.cfv_iter(f);
    const Vec3 a = m.point(*it), b = m.point(*++it), c = m.point(*++it);
    return (b - a) % (c - a);
}

Vec3 faceCentroid(const ClothMesh& m, FaceHandle f) {
    Vec3 s(0, 0, 0);
    for (auto v : m.fv_range(f)) s += m.point(v);
    return s / 3.0;
}

// What a camera sees past a surface: the visible runs of a segment, as intervals [t0, t1] of its
// parameter, tested every 2 px of its projection (at the middle of each step). A point counts as
// hidden when the surface lies between it and the camera by more than a small margin (so a
// line on the surface is not hidden by it).
class Sight {
public:
    Sight(const TriangleBvh& occluders, const CameraState& camera, double width, double height)
        : m_bvh(occluders), m_camera(camera), m_width(width), m_height(height) {
        Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
        for (const Vec3& p : occluders.points()) lo.minimize(p), hi.maximize(p);
        m_eps = occluders.points().empty() ? 0 : 2e-3 * (hi - lo).norm();
    }
    bool visible(const Vec3& p) const {
        const Vec3 d = p - m_camera.position;
        const double dist = d.norm();
        if (dist <= m_eps) return false;
        return m_bvh.raycast(m_camera.position, d / dist, 0.0, dist - m_eps).triangle < 0;
    }
    // The segment's projected ends (pixels) are left in ax ... by; nothing when it does not
    // project.
    std::vector<std::array<double, 2>> runs(const LineSegment3& s, double& ax, double& ay,
                                            double& bx, double& by) const {
        std::vector<std::array<double, 2>> out;
        if (!projectToScreen(m_camera, m_width, m_height, s.a, ax, ay) ||
            !projectToScreen(m_camera, m_width, m_height, s.b, bx, by))
            return out;
        const int n = std::max(1, int(std::ceil(std::hypot(bx - ax, by - ay) / 2.0)));
        int runStart = -1;
        const auto close = [&](int endExclusive) {
            if (runStart < 0) return;
            out.push_back({runStart == 0 ? 0.0 : double(runStart) / n,
                           endExclusive == n ? 1.0 : double(endExclusive) / n});
            runStart = -1;
        };
        for (int k = 0; k < n; ++k) {
            if (visible(s.a + (s.b - s.a) * ((k + 0.5) / n))) {
                if (runStart < 0) runStart = k;
            } else {
                close(k);
            }
        }
        close(n);
        return out;
    }

private:
    const TriangleBvh& m_bvh;
    const CameraState& m_camera;
    double m_width, m_height, m_eps = 0;
};

}  // namespace

namespace {

double pathLength(const LinePath& p) {
    double l = 0;
    for (size_t i = 1; i < p.points.size(); ++i)
        l += std::hypot(p.points[i][0] - p.points[i - 1][0], p.points[i][1] - p.points[i - 1][1]);
    return l;
}

// Where a path runs alongside a longer one of its kind, nearer than `reach` and nearly parallel,
// that run is dropped: two silhouettes a pixel or two apart (a fold seen edge-on, where the
// surface turns twice, or an outline passing in front of another) read as one line drawn twice.
// Paths are taken longest first; each is tested every pixel along its length against the
// segments kept so far, through a grid of cells `reach` wide. Uncovered stretches shorter than
// `fill` between covered ones (or at an end) go with them. Crossing lines are not parallel and
// cut nothing.
std::vector<char> dropOverdrawn(std::vector<LinePath>& paths, double reach, double fill) {
    using Point = std::array<double, 2>;
    std::vector<size_t> order(paths.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::vector<double> lengths(paths.size());
    for (size_t i = 0; i < paths.size(); ++i) lengths[i] = pathLength(paths[i]);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return lengths[a] > lengths[b]; });
    struct Segment {
        Point a, b;
        LineKind kind;
    };
    std::vector<Segment> kept;
    std::unordered_multimap<int64_t, size_t> grid;
    const auto cell = [&](int64_t x, int64_t y) { return (x << 32) ^ int64_t(uint32_t(y)); };
    const auto insert = [&](const Point& a, const Point& b, LineKind kind) {
        const double grow = 2 * reach;
        const int64_t x0 = int64_t(std::floor((std::min(a[0], b[0]) - grow) / reach)),
                      x1 = int64_t(std::floor((std::max(a[0], b[0]) + grow) / reach)),
                      y0 = int64_t(std::floor((std::min(a[1], b[1]) - grow) / reach)),
                      y1 = int64_t(std::floor((std::max(a[1], b[1]) + grow) / reach));
        if ((x1 - x0 + 1) * (y1 - y0 + 1) > 100000) return;  // (a segment far off screen)
        for (int64_t x = x0; x <= x1; ++x)
            for (int64_t y = y0; y <= y1; ++y) grid.emplace(cell(x, y), kept.size());
        kept.push_back({a, b, kind});
    };
    // The distance to the nearest kept segment of the kind running alongside (2 × reach at most).
    const auto nearest = [&](const Point& p, const Point& dir, LineKind kind) {
        double best = 2 * reach;
        const auto range = grid.equal_range(
            cell(int64_t(std::floor(p[0] / reach)), int64_t(std::floor(p[1] / reach))));
        for (auto it = range.first; it != range.second; ++it) {
            const Segment& s = kept[it->second];
            if (s.kind != kind) continue;
            const double sx = s.b[0] - s.a[0], sy = s.b[1] - s.a[1], l2 = sx * sx + sy * sy;
            if (!(l2 > 0)) continue;
            if (std::abs(sx * dir[0] + sy * dir[1]) < 0.8 * std::sqrt(l2)) continue;
            const double t =
                std::clamp(((p[0] - s.a[0]) * sx + (p[1] - s.a[1]) * sy) / l2, 0.0, 1.0);
            best = std::min(best, std::hypot(s.a[0] + t * sx - p[0], s.a[1] + t * sy - p[1]));
        }
        return best;
    };
    std::vector<LinePath> out;
    std::vector<char> cut;  // per end of out's paths: whether the run was cut there
    for (const size_t i : order) {
        const LinePath& path = paths[i];
        // Samples a pixel apart (and every vertex of the path), each covered or not.
        struct Sample {
            Point q;
            bool vertex, covered;
        };
        std::vector<Sample> samples;
        for (size_t k = 1; k < path.points.size(); ++k) {
            const Point &a = path.points[k - 1], &b = path.points[k];
            const double l = std::hypot(b[0] - a[0], b[1] - a[1]);
            if (!(l > 0)) continue;
            const Point dir{(b[0] - a[0]) / l, (b[1] - a[1]) / l};
            const int steps = std::max(1, int(std::ceil(l)));
            for (int j = samples.empty() ? 0 : 1; j <= steps; ++j) {
                const double t = double(j) / steps;
                const Point q{a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])};
                // Covered from where it comes within reach until it parts by twice that (the
                // lines' zig-zag along the mesh's edges would cut it into dashes otherwise).
                const double d = nearest(q, dir, path.kind);
                const bool was = !samples.empty() && samples.back().covered;
                samples.push_back({q, j == 0 || j == steps, d < reach || (was && d < 2 * reach)});
            }
        }
        // Short breaks in the cover (where the two lines part by a little more than the reach
        // for a few pixels) and short stubs at the ends are covered too: they would be dashes.
        for (size_t k = 0; k < samples.size();) {
            if (samples[k].covered) {
                ++k;
                continue;
            }
            size_t end = k;
            while (end < samples.size() && !samples[end].covered) ++end;
            const bool between = k > 0 || end < samples.size();
            if (between && double(end - k) < fill)
                for (size_t j = k; j < end; ++j) samples[j].covered = true;
            k = end;
        }
        // The runs left, each from its first sample through the path's vertices to its last.
        for (size_t k = 0; k < samples.size();) {
            if (samples[k].covered) {
                ++k;
                continue;
            }
            LinePath run{{samples[k].q}, path.kind, path.weight};
            const bool cutFront = k > 0;
            size_t j = k + 1;
            for (; j < samples.size() && !samples[j].covered; ++j)
                if (samples[j].vertex || j + 1 == samples.size() || samples[j + 1].covered)
                    run.points.push_back(samples[j].q);
            const bool cutBack = j < samples.size();
            k = j;
            if (run.points.size() < 2) continue;
            for (size_t m = 1; m < run.points.size(); ++m)
                insert(run.points[m - 1], run.points[m], run.kind);
            out.push_back(std::move(run));
            cut.push_back(cutFront);
            cut.push_back(cutBack);
        }
    }
    paths.swap(out);
    return cut;
}

// Pieces of one kind whose ends lie within `reach` joined into one path; where either end is one
// dropOverdrawn cut (cut[end], ends numbered as below), within `cutReach`.
void joinEnds(std::vector<LinePath>& paths, double reach, const std::vector<char>& cut = {},
              double cutReach = 0) {
    const double kJoin = std::max(reach, cutReach);
    auto gap = [](const std::array<double, 2>& a, const std::array<double, 2>& b) {
        return std::hypot(a[0] - b[0], a[1] - b[1]);
    };
    // Candidate joins: pairs of ends (end 2i is path i's first point, 2i + 1 its last) of one
    // kind within reach, through a grid of cells kJoin wide; taken shortest first, each end once,
    // never closing a chain on itself. O(P log P) for P paths.
    const size_t n = paths.size();
    auto endPoint = [&](size_t e) -> const std::array<double, 2>& {
        const auto& pts = paths[e / 2].points;
        return e % 2 ? pts.back() : pts.front();
    };
    std::unordered_multimap<int64_t, size_t> grid;
    auto cell = [kJoin](double x, double y) {
        return (int64_t(std::floor(x / kJoin)) << 32) ^
               int64_t(uint32_t(int64_t(std::floor(y / kJoin))));
    };
    for (size_t e = 0; e < 2 * n; ++e) grid.emplace(cell(endPoint(e)[0], endPoint(e)[1]), e);
    struct Join {
        double gap;
        size_t a, b;
    };
    std::vector<Join> joins;
    for (size_t e = 0; e < 2 * n; ++e) {
        const auto& p = endPoint(e);
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy) {
                const auto range = grid.equal_range(cell(p[0] + dx * kJoin, p[1] + dy * kJoin));
                for (auto it = range.first; it != range.second; ++it) {
                    const size_t f = it->second;
                    if (f <= e || f / 2 == e / 2 || paths[f / 2].kind != paths[e / 2].kind)
                        continue;
                    const double g = gap(p, endPoint(f));
                    const bool wasCut = (e < cut.size() && cut[e]) || (f < cut.size() && cut[f]);
                    if (g < (wasCut ? cutReach : reach)) joins.push_back({g, e, f});
                }
            }
    }
    std::sort(joins.begin(), joins.end(), [](const Join& x, const Join& y) {
        return std::tie(x.gap, x.a, x.b) < std::tie(y.gap, y.a, y.b);
    });
    std::vector<size_t> link(2 * n, SIZE_MAX), chain(n);
    std::iota(chain.begin(), chain.end(), size_t(0));
    auto root = [&](size_t i) {
        while (chain[i] != i) i = chain[i] = chain[chain[i]];
        return i;
    };
    for (const Join& j : joins) {
        if (link[j.a] != SIZE_MAX || link[j.b] != SIZE_MAX) continue;
        const size_t ra = root(j.a / 2), rb = root(j.b / 2);
        if (ra == rb) continue;
        link[j.a] = j.b;
        link[j.b] = j.a;
        chain[std::max(ra, rb)] = std::min(ra, rb);
    }
    // Each chain walked from a free end: through a path, then across its far end's link.
    std::vector<LinePath> chained;
    std::vector<char> done(n, 0);
    for (size_t e = 0; e < 2 * n; ++e) {
        if (done[e / 2] || link[e] != SIZE_MAX) continue;
        LinePath out{{}, paths[e / 2].kind};
        size_t at = e;
        double weighted = 0, total = 0;
        while (at != SIZE_MAX && !done[at / 2]) {
            done[at / 2] = 1;
            const double l = pathLength(paths[at / 2]);
            weighted += paths[at / 2].weight * l, total += l;
            const auto& pts = paths[at / 2].points;
            if (at % 2 == 0)
                out.points.insert(out.points.end(), pts.begin(), pts.end());
            else
                out.points.insert(out.points.end(), pts.rbegin(), pts.rend());
            at = link[at ^ 1];  // the other end of this path, and what it is joined to
        }
        out.weight = total > 0 ? float(weighted / total) : paths[e / 2].weight;
        chained.push_back(std::move(out));
    }
    paths.swap(chained);
}

}  // namespace

void tidyLinePaths(std::vector<LinePath>& paths) {
    constexpr double kJoin = 3.0, kScrap = 4.0, kDoubled = 3.0, kFill = 12.0;
    // Joined first, so that the pieces of one line do not take each other for a second line
    // over it where their ends meet; joined again after, farther where a doubled run was cut
    // off (the line left ends beside the one kept, up to the reach away).
    joinEnds(paths, kJoin);
    const std::vector<char> cut = dropOverdrawn(paths, kDoubled, kFill);
    joinEnds(paths, kJoin, cut, kJoin + kDoubled);
    std::vector<LinePath> kept;
    for (LinePath& p : paths) {
        // (What the user sketched is kept however short; every other kind of line is found
        // longer than a scrap, so a scrap of it is a piece visibility left.)
        const bool sketched = p.kind == LineKind::ConvexRidge || p.kind == LineKind::ConcaveRidge;
        if (!sketched && pathLength(p) < kScrap) continue;
        for (int pass = 0; pass < 2; ++pass) {
            const auto q = p.points;
            for (size_t i = 1; i + 1 < q.size(); ++i)
                for (int c = 0; c < 2; ++c)
                    p.points[i][size_t(c)] =
                        0.5 * q[i][size_t(c)] + 0.25 * (q[i - 1][size_t(c)] + q[i + 1][size_t(c)]);
        }
        kept.push_back(std::move(p));
    }
    paths.swap(kept);
}

LineArtParams lineArtParams(const RenderSettings& render) {
    LineArtParams p;
    p.foldRidges = render.foldLines;
    p.drapeLines = render.drapeLines;
    return p;
}

std::vector<LineSegment3> lineArtSegments(const ClothMesh& mesh, const std::vector<Fold>& folds,
                                          const Vec3& viewer, const LineArtParams& params,
                                          const TriangleBvh* bvh,
                                          const std::vector<CrestLine>* crests) {
    std::vector<LineSegment3> out;
    const size_t nf = mesh.n_faces();
    std::vector<Vec3> normal(nf);
    std::vector<char> front(nf, 0);
    for (auto f : mesh.faces()) {
        normal[size_t(f.idx())] = faceNormal(mesh, f);
        front[size_t(f.idx())] = (normal[size_t(f.idx())] | (viewer - faceCentroid(mesh, f))) > 0;
    }
    const double cosCrease = std::cos(params.creaseAngle * M_PI / 180.0);
    for (auto e : mesh.edges()) {
        const auto h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
        const auto f0 = mesh.face_handle(h0), f1 = mesh.face_handle(h1);
        LineKind kind;
        if (!f0.is_valid() || !f1.is_valid()) {
            if (!params.borders) continue;
            kind = LineKind::Border;
        } else if (front[size_t(f0.idx())] != front[size_t(f1.idx())]) {
            if (!params.silhouettes) continue;
            kind = LineKind::Silhouette;
        } else {
            if (!params.creases) continue;
            const Vec3 &n0 = normal[size_t(f0.idx())], &n1 = normal[size_t(f1.idx())];
            const double l = n0.norm() * n1.norm();
            if (l <= 0 || (n0 | n1) / l > cosCrease) continue;
            kind = LineKind::Crease;
        }
        out.push_back(
            {mesh.point(mesh.from_vertex_handle(h0)), mesh.point(mesh.to_vertex_handle(h0)), kind});
    }
    // The sketched folds' ridges, as drawn (the chain while the fold is editable, the stroke on
    // the surface once it is baked).
    struct SketchedRidge {
        std::vector<Vec3> points;
        bool convex;
        double reach;  // crest points nearer than this are the fold's own ridge
        Vec3 lo, hi;   // its bounding box, grown by reach
    };
    std::vector<SketchedRidge> sketched;
    std::unique_ptr<TriangleBvh> own;
    if (params.foldRidges)
        for (const Fold& f : folds) {
            SketchedRidge r{{}, f.convex, 0.25 * f.width, Vec3(0, 0, 0), Vec3(0, 0, 0)};
            if (f.editable()) {
                for (uint32_t v : f.chain)
                    if (v < mesh.n_vertices()) r.points.push_back(mesh.point(VertexHandle(int(v))));
                if (f.closed && r.points.size() > 2) r.points.push_back(r.points.front());
            } else {
                if (!bvh) {
                    if (!own) own = std::make_unique<TriangleBvh>(mesh);
                    bvh = own.get();
                }
                for (const Vec3& p : f.stroke) {
                    const auto hit = bvh->closest(p);
                    if (hit.triangle >= 0) r.points.push_back(hit.point);
                }
            }
            if (r.points.empty()) continue;
            r.lo = r.hi = r.points.front();
            for (const Vec3& p : r.points) r.lo.minimize(p), r.hi.maximize(p);
            const Vec3 grow(r.reach, r.reach, r.reach);
            r.lo -= grow;
            r.hi += grow;
            sketched.push_back(std::move(r));
        }
    // A sketched fold's ridge is a crest line too; where one is drawn as the fold's own line,
    // the crest line along it is not drawn again beside it.
    const auto alongSketched = [&](const Vec3& p, bool ridge) {
        for (const SketchedRidge& r : sketched) {
            if (r.convex != ridge) continue;
            bool inside = true;
            for (int c = 0; c < 3; ++c) inside = inside && p[c] >= r.lo[c] && p[c] <= r.hi[c];
            if (!inside) continue;
            for (size_t i = 0; i < r.points.size(); ++i) {
                const Vec3& a = r.points[i];
                const Vec3 ab = (i + 1 < r.points.size() ? r.points[i + 1] : a) - a;
                const double l2 = ab.sqrnorm();
                const double t = l2 > 0 ? std::clamp(((p - a) | ab) / l2, 0.0, 1.0) : 0.0;
                if ((a + t * ab - p).norm() < r.reach) return true;
            }
        }
        return false;
    };
    if (params.drapeLines) {
        std::vector<CrestLine> found;
        if (!crests) {
            found = crestLines(mesh);
            crests = &found;
        }
        // Weights: curvature over the median of every crest point's.
        std::vector<double> all;
        for (const CrestLine& c : *crests)
            all.insert(all.end(), c.curvature.begin(), c.curvature.end());
        double median = 0;
        if (!all.empty()) {
            std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
            median = all[all.size() / 2];
        }
        for (const CrestLine& c : *crests)
            for (size_t i = 1; i < c.points.size(); ++i) {
                if (alongSketched(0.5 * (c.points[i - 1] + c.points[i]), c.ridge)) continue;
                const double k =
                    i < c.curvature.size() ? 0.5 * (c.curvature[i - 1] + c.curvature[i]) : median;
                const float w = median > 0 ? float(std::clamp(k / median, 0.5, 2.0)) : 1.0f;
                out.push_back({c.points[i - 1], c.points[i],
                               c.ridge ? LineKind::Ridge : LineKind::Valley, w});
            }
    }
    for (const SketchedRidge& r : sketched) {
        const LineKind kind = r.convex ? LineKind::ConvexRidge : LineKind::ConcaveRidge;
        for (size_t i = 1; i < r.points.size(); ++i)
            out.push_back({r.points[i - 1], r.points[i], kind});
    }
    return out;
}

std::vector<LineSegment3> surfaceOutline(const std::vector<Vec3>& points,
                                         const std::vector<std::array<uint32_t, 3>>& triangles,
                                         const Vec3& viewer, LineKind kind) {
    // Each edge's first triangle side, by its ends; a second side settles it.
    std::unordered_map<uint64_t, std::pair<size_t, bool>> open;
    std::vector<LineSegment3> out;
    const auto facing = [&](const std::array<uint32_t, 3>& t) {
        const Vec3 &a = points[t[0]], &b = points[t[1]], &c = points[t[2]];
        return (((b - a) % (c - a)) | (viewer - a)) > 0;
    };
    for (size_t i = 0; i < triangles.size(); ++i) {
        const auto& t = triangles[i];
        if (t[0] >= points.size() || t[1] >= points.size() || t[2] >= points.size()) continue;
        const bool front = facing(t);
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
            const uint64_t key = uint64_t(std::min(a, b)) << 32 | std::max(a, b);
            const auto found = open.find(key);
            if (found == open.end()) {
                open.emplace(key, std::make_pair(i, front));
                continue;
            }
            if (found->second.second != front) out.push_back({points[a], points[b], kind});
            open.erase(found);
        }
    }
    std::vector<uint64_t> edges;  // open edges, in a fixed order
    for (const auto& entry : open) edges.push_back(entry.first);
    std::sort(edges.begin(), edges.end());
    for (const uint64_t key : edges)
        out.push_back({points[size_t(key >> 32)], points[size_t(key & 0xffffffffu)], kind});
    return out;
}

std::vector<LineSegment3> visibleSegments(const std::vector<LineSegment3>& segments,
                                          const TriangleBvh& occluders, const CameraState& camera,
                                          double width, double height) {
    cameraRay(camera, width, height, width / 2, height / 2);  // validates the camera and viewport
    const Sight sight(occluders, camera, width, height);
    std::vector<LineSegment3> out;
    for (const LineSegment3& s : segments) {
        double ax, ay, bx, by;
        for (const auto& [t0, t1] : sight.runs(s, ax, ay, bx, by))
            out.push_back({s.a + (s.b - s.a) * t0, s.a + (s.b - s.a) * t1, s.kind, s.weight});
    }
    return out;
}

std::vector<LinePath> visibleLineArt(const ClothMesh& mesh, const std::vector<Fold>& folds,
                                     const CameraState& camera, double width, double height,
                                     const LineArtParams& params) {
    cameraRay(camera, width, height, width / 2, height / 2);  // validates the camera and viewport
    std::vector<LinePath> out;
    if (mesh.n_faces() == 0) return out;
    const TriangleBvh bvh(mesh);
    const Sight sight(bvh, camera, width, height);
    // Visible pieces of each segment, then pieces of one kind joined where they meet.
    struct Piece {
        std::array<std::array<double, 2>, 2> ends;
        float weight;
        const std::array<double, 2>& operator[](size_t i) const { return ends[i]; }
    };
    std::map<int, std::vector<Piece>> pieces;
    for (const LineSegment3& s : lineArtSegments(mesh, folds, camera.position, params, &bvh)) {
        double ax, ay, bx, by;
        for (const auto& [t0, t1] : sight.runs(s, ax, ay, bx, by))
            pieces[int(s.kind)].push_back({{{{ax + (bx - ax) * t0, ay + (by - ay) * t0},
                                             {ax + (bx - ax) * t1, ay + (by - ay) * t1}}},
                                           s.weight});
    }
    for (auto& entry : pieces) {
        const int kind = entry.first;
        auto& list = entry.second;  // a plain reference: lambdas may capture it (C++20 bindings not
                                    // in clang 14)
        // Chain at shared endpoints (quantized to 1/64 px).
        auto key = [](const std::array<double, 2>& p) {
            return (int64_t(std::llround(p[0] * 64)) << 32) ^
                   int64_t(uint32_t(std::llround(p[1] * 64)));
        };
        std::unordered_multimap<int64_t, size_t> at;
        for (size_t i = 0; i < list.size(); ++i) {
            at.emplace(key(list[i][0]), i);
            at.emplace(key(list[i][1]), i);
        }
        std::vector<char> used(list.size(), 0);
        auto take = [&](const std::array<double, 2>& end, size_t self) -> std::pair<size_t, bool> {
            auto range = at.equal_range(key(end));
            for (auto it = range.first; it != range.second; ++it)
                if (it->second != self && !used[it->second]) {
                    const bool reversed = key(list[it->second][1]) == key(end);
                    return {it->second, reversed};
                }
            return {SIZE_MAX, false};
        };
        for (size_t i = 0; i < list.size(); ++i) {
            if (used[i]) continue;
            used[i] = 1;
            std::vector<std::array<double, 2>> pts{list[i][0], list[i][1]};
            const auto span = [](const Piece& p) {
                return std::hypot(p[1][0] - p[0][0], p[1][1] - p[0][1]);
            };
            double weighted = list[i].weight * span(list[i]), total = span(list[i]);
            for (int dir = 0; dir < 2; ++dir) {
                while (true) {
                    const auto end = dir == 0 ? pts.back() : pts.front();
                    auto [j, reversed] = take(end, SIZE_MAX);
                    if (j == SIZE_MAX) break;
                    used[j] = 1;
                    weighted += list[j].weight * span(list[j]), total += span(list[j]);
                    // The far end of piece j.
                    const auto far = reversed ? list[j][0] : list[j][1];
                    if (dir == 0)
                        pts.push_back(far);
                    else
                        pts.insert(pts.begin(), far);
                }
            }
            out.push_back({std::move(pts), LineKind(kind),
                           total > 0 ? float(weighted / total) : list[i].weight});
        }
    }
    tidyLinePaths(out);
    return out;
}

const std::array<LineStyle, 8>& lineStyles() {
    static const std::array<LineStyle, 8> styles{{
        {LineKind::Silhouette, "silhouettes", "Silhouettes", {30, 30, 30}, 1.6},
        {LineKind::Border, "borders", "Hems and openings", {30, 30, 30}, 1.6},
        {LineKind::Crease, "creases", "Creases", {80, 80, 80}, 1.0},
        {LineKind::Ridge, "ridges", "Ridges", {60, 60, 60}, 1.2},
        {LineKind::Valley, "valleys", "Valleys", {40, 50, 75}, 1.4},
        {LineKind::ConvexRidge, "convex-folds", "Sketched convex folds", {210, 30, 30}, 2.0},
        {LineKind::ConcaveRidge, "concave-folds", "Sketched concave folds", {30, 70, 220}, 2.0},
        {LineKind::BodyOutline, "body-outlines", "Body outlines", {110, 110, 125}, 1.2},
    }};
    return styles;
}

const LineStyle& lineStyle(LineKind kind) {
    for (const LineStyle& s : lineStyles())
        if (s.kind == kind) return s;
    return lineStyles().front();
}

std::string lineArtSvg(const std::vector<LinePath>& paths, double width, double height) {
    std::string s;
    char buf[160];
    std::snprintf(
        buf, sizeof buf,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
        "width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\">\n",
        width, height, width, height);
    s += buf;
    s += "<title>Drapery fold lines</title>\n";
    for (const LineStyle& layer : lineStyles()) {
        // (The cloth's own kinds each have their group, empty or not; the bodies' only when
        // there are bodies' lines.)
        if (layer.kind == LineKind::BodyOutline &&
            std::none_of(paths.begin(), paths.end(),
                         [&](const LinePath& p) { return p.kind == layer.kind; }))
            continue;
        std::snprintf(buf, sizeof buf,
                      "<g id=\"%s\" fill=\"none\" stroke=\"#%02x%02x%02x\" "
                      "stroke-width=\"%.1f\" stroke-linecap=\"round\" "
                      "stroke-linejoin=\"round\">\n",
                      layer.id, layer.rgb[0], layer.rgb[1], layer.rgb[2], layer.svgWidth);
        s += buf;
        for (const LinePath& p : paths) {
            if (p.kind != layer.kind || p.points.size() < 2) continue;
            s += "<polyline ";
            if (p.weight != 1.0f) {
                std::snprintf(buf, sizeof buf, "stroke-width=\"%.2f\" ",
                              layer.svgWidth * double(p.weight));
                s += buf;
            }
            s += "points=\"";
            for (size_t i = 0; i < p.points.size(); ++i) {
                std::snprintf(buf, sizeof buf, "%s%.2f,%.2f", i ? " " : "", p.points[i][0],
                              p.points[i][1]);
                s += buf;
            }
            s += "\"/>\n";
        }
        s += "</g>\n";
    }
    s += "</svg>\n";
    return s;
}

}  // namespace drapery
