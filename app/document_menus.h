#pragma once
// Menus bound to the Document: each reads what it lists from the document, rebuilds itself when
// that changes, and pushes its own commands. View's render actions (style, colours, switches and
// light, toon bands), View → Bookmarks (named cameras, saved in the project) and Simulation →
// Bodies (the colliders, on or off, and importing a body mesh); and File → Open Recent.

#include <QDialog>
#include <QMenu>

#include "project_state.h"

class QSlider;
class QSpinBox;

namespace drapery {

// File-dialog filters: every mesh format Drapery reads, one entry each it writes.
QString meshImportFilter();
QString meshExportFilter();

class ClothView;
class Document;

// Adds the style, colour, switch and light actions to a menu; dialogs open over dialogParent.
class RenderActions : public QObject {
    Q_OBJECT
public:
    RenderActions(Document* doc, QMenu* menu, QWidget* dialogParent);

private:
    Document* m_doc;
};

// View → Toon Bands: how many bands the toon style cuts the light into, and how soft their
// edges are.
class ToonBandsDialog : public QDialog {
    Q_OBJECT
public:
    ToonBandsDialog(const RenderSettings& render, QWidget* parent);
    void apply(RenderSettings& render) const;

private:
    QSpinBox* m_bands;
    QSlider* m_softness;
};

class BookmarksMenu : public QMenu {
    Q_OBJECT
public:
    BookmarksMenu(Document* doc, ClothView* view, QWidget* parent);
    // Saves the view's camera under this name (one undo step); false for an empty name.
    bool add(const QString& name);
    // Moves the view's camera there (not an edit); false for no such bookmark.
    bool goTo(int index);
    bool remove(int index);

private:
    void rebuild();
    Document* m_doc;
    ClothView* m_view;
};

class BodiesMenu : public QMenu {
    Q_OBJECT
public:
    BodiesMenu(Document* doc, QWidget* parent);
    bool setBodyEnabled(int index, bool enabled);
    // Adds a mesh file as a body (one undo step); false, with failed(), for a file that is no
    // usable body.
    bool importBody(const QString& path);

signals:
    void message(const QString& text, int timeoutMs);
    void failed(const QString& title, const QString& message);

private:
    void rebuild();
    Document* m_doc;
};

// File → Open Recent: the last eight files opened or saved (settings key "recentFiles").
class RecentFilesMenu : public QMenu {
    Q_OBJECT
public:
    explicit RecentFilesMenu(QWidget* parent);
    void add(const QString& path);

signals:
    void chosen(const QString& path);

private:
    void rebuild();
};

}  // namespace drapery
