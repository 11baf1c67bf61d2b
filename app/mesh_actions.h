#pragma once
// Mesh → Remesh… and Smooth…: the dialogs, the remesh as a background job (a live simulation
// ends first, as its own step), smoothing as one command, and the offer to remesh an imported
// mesh whose triangles would simulate poorly (the paper remeshes before the first simulation).

#include <QObject>

#include "geometry/orient.h"
#include "geometry/remeshing.h"
#include "geometry/smoothing.h"

class QWidget;

namespace drapery {

class BackgroundJobs;
class Document;
class SimulationController;

class MeshActions : public QObject {
    Q_OBJECT
public:
    // Dialogs open over `window`.
    MeshActions(Document* doc, BackgroundJobs* jobs, SimulationController* simulation,
                QWidget* window);

    // Starts a remesh as a background job (progress in the status bar, Esc or Cancel stops it);
    // it becomes one undo step when it ends. False when other long work is running.
    bool remesh(const RemeshParams& params);
    bool remeshing() const;
    void cancelRemesh();
    // One undo step; false, with failed(), when the parameters are refused.
    bool smooth(const SmoothParams& params);
    // Mesh → Orient: the document turned by quarterTurns × 90° about `axis`, one undo step.
    bool orient(Axis axis, int quarterTurns);
    void remeshDialog();
    void smoothDialog();
    // Asks (modal only) whether to remesh a mesh with many thin or uneven triangles.
    void offerRemeshIfPoor(bool modal);

signals:
    void message(const QString& text, int timeoutMs);
    void failed(const QString& title, const QString& message);

private:
    Document* m_doc;
    BackgroundJobs* m_jobs;
    SimulationController* m_simulation;
    QWidget* m_window;
};

}  // namespace drapery
