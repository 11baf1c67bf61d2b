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
#include <utility>
#include <vector>

namespace drapery {

void* allocatePictureBytes(size_t bytes);
void freePictureBytes(void* p, size_t bytes) noexcept;

// Allocates a picture's bytes (through the two above): left uninitialised where a vector grows
// (whatever fills a picture writes every byte, and zeroing 130 MB of an 8K picture first costs a
// tenth of a second here), and, from 8 MB up, aligned to 2 MB and marked for huge pages on Linux (a
// fresh 8K picture is otherwise 32,000 pages whose first touch each costs a fault).
template <class T>
struct PictureAllocator {
    using value_type = T;
    PictureAllocator() = default;
    template <class U>
    PictureAllocator(const PictureAllocator<U>&) noexcept {}
    T* allocate(size_t n) { return static_cast<T*>(allocatePictureBytes(n * sizeof(T))); }
    void deallocate(T* p, size_t n) noexcept { freePictureBytes(p, n * sizeof(T)); }
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const PictureAllocator<U>&) const noexcept {
        return true;
    }
};

// RGBA bytes of a picture, 8 bits a channel.
using Picture = std::vector<uint8_t, PictureAllocator<uint8_t>>;

enum class BlendMode { Normal, Multiply, Add };

// RGBA, 8 bits a channel, rows top-down; alpha is straight (not premultiplied).
struct PictureLayer {
    std::string name;
    BlendMode mode = BlendMode::Normal;
    bool visible = true;
    Picture rgba;
};

// Pictures of one view, all width × height RGBA (alpha ignored).
struct LayerRenders {
    int width = 0, height = 0;
    Picture background;  // without the cloth
    Picture coverage;    // the cloth white over black, bodies black (red channel)
    Picture colour, light, shadow, occlusion, full;
    struct Lines {
        std::string name;
        std::array<uint8_t, 3> rgb{};
        Picture picture;  // the full picture with this kind and every one before it
        // A layer the picture does not show (the bodies' outlines): hidden in the stack, and
        // not in the picture the layers stack to. Only after every shown one.
        bool hidden = false;
    };
    std::vector<Lines> lines;
    bool linesShown = false;  // the view shows the lines (line art): their layers are visible
    // Hidden line layers need not stack to the picture: their pictures may draw over a cheaper
    // picture of the view (the flat colours), this one; empty: over the full picture.
    Picture linesBase;
};

// The layers, bottom first. Throws InvalidInputError when a picture's size is not
// width × height × 4.
// The picture they stack to: the last shown line picture when the lines are shown, else the full
// one.
const Picture& stackedPicture(const LayerRenders& renders);
std::vector<PictureLayer> splitIntoLayers(LayerRenders&& renders);

// The visible layers stacked with their blend modes over an opaque black start (the background
// layer covers it), as OpenRaster and every painting program stack them; RGBA, alpha 255.
Picture compositeLayers(const std::vector<PictureLayer>& layers, int width, int height);

}  // namespace drapery
