// The peers a user would pick instead of Drapery, on the same inputs and with the same quality
// figures: CGAL's triangulate_refine_and_fair_hole (Liepa 2003) for the eraser (BM_EraseHole100)
// and CGAL's isotropic_remeshing for the global remesh (BM_RemeshSkirt). In its own file: CGAL is
// heavy to compile and nothing else uses it.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>

#include "default_models.h"
#include "folds/eraser.h"
#include "geometry/mesh_quality.h"
#include "geometry/triangle_bvh.h"
#include "mesh/mesh_stats.h"
#include "remesh_quality.h"
#include "test_garments.h"
#include "test_meshes.h"

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

double minAngleDegrees(const Point& a, const Point& b, const Point& c) {
    auto angle = [](const Point& p, const Point& q, const Point& r) {
        const auto u = q - p, w = r - p;
        const double d = std::sqrt(u.squared_length() * w.squared_length());
        return d > 0 ? std::acos(std::clamp(double(u * w) / d, -1.0, 1.0)) : 0.0;
    };
    return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)}) * 180.0 / M_PI;
}

// The cloth mesh as a CGAL surface mesh, without the faces marked in skipFaces (if given).
Mesh toCgal(const drapery::ClothMesh& input, const std::vector<char>* skipFaces = nullptr) {
    Mesh out;
    std::vector<Mesh::Vertex_index> vmap;
    for (auto v : input.vertices())
        vmap.push_back(
            out.add_vertex(Point(input.point(v)[0], input.point(v)[1], input.point(v)[2])));
    for (auto f : input.faces()) {
        if (skipFaces && (*skipFaces)[size_t(f.idx())]) continue;
        std::vector<Mesh::Vertex_index> c;
        for (auto v : input.fv_range(f)) c.push_back(vmap[size_t(v.idx())]);
        out.add_face(c[0], c[1], c[2]);
    }
    return out;
}

}  // namespace

static void BM_CgalRefineAndFairHole100(benchmark::State& state) {
    using namespace drapery;
    const ClothMesh m = makeDefaultSkirt().mesh;
    const TriangleBvh bvh(m);
    const auto faces =
        facesInSphere(m, bvh.closest(Vec3(0, 0.72, 0.4)).point, 0.18);  // as BM_EraseHole100
    std::vector<char> selected(m.n_faces(), 0);
    for (int f : faces) selected[size_t(f)] = 1;
    Mesh base = toCgal(m, &selected);
    base.collect_garbage();
    // The hole: the border loop that is not one of the skirt's two openings (the longest two).
    std::vector<std::pair<size_t, Mesh::Halfedge_index>> borders;
    std::set<Mesh::Halfedge_index> seen;
    for (auto h : base.halfedges()) {
        if (!base.is_border(h) || seen.count(h)) continue;
        size_t n = 0;
        for (auto g : CGAL::halfedges_around_face(h, base)) {
            seen.insert(g);
            ++n;
        }
        borders.emplace_back(n, h);
    }
    std::sort(borders.begin(), borders.end());
    const Mesh::Halfedge_index hole = borders.front().second;  // the openings have 120 edges each
    double minAngle = 0, deviation = 0;
    size_t added = 0;
    for (auto _ : state) {
        state.PauseTiming();
        Mesh work = base;
        std::vector<Mesh::Face_index> newFaces;
        std::vector<Mesh::Vertex_index> newVertices;
        state.ResumeTiming();
        CGAL::Polygon_mesh_processing::triangulate_refine_and_fair_hole(
            work, hole, std::back_inserter(newFaces), std::back_inserter(newVertices));
        state.PauseTiming();
        minAngle = 180;
        for (auto f : newFaces) {
            std::vector<Point> p;
            for (auto v : CGAL::vertices_around_face(work.halfedge(f), work))
                p.push_back(work.point(v));
            minAngle = std::min(minAngle, minAngleDegrees(p[0], p[1], p[2]));
        }
        added = newFaces.size();
        // Deviation: the free vertices' distance from the plane of the hole's outline, as the
        // eraser reports it.
        Kernel::Vector_3 centre(0, 0, 0), normal(0, 0, 0);
        size_t n = 0;
        for (auto g : CGAL::halfedges_around_face(hole, base)) {
            centre = centre + (base.point(base.target(g)) - CGAL::ORIGIN);
            ++n;
        }
        centre = centre / double(n);
        for (auto f : newFaces) {
            std::vector<Point> p;
            for (auto v : CGAL::vertices_around_face(work.halfedge(f), work))
                p.push_back(work.point(v));
            normal = normal + CGAL::cross_product(p[1] - p[0], p[2] - p[0]);
        }
        normal = normal / std::sqrt(normal.squared_length());
        deviation = 0;
        for (auto v : newVertices)
            deviation = std::max(
                deviation, std::abs(double((work.point(v) - CGAL::ORIGIN - centre) * normal)));
        state.ResumeTiming();
    }
    state.counters["holeVertices"] = double(borders.front().first);
    state.counters["facesAdded"] = double(added);
    state.counters["minAngle"] = minAngle;
    state.counters["deviation"] = deviation;
}
BENCHMARK(BM_CgalRefineAndFairHole100)->Unit(benchmark::kMillisecond);

namespace {

drapery::ClothMesh fromCgal(Mesh& mesh) {
    using namespace drapery;
    mesh.collect_garbage();
    ClothMesh out;
    std::vector<VertexHandle> handles;
    for (auto v : mesh.vertices()) {
        const Point& p = mesh.point(v);
        handles.push_back(out.add_vertex(Vec3(p.x(), p.y(), p.z())));
    }
    for (auto f : mesh.faces()) {
        std::vector<VertexHandle> c;
        for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
            c.push_back(handles[size_t(v.idx())]);
        out.add_face(c);
    }
    return out;
}

// CGAL 5.5's isotropic_remeshing (Botsch & Kobbelt with CGAL's own projection onto an AABB tree
// of the input) at target L, 5 iterations, as Drapery's runRemesh. Called as its manual shows,
// with defaults: border edges are split and collapsed along the border, border vertices stay on
// it.
void cgalRemeshInPlace(Mesh& mesh, double L) {
    CGAL::Polygon_mesh_processing::isotropic_remeshing(faces(mesh), L, mesh,
                                                       CGAL::parameters::number_of_iterations(5));
}

size_t cgalFaces(const drapery::ClothMesh& input, double L) {
    Mesh m = toCgal(input);
    cgalRemeshInPlace(m, L);
    return m.number_of_faces();
}

// Timed CGAL remesh of `input` at L. Conversion from and to the cloth mesh is not timed; the
// quality counters are measured on the result with Drapery's own measureQuality.
void cgalRemesh(benchmark::State& state, const drapery::ClothMesh& input, double L) {
    const Mesh base = toCgal(input);
    Mesh result;
    for (auto _ : state) {
        state.PauseTiming();
        Mesh work = base;
        state.ResumeTiming();
        cgalRemeshInPlace(work, L);
        state.PauseTiming();
        result = std::move(work);
        state.ResumeTiming();
    }
    drapery::reportRemeshQuality(state, fromCgal(result), input, L);
}

// The target length at which `faces(L)` gives `wanted` faces: the count goes as 1 / L², so two
// corrections from L land within about 1% (the result's exact count is in the row's counters).
template <class Faces>
double lengthForFaces(double L, size_t wanted, Faces faces) {
    for (int i = 0; i < 2; ++i) L *= std::sqrt(double(faces(L)) / double(wanted));
    return L;
}

}  // namespace

// The default skirt at its mean edge length, as BM_RemeshSkirt.
static void BM_CgalRemeshSkirt(benchmark::State& state) {
    const drapery::ClothMesh input = drapery::makeDefaultSkirt().mesh;
    cgalRemesh(state, input, drapery::computeStats(input).meanEdgeLength);
}
BENCHMARK(BM_CgalRemeshSkirt)->Unit(benchmark::kMillisecond);

// At equal resolution rather than equal target: at the same target length CGAL's result has
// about a quarter more faces than Drapery's, which by itself lies closer to the input. These two
// rows remesh the skirt to the other one's face count at the mean edge length: Drapery's remesher
// at CGAL's count, CGAL's at Drapery's (the lengths found untimed, by lengthForFaces).
static void BM_RemeshSkirtAtCgalFaces(benchmark::State& state) {
    using namespace drapery;
    const ClothMesh input = makeDefaultSkirt().mesh;
    const double L = computeStats(input).meanEdgeLength;
    const double at = lengthForFaces(L, cgalFaces(input, L), [&](double l) {
        ClothMesh m = input;
        remeshIsotropic(m, benchRemeshParams(l));
        return size_t(m.n_faces());
    });
    runRemesh(state, input, at);
}
BENCHMARK(BM_RemeshSkirtAtCgalFaces)->Unit(benchmark::kMillisecond);

// Drapery's curvature-adapted remesh (RemeshParams::adaptive) at CGAL's face count, against
// CGAL's uniform one at its own (BM_CgalRemeshSkirt): issue 27's bar is a surface error below
// CGAL's. The count is asked for (targetFaces), so the time includes the remesh's own search for
// it (up to three remeshes); the counters' L is the mean edge length, as in the CGAL row.
static void BM_RemeshSkirtAdaptiveAtCgalFaces(benchmark::State& state) {
    using namespace drapery;
    const ClothMesh input = makeDefaultSkirt().mesh;
    const double L = computeStats(input).meanEdgeLength;
    RemeshParams p;
    p.targetFaces = cgalFaces(input, L);
    p.iterations = 5;
    p.adaptive = true;
    runRemesh(state, input, p, L);
}
BENCHMARK(BM_RemeshSkirtAdaptiveAtCgalFaces)->Unit(benchmark::kMillisecond);

static void BM_CgalRemeshSkirtAtDraperyFaces(benchmark::State& state) {
    using namespace drapery;
    const ClothMesh input = makeDefaultSkirt().mesh;
    const double L = computeStats(input).meanEdgeLength;
    ClothMesh ours = input;
    remeshIsotropic(ours, benchRemeshParams(L));
    const double at =
        lengthForFaces(L, ours.n_faces(), [&](double l) { return cgalFaces(input, l); });
    cgalRemesh(state, input, at);
}
BENCHMARK(BM_CgalRemeshSkirtAtDraperyFaces)->Unit(benchmark::kMillisecond);

// The coarsening case of BM_RemeshCurvedSheetCoarser.
static void BM_CgalRemeshCurvedSheetCoarser(benchmark::State& state) {
    cgalRemesh(state, drapery::test::makeCurvedSheet(30, 1.0), 0.05);
}
BENCHMARK(BM_CgalRemeshCurvedSheetCoarser)->Unit(benchmark::kMillisecond);

// Issue 27's test garment (test_geometry's first, tests/common/test_garments.h: 356 vertices,
// sleeves two cells round, the torso's layers half a cell apart), remeshed at the length the
// editor offers it (about 6000 vertices): CGAL at that L, Drapery at CGAL's face count (the
// pairs counter, as every remesh row's, counts intersecting triangle pairs after).
namespace {
drapery::ClothMesh benchGarment() {
    return drapery::test::sewnGarment({});
}
double garmentLength(const drapery::ClothMesh& g) {
    return drapery::resolveEdgeLength(g, drapery::simulationRemeshParams(g));
}
}  // namespace

static void BM_CgalRemeshGarment(benchmark::State& state) {
    const drapery::ClothMesh input = benchGarment();
    const double L = garmentLength(input);
    cgalRemesh(state, input, L);
}
BENCHMARK(BM_CgalRemeshGarment)->Unit(benchmark::kMillisecond);

static void BM_RemeshGarmentAtCgalFaces(benchmark::State& state) {
    using namespace drapery;
    const ClothMesh input = benchGarment();
    const double L = garmentLength(input);
    const double at = lengthForFaces(L, cgalFaces(input, L), [&](double l) {
        ClothMesh m = input;
        remeshIsotropic(m, benchRemeshParams(l));
        return size_t(m.n_faces());
    });
    runRemesh(state, input, at);
}
BENCHMARK(BM_RemeshGarmentAtCgalFaces)->Unit(benchmark::kMillisecond);

// Drapery's curvature-adapted remesh of the test garment at CGAL's face count (issue 27 part 7's
// bar "on the test garments": a surface error below CGAL's uniform one, BM_CgalRemeshGarment).
static void BM_RemeshGarmentAdaptiveAtCgalFaces(benchmark::State& state) {
    using namespace drapery;
    const ClothMesh input = benchGarment();
    const double L = garmentLength(input);
    RemeshParams p;
    p.targetFaces = cgalFaces(input, L);
    p.iterations = 5;
    p.adaptive = true;
    runRemesh(state, input, p, L);
}
BENCHMARK(BM_RemeshGarmentAdaptiveAtCgalFaces)->Unit(benchmark::kMillisecond);
