#pragma once
// Splitting independent work over the cores: range(first, last) is called on one chunk of
// [0, count) per worker thread, the first on the calling thread. Every item must be independent
// of the others, so the result does not depend on the split. Work under `serialBelow` (in the
// caller's units: items times their cost) stays on one thread.

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace drapery {

// threads: 0 for one per core (at most 8).
template <class Range>
void parallelChunks(size_t count, size_t work, size_t serialBelow, int threads,
                    const Range& range) {
    const size_t cores = threads > 0 ? size_t(threads) : std::thread::hardware_concurrency();
    const size_t workers = work < serialBelow ? 1 : std::clamp<size_t>(cores, 1, 8);
    std::vector<std::thread> pool;
    const size_t chunk = (count + workers - 1) / std::max<size_t>(workers, 1);
    for (size_t t = 1; t < workers; ++t)
        pool.emplace_back(range, std::min(count, t * chunk), std::min(count, (t + 1) * chunk));
    range(0, std::min(count, chunk));
    for (auto& t : pool) t.join();
}

}  // namespace drapery
