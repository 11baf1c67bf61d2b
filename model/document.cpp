#include "document.h"

#include <QFileInfo>

#include "errors.h"
#include "io/atomic_file.h"
#include "io/mesh_io.h"
#include "io/project_io.h"

namespace drapery {

Document::Document(QObject* parent) : QObject(parent) {
    m_undo.setMemoryBudget(kDefaultUndoBudgetMB << 20);
    connect(&m_undo, &QUndoStack::cleanChanged, this,
            [this](bool clean) { emit modifiedChanged(!clean || m_unsaved); });
}

QString Document::displayName() const {
    return m_path.isEmpty() ? tr("Untitled") : QFileInfo(m_path).fileName();
}

void Document::markUnsaved() {
    m_unsaved = true;
    emit modifiedChanged(true);
}

void Document::reset(ClothMesh mesh, ProjectState state, const QString& path) {
    m_undo.clear();
    m_unsaved = false;
    m_mesh = std::move(mesh);
    m_state = std::move(state);
    m_path = path;
    m_undo.setClean();
    ++m_revision;
    emit replaced();
    emit changed(All);
    emit filePathChanged(m_path);
    emit modifiedChanged(false);
}

Document::Opened Document::read(const QString& path, const ImportProgress& progress) {
    const std::string p = path.toStdString();
    if (isProjectPath(p)) return {loadProject(p, progress), path, {}, nullptr, {}, path};
    ImportReport report;
    std::string units;
    if (isSceneFile(p)) {
        // The scene is kept: the import options may give its meshes other roles.
        auto scene = std::make_shared<const Scene>(readScene(p, progressShare(progress, 0, 0.4)));
        std::vector<MeshRole> roles = guessRoles(*scene);
        // As read, not turned: the import options turn it (from the axis the file states).
        ProjectData data = sceneAsProject(*scene, roles, p, report, units,
                                          progressShare(progress, 0.4, 1), UpAxis{});
        return {std::move(data),
                QString(),
                {report.repairs, units + "; the Simulation panel's Mesh units changes it",
                 report.notes},
                std::move(scene),
                std::move(roles),
                path};
    }
    ProjectData data = importAsProject(p, report, units, progress);
    // An imported mesh is new work: it keeps no file path, so Save asks where to put the project.
    return {
        std::move(data),
        QString(),
        {report.repairs, units + "; the Simulation panel's Mesh units changes it", report.notes},
        nullptr,
        {},
        path};
}

void Document::rebuild(Opened& opened, const std::vector<MeshRole>& roles) {
    if (!opened.scene)
        throw InvalidInputError("only a glTF, FBX or COLLADA import has meshes to choose");
    ImportReport report;
    std::string units;
    ProjectData data = sceneAsProject(*opened.scene, roles, opened.source.toStdString(), report,
                                      units, {}, UpAxis{});
    opened.data = std::move(data);
    opened.roles = roles;
    opened.report = {report.repairs, units + "; the Simulation panel's Mesh units changes it",
                     report.notes};
}

void Document::adopt(Opened opened) {
    reset(std::move(opened.data.mesh), std::move(opened.data.state), opened.path);
}

Document::OpenReport Document::open(const QString& path) {
    Opened opened = read(path);
    const OpenReport report = opened.report;
    adopt(std::move(opened));
    return report;
}

void Document::openBackup(const QString& path) {
    ProjectData data = loadProject((path + "~").toStdString());
    reset(std::move(data.mesh), std::move(data.state), path);
    markUnsaved();  // the file at `path` still holds the damaged version
}

void Document::save(const QString& path, const std::string& thumbnailPng) {
    saveProject(path.toStdString(), m_mesh, m_state, thumbnailPng);
    if (m_path != path) {
        m_path = path;
        emit filePathChanged(m_path);
    }
    m_undo.setClean();
    if (m_unsaved) {
        m_unsaved = false;
        emit modifiedChanged(false);
    }
}

int32_t Document::nextFoldId() const {
    int32_t next = 1;
    for (const Fold& f : m_state.folds) next = std::max(next, f.id + 1);
    return next;
}

}  // namespace drapery
