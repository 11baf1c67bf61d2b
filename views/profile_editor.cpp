#include "profile_editor.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>

#include "folds/fold_builder.h"

namespace drapery {

int ProfileEditor::s_nextKey = 1;

ProfileEditor::ProfileEditor(QWidget* parent) : QWidget(parent) {
    setObjectName("ProfileEditor");
    setMouseTracking(false);
    setToolTip(tr("Drag the green control points to shape the fold's cross-section"));
}

void ProfileEditor::setProfile(const FoldProfile& profile) {
    if (m_drag >= 0 && profile.controls.size() == m_profile.controls.size()) {
        m_profile = profile;  // an echo of our own drag: keep dragging
    } else {
        m_profile = profile;
        m_drag = -1;
    }
    update();
}

void ProfileEditor::setConvex(bool convex) {
    m_convex = convex;
    update();
}

double ProfileEditor::liftRange() const {
    double hi = 1.0;
    for (const auto& c : m_profile.controls) hi = std::max(hi, c[0]);
    return std::min(hi, 3.0);
}

QPointF ProfileEditor::toWidget(double base, double lift) const {
    const double margin = 14;
    const double w = width() - 2 * margin, h = height() - 2 * margin;
    const double top = liftRange() * 1.1, bottom = -0.15;
    const double x = margin + (base + 1.1) / 2.2 * w;
    const double y = margin + (top - lift) / (top - bottom) * h;
    return {x, m_convex ? y : height() - y};
}

std::pair<double, double> ProfileEditor::fromWidget(const QPointF& p) const {
    const double margin = 14;
    const double w = width() - 2 * margin, h = height() - 2 * margin;
    const double top = liftRange() * 1.1, bottom = -0.15;
    const double py = m_convex ? p.y() : height() - p.y();
    return {(p.x() - margin) / w * 2.2 - 1.1, top - (py - margin) / h * (top - bottom)};
}

QPointF ProfileEditor::controlPosition(size_t k) const {
    const auto& c = m_profile.controls.at(k);
    return toWidget(c[1], c[0]);
}

void ProfileEditor::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), palette().base());
    // The unfolded surface and the triangle reference.
    p.setPen(QPen(palette().mid().color(), 1, Qt::DashLine));
    p.drawLine(toWidget(-1.1, 0), toWidget(1.1, 0));
    p.drawLine(toWidget(-1, 0), toWidget(0, 1));
    p.drawLine(toWidget(1, 0), toWidget(0, 1));
    // The cross-section the fold is built with: the smooth curve through the controls, mirrored.
    const ProfileCurve curve(m_profile);
    QPainterPath path(toWidget(-1.1, 0));
    constexpr int kSteps = 96;
    for (int k = -kSteps; k <= kSteps; ++k) {
        const double t = double(k) / kSteps;
        path.lineTo(toWidget(t, curve(std::abs(t))));
    }
    path.lineTo(toWidget(1.1, 0));
    const QColor line = m_convex ? QColor(200, 40, 40) : QColor(40, 80, 200);
    p.setPen(QPen(line, 2));
    p.setBrush(Qt::NoBrush);
    p.drawPath(path);
    // Fixed points: the ridge (red) and its neighbours (blue), as in the paper's figures.
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(210, 40, 40));
    p.drawEllipse(toWidget(0, 1), 5, 5);
    p.setBrush(QColor(40, 80, 210));
    p.drawEllipse(toWidget(-1, 0), 5, 5);
    p.drawEllipse(toWidget(1, 0), 5, 5);
    for (size_t k = 0; k < m_profile.controls.size(); ++k) {
        const auto& c = m_profile.controls[k];
        p.setBrush(int(k) == m_drag ? QColor(20, 150, 40) : QColor(40, 180, 60));
        p.drawEllipse(toWidget(c[1], c[0]), 6, 6);
        p.setBrush(QColor(40, 180, 60, 110));
        p.drawEllipse(toWidget(-c[1], c[0]), 5, 5);
    }
    p.setPen(palette().text().color());
    p.drawText(rect().adjusted(6, 2, -6, -2), Qt::AlignTop | Qt::AlignLeft,
               QString::fromStdString(m_profile.preset));
}

void ProfileEditor::mousePressEvent(QMouseEvent* e) {
    m_drag = -1;
    double best = 12.0 * 12.0;
    for (size_t k = 0; k < m_profile.controls.size(); ++k) {
        const auto& c = m_profile.controls[k];
        for (bool mirrored : {false, true}) {
            const QPointF d = toWidget(mirrored ? -c[1] : c[1], c[0]) - e->position();
            const double d2 = d.x() * d.x() + d.y() * d.y();
            if (d2 < best) {
                best = d2;
                m_drag = int(k);
                m_dragMirrored = mirrored;
            }
        }
    }
    if (m_drag >= 0) m_mergeKey = s_nextKey++;
    update();
}

void ProfileEditor::mouseMoveEvent(QMouseEvent* e) {
    if (m_drag < 0) return;
    auto [base, lift] = fromWidget(e->position());
    if (m_dragMirrored) base = -base;
    const size_t k = size_t(m_drag);
    auto& c = m_profile.controls;
    // Keep the points in order along the base and inside the profile's valid range.
    const double lo = (k == 0 ? 0.0 : c[k - 1][1]) + 0.02;
    const double hi = (k + 1 == c.size() ? 1.0 : c[k + 1][1]) - 0.02;
    if (lo >= hi) return;
    c[k][1] = std::clamp(base, lo, hi);
    c[k][0] = std::clamp(lift, -0.5, 2.5);
    m_profile.preset = "custom";
    update();
    emit profileEdited(m_profile, m_mergeKey);
}

void ProfileEditor::mouseReleaseEvent(QMouseEvent*) {
    m_drag = -1;
    update();
}

}  // namespace drapery
