#include "background_jobs.h"

#include <QApplication>
#include <QFutureWatcher>
#include <QKeyEvent>
#include <QLabel>
#include <QProgressBar>
#include <QStatusBar>
#include <QTimer>
#include <QToolButton>
#include <QtConcurrent/QtConcurrentRun>

#include "document.h"
#include "errors.h"

namespace drapery {

namespace {
// What a job's work left: nothing (done), cancelled, or why it failed.
struct WorkOutcome {
    bool cancelled = false;
    QString error;
};
}  // namespace

struct BackgroundJobs::Running {
    Job job;
    QPointer<Document> doc;
    std::shared_ptr<JobControl> control = std::make_shared<JobControl>();
    QFutureWatcher<WorkOutcome> watcher;
};

BackgroundJobs::BackgroundJobs(QStatusBar* bar, QObject* parent)
    : QObject(parent),
      m_bar(bar),
      m_label(new QLabel(bar)),
      m_progress(new QProgressBar(bar)),
      m_cancel(new QToolButton(bar)),
      m_poll(new QTimer(this)) {
    m_progress->setObjectName("JobProgress");
    m_progress->setRange(0, 100);
    m_progress->setMaximumWidth(160);
    m_cancel->setObjectName("JobCancel");
    m_cancel->setText(tr("Cancel"));
    m_cancel->setToolTip(tr("Stop this work (Esc); nothing changes"));
    bar->addPermanentWidget(m_label);
    bar->addPermanentWidget(m_progress);
    bar->addPermanentWidget(m_cancel);
    for (QWidget* w : {static_cast<QWidget*>(m_label), static_cast<QWidget*>(m_progress),
                       static_cast<QWidget*>(m_cancel)})
        w->hide();
    connect(m_cancel, &QToolButton::clicked, this, &BackgroundJobs::cancel);
    m_poll->setInterval(50);
    connect(m_poll, &QTimer::timeout, this, &BackgroundJobs::showProgress);
    qApp->installEventFilter(this);
}

BackgroundJobs::~BackgroundJobs() {
    qApp->removeEventFilter(this);
    for (auto& r : m_running) {
        r->control->cancel();
        r->watcher.waitForFinished();
    }
}

bool BackgroundJobs::busy() const {
    return m_foreground != nullptr;
}

bool BackgroundJobs::start(Job job, Document* doc) {
    if (!job.quiet && m_foreground) {
        m_bar->showMessage(
            tr("%1 is still running: wait for it or cancel it (Esc)").arg(m_foreground->job.title),
            6000);
        return false;
    }
    auto running = std::make_unique<Running>();
    Running* r = running.get();
    r->job = std::move(job);
    r->doc = doc;
    connect(&r->watcher, &QFutureWatcher<WorkOutcome>::finished, this, [this, r] { done(r); });
    r->watcher.setFuture(
        QtConcurrent::run([work = r->job.work, control = r->control]() -> WorkOutcome {
            WorkOutcome o;
            try {
                if (work) work(*control);
            } catch (const OperationCancelled&) {
                o.cancelled = true;
            } catch (const std::exception& e) {
                o.error = QString::fromStdString(e.what());
            }
            if (control->cancelled()) o.cancelled = true;
            return o;
        }));
    if (!r->job.quiet) {
        m_foreground = r;
        m_label->setText(r->job.title + QChar(0x2026));
        m_progress->setValue(0);
        m_label->show();
        m_progress->show();
        m_cancel->setText(r->job.cancelKeepsResult ? tr("Stop") : tr("Cancel"));
        m_cancel->setVisible(r->job.cancellable);
        m_poll->start();
        QApplication::setOverrideCursor(Qt::BusyCursor);
    }
    m_running.push_back(std::move(running));
    return true;
}

void BackgroundJobs::showProgress() {
    if (m_foreground) m_progress->setValue(int(m_foreground->control->fraction() * 100));
}

void BackgroundJobs::cancel() {
    if (m_foreground && m_foreground->job.cancellable) m_foreground->control->cancel();
}

void BackgroundJobs::done(Running* r) {
    WorkOutcome outcome = r->watcher.result();
    // A cancel asked for after the work ended but before it landed still cancels.
    if (r->control->cancelled()) outcome.cancelled = true;
    if (r == m_foreground) {
        m_foreground = nullptr;
        m_poll->stop();
        m_label->hide();
        m_progress->hide();
        m_cancel->hide();
        QApplication::restoreOverrideCursor();
    }
    const QString title = r->job.title;
    std::function<JobResult()> finish = std::move(r->job.finish);
    std::function<void(bool)> after = std::move(r->job.after);
    const bool keep = r->job.cancelKeepsResult;
    QPointer<Document> doc = r->doc;
    m_running.remove_if([r](const std::unique_ptr<Running>& p) { return p.get() == r; });
    bool landed = false;
    if (outcome.cancelled && !keep) {
        emit cancelled(title);
    } else if (!outcome.error.isEmpty()) {
        emit failed(title, outcome.error);
    } else if (doc) {  // else the document went while the job ran
        try {
            JobResult result = finish ? finish() : JobResult{};
            landed = result.command != nullptr;
            if (result.command) doc->undoStack()->push(result.command.release());
            emit succeeded(title, result.summary);
        } catch (const std::exception& e) {
            emit failed(title, QString::fromStdString(e.what()));
        }
    }
    if (after) after(landed);
}

void BackgroundJobs::waitForAll() {
    while (!m_running.empty()) {
        Running* r = m_running.front().get();
        r->watcher.waitForFinished();
        done(r);  // the watcher's queued finished() no longer finds it
    }
}

bool BackgroundJobs::eventFilter(QObject* watched, QEvent* event) {
    if (event->type() == QEvent::KeyPress && m_foreground && m_foreground->job.cancellable &&
        static_cast<QKeyEvent*>(event)->key() == Qt::Key_Escape) {
        cancel();
        return true;
    }
    return QObject::eventFilter(watched, event);
}

}  // namespace drapery
