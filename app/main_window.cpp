#include "main_window.h"

#include <QApplication>
#include <QBuffer>
#include <QCloseEvent>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QLabel>
#include <QLocale>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QSignalBlocker>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTimer>
#include <QToolBar>
#include <QUndoView>
#include <algorithm>
#include <memory>

#include "autosave.h"
#include "background_jobs.h"
#include "cloth_view.h"
#include "document_menus.h"
#include "embedded_models.h"
#include "errors.h"
#include "fold_panels.h"
#include "geometry/mesh_quality.h"
#include "geometry_commands.h"
#include "image_export.h"
#include "import_options.h"
#include "io/atomic_file.h"
#include "io/mesh_io.h"
#include "io/project_io.h"
#include "mesh/mesh_stats.h"
#include "mesh_actions.h"
#include "recovery.h"
#include "simulation_controller.h"
#include "simulation_panel.h"
#include "sketch_import.h"
#include "sketch_import_panel.h"
#include "tools/tool_box.h"
#include "window_place.h"

namespace drapery {

namespace {
const char* kProjectFilter = "Drapery projects (*.drapery)";
}  // namespace

template <class Reporter>
void MainWindow::listen(Reporter* reporter) {
    connect(reporter, &Reporter::message, this,
            [this](const QString& text, int ms) { statusBar()->showMessage(text, ms); });
    connect(reporter, &Reporter::failed, this, &MainWindow::showError);
}

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent),
      m_doc(new Document(this)),
      m_view(new ClothView(this)),
      m_history(new QUndoView(m_doc->undoStack())),
      m_counts(new QLabel(this)),
      m_foldList(new FoldListPanel(this)),
      m_foldShape(new FoldShapePanel(this)),
      m_simPanel(new SimulationPanel(this)),
      m_sim(nullptr) {
    setObjectName("MainWindow");
    setCentralWidget(m_view);
    m_view->setDocument(m_doc);
    m_tools = new ToolBox(m_view, this);
    m_jobs = new BackgroundJobs(statusBar(), this);
    connect(m_jobs, &BackgroundJobs::succeeded, this, [this](const QString&, const QString& what) {
        if (!what.isEmpty()) statusBar()->showMessage(what, 8000);
        updateStatus();
    });
    connect(m_jobs, &BackgroundJobs::cancelled, this, [this](const QString& title) {
        statusBar()->showMessage(tr("%1 cancelled; nothing changed").arg(title), 5000);
    });
    connect(m_jobs, &BackgroundJobs::failed, this, &MainWindow::showError);

    createDocks();
    m_sim = new SimulationController(m_doc, m_view, m_simPanel, m_jobs, this);
    m_mesh = new MeshActions(m_doc, m_jobs, m_sim, this);
    listen(m_mesh);
    statusBar()->addPermanentWidget(m_counts);
    createActions();
    QMenu* viewMenu = menuBar()->findChild<QMenu*>("ViewMenu");
    for (QDockWidget* dock : m_docks) viewMenu->addAction(dock->toggleViewAction());
    createRooms();
    connectPanels();
    QSettings settings;
    restoreWindowPlace(this, settings);
    updateTitle();
    updateStatus();
}

MainWindow::~MainWindow() = default;

// The docks: History, Folds and Fold Shape on the right; Simulation and Sketch Import (tabbed, so
// the stroke list gets the full height) on the left. View lists them all.
void MainWindow::createDocks() {
    auto* historyDock = new QDockWidget(tr("History"), this);
    historyDock->setObjectName("HistoryDock");
    m_history->setEmptyLabel(tr("<original>"));
    m_doc->undoStack()->setMemoryBudget(size_t(undoBudgetMB()) << 20);
    // The first row of the History dock says whether older steps had to go.
    const auto historyLabel = [this] {
        const int dropped = m_doc->undoStack()->droppedSteps();
        m_history->setEmptyLabel(
            dropped == 0 ? tr("<original>")
                         : tr("<%n older step(s) dropped: undo memory budget %1 MB>", "", dropped)
                               .arg(undoBudgetMB()));
    };
    connect(m_doc->undoStack(), &UndoStack::stepsDropped, this, [this, historyLabel](int count) {
        historyLabel();
        statusBar()->showMessage(
            tr("The %n oldest undo step(s) were dropped to stay within the undo memory "
               "budget (Edit → Memory Budget for Undo…)",
               "", count),
            8000);
    });
    connect(m_doc, &Document::replaced, this, historyLabel);
    historyDock->setWidget(m_history);
    addDockWidget(Qt::RightDockWidgetArea, historyDock);

    auto* foldsDock = new QDockWidget(tr("Folds"), this);
    foldsDock->setObjectName("FoldsDock");
    foldsDock->setWidget(m_foldList);
    addDockWidget(Qt::RightDockWidgetArea, foldsDock);
    auto* shapeDock = new QDockWidget(tr("Fold Shape"), this);
    shapeDock->setObjectName("FoldShapeDock");
    shapeDock->setWidget(m_foldShape);
    addDockWidget(Qt::RightDockWidgetArea, shapeDock);

    auto* simDock = new QDockWidget(tr("Simulation"), this);
    simDock->setObjectName("SimulationDock");
    simDock->setWidget(m_simPanel);
    addDockWidget(Qt::LeftDockWidgetArea, simDock);

    m_sketchPanel = new SketchImportPanel(this);
    m_sketchDock = new QDockWidget(tr("Sketch Import"), this);
    m_sketchDock->setObjectName("SketchImportDock");
    m_sketchDock->setWidget(m_sketchPanel);
    addDockWidget(Qt::LeftDockWidgetArea, m_sketchDock);
    tabifyDockWidget(simDock, m_sketchDock);  // full height for the stroke list, one click away
    m_sketchDock->hide();

    historyDock->toggleViewAction()->setShortcut(QKeySequence("Ctrl+H"));
    m_docks = {historyDock, foldsDock, shapeDock, simDock, m_sketchDock};
}

// The rooms of the long tools: the sketch import and the simulation, each bound to the document.
void MainWindow::createRooms() {
    m_sketch = new SketchImport(m_doc, m_view, m_sketchPanel, m_tools->overlay(), m_jobs, this);
    m_sketch->setParamsSource([this] { return m_foldShape->sketchParams(); });
    listen(m_sketch);
    connect(m_sketch, &SketchImport::availabilityChanged, m_overlayAction, &QAction::setEnabled);
    m_overlayAction->setEnabled(!m_doc->state().overlay.empty());
    connect(m_sketch, &SketchImport::imported, this, [this] {
        m_sketchDock->show();
        m_sketchDock->raise();
    });
    connect(m_sketch, &SketchImport::applied, this,
            [this](const QString& summary, const QStringList& problems) {
                m_lastError = problems.empty() ? QString() : problems.front();
                statusBar()->showMessage(summary, 10000);
                if (!problems.empty() && m_modalDialogs)
                    QMessageBox::information(this, tr("Import sketch"),
                                             tr("Not used:\n%1").arg(problems.join("\n")));
                updateStatus();
            });
    m_simPanel->setDocument(m_doc);
    m_foldList->setDocument(m_doc);
    m_foldShape->setDocument(m_doc);
    connect(m_simPanel, &SimulationPanel::runRequested, this,
            [this] { startSimulation(m_doc->state().cloth.steps); });
    connect(m_simPanel, &SimulationPanel::stepRequested, this,
            [this] { startSimulation(1, false); });
    connect(m_simPanel, &SimulationPanel::stopRequested, this, &MainWindow::stopSimulation);
    listen(m_sim);
    m_sim->setConfirmation([this](const QString& question) {
        if (!m_modalDialogs) return true;
        return QMessageBox::question(this, tr("A long simulation"), question) == QMessageBox::Yes;
    });
}

// The panels and tools the window wires to each other and to its status bar.
void MainWindow::connectPanels() {
    m_tools->sketch()->setParamsSource([this] { return m_foldShape->sketchParams(); });
    connect(m_tools->sketch(), &SketchTool::foldBuilt, this, [this](int32_t id) {
        m_foldList->selectFold(id);
        showFold(id);
    });
    listen(m_tools);
    connect(m_tools, &ToolBox::declined, this, [this](const QString& reason) {
        m_lastError = reason;
        statusBar()->showMessage(reason, 8000);
    });
    connect(m_view, &ClothView::toolChanged, this, &MainWindow::syncToolActions);
    connect(m_foldList, &FoldListPanel::selectionChanged, this, &MainWindow::showFold);
    connect(m_foldList, &FoldListPanel::failed, this, &MainWindow::showError);
    connect(m_foldShape, &FoldShapePanel::failed, this, &MainWindow::showError);
    connect(m_doc, &Document::changed, this, [this](Document::ChangeSet c) {
        if (c & (Document::Folds | Document::Topology)) showFold(m_foldList->selectedFold());
    });
    connect(m_doc, &Document::replaced, this, [this] { showFold(m_foldList->selectedFold()); });

    connect(m_doc, &Document::modifiedChanged, this, &MainWindow::updateTitle);
    connect(m_doc, &Document::filePathChanged, this, &MainWindow::updateTitle);
    connect(m_doc, &Document::changed, this, [this](Document::ChangeSet c) {
        if (c & (Document::Topology | Document::Pins)) updateStatus();
    });

    m_recovery = new Recovery(m_doc, m_jobs, this);
    listen(m_recovery);
}

void MainWindow::createActions() {
    createFileMenu();
    createEditMenu();
    createMeshMenu();
    createFoldsMenu();
    createSimulationMenu();
    createViewMenu();
    createToolBar();
}

void MainWindow::createFileMenu() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    QMenu* newMenu = file->addMenu(tr("&New"));
    for (const QString& name : embeddedModelNames()) {
        QAction* a = newMenu->addAction(tr("Default %1").arg(name), this, [this, name] {
            if (maybeSave()) openEmbedded(name);
        });
        if (name == embeddedModelNames().first()) a->setShortcut(QKeySequence::New);
    }
    file->addAction(tr("&Open…"), QKeySequence::Open, this, &MainWindow::openDialog);
    m_recent = new RecentFilesMenu(this);
    file->addMenu(m_recent);
    connect(m_recent, &RecentFilesMenu::chosen, this, [this](const QString& path) {
        if (maybeSave()) openFile(path);
    });
    file->addAction(tr("&Import Mesh…"), QKeySequence("Ctrl+I"), this, &MainWindow::importDialog);
    QAction* ask = file->addAction(tr("Ask Import &Options"));
    ask->setObjectName("AskImportOptions");
    ask->setCheckable(true);
    ask->setChecked(askOnImport());
    ask->setToolTip(tr("Ask for a mesh file's up axis and units when it is imported"));
    connect(ask, &QAction::toggled, this,
            [](bool on) { rememberImportChoice(rememberedImportChoice(), on); });
    file->addSeparator();
    file->addAction(tr("Import S&ketch Image…"), QKeySequence("Ctrl+Shift+I"), this, [this] {
        const QString path = QFileDialog::getOpenFileName(
            this, tr("Import a sketch image"), QString(),
            tr("Images (*.png *.jpg *.jpeg *.tif *.tiff *.bmp *.webp);;All files (*)"));
        if (!path.isEmpty()) m_sketch->importImage(path);
    });
    file->addAction(tr("&Save"), QKeySequence::Save, this, &MainWindow::save);
    file->addAction(tr("Save &As…"), QKeySequence::SaveAs, this, &MainWindow::saveAsDialog);
    file->addAction(tr("&Export Mesh…"), QKeySequence("Ctrl+E"), this, &MainWindow::exportDialog);
    file->addAction(tr("Export &Image…"), QKeySequence("Ctrl+Shift+E"), this,
                    &MainWindow::exportImageDialog);
    file->addSeparator();
    file->addAction(tr("&Quit"), QKeySequence::Quit, this, &QWidget::close);
}

void MainWindow::createEditMenu() {
    QMenu* edit = menuBar()->addMenu(tr("&Edit"));
    QAction* undo = m_undoAction = m_doc->undoStack()->createUndoAction(this, tr("Undo"));
    undo->setShortcut(QKeySequence::Undo);
    QAction* redo = m_redoAction = m_doc->undoStack()->createRedoAction(this, tr("Redo"));
    // Ctrl+Shift+Z and Ctrl+Y everywhere, and the platform's own redo keys once each: a key
    // listed twice makes Qt's shortcut ambiguous, and then it triggers nothing (on X11 the
    // platform's redo is Ctrl+Shift+Z, and the redo keys did nothing).
    QList<QKeySequence> redoKeys{QKeySequence("Ctrl+Shift+Z"), QKeySequence("Ctrl+Y")};
    for (const QKeySequence& key : QKeySequence::keyBindings(QKeySequence::Redo))
        if (!redoKeys.contains(key)) redoKeys.append(key);
    redo->setShortcuts(redoKeys);
    edit->addAction(undo);
    edit->addAction(redo);
    edit->addSeparator();
    edit->addAction(tr("&Memory Budget for Undo…"), this, [this] {
        bool ok = false;
        const int mb = QInputDialog::getInt(
            this, tr("Memory Budget for Undo"),
            tr("Memory for undo steps (MB). When it is used up, the oldest steps go."),
            undoBudgetMB(), 16, 65536, 16, &ok);
        if (ok) setUndoBudgetMB(mb);
    });
}

void MainWindow::createMeshMenu() {
    QMenu* meshMenu = menuBar()->addMenu(tr("&Mesh"));
    const auto remeshDialog = &MeshActions::remeshDialog;
    meshMenu->addAction(tr("&Remesh…"), QKeySequence("Ctrl+R"), m_mesh, remeshDialog);
    meshMenu->addAction(tr("&Smooth…"), QKeySequence("Ctrl+Shift+S"), m_mesh,
                        &MeshActions::smoothDialog);
    // Turning a mesh that came in lying down (another tool's Z up): quarter turns, undoable.
    QMenu* orient = meshMenu->addMenu(tr("&Orient"));
    const struct {
        const char* name;
        Axis axis;
    } axes[] = {{"X", Axis::X}, {"Y", Axis::Y}, {"Z", Axis::Z}};
    for (const auto& a : axes)
        for (int turns : {1, -1}) {
            QAction* act = orient->addAction(
                tr("Turn %1° about %2").arg(turns > 0 ? "+90" : "−90").arg(a.name));
            act->setObjectName(QString("Orient%1%2").arg(a.name).arg(turns > 0 ? "Plus" : "Minus"));
            const Axis axis = a.axis;
            connect(act, &QAction::triggered, m_mesh, [this, axis, turns] {
                if (m_mesh->orient(axis, turns)) m_view->fitToView();
            });
        }
    m_smoothBrushAction = addToolAction(
        meshMenu, tr("Smoothing &Brush"), "SmoothBrush", "M", ToolId::SmoothBrush,
        tr("Smooth the cloth where you drag (M); [ and ] set the brush size, Shift "
           "smooths harder"),
        tr("Smoothing brush: drag over the cloth to smooth it there; one undo step per "
           "stroke"));
}

void MainWindow::createFoldsMenu() {
    QMenu* folds = menuBar()->addMenu(tr("F&olds"));
    m_sketchAction =
        addToolAction(folds, tr("&Sketch Folds"), "SketchTool", "S", ToolId::Sketch,
                      tr("Draw folds on the cloth (S). Shift while drawing flips convex/concave; "
                         "right drag turns the view"),
                      tr("Sketch: drag over the cloth to draw a fold; right drag turns the view"));
    m_concaveAction = folds->addAction(tr("&Concave Strokes"));
    m_concaveAction->setObjectName("ConcaveStrokes");
    m_concaveAction->setCheckable(true);
    m_concaveAction->setShortcut(QKeySequence("C"));
    connect(m_concaveAction, &QAction::toggled, m_tools->sketch(), &SketchTool::setConcave);
    folds->addSeparator();
    const QString eraserHint =
        tr("Eraser: select the area (drags add to it), G grows it, Enter erases, Esc clears");
    m_lassoAction =
        addToolAction(folds, tr("&Eraser Lasso"), "EraserLasso", "E", ToolId::EraseLasso,
                      tr("Draw a loop around the folds to erase (E)"), eraserHint);
    m_brushAction =
        addToolAction(folds, tr("Eraser &Brush"), "EraserBrush", "B", ToolId::EraseBrush,
                      tr("Paint over the folds to erase (B); [ and ] size the brush"), eraserHint);
    m_overlayAction =
        addToolAction(folds, tr("&Place Sketch Image"), "OverlayTool", "K", ToolId::Overlay,
                      tr("Drag the imported drawing onto the cloth, wheel scales it; "
                         "click a stroke to flip it, right click "
                         "drops it (K)"),
                      tr("Sketch image: drag to move, wheel to scale; click a stroke "
                         "to flip it, right click to drop it"));
    m_fairAction = folds->addAction(tr("&Fair the Filled Area"));
    m_fairAction->setObjectName("FairFill");
    m_fairAction->setCheckable(true);
    m_fairAction->setChecked(EraseParams{}.fair);
    m_fairAction->setToolTip(
        tr("On: the filled area continues the surrounding curvature (thin-plate fairing). "
           "Off: the paper's fill (remesh twice, Taubin once)."));
    EraseSelection* selection = m_tools->selection();
    QAction* apply = folds->addAction(tr("E&rase Selection"), this, [this] {
        EraseParams params;
        params.fair = m_fairAction->isChecked();
        m_tools->selection()->erase(params);
    });
    apply->setShortcuts({QKeySequence(Qt::Key_Return), QKeySequence(Qt::Key_Enter)});
    QAction* grow = folds->addAction(tr("&Grow Selection"), QKeySequence("G"), selection,
                                     &EraseSelection::grow);
    QAction* clear = folds->addAction(tr("C&lear Selection"), QKeySequence(Qt::Key_Escape),
                                      selection, &EraseSelection::clear);
    // Enter, G and Esc act on the selection only while the view has the focus (not in a spin box).
    for (QAction* a : {apply, grow, clear}) {
        a->setShortcutContext(Qt::WidgetWithChildrenShortcut);
        m_view->addAction(a);
    }
    folds->addAction(tr("Larger Brush"), QKeySequence("]"), this,
                     [this] { m_tools->setBrushRadius(m_tools->brushRadius() * 1.25); });
    folds->addAction(tr("Smaller Brush"), QKeySequence("["), this,
                     [this] { m_tools->setBrushRadius(m_tools->brushRadius() / 1.25); });
    folds->addSeparator();
    QAction* del = folds->addAction(tr("&Delete Fold"), QKeySequence::Delete, this,
                                    [this] { m_foldList->deleteSelected(); });
    del->setObjectName("DeleteFoldAction");
}

void MainWindow::createSimulationMenu() {
    QMenu* sim = menuBar()->addMenu(tr("&Simulation"));
    sim->addAction(tr("&Run"), QKeySequence("Space"), this, [this] {
        if (m_sim->running())
            stopSimulation();
        else
            startSimulation(m_doc->state().cloth.steps);
    });
    sim->addAction(tr("S&tep"), QKeySequence("Ctrl+Space"), this,
                   [this] { startSimulation(1, false); });
    m_pinAction = addToolAction(sim, tr("&Pin Tool"), "PinTool", "P", ToolId::Pin,
                                tr("Brush over the cloth to pin it (P); Shift unpins"),
                                tr("Pin: brush over the cloth to pin, Shift+brush to unpin"));
    m_bodies = new BodiesMenu(m_doc, this);
    sim->addMenu(m_bodies);
    connect(m_bodies, &BodiesMenu::message, this,
            [this](const QString& text, int ms) { statusBar()->showMessage(text, ms); });
    connect(m_bodies, &BodiesMenu::failed, this, &MainWindow::showError);
}

void MainWindow::createViewMenu() {
    QMenu* view = menuBar()->addMenu(tr("&View"));
    view->setObjectName("ViewMenu");
    view->addAction(tr("&Fit to View"), QKeySequence("F"), m_view, &ClothView::fitToView);
    struct Dir {
        const char* label;
        const char* key;
        ClothView::ViewDirection d;
    };
    const Dir dirs[] = {{"F&ront", "1", ClothView::ViewDirection::Front},
                        {"&Back", "Ctrl+1", ClothView::ViewDirection::Back},
                        {"&Left", "3", ClothView::ViewDirection::Left},
                        {"&Right", "Ctrl+3", ClothView::ViewDirection::Right},
                        {"&Top", "7", ClothView::ViewDirection::Top}};
    QMenu* views = view->addMenu(tr("&Camera"));
    for (const Dir& d : dirs) {
        auto dir = d.d;
        views->addAction(tr(d.label), QKeySequence(d.key), this,
                         [this, dir] { m_view->setViewDirection(dir); });
    }
    view->addSeparator();
    m_bookmarks = new BookmarksMenu(m_doc, m_view, this);
    view->addMenu(m_bookmarks);
    new RenderActions(m_doc, view, this);
    QAction* wire = view->addAction(tr("&Wireframe Overlay"));
    wire->setCheckable(true);
    wire->setShortcut(QKeySequence("W"));
    connect(wire, &QAction::toggled, m_view, &ClothView::setWireframe);
    QAction* colliders = view->addAction(tr("Show &Bodies"));
    colliders->setCheckable(true);
    colliders->setChecked(true);
    connect(colliders, &QAction::toggled, m_view, &ClothView::setShowColliders);
    QAction* pins = view->addAction(tr("Show &Pins"));
    pins->setCheckable(true);
    pins->setChecked(true);
    connect(pins, &QAction::toggled, m_view, &ClothView::setShowPins);
    view->addSeparator();
}

void MainWindow::createToolBar() {
    QToolBar* bar = addToolBar(tr("Main"));
    bar->setObjectName("MainToolBar");
    // The menu's actions read "Undo Remesh"; on the toolbar a label that changes length with
    // every command squeezed the buttons at 1280 px ("do Reme"). The toolbar keeps short fixed
    // labels and shows the command in the tooltip.
    auto shortCopy = [bar](QAction* full, const QString& label) {
        QAction* a = bar->addAction(label, full, &QAction::trigger);
        auto sync = [a, full] {
            a->setEnabled(full->isEnabled());
            a->setToolTip(full->text());
        };
        QObject::connect(full, &QAction::changed, a, sync);
        sync();
    };
    shortCopy(m_undoAction, tr("Undo"));
    shortCopy(m_redoAction, tr("Redo"));
    bar->addSeparator();
    bar->addAction(m_sketchAction);
    bar->addAction(m_concaveAction);
    bar->addAction(m_pinAction);
    bar->addAction(m_lassoAction);
    bar->addAction(m_brushAction);
}

void MainWindow::updateTitle() {
    setWindowTitle(QString("%1[*] — Drapery").arg(m_doc->displayName()));
    setWindowModified(m_doc->isModified());
}

void MainWindow::updateStatus() {
    const ClothMesh& mesh = m_doc->mesh();
    m_counts->setText(tr("%1 vertices · %2 faces · %3 pinned")
                          .arg(mesh.n_vertices())
                          .arg(mesh.n_faces())
                          .arg(mesh.pinnedCount()));
}

void MainWindow::showError(const QString& title, const QString& message) {
    m_lastError = message;
    statusBar()->showMessage(message, 10000);
    if (m_modalDialogs) QMessageBox::warning(this, title, message);
}

bool MainWindow::openFile(const QString& path) {
    // A large file is read by a background job with progress and Cancel; a small one at once.
    if (QFileInfo(path).size() >= m_backgroundOpenBytes) return openInBackground(path);
    Document::Opened opened;
    try {
        opened = Document::read(path);
    } catch (const FileFormatError& e) {
        return openFailed(path, e.what(), true);
    } catch (const std::exception& e) {
        return openFailed(path, e.what(), false);
    }
    if (opened.path.isEmpty() && !chooseImportOptions(path, opened)) return false;
    landOpened(path, std::move(opened), m_modalDialogs);
    return true;
}

bool MainWindow::chooseImportOptions(const QString& path, Document::Opened& opened) {
    ImportChoice choice = withFileFrame(opened, rememberedImportChoice());
    if (m_modalDialogs && askOnImport()) {
        ImportOptionsDialog dialog(QFileInfo(path).fileName(), opened, choice, this);
        if (dialog.exec() != QDialog::Accepted) {
            statusBar()->showMessage(tr("Import of %1 cancelled").arg(QFileInfo(path).fileName()),
                                     5000);
            return false;
        }
        choice = dialog.choice();
        // What a file states of itself is not a preference for the next one.
        ImportChoice remember = choice;
        const ImportChoice before = rememberedImportChoice();
        if (opened.scene && parseUpAxis(opened.scene->up)) remember.up = before.up;
        if (opened.scene && opened.scene->metresPerUnit > 0 && !choice.unit)
            remember.unit = before.unit;
        rememberImportChoice(remember, !dialog.dontAskAgain());
        if (QAction* ask = findChild<QAction*>("AskImportOptions"))
            ask->setChecked(!dialog.dontAskAgain());
    }
    try {
        applyImportChoice(opened, choice);  // may build a scene again in other roles
    } catch (const std::exception& e) {
        showError(tr("Cannot import %1").arg(QFileInfo(path).fileName()),
                  QString::fromStdString(e.what()));
        return false;
    }
    return true;
}

bool MainWindow::openInBackground(const QString& path) {
    auto opened = std::make_shared<Document::Opened>();
    // What failed, and whether the file itself is at fault (then a backup may be offered).
    auto error = std::make_shared<std::pair<std::string, bool>>();
    Job job;
    job.title = tr("Opening %1").arg(QFileInfo(path).fileName());
    job.work = [path, opened, error](JobControl& control) {
        try {
            *opened = Document::read(path, [&control](double f) { return control.progress(f); });
        } catch (const OperationCancelled&) {
            throw;
        } catch (const FileFormatError& e) {
            *error = {e.what(), true};  // reported after the job, with a backup offered
        } catch (const std::exception& e) {
            *error = {e.what(), false};
        }
    };
    const uint64_t revision = m_doc->revision();
    const bool modified = m_doc->isModified();
    job.finish = [this, path, opened, error, revision, modified]() -> JobResult {
        if (!error->first.empty()) {
            // Dialogs wait until the job has ended (none inside its finish).
            QTimer::singleShot(
                0, this, [this, path, error] { openFailed(path, error->first, error->second); });
            return {nullptr, QString()};
        }
        // Edits made while the file was read would be lost without the question Open asked.
        if (m_doc->revision() != revision || (m_doc->isModified() && !modified))
            throw InvalidInputError(
                "the document was edited while the file was read; open it again to replace it");
        const bool dialogs = m_modalDialogs;
        if (opened->path.isEmpty() && dialogs && askOnImport()) {
            // The import options are asked once the job has ended (no dialog inside finish).
            QTimer::singleShot(0, this, [this, path, opened] {
                if (chooseImportOptions(path, *opened)) landOpened(path, std::move(*opened), true);
            });
            return {nullptr, QString()};
        }
        if (opened->path.isEmpty())
            applyImportChoice(*opened, withFileFrame(*opened, rememberedImportChoice()));
        landOpened(path, std::move(*opened), false);
        if (dialogs) QTimer::singleShot(0, this, [this] { m_mesh->offerRemeshIfPoor(true); });
        return {nullptr, QString()};
    };
    return m_jobs->start(std::move(job), m_doc);
}

void MainWindow::landOpened(const QString& path, Document::Opened opened, bool dialogs) {
    const Document::OpenReport report = opened.report;
    m_doc->adopt(std::move(opened));
    if (!m_doc->filePath().isEmpty()) m_recent->add(m_doc->filePath());
    QString note = tr("Opened %1").arg(QFileInfo(path).fileName());
    if (!report.units.empty()) note += tr(", %1").arg(QString::fromStdString(report.units));
    for (const auto& n : report.notes) note += tr("; %1").arg(QString::fromStdString(n));
    if (!report.repairs.empty()) {
        QStringList lines;
        for (const auto& r : report.repairs) lines << QString::fromStdString(r);
        note += tr(" — repaired: %1").arg(lines.join("; "));
        const QString list = lines.join("\n• ");
        const QString text =
            tr("%1 was imported with repairs:\n• %2").arg(QFileInfo(path).fileName(), list);
        if (dialogs)
            QMessageBox::information(this, tr("Mesh repaired"), text);
        else if (m_modalDialogs)
            QTimer::singleShot(0, this, [this, text] {
                QMessageBox::information(this, tr("Mesh repaired"), text);
            });
    }
    statusBar()->showMessage(note, 8000);
    updateStatus();
    if (dialogs && m_doc->filePath().isEmpty()) m_mesh->offerRemeshIfPoor(true);
}

bool MainWindow::openFailed(const QString& path, const std::string& why, bool damaged) {
    // A damaged project whose save left a backup: offer the backup.
    const QFileInfo backup(path + "~");
    if (!damaged || lowerExtension(path.toStdString()) != ".drapery" || !backup.isFile()) {
        showError(tr("Cannot open file"), QString::fromStdString(why));
        return false;
    }
    const QString message =
        tr("%1\n\nThe backup %2 holds the version saved before, at %3.")
            .arg(QString::fromStdString(why), backup.fileName(),
                 QLocale().toString(backup.lastModified(), QLocale::ShortFormat));
    m_lastError = message;
    statusBar()->showMessage(QString::fromStdString(why), 10000);
    if (!m_modalDialogs) return false;
    QMessageBox box(QMessageBox::Warning, tr("Cannot open file"), message,
                    QMessageBox::Open | QMessageBox::Cancel, this);
    box.button(QMessageBox::Open)->setText(tr("Open Backup"));
    box.setDefaultButton(QMessageBox::Open);
    return box.exec() == QMessageBox::Open && openBackup(path);
}

bool MainWindow::openBackup(const QString& path) {
    try {
        m_doc->openBackup(path);
        m_recent->add(path);
        statusBar()->showMessage(tr("Opened the backup of %1; Save writes it over the damaged file")
                                     .arg(QFileInfo(path).fileName()),
                                 10000);
        updateStatus();
        return true;
    } catch (const std::exception& e) {
        showError(tr("Cannot open the backup"), QString::fromStdString(e.what()));
        return false;
    }
}

bool MainWindow::openEmbedded(const QString& name) {
    try {
        ProjectData data = loadEmbeddedModel(name);
        m_doc->reset(std::move(data.mesh), std::move(data.state), QString());
        updateStatus();
        return true;
    } catch (const std::exception& e) {
        showError(tr("Cannot open the default model"), QString::fromStdString(e.what()));
        return false;
    }
}

std::string MainWindow::thumbnailPng() {
    if (!m_view->isVisible()) return {};
    const QImage image =
        m_view->grabFramebuffer().scaled(256, 256, Qt::KeepAspectRatio, Qt::SmoothTransformation);
    QByteArray bytes;
    QBuffer buffer(&bytes);
    buffer.open(QIODevice::WriteOnly);
    image.save(&buffer, "PNG");
    return bytes.toStdString();
}

bool MainWindow::saveTo(const QString& path) {
    QString target = path;
    if (QFileInfo(target).suffix().isEmpty()) target += ".drapery";
    try {
        m_doc->setCamera(m_view->camera());
        m_doc->save(target, thumbnailPng());
        m_recovery->autosaver()->discard();
        m_recent->add(target);
        statusBar()->showMessage(tr("Saved %1").arg(QFileInfo(target).fileName()), 5000);
        return true;
    } catch (const std::exception& e) {
        showError(tr("Cannot save"), QString::fromStdString(e.what()));
        return false;
    }
}

bool MainWindow::exportMeshTo(const QString& path) {
    try {
        MeshExportOptions options;
        options.metresPerUnit = m_doc->state().cloth.metresPerUnit;  // glTF is in metres
        exportMesh(m_doc->mesh(), path.toStdString(), options);
        statusBar()->showMessage(tr("Exported %1").arg(QFileInfo(path).fileName()), 5000);
        return true;
    } catch (const std::exception& e) {
        showError(tr("Cannot export"), QString::fromStdString(e.what()));
        return false;
    }
}

bool MainWindow::exportImage(const QString& path, const QSize& size, bool transparent,
                             bool layerFolder) {
    try {
        return m_jobs->start(
            makeImageExportJob(m_view, *m_doc, path, size, transparent, layerFolder), m_doc);
    } catch (const std::exception& e) {
        showError(tr("Cannot export the image"), QString::fromStdString(e.what()));
        return false;
    }
}

void MainWindow::exportImageDialog() {
    // Opens at the last image this window exported (the name stays between exports).
    ExportImageDialog dialog(m_lastImage.isEmpty() ? suggestedPath("image", "png") : m_lastImage,
                             m_view->size(), this);
    if (dialog.exec() != QDialog::Accepted || dialog.path().isEmpty()) return;
    m_lastImage = dialog.path();
    rememberFolder("image", m_lastImage);
    exportImage(m_lastImage, dialog.imageSize(), dialog.transparent(), dialog.layerFolder());
}

void MainWindow::showFold(int32_t id) {
    const auto& folds = m_doc->state().folds;
    const bool exists =
        std::any_of(folds.begin(), folds.end(), [id](const Fold& f) { return f.id == id; });
    m_view->setHighlightedFold(exists ? id : -1);
    m_foldShape->setTargetFold(exists ? id : -1);
}

bool MainWindow::startSimulation(int frames, bool realTime) {
    return m_sim->start(frames, realTime);
}

void MainWindow::stopSimulation() {
    m_sim->stop();
}

QAction* MainWindow::addToolAction(QMenu* menu, const QString& text, const char* name,
                                   const char* shortcut, ToolId tool, const QString& toolTip,
                                   const QString& hint) {
    QAction* a = menu->addAction(text);
    a->setObjectName(name);
    a->setCheckable(true);
    a->setShortcut(QKeySequence(shortcut));
    a->setToolTip(toolTip);
    m_toolActions[tool] = a;
    connect(a, &QAction::toggled, this, [this, tool, hint](bool on) {
        if (on)
            m_view->setTool(tool);
        else if (m_view->tool() == tool)
            m_view->setTool(ToolId::Navigate);
        if (on) statusBar()->showMessage(hint, 6000);
    });
    return a;
}

void MainWindow::syncToolActions(ToolId tool) {
    for (const auto& [id, action] : m_toolActions) {
        const QSignalBlocker block(action);
        action->setChecked(id == tool);
    }
}

void MainWindow::newDocument() {
    if (maybeSave()) openEmbedded(embeddedModelNames().first());
}

void MainWindow::openDialog() {
    if (!maybeSave()) return;
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Open"), QString(), QString("%1;;%2").arg(kProjectFilter, meshImportFilter()));
    if (!path.isEmpty()) openFile(path);
}

void MainWindow::importDialog() {
    if (!maybeSave()) return;
    const QString path =
        QFileDialog::getOpenFileName(this, tr("Import Mesh"), QString(), meshImportFilter());
    if (!path.isEmpty()) openFile(path);
}

bool MainWindow::save() {
    if (m_doc->filePath().isEmpty()) return saveAsDialog();
    return saveTo(m_doc->filePath());
}

bool MainWindow::saveAsDialog() {
    const QString path = QFileDialog::getSaveFileName(
        this, tr("Save As"),
        m_doc->filePath().isEmpty() ? suggestedPath("project", "drapery") : m_doc->filePath(),
        kProjectFilter);
    if (path.isEmpty()) return false;
    rememberFolder("project", path);
    return saveTo(path);
}

void MainWindow::exportDialog() {
    QString format;
    QString path = QFileDialog::getSaveFileName(
        this, tr("Export Mesh"), suggestedPath("mesh", "obj"), meshExportFilter(), &format);
    if (path.isEmpty()) return;
    // A name typed without an extension takes the chosen format's ("OBJ (*.obj)").
    const qsizetype star = format.indexOf("*.");
    if (QFileInfo(path).suffix().isEmpty() && star >= 0)
        path += format.mid(star + 1, format.indexOf(')', star) - star - 1);
    rememberFolder("mesh", path);
    exportMeshTo(path);
}

QString MainWindow::suggestedPath(const QString& kind, const QString& extension) const {
    QString folder = QSettings().value("folders/" + kind).toString();
    if (folder.isEmpty() || !QFileInfo(folder).isDir()) {
        folder = m_doc->filePath().isEmpty()
                     ? QStandardPaths::writableLocation(QStandardPaths::DocumentsLocation)
                     : QFileInfo(m_doc->filePath()).absolutePath();
    }
    const QString name = m_doc->filePath().isEmpty()
                             ? tr("Untitled")
                             : QFileInfo(m_doc->filePath()).completeBaseName();
    return QDir(folder).filePath(name + "." + extension);
}

void MainWindow::rememberFolder(const QString& kind, const QString& path) {
    QSettings().setValue("folders/" + kind, QFileInfo(path).absolutePath());
}

bool MainWindow::maybeSave() {
    if (!m_doc->isModified() || !m_modalDialogs) return true;
    const auto answer = QMessageBox::warning(
        this, tr("Unsaved changes"),
        tr("%1 has unsaved changes. Save them?").arg(m_doc->displayName()),
        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
    if (answer == QMessageBox::Save) return save();
    return answer == QMessageBox::Discard;
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (!maybeSave()) {
        event->ignore();
        return;
    }
    QSettings settings;
    saveWindowPlace(this, settings);
    m_sim->stop();
    m_recovery->autosaver()->discard();  // a normal quit leaves no autosave behind
    event->accept();
}

int MainWindow::undoBudgetMB() const {
    return std::clamp(QSettings().value("undo/budgetMB", int(kDefaultUndoBudgetMB)).toInt(), 16,
                      65536);
}

void MainWindow::setUndoBudgetMB(int mb) {
    QSettings().setValue("undo/budgetMB", std::clamp(mb, 16, 65536));
    m_doc->undoStack()->setMemoryBudget(size_t(undoBudgetMB()) << 20);
}

}  // namespace drapery
