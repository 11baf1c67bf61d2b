#include "io/autosave.h"

#include "io/atomic_file.h"
#include "io/project_io.h"

#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QStandardPaths>
#include <QUuid>

#include <algorithm>

namespace drapery {

namespace {
QString lockFor(const QString& autosave) { return autosave.left(autosave.size() - int(strlen(".drapery"))) + ".lock"; }
QString sideFor(const QString& autosave) { return autosave.left(autosave.size() - int(strlen(".drapery"))) + ".origin"; }
}  // namespace

QString Autosaver::defaultDirectory() {
    return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/autosave";
}

Autosaver::Autosaver(const Document* doc, const QString& dir) : m_doc(doc), m_dir(dir.isEmpty() ? defaultDirectory() : dir) {
    QDir().mkpath(m_dir);
    const QString base = m_dir + "/session-" + QUuid::createUuid().toString(QUuid::WithoutBraces);
    m_path = base + ".drapery";
    m_lock = std::make_unique<QLockFile>(base + ".lock");
    m_lock->setStaleLockTime(0);  // only a dead owner makes it stale, never its age
    m_lock->tryLock(0);
}

Autosaver::~Autosaver() = default;  // the lock goes with the session; an unsaved autosave stays for recovery

bool Autosaver::saveNow(QString* error) {
    if (!m_doc->isModified()) {
        discard();  // back at the saved state: nothing to recover
        return true;
    }
    try {
        saveProject(m_path.toStdString(), m_doc->mesh(), m_doc->state());
        QFile side(sideFor(m_path));
        if (side.open(QIODevice::WriteOnly | QIODevice::Truncate)) side.write(m_doc->filePath().toUtf8());
        QFile::remove(m_path + "~");  // the project writer's backup of the previous autosave
        return true;
    } catch (const std::exception& e) {
        if (error) *error = QString::fromStdString(e.what());
        return false;
    }
}

void Autosaver::discard() {
    QFile::remove(m_path);
    QFile::remove(m_path + "~");
    QFile::remove(sideFor(m_path));
}

QStringList Autosaver::orphaned(const QString& dirPath) {
    const QDir dir(dirPath.isEmpty() ? defaultDirectory() : dirPath);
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
