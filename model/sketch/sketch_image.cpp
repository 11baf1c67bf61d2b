#include "sketch_image.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "errors.h"

namespace drapery {

namespace {

// ---- Image headers: the size before decoding, so a hostile header cannot make us allocate. ----

struct HeaderInfo {
    bool known = false;
    bool jpeg = false;
    double width = 0, height = 0;
};

uint32_t be16(const uint8_t* p) {
    return uint32_t(p[0]) << 8 | p[1];
}
uint32_t be32(const uint8_t* p) {
    return be16(p) << 16 | be16(p + 2);
}
uint32_t le16(const uint8_t* p) {
    return uint32_t(p[1]) << 8 | p[0];
}
uint32_t le24(const uint8_t* p) {
    return uint32_t(p[2]) << 16 | le16(p);
}
uint32_t le32(const uint8_t* p) {
    return le16(p + 2) << 16 | le16(p);
}

HeaderInfo readHeader(const std::vector<uint8_t>& b) {
    HeaderInfo h;
    const size_t n = b.size();
    const uint8_t* d = b.data();
    if (n >= 24 && std::memcmp(d, "\x89PNG\r\n\x1a\n", 8) == 0) {
        h.known = true;
        h.width = be32(d + 16);
        h.height = be32(d + 20);
    } else if (n >= 4 && d[0] == 0xFF && d[1] == 0xD8) {
        h.jpeg = true;
        size_t i = 2;
        while (i + 9 < n) {
            if (d[i] != 0xFF) {
                ++i;
                continue;
            }
            const uint8_t m = d[i + 1];
            if (m == 0xFF) {
                ++i;
                continue;
            }
            if (m == 0xD8 || m == 0x01 || (m >= 0xD0 && m <= 0xD7)) {
                i += 2;
                continue;
            }
            if (m == 0xDA || m == 0xD9) break;  // scan data or end before any frame header
            if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
                h.known = true;
                h.height = be16(d + i + 5);
                h.width = be16(d + i + 7);
                break;
            }
            i += 2 + be16(d + i + 2);
        }
    } else if (n >= 26 && d[0] == 'B' && d[1] == 'M') {
        h.known = true;
        h.width = std::abs(double(int32_t(le32(d + 18))));
        h.height = std::abs(double(int32_t(le32(d + 22))));
    } else if (n >= 8 && (std::memcmp(d, "II*\0", 4) == 0 || std::memcmp(d, "MM\0*", 4) == 0)) {
        const bool le = d[0] == 'I';
        auto u16 = [&](size_t o) { return le ? le16(d + o) : be16(d + o); };
        auto u32 = [&](size_t o) { return le ? le32(d + o) : be32(d + o); };
        const size_t ifd = u32(4);
        if (ifd + 2 <= n) {
            const size_t count = u16(ifd);
            for (size_t e = 0; e < count && ifd + 2 + 12 * (e + 1) <= n; ++e) {
                const size_t o = ifd + 2 + 12 * e;
                const uint32_t tag = u16(o), type = u16(o + 2);
                const double value = type == 3 ? u16(o + 8) : type == 4 ? u32(o + 8) : -1;
                if (value < 0) continue;
                if (tag == 256) h.width = value;
                if (tag == 257) h.height = value;
            }
            h.known = h.width > 0 || h.height > 0;
        }
    } else if (n >= 30 && std::memcmp(d, "RIFF", 4) == 0 && std::memcmp(d + 8, "WEBP", 4) == 0) {
        if (std::memcmp(d + 12, "VP8X", 4) == 0) {
            h.known = true;
            h.width = 1.0 + le24(d + 24);
            h.height = 1.0 + le24(d + 27);
        } else if (std::memcmp(d + 12, "VP8L", 4) == 0) {
            const uint32_t bits = le32(d + 21);
            h.known = true;
            h.width = 1.0 + (bits & 0x3FFF);
            h.height = 1.0 + ((bits >> 14) & 0x3FFF);
        } else if (std::memcmp(d + 12, "VP8 ", 4) == 0) {
            h.known = true;
            h.width = le16(d + 26) & 0x3FFF;
            h.height = le16(d + 28) & 0x3FFF;
        }
    }
    return h;
}

std::string megapixels(double px) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", px / 1e6);
    return buf;
}

void checkSize(const HeaderInfo& h, double maxPixels) {
    if (!h.known) return;
    if (h.width <= 0 || h.height <= 0)
        throw FileFormatError("the image is empty (" + std::to_string(int64_t(h.width)) + "×" +
                              std::to_string(int64_t(h.height)) + " pixels)");
    if (h.width * h.height > maxPixels)
        throw FileFormatError("the image is " + std::to_string(int64_t(h.width)) + "×" +
                              std::to_string(int64_t(h.height)) + " pixels; sketches of up to " +
                              megapixels(maxPixels) + " megapixels are read: scale it down first");
}

// Any decoded layout → 8-bit BGR; transparent pixels are composited over white paper.
cv::Mat toBgr8(const cv::Mat& in) {
    cv::Mat m = in;
    if (m.depth() != CV_8U) {
        const double scale = m.depth() == CV_16U                            ? 1.0 / 257.0
                             : (m.depth() == CV_32F || m.depth() == CV_64F) ? 255.0
                                                                            : 1.0;
        m.convertTo(m, CV_8U, scale);
    }
    if (m.channels() == 1) {
        cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
    } else if (m.channels() == 4) {
        cv::Mat bgr(m.size(), CV_8UC3);
        for (int y = 0; y < m.rows; ++y) {
            const uint8_t* s = m.ptr<uint8_t>(y);
            uint8_t* o = bgr.ptr<uint8_t>(y);
            for (int x = 0; x < m.cols; ++x, s += 4, o += 3) {
                const int a = s[3];
                for (int c = 0; c < 3; ++c)
                    o[c] = uint8_t((s[c] * a + 255 * (255 - a) + 127) / 255);
            }
        }
        m = bgr;
    } else if (m.channels() != 3) {
        throw FileFormatError("the image has " + std::to_string(m.channels()) +
                              " channels; Drapery reads grey, colour or colour with alpha");
    }
    return m;
}

// Whether a JPEG's bytes reach its end-of-image marker. libjpeg decodes a truncated file with a
// warning only, filling the missing rows with grey, so a cut-off scan came out as no strokes or
// as distorted ones. The segments are walked from the start (their lengths skip metadata and
// embedded thumbnails, which have end markers of their own), and each scan's entropy-coded data
// to the marker after it.
bool jpegReachesItsEnd(const std::vector<uint8_t>& b) {
    const size_t n = b.size();
    size_t i = 2;  // past the start-of-image marker
    while (i + 1 < n) {
        if (b[i] != 0xFF) return false;
        const uint8_t marker = b[i + 1];
        if (marker == 0xFF) {  // fill byte
            ++i;
            continue;
        }
        i += 2;
        if (marker == 0xD9) return true;
        if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length
        if (i + 1 >= n) return false;
        const size_t length = size_t(b[i]) << 8 | b[i + 1];
        if (length < 2) return false;
        i += length;
        if (marker != 0xDA) continue;
        // A scan: its data runs to the next marker (0xFF then neither a stuffed 0 nor a restart).
        for (; i + 1 < n; ++i)
            if (b[i] == 0xFF && b[i + 1] != 0x00 && b[i + 1] != 0xFF &&
                !(b[i + 1] >= 0xD0 && b[i + 1] <= 0xD7))
                break;
    }
    return false;
}

}  // namespace

DecodedSketch decodeSketchImage(const std::vector<uint8_t>& bytes, int maxWorkingSide,
                                double maxPixels) {
    if (bytes.empty()) throw FileFormatError("the image file is empty");
    const HeaderInfo h = readHeader(bytes);
    checkSize(h, maxPixels);
    int flags = cv::IMREAD_UNCHANGED;
    int factor = 1;
    if (h.jpeg) {
        flags = cv::IMREAD_COLOR;
        const double longer = std::max(h.width, h.height);
        if (h.known && maxWorkingSide > 0) {
            // libjpeg decodes at 1/2, 1/4 or 1/8 for the price of the smaller image.
            for (int f : {8, 4, 2})
                if (longer >= double(f) * maxWorkingSide) {
                    factor = f;
                    break;
                }
            if (factor == 8) flags = cv::IMREAD_REDUCED_COLOR_8;
            if (factor == 4) flags = cv::IMREAD_REDUCED_COLOR_4;
            if (factor == 2) flags = cv::IMREAD_REDUCED_COLOR_2;
        }
    }
    if (h.jpeg && !jpegReachesItsEnd(bytes))
        throw FileFormatError(
            "the JPEG image stops before its end (a truncated or damaged file); its missing part "
            "would be read as blank paper");
    cv::Mat decoded;
    try {
        const cv::Mat buffer(1, int(bytes.size()), CV_8U, const_cast<uint8_t*>(bytes.data()));
        decoded = cv::imdecode(buffer, flags);
    } catch (const cv::Exception& e) {
        throw FileFormatError("the image is damaged or uses an unsupported variant (" + e.err +
                              ")");
    }
    if (decoded.empty())
        throw FileFormatError(
            "this is not an image Drapery can read (PNG, JPEG, TIFF, BMP or WebP), or it is "
            "damaged");
    if (double(decoded.cols) * decoded.rows > maxPixels)
        throw FileFormatError("the image is " + std::to_string(decoded.cols) + "×" +
                              std::to_string(decoded.rows) + " pixels; sketches of up to " +
                              megapixels(maxPixels) + " megapixels are read: scale it down first");
    const cv::Mat bgr = toBgr8(decoded);
    DecodedSketch out;
    out.image.width = bgr.cols;
    out.image.height = bgr.rows;
    out.image.channels = 3;
    out.image.bgr.resize(size_t(bgr.cols) * bgr.rows * 3);
    for (int y = 0; y < bgr.rows; ++y)
        std::memcpy(out.image.bgr.data() + size_t(y) * bgr.cols * 3, bgr.ptr<uint8_t>(y),
                    size_t(bgr.cols) * 3);
    out.originalWidth = bgr.cols * factor;
    out.originalHeight = bgr.rows * factor;
    return out;
}

void checkSketchImageHeader(const std::vector<uint8_t>& bytes, double maxPixels) {
    if (bytes.empty()) throw FileFormatError("the image is empty");
    const HeaderInfo h = readHeader(bytes);
    if (!h.known)
        throw FileFormatError(h.jpeg ? "the JPEG image has no frame header (damaged)"
                                     : "this is not a PNG, JPEG, TIFF, BMP or WebP image");
    checkSize(h, maxPixels);
}

std::vector<uint8_t> readImageFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw FileFormatError("cannot open " + path + ": " + std::strerror(errno));
    const std::streamoff size = in.tellg();
    if (size < 0) throw FileFormatError("cannot read " + path);
    if (uint64_t(size) > kMaxSketchImageBytes)
        throw FileFormatError(path + " is larger than 512 MB; scale the sketch down first");
    std::vector<uint8_t> bytes(static_cast<size_t>(size));
    in.seekg(0);
    if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
        throw FileFormatError("cannot read " + path);
    return bytes;
}

DecodedSketch loadSketchImage(const std::string& path, int maxWorkingSide, double maxPixels) {
    try {
        return decodeSketchImage(readImageFile(path), maxWorkingSide, maxPixels);
    } catch (const FileFormatError& e) {
        const std::string what = e.what();
        if (what.rfind(path, 0) == 0 || what.rfind("cannot", 0) == 0) throw;
        throw FileFormatError(path + ": " + what);
    }
}

namespace {

// ---- Extraction ----

using P2 = cv::Point2d;

double median(std::vector<float> v) {
    if (v.empty()) return 0;
    auto mid = v.begin() + v.size() / 2;
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

struct Branch {
    std::vector<cv::Point> px;
    int a = -1, b = -1;  // node ids of the two ends (-1: a closed loop)
    bool removed = false;
};

struct Node {
    P2 centre{0, 0};
    int pixels = 0;
    bool junction = false;
    std::vector<std::pair<int, int>> ends;  // (branch, 0 for its first pixel / 1 for its last)
};

struct DSU {
    std::vector<int> parent;
    explicit DSU(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
    int find(int x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void unite(int a, int b) { parent[find(a)] = find(b); }
};

// A traced centre line in working pixels, with its summed ink absorption (B, G, R).
struct Trace {
    std::vector<P2> pts;
    bool closed = false;
    cv::Vec3d ink{0, 0, 0};
    int inkSamples = 0;
    InkColour colour = InkColour::Dark;
    bool removed = false;
};

// Direction pointing out of a polyline's end (end 0: its first point), measured over `reach`.
P2 endTangent(const std::vector<P2>& p, int end, double reach) {
    const int n = int(p.size());
    const int start = end == 0 ? 0 : n - 1, step = end == 0 ? 1 : -1;
    double l = 0;
    int i = start;
    while (i + step >= 0 && i + step < n && l < reach) {
        l += cv::norm(p[i + step] - p[i]);
        i += step;
    }
    P2 d = p[start] - p[i];
    const double len = cv::norm(d);
    return len > 0 ? d / len : P2(0, 0);
}

double angleBetween(const P2& a, const P2& b) {
    const double c = std::clamp(a.dot(b) / std::max(1e-12, cv::norm(a) * cv::norm(b)), -1.0, 1.0);
    return std::acos(c) * 180.0 / M_PI;
}

InkColour classify(const cv::Vec3d& ink, int samples, double tolerance) {
    if (samples <= 0) return InkColour::Dark;
    const double b = ink[0] / samples, g = ink[1] / samples, r = ink[2] / samples;
    const double m = std::max({b, g, r, 1e-6});
    const double red = (std::min(g, b) - r) / m, blue = (std::min(r, g) - b) / m;
    if (red > tolerance && red >= blue) return InkColour::Red;
    if (blue > tolerance) return InkColour::Blue;
    return InkColour::Dark;
}

void smoothPolyline(std::vector<P2>& p, bool closed, double sigma) {
    const int n = int(p.size());
    if (n < 3 || sigma <= 0.3) return;
    const int r = int(std::ceil(2.5 * sigma));
    std::vector<double> w(r + 1);
    for (int k = 0; k <= r; ++k) w[k] = std::exp(-0.5 * k * k / (sigma * sigma));
    std::vector<P2> out(n);
    for (int i = 0; i < n; ++i) {
        // Open ends: a symmetric window that shrinks toward the end keeps the end where it is.
        const int ri = closed ? r : std::min({r, i, n - 1 - i});
        P2 s(0, 0);
        double ws = 0;
        for (int k = -ri; k <= ri; ++k) {
            const int j = closed ? ((i + k) % n + n) % n : i + k;
            s += w[std::abs(k)] * p[j];
            ws += w[std::abs(k)];
        }
        out[i] = s / ws;
    }
    p.swap(out);
}

// Zhang & Suen (1984), "A fast parallel algorithm for thinning digital patterns", with the same
// two sub-iterations as OpenCV's ximgproc::thinning, but visiting only the ink's current border:
// a pixel can only be deleted when one of its 4-neighbours is background, and a pixel only joins
// the border when a neighbour is deleted. Cost O(ink pixels × passes) instead of
// O(image × passes).
cv::Mat thinImage(const cv::Mat& mask) {  // mask: CV_8U, non-zero is ink
    const int w = mask.cols + 2, h = mask.rows + 2;
    std::vector<uint8_t> img(size_t(w) * h, 0);
    for (int y = 0; y < mask.rows; ++y) {
        const uint8_t* mp = mask.ptr<uint8_t>(y);
        for (int x = 0; x < mask.cols; ++x) img[size_t(y + 1) * w + x + 1] = mp[x] ? 1 : 0;
    }
    // Neighbours P2..P9 clockwise from north.
    const int off[8] = {-w, -w + 1, 1, w + 1, w, w - 1, -1, -w - 1};
    std::vector<int> border, next, removed;
    std::vector<uint8_t> queued(img.size(), 0);
    for (int i = w; i < int(img.size()) - w; ++i)
        if (img[i] && (!img[i - w] || !img[i + 1] || !img[i + w] || !img[i - 1]))
            border.push_back(i);
    bool changed = true;
    while (changed) {
        changed = false;
        for (int sub = 0; sub < 2; ++sub) {
            removed.clear();
            for (int i : border) {
                if (!img[i]) continue;
                uint8_t p[8];
                int b = 0;
                for (int k = 0; k < 8; ++k) b += (p[k] = img[i + off[k]]);
                if (b < 2 || b > 6) continue;
                int a = 0;
                for (int k = 0; k < 8; ++k) a += (!p[k] && p[(k + 1) & 7]) ? 1 : 0;
                if (a != 1) continue;
                const bool m1 = sub == 0 ? p[0] && p[2] && p[4] : p[0] && p[2] && p[6];
                const bool m2 = sub == 0 ? p[2] && p[4] && p[6] : p[0] && p[4] && p[6];
                if (m1 || m2) continue;
                removed.push_back(i);
            }
            if (removed.empty()) continue;
            changed = true;
            for (int i : removed) img[i] = 0;
            next.clear();
            auto add = [&](int i) {
                if (img[i] && !queued[i]) {
                    queued[i] = 1;
                    next.push_back(i);
                }
            };
            for (int i : border) add(i);
            for (int i : removed)
                for (int k = 0; k < 8; ++k) add(i + off[k]);
            for (int i : next) queued[i] = 0;
            border.swap(next);
        }
    }
    cv::Mat out(mask.size(), CV_8U);
    for (int y = 0; y < mask.rows; ++y) {
        uint8_t* op = out.ptr<uint8_t>(y);
        for (int x = 0; x < mask.cols; ++x) op[x] = img[size_t(y + 1) * w + x + 1] ? 255 : 0;
    }
    return out;
}

class Extractor {
public:
    Extractor(const cv::Mat& work, const SketchExtractParams& params) : m_work(work), m_p(params) {
        m_w = work.cols;
        m_h = work.rows;
        m_diag = std::hypot(double(m_w), double(m_h));
    }

    void run(SketchExtraction& out) {
        absorption();
        inkMask(out);
        if (cv::countNonZero(m_mask) == 0) return;
        m_skel = thinImage(m_mask);
        estimateLineWidth();
        buildGraph();
        pruneAndContract();
        assemble();
        extendEnds();
        bridgeGaps(out);
    }

    std::vector<Trace> traces;
    double lineWidth = 1;  // of the ink mask, less its rim
    double maskWidth = 1;
    double inkWidth = 1;

private:
    // Per pixel, the share of the paper's light the ink absorbs in its strongest channel (0..255).
    void absorption() {
        const int f = 8;
        cv::Mat small;
        cv::resize(m_work, small, cv::Size(std::max(1, m_w / f), std::max(1, m_h / f)), 0, 0,
                   cv::INTER_AREA);
        if (small.cols >= 5 && small.rows >= 5) cv::medianBlur(small, small, 5);
        cv::dilate(small, small, cv::Mat());
        const cv::Mat offPage = offPageMask(small);
        cv::GaussianBlur(small, small, cv::Size(0, 0), 1.5);
        cv::resize(small, m_paper, m_work.size(), 0, 0, cv::INTER_LINEAR);
        cv::GaussianBlur(m_work, m_blurred, cv::Size(3, 3), 0.8);
        m_strength.create(m_work.size(), CV_8U);
        const double sx = double(offPage.cols) / m_w, sy = double(offPage.rows) / m_h;
        for (int y = 0; y < m_h; ++y) {
            const uint8_t* ip = m_blurred.ptr<uint8_t>(y);
            const uint8_t* pp = m_paper.ptr<uint8_t>(y);
            uint8_t* sp = m_strength.ptr<uint8_t>(y);
            const uint8_t* off = offPage.ptr<uint8_t>(std::min(offPage.rows - 1, int(y * sy)));
            for (int x = 0; x < m_w; ++x, ip += 3, pp += 3) {
                if (off[std::min(offPage.cols - 1, int(x * sx))]) {
                    sp[x] = 0;
                    continue;
                }
                int best = 0;
                for (int c = 0; c < 3; ++c) {
                    const int paper = std::max<int>(pp[c], 5);
                    best = std::max(best, (std::max(0, paper - ip[c]) * 255) / paper);
                }
                sp[x] = uint8_t(std::min(best, 255));
            }
        }
    }

    // A photo shows the table around the page, a scan the scanner's lid, the lid's shadow and, when
    // slanted, black corners; none of it is ink, and the page's own border would read as a long
    // stroke. The page is found in the paper estimate (the image at an eighth of its size with
    // the ink dilated away) as the region flooded from its brightest point without crossing an
    // edge: a step of more than 6% of that brightness between neighbours. Uneven light changes
    // the paper by a fraction of that per step; the page's border is a step of tens of percent
    // (a flood by grey level alone leaks along a slanted border, whose pixels the border covers
    // by degrees). The page is the flood's convex hull (a page is convex, and a large dark
    // drawing inside it stays in) when that covers 15 to 98% of the image; off the page, and a
    // band one cell wide along its border (the edge and its shadow), nothing is ink.
    static cv::Mat offPageMask(const cv::Mat& paper) {
        cv::Mat off = cv::Mat::zeros(paper.size(), CV_8U);
        if (paper.cols < 8 || paper.rows < 8) return off;
        cv::Mat grey(paper.size(), CV_8U);
        for (int y = 0; y < paper.rows; ++y) {
            const uint8_t* p = paper.ptr<uint8_t>(y);
            uint8_t* g = grey.ptr<uint8_t>(y);
            for (int x = 0; x < paper.cols; ++x, p += 3) g[x] = std::max({p[0], p[1], p[2]});
        }
        cv::Mat smooth;
        cv::GaussianBlur(grey, smooth, cv::Size(0, 0), 2.0);
        cv::Point seed;
        double brightest = 0;
        cv::minMaxLoc(smooth, nullptr, &brightest, nullptr, &seed);
        // Sobel's 3×3 kernel weighs a one-pixel step fourfold.
        cv::Mat gx, gy, magnitude;
        cv::Sobel(grey, gx, CV_32F, 1, 0, 3);
        cv::Sobel(grey, gy, CV_32F, 0, 1, 3);
        cv::magnitude(gx, gy, magnitude);
        cv::Mat barrier = magnitude > 4.0 * 0.06 * brightest;
        cv::dilate(barrier, barrier, cv::Mat());
        cv::Mat flood = cv::Mat::zeros(grey.rows + 2, grey.cols + 2, CV_8U);
        barrier.copyTo(flood(cv::Rect(1, 1, grey.cols, grey.rows)));
        if (flood.at<uint8_t>(seed.y + 1, seed.x + 1)) return off;
        const double step = 0.06 * brightest;
        cv::floodFill(grey, flood, seed, cv::Scalar(), nullptr, cv::Scalar(step), cv::Scalar(step),
                      8 | cv::FLOODFILL_MASK_ONLY | (128 << 8));
        const cv::Mat page = flood(cv::Rect(1, 1, grey.cols, grey.rows)) == 128;
        std::vector<cv::Point> points, hull;
        cv::findNonZero(page, points);
        if (points.size() < 3) return off;
        cv::convexHull(points, hull);
        const double share = cv::contourArea(hull) / double(grey.total());
        if (share < 0.15 || share > 0.98) return off;
        off.setTo(255);
        cv::fillConvexPoly(off, hull, cv::Scalar(0));
        cv::dilate(off, off, cv::Mat());
        return off;
    }

    // Absorption per channel (B, G, R) at one pixel, for the ink's colour.
    cv::Vec3d absorptionAt(int x, int y) const {
        const uint8_t* ip = m_blurred.ptr<uint8_t>(y) + 3 * x;
        const uint8_t* pp = m_paper.ptr<uint8_t>(y) + 3 * x;
        cv::Vec3d a;
        for (int c = 0; c < 3; ++c)
            a[c] = std::clamp(1.0 - double(ip[c]) / std::max<int>(pp[c], 5), 0.0, 1.0);
        return a;
    }

    void inkMask(SketchExtraction& out) {
        // Noise from the (mostly paper) pixels: the median and the scaled median absolute
        // deviation.
        std::array<double, 256> hist{};
        for (int y = 0; y < m_h; ++y) {
            const uint8_t* sp = m_strength.ptr<uint8_t>(y);
            for (int x = 0; x < m_w; ++x) ++hist[sp[x]];
        }
        const double total = double(m_w) * m_h;
        auto medianOf = [&](const std::array<double, 256>& h) {
            double acc = 0;
            for (int i = 0; i < 256; ++i)
                if ((acc += h[i]) >= total / 2) return double(i);
            return 255.0;
        };
        const double med = medianOf(hist);
        std::array<double, 256> dev{};
        for (int i = 0; i < 256; ++i) dev[std::abs(i - int(med))] += hist[i];
        const double sigma = 1.4826 * std::max(0.5, medianOf(dev));
        const int low = int(std::ceil(std::max(255 * m_p.threshold, med + 4.5 * sigma)));
        const int high = int(std::ceil(std::max(255 * 1.6 * m_p.threshold, med + 8.0 * sigma)));

        // Hysteresis: flood from every strong pixel through the weak ones; components too small to
        // hold a stroke are specks.
        const double speck = std::max(3.0, 0.25 * m_p.minStrokeLength * m_diag);
        m_mask = cv::Mat::zeros(m_work.size(), CV_8U);
        std::vector<int> component, stack;
        for (int y0 = 0; y0 < m_h; ++y0)
            for (int x0 = 0; x0 < m_w; ++x0) {
                if (m_strength.at<uint8_t>(y0, x0) < high || m_mask.at<uint8_t>(y0, x0)) continue;
                component.clear();
                stack.assign(1, y0 * m_w + x0);
                m_mask.at<uint8_t>(y0, x0) = 1;
                int minX = x0, maxX = x0, minY = y0, maxY = y0;
                while (!stack.empty()) {
                    const int i = stack.back();
                    stack.pop_back();
                    component.push_back(i);
                    const int x = i % m_w, y = i / m_w;
                    minX = std::min(minX, x), maxX = std::max(maxX, x), minY = std::min(minY, y),
                    maxY = std::max(maxY, y);
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            const int nx = x + dx, ny = y + dy;
                            if (nx < 0 || ny < 0 || nx >= m_w || ny >= m_h) continue;
                            uint8_t& m = m_mask.at<uint8_t>(ny, nx);
                            if (m || m_strength.at<uint8_t>(ny, nx) < low) continue;
                            m = 1;
                            stack.push_back(ny * m_w + nx);
                        }
                }
                const bool isSpeck =
                    std::hypot(double(maxX - minX + 1), double(maxY - minY + 1)) < speck;
                if (isSpeck) ++out.specksRemoved;
                for (int i : component) m_mask.data[i] = isSpeck ? 2 : 255;
            }
        for (int y = 0; y < m_h; ++y) {
            uint8_t* mp = m_mask.ptr<uint8_t>(y);
            for (int x = 0; x < m_w; ++x)
                if (mp[x] == 2) mp[x] = 0;
        }
        // Fill small holes (noise inside wide lines) so they do not become loops in the skeleton.
        std::vector<std::vector<cv::Point>> contours;
        std::vector<cv::Vec4i> hierarchy;
        cv::findContours(m_mask, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);
        const double maxHole = std::max(16.0, std::pow(0.006 * m_diag, 2));
        for (size_t i = 0; i < contours.size(); ++i)
            if (hierarchy[i][3] >= 0 && cv::contourArea(contours[i]) <= maxHole)
                cv::drawContours(m_mask, contours, int(i), cv::Scalar(255), cv::FILLED);
    }

    // The skeleton on a padded grid (index (y + 1) * m_pw + x + 1), so neighbours need no bounds
    // checks: 0 background, 1 skeleton, 2 skeleton already traced.
    int padded(cv::Point p) const { return (p.y + 1) * m_pw + p.x + 1; }
    cv::Point unpadded(int i) const { return {i % m_pw - 1, i / m_pw - 1}; }

    // Skeleton neighbours; a diagonal step is dropped when a 4-neighbour already links the two
    // pixels, so staircases do not look like junctions.
    int neighbours(int i, int* nb) const {
        const uint8_t* g = m_grid.data();
        int n = 0;
        const int e = i + 1, s = i + m_pw, w = i - 1, no = i - m_pw;
        if (g[e]) nb[n++] = e;
        if (g[s]) nb[n++] = s;
        if (g[w]) nb[n++] = w;
        if (g[no]) nb[n++] = no;
        if (g[s + 1] && !g[e] && !g[s]) nb[n++] = s + 1;
        if (g[s - 1] && !g[w] && !g[s]) nb[n++] = s - 1;
        if (g[no - 1] && !g[w] && !g[no]) nb[n++] = no - 1;
        if (g[no + 1] && !g[e] && !g[no]) nb[n++] = no + 1;
        return n;
    }

    int nodeAt(int i) const {
        const auto it = m_nodeOf.find(i);
        return it == m_nodeOf.end() ? -1 : it->second;
    }

    // Two widths: the mask's (its area over the skeleton's length, less the anti-aliased rim),
    // which scales the tracing tolerances, and the ink's, reported to the user: the integrated
    // absorption across the line over its peak.
    void estimateLineWidth() {
        std::vector<float> peak;
        double skeletonPixels = 0, absorbed = 0, area = 0;
        for (int y = 0; y < m_h; ++y) {
            const uint8_t* sp = m_skel.ptr<uint8_t>(y);
            const uint8_t* mp = m_mask.ptr<uint8_t>(y);
            const uint8_t* st = m_strength.ptr<uint8_t>(y);
            for (int x = 0; x < m_w; ++x) {
                if (mp[x]) {
                    absorbed += st[x];
                    ++area;
                }
                if (!sp[x]) continue;
                peak.push_back(st[x]);
                ++skeletonPixels;
            }
        }
        // Skeleton pixels undercount diagonal runs by up to √2; 1.1 is the mean over directions.
        const double length = std::max(1.0, 1.1 * skeletonPixels);
        maskWidth = std::max(1.0, area / length);
        lineWidth = std::max(1.0, maskWidth - 1.0);
        inkWidth = absorbed / (length * std::max(12.0, double(median(peak))));
    }

    void buildGraph() {
        m_pw = m_w + 2;
        m_grid.assign(size_t(m_pw) * (m_h + 2), 0);
        std::vector<int> pixels;
        for (int y = 0; y < m_h; ++y) {
            const uint8_t* sp = m_skel.ptr<uint8_t>(y);
            for (int x = 0; x < m_w; ++x)
                if (sp[x]) {
                    const int i = padded({x, y});
                    m_grid[i] = 1;
                    pixels.push_back(i);
                }
        }
        int nb[8];
        std::vector<int> nodePixels, nodeDegree;
        for (int i : pixels) {
            const int d = neighbours(i, nb);
            if (d != 2) {
                nodePixels.push_back(i);
                nodeDegree.push_back(d);
            }
        }
        // Adjacent junction pixels form one node.
        std::unordered_map<int, int> index;
        index.reserve(nodePixels.size() * 2);
        for (size_t k = 0; k < nodePixels.size(); ++k) index[nodePixels[k]] = int(k);
        DSU dsu(nodePixels.size());
        const int around[8] = {1, -1, m_pw, -m_pw, m_pw + 1, m_pw - 1, -m_pw + 1, -m_pw - 1};
        for (size_t k = 0; k < nodePixels.size(); ++k) {
            if (nodeDegree[k] < 3) continue;
            for (int o : around) {
                const auto it = index.find(nodePixels[k] + o);
                if (it != index.end() && nodeDegree[it->second] >= 3) dsu.unite(int(k), it->second);
            }
        }
        std::vector<int> nodeId(nodePixels.size(), -1);
        m_nodeOf.reserve(nodePixels.size() * 2);
        for (size_t k = 0; k < nodePixels.size(); ++k) {
            const int root = dsu.find(int(k));
            if (nodeId[root] < 0) {
                nodeId[root] = int(m_nodes.size());
                m_nodes.emplace_back();
            }
            Node& node = m_nodes[nodeId[root]];
            const cv::Point p = unpadded(nodePixels[k]);
            node.centre += P2(p.x, p.y);
            ++node.pixels;
            node.junction = node.junction || nodeDegree[k] >= 3;
            m_nodeOf[nodePixels[k]] = nodeId[root];
        }
        for (Node& node : m_nodes) node.centre /= double(node.pixels);

        // Trace branches from every node pixel along degree-2 pixels.
        for (int start : nodePixels) {
            const int from = nodeAt(start);
            int first[8];
            const int count = neighbours(start, first);
            for (int k = 0; k < count; ++k) {
                int cur = first[k];
                const int other = nodeAt(cur);
                if (other >= 0) {
                    // Node next to node: a branch of two pixels, recorded once, none inside a
                    // cluster.
                    if (other != from && start < cur)
                        addBranch({unpadded(start), unpadded(cur)}, from, other);
                    continue;
                }
                if (m_grid[cur] == 2) continue;
                std::vector<cv::Point> px{unpadded(start), unpadded(cur)};
                m_grid[cur] = 2;
                int prev = start, to = -1;
                while (true) {
                    const int c = neighbours(cur, nb);
                    int next = -1;
                    for (int j = 0; j < c; ++j)
                        if (nb[j] != prev && (m_grid[nb[j]] == 1 || nodeAt(nb[j]) >= 0)) {
                            next = nb[j];
                            break;
                        }
                    if (next < 0) break;  // cannot happen on a consistent skeleton; end here
                    px.push_back(unpadded(next));
                    const int node = nodeAt(next);
                    if (node >= 0) {
                        to = node;
                        break;
                    }
                    m_grid[next] = 2;
                    prev = cur;
                    cur = next;
                }
                if (to >= 0) addBranch(std::move(px), from, to);
            }
        }
        // Whatever is left are closed loops without any node.
        for (int i : pixels) {
            if (m_grid[i] != 1 || nodeAt(i) >= 0) continue;
            std::vector<cv::Point> px{unpadded(i)};
            m_grid[i] = 2;
            int prev = -1, cur = i;
            while (true) {
                const int c = neighbours(cur, nb);
                int next = -1;
                for (int j = 0; j < c; ++j)
                    if (nb[j] != prev && m_grid[nb[j]] == 1) {
                        next = nb[j];
                        break;
                    }
                if (next < 0) break;
                m_grid[next] = 2;
                px.push_back(unpadded(next));
                prev = cur;
                cur = next;
            }
            Branch b;
            b.px = std::move(px);
            m_branches.push_back(std::move(b));
        }
    }

    void addBranch(std::vector<cv::Point> px, int a, int b) {
        Branch br;
        br.px = std::move(px);
        br.a = a;
        br.b = b;
        const int id = int(m_branches.size());
        m_branches.push_back(std::move(br));
        m_nodes[a].ends.push_back({id, 0});
        m_nodes[b].ends.push_back({id, 1});
    }

    int liveDegree(int node) const {
        int d = 0;
        for (auto [b, e] : m_nodes[node].ends) d += m_branches[b].removed ? 0 : 1;
        return d;
    }

    static double pixelLength(const std::vector<cv::Point>& px) {
        double l = 0;
        for (size_t i = 1; i < px.size(); ++i)
            l += std::hypot(double(px[i].x - px[i - 1].x), double(px[i].y - px[i - 1].y));
        return l;
    }

    // Spurs (an end hanging off a junction, shorter than the line is wide) come from ragged ink
    // edges and line caps; short junction-to-junction links come from a thick crossing, which
    // thinning splits into two T's.
    void pruneAndContract() {
        const double spur = 1.5 * lineWidth + 3.0;
        for (int pass = 0; pass < 3; ++pass) {
            bool changed = false;
            for (size_t i = 0; i < m_branches.size(); ++i) {
                Branch& b = m_branches[i];
                if (b.removed || b.a < 0) continue;
                const int da = liveDegree(b.a), db = liveDegree(b.b);
                const bool spurEnd = (da == 1 && db >= 3) || (db == 1 && da >= 3);
                if (spurEnd && pixelLength(b.px) < spur) {
                    b.removed = true;
                    changed = true;
                }
            }
            if (!changed) break;
        }
        const double link = 3.0 * lineWidth + 2.0;
        DSU dsu(m_nodes.size());
        for (Branch& b : m_branches) {
            if (b.removed || b.a < 0 || b.a == b.b) continue;
            if (liveDegree(b.a) >= 3 && liveDegree(b.b) >= 3 && pixelLength(b.px) < link) {
                b.removed = true;
                dsu.unite(b.a, b.b);
            }
        }
        // Merge contracted nodes into their representative.
        std::vector<Node> merged(m_nodes.size());
        std::vector<double> weight(m_nodes.size(), 0);
        for (size_t i = 0; i < m_nodes.size(); ++i) {
            const int r = dsu.find(int(i));
            merged[r].centre += m_nodes[i].centre * m_nodes[i].pixels;
            weight[r] += m_nodes[i].pixels;
            merged[r].pixels += m_nodes[i].pixels;
            merged[r].junction = merged[r].junction || m_nodes[i].junction;
            for (auto e : m_nodes[i].ends)
                if (!m_branches[e.first].removed) merged[r].ends.push_back(e);
        }
        for (size_t i = 0; i < merged.size(); ++i)
            if (weight[i] > 0) merged[i].centre /= weight[i];
        for (Branch& b : m_branches)
            if (b.a >= 0) {
                b.a = dsu.find(b.a);
                b.b = dsu.find(b.b);
            }
        m_nodes.swap(merged);
    }

    static std::vector<P2> toPoints(const std::vector<cv::Point>& px) {
        std::vector<P2> p;
        p.reserve(px.size());
        for (const cv::Point& q : px) p.emplace_back(q.x, q.y);
        return p;
    }

    // Pairs the branches at every junction by straightest continuation and walks the pairs into
    // traces.
    void assemble() {
        const size_t nb = m_branches.size();
        std::vector<std::array<std::pair<int, int>, 2>> link(nb, {{{-1, -1}, {-1, -1}}});
        const double reach = std::max(6.0, 3.0 * lineWidth);
        for (Node& node : m_nodes) {
            std::vector<std::pair<int, int>> ends;
            for (auto e : node.ends)
                if (!m_branches[e.first].removed) ends.push_back(e);
            if (ends.size() < 2) continue;
            std::vector<P2> dir(ends.size());
            for (size_t i = 0; i < ends.size(); ++i) {
                const std::vector<P2> pts = toPoints(m_branches[ends[i].first].px);
                dir[i] = -endTangent(pts, ends[i].second, reach);  // away from the junction
            }
            struct Pair {
                double dot;
                size_t i, j;
            };
            std::vector<Pair> pairs;
            for (size_t i = 0; i < ends.size(); ++i)
                for (size_t j = i + 1; j < ends.size(); ++j)
                    if (!(ends[i].first == ends[j].first))
                        pairs.push_back({dir[i].dot(dir[j]), i, j});
            std::sort(pairs.begin(), pairs.end(),
                      [](const Pair& a, const Pair& b) { return a.dot < b.dot; });
            std::vector<char> used(ends.size(), 0);
            const double straight = -std::cos(50.0 * M_PI / 180.0);
            for (const Pair& pr : pairs) {
                if (used[pr.i] || used[pr.j]) continue;
                if (ends.size() > 2 && pr.dot > straight) break;
                used[pr.i] = used[pr.j] = 1;
                link[ends[pr.i].first][ends[pr.i].second] = ends[pr.j];
                link[ends[pr.j].first][ends[pr.j].second] = ends[pr.i];
            }
        }
        std::vector<char> done(nb, 0);
        auto walk = [&](int b, int enterEnd) {
            Trace t;
            int end = enterEnd;
            while (b >= 0 && !done[b]) {
                done[b] = 1;
                std::vector<P2> pts = toPoints(m_branches[b].px);
                if (end == 1) std::reverse(pts.begin(), pts.end());
                size_t from = t.pts.empty() ? 0 : 1;
                for (size_t i = from; i < pts.size(); ++i) t.pts.push_back(pts[i]);
                const int exitEnd = 1 - end;
                const auto next = link[b][exitEnd];
                b = next.first;
                end = next.second;
            }
            return t;
        };
        for (size_t b = 0; b < nb; ++b) {
            if (m_branches[b].removed || done[b]) continue;
            if (m_branches[b].a < 0) {
                Trace t;
                t.pts = toPoints(m_branches[b].px);
                t.closed = true;
                done[b] = 1;
                traces.push_back(std::move(t));
                continue;
            }
            for (int e = 0; e < 2; ++e)
                if (link[b][e].first < 0 && !done[b]) traces.push_back(walk(int(b), e));
        }
        // Cycles of paired branches (closed strokes through junctions).
        for (size_t b = 0; b < nb; ++b)
            if (!m_branches[b].removed && !done[b]) {
                Trace t = walk(int(b), 0);
                t.closed = true;
                traces.push_back(std::move(t));
            }
        for (Trace& t : traces) {
            for (const P2& p : t.pts) {
                t.ink += absorptionAt(int(p.x), int(p.y));
                ++t.inkSamples;
            }
            t.colour = classify(t.ink, t.inkSamples, m_p.colourTolerance);
        }
    }

    // Thinning and spur pruning leave an open end short of the pen's end by up to a line width;
    // the ends are carried on along their tangent to the ink's edge, less the cap's radius.
    void extendEnds() {
        const double reach = std::max(6.0, 3.0 * lineWidth);
        const double cap = 0.5 * maskWidth;  // a round cap's radius
        for (Trace& t : traces) {
            if (t.closed || t.pts.size() < 2) continue;
            for (int e = 0; e < 2; ++e) {
                const P2 p = e == 0 ? t.pts.front() : t.pts.back();
                const P2 dir = endTangent(t.pts, e, reach);
                if (cv::norm(dir) == 0) continue;
                double s = 0;
                while (s < 4 * lineWidth + 4) {
                    const P2 q = p + (s + 0.5) * dir;
                    const int x = int(std::lround(q.x)), y = int(std::lround(q.y));
                    if (x < 0 || y < 0 || x >= m_w || y >= m_h || !m_mask.at<uint8_t>(y, x)) break;
                    s += 0.5;
                }
                const double ext = s - cap;
                if (ext <= 0.5) continue;
                std::vector<P2> added;
                for (double k = 1; k < ext; k += 1) added.push_back(p + k * dir);
                added.push_back(p + ext * dir);
                if (e == 0) {
                    std::reverse(added.begin(), added.end());
                    t.pts.insert(t.pts.begin(), added.begin(), added.end());
                } else {
                    t.pts.insert(t.pts.end(), added.begin(), added.end());
                }
            }
        }
    }

    // Joins stroke ends that face each other across a small gap (a pencil line that broke up,
    // a pen lifted for a moment), greedily from the best-aligned pair.
    void bridgeGaps(SketchExtraction& out) {
        const double gap = std::max(m_p.maxGap * m_diag, lineWidth + 1.0);
        const double reach = std::max(6.0, 3.0 * lineWidth);
        struct End {
            int trace, end;
            P2 pos, dir;
        };
        std::vector<End> ends;
        for (size_t i = 0; i < traces.size(); ++i) {
            const Trace& t = traces[i];
            if (t.closed || t.pts.size() < 2) continue;
            for (int e = 0; e < 2; ++e)
                ends.push_back({int(i), e, e == 0 ? t.pts.front() : t.pts.back(),
                                endTangent(t.pts, e, reach)});
        }
        struct Candidate {
            double score;
            size_t a, b;
        };
        std::vector<Candidate> cand;
        for (size_t i = 0; i < ends.size(); ++i)
            for (size_t j = i + 1; j < ends.size(); ++j) {
                const End &a = ends[i], &b = ends[j];
                if (a.trace == b.trace) continue;
                if (traces[a.trace].colour != traces[b.trace].colour) continue;
                const P2 g = b.pos - a.pos;
                const double d = cv::norm(g);
                if (d > gap) continue;
                const double turnA = d > 1e-9 ? angleBetween(a.dir, g) : 0;
                const double turnB = d > 1e-9 ? angleBetween(b.dir, -g) : 0;
                const double facing = angleBetween(a.dir, -b.dir);
                // Ends that touch only need to continue each other; farther ones must face each
                // other.
                const bool ok = d <= lineWidth + 1.0
                                    ? facing <= 2 * m_p.gapAngle
                                    : turnA <= m_p.gapAngle && turnB <= m_p.gapAngle;
                if (!ok) continue;
                cand.push_back(
                    {d / gap + (turnA + turnB) / (2 * std::max(1.0, m_p.gapAngle)), i, j});
            }
        std::sort(cand.begin(), cand.end(),
                  [](const Candidate& x, const Candidate& y) { return x.score < y.score; });
        // Union of traces as chains: each end joins at most once.
        std::vector<char> endUsed(ends.size(), 0);
        std::vector<std::array<int, 2>> joinedTo(traces.size(),
                                                 {-1, -1});  // end index of the partner
        DSU dsu(traces.size());
        std::vector<std::pair<size_t, size_t>> joins;
        for (const Candidate& c : cand) {
            if (endUsed[c.a] || endUsed[c.b]) continue;
            const int ta = ends[c.a].trace, tb = ends[c.b].trace;
            if (dsu.find(ta) == dsu.find(tb))
                continue;  // would close a chain of pieces into a loop
            endUsed[c.a] = endUsed[c.b] = 1;
            dsu.unite(ta, tb);
            joinedTo[ta][ends[c.a].end] = int(c.b);
            joinedTo[tb][ends[c.b].end] = int(c.a);
            ++out.gapsBridged;
        }
        if (out.gapsBridged == 0) return;
        std::vector<char> done(traces.size(), 0);
        std::vector<Trace> result;
        for (size_t i = 0; i < traces.size(); ++i) {
            if (done[i]) continue;
            if (traces[i].closed || (joinedTo[i][0] >= 0 && joinedTo[i][1] >= 0)) continue;
            // Start from a free end and walk the chain.
            Trace t;
            int cur = int(i), entry = joinedTo[i][0] >= 0 ? 1 : 0;  // enter at the free end
            while (cur >= 0 && !done[cur]) {
                done[cur] = 1;
                std::vector<P2> pts = traces[cur].pts;
                if (entry == 1) std::reverse(pts.begin(), pts.end());
                t.pts.insert(t.pts.end(), pts.begin(), pts.end());
                t.ink += traces[cur].ink;
                t.inkSamples += traces[cur].inkSamples;
                t.colour = traces[cur].colour;
                const int partner = joinedTo[cur][1 - entry];
                if (partner < 0) break;
                cur = ends[partner].trace;
                entry = ends[partner].end;
            }
            result.push_back(std::move(t));
        }
        for (size_t i = 0; i < traces.size(); ++i)
            if (!done[i]) result.push_back(std::move(traces[i]));
        traces.swap(result);
    }

    const cv::Mat& m_work;
    const SketchExtractParams& m_p;
    int m_w = 0, m_h = 0;
    double m_diag = 1;
    cv::Mat m_paper, m_blurred, m_strength, m_mask, m_skel;
    int m_pw = 0;
    std::vector<uint8_t> m_grid;
    std::unordered_map<int, int> m_nodeOf;
    std::vector<Node> m_nodes;
    std::vector<Branch> m_branches;
};

void validate(const SketchExtractParams& p) {
    auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
    if (p.maxWorkingSide < 64 || p.maxWorkingSide > 16384)
        throw InvalidInputError("the working size must be between 64 and 16384 pixels");
    if (!in(p.threshold, 0.01, 0.95))
        throw InvalidInputError("the ink threshold must be between 0.01 and 0.95");
    if (!in(p.minStrokeLength, 0, 0.9))
        throw InvalidInputError(
            "the minimum stroke length must be between 0 and 0.9 of the diagonal");
    if (!in(p.maxGap, 0, 0.5))
        throw InvalidInputError("the largest gap must be between 0 and 0.5 of the diagonal");
    if (!in(p.gapAngle, 0, 90))
        throw InvalidInputError("the gap angle must be between 0 and 90 degrees");
    if (!in(p.colourTolerance, 0.01, 1))
        throw InvalidInputError("the colour tolerance must be between 0.01 and 1");
    if (!in(p.smoothing, 0, 10))
        throw InvalidInputError("the smoothing must be between 0 and 10 line widths");
    if (!in(p.simplifyTolerance, 0, 10))
        throw InvalidInputError("the simplification tolerance must be between 0 and 10 pixels");
}

}  // namespace

SketchExtraction extractSketchStrokes(const SketchImage& image, const SketchExtractParams& params,
                                      int outWidth, int outHeight) {
    validate(params);
    if (image.width <= 0 || image.height <= 0 ||
        image.bgr.size() != size_t(image.width) * image.height * 3)
        throw InvalidInputError(
            "the sketch image is empty or its pixel buffer does not match its size");
    if (outWidth <= 0) outWidth = image.width;
    if (outHeight <= 0) outHeight = image.height;

    SketchExtraction out;
    out.width = outWidth;
    out.height = outHeight;
    const cv::Mat src(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.bgr.data()));
    const double s =
        std::min(1.0, double(params.maxWorkingSide) / std::max(image.width, image.height));
    cv::Mat work = src;
    if (s < 1)
        cv::resize(src, work,
                   cv::Size(std::max(1, int(std::lround(image.width * s))),
                            std::max(1, int(std::lround(image.height * s)))),
                   0, 0, cv::INTER_AREA);
    out.workingScale = double(work.cols) / outWidth;

    Extractor ex(work, params);
    ex.run(out);

    const double fx = double(outWidth) / work.cols, fy = double(outHeight) / work.rows;
    const double minLength =
        params.minStrokeLength * std::hypot(double(outWidth), double(outHeight));
    for (Trace& t : ex.traces) {
        if (t.pts.size() < 2) {
            ++out.shortDropped;
            continue;
        }
        smoothPolyline(t.pts, t.closed, 0.5 * params.smoothing * std::max(2.0, ex.lineWidth));
        std::vector<cv::Point2f> in(t.pts.begin(), t.pts.end()), simple;
        if (params.simplifyTolerance > 0)
            cv::approxPolyDP(in, simple, params.simplifyTolerance, t.closed);
        else
            simple = in;
        SketchStroke st;
        for (const cv::Point2f& p : simple)
            st.points.push_back({(p.x + 0.5) * fx - 0.5, (p.y + 0.5) * fy - 0.5});
        if (t.closed && st.points.size() > 2) st.points.push_back(st.points.front());
        for (size_t i = 1; i < st.points.size(); ++i)
            st.length += std::hypot(st.points[i][0] - st.points[i - 1][0],
                                    st.points[i][1] - st.points[i - 1][1]);
        if (st.length < minLength || st.points.size() < 2) {
            ++out.shortDropped;
            continue;
        }
        st.ink = t.colour;
        st.convex = t.colour != InkColour::Blue;
        st.lineWidth = ex.inkWidth * fx;
        out.strokes.push_back(std::move(st));
    }
    // Longest first: the order the folds are built in and listed.
    std::stable_sort(
        out.strokes.begin(), out.strokes.end(),
        [](const SketchStroke& a, const SketchStroke& b) { return a.length > b.length; });
    return out;
}

std::vector<uint8_t> thinZhangSuen(const std::vector<uint8_t>& mask, int width, int height) {
    if (width <= 0 || height <= 0 || mask.size() != size_t(width) * height)
        throw InvalidInputError("the mask is empty or does not match its size");
    const cv::Mat in(height, width, CV_8U, const_cast<uint8_t*>(mask.data()));
    const cv::Mat out = thinImage(in);
    return std::vector<uint8_t>(out.data, out.data + mask.size());
}

std::array<double, 2> imageToViewport(const OverlayPlacement& pl, int iw, int ih, double vw,
                                      double vh, const std::array<double, 2>& p) {
    const double s = vh / std::max(1, ih) * pl.scale;
    return {vw / 2 + pl.offsetX * vh + (p[0] + 0.5 - iw / 2.0) * s,
            vh / 2 + pl.offsetY * vh + (p[1] + 0.5 - ih / 2.0) * s};
}

std::array<double, 2> viewportToImage(const OverlayPlacement& pl, int iw, int ih, double vw,
                                      double vh, const std::array<double, 2>& q) {
    const double s = vh / std::max(1, ih) * pl.scale;
    return {(q[0] - vw / 2 - pl.offsetX * vh) / s + iw / 2.0 - 0.5,
            (q[1] - vh / 2 - pl.offsetY * vh) / s + ih / 2.0 - 0.5};
}

}  // namespace drapery
