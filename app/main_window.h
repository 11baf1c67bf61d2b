#pragma once
// The editor's main window: menus, the 3D view, the History dock, the status bar, settings.

#include <QMainWindow>
#include <functional>
#include <map>
#include <memory>

#include "cloth_view.h"
#include "document.h"
#include "folds/fold_builder.h"
#include "geometry/remeshing.h"
#include "geometry/smoothing.h"

class QAction;
class QLabel;
class QMenu;
class QUndoCommand;
class QUndoView;

namespace drapery {

class FoldListPanel;
class FoldShapePanel;
class Autosaver;
class SimulationPanel;
struct SimulationStats;
class SketchImportPanel;
class SketchImport;
class SimulationController;
class MeshActions;
class ToolBox;
class Recovery;
class RecentFilesMenu;
class BodiesMenu;
class BookmarksMenu;
class BackgroundJobs;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    Document* document() const { return m_doc; }
    ClothView* view() const { return m_view; }

    // Each reports failures to the user and returns false, leaving the document as it was.
    // A file of at least backgroundOpenBytes() is read by a background job (progress, Cancel):
    // openFile then returns whether the job started, and the document changes when it ends.
    bool openFile(const QString& path);
    qint64 backgroundOpenBytes() const { return m_backgroundOpenBytes; }
    void setBackgroundOpenBytes(qint64 bytes) { m_backgroundOpenBytes = bytes; }
    // Opens the backup of a project that could not be opened (Document::openBackup).
    bool openBackup(const QString& path);
    bool openEmbedded(const QString& name);
    bool saveTo(const QString& path);
    bool exportMeshTo(const QString& path);
    // The current view as PNG or JPEG (by extension) at the given size; PNG may be transparent.
    // SVG: the fold lines of the view (line art) as vectors. ORA: its layers for painting
    // programs (and, with layerFolder, as PNG files too). Rendered now, written by a
    // background job; false (with a message) when refused.
    bool exportImage(const QString& path, const QSize& size, bool transparent,
                     bool layerFolder = false);
    // Where a save dialog of this kind ("image", "mesh", "project") starts: the folder last
    // chosen in one, else the project's folder, else Documents; named after the project.
    QString suggestedPath(const QString& kind, const QString& extension) const;
    void rememberFolder(const QString& kind, const QString& path);
    // Remesh and smooth (Mesh menu), the remesh as a background job.
    MeshActions* meshActions() const { return m_mesh; }
    // Long work running in the background (status-bar progress).
    BackgroundJobs* jobs() const { return m_jobs; }

    // Simulation: Run (frames = the panel's count), Stop; the run becomes one "Simulate" step.
    bool startSimulation(int frames, bool realTime = true);
    void stopSimulation();
    SimulationController* simulation() const { return m_sim; }
    SimulationPanel* simulationPanel() const { return m_simPanel; }
    // The view's tools and the eraser's selection.
    ToolBox* tools() const { return m_tools; }

    // Importing a drawing as folds (File → Import Sketch Image, the Sketch Import dock).
    SketchImport* sketchImport() const { return m_sketch; }
    SketchImportPanel* sketchPanel() const { return m_sketchPanel; }
    BodiesMenu* bodies() const { return m_bodies; }
    QAction* pinAction() const { return m_pinAction; }
    // Camera bookmarks (saved in the project).
    BookmarksMenu* bookmarks() const { return m_bookmarks; }
    // Autosave and crash recovery (app/recovery.h).
    Recovery* recovery() const { return m_recovery; }

    FoldListPanel* foldList() const { return m_foldList; }
    FoldShapePanel* foldShape() const { return m_foldShape; }
    QAction* sketchAction() const { return m_sketchAction; }

    // The last error shown to the user (for tests); with modal dialogs off (tests), errors go only
    // here and to the status bar.
    QString lastError() const { return m_lastError; }
    void setModalDialogs(bool on) { m_modalDialogs = on; }
    // The undo memory budget (settings key "undo/budgetMB", 16 to 65536 MB).
    int undoBudgetMB() const;
    void setUndoBudgetMB(int mb);
    QUndoView* historyView() const { return m_history; }

protected:
    void closeEvent(QCloseEvent* event) override;

private slots:
    void newDocument();
    void openDialog();
    void importDialog();
    bool save();
    bool saveAsDialog();
    void exportDialog();
    void exportImageDialog();

private:
    bool openInBackground(const QString& path);
    // For an imported mesh: asks (modal, unless turned off) or takes the remembered up axis and
    // unit, and applies them; false when the user cancels.
    bool chooseImportOptions(const QString& path, Document::Opened& opened);
    // Makes the document what was read, with the status line and (dialogs) the repairs and the
    // remesh offer.
    void landOpened(const QString& path, Document::Opened opened, bool dialogs);
    // Reports a failed open; for a damaged project with a backup, offers the backup.
    bool openFailed(const QString& path, const std::string& why, bool damaged);
    void createDocks();
    void createRooms();
    void connectPanels();
    // Its message() to the status bar, its failed() to showError.
    template <class Reporter>
    void listen(Reporter* reporter);
    std::vector<class QDockWidget*> m_docks;
    void createActions();
    void createFileMenu();
    void createEditMenu();
    void createMeshMenu();
    void createFoldsMenu();
    void createSimulationMenu();
    void createViewMenu();
    void createToolBar();
    QAction* m_undoAction = nullptr;
    QAction* m_redoAction = nullptr;
    void updateTitle();
    void updateStatus();
    bool maybeSave();
    void showError(const QString& title, const QString& message);
    std::string thumbnailPng();
    // Highlights a fold in the view and edits it in the Fold Shape panel (-1: new folds).
    void showFold(int32_t id);
    void syncToolActions(ToolId tool);

    Document* m_doc;
    ClothView* m_view;
    QUndoView* m_history;
    QLabel* m_counts;
    RecentFilesMenu* m_recent = nullptr;
    FoldListPanel* m_foldList;
    FoldShapePanel* m_foldShape;
    QAction* m_sketchAction = nullptr;
    QAction* m_concaveAction = nullptr;
    QAction* m_pinAction = nullptr;
    QAction* m_lassoAction = nullptr;
    QAction* m_brushAction = nullptr;
    QAction* m_smoothBrushAction = nullptr;
    QAction* m_fairAction = nullptr;
    BodiesMenu* m_bodies = nullptr;
    BookmarksMenu* m_bookmarks = nullptr;
    SimulationPanel* m_simPanel;
    SketchImportPanel* m_sketchPanel = nullptr;
    SketchImport* m_sketch = nullptr;
    class QDockWidget* m_sketchDock = nullptr;
    QAction* m_overlayAction = nullptr;
    // A checkable action that selects a ClothView tool (and goes back to Navigate when unchecked).
    QAction* addToolAction(QMenu* menu, const QString& text, const char* name, const char* shortcut,
                           ToolId tool, const QString& toolTip, const QString& hint);
    SimulationController* m_sim;
    MeshActions* m_mesh = nullptr;
    ToolBox* m_tools;
    std::map<ToolId, QAction*> m_toolActions;
    Recovery* m_recovery = nullptr;
    QString m_lastError;
    QString m_lastImage;  // the last image exported, where the next Export Image starts
    bool m_modalDialogs = true;
    // 16 MB: about 200,000 faces of OBJ, under half a second to read.
    qint64 m_backgroundOpenBytes = qint64(16) << 20;
    BackgroundJobs* m_jobs;
};

}  // namespace drapery
