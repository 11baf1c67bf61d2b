#pragma once
// Fold strokes from a scanned or photographed drawing (OpenCV core, imgproc, imgcodecs).
//
// The paper takes its strokes from a pen on the 3D view; illustrators often draw on paper instead.
// The pipeline, all on one downscaled working copy of the image:
//  1. paper model: the page's colour is estimated at a coarse scale (median of a 1/8 image, so ink,
//     which covers a small share of any neighbourhood, drops out) and every pixel is divided by it,
//     which removes uneven lighting, tinted paper and most paper texture at once; where that
//     estimate turns dark at a sharp edge (the table around a photographed page) nothing is ink;
//  2. ink: per pixel the strongest per-channel absorption 1 - I/paper (red ink absorbs green and
//     blue, blue ink red and green, graphite all three), thresholded with hysteresis (weak pixels
//     are kept where they touch strong ones, as in Canny) above a level set from the measured
//     noise; specks and small holes in wide lines are removed by area;
//  3. centre lines: Zhang-Suen thinning (on the ink's border only), a pixel graph without the
//  redundant diagonals, branches
//     between junctions and ends, spurs shorter than the line width pruned, and branches paired
//     across each junction by straightest continuation, so crossing lines stay whole;
//  4. gaps: ends of different strokes that face each other across a small gap are joined;
//  5. each stroke is smoothed, simplified (Douglas-Peucker) and classified by the mean absorption
//     of its ink: red → convex, blue → concave, neutral (black, graphite) → convex.
// Cost: O(P) in the working image's pixels P plus O(S log S) in skeleton pixels S.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "project_state.h"

namespace drapery {

struct SketchExtractParams {
    int maxWorkingSide = 2000;      // images with a longer side are downscaled first (pixels)
    double threshold = 0.12;        // least ink absorption (0..1) counted as ink, raised over noise
    double minStrokeLength = 0.02;  // strokes shorter than this share of the image diagonal go
    double maxGap = 0.015;          // gaps up to this share of the diagonal are bridged
    double gapAngle = 35.0;         // degrees the bridge may turn from either stroke end
    double colourTolerance = 0.22;  // least chroma (absorption contrast) that makes ink red or blue
    double smoothing = 1.0;         // smoothing window in line widths
    double simplifyTolerance = 0.6;  // Douglas-Peucker tolerance (working pixels)
    bool operator==(const SketchExtractParams&) const = default;
};

enum class InkColour { Dark, Red, Blue };

struct SketchStroke {
    // In image pixels, (0, 0) the centre of the top-left pixel, x to the right and y down.
    std::vector<std::array<double, 2>> points;
    InkColour ink = InkColour::Dark;
    bool convex = true;    // red and dark ink lift the cloth, blue ink pushes it
    double length = 0;     // image pixels
    double lineWidth = 0;  // estimated ink width (image pixels)
    bool operator==(const SketchStroke&) const = default;
};

struct SketchExtraction {
    int width = 0, height = 0;  // of the input image
    double workingScale = 1;    // working image pixels per input pixel (≤ 1)
    std::vector<SketchStroke> strokes;
    size_t specksRemoved = 0;  // ink components too small to be strokes
    size_t shortDropped = 0;   // traced strokes shorter than the minimum length
    size_t gapsBridged = 0;
};

struct SketchImage {
    int width = 0, height = 0;
    int channels = 0;
    std::vector<uint8_t> bgr;  // width*height*3, interleaved B, G, R (OpenCV's order)
};

// Decodes PNG, JPEG, TIFF, BMP or WebP (what this OpenCV build reads) from memory or a file.
// Refuses non-images, empty and zero-sized images and images over maxPixels (checked from the
// header before decoding where the format allows) with FileFormatError. Images larger than needed
// for extraction at maxWorkingSide are decoded reduced where the codec supports it (JPEG): the
// returned size is then the decoded one and originalWidth/Height say the file's own size.
struct DecodedSketch {
    SketchImage image;
    int originalWidth = 0, originalHeight = 0;
};
DecodedSketch decodeSketchImage(const std::vector<uint8_t>& bytes, int maxWorkingSide = 0,
                                double maxPixels = 150e6);
DecodedSketch loadSketchImage(const std::string& path, int maxWorkingSide = 0,
                              double maxPixels = 150e6);
// The largest sketch image file read (and kept in a project).
constexpr uint64_t kMaxSketchImageBytes = uint64_t(512) << 20;
// The raw bytes of a file (for keeping the image in a project), up to kMaxSketchImageBytes.
std::vector<uint8_t> readImageFile(const std::string& path);
// Checks the bytes look like a supported image of a sane size without decoding them (for project
// files): throws FileFormatError for anything else.
void checkSketchImageHeader(const std::vector<uint8_t>& bytes, double maxPixels = 150e6);

// Extracts the strokes. Coordinates are in the pixels of an image of size (outWidth, outHeight)
// (0: the image's own size), so a reduced decode reports in the original file's pixels.
// Throws InvalidInputError for invalid parameters; an image without ink gives no strokes.
SketchExtraction extractSketchStrokes(const SketchImage& image,
                                      const SketchExtractParams& params = {}, int outWidth = 0,
                                      int outHeight = 0);

// Zhang-Suen thinning of a mask (non-zero: ink) to one-pixel skeletons (255), the same result as
// OpenCV's ximgproc::thinning at a cost proportional to the ink rather than the image.
std::vector<uint8_t> thinZhangSuen(const std::vector<uint8_t>& mask, int width, int height);

// Image pixel (pixel-centre coordinates) → viewport position ((0, 0) the top-left corner), for
// the placement described at OverlayPlacement (project_state.h).
std::array<double, 2> imageToViewport(const OverlayPlacement& placement, int imageWidth,
                                      int imageHeight, double viewportWidth, double viewportHeight,
                                      const std::array<double, 2>& imagePoint);
std::array<double, 2> viewportToImage(const OverlayPlacement& placement, int imageWidth,
                                      int imageHeight, double viewportWidth, double viewportHeight,
                                      const std::array<double, 2>& viewportPoint);

}  // namespace drapery
