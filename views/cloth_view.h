#pragma once
// ClothView: the 3D view of a Document. A QOpenGLWidget hosting a vtkGenericOpenGLRenderWindow
// (Debian's VTK Qt widget is built against Qt5, so Drapery hosts VTK itself). VTK renders into its
// own framebuffer; paintGL blits that into the widget's framebuffer.
//
// Navigation: left drag turns the camera around the cloth, middle drag (or Shift+left) pans,
// the wheel (or right drag) zooms. With the Sketch tool, left drag draws a stroke over the view
// (red for convex, blue for concave; Shift while drawing flips the polarity), right drag turns
// the camera and middle drag pans; on release strokeFinished hands the samples (widget pixels)
// to whoever builds the fold. A pen tablet drives the same path through Qt's synthesized mouse
// events. The Pin tool brushes pins on (Shift: off) with the left button the same way. Ctrl+left
// drag turns the wind, shown as an arrow beside the cloth; Shift+right drag turns the light. The
// eraser tools draw a lasso or brush a path with the left button. The document's sketch overlay
// (an imported drawing) is drawn over the cloth at its opacity, with the strokes found in it; the
// Overlay tool moves it (left drag), scales it about the cursor (wheel) and flips a stroke's
// polarity (click) or drops it (right click or Shift+click). All VTK types stay behind the pimpl.

#include <QOpenGLWidget>
#include <array>
#include <memory>
#include <vector>

#include "document.h"

namespace drapery {

// Radius of the pin brush, in widget pixels.
inline constexpr double kPinBrushRadius = 10.0;

class ClothView : public QOpenGLWidget {
    Q_OBJECT
public:
    enum class ViewDirection { Front, Back, Left, Right, Top };
    enum class Tool { Navigate, Sketch, Pin, EraseLasso, EraseBrush, Overlay, SmoothBrush };
    // A stroke found in the overlay image (image pixels), drawn in its polarity's colour.
    struct OverlayStroke {
        std::vector<std::array<double, 2>> points;
        bool convex = true;
        bool dropped = false;
    };

    explicit ClothView(QWidget* parent = nullptr);
    ~ClothView() override;

    // The view follows this document (and re-subscribes when another is set).
    void setDocument(Document* doc);
    Document* document() const { return m_doc; }

    CameraState camera() const;
    void setCamera(const CameraState& camera);
    void fitToView();
    void setViewDirection(ViewDirection direction);

    bool wireframe() const;
    void setWireframe(bool on);
    void setShowColliders(bool on);
    void setShowPins(bool on);
    // Computes the cast shadows of the current scene at full quality now (they otherwise arrive
    // from a worker thread shortly after a change). Exports call it; so can tests.
    void updateShadowsNow();

    Tool tool() const { return m_tool; }
    void setTool(Tool tool);
    // Polarity of new strokes (Shift while drawing gives the other one).
    void setSketchConcave(bool concave) { m_concave = concave; }
    bool sketchConcave() const { return m_concave; }
    // Shows these positions instead of the document's (a live simulation); an empty vector goes
    // back to the document.
    void showPreview(const std::vector<Vec3>& positions);
    // Faces shown in red as the eraser's selection (indices into the document mesh).
    void setSelectedFaces(const std::vector<int>& faces);
    // The pin and eraser brush radius, widget pixels.
    double brushRadius() const { return m_brushRadius; }
    void setBrushRadius(double pixels);
    // Draws this fold's chain over the surface (-1: none).
    void setHighlightedFold(int32_t id);
    int32_t highlightedFold() const { return m_highlight; }

    // The strokes drawn over the overlay image (empty: none).
    void setOverlayStrokes(std::vector<OverlayStroke> strokes);
    const std::vector<OverlayStroke>& overlayStrokes() const { return m_overlayStrokes; }
    // The overlay's size in image pixels (the frame of its strokes); empty without an overlay or
    // when its image cannot be decoded.
    QSize overlayImageSize() const;
    // Viewport position of an overlay image pixel, for the current placement and widget size.
    QPointF overlayToView(const std::array<double, 2>& imagePoint) const;

    // Renders the current view (style, camera, vertical framing) into an image of its own size,
    // up to 8192 pixels on a side, without the orientation axes, pins and other editing marks;
    // transparent: the background has
    // alpha 0. Throws InvalidInputError for a size out of range or when OpenGL cannot provide it.
    QImage renderImage(const QSize& size, bool transparent);

    QSize sizeHint() const override { return {900, 700}; }

signals:
    void cameraChanged();
    void strokeFinished(const QVector<QPointF>& points, bool concave);
    // Pin tool: the path the brush covered (widget pixels); Shift unpins.
    void pinBrushed(const QVector<QPointF>& points, bool unpin);
    // Eraser tools: a lasso (closed screen polygon) or a brushed path, widget pixels.
    void eraseLassoDrawn(const QVector<QPointF>& polygon);
    void eraseBrushed(const QVector<QPointF>& points);
    // The smoothing brush's path (widget pixels), on release.
    void smoothBrushed(const QVector<QPointF>& points);
    // Ctrl+left drag (any tool): turn the wind by these many degrees (azimuth, elevation).
    void windDragged(double azimuth, double elevation);
    // Shift+right drag (any tool): turn the key light by these many degrees.
    void lightDragged(double azimuth, double elevation);
    // The light ball in the view's top-right corner: pressing or dragging in it aims the key light
    // at that point of the visible hemisphere (degrees, as RenderSettings keeps them).
    void lightAimed(double azimuth, double elevation);
    // Overlay tool: the placement the user dragged or scaled the overlay to.
    void overlayPlacementEdited(const drapery::OverlayPlacement& placement);
    // Overlay tool: a click on stroke `index`; drop: right click or Shift (else flip polarity).
    void overlayStrokeClicked(int index, bool drop);

protected:
    void initializeGL() override;
    void resizeGL(int w, int h) override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;

private:
    void onDocumentChanged(Document::ChangeSet changes);
    void rebuildColliders();
    void rebuildPins();
    void applyRenderSettings();
    void applyOverlayAndOcclusion();
    void rebuildHighlight();
    void rebuildWind();
    void reloadOverlay();
    void rebuildLineArt();
    void styleColliders();
    bool shadowsWanted() const;
    void applyShadowShaders();
    void requestShadows();
    void startShadowJob(bool soft);
    void applyShadows(const std::vector<std::vector<float>>& visibility);
    void paintOverlay(QPainter& painter);
    void overlayClick(const QPointF& at, bool drop);
    QRectF lightBall() const;
    void paintLightBall(QPainter& painter);
    bool aimLight(const QPointF& at);

    struct Impl;
    std::unique_ptr<Impl> m;
    Document* m_doc = nullptr;
    Tool m_tool = Tool::Navigate;
    bool m_concave = false;
    int32_t m_highlight = -1;
    QVector<QPointF> m_stroke;
    double m_brushRadius = kPinBrushRadius;
    bool m_strokeConcave = false;
    std::vector<OverlayStroke> m_overlayStrokes;
    bool m_aimingLight = false;
    QMetaObject::Connection m_changedConnection, m_replacedConnection, m_contextConnection;
};

}  // namespace drapery
