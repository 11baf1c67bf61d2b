#pragma once
// The tools that draw a line over the view with the left button: Sketch (a fold along the stroke,
// paper §3.2.2; convex by default, concave with the Concave setting or Shift) and Eraser Lasso (a
// loop around the faces to add to the eraser's selection, paper §3.2.1). Right drag turns the
// camera meanwhile.

#include <QVector>
#include <functional>

#include "folds/fold_builder.h"
#include "tool.h"

namespace drapery {

class EraseSelection;

// Collects the samples of a left drag and draws them; the subclass acts on release.
class StrokeTool : public Tool {
    Q_OBJECT
public:
    using Tool::Tool;
    bool press(const ToolEvent& e) override;
    void move(const ToolEvent& e) override;
    void release(const ToolEvent& e) override;
    void paint(QPainter& painter) const override;
    void deactivate() override { m_points.clear(); }

protected:
    virtual void finish(const QVector<QPointF>& points, const QVector<double>& pressure) = 0;
    virtual QPen pen() const = 0;
    virtual bool closed() const { return false; }
    bool shiftAtPress() const { return m_shift; }

private:
    QVector<QPointF> m_points;
    QVector<double> m_pressure;
    bool m_shift = false;
};

class SketchTool : public StrokeTool {
    Q_OBJECT
public:
    using StrokeTool::StrokeTool;
    // Where the parameters of the next fold come from (the Fold Shape panel).
    void setParamsSource(std::function<FoldParams()> source) { m_params = std::move(source); }
    void setConcave(bool concave) { m_concave = concave; }
    bool concave() const { return m_concave; }
    // Builds a fold along a stroke drawn in widget pixels; false when it misses or is refused.
    // pressure: a pen's, per point (empty: a mouse).
    bool build(const QVector<QPointF>& points, bool concave, const QVector<double>& pressure = {});

signals:
    void foldBuilt(int32_t id);

protected:
    void finish(const QVector<QPointF>& points, const QVector<double>& pressure) override;
    QPen pen() const override;

private:
    bool strokeConcave() const { return m_concave != shiftAtPress(); }
    std::function<FoldParams()> m_params;
    bool m_concave = false;
};

class EraserLassoTool : public StrokeTool {
    Q_OBJECT
public:
    EraserLassoTool(ViewPicker* picker, EraseSelection* selection, QObject* parent = nullptr);

protected:
    void finish(const QVector<QPointF>& points, const QVector<double>& pressure) override;
    QPen pen() const override;
    bool closed() const override { return true; }

private:
    EraseSelection* m_selection;
};

}  // namespace drapery
