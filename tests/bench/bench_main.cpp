// drapery-bench: Google Benchmark figures for Drapery's algorithms. Each issue adds its own cases;
// where a peer library is the baseline it runs in the same binary on the same input.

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

BENCHMARK_MAIN();
