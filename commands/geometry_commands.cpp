#include "geometry_commands.h"

#include "errors.h"
#include "geometry/intersections.h"
#include "settings_commands.h"

namespace drapery {

std::unique_ptr<QUndoCommand> makeRemeshCommand(Document* doc, const RemeshParams& params,
                                                RemeshReport* report) {
    Job job = makeRemeshJob(doc, params, report);
    return runJobNow(job).command;
}

std::unique_ptr<QUndoCommand> makeRemeshCommand(Document* doc, const ClothMesh& remeshed) {
    return std::make_unique<ReplaceMeshCommand>(doc, QObject::tr("Remesh"),
                                                takeSnapshot(doc->mesh()), takeSnapshot(remeshed),
                                                bakedFolds(*doc, "a remesh"));
}

Job makeRemeshJob(Document* doc, const RemeshParams& params, RemeshReport* report) {
    struct Work {
        ClothMesh mesh;
        RemeshReport report;
    };
    auto state = std::make_shared<Work>();
    state->mesh = doc->mesh();
    const uint64_t revision = doc->revision();
    Job job;
    job.title = QObject::tr("Remeshing %1 faces").arg(doc->mesh().n_faces());
    job.work = [state, params](JobControl& control) {
        RemeshParams p = params;
        p.progress = [&control, user = params.progress](double done) {
            return control.progress(done) && (!user || user(done));
        };
        state->report = remeshIsotropic(state->mesh, p);
    };
    job.finish = [doc, state, revision, report] {
        if (doc->revision() != revision)
            throw InvalidInputError(
                "The cloth changed while it was being remeshed, so the result no longer fits it. "
                "Run Remesh again.");
        if (report) *report = state->report;
        JobResult r;
        r.command = makeRemeshCommand(doc, state->mesh);
        r.summary = QObject::tr("Remeshed at edge length %1: %2 splits, %3 collapses, %4 flips")
                        .arg(state->report.edgeLength, 0, 'g', 4)
                        .arg(state->report.splits)
                        .arg(state->report.collapses)
                        .arg(state->report.flips);
        return r;
    };
    return job;
}

std::unique_ptr<QUndoCommand> makeSmoothCommand(Document* doc, const SmoothParams& params,
                                                const std::vector<char>& selection) {
    std::vector<Vec3> after = smoothTaubin(doc->mesh(), params, selection);
    // Where the smoothing would push a face through another (two layers closer than its
    // steps), those vertices stay.
    keepFromCrossing(doc->mesh(), after);
    return std::make_unique<SetPositionsCommand>(doc, QObject::tr("Smooth"), positions(doc->mesh()),
                                                 std::move(after), bakedFolds(*doc, "smoothing"));
}

std::unique_ptr<QUndoCommand> makeOrientCommand(Document* doc, Axis axis, int quarterTurns) {
    if (((quarterTurns % 4) + 4) % 4 == 0)
        throw InvalidInputError("a turn of a whole number of full turns changes nothing");
    OrientedDocument o = orientDocument(doc->mesh(), doc->state(), axis, quarterTurns);
    const char* names[] = {"X", "Y", "Z"};
    auto step = std::make_unique<QUndoCommand>(
        QObject::tr("Orient (%1° about %2)").arg(quarterTurns * 90).arg(names[int(axis)]));
    new ReplaceMeshCommand(doc, step->text(), takeSnapshot(doc->mesh()), std::move(o.mesh),
                           std::move(o.folds), step.get());
    new SetCollidersCommand(doc, step->text(), std::move(o.colliders), step.get());
    new SetBookmarksCommand(doc, step->text(), std::move(o.bookmarks), step.get());
    return step;
}

}  // namespace drapery
