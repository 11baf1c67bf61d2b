#pragma once
// Place Sketch Image: drag the imported drawing over the cloth (left drag), scale it about the
// pointer (wheel), and pick its strokes: a click flips a stroke's polarity, a right click or
// Shift+click drops it (or restores it). Placement edits are undoable steps that merge while one
// drag lasts; stroke choices are pending (the Sketch Import panel holds them).

#include "tool.h"

namespace drapery {

class OverlayTool : public Tool {
    Q_OBJECT
public:
    using Tool::Tool;
    bool press(const ToolEvent& e) override;
    void move(const ToolEvent& e) override;
    void release(const ToolEvent& e) override;
    bool wheel(const QPointF& at, double steps) override;
    QCursor cursor() const override { return Qt::SizeAllCursor; }
    // A right click that did not turn the camera.
    bool click(const ToolEvent& e) override;

signals:
    void strokeClicked(int index, bool drop);

private:
    void place(const OverlayPlacement& placement);
    QPointF m_press, m_last;
};

}  // namespace drapery
