#include "view_picker.h"

#include <cmath>

#include "cloth_view.h"
#include "document.h"
#include "folds/eraser.h"
#include "geometry/camera.h"

namespace drapery {

ViewPicker::ViewPicker(const ClothView* view) : m_view(view) {}
ViewPicker::~ViewPicker() = default;

Document* ViewPicker::document() const {
    return m_view->document();
}
CameraState ViewPicker::camera() const {
    return m_view->camera();
}
int ViewPicker::width() const {
    return m_view->width();
}
int ViewPicker::height() const {
    return m_view->height();
}

const TriangleBvh& ViewPicker::surface() {
    if (!m_bvh) m_bvh = std::make_unique<TriangleBvh>(document()->mesh());
    return *m_bvh;
}

std::optional<ViewPicker::Hit> ViewPicker::pick(const QPointF& pixel) {
    if (!document()) return std::nullopt;
    const Ray r = cameraRay(camera(), width(), height(), pixel.x(), pixel.y());
    const auto hit = surface().raycast(r.origin, r.direction);
    if (hit.triangle < 0) return std::nullopt;
    return Hit{hit.point, hit.t, hit.triangle};
}

double ViewPicker::worldLength(double pixels, double depth) const {
    return 2 * depth * std::tan(camera().viewAngle * M_PI / 360) / std::max(1, height()) * pixels;
}

void ViewPicker::forEachBrushHit(const QVector<QPointF>& path, double radiusPixels,
                                 const std::function<void(const Vec3&, double)>& visit) {
    for (const QPointF& p : path)
        if (const auto hit = pick(p)) visit(hit->point, worldLength(radiusPixels, hit->depth));
}

std::vector<int> ViewPicker::facesInLasso(const QVector<QPointF>& polygon) const {
    return drapery::facesInLasso(document()->mesh(), camera(), width(), height(),
                                 toScreen(polygon));
}

QSize ViewPicker::overlayImageSize() const {
    return m_view->overlayImageSize();
}
QPointF ViewPicker::overlayToView(const std::array<double, 2>& p) const {
    return m_view->overlayToView(p);
}
const std::vector<OverlayStroke>& ViewPicker::overlayStrokes() const {
    return m_view->overlayStrokes();
}

std::vector<std::array<double, 2>> ViewPicker::toScreen(const QVector<QPointF>& points) {
    std::vector<std::array<double, 2>> out;
    out.reserve(size_t(points.size()));
    for (const QPointF& p : points) out.push_back({p.x(), p.y()});
    return out;
}

}  // namespace drapery
