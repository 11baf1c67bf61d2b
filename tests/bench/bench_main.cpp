// drapery-bench: Google Benchmark figures for Drapery's algorithms. Each issue adds its own cases;
// where a peer library is the baseline it runs in the same binary on the same input.

#include "geometry/remeshing.h"
#include "geometry/smoothing.h"
#include "geometry/triangle_bvh.h"
#include "io/mesh_binary.h"
#include "mesh/default_models.h"
#include "mesh/mesh_stats.h"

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

BENCHMARK_MAIN();
