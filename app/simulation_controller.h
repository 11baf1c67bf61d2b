#pragma once
// Runs the document's cloth simulation (STYLE.md rule 6) as a background job: a ClothSolver steps
// on a worker at up to 60 frames a second of wall time, so the cloth moves at its natural speed,
// while a display timer shows the newest frame in the view and its figures in the Simulation
// panel. Parameter changes reach the running solver between frames. Stop ends the run early and
// keeps it; either way the run becomes one "Simulate" step. An edit of the cloth during the run
// (its vertices, faces, pins or bodies) stops it and discards it; a diverging run stops, says
// why and leaves the cloth as it was.

#include <QObject>
#include <functional>
#include <memory>

class QTimer;

namespace drapery {

class BackgroundJobs;
class ClothView;
class Document;
class SimulationPanel;
struct SimulationStats;

class SimulationController : public QObject {
    Q_OBJECT
public:
    SimulationController(Document* doc, ClothView* view, SimulationPanel* panel,
                         BackgroundJobs* jobs, QObject* parent = nullptr);
    ~SimulationController() override;

    // frames == 0 runs until stopped. realTime == false runs as fast as it can (Step, tests).
    // False, with failed(), for parameters or bodies the solver refuses, or other running work.
    bool start(int frames, bool realTime = true);
    void stop();
    bool running() const { return m_run != nullptr; }
    // Stops a run and lands its result now (before a remesh that starts from it).
    void finishNow();
    // Asked before a run that needs many sub-steps a frame, with its expected cost; false
    // cancels the start. Without one, such runs start at once (tests, the CLI's way).
    void setConfirmation(std::function<bool(const QString&)> ask) { m_confirm = std::move(ask); }

signals:
    void message(const QString& text, int timeoutMs);
    void failed(const QString& title, const QString& message);
    // The run ended and its result landed, was discarded or was refused.
    void finished();

private:
    struct Run;
    void showFrame();
    void showStats(const SimulationStats& stats);
    void onDocumentChanged(unsigned changes);

    Document* m_doc;
    ClothView* m_view;
    SimulationPanel* m_panel;
    BackgroundJobs* m_jobs;
    std::shared_ptr<Run> m_run;  // while a run is going
    QTimer* m_frameTimer;
    bool m_applying = false;
    std::function<bool(const QString&)>
        m_confirm;  // our own Simulate push, not an edit during the run
};

}  // namespace drapery
