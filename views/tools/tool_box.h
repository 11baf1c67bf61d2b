#pragma once
// Every tool of the 3D view, made once and handed to the view: the brushes (with the radius they
// share), the stroke tools, the sketch-image placement, the eraser's selection, and the wind and
// light gestures. The window picks the active tool and wires its actions to these objects; their
// reports (status lines, refusals) come out of the box's three signals.

#include <QObject>

#include "brush_tools.h"
#include "erase_selection.h"
#include "gesture_tools.h"
#include "overlay_tool.h"
#include "stroke_tools.h"

namespace drapery {

class ClothView;
class Document;

class ToolBox : public QObject {
    Q_OBJECT
public:
    explicit ToolBox(ClothView* view, QObject* parent = nullptr);

    SketchTool* sketch() const { return m_sketch; }
    OverlayTool* overlay() const { return m_overlay; }
    EraseSelection* selection() const { return m_selection; }
    double brushRadius() const { return m_brush.radius; }
    void setBrushRadius(double pixels);

signals:
    void message(const QString& text, int timeoutMs);
    void failed(const QString& title, const QString& message);
    void declined(const QString& reason);

private:
    template <class Reporter>
    void adopt(Reporter* reporter);
    ClothView* m_view;
    BrushSettings m_brush;
    EraseSelection* m_selection;
    SketchTool* m_sketch;
    OverlayTool* m_overlay;
};

}  // namespace drapery
