#pragma once
// A picture split into the layers a painting program works with: background, the cloth's flat
// colour, its shading, its cast shadow, its ambient occlusion, its highlights, and one layer per
// kind of line. The split is solved from pictures of the same view rendered with one more
// ingredient each (views/cloth_view.h, renderPasses), pixel by pixel, so that stacking the
// layers with their blend modes gives the full picture back:
//
//   background          normal     the scene without the cloth (bodies, ground, paper)
//   cloth colour        normal     the flat colour, with the cloth's coverage as alpha
//   shading             multiply   lit / flat (capped at 1: brighter light goes to highlights)
//   cast shadow         multiply   with shadows / without
//   ambient occlusion   multiply   with occlusion / without
//   highlights          add        what the full picture has above the layers so far
//   lines, kind by kind normal     each kind's colour, alpha solved from the picture with it
//
// Each layer is solved against what the layers below it composite to after 8-bit rounding, so
// errors do not add up: the composite is within a level or two of the full picture everywhere,
// edges and translucent bodies included.
//
// Cost: O(P · K) for P pixels and K pictures; the pictures are turned into layers in place.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace drapery {

enum class BlendMode { Normal, Multiply, Add };

// RGBA, 8 bits a channel, rows top-down; alpha is straight (not premultiplied).
struct PictureLayer {
    std::string name;
    BlendMode mode = BlendMode::Normal;
    bool visible = true;
    std::vector<uint8_t> rgba;
};

// Pictures of one view, all width × height RGBA (alpha ignored).
struct LayerRenders {
    int width = 0, height = 0;
    std::vector<uint8_t> background;  // without the cloth
    std::vector<uint8_t> coverage;    // the cloth white over black, bodies black (red channel)
    std::vector<uint8_t> colour, light, shadow, occlusion, full;
    struct Lines {
        std::string name;
        std::array<uint8_t, 3> rgb{};
        std::vector<uint8_t> picture;  // the full picture with this kind and every one before it
    };
    std::vector<Lines> lines;
    bool linesShown = false;  // the view shows the lines (line art): their layers are visible
    // Hidden line layers need not stack to the picture: their pictures may draw over a cheaper
    // picture of the view (the flat colours), this one; empty: over the full picture.
    std::vector<uint8_t> linesBase;
};

// The layers, bottom first. Throws InvalidInputError when a picture's size is not
// width × height × 4.
// The picture they stack to: the last line picture when the lines are shown, else the full one.
const std::vector<uint8_t>& stackedPicture(const LayerRenders& renders);
std::vector<PictureLayer> splitIntoLayers(LayerRenders&& renders);

// The visible layers stacked with their blend modes over an opaque black start (the background
// layer covers it), as OpenRaster and every painting program stack them; RGBA, alpha 255.
std::vector<uint8_t> compositeLayers(const std::vector<PictureLayer>& layers, int width,
                                     int height);

}  // namespace drapery
