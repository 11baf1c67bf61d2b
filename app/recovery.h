#pragma once
// Autosave and crash recovery in the editor (model/autosave.h keeps the files): unsaved work is
// written every few minutes (setting "autosave/minutes", default 2) by a quiet background job,
// and after a crash the next start offers to recover it, as unsaved work.

#include <QObject>
#include <memory>

class QTimer;
class QWidget;

namespace drapery {

class Autosaver;
class BackgroundJobs;
class Document;

class Recovery : public QObject {
    Q_OBJECT
public:
    // Dialogs open over `window`.
    Recovery(Document* doc, BackgroundJobs* jobs, QWidget* window);
    ~Recovery() override;

    Autosaver* autosaver() const { return m_autosaver.get(); }
    // Writes the autosave now; false (with message()) when the write failed.
    bool saveNow();
    // The timer's way: the write as a quiet background job.
    void saveInBackground();
    // Opens an autosave as unsaved work on its original file; false (with failed()) when it
    // cannot be read.
    bool recover(const QString& autosave);
    // Asks whether to recover work a crashed editor left behind (modal: false asks nothing).
    void offer(bool modal);

signals:
    void message(const QString& text, int timeoutMs);
    void failed(const QString& title, const QString& message);

private:
    Document* m_doc;
    BackgroundJobs* m_jobs;
    QWidget* m_window;
    std::unique_ptr<Autosaver> m_autosaver;
    QTimer* m_timer;
};

}  // namespace drapery
