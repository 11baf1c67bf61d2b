#pragma once
// The Simulate command: a finished (or stopped) run becomes one undoable step that keeps the
// pre-run and final position arrays; it bakes the folds (their vertices moved).

#include <functional>
#include <memory>

#include "mesh_commands.h"
#include "simulation/cloth_solver.h"

namespace drapery {

// A command that moves the document's cloth to `finalPositions` (from a run on this document).
std::unique_ptr<QUndoCommand> makeSimulateCommand(Document* doc, std::vector<Vec3> finalPositions);

// Runs `frames` frames on the document's cloth with its parameters and bodies and returns the
// command (nothing is pushed; on SimulationDiverged or bad input it throws and the document is
// untouched). progress(frame) may stop the run early by returning false.
std::unique_ptr<QUndoCommand> runSimulation(Document* doc, int frames,
                                            SimulationStats* stats = nullptr,
                                            const SolverOptions& options = {},
                                            const std::function<bool(int)>& progress = {});

}  // namespace drapery
