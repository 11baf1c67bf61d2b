#include "gesture_tools.h"

#include <QPainter>
#include <QPolygonF>
#include <QRadialGradient>
#include <algorithm>
#include <cmath>

#include "document.h"
#include "settings_commands.h"
#include "view_picker.h"

namespace drapery {

namespace {
constexpr double kDegreesPerPixel = 0.5;
}  // namespace

bool WindDragTool::press(const ToolEvent& e) {
    if (e.button != Qt::LeftButton || !(e.modifiers & Qt::ControlModifier)) return false;
    m_last = e.position;
    return picker()->document() != nullptr;
}

void WindDragTool::move(const ToolEvent& e) {
    const QPointF delta = e.position - m_last;
    m_last = e.position;
    Document* doc = picker()->document();
    if (delta.isNull()) return;
    ClothParams p = doc->state().cloth;
    const Vec3 d = p.windDirection.norm() > 0 ? p.windDirection.normalized() : Vec3(1, 0, 0);
    const double az = std::atan2(-d[2], d[0]) - delta.x() * kDegreesPerPixel * M_PI / 180;
    const double el = std::clamp(
        std::asin(std::clamp(d[1], -1.0, 1.0)) - delta.y() * kDegreesPerPixel * M_PI / 180,
        -M_PI / 2, M_PI / 2);
    p.windDirection = Vec3(std::cos(el) * std::cos(az), std::sin(el), -std::cos(el) * std::sin(az));
    if (p.windStrength == 0)
        emit message(tr("Wind direction set; give the wind a strength in the Simulation panel"),
                     4000);
    doc->undoStack()->push(new SetClothParamsCommand(doc, tr("Turn the wind"), p));
}

QRectF WindDragTool::gauge() const {
    const double r = std::clamp(std::min(picker()->width(), picker()->height()) * 0.06, 18.0, 40.0);
    return QRectF(picker()->width() - 2 * r - 10, picker()->height() - 2 * r - 10, 2 * r, 2 * r);
}

void WindDragTool::paint(QPainter& painter) const {
    const Document* doc = picker()->document();
    if (!doc) return;
    const ClothParams& p = doc->state().cloth;
    if (p.windStrength <= 0 || !(p.windDirection.norm() > 0)) return;
    const CameraState c = picker()->camera();
    const Vec3 forward = (c.focalPoint - c.position).normalized();
    const Vec3 right = (forward % c.viewUp).normalized(), up = right % forward;
    const Vec3 d = p.windDirection.normalized();
    const QRectF g = gauge();
    const QPointF centre = g.center();
    const double radius = g.width() / 2;
    const QColor blue(40, 110, 200);
    painter.save();
    painter.setPen(QPen(QColor(60, 60, 60, 120), 1));
    painter.setBrush(QColor(255, 255, 255, 150));
    painter.drawEllipse(g);
    const QPointF along(d | right, -(d | up));  // screen y grows downwards
    const double lateral = std::hypot(along.x(), along.y());
    painter.setPen(QPen(blue, 2.5, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
    if (lateral > 0.25) {
        const QPointF u = along / lateral;
        const QPointF tip = centre + along * radius * 0.8, tail = centre - along * radius * 0.8;
        painter.drawLine(tail, tip);
        const QPointF side(-u.y(), u.x());
        const double head = radius * 0.3;
        painter.setBrush(blue);
        painter.drawPolygon(
            QPolygonF{tip, tip - u * head + side * head * 0.5, tip - u * head - side * head * 0.5});
    }
    if (lateral < 0.6) {
        // Mostly along the line of sight: a dot when it blows towards the viewer, else a cross.
        const double s = radius * 0.3;
        if ((d | forward) < 0) {
            painter.setBrush(blue);
            painter.drawEllipse(centre, s * 0.45, s * 0.45);
        } else {
            painter.drawLine(centre + QPointF(-s, -s), centre + QPointF(s, s));
            painter.drawLine(centre + QPointF(-s, s), centre + QPointF(s, -s));
        }
    }
    painter.restore();
}

QRectF LightTool::ball() const {
    const double r = std::clamp(std::min(picker()->width(), picker()->height()) * 0.06, 18.0, 40.0);
    return QRectF(picker()->width() - 2 * r - 10, 10, 2 * r, 2 * r);
}

bool LightTool::press(const ToolEvent& e) {
    if (!picker()->document()) return false;
    m_last = e.position;
    m_onBall = e.button == Qt::LeftButton && ball().contains(e.position);
    if (m_onBall) {
        aim(e.position);
        return true;
    }
    return e.button == Qt::RightButton && (e.modifiers & Qt::ShiftModifier);
}

void LightTool::move(const ToolEvent& e) {
    if (m_onBall) {
        aim(e.position);
        return;
    }
    const QPointF delta = e.position - m_last;
    m_last = e.position;
    if (!delta.isNull()) turn(delta.x() * kDegreesPerPixel, -delta.y() * kDegreesPerPixel);
}

void LightTool::aim(const QPointF& at) {
    // The point pressed on the ball's visible hemisphere is where the light stands.
    const QRectF b = ball();
    QPointF d = (at - b.center()) / (b.width() / 2);
    const double len = std::hypot(d.x(), d.y());
    if (len > 1) d /= len;  // outside the ball: the light at its rim
    const double u = d.x(), v = -d.y();
    const double z = std::sqrt(std::max(0.0, 1 - u * u - v * v));
    Document* doc = picker()->document();
    RenderSettings r = doc->state().render;
    r.lightAzimuth = std::atan2(u, z) * 180 / M_PI;
    r.lightElevation = std::clamp(std::asin(std::clamp(v, -1.0, 1.0)) * 180 / M_PI, -89.0, 89.0);
    doc->undoStack()->push(new SetRenderSettingsCommand(doc, tr("Turn the light"), r));
}

void LightTool::turn(double azimuth, double elevation) {
    Document* doc = picker()->document();
    RenderSettings r = doc->state().render;
    r.lightAzimuth = std::remainder(r.lightAzimuth + azimuth, 360.0);
    r.lightElevation = std::clamp(r.lightElevation + elevation, -89.0, 89.0);
    doc->undoStack()->push(new SetRenderSettingsCommand(doc, tr("Turn the light"), r));
}

void LightTool::paint(QPainter& painter) const {
    const Document* doc = picker()->document();
    if (!doc) return;
    const QRectF b = ball();
    const RenderSettings& r = doc->state().render;
    const double az = r.lightAzimuth * M_PI / 180, el = r.lightElevation * M_PI / 180;
    const QPointF centre = b.center();
    const double radius = b.width() / 2;
    const QPointF light = centre + QPointF(std::sin(az) * std::cos(el), -std::sin(el)) * radius;
    QRadialGradient shade(light, 1.6 * radius);
    shade.setColorAt(0, QColor(250, 248, 240));
    shade.setColorAt(1, QColor(90, 92, 100));
    painter.setPen(QPen(QColor(60, 60, 60, 160), 1));
    painter.setBrush(shade);
    painter.drawEllipse(b);
    const bool behind = std::cos(az) * std::cos(el) < 0;  // the light is behind the cloth
    painter.setBrush(behind ? QColor(120, 120, 120) : QColor(255, 200, 40));
    painter.drawEllipse(light, 4, 4);
}

}  // namespace drapery
