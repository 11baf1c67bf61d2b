#include "stroke_tools.h"

#include <QPainter>

#include "document.h"
#include "erase_selection.h"
#include "fold_commands.h"
#include "sketch/stroke.h"
#include "view_picker.h"

namespace drapery {

bool StrokeTool::press(const ToolEvent& e) {
    if (e.button != Qt::LeftButton || (e.modifiers & Qt::ControlModifier)) return false;
    m_shift = e.modifiers & Qt::ShiftModifier;
    m_points = {e.position};
    m_pressure = {e.pressure};
    emit repaint();
    return true;
}

void StrokeTool::move(const ToolEvent& e) {
    if (m_points.isEmpty() || QLineF(m_points.back(), e.position).length() >= 1.0) {
        m_points.push_back(e.position);
        m_pressure.push_back(e.pressure);
    }
    emit repaint();
}

void StrokeTool::release(const ToolEvent&) {
    const QVector<QPointF> points = std::move(m_points);
    const QVector<double> pressure = std::move(m_pressure);
    m_points.clear();
    m_pressure.clear();
    emit repaint();
    if (!points.isEmpty() && picker()->document()) finish(points, pressure);
}

void StrokeTool::paint(QPainter& painter) const {
    if (m_points.size() < 2) return;
    painter.setPen(pen());
    painter.setBrush(Qt::NoBrush);
    if (closed())
        painter.drawPolygon(m_points.constData(), int(m_points.size()));
    else
        painter.drawPolyline(m_points.constData(), int(m_points.size()));
}

QPen SketchTool::pen() const {
    return QPen(strokeConcave() ? QColor(30, 70, 220) : QColor(220, 30, 30), 2, Qt::SolidLine,
                Qt::RoundCap, Qt::RoundJoin);
}

void SketchTool::finish(const QVector<QPointF>& points, const QVector<double>& pressure) {
    build(points, strokeConcave(), pressure);
}

bool SketchTool::build(const QVector<QPointF>& points, bool concave,
                       const QVector<double>& pressure) {
    Document* doc = picker()->document();
    try {
        const CameraState camera = picker()->camera();
        const StrokeProjection proj =
            projectScreenStroke(picker()->surface(), camera, picker()->width(), picker()->height(),
                                ViewPicker::toScreen(points));
        if (proj.points.empty()) {
            emit message(tr("The stroke missed the cloth; nothing changed"), 6000);
            return false;
        }
        FoldParams params = m_params ? m_params() : FoldParams{};
        params.convex = !concave;
        // A pen's pressure along the stroke; a mouse's constant 1 is no pressure at all.
        const bool pen =
            pressure.size() == points.size() &&
            std::any_of(pressure.begin(), pressure.end(), [](double v) { return v != 1.0; });
        if (pen)
            for (size_t i : proj.source) params.pressure.push_back(pressure[qsizetype(i)]);
        FoldReport report;
        auto command = makeSketchFoldCommand(doc, proj.points, params, &camera.position, &report,
                                             &picker()->surface());
        doc->undoStack()->push(command.release());
        emit foldBuilt(report.id);
        QString note = tr("Fold %1: %2 vertices moved, %3 added")
                           .arg(report.id)
                           .arg(report.bandVertices)
                           .arg(report.addedVertices);
        if (report.refined)
            note += tr(" (the cloth under it refined to %1 edges across)").arg(kFoldEdgesAcross);
        if (proj.missed + proj.discarded > 0)
            note +=
                tr(" (%1 samples off the cloth were dropped)").arg(proj.missed + proj.discarded);
        for (const Fold& f : doc->state().folds)
            if (f.id == report.id && report.requestedHeight > 0)
                note += tr("; lowered to %1% of the height asked for, so that it does not pass "
                           "through the cloth next to it")
                            .arg(qRound(100 * f.height / report.requestedHeight));
        if (!report.baked.empty())
            note += tr("; %1 crossed fold(s) baked").arg(report.baked.size());
        emit message(note, 8000);
        return true;
    } catch (const std::exception& e) {
        emit declined(tr("No fold: %1").arg(QString::fromStdString(e.what())));
        return false;
    }
}

EraserLassoTool::EraserLassoTool(ViewPicker* picker, EraseSelection* selection, QObject* parent)
    : StrokeTool(picker, parent), m_selection(selection) {}

QPen EraserLassoTool::pen() const {
    return QPen(QColor(230, 40, 30), 2, Qt::DashLine, Qt::RoundCap, Qt::RoundJoin);
}

void EraserLassoTool::finish(const QVector<QPointF>& points, const QVector<double>&) {
    if (points.size() < 3) {
        emit message(tr("Draw a loop around the area to erase"), 4000);
        return;
    }
    try {
        const auto faces = picker()->facesInLasso(points);
        if (faces.empty()) {
            emit message(tr("The lasso holds no visible part of the cloth"), 4000);
            return;
        }
        m_selection->add(faces);
    } catch (const std::exception& e) {
        emit failed(tr("Eraser"), QString::fromStdString(e.what()));
    }
}

}  // namespace drapery
