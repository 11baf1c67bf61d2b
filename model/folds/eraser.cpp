#include "folds/eraser.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "errors.h"
#include "folds/fold_builder.h"
#include "geometry/camera.h"
#include "geometry/intersections.h"
#include "geometry/remeshing.h"
#include "geometry/smoothing.h"
#include "geometry/triangle_bvh.h"

namespace drapery {

namespace {

using Tri = std::array<uint32_t, 3>;

// The inner angle at v of a loop running counter-clockwise around n (inside on the left), in
// [0, 2π): the turn from the edge to the next vertex round to the edge to the previous one.
double innerAngle(const Vec3& prev, const Vec3& v, const Vec3& next, const Vec3& n) {
    Vec3 a = prev - v, b = next - v;
    a -= n * (a | n);  // measured in the hole's plane
    b -= n * (b | n);
    double t = std::atan2((b % a) | n, b | a);
    if (t < 0) t += 2 * M_PI;
    return t;
}

// Coordinates in the hole's plane (normal n): (u, w, n) is right-handed, so a loop running
// counter-clockwise around n runs counter-clockwise in (u, w).
struct HolePlane {
    Vec3 u, w;
    explicit HolePlane(const Vec3& n) {
        u = (std::abs(n[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)) % n;
        u.normalize();
        w = n % u;
    }
    std::array<double, 2> at(const Vec3& p) const { return {p | u, p | w}; }
};

using Point2 = std::array<double, 2>;

double cross2(const Point2& a, const Point2& b, const Point2& c) {
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

std::vector<Point2> projectLoop(const std::vector<uint32_t>& loop, const std::vector<Vec3>& points,
                                const HolePlane& plane, double& scale) {
    std::vector<Point2> q(loop.size());
    scale = 0;
    for (size_t i = 0; i < loop.size(); ++i) {
        q[i] = plane.at(points[loop[i]]);
        scale = std::max({scale, std::abs(q[i][0]), std::abs(q[i][1])});
    }
    return q;
}

// Whether the loop, seen in the hole's plane, crosses or touches itself: then no triangulation in
// that plane exists, and the front would build over itself. An area selected across a sharp fold
// (a hairpin) has such an outline from every side. Every pair of non-adjacent sides is tested
// (outlines have tens to hundreds of sides); a side seen end-on counts as touching.
bool outlineOverlapsInPlane(const std::vector<uint32_t>& loop, const std::vector<Vec3>& points,
                            const HolePlane& plane) {
    const size_t k = loop.size();
    double scale;
    const std::vector<Point2> q = projectLoop(loop, points, plane, scale);
    const double eps = 1e-12 * scale * scale;
    auto orient = [&](const Point2& a, const Point2& b, const Point2& c) {
        const double d = cross2(a, b, c);
        return d > eps ? 1 : d < -eps ? -1 : 0;
    };
    auto within = [](const Point2& a, const Point2& b, const Point2& c) {  // c in a-b's box
        return std::min(a[0], b[0]) <= c[0] && c[0] <= std::max(a[0], b[0]) &&
               std::min(a[1], b[1]) <= c[1] && c[1] <= std::max(a[1], b[1]);
    };
    for (size_t i = 0; i < k; ++i) {
        const Point2 &a = q[i], &b = q[(i + 1) % k];
        if (std::hypot(b[0] - a[0], b[1] - a[1]) <= 1e-9 * scale) return true;
        for (size_t j = i + 2; j < k; ++j) {
            if (i == 0 && j == k - 1) continue;  // adjacent through the loop's start
            const Point2 &c = q[j], &d = q[(j + 1) % k];
            const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
                      o4 = orient(c, d, b);
            if (o1 * o2 < 0 && o3 * o4 < 0) return true;
            if ((o1 == 0 && within(a, b, c)) || (o2 == 0 && within(a, b, d)) ||
                (o3 == 0 && within(c, d, a)) || (o4 == 0 && within(c, d, b)))
                return true;
        }
    }
    return false;
}

// Whether faces [first, end) triangulate the (simple) loop in the hole's plane without overlap:
// every triangle turns counter-clockwise and together they cover exactly the loop's area. The
// front guarantees neither on a strongly concave outline (a new vertex can land outside it).
bool fillCoversLoop(const std::vector<uint32_t>& loop, const std::vector<Vec3>& points,
                    const std::vector<Tri>& faces, size_t first, const HolePlane& plane) {
    double scale;
    const std::vector<Point2> q = projectLoop(loop, points, plane, scale);
    double area = 0;
    for (size_t i = 0; i < q.size(); ++i) area += cross2({0, 0}, q[i], q[(i + 1) % q.size()]);
    double covered = 0;
    for (size_t f = first; f < faces.size(); ++f) {
        const double a = cross2(plane.at(points[faces[f][0]]), plane.at(points[faces[f][1]]),
                                plane.at(points[faces[f][2]]));
        if (!(a > 1e-12 * area)) return false;
        covered += a;
    }
    return area > 0 && std::abs(covered - area) <= 1e-9 * area;
}

constexpr size_t kMaxEarClipping = 600;

// Ear clipping in the hole's plane: the fallback when the front fails on a concave outline. Cuts
// the smallest convex corner whose triangle holds no other loop vertex and whose closing edge is
// not taken; the patch's remeshing then refines the long triangles. When every ear left would
// close onto a kept edge, a new vertex inside the smallest such ear replaces its corner (two
// triangles), which gives its neighbours new diagonals. False if it cannot finish.
bool clipEars(std::vector<uint32_t> loop, std::vector<Vec3>& points, const HolePlane& plane,
              const std::unordered_set<uint64_t>& taken, std::vector<Tri>& faces) {
    double scale;
    std::vector<Point2> q = projectLoop(loop, points, plane, scale);
    const double eps = 1e-12 * scale * scale;
    const Vec3 n = plane.u % plane.w;
    const size_t limit = 8 * loop.size() + 64;  // each step cuts an ear or adds one vertex
    for (size_t step = 0; loop.size() > 3; ++step) {
        if (step > limit) return false;
        const size_t k = loop.size();
        size_t best = k, blocked = k;  // the smallest ear, and the smallest one onto a kept edge
        double bestAngle = 0, blockedAngle = 0;
        for (size_t i = 0; i < k; ++i) {
            const size_t a = (i + k - 1) % k, b = (i + 1) % k;
            if (cross2(q[a], q[i], q[b]) <= eps) continue;
            bool empty = true;
            for (size_t j = 0; j < k && empty; ++j) {
                if (j == a || j == i || j == b) continue;
                empty = !(cross2(q[a], q[i], q[j]) >= -eps && cross2(q[i], q[b], q[j]) >= -eps &&
                          cross2(q[b], q[a], q[j]) >= -eps);
            }
            if (!empty) continue;
            const double angle = innerAngle(points[loop[a]], points[loop[i]], points[loop[b]], n);
            if (taken.count(edgeKey(loop[a], loop[b]))) {
                if (blocked == k || angle < blockedAngle) blocked = i, blockedAngle = angle;
            } else if (best == k || angle < bestAngle) {
                best = i, bestAngle = angle;
            }
        }
        if (best < k) {
            faces.push_back({loop[(best + k - 1) % k], loop[best], loop[(best + 1) % k]});
            loop.erase(loop.begin() + long(best));
            q.erase(q.begin() + long(best));
            continue;
        }
        if (blocked == k) return false;
        const size_t a = (blocked + k - 1) % k, b = (blocked + 1) % k;
        const uint32_t id = uint32_t(points.size());
        points.push_back((points[loop[a]] + points[loop[blocked]] + points[loop[b]]) / 3.0);
        faces.push_back({loop[a], loop[blocked], id});
        faces.push_back({loop[blocked], loop[b], id});
        loop[blocked] = id;
        q[blocked] = plane.at(points[id]);
    }
    faces.push_back({loop[0], loop[1], loop[2]});
    return true;
}

// The cosine of the triangle's smallest angle (the one opposite its shortest side, by the law of
// cosines); 1 for a degenerate triangle. One square root instead of three arc cosines per face.
double cosOfMinAngle(const Vec3& a, const Vec3& b, const Vec3& c) {
    double e[3] = {(b - c).sqrnorm(), (c - a).sqrnorm(), (a - b).sqrnorm()};
    std::sort(e, e + 3);
    const double d = 2.0 * std::sqrt(e[1] * e[2]);
    return d > 0 ? std::clamp((e[1] + e[2] - e[0]) / d, -1.0, 1.0) : 1.0;
}

// Fills one hole loop (vertex ids, counter-clockwise around n) by the minimum-angle advancing
// front, appending new vertices to points and the triangles to faces. Closing a corner joins its
// two neighbours; taken (a, b) lists the pairs of loop vertices already joined by an edge the
// erase keeps, which a closing may not join again (that edge would get a third face). Such a
// corner waits, and the next smallest angle goes first. False when the front cannot go on (every
// corner waits, or it went round without closing: it crossed itself); the caller then discards
// what it appended.
bool advancingFront(std::vector<uint32_t> loop, const Vec3& n, std::vector<Vec3>& points,
                    std::vector<Tri>& faces, const std::unordered_set<uint64_t>& taken) {
    const size_t start = loop.size();
    // Inner angles are cached per loop position; each step changes only the corner it works on
    // and its two neighbours.
    std::vector<double> angle(loop.size());
    auto angleAt = [&](size_t i) {
        const size_t k = loop.size();
        return innerAngle(points[loop[(i + k - 1) % k]], points[loop[i]], points[loop[(i + 1) % k]],
                          n);
    };
    for (size_t i = 0; i < loop.size(); ++i) angle[i] = angleAt(i);
    size_t guard = 0;
    while (loop.size() > 3) {
        if (++guard > 40 * start + 1000) return false;
        const size_t k = loop.size();
        // Whether corner i closes (joins its neighbours) or grows a new vertex on its bisector,
        // in the plane of the hole at the mean edge length, and where.
        auto decide = [&](size_t i, Vec3& added) {
            if (angle[i] < M_PI / 2 || k == 4) return true;
            const Vec3 P = points[loop[(i + k - 1) % k]], V = points[loop[i]],
                       Q = points[loop[(i + 1) % k]];
            Vec3 b = Q - V;
            b -= n * (b | n);
            if (b.norm() <= 0) return true;
            b.normalize();
            const double len = 0.5 * ((P - V).norm() + (Q - V).norm()), half = 0.5 * angle[i];
            added = V + (std::cos(half) * b + std::sin(half) * (n % b)) * len;
            // Too close to another part of the front: close the corner instead.
            const double near2 = 0.25 * len * len;
            for (size_t j = 0; j < k; ++j) {
                const size_t d = (j + k - i) % k;
                if (d > 1 && d < k - 1 && (points[loop[j]] - added).sqrnorm() < near2) return true;
            }
            return false;
        };
        std::vector<char> waits(k, 0);
        size_t best;
        bool join;
        Vec3 added;
        while (true) {
            best = k;
            for (size_t i = 0; i < k; ++i)
                if (!waits[i] && (best == k || angle[i] < angle[best])) best = i;
            if (best == k) return false;
            join = decide(best, added);
            if (!join || !taken.count(edgeKey(loop[(best + k - 1) % k], loop[(best + 1) % k])))
                break;
            waits[best] = 1;
        }
        const uint32_t p = loop[(best + k - 1) % k], v = loop[best], q = loop[(best + 1) % k];
        size_t touched;
        if (join) {
            faces.push_back({p, v, q});
            loop.erase(loop.begin() + long(best));
            angle.erase(angle.begin() + long(best));
            touched = best;  // the old next now sits at best
        } else {
            const uint32_t w = uint32_t(points.size());
            points.push_back(added);
            faces.push_back({p, v, w});
            faces.push_back({v, q, w});
            loop[best] = w;
            touched = best;
        }
        const size_t m = loop.size();
        for (size_t d : {m - 1, size_t(0), size_t(1)}) {
            const size_t i = (touched + d) % m;
            angle[i] = angleAt(i);
        }
    }
    faces.push_back({loop[0], loop[1], loop[2]});
    return true;
}

// Thin-plate fairing: the free vertices solve L D^-1 L x = 0 (uniform graph Laplacian), the others
// (the frame: the outline ring and the ring of faces around it) fixed — two fixed rings make the
// patch meet the surrounding surface with matching slope.
void fairPatch(ClothMesh& m, const std::vector<char>& free) {
    const int n = int(m.n_vertices());
    std::vector<int> index(size_t(n), -1);
    int nf = 0;
    // Boundary vertices (a hem the area reached) stay on the hem where the remesh put them.
    for (int v = 0; v < n; ++v)
        if (free[size_t(v)] && !m.is_boundary(VertexHandle(v))) index[size_t(v)] = nf++;
    if (nf == 0) return;
    using Sparse = Eigen::SparseMatrix<double>;
    // K = L D^-1 L with L = D - A the graph Laplacian: the uniform bi-Laplacian, symmetric so the
    // free block is positive definite (Cholesky instead of LU). Assembled row by row for the free
    // vertices only: K_ii = d_i + sum over neighbours k of 1/d_k, K_ik = -2 for a neighbour, and
    // every j two steps away gets 1/d_k for each k between them (forming L D^-1 L as sparse
    // products over the whole frame took most of the fairing's time).
    std::vector<uint32_t> start(size_t(n) + 1, 0), ring;
    for (int v = 0; v < n; ++v) {
        for (auto w : m.vv_range(VertexHandle(v))) ring.push_back(uint32_t(w.idx()));
        start[size_t(v) + 1] = uint32_t(ring.size());
    }
    auto degree = [&](uint32_t v) { return double(start[v + 1] - start[v]); };
    std::vector<Eigen::Triplet<double>> at;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nf, 3);
    std::vector<int> slot(size_t(n), -1);
    std::vector<std::pair<uint32_t, double>> row;
    for (int i = 0; i < n; ++i) {
        const int r = index[size_t(i)];
        if (r < 0) continue;
        row.clear();
        auto add = [&](uint32_t j, double value) {
            if (slot[j] < 0) {
                slot[j] = int(row.size());
                row.push_back({j, 0.0});
            }
            row[size_t(slot[j])].second += value;
        };
        add(uint32_t(i), degree(uint32_t(i)));
        for (uint32_t a = start[size_t(i)]; a < start[size_t(i) + 1]; ++a) {
            const uint32_t k = ring[a];
            const double inv = 1.0 / degree(k);
            add(k, -2.0);
            for (uint32_t b = start[k]; b < start[k + 1]; ++b) add(ring[b], inv);
        }
        for (const auto& [j, value] : row) {
            slot[j] = -1;
            if (index[j] >= 0) {
                at.emplace_back(r, index[j], value);
            } else {
                const Vec3& p = m.point(VertexHandle(int(j)));
                for (int d = 0; d < 3; ++d) rhs(r, d) -= value * p[d];
            }
        }
    }
    Sparse A(nf, nf);
    A.setFromTriplets(at.begin(), at.end());
    Eigen::SimplicialLDLT<Sparse> solver;
    solver.compute(A);
    if (solver.info() != Eigen::Success) return;  // keep the remeshed patch as it is
    const Eigen::MatrixXd x = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !x.allFinite()) return;
    for (auto v : m.vertices())
        if (index[size_t(v.idx())] >= 0) {
            const int i = index[size_t(v.idx())];
            m.set_point(v, Vec3(x(i, 0), x(i, 1), x(i, 2)));
        }
}

}  // namespace

std::vector<int> facesInSphere(const ClothMesh& mesh, const Vec3& centre, double radius) {
    std::vector<int> out;
    for (auto f : mesh.faces())
        if ((mesh.calc_face_centroid(f) - centre).norm() <= radius) out.push_back(f.idx());
    return out;
}

std::vector<int> facesInLasso(const ClothMesh& mesh, const CameraState& camera, double width,
                              double height, const std::vector<std::array<double, 2>>& polygon) {
    if (polygon.size() < 3) throw InvalidInputError("a lasso needs at least three points");
    auto inside = [&](double x, double y) {
        bool in = false;
        for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
            const auto& a = polygon[i];
            const auto& b = polygon[j];
            if ((a[1] > y) != (b[1] > y) && x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0])
                in = !in;
        }
        return in;
    };
    const TriangleBvh bvh(mesh);
    std::vector<int> out;
    for (auto f : mesh.faces()) {
        const Vec3 c = mesh.calc_face_centroid(f);
        double x, y;
        if (!projectToScreen(camera, width, height, c, x, y) || !inside(x, y)) continue;
        // Visible: the first hit along the ray through the centroid is this face (or right at it).
        const Vec3 dir = (c - camera.position).normalized();
        const auto hit = bvh.raycast(camera.position, dir);
        if (hit.triangle == f.idx() ||
            (hit.triangle >= 0 && hit.t >= (c - camera.position).norm() * (1 - 1e-6)))
            out.push_back(f.idx());
    }
    return out;
}

namespace {

// One erase, phase by phase (paper §3.2.1, Algorithm 1, and the refinements around it); the
// phases share what they find through the members, in the order eraseFaces calls them.
class Erasure {
public:
    Erasure(ClothMesh& mesh, std::vector<Fold>& folds, const EraseParams& params)
        : mesh(mesh), folds(folds), params(params), nf(mesh.n_faces()), nv(mesh.n_vertices()) {}

    void select(const std::vector<int>& faceList);
    void addFloatingIslands();
    void findOutlines();
    void markDeletedVertices();
    void fillHoles();
    void buildPatch();
    void refinePatch();
    void assemble();
    void updateFolds();
    void commit();
    EraseReport report;

private:
    ClothMesh& mesh;
    std::vector<Fold>& folds;
    const EraseParams& params;
    const size_t nf, nv;
    std::vector<char> selected;  // per face: erased
    std::vector<int> region;     // per face: its connected selected area, or -1
    int regions = 0;
    std::vector<std::vector<uint32_t>> loops;  // each area's outline
    std::vector<int> loopRegion;
    std::vector<char> drop;  // per vertex: inside the selection
    std::set<int32_t> removedFolds, shortenedFolds;
    MeshSnapshot s;             // the mesh before the erase
    std::vector<Vec3> normals;  // per area: its vector area
    std::vector<Vec3> points;   // the snapshot's points, then the fill's
    std::vector<Tri> added;     // the fill
    std::vector<char> onRing;   // per vertex: on an outline
    std::vector<uint32_t> ring;
    size_t frameFaces = 0;  // the patch's first faces are its frame
    ClothMesh patch;
    OpenMesh::VPropHandleT<int> origin;  // full id + 1; 0 for vertices the remesh made
    OpenMesh::FPropHandleT<int> isFrame;
    std::vector<char> free;  // per patch vertex: free to move
    std::vector<int> oldToNew;
    MeshSnapshot out;
    std::vector<Fold> keptFolds;
};

void Erasure::select(const std::vector<int>& faceList) {
    if (nf == 0) throw InvalidInputError("the mesh has no faces");
    if (faceList.empty()) throw InvalidInputError("nothing is selected to erase");
    if (params.remeshPasses < 0 || params.remeshPasses > 20 || params.smoothPasses < 0 ||
        params.smoothPasses > 100)
        throw InvalidInputError(
            "remesh passes must lie in [0, 20] and smoothing passes in [0, 100]");
    selected.assign(nf, 0);
    for (int f : faceList) {
        if (f < 0 || size_t(f) >= nf)
            throw InvalidInputError("face " + std::to_string(f) + " does not exist (the mesh has " +
                                    std::to_string(nf) + ")");
        selected[size_t(f)] = 1;
    }
}

void Erasure::addFloatingIslands() {
    // Unselected islands (components of unselected faces that are not the largest and do not
    // reach the cloth's boundary) would float once their surroundings are gone: erase them too.
    {
        std::vector<int> component(nf, -1);
        std::vector<size_t> size;
        std::vector<char> touchesBoundary;
        for (size_t seed = 0; seed < nf; ++seed) {
            if (selected[seed] || component[seed] >= 0) continue;
            const int id = int(size.size());
            size.push_back(0);
            touchesBoundary.push_back(0);
            std::vector<size_t> stack{seed};
            component[seed] = id;
            while (!stack.empty()) {
                const FaceHandle f(int(stack.back()));
                stack.pop_back();
                ++size[size_t(id)];
                // The face's three halfedges by their links (the circulator costs more than the
                // walk).
                HalfedgeHandle h = mesh.halfedge_handle(f);
                for (int k = 0; k < 3; ++k, h = mesh.next_halfedge_handle(h)) {
                    const auto g = mesh.face_handle(mesh.opposite_halfedge_handle(h));
                    if (!g.is_valid()) {
                        touchesBoundary[size_t(id)] = 1;
                        continue;
                    }
                    if (selected[size_t(g.idx())] || component[size_t(g.idx())] >= 0) continue;
                    component[size_t(g.idx())] = id;
                    stack.push_back(size_t(g.idx()));
                }
            }
        }
        if (size.empty())
            throw InvalidInputError("the selection covers the whole cloth; nothing would be left");
        const size_t largest = size_t(std::max_element(size.begin(), size.end()) - size.begin());
        for (size_t f = 0; f < nf; ++f) {
            const int c = component[f];
            if (c >= 0 && size_t(c) != largest && !touchesBoundary[size_t(c)]) selected[f] = 1;
        }
        for (size_t c = 0; c < size.size(); ++c)
            if (c != largest && !touchesBoundary[c]) ++report.islandsErased;
    }
}

void Erasure::findOutlines() {
    // Connected selected regions, each with its boundary loop(s) made of the halfedges of its
    // faces whose other side is not in it (a cut edge or the cloth's own boundary).
    region.assign(nf, -1);
    for (size_t seed = 0; seed < nf; ++seed) {
        if (!selected[seed] || region[seed] >= 0) continue;
        std::vector<size_t> stack{seed};
        region[seed] = regions;
        while (!stack.empty()) {
            const FaceHandle f(int(stack.back()));
            stack.pop_back();
            for (auto h : mesh.fh_range(f)) {
                const auto g = mesh.opposite_face_handle(h);
                if (!g.is_valid() || !selected[size_t(g.idx())] || region[size_t(g.idx())] >= 0)
                    continue;
                region[size_t(g.idx())] = regions;
                stack.push_back(size_t(g.idx()));
            }
        }
        ++regions;
    }
    auto isLoopEdge = [&](HalfedgeHandle h) {
        const auto f = mesh.face_handle(h);
        if (!f.is_valid() || !selected[size_t(f.idx())]) return false;
        const auto g = mesh.opposite_face_handle(h);
        return !g.is_valid() || region[size_t(g.idx())] != region[size_t(f.idx())];
    };
    std::unordered_map<int, HalfedgeHandle> outgoing;  // loop vertex -> its loop halfedge
    std::vector<HalfedgeHandle> loopEdges;
    // Loop edges lie on selected faces: visit those (in halfedge order) instead of the whole mesh.
    std::vector<HalfedgeHandle> candidates;
    for (size_t f = 0; f < nf; ++f)
        if (selected[f])
            for (auto h : mesh.fh_range(FaceHandle(int(f)))) candidates.push_back(h);
    std::sort(candidates.begin(), candidates.end());
    for (HalfedgeHandle h : candidates) {
        if (!isLoopEdge(h)) continue;
        const int v = mesh.from_vertex_handle(h).idx();
        if (outgoing.count(v))
            throw InvalidInputError("the selected area touches itself at vertex " +
                                    std::to_string(v) + "; grow or shrink the selection there");
        outgoing[v] = h;
        loopEdges.push_back(h);
    }
    {
        std::unordered_set<int> used;
        for (HalfedgeHandle h0 : loopEdges) {
            if (used.count(h0.idx())) continue;
            std::vector<uint32_t> loop;
            HalfedgeHandle h = h0;
            do {
                used.insert(h.idx());
                loop.push_back(uint32_t(mesh.from_vertex_handle(h).idx()));
                h = outgoing.at(mesh.to_vertex_handle(h).idx());
            } while (h != h0 && loop.size() <= loopEdges.size());
            loops.push_back(std::move(loop));
            loopRegion.push_back(region[size_t(mesh.face_handle(h0).idx())]);
        }
    }
    for (int r = 0; r < regions; ++r)
        if (std::count(loopRegion.begin(), loopRegion.end(), r) != 1)
            throw InvalidInputError(
                "a selected area goes all the way around the cloth (its outline has two loops); "
                "erase it in two parts");
}

void Erasure::markDeletedVertices() {
    // Vertices to delete: those inside the selection. Boundary vertices of the cloth stay: they
    // are on the loop, and the fill re-covers the boundary edges.
    drop.assign(nv, 0);
    std::vector<char> touched(nv, 0);
    for (size_t f = 0; f < nf; ++f)
        if (selected[f])
            for (auto v : mesh.fv_range(FaceHandle(int(f)))) touched[size_t(v.idx())] = 1;
    for (auto v : mesh.vertices()) {
        if (!touched[size_t(v.idx())] || mesh.is_boundary(v)) continue;
        bool inside = true;
        for (auto f : mesh.vf_range(v))
            if (!selected[size_t(f.idx())]) inside = false;
        drop[size_t(v.idx())] = inside ? 1 : 0;
    }
    std::set<int32_t> editable;
    for (const Fold& f : folds)
        if (f.editable()) editable.insert(f.id);
    for (auto v : mesh.vertices()) {
        if (!drop[size_t(v.idx())]) continue;
        if (mesh.pinned(v)) ++report.pinsDropped;
        // A baked fold is only marks on vertices: one of them erased removes it.
        if (mesh.fold(v) != kNoFold && !editable.count(mesh.fold(v)))
            removedFolds.insert(mesh.fold(v));
    }
    // An editable fold loses the part of its band inside the area; with three or more vertices
    // of its ridge left it stays, shorter, else it goes.
    for (const Fold& f : folds) {
        if (!f.editable()) continue;
        size_t lost = 0, ridgeLeft = 0;
        for (uint32_t v : f.band) lost += v < nv && drop[v] ? 1 : 0;
        for (uint32_t v : f.chain) ridgeLeft += v < nv && !drop[v] ? 1 : 0;
        if (lost == 0) continue;
        (ridgeLeft >= 3 ? shortenedFolds : removedFolds).insert(f.id);
    }
}

void Erasure::fillHoles() {
    // Fill every loop, in the plane of its region.
    s = takeSnapshot(mesh);
    normals.assign(size_t(regions), Vec3(0, 0, 0));
    for (auto f : mesh.faces())
        if (selected[size_t(f.idx())])
            normals[size_t(region[size_t(f.idx())])] +=
                mesh.calc_face_normal(f) * mesh.calc_face_area(f);
    // Edges the erase keeps (on an unselected face) between two outline vertices: a fill may not
    // make them again. An outline that folds over itself in the hole's plane would otherwise
    // close a corner onto a kept triangle (found on a draped skirt).
    std::unordered_set<uint64_t> taken;
    {
        std::vector<char> onLoop(nv, 0);
        for (const auto& loop : loops)
            for (uint32_t v : loop) onLoop[v] = 1;
        for (const auto& loop : loops)
            for (uint32_t v : loop)
                for (auto h : mesh.voh_range(VertexHandle(int(v)))) {
                    const uint32_t w = uint32_t(mesh.to_vertex_handle(h).idx());
                    const auto f = mesh.face_handle(h), g = mesh.opposite_face_handle(h);
                    const bool kept = (f.is_valid() && !selected[size_t(f.idx())]) ||
                                      (g.is_valid() && !selected[size_t(g.idx())]);
                    if (onLoop[w] && kept) taken.insert(edgeKey(v, w));
                }
    }
    // The plane each hole is filled in: the area's mean normal (its outline's vector area, the
    // direction it looks largest from) when the outline seen along it is simple; otherwise the
    // first of its faces' own normals (up to 48 of them, spread over the area) along which it is,
    // turned so that the outline runs counter-clockwise. An area over a fold can cross itself
    // seen along its mean normal yet not along a face's.
    std::vector<std::vector<Vec3>> faceNormals(static_cast<size_t>(regions));
    for (size_t f = 0; f < nf; ++f)
        if (selected[f])
            faceNormals[size_t(region[f])].push_back(mesh.calc_face_normal(FaceHandle(int(f))));
    auto fillNormal = [&](const std::vector<uint32_t>& loop, const Vec3& mean,
                          const std::vector<Vec3>& faces) {
        std::vector<Vec3> candidates;
        if (mean.norm() > 0) candidates.push_back(mean.normalized());
        // Each test costs k² for an outline of k sides: a long outline tries fewer directions
        // (3,000 sides: four).
        const double k = double(loop.size());
        const size_t tries = size_t(std::clamp(4e7 / (k * k), 0.0, 48.0));
        const size_t stride = std::max<size_t>(1, faces.size() / std::max<size_t>(tries, 1));
        for (size_t j = 0; tries > 0 && j < faces.size(); j += stride)
            if (faces[j].norm() > 0) candidates.push_back(faces[j].normalized());
        for (Vec3 n : candidates) {
            const HolePlane plane(n);
            if (outlineOverlapsInPlane(loop, s.points, plane)) continue;
            double area = 0;
            for (size_t j = 0; j < loop.size(); ++j) {
                const auto a = plane.at(s.points[loop[j]]),
                           b = plane.at(s.points[loop[(j + 1) % loop.size()]]);
                area += a[0] * b[1] - a[1] * b[0];
            }
            return area > 0 ? n : -n;
        }
        throw InvalidInputError(
            "the selected area folds over itself (seen from any side its outline crosses "
            "itself), so it cannot be filled flat; erase each side of the fold on its own");
    };
    points = s.points;
    for (size_t i = 0; i < loops.size(); ++i) {
        const Vec3 n = fillNormal(loops[i], normals[size_t(loopRegion[i])],
                                  faceNormals[size_t(loopRegion[i])]);
        const HolePlane plane(n);
        const size_t pointsBefore = points.size(), facesBefore = added.size();
        if (advancingFront(loops[i], n, points, added, taken) &&
            fillCoversLoop(loops[i], points, added, facesBefore, plane))
            continue;
        points.resize(pointsBefore);
        added.resize(facesBefore);
        // Ear clipping costs up to k³ on an outline of k sides: only for outlines that take well
        // under a second.
        if (loops[i].size() > kMaxEarClipping || !clipEars(loops[i], points, plane, taken, added))
            throw InvalidInputError(
                "the hole's outline is too irregular to fill; grow or shrink the selection");
    }
    report.holes = loops.size();
    for (char c : selected) report.facesRemoved += c ? 1 : 0;
}

void Erasure::buildPatch() {
    // The patch is remeshed and smoothed as a small mesh of its own — the fill plus a frame of
    // the unselected faces around its outline, which keeps the outline fixed — so the cost
    // follows the patch, not the cloth; then the whole mesh is rebuilt once.
    onRing.assign(nv, 0);  // loop vertices are all original ones
    for (const auto& loop : loops)
        for (uint32_t v : loop)
            if (!onRing[v]) {
                onRing[v] = 1;
                ring.push_back(v);
            }
    std::vector<Tri> frame;
    for (size_t f = 0; f < nf; ++f) {
        if (selected[f]) continue;
        const Tri& t = s.faces[f];
        if (onRing[t[0]] || onRing[t[1]] || onRing[t[2]]) frame.push_back(t);
    }
    std::unordered_map<uint32_t, uint32_t> toSub;  // full (pre-erase numbering + fill) -> sub
    MeshSnapshot sub;
    auto subVertex = [&](uint32_t v) {
        auto it = toSub.find(v);
        if (it != toSub.end()) return it->second;
        const uint32_t id = uint32_t(sub.points.size());
        toSub[v] = id;
        sub.points.push_back(points[v]);
        sub.rest.push_back(v < nv ? s.rest[v] : points[v]);
        sub.pinned.push_back(v < nv ? s.pinned[v] : 0);
        sub.fold.push_back(kNoFold);
        return id;
    };
    for (const Tri& t : frame)
        sub.faces.push_back({subVertex(t[0]), subVertex(t[1]), subVertex(t[2])});
    frameFaces = sub.faces.size();
    for (const Tri& t : added)
        sub.faces.push_back({subVertex(t[0]), subVertex(t[1]), subVertex(t[2])});
    std::vector<uint32_t> fromSub(sub.points.size());
    for (const auto& [full, id] : toSub) fromSub[id] = full;
    restoreSnapshot(patch, sub);
    patch.add_property(origin);
    patch.add_property(isFrame);
    for (auto v : patch.vertices()) patch.property(origin, v) = int(fromSub[size_t(v.idx())]) + 1;
    for (auto f : patch.faces()) patch.property(isFrame, f) = size_t(f.idx()) < frameFaces ? 1 : 0;
}

void Erasure::refinePatch() {
    RemeshParams rp;
    if (params.remeshPasses > 0) {
        std::vector<int> region;
        for (size_t f = frameFaces; f < patch.n_faces(); ++f) region.push_back(int(f));
        double sum = 0, shortest = std::numeric_limits<double>::infinity(), longest = 0;
        size_t count = 0;
        // Each border vertex's own length: the mean of its two border edges.
        std::vector<Vec3> at;
        std::vector<double> length;
        for (const auto& loop : loops)
            for (size_t i = 0; i < loop.size(); ++i) {
                const size_t n = loop.size();
                const double next = (s.points[loop[i]] - s.points[loop[(i + 1) % n]]).norm(),
                             prev = (s.points[loop[i]] - s.points[loop[(i + n - 1) % n]]).norm();
                sum += next;
                ++count;
                at.push_back(s.points[loop[i]]);
                length.push_back(0.5 * (next + prev));
                shortest = std::min(shortest, length.back());
                longest = std::max(longest, length.back());
            }
        rp.edgeLength = sum / double(std::max<size_t>(count, 1));
        // A hole whose border is graded (a fold's refinement beside coarse cloth) is filled
        // graded too: the length wanted at a point is the border's, weighted by inverse squared
        // distance (Shepard), so the fill neither crowds the coarse side with slivers nor leaves
        // long triangles against the fine one (one length there made faces of 0.44°).
        if (longest > 1.5 * shortest) {
            rp.edgeLength = longest;
            rp.sizing = [at, length, floor = 1e-6 * shortest * shortest](const Vec3& q) {
                double wsum = 0, lsum = 0;
                for (size_t i = 0; i < at.size(); ++i) {
                    const double w = 1.0 / ((at[i] - q).sqrnorm() + floor);
                    wsum += w;
                    lsum += w * length[i];
                }
                return lsum / wsum;
            };
        }
        rp.iterations = params.remeshPasses;
        rp.creaseAngle = 180;  // the fill is to come out smooth, whatever angles it was built with
        remeshRegion(patch, region, rp, RegionMode::InPlace);  // the patch is ours to discard
    }
    // Patch vertices (free to smooth): not on any frame face. (Recomputed after a remesh, which
    // adds vertices and renumbers them.)
    auto findFree = [&] {
        free.assign(patch.n_vertices(), 1);
        for (auto f : patch.faces())
            if (patch.property(isFrame, f))
                for (auto v : patch.fv_range(f)) free[size_t(v.idx())] = 0;
    };
    findFree();
    if (params.fair) {
        {
            // The fairing may not push the patch through the frame or itself.
            std::vector<Vec3> before = positions(patch);
            fairPatch(patch, free);
            std::vector<Vec3> after = positions(patch);
            setPositions(patch, before);
            keepFromCrossing(patch, after);
            setPositions(patch, after);
        }
        // The fairing moves the flat fill's vertices onto a curved surface, which squeezes some
        // triangles (over strongly curved holes on the draped skirt down to 3°). One more remesh
        // iteration onto the faired surface evens the vertices out, and flips for larger angles
        // then undo the thin triangles its valence flips leave (over 180 erases on the skirt:
        // worst 3.2° as faired, 9.3° remeshed, 16.2° remeshed and flipped).
        if (params.remeshPasses > 0) {
            std::vector<int> region;
            for (auto f : patch.faces())
                if (!patch.property(isFrame, f)) region.push_back(f.idx());
            rp.iterations = 1;
            remeshRegion(patch, region, rp, RegionMode::InPlace);
            findFree();
        }
        std::vector<char> editable(patch.n_faces(), 0);
        for (auto f : patch.faces()) editable[size_t(f.idx())] = patch.property(isFrame, f) ? 0 : 1;
        flipForAngles(patch, editable);
    } else if (params.smoothPasses > 0) {
        SmoothParams sp;
        sp.iterations = params.smoothPasses;
        std::vector<Vec3> after = smoothTaubin(patch, sp, free);
        keepFromCrossing(patch, after);
        setPositions(patch, after);
    }
}

void Erasure::assemble() {
    // The whole mesh: the unselected faces and the patch's faces; deleted vertices go, the patch's
    // own vertices come last.
    out = keepVertices(s, drop, oldToNew);
    for (int32_t& id : out.fold)
        if (removedFolds.count(id)) id = kNoFold;
    std::vector<uint32_t> patchToOut(patch.n_vertices());
    for (auto v : patch.vertices()) {
        const int o = patch.property(origin, v) - 1;
        if (o >= 0 && size_t(o) < nv) {
            if (oldToNew[size_t(o)] < 0) throw TopologyError("the patch kept a deleted vertex");
            const uint32_t kept = uint32_t(oldToNew[size_t(o)]);
            patchToOut[size_t(v.idx())] = kept;
            // A vertex of the cloth's own border inside the area stays, but the remesh may slide
            // it along that border (only a vertex whose faces are all the patch's can move): it
            // goes where the patch put it, or the patch's faces around it would be rebuilt on
            // its old place (a face of 0.28° beside a hem).
            out.points[kept] = patch.point(v);
            out.rest[kept] = patch.rest(v);
            continue;
        }
        patchToOut[size_t(v.idx())] = uint32_t(out.points.size());
        out.points.push_back(patch.point(v));
        out.rest.push_back(patch.rest(v));
        out.pinned.push_back(0);
        out.fold.push_back(kNoFold);
    }
    for (size_t f = 0; f < nf; ++f) {
        if (selected[f]) continue;
        const Tri& t = s.faces[f];
        out.faces.push_back(
            {uint32_t(oldToNew[t[0]]), uint32_t(oldToNew[t[1]]), uint32_t(oldToNew[t[2]])});
    }
    double maxCos = -1;  // of the patch's smallest angle
    for (auto f : patch.faces()) {
        if (patch.property(isFrame, f)) continue;
        Tri t;
        Vec3 c[3];
        int k = 0;
        for (auto v : patch.fv_range(f)) {
            t[size_t(k)] = patchToOut[size_t(v.idx())];
            c[k++] = patch.point(v);
        }
        out.faces.push_back(t);
        ++report.facesAdded;
        maxCos = std::max(maxCos, cosOfMinAngle(c[0], c[1], c[2]));
    }
    report.minAngle = std::acos(maxCos) * 180.0 / M_PI;
    // Deviation: how far the patch's free vertices stand from the plane of its outline.
    Vec3 centre(0, 0, 0), avgNormal(0, 0, 0);
    for (const auto& n : normals) avgNormal += n;
    for (uint32_t v : ring) centre += s.points[v];
    centre /= double(std::max<size_t>(ring.size(), 1));
    const Vec3 planeNormal = avgNormal.norm() > 0 ? avgNormal.normalized() : Vec3(0, 0, 1);
    for (auto v : patch.vertices())
        if (free[size_t(v.idx())])
            report.deviation =
                std::max(report.deviation, std::abs((patch.point(v) - centre) | planeNormal));
}

void Erasure::updateFolds() {
    // Folds: those inside leave the list; editable ones beside the area are baked; the rest are
    // renumbered.
    for (const Fold& f : folds) {
        if (removedFolds.count(f.id)) {
            report.foldsRemoved.push_back(f.id);
            continue;
        }
        keptFolds.push_back(f);
        Fold& k = keptFolds.back();
        if (!k.editable()) continue;
        // The band keeps every vertex the erase left where it was (the area's outline stays
        // put; a hem vertex inside the area may have slid along the hem): the record still
        // places those, so a fold beside the area, or cut by it, stays editable.
        auto kept = [&](uint32_t v) {
            return v < nv && !drop[v] && oldToNew[v] >= 0 &&
                   out.points[size_t(oldToNew[v])] == s.points[v];
        };
        Fold cut = k;
        keepRecordEntries(cut, kept);
        if (cut.band.size() == k.band.size()) continue;
        if (shortenedFolds.count(k.id)) report.foldsShortened.push_back(k.id);
        if (cut.chain.size() < 3 || cut.band.empty()) {
            bakeFold(k, "an erase");
            report.foldsBaked.push_back(k.id);
            continue;
        }
        // The stroke keeps the points beside the ridge that is left (a rebuild for a new width
        // builds only that part).
        std::vector<Vec3> ridge;
        for (size_t i = 0; i < cut.band.size(); ++i)
            if (cut.across[i] < 1e-12) ridge.push_back(cut.origins[i]);
        const double near = std::max(cut.width, 1e-12);
        std::vector<Vec3> stroke;
        std::vector<double> pressure;
        for (size_t i = 0; i < k.stroke.size(); ++i) {
            const bool beside = std::any_of(ridge.begin(), ridge.end(), [&](const Vec3& q) {
                return (q - k.stroke[i]).norm() < near;
            });
            if (!beside) continue;
            stroke.push_back(k.stroke[i]);
            if (i < k.strokePressure.size()) pressure.push_back(k.strokePressure[i]);
        }
        cut.stroke = std::move(stroke);
        cut.strokePressure =
            pressure.size() == cut.stroke.size() ? std::move(pressure) : std::vector<double>{};
        k = std::move(cut);
    }
    remapFolds(keptFolds, oldToNew, "an erase");
}

void Erasure::commit() {
    // Last, the mesh itself: restoreSnapshot changes it only when it succeeds (a ClothMesh cannot
    // be moved, only copied, so building into a temporary would cost a whole extra copy).
    restoreSnapshot(mesh, out);
    folds = std::move(keptFolds);
}

}  // namespace

EraseReport eraseFaces(ClothMesh& mesh, std::vector<Fold>& folds, const std::vector<int>& faceList,
                       const EraseParams& params) {
    Erasure e(mesh, folds, params);
    e.select(faceList);
    e.addFloatingIslands();
    e.findOutlines();
    e.markDeletedVertices();
    e.fillHoles();
    e.buildPatch();
    e.refinePatch();
    e.assemble();
    e.updateFolds();
    e.commit();
    return e.report;
}

}  // namespace drapery
