#pragma once
// The editor's one way to run long work (commands/job.h): a job's work runs on a worker thread
// while the window keeps drawing and editing; its progress shows in the status bar with a Cancel
// button (Esc cancels too); when it ends, its finish runs here and the command it makes is pushed
// as one undo step, or the refusal is reported. One foreground job at a time (a second is
// refused, never nested); quiet jobs (autosave) run beside it unseen. No nested event loops.

#include <QObject>
#include <QPointer>
#include <list>
#include <memory>

#include "job.h"

class QLabel;
class QProgressBar;
class QStatusBar;
class QTimer;
class QToolButton;

namespace drapery {

class Document;

class BackgroundJobs : public QObject {
    Q_OBJECT
public:
    BackgroundJobs(QStatusBar* bar, QObject* parent = nullptr);
    ~BackgroundJobs() override;

    // Starts the job for this document; false, with a message, when a foreground job is running.
    bool start(Job job, Document* doc);
    bool busy() const;  // a foreground job is running
    void cancel();      // the foreground job
    // Waits for every job to end and delivers their results (shutdown and tests).
    void waitForAll();

signals:
    // A job's command was pushed (summary: what it did).
    void succeeded(const QString& title, const QString& summary);
    // It was cancelled or refused (its work threw, or its finish refused): nothing changed.
    void cancelled(const QString& title);
    void failed(const QString& title, const QString& message);

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    struct Running;
    void done(Running* running);
    void showProgress();

    QStatusBar* m_bar;
    QLabel* m_label;
    QProgressBar* m_progress;
    QToolButton* m_cancel;
    std::list<std::unique_ptr<Running>> m_running;
    Running* m_foreground = nullptr;
    QTimer* m_poll;
};

}  // namespace drapery
