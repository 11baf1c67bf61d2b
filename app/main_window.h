#pragma once
// The editor's main window: menus, the 3D view, the History dock, the status bar, settings.

#include "document.h"
#include "geometry/remeshing.h"
#include "geometry/smoothing.h"

#include <QMainWindow>

class QAction;
class QLabel;
class QMenu;
class QUndoView;

namespace drapery {

class ClothView;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    Document* document() const { return m_doc; }
    ClothView* view() const { return m_view; }

    // Each reports failures to the user and returns false, leaving the document as it was.
    bool openFile(const QString& path);
    bool openEmbedded(const QString& name);
    bool saveTo(const QString& path);
    bool exportMeshTo(const QString& path);
    // Run a remesh or smooth and push it as one undoable step; false (with a message) on failure.
    bool remesh(const RemeshParams& params);
    bool smooth(const SmoothParams& params);

    // The last error shown to the user (for tests); with modal dialogs off (tests), errors go only
    // here and to the status bar.
    QString lastError() const { return m_lastError; }
    void setModalDialogs(bool on) { m_modalDialogs = on; }

protected:
    void closeEvent(QCloseEvent* event) override;

private slots:
    void newDocument();
    void openDialog();
    void importDialog();
    bool save();
    bool saveAsDialog();
    void exportDialog();
    void remeshDialog();
    void smoothDialog();

private:
    void createActions();
    void updateTitle();
    void updateStatus();
    void addRecentFile(const QString& path);
    void rebuildRecentMenu();
    bool maybeSave();
    void offerRemeshIfPoor();
    void showError(const QString& title, const QString& message);
    std::string thumbnailPng();

    Document* m_doc;
    ClothView* m_view;
    QUndoView* m_history;
    QLabel* m_counts;
    QMenu* m_recentMenu = nullptr;
    QString m_lastError;
    bool m_modalDialogs = true;
};

}  // namespace drapery
