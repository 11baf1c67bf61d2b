#include "recovery.h"

#include <QDateTime>
#include <QFileInfo>
#include <QMessageBox>
#include <QSettings>
#include <QTimer>
#include <algorithm>

#include "autosave.h"
#include "background_jobs.h"
#include "document.h"
#include "io/project_io.h"

namespace drapery {

Recovery::Recovery(Document* doc, BackgroundJobs* jobs, QWidget* window)
    : QObject(window),
      m_doc(doc),
      m_jobs(jobs),
      m_window(window),
      m_autosaver(std::make_unique<Autosaver>(doc)),
      m_timer(new QTimer(this)) {
    const int minutes = std::max(1, QSettings().value("autosave/minutes", 2).toInt());
    m_timer->setInterval(minutes * 60 * 1000);
    connect(m_timer, &QTimer::timeout, this, &Recovery::saveInBackground);
    m_timer->start();
}

Recovery::~Recovery() = default;

bool Recovery::saveNow() {
    QString error;
    if (m_autosaver->saveNow(&error)) return true;
    emit message(tr("Autosave failed: %1").arg(error), 10000);
    return false;
}

void Recovery::saveInBackground() {
    // A quiet job: editing goes on while the copy is encoded and written.
    std::function<QString()> write = m_autosaver->backgroundWrite();
    if (!write) return;
    auto error = std::make_shared<QString>();
    Job job;
    job.title = tr("Autosave");
    job.quiet = true;
    job.cancellable = false;
    job.work = [write, error](JobControl&) { *error = write(); };
    job.finish = [error] {
        return JobResult{nullptr,
                         error->isEmpty() ? QString() : tr("Autosave failed: %1").arg(*error)};
    };
    m_jobs->start(std::move(job), m_doc);
}

bool Recovery::recover(const QString& autosave) {
    try {
        ProjectData data = loadProject(autosave.toStdString());
        const QString original = Autosaver::originalPath(autosave);
        m_doc->reset(std::move(data.mesh), std::move(data.state), original);
        m_doc->markUnsaved();
        Autosaver::remove(autosave);
        emit message(tr("Recovered unsaved work; save it to keep it"), 10000);
        return true;
    } catch (const std::exception& e) {
        emit failed(tr("Cannot recover"), QString::fromStdString(e.what()));
        return false;
    }
}

void Recovery::offer(bool modal) {
    const QStringList found = Autosaver::orphaned(m_autosaver->directory());
    if (found.isEmpty() || !modal) return;
    const QString newest = found.first();
    const QString original = Autosaver::originalPath(newest);
    const auto answer = QMessageBox::question(
        m_window, tr("Recover unsaved work?"),
        tr("Drapery did not close properly. Unsaved work on %1 from %2 was kept. Recover it?")
            .arg(original.isEmpty() ? tr("an untitled cloth") : QFileInfo(original).fileName(),
                 QFileInfo(newest).lastModified().toString()),
        QMessageBox::Yes | QMessageBox::Discard | QMessageBox::Ignore, QMessageBox::Yes);
    if (answer == QMessageBox::Yes)
        recover(newest);
    else if (answer == QMessageBox::Discard)
        Autosaver::remove(newest);
}

}  // namespace drapery
