#include "tool_box.h"

#include <algorithm>
#include <type_traits>

#include "cloth_view.h"

namespace drapery {

template <class Reporter>
void ToolBox::adopt(Reporter* reporter) {
    connect(reporter, &Reporter::message, this, &ToolBox::message);
    connect(reporter, &Reporter::failed, this, &ToolBox::failed);
    if constexpr (std::is_base_of_v<Tool, Reporter>)
        connect(reporter, &Reporter::declined, this, &ToolBox::declined);
}

ToolBox::ToolBox(ClothView* view, QObject* parent)
    : QObject(parent), m_view(view), m_selection(new EraseSelection(this)) {
    ViewPicker* picker = view->picker();
    m_sketch = new SketchTool(picker, this);
    m_overlay = new OverlayTool(picker, this);
    const std::pair<ToolId, Tool*> tools[] = {
        {ToolId::Sketch, m_sketch},
        {ToolId::Pin, new PinBrushTool(picker, &m_brush, this)},
        {ToolId::EraseLasso, new EraserLassoTool(picker, m_selection, this)},
        {ToolId::EraseBrush, new EraserBrushTool(picker, &m_brush, m_selection, this)},
        {ToolId::SmoothBrush, new SmoothBrushTool(picker, &m_brush, this)},
        {ToolId::Overlay, m_overlay},
    };
    for (const auto& [id, tool] : tools) {
        view->addTool(id, tool);
        adopt(tool);
    }
    for (Tool* gesture : {static_cast<Tool*>(new LightTool(picker, this)),
                          static_cast<Tool*>(new WindDragTool(picker, this))}) {
        view->addGesture(gesture);
        adopt(gesture);
    }
    adopt(m_selection);
    m_selection->setDocument(view->document());
    connect(view, &ClothView::documentSet, m_selection, &EraseSelection::setDocument);
    connect(m_selection, &EraseSelection::changed, view,
            [this] { m_view->setSelectedFaces(m_selection->faces()); });
}

void ToolBox::setBrushRadius(double pixels) {
    m_brush.radius = std::clamp(pixels, BrushSettings::kMinRadius, BrushSettings::kMaxRadius);
    m_view->update();
}

}  // namespace drapery
