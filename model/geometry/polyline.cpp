#include "geometry/polyline.h"

#include <cmath>

namespace drapery {

std::vector<std::array<double, 2>> resamplePolyline(
    const std::vector<std::array<double, 2>>& points, double spacing) {
    if (points.size() < 2 || !(spacing > 0)) return points;
    std::vector<std::array<double, 2>> out{points.front()};
    double carry = 0;  // arc length since the last emitted sample
    for (size_t i = 1; i < points.size(); ++i) {
        const double dx = points[i][0] - points[i - 1][0], dy = points[i][1] - points[i - 1][1];
        const double len = std::hypot(dx, dy);
        double t = spacing - carry;
        while (t < len) {
            out.push_back({points[i - 1][0] + dx * t / len, points[i - 1][1] + dy * t / len});
            t += spacing;
        }
        carry = len - (t - spacing);
    }
    const auto& last = points.back();
    if (std::hypot(out.back()[0] - last[0], out.back()[1] - last[1]) > 1e-9) out.push_back(last);
    return out;
}

}  // namespace drapery
