#pragma once
// ClothView: the 3D view of a Document. A QOpenGLWidget hosting a vtkGenericOpenGLRenderWindow
// (Debian's VTK Qt widget is built against Qt5, so Drapery hosts VTK itself). VTK renders into its
// own framebuffer; paintGL blits that into the widget's framebuffer.
//
// Interaction lives in tools (views/tools/): each pointer event goes first to the gestures (wind
// and light drags), then to the active tool; what none takes moves the camera. Navigation: left
// drag turns the camera around the cloth, middle drag (or Shift+left) pans, the wheel (or right
// drag) zooms; with a tool active, right drag turns the camera and middle drag pans. The
// document's sketch overlay (an imported drawing) is drawn over the cloth at its opacity, with the
// strokes found in it. All VTK types stay behind the pimpl.

#include <QOpenGLWidget>
#include <functional>
#include <map>
#include <memory>
#include <vector>

#include "document.h"
#include "io/picture_layers.h"
#include "overlay_stroke.h"
#include "tools/tool.h"
#include "tools/view_picker.h"

namespace drapery {

struct LineSegment3;
struct ViewLighting;

class ClothView : public QOpenGLWidget {
    Q_OBJECT
public:
    enum class ViewDirection { Front, Back, Left, Right, Top };
    using OverlayStroke = drapery::OverlayStroke;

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

    // Tools: registered once (the view does not own them), one active at a time.
    ViewPicker* picker() { return &m_picker; }
    void addTool(ToolId id, Tool* tool);
    void addGesture(Tool* gesture);
    ToolId tool() const { return m_toolId; }
    void setTool(ToolId id);

    // Shows these positions instead of the document's (a live simulation); an empty vector goes
    // back to the document.
    void showPreview(const std::vector<Vec3>& positions);
    // Faces shown in red as the eraser's selection (indices into the document mesh).
    void setSelectedFaces(const std::vector<int>& faces);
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
    // transparent: the background has alpha 0. Throws InvalidInputError for a size out of range
    // or when OpenGL cannot provide it.
    QImage renderImage(const QSize& size, bool transparent);

    // The pictures a layered export is split from (io/picture_layers.h), all of the current view
    // at one size: the scene without the cloth; the cloth's coverage (white, over black, behind
    // black bodies); the cloth in its flat colours; lit without highlights, shadows or
    // occlusion; then with shadows; then with occlusion too; and the full picture.
    enum class RenderPass { Background, Coverage, Colour, Light, Shadow, Occlusion, Full };
    struct PassRequest {
        RenderPass pass = RenderPass::Full;
        // The line-art lines drawn over it: these kinds (bits 1 << LineKind), whatever the
        // style; none by default. (renderImage draws what the style shows.)
        uint32_t lineKinds = 0;
    };
    // Opaque pictures, one per request, each read back straight into the buffer `into` names
    // for its index (resized to width × height × 4: RGBA rows top-down, alpha 255; an 8K frame
    // is 130 MB, so it is not copied on the way). Throws as renderImage does.
    // `extraLines` are drawn with the view's own lines (by the kinds a pass asks for).
    void renderPasses(const QSize& size, const std::vector<PassRequest>& passes,
                      const std::function<Picture&(size_t)>& into,
                      const std::vector<LineSegment3>& extraLines = {});
    // Which kinds of line the current view has any of, whatever the style (bits 1 << LineKind).
    uint32_t lineKindsPresent();
    // The pictures of the view's current look that its layers are split from
    // (io/picture_layers.h): seven passes, one more per kind of line the view has, and one for
    // the bodies' outlines (a hidden layer) when bodies are shown.
    LayerRenders renderLayerPictures(const QSize& size);

    QSize sizeHint() const override { return {900, 700}; }

signals:
    void cameraChanged();
    void toolChanged(drapery::ToolId tool);
    void documentSet(drapery::Document* doc);

protected:
    void initializeGL() override;
    void resizeGL(int w, int h) override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void tabletEvent(QTabletEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;
    void leaveEvent(QEvent* event) override;

private:
    // Mouse and pen alike: gestures first, then the active tool, else the camera.
    void pointerPress(const ToolEvent& e);
    void pointerMove(const ToolEvent& e);
    void pointerRelease(const ToolEvent& e);
    void onDocumentChanged(Document::ChangeSet changes);
    void rebuildColliders();
    void rebuildPins();
    void applyRenderSettings();
    void applyOverlay();
    void rebuildHighlight();
    void rebuildWind();
    void reloadOverlay();
    void rebuildLineArt();
    // Draws these segments of these kinds (bits 1 << LineKind) as the line-art layer.
    void showLines(const std::vector<LineSegment3>& segments, uint32_t kinds);
    void setLinesOnTop(bool on);  // the line offset that lets lines win against the surface
    std::vector<LineSegment3> currentLineSegments();
    // The outlines of the bodies shown (planes aside), where the camera sees them past the
    // cloth and every body, for a picture of this size.
    std::vector<LineSegment3> bodyOutlines(const QSize& size);
    enum class ClothLook { AsStyled, NoHighlights, Unlit };
    void styleCloth(ClothLook look, const double* unlitColour = nullptr);
    class ExportFrame;
    // Renders and reads back the window at its current size (the caller has set it up).
    QImage readFrame(const QSize& size, bool keepAlpha);
    // Renders the window and reads its pixels into rgba (size's pixels), rows bottom-up as
    // OpenGL keeps them.
    void renderAndRead(const QSize& size, uint8_t* rgba);
    void styleColliders();
    bool shadowsWanted() const;
    bool occlusionWanted() const;
    void shapeChanged();  // the cloth or a body moved: its ambient occlusion is out of date
    void applyShadowShaders();
    void requestShadows();
    void startShadowJob(bool soft);
    void applyLighting(const ViewLighting& lighting);
    void paintOverlay(QPainter& painter);
    void moveCamera(const QPoint& delta);
    void fitPending();
    CameraState vtkCameraState() const;  // as it is, without a pending fit
    void setupActors();
    void setupShadows();

    struct Impl;
    std::unique_ptr<Impl> m;
    Document* m_doc = nullptr;
    ViewPicker m_picker{this};
    std::map<ToolId, Tool*> m_tools;
    std::vector<Tool*> m_gestures;
    ToolId m_toolId = ToolId::Navigate;
    Tool* m_active = nullptr;     // the tool of m_toolId (null for Navigate)
    Tool* m_dragOwner = nullptr;  // the gesture or tool that took the current drag
    Qt::MouseButton m_dragButton = Qt::NoButton;
    int32_t m_highlight = -1;
    std::vector<OverlayStroke> m_overlayStrokes;
    QMetaObject::Connection m_changedConnection, m_replacedConnection, m_contextConnection;
};

}  // namespace drapery
