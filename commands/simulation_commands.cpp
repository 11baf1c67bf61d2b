#include "simulation_commands.h"

#include <QObject>

#include "errors.h"

namespace drapery {

std::unique_ptr<QUndoCommand> makeSimulateCommand(Document* doc, std::vector<Vec3> finalPositions) {
    if (finalPositions.size() != doc->mesh().n_vertices())
        throw InvalidInputError(
            "the simulation result does not match the cloth (it changed during the run)");
    return std::make_unique<SetPositionsCommand>(doc, QObject::tr("Simulate"),
                                                 positions(doc->mesh()), std::move(finalPositions),
                                                 bakedFolds(*doc, "a simulation run"));
}

std::unique_ptr<QUndoCommand> runSimulation(Document* doc, int frames, SimulationStats* stats,
                                            const SolverOptions& options,
                                            const std::function<bool(int)>& progress) {
    if (frames < 1) throw InvalidInputError("a simulation needs at least one step");
    auto result = simulateCloth(doc->mesh(), doc->state().cloth, doc->state().colliders, frames,
                                stats, options, progress);
    return makeSimulateCommand(doc, std::move(result));
}

}  // namespace drapery
