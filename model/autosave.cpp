#include "autosave.h"

#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QStandardPaths>
#include <QUuid>
#include <algorithm>

#include "io/atomic_file.h"
#include "io/project_io.h"

namespace drapery {

namespace {
QString lockFor(const QString& autosave) {
    return autosave.left(autosave.size() - int(strlen(".drapery"))) + ".lock";
}
QString sideFor(const QString& autosave) {
    return autosave.left(autosave.size() - int(strlen(".drapery"))) + ".origin";
}
}  // namespace

QString Autosaver::defaultDirectory() {
    return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/autosave";
}

Autosaver::Autosaver(const Document* doc, const QString& dir)
    : m_doc(doc), m_dir(dir.isEmpty() ? defaultDirectory() : dir) {
    QDir().mkpath(m_dir);
    const QString base = m_dir + "/session-" + QUuid::createUuid().toString(QUuid::WithoutBraces);
    m_path = base + ".drapery";
    m_lock = std::make_unique<QLockFile>(base + ".lock");
    m_lock->setStaleLockTime(0);  // only a dead owner makes it stale, never its age
    m_lock->tryLock(0);
}

Autosaver::~Autosaver() {
    wait();
}  // the lock goes with the session; an unsaved autosave stays for recovery

void Autosaver::wait() {
    const std::lock_guard lock(m_shared->mutex);  // a write under way ends first
}

namespace {

// Writes one autosave: the project, then the side file naming the original.
QString writeAutosave(const QString& path, const ClothMesh& mesh, const ProjectState& state,
                      const QString& original) {
    try {
        saveProject(path.toStdString(), mesh, state);
        QFile side(sideFor(path));
        if (side.open(QIODevice::WriteOnly | QIODevice::Truncate)) side.write(original.toUtf8());
        QFile::remove(path + "~");  // the project writer's backup of the previous autosave
        return {};
    } catch (const std::exception& e) {
        return QString::fromStdString(e.what());
    }
}

}  // namespace

std::function<QString()> Autosaver::backgroundWrite() {
    if (m_shared->pending.load()) return {};
    if (!m_doc->isModified()) {
        discard();
        return {};
    }
    m_shared->pending = true;
    return [shared = m_shared, generation = m_shared->generation.load(), path = m_path,
            mesh = m_doc->mesh(), state = m_doc->state(), original = m_doc->filePath()] {
        const std::lock_guard lock(shared->mutex);
        shared->pending = false;
        // Discarded since (the work was saved): the autosave must not come back.
        if (generation != shared->generation.load()) return QString();
        return writeAutosave(path, mesh, state, original);
    };
}

bool Autosaver::saveNow(QString* error) {
    if (!m_doc->isModified()) {
        discard();  // back at the saved state: nothing to recover
        return true;
    }
    const std::lock_guard lock(m_shared->mutex);
    const QString failure = writeAutosave(m_path, m_doc->mesh(), m_doc->state(), m_doc->filePath());
    if (error) *error = failure;
    return failure.isEmpty();
}

void Autosaver::discard() {
    // A write under way ends first, and one not yet begun is dropped: either would bring the
    // file back.
    const std::lock_guard lock(m_shared->mutex);
    ++m_shared->generation;
    QFile::remove(m_path);
    QFile::remove(m_path + "~");
    QFile::remove(sideFor(m_path));
}

QStringList Autosaver::orphaned(const QString& dirPath) {
    const QDir dir(dirPath.isEmpty() ? defaultDirectory() : dirPath);
    // A session that died with nothing unsaved left only its lock: those go (taking a dead
    // owner's lock and dropping it removes the file; a live session's cannot be taken).
    for (const QFileInfo& f : dir.entryInfoList({"session-*.lock"}, QDir::Files)) {
        const QString base = f.absoluteFilePath().chopped(int(strlen(".lock")));
        if (QFileInfo::exists(base + ".drapery")) continue;
        QLockFile lock(f.absoluteFilePath());
        lock.setStaleLockTime(0);
        if (lock.tryLock(0)) lock.unlock();
    }
    QFileInfoList files = dir.entryInfoList({"session-*.drapery"}, QDir::Files, QDir::Time);
    QStringList out;
    for (const QFileInfo& f : files) {
        QLockFile lock(lockFor(f.absoluteFilePath()));
        lock.setStaleLockTime(0);
        // Taking the lock works only when no live editor holds it (a dead owner's lock is stale).
        if (!lock.tryLock(0)) continue;
        lock.unlock();
        out << f.absoluteFilePath();
    }
    return out;
}

QString Autosaver::originalPath(const QString& autosave) {
    QFile side(sideFor(autosave));
    if (!side.open(QIODevice::ReadOnly)) return {};
    return QString::fromUtf8(side.readAll());
}

void Autosaver::remove(const QString& autosave) {
    QFile::remove(autosave);
    QFile::remove(autosave + "~");
    QFile::remove(sideFor(autosave));
    // The lock goes only if no live editor holds it (taking and dropping it removes a stale one).
    QLockFile lock(lockFor(autosave));
    lock.setStaleLockTime(0);
    if (lock.tryLock(0)) lock.unlock();
}

}  // namespace drapery
