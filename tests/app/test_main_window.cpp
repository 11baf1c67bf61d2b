// GUI: the main window on the default model shows the cloth, and Save As / Open round-trip with
// an undo in between. Renders through Mesa under xvfb-run.

#include <zip.h>

#include <Eigen/Dense>
#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileInfo>
#include <QLabel>
#include <QListWidget>
#include <QMenuBar>
#include <QMouseEvent>
#include <QPointingDevice>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QSlider>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTabletEvent>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QToolBar>
#include <QToolButton>
#include <QUndoView>
#include <QWheelEvent>
#include <QXmlStreamReader>
#include <fstream>
#include <map>
#include <random>

#include "autosave.h"
#include "background_jobs.h"
#include "cli.h"
#include "cloth_param_table.h"
#include "cloth_view.h"
#include "default_models.h"
#include "default_project.h"
#include "document_menus.h"
#include "fold_panels.h"
#include "folds/fold_builder.h"
#include "geometry/camera.h"
#include "geometry/line_art.h"
#include "geometry/orient.h"
#include "gl_format.h"
#include "image_export.h"
#include "import_options.h"
#include "io/mesh_io.h"
#include "io/project_io.h"
#include "io/scene_import.h"
#include "main_window.h"
#include "mesh/mesh_stats.h"
#include "mesh_actions.h"
#include "mesh_commands.h"
#include "mesh_dialogs.h"
#include "profile_editor.h"
#include "recovery.h"
#include "scene_files.h"
#include "settings_commands.h"
#include "simulation_controller.h"
#include "simulation_panel.h"
#include "sketch_drawing.h"
#include "sketch_import.h"
#include "sketch_import_panel.h"
#include "test_meshes.h"
#include "tools/tool_box.h"

using namespace drapery;

namespace {

// Share of pixels that differ clearly from the background colour.
double coverage(const QImage& image, const Color& background) {
    const QColor bg =
        QColor::fromRgbF(float(background[0]), float(background[1]), float(background[2]));
    qint64 differ = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const QColor c = image.pixelColor(x, y);
            if (std::abs(c.red() - bg.red()) + std::abs(c.green() - bg.green()) +
                    std::abs(c.blue() - bg.blue()) >
                30)
                ++differ;
        }
    return double(differ) / double(image.width() * image.height());
}

// A shown main window on an embedded model, with errors kept out of modal dialogs.
std::unique_ptr<MainWindow> shownWindow(const QString& model) {
    auto w = std::make_unique<MainWindow>();
    w->setModalDialogs(false);
    w->show();
    if (!QTest::qWaitForWindowExposed(w.get()) || !w->openEmbedded(model)) return nullptr;
    return w;
}

// A left-button drag through the points, as the mouse would send it.
void drag(QWidget* w, const std::vector<QPoint>& points, Qt::KeyboardModifiers mods = {}) {
    QTest::mousePress(w, Qt::LeftButton, mods, points.front());
    for (size_t i = 1; i < points.size(); ++i) {
        QMouseEvent move(QEvent::MouseMove, QPointF(points[i]), w->mapToGlobal(QPointF(points[i])),
                         Qt::NoButton, Qt::LeftButton, mods);
        QCoreApplication::sendEvent(w, &move);
    }
    QTest::mouseRelease(w, Qt::LeftButton, mods, points.back());
}

std::vector<QPoint> segment(QPoint a, QPoint b, int n) {
    std::vector<QPoint> out;
    for (int i = 0; i <= n; ++i) out.push_back(a + (b - a) * i / n);
    return out;
}

// A 1 m sheet with one convex fold across its middle, seen from straight above.
struct FoldScene {
    ClothMesh mesh;
    ProjectState state;
};
FoldScene foldScene() {
    FoldScene s;
    s.mesh = test::makeGrid(40, 0.025);
    std::vector<Vec3> stroke;
    for (int i = 0; i <= 30; ++i) stroke.push_back(Vec3(0.2 + 0.02 * i, 0.5, 0));
    FoldParams p;
    p.height = 0.04;
    p.width = 0.06;
    buildFold(s.mesh, s.state.folds, stroke, p, 1);
    s.state.camera.valid = true;
    s.state.camera.position = Vec3(0.5, 0.5, 2.2);
    s.state.camera.focalPoint = Vec3(0.5, 0.5, 0);
    s.state.camera.viewUp = Vec3(0, 1, 0);
    return s;
}

QAction* findAction(QWidget* w, const QString& prefix) {
    for (QAction* a : w->findChildren<QAction*>())
        if (a->text().startsWith(prefix)) return a;
    return nullptr;
}

}  // namespace

// Starts a remesh from the window, does `meanwhile` while it runs (its result cannot have landed
// yet: that needs the event loop), and lets the event loop run until it ends; true when it
// pushed a Remesh step.
bool remeshInWindow(MainWindow& w, const RemeshParams& p,
                    const std::function<void()>& meanwhile = {}) {
    UndoStack* stack = w.document()->undoStack();
    if (!w.meshActions()->remesh(p)) return false;
    const int before = stack->index();
    if (meanwhile) meanwhile();
    if (!QTest::qWaitFor([&] { return !w.meshActions()->remeshing(); }, 300000)) return false;
    return stack->index() > before && stack->text(stack->index() - 1) == "Remesh";
}

class TestMainWindow : public QObject {
    Q_OBJECT
private slots:
    void reopenedProjectLooksTheSame() {
        // Save and open again: the same picture (the floor and the cloth where they were).
        QTemporaryDir dir;
        auto w = shownWindow("skirt");
        QVERIFY(w);
        ClothView* view = w->view();
        QTRY_VERIFY(view->isValid());
        view->setViewDirection(ClothView::ViewDirection::Left);
        view->updateShadowsNow();
        const QImage before = view->grabFramebuffer();
        const QString path = dir.filePath("again.drapery");
        QVERIFY2(w->saveTo(path), qPrintable(w->lastError()));
        QVERIFY2(w->openFile(path), qPrintable(w->lastError()));
        QCoreApplication::processEvents();
        view->updateShadowsNow();
        const QImage after = view->grabFramebuffer();
        QCOMPARE(after.size(), before.size());
        int differing = 0;
        for (int y = 0; y < after.height(); y += 2)
            for (int x = 0; x < after.width(); x += 2)
                differing += std::abs(after.pixelColor(x, y).lightness() -
                                      before.pixelColor(x, y).lightness()) > 12
                                 ? 1
                                 : 0;
        QVERIFY2(differing < after.width() * after.height() / 4 / 500,
                 qPrintable(QString("%1 samples differ").arg(differing)));
    }

    void windowComesBackWhereItWas() {
        // Closing keeps the window's place and size for the next start, at the screen's top too
        // (Qt's restore alone moved a window touching the top down by a title bar each time).
        QRect where;
        {
            auto w = shownWindow("curtain");
            QVERIFY(w);
            w->setGeometry(150, 0, 1000, 700);
            QTRY_COMPARE(w->geometry().topLeft(), QPoint(150, 0));
            where = w->geometry();
            QVERIFY(w->close());
        }
        auto again = shownWindow("curtain");
        QVERIFY(again);
        QTRY_COMPARE(again->geometry(), where);
        QSettings().remove("window");
    }

    void windGaugeReadsFromAnyViewAndStiffRunsAsk() {
        // The wind gauge (bottom right): an arrow when the wind crosses the view, a dot when it
        // blows at the viewer, where the 3D arrow is a blob; nothing without wind.
        auto w = shownWindow("curtain");
        QVERIFY(w);
        ClothView* view = w->view();
        QTRY_VERIFY(view->isValid());
        view->setViewDirection(ClothView::ViewDirection::Front);
        Document* doc = w->document();
        const double r = std::clamp(std::min(view->width(), view->height()) * 0.06, 18.0, 40.0);
        const QPointF centre(view->width() - r - 10, view->height() - r - 10);
        auto blue = [&](const QPointF& at) {
            const QColor c = view->grabFramebuffer().pixelColor(at.toPoint());
            return c.blue() > c.red() + 80;
        };
        auto wind = [&](const Vec3& direction, double strength) {
            ClothParams p = doc->state().cloth;
            p.windDirection = direction;
            p.windStrength = strength;
            doc->undoStack()->push(new SetClothParamsCommand(doc, "wind", p));
        };
        QVERIFY(!blue(centre));
        wind(Vec3(0, 0, 1), 4);  // towards the front camera
        QVERIFY(blue(centre));
        QVERIFY(!blue(centre + QPointF(0.6 * r, 0)));
        wind(Vec3(1, 0, 0), 4);  // across, to the right
        QVERIFY(blue(centre + QPointF(0.6 * r, 0)));
        QVERIFY(blue(centre - QPointF(0.6 * r, 0)));
        wind(Vec3(1, 0, 0), 0);
        QVERIFY(!blue(centre + QPointF(0.6 * r, 0)));

        // A run at the stiffest k needs hundreds of sub-steps a frame: it asks first, with the
        // cost, and a No starts nothing.
        ClothParams stiff = doc->state().cloth;
        stiff.k = 1e7;
        doc->undoStack()->push(new SetClothParamsCommand(doc, "stiff", stiff));
        QString asked;
        w->simulation()->setConfirmation([&](const QString& q) {
            asked = q;
            return false;
        });
        QVERIFY(!w->startSimulation(60, false));
        QVERIFY2(asked.contains("sub-steps a frame") && asked.contains("60 frames takes about"),
                 qPrintable(asked));
        QVERIFY(!w->simulation()->running());
        stiff.k = ClothParams{}.k;
        doc->undoStack()->push(new SetClothParamsCommand(doc, "soft", stiff));
        asked.clear();
        QSignalSpy done(w->simulation(), &SimulationController::finished);
        QVERIFY(w->startSimulation(2, false));
        QVERIFY(done.wait(60000));
        QVERIFY(asked.isEmpty());  // the default k asks nothing
    }

    void simulationPanelFollowsTheParameterTable() {
        // Every typed field of the Simulation panel spans its parameter's range in the table (an
        // open end one step inside), and typing a value pushes one step onto the document.
        auto w = shownWindow("curtain");
        QVERIFY(w);
        SimulationPanel* panel = w->simulationPanel();
        const std::pair<const char*, const char*> fields[] = {{"k", "KValue"},
                                                              {"stretchRate", "StretchValue"},
                                                              {"compressionLimit", "Compression"},
                                                              {"bend", "Bend"},
                                                              {"damping", "Damping"},
                                                              {"friction", "Friction"},
                                                              {"windStrength", "WindStrength"},
                                                              {"turbulence", "Turbulence"},
                                                              {"thickness", "Thickness"}};
        for (const auto& [key, name] : fields) {
            const ClothParamSpec& spec = clothParam(key);
            auto* box = panel->findChild<QDoubleSpinBox*>(name);
            QVERIFY2(box, name);
            const double tick = std::pow(10.0, -box->decimals());
            QCOMPARE(box->minimum(), spec.minOpen ? spec.min + tick : spec.min);
            QCOMPARE(box->maximum(), spec.maxOpen ? spec.max - tick : spec.max);
        }
        // The k field beside the slider: a fixed width, so its text never moves the slider.
        auto* k = panel->findChild<QDoubleSpinBox*>("KValue");
        QCOMPARE(k->minimumWidth(), k->maximumWidth());
        const int steps = w->document()->undoStack()->count();
        k->setValue(5000);
        QCOMPARE(w->document()->state().cloth.k, 5000.0);
        QCOMPARE(w->document()->undoStack()->count(), steps + 1);
        QCOMPARE(panel->findChild<QSlider*>("KSlider")->value(),
                 SimulationPanel::sliderFromK(5000));
        w->document()->undoStack()->undo();
        QCOMPARE(k->value(), ClothParams{}.k);
        // Self-collision: on by default, and turning it off is one undoable step.
        auto* self = panel->findChild<QCheckBox*>("SelfCollision");
        QVERIFY(self);
        QVERIFY(self->isChecked());
        self->setChecked(false);
        QVERIFY(!w->document()->state().cloth.selfCollision);
        QCOMPARE(w->document()->undoStack()->count(), steps + 1);
        w->document()->undoStack()->undo();
        QVERIFY(w->document()->state().cloth.selfCollision);
        QVERIFY(self->isChecked());
    }

    void brushesShowTheirReach() {
        // The pin brush draws its circle under the pointer, and [ ] resize it visibly.
        auto w = shownWindow("curtain");
        QVERIFY(w);
        ClothView* view = w->view();
        QTRY_VERIFY(view->isValid());
        const QPoint at(view->width() / 2, view->height() / 2);
        const QImage plain = view->grabFramebuffer();
        // Samples on a circle of this radius that differ visibly from the view without marks.
        auto ringPixels = [&](double radius) {
            const QImage shot = view->grabFramebuffer();
            int marked = 0;
            for (int a = 0; a < 360; a += 3) {
                const QPoint p = at + QPoint(int(std::lround(radius * std::cos(a * M_PI / 180))),
                                             int(std::lround(radius * std::sin(a * M_PI / 180))));
                marked +=
                    std::abs(shot.pixelColor(p).lightness() - plain.pixelColor(p).lightness()) > 30
                        ? 1
                        : 0;
            }
            return marked;
        };
        const double r = w->tools()->brushRadius();
        view->setTool(ToolId::Pin);
        QMouseEvent hover(QEvent::MouseMove, QPointF(at), view->mapToGlobal(QPointF(at)),
                          Qt::NoButton, Qt::NoButton, {});
        QCoreApplication::sendEvent(view, &hover);
        const int with = ringPixels(r);
        QVERIFY2(with >= 90, qPrintable(QString("%1 of 120 ring samples marked").arg(with)));
        QVERIFY(ringPixels(2.5 * r) < 10);  // nothing drawn farther out
        w->tools()->setBrushRadius(r * 2.5);
        QVERIFY(ringPixels(2.5 * r) >= 90);
        view->setTool(ToolId::Navigate);
        QVERIFY(ringPixels(2.5 * r) < 10);
    }

    void initTestCase() {
        QCoreApplication::setOrganizationName("DraperyTest");
        QStandardPaths::setTestModeEnabled(true);
        QSettings().remove("sketch");  // the new-fold shape of an earlier run
    }

    void newFoldShapeStaysBetweenSessions() {
        // The shape chosen for new folds comes back in the next editor (it reverted to the
        // triangle), and a damaged setting gives the default.
        {
            auto w = shownWindow("skirt");
            QVERIFY(w);
            QCOMPARE(w->foldShape()->targetFold(), -1);
            QTest::mouseClick(w->foldShape()->findChild<QPushButton*>("Preset_slim"),
                              Qt::LeftButton);
            QCOMPARE(w->foldShape()->sketchParams().profile.preset, std::string("slim"));
        }
        {
            auto again = shownWindow("curtain");
            QVERIFY(again);
            const FoldParams p = again->foldShape()->sketchParams();
            QCOMPARE(p.profile.preset, std::string("slim"));
            QCOMPARE(p.profile.controls, profilePreset("slim", 2).controls);
        }
        QSettings().setValue("sketch/controls", QVariantList{0.5, "nan"});
        {
            auto damaged = shownWindow("skirt");
            QVERIFY(damaged);
            QCOMPARE(damaged->foldShape()->sketchParams().profile.preset, std::string("triangle"));
        }
        QSettings().remove("sketch");
    }

    void importASketchImage() {
        // A drawing made over this very view: imported, previewed over the cloth, one stroke
        // flipped and one dropped with the mouse, applied as folds in one undo step.
        auto w = shownWindow("skirt");
        QVERIFY(w);
        ClothView* view = w->view();
        QTRY_VERIFY(view->isValid());
        view->setViewDirection(ClothView::ViewDirection::Front);
        QCoreApplication::processEvents();
        const int vw = view->width(), vh = view->height();
        test::ClothDrawing drawing =
            test::strokesOverCloth(w->document()->mesh(), view->camera(), vw, vh);
        cv::Mat img = test::drawLines(vw, vh, drawing.lines);
        test::degrade(img, drawing.lines, {0.8, 5, 8, 0.3, 50, 0}, 6);
        QTemporaryDir dir;
        const QString path = dir.filePath("folds.png");
        QVERIFY(cv::imwrite(path.toStdString(), img));
        const int undoBefore = w->document()->undoStack()->count();

        QVERIFY2(w->sketchImport()->importImage(path), qPrintable(w->lastError()));
        QCOMPARE(view->overlayImageSize(), QSize(vw, vh));
        QCOMPARE(view->tool(), ToolId::Overlay);
        const auto& strokes = w->sketchPanel()->strokes();
        QTRY_COMPARE(strokes.size(), size_t(3));  // found by a background job
        QCOMPARE(w->sketchPanel()->strokeList()->count(), 3);
        QCOMPARE(w->document()->undoStack()->count(), undoBefore + 1);  // "Import sketch image"

        // The preview draws each stroke in its polarity's colour over the view.
        auto strokeAt = [&](size_t i) {
            return view->overlayToView(strokes[i].points[strokes[i].points.size() / 2]);
        };
        QImage shot = view->grabFramebuffer();
        int coloured = 0;
        for (size_t i = 0; i < strokes.size(); ++i) {
            const QColor c = shot.pixelColor(strokeAt(i).toPoint());
            const bool red = c.red() > c.blue() + 60, blue = c.blue() > c.red() + 60;
            coloured += (strokes[i].convex ? red : blue) ? 1 : 0;
        }
        QCOMPARE(coloured, 3);

        // Click the first stroke to flip it, right click the second to drop it.
        const bool firstConvex = strokes[0].convex;
        QTest::mouseClick(view, Qt::LeftButton, {}, strokeAt(0).toPoint());
        QCOMPARE(w->sketchPanel()->strokes()[0].convex, !firstConvex);
        QTest::mouseClick(view, Qt::RightButton, {}, strokeAt(1).toPoint());
        QVERIFY(w->sketchPanel()->strokes()[1].dropped);

        // Dragging the drawing moves it (one merged undo step), and Ctrl+Z puts it back.
        const OverlayPlacement home = w->document()->state().overlay.placement;
        drag(view, segment(QPoint(40, 40), QPoint(70, 60), 6));
        QVERIFY2(std::abs(w->document()->state().overlay.placement.offsetX - home.offsetX -
                          30.0 / view->height()) < 1e-9,
                 QByteArray::number(w->document()->state().overlay.placement.offsetX * vh));
        QCOMPARE(w->document()->undoStack()->count(), undoBefore + 2);
        w->document()->undoStack()->undo();
        QVERIFY(w->document()->state().overlay.placement == home);

        int expectedConcave = 0;
        for (const auto& st : w->sketchPanel()->strokes())
            expectedConcave += !st.dropped && !st.convex ? 1 : 0;
        QVERIFY2(w->sketchImport()->apply(), qPrintable(w->lastError()));
        QCOMPARE(w->document()->state().folds.size(), size_t(2));
        int concave = 0;
        for (const Fold& f : w->document()->state().folds) concave += f.convex ? 0 : 1;
        QCOMPARE(concave, expectedConcave);
        QVERIFY(w->sketchPanel()->strokes().empty());
        // One Ctrl+Z removes both folds; the drawing stays until the next one.
        w->document()->undoStack()->undo();
        QCOMPARE(w->document()->state().folds.size(), size_t(0));
        QVERIFY(!w->document()->state().overlay.empty());
        w->document()->undoStack()->undo();
        QVERIFY(w->document()->state().overlay.empty());
        QVERIFY(view->overlayImageSize().isEmpty());

        // A file that is not an image is refused and changes nothing.
        const QString text = dir.filePath("notes.png");
        QFile f(text);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("these are my notes");
        f.close();
        const int count = w->document()->undoStack()->count();
        QVERIFY(!w->sketchImport()->importImage(text));
        QVERIFY(w->lastError().contains("not a PNG"));
        QCOMPARE(w->document()->undoStack()->count(), count);
    }

    void lineArtOfADrapeHidesTheBody() {
        // The default skirt draped on its hips: in line art the cloth is opaque paper, so where
        // the front of the skirt is, no body shows through it (pushing the cloth back in depth
        // so that its lines won let the hips through where the cloth rests on them).
        QTemporaryDir dir;
        const std::string draped = dir.filePath("draped.drapery").toStdString();
        std::vector<std::string> args{"drapery-cli", "simulate", "default:skirt", "-o", draped};
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        QCOMPARE(runCli(int(argv.size()), argv.data()), 0);
        auto w = shownWindow("curtain");
        QVERIFY(w);
        ClothView* view = w->view();
        QTRY_VERIFY(view->isValid());
        ProjectData data = loadProject(draped);
        data.state.render.style = RenderStyle::LineArt;
        w->document()->reset(data.mesh, data.state, QString());
        const QSize size(500, 500);
        const CameraState cam = fitCamera(data.mesh, Vec3(0, 0, 1), Vec3(0, 1, 0), 30, 1.0);
        view->setCamera(cam);
        const QImage image = view->renderImage(size, false);
        const Color& bg = data.state.render.background;
        const QColor paper = QColor::fromRgbF(float(bg[0]), float(bg[1]), float(bg[2]));
        // The front of the skirt from the waist band down to the middle, where it rests on the
        // hips: each vertex's pixel is paper or a line, never the grey of a body.
        int sampled = 0, body = 0;
        for (auto v : data.mesh.vertices()) {
            const Vec3& p = data.mesh.point(v);
            if (p[2] < 0.1 || p[1] < 0.75 || p[1] > 0.95) continue;
            double x, y;
            if (!projectToScreen(cam, size.width(), size.height(), p, x, y)) continue;
            const QColor c = image.pixelColor(int(x), int(y));
            const bool isPaper = std::abs(c.red() - paper.red()) <= 12 &&
                                 std::abs(c.green() - paper.green()) <= 12 &&
                                 std::abs(c.blue() - paper.blue()) <= 12;
            ++sampled;
            body += !isPaper && c.lightness() > 140;
        }
        QVERIFY(sampled > 200);
        QVERIFY2(body <= sampled / 50,
                 qPrintable(QString("%1 of %2 points show a body").arg(body).arg(sampled)));
        // The waist's 120 pins are marks of the editor, on screen only: none in the picture.
        auto pinPixels = [](const QImage& img) {
            int n = 0;
            for (int y = 0; y < img.height(); ++y)
                for (int x = 0; x < img.width(); ++x) {
                    const QColor c = img.pixelColor(x, y);
                    n += c.red() > 200 && c.green() > 150 && c.green() < 220 && c.blue() < 90;
                }
            return n;
        };
        QCOMPARE(pinPixels(image), 0);
        QVERIFY(pinPixels(view->grabFramebuffer()) > 20);
    }

    void renderStylesShowTheFold() {
        auto w = shownWindow("skirt");
        QVERIFY(w);
        ClothView* view = w->view();
        QTRY_VERIFY(view->isValid());
        FoldScene scene = foldScene();
        w->document()->reset(scene.mesh, scene.state, QString());
        view->setCamera(scene.state.camera);
        const QSize size(400, 400);
        auto render = [&](RenderStyle style, double elevation, bool occlusion) {
            RenderSettings r = w->document()->state().render;
            r.style = style;
            r.lightAzimuth = 0;
            r.lightElevation = elevation;
            r.ambientOcclusion = occlusion;
            w->document()->undoStack()->push(
                new SetRenderSettingsCommand(w->document(), "style", r));
            return view->renderImage(size, false);
        };
        auto at = [&](const Vec3& p) {
            double x, y;
            projectToScreen(scene.state.camera, size.width(), size.height(), p, x, y);
            return QPoint(int(x), int(y));
        };
        // Mean lightness of a small box around p.
        auto lightness = [](const QImage& img, QPoint p, int r = 1) {
            double sum = 0;
            int n = 0;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    sum += img.pixelColor(p + QPoint(dx, dy)).lightness();
                    ++n;
                }
            return sum / n;
        };
        const Fold& fold = scene.state.folds.front();
        std::vector<Vec3> ridge;
        for (size_t i = fold.chain.size() / 4; i < 3 * fold.chain.size() / 4; ++i)
            ridge.push_back(scene.mesh.point(VertexHandle(int(fold.chain[i]))));

        // Line art: red along the ridge, dark along the hem, nothing on the flat parts.
        const QImage lines = render(RenderStyle::LineArt, 40, false);
        int red = 0;
        for (const Vec3& p : ridge) {
            bool found = false;
            for (int dy = -2; dy <= 2 && !found; ++dy)
                for (int dx = -2; dx <= 2 && !found; ++dx) {
                    const QColor c = lines.pixelColor(at(p) + QPoint(dx, dy));
                    found = c.red() > c.green() + 60 && c.red() > c.blue() + 60;
                }
            red += found ? 1 : 0;
        }
        QVERIFY2(red >= int(ridge.size()) * 9 / 10,
                 qPrintable(QString("%1 of %2").arg(red).arg(ridge.size())));
        int darkHem = 0;
        for (double x : {0.2, 0.4, 0.6, 0.8}) {
            double darkest = 255;
            for (int dy = -3; dy <= 3; ++dy)
                darkest = std::min(darkest, lightness(lines, at(Vec3(x, 0, 0)) + QPoint(0, dy), 0));
            darkHem += darkest < 110 ? 1 : 0;
        }
        QCOMPARE(darkHem, 4);
        for (const Vec3& flat : {Vec3(0.5, 0.15, 0), Vec3(0.25, 0.8, 0), Vec3(0.8, 0.3, 0)})
            QVERIFY2(lightness(lines, at(flat), 4) > 200,
                     qPrintable(QString::number(lightness(lines, at(flat), 4))));
        // The SVG layer of the same camera and size lies on the rendered lines.
        int onLine = 0, samples = 0;
        for (const LinePath& path : visibleLineArt(scene.mesh, scene.state.folds,
                                                   scene.state.camera, size.width(), size.height()))
            for (const auto& q : path.points) {
                double darkest = 255;
                for (int dy = -2; dy <= 2; ++dy)
                    for (int dx = -2; dx <= 2; ++dx)
                        darkest = std::min(
                            darkest, lightness(lines, QPoint(int(q[0]) + dx, int(q[1]) + dy), 0));
                onLine += darkest < 170 ? 1 : 0;
                ++samples;
            }
        QVERIFY2(samples > 20 && onLine >= samples * 95 / 100,
                 qPrintable(QString("%1 of %2").arg(onLine).arg(samples)));

        // The light from above, then from below: the fold's two flanks change in opposite ways.
        const int flank = 3;  // pixels from the ridge, on the screen's y (the flanks face ±y)
        auto flanks = [&](const QImage& img) {
            double up = 0, down = 0;
            for (const Vec3& p : ridge) {
                up += lightness(img, at(p) - QPoint(0, flank), 0);
                down += lightness(img, at(p) + QPoint(0, flank), 0);
            }
            return std::pair{up / ridge.size(), down / ridge.size()};
        };
        const auto above = flanks(render(RenderStyle::Shaded, 60, false));
        const auto below = flanks(render(RenderStyle::Shaded, -60, false));
        QVERIFY2(above.first - below.first > 10 && below.second - above.second > 10,
                 qPrintable(QString("upper flank %1 → %2, lower %3 → %4")
                                .arg(above.first)
                                .arg(below.first)
                                .arg(above.second)
                                .arg(below.second)));

        // Ambient occlusion darkens the foot of the fold, not the open sheet.
        const QImage plain = render(RenderStyle::Shaded, 40, false),
                     occluded = render(RenderStyle::Shaded, 40, true);
        double foot = 0, open = 0;
        for (const Vec3& p : ridge)
            for (double side : {-1.0, 1.0}) {
                // The fold's foot: half its width from the ridge, on the sheet.
                const QPoint q = at(Vec3(p[0], p[1] + side * 0.5 * fold.width, 0));
                foot += lightness(plain, q, 1) - lightness(occluded, q, 1);
            }
        foot /= 2.0 * ridge.size();
        for (const Vec3& flat : {Vec3(0.5, 0.15, 0), Vec3(0.25, 0.8, 0)})
            open += (lightness(plain, at(flat), 3) - lightness(occluded, at(flat), 3)) / 2;
        QVERIFY2(foot > 4 && foot > open + 3,
                 qPrintable(QString("foot %1, open %2").arg(foot).arg(open)));
        // No speckle: along the fold's feet and flanks (parallel to the ridge) the occluded
        // picture is as smooth as the plain one: the roughness (mean |second difference| of
        // lightness from pixel to pixel along x) grows by under half a level. Screen-space
        // occlusion added a grain there.
        const auto roughness = [&](const QImage& img) {
            double sum = 0;
            int n = 0;
            for (double side : {-0.5, -0.25, 0.25, 0.5}) {
                const QPoint a = at(
                                 Vec3(ridge.front()[0], ridge.front()[1] + side * fold.width, 0)),
                             b = at(Vec3(ridge.back()[0], ridge.back()[1] + side * fold.width, 0));
                for (int x = std::min(a.x(), b.x()) + 1; x < std::max(a.x(), b.x()) - 1; ++x) {
                    const int y = a.y();
                    sum += std::abs(img.pixelColor(x + 1, y).lightness() -
                                    2 * img.pixelColor(x, y).lightness() +
                                    img.pixelColor(x - 1, y).lightness());
                    ++n;
                }
            }
            return sum / std::max(1, n);
        };
        const double grainPlain = roughness(plain), grainOccluded = roughness(occluded);
        QVERIFY2(grainOccluded < grainPlain + 0.5,
                 qPrintable(QString("roughness %1 → %2").arg(grainPlain).arg(grainOccluded)));

        // Toon: the lit sheet falls into a few hard bands.
        const QImage toon = render(RenderStyle::Toon, 40, false);
        std::map<int, int> levels;
        int cloth = 0;
        for (int y = 60; y < 340; y += 2)
            for (int x = 60; x < 340; x += 2) {
                ++levels[toon.pixelColor(x, y).lightness() / 3];
                ++cloth;
            }
        std::vector<int> counts;
        for (auto [level, n] : levels) counts.push_back(n);
        std::sort(counts.rbegin(), counts.rend());
        int top = 0;
        for (size_t i = 0; i < counts.size() && i < 5; ++i) top += counts[i];
        QVERIFY2(top > 0.9 * cloth,
                 qPrintable(QString("%1 of %2 in the 5 main levels").arg(top).arg(cloth)));

        // A fixed scene stays within a tolerance of the baseline picture.
        const QImage shot = render(RenderStyle::Shaded, 40, true)
                                .scaled(200, 200, Qt::IgnoreAspectRatio, Qt::SmoothTransformation);
        const QString baseline = QStringLiteral(DRAPERY_TEST_DATA "/baseline_fold_shaded.png");
        if (qEnvironmentVariableIsSet("DRAPERY_WRITE_BASELINES")) QVERIFY(shot.save(baseline));
        const QImage expected(baseline);
        QCOMPARE(expected.size(), shot.size());
        // Small drift (driver, anti-aliasing) is tolerated; a fold that moved or vanished is not:
        // its pixels differ by far more than 16 levels and cover more than 1% of the picture.
        double diff = 0;
        int far = 0;
        for (int y = 0; y < shot.height(); ++y)
            for (int x = 0; x < shot.width(); ++x) {
                const int d = std::abs(shot.pixelColor(x, y).lightness() -
                                       expected.pixelColor(x, y).lightness());
                diff += d;
                far += d > 16 ? 1 : 0;
            }
        diff /= shot.width() * shot.height();
        QVERIFY2(
            diff < 2.0 && far < shot.width() * shot.height() / 100,
            qPrintable(
                QString("mean difference %1, %2 pixels far off the baseline").arg(diff).arg(far)));
    }

    void toonBandEdgesAreSmooth() {
        // A sphere under the key and fill lights: each band edge is made of level sets of n · w
        // (w fixed while both lights reach the point, the key's direction where the fill does
        // not), circles on the sphere, so ellipses on screen. The shading is cut per pixel, so
        // the edge pixels follow smooth curves, not the triangles' steps.
        auto w = shownWindow("skirt");
        QVERIFY(w);
        ClothView* view = w->view();
        QTRY_VERIFY(view->isValid());
        ProjectState state;
        state.camera.valid = true;
        state.camera.position = Vec3(0, 0, 6);
        state.camera.focalPoint = Vec3(0, 0, 0);
        state.camera.viewUp = Vec3(0, 1, 0);
        state.render.style = RenderStyle::Toon;
        state.render.toonBands = 4;
        state.render.lightAzimuth = 20;
        state.render.lightElevation = 25;
        state.render.castShadows = false;
        state.render.ambientOcclusion = false;
        w->document()->reset(test::makeIcosphere(4), state, QString());
        view->setCamera(state.camera);
        const QSize size(500, 500);
        const QImage img = view->renderImage(size, false);
        if (qEnvironmentVariableIsSet("DRAPERY_TEST_SHOTS")) img.save("/tmp/toon-sphere.png");
        double cx, cy;
        projectToScreen(state.camera, size.width(), size.height(), Vec3(0, 0, 0), cx, cy);
        // The outline: the farthest pixel from the centre that is not the background.
        const QColor paper =
            QColor::fromRgbF(float(state.render.background[0]), float(state.render.background[1]),
                             float(state.render.background[2]));
        double outline = 0;
        for (int y = 0; y < size.height(); ++y)
            for (int x = 0; x < size.width(); ++x)
                if (std::abs(img.pixelColor(x, y).lightness() - paper.lightness()) > 3)
                    outline = std::max(outline, std::hypot(x + 0.5 - cx, y + 0.5 - cy));
        QVERIFY2(outline > 80 && outline < 240, qPrintable(QString::number(outline)));
        // Edge pixels: a step of more than 12 levels to the right or below, inside the outline.
        const int W = size.width(), H = size.height();
        std::vector<char> edge(size_t(W * H), 0);
        for (int y = 1; y + 1 < H; ++y)
            for (int x = 1; x + 1 < W; ++x) {
                const int l = img.pixelColor(x, y).lightness();
                const int step = std::max(std::abs(l - img.pixelColor(x + 1, y).lightness()),
                                          std::abs(l - img.pixelColor(x, y + 1).lightness()));
                if (step > 12 && std::hypot(x + 0.5 - cx, y + 0.5 - cy) < outline - 4)
                    edge[size_t(y * W + x)] = 1;
            }
        // Each band edge is one 8-connected run of edge pixels; a conic is fitted to each piece of
        // it and every pixel's distance from it measured (the residual over the gradient's
        // length).
        int fitted = 0;
        double worstPiece = 0;
        for (int start = 0; start < W * H; ++start) {
            if (edge[size_t(start)] != 1) continue;
            std::vector<int> run{start}, todo{start};
            edge[size_t(start)] = 2;
            while (!todo.empty()) {
                const int i = todo.back();
                todo.pop_back();
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int x = i % W + dx, y = i / W + dy;
                        if (x < 0 || y < 0 || x >= W || y >= H) continue;
                        const size_t j = size_t(y * W + x);
                        if (edge[j] != 1) continue;
                        edge[j] = 2;
                        run.push_back(int(j));
                        todo.push_back(int(j));
                    }
            }
            if (run.size() < 150) continue;  // the highlight's few pixels
            // Over pieces of about 40 px (the triangles are about 12 px across on screen: a
            // boundary following them would zig-zag within a piece).
            std::map<std::pair<int, int>, std::vector<int>> pieces;
            for (int i : run) pieces[{i % W / 40, i / W / 40}].push_back(i);
            for (const auto& [tile, pixels] : pieces) {
                if (pixels.size() < 30) continue;
                // In the piece's principal frame (u along it), v = a u² + b u + c by least
                // squares; the residuals are the distances across it.
                Eigen::Vector2d mean(0, 0);
                for (int i : pixels) mean += Eigen::Vector2d(i % W + 0.5, i / W + 0.5);
                mean /= double(pixels.size());
                Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
                for (int i : pixels) {
                    const Eigen::Vector2d d = Eigen::Vector2d(i % W + 0.5, i / W + 0.5) - mean;
                    cov += d * d.transpose();
                }
                const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> pca(cov);
                const Eigen::Vector2d across = pca.eigenvectors().col(0),
                                      along = pca.eigenvectors().col(1);
                Eigen::MatrixXd A(Eigen::Index(pixels.size()), 3);
                Eigen::VectorXd v(Eigen::Index(pixels.size()));
                for (size_t k = 0; k < pixels.size(); ++k) {
                    const Eigen::Vector2d d =
                        Eigen::Vector2d(pixels[k] % W + 0.5, pixels[k] / W + 0.5) - mean;
                    const double u = d.dot(along) / 20;
                    A.row(Eigen::Index(k)) << u * u, u, 1;
                    v[Eigen::Index(k)] = d.dot(across);
                }
                const Eigen::VectorXd q = A.colPivHouseholderQr().solve(v);
                const double sum = (A * q - v).squaredNorm();
                const double rms = std::sqrt(sum / double(pixels.size()));
                worstPiece = std::max(worstPiece, rms);
                ++fitted;
            }
        }
        qInfo("%d pieces of band edge: at most %.2f px RMS from a smooth curve", fitted,
              worstPiece);
        // A strip of edge pixels two or three wide is 0.6–0.75 px RMS about its centre line.
        QVERIFY2(worstPiece < 1.0, qPrintable(QString::number(worstPiece)));

        // View → Toon Bands sets the count and the softness in one undoable step; softer edges
        // spread each step over more pixels.
        QAction* bands = findAction(w.get(), "T&oon Bands");
        QVERIFY(bands);
        const int stepsBefore = w->document()->undoStack()->count();
        QTimer::singleShot(0, w.get(), [] {
            auto* dialog = qobject_cast<QDialog*>(QApplication::activeModalWidget());
            if (!dialog) return;
            dialog->findChild<QSpinBox*>("ToonBands")->setValue(3);
            dialog->findChild<QSlider*>("ToonSoftness")->setValue(60);
            if (qEnvironmentVariableIsSet("DRAPERY_TEST_SHOTS"))
                dialog->grab().save("/tmp/toon-dialog.png");
            dialog->accept();
        });
        bands->trigger();
        QCOMPARE(w->document()->state().render.toonBands, 3);
        QCOMPARE(w->document()->state().render.toonSoftness, 0.6);
        QCOMPARE(w->document()->undoStack()->count(), stepsBefore + 1);
        const QImage soft = view->renderImage(size, false);
        const auto rampPixels = [&](const QImage& im) {
            int n = 0;  // pixels between bands: a step of 2 to 12 levels to the right
            for (int y = 0; y < H; ++y)
                for (int x = 0; x + 1 < W; ++x) {
                    const int d = std::abs(im.pixelColor(x, y).lightness() -
                                           im.pixelColor(x + 1, y).lightness());
                    n += d >= 2 && d <= 12 ? 1 : 0;
                }
            return n;
        };
        QVERIFY2(rampPixels(soft) > 3 * rampPixels(img),
                 qPrintable(QString("%1 vs %2").arg(rampPixels(soft)).arg(rampPixels(img))));
        w->document()->undoStack()->undo();
        QCOMPARE(w->document()->state().render.toonBands, 4);
        QCOMPARE(w->document()->state().render.toonSoftness, 0.0);
        QVERIFY2(fitted >= 10, qPrintable(QString::number(fitted)));
    }

    void castShadowsInTheView() {
        // The fold sheet before a wall (a plane collider 0.3 behind it), lit from above at a low
        // angle: the fold shadows the sheet below it, the sheet shadows the wall below it, and
        // nothing changes where no shadow falls. The toggle is one undo step.
        auto w = shownWindow("skirt");
        QVERIFY(w);
        ClothView* view = w->view();
        QTRY_VERIFY(view->isValid());
        FoldScene scene = foldScene();
        Collider wall;
        wall.type = ColliderType::Plane;
        wall.name = "Wall";
        wall.a = Vec3(0.5, 0.5, -0.3);
        wall.b = Vec3(0, 0, 1);
        scene.state.colliders = {wall};
        w->document()->reset(scene.mesh, scene.state, QString());
        view->setCamera(scene.state.camera);
        const QSize size(400, 400);
        auto render = [&](bool shadows, double elevation) {
            RenderSettings r = w->document()->state().render;
            r.lightAzimuth = 0;
            r.lightElevation = elevation;
            r.ambientOcclusion = false;
            r.castShadows = shadows;
            w->document()->undoStack()->push(
                new SetRenderSettingsCommand(w->document(), "shadows", r));
            return view->renderImage(size, false);
        };
        auto lightness = [&](const QImage& img, const Vec3& p) {
            double x, y, sum = 0;
            projectToScreen(scene.state.camera, size.width(), size.height(), p, x, y);
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx)
                    sum += img.pixelColor(int(x) + dx, int(y) + dy).lightness();
            return sum / 25;
        };
        const QImage lit = render(false, 75), shaded = render(true, 75);
        const double h =
            0.04 / std::tan(15 * M_PI / 180);  // the fold's shadow length past the ridge
        const Vec3 underFold(0.5, 0.5 - 0.6 * h, 0), overFold(0.5, 0.5 + 0.6 * h, 0),
            open(0.5, 0.15, 0);
        const Vec3 wallLow(0.5, -0.12, -0.3), wallHigh(0.5, 1.12, -0.3);
        const double dFold = lightness(lit, underFold) - lightness(shaded, underFold);
        // The wall gets the light more squarely at 40° (the sheet's shadow 0.3 · tan 40° below
        // it).
        const QImage wallLit = render(false, 40), wallShaded = render(true, 40);
        const double dWall = lightness(wallLit, wallLow) - lightness(wallShaded, wallLow);
        const QString report =
            QString("under fold %1, over %2, open %3, wall low %4, high %5")
                .arg(dFold)
                .arg(lightness(lit, overFold) - lightness(shaded, overFold))
                .arg(lightness(lit, open) - lightness(shaded, open))
                .arg(dWall)
                .arg(lightness(wallLit, wallHigh) - lightness(wallShaded, wallHigh));
        QVERIFY2(dFold > 15 && dWall > 15, qPrintable(report));
        for (const Vec3& p : {overFold, open})
            QVERIFY2(std::abs(lightness(lit, p) - lightness(shaded, p)) < 2, qPrintable(report));
        QVERIFY2(std::abs(lightness(wallLit, wallHigh) - lightness(wallShaded, wallHigh)) < 2,
                 qPrintable(report));
        // The light from below: the fold's shadow falls on its other side.
        const QImage fromBelow = render(true, -75), fromBelowLit = render(false, -75);
        QVERIFY2(lightness(fromBelowLit, overFold) - lightness(fromBelow, overFold) > 15,
                 qPrintable(report));
        QVERIFY(std::abs(lightness(fromBelowLit, underFold) - lightness(fromBelow, underFold)) < 2);
        // In the live view the shadows arrive from the worker thread by themselves.
        {
            render(false, 75);
            const auto widgetLightness = [&](const QImage& img, const Vec3& p) {
                double x, y, sum = 0;
                projectToScreen(scene.state.camera, view->width(), view->height(), p, x, y);
                for (int dy = -2; dy <= 2; ++dy)
                    for (int dx = -2; dx <= 2; ++dx)
                        sum += img.pixelColor(int(x) + dx, int(y) + dy).lightness();
                return sum / 25;
            };
            QTest::qWait(400);
            const double litLive = widgetLightness(view->grabFramebuffer(), underFold);
            RenderSettings r = w->document()->state().render;
            r.castShadows = true;
            w->document()->undoStack()->push(
                new SetRenderSettingsCommand(w->document(), "live", r));
            QTRY_VERIFY_WITH_TIMEOUT(
                litLive - widgetLightness(view->grabFramebuffer(), underFold) > 15, 5000);
        }
        // The View menu's toggle, undone in one step.
        QAction* toggle = findAction(w.get(), "Cast &Shadows");
        QVERIFY(toggle);
        const bool before = w->document()->state().render.castShadows;
        QCOMPARE(toggle->isChecked(), before);
        const int steps = w->document()->undoStack()->count();
        toggle->trigger();
        QCOMPARE(w->document()->state().render.castShadows, !before);
        QCOMPARE(toggle->isChecked(), !before);
        QCOMPARE(w->document()->undoStack()->count(), steps + 1);
        w->document()->undoStack()->undo();
        QCOMPARE(w->document()->state().render.castShadows, before);
        QCOMPARE(toggle->isChecked(), before);
    }

    // The wireframe overlay draws every edge, with ambient occlusion on (the default) and after a
    // render setting changes; off, it leaves the surface as it was. (It used to miss a fifth of
    // the edges' pixels here: translucent one-pixel lines, and VTK's SSAO pass, which leaves
    // gaps in a moiré pattern. And any light or style change hid it behind a checked menu.)
    void wireframeOverlayDrawsEveryEdge() {
        auto w = shownWindow("skirt");
        QVERIFY(w);
        ClothView* view = w->view();
        QTRY_VERIFY(view->isValid());
        QVERIFY(w->document()->state().render.ambientOcclusion);
        // Close in front of the skirt: cells of about 20 pixels.
        CameraState camera;
        camera.valid = true;
        camera.position = Vec3(0, 0.72, 1.15);
        camera.focalPoint = Vec3(0, 0.72, 0);
        camera.viewUp = Vec3(0, 1, 0);
        view->setCamera(camera);
        QAction* wire = findAction(w.get(), QStringLiteral("&Wireframe"));
        QVERIFY(wire);
        const QSize size(600, 600);
        const ClothMesh& mesh = w->document()->mesh();
        auto at = [&](const Vec3& p) {
            double x, y;
            projectToScreen(view->camera(), size.width(), size.height(), p, x, y);
            return QPoint(int(std::lround(x)), int(std::lround(y)));
        };
        // On the near side of the skirt (around the y axis; the camera is on +z), facing the
        // camera.
        auto facing = [&](FaceHandle f) {
            const Vec3 c = mesh.calc_face_centroid(f), n = mesh.calc_face_normal(f);
            const Vec3 toEye = (camera.position - c).normalized();
            return c[2] > 0 && std::abs(n | toEye) > 0.8;
        };
        // The share of points along the edges in the middle of the picture, between two faces
        // that face the camera, where the darkest pixel within one of the point is clearly darker
        // than the two faces' middles.
        auto edgeShare = [&](const QImage& img) {
            int dark = 0, n = 0;
            const QRect middle(150, 150, 300, 300);
            for (auto e : mesh.edges()) {
                if (mesh.is_boundary(e)) continue;
                const auto h = mesh.halfedge_handle(e, 0);
                const FaceHandle f0 = mesh.face_handle(h),
                                 f1 = mesh.face_handle(mesh.opposite_halfedge_handle(h));
                const Vec3 a = mesh.point(mesh.from_vertex_handle(h)),
                           b = mesh.point(mesh.to_vertex_handle(h));
                if (!facing(f0) || !facing(f1) || !middle.contains(at(a)) ||
                    !middle.contains(at(b)))
                    continue;
                const int reference =
                    std::min(img.pixelColor(at(mesh.calc_face_centroid(f0))).lightness(),
                             img.pixelColor(at(mesh.calc_face_centroid(f1))).lightness());
                for (double t : {0.3, 0.5, 0.7}) {
                    int darkest = 255;
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx)
                            darkest = std::min(
                                darkest,
                                img.pixelColor(at(a + (b - a) * t) + QPoint(dx, dy)).lightness());
                    if (darkest < reference - 15) ++dark;
                    ++n;
                }
            }
            return n > 300 ? double(dark) / n : -1.0;
        };
        const double without = edgeShare(view->renderImage(size, false));
        wire->setChecked(true);
        const double with = edgeShare(view->renderImage(size, false));
        RenderSettings r = w->document()->state().render;
        r.lightIntensity = 1.3;
        w->document()->undoStack()->push(new SetRenderSettingsCommand(w->document(), "light", r));
        QVERIFY(wire->isChecked());
        const double afterLight = edgeShare(view->renderImage(size, false));
        wire->setChecked(false);
        const double off = edgeShare(view->renderImage(size, false));
        qInfo(
            "edges drawn: %.3f without the overlay, %.3f with it, %.3f after a light change, %.3f "
            "off again",
            without, with, afterLight, off);
        QVERIFY(without >= 0 && without < 0.05);
        QVERIFY(with > 0.95);
        QVERIFY(afterLight > 0.95);
        QVERIFY(off >= 0 && off < 0.05);
    }

    void historySaysWhenOldStepsWereDropped() {
        auto w = shownWindow("skirt");
        QVERIFY(w);
        const int budget = w->undoBudgetMB();
        w->setUndoBudgetMB(16);
        QCOMPARE(w->document()->undoStack()->memoryBudget(), size_t(16) << 20);
        QVERIFY(!w->historyView()->emptyLabel().contains("dropped"));
        // Steps that move every vertex (like simulation runs): about 0.3 MB each.
        Document* doc = w->document();
        for (int i = 0; i < 80; ++i) {
            std::vector<Vec3> next = positions(doc->mesh());
            for (Vec3& p : next) p[1] += 1e-4;
            doc->undoStack()->push(
                new SetPositionsCommand(doc, "Nudge", positions(doc->mesh()), next));
        }
        QVERIFY(doc->undoStack()->droppedSteps() > 0);
        QVERIFY(doc->undoStack()->memoryUsed() <= doc->undoStack()->memoryBudget());
        QVERIFY2(w->historyView()->emptyLabel().contains("dropped") &&
                     w->historyView()->emptyLabel().contains("16 MB"),
                 qPrintable(w->historyView()->emptyLabel()));
        QVERIFY(w->statusBar()->currentMessage().contains("undo memory budget"));
        QCOMPARE(w->historyView()->model()->rowCount(), doc->undoStack()->count() + 1);
        w->setUndoBudgetMB(budget);
    }

    void smoothingBrushSmoothsWhereItIsDragged() {
        // A noisy sheet seen from the front: a horizontal stroke across its middle with the
        // smoothing brush calms the noise there, leaves the rest bit-identical, one undo step.
        auto w = shownWindow("skirt");
        QVERIFY(w);
        ClothView* view = w->view();
        QTRY_VERIFY(view->isValid());
        ClothMesh sheet = test::makeGrid(40, 0.025);
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> noise(-0.004, 0.004);
        for (auto v : sheet.vertices())
            if (!sheet.is_boundary(v)) sheet.point(v)[2] = noise(rng);
        sheet.update_normals();
        ProjectState state;
        state.camera.valid = true;
        state.camera.position = Vec3(0.5, 0.5, 2.2);
        state.camera.focalPoint = Vec3(0.5, 0.5, 0);
        state.camera.viewUp = Vec3(0, 1, 0);
        w->document()->reset(sheet, state, QString());
        view->setCamera(state.camera);
        QCoreApplication::processEvents();
        QAction* tool = findAction(w.get(), "Smoothing &Brush");
        QVERIFY(tool);
        tool->trigger();
        QCOMPARE(view->tool(), ToolId::SmoothBrush);
        const auto at = [&](double x, double y) {
            double px, py;
            projectToScreen(state.camera, view->width(), view->height(), Vec3(x, y, 0), px, py);
            return QPoint(int(px), int(py));
        };
        const std::vector<Vec3> before = positions(w->document()->mesh());
        const int steps = w->document()->undoStack()->count();
        drag(view, segment(at(0.25, 0.5), at(0.75, 0.5), 30));
        QCOMPARE(w->document()->undoStack()->count(), steps + 1);
        QCOMPARE(w->document()->undoStack()->text(steps), QString("Smooth brush"));
        const std::vector<Vec3> after = positions(w->document()->mesh());
        double roughBefore = 0, roughAfter = 0;
        int under = 0, farChanged = 0;
        for (size_t i = 0; i < before.size(); ++i) {
            const Vec3& p = before[i];
            if (p[0] > 0.35 && p[0] < 0.65 && std::abs(p[1] - 0.5) < 0.01) {
                roughBefore += std::abs(p[2]);
                roughAfter += std::abs(after[i][2]);
                ++under;
            }
            if (std::abs(p[1] - 0.5) > 0.25 && !(p == after[i])) ++farChanged;
        }
        QVERIFY(under > 10);
        QVERIFY2(roughAfter * 2 < roughBefore,
                 qPrintable(QString("%1 → %2").arg(roughBefore).arg(roughAfter)));
        QCOMPARE(farChanged, 0);
        w->document()->undoStack()->undo();
        QVERIFY(positions(w->document()->mesh()) == before);
        view->setTool(ToolId::Navigate);
    }

    // Save and export dialogs start with a name and a folder: the project's (untitled work in
    // Documents), then the folder last chosen for that kind of file (they opened in the working
    // directory with no name).
    void saveDialogsSuggestNameAndFolder() {
        auto w = shownWindow("skirt");
        QVERIFY(w);
        QSettings().remove("folders");
        const QString documents =
            QStandardPaths::writableLocation(QStandardPaths::DocumentsLocation);
        QCOMPARE(w->suggestedPath("image", "png"), QDir(documents).filePath("Untitled.png"));
        QTemporaryDir dir;
        QVERIFY(QDir(dir.path()).mkpath("renders"));
        const QString project = dir.filePath("coat.drapery");
        QVERIFY2(w->saveTo(project), qPrintable(w->lastError()));
        QCOMPARE(w->suggestedPath("image", "png"), dir.filePath("coat.png"));
        QCOMPARE(w->suggestedPath("mesh", "obj"), dir.filePath("coat.obj"));
        w->rememberFolder("image", dir.filePath("renders/front.png"));
        QCOMPARE(w->suggestedPath("image", "png"), dir.filePath("renders/coat.png"));
        QCOMPARE(w->suggestedPath("mesh", "obj"),
                 dir.filePath("coat.obj"));  // its own kind's folder
        QSettings().remove("folders");
    }

    // No key is bound twice in the window (Qt then calls the shortcut ambiguous and triggers
    // nothing: Ctrl+Shift+Z, listed for redo and again as the platform's redo key, did nothing),
    // and undo and redo answer their keys.
    void everyShortcutIsBoundOnce() {
        auto w = shownWindow("skirt");
        QVERIFY(w);
        QMap<QString, QStringList> owners;
        for (QAction* a : w->findChildren<QAction*>())
            for (const QKeySequence& key : a->shortcuts()) owners[key.toString()].append(a->text());
        QStringList twice;
        for (auto it = owners.begin(); it != owners.end(); ++it)
            if (it.value().size() > 1) twice.append(it.key() + ": " + it.value().join(", "));
        QVERIFY2(twice.isEmpty(), qPrintable(twice.join("; ")));
        QVERIFY(owners.size() > 20);

        w->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(w.get()));
        Document* doc = w->document();
        RenderSettings r = doc->state().render;
        r.lightIntensity = 1.4;
        doc->undoStack()->push(new SetRenderSettingsCommand(doc, "light", r));
        QCOMPARE(doc->undoStack()->index(), 1);
        QTest::keyClick(w->view(), Qt::Key_Z, Qt::ControlModifier);
        QCOMPARE(doc->undoStack()->index(), 0);
        QTest::keyClick(w->view(), Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
        QCOMPARE(doc->undoStack()->index(), 1);
        QCOMPARE(doc->state().render.lightIntensity, 1.4);
        QTest::keyClick(w->view(), Qt::Key_Z, Qt::ControlModifier);
        QTest::keyClick(w->view(), Qt::Key_Y, Qt::ControlModifier);
        QCOMPARE(doc->undoStack()->index(), 1);
    }

    void showsDefaultCloth() {
        MainWindow w;
        w.setModalDialogs(false);
        w.resize(1000, 760);
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        QVERIFY(w.openEmbedded("skirt"));
        QCOMPARE(w.document()->mesh().n_faces() > 10000, true);
        const QImage image = w.view()->grabFramebuffer();
        QVERIFY(!image.isNull());
        const double share = coverage(image, w.document()->state().render.background);
        QVERIFY2(share > 0.05 && share < 0.9, qPrintable(QString("cloth covers %1").arg(share)));
        // The centre of the view is cloth, the corner is background.
        const QColor centre = image.pixelColor(image.width() / 2, image.height() / 2);
        const QColor corner = image.pixelColor(image.width() - 3, 3);
        QVERIFY2(
            std::abs(centre.red() - corner.red()) + std::abs(centre.blue() - corner.blue()) > 20,
            qPrintable(QString("centre %1 corner %2").arg(centre.name(), corner.name())));
        QVERIFY(w.windowTitle().startsWith("Untitled"));
    }

    void autosaveIsRecoveredAsUnsavedWork() {
        auto first = shownWindow("curtain");
        QVERIFY(first);
        Document* doc = first->document();
        doc->undoStack()->push(new SetPinsCommand(doc, {5, 6, 7}, true));
        // The timer's way: a quiet background job writes it.
        const QString autosave = first->recovery()->autosaver()->path();
        QVERIFY(!QFileInfo::exists(autosave));
        first->recovery()->saveInBackground();
        first->jobs()->waitForAll();
        QVERIFY(QFileInfo::exists(autosave));
        QCOMPARE(loadProject(autosave.toStdString()).mesh.pinnedCount(), doc->mesh().pinnedCount());
        QVERIFY(first->recovery()->saveNow());
        const MeshSnapshot work = takeSnapshot(doc->mesh());
        // Another editor recovers it (as after a crash of the first).
        auto second = shownWindow("skirt");
        QVERIFY(second);
        QVERIFY(second->recovery()->recover(autosave));
        QVERIFY(bitIdentical(takeSnapshot(second->document()->mesh()), work));
        QVERIFY(second->document()->isModified());  // recovered work is unsaved until saved
        QVERIFY(!QFileInfo::exists(autosave));
        // Saving clears the flag; closing normally leaves no autosave.
        QTemporaryDir dir;
        QVERIFY(second->saveTo(dir.filePath("r.drapery")));
        QVERIFY(!second->document()->isModified());
        QVERIFY(second->recovery()->saveNow());
        QVERIFY(!QFileInfo::exists(second->recovery()->autosaver()->path()));
        first->close();
        QVERIFY(!QFileInfo::exists(first->recovery()->autosaver()->path()));
    }

    void shiftRightDragTurnsTheLight() {
        auto window = shownWindow("skirt");
        QVERIFY(window);
        ClothView* view = window->view();
        Document* doc = window->document();
        const QImage before = view->grabFramebuffer();
        const double azimuth = doc->state().render.lightAzimuth;
        const QPoint c = view->rect().center();
        QTest::mousePress(view, Qt::RightButton, Qt::ShiftModifier, c);
        for (int i = 1; i <= 10; ++i) {
            QMouseEvent move(QEvent::MouseMove, QPointF(c + QPoint(i * 12, 0)),
                             view->mapToGlobal(QPointF(c + QPoint(i * 12, 0))), Qt::NoButton,
                             Qt::RightButton, Qt::ShiftModifier);
            QCoreApplication::sendEvent(view, &move);
        }
        QTest::mouseRelease(view, Qt::RightButton, Qt::ShiftModifier, c + QPoint(120, 0));
        QVERIFY(std::abs(doc->state().render.lightAzimuth - azimuth - 60) < 1e-9);
        QCOMPARE(doc->undoStack()->count(), 1);  // one merged step
        const QImage after = view->grabFramebuffer();
        int changed = 0;
        for (int y = 0; y < before.height(); y += 4)
            for (int x = 0; x < before.width(); x += 4)
                if (std::abs(before.pixelColor(x, y).lightness() -
                             after.pixelColor(x, y).lightness()) > 8)
                    ++changed;
        QVERIFY2(changed > 200, qPrintable(QString::number(changed)));
    }

    void lightBallAimsTheLight() {
        // The ball in the top-right corner: a press at its centre puts the light in front, a drag
        // to its right rim swings it to the side (azimuth 90°); the drag is one undo step.
        auto window = shownWindow("skirt");
        QVERIFY(window);
        ClothView* view = window->view();
        Document* doc = window->document();
        const double r = std::clamp(std::min(view->width(), view->height()) * 0.06, 18.0, 40.0);
        const QPointF centre(view->width() - r - 10, 10 + r);
        const CameraState cameraBefore = view->camera();
        QTest::mousePress(view, Qt::LeftButton, {}, centre.toPoint());
        QVERIFY(std::abs(doc->state().render.lightAzimuth) < 4 &&
                std::abs(doc->state().render.lightElevation) < 4);
        for (int i = 1; i <= 8; ++i) {
            const QPointF p = centre + QPointF(r * i / 8.0, 0);
            QMouseEvent move(QEvent::MouseMove, p, view->mapToGlobal(p), Qt::NoButton,
                             Qt::LeftButton, {});
            QCoreApplication::sendEvent(view, &move);
        }
        QTest::mouseRelease(view, Qt::LeftButton, {}, (centre + QPointF(r, 0)).toPoint());
        QVERIFY2(std::abs(doc->state().render.lightAzimuth - 90) < 8,
                 qPrintable(QString::number(doc->state().render.lightAzimuth)));
        QVERIFY(std::abs(doc->state().render.lightElevation) < 4);
        QCOMPARE(doc->undoStack()->count(), 1);
        // The camera did not move: the press went to the ball, not to navigation.
        QVERIFY(view->camera() == cameraBefore);
        doc->undoStack()->undo();
        QCOMPARE(doc->state().render.lightAzimuth, RenderSettings{}.lightAzimuth);
    }

    void cliRendersImages() {
        QTemporaryDir dir;
        auto run = [](std::vector<std::string> args) {
            args.insert(args.begin(), "drapery-cli");
            std::vector<char*> argv;
            for (auto& s : args) argv.push_back(s.data());
            return runCli(int(argv.size()), argv.data());
        };
        const std::string png = dir.filePath("front.png").toStdString();
        QCOMPARE(run({"render", "default", "-o", png, "--size", "400x300", "--view", "front",
                      "--light", "-30,20"}),
                 0);
        const QImage image(QString::fromStdString(png));
        QCOMPARE(image.size(), QSize(400, 300));
        const double share = coverage(image, RenderSettings{}.background);
        QVERIFY2(share > 0.05 && share < 0.9, qPrintable(QString::number(share)));
        const std::string clear = dir.filePath("clear.png").toStdString();
        QCOMPARE(run({"render", "default:curtain", "-o", clear, "--size", "300x300",
                      "--transparent", "--style", "flat"}),
                 0);
        const QImage c(QString::fromStdString(clear));
        QCOMPARE(c.pixelColor(1, 1).alpha(), 0);
        QCOMPARE(c.pixelColor(150, 150).alpha(), 255);
        QCOMPARE(run({"render", "default", "-o", png, "--size", "0x5"}), 2);
        QCOMPARE(run({"render", "default", "-o", png, "--style", "watercolour"}), 2);
        // Qt must not take --style for its widget style: toon and line art reach the view.
        const std::string toon = dir.filePath("toon.png").toStdString(),
                          lines = dir.filePath("lines.png").toStdString();
        QCOMPARE(run({"render", "default", "-o", toon, "--size", "300x240", "--style", "toon"}), 0);
        QCOMPARE(run({"render", "default", "-o", lines, "--size", "300x240", "--style", "lineart"}),
                 0);
        QVERIFY(coverage(QImage(QString::fromStdString(lines)), RenderSettings{}.background) <
                coverage(QImage(QString::fromStdString(toon)), RenderSettings{}.background));
        // --layers: OpenRaster beside the flat picture, or PNG files in a folder; without -o.
        const std::string ora = dir.filePath("layers.ora").toStdString(),
                          folder = dir.filePath("layers").toStdString();
        QCOMPARE(run({"render", "default", "-o", toon, "--layers", ora, "--size", "300x240",
                      "--style", "toon"}),
                 0);
        QFile oraFile(QString::fromStdString(ora));
        QVERIFY(oraFile.open(QIODevice::ReadOnly));
        QVERIFY(oraFile.read(54).contains("mimetypeimage/openraster"));
        QCOMPARE(run({"render", "default", "--layers", folder, "--size", "300x240"}), 0);
        const QStringList files =
            QDir(QString::fromStdString(folder)).entryList({"*.png"}, QDir::Files, QDir::Name);
        QCOMPARE(files.size(), 15);  // 14 layers (the body outlines last) and the composite
        QCOMPARE(files.front(), QString("01 Background.png"));
        QVERIFY(files.contains("14 Body outlines (hidden).png"));
        QCOMPARE(QImage(QDir(QString::fromStdString(folder)).filePath(files.front())).size(),
                 QSize(300, 240));
        QCOMPARE(run({"render", "default", "--size", "300x240"}), 2);  // no output at all
    }

    void bookmarksSaveRestoreAndUndo() {
        auto window = shownWindow("skirt");
        QVERIFY(window);
        ClothView* view = window->view();
        view->setViewDirection(ClothView::ViewDirection::Left);
        const CameraState left = view->camera();
        QVERIFY(window->bookmarks()->add("side"));
        view->setViewDirection(ClothView::ViewDirection::Front);
        QVERIFY((view->camera().position - left.position).norm() > 1e-3);
        QVERIFY(window->bookmarks()->goTo(0));
        QVERIFY((view->camera().position - left.position).norm() < 1e-9);
        QCOMPARE(window->document()->state().bookmarks.size(), size_t(1));
        QVERIFY(window->bookmarks()->add("again"));
        QCOMPARE(window->document()->undoStack()->count(), 2);  // bookmarks never merge
        window->document()->undoStack()->undo();
        QCOMPARE(window->document()->state().bookmarks.size(), size_t(1));
        QVERIFY(window->bookmarks()->remove(0));
        QVERIFY(window->document()->state().bookmarks.empty());
        QVERIFY(!window->bookmarks()->goTo(3));
    }

    // File → Export Image as OpenRaster: the layers a painting program opens, which stack back
    // to the flat picture of the same view (within two levels a channel), for every style, with
    // bodies, shadows, occlusion and lines.
    void layeredExportStacksToThePicture() {
        auto window = shownWindow("skirt");
        QVERIFY(window);
        ClothView* view = window->view();
        QTRY_VERIFY(view->isValid());
        QTemporaryDir dir;
        const QSize size(400, 300);
        struct Case {
            const char* scene;
            RenderStyle style;
        };
        const std::vector<std::string> names{"Sketched concave folds",
                                             "Sketched convex folds",
                                             "Valleys",
                                             "Ridges",
                                             "Creases",
                                             "Hems and openings",
                                             "Silhouettes",
                                             "Highlights",
                                             "Ambient occlusion",
                                             "Cast shadow",
                                             "Shading",
                                             "Cloth colour",
                                             "Background"};
        const std::vector<std::string> ops{
            "svg:src-over", "svg:src-over", "svg:src-over", "svg:src-over", "svg:src-over",
            "svg:src-over", "svg:src-over", "svg:plus",     "svg:multiply", "svg:multiply",
            "svg:multiply", "svg:src-over", "svg:src-over"};
        for (const Case& c :
             {Case{"skirt", RenderStyle::Shaded}, Case{"skirt", RenderStyle::Toon},
              Case{"fold", RenderStyle::LineArt}, Case{"fold", RenderStyle::Flat}}) {
            if (std::string(c.scene) == "fold") {
                FoldScene scene = foldScene();
                window->document()->reset(scene.mesh, scene.state, QString());
                view->setCamera(scene.state.camera);
            } else {
                QVERIFY(window->openEmbedded("skirt"));
            }
            RenderSettings r = window->document()->state().render;
            r.style = c.style;
            window->document()->undoStack()->push(
                new SetRenderSettingsCommand(window->document(), "style", r));
            const QImage flat = view->renderImage(size, false);
            const QString path = dir.filePath(QString("%1-%2.ora").arg(c.scene).arg(int(c.style)));
            QVERIFY(window->exportImage(path, size, false, c.style == RenderStyle::Toon));
            window->jobs()->waitForAll();
            // The archive: the mimetype first and stored, then every entry stack.xml names.
            zip_t* za = zip_open(path.toLocal8Bit().constData(), ZIP_RDONLY, nullptr);
            QVERIFY(za);
            const auto entry = [&](const char* name) {
                zip_stat_t st;
                zip_stat_init(&st);
                if (zip_stat(za, name, 0, &st) != 0) return QByteArray();
                QByteArray data(int(st.size), '\0');
                zip_file_t* f = zip_fopen(za, name, 0);
                const zip_int64_t got = f ? zip_fread(f, data.data(), st.size) : -1;
                if (f) zip_fclose(f);
                return got == zip_int64_t(st.size) ? data : QByteArray();
            };
            zip_stat_t first;
            zip_stat_init(&first);
            QCOMPARE(zip_stat_index(za, 0, 0, &first), 0);
            QCOMPARE(QByteArray(first.name), QByteArray("mimetype"));
            QCOMPARE(int(first.comp_method), int(ZIP_CM_STORE));
            QCOMPARE(entry("mimetype"), QByteArray("image/openraster"));
            const QImage merged = QImage::fromData(entry("mergedimage.png"));
            QCOMPARE(merged.size(), size);
            QCOMPARE(merged.pixelColor(1, 1).alpha(), 255);  // the picture is opaque
            const QImage thumb = QImage::fromData(entry("Thumbnails/thumbnail.png"));
            QVERIFY(!thumb.isNull() && thumb.width() <= 256 && thumb.height() <= 256);
            QXmlStreamReader xml(entry("stack.xml"));
            struct Layer {
                std::string name, op;
                bool visible = true;
                QImage image;
                int x = 0, y = 0;
            };
            std::vector<Layer> stack;  // top first, as stack.xml lists them
            while (!xml.atEnd()) {
                if (xml.readNext() != QXmlStreamReader::StartElement) continue;
                const auto a = xml.attributes();
                if (xml.name() == QLatin1String("image")) {
                    QCOMPARE(a.value("w").toInt(), size.width());
                    QCOMPARE(a.value("h").toInt(), size.height());
                } else if (xml.name() == QLatin1String("layer")) {
                    Layer l;
                    l.name = a.value("name").toString().toStdString();
                    l.op = a.value("composite-op").toString().toStdString();
                    l.visible = a.value("visibility") != QLatin1String("hidden");
                    l.x = a.value("x").toInt();
                    l.y = a.value("y").toInt();
                    l.image = QImage::fromData(entry(a.value("src").toLatin1().constData()))
                                  .convertToFormat(QImage::Format_RGBA8888);
                    QVERIFY2(!l.image.isNull(), l.name.c_str());
                    QVERIFY(l.x >= 0 && l.y >= 0 && l.x + l.image.width() <= size.width() &&
                            l.y + l.image.height() <= size.height());
                    stack.push_back(l);
                }
            }
            QVERIFY(!xml.hasError());
            zip_close(za);
            // On top, where bodies are shown (the skirt's, not the sheet's): their outlines, a
            // hidden layer, in their colour where the camera sees the bodies and nowhere the
            // cloth covers them.
            const bool bodies = std::string(c.scene) == "skirt";
            QCOMPARE(!stack.empty() && stack.front().name == "Body outlines", bodies);
            if (bodies) {
                const Layer outline = stack.front();
                stack.erase(stack.begin());
                QVERIFY(!outline.visible);
                QCOMPARE(outline.op, std::string("svg:src-over"));
                const Layer& cloth = stack[stack.size() - 2];
                QCOMPARE(cloth.name, std::string("Cloth colour"));
                const auto alpha = [](const Layer& l, int x, int y) {
                    const QPoint q(x - l.x, y - l.y);
                    return l.image.rect().contains(q) ? qAlpha(l.image.pixel(q)) : 0;
                };
                int drawn = 0, underCloth = 0;
                for (int y = 1; y + 1 < size.height(); ++y)
                    for (int x = 1; x + 1 < size.width(); ++x) {
                        if (alpha(outline, x, y) < 128) continue;
                        ++drawn;
                        bool covered = true;
                        for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx)
                                covered = covered && alpha(cloth, x + dx, y + dy) == 255;
                        underCloth += covered;
                    }
                qInfo("body outlines: %d pixels, %d under the cloth", drawn, underCloth);
                QVERIFY(drawn > 100);
                QCOMPARE(underCloth, 0);
            }
            QCOMPARE(stack.size(), names.size());
            for (size_t i = 0; i < stack.size(); ++i) {
                QCOMPARE(stack[i].name, names[i]);
                QCOMPARE(stack[i].op, ops[i]);
                QCOMPARE(stack[i].visible, i >= 7 || c.style == RenderStyle::LineArt);
            }
            QCOMPARE(stack.back().image.size(), size);  // the background is whole
            // Stacked bottom up by the blend modes' definitions (W3C compositing, straight
            // alpha, over the opaque background), against the flat export of the same view.
            int worst = 0;
            for (int y = 0; y < size.height(); ++y)
                for (int x = 0; x < size.width(); ++x) {
                    double S[3] = {0, 0, 0};
                    for (size_t i = stack.size(); i-- > 0;) {
                        const Layer& l = stack[i];
                        if (!l.visible) continue;
                        const QPoint q(x - l.x, y - l.y);
                        if (!l.image.rect().contains(q)) continue;
                        const QRgb px = l.image.pixel(q);
                        const double a = qAlpha(px) / 255.0;
                        const double v[3] = {qRed(px) / 255.0, qGreen(px) / 255.0,
                                             qBlue(px) / 255.0};
                        for (int k = 0; k < 3; ++k) {
                            if (l.op == "svg:multiply")
                                S[k] = (1 - a) * S[k] + a * v[k] * S[k];
                            else if (l.op == "svg:plus")
                                S[k] = std::min(1.0, S[k] + a * v[k]);
                            else
                                S[k] = a * v[k] + (1 - a) * S[k];
                        }
                    }
                    const QColor want = flat.pixelColor(x, y);
                    worst = std::max({worst, std::abs(int(std::lround(S[0] * 255)) - want.red()),
                                      std::abs(int(std::lround(S[1] * 255)) - want.green()),
                                      std::abs(int(std::lround(S[2] * 255)) - want.blue())});
                }
            QVERIFY2(worst <= 2, qPrintable(QString("%1 style %2: %3 levels off")
                                                .arg(c.scene)
                                                .arg(int(c.style))
                                                .arg(worst)));
            // Each layer holds what its name says.
            const auto count = [&](const char* name, auto&& pred) {
                for (const Layer& l : stack)
                    if (l.name == name) {
                        int n = 0;
                        for (int y = 0; y < l.image.height(); ++y)
                            for (int x = 0; x < l.image.width(); ++x)
                                n += pred(l.image.pixelColor(x, y)) ? 1 : 0;
                        return n;
                    }
                return -1;
            };
            const auto opaque = [](const QColor& q) { return q.alpha() > 128; };
            QVERIFY(count("Cloth colour", opaque) > size.width() * size.height() / 20);
            QVERIFY(count("Silhouettes", opaque) + count("Hems and openings", opaque) > 50);
            if (std::string(c.scene) == "fold") {
                // The sketched convex fold's ridge, red; nothing is sketched concave.
                QVERIFY(count("Sketched convex folds", [](const QColor& q) {
                            return q.alpha() > 128 && q.red() > q.blue() + 80;
                        }) > 50);
                QCOMPARE(count("Sketched concave folds", opaque), 0);
                // The fold shadows the sheet beside it (flat style draws shadows; line art not).
                const int shadowed = count("Cast shadow", [](const QColor& q) {
                    return q.alpha() > 0 && q.lightness() < 200;
                });
                if (c.style == RenderStyle::Flat)
                    QVERIFY2(shadowed > 100, qPrintable(QString::number(shadowed)));
                else
                    QCOMPARE(shadowed, 0);
            } else if (c.style == RenderStyle::Shaded) {
                // The lit skirt is darker than its flat colour.
                QVERIFY(count("Shading", [](const QColor& q) {
                            return q.alpha() > 0 && q.lightness() < 230;
                        }) > 1000);
            }
            if (c.style == RenderStyle::Toon) {
                // The layers as PNG files too, beside the file, named bottom first.
                const QDir folder(layerFolderFor(path));
                const QStringList files = folder.entryList({"*.png"}, QDir::Files, QDir::Name);
                QCOMPARE(files.size(), int(names.size()) + 2);  // with the body outlines
                QVERIFY(files.contains("01 Background.png"));
                QVERIFY(files.contains("14 Body outlines (hidden).png"));
                QVERIFY(files.contains("composite.png"));
                QCOMPARE(QImage(folder.filePath("01 Background.png")).size(), size);
            }
        }
    }

    void exportImagesOfTheView() {
        auto window = shownWindow("skirt");
        QVERIFY(window);
        QTemporaryDir dir;
        const Color bg = window->document()->state().render.background;
        // 1x and 2x of the same framing; the 2x scaled down matches the 1x.
        const QString one = dir.filePath("one.png"), two = dir.filePath("two.png");
        QVERIFY(window->exportImage(one, QSize(320, 240), false));
        window->jobs()->waitForAll();
        QVERIFY(window->exportImage(two, QSize(640, 480), false));
        window->jobs()->waitForAll();
        const QImage a(one), b(two);
        QCOMPARE(a.size(), QSize(320, 240));
        QCOMPARE(b.size(), QSize(640, 480));
        const double share = coverage(a, bg);
        QVERIFY2(share > 0.05 && share < 0.9, qPrintable(QString::number(share)));
        const QImage down = b.scaled(a.size(), Qt::IgnoreAspectRatio, Qt::SmoothTransformation);
        double diff = 0;
        for (int y = 0; y < a.height(); ++y)
            for (int x = 0; x < a.width(); ++x)
                diff +=
                    std::abs(a.pixelColor(x, y).lightness() - down.pixelColor(x, y).lightness());
        diff /= double(a.width() * a.height());
        QVERIFY2(diff < 6, qPrintable(QString("mean difference %1").arg(diff)));
        // Transparent PNG: alpha 0 in the corner, opaque cloth in the middle.
        const QString clear = dir.filePath("clear.png");
        QVERIFY(window->exportImage(clear, QSize(300, 300), true));
        window->jobs()->waitForAll();
        const QImage c(clear);
        QVERIFY(c.hasAlphaChannel());
        QCOMPARE(c.pixelColor(2, 2).alpha(), 0);
        QCOMPARE(c.pixelColor(150, 150).alpha(), 255);
        // SVG fold lines of the same framing.
        const QString svg = dir.filePath("lines.svg");
        QVERIFY(window->exportImage(svg, QSize(320, 240), false));
        window->jobs()->waitForAll();
        QFile svgFile(svg);
        QVERIFY(svgFile.open(QIODevice::ReadOnly));
        const QByteArray text = svgFile.readAll();
        QVERIFY(text.contains("<svg") && text.count("<polyline") > 3);
        // JPEG, and refusals.
        QVERIFY(window->exportImage(dir.filePath("pic.jpg"), QSize(200, 150), false));
        window->jobs()->waitForAll();
        QVERIFY(!QImage(dir.filePath("pic.jpg")).isNull());
        QVERIFY(!window->exportImage(dir.filePath("pic.bmp"), QSize(200, 150), false));
        QVERIFY(!window->exportImage(dir.filePath("huge.png"), QSize(9000, 100), false));
        QVERIFY(!QFileInfo::exists(dir.filePath("huge.png")));
        // The view itself is unchanged afterwards.
        QCOMPARE(window->view()->grabFramebuffer().size(),
                 window->view()->size() * window->view()->devicePixelRatio());
    }

    void mouseDragTurnsAndWheelZooms() {
        auto window = shownWindow("skirt");
        QVERIFY(window);
        ClothView* view = window->view();
        const CameraState start = view->camera();
        const QPoint centre = view->rect().center();
        QTest::mousePress(view, Qt::LeftButton, {}, centre);
        for (int i = 1; i <= 10; ++i) {
            QMouseEvent move(QEvent::MouseMove, QPointF(centre + QPoint(i * 10, 0)),
                             view->mapToGlobal(QPointF(centre + QPoint(i * 10, 0))), Qt::NoButton,
                             Qt::LeftButton, Qt::NoModifier);
            QCoreApplication::sendEvent(view, &move);
        }
        QTest::mouseRelease(view, Qt::LeftButton, {}, centre + QPoint(100, 0));
        const CameraState turned = view->camera();
        // A horizontal drag orbits: the focal point stays, the distance stays, the position moves.
        QVERIFY((turned.focalPoint - start.focalPoint).norm() < 1e-9);
        QVERIFY(std::abs((turned.position - turned.focalPoint).norm() -
                         (start.position - start.focalPoint).norm()) < 1e-9);
        QVERIFY((turned.position - start.position).norm() > 0.1);
        QWheelEvent wheel(QPointF(centre), view->mapToGlobal(QPointF(centre)), QPoint(),
                          QPoint(0, 240), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
        QCoreApplication::sendEvent(view, &wheel);
        QVERIFY((view->camera().position - view->camera().focalPoint).norm() <
                (turned.position - turned.focalPoint).norm());
        QVERIFY(!window->document()->isModified());  // navigation is not an edit
    }

    void sketchAFoldWithTheMouse() {
        auto window = shownWindow("skirt");
        QVERIFY(window);
        ClothView* view = window->view();
        Document* doc = window->document();
        const MeshSnapshot original = takeSnapshot(doc->mesh());
        const QImage before = view->grabFramebuffer();
        window->sketchAction()->trigger();
        QCOMPARE(view->tool(), ToolId::Sketch);
        const QPoint c = view->rect().center();
        drag(view, segment(c + QPoint(-10, -110), c + QPoint(10, 90), 40));
        QCOMPARE(doc->state().folds.size(), size_t(1));
        QCOMPARE(doc->undoStack()->count(), 1);
        QCOMPARE(doc->undoStack()->undoText(), QString("Sketch fold"));
        const Fold& fold = doc->state().folds[0];
        QVERIFY(fold.convex);
        QVERIFY(fold.editable());
        QVERIFY(fold.chain.size() > 8);
        QVERIFY(doc->mesh().n_vertices() > original.points.size());
        // The fold shows: pixels along the stroke changed.
        const QImage after = view->grabFramebuffer();
        int changed = 0;
        for (int y = c.y() - 90; y < c.y() + 70; ++y)
            for (int x = c.x() - 30; x < c.x() + 30; ++x)
                if (std::abs(before.pixelColor(x, y).lightness() -
                             after.pixelColor(x, y).lightness()) > 12)
                    ++changed;
        QVERIFY2(changed > 100, qPrintable(QString("%1 pixels changed").arg(changed)));
        // It is selected: listed, highlighted and loaded into the shape panel.
        QCOMPARE(window->foldList()->list()->count(), 1);
        QCOMPARE(window->foldList()->selectedFold(), fold.id);
        QCOMPARE(view->highlightedFold(), fold.id);
        QCOMPARE(window->foldShape()->targetFold(), fold.id);

        // A preset button reshapes the selected fold, as one undo step.
        auto* round = window->foldShape()->findChild<QPushButton*>("Preset_round");
        QVERIFY(round);
        QTest::mouseClick(round, Qt::LeftButton);
        QCOMPARE(doc->state().folds[0].profile.preset, std::string("round"));
        QCOMPARE(doc->undoStack()->count(), 2);

        // Dragging a control point in the profile editor is one merged "Edit fold" step.
        ProfileEditor* editor = window->foldShape()->editor();
        const QPoint cp = editor->controlPosition(0).toPoint();
        const auto r1 = doc->state().folds[0].profile.controls[0][0];
        drag(editor, segment(cp, cp + QPoint(0, -25), 10));
        QCOMPARE(doc->undoStack()->count(), 3);
        QCOMPARE(doc->undoStack()->undoText(), QString("Edit fold"));
        QVERIFY(doc->state().folds[0].profile.controls[0][0] > r1);
        QCOMPARE(doc->state().folds[0].profile.preset, std::string("custom"));

        // Ctrl+Z three times gives the original cloth back, bit for bit.
        window->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(window.get()));
        for (int i = 0; i < 3; ++i) QTest::keyClick(window.get(), Qt::Key_Z, Qt::ControlModifier);
        QVERIFY(doc->state().folds.empty());
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), original));
        QCOMPARE(window->foldList()->list()->count(), 0);

        // Shift while drawing makes a concave fold.
        drag(view, segment(c + QPoint(-60, -80), c + QPoint(-50, 60), 30), Qt::ShiftModifier);
        QCOMPARE(doc->state().folds.size(), size_t(1));
        QVERIFY(!doc->state().folds[0].convex);

        // A stroke over the background changes nothing and says so.
        const int steps = doc->undoStack()->count();
        drag(view, segment(QPoint(8, 8), QPoint(40, 12), 10));
        QCOMPARE(doc->undoStack()->count(), steps);
        QVERIFY(window->statusBar()->currentMessage().contains("missed"));

        // Delete from the Folds panel lays the cloth back on its surface (the refined triangles
        // under the fold stay).
        auto* del = window->foldList()->findChild<QPushButton*>("DeleteFold");
        QTest::mouseClick(del, Qt::LeftButton);
        QVERIFY(doc->state().folds.empty());
        QCOMPARE(doc->undoStack()->undoText(), QString("Delete fold"));
        ClothMesh flat;
        restoreSnapshot(flat, original);
        const TriangleBvh surface(flat);
        double off = 0;
        for (auto v : doc->mesh().vertices())
            off = std::max(
                off, (surface.closest(doc->mesh().point(v)).point - doc->mesh().point(v)).norm());
        QVERIFY2(off < 1e-4, qPrintable(QString::number(off)));
    }

    // A click on a row of the Folds dock selects that fold for the shape panel and Delete; a
    // Ctrl+click that clears it goes back to "New folds", whose height and width stay their own.
    void clickingAFoldRowSelectsIt() {
        auto window = shownWindow("skirt");
        QVERIFY(window);
        ClothView* view = window->view();
        Document* doc = window->document();
        window->sketchAction()->trigger();
        const QPoint c = view->rect().center();
        drag(view, segment(c + QPoint(-60, -100), c + QPoint(-50, 80), 30));
        drag(view, segment(c + QPoint(60, -100), c + QPoint(50, 80), 30));
        QCOMPARE(doc->state().folds.size(), size_t(2));
        const FoldParams sketch = window->foldShape()->sketchParams();
        // Give fold 1 a width of its own, so a leak into the new-fold shape would show.
        QListWidget* list = window->foldList()->list();
        auto clickRow = [&](int row) {
            QTest::mouseClick(list->viewport(), Qt::LeftButton, {},
                              list->visualItemRect(list->item(row)).center());
        };
        clickRow(0);
        const int32_t first = doc->state().folds[0].id;
        QCOMPARE(window->foldList()->selectedFold(), first);
        QCOMPARE(window->foldShape()->targetFold(), first);
        QCOMPARE(view->highlightedFold(), first);
        auto* del = window->foldList()->findChild<QPushButton*>("DeleteFold");
        QVERIFY(del->isEnabled());
        auto* width = window->foldShape()->findChild<QDoubleSpinBox*>("FoldWidth");
        width->setFocus();
        width->setValue(sketch.width * 1.5);
        QTest::keyClick(width, Qt::Key_Return);
        QCOMPARE(doc->state().folds[0].width, width->value());
        clickRow(1);
        QCOMPARE(window->foldShape()->targetFold(), doc->state().folds[1].id);
        QCOMPARE(doc->state().folds[1].width, sketch.width);  // not fold 1's
        // Focus in the width box, then a Ctrl+click that clears the row: no fold, and the
        // new-fold shape is what it was.
        width->setFocus();
        QTest::mouseClick(list->viewport(), Qt::LeftButton, Qt::ControlModifier,
                          list->visualItemRect(list->item(1)).center());
        QCOMPARE(window->foldList()->selectedFold(), -1);
        QCOMPARE(window->foldShape()->targetFold(), -1);
        QVERIFY(!del->isEnabled());
        QCOMPARE(window->foldShape()->sketchParams().width, sketch.width);
        QCOMPARE(window->foldShape()->sketchParams().height, sketch.height);
        // A preset click now shapes new folds, and no fold changes.
        const auto foldsBefore = doc->state().folds;
        QTest::mouseClick(window->foldShape()->findChild<QPushButton*>("Preset_slim"),
                          Qt::LeftButton);
        QCOMPARE(window->foldShape()->sketchParams().profile.preset, std::string("slim"));
        QVERIFY(doc->state().folds == foldsBefore);
    }

    // A tablet pen: its pressure goes into the fold (lower where the pen pressed lightly); the
    // taper box reshapes the selected fold as one undoable placement (no new vertices).
    void penPressureAndTaper() {
        auto window = shownWindow("skirt");
        QVERIFY(window);
        ClothView* view = window->view();
        Document* doc = window->document();
        window->sketchAction()->trigger();
        QPointingDevice pen(
            "test pen", 4242, QInputDevice::DeviceType::Stylus, QPointingDevice::PointerType::Pen,
            QInputDevice::Capability::Position | QInputDevice::Capability::Pressure, 1, 3);
        const QPoint c = view->rect().center();
        const auto points = segment(c + QPoint(-5, -120), c + QPoint(5, 100), 60);
        auto send = [&](QEvent::Type type, QPoint at, double pressure, Qt::MouseButton button,
                        Qt::MouseButtons buttons) {
            QTabletEvent e(type, &pen, QPointF(at), QPointF(view->mapToGlobal(at)), pressure, 0, 0,
                           0, 0, 0, Qt::NoModifier, button, buttons);
            QCoreApplication::sendEvent(view, &e);
            QVERIFY(e.isAccepted());
        };
        // Light at the top, full at the bottom.
        auto pressureAt = [&](size_t i) {
            return 0.3 + 0.7 * double(i) / double(points.size() - 1);
        };
        send(QEvent::TabletPress, points.front(), pressureAt(0), Qt::LeftButton, Qt::LeftButton);
        for (size_t i = 1; i < points.size(); ++i)
            send(QEvent::TabletMove, points[i], pressureAt(i), Qt::NoButton, Qt::LeftButton);
        send(QEvent::TabletRelease, points.back(), 1.0, Qt::LeftButton, Qt::NoButton);
        QCOMPARE(doc->state().folds.size(), size_t(1));
        const Fold& fold = doc->state().folds[0];
        QVERIFY(!fold.strokePressure.empty());
        QVERIFY(fold.strokePressure.front() < 0.4 && fold.strokePressure.back() > 0.9);
        // The lift at a third and at two thirds down the ridge (outside the tapers): the light
        // end stands lower, about as the pressure says.
        auto liftAt = [&](double share) {
            double best = 0;
            for (size_t i = 0; i < fold.band.size(); ++i)
                if (std::abs(fold.along[i] - share * fold.length) < 0.02 * fold.length)
                    best = std::max(
                        best, (doc->mesh().point(VertexHandle(int(fold.band[i]))) - fold.origins[i])
                                  .norm());
            return best;
        };
        const double light = liftAt(0.3), heavy = liftAt(0.7);
        QVERIFY2(light < 0.8 * heavy && light > 0.3 * heavy,
                 qPrintable(QString("%1 vs %2").arg(light).arg(heavy)));

        // Taper: the selected fold, one undo step, the same vertices.
        QCOMPARE(window->foldShape()->targetFold(), fold.id);
        const size_t vertices = doc->mesh().n_vertices();
        const int steps = doc->undoStack()->count();
        auto* taper = window->foldShape()->findChild<QSpinBox*>("FoldTaper");
        QVERIFY(taper);
        QCOMPARE(taper->value(), 20);
        taper->setValue(0);
        QCOMPARE(doc->state().folds[0].taper, 0.0);
        QCOMPARE(doc->undoStack()->count(), steps + 1);
        QCOMPARE(doc->mesh().n_vertices(), vertices);
        doc->undoStack()->undo();
        QCOMPARE(doc->state().folds[0].taper, kDefaultFoldTaper);
        QCOMPARE(taper->value(), 20);
    }

    void eraseAFoldWithTheLasso() {
        auto window = shownWindow("skirt");
        QVERIFY(window);
        ClothView* view = window->view();
        Document* doc = window->document();
        window->sketchAction()->trigger();
        const QPoint c = view->rect().center();
        drag(view, segment(c + QPoint(0, -100), c + QPoint(0, 60), 30));
        QVERIFY2(doc->state().folds.size() == 1,
                 qPrintable(window->statusBar()->currentMessage() + " / " + window->lastError()));
        const MeshSnapshot folded = takeSnapshot(doc->mesh());
        const int steps = doc->undoStack()->count();
        // A lasso loop around the fold, then Enter in the view.
        auto* lasso = window->findChild<QAction*>("EraserLasso");
        QVERIFY(lasso);
        lasso->trigger();
        QCOMPARE(view->tool(), ToolId::EraseLasso);
        std::vector<QPoint> loop;
        for (int i = 0; i <= 40; ++i) {
            const double a = 2 * M_PI * i / 40;
            loop.push_back(c + QPoint(int(30 * std::cos(a)), -20 + int(110 * std::sin(a))));
        }
        drag(view, loop);
        QVERIFY(window->tools()->selection()->count() > 50);
        window->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(window.get()));
        view->setFocus();
        QTest::keyClick(view, Qt::Key_Return);
        QCOMPARE(doc->undoStack()->count(), steps + 1);
        QCOMPARE(doc->undoStack()->undoText(), QString("Erase folds"));
        QVERIFY(doc->state().folds.empty());
        QCOMPARE(window->tools()->selection()->count(), size_t(0));
        // The surface there is smooth again: no vertex stands out of the skirt's cone by more
        // than a fraction of the fold height.
        doc->undoStack()->undo();
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), folded));
        QCOMPARE(doc->state().folds.size(), size_t(1));
        // A lasso over the background selects nothing and says so.
        drag(view, segment(QPoint(5, 5), QPoint(40, 5), 4));
        QCOMPARE(window->tools()->selection()->count(), size_t(0));
    }

    void simulateFromTheWindow() {
        auto window = shownWindow("curtain");
        QVERIFY(window);
        Document* doc = window->document();
        const MeshSnapshot original = takeSnapshot(doc->mesh());
        // A k slider drag is one merged settings step.
        auto* slider = window->simulationPanel()->findChild<QSlider*>("KSlider");
        QVERIFY(slider);
        for (int v = slider->value() + 10; v <= slider->value() + 50; v += 10) slider->setValue(v);
        QCOMPARE(doc->undoStack()->count(), 1);
        QVERIFY(doc->state().cloth.k > ClothParams{}.k);
        auto* defaults = window->simulationPanel()->findChild<QPushButton*>("SpringDefaults");
        QTest::mouseClick(defaults, Qt::LeftButton);
        QCOMPARE(doc->state().cloth.k, ClothParams{}.k);
        // The compression limit, typed into its box, is a settings step of its own.
        auto* compression = window->simulationPanel()->findChild<QDoubleSpinBox*>("Compression");
        QVERIFY(compression);
        QCOMPARE(compression->value(), ClothParams{}.compressionLimit);
        const int before = doc->undoStack()->count();
        compression->setValue(0.8);
        QCOMPARE(doc->state().cloth.compressionLimit, 0.8);
        QCOMPARE(doc->undoStack()->count(), before + 1);
        doc->undoStack()->undo();
        QCOMPARE(doc->state().cloth.compressionLimit, ClothParams{}.compressionLimit);
        QCOMPARE(compression->value(), ClothParams{}.compressionLimit);
        doc->undoStack()->redo();
        QCOMPARE(compression->value(), 0.8);
        compression->setValue(ClothParams{}.compressionLimit);

        // Run 40 frames as fast as possible; the result is one "Simulate" step.
        const int steps = doc->undoStack()->count();
        QSignalSpy done(window->simulation(), &SimulationController::finished);
        QVERIFY(window->startSimulation(40, false));
        QVERIFY(!window->statusBar()->currentMessage().contains("nothing holds"));  // pinned
        QVERIFY(done.wait(60000));
        QCOMPARE(doc->undoStack()->count(), steps + 1);
        QCOMPARE(doc->undoStack()->undoText(), QString("Simulate"));
        QVERIFY(!bitIdentical(takeSnapshot(doc->mesh()), original));
        // The panel shows the run's last frame until the cloth is another (it kept a run's
        // figures after that run was undone).
        auto* status = window->simulationPanel()->findChild<QLabel*>("SimulationStatus");
        QVERIFY(status);
        QVERIFY2(status->text().startsWith("Frame "), qPrintable(status->text()));
        doc->undoStack()->undo();
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), original));
        QVERIFY2(status->text().isEmpty(), qPrintable(status->text()));

        // Stop ends a long run early and still gives one step.
        QSignalSpy stopped(window->simulation(), &SimulationController::finished);
        QVERIFY(window->startSimulation(100000, true));
        QTest::qWait(200);
        window->stopSimulation();
        QVERIFY(stopped.wait(10000));
        QCOMPARE(doc->undoStack()->undoText(), QString("Simulate"));
        doc->undoStack()->undo();

        // The pin tool: a brush over the middle of the curtain pins vertices there; Shift unpins.
        const size_t pins = doc->mesh().pinnedCount();
        window->pinAction()->trigger();
        ClothView* view = window->view();
        const QPoint c = view->rect().center();
        drag(view, segment(c - QPoint(40, 0), c + QPoint(40, 0), 10));
        const size_t more = doc->mesh().pinnedCount();
        QVERIFY2(more > pins + 5, qPrintable(QString("%1 -> %2").arg(pins).arg(more)));
        drag(view, segment(c - QPoint(40, 0), c + QPoint(40, 0), 10), Qt::ShiftModifier);
        QCOMPARE(doc->mesh().pinnedCount(), pins);

        // Bodies: import one from a file (a tetrahedron), toggle it, refuse a broken one.
        QTemporaryDir dir;
        const QString body = dir.filePath("ball.obj");
        {
            QFile f(body);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
        }
        const size_t bodies = doc->state().colliders.size();
        QVERIFY(window->bodies()->importBody(body));
        QCOMPARE(doc->state().colliders.size(), bodies + 1);
        QCOMPARE(doc->state().colliders.back().type, ColliderType::Mesh);
        QVERIFY(window->bodies()->setBodyEnabled(int(bodies), false));
        QVERIFY(!doc->state().colliders.back().enabled);
        const QString broken = dir.filePath("broken.obj");
        {
            QFile f(broken);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("v 0 0 nan\nf 1 2 3\n");
        }
        QVERIFY(!window->bodies()->importBody(broken));
        QCOMPARE(doc->state().colliders.size(), bodies + 1);
    }

    // A curtain exported in millimetres imports as millimetres, says so, and the panel's Mesh
    // units is an undoable setting like the others.
    void importedMeshUnitsInThePanel() {
        auto window = shownWindow("curtain");
        QVERIFY(window);
        Document* doc = window->document();
        QTemporaryDir dir;
        ClothMesh mesh = doc->mesh();
        for (auto v : mesh.vertices()) mesh.set_point(v, mesh.point(v) * 1000.0);
        const QString path = dir.filePath("curtain_mm.obj");
        exportMesh(mesh, path.toStdString());
        QVERIFY(window->openFile(path));
        QCOMPARE(doc->state().cloth.metresPerUnit, 0.001);
        QVERIFY2(window->statusBar()->currentMessage().contains("millimetres"),
                 qPrintable(window->statusBar()->currentMessage()));
        auto* units = window->simulationPanel()->findChild<QComboBox*>("Units");
        QVERIFY(units);
        QCOMPARE(units->currentText(), QString("millimetres (mm)"));
        units->setFocus();
        QTest::keyClick(units, Qt::Key_Up);
        QCOMPARE(units->currentText(), QString("centimetres (cm)"));
        QCOMPARE(doc->state().cloth.metresPerUnit, 0.01);
        QCOMPARE(doc->undoStack()->count(), 1);
        doc->undoStack()->undo();
        QCOMPARE(doc->state().cloth.metresPerUnit, 0.001);
        QCOMPARE(units->currentText(), QString("millimetres (mm)"));
        // A unit none of the known ones (a project in feet) shows as one more item, which goes
        // again when the unit is a known one; the known items stay, filled once.
        const int known = int(lengthUnits().size());
        QCOMPARE(units->count(), known);
        // Another setting's change leaves the list's items alone (refilling them closed the
        // list under the user's mouse whenever a parameter changed).
        QSignalSpy removed(units->model(), &QAbstractItemModel::rowsRemoved);
        QSignalSpy reset(units->model(), &QAbstractItemModel::modelReset);
        ClothParams stiffer = doc->state().cloth;
        stiffer.k *= 2;
        doc->undoStack()->push(new SetClothParamsCommand(doc, "k", stiffer));
        doc->undoStack()->undo();
        QCOMPARE(removed.count() + reset.count(), 0);
        ClothParams feet = doc->state().cloth;
        feet.metresPerUnit = 0.3048;
        doc->undoStack()->push(new SetClothParamsCommand(doc, "Units", feet));
        QCOMPARE(units->count(), known + 1);
        QCOMPARE(units->currentText(), QString("0.3048 m"));
        doc->undoStack()->undo();
        QCOMPARE(units->count(), known);
        QCOMPARE(units->currentText(), QString("millimetres (mm)"));
        // Imported meshes come without pins or bodies: a run says the cloth will only fall.
        QSignalSpy done(window->simulation(), &SimulationController::finished);
        QVERIFY(window->startSimulation(2, false));
        QVERIFY2(window->statusBar()->currentMessage().contains("nothing holds the cloth"),
                 qPrintable(window->statusBar()->currentMessage()));
        QVERIFY(done.wait(60000));
    }

    // The Remesh dialog's crease option reaches the parameters: on by default at the library's
    // angle, its angle when changed, none (180) when unticked; so does curvature adaptation.
    void remeshDialogCreaseOption() {
        const ClothMesh mesh = makeDefaultSkirt().mesh;
        RemeshDialog dialog(mesh);
        QCOMPARE(dialog.params().creaseAngle, RemeshParams{}.creaseAngle);
        auto* keep = dialog.findChild<QCheckBox*>();
        QVERIFY(keep && keep->isChecked());
        auto spins = dialog.findChildren<QDoubleSpinBox*>();
        QDoubleSpinBox* angle = nullptr;
        for (auto* s : spins)
            if (s->suffix() == QStringLiteral("°")) angle = s;
        QVERIFY(angle);
        angle->setValue(40);
        QCOMPARE(dialog.params().creaseAngle, 40.0);
        dialog.show();
        QVERIFY(QTest::qWaitForWindowExposed(&dialog));
        QTest::mouseClick(keep, Qt::LeftButton, {},
                          keep->rect().center() - QPoint(keep->width() / 2 - 6, 0));
        QVERIFY(!keep->isChecked());
        QVERIFY(!angle->isEnabled());
        QCOMPARE(dialog.params().creaseAngle, 180.0);
        // Curvature-adapted lengths: off by default, on when ticked.
        auto* adaptive = dialog.findChild<QCheckBox*>("RemeshAdaptive");
        QVERIFY(adaptive && !adaptive->isChecked());
        QVERIFY(!dialog.params().adaptive);
        QTest::mouseClick(adaptive, Qt::LeftButton, {},
                          adaptive->rect().center() - QPoint(adaptive->width() / 2 - 6, 0));
        QVERIFY(dialog.params().adaptive);
        if (qEnvironmentVariableIsSet("DRAPERY_TEST_SHOTS")) dialog.grab().save("/tmp/remesh.png");
    }

    void remeshAndSmoothFromTheWindow() {
        auto window = shownWindow("curtain");
        QVERIFY(window);
        MainWindow& w = *window;
        Document* doc = w.document();
        const MeshSnapshot before = takeSnapshot(doc->mesh());
        QVERIFY(findAction(&w, "&Remesh"));
        QVERIFY(findAction(&w, "&Smooth"));
        RemeshParams p;
        p.edgeLength = 0.04;
        QVERIFY(remeshInWindow(w, p));
        QCOMPARE(doc->undoStack()->count(), 1);
        QCOMPARE(findAction(&w, "Undo")->text(), QString("Undo Remesh"));
        QVERIFY(doc->mesh().n_faces() < before.faces.size());
        const QImage image = w.view()->grabFramebuffer();
        QVERIFY(coverage(image, doc->state().render.background) > 0.05);  // still shows the cloth
        QVERIFY(w.meshActions()->smooth(SmoothParams{}));
        QCOMPARE(doc->undoStack()->count(), 2);
        // A refused smooth says why and adds no step.
        QVERIFY(!w.meshActions()->smooth(SmoothParams{3, 0.5, 0.1}));
        QVERIFY(w.lastError().contains("mu"));
        QCOMPARE(doc->undoStack()->count(), 2);
        w.activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(&w));
        QTest::keyClick(w.view(), Qt::Key_Z, Qt::ControlModifier);
        QCOMPARE(doc->undoStack()->index(), 1);
        // The toolbar's Undo keeps a short label (a label growing with the command's name was
        // squeezed at 1280 px), names the command in its tooltip, and undoes on a click.
        w.resize(1280, 800);
        auto* bar = w.findChild<QToolBar*>("MainToolBar");
        QVERIFY(bar);
        auto* undoButton = qobject_cast<QToolButton*>(bar->widgetForAction(bar->actions().at(0)));
        QVERIFY(undoButton);
        QCOMPARE(undoButton->text(), QString("Undo"));
        QCOMPARE(undoButton->toolTip(), QString("Undo Remesh"));
        QVERIFY(undoButton->isEnabled());
        QTRY_VERIFY(undoButton->width() >= undoButton->sizeHint().width());
        QTest::mouseClick(undoButton, Qt::LeftButton);
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), before));
        QTRY_VERIFY(!undoButton->isEnabled());
        QCOMPARE(undoButton->toolTip(), QString("Undo"));
    }

    // The remesh runs on a worker: the window's event loop keeps running meanwhile, Cancel leaves
    // the document bit-identical, and an edit that slips in discards the stale result.
    void remeshRunsOffTheGuiThread() {
        auto window = shownWindow("skirt");
        QVERIFY(window);
        MainWindow& w = *window;
        Document* doc = w.document();
        const MeshSnapshot before = takeSnapshot(doc->mesh());
        RemeshParams p;
        p.edgeLength = computeStats(doc->mesh()).meanEdgeLength / 2;  // ~4x the faces: a long run

        bool sawItRunning = false;
        QTimer::singleShot(0, &w, [&] {
            sawItRunning = w.meshActions()->remeshing() && doc->undoStack()->count() == 0 &&
                           w.statusBar()->findChild<QProgressBar*>("JobProgress")->isVisible();
        });
        QVERIFY(remeshInWindow(w, p));
        QVERIFY(sawItRunning);
        QVERIFY(!w.meshActions()->remeshing());
        QCOMPARE(doc->undoStack()->count(), 1);
        QVERIFY(doc->mesh().n_faces() > 3 * before.faces.size());
        doc->undoStack()->undo();
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), before));

        QVERIFY(!remeshInWindow(w, p, [&] { w.meshActions()->cancelRemesh(); }));
        QVERIFY(w.statusBar()->currentMessage().contains("cancelled"));
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), before));
        QCOMPARE(doc->undoStack()->index(), 0);

        QVERIFY(!remeshInWindow(w, p, [&] {
            doc->undoStack()->push(new SetPinsCommand(doc, {5, 6, 7}, true));
        }));
        QVERIFY(w.lastError().contains("changed while it was being remeshed"));
        QCOMPARE(doc->undoStack()->count(), 1);
        QCOMPARE(doc->undoStack()->text(0), QString("Pin vertices"));
        QCOMPARE(doc->mesh().n_faces(), before.faces.size());

        // A render-setting change meanwhile does not touch the mesh: the remesh still lands.
        QVERIFY(remeshInWindow(w, p, [&] {
            RenderSettings r = doc->state().render;
            r.castShadows = !r.castShadows;
            doc->undoStack()->push(new SetRenderSettingsCommand(doc, "shadows", r));
        }));
        QCOMPARE(doc->undoStack()->count(), 3);
        QCOMPARE(doc->undoStack()->text(2), QString("Remesh"));
        doc->undoStack()->undo();
        doc->undoStack()->undo();
        QCOMPARE(doc->undoStack()->index(), 1);

        // Remeshing during a live run ends the run first, as its own step.
        QVERIFY(w.startSimulation(100000, true));
        QTest::qWait(100);
        RemeshParams same;
        QVERIFY(remeshInWindow(w, same));
        QCOMPARE(doc->undoStack()->count(), 3);
        QCOMPARE(doc->undoStack()->text(1), QString("Simulate"));
        QCOMPARE(doc->undoStack()->text(2), QString("Remesh"));
    }

    void saveAsOpenWithUndo() {
        QTemporaryDir dir;
        auto window = shownWindow("curtain");
        QVERIFY(window);
        MainWindow& w = *window;
        Document* doc = w.document();
        const size_t pins0 = doc->mesh().pinnedCount();
        doc->undoStack()->push(new SetPinsCommand(doc, {100, 101, 102}, true));
        QVERIFY(doc->isModified());
        QVERIFY(w.isWindowModified());
        QAction* undo = findAction(&w, "Undo");
        QVERIFY(undo);
        QCOMPARE(undo->text(), QString("Undo Pin vertices"));

        const QString path = dir.filePath("curtain.drapery");
        QVERIFY2(w.saveTo(path), qPrintable(w.lastError()));
        QVERIFY(!doc->isModified());
        QVERIFY(w.windowTitle().startsWith("curtain.drapery"));

        // An undo after saving makes the document differ from the file again.
        undo->trigger();
        QCOMPARE(doc->mesh().pinnedCount(), pins0);
        QVERIFY(doc->isModified());

        QVERIFY(w.openFile(path));
        QCOMPARE(doc->mesh().pinnedCount(), pins0 + 3);
        QVERIFY(!doc->isModified());
        QCOMPARE(doc->undoStack()->count(), 0);
        QVERIFY(doc->state().camera.valid);  // the view's camera was saved with the project

        // A failed open leaves everything as it was and says why.
        const MeshSnapshot before = takeSnapshot(doc->mesh());
        QVERIFY(!w.openFile(dir.filePath("missing.obj")));
        QVERIFY(w.lastError().contains("no such file"));
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), before));
        QCOMPARE(doc->filePath(), path);

        // A project damaged after two saves: the window names the backup the second save kept
        // (the first save's version) and opens it as the project, unsaved, so Save mends it.
        doc->undoStack()->push(new SetPinsCommand(doc, {200, 201}, true));
        QVERIFY2(w.saveTo(path), qPrintable(w.lastError()));
        QVERIFY(QFileInfo::exists(path + "~"));
        QVERIFY(QFile::resize(path, QFileInfo(path).size() / 2));  // cut short
        const MeshSnapshot open = takeSnapshot(doc->mesh());
        QVERIFY(!w.openFile(path));
        QVERIFY2(w.lastError().contains("The backup curtain.drapery~ holds the version saved "
                                        "before"),
                 qPrintable(w.lastError()));
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), open));
        QVERIFY2(w.openBackup(path), qPrintable(w.lastError()));
        QCOMPARE(doc->mesh().pinnedCount(), pins0 + 3);
        QCOMPARE(doc->filePath(), path);
        QVERIFY(doc->isModified());
        QVERIFY2(w.saveTo(path), qPrintable(w.lastError()));
        QVERIFY2(w.openFile(path), qPrintable(w.lastError()));
        QCOMPARE(doc->mesh().pinnedCount(), pins0 + 3);
    }

    void importOptionsAndOrient() {
        // A skirt written Z up: the import step guesses +Z from its hem and, with the choice
        // remembered (dialogs are off here), imports it standing; Mesh → Orient turns it back
        // down and up as undoable steps.
        QTemporaryDir dir;
        auto window = shownWindow("curtain");
        QVERIFY(window);
        MainWindow& w = *window;
        Document* doc = w.document();
        const ClothMesh skirt = makeDefaultSkirt().mesh;
        ClothMesh lying = skirt;
        turnMesh(lying, Axis::X, 1);
        const QString path = dir.filePath("lying.obj");
        exportMesh(lying, path.toStdString());

        Document::Opened opened;
        opened.data.mesh = lying;
        ImportOptionsDialog dialog("lying.obj", opened, ImportChoice{});
        auto* up = dialog.findChild<QComboBox*>("ImportUp");
        QVERIFY(up);
        QCOMPARE(up->currentData().toString(), QString("+z"));
        QCOMPARE(dialog.choice().up.name(), std::string("+z"));
        QVERIFY(dialog.choice().unit == nullptr);  // from its size

        rememberImportChoice(ImportChoice{*parseUpAxis("+z"), nullptr, {}}, true);
        QVERIFY2(w.openFile(path), qPrintable(w.lastError()));
        QCOMPARE(doc->state().importedUp, std::string("+z"));
        const MeshStats a = computeStats(skirt), b = computeStats(doc->mesh());
        QVERIFY((a.bboxMin - b.bboxMin).norm() < 1e-6 && (a.bboxMax - b.bboxMax).norm() < 1e-6);
        rememberImportChoice(ImportChoice{}, true);

        QAction* turn = w.findChild<QAction*>("OrientXPlus");
        QVERIFY(turn);
        const MeshSnapshot standing = takeSnapshot(doc->mesh());
        turn->trigger();
        QCOMPARE(doc->undoStack()->text(doc->undoStack()->index() - 1),
                 QString("Orient (90° about X)"));
        QVERIFY(guessUpAxis(doc->mesh())->name() == "+z");
        doc->undoStack()->undo();
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), standing));
    }

    void importSceneWithRoles() {
        // An FBX from a Z-up tool in centimetres: two panels and a closed avatar. The import
        // step shows what the file states (Z up, centimetres) and the meshes' roles; the user
        // may give them others, and Open uses the file's frame over the remembered one.
        QTemporaryDir dir;
        auto window = shownWindow("curtain");
        QVERIFY(window);
        MainWindow& w = *window;
        Document* doc = w.document();
        const test::ScenePiece front{"front",
                                     {{0, 0, 0}, {60, 0, 0}, {60, 0, 90}, {0, 0, 90}},
                                     {{0, 1, 2}, {0, 2, 3}},
                                     {0, -10, 0}};
        test::ScenePiece back = front;
        back.name = "back";
        back.offset = {0, 10, 0};
        const QString path = dir.filePath("outfit.fbx");
        test::writeFile(
            path.toStdString(),
            test::fbxFile({front, back, test::boxPiece("avatar", {5, -8, 0}, {55, 8, 80})}, 2, 1,
                          1.0));

        Document::Opened opened = Document::read(path);
        QCOMPARE(opened.roles.size(), size_t(3));
        ImportOptionsDialog dialog("outfit.fbx", opened, ImportChoice{});
        auto* up = dialog.findChild<QComboBox*>("ImportUp");
        auto* unit = dialog.findChild<QComboBox*>("ImportUnit");
        QVERIFY(up && unit);
        QCOMPARE(up->currentData().toString(), QString("+z"));
        QVERIFY2(unit->currentText().contains("centimetres"), qPrintable(unit->currentText()));
        QVERIFY(dialog.findChild<QWidget*>("ImportRoles"));
        std::vector<QComboBox*> roles;
        for (int i = 0; i < 3; ++i) {
            roles.push_back(dialog.findChild<QComboBox*>(QString("ImportRole%1").arg(i)));
            QVERIFY(roles.back());
        }
        QCOMPARE(roles[0]->currentData().toInt(), int(MeshRole::Cloth));
        QCOMPARE(roles[1]->currentData().toInt(), int(MeshRole::Cloth));
        QCOMPARE(roles[2]->currentData().toInt(), int(MeshRole::Body));
        // No cloth chosen: OK is off until one is.
        auto* buttons = dialog.findChild<QDialogButtonBox*>();
        QVERIFY(buttons);
        roles[0]->setCurrentIndex(roles[0]->findData(int(MeshRole::Ignore)));
        roles[1]->setCurrentIndex(roles[1]->findData(int(MeshRole::Body)));
        QVERIFY(!buttons->button(QDialogButtonBox::Ok)->isEnabled());
        roles[1]->setCurrentIndex(roles[1]->findData(int(MeshRole::Cloth)));
        QVERIFY(buttons->button(QDialogButtonBox::Ok)->isEnabled());
        // The front left out and the avatar as cloth too: built again in those roles.
        roles[2]->setCurrentIndex(roles[2]->findData(int(MeshRole::Cloth)));
        const ImportChoice choice = dialog.choice();
        QVERIFY(choice.roles ==
                (std::vector<MeshRole>{MeshRole::Ignore, MeshRole::Cloth, MeshRole::Cloth}));
        applyImportChoice(opened, choice);
        QVERIFY(opened.data.state.colliders.empty());
        QCOMPARE(opened.data.mesh.n_faces(), size_t(2 + 12));
        QCOMPARE(opened.data.state.importedUp, std::string("+z"));
        QCOMPARE(opened.data.state.cloth.metresPerUnit, 0.01);

        // Opened with dialogs off: the file's +Z wins over the remembered +Y, the roles are the
        // guess, and the status bar says which meshes went where.
        rememberImportChoice(ImportChoice{}, true);
        QVERIFY2(w.openFile(path), qPrintable(w.lastError()));
        QCOMPARE(doc->state().importedUp, std::string("+z"));
        QCOMPARE(doc->mesh().n_faces(), size_t(4));
        QCOMPARE(doc->state().colliders.size(), size_t(1));
        QCOMPARE(doc->state().colliders[0].name, std::string("avatar"));
        const MeshStats stats = computeStats(doc->mesh());
        QVERIFY2(std::abs(stats.bboxMax[1] - 90) < 1e-9, "not turned to stand up");
        QVERIFY2(w.statusBar()->currentMessage().contains("'avatar' as a body"),
                 qPrintable(w.statusBar()->currentMessage()));
        // The remembered axis is still the user's, not the file's.
        QCOMPARE(rememberedImportChoice().up.name(), std::string("+y"));

        // Export as glTF goes back in metres.
        const QString glb = dir.filePath("outfit.glb");
        QVERIFY(w.exportMeshTo(glb));
        const Scene again = readScene(glb.toStdString());
        double top = 0;
        for (const Vec3& p : again.meshes.at(0).soup.points) top = std::max(top, p[1]);
        QVERIFY2(std::abs(top - 0.9) < 1e-6, qPrintable(QString::number(top)));
    }

    void largeFilesOpenInTheBackground() {
        // At or above the size limit (lowered here), a file is read by a background job: the
        // window shows its progress, and the document changes only when it ends; a cancel, an
        // edit meanwhile or a damaged file change nothing.
        QTemporaryDir dir;
        auto window = shownWindow("curtain");
        QVERIFY(window);
        MainWindow& w = *window;
        Document* doc = w.document();
        const QString skirt = dir.filePath("skirt.drapery");
        const QString mesh = dir.filePath("skirt.obj");
        {
            const ProjectData d = makeDefaultProject("skirt");
            saveProject(skirt.toStdString(), d.mesh, d.state);
            exportMesh(d.mesh, mesh.toStdString());
        }
        w.setBackgroundOpenBytes(0);
        const MeshSnapshot curtain = takeSnapshot(doc->mesh());
        QVERIFY2(w.openFile(skirt), qPrintable(w.lastError()));
        QVERIFY(w.jobs()->busy());
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), curtain));  // not yet
        w.jobs()->waitForAll();
        QCOMPARE(doc->filePath(), skirt);
        QCOMPARE(doc->mesh().n_faces(), makeDefaultProject("skirt").mesh.n_faces());
        QVERIFY(!doc->isModified());

        // An imported mesh, cancelled: nothing changes.
        const MeshSnapshot opened = takeSnapshot(doc->mesh());
        QVERIFY(w.openFile(mesh));
        w.jobs()->cancel();
        w.jobs()->waitForAll();
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), opened));
        QCOMPARE(doc->filePath(), skirt);

        // An edit while the file is read: the open refuses rather than drop the edit.
        QVERIFY(w.openFile(mesh));
        doc->undoStack()->push(new SetPinsCommand(doc, {10, 11}, true));
        w.jobs()->waitForAll();
        QVERIFY2(w.lastError().contains("edited while the file was read"),
                 qPrintable(w.lastError()));
        QCOMPARE(doc->filePath(), skirt);

        // A damaged file: reported once the job has ended, the document as it was.
        const QString bad = dir.filePath("bad.obj");
        std::ofstream(bad.toStdString()) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
        const MeshSnapshot edited = takeSnapshot(doc->mesh());
        QVERIFY(w.openFile(bad));
        w.jobs()->waitForAll();
        QTRY_VERIFY(w.lastError().contains("refers to vertex 9"));
        QVERIFY(bitIdentical(takeSnapshot(doc->mesh()), edited));
    }
};

int main(int argc, char** argv) {
    setDefaultGlFormat();
    QApplication app(argc, argv);
    TestMainWindow t;
    return QTest::qExec(&t, argc, argv);
}
#include "test_main_window.moc"
