#pragma once
// Sketch, edit and delete folds (paper §3.2.2). Each factory does the work before anything is
// pushed (STYLE.md rule 2): a refused stroke or parameter throws InvalidInputError and the
// document stays as it was.
//
// Sketching and deleting keep snapshots. Editing height, polarity, taper or the control points
// (their positions and their number) only moves the fold's band: an EditFoldCommand keeps position
// arrays and merges with the next one of the same drag (same fold, same merge key). Another width
// needs another band: the fold is rebuilt and the command keeps snapshots.

#include <memory>

#include "command_ids.h"
#include "folds/eraser.h"
#include "folds/fold_builder.h"
#include "mesh_commands.h"

namespace drapery {

// stroke: points on the surface in drawing order; viewer: the camera position it was drawn from;
// bvh: an index of the document's current surface, if the caller keeps one.
std::unique_ptr<QUndoCommand> makeSketchFoldCommand(Document* doc, const std::vector<Vec3>& stroke,
                                                    const FoldParams& params,
                                                    const Vec3* viewer = nullptr,
                                                    FoldReport* report = nullptr,
                                                    const TriangleBvh* bvh = nullptr);

// mergeKey: edits with the same non-zero key and fold merge into one undo step (one drag).
std::unique_ptr<QUndoCommand> makeEditFoldCommand(Document* doc, int32_t foldId,
                                                  const FoldParams& params, int mergeKey = 0);

std::unique_ptr<QUndoCommand> makeDeleteFoldCommand(Document* doc, int32_t foldId);

// "Erase folds" (paper §3.2.1): the selected faces are erased and the holes filled, remeshed and
// smoothed; undo restores the area bit-exactly.
std::unique_ptr<QUndoCommand> makeEraseCommand(Document* doc, const std::vector<int>& faces,
                                               const EraseParams& params = {},
                                               EraseReport* report = nullptr);

// "Import sketch": strokes found in a drawing (sketch/sketch_image.h), in viewport pixels of the
// given camera, each projected onto the cloth as it is now and built as a fold with its own
// polarity. One undoable step for all of them. Strokes that miss the cloth or cannot be built are
// listed in the report; throws InvalidInputError when none can be built.
struct ImportStroke {
    std::vector<std::array<double, 2>> screen;
    bool convex = true;
};

struct ImportSketchReport {
    std::vector<int32_t> foldIds;       // per built fold, in stroke order
    std::vector<int> builtStrokes;      // the stroke index of each built fold
    std::vector<std::string> problems;  // "stroke 3 misses the cloth", ...
};

std::unique_ptr<QUndoCommand> makeImportSketchCommand(Document* doc,
                                                      const std::vector<ImportStroke>& strokes,
                                                      const CameraState& camera,
                                                      double viewportWidth, double viewportHeight,
                                                      const FoldParams& params,
                                                      ImportSketchReport* report = nullptr);

class EditFoldCommand : public SetPositionsCommand {
public:
    EditFoldCommand(Document* doc, int32_t foldId, int mergeKey, std::vector<Vec3> before,
                    std::vector<Vec3> after, std::vector<Fold> foldsAfter);
    int id() const override { return kEditFoldProfileId; }
    bool mergeWith(const QUndoCommand* other) override;

private:
    int32_t m_foldId;
    int m_mergeKey;
};

}  // namespace drapery
