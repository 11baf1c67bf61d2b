#pragma once
// What the remeshing benchmarks share (Drapery's and CGAL's rows): the quality counters, measured
// on the result with Drapery's own measureQuality so the rows compare like with like, and
// Drapery's timed run.

#include <benchmark/benchmark.h>

#include "geometry/intersections.h"
#include "geometry/mesh_quality.h"
#include "geometry/remeshing.h"
#include "geometry/triangle_bvh.h"
#include "mesh/mesh_stats.h"

namespace drapery {

inline void reportRemeshQuality(benchmark::State& state, const ClothMesh& result,
                                const ClothMesh& input, double L) {
    const MeshQuality q = measureQuality(result, L);
    state.counters["faces"] = double(result.n_faces());
    state.counters["inBand"] = q.shareInRange;
    state.counters["valence6"] = q.valence6Share;
    state.counters["minAngle"] = q.minAngle;
    state.counters["angle20"] = q.shareAngleAbove20;
    const double hausdorff = hausdorffTo(result, TriangleBvh(input));
    state.counters["hausdorffL"] = hausdorff / L;
    // In model units too, for rows remeshed at different lengths to the same face count.
    state.counters["hausdorff"] = hausdorff;
    state.counters["boundaryLoops"] = double(computeStats(result).boundaryLoops);
    // Intersecting triangle pairs that share no vertex (the inputs here have none).
    state.counters["pairs"] = double(countIntersectingPairs(result));
}

// Drapery's remesh at L: 5 iterations, as the benchmark asks.
inline RemeshParams benchRemeshParams(double L) {
    RemeshParams p;
    p.edgeLength = L;
    p.iterations = 5;
    return p;
}

// Drapery's remesh of `input` with these parameters, the quality counters measured against L;
// only remeshIsotropic is timed.
inline void runRemesh(benchmark::State& state, const ClothMesh& input, const RemeshParams& params,
                      double L) {
    ClothMesh result;
    for (auto _ : state) {
        state.PauseTiming();
        ClothMesh m = input;
        state.ResumeTiming();
        remeshIsotropic(m, params);
        state.PauseTiming();
        result = std::move(m);
        state.ResumeTiming();
    }
    reportRemeshQuality(state, result, input, L);
}

// Drapery's remesh of `input` at L.
inline void runRemesh(benchmark::State& state, const ClothMesh& input, double L) {
    runRemesh(state, input, benchRemeshParams(L), L);
}

}  // namespace drapery
