#pragma once
// The quality counters both remeshing benchmarks report (Drapery's and CGAL's), measured on the
// result with Drapery's own measureQuality, so the two rows compare like with like.

#include "geometry/mesh_quality.h"
#include "geometry/triangle_bvh.h"
#include "mesh/mesh_stats.h"

#include <benchmark/benchmark.h>

namespace drapery {

inline void reportRemeshQuality(benchmark::State& state, const ClothMesh& result, const ClothMesh& input, double L) {
    const MeshQuality q = measureQuality(result, L);
    state.counters["faces"] = double(result.n_faces());
    state.counters["inBand"] = q.shareInRange;
    state.counters["valence6"] = q.valence6Share;
    state.counters["minAngle"] = q.minAngle;
    state.counters["angle20"] = q.shareAngleAbove20;
    state.counters["hausdorffL"] = hausdorffTo(result, TriangleBvh(input)) / L;
    state.counters["boundaryLoops"] = double(computeStats(result).boundaryLoops);
}

}  // namespace drapery
