// drapery-bench: Google Benchmark figures for Drapery's algorithms. Each issue adds its own cases;
// where a peer library is the baseline it runs in the same binary on the same input.

#include "document.h"
#include "fold_commands.h"
#include "folds/fold_builder.h"
#include "geometry/remeshing.h"
#include "geometry/smoothing.h"
#include "geometry/triangle_bvh.h"
#include "io/mesh_binary.h"
#include "mesh/default_models.h"
#include "memory.h"
#include "mesh/mesh_stats.h"
#include "sketch/stroke.h"

#include <benchmark/benchmark.h>

using namespace drapery;

static void BM_SnapshotRestore(benchmark::State& state) {
    const ClothMesh mesh = makeDefaultSkirt().mesh;
    for (auto _ : state) {
        ClothMesh copy;
        restoreSnapshot(copy, takeSnapshot(mesh));
        benchmark::DoNotOptimize(copy.n_faces());
    }
}
BENCHMARK(BM_SnapshotRestore)->Unit(benchmark::kMillisecond);

static void BM_EncodeDecodeMesh(benchmark::State& state) {
    const MeshSnapshot s = takeSnapshot(makeDefaultSkirt().mesh);
    for (auto _ : state) benchmark::DoNotOptimize(decodeMesh(encodeMesh(s), "bench").points.size());
}
BENCHMARK(BM_EncodeDecodeMesh)->Unit(benchmark::kMillisecond);

// The case: a ~13k-face garment remeshed at its own mean edge length, 5 iterations.
static void BM_RemeshSkirt(benchmark::State& state) {
    const ClothMesh input = makeDefaultSkirt().mesh;
    RemeshParams p;
    p.edgeLength = computeStats(input).meanEdgeLength;
    p.iterations = 5;
    for (auto _ : state) {
        ClothMesh m = input;
        remeshIsotropic(m, p);
        benchmark::DoNotOptimize(m.n_faces());
    }
    state.counters["faces"] = double(input.n_faces());
}
BENCHMARK(BM_RemeshSkirt)->Unit(benchmark::kMillisecond);

// Taubin, 10 iterations, on a ~100k-face sheet.
static void BM_Taubin100k(benchmark::State& state) {
    ClothMesh m;
    const int n = 224;  // 2 * 224^2 = 100352 faces
    std::vector<VertexHandle> v;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) v.push_back(m.add_vertex(Vec3(i, j, ((i * 31 + j * 17) % 7) * 0.05)));
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const auto a = v[size_t(j * (n + 1) + i)], b = v[size_t(j * (n + 1) + i + 1)];
            const auto c = v[size_t((j + 1) * (n + 1) + i + 1)], d = v[size_t((j + 1) * (n + 1) + i)];
            m.add_face(a, b, c);
            m.add_face(a, c, d);
        }
    for (auto _ : state) benchmark::DoNotOptimize(smoothTaubin(m, SmoothParams{}).size());
    state.counters["faces"] = double(m.n_faces());
}
BENCHMARK(BM_Taubin100k)->Unit(benchmark::kMillisecond);

static void BM_BvhClosestPoint(benchmark::State& state) {
    const ClothMesh m = makeDefaultSkirt().mesh;
    const TriangleBvh bvh(m);
    size_t i = 0;
    for (auto _ : state) {
        const Vec3 p = m.point(VertexHandle(int(i++ % m.n_vertices()))) + Vec3(0.01, 0.02, -0.01);
        benchmark::DoNotOptimize(bvh.closest(p).distance);
    }
}
BENCHMARK(BM_BvhClosestPoint);

// ---- Sketched folds (issue 5) ----------------------------------------------------------------

namespace {

// The default skirt seen from the front, as the editor frames it.
CameraState frontCamera() {
    CameraState c;
    c.valid = true;
    c.position = Vec3(0, 0.74, 3.2);
    c.focalPoint = Vec3(0, 0.74, 0);
    c.viewUp = Vec3(0, 1, 0);
    c.viewAngle = 30;
    return c;
}

// 500 screen samples from the waist to the hem, slightly curved, in a 1000 x 800 viewport.
std::vector<std::array<double, 2>> strokeAcrossTheSkirt() {
    std::vector<std::array<double, 2>> s;
    for (int i = 0; i < 500; ++i) {
        const double t = i / 499.0;
        s.push_back({500 + 40 * std::sin(3 * t), 200 + 420 * t});
    }
    return s;
}

std::vector<Vec3> surfaceStroke(const ClothMesh& m) {
    return projectScreenStroke(TriangleBvh(m), frontCamera(), 1000, 800, strokeAcrossTheSkirt()).points;
}

}  // namespace

static void BM_ProjectStroke500(benchmark::State& state) {
    const ClothMesh m = makeDefaultSkirt().mesh;
    const TriangleBvh bvh(m);
    const auto screen = strokeAcrossTheSkirt();
    size_t hits = 0;
    for (auto _ : state) {
        hits = projectScreenStroke(bvh, frontCamera(), 1000, 800, screen).points.size();
        benchmark::DoNotOptimize(hits);
    }
    state.counters["hits"] = double(hits);
}
BENCHMARK(BM_ProjectStroke500)->Unit(benchmark::kMillisecond);

// Baseline for the projection: the same 500 rays tested against every triangle.
static void BM_ProjectStroke500BruteForce(benchmark::State& state) {
    const ClothMesh m = makeDefaultSkirt().mesh;
    const MeshSnapshot s = takeSnapshot(m);
    const auto screen = strokeAcrossTheSkirt();
    for (auto _ : state) {
        size_t hits = 0;
        for (const auto& px : screen) {
            const Ray r = cameraRay(frontCamera(), 1000, 800, px[0], px[1]);
            double best = 1e300;
            for (const auto& t : s.faces) {
                // Möller-Trumbore
                const Vec3 a = s.points[t[0]], e1 = s.points[t[1]] - a, e2 = s.points[t[2]] - a;
                const Vec3 pv = r.direction % e2;
                const double det = e1 | pv;
                if (std::abs(det) < 1e-18) continue;
                const Vec3 tv = r.origin - a;
                const double u = (tv | pv) / det;
                if (u < 0 || u > 1) continue;
                const Vec3 qv = tv % e1;
                const double v = (r.direction | qv) / det;
                if (v < 0 || u + v > 1) continue;
                const double d = (e2 | qv) / det;
                if (d > 0 && d < best) best = d;
            }
            hits += best < 1e300 ? 1 : 0;
        }
        benchmark::DoNotOptimize(hits);
    }
}
BENCHMARK(BM_ProjectStroke500BruteForce)->Unit(benchmark::kMillisecond);

// Building a fold from a stroke across the model (chain, lift, Algorithm 2, rebuild), on a mesh
// the command has copied, with the editor's surface index.
static void BM_BuildFold(benchmark::State& state) {
    const ClothMesh m = makeDefaultSkirt().mesh;
    const auto stroke = surfaceStroke(m);
    const Vec3 eye = frontCamera().position;
    const TriangleBvh bvh(m);  // the editor keeps one per surface state
    FoldReport r;
    for (auto _ : state) {
        state.PauseTiming();
        ClothMesh work = m;
        state.ResumeTiming();
        std::vector<Fold> folds;
        r = buildFold(work, folds, stroke, FoldParams{}, 1, &eye, &bvh);
        benchmark::DoNotOptimize(work.n_faces());
    }
    state.counters["lifted"] = double(r.liftedVertices);
    state.counters["added"] = double(r.addedVertices);
}
BENCHMARK(BM_BuildFold)->Unit(benchmark::kMillisecond);

// The whole Sketch fold command: build, both snapshots, push (the mesh rebuilt once more).
static void BM_SketchFoldCommand(benchmark::State& state) {
    const DefaultModel skirt = makeDefaultSkirt();
    const auto stroke = surfaceStroke(skirt.mesh);
    const Vec3 eye = frontCamera().position;
    Document doc;
    doc.reset(skirt.mesh, ProjectState{}, QString());
    const TriangleBvh bvh(doc.mesh());
    for (auto _ : state) {
        doc.undoStack()->push(makeSketchFoldCommand(&doc, stroke, FoldParams{}, &eye, nullptr, &bvh).release());
        state.PauseTiming();
        doc.undoStack()->undo();
        state.ResumeTiming();
    }
}
BENCHMARK(BM_SketchFoldCommand)->Unit(benchmark::kMillisecond);

// One step of a control-point drag: the merging Edit fold command built and pushed.
static void BM_ControlPointDrag(benchmark::State& state) {
    const DefaultModel skirt = makeDefaultSkirt();
    const auto stroke = surfaceStroke(skirt.mesh);
    const Vec3 eye = frontCamera().position;
    Document doc;
    doc.reset(skirt.mesh, ProjectState{}, QString());
    doc.undoStack()->push(makeSketchFoldCommand(&doc, stroke, FoldParams{}, &eye).release());
    const int32_t id = doc.state().folds[0].id;
    FoldParams p = foldParams(doc.state().folds[0]);
    int i = 0;
    for (auto _ : state) {
        p.profile.controls[0][0] = 0.6 + 0.3 * std::sin(0.1 * i++);
        doc.undoStack()->push(makeEditFoldCommand(&doc, id, p, 42).release());
    }
}
BENCHMARK(BM_ControlPointDrag)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
    // As the editor and the CLI run (model/memory.h); DRAPERY_BENCH_DEFAULT_MALLOC=1 measures
    // with glibc's defaults instead.
    if (!std::getenv("DRAPERY_BENCH_DEFAULT_MALLOC")) keepFreedMemoryForReuse();
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
