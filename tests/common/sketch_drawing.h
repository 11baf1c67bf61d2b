#pragma once
// Drawings with known strokes for the sketch-import tests and benchmark: smooth curves drawn with
// OpenCV, then degraded the way scans and phone photos are (blur, sensor noise, paper grain, uneven
// light, JPEG, a slight rotation, pencil instead of ink).

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "sketch/sketch_image.h"
#include "sketch/stroke.h"

namespace drapery::test {

struct DrawnLine {
    std::vector<cv::Point2d> points;  // the centre line, image pixels
    cv::Scalar colour{20, 20, 20};    // BGR
    double width = 4;
    drapery::InkColour ink = drapery::InkColour::Dark;
};

inline const cv::Scalar kBlack{25, 25, 25}, kRed{40, 35, 205}, kBlue{190, 70, 35},
    kPencil{120, 120, 120};

// A cubic Bézier from a to d through the control points b and c, sampled densely.
inline std::vector<cv::Point2d> bezier(cv::Point2d a, cv::Point2d b, cv::Point2d c, cv::Point2d d,
                                       int n = 200) {
    std::vector<cv::Point2d> out;
    for (int i = 0; i <= n; ++i) {
        const double t = double(i) / n, u = 1 - t;
        out.push_back(u * u * u * a + 3 * u * u * t * b + 3 * u * t * t * c + t * t * t * d);
    }
    return out;
}

// `count` gently curved strokes in horizontal bands of the page, so neighbours stay apart.
inline std::vector<DrawnLine> bandStrokes(int width, int height, int count, double lineWidth,
                                          unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<DrawnLine> out;
    const int columns = count > 6 ? 2 : 1;
    const int rows = (count + columns - 1) / columns;
    const double cw = double(width) / columns, rh = double(height) / rows;
    for (int i = 0; i < count; ++i) {
        const int col = i % columns, row = i / columns;
        const double x0 = col * cw + cw * (0.08 + 0.08 * u(rng)),
                     x1 = (col + 1) * cw - cw * (0.08 + 0.08 * u(rng));
        const double yc = (row + 0.5) * rh, amp = 0.3 * rh;
        DrawnLine l;
        l.points = bezier({x0, yc + amp * (u(rng) - 0.5)},
                          {x0 + (x1 - x0) / 3, yc + amp * (u(rng) - 0.5) * 2},
                          {x0 + 2 * (x1 - x0) / 3, yc + amp * (u(rng) - 0.5) * 2},
                          {x1, yc + amp * (u(rng) - 0.5)});
        l.width = lineWidth;
        out.push_back(l);
    }
    return out;
}

inline cv::Mat drawLines(int width, int height, const std::vector<DrawnLine>& lines,
                         cv::Scalar paper = {245, 245, 242}) {
    cv::Mat img(height, width, CV_8UC3, paper);
    for (const DrawnLine& l : lines) {
        std::vector<cv::Point> fixed;
        for (const auto& p : l.points)
            fixed.emplace_back(int(std::lround(p.x * 16)), int(std::lround(p.y * 16)));
        cv::polylines(img, fixed, false, l.colour, int(std::lround(l.width)), cv::LINE_AA, 4);
    }
    return img;
}

struct Degradation {
    double blur = 0;          // Gaussian sigma, pixels
    double noise = 0;         // sensor noise sigma, grey levels
    double paperGrain = 0;    // amplitude of a smooth paper texture, grey levels
    double lightFalloff = 0;  // share of light lost toward one corner (0..1)
    int jpegQuality = 0;      // 0: no JPEG round trip
    double rotation = 0;      // degrees about the centre
};

// Degrades in place; rotates the known lines along with the page.
inline void degrade(cv::Mat& img, std::vector<DrawnLine>& lines, const Degradation& d,
                    unsigned seed) {
    std::mt19937 rng(seed);
    if (d.rotation != 0) {
        const cv::Point2f centre(img.cols / 2.0f, img.rows / 2.0f);
        const cv::Mat r = cv::getRotationMatrix2D(centre, d.rotation, 1.0);
        cv::warpAffine(img, img, r, img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
        for (DrawnLine& l : lines)
            for (auto& p : l.points) {
                const double x =
                    r.at<double>(0, 0) * p.x + r.at<double>(0, 1) * p.y + r.at<double>(0, 2);
                const double y =
                    r.at<double>(1, 0) * p.x + r.at<double>(1, 1) * p.y + r.at<double>(1, 2);
                p = {x, y};
            }
    }
    if (d.blur > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), d.blur);
    cv::Mat f;
    img.convertTo(f, CV_32FC3);
    if (d.paperGrain > 0) {
        cv::Mat grain(img.rows / 4 + 1, img.cols / 4 + 1, CV_32F);
        cv::randn(grain, 0, 1);
        cv::GaussianBlur(grain, grain, cv::Size(0, 0), 1.2);
        cv::normalize(grain, grain, -d.paperGrain, d.paperGrain, cv::NORM_MINMAX);
        cv::resize(grain, grain, img.size(), 0, 0, cv::INTER_CUBIC);
        cv::Mat g3;
        cv::merge(std::vector<cv::Mat>{grain, grain, grain}, g3);
        f += g3;
    }
    if (d.lightFalloff > 0) {
        const double diag = std::hypot(img.cols, img.rows);
        for (int y = 0; y < f.rows; ++y)
            for (int x = 0; x < f.cols; ++x)
                f.at<cv::Vec3f>(y, x) *= float(1 - d.lightFalloff * std::hypot(x, y) / diag);
    }
    if (d.noise > 0) {
        cv::Mat n(f.size(), CV_32FC3);
        cv::theRNG().state = seed;
        cv::randn(n, cv::Scalar::all(0), cv::Scalar::all(d.noise));
        f += n;
    }
    f.convertTo(img, CV_8UC3);
    if (d.jpegQuality > 0) {
        std::vector<uint8_t> buf;
        cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, d.jpegQuality});
        img = cv::imdecode(buf, cv::IMREAD_COLOR);
    }
}

inline drapery::SketchImage toSketchImage(const cv::Mat& bgr) {
    drapery::SketchImage s;
    s.width = bgr.cols;
    s.height = bgr.rows;
    s.channels = 3;
    s.bgr.assign(bgr.data, bgr.data + size_t(bgr.cols) * bgr.rows * 3);
    return s;
}

// Distance from p to the polyline y.
inline double distanceToPolyline(const cv::Point2d& p, const std::vector<cv::Point2d>& y) {
    double best = 1e300;
    for (size_t i = 0; i + 1 < y.size(); ++i) {
        const cv::Point2d d = y[i + 1] - y[i];
        const double len2 = d.dot(d);
        const double t = len2 > 0 ? std::clamp((p - y[i]).dot(d) / len2, 0.0, 1.0) : 0.0;
        best = std::min(best, cv::norm(p - (y[i] + t * d)));
    }
    if (y.size() == 1) best = cv::norm(p - y[0]);
    return best;
}

// The largest distance from the polyline x (sampled every half pixel) to the polyline y.
inline double directedHausdorff(const std::vector<cv::Point2d>& x,
                                const std::vector<cv::Point2d>& y) {
    double worst = 0;
    for (size_t i = 0; i < x.size(); ++i) {
        const cv::Point2d next = i + 1 < x.size() ? x[i + 1] : x[i];
        const int n = std::max(1, int(std::ceil(cv::norm(next - x[i]) / 0.5)));
        for (int k = 0; k < n; ++k)
            worst = std::max(worst, distanceToPolyline(x[i] + (next - x[i]) * (double(k) / n), y));
    }
    return worst;
}

inline double hausdorff(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b) {
    return std::max(directedHausdorff(a, b), directedHausdorff(b, a));
}

inline std::vector<cv::Point2d> toCv(const std::vector<std::array<double, 2>>& p) {
    std::vector<cv::Point2d> out;
    for (const auto& q : p) out.emplace_back(q[0], q[1]);
    return out;
}

// Three horizontal strokes across the middle of the cloth as the camera sees it (red, blue, black),
// in a viewport of the given size, and the surface points they were drawn over.
struct ClothDrawing {
    std::vector<DrawnLine> lines;  // image pixels = viewport pixels
    std::vector<std::vector<drapery::Vec3>> world;
};

inline ClothDrawing strokesOverCloth(const drapery::ClothMesh& mesh,
                                     const drapery::CameraState& camera, int w, int h) {
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (auto v : mesh.vertices()) {
        double x, y;
        if (!drapery::projectToScreen(camera, w, h, mesh.point(v), x, y)) continue;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    const drapery::TriangleBvh bvh(mesh);
    ClothDrawing d;
    const std::pair<cv::Scalar, drapery::InkColour> inks[3] = {{kRed, drapery::InkColour::Red},
                                                               {kBlue, drapery::InkColour::Blue},
                                                               {kBlack, drapery::InkColour::Dark}};
    for (int i = 0; i < 3; ++i) {
        const double y = y0 + (y1 - y0) * (0.35 + 0.17 * i);
        DrawnLine l;
        l.points = bezier({x0 + 0.35 * (x1 - x0), y}, {x0 + 0.45 * (x1 - x0), y - 12},
                          {x0 + 0.55 * (x1 - x0), y + 12}, {x0 + 0.65 * (x1 - x0), y}, 120);
        l.width = 4;
        l.colour = inks[i].first;
        l.ink = inks[i].second;
        std::vector<std::array<double, 2>> screen;
        for (const auto& p : l.points) screen.push_back({p.x + 0.5, p.y + 0.5});
        d.world.push_back(drapery::projectScreenStroke(bvh, camera, w, h, screen).points);
        d.lines.push_back(l);
    }
    return d;
}

}  // namespace drapery::test
