#pragma once
// A stroke found in the imported drawing (image pixels), drawn over the view in its polarity's
// colour until it is applied, flipped or dropped.

#include <array>
#include <vector>

namespace drapery {

struct OverlayStroke {
    std::vector<std::array<double, 2>> points;
    bool convex = true;
    bool dropped = false;
};

}  // namespace drapery
