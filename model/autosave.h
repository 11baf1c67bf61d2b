#pragma once
// Autosave and crash recovery. Each running editor owns one session in the autosave folder: a
// project file written atomically from time to time while there is unsaved work, and a lock file
// (QLockFile: process id and host) held for as long as the session lives. A session whose lock is
// stale — its editor crashed or was killed — is what the next start offers to recover. A normal
// quit (or saving the work) removes the session's files. Two editors never share a session.

#include <QLockFile>
#include <QString>
#include <QStringList>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>

#include "document.h"

namespace drapery {

class Autosaver {
public:
    // dir empty: the user's data folder (QStandardPaths::AppDataLocation)/autosave.
    explicit Autosaver(const Document* doc, const QString& dir = {});
    ~Autosaver();

    // Writes the document if it has unsaved work; false (with the reason) when the write failed.
    bool saveNow(QString* error = nullptr);
    // The same without blocking editing: the document is copied now (a few milliseconds on the
    // default models) into a write to run on any thread (the editor's background jobs), which
    // gives an empty string or why it failed. Empty (nothing to run) when there is no unsaved
    // work or the previous write has not run yet. saveNow(), discard() and the destructor wait
    // for a write under way, and discard() drops one not yet begun.
    std::function<QString()> backgroundWrite();
    void wait();
    // Removes this session's autosave (the work was saved or deliberately discarded).
    void discard();
    QString path() const { return m_path; }
    QString directory() const { return m_dir; }

    // Autosaves of sessions whose editor is no longer running, newest first. Removes the lock
    // files such sessions left without an autosave.
    static QStringList orphaned(const QString& dir = {});
    // The original file of an autosave (empty for untitled work), from its side file.
    static QString originalPath(const QString& autosave);
    // Removes an orphaned autosave and its side files once it was recovered or declined.
    static void remove(const QString& autosave);
    static QString defaultDirectory();

private:
    const Document* m_doc;
    QString m_dir, m_path;
    std::unique_ptr<QLockFile> m_lock;
    // Shared with the writes handed out, which may outlive this object.
    struct Shared {
        std::mutex mutex;                     // held while a write runs
        std::atomic<uint64_t> generation{0};  // bumped by discard()
        std::atomic<bool> pending{false};     // a write was handed out and has not run
    };
    std::shared_ptr<Shared> m_shared = std::make_shared<Shared>();
};

}  // namespace drapery
