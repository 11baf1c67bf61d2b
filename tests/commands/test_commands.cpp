// Commands: the two undo kinds, pins and parameter changes, each through the redo -> undo -> redo
// harness; merging of slider drags.

#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <random>
#include <set>

#include "cloth_param_table.h"
#include "default_models.h"
#include "default_project.h"
#include "errors.h"
#include "fold_commands.h"
#include "folds/eraser.h"
#include "geometry/camera.h"
#include "geometry/mesh_quality.h"
#include "geometry/triangle_bvh.h"
#include "geometry_commands.h"
#include "io/project_io.h"
#include "mesh/mesh_stats.h"
#include "mesh_commands.h"
#include "settings_commands.h"
#include "simulation_commands.h"
#include "sketch/stroke.h"
#include "sketch_drawing.h"
#include "test_meshes.h"
#include "undo_harness.h"

using namespace drapery;

namespace {
void resetWithGrid(Document& doc, int n = 6) {
    doc.reset(test::makeGrid(n, 0.1), ProjectState{}, QString());
}
// n points 0.07 apart along +x from (x0, y).
std::vector<Vec3> horizontalStroke(double x0, double y, int n) {
    std::vector<Vec3> s;
    for (int i = 0; i < n; ++i) s.push_back(Vec3(x0 + 0.07 * i, y, 0));
    return s;
}
}  // namespace

class TestCommands : public QObject {
    Q_OBJECT
private slots:
    void parameterTableLimitsHoldOnEveryPath() {
        // Each scalar of the parameter table, at its limits and just beyond them, through the
        // solver's validation, the parameter command and a project saved and read back: the
        // limits are accepted (closed ends) and a value beyond is refused with the table's words.
        QTemporaryDir dir;
        const std::string path = dir.filePath("p.drapery").toStdString();
        Document doc;
        doc.reset(test::makeGrid(4, 0.1), ProjectState{}, QString());
        size_t checked = 0;
        for (const ClothParamSpec& spec : clothParamTable()) {
            const double span = spec.max - spec.min;
            struct Case {
                double value;
                bool ok;
            };
            const Case cases[] = {{spec.min, !spec.minOpen},
                                  {spec.max, !spec.maxOpen},
                                  {spec.min - 0.01 * span, false},
                                  {spec.max + 0.01 * span, false},
                                  {std::nan(""), false}};
            for (const Case& c : cases) {
                if (std::isnan(c.value) && spec.integer) continue;  // an int holds no NaN
                ClothParams p;
                spec.set(p, c.value);
                const QString label = QString("%1 = %2").arg(spec.key).arg(c.value);
                // The solver's validation.
                bool solverOk = true;
                try {
                    validateClothParams(p);
                } catch (const InvalidInputError& e) {
                    solverOk = false;
                    QVERIFY2(std::string(e.what()) == spec.refusal(), qPrintable(label));
                }
                QVERIFY2(solverOk == c.ok, qPrintable(label));
                // The parameter command refuses before anything is pushed.
                const int steps = doc.undoStack()->count();
                try {
                    doc.undoStack()->push(new SetClothParamsCommand(&doc, "set", p));
                    QVERIFY2(c.ok, qPrintable(label));
                    QCOMPARE(spec.get(doc.state().cloth), spec.get(p));
                    doc.undoStack()->undo();
                } catch (const InvalidInputError& e) {
                    QVERIFY2(!c.ok, qPrintable(label));
                    QCOMPARE(std::string(e.what()), spec.refusal());
                    QCOMPARE(doc.undoStack()->count(), steps);
                }
                QCOMPARE(doc.state().cloth, ClothParams{});
                // A project holding the value loads exactly when the solver takes it.
                if (std::isnan(c.value)) continue;  // JSON has no NaN
                ProjectState state;
                state.cloth = p;
                saveProject(path, doc.mesh(), state);
                bool loadOk = true;
                try {
                    const ProjectData back = loadProject(path);
                    QCOMPARE(spec.get(back.state.cloth), spec.get(p));
                } catch (const FileFormatError& e) {
                    loadOk = false;
                    QVERIFY2(std::string(e.what()).find(spec.refusal()) != std::string::npos,
                             e.what());
                }
                QVERIFY2(loadOk == c.ok, qPrintable(label));
                ++checked;
            }
        }
        QCOMPARE(checked, clothParamTable().size() * 4);  // every limit and beyond, saved
        // Vectors beyond their limits are refused too.
        ClothParams heavy;
        heavy.gravity = Vec3(0, -200, 0);
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, validateClothParams(heavy));
    }

    void undoBudgetDropsTheOldestSteps() {
        // Simulation-like steps (every vertex moves: nothing to compact) of ~0.2 MB each under a
        // 1 MB budget: the oldest go, the newest stay exact, the clean mark follows its step.
        Document doc;
        doc.reset(test::makeGrid(60, 0.02), ProjectState{}, QString());  // 3721 vertices
        UndoStack* stack = doc.undoStack();
        stack->setMemoryBudget(1 << 20);
        QSignalSpy dropped(stack, &UndoStack::stepsDropped);
        std::vector<std::vector<Vec3>> states{positions(doc.mesh())};
        for (int step = 1; step <= 10; ++step) {
            std::vector<Vec3> next = states.back();
            for (size_t i = 0; i < next.size(); ++i) next[i][2] += 0.001 * step * double(i % 7 + 1);
            stack->push(
                new SetPositionsCommand(&doc, QString("Step %1").arg(step), states.back(), next));
            states.push_back(next);
            if (step == 7) stack->setClean();
            QVERIFY2(stack->memoryUsed() <= stack->memoryBudget(),
                     qPrintable(QString::number(stack->memoryUsed())));
        }
        const int kept = stack->count();
        QVERIFY(kept >= 2 && kept < 10);
        QCOMPARE(stack->droppedSteps(), 10 - kept);
        QVERIFY(!dropped.isEmpty());
        QCOMPARE(stack->index(), kept);
        QVERIFY(stack->isClean() == false);
        // The kept steps are the newest, in order, and undo exactly to the oldest kept one's start.
        for (int i = 0; i < kept; ++i)
            QCOMPARE(stack->text(i), QString("Step %1").arg(10 - kept + 1 + i));
        QCOMPARE(stack->cleanIndex(), 7 - (10 - kept));
        stack->setIndex(stack->cleanIndex());
        QVERIFY(stack->isClean());
        QVERIFY(positions(doc.mesh()) == states[7]);
        stack->setIndex(0);
        QVERIFY(positions(doc.mesh()) == states[size_t(10 - kept)]);
        stack->setIndex(kept);
        QVERIFY(positions(doc.mesh()) == states[10]);

        // Steps that can be redone never go; the newest done step always stays.
        stack->setIndex(1);
        stack->setMemoryBudget(1);
        QCOMPARE(stack->count(), kept);
        QCOMPARE(stack->index(), 1);
        QVERIFY(positions(doc.mesh()) == states[size_t(10 - kept + 1)]);
        stack->setIndex(kept);
        QVERIFY(positions(doc.mesh()) == states[10]);
        stack->setMemoryBudget(1);
        QCOMPARE(stack->count(), 1);
        QVERIFY(positions(doc.mesh()) == states[10]);
        stack->undo();
        QVERIFY(positions(doc.mesh()) == states[9]);
        // A new document forgets what was dropped.
        doc.reset(test::makeGrid(4, 0.1), ProjectState{}, QString());
        QCOMPARE(stack->droppedSteps(), 0);
        QCOMPARE(stack->count(), 0);
    }

    void undoStepsCompactWithoutLosingABit() {
        Document doc;
        doc.reset(makeDefaultSkirt().mesh, ProjectState{}, QString());
        const MeshSnapshot start = takeSnapshot(doc.mesh());
        // A local edit: a few vertices move.
        std::vector<Vec3> moved = positions(doc.mesh());
        for (size_t i = 100; i < 140; ++i) moved[i][0] += 0.01;
        auto* local = new SetPositionsCommand(&doc, "Local", positions(doc.mesh()), moved);
        const size_t full = local->undoBytes();
        doc.undoStack()->push(local);
        // A topology edit: a remesh.
        RemeshParams rp;
        rp.edgeLength = 0.03;
        rp.iterations = 1;
        doc.undoStack()->push(makeRemeshCommand(&doc, rp).release());
        const MeshSnapshot remeshed = takeSnapshot(doc.mesh());
        auto* topo =
            dynamic_cast<ReplaceMeshCommand*>(const_cast<QUndoCommand*>(doc.undoStack()->step(1)));
        QVERIFY(topo);
        const size_t topoFull = topo->undoBytes();
        local->compactUndo();
        topo->compactUndo();
        QVERIFY2(local->undoBytes() * 20 < full,
                 qPrintable(QString("%1 → %2").arg(full).arg(local->undoBytes())));
        QVERIFY2(topo->undoBytes() * 2 < topoFull,
                 qPrintable(QString("%1 → %2").arg(topoFull).arg(topo->undoBytes())));
        for (int round = 0; round < 2; ++round) {
            doc.undoStack()->undo();
            QVERIFY(positions(doc.mesh()) == moved);
            doc.undoStack()->undo();
            QVERIFY(bitIdentical(takeSnapshot(doc.mesh()), start));
            doc.undoStack()->redo();
            doc.undoStack()->redo();
            QVERIFY(bitIdentical(takeSnapshot(doc.mesh()), remeshed));
        }
        // The budget compacts before it drops: these two fit once compacted.
        Document other;
        other.reset(makeDefaultSkirt().mesh, ProjectState{}, QString());
        std::vector<Vec3> a = positions(other.mesh()), b = a, c = a;
        b[5][1] += 0.01;
        c[6][1] += 0.01;
        other.undoStack()->push(new SetPositionsCommand(&other, "b", a, b));
        other.undoStack()->push(new SetPositionsCommand(&other, "c", b, c));
        other.undoStack()->push(new SetPositionsCommand(&other, "d", c, a));
        const size_t before = other.undoStack()->memoryUsed();
        other.undoStack()->setMemoryBudget(before - 100000);
        QCOMPARE(other.undoStack()->count(), 3);
        QCOMPARE(other.undoStack()->droppedSteps(), 0);
        QVERIFY(other.undoStack()->memoryUsed() < before - 100000);
        other.undoStack()->setIndex(0);
        QVERIFY(positions(other.mesh()) == a);
        other.undoStack()->setIndex(2);
        QVERIFY(positions(other.mesh()) == c);
    }
    void randomCommandSequencesUndoExactly() {
        // Property: any sequence of the editor's commands, interleaved with undo, redo and a
        // save/reload round trip, keeps the mesh valid; undoing everything gives the starting
        // document bit for bit, redoing everything the final one. Fixed seeds; the count can be
        // raised with DRAPERY_PROPERTY_SEQUENCES.
        const int sequences = qEnvironmentVariableIsSet("DRAPERY_PROPERTY_SEQUENCES")
                                  ? qEnvironmentVariableIntValue("DRAPERY_PROPERTY_SEQUENCES")
                                  : 1000;
        const int steps = 50;
        int pushed = 0, refused = 0;
        for (int seq = 0; seq < sequences; ++seq) {
            std::mt19937 rng(unsigned(1000 + seq));
            auto uniform = [&](double a, double b) {
                return std::uniform_real_distribution<double>(a, b)(rng);
            };
            Document doc;
            ClothMesh start = test::makeGrid(8, 0.05);
            for (int i = 0; i <= 8; ++i)
                start.setPinned(VertexHandle(8 * 9 + i), true);  // the top row
            ProjectState state;
            state.cloth.steps = 2;
            doc.reset(start, state, QString());
            const MeshSnapshot initial = takeSnapshot(doc.mesh());
            const ProjectState initialState = doc.state();
            for (int step = 0; step < steps; ++step) {
                const int op = int(rng() % 12);
                const ClothMesh& m = doc.mesh();
                const double thinnest = measureQuality(m, 1.0).minAngle;
                try {
                    std::unique_ptr<QUndoCommand> c;
                    switch (op) {
                        case 0:
                        case 1: {  // sketch a fold across the sheet
                            const double y = uniform(0.1, 0.3), x0 = uniform(0.0, 0.15),
                                         x1 = uniform(0.25, 0.4);
                            std::vector<Vec3> stroke;
                            for (int k = 0; k <= 12; ++k)
                                stroke.push_back(
                                    Vec3(x0 + (x1 - x0) * k / 12, y + 0.02 * std::sin(k), 0));
                            FoldParams p;
                            p.convex = rng() % 2;
                            // Two to four of the sheet's edges wide: refined a little.
                            p.width = uniform(0.1, 0.2);
                            c = makeSketchFoldCommand(
                                &doc, projectWorldStroke(TriangleBvh(m), stroke).points, p);
                            break;
                        }
                        case 2: {  // edit a fold's height or polarity
                            for (const Fold& f : doc.state().folds)
                                if (f.editable()) {
                                    FoldParams p = foldParams(f);
                                    p.height = f.height * uniform(0.5, 1.5);
                                    if (rng() % 3 == 0) p.convex = !p.convex;
                                    c = makeEditFoldCommand(&doc, f.id, p);
                                    break;
                                }
                            break;
                        }
                        case 3:
                            if (!doc.state().folds.empty())
                                c = makeDeleteFoldCommand(
                                    &doc, doc.state().folds[rng() % doc.state().folds.size()].id);
                            break;
                        case 4: {  // erase around a vertex
                            const Vec3 centre = m.point(VertexHandle(int(rng() % m.n_vertices())));
                            c = makeEraseCommand(&doc,
                                                 facesInSphere(m, centre, uniform(0.04, 0.09)));
                            break;
                        }
                        case 5:
                            c = runSimulation(&doc, 2);
                            break;
                        case 6: {
                            RemeshParams p;
                            p.edgeLength = computeStats(m).meanEdgeLength * uniform(0.8, 1.25);
                            p.iterations = 1;
                            c = makeRemeshCommand(&doc, p);
                            break;
                        }
                        case 7: {
                            SmoothParams p;
                            p.iterations = 1 + int(rng() % 2);
                            c = makeSmoothCommand(&doc, p);
                            break;
                        }
                        case 8: {
                            std::vector<int> vs;
                            for (int k = 0; k < 3; ++k) vs.push_back(int(rng() % m.n_vertices()));
                            c = std::make_unique<SetPinsCommand>(&doc, vs, rng() % 2);
                            break;
                        }
                        case 9: {
                            ClothParams p = doc.state().cloth;
                            p.k = uniform(100, 2000);
                            c = std::make_unique<SetClothParamsCommand>(&doc, "k", p);
                            break;
                        }
                        case 10:
                            if (rng() % 2)
                                doc.undoStack()->undo();
                            else
                                doc.undoStack()->redo();
                            break;
                        case 11: {  // save and reload: the project reads back as the document is
                            const ProjectData back =
                                decodeProject(encodeProject(doc.mesh(), doc.state()), "round trip");
                            QVERIFY(
                                bitIdentical(takeSnapshot(back.mesh), takeSnapshot(doc.mesh())));
                            ProjectState a = back.state, b = doc.state();
                            a.camera = b.camera = {};
                            QVERIFY(a == b);
                            break;
                        }
                    }
                    if (c) {
                        doc.undoStack()->push(c.release());
                        ++pushed;
                    }
                } catch (const DraperyError&) {
                    ++refused;  // a refused command leaves the document as it was (checked below)
                }
                const ClothMesh& now = doc.mesh();
                QVERIFY(now.n_faces() > 0);
                // An erase or a remesh makes no face thinner than the thinnest there was, or 0.5°
                // (they made needles down to 0.0004° and faces of area zero: 39% of these
                // sequences had a face under 0.3° after an erase).
                if (op == 4 || op == 6) {
                    const double after = measureQuality(now, 1.0).minAngle;
                    QVERIFY2(after >= 0.99 * std::min(0.5, thinnest),
                             qPrintable(QString("sequence %1 step %2 op %3: %4° -> %5°")
                                            .arg(seq)
                                            .arg(step)
                                            .arg(op)
                                            .arg(thinnest)
                                            .arg(after)));
                }
                for (auto v : now.vertices()) {
                    QVERIFY2(now.is_manifold(v),
                             qPrintable(
                                 QString("sequence %1 step %2 op %3").arg(seq).arg(step).arg(op)));
                    const Vec3& p = now.point(v);
                    QVERIFY2(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]),
                             qPrintable(
                                 QString("sequence %1 step %2 op %3").arg(seq).arg(step).arg(op)));
                }
                for (const Fold& f : doc.state().folds)
                    for (uint32_t idx : f.chain) QVERIFY(idx < now.n_vertices());
            }
            const MeshSnapshot final = takeSnapshot(doc.mesh());
            const ProjectState finalState = doc.state();
            const int index = doc.undoStack()->index();
            doc.undoStack()->setIndex(0);
            QVERIFY2(bitIdentical(takeSnapshot(doc.mesh()), initial) && doc.state() == initialState,
                     qPrintable(QString("undo-all of sequence %1").arg(seq)));
            doc.undoStack()->setIndex(index);
            QVERIFY2(bitIdentical(takeSnapshot(doc.mesh()), final) && doc.state() == finalState,
                     qPrintable(QString("redo of sequence %1").arg(seq)));
        }
        qInfo("%d commands pushed, %d refused", pushed, refused);
        QVERIFY(pushed > sequences * steps / 2);
    }

    void importSketchIsOneUndoStep() {
        // A drawing made over the front view of the skirt: three strokes on the cloth (red, blue,
        // black) and one off it. Extracted, imported, one undo step, bit-exact both ways.
        Document doc;
        doc.reset(makeDefaultSkirt().mesh, ProjectState{}, QString());
        const CameraState camera = fitCamera(doc.mesh());
        const int w = 900, h = 700;
        test::ClothDrawing drawing = test::strokesOverCloth(doc.mesh(), camera, w, h);
        std::vector<test::DrawnLine> lines = drawing.lines;
        test::DrawnLine off;
        off.points = test::bezier({20, 20}, {60, 22}, {100, 18}, {140, 20});
        lines.push_back(off);
        cv::Mat img = test::drawLines(w, h, lines);
        test::degrade(img, lines, {0.8, 5, 8, 0.3, 40, 0}, 2);
        const SketchExtraction ex = extractSketchStrokes(test::toSketchImage(img));
        QCOMPARE(ex.strokes.size(), size_t(4));
        std::vector<ImportStroke> strokes;
        for (const auto& st : ex.strokes) {
            ImportStroke is;
            is.convex = st.convex;
            for (const auto& q : st.points) is.screen.push_back(imageToViewport({}, w, h, w, h, q));
            strokes.push_back(is);
        }
        ImportSketchReport report;
        auto command = makeImportSketchCommand(&doc, strokes, camera, w, h, FoldParams{}, &report);
        QCOMPARE(command->text(), QString("Import sketch"));
        QVERIFY(test::checkRedoUndoRedo(doc, command.release()));
        QCOMPARE(doc.undoStack()->count(), 1);
        QCOMPARE(report.foldIds.size(), size_t(3));
        QCOMPARE(report.problems.size(), size_t(1));
        QVERIFY2(report.problems[0].find("misses the cloth") != std::string::npos,
                 report.problems[0].c_str());
        QCOMPARE(doc.state().folds.size(), size_t(3));
        const double diag = computeStats(doc.mesh()).diagonal();
        // Each drawn line became one fold of its ink's polarity, lying along the surface it was
        // drawn over.
        for (size_t li = 0; li < drawing.world.size(); ++li) {
            int found = 0;
            for (const Fold& f : doc.state().folds) {
                double worst = 0;
                for (const Vec3& p : f.stroke) {
                    double best = 1e300;
                    for (const Vec3& q : drawing.world[li]) best = std::min(best, (p - q).norm());
                    worst = std::max(worst, best);
                }
                if (worst > 0.01 * diag) continue;
                ++found;
                QCOMPARE(f.convex, drawing.lines[li].ink != InkColour::Blue);
                QVERIFY(f.height > 0);
            }
            QVERIFY2(found == 1, QByteArray::number(int(li)) + ": " + QByteArray::number(found));
        }
        // Nothing on the cloth: refused, document untouched.
        const MeshSnapshot before = takeSnapshot(doc.mesh());
        ImportStroke miss;
        miss.screen = {{5, 5}, {60, 6}, {120, 5}};
        QVERIFY_THROWS_EXCEPTION(InvalidInputError,
                                 makeImportSketchCommand(&doc, {miss}, camera, w, h, FoldParams{}));
        QVERIFY_THROWS_EXCEPTION(InvalidInputError,
                                 makeImportSketchCommand(&doc, {}, camera, w, h, FoldParams{}));
        QVERIFY(bitIdentical(takeSnapshot(doc.mesh()), before));
        QCOMPARE(doc.undoStack()->count(), 1);
    }

    void setPositions() {
        Document doc;
        resetWithGrid(doc);
        auto before = positions(doc.mesh());
        auto after = before;
        for (auto& p : after) p[2] += 0.5 * p[0] * p[1];
        QSignalSpy spy(&doc, &Document::changed);
        QVERIFY(
            test::checkRedoUndoRedo(doc, new SetPositionsCommand(&doc, "Smooth", before, after)));
        QCOMPARE(spy.count(), 3);
        QCOMPARE(spy.first().first().value<Document::ChangeSet>(),
                 Document::ChangeSet(Document::Geometry));
        QCOMPARE(doc.mesh().point(VertexHandle(48))[2], after[48][2]);
        QVERIFY(doc.isModified());
        QCOMPARE(doc.undoStack()->undoText(), QString("Smooth"));
    }

    void setPositionsRejectsWrongSize() {
        Document doc;
        resetWithGrid(doc);
        QVERIFY_THROWS_EXCEPTION(InvalidInputError,
                                 SetPositionsCommand(&doc, "x", {Vec3(0, 0, 0)}, {Vec3(0, 0, 0)}));
        QCOMPARE(doc.undoStack()->count(), 0);
    }

    // Mesh → Orient: the cloth, its folds, its bodies (not the floor) and the bookmarks turn
    // about the cloth's centre as one step; undo restores every value bit for bit.
    void orientTurnsTheWholeDocument() {
        Document doc;
        ProjectData d = makeDefaultProject("skirt");
        Collider floor;
        floor.type = ColliderType::Plane;
        floor.a = Vec3(0, -0.1, 0);
        floor.b = Vec3(0, 1, 0);
        d.state.colliders.push_back(floor);
        CameraBookmark mark;
        mark.camera.position = Vec3(0, 1, 3);
        mark.camera.focalPoint = Vec3(0, 1, 0);
        d.state.bookmarks.push_back(mark);
        doc.reset(d.mesh, d.state, QString());
        const CameraState front = fitCamera(doc.mesh());
        const std::vector<Vec3> stroke =
            projectScreenStroke(TriangleBvh(doc.mesh()), front, 800, 600,
                                {{380, 250}, {400, 330}, {420, 410}})
                .points;
        doc.undoStack()->push(makeSketchFoldCommand(&doc, stroke, FoldParams{}).release());
        QCOMPARE(doc.state().folds.size(), size_t(1));
        const MeshSnapshot before = takeSnapshot(doc.mesh());
        const ProjectState stateBefore = doc.state();
        const size_t pinsBefore = doc.mesh().pinnedCount();
        const MeshStats stats = computeStats(doc.mesh());
        const Vec3 c = 0.5 * (stats.bboxMin + stats.bboxMax);
        const auto turned = [&](const Vec3& p) { return c + quarterTurn(p - c, Axis::X, 1); };

        test::UndoCheck check;
        QVERIFY(
            test::checkRedoUndoRedo(doc, makeOrientCommand(&doc, Axis::X, 1).release(), &check));
        QCOMPARE(doc.undoStack()->text(doc.undoStack()->index() - 1),
                 QString("Orient (90° about X)"));
        for (auto v : doc.mesh().vertices()) {
            QVERIFY((doc.mesh().point(v) - turned(before.points[size_t(v.idx())])).norm() < 1e-12);
            QVERIFY((doc.mesh().rest(v) - turned(before.rest[size_t(v.idx())])).norm() < 1e-12);
        }
        QCOMPARE(doc.mesh().pinnedCount(), pinsBefore);
        const Fold& f = doc.state().folds[0];
        QVERIFY(f.editable());
        QVERIFY((f.stroke[0] - turned(stateBefore.folds[0].stroke[0])).norm() < 1e-12);
        QVERIFY((f.normals[0] - quarterTurn(stateBefore.folds[0].normals[0], Axis::X, 1)).norm() <
                1e-12);
        for (size_t i = 0; i < stateBefore.colliders.size(); ++i) {
            const Collider& was = stateBefore.colliders[i];
            const Collider& is = doc.state().colliders[i];
            if (was.type == ColliderType::Plane) {
                QVERIFY(is == was);  // the floor stays
            } else {
                QVERIFY((is.a - turned(was.a)).norm() < 1e-12);
            }
        }
        QVERIFY((doc.state().bookmarks[0].camera.viewUp - Vec3(0, 0, 1)).norm() < 1e-12);
        doc.undoStack()->undo();
        QVERIFY(bitIdentical(takeSnapshot(doc.mesh()), before));
        QVERIFY(doc.state() == stateBefore);
        // A whole turn is refused.
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, makeOrientCommand(&doc, Axis::Y, 4));
    }

    void replaceMesh() {
        Document doc;
        resetWithGrid(doc, 4);
        const MeshSnapshot before = takeSnapshot(doc.mesh());
        ClothMesh other = test::makeGrid(7, 0.02);
        other.setPinned(VertexHandle(2), true);
        Fold f;
        f.id = 1;
        test::UndoCheck c;
        QVERIFY(test::checkRedoUndoRedo(
            doc,
            new ReplaceMeshCommand(&doc, "Remesh", before, takeSnapshot(other),
                                   std::vector<Fold>{f}),
            &c));
        QCOMPARE(doc.mesh().n_vertices(), size_t(64));
        QCOMPARE(doc.state().folds.size(), size_t(1));
        QVERIFY(doc.mesh().pinned(VertexHandle(2)));
        doc.undoStack()->undo();
        QCOMPARE(doc.mesh().n_vertices(), size_t(25));
        QVERIFY(doc.state().folds.empty());
    }

    void pins() {
        Document doc;
        resetWithGrid(doc);
        QVERIFY(test::checkRedoUndoRedo(doc, new SetPinsCommand(&doc, {1, 2, 3, 3}, true)));
        QCOMPARE(doc.mesh().pinnedCount(), size_t(3));
        QVERIFY(test::checkRedoUndoRedo(doc, new SetPinsCommand(&doc, {2, 4}, false)));
        QCOMPARE(doc.mesh().pinnedCount(), size_t(2));
        QVERIFY(!SetPinsCommand(&doc, {2}, false).changesAnything());
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, SetPinsCommand(&doc, {100000}, true));
    }

    void clothParamsMergeWhileDragging() {
        Document doc;
        resetWithGrid(doc);
        ClothParams p = doc.state().cloth;
        for (int i = 1; i <= 10; ++i) {
            p.k = 400 + i * 10;
            doc.undoStack()->push(new SetClothParamsCommand(&doc, "Change stiffness", p));
        }
        QCOMPARE(doc.undoStack()->count(), 1);  // one drag, one step
        QCOMPARE(doc.state().cloth.k, 500.0);
        doc.undoStack()->undo();
        QCOMPARE(doc.state().cloth.k, ClothParams{}.k);
        // A drag that returns to where it began leaves no step at all.
        doc.undoStack()->clear();
        p = doc.state().cloth;
        ClothParams q = p;
        q.k = 999;
        doc.undoStack()->push(new SetClothParamsCommand(&doc, "Change stiffness", q));
        doc.undoStack()->push(new SetClothParamsCommand(&doc, "Change stiffness", p));
        QCOMPARE(doc.undoStack()->count(), 0);
        ClothParams r = p;
        r.damping = 0.5;
        QVERIFY(test::checkRedoUndoRedo(doc, new SetClothParamsCommand(&doc, "Change damping", r)));
    }

    void renderSettings() {
        Document doc;
        resetWithGrid(doc);
        RenderSettings r;
        r.style = RenderStyle::LineArt;
        QSignalSpy spy(&doc, &Document::changed);
        QVERIFY(test::checkRedoUndoRedo(doc, new SetRenderSettingsCommand(&doc, "Style", r)));
        QCOMPARE(spy.first().first().value<Document::ChangeSet>(),
                 Document::ChangeSet(Document::Render));
    }

    void remeshAndSmoothUndoRedo() {
        Document doc;
        doc.reset(makeDefaultCurtain().mesh, ProjectState{}, QString());
        Fold f;
        f.id = 1;
        Document::ChangeSet changes;
        connect(&doc, &Document::changed, this, [&](Document::ChangeSet c) { changes = c; });
        {
            // A fold is baked by remeshing; undo makes it editable again.
            doc.undoStack()->push(new ReplaceMeshCommand(&doc, "x", takeSnapshot(doc.mesh()),
                                                         takeSnapshot(doc.mesh()),
                                                         std::vector<Fold>{f}));
        }
        RemeshParams rp;
        rp.edgeLength = 0.04;
        const size_t faces = doc.mesh().n_faces();
        QVERIFY(test::checkRedoUndoRedo(doc, makeRemeshCommand(&doc, rp).release()));
        QVERIFY(doc.mesh().n_faces() < faces);
        QVERIFY(doc.state().folds[0].baked);
        QCOMPARE(doc.undoStack()->undoText(), QString("Remesh"));
        QVERIFY(test::checkRedoUndoRedo(doc, makeSmoothCommand(&doc, SmoothParams{}).release()));
        QVERIFY(changes & Document::Geometry);
        doc.undoStack()->undo();
        doc.undoStack()->undo();
        QVERIFY(!doc.state().folds[0].baked);
        // A refused remesh leaves no step and no change.
        const int count = doc.undoStack()->count();
        rp.edgeLength = 1e-9;
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, makeRemeshCommand(&doc, rp));
        QCOMPARE(doc.undoStack()->count(), count);
    }

    void sketchEditDeleteFoldUndoRedo() {
        Document doc;
        doc.reset(test::makeGrid(30, 0.1), ProjectState{}, QString());
        const std::vector<Vec3> stroke = horizontalStroke(0.4, 1.52, 30);
        FoldParams p;
        p.height = 0.2;
        FoldReport report;
        auto sketch = makeSketchFoldCommand(&doc, stroke, p, nullptr, &report);
        QVERIFY(report.addedVertices > 0);
        QCOMPARE(sketch->text(), QString("Sketch fold"));
        QVERIFY(test::checkRedoUndoRedo(doc, sketch.release()));
        QCOMPARE(doc.state().folds.size(), size_t(1));
        const int32_t id = doc.state().folds[0].id;

        // A drag of the profile: several edits with one merge key become one undo step that moves
        // only the fold's band.
        const auto start = positions(doc.mesh());
        const int steps = doc.undoStack()->count();
        const FoldParams base = foldParams(doc.state().folds[0]);
        for (double bulge : {0.1, 0.2, 0.3}) {
            FoldParams e = base;
            e.profile.preset = "custom";
            e.profile.controls[0][0] += bulge;
            doc.undoStack()->push(makeEditFoldCommand(&doc, id, e, 77).release());
        }
        QCOMPARE(doc.undoStack()->count(), steps + 1);
        QCOMPARE(doc.undoStack()->undoText(), QString("Edit fold"));
        const std::set<uint32_t> spoke(doc.state().folds[0].band.begin(),
                                       doc.state().folds[0].band.end());
        const auto edited = positions(doc.mesh());
        size_t moved = 0;
        for (size_t v = 0; v < start.size(); ++v) {
            const bool same = std::memcmp(&start[v], &edited[v], sizeof(Vec3)) == 0;
            QVERIFY(same || spoke.count(uint32_t(v)));
            moved += same ? 0 : 1;
        }
        QVERIFY(moved > 0);
        QCOMPARE(doc.state().folds[0].profile.controls[0][0], 2.0 / 3.0 + 0.3);
        doc.undoStack()->undo();
        const auto undone = positions(doc.mesh());
        QVERIFY(std::memcmp(undone.data(), start.data(), start.size() * sizeof(Vec3)) == 0);
        doc.undoStack()->redo();

        // Height, polarity, taper and a new control count through the harness: placements only
        // (the vertex count stays); a new width rebuilds the fold.
        FoldParams h = foldParams(doc.state().folds[0]);
        h.height = 0.35;
        h.convex = false;
        QVERIFY(test::checkRedoUndoRedo(doc, makeEditFoldCommand(&doc, id, h).release()));
        const size_t vertices = doc.mesh().n_vertices();
        h.profile = profilePreset("slim", 4);
        h.taper = 0.35;
        QVERIFY(test::checkRedoUndoRedo(doc, makeEditFoldCommand(&doc, id, h).release()));
        QCOMPARE(doc.mesh().n_vertices(), vertices);
        QCOMPARE(doc.state().folds[0].taper, 0.35);
        h.width = 1.5 * doc.state().folds[0].width;
        QVERIFY(test::checkRedoUndoRedo(doc, makeEditFoldCommand(&doc, id, h).release()));
        QCOMPARE(doc.state().folds[0].width, h.width);
        h.taper = 0.9;
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, makeEditFoldCommand(&doc, id, h));

        // Delete lays the cloth flat again (the refined triangles stay).
        QVERIFY(test::checkRedoUndoRedo(doc, makeDeleteFoldCommand(&doc, id).release()));
        QVERIFY(doc.state().folds.empty());
        for (auto v : doc.mesh().vertices()) QVERIFY(std::abs(doc.mesh().point(v)[2]) < 1e-12);
    }

    void eraseUndoRedoIsBitExact() {
        Document doc;
        doc.reset(test::makeGrid(24, 0.1), ProjectState{}, QString());
        doc.undoStack()->push(
            makeSketchFoldCommand(&doc, horizontalStroke(0.5, 1.22, 20), FoldParams{}).release());
        const auto faces = facesInSphere(doc.mesh(), Vec3(1.2, 1.2, 0), 0.4);
        EraseReport report;
        auto erase = makeEraseCommand(&doc, faces, EraseParams{}, &report);
        QCOMPARE(erase->text(), QString("Erase folds"));
        QVERIFY(report.facesRemoved > 0 && report.facesAdded > 0);
        QVERIFY(test::checkRedoUndoRedo(doc, erase.release()));
        // The fold's middle is erased: the rest of it stays, editable.
        QCOMPARE(report.foldsShortened.size(), size_t(1));
        QCOMPARE(doc.state().folds.size(), size_t(1));
        QVERIFY(doc.state().folds[0].editable());
        // A refused selection pushes nothing.
        const int steps = doc.undoStack()->count();
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, makeEraseCommand(&doc, {}));
        QCOMPARE(doc.undoStack()->count(), steps);
    }

    void refusedStrokesPushNothing() {
        Document doc;
        resetWithGrid(doc, 10);
        const auto before = takeSnapshot(doc.mesh());
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, makeSketchFoldCommand(&doc, {}, FoldParams{}));
        QVERIFY_THROWS_EXCEPTION(InvalidInputError,
                                 makeSketchFoldCommand(&doc, {Vec3(0.5, 0.5, 0)}, FoldParams{}));
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, makeEditFoldCommand(&doc, 5, FoldParams{}));
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, makeDeleteFoldCommand(&doc, 5));
        QCOMPARE(doc.undoStack()->count(), 0);
        QVERIFY(bitIdentical(takeSnapshot(doc.mesh()), before));
    }

    void smoothingBakesFolds() {
        Document doc;
        doc.reset(test::makeGrid(20, 0.1), ProjectState{}, QString());
        const std::vector<Vec3> stroke = horizontalStroke(0.3, 1.02, 20);
        FoldParams p;
        p.height = 0.1;
        doc.undoStack()->push(makeSketchFoldCommand(&doc, stroke, p).release());
        QVERIFY(doc.state().folds[0].editable());
        doc.undoStack()->push(makeSmoothCommand(&doc, SmoothParams{}).release());
        QVERIFY(doc.state().folds[0].baked);
        QVERIFY_THROWS_EXCEPTION(
            InvalidInputError,
            makeEditFoldCommand(&doc, doc.state().folds[0].id, foldParams(doc.state().folds[0])));
        // A baked fold can leave the list; the surface stays.
        const auto surface = positions(doc.mesh());
        doc.undoStack()->push(makeDeleteFoldCommand(&doc, doc.state().folds[0].id).release());
        QVERIFY(doc.state().folds.empty());
        const auto after = positions(doc.mesh());
        QVERIFY(std::memcmp(after.data(), surface.data(), after.size() * sizeof(Vec3)) == 0);
    }

    void simulateUndoRedoAndDivergence() {
        Document doc;
        ClothMesh m = test::makeGrid(12, 0.05);
        for (auto v : m.vertices())
            if (m.point(v)[1] > 0.59) m.setPinned(v, true);
        doc.reset(m, ProjectState{}, QString());
        const auto before = takeSnapshot(doc.mesh());
        SimulationStats stats;
        auto run = runSimulation(&doc, 30, &stats);
        QCOMPARE(stats.frames, 30);
        QCOMPARE(run->text(), QString("Simulate"));
        test::UndoCheck check;
        QVERIFY(test::checkRedoUndoRedo(doc, run.release(), &check));
        QVERIFY(!bitIdentical(check.after, before));  // the cloth moved
        // Pinned vertices did not.
        for (size_t i = 0; i < before.points.size(); ++i)
            if (before.pinned[i])
                QVERIFY(std::memcmp(&before.points[i], &check.after.points[i], sizeof(Vec3)) == 0);
        // The same run again from the same state gives the same bits.
        doc.undoStack()->undo();
        auto again = runSimulation(&doc, 30);
        doc.undoStack()->push(again.release());
        QVERIFY(bitIdentical(takeSnapshot(doc.mesh()), check.after));

        // A forced divergence throws and leaves the document as it was.
        const auto now = takeSnapshot(doc.mesh());
        const int steps = doc.undoStack()->count();
        SolverOptions unstable;
        unstable.provot = false;
        unstable.substepOverride = 0.05;
        ClothParams stiff = doc.state().cloth;
        stiff.k = 20000;
        doc.undoStack()->push(new SetClothParamsCommand(&doc, "stiff", stiff));
        QVERIFY_THROWS_EXCEPTION(SimulationDiverged, runSimulation(&doc, 100, nullptr, unstable));
        QVERIFY(bitIdentical(takeSnapshot(doc.mesh()), now));
        QCOMPARE(doc.undoStack()->count(), steps + 1);
    }

    void resetClearsHistory() {
        Document doc;
        resetWithGrid(doc);
        doc.undoStack()->push(new SetPinsCommand(&doc, {1}, true));
        QVERIFY(doc.isModified());
        resetWithGrid(doc);
        QCOMPARE(doc.undoStack()->count(), 0);
        QVERIFY(!doc.isModified());
    }
};

QTEST_GUILESS_MAIN(TestCommands)
#include "test_commands.moc"
