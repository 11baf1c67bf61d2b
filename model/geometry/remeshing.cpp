#include "geometry/remeshing.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "errors.h"
#include "geometry/curvature.h"
#include "geometry/intersections.h"
#include "geometry/mesh_quality.h"
#include "geometry/triangle_bvh.h"
#include "mesh/mesh_stats.h"

namespace drapery {

namespace {

// Whether the interior edge e may flip: OpenMesh's is_flip_ok restated (the new edge must not
// exist yet), and the two new faces keep the surface's orientation and are not degenerate (twice
// their area at least minTwiceArea).
bool flipKeepsSurface(const ClothMesh& m, EdgeHandle e, double minTwiceArea) {
    const auto h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
    const auto a = m.to_vertex_handle(h0), b = m.to_vertex_handle(h1);
    const auto c = m.to_vertex_handle(m.next_halfedge_handle(h0));
    const auto d = m.to_vertex_handle(m.next_halfedge_handle(h1));
    if (c == d) return false;
    for (auto w : m.vv_range(c))
        if (w == d) return false;
    // Face(h0) is b-a-c and face(h1) a-b-d; after the flip they are a-c-d and c-b-d.
    const Vec3 n0 = m.calc_face_normal(m.face_handle(h0));
    const Vec3 n1 = m.calc_face_normal(m.face_handle(h1));
    const Vec3 pa = m.point(a), pb = m.point(b), pc = m.point(c), pd = m.point(d);
    const Vec3 t0 = (pc - pa) % (pd - pa), t1 = (pb - pc) % (pd - pc);
    const Vec3 avg = n0 + n1;
    if ((t0 | avg) <= 0 || (t1 | avg) <= 0) return false;
    return t0.norm() >= minTwiceArea && t1.norm() >= minTwiceArea;
}

// The remesh's edges average this much longer than its target L (the band [4/5 L, 4/3 L] is
// lopsided): 1.045 on the skirt at its mean length, 1.02-1.05 elsewhere. The face estimate for
// a length uses it (see faceCountForEdgeLength).
constexpr double kMeanEdgeOverTarget = 1.045;

// When the collapse pass stalls (see Remesher::run): the share of short edges left that counts as
// stalled, the longest edge the second pass may make (in L), and how many of the last iterations
// never run it (they even out what it leaves).
constexpr double kStuckShare = 0.2;
constexpr double kStuckGuard = 1.5;
constexpr int kStuckIterationsLeft = 3;
// How far (in 4/3 L) a face may have moved since the crossing checks' hierarchy was built at the
// collapse pass's start: a collapse moves a vertex at most half an edge (under 4/5 L), a flip
// none.
constexpr double kLayerSlack = 1.0;
// How near (in 4/3 L) another part of the input must lie for a face to be in a layered zone, and
// how far the zone reaches beyond such faces (vertices slide along the surface as they relax):
// two edges, beyond what one step can carry a face.
constexpr double kZoneReach = 1.5;
// The smallest angle (degrees) the last pass's valence flips may make (see run).
constexpr double kFinalFlipAngle = 25.0;
// How much a valence-neutral flip must lower the cosine of its two triangles' smallest angle to
// go ahead (see equalizeValences): about 1° at 27°, so round-off never flips an edge back.
constexpr double kTieCos = 0.01;
// Relaxation and projection moves may not leave a face with a smaller angle than this (degrees)
// unless it already had one (see projectUnlessThinning).
constexpr double kMoveFloorAngle = 2.0;
// A triangle corner wider than this (degrees) is a cap, flipped away (see removeCaps).
constexpr double kCapAngle = 150.0;
// The shortest crease (a run of sharp edges) the remesh keeps, in L.
constexpr double kMinCreaseLength = 4.0;
// An edge shorter than this (in L) collapses even where a curve's corner or a curve vertex would
// otherwise stop it (hostile input: two corners of a noisy hem a hundredth of L apart).
constexpr double kTinyEdge = 0.1;
// Why a vertex stays where it is: a corner, end or junction of the curves (may still merge along
// a tiny edge), or pinned or on a local region's border (never moves).
enum Lock : char { kFree = 0, kCorner = 1, kFixed = 2 };

struct Segment {
    Vec3 a, b, restA, restB;
    int prev = -1, next = -1;  // the neighbouring segments along the curve
    int curve = -1;            // which curve (a boundary loop, or a crease between its ends)
};

class Remesher {
public:
    // referenceSizes, when given, is a target length per vertex of the mesh as it is now (the
    // input): the field is then read where each vertex projects onto the input, through the
    // projection's own walk, instead of p.sizing.
    Remesher(ClothMesh& mesh, const RemeshParams& params, const std::vector<int>* region,
             const std::vector<double>* referenceSizes = nullptr)
        : m(mesh), p(params), m_refSizes(referenceSizes) {
        m.add_property(m_inRegion);
        m.add_property(m_locked);
        m.add_property(m_hint);
        m.add_property(m_segmentHint);
        if (sized()) m.add_property(m_size);
        const bool local = region != nullptr;
        m_local = local;
        for (auto f : m.faces()) m.property(m_inRegion, f) = !local;
        if (local) {
            for (int fi : *region) {
                if (fi < 0 || size_t(fi) >= m.n_faces())
                    throw InvalidInputError("remesh region names face " + std::to_string(fi) +
                                            " of " + std::to_string(m.n_faces()));
                m.property(m_inRegion, FaceHandle(fi)) = 1;
            }
        }
        for (auto v : m.vertices()) {
            m.property(m_hint, v) = -1;
            m.property(m_segmentHint, v) = -1;
        }
    }
    ~Remesher() {
        m.remove_property(m_inRegion);
        m.remove_property(m_locked);
        m.remove_property(m_hint);
        m.remove_property(m_segmentHint);
        if (sized()) m.remove_property(m_size);
    }

    RemeshReport run(double L) {
        RemeshReport r;
        r.edgeLength = L;
        std::vector<VertexHandle> merged;
        m_length = L;
        m_high = 4.0 / 3.0 * L;
        m_low = 4.0 / 5.0 * L;
        markFeatures(L);
        buildReference();
        findLayeredZones();
        for (auto v : m.vertices()) m.property(m_locked, v) = lockedInitially(v);
        refreshSizes();
        // Deleted elements stay in place until the end: every pass skips them, and one garbage
        // collection instead of one per iteration saved a sixth of the time.
        // Progress (and the chance to cancel) after every phase, so a large mesh answers Cancel
        // within a fraction of an iteration.
        const double phases = 4.0 * p.iterations + 3.0;
        double phase = 0;
        auto step = [&] {
            if (p.progress && !p.progress(phase++ / phases)) throw OperationCancelled();
        };
        m_guard = 4.0 / 3.0;
        for (int it = 0; it < p.iterations; ++it) {
            step();
            // (No split may make a triangle under kMoveFloorAngle thinner than the one it cuts:
            // one beside a fixed border edge became a needle that nothing after could mend.)
            r.splits += splitLong(kMoveFloorAngle);
            step();
            r.collapses += collapseShort();
            // Coarsening can stall: on a grid of 0.66 L by 1.04 L (edges two-thirds short) every
            // collapse of a short edge would make a diagonal of 1.44 L, so the 4/3 L guard of
            // Botsch and Kobbelt blocks them all and the mesh stays as it is (CGAL's remesher
            // too: 66% of edges in band). When a fifth of the edges are still short after the
            // collapse pass, an early iteration runs a second one that allows edges up to 1.5 L;
            // the next splits, flips and relaxation even them out. (On the default skirt at its
            // own edge length 7% are short and this never runs; allowed there it lowered the
            // worst angle from 20° to 2°-10°.)
            if (it + kStuckIterationsLeft < p.iterations && shortShare() > kStuckShare) {
                m_guard = kStuckGuard;
                r.collapses += collapseShort();
                m_guard = 4.0 / 3.0;
            }
            step();
            r.flips += equalizeValences();
            r.flips += flipCurveCorners();
            step();
            updateNormals();
            relaxAndProject();
            refreshSizes();
        }
        // Relaxation moves lengths off the band; a last split/collapse/flip pass restores it
        // (the split and collapse midpoints are then projected onto the input so the surface
        // error stays small).
        if (p.iterations > 0) {
            const size_t before = m.n_vertices();
            step();
            // Its splits may not make a thinner triangle than they cut either, below the same
            // angle: a midpoint next to a fixed border edge halves the height over it, and with
            // no relaxation after, erases came out with triangles of 0.0004°.
            r.splits += splitLong(kFinalFlipAngle);
            step();
            r.collapses += collapseShort(&merged);
            step();
            // The last flips have no relaxation after them to even out the thin triangles they
            // make: they may not go below kFinalFlipAngle (the skirt's worst angle 21.4° ->
            // 26.6°, Hausdorff 0.0136 -> 0.0111 L, valence 6 90.2% -> 89.5%).
            r.flips += equalizeValences(std::cos(kFinalFlipAngle * M_PI / 180.0));
            r.flips += flipCurveCorners();
            r.flips += removeCaps();
            projectNewVertices(before, merged);
        }
        m.garbage_collection();
        m.update_normals();
        return r;
    }

    // The creases a run at L would keep (by edge index), without running it.
    std::vector<char> creases(double L) {
        markFeatures(L);
        std::vector<char> out(m.n_edges(), 0);
        for (auto e : m.edges()) out[size_t(e.idx())] = feature(e) && !m.is_boundary(e);
        return out;
    }

    // OpenMesh's update_normals visits deleted vertices too; this skips them.
    void updateNormals() {
        m.update_face_normals();
        for (auto v : m.vertices()) m.set_normal(v, m.calc_vertex_normal(v));
    }

    void projectNewVertices(size_t firstNew, const std::vector<VertexHandle>& merged) {
        std::vector<char> moves(m.n_vertices(), 0);
        std::vector<Vec3> target(m.n_vertices());
        for (auto v : m.vertices())
            if (size_t(v.idx()) >= firstNew && !m.property(m_locked, v)) moves[size_t(v.idx())] = 1;
        // A vertex merged at an edge midpoint (a vertex made by a split may have been merged
        // since: projecting it again leaves it where it is).
        for (auto v : merged)
            if (!m.status(v).deleted() && !m.property(m_locked, v)) moves[size_t(v.idx())] = 1;
        for (auto v : m.vertices()) target[size_t(v.idx())] = m.point(v);
        projectUnlessThinning(moves, target);
    }

    // Moves v to the input surface point closest to target (the input boundary for boundary
    // vertices) and carries the rest position there.
    void project(VertexHandle v, const Vec3& target) {
        Vec3 rest;
        if (onCurve(v) && !m_boundary.empty()) {
            m.set_point(v, projectBoundary(target, rest, m.property(m_segmentHint, v)));
        } else {
            const auto hit = closestOnReference(target, m.property(m_hint, v));
            if (hit.triangle < 0) return;
            m.property(m_hint, v) = hit.triangle;
            const auto& t = m_refTris[size_t(hit.triangle)];
            rest = m_refRest[t[0]] * (1 - hit.u - hit.v) + m_refRest[t[1]] * hit.u +
                   m_refRest[t[2]] * hit.v;
            m.set_point(v, hit.point);
        }
        m.rest(v) = rest;
    }

private:
    // The closest point of the input surface to q. With a hint (the triangle this vertex was
    // projected onto last time) it walks from there across the edge or around the corner its
    // closest point lies on, to a local minimum of the distance: one to three triangle tests for a
    // vertex that moved less than an edge, against a BVH descent (half the remesh's time before).
    // The minimum is local by design: a vertex stays on its own layer where two layers of cloth
    // lie closer than an edge. Without a hint, or when the walk ends far away, the BVH decides.
    TriangleBvh::ClosestHit closestOnReference(const Vec3& q, int hint) const {
        if (hint < 0 || size_t(hint) >= m_refTris.size()) return bvh().closest(q);
        const auto& pts = m_refPoints;
        auto test = [&](int t, TriangleBvh::ClosestHit& h) {
            const auto& c = m_refTris[size_t(t)];
            h.triangle = t;
            h.point = closestPointOnTriangle(q, pts[c[0]], pts[c[1]], pts[c[2]], h.u, h.v);
            h.distance = (h.point - q).sqrnorm();  // squared until the end
        };
        TriangleBvh::ClosestHit best;
        test(hint, best);
        for (int step = 0; step < 32; ++step) {
            const auto& c = m_refTris[size_t(best.triangle)];
            // The feature the closest point lies on: interior (done), an edge (one neighbour) or a
            // corner (its fan). closestPointOnTriangle returns exact 0 and 1 on features.
            int corner = -1, edge = -1;
            if (best.u == 0 && best.v == 0)
                corner = 0;
            else if (best.u == 1)
                corner = 1;
            else if (best.v == 1)
                corner = 2;
            else if (best.v == 0)
                edge = 0;  // corners 0-1
            else if (best.u == 0)
                edge = 2;  // 2-0
            else if (best.u + best.v >= 1 - 1e-12)
                edge = 1;  // 1-2
            else
                break;
            TriangleBvh::ClosestHit next = best, h;
            if (edge >= 0) {
                const int n = m_refAcross[3 * size_t(best.triangle) + size_t(edge)];
                if (n >= 0) {
                    test(n, h);
                    if (h.distance < next.distance) next = h;
                }
            } else {
                const uint32_t v = c[size_t(corner)];
                for (uint32_t k = m_refFanStart[v]; k < m_refFanStart[v + 1]; ++k) {
                    const int n = int(m_refFan[k]);
                    if (n == best.triangle) continue;
                    test(n, h);
                    if (h.distance < next.distance) next = h;
                }
            }
            if (next.triangle == best.triangle) break;
            best = next;
        }
        best.distance = std::sqrt(best.distance);
        if (best.distance > 2 * m_high) {
            const auto global = bvh().closest(q, best.triangle);
            if (global.distance < best.distance) return global;
        }
        return best;
    }

    bool faceIn(FaceHandle f) const { return f.is_valid() && m.property(m_inRegion, f); }

    // Every face around v is in the region (boundary gaps are allowed: they are the mesh's own).
    bool vertexInside(VertexHandle v) const {
        for (auto h : m.voh_range(v)) {
            const auto f = m.face_handle(h);
            if (f.is_valid() && !m.property(m_inRegion, f)) return false;
        }
        return true;
    }

    bool edgeEditable(EdgeHandle e) const {
        const auto h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
        const auto f0 = m.face_handle(h0), f1 = m.face_handle(h1);
        if (f0.is_valid() && !m.property(m_inRegion, f0)) return false;
        if (f1.is_valid() && !m.property(m_inRegion, f1)) return false;
        return true;
    }

    char lockedInitially(VertexHandle v) const {
        if (m.pinned(v) || !vertexInside(v)) return kFixed;
        if (!onCurve(v)) return kFree;
        // On a curve (a boundary or a crease): the ends and junctions of curves stay, and so do
        // corners, where the curve turns by more than featureAngle.
        VertexHandle ends[2];
        int n = 0;
        for (auto h : m.voh_range(v)) {
            if (!feature(m.edge_handle(h))) continue;
            if (n == 2) return m.is_manifold(v) ? kCorner : kFixed;
            ends[n++] = m.to_vertex_handle(h);
        }
        if (n != 2) return kCorner;
        const Vec3 a = (m.point(v) - m.point(ends[0])).normalized();
        const Vec3 b = (m.point(ends[1]) - m.point(v)).normalized();
        const double turn = std::acos(std::clamp(a | b, -1.0, 1.0)) * 180.0 / M_PI;
        return turn > p.featureAngle ? kCorner : kFree;
    }

    void buildReference() {
        std::vector<Vec3> pts;
        std::vector<std::array<uint32_t, 3>> tris;
        pts.reserve(m.n_vertices());
        for (auto v : m.vertices()) {
            pts.push_back(m.point(v));
            m_refRest.push_back(m.rest(v));
        }
        for (auto f : m.faces()) {
            if (!m.property(m_inRegion, f)) continue;
            std::array<uint32_t, 3> t{};
            int k = 0;
            for (auto v : m.fv_range(f)) t[size_t(k++)] = uint32_t(v.idx());
            tris.push_back(t);
        }
        m_refTris = tris;
        m_refNormals.resize(tris.size());
        for (size_t t = 0; t < tris.size(); ++t) {
            const auto& c = tris[t];
            const Vec3 n = (pts[c[1]] - pts[c[0]]) % (pts[c[2]] - pts[c[0]]);
            const double len = n.norm();
            m_refNormals[t] = len > 0 ? n / len : Vec3(0, 0, 0);
        }
        // Adjacency of the reference triangles for the projection walk: the neighbour across
        // each edge (corner k to k+1) and every vertex's fan.
        {
            std::vector<int> refOf(m.n_faces(), -1);
            int next = 0;
            for (auto f : m.faces())
                if (m.property(m_inRegion, f)) refOf[size_t(f.idx())] = next++;
            m_refAcross.assign(3 * m_refTris.size(), -1);
            m_refFanStart.assign(pts.size() + 1, 0);
            for (const auto& t : m_refTris)
                for (uint32_t c : t) ++m_refFanStart[c + 1];
            for (size_t i = 1; i < m_refFanStart.size(); ++i)
                m_refFanStart[i] += m_refFanStart[i - 1];
            m_refFan.resize(m_refFanStart.back());
            std::vector<uint32_t> fill(m_refFanStart.begin(), m_refFanStart.end() - 1);
            for (auto f : m.faces()) {
                const int r = refOf[size_t(f.idx())];
                if (r < 0) continue;
                for (auto h : m.fh_range(f)) {
                    // The halfedge leaving corner k runs along edge k (corners are in circulation
                    // order).
                    const uint32_t from = uint32_t(m.from_vertex_handle(h).idx());
                    const auto& t = m_refTris[size_t(r)];
                    const int corner = t[0] == from ? 0 : (t[1] == from ? 1 : 2);
                    const auto g = m.face_handle(m.opposite_halfedge_handle(h));
                    m_refAcross[3 * size_t(r) + size_t(corner)] =
                        g.is_valid() ? refOf[size_t(g.idx())] : -1;
                }
                for (uint32_t c : m_refTris[size_t(r)]) m_refFan[fill[c]++] = uint32_t(r);
            }
            // Each vertex starts its walks from one of its own faces.
            for (auto v : m.vertices()) {
                const size_t i = size_t(v.idx());
                if (m_refFanStart[i] < m_refFanStart[i + 1])
                    m.property(m_hint, v) = int(m_refFan[m_refFanStart[i]]);
            }
        }
        m_refPoints = std::move(pts);
        std::vector<int> segmentOf(m.n_edges(), -1);
        for (auto e : m.edges()) {
            if (!feature(e)) continue;
            const auto h = m.halfedge_handle(e, 0);
            const auto a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
            segmentOf[size_t(e.idx())] = int(m_boundary.size());
            m.property(m_segmentHint, a) = m.property(m_segmentHint, b) = int(m_boundary.size());
            setFeature(e, true, int(m_boundary.size()));
            m_boundary.push_back({m.point(a), m.point(b), m.rest(a), m.rest(b)});
        }
        // Segments link only through a vertex that may slide along its curve (two curve edges, no
        // sharp turn, not pinned, inside the region): a free curve vertex then stays on its own
        // stretch between locked ones. Walks used to pass corners, and where a crease turns back
        // on itself (a fold's end) a vertex from one side landed on the other side's segment, in
        // line with the corner and its neighbour there: a triangle of area zero.
        std::vector<char> slides(m.n_vertices());
        for (auto v : m.vertices())
            slides[size_t(v.idx())] = onCurve(v) && lockedInitially(v) == kFree;
        for (auto e : m.edges()) {
            if (!feature(e)) continue;
            Segment& seg = m_boundary[size_t(segmentOf[size_t(e.idx())])];
            const auto h = m.halfedge_handle(e, 0);
            for (auto [end, link] : {std::pair{m.from_vertex_handle(h), &seg.prev},
                                     std::pair{m.to_vertex_handle(h), &seg.next}}) {
                if (!slides[size_t(end.idx())]) continue;
                for (auto g : m.voh_range(end)) {
                    const auto ge = m.edge_handle(g);
                    if (ge != e && feature(ge)) *link = segmentOf[size_t(ge.idx())];
                }
            }
        }
        // Number the curves, so a vertex is only ever projected onto its own.
        int curves = 0;
        for (size_t i = 0; i < m_boundary.size(); ++i) {
            if (m_boundary[i].curve >= 0) continue;
            std::vector<int> stack{int(i)};
            m_boundary[i].curve = curves;
            while (!stack.empty()) {
                const Segment& s = m_boundary[size_t(stack.back())];
                stack.pop_back();
                for (int n : {s.prev, s.next})
                    if (n >= 0 && m_boundary[size_t(n)].curve < 0) {
                        m_boundary[size_t(n)].curve = curves;
                        stack.push_back(n);
                    }
            }
            ++curves;
        }
    }

    // Plain arrays rather than OpenMesh properties: they are read in every pass's inner loops,
    // and Debian's OpenMesh checks every property access (see collapseOk).
    bool feature(EdgeHandle e) const {
        return size_t(e.idx()) < m_edgeFeature.size() && m_edgeFeature[size_t(e.idx())];
    }
    int edgeSegment(EdgeHandle e) const {
        return size_t(e.idx()) < m_edgeSegment.size() ? m_edgeSegment[size_t(e.idx())] : -1;
    }
    void setFeature(EdgeHandle e, bool f, int segment = -1) {
        if (m_edgeFeature.size() < m.n_edges()) {
            m_edgeFeature.resize(m.n_edges(), 0);
            m_edgeSegment.resize(m.n_edges(), -1);
        }
        m_edgeFeature[size_t(e.idx())] = f;
        m_edgeSegment[size_t(e.idx())] = f ? segment : -1;
    }
    bool onCurve(VertexHandle v) const {
        return size_t(v.idx()) < m_vertexOnCurve.size() && m_vertexOnCurve[size_t(v.idx())];
    }
    void setOnCurve(VertexHandle v, bool on) {
        if (m_vertexOnCurve.size() < m.n_vertices()) m_vertexOnCurve.resize(m.n_vertices(), 0);
        m_vertexOnCurve[size_t(v.idx())] = on;
    }

    // The curves the remesh keeps: the boundary, and (outside a local region's border) the
    // creases, interior edges whose faces' normals differ by more than creaseAngle, in runs at
    // least kMinCreaseLength · L long (a simulated cloth's edge-scale crinkles make short ones:
    // kept, they locked their ends and left a fifth of the edges out of band).
    void markFeatures(double L) {
        const double cosCrease = std::cos(p.creaseAngle * M_PI / 180.0);
        const bool creases = p.creaseAngle < 180.0;
        m.update_face_normals();
        for (auto e : m.edges()) {
            bool f = m.is_boundary(e);
            if (!f && creases && edgeEditable(e)) {
                const auto h = m.halfedge_handle(e, 0);
                const Vec3 n0 = m.normal(m.face_handle(h)),
                           n1 = m.normal(m.face_handle(m.opposite_halfedge_handle(h)));
                // A degenerate face has no normal to differ from (OpenMesh leaves it zero).
                f = n0.sqrnorm() > 0.5 && n1.sqrnorm() > 0.5 && (n0 | n1) < cosCrease;
            }
            setFeature(e, f);
        }
        if (creases) {
            dropFacets();
            dropShortCreases(L);
        }
        m_vertexOnCurve.assign(m.n_vertices(), 0);
        for (auto e : m.edges())
            if (feature(e)) {
                const auto h = m.halfedge_handle(e, 0);
                setOnCurve(m.from_vertex_handle(h), true);
                setOnCurve(m.to_vertex_handle(h), true);
            }
    }

    // A coarse mesh of a curved surface turns at every edge of its facets: round a sleeve of
    // eight edges, 45° at each edge along it, in lines as long and straight as a designed crease.
    // What tells them apart is what lies beside the line: a crease turns alone (the surface on
    // either side turns far less), a facet's edge has neighbours that turn as much, the same way.
    // So a sharp edge is no crease when an edge beside it (within two faces, running the same
    // way, 0.3-3 of its length off its line, alongside it) turns the same way by at least half
    // as much. Pleats (creases side by side) turn in alternate directions and are kept. Decided
    // for all edges at once, from the turns as the input has them.
    void dropFacets() {
        const size_t ne = m.n_edges();
        std::vector<double> turn(ne, 0.0);  // signed, radians
        for (auto e : m.edges()) {
            if (m.is_boundary(e)) continue;
            const auto h = m.halfedge_handle(e, 0);
            const Vec3 n0 = m.normal(m.face_handle(h)),
                       n1 = m.normal(m.face_handle(m.opposite_halfedge_handle(h)));
            const Vec3 d = (m.point(m.to_vertex_handle(h)) - m.point(m.from_vertex_handle(h)));
            const double len = d.norm();
            if (!(len > 0)) continue;
            turn[size_t(e.idx())] = std::atan2((n0 % n1) | (d / len), n0 | n1);
        }
        const double cosAlong = std::cos(p.featureAngle * M_PI / 180.0);
        std::vector<EdgeHandle> facets;
        std::vector<FaceHandle> ring, next;
        std::vector<int> seenFace(m.n_faces(), -1);
        for (auto e : m.edges()) {
            if (!feature(e) || m.is_boundary(e)) continue;
            const double te = turn[size_t(e.idx())];
            const auto h = m.halfedge_handle(e, 0);
            const Vec3 a = m.point(m.from_vertex_handle(h));
            Vec3 d = m.point(m.to_vertex_handle(h)) - a;
            const double len = d.norm();
            if (!(len > 0)) continue;
            d /= len;
            // The faces within two steps (across edges) of e's two faces.
            ring = {m.face_handle(h), m.face_handle(m.opposite_halfedge_handle(h))};
            for (auto f : ring) seenFace[size_t(f.idx())] = e.idx();
            for (int step = 0; step < 2; ++step) {
                next.clear();
                for (auto f : ring)
                    for (auto g : m.ff_range(f))
                        if (seenFace[size_t(g.idx())] != e.idx()) {
                            seenFace[size_t(g.idx())] = e.idx();
                            next.push_back(g);
                        }
                ring.insert(ring.end(), next.begin(), next.end());
            }
            bool facet = false;
            for (auto f : ring) {
                for (auto g : m.fh_range(f)) {
                    const auto ge = m.edge_handle(g);
                    if (ge == e || m.is_boundary(ge)) continue;
                    const double tg = turn[size_t(ge.idx())];
                    if (tg * te <= 0 || std::abs(tg) < 0.5 * std::abs(te)) continue;
                    const Vec3 p0 = m.point(m.from_vertex_handle(g)),
                               p1 = m.point(m.to_vertex_handle(g));
                    const Vec3 u = p1 - p0;
                    const double ul = u.norm();
                    if (!(ul > 0) || std::abs((u | d) / ul) < cosAlong) continue;
                    const Vec3 mid = (p0 + p1) * 0.5 - a;
                    const double along = mid | d;
                    const double off = (mid - d * along).norm();
                    if (along < -0.5 * len || along > 1.5 * len) continue;
                    if (off >= 0.3 * len && off <= 3.0 * len) {
                        facet = true;
                        break;
                    }
                }
                if (facet) break;
            }
            if (facet) facets.push_back(e);
        }
        for (auto e : facets) setFeature(e, false);
    }

    // A run: crease edges joined at vertices where exactly two curve edges meet and the crease
    // turns by at most featureAngle.
    void dropShortCreases(double L) {
        std::vector<int> curveEdges(m.n_vertices(), 0);
        for (auto e : m.edges())
            if (feature(e)) {
                const auto h = m.halfedge_handle(e, 0);
                ++curveEdges[size_t(m.from_vertex_handle(h).idx())];
                ++curveEdges[size_t(m.to_vertex_handle(h).idx())];
            }
        std::vector<char> seen(m.n_edges(), 0);
        std::vector<EdgeHandle> run;
        for (auto e0 : m.edges()) {
            if (!feature(e0) || m.is_boundary(e0) || seen[size_t(e0.idx())]) continue;
            run.assign(1, e0);
            seen[size_t(e0.idx())] = 1;
            double length = m.calc_edge_length(e0);
            // Walk both ways from e0 while the run continues through a vertex of two curve edges.
            for (int dir = 0; dir < 2; ++dir) {
                HalfedgeHandle h = m.halfedge_handle(e0, dir);
                for (;;) {
                    const auto v = m.to_vertex_handle(h);
                    if (curveEdges[size_t(v.idx())] != 2) break;
                    HalfedgeHandle next;
                    for (HalfedgeHandle g : m.voh_range(v))
                        if (feature(m.edge_handle(g)) && m.edge_handle(g) != m.edge_handle(h))
                            next = g;
                    const auto ne = m.edge_handle(next);
                    if (!next.is_valid() || m.is_boundary(ne) || seen[size_t(ne.idx())]) break;
                    // A corner ends the run too: a noisy sheet's sharp edges join into long
                    // zigzags, which are no crease.
                    const Vec3 in = (m.point(v) - m.point(m.from_vertex_handle(h))).normalized();
                    const Vec3 out = (m.point(m.to_vertex_handle(next)) - m.point(v)).normalized();
                    if (std::acos(std::clamp(in | out, -1.0, 1.0)) * 180.0 / M_PI > p.featureAngle)
                        break;
                    seen[size_t(ne.idx())] = 1;
                    run.push_back(ne);
                    length += m.calc_edge_length(ne);
                    h = next;
                }
            }
            if (length >= kMinCreaseLength * L) continue;
            for (auto e : run) setFeature(e, false);
        }
    }

    // Splits edges longer than 4/3 L at their midpoints, but not where one of the new triangles
    // would have a smaller angle than floorAngle (degrees) and than the triangle it comes from.
    size_t splitLong(double floorAngle) {
        const double floorSin = std::sin(floorAngle * M_PI / 180.0), floor2 = floorSin * floorSin;
        size_t count = 0;
        bool any = true;
        for (int pass = 0; any && pass < 10; ++pass) {
            any = false;
            const size_t ne = m.n_edges();
            for (size_t i = 0; i < ne; ++i) {
                const EdgeHandle e{int(i)};
                if (m.status(e).deleted() || !edgeEditable(e)) continue;
                // (Written so that a length that is not a number is not long: such an edge split
                // in every pass, 2^10 times over.)
                if (!(m.calc_edge_length(e) > 4.0 / 3.0 * lengthAt(e))) continue;
                // The long edge of a cap is flipped rather than split: its midpoint would land
                // next to the cap's corner and leave two needles, which no later pass removes
                // when that corner may not move (a fixed border next to a filled hole: erases
                // made triangles of 0.0004°). The flipped edge is looked at again.
                if (flipCap(e)) {
                    any = true;
                    continue;
                }
                const auto h = m.halfedge_handle(e, 0);
                const auto a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
                const Vec3 pa = m.point(a), pb = m.point(b), mid = (pa + pb) * 0.5;
                if (splitThins(h, pa, pb, mid, floor2)) continue;
                const auto v = m.add_vertex(mid);
                m.rest(v) = (m.rest(a) + m.rest(b)) * 0.5;
                m.setPinned(v, m.pinned(a) && m.pinned(b));
                m.setFold(v, m.fold(a) == m.fold(b) ? m.fold(a) : kNoFold);
                // The walks start from an end off the curves where there is one: a curve
                // vertex's triangle may lie on the far side of its crease, and a walk finds the
                // nearest local minimum (at a garment's side fold, on the wrong layer).
                const auto from = onCurve(a) && !onCurve(b) ? b : a;
                m.property(m_hint, v) = m.property(m_hint, from);
                if (sized()) m.property(m_size, v) = sizeAt(mid, m.property(m_hint, from));
                const bool onFeature = feature(e);
                const int segment = edgeSegment(e);
                // A vertex on a curve starts its walks on the split edge's own curve (a's hint
                // may lie on another curve that meets this one at a).
                m.property(m_segmentHint, v) = onFeature ? segment : m.property(m_segmentHint, a);
                m.split_copy(e, v);
                // split_copy gave every edge at v the split edge's properties: only the two
                // halves continue a curve.
                for (auto g : m.voh_range(v)) {
                    const auto w = m.to_vertex_handle(g);
                    const bool half = onFeature && (w == a || w == b);
                    setFeature(m.edge_handle(g), half, segment);
                }
                setOnCurve(v, onFeature);
                // A midpoint between two locked border vertices of a region is on the border too.
                m.property(m_locked, v) = m.pinned(v) || !vertexInside(v) ? kFixed : kFree;
                ++count;
                any = true;
            }
        }
        return count;
    }

    // OpenMesh's topological test for collapsing v0 -> v1 on a triangle mesh, restated here: the
    // library's copy checks every property access against its type name (Debian builds OpenMesh
    // with assertions), which made it a tenth of the eraser's time. Refused: a side triangle whose
    // two other edges are both boundary (it would be left dangling), equal opposite vertices, two
    // boundary vertices joined through the interior, and one-rings that share a vertex other than
    // the two opposite ones (the link condition).
    bool collapseOk(HalfedgeHandle h) const {
        const auto o = m.opposite_halfedge_handle(h);
        const auto v0 = m.to_vertex_handle(o), v1 = m.to_vertex_handle(h);
        if (m.status(m.edge_handle(h)).deleted() || m.status(v0).deleted() ||
            m.status(v1).deleted())
            return false;
        VertexHandle vl, vr;
        for (auto [side, opposite] : {std::pair{h, &vl}, std::pair{o, &vr}}) {
            if (m.is_boundary(side)) continue;
            const auto h1 = m.next_halfedge_handle(side), h2 = m.next_halfedge_handle(h1);
            *opposite = m.to_vertex_handle(h1);
            if (m.is_boundary(m.opposite_halfedge_handle(h1)) &&
                m.is_boundary(m.opposite_halfedge_handle(h2)))
                return false;
        }
        if (vl == vr) return false;
        if (m.is_boundary(v0) && m.is_boundary(v1) && !m.is_boundary(h) && !m.is_boundary(o))
            return false;
        if (m_ringMark.size() < m.n_vertices()) m_ringMark.resize(m.n_vertices(), 0);
        ++m_ringStamp;
        for (auto w : m.vv_range(v1)) m_ringMark[size_t(w.idx())] = m_ringStamp;
        for (auto w : m.vv_range(v0))
            if (m_ringMark[size_t(w.idx())] == m_ringStamp && w != vl && w != vr) return false;
        return true;
    }

    // Whether v0 of the collapse v0 -> v1 may not move: a corner, a fixed vertex, or a curve
    // vertex leaving its curve.
    bool heldInPlace(HalfedgeHandle h) const {
        const auto v0 = m.from_vertex_handle(h);
        return m.property(m_locked, v0) != kFree || (onCurve(v0) && !feature(m.edge_handle(h)));
    }

    // Where v0 -> v1 may collapse to: the edge midpoint when v1 may move too (as in Botsch and
    // Kobbelt), else v1's own position. False when the collapse is not allowed.
    bool collapseTarget(HalfedgeHandle h, Vec3& target) const {
        const auto v0 = m.from_vertex_handle(h), v1 = m.to_vertex_handle(h);
        // A vertex on a curve merges only along it; one off a curve merges onto a curve vertex
        // where that vertex is. Along a tiny edge, corners and curve vertices merge too.
        const bool edgeOnCurve = feature(m.edge_handle(h));
        const bool bound = heldInPlace(h);
        if (m.property(m_locked, v0) == kFixed ||
            (bound &&
             m.calc_edge_length(m.edge_handle(h)) >= kTinyEdge * lengthAt(m.edge_handle(h))))
            return false;
        if (!collapseOk(h)) return false;
        const bool v1Free = !bound && !m.property(m_locked, v1) && (edgeOnCurve || !onCurve(v1));
        if (v1Free && targetOk(v0, v1, (m.point(v0) + m.point(v1)) * 0.5, true)) {
            target = (m.point(v0) + m.point(v1)) * 0.5;
            return true;
        }
        if (targetOk(v0, v1, m.point(v1), false)) {
            target = m.point(v1);
            return true;
        }
        return false;
    }

    // No edge of the merged vertex may exceed 4/3 L, and no face around a moved end may flip or
    // degenerate.
    bool targetOk(VertexHandle v0, VertexHandle v1, const Vec3& target, bool v1Moves) const {
        m_queries.clear();
        // The target's own length, once: the field is costly next to a length comparison.
        const double atTarget = !sized()                ? m_length
                                : target == m.point(v1) ? m.property(m_size, v1)
                                                        : sizeAt(target, m.property(m_hint, v1));
        for (auto v : {v0, v1}) {
            if (v == v1 && !v1Moves) break;
            for (auto w : m.vv_range(v))
                if (w != v0 && w != v1 &&
                    (m.point(w) - target).norm() >
                        m_guard * (sized() ? 0.5 * (m.property(m_size, w) + atTarget) : m_length))
                    return false;
            for (auto f : m.vf_range(v)) {
                bool both = false;
                Vec3 q[3];
                int k = 0;
                for (auto fv : m.fv_range(f)) {
                    if (fv == (v == v0 ? v1 : v0)) both = true;
                    q[k++] = (fv == v0 || fv == v1) ? target : m.point(fv);
                }
                if (both) continue;
                const Vec3 n0 = m.calc_face_normal(f);
                const Vec3 n1 = (q[1] - q[0]) % (q[2] - q[0]);
                const double len = n1.norm();
                if (len < 1e-12 * m_high * m_high || (n0 | (n1 / len)) < 0.5) return false;
                // Nor may the moved face pass through another (where two layers lie closer
                // than an edge); faces of the merged pair's fans meet it at the merged vertex.
                // (Asked of all the moved faces at once, below.)
                if (!layered(f)) continue;
                FaceIntersections::Query query{{q[0], q[1], q[2]}, {v0.idx(), v1.idx(), -1, -1}};
                int n = 2;
                for (auto fv : m.fv_range(f))
                    if (fv != v0 && fv != v1 && n < 4) query.skip[size_t(n++)] = fv.idx();
                m_queries.push_back(query);
            }
        }
        return m_queries.empty() || !crossesAnother(m_queries);
    }

    // The target edge length of an edge: the sizing field's mean at its ends (kept per vertex,
    // refreshed when vertices move), else L.
    double lengthAt(EdgeHandle e) const {
        if (!sized()) return m_length;
        const auto h = m.halfedge_handle(e, 0);
        return 0.5 * (m.property(m_size, m.from_vertex_handle(h)) +
                      m.property(m_size, m.to_vertex_handle(h)));
    }
    bool sized() const { return bool(p.sizing) || m_refSizes; }
    // The field at q, a point near where the vertex with this projection hint lies.
    double sizeAt(const Vec3& q, int hint) const {
        if (p.sizing) return p.sizing(q);
        const auto hit = closestOnReference(q, hint);
        if (hit.triangle < 0) return m_length;
        const auto& c = m_refTris[size_t(hit.triangle)];
        const auto& s = *m_refSizes;
        return (1 - hit.u - hit.v) * s[c[0]] + hit.u * s[c[1]] + hit.v * s[c[2]];
    }
    void refreshSizes() {
        if (!sized()) return;
        for (auto v : m.vertices()) {
            if (m.status(v).deleted()) continue;
            // Only vertices of the region's faces ever take part in a comparison.
            bool used = false;
            for (auto f : m.vf_range(v)) used = used || m.property(m_inRegion, f);
            if (used) m.property(m_size, v) = sizeAt(m.point(v), m.property(m_hint, v));
        }
    }

    // The share of the editable edges shorter than 4/5 of their target.
    double shortShare() const {
        size_t n = 0, shortOnes = 0;
        for (auto e : m.edges()) {
            if (m.status(e).deleted() || !edgeEditable(e)) continue;
            ++n;
            if (m.calc_edge_length(e) < 4.0 / 5.0 * lengthAt(e)) ++shortOnes;
        }
        return n ? double(shortOnes) / double(n) : 0.0;
    }

    // Collapses the short edges; lists the merged vertices in `merged` when given.
    size_t collapseShort(std::vector<VertexHandle>* merged = nullptr) {
        // The faces as they are, for the collapses' and the following flips' crossing checks.
        if (m_zones) {
            m_layeredFace = facesInZones();
            m_layers = std::make_unique<FaceIntersections>(m, &m_layeredFace);
        }
        size_t count = 0;
        const size_t ne = m.n_edges();
        for (size_t i = 0; i < ne; ++i) {
            const EdgeHandle e{int(i)};
            if (m.status(e).deleted() || !edgeEditable(e)) continue;
            if (m.calc_edge_length(e) >= 4.0 / 5.0 * lengthAt(e)) continue;
            auto h = m.halfedge_handle(e, 0);
            Vec3 target;
            if (!collapseTarget(h, target)) {
                h = m.halfedge_handle(e, 1);
                if (!collapseTarget(h, target)) continue;
            }
            const auto v0 = m.from_vertex_handle(h), v1 = m.to_vertex_handle(h);
            const Vec3 rest = target == m.point(v1) ? m.rest(v1) : (m.rest(v0) + m.rest(v1)) * 0.5;
            // Each side triangle's two edges at the opposite vertex become one, a curve edge when
            // either was.
            VertexHandle sides[2];
            int sideSegment[2] = {-1, -1};
            for (int k = 0; k < 2; ++k) {
                const auto side = k == 0 ? h : m.opposite_halfedge_handle(h);
                if (m.is_boundary(side)) continue;
                const auto n1 = m.next_halfedge_handle(side);
                sides[k] = m.to_vertex_handle(n1);
                const auto e1 = m.edge_handle(n1), e2 = m.edge_handle(m.next_halfedge_handle(n1));
                sideSegment[k] = feature(e1) ? edgeSegment(e1) : feature(e2) ? edgeSegment(e2) : -1;
            }
            // A corner or curve vertex merged across a tiny edge makes v1 a corner of the curves.
            if (heldInPlace(h)) {
                m.property(m_locked, v1) = std::max(m.property(m_locked, v1), char(kCorner));
                setOnCurve(v1, true);
            }
            m.collapse(h);
            for (int k = 0; k < 2; ++k)
                if (sideSegment[k] >= 0) {
                    const auto e = m.edge_handle(m.find_halfedge(v1, sides[k]));
                    setFeature(e, true, sideSegment[k]);
                }
            if (sized() && target != m.point(v1))
                m.property(m_size, v1) = sizeAt(target, m.property(m_hint, v1));
            m.set_point(v1, target);
            m.rest(v1) = rest;
            if (merged) merged->push_back(v1);
            ++count;
        }
        return count;
    }

    int targetValence(VertexHandle v) const { return m.is_boundary(v) ? 4 : 6; }

    // Whether the interior edge e may flip: OpenMesh's is_flip_ok restated (see collapseOk: the
    // new edge must not exist yet), and the two new faces keep the surface's orientation and do
    // not degenerate.
    bool flipOk(EdgeHandle e) const {
        if (!flipKeepsSurface(m, e, 1e-12 * m_high * m_high)) return false;
        if (!m_layers) return true;
        // The two new faces a-c-d and c-b-d may not pass through another face (a diagonal
        // across a fold tighter than an edge).
        const auto h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
        const int ids[4] = {m.to_vertex_handle(h0).idx(), m.to_vertex_handle(h1).idx(),
                            m.to_vertex_handle(m.next_halfedge_handle(h0)).idx(),
                            m.to_vertex_handle(m.next_halfedge_handle(h1)).idx()};
        const Vec3 a = m.point(VertexHandle(ids[0])), b = m.point(VertexHandle(ids[1])),
                   c = m.point(VertexHandle(ids[2])), d = m.point(VertexHandle(ids[3]));
        if (!layered(m.face_handle(h0)) && !layered(m.face_handle(h1))) return true;
        const FaceIntersections::Query both[2] = {{{a, c, d}, {ids[0], ids[1], ids[2], ids[3]}},
                                                  {{c, b, d}, {ids[0], ids[1], ids[2], ids[3]}}};
        return !crossesAnother(both);
    }

    // Whether face f lay in a layered zone at the collapse pass's start.
    bool layered(FaceHandle f) const {
        return m_layers && size_t(f.idx()) < m_layeredFace.size() && m_layeredFace[size_t(f.idx())];
    }

    void faceBox(FaceHandle f, Vec3& lo, Vec3& hi) const {
        bool first = true;
        for (auto v : m.fv_range(f)) {
            const Vec3& q = m.point(v);
            if (first) lo = hi = q;
            lo.minimize(q);
            hi.maximize(q);
            first = false;
        }
    }

    // The input's faces with another part of the surface near them: a segment through one of
    // their vertices along its normal, 1.5 · 4/3 L either way, passes through a face that is not
    // the vertex's own (another layer, a fold tighter than two edges). Only near those faces,
    // grown by as much (vertices slide along the surface as they relax), can a step make a face
    // pass through another; a single smooth layer has none, and the checks then cost nothing.
    void findLayeredZones() {
        // Over every face (a local remesh's other layer may lie outside its region); a global
        // remesh's reference is that already, and its projections use it after.
        const double reach = kZoneReach * m_high;
        std::unique_ptr<TriangleBvh> own;
        std::vector<char> inRegion(m.n_vertices(), !m_local);
        if (m_local) {
            // The region's vertices, and the faces near the region (its box grown by twice the
            // reach: what its zones can reach).
            Vec3 lo(std::numeric_limits<double>::infinity()), hi = -lo;
            for (auto f : m.faces())
                if (m.property(m_inRegion, f))
                    for (auto v : m.fv_range(f)) {
                        inRegion[size_t(v.idx())] = 1;
                        lo.minimize(m.point(v));
                        hi.maximize(m.point(v));
                    }
            lo -= Vec3(2 * reach, 2 * reach, 2 * reach);
            hi += Vec3(2 * reach, 2 * reach, 2 * reach);
            std::vector<Vec3> points(m.n_vertices());
            std::vector<char> taken(m.n_faces(), 0);
            std::vector<std::array<uint32_t, 3>> tris;
            for (auto v : m.vertices()) {
                const Vec3& q = points[size_t(v.idx())] = m.point(v);
                if (q[0] < lo[0] || q[1] < lo[1] || q[2] < lo[2] || q[0] > hi[0] || q[1] > hi[1] ||
                    q[2] > hi[2])
                    continue;
                for (auto f : m.vf_range(v)) {
                    if (taken[size_t(f.idx())]) continue;
                    taken[size_t(f.idx())] = 1;
                    std::array<uint32_t, 3> t{};
                    int k = 0;
                    for (auto w : m.fv_range(f))
                        if (k < 3) t[size_t(k++)] = uint32_t(w.idx());
                    if (k == 3) tris.push_back(t);
                }
            }
            own = std::make_unique<TriangleBvh>(std::move(points), std::move(tris));
        }
        const TriangleBvh& all = own ? *own : bvh();
        std::vector<char> near(m.n_vertices(), 0);
        for (auto v : m.vertices()) {
            if (!inRegion[size_t(v.idx())]) continue;
            Vec3 n = m.calc_vertex_normal(v);
            const double len = n.norm();
            if (!(len > 0)) continue;
            n /= len;
            const uint32_t self = uint32_t(v.idx());
            const Vec3 p = m.point(v) - n * reach, q = m.point(v) + n * reach;
            Vec3 lo = p, hi = p;
            lo.minimize(q);
            hi.maximize(q);
            bool hit = false;
            all.overlapping(lo, hi, [&](uint32_t j) {
                const auto& u = all.triangle(int(j));
                if (u[0] == self || u[1] == self || u[2] == self) return false;
                const auto& pts = all.points();
                hit = segmentTouchesTriangle(p, q, pts[u[0]], pts[u[1]], pts[u[2]]);
                return hit;
            });
            near[self] = hit ? 1 : 0;
        }
        std::vector<std::array<uint32_t, 3>> zones;
        for (size_t j = 0; j < all.size(); ++j) {
            const auto& t = all.triangle(int(j));
            if (near[t[0]] || near[t[1]] || near[t[2]]) zones.push_back(t);
        }
        m_zones = zones.empty() ? nullptr : std::make_unique<TriangleBvh>(all.points(), zones);
    }

    // By face: whether it lies in a layered zone now.
    std::vector<char> facesInZones() const {
        std::vector<char> in(m.n_faces(), 0);
        for (auto f : m.faces()) {
            Vec3 lo, hi;
            faceBox(f, lo, hi);
            in[size_t(f.idx())] = inZone(lo, hi) ? 1 : 0;
        }
        return in;
    }

    bool inZone(const Vec3& lo, const Vec3& hi) const {
        if (!m_zones) return false;
        const double g = kZoneReach * m_high;
        bool any = false;
        m_zones->overlapping(lo - Vec3(g, g, g), hi + Vec3(g, g, g), [&](uint32_t) {
            any = true;
            return true;
        });
        return any;
    }

    // Whether any of these triangles would pass through a face with none of its skip vertices,
    // as the faces are now (m_layers, built at the phase's start, read live).
    bool crossesAnother(std::span<const FaceIntersections::Query> triangles) const {
        return m_layers && m_layers->anyCrossing(triangles, kLayerSlack * m_high);
    }

    // A crease that zigzags along the input's edges has triangles with two crease edges: as the
    // crease straightens, their middle vertex slides onto the third edge and they flatten to
    // nothing. Flipping that third edge gives the vertex a triangle on the far side instead.
    size_t flipCurveCorners() {
        size_t count = 0;
        for (auto v : m.vertices()) {
            if (m.status(v).deleted() || !onCurve(v) || m.is_boundary(v) || m.property(m_locked, v))
                continue;
            for (auto h : m.voh_range(v)) {
                if (!feature(m.edge_handle(h))) continue;
                // The face of h is v-a-x; it is a corner when x-v is a curve edge too.
                if (m.is_boundary(h)) continue;
                const auto ab = m.next_halfedge_handle(h);
                const auto back = m.next_halfedge_handle(ab);
                if (!feature(m.edge_handle(back))) continue;
                const auto e = m.edge_handle(ab);
                if (feature(e) || m.is_boundary(e) || !edgeEditable(e) || !flipOk(e)) continue;
                m.flip(e);
                ++count;
                break;
            }
        }
        return count;
    }

    // The cosine of the triangle's angle at `corner`, and the largest of its three (the cosine of
    // its smallest angle).
    static double cornerCos(const Vec3& corner, const Vec3& p, const Vec3& q) {
        const Vec3 a = p - corner, b = q - corner;
        const double n = std::sqrt(a.sqrnorm() * b.sqrnorm());
        return n > 0 ? (a | b) / n : 1.0;
    }
    // Whether the corner's angle is wider than kCapAngle (no square root: the edges that test
    // it are many).
    static bool isCap(const Vec3& corner, const Vec3& p, const Vec3& q) {
        static const double cosCap = std::cos(kCapAngle * M_PI / 180.0);
        const Vec3 a = p - corner, b = q - corner;
        const double dot = a | b;
        return dot < 0 && dot * dot > cosCap * cosCap * a.sqrnorm() * b.sqrnorm();
    }
    static double smallestAngleCos(const Vec3& p, const Vec3& q, const Vec3& r) {
        return std::max({cornerCos(p, q, r), cornerCos(q, r, p), cornerCos(r, p, q)});
    }

    // Caps (a corner wider than kCapAngle): flipping the edge across from that corner replaces the
    // two triangles by two with a larger smallest angle. The valence flips leave them where a
    // ring of three nearly collinear vertices gives no valence gain either way (the skirt at
    // L 0.012: 54 triangles of 8.9°).
    size_t removeCaps() {
        size_t count = 0;
        const size_t ne = m.n_edges();
        for (size_t i = 0; i < ne; ++i) {
            const EdgeHandle e{int(i)};
            if (!m.status(e).deleted() && flipCap(e)) ++count;
        }
        return count;
    }

    // Whether splitting the edge of h (from pa to pb) at mid makes, on either side, a triangle
    // whose smallest angle has a sine² below floor2 and below that of the triangle it splits.
    bool splitThins(HalfedgeHandle h, const Vec3& pa, const Vec3& pb, const Vec3& mid,
                    double floor2) const {
        for (auto g : {h, m.opposite_halfedge_handle(h)}) {
            if (m.is_boundary(g)) continue;
            const Vec3 pc = m.point(m.to_vertex_handle(m.next_halfedge_handle(g)));
            const double split =
                std::min(smallestAngleSin2(pa, mid, pc), smallestAngleSin2(mid, pb, pc));
            if (split < floor2 && split < smallestAngleSin2(pa, pb, pc)) return true;
        }
        return false;
    }

    // Flips e when it lies across from a cap and the flip raises the two triangles' smallest
    // angle; returns whether it did.
    bool flipCap(EdgeHandle e) {
        if (m.is_boundary(e) || feature(e) || !edgeEditable(e)) return false;
        const auto h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
        const auto a = m.to_vertex_handle(h0), b = m.to_vertex_handle(h1);
        const auto c = m.to_vertex_handle(m.next_halfedge_handle(h0));
        const auto d = m.to_vertex_handle(m.next_halfedge_handle(h1));
        const Vec3 pa = m.point(a), pb = m.point(b), pc = m.point(c), pd = m.point(d);
        if (!isCap(pc, pa, pb) && !isCap(pd, pa, pb)) return false;
        const double before = std::max(smallestAngleCos(pa, pb, pc), smallestAngleCos(pa, pb, pd));
        const double after = std::max(smallestAngleCos(pa, pc, pd), smallestAngleCos(pc, pb, pd));
        if (after >= before || !flipOk(e)) return false;
        m.flip(e);
        return true;
    }

    // Flips toward valence 6 (4 on the boundary). With floorCos below 1, a flip may not leave a
    // triangle with a smaller angle than acos(floorCos) unless one was already that thin.
    size_t equalizeValences(double floorCos = 1.0) {
        size_t count = 0;
        // Valences and targets once per pass (flips keep them up to date): OpenMesh counts a
        // valence by circulating, which was a sixth of the remesh's time when done per edge.
        std::vector<int> valence(m.n_vertices()), target(m.n_vertices());
        for (auto v : m.vertices()) {
            valence[size_t(v.idx())] = int(m.valence(v));
            target[size_t(v.idx())] = targetValence(v);
        }
        for (auto e : m.edges()) {
            if (feature(e) || !edgeEditable(e)) continue;
            const auto h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
            const auto a = m.to_vertex_handle(h0), b = m.to_vertex_handle(h1);
            const auto c = m.to_vertex_handle(m.next_halfedge_handle(h0));
            const auto d = m.to_vertex_handle(m.next_halfedge_handle(h1));
            auto dev = [&](VertexHandle v, int delta) {
                return std::abs(valence[size_t(v.idx())] + delta - target[size_t(v.idx())]);
            };
            const int before = dev(a, 0) + dev(b, 0) + dev(c, 0) + dev(d, 0);
            const int after = dev(a, -1) + dev(b, -1) + dev(c, 1) + dev(d, 1);
            if (after > before) continue;
            // A flip that leaves the valences' deviation as it is still goes ahead when it widens
            // the two triangles' smallest angle clearly (its cosine falls by kTieCos): a pair of
            // valence 5 and 7 then drifts to where it lies better and can meet a pair that
            // cancels it, instead of staying where the last flip left it (skirt at its mean L:
            // valence 6 89.5% -> 90.8%, worst angle 26.6° -> 27.2°).
            const bool tie = after == before;
            if (tie || floorCos < 1) {
                const Vec3 pa = m.point(a), pb = m.point(b), pc = m.point(c), pd = m.point(d);
                const double now =
                    std::max(smallestAngleCos(pa, pb, pc), smallestAngleCos(pa, pb, pd));
                const double then =
                    std::max(smallestAngleCos(pa, pc, pd), smallestAngleCos(pc, pb, pd));
                if (tie ? !(then < now - kTieCos) : then > std::max(now, floorCos)) continue;
            }
            if (!flipOk(e)) continue;
            m.flip(e);
            --valence[size_t(a.idx())];
            --valence[size_t(b.idx())];
            ++valence[size_t(c.idx())];
            ++valence[size_t(d.idx())];
            ++count;
        }
        return count;
    }

    // Closest point on the input curve (a boundary loop or a crease) of the hint segment, with the
    // interpolated rest position. It walks from the hint (the segment found last time) along the
    // curve to a local minimum, as closestOnReference does on the surface; when that ends far
    // away it scans the curve's segments (every segment without a hint).
    Vec3 projectBoundary(const Vec3& q, Vec3& rest, int& hint) const {
        auto test = [&](int i, double& t) {
            const Segment& s = m_boundary[size_t(i)];
            t = closestOnSegment(q, s.a, s.b);
            return (s.a + (s.b - s.a) * t - q).sqrnorm();
        };
        int best = -1;
        double bestD = std::numeric_limits<double>::infinity(), bestT = 0, t = 0;
        if (hint >= 0 && size_t(hint) < m_boundary.size()) {
            best = hint;
            bestD = test(best, bestT);
            for (int step = 0; step < 64 && (bestT == 0 || bestT == 1); ++step) {
                const Segment& s = m_boundary[size_t(best)];
                int next = best;
                double nextD = bestD, nextT = bestT;
                for (int n : {s.prev, s.next}) {
                    if (n < 0) continue;
                    const double d = test(n, t);
                    if (d < nextD) next = n, nextD = d, nextT = t;
                }
                if (next == best) break;
                best = next, bestD = nextD, bestT = nextT;
            }
        }
        if (best < 0 || bestD > 4 * m_high * m_high) {
            const int curve = best >= 0 ? m_boundary[size_t(best)].curve : -1;
            for (size_t i = 0; i < m_boundary.size(); ++i) {
                if (curve >= 0 && m_boundary[i].curve != curve) continue;
                const double d = test(int(i), t);
                if (d < bestD) best = int(i), bestD = d, bestT = t;
            }
        }
        hint = best;
        const Segment& s = m_boundary[size_t(best)];
        rest = s.restA + (s.restB - s.restA) * bestT;
        return s.a + (s.b - s.a) * bestT;
    }

    void relaxAndProject() {
        const size_t nv = m.n_vertices();
        std::vector<Vec3> target(nv);
        std::vector<char> moves(nv, 0);
        for (auto v : m.vertices()) {
            if (m.property(m_locked, v)) continue;
            Vec3 q(0, 0, 0);
            int n = 0;
            if (onCurve(v)) {
                for (auto g : m.voh_range(v)) {
                    if (!feature(m.edge_handle(g))) continue;
                    q += m.point(m.to_vertex_handle(g));
                    ++n;
                }
                if (n != 2) continue;
                target[size_t(v.idx())] = q / 2.0;
            } else {
                for (auto w : m.vv_range(v)) {
                    q += m.point(w);
                    ++n;
                }
                if (n == 0) continue;
                q /= double(n);
                const Vec3 nrm = m.normal(v);
                target[size_t(v.idx())] = q + nrm * (nrm | (m.point(v) - q));
            }
            moves[size_t(v.idx())] = 1;
        }
        projectUnlessThinning(moves, target);
    }

    // Projects each vertex marked in `moves` from its target, then undoes the moves of every
    // vertex of a face they left with a smaller angle than kMoveFloorAngle and than it had,
    // until none is (a few rounds: an undone move can spoil a neighbour's face). Judged once all
    // have moved, so a move that only works together with its neighbours' is kept. Without it,
    // two free vertices beside a fixed one could land in line (where a crease doubled back, or
    // over a filled hole's border) and make a face of area zero.
    void projectUnlessThinning(const std::vector<char>& moves, const std::vector<Vec3>& target) {
        m_layers.reset();  // the moves check their own, below
        static const double floorSin = std::sin(kMoveFloorAngle * M_PI / 180.0);
        static const double floor2 = floorSin * floorSin;
        const size_t nv = m.n_vertices();
        m_saved.resize(nv);
        m_moved.assign(nv, 0);
        for (auto v : m.vertices()) {
            const size_t i = size_t(v.idx());
            if (!moves[i]) continue;
            m_saved[i] = {m.point(v), m.rest(v), m.property(m_hint, v),
                          m.property(m_segmentHint, v)};
            // (The fan's normal from the positions as they are: the stored normals are stale
            // for the vertices the last pass made.)
            const Vec3 facing = onCurve(v) ? Vec3(0, 0, 0) : fanNormal(v);
            project(v, target[i]);
            m_moved[i] = 1;
            // A vertex that landed on a part of the input facing away from its own faces (the
            // other side of a tight fold, as at a garment's side seam, where front and back
            // meet at a sharp angle) goes back at once: its faces would bridge the gap.
            const int after = m.property(m_hint, v);
            if (after >= 0 && (m_refNormals[size_t(after)] | facing) < 0) putBack(v);
        }
        for (int round = 0; round < 8; ++round) {
            bool undone = false;
            for (auto f : m.faces()) {
                const auto h = m.halfedge_handle(f);
                const VertexHandle c[3] = {m.from_vertex_handle(h), m.to_vertex_handle(h),
                                           m.to_vertex_handle(m.next_halfedge_handle(h))};
                const size_t i0 = size_t(c[0].idx()), i1 = size_t(c[1].idx()),
                             i2 = size_t(c[2].idx());
                if (!m_moved[i0] && !m_moved[i1] && !m_moved[i2]) continue;
                const double now = smallestAngleSin2(m.point(c[0]), m.point(c[1]), m.point(c[2]));
                auto was = [&](size_t i, VertexHandle v) {
                    return m_moved[i] ? m_saved[i].point : m.point(v);
                };
                const Vec3 w0 = was(i0, c[0]), w1 = was(i1, c[1]), w2 = was(i2, c[2]);
                // Nor may a face turn by more than 60° (the collapses' bound): a vertex that lands
                // on the other layer of a tight fold turns its faces across the gap.
                const Vec3 nBefore = (w1 - w0) % (w2 - w0);
                const Vec3 nNow = (m.point(c[1]) - m.point(c[0])) % (m.point(c[2]) - m.point(c[0]));
                const bool turned = (nBefore | nNow) < 0.5 * nBefore.norm() * nNow.norm();
                if (!turned && (now >= floor2 || now >= smallestAngleSin2(w0, w1, w2))) continue;
                for (auto v : c) undone = putBack(v) || undone;
            }
            if (!undone) break;
        }
        undoCrossingMoves();
    }

    // The sum of v's faces' area vectors, from the current positions.
    Vec3 fanNormal(VertexHandle v) const {
        Vec3 n(0, 0, 0);
        for (auto f : m.vf_range(v)) {
            const auto h = m.halfedge_handle(f);
            const Vec3& a = m.point(m.from_vertex_handle(h));
            const Vec3& b = m.point(m.to_vertex_handle(h));
            const Vec3& c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
            n += (b - a) % (c - a);
        }
        return n;
    }

    // Undoes the moves that made a face pass through another one it shares no vertex with (a
    // vertex projected onto the other layer where two lie closer than an edge, a relaxation that
    // pushed a face through a tight fold): both faces' moved vertices go back, until no moved
    // face crosses anything. Each round builds a hierarchy over the faces (O(F log F)); a round
    // only undoes, so the rounds end, and with every move undone the mesh is as it was.
    void undoCrossingMoves() {
        if (!m_zones) return;
        const std::vector<char> zoned = facesInZones();
        std::vector<char> checked;
        std::vector<FaceIntersections::Query> fan;
        std::vector<FaceHandle> fanFaces;
        for (int round = 0; round < 16; ++round) {
            const FaceIntersections faces(m, &zoned);
            std::vector<VertexHandle> back;
            checked.assign(m.n_faces(), 0);
            // Every moved face is in the fan of a moved vertex: each fan is asked at once, and
            // only a fan that crosses something is searched face by face for what it crosses.
            for (auto v : m.vertices()) {
                if (!m_moved[size_t(v.idx())]) continue;
                fan.clear();
                fanFaces.clear();
                for (auto f : m.vf_range(v)) {
                    if (checked[size_t(f.idx())] || !zoned[size_t(f.idx())]) continue;
                    checked[size_t(f.idx())] = 1;
                    FaceIntersections::Query q{{}, {-1, -1, -1, -1}};
                    int k = 0;
                    for (auto w : m.fv_range(f)) {
                        if (k == 3) break;
                        q.skip[size_t(k)] = w.idx();
                        q.p[k++] = m.point(w);
                    }
                    if (k != 3) continue;
                    fan.push_back(q);
                    fanFaces.push_back(f);
                }
                if (fan.empty() || !faces.anyCrossing(fan)) continue;
                for (size_t i = 0; i < fan.size(); ++i) {
                    const auto& q = fan[i];
                    const std::vector<int> hit = faces.crossing(
                        q.p[0], q.p[1], q.p[2], std::span<const int>(q.skip.data(), 3));
                    if (hit.empty()) continue;
                    for (auto w : m.fv_range(fanFaces[i])) back.push_back(w);
                    for (int g : hit)
                        for (auto w : m.fv_range(FaceHandle(g))) back.push_back(w);
                }
            }
            bool undone = false;
            for (auto v : back) undone = putBack(v) || undone;
            if (!undone) break;
        }
    }

    // Puts a vertex moved by projectUnlessThinning back as it was; false if it had not moved.
    bool putBack(VertexHandle v) {
        const size_t i = size_t(v.idx());
        if (!m_moved[i]) return false;
        m.set_point(v, m_saved[i].point);
        m.rest(v) = m_saved[i].rest;
        m.property(m_hint, v) = m_saved[i].hint;
        m.property(m_segmentHint, v) = m_saved[i].segmentHint;
        m_moved[i] = 0;
        return true;
    }

    ClothMesh& m;
    const RemeshParams& p;
    OpenMesh::FPropHandleT<char> m_inRegion;
    OpenMesh::VPropHandleT<char> m_locked;
    OpenMesh::VPropHandleT<int> m_hint;  // the input triangle this vertex was last projected onto
    const std::vector<double>* m_refSizes = nullptr;
    OpenMesh::VPropHandleT<double> m_size;      // the sizing field at each vertex (when given)
    OpenMesh::VPropHandleT<int> m_segmentHint;  // the same for curve vertices and curve segments
    std::vector<char> m_edgeFeature;    // by edge: a boundary or crease edge kept as a curve
    std::vector<int> m_edgeSegment;     // by edge: for a curve edge, a segment of its input curve
    std::vector<char> m_vertexOnCurve;  // by vertex: a vertex of such an edge
    // The input surface: its points, and a BVH over it built only when a projection needs one
    // (a vertex without a hint, or a walk that ended far away): on small regions the build cost
    // more than all the walks.
    const TriangleBvh& bvh() const {
        if (!m_bvh) m_bvh = std::make_unique<TriangleBvh>(m_refPoints, m_refTris);
        return *m_bvh;
    }
    std::vector<Vec3> m_refPoints;
    mutable std::vector<uint32_t> m_ringMark;  // collapseOk's one-ring marks, by stamp
    mutable uint32_t m_ringStamp = 0;
    struct Saved {  // a vertex before projectUnlessThinning moved it
        Vec3 point, rest;
        int hint = -1, segmentHint = -1;
    };
    std::vector<Saved> m_saved;
    std::vector<char> m_moved;
    mutable std::unique_ptr<TriangleBvh> m_bvh;
    // The faces at the start of the collapse pass, for the collapses' and flips' checks that
    // no face passes through another (reset before vertices move).
    std::unique_ptr<FaceIntersections> m_layers;
    std::vector<char> m_layeredFace;  // by face: in a layered zone at the collapse pass's start
    mutable std::vector<FaceIntersections::Query> m_queries;  // targetOk's, kept for its buffer
    bool m_local = false;                                     // a region's remesh
    std::unique_ptr<TriangleBvh> m_zones;                     // see findLayeredZones; null: none
    std::vector<std::array<uint32_t, 3>> m_refTris;
    std::vector<int> m_refAcross;    // 3 per triangle: across corner k to k+1
    std::vector<Vec3> m_refNormals;  // by input triangle: its unit normal (zero: degenerate)
    std::vector<uint32_t> m_refFanStart, m_refFan;  // triangles around each input vertex
    std::vector<Vec3> m_refRest;
    std::vector<Segment> m_boundary;
    double m_length = 0, m_high = 0, m_low = 0;  // L, 4/3 L, 4/5 L
    // The longest edge a collapse may create, over the local target: 4/3, or kStuckGuard.
    double m_guard = 0;
};

double surfaceArea(const ClothMesh& mesh) {
    double area = 0;
    for (auto f : mesh.faces()) area += mesh.calc_face_area(f);
    return area;
}

void checkTarget(const ClothMesh& mesh, double L) {
    if (!std::isfinite(L) || L <= 0)
        throw InvalidInputError("the target edge length must be a positive number");
    const double faces = surfaceArea(mesh) / (std::sqrt(3.0) / 4.0 * L * L);
    if (faces > 2e7)
        throw InvalidInputError("an edge length of " + std::to_string(L) + " would make about " +
                                std::to_string(size_t(faces)) + " faces; choose a longer one");
}

// A face count is reached through the edge length an equilateral triangulation of the area
// would have, but the remesh's edges average 2-5% longer than L and coarsening leaves more of
// them long: the skirt (12,960 faces) asked for 11,000 made 9,848. (Scaling that first guess by
// kMeanEdgeOverTarget overshot instead, 12,544 -> 13,098 and 15,794 -> 16,958: the count jumps
// with L.) While a run misses by more
// than kFaceCountTolerance, another starts again from the input at a corrected L (first by the
// square root of the miss, as faces go as 1/L², then along the secant through the last two runs
// in log-log), up to kFaceCountRuns in all; the closest result is kept.
constexpr double kFaceCountTolerance = 0.03;
constexpr int kFaceCountRuns = 3;

// The curvature-adapted field: per input vertex, its length relative to L, found from the
// larger principal curvature |k| (smoothed twice, as the crest lines take it). For a given L:
// raw lengths c / sqrt(|k|), clamped to [adaptiveMin, adaptiveMax] L, graded along the input's
// edges (a vertex at most half its distance longer than a neighbour), and c set (four rounds)
// so that the field's faces, the area over each vertex's equilateral triangles, are those of L.
// The remesher reads it where each of its vertices projects onto the input (the barycentric mix
// over that input triangle), through its projection's own walk.
class CurvatureSizing {
public:
    explicit CurvatureSizing(const ClothMesh& input) {
        const auto pc = principalCurvatures(input, 2);
        m_k.resize(input.n_vertices());
        m_area.assign(input.n_vertices(), 0);
        std::vector<double> k(input.n_vertices());
        for (size_t i = 0; i < pc.size(); ++i) {
            k[i] = std::max(std::abs(pc[i].k1), std::abs(pc[i].k2));
            if (!std::isfinite(k[i])) k[i] = 0;  // (a degenerate ring: taken as flat)
        }
        // The estimate is poor on the boundary (a one-sided ring): a boundary vertex takes its
        // interior neighbours' largest. Then each vertex takes the largest of its ring, so that
        // the length asked for on an edge suits the more curved of its ends.
        for (auto v : input.vertices()) {
            if (!input.is_boundary(v)) continue;
            double inner = -1;
            for (auto u : input.vv_range(v))
                if (!input.is_boundary(u)) inner = std::max(inner, k[size_t(u.idx())]);
            if (inner >= 0) k[size_t(v.idx())] = inner;
        }
        for (auto v : input.vertices()) {
            double most = k[size_t(v.idx())];
            for (auto u : input.vv_range(v)) most = std::max(most, k[size_t(u.idx())]);
            m_k[size_t(v.idx())] = most;
        }
        for (auto f : input.faces()) {
            auto it = input.cfv_iter(f);
            const VertexHandle a = *it, b = *++it, c = *++it;
            const double area =
                0.5 *
                ((input.point(b) - input.point(a)) % (input.point(c) - input.point(a))).norm();
            for (VertexHandle v : {a, b, c}) m_area[size_t(v.idx())] += area / 3;
        }
        for (auto e : input.edges()) {
            const auto h = input.halfedge_handle(e, 0);
            m_edges.push_back({uint32_t(input.from_vertex_handle(h).idx()),
                               uint32_t(input.to_vertex_handle(h).idx()),
                               input.calc_edge_length(e)});
        }
    }

    // The field at scale L (lengths in model units per input vertex), and its largest value.
    double scale(double L, double lo, double hi) {
        const size_t n = m_k.size();
        double kMean = 0, areaSum = 0;
        for (size_t i = 0; i < n; ++i) kMean += m_k[i] * m_area[i], areaSum += m_area[i];
        kMean = areaSum > 0 ? kMean / areaSum : 0;
        // (A flat input has no curvature to follow: one length, L.)
        m_length.assign(n, L);
        if (!(kMean > 0) || !(areaSum > 0)) return L;
        const double floorK = 1e-3 * kMean;
        double c = L * std::sqrt(kMean);
        for (int round = 0; round < 4; ++round) {
            for (size_t i = 0; i < n; ++i)
                m_length[i] = std::clamp(c / std::sqrt(m_k[i] + floorK), lo * L, hi * L);
            for (int pass = 0; pass < 8; ++pass) {
                bool changed = false;
                for (const Edge& e : m_edges) {
                    double &a = m_length[e.a], &b = m_length[e.b];
                    const double reach = 0.5 * e.length;
                    if (a > b + reach) a = b + reach, changed = true;
                    if (b > a + reach) b = a + reach, changed = true;
                }
                if (!changed) break;
            }
            double faces = 0;
            for (size_t i = 0; i < n; ++i) faces += m_area[i] / (m_length[i] * m_length[i]);
            c *= std::sqrt(faces / (areaSum / (L * L)));
        }
        return *std::max_element(m_length.begin(), m_length.end());
    }

    const std::vector<double>& lengths() const { return m_length; }

private:
    struct Edge {
        uint32_t a, b;
        double length;
    };
    std::vector<double> m_k, m_area, m_length;
    std::vector<Edge> m_edges;
};

// One remesh of `work` at L, with the curvature field at that scale when there is one.
// One remesh of the whole of `work` at L, with the curvature field at that scale when there is
// one. Far coarser than the mesh is (L over 3 mean edges), it goes in stages first, each 2.5
// times coarser than the one before, two iterations each: the layer guard's reach and slack grow
// with L, and over a mesh still fine every check became a search of every face (the skirt to 100
// faces took 133 s in one go, 0.4 s in stages). The field is then taken from the staged mesh.
RemeshReport remeshAt(ClothMesh& work, const RemeshParams& params, double L,
                      CurvatureSizing* adaptive) {
    double mean = 0;
    for (auto e : work.edges()) mean += work.calc_edge_length(e);
    mean /= double(std::max<size_t>(1, work.n_edges()));
    RemeshParams stage = params;
    stage.iterations = 2;
    if (params.progress) stage.progress = [&params](double) { return params.progress(0); };
    bool staged = false;
    for (double at = 2.5 * mean; mean > 0 && L > 1.2 * at; at *= 2.5, staged = true) {
        Remesher r(work, stage, nullptr);
        r.run(at);
    }
    if (!adaptive) {
        Remesher r(work, params, nullptr);
        return r.run(L);
    }
    std::optional<CurvatureSizing> ofStaged;
    if (staged) ofStaged.emplace(work);
    CurvatureSizing& field = staged ? *ofStaged : *adaptive;
    const double longest = field.scale(L, params.adaptiveMin, params.adaptiveMax);
    Remesher r(work, params, nullptr, &field.lengths());
    RemeshReport report = r.run(longest);
    report.edgeLength = L;
    return report;
}

RemeshReport remeshToFaceCount(ClothMesh& mesh, const RemeshParams& params, double L,
                               CurvatureSizing* adaptive) {
    const double target = double(params.targetFaces);
    RemeshParams part = params;
    std::optional<ClothMesh> best;
    RemeshReport bestReport;
    double bestMiss = std::numeric_limits<double>::infinity();
    double lastL = 0, lastFaces = 0;
    for (int run = 0; run < kFaceCountRuns; ++run) {
        if (params.progress) {
            const double from = double(run) / kFaceCountRuns;
            part.progress = [&params, from](double f) {
                return params.progress(from + f / kFaceCountRuns);
            };
        }
        ClothMesh work = mesh;
        const RemeshReport report = remeshAt(work, part, L, adaptive);
        const double faces = double(work.n_faces());
        const double miss = std::abs(faces / target - 1);
        if (miss < bestMiss) {
            best.emplace(std::move(work));
            bestReport = report;
            bestMiss = miss;
        }
        if (bestMiss <= kFaceCountTolerance) break;
        // The slope of log faces over log L: -2 for a first correction, else the secant's.
        double slope = -2;
        if (lastL > 0 && L != lastL && faces > 0 && lastFaces > 0) {
            const double secant = std::log(faces / lastFaces) / std::log(L / lastL);
            if (secant < -0.5 && secant > -8) slope = secant;
        }
        lastL = L, lastFaces = faces;
        L *= std::exp(std::log(target / std::max(faces, 1.0)) / slope);
        checkTarget(mesh, L);
    }
    if (params.progress && !params.progress(1.0)) throw OperationCancelled();
    mesh = std::move(*best);
    return bestReport;
}

// The last line of defence: a remesh that ends with a position that is not a number is refused
// rather than handed on. (Seen once, from a zero-area triangle's closest point, since fixed in
// closestPointOnTriangle. The in-place variant's caller discards its patch on the error.)
void requireFinite(const ClothMesh& mesh) {
    for (auto v : mesh.vertices()) {
        const Vec3& p = mesh.point(v);
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
            throw TopologyError(
                "the remesh failed on this mesh (a degenerate triangle in it?); the mesh is "
                "unchanged");
    }
}

RemeshReport runRemesh(ClothMesh& mesh, const RemeshParams& params, const std::vector<int>* region,
                       bool inPlace = false) {
    if (mesh.n_faces() == 0) throw InvalidInputError("the mesh is empty");
    if (params.iterations < 0 || params.iterations > 100)
        throw InvalidInputError("iterations must be between 0 and 100");
    if (!(params.creaseAngle >= 0 && params.creaseAngle <= 180))
        throw InvalidInputError("the crease angle must be between 0 and 180 degrees");
    const double L = resolveEdgeLength(mesh, params);
    checkTarget(mesh, L);
    if (!(params.adaptiveMin > 0 && params.adaptiveMin <= 1 && params.adaptiveMax >= 1 &&
          params.adaptiveMax <= 100))
        throw InvalidInputError("the adaptive lengths must lie from 0 to 1 and from 1 to 100 L");
    std::optional<CurvatureSizing> adaptive;
    if (params.adaptive && !params.sizing && !region) adaptive.emplace(mesh);
    CurvatureSizing* field = adaptive ? &*adaptive : nullptr;
    if (params.targetFaces > 0 && params.edgeLength == 0 && !region)
        return remeshToFaceCount(mesh, params, L, field);
    if (!region) {
        ClothMesh work = mesh;  // the caller's mesh changes only on success
        const RemeshReport report = remeshAt(work, params, L, field);
        requireFinite(work);
        mesh = std::move(work);
        return report;
    }
    if (inPlace) {
        Remesher r(mesh, params, region);
        const RemeshReport report = r.run(L);
        requireFinite(mesh);
        return report;
    }
    ClothMesh work = mesh;  // the caller's mesh changes only on success
    RemeshReport report;
    {
        Remesher r(work, params, region);
        report = r.run(L);
    }
    requireFinite(work);
    mesh = std::move(work);
    return report;
}

}  // namespace

double edgeLengthForFaceCount(const ClothMesh& mesh, size_t faces) {
    if (faces == 0) throw InvalidInputError("the target face count must be positive");
    return std::sqrt(4.0 * surfaceArea(mesh) / (std::sqrt(3.0) * double(faces)));
}

double faceCountForEdgeLength(const ClothMesh& mesh, double L) {
    const double mean = kMeanEdgeOverTarget * L;
    return surfaceArea(mesh) / (std::sqrt(3.0) / 4.0 * mean * mean);
}

RemeshParams simulationRemeshParams(const ClothMesh& mesh) {
    RemeshParams p;
    // A closed-ish triangulation has about twice as many faces as vertices.
    const double fit = edgeLengthForFaceCount(mesh, 2 * kSimulationVertices);
    p.edgeLength = std::min(fit, computeStats(mesh).meanEdgeLength);
    return p;
}

double resolveEdgeLength(const ClothMesh& mesh, const RemeshParams& params) {
    if (!(params.edgeLength >= 0))
        throw InvalidInputError("the target edge length must be a positive number");
    if (params.edgeLength > 0) return params.edgeLength;
    if (params.targetFaces > 0) return edgeLengthForFaceCount(mesh, params.targetFaces);
    return computeStats(mesh).meanEdgeLength;
}

size_t flipForAngles(ClothMesh& m, const std::vector<char>& editable, int passes) {
    auto smallestCos = [](const Vec3& p, const Vec3& q, const Vec3& r) {
        auto corner = [](const Vec3& c, const Vec3& x, const Vec3& y) {
            const Vec3 u = x - c, w = y - c;
            const double n = std::sqrt(u.sqrnorm() * w.sqrnorm());
            return n > 0 ? (u | w) / n : 1.0;
        };
        return std::max({corner(p, q, r), corner(q, r, p), corner(r, p, q)});
    };
    double scale = 0;
    for (auto v : m.vertices()) scale = std::max(scale, m.point(v).norm());
    size_t flips = 0;
    for (int pass = 0; pass < passes; ++pass) {
        size_t made = 0;
        for (auto e : m.edges()) {
            if (m.is_boundary(e)) continue;
            const auto h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
            const auto f0 = m.face_handle(h0), f1 = m.face_handle(h1);
            if (!editable[size_t(f0.idx())] || !editable[size_t(f1.idx())]) continue;
            const Vec3 pa = m.point(m.to_vertex_handle(h0)), pb = m.point(m.to_vertex_handle(h1));
            const Vec3 pc = m.point(m.to_vertex_handle(m.next_halfedge_handle(h0)));
            const Vec3 pd = m.point(m.to_vertex_handle(m.next_halfedge_handle(h1)));
            const double before = std::max(smallestCos(pa, pb, pc), smallestCos(pa, pb, pd));
            const double after = std::max(smallestCos(pa, pc, pd), smallestCos(pc, pb, pd));
            // A clear gain only, so that two near-equal diagonals do not flip back and forth.
            if (after >= before - 1e-9 || !flipKeepsSurface(m, e, 1e-12 * scale * scale)) continue;
            m.flip(e);
            ++made;
        }
        flips += made;
        if (made == 0) break;
    }
    return flips;
}

std::vector<char> keptCreases(const ClothMesh& mesh, const RemeshParams& params) {
    ClothMesh work = mesh;
    const double L = resolveEdgeLength(work, params);
    return Remesher(work, params, nullptr).creases(L);
}

RemeshReport remeshIsotropic(ClothMesh& mesh, const RemeshParams& params) {
    return runRemesh(mesh, params, nullptr);
}

RemeshReport remeshRegion(ClothMesh& mesh, const std::vector<int>& faces,
                          const RemeshParams& params, RegionMode mode) {
    if (faces.empty()) throw InvalidInputError("the remesh region is empty");
    return runRemesh(mesh, params, &faces, mode == RegionMode::InPlace);
}

}  // namespace drapery
