#pragma once
// Document: one open Drapery project — the cloth mesh, the rest of the project state, the undo
// stack, the file it belongs to and whether it has unsaved changes. Views read it and subscribe to
// changed(); only commands (through DocumentCommand's key) may write it (STYLE.md rule 1).

#include <QObject>
#include <QString>
#include <memory>

#include "io/project_io.h"
#include "mesh/cloth_mesh.h"
#include "project_state.h"
#include "undo_stack.h"

namespace drapery {

class DocumentCommand;

// A key only DocumentCommand can make: the mutable accessors below take one, so code that is not
// a command cannot edit a document by accident.
class EditKey {
    friend class DocumentCommand;
    EditKey() = default;
};

class Document : public QObject {
    Q_OBJECT
public:
    enum Change : unsigned {
        Geometry = 1u << 0,  // vertex positions moved
        Topology = 1u << 1,  // vertices or faces added or removed
        Folds = 1u << 2,
        Pins = 1u << 3,
        Settings = 1u << 4,  // simulation parameters
        Colliders = 1u << 5,
        Render = 1u << 6,   // render settings, bookmarks
        Overlay = 1u << 7,  // the sketch image over the view
        All = 0xffu,
    };
    Q_DECLARE_FLAGS(ChangeSet, Change)

    explicit Document(QObject* parent = nullptr);

    const ClothMesh& mesh() const { return m_mesh; }
    const ProjectState& state() const { return m_state; }
    UndoStack* undoStack() { return &m_undo; }
    const UndoStack* undoStack() const { return &m_undo; }

    QString filePath() const { return m_path; }
    // Name for the title bar: the file name, or "Untitled".
    QString displayName() const;
    bool isModified() const { return !m_undo.isClean() || m_unsaved; }
    // Marks the whole document as unsaved work (a recovered autosave) until the next save.
    void markUnsaved();

    // Replaces the whole document (File → New, Open, Import). Not undoable; clears history.
    void reset(ClothMesh mesh, ProjectState state, const QString& path);
    // What opening a file found, for the user to read.
    struct OpenReport {
        std::vector<std::string> repairs;  // an imported mesh's repairs, one line per kind
        std::string units;                 // an imported mesh: the unit it is read in, and why
        std::vector<std::string> notes;    // a scene's meshes and the roles they were given
    };
    // A file read for opening: what the document becomes, and the report.
    struct Opened {
        ProjectData data;
        QString path;  // the project's path; empty for an imported mesh (new work)
        OpenReport report;
        // A glTF, FBX or COLLADA file: its meshes as read, and the roles `data` was built with
        // (rebuild() gives them others). Null for every other file.
        std::shared_ptr<const Scene> scene;
        std::vector<MeshRole> roles;
        QString source;  // the file read
    };
    // `opened` (a scene) built again with its meshes in other roles, as read (not turned).
    // Throws InvalidInputError when no mesh is cloth; `opened` is then untouched.
    static void rebuild(Opened& opened, const std::vector<MeshRole>& roles);
    // Reads a project or imports a mesh (by extension), on any thread, with progress (0..1;
    // false cancels). Throws on failure. An imported mesh's unit is guessed from its size
    // (guessLengthUnit).
    static Opened read(const QString& path, const ImportProgress& progress = {});
    // Becomes what was read (as reset does).
    void adopt(Opened opened);
    // read, then adopt: throws on failure, the document then untouched.
    OpenReport open(const QString& path);
    // Opens the backup "<path>~" of the project at `path` as that project, modified (so Save
    // writes it over the version at `path`, which could not be opened). Throws on failure.
    void openBackup(const QString& path);
    // Saves as a project at path (atomic, with a backup). The thumbnail is a PNG (may be empty).
    void save(const QString& path, const std::string& thumbnailPng = {});

    // The camera is view state: saving records it but moving it is not an edit.
    void setCamera(const CameraState& camera) { m_state.camera = camera; }

    // Mutable access, for commands only.
    ClothMesh& mesh(EditKey) { return m_mesh; }
    ProjectState& state(EditKey) { return m_state; }
    void notify(ChangeSet changes, EditKey) {
        if (changes & (Geometry | Topology | Folds | Pins)) ++m_revision;
        emit changed(changes);
    }
    // Counts the changes of the cloth itself (its vertices, faces, folds and pins; not settings,
    // bodies or the view): work computed from one revision fits only that revision.
    uint64_t revision() const { return m_revision; }

    // A fold id no fold in the document uses.
    int32_t nextFoldId() const;

signals:
    void changed(drapery::Document::ChangeSet changes);
    // The whole document was replaced (views re-read everything, reset the camera if asked).
    void replaced();
    void filePathChanged(const QString& path);
    void modifiedChanged(bool modified);

private:
    ClothMesh m_mesh;
    ProjectState m_state;
    UndoStack m_undo;
    QString m_path;
    bool m_unsaved = false;
    uint64_t m_revision = 0;
};

}  // namespace drapery

Q_DECLARE_OPERATORS_FOR_FLAGS(drapery::Document::ChangeSet)
