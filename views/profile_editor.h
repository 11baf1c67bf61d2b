#pragma once
// ProfileEditor: a fold's cross-section in 2D (the paper's Fig. 7). The lifted chain vertex sits
// at the top, its unlifted neighbour at the base on either side; each control point (r1, r2) is
// drawn at base distance r2 and height r1 and mirrored. Dragging a point (on either side) edits the
// profile; every move emits profileEdited with the drag's merge key, so the caller can push one
// merging command per drag.

#include <QWidget>

#include "project_state.h"

namespace drapery {

class ProfileEditor : public QWidget {
    Q_OBJECT
public:
    explicit ProfileEditor(QWidget* parent = nullptr);

    const FoldProfile& profile() const { return m_profile; }
    void setProfile(const FoldProfile& profile);
    void setConvex(bool convex);
    // The widget position of control point k on the right-hand side (for tests and hit testing).
    QPointF controlPosition(size_t k) const;

    QSize sizeHint() const override { return {280, 180}; }
    QSize minimumSizeHint() const override { return {160, 110}; }

signals:
    void profileEdited(const drapery::FoldProfile& profile, int mergeKey);

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;

private:
    QPointF toWidget(double base, double lift) const;
    std::pair<double, double> fromWidget(const QPointF& p) const;  // (base, lift)
    double liftRange() const;

    FoldProfile m_profile;
    bool m_convex = true;
    int m_drag = -1;  // control point being dragged
    bool m_dragMirrored = false;
    int m_mergeKey = 0;
    static int s_nextKey;
};

}  // namespace drapery
