#pragma once
// ClothView: the 3D view of a Document. A QOpenGLWidget hosting a vtkGenericOpenGLRenderWindow
// (Debian's VTK Qt widget is built against Qt5, so Drapery hosts VTK itself). VTK renders into its
// own framebuffer; paintGL blits that into the widget's framebuffer.
//
// Navigation: left drag turns the camera around the cloth, middle drag (or Shift+left) pans,
// the wheel (or right drag) zooms. All VTK types stay behind the pimpl.

#include "document.h"

#include <QOpenGLWidget>

#include <memory>

namespace drapery {

class ClothView : public QOpenGLWidget {
    Q_OBJECT
public:
    enum class ViewDirection { Front, Back, Left, Right, Top };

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

    QSize sizeHint() const override { return {900, 700}; }

signals:
    void cameraChanged();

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

    struct Impl;
    std::unique_ptr<Impl> m;
    Document* m_doc = nullptr;
    QMetaObject::Connection m_changedConnection, m_replacedConnection, m_contextConnection;
};

}  // namespace drapery
