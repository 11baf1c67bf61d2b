#pragma once
// What the view offers its tools: the document it shows, its camera and viewport, and hit tests
// against the document's surface (rays through widget pixels, the visible faces inside a lasso).
// The surface index is built on first use and dropped whenever the cloth moves or changes, so a
// tool never picks against a stale surface and nothing is built while nobody picks.

#include <QPointF>
#include <QSize>
#include <QVector>
#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "geometry/triangle_bvh.h"
#include "overlay_stroke.h"
#include "project_state.h"

namespace drapery {

class ClothView;
class Document;

class ViewPicker {
public:
    explicit ViewPicker(const ClothView* view);
    ~ViewPicker();

    Document* document() const;
    CameraState camera() const;
    int width() const;
    int height() const;

    // The document's surface as it is now.
    const TriangleBvh& surface();
    void invalidate() { m_bvh.reset(); }

    struct Hit {
        Vec3 point;
        double depth = 0;  // distance from the camera along the ray
        int face = -1;
    };
    // The first surface point under a pixel, if any.
    std::optional<Hit> pick(const QPointF& pixel);
    // A length of `pixels` on screen as a world length at that depth.
    double worldLength(double pixels, double depth) const;
    // The surface points under each sample of a brushed path, with the brush radius (pixels) as a
    // world radius there; samples off the cloth are skipped.
    void forEachBrushHit(const QVector<QPointF>& path, double radiusPixels,
                         const std::function<void(const Vec3&, double)>& visit);
    // The faces of the document mesh seen inside a closed screen polygon.
    std::vector<int> facesInLasso(const QVector<QPointF>& polygon) const;

    // The imported drawing over the view: its size in image pixels (empty: none), where an image
    // pixel shows in the view, and the strokes found in it.
    QSize overlayImageSize() const;
    QPointF overlayToView(const std::array<double, 2>& imagePoint) const;
    const std::vector<OverlayStroke>& overlayStrokes() const;

    static std::vector<std::array<double, 2>> toScreen(const QVector<QPointF>& points);

private:
    const ClothView* m_view;
    std::unique_ptr<TriangleBvh> m_bvh;
};

}  // namespace drapery
