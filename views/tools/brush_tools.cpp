#include "brush_tools.h"

#include <QPainter>

#include "document.h"
#include "erase_selection.h"
#include "geometry_commands.h"
#include "mesh_commands.h"
#include "view_picker.h"

namespace drapery {

namespace {

// The vertices of the document mesh within the brush of a brushed path.
std::vector<char> verticesUnder(ViewPicker* picker, const QVector<QPointF>& path, double radius,
                                size_t* count) {
    const ClothMesh& mesh = picker->document()->mesh();
    std::vector<char> in(mesh.n_vertices(), 0);
    size_t n = 0;
    picker->forEachBrushHit(path, radius, [&](const Vec3& at, double r) {
        for (auto v : mesh.vertices())
            if (!in[size_t(v.idx())] && (mesh.point(v) - at).norm() <= r) {
                in[size_t(v.idx())] = 1;
                ++n;
            }
    });
    if (count) *count = n;
    return in;
}

}  // namespace

BrushTool::BrushTool(ViewPicker* picker, const BrushSettings* settings, QObject* parent)
    : Tool(picker, parent), m_settings(settings) {}

bool BrushTool::press(const ToolEvent& e) {
    if (e.button != Qt::LeftButton || (e.modifiers & Qt::ControlModifier)) return false;
    m_shift = e.modifiers & Qt::ShiftModifier;
    m_path = {e.position};
    m_hover = e.position;
    emit repaint();
    return true;
}

void BrushTool::move(const ToolEvent& e) {
    m_hover = e.position;
    if (m_path.isEmpty() || QLineF(m_path.back(), e.position).length() >= 1.0)
        m_path.push_back(e.position);
    emit repaint();
}

void BrushTool::release(const ToolEvent&) {
    const QVector<QPointF> path = std::move(m_path);
    m_path.clear();
    emit repaint();
    if (!path.isEmpty() && picker()->document()) apply(path, m_shift);
}

void BrushTool::hover(const QPointF& at) {
    m_hover = at;
    emit repaint();
}

void BrushTool::leave() {
    m_hover.reset();
    emit repaint();
}

void BrushTool::deactivate() {
    m_path.clear();
    m_hover.reset();
}

void BrushTool::paint(QPainter& painter) const {
    const double r = m_settings->radius;
    if (m_path.size() > 1) {
        painter.setPen(QPen(colour(m_shift), 2 * r, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
        painter.drawPolyline(m_path.constData(), int(m_path.size()));
    }
    if (m_hover) {
        // The brush's reach under the pointer: a dark and a light ring, legible on any cloth.
        painter.setBrush(Qt::NoBrush);
        painter.setPen(QPen(QColor(0, 0, 0, 150), 2.5));
        painter.drawEllipse(*m_hover, r, r);
        painter.setPen(QPen(QColor(255, 255, 255, 220), 1.0));
        painter.drawEllipse(*m_hover, r, r);
    }
}

void PinBrushTool::apply(const QVector<QPointF>& path, bool unpin) {
    Document* doc = picker()->document();
    std::vector<int> vertices;
    try {
        const auto in = verticesUnder(picker(), path, radius(), nullptr);
        for (size_t i = 0; i < in.size(); ++i)
            if (in[i]) vertices.push_back(int(i));
    } catch (const std::exception& e) {
        emit failed(tr("Pin"), QString::fromStdString(e.what()));
        return;
    }
    auto command = std::make_unique<SetPinsCommand>(doc, vertices, !unpin);
    if (!command->changesAnything()) {
        emit message(vertices.empty() ? tr("The brush missed the cloth") : tr("No pins changed"),
                     4000);
        return;
    }
    doc->undoStack()->push(command.release());
}

QColor PinBrushTool::colour(bool unpin) const {
    return unpin ? QColor(120, 120, 120, 150) : QColor(240, 190, 20, 150);
}

void SmoothBrushTool::apply(const QVector<QPointF>& path, bool harder) {
    Document* doc = picker()->document();
    size_t count = 0;
    try {
        const auto in = verticesUnder(picker(), path, radius(), &count);
        if (count == 0) {
            emit message(tr("The brush missed the cloth"), 4000);
            return;
        }
        SmoothParams params;
        params.iterations = harder ? 15 : 5;
        auto command = makeSmoothCommand(doc, params, in);
        command->setText(tr("Smooth brush"));
        doc->undoStack()->push(command.release());
    } catch (const std::exception& e) {
        emit failed(tr("Smoothing brush"), QString::fromStdString(e.what()));
        return;
    }
    emit message(tr("Smoothed %n vertices", "", int(count)), 4000);
}

QColor SmoothBrushTool::colour(bool) const {
    return QColor(40, 170, 120, 110);
}

EraserBrushTool::EraserBrushTool(ViewPicker* picker, const BrushSettings* settings,
                                 EraseSelection* selection, QObject* parent)
    : BrushTool(picker, settings, parent), m_selection(selection) {}

void EraserBrushTool::apply(const QVector<QPointF>& path, bool) {
    const ClothMesh& mesh = picker()->document()->mesh();
    std::vector<int> faces;
    try {
        picker()->forEachBrushHit(path, radius(), [&](const Vec3& at, double r) {
            const auto inside = facesInSphere(mesh, at, r);
            faces.insert(faces.end(), inside.begin(), inside.end());
        });
    } catch (const std::exception& e) {
        emit failed(tr("Eraser"), QString::fromStdString(e.what()));
        return;
    }
    m_selection->add(faces);
    if (m_selection->count() == 0) emit message(tr("The brush missed the cloth"), 4000);
}

QColor EraserBrushTool::colour(bool) const {
    return QColor(230, 40, 30, 110);
}

}  // namespace drapery
