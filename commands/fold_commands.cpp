#include "fold_commands.h"

#include "errors.h"

#include <QObject>

#include <algorithm>

namespace drapery {

namespace {

const Fold& findFold(const Document& doc, int32_t id) {
    for (const Fold& f : doc.state().folds)
        if (f.id == id) return f;
    throw InvalidInputError("there is no fold " + std::to_string(id));
}

std::unique_ptr<QUndoCommand> replaceWith(Document* doc, const QString& text, ClothMesh mesh,
                                          std::vector<Fold> folds) {
    auto command = std::make_unique<ReplaceMeshCommand>(doc, text, takeSnapshot(doc->mesh()), takeSnapshot(mesh),
                                                        std::move(folds));
    command->setPrebuilt(std::move(mesh));
    return command;
}

}  // namespace

std::unique_ptr<QUndoCommand> makeSketchFoldCommand(Document* doc, const std::vector<Vec3>& stroke,
                                                    const FoldParams& params, const Vec3* viewer,
                                                    FoldReport* report, const TriangleBvh* bvh) {
    ClothMesh mesh = doc->mesh();
    std::vector<Fold> folds = doc->state().folds;
    const FoldReport r = buildFold(mesh, folds, stroke, params, doc->nextFoldId(), viewer, bvh);
    if (report) *report = r;
    return replaceWith(doc, QObject::tr("Sketch fold"), std::move(mesh), std::move(folds));
}

FoldParams foldParams(const Fold& f) {
    FoldParams p;
    p.convex = f.convex;
    p.height = f.height;
    p.width = f.width;
    p.profile = f.profile;
    p.flipNormal = f.flipNormal;
    return p;
}

EditFoldCommand::EditFoldCommand(Document* doc, int32_t foldId, int mergeKey, std::vector<Vec3> before,
                                 std::vector<Vec3> after, std::vector<Fold> foldsAfter)
    : SetPositionsCommand(doc, QObject::tr("Edit fold"), std::move(before), std::move(after), std::move(foldsAfter)),
      m_foldId(foldId),
      m_mergeKey(mergeKey) {}

bool EditFoldCommand::mergeWith(const QUndoCommand* other) {
    if (other->id() != id()) return false;
    const auto* o = static_cast<const EditFoldCommand*>(other);
    if (m_mergeKey == 0 || o->m_mergeKey != m_mergeKey || o->m_foldId != m_foldId) return false;
    m_after = o->m_after;
    m_foldsAfter = o->m_foldsAfter;
    setObsolete(m_foldsAfter && *m_foldsAfter == m_foldsBefore);
    return true;
}

std::unique_ptr<QUndoCommand> makeEditFoldCommand(Document* doc, int32_t foldId, const FoldParams& params,
                                                  int mergeKey) {
    const Fold& fold = findFold(*doc, foldId);
    if (!fold.editable())
        throw InvalidInputError("fold " + std::to_string(foldId) +
                                " is baked (another operation has moved its vertices) and can no longer be edited");
    if (!std::isfinite(params.height) || params.height <= 0)
        throw InvalidInputError("the fold height must be a positive number");
    if (!std::isfinite(params.width) || params.width < 0)
        throw InvalidInputError("the fold width must be a non-negative number");
    validateProfile(params.profile);

    if (params.width != fold.width || params.profile.controls.size() != fold.profile.controls.size()) {
        ClothMesh mesh = doc->mesh();
        std::vector<Fold> folds = doc->state().folds;
        rebuildFold(mesh, folds, foldId, params);
        return replaceWith(doc, QObject::tr("Edit fold"), std::move(mesh), std::move(folds));
    }
    std::vector<Fold> folds = doc->state().folds;
    auto it = std::find_if(folds.begin(), folds.end(), [&](const Fold& f) { return f.id == foldId; });
    it->convex = params.convex;
    it->height = params.height;
    it->profile = params.profile;
    std::vector<Vec3> before = positions(doc->mesh());
    std::vector<Vec3> after = before;
    placeFold(*it, after);
    return std::make_unique<EditFoldCommand>(doc, foldId, mergeKey, std::move(before), std::move(after),
                                             std::move(folds));
}

std::unique_ptr<QUndoCommand> makeDeleteFoldCommand(Document* doc, int32_t foldId) {
    const Fold& fold = findFold(*doc, foldId);
    ClothMesh mesh = doc->mesh();
    std::vector<Fold> folds = doc->state().folds;
    if (!fold.editable()) {
        // A baked fold is part of the surface now: it only leaves the list.
        removeFold(mesh, folds, foldId);
        const auto p = positions(doc->mesh());
        return std::make_unique<SetPositionsCommand>(doc, QObject::tr("Delete fold"), p, p, std::move(folds));
    }
    removeFold(mesh, folds, foldId);
    return replaceWith(doc, QObject::tr("Delete fold"), std::move(mesh), std::move(folds));
}

std::unique_ptr<QUndoCommand> makeEraseCommand(Document* doc, const std::vector<int>& faces,
                                               const EraseParams& params, EraseReport* report) {
    ClothMesh mesh = doc->mesh();
    std::vector<Fold> folds = doc->state().folds;
    const EraseReport r = eraseFaces(mesh, folds, faces, params);
    if (report) *report = r;
    return replaceWith(doc, QObject::tr("Erase folds"), std::move(mesh), std::move(folds));
}

}  // namespace drapery
