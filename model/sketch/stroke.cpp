#include "stroke.h"

#include <algorithm>
#include <cmath>

#include "errors.h"

namespace drapery {

namespace {

// Splits hits into runs at misses and at jumps much longer than the typical sample step (the ray
// slid off one layer of cloth onto another), and keeps the longest run by arc length.
StrokeProjection keepLongestRun(const std::vector<Vec3>& hits, const std::vector<char>& hit,
                                bool splitJumps) {
    StrokeProjection out;
    std::vector<double> steps;
    for (size_t i = 1; i < hits.size(); ++i)
        if (hit[i] && hit[i - 1]) steps.push_back((hits[i] - hits[i - 1]).norm());
    double typical = 0;
    if (!steps.empty()) {
        std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
        typical = steps[steps.size() / 2];
    }
    std::vector<std::pair<size_t, size_t>> runs;  // [first, last] sample indices
    double bestLength = -1;
    size_t best = 0;
    size_t start = SIZE_MAX, prev = SIZE_MAX;
    double length = 0;
    auto close = [&](size_t last) {
        if (start == SIZE_MAX) return;
        runs.emplace_back(start, last);
        if (length > bestLength) {
            bestLength = length;
            best = runs.size() - 1;
        }
        start = SIZE_MAX;
        length = 0;
    };
    for (size_t i = 0; i < hits.size(); ++i) {
        if (!hit[i]) {
            ++out.missed;
            continue;
        }
        if (start != SIZE_MAX) {
            const double step = (hits[i] - hits[prev]).norm();
            // A miss in between always splits; a jump splits when it is far beyond the typical
            // step.
            if (prev + 1 != i || (splitJumps && typical > 0 && step > 12 * typical)) {
                close(prev);
            } else {
                length += step;
            }
        }
        if (start == SIZE_MAX) start = i;
        prev = i;
    }
    close(prev);
    if (runs.empty()) return out;
    size_t kept = 0;
    for (size_t i = runs[best].first; i <= runs[best].second; ++i)
        if (hit[i]) {
            out.points.push_back(hits[i]);
            out.source.push_back(i);
            ++kept;
        }
    size_t total = 0;
    for (char h : hit) total += h ? 1 : 0;
    out.discarded = total - kept;
    return out;
}

}  // namespace

StrokeProjection projectScreenStroke(const TriangleBvh& bvh, const CameraState& camera,
                                     double width, double height,
                                     const std::vector<std::array<double, 2>>& screen) {
    std::vector<Vec3> hits(screen.size());
    std::vector<char> hit(screen.size(), 0);
    for (size_t i = 0; i < screen.size(); ++i) {
        if (!std::isfinite(screen[i][0]) || !std::isfinite(screen[i][1])) continue;
        const Ray r = cameraRay(camera, width, height, screen[i][0], screen[i][1]);
        const auto h = bvh.raycast(r.origin, r.direction);
        if (h.triangle < 0) continue;
        hits[i] = h.point;
        hit[i] = 1;
    }
    return keepLongestRun(hits, hit, true);
}

StrokeProjection projectWorldStroke(const TriangleBvh& bvh, const std::vector<Vec3>& points) {
    std::vector<Vec3> hits(points.size());
    std::vector<char> hit(points.size(), 0);
    for (size_t i = 0; i < points.size(); ++i) {
        if (!finite(points[i])) continue;
        const auto h = bvh.closest(points[i]);
        if (h.triangle < 0) continue;
        hits[i] = h.point;
        hit[i] = 1;
    }
    return keepLongestRun(hits, hit, false);
}

}  // namespace drapery
