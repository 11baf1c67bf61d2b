#pragma once
// Remesh and Smooth as undoable commands. Each factory runs the algorithm first (STYLE.md rule 2):
// if it throws, nothing is created and the document is unchanged. Remeshing keeps topology
// snapshots; smoothing keeps position arrays. Either bakes the document's folds.

#include <memory>

#include "geometry/orient.h"
#include "geometry/remeshing.h"
#include "geometry/smoothing.h"
#include "job.h"
#include "mesh_commands.h"

namespace drapery {

std::unique_ptr<QUndoCommand> makeRemeshCommand(Document* doc, const RemeshParams& params,
                                                RemeshReport* report = nullptr);
// The command for a remesh already run (on a copy of the document's mesh, e.g. on a worker
// thread): replaces the mesh by `remeshed`, bakes the folds.
std::unique_ptr<QUndoCommand> makeRemeshCommand(Document* doc, const ClothMesh& remeshed);
// The remesh as a job (commands/job.h): the work remeshes a copy of the document's mesh; finish
// makes the Remesh command, or refuses when the cloth changed meanwhile. `report`, when given,
// receives the remesher's figures in finish.
Job makeRemeshJob(Document* doc, const RemeshParams& params, RemeshReport* report = nullptr);
// Mesh → Orient: the whole document turned by quarterTurns × 90° about `axis` through the
// centre of the cloth's box (orientDocument): mesh, folds, bodies (not planes) and bookmarks,
// as one step. Its undo restores every value exactly (snapshots, not the inverse turn).
std::unique_ptr<QUndoCommand> makeOrientCommand(Document* doc, Axis axis, int quarterTurns);
std::unique_ptr<QUndoCommand> makeSmoothCommand(Document* doc, const SmoothParams& params,
                                                const std::vector<char>& selection = {});

}  // namespace drapery
