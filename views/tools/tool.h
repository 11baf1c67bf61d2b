#pragma once
// The interaction tools of the 3D view. ClothView hands each mouse, wheel, key and hover event to
// the gestures (wind and light drags, always available) and then to the active tool; whatever no
// tool takes turns the camera. A tool reads the scene through its ViewPicker, pushes its own
// commands onto the Document's undo stack, and draws its marks (stroke, lasso, brush circle) over
// the rendered view. No tool knows the main window: it reports through message() and failed().

#include <QCursor>
#include <QObject>
#include <QPointF>
#include <QString>

#include "project_state.h"

class QKeyEvent;
class QPainter;

namespace drapery {

class ViewPicker;

// The tools a user can pick; Navigate has no tool object (the view only turns the camera).
enum class ToolId { Navigate, Sketch, Pin, EraseLasso, EraseBrush, Overlay, SmoothBrush };

// One pointer event in widget pixels. pressure is 1 for a mouse; a tablet pen gives its own.
struct ToolEvent {
    QPointF position;
    Qt::MouseButton button = Qt::NoButton;  // the button that was pressed or released
    Qt::KeyboardModifiers modifiers;
    double pressure = 1.0;
};

class Tool : public QObject {
    Q_OBJECT
public:
    explicit Tool(ViewPicker* picker, QObject* parent = nullptr)
        : QObject(parent), m_picker(picker) {}

    // A press the tool takes makes it the owner of the drag: it then gets every move and the
    // release. A press it declines goes on to the camera.
    virtual bool press(const ToolEvent&) { return false; }
    virtual void move(const ToolEvent&) {}
    virtual void release(const ToolEvent&) {}
    // A press and release of a button the tool did not take, without moving (a right click).
    virtual bool click(const ToolEvent&) { return false; }
    // The wheel (steps of 15 degrees); false lets the camera zoom.
    virtual bool wheel(const QPointF&, double) { return false; }
    virtual bool key(QKeyEvent*) { return false; }
    // The pointer moved with no button down (for a brush outline).
    virtual void hover(const QPointF&) {}
    virtual void leave() {}
    // Marks drawn over the view, in widget pixels.
    virtual void paint(QPainter&) const {}
    virtual QCursor cursor() const { return Qt::CrossCursor; }
    // With this tool active, does a right drag turn the camera (the left button being the tool's)?
    virtual bool rightDragOrbits() const { return true; }
    virtual void deactivate() {}

signals:
    // A line for the status bar.
    void message(const QString& text, int timeoutMs);
    // An operation was refused: the document is unchanged and the user should know why.
    void failed(const QString& title, const QString& message);
    // An operation was declined in passing (a stroke off the cloth): the status bar says why, with
    // no dialog; the document is unchanged.
    void declined(const QString& reason);
    // The tool's marks changed: the view repaints.
    void repaint();

protected:
    ViewPicker* picker() const { return m_picker; }

private:
    ViewPicker* m_picker;
};

}  // namespace drapery
