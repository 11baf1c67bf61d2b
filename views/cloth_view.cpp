#include "cloth_view.h"

#include <vtkActor.h>
#include <vtkArrowSource.h>
#include <vtkAxesActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkLight.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLState.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderStepsPass.h>
#include <vtkRenderer.h>
#include <vtkShaderProperty.h>
#include <vtkTransform.h>
#include <vtkUnsignedCharArray.h>

#include <QFutureWatcher>
#include <QImage>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QPainter>
#include <QRadialGradient>
#include <QTabletEvent>
#include <QTimer>
#include <QWheelEvent>
#include <QtConcurrent/QtConcurrentRun>
#include <atomic>
#include <cmath>
#include <thread>

#include "errors.h"
#include "geometry/camera.h"
#include "geometry/line_art.h"
#include "geometry/shadows.h"
#include "io/picture_layers.h"
#include "mesh_to_polydata.h"
#include "parallel.h"
#include "simulation/colliders.h"
#include "sketch/sketch_image.h"

namespace drapery {

// Per surface (the cloth, then each collider actor; empty for a hidden one).
struct ViewLighting {
    std::vector<std::vector<float>> visibility;  // empty unless the job asked for shadows
    std::vector<SurfaceOcclusion> occlusion;     // empty unless it asked for occlusion
    uint64_t shape = 0;
};

namespace {

// What a lighting job computes: the key light's visibility, the ambient occlusion, or both.
struct ShadowJob {
    std::vector<Vec3> cloth;
    std::vector<std::array<uint32_t, 3>> clothTriangles;
    std::shared_ptr<const std::vector<ColliderSurface>> bodies;  // shared with the view, not copied
    std::vector<bool> casts, shown;
    Vec3 light;
    bool shadows = false, occlusion = false;
    uint64_t shape = 0;  // the view's shape counter when the snapshot was taken
    ShadowParams params;
};

ViewLighting computeLighting(const ShadowJob& job) {
    std::vector<ShadowSurface> scene{{&job.cloth, &job.clothTriangles, true, true}};
    const std::vector<ColliderSurface>& bodies = *job.bodies;
    for (size_t i = 0; i < bodies.size(); ++i)
        if (job.shown[i]) scene.push_back({&bodies[i].points, &bodies[i].triangles, job.casts[i]});
    ViewLighting out;
    out.shape = job.shape;
    // Back to one entry per collider actor.
    const auto spread = [&](auto perSurface, auto& into) {
        into.push_back(perSurface[0]);
        for (size_t i = 0, k = 1; i < bodies.size(); ++i)
            into.push_back(job.shown[i] ? perSurface[k++]
                                        : typename decltype(perSurface)::value_type());
    };
    if (job.shadows) spread(sceneLightVisibility(scene, job.light, job.params), out.visibility);
    if (job.occlusion) {
        OcclusionParams params;
        params.threads = job.params.threads;
        spread(sceneAmbientOcclusion(scene, params), out.occlusion);
    }
    return out;
}

}  // namespace

struct ClothView::Impl {
    vtkSmartPointer<vtkGenericOpenGLRenderWindow> window =
        vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    vtkSmartPointer<vtkRenderer> renderer = vtkSmartPointer<vtkRenderer>::New();
    vtkSmartPointer<vtkRenderer> axesRenderer = vtkSmartPointer<vtkRenderer>::New();
    vtkSmartPointer<vtkAxesActor> axes = vtkSmartPointer<vtkAxesActor>::New();
    MeshPolyData cloth;
    vtkSmartPointer<vtkActor> clothActor = vtkSmartPointer<vtkActor>::New();
    vtkSmartPointer<vtkActor> wireActor = vtkSmartPointer<vtkActor>::New();
    vtkSmartPointer<vtkActor> pinActor = vtkSmartPointer<vtkActor>::New();
    vtkSmartPointer<vtkActor> foldActor = vtkSmartPointer<vtkActor>::New();
    vtkSmartPointer<vtkActor> windActor = vtkSmartPointer<vtkActor>::New();
    vtkSmartPointer<vtkActor> selectionActor = vtkSmartPointer<vtkActor>::New();
    vtkSmartPointer<vtkActor> lineActor = vtkSmartPointer<vtkActor>::New();  // the line-art layer
    // The cloth's crest lines, kept while only the camera moves (they do not depend on it).
    std::vector<CrestLine> crests;
    const Document* crestDoc = nullptr;
    uint64_t crestRevision = 0;
    // What the surfaces' shaders were built for.
    struct ShaderKey {
        bool shadows = false, occlusion = false;
        int bands = 0;  // toon bands (0: not toon)
        double softness = 0;
        bool operator==(const ShaderKey&) const = default;
    };
    std::optional<ShaderKey> shaderKey;
    // Ambient occlusion depends on the shape only: found again when `shape` (counting changes of
    // the cloth's and the bodies' geometry) has moved past the shape it was found for.
    uint64_t shape = 1, occlusionShape = 0;
    std::vector<vtkSmartPointer<vtkActor>> colliderActors;
    // Parallel to colliderActors; rebuilt (never changed in place) so shadow jobs can share it.
    std::shared_ptr<const std::vector<ColliderSurface>> colliderSurfaces =
        std::make_shared<const std::vector<ColliderSurface>>();
    std::vector<bool> colliderCasts;  // drawn bodies other than planes cast shadows
    // Cast shadows: computed off the GUI thread from a snapshot of the scene, a quick one (one
    // ray per vertex) at once and a soft one when the scene has been still for a moment.
    struct ShadowResult {
        uint64_t generation = 0;
        ViewLighting lighting;
    };
    QFutureWatcher<ShadowResult> shadowWatcher;
    QTimer shadowSettle;
    QTimer shadowThrottle;  // quick passes at most every 150 ms (a live run asks every frame)
    uint64_t shadowGeneration = 0, shadowApplied = 0;
    bool shadowPending = false, shadowPendingSoft = false;
    ShadowJob snapshot(bool soft, bool shadows, bool occlusion, const RenderSettings& r,
                       const CameraState& camera) const {
        ShadowJob job;
        job.shadows = shadows;
        // Occlusion is slow (hundreds of milliseconds on the skirt) and does not follow the
        // camera: only the soft pass, once the scene is still, finds it again.
        job.occlusion = occlusion && soft && occlusionShape != shape;
        job.shape = shape;
        vtkPolyData* poly = cloth.polyData();
        job.cloth.resize(size_t(poly->GetNumberOfPoints()));
        for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
            double p[3];
            poly->GetPoint(i, p);
            job.cloth[size_t(i)] = Vec3(p[0], p[1], p[2]);
        }
        const auto& tris = cloth.triangles();
        for (size_t t = 0; t + 2 < tris.size(); t += 3)
            job.clothTriangles.push_back({tris[t], tris[t + 1], tris[t + 2]});
        job.bodies = colliderSurfaces;
        job.casts = colliderCasts;
        for (auto& a : colliderActors) job.shown.push_back(a->GetVisibility() != 0);
        job.light = keyLightDirection(camera, r.lightAzimuth, r.lightElevation);
        // The quick pass keeps to one core: it runs beside a live simulation.
        job.params.samples = soft ? 8 : 1;
        job.params.threads = soft ? 0 : 1;
        return job;
    }
    vtkSmartPointer<vtkLight> key = vtkSmartPointer<vtkLight>::New();
    vtkSmartPointer<vtkLight> fill = vtkSmartPointer<vtkLight>::New();
    bool showColliders = true;
    bool wireframe = false;  // the View menu's overlay (a project may also ask for it)
    bool showPins = true;
    bool inPaint = false;
    QSurface* surface = nullptr;  // the widget context's surface, captured in initializeGL
    bool needsFit = true;
    bool frontOnFit = true;  // the pending fit also turns the camera to the front
    // The camera drag no tool took.
    QPoint lastMouse;
    QPointF pressPosition;
    Qt::KeyboardModifiers dragModifiers;
    // The overlay image, decoded once per imported file (reduced for display).
    QImage overlayImage;
    QSize overlaySize;  // in the file's pixels
    const void* overlayKey = nullptr;
};

ClothView::ClothView(QWidget* parent) : QOpenGLWidget(parent), m(std::make_unique<Impl>()) {
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(200, 150);
    setMouseTracking(true);  // brushes show their outline under the pointer

    auto& w = *m->window;
    w.SetMultiSamples(4);
    w.AddRenderer(m->renderer);
    w.AddRenderer(m->axesRenderer);
    w.SetNumberOfLayers(2);
    m->axesRenderer->SetLayer(1);
    m->axesRenderer->SetViewport(0.0, 0.0, 0.14, 0.18);
    m->axesRenderer->InteractiveOff();
    m->axesRenderer->AddActor(m->axes);
    m->axes->SetShaftTypeToCylinder();
    m->axes->SetTotalLength(1.2, 1.2, 1.2);
    m->axes->AxisLabelsOff();

    // VTK asks the host to make its context current, and to tell whether it is.
    auto makeCurrent = vtkSmartPointer<vtkCallbackCommand>::New();
    makeCurrent->SetClientData(this);
    makeCurrent->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
        // Make the raw context current, not QOpenGLWidget::makeCurrent(): that would also
        // rebind Qt's framebuffer behind the back of VTK's state cache in the middle of a render.
        auto* view = static_cast<ClothView*>(self);
        if (view->context() && view->m->surface &&
            QOpenGLContext::currentContext() != view->context())
            view->context()->makeCurrent(view->m->surface);
    });
    w.AddObserver(vtkCommand::WindowMakeCurrentEvent, makeCurrent);
    auto isCurrent = vtkSmartPointer<vtkCallbackCommand>::New();
    isCurrent->SetClientData(this);
    isCurrent->SetCallback([](vtkObject*, unsigned long, void* self, void* callData) {
        auto* view = static_cast<ClothView*>(self);
        *static_cast<bool*>(callData) =
            view->context() && QOpenGLContext::currentContext() == view->context();
    });
    w.AddObserver(vtkCommand::WindowIsCurrentEvent, isCurrent);
    auto frame = vtkSmartPointer<vtkCallbackCommand>::New();
    frame->SetClientData(this);
    frame->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
        auto* view = static_cast<ClothView*>(self);
        if (!view->m->inPaint) view->update();
    });
    w.AddObserver(vtkCommand::WindowFrameEvent, frame);

    setupActors();
    setupShadows();
}

// The cloth and its overlays (wireframe, line art, pins, fold highlight, wind arrow, eraser
// selection) and the two camera lights.
void ClothView::setupActors() {
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputData(m->cloth.polyData());
    m->clothActor->SetMapper(mapper);
    auto back = vtkSmartPointer<vtkProperty>::New();
    m->clothActor->SetBackfaceProperty(back);
    m->renderer->AddActor(m->clothActor);

    auto wireMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    wireMapper->SetInputData(m->cloth.polyData());
    wireMapper->SetResolveCoincidentTopologyToPolygonOffset();
    m->wireActor->SetMapper(wireMapper);
    m->wireActor->GetProperty()->SetRepresentationToWireframe();
    {
        auto lineMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
        lineMapper->SetInputData(vtkSmartPointer<vtkPolyData>::New());
        lineMapper->SetScalarModeToUseCellData();
        m->lineActor->SetMapper(lineMapper);
        m->lineActor->GetProperty()->SetLineWidth(2.0);
        m->lineActor->GetProperty()->SetLighting(false);
        m->lineActor->GetProperty()->RenderLinesAsTubesOff();
        m->lineActor->SetVisibility(false);
        m->lineActor->PickableOff();
        m->renderer->AddActor(m->lineActor);
        // The silhouettes depend on where the camera is.
        connect(this, &ClothView::cameraChanged, this, [this] {
            if (m_doc && m_doc->state().render.style == RenderStyle::LineArt) rebuildLineArt();
        });
    }
    // Opaque, in a darker grey than the cloth, and 1.5 pixels wide: drawn translucent (35% of a
    // dark grey) and one pixel wide, the lines lost up to 40% of their pixels to the multisampled
    // surface (whole diagonals of the skirt seen from the front; test
    // wireframeOverlayDrawsEveryEdge).
    m->wireActor->GetProperty()->SetColor(0.3, 0.32, 0.38);
    m->wireActor->GetProperty()->LightingOff();
    m->wireActor->GetProperty()->SetLineWidth(1.5);
    m->wireActor->SetVisibility(false);
    m->renderer->AddActor(m->wireActor);

    auto pinMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    m->pinActor->SetMapper(pinMapper);
    m->pinActor->GetProperty()->SetColor(0.95, 0.75, 0.1);
    m->pinActor->GetProperty()->SetPointSize(7);
    m->pinActor->GetProperty()->SetRenderPointsAsSpheres(true);
    m->renderer->AddActor(m->pinActor);

    auto foldMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    m->foldActor->SetMapper(foldMapper);
    m->foldActor->GetProperty()->SetLineWidth(4);
    m->foldActor->GetProperty()->LightingOff();
    m->foldActor->GetProperty()->SetRenderLinesAsTubes(true);
    m->foldActor->SetVisibility(false);
    m->renderer->AddActor(m->foldActor);

    auto arrow = vtkSmartPointer<vtkArrowSource>::New();
    arrow->SetShaftRadius(0.04);
    arrow->SetTipRadius(0.1);
    arrow->SetTipLength(0.3);
    auto windMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    windMapper->SetInputConnection(arrow->GetOutputPort());
    m->windActor->SetMapper(windMapper);
    m->windActor->GetProperty()->SetColor(0.2, 0.55, 0.85);
    m->windActor->SetPickable(false);
    m->windActor->SetVisibility(false);
    m->renderer->AddActor(m->windActor);

    auto selectionMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    selectionMapper->SetResolveCoincidentTopologyToPolygonOffset();
    selectionMapper->SetRelativeCoincidentTopologyPolygonOffsetParameters(-2, -2);
    m->selectionActor->SetMapper(selectionMapper);
    m->selectionActor->GetProperty()->SetColor(0.9, 0.12, 0.1);
    m->selectionActor->GetProperty()->SetOpacity(0.75);
    m->selectionActor->GetProperty()->LightingOff();
    m->selectionActor->SetPickable(false);
    m->selectionActor->SetVisibility(false);
    m->renderer->AddActor(m->selectionActor);

    m->renderer->SetAutomaticLightCreation(false);
    m->key->SetLightTypeToCameraLight();
    m->fill->SetLightTypeToCameraLight();
    m->fill->SetPosition(-1.0, -0.3, 1.0);
    m->fill->SetIntensity(0.35);
    m->renderer->AddLight(m->key);
    m->renderer->AddLight(m->fill);
    m->renderer->SetTwoSidedLighting(true);
    m->renderer->SetUseFXAA(false);
    // The render steps drawn by one pass of their own: translucent bodies are then blended in
    // order (VTK's default weighted order-independent pass lets the background show through along
    // the cloth's edges under multisampling).
    m->renderer->SetPass(vtkSmartPointer<vtkRenderStepsPass>::New());
}

// Cast shadows come from a worker: a quick pass at once (throttled), a soft one once the scene
// has been still for a moment.
void ClothView::setupShadows() {
    m->shadowSettle.setSingleShot(true);
    m->shadowSettle.setInterval(250);
    connect(&m->shadowSettle, &QTimer::timeout, this, [this] { startShadowJob(true); });
    m->shadowThrottle.setSingleShot(true);
    m->shadowThrottle.setInterval(150);
    // A request that had to wait (a job running, or too soon after the last quick one) goes now.
    const auto runPending = [this] {
        if (!m->shadowPending || m->shadowWatcher.isRunning()) return;
        const bool soft = m->shadowPendingSoft;
        m->shadowPending = m->shadowPendingSoft = false;
        startShadowJob(soft);
    };
    connect(&m->shadowThrottle, &QTimer::timeout, this, runPending);
    connect(&m->shadowWatcher, &QFutureWatcher<Impl::ShadowResult>::finished, this,
            [this, runPending] {
                const Impl::ShadowResult r = m->shadowWatcher.result();
                // A synchronous update may have overtaken this job.
                if (r.generation > m->shadowApplied) {
                    m->shadowApplied = r.generation;
                    applyLighting(r.lighting);
                }
                runPending();
            });
    connect(this, &ClothView::cameraChanged, this,
            [this] { requestShadows(); });  // the key is a camera light
}

ClothView::~ClothView() {
    m->shadowWatcher.waitForFinished();
    disconnect(m_contextConnection);
    makeCurrent();
    m->window->Finalize();
    doneCurrent();
}

void ClothView::setDocument(Document* doc) {
    if (m_doc) {
        disconnect(m_changedConnection);
        disconnect(m_replacedConnection);
    }
    m_doc = doc;
    m->crestDoc = nullptr;  // another document (perhaps at the same address): found again
    m->needsFit = true;
    m_picker.invalidate();
    emit documentSet(doc);
    if (!m_doc) return;
    m_changedConnection = connect(m_doc, &Document::changed, this, &ClothView::onDocumentChanged);
    m_replacedConnection = connect(m_doc, &Document::replaced, this, [this] {
        // A project brings its camera; a new or imported cloth is framed from the front, not
        // seen from wherever the last one was turned to.
        if (m_doc->state().camera.valid) {
            setCamera(m_doc->state().camera);
        } else {
            m->needsFit = true;
            m->frontOnFit = true;
        }
    });
    onDocumentChanged(Document::All);
    if (m_doc->state().camera.valid) setCamera(m_doc->state().camera);
}

void ClothView::onDocumentChanged(Document::ChangeSet changes) {
    if (!m_doc) return;
    const ClothMesh& mesh = m_doc->mesh();
    if (changes & Document::Topology)
        m->cloth.rebuild(mesh);
    else if (changes & Document::Geometry)
        m->cloth.updateGeometry(mesh);
    if (changes & (Document::Pins | Document::Geometry | Document::Topology)) rebuildPins();
    if (changes & (Document::Folds | Document::Geometry | Document::Topology)) rebuildHighlight();
    if ((changes & (Document::Folds | Document::Geometry | Document::Topology)) &&
        !(changes & Document::Render))
        rebuildLineArt();
    if (changes & Document::Colliders) rebuildColliders();
    if (changes & (Document::Settings | Document::Topology)) rebuildWind();
    if (changes & Document::Render) applyRenderSettings();
    if (changes & Document::Overlay) reloadOverlay();
    if (changes & (Document::Geometry | Document::Topology)) shapeChanged();
    if (changes & (Document::Geometry | Document::Topology) &&
        !(changes & (Document::Render | Document::Colliders)))
        requestShadows();
    update();
}

void ClothView::reloadOverlay() {
    const SketchOverlay& o = m_doc->state().overlay;
    const void* key = o.empty() ? nullptr : o.image.get();
    if (key == m->overlayKey) return;
    m->overlayKey = key;
    m->overlayImage = QImage();
    m->overlaySize = QSize();
    if (!key) return;
    try {
        // The same decoder as the extraction, so orientation and size agree with the strokes.
        const DecodedSketch d = decodeSketchImage(*o.image, 2048);
        QImage img(d.image.bgr.data(), d.image.width, d.image.height, d.image.width * 3,
                   QImage::Format_BGR888);
        m->overlayImage =
            img.width() > 2048 || img.height() > 2048
                ? img.scaled(2048, 2048, Qt::KeepAspectRatio, Qt::SmoothTransformation)
                : img.copy();
        m->overlaySize = QSize(d.originalWidth, d.originalHeight);
    } catch (const DraperyError&) {
        // An undecodable overlay is simply not drawn; the import panel reports why.
    }
}

QSize ClothView::overlayImageSize() const {
    return m->overlaySize;
}

QPointF ClothView::overlayToView(const std::array<double, 2>& p) const {
    if (!m_doc || m->overlaySize.isEmpty()) return {};
    const auto q = imageToViewport(m_doc->state().overlay.placement, m->overlaySize.width(),
                                   m->overlaySize.height(), width(), height(), p);
    return {q[0], q[1]};
}

void ClothView::setOverlayStrokes(std::vector<OverlayStroke> strokes) {
    m_overlayStrokes = std::move(strokes);
    update();
}

void ClothView::paintOverlay(QPainter& painter) {
    if (!m_doc || m->overlaySize.isEmpty()) return;
    const SketchOverlay& o = m_doc->state().overlay;
    const int iw = m->overlaySize.width(), ih = m->overlaySize.height();
    if (o.visible && !m->overlayImage.isNull()) {
        painter.save();
        painter.setOpacity(o.placement.opacity);
        painter.setRenderHint(QPainter::SmoothPixmapTransform);
        // Multiply: the paper vanishes over the cloth and only the ink darkens it.
        painter.setCompositionMode(QPainter::CompositionMode_Multiply);
        painter.drawImage(QRectF(overlayToView({-0.5, -0.5}), overlayToView({iw - 0.5, ih - 0.5})),
                          m->overlayImage);
        painter.restore();
    }
    for (const OverlayStroke& st : m_overlayStrokes) {
        QPolygonF line;
        for (const auto& p : st.points) line << overlayToView(p);
        const QColor colour = st.dropped  ? QColor(110, 110, 110, 170)
                              : st.convex ? QColor(220, 30, 30)
                                          : QColor(30, 70, 220);
        painter.setPen(QPen(colour, st.dropped ? 1.5 : 2.5,
                            st.dropped ? Qt::DashLine : Qt::SolidLine, Qt::RoundCap,
                            Qt::RoundJoin));
        painter.drawPolyline(line);
    }
}

void ClothView::rebuildPins() {
    auto* mapper = vtkPolyDataMapper::SafeDownCast(m->pinActor->GetMapper());
    mapper->SetInputData(pinnedPoints(m_doc->mesh()));
    m->pinActor->SetVisibility(m->showPins);
}

void ClothView::showPreview(const std::vector<Vec3>& positions) {
    if (!m_doc) return;
    if (positions.empty() || positions.size() != m_doc->mesh().n_vertices())
        m->cloth.updateGeometry(m_doc->mesh());
    else
        m->cloth.updateGeometry(positions);
    shapeChanged();
    requestShadows();
    update();
}

namespace {

void setLightingShader(vtkActor* actor, bool shadows, bool occlusion, int bands,
                       double softness);  // below

void checkExportSize(const QSize& size) {
    if (size.width() < 1 || size.height() < 1 || size.width() > 8192 || size.height() > 8192)
        throw InvalidInputError("an image is 1 to 8192 pixels on a side");
}

}  // namespace

// Sets the window up for export pictures (the size, no editing marks, no axes) and puts it back
// as it was when it goes out of scope.
class ClothView::ExportFrame {
public:
    ExportFrame(ClothView& view, const QSize& size) : m_view(view) {
        checkExportSize(size);
        if (!view.context() || !view.isValid())
            throw InvalidInputError("the 3D view has no OpenGL context yet");
        if (view.m->needsFit) view.fitPending();
        view.updateShadowsNow();
        view.makeCurrent();
        auto& w = *view.m->window;
        m_oldW = w.GetSize()[0];
        m_oldH = w.GetSize()[1];
        m_samples = w.GetMultiSamples();
        m_alpha = view.m->renderer->GetBackgroundAlpha();
        view.m->inPaint = true;
        // Very large pictures without multisampling: four samples of 8192² would take a gigabyte.
        if (qint64(size.width()) * size.height() > qint64(4096) * 4096) w.SetMultiSamples(0);
        w.SetSize(size.width(), size.height());
        view.m->axesRenderer->SetDraw(false);
        // The picture is the cloth (and its bodies): no editing marks.
        for (int i = 0; i < 4; ++i) {
            m_shown[i] = marks()[i]->GetVisibility();
            marks()[i]->SetVisibility(false);
        }
        view.m->renderer->ResetCameraClippingRange();
    }
    ~ExportFrame() {
        auto& w = *m_view.m->window;
        for (int i = 0; i < 4; ++i) marks()[i]->SetVisibility(m_shown[i]);
        m_view.m->axesRenderer->SetDraw(true);
        m_view.m->renderer->SetBackgroundAlpha(m_alpha);
        w.SetMultiSamples(m_samples);
        w.SetSize(m_oldW, m_oldH);
        m_view.m->inPaint = false;
        m_view.doneCurrent();
        m_view.update();
    }
    ExportFrame(const ExportFrame&) = delete;
    ExportFrame& operator=(const ExportFrame&) = delete;

private:
    std::array<vtkActor*, 4> marks() const {
        return {m_view.m->pinActor, m_view.m->foldActor, m_view.m->selectionActor,
                m_view.m->windActor};
    }
    ClothView& m_view;
    int m_oldW = 0, m_oldH = 0, m_samples = 0;
    double m_alpha = 1;
    bool m_shown[4] = {};
};

void ClothView::renderAndRead(const QSize& size, uint8_t* rgba) {
    auto& w = *m->window;
    vtkOpenGLState* state = w.GetState();
    state->Reset();
    state->Push();
    state->vtkglDepthFunc(GL_LEQUAL);
    w.Render();
    makeCurrent();
    QOpenGLExtraFunctions* gl = context()->extraFunctions();
    w.GetDisplayFramebuffer()->Bind(GL_READ_FRAMEBUFFER);
    gl->glReadBuffer(GL_COLOR_ATTACHMENT0);
    gl->glPixelStorei(GL_PACK_ALIGNMENT, 1);
    gl->glReadPixels(0, 0, size.width(), size.height(), GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    const GLenum error = gl->glGetError();
    state->Pop();
    if (error != GL_NO_ERROR)
        throw InvalidInputError("OpenGL could not render a " + std::to_string(size.width()) +
                                " x " + std::to_string(size.height()) + " image (error " +
                                std::to_string(error) + ")");
}

QImage ClothView::readFrame(const QSize& size, bool keepAlpha) {
    QImage image(size, QImage::Format_RGBA8888);
    renderAndRead(size, image.bits());
    image.mirror();  // OpenGL rows run bottom-up
    if (!keepAlpha) image.reinterpretAsFormat(QImage::Format_RGBX8888);
    return image;
}

QImage ClothView::renderImage(const QSize& size, bool transparent) {
    const ExportFrame frame(*this, size);
    if (transparent) m->renderer->SetBackgroundAlpha(0.0);
    const QImage image = readFrame(size, transparent);
    return transparent ? image : image.convertToFormat(QImage::Format_RGB32);
}

std::vector<LineSegment3> ClothView::currentLineSegments() {
    const RenderSettings& r = m_doc->state().render;
    const LineArtParams params = lineArtParams(r);
    if (params.drapeLines && (m->crestDoc != m_doc || m->crestRevision != m_doc->revision())) {
        m->crests = crestLines(m_doc->mesh());
        m->crestDoc = m_doc;
        m->crestRevision = m_doc->revision();
    }
    return lineArtSegments(m_doc->mesh(), m_doc->state().folds, camera().position, params, nullptr,
                           &m->crests);
}

std::vector<LineSegment3> ClothView::bodyOutlines(const QSize& size) {
    const auto& surfaces = *m->colliderSurfaces;
    const ClothMesh& mesh = m_doc->mesh();
    std::vector<Vec3> points;
    std::vector<std::array<uint32_t, 3>> triangles;
    for (auto v : mesh.vertices()) points.push_back(mesh.point(v));
    for (auto f : mesh.faces()) {
        auto it = mesh.cfv_iter(f);
        const uint32_t a = uint32_t(it->idx()), b = uint32_t((++it)->idx()),
                       c = uint32_t((++it)->idx());
        triangles.push_back({a, b, c});
    }
    std::vector<LineSegment3> outline;
    const Vec3 eye = camera().position;
    for (size_t i = 0; i < surfaces.size() && i < m->colliderActors.size(); ++i) {
        if (!m->colliderActors[i]->GetVisibility()) continue;
        const ColliderSurface& body = surfaces[i];
        const uint32_t base = uint32_t(points.size());
        points.insert(points.end(), body.points.begin(), body.points.end());
        for (const auto& t : body.triangles)
            triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
        if (!m->colliderCasts[i]) continue;  // a plane: it hides, it has no outline
        const auto lines = surfaceOutline(body.points, body.triangles, eye, LineKind::BodyOutline);
        outline.insert(outline.end(), lines.begin(), lines.end());
    }
    if (outline.empty()) return outline;
    const TriangleBvh occluders(std::move(points), std::move(triangles));
    return visibleSegments(outline, occluders, camera(), size.width(), size.height());
}

uint32_t ClothView::lineKindsPresent() {
    if (!m_doc || m_doc->mesh().n_faces() == 0) return 0;
    uint32_t kinds = 0;
    for (const LineSegment3& l : currentLineSegments()) kinds |= 1u << unsigned(l.kind);
    return kinds;
}

void ClothView::renderPasses(const QSize& size, const std::vector<PassRequest>& passes,
                             const std::function<Picture&(size_t)>& into,
                             const std::vector<LineSegment3>& extraLines) {
    if (!m_doc) throw InvalidInputError("no document to render");
    const ExportFrame frame(*this, size);
    // Back to the view's own look however this ends (before the frame is put back): the cloth
    // shown, the bodies in their colours (the coverage pass blackens them), the style's shaders.
    struct Restore {
        ClothView* view;
        std::vector<std::array<double, 3>> bodyColours;
        ~Restore() {
            for (size_t i = 0; i < view->m->colliderActors.size(); ++i)
                view->m->colliderActors[i]->GetProperty()->SetColor(bodyColours[i].data());
            view->m->clothActor->SetVisibility(true);
            view->m->shaderKey.reset();
            view->applyRenderSettings();
        }
    } restore{this, {}};
    for (auto& a : m->colliderActors) {
        std::array<double, 3> c{};
        a->GetProperty()->GetColor(c.data());
        restore.bodyColours.push_back(c);
    }
    // Every picture's memory is sized first and touched by a helper thread while the passes
    // draw: the first touch of fresh memory (the system zeroing it) costs here about as much as
    // drawing an 8K pass, and overlaps with it. A pass waits for its own picture.
    const size_t row = size_t(size.width()) * 4, rows = size_t(size.height());
    std::vector<Picture*> pictures;
    for (size_t i = 0; i < passes.size(); ++i) {
        pictures.push_back(&into(i));
        pictures.back()->resize(row * rows);
    }
    std::atomic<size_t> touched{0};
    struct Toucher {
        std::atomic<bool> stop{false};
        std::thread thread;
        ~Toucher() {
            stop = true;
            if (thread.joinable()) thread.join();
        }
    } toucher;
    toucher.thread = std::thread([&] {
        for (size_t i = 0; i < pictures.size() && !toucher.stop; ++i) {
            uint8_t* p = pictures[i]->data();
            for (size_t k = 0; k < row * rows; k += 4096) p[k] = 0;
            touched = i + 1;
            touched.notify_all();
        }
        touched = pictures.size();  // (stopped early: nothing waits on the rest)
        touched.notify_all();
    });
    const RenderSettings& r = m_doc->state().render;
    const Impl::ShaderKey key = *m->shaderKey;
    std::vector<LineSegment3> segments;
    bool haveSegments = false;
    for (size_t index = 0; index < passes.size(); ++index) {
        const PassRequest& request = passes[index];
        const RenderPass pass = request.pass;
        m->clothActor->SetVisibility(pass != RenderPass::Background);
        m->renderer->SetBackground(r.background[0], r.background[1], r.background[2]);
        for (size_t i = 0; i < m->colliderActors.size(); ++i)
            m->colliderActors[i]->GetProperty()->SetColor(
                pass == RenderPass::Coverage ? std::array<double, 3>{0, 0, 0}.data()
                                             : restore.bodyColours[i].data());
        if (pass == RenderPass::Coverage) {
            const double white[3] = {1, 1, 1};
            m->renderer->SetBackground(0, 0, 0);
            styleCloth(ClothLook::Unlit, white);
            setLightingShader(m->clothActor, false, false, 0, 0.0);
        } else if (pass == RenderPass::Colour) {
            styleCloth(ClothLook::Unlit);
            setLightingShader(m->clothActor, false, false, 0, 0.0);
        } else {
            styleCloth(pass == RenderPass::Full ? ClothLook::AsStyled : ClothLook::NoHighlights);
            setLightingShader(
                m->clothActor,
                key.shadows && (pass == RenderPass::Shadow || pass == RenderPass::Occlusion ||
                                pass == RenderPass::Full),
                key.occlusion && (pass == RenderPass::Occlusion || pass == RenderPass::Full),
                key.bands, key.softness);
        }
        const bool lines =
            request.lineKinds != 0 && pass != RenderPass::Coverage && m_doc->mesh().n_faces() > 0;
        if (lines) {
            if (!haveSegments) {
                segments = currentLineSegments();
                segments.insert(segments.end(), extraLines.begin(), extraLines.end());
            }
            haveSegments = true;
            showLines(segments, request.lineKinds);
        }
        m->lineActor->SetVisibility(lines);
        setLinesOnTop(lines);
        Picture& out = *pictures[index];
        while (touched.load() <= index) touched.wait(touched.load());
        renderAndRead(size, out.data());
        // Top-down, and opaque (the framebuffer's alpha is not the picture's: the background
        // clears to 0), in one sweep over row pairs.
        const auto fix = [&](size_t first, size_t last) {
            for (size_t y = first; y < last; ++y) {
                uint8_t* a = out.data() + y * row;
                uint8_t* b = out.data() + (rows - 1 - y) * row;
                if (a != b) std::swap_ranges(a, a + row, b);
                for (uint8_t* p : {a, b})
                    for (size_t k = 3; k < row; k += 4) p[k] = 255;
            }
        };
        parallelChunks((rows + 1) / 2, rows * row, 64, 0, fix);
    }
}

LayerRenders ClothView::renderLayerPictures(const QSize& size) {
    if (!m_doc) throw InvalidInputError("no document to render");
    const Document& doc = *m_doc;
    using Pass = RenderPass;
    LayerRenders r;
    r.width = size.width();
    r.height = size.height();
    r.linesShown = doc.state().render.style == RenderStyle::LineArt;
    // Only the passes that differ: in line art the cloth is paper in every look; without
    // shadows or occlusion their pictures are the ones before them (copied after).
    const bool paper = r.linesShown, shadows = shadowsWanted(), occlusion = occlusionWanted();
    std::vector<PassRequest> passes{{Pass::Background}, {Pass::Coverage}, {Pass::Full}};
    std::vector<Picture*> into{&r.background, &r.coverage, &r.full};
    if (!paper) {
        passes.insert(passes.end(), {{Pass::Colour}, {Pass::Light}});
        into.insert(into.end(), {&r.colour, &r.light});
        if (shadows) passes.push_back({Pass::Shadow}), into.push_back(&r.shadow);
        if (occlusion) passes.push_back({Pass::Occlusion}), into.push_back(&r.occlusion);
    }
    // A layer per kind of line, each picture with that kind and the ones before it; a kind the
    // view has none of is the picture before it again (its layer comes out empty). Last, when
    // bodies are shown, their outlines: a layer of their own, hidden, over every cloth line.
    const std::vector<LineSegment3> bodies = bodyOutlines(size);
    for (const LineStyle& style : lineStyles())
        if (style.kind != LineKind::BodyOutline || !bodies.empty())
            r.lines.push_back({style.title, style.rgb, {}, style.kind == LineKind::BodyOutline});
    const uint32_t present =
        lineKindsPresent() | (bodies.empty() ? 0u : 1u << unsigned(LineKind::BodyOutline));
    uint32_t drawn = 0;
    for (size_t k = 0; k < r.lines.size(); ++k) {
        const uint32_t bit = 1u << unsigned(lineStyles()[k].kind);
        if (!(present & bit)) continue;
        drawn |= bit;
        // Shown (line art), the lines must stack onto the full picture; hidden, they are drawn
        // over the flat colours, which are quicker to draw.
        passes.push_back({r.linesShown ? Pass::Full : Pass::Colour, drawn});
        into.push_back(&r.lines[k].picture);
    }
    renderPasses(
        size, passes, [&](size_t i) -> Picture& { return *into[i]; }, bodies);
    if (paper) r.colour = r.light = r.full;
    if (r.shadow.empty()) r.shadow = r.light;
    if (r.occlusion.empty()) r.occlusion = r.shadow;
    if (!r.linesShown) r.linesBase = r.colour;
    const Picture& base = r.linesShown ? r.full : r.linesBase;
    for (size_t k = 0; k < r.lines.size(); ++k)
        if (r.lines[k].picture.empty()) r.lines[k].picture = k == 0 ? base : r.lines[k - 1].picture;
    return r;
}

void ClothView::setHighlightedFold(int32_t id) {
    m_highlight = id;
    if (m_doc) rebuildHighlight();
    update();
}

void ClothView::rebuildHighlight() {
    const Fold* fold = nullptr;
    for (const Fold& f : m_doc->state().folds)
        if (f.id == m_highlight) fold = &f;
    // The chain of an editable fold; a baked fold has only its stroke left.
    std::vector<Vec3> line;
    if (fold && fold->editable()) {
        for (uint32_t v : fold->chain)
            if (v < m_doc->mesh().n_vertices())
                line.push_back(m_doc->mesh().point(VertexHandle(int(v))));
        if (fold->closed && !line.empty()) line.push_back(line.front());
    } else if (fold) {
        line = fold->stroke;
    }
    if (line.size() < 2) {
        m->foldActor->SetVisibility(false);
        return;
    }
    auto pts = vtkSmartPointer<vtkPoints>::New();
    for (const Vec3& p : line) pts->InsertNextPoint(p[0], p[1], p[2]);
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    cells->InsertNextCell(vtkIdType(line.size()));
    for (vtkIdType i = 0; i < vtkIdType(line.size()); ++i) cells->InsertCellPoint(i);
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(pts);
    poly->SetLines(cells);
    vtkPolyDataMapper::SafeDownCast(m->foldActor->GetMapper())->SetInputData(poly);
    if (fold->convex)
        m->foldActor->GetProperty()->SetColor(0.85, 0.15, 0.12);
    else
        m->foldActor->GetProperty()->SetColor(0.15, 0.3, 0.85);
    m->foldActor->SetVisibility(true);
}

void ClothView::setSelectedFaces(const std::vector<int>& faces) {
    if (!m_doc || faces.empty()) {
        m->selectionActor->SetVisibility(false);
        update();
        return;
    }
    const ClothMesh& mesh = m_doc->mesh();
    auto pts = vtkSmartPointer<vtkPoints>::New();
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    for (int f : faces) {
        if (f < 0 || size_t(f) >= mesh.n_faces()) continue;
        vtkIdType ids[3];
        int k = 0;
        for (auto v : mesh.fv_range(FaceHandle(f))) {
            const Vec3& p = mesh.point(v);
            ids[k++] = pts->InsertNextPoint(p[0], p[1], p[2]);
        }
        cells->InsertNextCell(3, ids);
    }
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(pts);
    poly->SetPolys(cells);
    vtkPolyDataMapper::SafeDownCast(m->selectionActor->GetMapper())->SetInputData(poly);
    m->selectionActor->SetVisibility(true);
    update();
}

void ClothView::rebuildWind() {
    const ClothParams& p = m_doc->state().cloth;
    if (p.windStrength <= 0 || p.windDirection.norm() <= 0) {
        m->windActor->SetVisibility(false);
        return;
    }
    // An arrow beside the cloth, pointing downwind, longer for stronger wind.
    double b[6];
    m->cloth.polyData()->GetBounds(b);
    const double size = std::max({b[1] - b[0], b[3] - b[2], b[5] - b[4], 1e-6});
    const Vec3 d = p.windDirection.normalized();
    const double length = size * (0.15 + 0.25 * std::min(1.0, p.windStrength / 20.0));
    const Vec3 start =
        Vec3(b[0], b[3], 0.5 * (b[4] + b[5])) - d * length - Vec3(0.1, -0.05, 0) * size;
    auto t = vtkSmartPointer<vtkTransform>::New();
    t->Translate(start[0], start[1], start[2]);
    const Vec3 x(1, 0, 0);
    const Vec3 axis = x % d;
    const double angle = std::atan2(axis.norm(), x | d) * 180.0 / M_PI;
    if (axis.norm() > 1e-12)
        t->RotateWXYZ(angle, axis[0], axis[1], axis[2]);
    else if ((x | d) < 0)
        t->RotateZ(180);
    t->Scale(length, length, length);
    m->windActor->SetUserTransform(t);
    m->windActor->SetVisibility(true);
}

void ClothView::addTool(ToolId id, Tool* tool) {
    m_tools[id] = tool;
    connect(tool, &Tool::repaint, this, qOverload<>(&QWidget::update));
}

void ClothView::addGesture(Tool* gesture) {
    m_gestures.push_back(gesture);
    connect(gesture, &Tool::repaint, this, qOverload<>(&QWidget::update));
}

void ClothView::setTool(ToolId id) {
    if (m_active) m_active->deactivate();
    const auto found = m_tools.find(id);
    m_toolId = found == m_tools.end() ? ToolId::Navigate : id;
    m_active = found == m_tools.end() ? nullptr : found->second;
    m_dragOwner = nullptr;
    setCursor(m_active ? m_active->cursor() : QCursor(Qt::ArrowCursor));
    update();
    emit toolChanged(m_toolId);
}

namespace {

// A triangle surface as VTK polydata with its normals and an all-lit visibility attribute.
vtkSmartPointer<vtkPolyData> surfacePolyData(const ColliderSurface& s) {
    auto pts = vtkSmartPointer<vtkPoints>::New();
    auto normals = vtkSmartPointer<vtkFloatArray>::New();
    normals->SetNumberOfComponents(3);
    for (size_t i = 0; i < s.points.size(); ++i) {
        pts->InsertNextPoint(s.points[i][0], s.points[i][1], s.points[i][2]);
        normals->InsertNextTuple3(s.normals[i][0], s.normals[i][1], s.normals[i][2]);
    }
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    for (const auto& f : s.triangles) {
        vtkIdType ids[3] = {f[0], f[1], f[2]};
        cells->InsertNextCell(3, ids);
    }
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(pts);
    poly->SetPolys(cells);
    poly->GetPointData()->SetNormals(normals);
    return poly;
}

constexpr const char* kVisibility = "lightVisibility";
constexpr const char* kOpenFront = "openFront";
constexpr const char* kOpenBack = "openBack";

// Makes sure the polydata carries a value per point under `name` (1: lit, or open) so the shader
// never reads a missing attribute; returns the array.
vtkFloatArray* pointValues(vtkPolyData* poly, const char* name) {
    auto* a = vtkFloatArray::SafeDownCast(poly->GetPointData()->GetArray(name));
    const vtkIdType n = poly->GetNumberOfPoints();
    if (!a || a->GetNumberOfTuples() != n) {
        auto fresh = vtkSmartPointer<vtkFloatArray>::New();
        fresh->SetName(name);
        fresh->SetNumberOfTuples(n);
        fresh->Fill(1.0);
        poly->GetPointData()->AddArray(fresh);
        a = fresh;
    }
    return a;
}

// Passes point arrays to the fragment shader, each as its name + "VSOut". (VTK keeps one
// replacement per tag, so all of them go in one.)
void passAttributes(vtkActor* actor, const std::vector<std::string>& names) {
    if (names.empty()) return;
    auto* sp = actor->GetShaderProperty();
    auto* mapper = vtkPolyDataMapper::SafeDownCast(actor->GetMapper());
    std::string vsDec = "//VTK::Normal::Dec\n", vsImpl = "//VTK::Normal::Impl\n",
                fsDec = "//VTK::Normal::Dec\n";
    for (const std::string& name : names) {
        mapper->MapDataArrayToVertexAttribute(name.c_str(), name.c_str(),
                                              vtkDataObject::FIELD_ASSOCIATION_POINTS, -1);
        vsDec += "in float " + name + ";\nout float " + name + "VSOut;\n";
        vsImpl += "  " + name + "VSOut = " + name + ";\n";
        fsDec += "in float " + name + "VSOut;\n";
    }
    sp->AddVertexShaderReplacement("//VTK::Normal::Dec", true, vsDec, false);
    sp->AddVertexShaderReplacement("//VTK::Normal::Impl", true, vsImpl, false);
    sp->AddFragmentShaderReplacement("//VTK::Normal::Dec", true, fsDec, false);
}

// After VTK's lighting, per fragment: darken by the key light's cast shadow and by the ambient
// occlusion, then cut into toon bands. A band edge is a smooth step `softness` bands wide (at
// least a pixel wide, from the screen-space derivative, so even hard bands are anti-aliased).
void setLightingShader(vtkActor* actor, bool shadows, bool occlusion, int bands, double softness) {
    auto* sp = actor->GetShaderProperty();
    sp->ClearAllVertexShaderReplacements();
    sp->ClearAllFragmentShaderReplacements();
    auto* mapper = vtkPolyDataMapper::SafeDownCast(actor->GetMapper());
    for (const char* name : {kVisibility, kOpenFront, kOpenBack})
        mapper->RemoveVertexAttributeMapping(name);
    std::vector<std::string> attributes;
    if (shadows) attributes.push_back(kVisibility);
    if (occlusion) attributes.insert(attributes.end(), {kOpenFront, kOpenBack});
    passAttributes(actor, attributes);
    std::string code = "//VTK::Light::Impl\n";
    // The key light is light 0 and a directional camera light: take away the diffuse light it
    // would have given this fragment (on the side the viewer sees), as far as it is blocked.
    if (shadows)
        code +=
            "  {\n"
            "    float keyDf = max(0.0, dot(normalVCVSOutput, -lightDirectionVC0));\n"
            "    fragOutput0.rgb = max(vec3(0.0), fragOutput0.rgb -\n"
            "        (1.0 - lightVisibilityVSOut) * keyDf * diffuseColor * lightColor0);\n"
            "  }\n";
    if (occlusion)
        code +=
            "  {\n"
            "    float open = gl_FrontFacing ? openFrontVSOut : openBackVSOut;\n"
            "    fragOutput0.rgb *= 0.3 + 0.7 * clamp(open, 0.0, 1.0);\n"
            "  }\n";
    if (bands > 0)
        code +=
            "  {\n"
            "    float toonL = max(max(fragOutput0.r, fragOutput0.g), fragOutput0.b);\n"
            "    float toonT = toonL * " +
            std::to_string(bands) +
            ".0;\n"
            "    float toonEdge = floor(toonT + 0.5);\n"
            "    float toonW = max(" +
            std::to_string(std::clamp(softness, 0.0, 1.0) * 0.5) +
            ", fwidth(toonT));\n"
            "    float toonB = toonEdge - 1.0 + smoothstep(-toonW, toonW, toonT - toonEdge);\n"
            "    float toonQ = min(1.0, (toonB + 0.75) / " +
            std::to_string(bands) +
            ".0);\n"
            "    fragOutput0.rgb *= toonQ / max(toonL, 1e-4);\n"
            "  }\n";
    if (shadows || occlusion || bands > 0)
        sp->AddFragmentShaderReplacement("//VTK::Light::Impl", true, code, false);
}

}  // namespace

void ClothView::rebuildColliders() {
    for (auto& a : m->colliderActors) m->renderer->RemoveActor(a);
    m->colliderActors.clear();
    m->colliderCasts.clear();
    const double size = std::max(1e-6, m->cloth.polyData()->GetLength());
    std::vector<ColliderSurface> surfaces;
    for (const Collider& c : m_doc->state().colliders) {
        surfaces.push_back(colliderSurface(c, size));
        auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
        mapper->SetInputData(surfacePolyData(surfaces.back()));
        auto actor = vtkSmartPointer<vtkActor>::New();
        actor->SetMapper(mapper);
        actor->SetPickable(false);
        if (c.type == ColliderType::Plane) {
            actor->GetProperty()->SetColor(0.80, 0.80, 0.78);
            actor->GetProperty()->SetOpacity(0.5);
        } else {
            actor->GetProperty()->SetColor(0.55, 0.58, 0.62);
            actor->GetProperty()->SetOpacity(0.35);
        }
        actor->SetVisibility(m->showColliders && c.enabled);
        m->colliderCasts.push_back(c.type != ColliderType::Plane);
        m->renderer->AddActor(actor);
        m->colliderActors.push_back(actor);
    }
    m->colliderSurfaces = std::make_shared<const std::vector<ColliderSurface>>(std::move(surfaces));
    m->shaderKey.reset();  // new actors: their shaders are set up again
    shapeChanged();
    styleColliders();
    applyShadowShaders();
    requestShadows();
}

bool ClothView::shadowsWanted() const {
    if (!m_doc) return false;
    const RenderSettings& r = m_doc->state().render;
    return r.castShadows && r.style != RenderStyle::LineArt &&
           m->cloth.polyData()->GetNumberOfPoints() > 0;
}

bool ClothView::occlusionWanted() const {
    if (!m_doc) return false;
    const RenderSettings& r = m_doc->state().render;
    return r.ambientOcclusion && (r.style == RenderStyle::Shaded || r.style == RenderStyle::Toon) &&
           m->cloth.polyData()->GetNumberOfPoints() > 0;
}

void ClothView::applyShadowShaders() {
    const RenderSettings& r = m_doc->state().render;
    Impl::ShaderKey key;
    key.shadows = shadowsWanted();
    key.occlusion = occlusionWanted();
    key.bands = r.style == RenderStyle::Toon ? std::clamp(r.toonBands, 2, 8) : 0;
    key.softness = key.bands ? std::clamp(r.toonSoftness, 0.0, 1.0) : 0.0;
    if (m->shaderKey == key) return;
    for (const char* name : {kVisibility, kOpenFront, kOpenBack}) {
        pointValues(m->cloth.polyData(), name);
        for (auto& a : m->colliderActors)
            pointValues(vtkPolyData::SafeDownCast(a->GetMapper()->GetInput()), name);
    }
    setLightingShader(m->clothActor, key.shadows, key.occlusion, key.bands, key.softness);
    for (auto& a : m->colliderActors) setLightingShader(a, key.shadows, key.occlusion, 0, 0.0);
    m->shaderKey = key;
}

void ClothView::shapeChanged() {
    ++m->shape;
}

void ClothView::requestShadows() {
    if (!shadowsWanted() && !occlusionWanted()) return;
    // A rebuilt cloth starts lit and open until its values arrive.
    for (const char* name : {kVisibility, kOpenFront, kOpenBack})
        pointValues(m->cloth.polyData(), name);
    if (shadowsWanted()) startShadowJob(false);
    m->shadowSettle.start();
}

void ClothView::startShadowJob(bool soft) {
    if (m->shadowWatcher.isRunning() || (!soft && m->shadowThrottle.isActive())) {
        m->shadowPending = true;
        m->shadowPendingSoft = m->shadowPendingSoft || soft;
        return;
    }
    if (!soft) m->shadowThrottle.start();
    const uint64_t generation = ++m->shadowGeneration;
    ShadowJob job =
        m->snapshot(soft, shadowsWanted(), occlusionWanted(), m_doc->state().render, camera());
    if (!job.shadows && !job.occlusion) return;
    m->shadowWatcher.setFuture(QtConcurrent::run([job = std::move(job), generation] {
        return Impl::ShadowResult{generation, computeLighting(job)};
    }));
}

void ClothView::applyLighting(const ViewLighting& lighting) {
    const auto write = [](vtkPolyData* poly, const char* name, const std::vector<float>& values) {
        vtkFloatArray* a = pointValues(poly, name);
        if (values.empty() || vtkIdType(values.size()) != a->GetNumberOfTuples())
            return false;  // a hidden surface, or the surface changed meanwhile
        std::copy(values.begin(), values.end(), a->GetPointer(0));
        a->Modified();
        poly->Modified();
        return true;
    };
    std::vector<vtkPolyData*> surfaces{m->cloth.polyData()};
    for (auto& a : m->colliderActors)
        surfaces.push_back(vtkPolyData::SafeDownCast(a->GetMapper()->GetInput()));
    if (shadowsWanted())
        for (size_t i = 0; i < lighting.visibility.size() && i < surfaces.size(); ++i)
            write(surfaces[i], kVisibility, lighting.visibility[i]);
    if (!lighting.occlusion.empty() && lighting.shape == m->shape) {
        bool all = true;
        for (size_t i = 0; i < lighting.occlusion.size() && i < surfaces.size(); ++i) {
            const SurfaceOcclusion& o = lighting.occlusion[i];
            if (o.front.empty()) continue;  // a hidden body
            all = write(surfaces[i], kOpenFront, o.front) && all;
            all = write(surfaces[i], kOpenBack, o.back) && all;
        }
        if (all) m->occlusionShape = lighting.shape;
    }
    update();
}

void ClothView::updateShadowsNow() {
    m->shadowSettle.stop();
    m->shadowWatcher.waitForFinished();
    m->shadowPending = false;
    applyShadowShaders();
    if (!shadowsWanted() && !occlusionWanted()) return;
    const uint64_t generation = ++m->shadowGeneration;
    applyLighting(computeLighting(
        m->snapshot(true, shadowsWanted(), occlusionWanted(), m_doc->state().render, camera())));
    m->shadowApplied = generation;
}

void ClothView::styleColliders() {
    // Line art: bodies as flat, faint shapes, so the lines carry the drawing.
    const bool flat = m_doc->state().render.style == RenderStyle::LineArt;
    for (auto& a : m->colliderActors) {
        a->GetProperty()->SetAmbient(flat ? 1.0 : 0.0);
        a->GetProperty()->SetDiffuse(flat ? 0.0 : 1.0);
    }
}

// The cloth's material as the style has it; without highlights; or unlit, in its own colours (or
// in `unlitColour` on both sides).
void ClothView::styleCloth(ClothLook look, const double* unlitColour) {
    const RenderSettings& r = m_doc->state().render;
    auto* front = m->clothActor->GetProperty();
    auto* back = m->clothActor->GetBackfaceProperty();
    front->SetColor(r.clothFront[0], r.clothFront[1], r.clothFront[2]);
    back->SetColor(r.clothBack[0], r.clothBack[1], r.clothBack[2]);
    for (vtkProperty* p : {front, back}) {
        p->SetAmbient(0.12);
        p->SetDiffuse(0.85);
        p->SetSpecular(p == front && look == ClothLook::AsStyled ? 0.08 : 0.0);
        p->SetSpecularPower(20);
        p->SetInterpolationToPhong();
        if (r.style == RenderStyle::Flat) p->SetInterpolationToFlat();
        if (r.style == RenderStyle::LineArt)
            // Paper: the cloth only hides what is behind it; the lines carry the drawing.
            p->SetColor(r.background[0], r.background[1], r.background[2]);
        if (r.style == RenderStyle::LineArt || look == ClothLook::Unlit) {
            if (unlitColour) p->SetColor(unlitColour[0], unlitColour[1], unlitColour[2]);
            p->SetAmbient(1.0);
            p->SetDiffuse(0.0);
            p->SetSpecular(0.0);
        }
    }
}

void ClothView::applyRenderSettings() {
    const RenderSettings& r = m_doc->state().render;
    styleCloth(ClothLook::AsStyled);
    // Toon bands, cast shadows and ambient occlusion live in the fragment shader (hue kept).
    applyShadowShaders();
    requestShadows();
    applyOverlay();
    m->renderer->SetBackground(r.background[0], r.background[1], r.background[2]);
    // A camera light: azimuth turns it around the view axis, elevation lifts it above it.
    const double az = r.lightAzimuth * M_PI / 180, el = r.lightElevation * M_PI / 180;
    m->key->SetPosition(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
    m->key->SetFocalPoint(0, 0, 0);
    m->key->SetIntensity(0.9 * r.lightIntensity);
    styleColliders();
    rebuildLineArt();
}

// The wireframe overlay (the View menu's, or the project's).
void ClothView::applyOverlay() {
    const RenderSettings& r = m_doc->state().render;
    m->wireActor->SetVisibility(m->wireframe || r.wireframe);
}

void ClothView::rebuildLineArt() {
    const RenderSettings& r = m_doc->state().render;
    const bool on = r.style == RenderStyle::LineArt && m_doc->mesh().n_faces() > 0;
    m->lineActor->SetVisibility(on);
    setLinesOnTop(on);
    if (on) showLines(currentLineSegments(), ~0u);
}

void ClothView::setLinesOnTop(bool on) {
    auto* surface = vtkPolyDataMapper::SafeDownCast(m->clothActor->GetMapper());
    // Lines on the surface must win the depth test against it: they are drawn a little nearer.
    // (Pushing the cloth back instead let a body the cloth rests on show through it.)
    auto* lines = vtkPolyDataMapper::SafeDownCast(m->lineActor->GetMapper());
    if (on) {
        surface->SetResolveCoincidentTopologyToPolygonOffset();
        surface->SetRelativeCoincidentTopologyPolygonOffsetParameters(0, 0);
        lines->SetRelativeCoincidentTopologyLineOffsetParameters(-2.0, -2.0);
    } else {
        surface->SetResolveCoincidentTopologyToOff();
    }
}

void ClothView::showLines(const std::vector<LineSegment3>& segments, uint32_t kinds) {
    auto points = vtkSmartPointer<vtkPoints>::New();
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    auto colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
    colours->SetNumberOfComponents(3);
    colours->SetName("colour");
    // Kind by kind in drawing order: where two lines meet, the later kind is on top.
    for (const LineStyle& style : lineStyles()) {
        if (!(kinds & (1u << unsigned(style.kind)))) continue;
        for (const LineSegment3& l : segments) {
            if (l.kind != style.kind) continue;
            const vtkIdType a = points->InsertNextPoint(l.a[0], l.a[1], l.a[2]);
            const vtkIdType b = points->InsertNextPoint(l.b[0], l.b[1], l.b[2]);
            const vtkIdType ids[2] = {a, b};
            cells->InsertNextCell(2, ids);
            colours->InsertNextTypedTuple(style.rgb.data());
        }
    }
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->SetLines(cells);
    poly->GetCellData()->SetScalars(colours);
    vtkPolyDataMapper::SafeDownCast(m->lineActor->GetMapper())->SetInputData(poly);
}

CameraState ClothView::camera() const {
    // Before the first paint the camera has not been fitted to the cloth yet; what the user will
    // see (and what strokes are cast from) is the fitted one.
    if (m->needsFit && m_doc) const_cast<ClothView*>(this)->fitPending();
    return vtkCameraState();
}

CameraState ClothView::vtkCameraState() const {
    CameraState c;
    auto* cam = m->renderer->GetActiveCamera();
    double p[3], f[3], u[3];
    cam->GetPosition(p);
    cam->GetFocalPoint(f);
    cam->GetViewUp(u);
    c.valid = true;
    c.position = Vec3(p[0], p[1], p[2]);
    c.focalPoint = Vec3(f[0], f[1], f[2]);
    c.viewUp = Vec3(u[0], u[1], u[2]);
    c.viewAngle = cam->GetViewAngle();
    return c;
}

void ClothView::setCamera(const CameraState& c) {
    if (!c.valid) {
        fitToView();
        return;
    }
    auto* cam = m->renderer->GetActiveCamera();
    cam->SetPosition(c.position[0], c.position[1], c.position[2]);
    cam->SetFocalPoint(c.focalPoint[0], c.focalPoint[1], c.focalPoint[2]);
    cam->SetViewUp(c.viewUp[0], c.viewUp[1], c.viewUp[2]);
    cam->SetViewAngle(c.viewAngle);
    m->renderer->ResetCameraClippingRange();
    m->needsFit = false;
    emit cameraChanged();
    update();
}

void ClothView::fitPending() {
    if (std::exchange(m->frontOnFit, false))
        setViewDirection(ViewDirection::Front);
    else
        fitToView();
    m->needsFit = false;
}

void ClothView::fitToView() {
    if (!m_doc || m_doc->mesh().n_vertices() == 0) return;
    // The model's framing (fitCamera), from where the camera looks now, for this widget's shape.
    const CameraState now = vtkCameraState();
    const CameraState fit =
        fitCamera(m_doc->mesh(), now.position - now.focalPoint, now.viewUp, now.viewAngle,
                  double(std::max(1, width())) / std::max(1, height()));
    setCamera(fit);
    m->needsFit = false;
}

void ClothView::setViewDirection(ViewDirection d) {
    if (!m_doc || m_doc->mesh().n_vertices() == 0) return;
    static const double dirs[5][3] = {{0, 0, 1}, {0, 0, -1}, {-1, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const double* dir = dirs[int(d)];
    const Vec3 up = d == ViewDirection::Top ? Vec3(0, 0, -1) : Vec3(0, 1, 0);
    setCamera(fitCamera(m_doc->mesh(), Vec3(dir[0], dir[1], dir[2]), up, vtkCameraState().viewAngle,
                        double(std::max(1, width())) / std::max(1, height())));
    m->needsFit = false;
}

bool ClothView::wireframe() const {
    return m->wireActor->GetVisibility();
}
// A view setting, not an edit: kept here so that applying the document's render settings (any
// light or style change) keeps the overlay the menu shows.
void ClothView::setWireframe(bool on) {
    m->wireframe = on;
    if (m_doc)
        applyOverlay();
    else
        m->wireActor->SetVisibility(on);
    update();
}
void ClothView::setShowColliders(bool on) {
    m->showColliders = on;
    if (m_doc) rebuildColliders();
    update();
}
void ClothView::setShowPins(bool on) {
    m->showPins = on;
    m->pinActor->SetVisibility(on);
    update();
}

void ClothView::initializeGL() {
    auto& w = *m->window;
    m->surface = context()->surface();
    // Qt leaves its own GL state behind; VTK's state cache must start from the real one.
    w.GetState()->Reset();
    w.GetState()->vtkglDepthFunc(GL_LEQUAL);
    disconnect(m_contextConnection);
    m_contextConnection = connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, [this] {
        makeCurrent();
        m->window->Finalize();
    });
    w.SetOwnContext(false);
    w.SetReadyForRendering(true);
    w.SetFrameBlitModeToNoBlit();
    w.SetForceMaximumHardwareLineWidth(1);
    w.OpenGLInitContext();
}

void ClothView::resizeGL(int width, int height) {
    const double dpr = devicePixelRatioF();
    m->window->SetSize(int(width * dpr), int(height * dpr));
}

void ClothView::paintGL() {
    if (m->inPaint) return;
    m->inPaint = true;
    if (m->needsFit) fitPending();
    // Keep the orientation axes turning with the main camera.
    auto* cam = m->renderer->GetActiveCamera();
    auto* axesCam = m->axesRenderer->GetActiveCamera();
    double p[3], f[3], u[3];
    cam->GetPosition(p);
    cam->GetFocalPoint(f);
    cam->GetViewUp(u);
    double d[3] = {p[0] - f[0], p[1] - f[1], p[2] - f[2]};
    const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (n > 0) {
        axesCam->SetFocalPoint(0, 0, 0);
        axesCam->SetPosition(d[0] / n * 4, d[1] / n * 4, d[2] / n * 4);
        axesCam->SetViewUp(u);
        m->axesRenderer->ResetCameraClippingRange();
    }
    m->renderer->ResetCameraClippingRange();

    auto& w = *m->window;
    vtkOpenGLState* state = w.GetState();
    state->Reset();
    state->Push();
    state->vtkglDepthFunc(GL_LEQUAL);  // Qt's default is GL_LESS
    w.Render();
    makeCurrent();

    // Blit VTK's display framebuffer into the widget's framebuffer.
    QOpenGLExtraFunctions* gl = context()->extraFunctions();
    const int dw = int(width() * devicePixelRatioF()), dh = int(height() * devicePixelRatioF());
    gl->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
    const GLenum buffers[1] = {GL_COLOR_ATTACHMENT0};
    gl->glDrawBuffers(1, buffers);
    state->vtkglDisable(GL_SCISSOR_TEST);
    gl->glDisable(GL_SCISSOR_TEST);
    int* size = w.GetRenderFramebuffer()->GetLastSize();
    w.BlitDisplayFramebuffer(0, 0, 0, size[0], size[1], 0, 0, dw, dh, GL_COLOR_BUFFER_BIT,
                             GL_LINEAR);
    // Opaque alpha: Mesa otherwise lets the desktop show through the widget.
    gl->glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
    gl->glClearColor(0, 0, 0, 1);
    gl->glClear(GL_COLOR_BUFFER_BIT);
    gl->glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    state->Pop();
    {
        QPainter painter(this);
        painter.setRenderHint(QPainter::Antialiasing);
        if (!m->overlaySize.isEmpty()) paintOverlay(painter);
        if (m_doc) {
            for (const Tool* g : m_gestures) g->paint(painter);
            if (m_active) m_active->paint(painter);
        }
    }
    m->inPaint = false;
}

namespace {

ToolEvent toolEvent(const QMouseEvent* e) {
    ToolEvent t;
    t.position = e->position();
    t.button = e->button();
    t.modifiers = e->modifiers();
    return t;
}

constexpr double kClickTravel = 4.0;  // pixels: a press and release closer than this is a click

}  // namespace

void ClothView::mousePressEvent(QMouseEvent* e) {
    e->accept();
    pointerPress(toolEvent(e));
}

void ClothView::mouseMoveEvent(QMouseEvent* e) {
    pointerMove(toolEvent(e));
}

void ClothView::mouseReleaseEvent(QMouseEvent* e) {
    pointerRelease(toolEvent(e));
}

// A pen drives the tools and the camera as the mouse does, with its pressure (accepted, so Qt
// makes no mouse events of it as well). A pen touching lightly still draws: the pressure is kept
// above 0.05.
void ClothView::tabletEvent(QTabletEvent* e) {
    ToolEvent t;
    t.position = e->position();
    t.button = e->button();
    t.modifiers = e->modifiers();
    t.pressure = std::clamp(double(e->pressure()), 0.05, 1.0);
    switch (e->type()) {
        case QEvent::TabletPress:
            pointerPress(t);
            break;
        case QEvent::TabletMove:
            pointerMove(t);
            break;
        case QEvent::TabletRelease:
            pointerRelease(t);
            break;
        default:
            e->ignore();
            return;
    }
    e->accept();
}

void ClothView::pointerPress(const ToolEvent& te) {
    if (m_dragButton != Qt::NoButton) return;  // one drag at a time
    m_dragButton = te.button;
    if (m_doc) {
        for (Tool* g : m_gestures)
            if (g->press(te)) {
                m_dragOwner = g;
                return;
            }
        if (m_active && m_active->press(te)) {
            m_dragOwner = m_active;
            return;
        }
    }
    m->lastMouse = te.position.toPoint();
    m->pressPosition = te.position;
    m->dragModifiers = te.modifiers;
}

void ClothView::pointerMove(const ToolEvent& te) {
    if (m_dragOwner) {
        m_dragOwner->move(te);
        return;
    }
    if (m_dragButton == Qt::NoButton) {
        if (m_active) m_active->hover(te.position);
        return;
    }
    const QPoint pos = te.position.toPoint();
    const QPoint delta = pos - m->lastMouse;
    m->lastMouse = pos;
    moveCamera(delta);
}

void ClothView::moveCamera(const QPoint& delta) {
    auto* cam = m->renderer->GetActiveCamera();
    const bool withTool = m_active != nullptr;
    const bool shift = m->dragModifiers & Qt::ShiftModifier;
    const bool pan =
        m_dragButton == Qt::MiddleButton || (!withTool && m_dragButton == Qt::LeftButton && shift);
    const bool orbit = withTool ? m_dragButton == Qt::RightButton && m_active->rightDragOrbits()
                                : m_dragButton == Qt::LeftButton;
    if (pan) {
        // Move focal point and position together, in the view plane, by the pixel distance.
        double f[3], p[3], u[3];
        cam->GetFocalPoint(f);
        cam->GetPosition(p);
        cam->GetViewUp(u);
        const double dist = cam->GetDistance();
        const double scale =
            2.0 * dist * std::tan(cam->GetViewAngle() * M_PI / 360.0) / std::max(1, height());
        double dir[3] = {f[0] - p[0], f[1] - p[1], f[2] - p[2]};
        double right[3] = {dir[1] * u[2] - dir[2] * u[1], dir[2] * u[0] - dir[0] * u[2],
                           dir[0] * u[1] - dir[1] * u[0]};
        const double rn =
            std::sqrt(right[0] * right[0] + right[1] * right[1] + right[2] * right[2]);
        for (int i = 0; i < 3; ++i) {
            const double move =
                (-delta.x() * right[i] / std::max(rn, 1e-12) + delta.y() * u[i]) * scale;
            f[i] += move;
            p[i] += move;
        }
        cam->SetFocalPoint(f);
        cam->SetPosition(p);
    } else if (orbit) {
        cam->Azimuth(-delta.x() * 0.4);
        cam->Elevation(delta.y() * 0.4);
        cam->OrthogonalizeViewUp();
    } else if (m_dragButton == Qt::RightButton) {
        cam->Dolly(std::pow(1.01, -delta.y()));
    } else {
        return;
    }
    m->renderer->ResetCameraClippingRange();
    emit cameraChanged();
    update();
}

void ClothView::pointerRelease(const ToolEvent& te) {
    if (te.button != m_dragButton) return;
    m_dragButton = Qt::NoButton;
    if (Tool* owner = std::exchange(m_dragOwner, nullptr)) {
        owner->release(te);
        return;
    }
    if (m_active && QLineF(te.position, m->pressPosition).length() < kClickTravel)
        m_active->click(te);
}

void ClothView::wheelEvent(QWheelEvent* e) {
    const double steps = e->angleDelta().y() / 120.0;
    if (m_active && m_doc && m_active->wheel(e->position(), steps)) return;
    m->renderer->GetActiveCamera()->Dolly(std::pow(1.12, steps));
    m->renderer->ResetCameraClippingRange();
    emit cameraChanged();
    update();
}

void ClothView::keyPressEvent(QKeyEvent* e) {
    if (m_active && m_active->key(e)) return;
    QOpenGLWidget::keyPressEvent(e);
}

void ClothView::leaveEvent(QEvent* e) {
    if (m_active) m_active->leave();
    QOpenGLWidget::leaveEvent(e);
}

}  // namespace drapery
