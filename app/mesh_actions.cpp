#include "mesh_actions.h"

#include <QDialog>
#include <QMessageBox>
#include <cmath>

#include "background_jobs.h"
#include "document.h"
#include "geometry/mesh_quality.h"
#include "geometry_commands.h"
#include "mesh/mesh_stats.h"
#include "mesh_dialogs.h"
#include "simulation_controller.h"

namespace drapery {

MeshActions::MeshActions(Document* doc, BackgroundJobs* jobs, SimulationController* simulation,
                         QWidget* window)
    : QObject(window), m_doc(doc), m_jobs(jobs), m_simulation(simulation), m_window(window) {}

bool MeshActions::remesh(const RemeshParams& params) {
    if (m_jobs->busy() && !m_simulation->running()) return false;
    // A live run ends first and becomes its own undo step; the remesh then starts from it.
    m_simulation->finishNow();
    return m_jobs->start(makeRemeshJob(m_doc, params), m_doc);
}

bool MeshActions::remeshing() const {
    return m_jobs->busy();
}

void MeshActions::cancelRemesh() {
    m_jobs->cancel();
}

bool MeshActions::smooth(const SmoothParams& params) {
    try {
        m_doc->undoStack()->push(makeSmoothCommand(m_doc, params).release());
        return true;
    } catch (const std::exception& e) {
        emit failed(tr("Cannot smooth"), QString::fromStdString(e.what()));
        return false;
    }
}

bool MeshActions::orient(Axis axis, int quarterTurns) {
    if (m_simulation && m_simulation->running()) {
        emit failed(tr("Cannot orient"), tr("Stop the simulation first"));
        return false;
    }
    try {
        m_doc->undoStack()->push(makeOrientCommand(m_doc, axis, quarterTurns).release());
        return true;
    } catch (const std::exception& e) {
        emit failed(tr("Cannot orient"), QString::fromStdString(e.what()));
        return false;
    }
}

void MeshActions::remeshDialog() {
    RemeshDialog dialog(m_doc->mesh(), m_window);
    if (dialog.exec() == QDialog::Accepted) remesh(dialog.params());
}

void MeshActions::smoothDialog() {
    SmoothDialog dialog(m_window);
    if (dialog.exec() == QDialog::Accepted) smooth(dialog.params());
}

void MeshActions::offerRemeshIfPoor(bool modal) {
    const MeshStats stats = computeStats(m_doc->mesh());
    const MeshQuality q = measureQuality(m_doc->mesh(), stats.meanEdgeLength);
    const bool poor = q.shareAngleAbove20 < 0.9 || q.shareInRange < 0.6;
    if (!poor || !modal) return;
    // Offered at a resolution fit for simulation, never coarser than the mesh is.
    const RemeshParams params = simulationRemeshParams(m_doc->mesh());
    const double vertices = faceCountForEdgeLength(m_doc->mesh(), params.edgeLength) / 2;
    const double metres = params.edgeLength * m_doc->state().cloth.metresPerUnit;
    const auto answer = QMessageBox::question(
        m_window, tr("Remesh for simulation?"),
        tr("This mesh has %1% of its triangles with an angle under 20° and %2% of its edges far "
           "from the mean length, which makes the cloth simulation and fold building less "
           "stable.\n\nRemesh it now to even triangles, about %3 vertices at an edge length of "
           "%4 cm (one undoable step)?")
            .arg(int(std::round((1 - q.shareAngleAbove20) * 100)))
            .arg(int(std::round((1 - q.shareInRange) * 100)))
            .arg(int(std::round(std::max(vertices, double(stats.vertices)) / 10) * 10))
            .arg(metres * 100, 0, 'g', 3));
    if (answer == QMessageBox::Yes) remesh(params);
}

}  // namespace drapery
