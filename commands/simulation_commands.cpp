#include "simulation_commands.h"

#include <QObject>

#include "errors.h"
#include "folds/fold_builder.h"

namespace drapery {

std::unique_ptr<QUndoCommand> makeSimulateCommand(Document* doc, std::vector<Vec3> finalPositions) {
    if (finalPositions.size() != doc->mesh().n_vertices())
        throw InvalidInputError(
            "the simulation result does not match the cloth (it changed during the run)");
    // Folds move with the cloth and stay editable (the record is carried, not baked).
    std::vector<Vec3> start = positions(doc->mesh());
    std::optional<std::vector<Fold>> folds;
    if (!doc->state().folds.empty()) {
        folds = doc->state().folds;
        carryFolds(*folds, doc->mesh(), start, finalPositions, "a simulation run");
    }
    return std::make_unique<SetPositionsCommand>(doc, QObject::tr("Simulate"), std::move(start),
                                                 std::move(finalPositions), std::move(folds));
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
