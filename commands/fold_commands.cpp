#include "fold_commands.h"

#include <QObject>
#include <algorithm>

#include "errors.h"
#include "geometry/polyline.h"
#include "sketch/sketch_image.h"
#include "sketch/stroke.h"

namespace drapery {

namespace {

const Fold& findFold(const Document& doc, int32_t id) {
    for (const Fold& f : doc.state().folds)
        if (f.id == id) return f;
    throw InvalidInputError("there is no fold " + std::to_string(id));
}

std::unique_ptr<QUndoCommand> replaceWith(Document* doc, const QString& text, ClothMesh mesh,
                                          std::vector<Fold> folds) {
    auto command = std::make_unique<ReplaceMeshCommand>(doc, text, takeSnapshot(doc->mesh()),
                                                        takeSnapshot(mesh), std::move(folds));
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

std::unique_ptr<QUndoCommand> makeImportSketchCommand(Document* doc,
                                                      const std::vector<ImportStroke>& strokes,
                                                      const CameraState& camera, double width,
                                                      double height, const FoldParams& params,
                                                      ImportSketchReport* report) {
    if (strokes.empty()) throw InvalidInputError("the sketch has no strokes to import");
    ImportSketchReport r;
    auto label = [](size_t i) { return "stroke " + std::to_string(i + 1); };
    // Every stroke lands on the cloth as the user saw it, before any of them changes it.
    std::vector<std::vector<Vec3>> world(strokes.size());
    {
        const TriangleBvh bvh(doc->mesh());
        for (size_t i = 0; i < strokes.size(); ++i) {
            // Dense samples, so a jump to another layer of cloth stands out (stroke.h).
            const auto dense = resamplePolyline(strokes[i].screen, 2.0);
            const StrokeProjection p = projectScreenStroke(bvh, camera, width, height, dense);
            if (p.points.size() < 2) {
                r.problems.push_back(label(i) + " misses the cloth");
                continue;
            }
            const size_t off = p.missed + p.discarded;
            if (off * 5 > dense.size())
                r.problems.push_back(label(i) + " is " + std::to_string(100 * off / dense.size()) +
                                     "% off the cloth; the part on it was used");
            world[i] = p.points;
        }
    }
    ClothMesh mesh = doc->mesh();
    std::vector<Fold> folds = doc->state().folds;
    int32_t id = doc->nextFoldId();
    for (size_t i = 0; i < strokes.size(); ++i) {
        if (world[i].empty()) continue;
        FoldParams p = params;
        p.convex = strokes[i].convex;
        // The builder edits in place; a stroke it refuses must not leave half a fold behind.
        ClothMesh meshBefore = mesh;
        std::vector<Fold> foldsBefore = folds;
        try {
            buildFold(mesh, folds, world[i], p, id, &camera.position);
            r.foldIds.push_back(id++);
            r.builtStrokes.push_back(int(i));
        } catch (const DraperyError& e) {
            mesh = std::move(meshBefore);
            folds = std::move(foldsBefore);
            r.problems.push_back(label(i) + ": " + e.what());
        }
    }
    if (report) *report = r;
    if (r.foldIds.empty()) {
        std::string why;
        for (const std::string& p : r.problems) why += (why.empty() ? "" : "; ") + p;
        throw InvalidInputError("no fold could be built from the sketch (" + why + ")");
    }
    return replaceWith(doc, QObject::tr("Import sketch"), std::move(mesh), std::move(folds));
}

EditFoldCommand::EditFoldCommand(Document* doc, int32_t foldId, int mergeKey,
                                 std::vector<Vec3> before, std::vector<Vec3> after,
                                 std::vector<Fold> foldsAfter)
    : SetPositionsCommand(doc, QObject::tr("Edit fold"), std::move(before), std::move(after),
                          std::move(foldsAfter)),
      m_foldId(foldId),
      m_mergeKey(mergeKey) {}

bool EditFoldCommand::mergeWith(const QUndoCommand* other) {
    if (other->id() != id()) return false;
    const auto* o = static_cast<const EditFoldCommand*>(other);
    if (m_mergeKey == 0 || o->m_mergeKey != m_mergeKey || o->m_foldId != m_foldId || compacted() ||
        o->compacted())
        return false;
    m_after = o->m_after;
    m_foldsAfter = o->m_foldsAfter;
    setObsolete(m_foldsAfter && *m_foldsAfter == m_foldsBefore);
    return true;
}

std::unique_ptr<QUndoCommand> makeEditFoldCommand(Document* doc, int32_t foldId,
                                                  const FoldParams& params, int mergeKey) {
    const Fold& fold = findFold(*doc, foldId);
    if (!fold.editable())
        throw InvalidInputError(
            "fold " + std::to_string(foldId) +
            " is baked (another operation has moved its vertices) and can no longer be edited");
    if (!std::isfinite(params.height) || params.height <= 0)
        throw InvalidInputError("the fold height must be a positive number");
    if (!std::isfinite(params.width) || params.width < 0)
        throw InvalidInputError("the fold width must be a non-negative number");
    validateProfile(params.profile);

    if (!(params.taper >= 0 && params.taper <= 0.5))
        throw InvalidInputError("the fold taper must lie between 0 and 0.5 of the stroke");
    // A new width needs a new band (and maybe a finer mesh under it); everything else is a
    // placement of the band the fold has.
    if (params.width != fold.width) {
        ClothMesh mesh = doc->mesh();
        std::vector<Fold> folds = doc->state().folds;
        rebuildFold(mesh, folds, foldId, params);
        return replaceWith(doc, QObject::tr("Edit fold"), std::move(mesh), std::move(folds));
    }
    std::vector<Fold> folds = doc->state().folds;
    auto it =
        std::find_if(folds.begin(), folds.end(), [&](const Fold& f) { return f.id == foldId; });
    const Fold old = *it;
    it->convex = params.convex;
    it->height = params.height;
    it->profile = params.profile;
    it->taper = params.taper;
    it->pressureWidth = params.pressureWidth;
    // The edit is the change of the placement, added to the cloth as it is: a fold that a
    // simulation run carried keeps what the run did to it (for a fold as built the two are the
    // same thing).
    // A higher lift that would take the band through another layer is lowered until it does
    // not (the height shown afterwards is the one used).
    std::vector<Vec3> before = positions(doc->mesh());
    std::vector<Vec3> was = before, after;
    placeFold(old, was);
    placeWithoutCrossing(doc->mesh(), *it, before, was, after);
    return std::make_unique<EditFoldCommand>(doc, foldId, mergeKey, std::move(before),
                                             std::move(after), std::move(folds));
}

std::unique_ptr<QUndoCommand> makeDeleteFoldCommand(Document* doc, int32_t foldId) {
    const Fold& fold = findFold(*doc, foldId);
    ClothMesh mesh = doc->mesh();
    std::vector<Fold> folds = doc->state().folds;
    if (!fold.editable()) {
        // A baked fold is part of the surface now: it only leaves the list.
        removeFold(mesh, folds, foldId);
        const auto p = positions(doc->mesh());
        return std::make_unique<SetPositionsCommand>(doc, QObject::tr("Delete fold"), p, p,
                                                     std::move(folds));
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
