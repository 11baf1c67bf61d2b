#include "overlay_tool.h"

#include <QLineF>
#include <algorithm>
#include <cmath>

#include "document.h"
#include "settings_commands.h"
#include "sketch/sketch_image.h"
#include "view_picker.h"

namespace drapery {

namespace {
constexpr double kClickTravel = 4.0;  // pixels: a press and release closer than this is a click
constexpr double kStrokeReach = 8.0;  // pixels from a stroke that still pick it
}  // namespace

bool OverlayTool::press(const ToolEvent& e) {
    if (e.button != Qt::LeftButton || (e.modifiers & Qt::ControlModifier)) return false;
    m_press = m_last = e.position;
    return true;
}

void OverlayTool::move(const ToolEvent& e) {
    const QPointF delta = e.position - m_last;
    m_last = e.position;
    Document* doc = picker()->document();
    if (!doc || picker()->overlayImageSize().isEmpty() || delta.isNull()) return;
    OverlayPlacement p = doc->state().overlay.placement;
    p.offsetX += delta.x() / std::max(1, picker()->height());
    p.offsetY += delta.y() / std::max(1, picker()->height());
    place(p);
}

void OverlayTool::release(const ToolEvent& e) {
    if (QLineF(e.position, m_press).length() < kClickTravel) click(e);
}

bool OverlayTool::click(const ToolEvent& e) {
    const bool drop = e.button == Qt::RightButton || (e.modifiers & Qt::ShiftModifier);
    int best = -1;
    double bestDistance = kStrokeReach;
    const auto& strokes = picker()->overlayStrokes();
    for (size_t i = 0; i < strokes.size(); ++i) {
        const auto& pts = strokes[i].points;
        for (size_t k = 0; k + 1 < pts.size(); ++k) {
            const QPointF a = picker()->overlayToView(pts[k]),
                          b = picker()->overlayToView(pts[k + 1]);
            const QPointF d = b - a;
            const double len2 = QPointF::dotProduct(d, d);
            const double t =
                len2 > 0 ? std::clamp(QPointF::dotProduct(e.position - a, d) / len2, 0.0, 1.0)
                         : 0.0;
            const double dist = QLineF(e.position, a + t * d).length();
            if (dist < bestDistance) {
                bestDistance = dist;
                best = int(i);
            }
        }
    }
    if (best >= 0) emit strokeClicked(best, drop);
    return best >= 0;
}

bool OverlayTool::wheel(const QPointF& at, double steps) {
    Document* doc = picker()->document();
    const QSize image = picker()->overlayImageSize();
    if (!doc || image.isEmpty()) return false;
    // Scale about the pointer: the image point under it stays there.
    OverlayPlacement p = doc->state().overlay.placement;
    const int iw = image.width(), ih = image.height();
    const double vw = picker()->width(), vh = picker()->height();
    const std::array<double, 2> pointer{at.x(), at.y()};
    const auto under = viewportToImage(p, iw, ih, vw, vh, pointer);
    p.scale = std::clamp(p.scale * std::pow(1.08, steps), 1e-2, 1e2);
    const auto now = imageToViewport(p, iw, ih, vw, vh, under);
    p.offsetX += (pointer[0] - now[0]) / std::max(1.0, vh);
    p.offsetY += (pointer[1] - now[1]) / std::max(1.0, vh);
    place(p);
    return true;
}

void OverlayTool::place(const OverlayPlacement& placement) {
    Document* doc = picker()->document();
    if (doc->state().overlay.empty()) return;
    SketchOverlay o = doc->state().overlay;
    o.placement = placement;
    doc->undoStack()->push(new SetOverlayCommand(doc, tr("Place sketch image"), std::move(o)));
}

}  // namespace drapery
