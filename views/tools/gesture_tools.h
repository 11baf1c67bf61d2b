#pragma once
// Gestures the view offers whatever tool is active, asked before it: Ctrl+left drag turns the
// wind (its arrow shows beside the cloth), and the light ball in the view's top-right corner (press
// or drag on it) or Shift+right drag anywhere aims the key light. Each drag is one undo step.

#include <QRectF>

#include "tool.h"

namespace drapery {

class WindDragTool : public Tool {
    Q_OBJECT
public:
    using Tool::Tool;
    bool press(const ToolEvent& e) override;
    void move(const ToolEvent& e) override;
    // While there is wind, a gauge in the view's bottom-right corner: an arrow along the wind as
    // seen from the camera, shorter as it turns towards or away from the viewer, with a dot (it
    // blows towards you) or a cross (away) when it points along the line of sight, where a 3D
    // arrow shrinks to a blob.
    void paint(QPainter& painter) const override;
    QRectF gauge() const;

private:
    QPointF m_last;
};

class LightTool : public Tool {
    Q_OBJECT
public:
    using Tool::Tool;
    bool press(const ToolEvent& e) override;
    void move(const ToolEvent& e) override;
    // Draws the light ball: a sphere lit from the key light, with a dot where the light stands.
    void paint(QPainter& painter) const override;
    // The ball's place in the view.
    QRectF ball() const;

private:
    void aim(const QPointF& at);
    void turn(double azimuth, double elevation);
    bool m_onBall = false;
    QPointF m_last;
};

}  // namespace drapery
