// libFuzzer target: scanned-sketch import. An even first byte: the rest is an image file (PNG,
// JPEG, BMP, TIFF, WebP) decoded and searched for strokes; an odd one: the next two bytes give a
// width and height up to 96 and the rest raw grey pixels, so the stroke extraction itself (masks,
// thinning, the pixel graph, pairing, bridging) is fuzzed without the decoder in the way.

#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "errors.h"
#include "sketch/sketch_image.h"

namespace {

void checkStrokes(const drapery::SketchExtraction& x, int width, int height) {
    for (const auto& s : x.strokes)
        for (const auto& p : s.points)
            if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || p[0] < -width || p[0] > 2 * width ||
                p[1] < -height || p[1] > 2 * height)
                std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    try {
        if (data[0] % 2 == 0) {
            const std::vector<uint8_t> bytes(data + 1, data + size);
            // Bounded for the fuzzer: at most 4 megapixels, worked on at 256 pixels a side.
            const drapery::DecodedSketch d = drapery::decodeSketchImage(bytes, 256, 4e6);
            checkStrokes(drapery::extractSketchStrokes(d.image), d.image.width, d.image.height);
        } else if (size >= 3) {
            drapery::SketchImage img;
            img.width = 1 + data[1] % 96;
            img.height = 1 + data[2] % 96;
            img.channels = 3;
            img.bgr.assign(size_t(img.width) * size_t(img.height) * 3, 255);
            for (size_t i = 3; i < size && (i - 3) < size_t(img.width * img.height); ++i)
                for (int c = 0; c < 3; ++c) img.bgr[(i - 3) * 3 + size_t(c)] = data[i];
            checkStrokes(drapery::extractSketchStrokes(img), img.width, img.height);
        }
    } catch (const drapery::DraperyError&) {
    }
    return 0;
}
