#pragma once
// Long work as a job (STYLE.md rule 6): `work` runs on any thread on data it was handed (never a
// Document), reporting progress and watching for a cancel through its JobControl; `finish` then
// runs on the document's thread and makes the command to push (or none, for work that changes no
// document) and a line for the user. drapery-cli runs a job at once (runJobNow); the editor runs
// every job through one background helper (app/background_jobs.h) that shows progress and
// cancels. A job whose document changed meanwhile refuses in finish, so a result never lands on a
// cloth it was not computed from.

#include <QString>
#include <QUndoCommand>
#include <atomic>
#include <functional>
#include <memory>

namespace drapery {

class JobControl {
public:
    // The share done (0..1); false once the job is cancelled, so `if (!c.progress(f)) throw
    // OperationCancelled()` ends the work.
    bool progress(double fraction) {
        m_fraction.store(fraction);
        return !m_cancel.load();
    }
    double fraction() const { return m_fraction.load(); }
    void cancel() { m_cancel.store(true); }
    bool cancelled() const { return m_cancel.load(); }

private:
    std::atomic<bool> m_cancel{false};
    std::atomic<double> m_fraction{0};
};

struct JobResult {
    std::unique_ptr<QUndoCommand> command;  // null: nothing to push
    QString summary;                        // for the status bar or the CLI's report
};

struct Job {
    QString title;            // "Remeshing 12960 faces"
    bool cancellable = true;  // shows a Cancel button and answers Esc
    bool quiet = false;       // no progress shown (autosave)
    // A cancel ends the work early but keeps what it made (a simulation's Stop): finish still
    // runs. Otherwise a cancelled job changes nothing.
    bool cancelKeepsResult = false;
    std::function<void(JobControl&)> work;
    std::function<JobResult()> finish;
    // Last, on the document's thread, whatever the outcome: landed is true when finish's command
    // was pushed.
    std::function<void(bool landed)> after;
};

// Runs the job on this thread: work, then finish. Throws what either throws.
JobResult runJobNow(Job& job, JobControl* control = nullptr);

}  // namespace drapery
