#include "io/picture_layers.h"

#include <algorithm>
#include <cmath>

#include "errors.h"
#include "parallel.h"

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace drapery {

namespace {

inline float unit(uint8_t v) {
    return float(v) * (1.0f / 255.0f);
}

// The 8-bit value a painting program will read, and what it stands for.
inline uint8_t byte(float v) {
    return uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
}

inline bool sameRgb(const uint8_t* a, const uint8_t* b) {
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

}  // namespace

namespace {
constexpr size_t kHugePage = size_t(2) << 20;
}

void* allocatePictureBytes(size_t bytes) {
    if (bytes < 4 * kHugePage) return ::operator new(bytes);
    const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = ::operator new(rounded, std::align_val_t(kHugePage));
#ifdef __linux__
    madvise(p, rounded, MADV_HUGEPAGE);  // advice: ignored where there are no huge pages
#endif
    return p;
}

void freePictureBytes(void* p, size_t bytes) noexcept {
    if (bytes < 4 * kHugePage) return ::operator delete(p);
    ::operator delete(p, std::align_val_t(kHugePage));
}

const Picture& stackedPicture(const LayerRenders& r) {
    if (r.linesShown)
        for (size_t k = r.lines.size(); k-- > 0;)
            if (!r.lines[k].hidden) return r.lines[k].picture;
    return r.full;
}

std::vector<PictureLayer> splitIntoLayers(LayerRenders&& r) {
    if (r.width <= 0 || r.height <= 0) throw InvalidInputError("a layered picture needs a size");
    const size_t n = size_t(r.width) * size_t(r.height);
    std::vector<Picture*> pictures{&r.background, &r.coverage,  &r.colour, &r.light,
                                   &r.shadow,     &r.occlusion, &r.full};
    for (auto& l : r.lines) pictures.push_back(&l.picture);
    const bool ownBase = !r.linesBase.empty();
    if (ownBase) pictures.push_back(&r.linesBase);
    for (const auto* p : pictures)
        if (p->size() != n * 4)
            throw InvalidInputError("the pictures of a layered export differ in size");
    const size_t lineCount = r.lines.size();
    // Pixel by pixel, in place: each layer takes the buffer of the picture it is solved from,
    // and every picture of a pixel is read before any layer of it is written.
    const auto range = [&](size_t first, size_t last) {
        std::vector<std::array<float, 3>> lineIn(lineCount);
        for (size_t i = first; i < last; ++i) {
            uint8_t* bg = r.background.data() + 4 * i;
            uint8_t* colour = r.colour.data() + 4 * i;
            uint8_t* light = r.light.data() + 4 * i;
            uint8_t* shadow = r.shadow.data() + 4 * i;
            uint8_t* occl = r.occlusion.data() + 4 * i;
            uint8_t* full = r.full.data() + 4 * i;
            const float a = unit(r.coverage[4 * i]);
            const uint8_t a8 = r.coverage[4 * i];
            // Most of a picture is often the background alone: every layer above it empty.
            if (a8 == 0) {
                bool plain = sameRgb(colour, bg) && sameRgb(light, bg) && sameRgb(shadow, bg) &&
                             sameRgb(occl, bg) && sameRgb(full, bg);
                const uint8_t* base = ownBase ? r.linesBase.data() + 4 * i : full;
                for (size_t k = 0; k < lineCount && plain; ++k)
                    plain = sameRgb(r.lines[k].picture.data() + 4 * i, base);
                if (plain) {
                    bg[3] = 255;
                    for (uint8_t* px : {colour, light, shadow, occl, full}) std::fill_n(px, 4, 0);
                    for (size_t k = 0; k < lineCount; ++k)
                        std::fill_n(r.lines[k].picture.data() + 4 * i, 4, 0);
                    continue;
                }
            }
            float S[3], T1[3], T2[3], T3[3], T4[3], T5[3];
            for (int c = 0; c < 3; ++c) {
                S[c] = unit(bg[c]);
                T1[c] = unit(colour[c]), T2[c] = unit(light[c]), T3[c] = unit(shadow[c]);
                T4[c] = unit(occl[c]), T5[c] = unit(full[c]);
            }
            for (size_t k = 0; k < lineCount; ++k)
                for (int c = 0; c < 3; ++c)
                    lineIn[k][size_t(c)] = unit(r.lines[k].picture[4 * i + size_t(c)]);
            bg[3] = 255;
            // The flat colour, under the cloth's coverage.
            for (int c = 0; c < 3; ++c) {
                const uint8_t v = a8 ? byte((T1[c] - (1 - a) * S[c]) / a) : uint8_t(0);
                colour[c] = v;
                S[c] = a * unit(v) + (1 - a) * S[c];
            }
            colour[3] = a8;
            // Multiply layers: white (and transparent) where they do nothing.
            const auto multiply = [&](uint8_t* px, const float* num, const float* den) {
                bool acts = false;
                for (int c = 0; c < 3; ++c) {
                    const uint8_t v = den[c] > 0 ? byte(std::min(1.0f, num[c] / den[c])) : 255;
                    px[c] = v;
                    S[c] *= unit(v);
                    acts = acts || v != 255;
                }
                if (acts)
                    px[3] = 255;
                else
                    std::fill_n(px, 4, 0);  // transparent: it does nothing here
            };
            float shaded[3];
            for (int c = 0; c < 3; ++c) shaded[c] = S[c];
            multiply(light, T2, shaded);  // lit / what the colour layer gives
            multiply(shadow, T3, T2);
            multiply(occl, T4, T3);
            // Highlights add what is left.
            bool lit = false;
            for (int c = 0; c < 3; ++c) {
                // (A residue under a level and a half is rounding, not light: left out, so the
                // layer holds only the highlights.)
                const uint8_t v = T5[c] - S[c] < 1.5f / 255.0f ? uint8_t(0) : byte(T5[c] - S[c]);
                full[c] = v;
                S[c] = std::min(1.0f, S[c] + unit(v));
                lit = lit || v != 0;
            }
            full[3] = lit ? 255 : 0;
            // Lines: the alpha that best turns what is below into the picture with them (least
            // squares over the channels), then the colour that makes it exact.
            if (ownBase)
                for (int c = 0; c < 3; ++c) S[c] = unit(r.linesBase[4 * i + size_t(c)]);
            for (size_t k = 0; k < lineCount; ++k) {
                uint8_t* px = r.lines[k].picture.data() + 4 * i;
                const auto& want = lineIn[k];
                const auto& rgb = r.lines[k].rgb;
                float num = 0, den = 0;
                for (int c = 0; c < 3; ++c) {
                    const float d = unit(rgb[size_t(c)]) - S[c];
                    num += (want[size_t(c)] - S[c]) * d;
                    den += d * d;
                }
                uint8_t alpha8 = den > 1e-6f ? byte(num / den) : uint8_t(0);
                float alpha = unit(alpha8);
                uint8_t v[3];
                float err = 0;
                for (int c = 0; c < 3; ++c) {
                    v[c] = alpha8 ? byte((want[size_t(c)] - (1 - alpha) * S[c]) / alpha) : 0;
                    err = std::max(
                        err, std::abs(alpha * unit(v[c]) + (1 - alpha) * S[c] - want[size_t(c)]));
                }
                // Where this kind crosses a line of a kind below within one pixel, the
                // multisampled picture is no single colour laid over the one below (the new
                // line took samples of the old one): the pixel is then this layer's, opaque.
                if (err > 1.5f / 255.0f) {
                    alpha8 = 255;
                    alpha = 1;
                    for (int c = 0; c < 3; ++c) v[c] = byte(want[size_t(c)]);
                }
                for (int c = 0; c < 3; ++c) {
                    px[c] = v[c];
                    S[c] = alpha * unit(v[c]) + (1 - alpha) * S[c];
                }
                px[3] = alpha8;
            }
        }
    };
    parallelChunks(n, n, 1u << 16, 0, range);
    std::vector<PictureLayer> out;
    out.push_back({"Background", BlendMode::Normal, true, std::move(r.background)});
    out.push_back({"Cloth colour", BlendMode::Normal, true, std::move(r.colour)});
    out.push_back({"Shading", BlendMode::Multiply, true, std::move(r.light)});
    out.push_back({"Cast shadow", BlendMode::Multiply, true, std::move(r.shadow)});
    out.push_back({"Ambient occlusion", BlendMode::Multiply, true, std::move(r.occlusion)});
    out.push_back({"Highlights", BlendMode::Add, true, std::move(r.full)});
    for (auto& l : r.lines)
        out.push_back({l.name, BlendMode::Normal, r.linesShown && !l.hidden, std::move(l.picture)});
    return out;
}

Picture compositeLayers(const std::vector<PictureLayer>& layers, int width, int height) {
    const size_t n = size_t(std::max(0, width)) * size_t(std::max(0, height));
    Picture out(n * 4, 0);
    for (const PictureLayer& l : layers)
        if (l.visible && l.rgba.size() != n * 4)
            throw InvalidInputError("layer '" + l.name + "' is not the picture's size");
    parallelChunks(n, n, 1u << 16, 0, [&](size_t first, size_t last) {
        for (size_t i = first; i < last; ++i) {
            float S[3] = {0, 0, 0};
            for (const PictureLayer& l : layers) {
                if (!l.visible) continue;
                const uint8_t* px = l.rgba.data() + 4 * i;
                const float a = unit(px[3]);
                for (int c = 0; c < 3; ++c) {
                    const float v = unit(px[c]);
                    switch (l.mode) {
                        case BlendMode::Normal:
                            S[c] = a * v + (1 - a) * S[c];
                            break;
                        case BlendMode::Multiply:
                            S[c] = (1 - a) * S[c] + a * v * S[c];
                            break;
                        case BlendMode::Add:
                            S[c] = std::min(1.0f, S[c] + a * v);
                            break;
                    }
                }
            }
            for (int c = 0; c < 3; ++c) out[4 * i + size_t(c)] = byte(S[c]);
            out[4 * i + 3] = 255;
        }
    });
    return out;
}

}  // namespace drapery
