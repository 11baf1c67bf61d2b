#pragma once
// The three brushes: Pin (Shift unpins), Eraser Brush (adds to the eraser's selection) and
// Smoothing Brush (Taubin smoothing under the brush; Shift smooths harder). Each collects the path
// the brush covered while the left button is down, shows it and the brush's outline under the
// pointer, and acts once on release, as one undo step.

#include <QColor>
#include <QVector>
#include <optional>

#include "tool.h"

namespace drapery {

class EraseSelection;

// Shared by the brushes, in widget pixels.
struct BrushSettings {
    static constexpr double kDefaultRadius = 10.0;
    static constexpr double kMinRadius = 2.0, kMaxRadius = 200.0;
    double radius = kDefaultRadius;
};

class BrushTool : public Tool {
    Q_OBJECT
public:
    BrushTool(ViewPicker* picker, const BrushSettings* settings, QObject* parent = nullptr);
    bool press(const ToolEvent& e) override;
    void move(const ToolEvent& e) override;
    void release(const ToolEvent& e) override;
    void hover(const QPointF& at) override;
    void leave() override;
    void paint(QPainter& painter) const override;
    void deactivate() override;
    double radius() const { return m_settings->radius; }

protected:
    // The brushed path, widget pixels; shift: Shift was held when the drag began.
    virtual void apply(const QVector<QPointF>& path, bool shift) = 0;
    virtual QColor colour(bool shift) const = 0;

private:
    const BrushSettings* m_settings;
    QVector<QPointF> m_path;
    bool m_shift = false;
    std::optional<QPointF> m_hover;
};

class PinBrushTool : public BrushTool {
    Q_OBJECT
public:
    using BrushTool::BrushTool;

protected:
    void apply(const QVector<QPointF>& path, bool unpin) override;
    QColor colour(bool unpin) const override;
};

class SmoothBrushTool : public BrushTool {
    Q_OBJECT
public:
    using BrushTool::BrushTool;

protected:
    void apply(const QVector<QPointF>& path, bool harder) override;
    QColor colour(bool) const override;
};

class EraserBrushTool : public BrushTool {
    Q_OBJECT
public:
    EraserBrushTool(ViewPicker* picker, const BrushSettings* settings, EraseSelection* selection,
                    QObject* parent = nullptr);

protected:
    void apply(const QVector<QPointF>& path, bool) override;
    QColor colour(bool) const override;

private:
    EraseSelection* m_selection;
};

}  // namespace drapery
