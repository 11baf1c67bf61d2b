#include "geometry_commands.h"

namespace drapery {

std::unique_ptr<QUndoCommand> makeRemeshCommand(Document* doc, const RemeshParams& params,
                                                RemeshReport* report) {
    ClothMesh work = doc->mesh();
    const RemeshReport r = remeshIsotropic(work, params);
    if (report) *report = r;
    return makeRemeshCommand(doc, work);
}

std::unique_ptr<QUndoCommand> makeRemeshCommand(Document* doc, const ClothMesh& remeshed) {
    return std::make_unique<ReplaceMeshCommand>(doc, QObject::tr("Remesh"),
                                                takeSnapshot(doc->mesh()), takeSnapshot(remeshed),
                                                bakedFolds(*doc));
}

std::unique_ptr<QUndoCommand> makeSmoothCommand(Document* doc, const SmoothParams& params,
                                                const std::vector<char>& selection) {
    std::vector<Vec3> after = smoothTaubin(doc->mesh(), params, selection);
    return std::make_unique<SetPositionsCommand>(doc, QObject::tr("Smooth"), positions(doc->mesh()),
                                                 std::move(after), bakedFolds(*doc));
}

}  // namespace drapery
