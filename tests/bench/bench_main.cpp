// drapery-bench: Google Benchmark figures for Drapery's algorithms. Each issue adds its own cases;
// where a peer library is the baseline it runs in the same binary on the same input.

#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <benchmark/benchmark.h>
#include <btBulletDynamicsCommon.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <QApplication>
#include <QBuffer>
#include <QDir>
#include <QImage>
#include <chrono>
#include <filesystem>
#include <opencv2/ximgproc.hpp>

#include "cli.h"
#include "default_models.h"
#include "document.h"
#include "fold_commands.h"
#include "folds/eraser.h"
#include "folds/fold_builder.h"
#include "geometry/camera.h"
#include "geometry/curvature.h"
#include "geometry/intersections.h"
#include "geometry/line_art.h"
#include "geometry/mesh_quality.h"
#include "geometry/remeshing.h"
#include "geometry/shadows.h"
#include "geometry/smoothing.h"
#include "geometry/triangle_bvh.h"
#include "geometry_commands.h"
#include "gl_format.h"
#include "io/mesh_binary.h"
#include "io/mesh_io.h"
#include "io/open_raster.h"
#include "io/picture_layers.h"
#include "io/project_io.h"
#include "memory.h"
#include "mesh/mesh_stats.h"
#include "mesh_commands.h"
#include "remesh_quality.h"
#include "scene_files.h"
#include "simulation/cloth_solver.h"
#include "simulation/colliders.h"
#include "sketch/sketch_image.h"
#include "sketch/stroke.h"
#include "sketch_drawing.h"
#include "test_meshes.h"

using namespace drapery;

static void BM_SnapshotRestore(benchmark::State& state) {
    const ClothMesh mesh = makeDefaultSkirt().mesh;
    for (auto _ : state) {
        ClothMesh copy;
        restoreSnapshot(copy, takeSnapshot(mesh));
        benchmark::DoNotOptimize(copy.n_faces());
    }
}
BENCHMARK(BM_SnapshotRestore)->Unit(benchmark::kMillisecond);

static void BM_EncodeDecodeMesh(benchmark::State& state) {
    const MeshSnapshot s = takeSnapshot(makeDefaultSkirt().mesh);
    for (auto _ : state) benchmark::DoNotOptimize(decodeMesh(encodeMesh(s), "bench").points.size());
}
BENCHMARK(BM_EncodeDecodeMesh)->Unit(benchmark::kMillisecond);

// Building a document mesh from a 180k-triangle soup: Arg(0) with shared vertices (an OBJ or
// PLY), Arg(1) with three points per triangle (an unmerged soup), where the coincident-vertex
// weld does all the joining.
static void BM_BuildClothMesh(benchmark::State& state) {
    const int n = 300;
    PolygonSoup soup;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i)
            soup.points.emplace_back(i * 0.01, j * 0.01, 0.001 * std::sin(i + j));
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const int64_t a = j * (n + 1) + i;
            soup.addFace({a, a + 1, a + n + 2});
            soup.addFace({a, a + n + 2, a + n + 1});
        }
    if (state.range(0)) {
        PolygonSoup split;
        for (size_t fi = 0; fi < soup.faceCount(); ++fi) {
            std::vector<int64_t> g;
            for (auto v : soup.face(fi)) {
                g.push_back(int64_t(split.points.size()));
                split.points.push_back(soup.points[size_t(v)]);
            }
            split.addFace(g);
        }
        soup = std::move(split);
    }
    for (auto _ : state) {
        ImportReport report;
        benchmark::DoNotOptimize(buildClothMesh(soup, report).n_faces());
    }
}
BENCHMARK(BM_BuildClothMesh)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The case: a ~13k-face garment remeshed at its own mean edge length, 5 iterations.
static void BM_RemeshSkirt(benchmark::State& state) {
    const ClothMesh input = makeDefaultSkirt().mesh;
    runRemesh(state, input, computeStats(input).meanEdgeLength);
}
BENCHMARK(BM_RemeshSkirt)->Unit(benchmark::kMillisecond);

// Coarsening: test_geometry's curved sheet (a 30 × 30 grid on a quarter cylinder, edges 0.033
// and 0.052 of the radius) remeshed at 0.05, where its quality test asserts 72% in band.
static void BM_RemeshCurvedSheetCoarser(benchmark::State& state) {
    runRemesh(state, test::makeCurvedSheet(30, 1.0), 0.05);
}
BENCHMARK(BM_RemeshCurvedSheetCoarser)->Unit(benchmark::kMillisecond);

// A ~100k-face sheet with a little noise in its height.
static ClothMesh noisySheet100k() {
    ClothMesh m;
    const int n = 224;  // 2 * 224^2 = 100352 faces
    std::vector<VertexHandle> v;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i)
            v.push_back(m.add_vertex(Vec3(i, j, ((i * 31 + j * 17) % 7) * 0.05)));
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const auto a = v[size_t(j * (n + 1) + i)], b = v[size_t(j * (n + 1) + i + 1)];
            const auto c = v[size_t((j + 1) * (n + 1) + i + 1)],
                       d = v[size_t((j + 1) * (n + 1) + i)];
            m.add_face(a, b, c);
            m.add_face(a, c, d);
        }
    return m;
}

// Taubin, 10 iterations, on a ~100k-face sheet.
static void BM_Taubin100k(benchmark::State& state) {
    const ClothMesh m = noisySheet100k();
    for (auto _ : state) benchmark::DoNotOptimize(smoothTaubin(m, SmoothParams{}).size());
    state.counters["faces"] = double(m.n_faces());
}
BENCHMARK(BM_Taubin100k)->Unit(benchmark::kMillisecond);

// What the Smooth command adds to BM_Taubin100k: the check that the smoothing made no face pass
// through another (keepFromCrossing), on the same sheet and result.
static void BM_KeepFromCrossing100k(benchmark::State& state) {
    const ClothMesh m = noisySheet100k();
    const std::vector<Vec3> smoothed = smoothTaubin(m, SmoothParams{});
    for (auto _ : state) {
        std::vector<Vec3> after = smoothed;
        benchmark::DoNotOptimize(keepFromCrossing(m, after));
    }
}
BENCHMARK(BM_KeepFromCrossing100k)->Unit(benchmark::kMillisecond);

static void BM_BvhClosestPoint(benchmark::State& state) {
    const ClothMesh m = makeDefaultSkirt().mesh;
    const TriangleBvh bvh(m);
    size_t i = 0;
    for (auto _ : state) {
        const Vec3 p = m.point(VertexHandle(int(i++ % m.n_vertices()))) + Vec3(0.01, 0.02, -0.01);
        benchmark::DoNotOptimize(bvh.closest(p).distance);
    }
}
BENCHMARK(BM_BvhClosestPoint);

// ---- Sketched folds (issue 5) ----------------------------------------------------------------

namespace {

// The default skirt seen from the front, as the editor frames it.
CameraState frontCamera() {
    CameraState c;
    c.valid = true;
    c.position = Vec3(0, 0.74, 3.2);
    c.focalPoint = Vec3(0, 0.74, 0);
    c.viewUp = Vec3(0, 1, 0);
    c.viewAngle = 30;
    return c;
}

// 500 screen samples from the waist to the hem, slightly curved, in a 1000 x 800 viewport.
std::vector<std::array<double, 2>> strokeAcrossTheSkirt(int points = 500) {
    std::vector<std::array<double, 2>> s;
    for (int i = 0; i < points; ++i) {
        const double t = i / double(points - 1);
        s.push_back({500 + 40 * std::sin(3 * t), 200 + 420 * t});
    }
    return s;
}

std::vector<Vec3> surfaceStroke(const ClothMesh& m) {
    return projectScreenStroke(TriangleBvh(m), frontCamera(), 1000, 800, strokeAcrossTheSkirt())
        .points;
}

}  // namespace

static void BM_ProjectStroke500(benchmark::State& state) {
    const ClothMesh m = makeDefaultSkirt().mesh;
    const TriangleBvh bvh(m);
    const auto screen = strokeAcrossTheSkirt();
    size_t hits = 0;
    for (auto _ : state) {
        hits = projectScreenStroke(bvh, frontCamera(), 1000, 800, screen).points.size();
        benchmark::DoNotOptimize(hits);
    }
    state.counters["hits"] = double(hits);
}
BENCHMARK(BM_ProjectStroke500)->Unit(benchmark::kMillisecond);

// Issue 28: the same stroke as a million screen points (a file or a tablet could give one).
static void BM_ProjectStrokeMillion(benchmark::State& state) {
    const ClothMesh m = makeDefaultSkirt().mesh;
    const TriangleBvh bvh(m);
    const auto screen = strokeAcrossTheSkirt(1000000);
    size_t hits = 0;
    for (auto _ : state) {
        hits = projectScreenStroke(bvh, frontCamera(), 1000, 800, screen).points.size();
        benchmark::DoNotOptimize(hits);
    }
    state.counters["hits"] = double(hits);
}
BENCHMARK(BM_ProjectStrokeMillion)->Unit(benchmark::kMillisecond)->Iterations(3);

// Baseline for the projection: the same 500 rays tested against every triangle.
static void BM_ProjectStroke500BruteForce(benchmark::State& state) {
    const ClothMesh m = makeDefaultSkirt().mesh;
    const MeshSnapshot s = takeSnapshot(m);
    const auto screen = strokeAcrossTheSkirt();
    for (auto _ : state) {
        size_t hits = 0;
        for (const auto& px : screen) {
            const Ray r = cameraRay(frontCamera(), 1000, 800, px[0], px[1]);
            double best = 1e300;
            for (const auto& t : s.faces) {
                // Möller-Trumbore
                const Vec3 a = s.points[t[0]], e1 = s.points[t[1]] - a, e2 = s.points[t[2]] - a;
                const Vec3 pv = r.direction % e2;
                const double det = e1 | pv;
                if (std::abs(det) < 1e-18) continue;
                const Vec3 tv = r.origin - a;
                const double u = (tv | pv) / det;
                if (u < 0 || u > 1) continue;
                const Vec3 qv = tv % e1;
                const double v = (r.direction | qv) / det;
                if (v < 0 || u + v > 1) continue;
                const double d = (e2 | qv) / det;
                if (d > 0 && d < best) best = d;
            }
            hits += best < 1e300 ? 1 : 0;
        }
        benchmark::DoNotOptimize(hits);
    }
}
BENCHMARK(BM_ProjectStroke500BruteForce)->Unit(benchmark::kMillisecond);

// The parameters a new fold gets in the editor: the model's default height and width.
static FoldParams editorFoldParams(const ClothMesh& m) {
    FoldParams p;
    p.height = defaultFoldHeight(m);
    p.width = defaultFoldWidth(m);
    return p;
}

// Building a fold from a stroke across the model (refinement, chain, band, placement), on a mesh
// the command has copied, with the editor's surface index.
static void BM_BuildFold(benchmark::State& state) {
    const ClothMesh m = makeDefaultSkirt().mesh;
    const auto stroke = surfaceStroke(m);
    const Vec3 eye = frontCamera().position;
    const TriangleBvh bvh(m);  // the editor keeps one per surface state
    const FoldParams p = editorFoldParams(m);
    FoldReport r;
    for (auto _ : state) {
        state.PauseTiming();
        ClothMesh work = m;
        state.ResumeTiming();
        std::vector<Fold> folds;
        r = buildFold(work, folds, stroke, p, 1, &eye, &bvh);
        benchmark::DoNotOptimize(work.n_faces());
    }
    state.counters["band"] = double(r.bandVertices);
    state.counters["added"] = double(r.addedVertices);
}
BENCHMARK(BM_BuildFold)->Unit(benchmark::kMillisecond);

// The whole Sketch fold command: build, both snapshots, push (the mesh rebuilt once more).
static void BM_SketchFoldCommand(benchmark::State& state) {
    const DefaultModel skirt = makeDefaultSkirt();
    const auto stroke = surfaceStroke(skirt.mesh);
    const Vec3 eye = frontCamera().position;
    Document doc;
    doc.reset(skirt.mesh, ProjectState{}, QString());
    const TriangleBvh bvh(doc.mesh());
    for (auto _ : state) {
        doc.undoStack()->push(
            makeSketchFoldCommand(&doc, stroke, editorFoldParams(skirt.mesh), &eye, nullptr, &bvh)
                .release());
        state.PauseTiming();
        doc.undoStack()->undo();
        state.ResumeTiming();
    }
}
BENCHMARK(BM_SketchFoldCommand)->Unit(benchmark::kMillisecond);

// One step of a control-point drag: the merging Edit fold command built and pushed.
static void BM_ControlPointDrag(benchmark::State& state) {
    const DefaultModel skirt = makeDefaultSkirt();
    const auto stroke = surfaceStroke(skirt.mesh);
    const Vec3 eye = frontCamera().position;
    Document doc;
    doc.reset(skirt.mesh, ProjectState{}, QString());
    doc.undoStack()->push(
        makeSketchFoldCommand(&doc, stroke, editorFoldParams(skirt.mesh), &eye).release());
    const int32_t id = doc.state().folds[0].id;
    FoldParams p = foldParams(doc.state().folds[0]);
    int i = 0;
    for (auto _ : state) {
        p.profile.controls[0][0] = 0.6 + 0.3 * std::sin(0.1 * i++);
        doc.undoStack()->push(makeEditFoldCommand(&doc, id, p, 42).release());
    }
}
BENCHMARK(BM_ControlPointDrag)->Unit(benchmark::kMillisecond);

// ---- Cloth simulation (issue 4) ------------------------------------------------------------

namespace {

double maxStretch(const ClothMesh& mesh, const std::vector<Vec3>& p) {
    double s = 1;
    for (auto e : mesh.edges()) {
        const auto h = mesh.halfedge_handle(e, 0);
        const auto a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
        const double rest = (mesh.point(a) - mesh.point(b)).norm();
        if (rest > 0) s = std::max(s, (p[size_t(a.idx())] - p[size_t(b.idx())]).norm() / rest);
    }
    return s;
}

// A fixed number of frames after the same 30, so that every run does the same work and the
// counters (sweeps, stretch) are the same from run to run: only the times vary. maxStretch is
// the largest at the end of any of those frames, for Drapery and Bullet alike.
constexpr int kClothFrames = 150;

// selfCollision: off in the frames compared with Bullet's soft body (it has none either) and in
// the baseline BM_ClothFrame, on in BM_ClothFrameSelfCollision*.
void runFrames(benchmark::State& state, bool colliders,
               double stretchRate = ClothParams{}.stretchRate, double k = ClothParams{}.k,
               bool selfCollision = false, bool meshBodies = false) {
    DefaultModel skirt = makeDefaultSkirt();
    if (meshBodies)
        // The same bodies as triangle meshes with even triangles at the cloth's edge length (as
        // a scanned body has): a distance grid each, and the exact contacts with their
        // triangles.
        for (Collider& c : skirt.colliders) {
            if (c.type == ColliderType::Plane) continue;
            const ColliderSurface surface = colliderSurface(c, 1.0);
            ClothMesh body;
            std::vector<VertexHandle> v;
            for (const Vec3& p : surface.points) v.push_back(body.add_vertex(p));
            for (const auto& t : surface.triangles) body.add_face(v[t[0]], v[t[1]], v[t[2]]);
            RemeshParams rp;
            rp.edgeLength = computeStats(skirt.mesh).meanEdgeLength;
            rp.creaseAngle = 180;
            remeshIsotropic(body, rp);
            body.garbage_collection();
            const MeshSnapshot snap = takeSnapshot(body);
            c.type = ColliderType::Mesh;
            c.points = snap.points;
            c.faces = snap.faces;
        }
    ClothParams params;
    params.selfCollision = selfCollision;
    params.stretchRate = stretchRate;
    params.k = k;
    params.bend = k * ClothParams{}.bend / ClothParams{}.k;
    ClothSolver solver(skirt.mesh, params, colliders ? skirt.colliders : std::vector<Collider>{});
    for (int i = 0; i < 30; ++i) solver.frame();  // past the first fall
    const long long sweepsBefore = solver.stats().sweepsRun;
    const long long checksBefore = solver.stats().selfChecks;
    double worst = 1;  // the largest stretch at the end of a timed frame
    for (auto _ : state) {
        solver.frame();
        worst = std::max(worst, solver.stats().maxStretch);
    }
    state.counters["sweeps_per_frame"] = double(solver.stats().sweepsRun - sweepsBefore) /
                                         double(std::max<int64_t>(state.iterations(), 1));
    state.counters["substeps"] = solver.stats().substeps;
    state.counters["us_per_substep"] =
        benchmark::Counter(double(solver.stats().substeps) * double(state.iterations()),
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["maxStretch"] = worst;
    state.counters["sweeps"] = solver.stats().substepSweeps;
    if (selfCollision) {
        state.counters["self_candidates"] = double(solver.stats().selfCandidates);
        if (meshBodies) state.counters["body_candidates"] = double(solver.stats().bodyCandidates);
        state.counters["self_checks_per_frame"] = double(solver.stats().selfChecks - checksBefore) /
                                                  double(std::max<int64_t>(state.iterations(), 1));
    }
}

}  // namespace

// One frame (1/60 s) of the default skirt: springs, Provot's correction and tethers, no bodies.
static void BM_ClothFrame(benchmark::State& state) {
    runFrames(state, false);
}
BENCHMARK(BM_ClothFrame)->Iterations(kClothFrames)->Unit(benchmark::kMillisecond);

// The same frames with self-collision on (issue 24's bar: at most 1.5 x BM_ClothFrame).
static void BM_ClothFrameSelfCollision(benchmark::State& state) {
    runFrames(state, false, ClothParams{}.stretchRate, ClothParams{}.k, true);
}
BENCHMARK(BM_ClothFrameSelfCollision)->Iterations(kClothFrames)->Unit(benchmark::kMillisecond);

// The same at s = 1.07, about Bullet's stretch (its worst frame ends just over Bullet's, so the
// comparison at equal or smaller stretch takes s 1.065 or 1.06).
static void BM_ClothFrameStretch107(benchmark::State& state) {
    runFrames(state, false, 1.07);
}
BENCHMARK(BM_ClothFrameStretch107)->Iterations(kClothFrames)->Unit(benchmark::kMillisecond);

// Tighter still, for a point at or below Bullet's stretch at 132 iterations.
static void BM_ClothFrameStretch106(benchmark::State& state) {
    runFrames(state, false, 1.06);
}
BENCHMARK(BM_ClothFrameStretch106)->Iterations(kClothFrames)->Unit(benchmark::kMillisecond);

// Between the two: the loosest of the three whose worst frame stays within Bullet's.
static void BM_ClothFrameStretch1065(benchmark::State& state) {
    runFrames(state, false, 1.065);
}
BENCHMARK(BM_ClothFrameStretch1065)->Iterations(kClothFrames)->Unit(benchmark::kMillisecond);

// A soft cloth (k 40, s 1.3, bending scaled with k): more sub-steps than its stability needs and
// more sweeps a sub-step, so Provot's limit holds (see chooseSubsteps and frame()).
static void BM_ClothFrameSoft(benchmark::State& state) {
    runFrames(state, false, 1.3, 40);
}
BENCHMARK(BM_ClothFrameSoft)->Iterations(kClothFrames)->Unit(benchmark::kMillisecond);

// The same with the skirt's bodies (hips sphere, legs capsule, ground).
static void BM_ClothFrameWithBodies(benchmark::State& state) {
    runFrames(state, true);
}
BENCHMARK(BM_ClothFrameWithBodies)->Iterations(kClothFrames)->Unit(benchmark::kMillisecond);

// The same bodies as triangle meshes, with self-collision (what an imported body costs).
static void BM_ClothFrameSelfCollisionMeshBodies(benchmark::State& state) {
    runFrames(state, true, ClothParams{}.stretchRate, ClothParams{}.k, true, true);
}
BENCHMARK(BM_ClothFrameSelfCollisionMeshBodies)
    ->Iterations(kClothFrames)
    ->Unit(benchmark::kMillisecond);

// With the bodies and self-collision, as the editor runs it at its defaults.
static void BM_ClothFrameSelfCollisionWithBodies(benchmark::State& state) {
    runFrames(state, true, ClothParams{}.stretchRate, ClothParams{}.k, true);
}
BENCHMARK(BM_ClothFrameSelfCollisionWithBodies)
    ->Iterations(kClothFrames)
    ->Unit(benchmark::kMillisecond);

// The default skirt remeshed at half its edge length (about 26k vertices), self-collision on,
// with state.range(0) threads (issue 24's bar: two threads at least 1.6 x one; only
// self-collision runs in two lanes so far). The work is split the same way at any thread count,
// so both runs compute the same frames bit for bit.
static void BM_ClothFrameFineSkirt(benchmark::State& state) {
    static const ClothMesh fine = [] {
        ClothMesh mesh = makeDefaultSkirt().mesh;
        RemeshParams rp;
        rp.edgeLength = 0.5 * computeStats(mesh).meanEdgeLength;
        remeshIsotropic(mesh, rp);
        mesh.garbage_collection();
        return mesh;
    }();
    SolverOptions options;
    options.threads = int(state.range(0));
    ClothSolver solver(fine, ClothParams{}, {}, options);
    for (int i = 0; i < 10; ++i) solver.frame();
    for (auto _ : state) solver.frame();
    state.counters["vertices"] = double(fine.n_vertices());
    state.counters["substeps"] = solver.stats().substeps;
    state.counters["self_candidates"] = double(solver.stats().selfCandidates);
}
BENCHMARK(BM_ClothFrameFineSkirt)->Arg(1)->Arg(2)->Iterations(40)->Unit(benchmark::kMillisecond);

// The peer: Bullet's soft body on the same mesh, waist pinned, gravity, bending links, one frame
// of 1/60 s as one internal step with state.range(0) position iterations (Drapery runs its
// sub-steps x sweeps; 132 is about its count per frame on this mesh).
static void BM_BulletSoftBodyFrame(benchmark::State& state) {
    const DefaultModel skirt = makeDefaultSkirt();
    const MeshSnapshot s = takeSnapshot(skirt.mesh);
    btSoftBodyRigidBodyCollisionConfiguration config;
    btCollisionDispatcher dispatcher(&config);
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver constraints;
    btSoftRigidDynamicsWorld world(&dispatcher, &broadphase, &constraints, &config);
    world.setGravity(btVector3(0, -9.81, 0));
    btSoftBodyWorldInfo& info = world.getWorldInfo();
    info.m_gravity = btVector3(0, -9.81, 0);
    info.m_sparsesdf.Initialize();
    std::vector<btScalar> verts;
    for (const Vec3& p : s.points)
        verts.insert(verts.end(), {btScalar(p[0]), btScalar(p[1]), btScalar(p[2])});
    std::vector<int> tris;
    for (const auto& t : s.faces) tris.insert(tris.end(), {int(t[0]), int(t[1]), int(t[2])});
    btSoftBody* body =
        btSoftBodyHelpers::CreateFromTriMesh(info, verts.data(), tris.data(), int(s.faces.size()));
    body->generateBendingConstraints(2);
    body->m_cfg.piterations = int(state.range(0));
    body->m_cfg.kDP = 0.02;
    body->setTotalMass(float(s.points.size()) * 0.0015f);
    for (size_t i = 0; i < s.pinned.size(); ++i)
        if (s.pinned[i]) body->setMass(int(i), 0);
    world.addSoftBody(body);
    for (int i = 0; i < 30; ++i) world.stepSimulation(1.0f / 60, 1, 1.0f / 60);
    std::vector<Vec3> p(s.points.size());
    double worst = 1;  // the largest stretch at the end of a timed frame, measured untimed
    for (auto _ : state) {
        world.stepSimulation(1.0f / 60, 1, 1.0f / 60);
        state.PauseTiming();
        for (int i = 0; i < body->m_nodes.size(); ++i) {
            const btVector3& x = body->m_nodes[i].m_x;
            p[size_t(i)] = Vec3(x.x(), x.y(), x.z());
        }
        worst = std::max(worst, maxStretch(skirt.mesh, p));
        state.ResumeTiming();
    }
    state.counters["maxStretch"] = worst;
    world.removeSoftBody(body);
    delete body;
}
BENCHMARK(BM_BulletSoftBodyFrame)
    ->Arg(4)
    ->Arg(132)
    ->Iterations(kClothFrames)
    ->Unit(benchmark::kMillisecond);

// ---- Fold eraser (issue 6) ------------------------------------------------------------------

namespace {

// A patch on the front of the default skirt whose hole has about 100 boundary vertices.
std::vector<int> eraseSelection(const ClothMesh& m) {
    const TriangleBvh bvh(m);
    const Vec3 centre = bvh.closest(Vec3(0, 0.72, 0.4)).point;
    return facesInSphere(m, centre, 0.18);
}

}  // namespace

// Arg 1: the editor's default (the faired fill); arg 0: Algorithm 1 as published (fill, remesh
// twice, Taubin once), the pipeline the bar names.
static void BM_EraseHole100(benchmark::State& state) {
    const ClothMesh m = makeDefaultSkirt().mesh;
    const auto faces = eraseSelection(m);
    EraseParams params;
    params.fair = state.range(0) != 0;
    EraseReport r;
    for (auto _ : state) {
        state.PauseTiming();
        ClothMesh work = m;
        std::vector<Fold> folds;
        state.ResumeTiming();
        r = eraseFaces(work, folds, faces, params);
        benchmark::DoNotOptimize(work.n_faces());
    }
    // The hole's outline: vertices of removed faces that keep a face outside the selection.
    std::vector<char> sel(m.n_faces(), 0);
    for (int f : faces) sel[size_t(f)] = 1;
    size_t boundary = 0;
    for (auto v : m.vertices()) {
        bool in = false, out = false;
        for (auto f : m.vf_range(v)) (sel[size_t(f.idx())] ? in : out) = true;
        boundary += in && out ? 1 : 0;
    }
    state.counters["holeVertices"] = double(boundary);
    state.counters["facesRemoved"] = double(r.facesRemoved);
    state.counters["facesAdded"] = double(r.facesAdded);
    state.counters["minAngle"] = r.minAngle;
    state.counters["deviation"] = r.deviation;
}
BENCHMARK(BM_EraseHole100)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// ---- Undo memory (issue 9) ----------------------------------------------------------------

namespace {

// A remesh step on the default skirt and a simulated skirt: what a topology step holds.
struct TopologyStep {
    Document doc;
    ReplaceMeshCommand* step = nullptr;
    TopologyStep() {
        doc.reset(makeDefaultSkirt().mesh, ProjectState{}, QString());
        RemeshParams p;
        p.iterations = 1;
        doc.undoStack()->push(makeRemeshCommand(&doc, p).release());
        step =
            dynamic_cast<ReplaceMeshCommand*>(const_cast<QUndoCommand*>(doc.undoStack()->step(0)));
    }
};

}  // namespace

// Compacting one remesh step of the default skirt (both snapshots deflated); counters give the
// bytes before and after, and the cost of one undo + redo of the compacted step relative to a
// plain one is BM_UndoRedoTopologyStep/1 against /0 in the same run.
static void BM_CompactTopologyStep(benchmark::State& state) {
    size_t before = 0, after = 0;
    for (auto _ : state) {
        state.PauseTiming();
        TopologyStep t;
        before = t.step->undoBytes();
        state.ResumeTiming();
        t.step->compactUndo();
        state.PauseTiming();
        after = t.step->undoBytes();
        state.ResumeTiming();
    }
    state.counters["bytesBefore"] = double(before);
    state.counters["bytesAfter"] = double(after);
    state.counters["ratio"] = double(before) / double(std::max<size_t>(after, 1));
}
BENCHMARK(BM_CompactTopologyStep)->Unit(benchmark::kMillisecond);

static void BM_UndoRedoTopologyStep(benchmark::State& state) {
    TopologyStep t;
    if (state.range(0)) t.step->compactUndo();
    for (auto _ : state) {
        t.doc.undoStack()->undo();
        t.doc.undoStack()->redo();
    }
}
BENCHMARK(BM_UndoRedoTopologyStep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// ---- Cast shadows (issue 8) ----------------------------------------------------------------

// The default skirt, its hips and legs and the ground, lit from the view's default key light
// through the front camera: Arg(0) rays per vertex.
namespace {

// The default skirt and its bodies as the view hands them to the shadow and occlusion passes.
struct SkirtScene {
    std::vector<Vec3> clothPoints;
    std::vector<std::array<uint32_t, 3>> clothTris;
    std::vector<ColliderSurface> bodies;
    std::vector<ShadowSurface> scene;
};

std::unique_ptr<SkirtScene> skirtScene() {
    auto out = std::make_unique<SkirtScene>();
    const DefaultModel skirt = makeDefaultSkirt();
    for (auto v : skirt.mesh.vertices()) out->clothPoints.push_back(skirt.mesh.point(v));
    for (auto f : skirt.mesh.faces()) {
        std::array<uint32_t, 3> t{};
        int k = 0;
        for (auto v : skirt.mesh.fv_range(f)) t[size_t(k++)] = uint32_t(v.idx());
        out->clothTris.push_back(t);
    }
    Vec3 lo = out->clothPoints[0], hi = out->clothPoints[0];
    for (const Vec3& p : out->clothPoints) lo.minimize(p), hi.maximize(p);
    for (const Collider& c : skirt.colliders)
        out->bodies.push_back(colliderSurface(c, (hi - lo).norm()));
    out->scene.push_back({&out->clothPoints, &out->clothTris, true, true});
    for (size_t i = 0; i < out->bodies.size(); ++i)
        out->scene.push_back({&out->bodies[i].points, &out->bodies[i].triangles,
                              skirt.colliders[i].type != ColliderType::Plane});
    return out;
}

}  // namespace

// Ambient occlusion of the default skirt and its bodies (both sides of the cloth), by rays per
// vertex side.
static void BM_SkirtOcclusion(benchmark::State& state) {
    const auto skirt = skirtScene();
    OcclusionParams params;
    params.samples = int(state.range(0));
    double mean = 0;
    for (auto _ : state) {
        const auto ao = sceneAmbientOcclusion(skirt->scene, params);
        double sum = 0;
        for (float x : ao[0].front) sum += x;
        mean = sum / double(ao[0].front.size());
        benchmark::DoNotOptimize(mean);
    }
    state.counters["meanOpenness"] = mean;
}
BENCHMARK(BM_SkirtOcclusion)->Arg(16)->Arg(32)->Unit(benchmark::kMillisecond);

static void BM_SkirtShadows(benchmark::State& state) {
    const DefaultModel skirt = makeDefaultSkirt();
    std::vector<Vec3> clothPoints;
    for (auto v : skirt.mesh.vertices()) clothPoints.push_back(skirt.mesh.point(v));
    std::vector<std::array<uint32_t, 3>> clothTris;
    for (auto f : skirt.mesh.faces()) {
        std::array<uint32_t, 3> t{};
        int k = 0;
        for (auto v : skirt.mesh.fv_range(f)) t[size_t(k++)] = uint32_t(v.idx());
        clothTris.push_back(t);
    }
    Vec3 lo = clothPoints[0], hi = clothPoints[0];
    for (const Vec3& p : clothPoints) lo.minimize(p), hi.maximize(p);
    std::vector<ColliderSurface>
        bodies;  // as the view draws them: the ground spans the cloth's diagonal
    for (const Collider& c : skirt.colliders)
        bodies.push_back(colliderSurface(c, (hi - lo).norm()));
    std::vector<ShadowSurface> scene{{&clothPoints, &clothTris, true}};
    for (size_t i = 0; i < bodies.size(); ++i)
        scene.push_back({&bodies[i].points, &bodies[i].triangles,
                         skirt.colliders[i].type != ColliderType::Plane});
    CameraState cam;
    cam.valid = true;
    cam.position = Vec3(0, 0.7, 3.0);
    cam.focalPoint = Vec3(0, 0.7, 0);
    const Vec3 light =
        keyLightDirection(cam, RenderSettings{}.lightAzimuth, RenderSettings{}.lightElevation);
    ShadowParams params;
    params.samples = int(state.range(0));
    size_t receivers = 0, shadowed = 0;
    for (auto _ : state) {
        const auto vis = sceneLightVisibility(scene, light, params);
        receivers = shadowed = 0;
        for (const auto& v : vis)
            for (float x : v) receivers++, shadowed += x < 0.5f ? 1 : 0;
        benchmark::DoNotOptimize(shadowed);
    }
    state.counters["receivers"] = double(receivers);
    state.counters["shadowedShare"] = double(shadowed) / double(std::max<size_t>(1, receivers));
}
BENCHMARK(BM_SkirtShadows)->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);

// ---- Scanned sketches (issue 7) -------------------------------------------------------------

namespace {

// A 4000×3000 phone photo of 20 marker strokes: blur, noise, paper grain, uneven light, a tilt.
const cv::Mat& scan4000() {
    static const cv::Mat img = [] {
        auto lines = test::bandStrokes(4000, 3000, 20, 8.0, 11);
        cv::Mat m = test::drawLines(4000, 3000, lines);
        test::degrade(m, lines, {1.2, 8, 12, 0.45, 0, -2.0}, 5);
        return m;
    }();
    return img;
}

}  // namespace

static void BM_ExtractSketch4000x3000(benchmark::State& state) {
    cv::setNumThreads(1);
    const SketchImage img = test::toSketchImage(scan4000());
    SketchExtraction ex;
    for (auto _ : state) {
        ex = extractSketchStrokes(img);
        benchmark::DoNotOptimize(ex.strokes.data());
    }
    state.counters["strokes"] = double(ex.strokes.size());
}
BENCHMARK(BM_ExtractSketch4000x3000)->Unit(benchmark::kMillisecond);

// The thinning step alone on the working-size ink mask: ours (the ink's border only) against
// OpenCV's ximgproc::thinning (every pixel, every pass) as the baseline.
namespace {
cv::Mat workingMask() {
    cv::Mat small, grey, mask;
    cv::resize(scan4000(), small, cv::Size(2000, 1500), 0, 0, cv::INTER_AREA);
    cv::cvtColor(small, grey, cv::COLOR_BGR2GRAY);
    cv::adaptiveThreshold(grey, mask, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY_INV, 31,
                          25);
    return mask;
}
}  // namespace

static void BM_ThinMask2000x1500(benchmark::State& state) {
    const cv::Mat mask = workingMask();
    const std::vector<uint8_t> m(mask.data, mask.data + mask.total());
    for (auto _ : state) benchmark::DoNotOptimize(thinZhangSuen(m, mask.cols, mask.rows).data());
    state.counters["inkPixels"] = double(cv::countNonZero(mask));
}
BENCHMARK(BM_ThinMask2000x1500)->Unit(benchmark::kMillisecond);

static void BM_ThinMask2000x1500OpenCv(benchmark::State& state) {
    cv::setNumThreads(1);
    const cv::Mat mask = workingMask();
    cv::Mat out;
    for (auto _ : state) {
        cv::ximgproc::thinning(mask, out, cv::ximgproc::THINNING_ZHANGSUEN);
        benchmark::DoNotOptimize(out.data);
    }
}
BENCHMARK(BM_ThinMask2000x1500OpenCv)->Unit(benchmark::kMillisecond);

// ---- Hostile inputs (issue 9) ----------------------------------------------------------------

// Opening every file of tests/data/malformed (each is refused or repaired); the slowest one is the
// figure that matters ("refused within 2 s").
static void BM_MalformedCorpus(benchmark::State& state) {
    namespace fs = std::filesystem;
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(DRAPERY_TEST_DATA "/malformed"))
        if (e.path().extension() != ".py") files.push_back(e.path().string());
    double slowest = 0;
    for (auto _ : state) {
        for (const std::string& f : files) {
            const auto t0 = std::chrono::steady_clock::now();
            const std::string ext = fs::path(f).extension().string();
            try {
                if (ext == ".png" || ext == ".jpg" || ext == ".bmp" || ext == ".webp") {
                    loadSketchImage(f);
                } else {
                    Document doc;
                    doc.open(QString::fromStdString(f));
                }
            } catch (const std::exception&) {
            }
            slowest = std::max(slowest, std::chrono::duration<double, std::milli>(
                                            std::chrono::steady_clock::now() - t0)
                                            .count());
        }
    }
    state.counters["files"] = double(files.size());
    state.counters["slowestMs"] = slowest;
}
BENCHMARK(BM_MalformedCorpus)->Unit(benchmark::kMillisecond);

// ---- Large meshes (issue 28: a 2-million-face OBJ took 14 s to read) -----------------------

// Curvature and crest lines (the drape lines of line art) on the default skirt, at rest and
// draped (issue 25's bar: at most 15 ms, so line art stays interactive).
static void BM_CrestLinesSkirt(benchmark::State& state) {
    const ClothMesh skirt = makeDefaultModel("skirt").mesh;
    size_t lines = 0;
    for (auto _ : state) lines = crestLines(skirt).size();
    state.counters["lines"] = double(lines);
    state.counters["faces"] = double(skirt.n_faces());
}
BENCHMARK(BM_CrestLinesSkirt)->Unit(benchmark::kMillisecond);

// The default skirt draped by 120 frames at the defaults, as the tests drape it.
const ClothMesh& drapedSkirt() {
    static const ClothMesh draped = [] {
        const DefaultModel skirt = makeDefaultModel("skirt");
        ClothMesh m = skirt.mesh;
        setPositions(m, simulateCloth(m, ClothParams{}, skirt.colliders, 120));
        m.update_normals();
        return m;
    }();
    return draped;
}

static void BM_CrestLinesDrape(benchmark::State& state) {
    const ClothMesh& skirt = drapedSkirt();
    size_t lines = 0;
    for (auto _ : state) lines = crestLines(skirt).size();
    state.counters["lines"] = double(lines);
}
BENCHMARK(BM_CrestLinesDrape)->Unit(benchmark::kMillisecond);

// What line art finds again when only the camera moves (the crests kept): the silhouettes,
// hems and creases from a new eye, and every segment of every kind (the GPU's depth test then
// hides what the cloth covers).
static void BM_LineArtPerView(benchmark::State& state) {
    const ClothMesh& skirt = drapedSkirt();
    const std::vector<CrestLine> crests = crestLines(skirt);
    const CameraState camera = fitCamera(skirt, Vec3(1, 0.3, 1));
    size_t segments = 0;
    for (auto _ : state)
        segments = lineArtSegments(skirt, {}, camera.position, {}, nullptr, &crests).size();
    state.counters["segments"] = double(segments);
}
BENCHMARK(BM_LineArtPerView)->Unit(benchmark::kMillisecond);

// The SVG's lines: every segment's visible runs found by rays every 2 px, chained and tidied,
// at 800 × 800 (crests included).
static void BM_VisibleLineArt800(benchmark::State& state) {
    const ClothMesh& skirt = drapedSkirt();
    const CameraState camera = fitCamera(skirt, Vec3(1, 0.3, 1));
    size_t paths = 0;
    for (auto _ : state) paths = visibleLineArt(skirt, {}, camera, 800, 800).size();
    state.counters["paths"] = double(paths);
}
BENCHMARK(BM_VisibleLineArt800)->Unit(benchmark::kMillisecond);

// ---- Layered export (issue 25 part 6) -------------------------------------------------------

namespace {

// Pictures as the view renders them for a layered export, side × side: a cloth ellipse over a
// background, lit, shadowed and occluded in bands, with five kinds of line over it.
LayerRenders syntheticRenders(int side) {
    LayerRenders r;
    r.width = r.height = side;
    const size_t n = size_t(side) * size_t(side) * 4;
    for (auto* p :
         {&r.background, &r.coverage, &r.colour, &r.light, &r.shadow, &r.occlusion, &r.full})
        p->assign(n, 255);
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
            const size_t i = (size_t(y) * size_t(side) + size_t(x)) * 4;
            const double u = (x - side / 2.0) / (side * 0.3), v = (y - side / 2.0) / (side * 0.45);
            const bool cloth = u * u + v * v < 1;
            const uint8_t shade = uint8_t(120 + 100 * (0.5 + 0.5 * std::sin(x * 0.01)));
            for (int c = 0; c < 3; ++c) {
                r.background[i + size_t(c)] = uint8_t(230 - c);
                r.coverage[i + size_t(c)] = cloth ? 255 : 0;
                r.colour[i + size_t(c)] = cloth ? uint8_t(200 + 8 * c) : uint8_t(230 - c);
                r.light[i + size_t(c)] = cloth ? shade : uint8_t(230 - c);
                r.shadow[i + size_t(c)] =
                    cloth && x % 700 < 200 ? uint8_t(shade / 2) : r.light[i + size_t(c)];
                r.occlusion[i + size_t(c)] = cloth && y % 500 < 40
                                                 ? uint8_t(r.shadow[i + size_t(c)] * 0.8)
                                                 : r.shadow[i + size_t(c)];
                r.full[i + size_t(c)] = r.occlusion[i + size_t(c)];
            }
        }
    Picture lines = r.full;
    for (int k = 0; k < 5; ++k) {
        for (int y = 0; y < side; ++y)
            for (int x = side / 4 + k * 97 + y / 9; x < side / 4 + k * 97 + y / 9 + 3; ++x) {
                if (x >= side) continue;
                const size_t i = (size_t(y) * size_t(side) + size_t(x)) * 4;
                for (int c = 0; c < 3; ++c) lines[i + size_t(c)] = 30;
            }
        r.lines.push_back({"line " + std::to_string(k), {30, 30, 30}, lines});
    }
    return r;
}

}  // namespace

// Splitting an 8K view into its layers, and encoding them as OpenRaster (issue 25's bar: an
// 8K layered export in at most 10 s, renders included). The baseline: Qt encoding the flat
// picture alone as PNG, as a flat export does.
static void BM_LayerSplit(benchmark::State& state) {
    const LayerRenders renders = syntheticRenders(int(state.range(0)));
    for (auto _ : state) {
        state.PauseTiming();
        LayerRenders copy = renders;
        state.ResumeTiming();
        benchmark::DoNotOptimize(splitIntoLayers(std::move(copy)).size());
    }
}
BENCHMARK(BM_LayerSplit)->Arg(8192)->Iterations(2)->Unit(benchmark::kMillisecond);

static void BM_EncodeOpenRaster(benchmark::State& state) {
    const int side = int(state.range(0));
    LayerRenders renders = syntheticRenders(side);
    const Picture merged = stackedPicture(renders);
    const auto layers = splitIntoLayers(std::move(renders));
    size_t bytes = 0;
    for (auto _ : state) bytes = encodeOpenRaster(layers, side, side, merged).size();
    state.counters["MB"] = double(bytes) / 1e6;
}
BENCHMARK(BM_EncodeOpenRaster)->Arg(8192)->Iterations(2)->Unit(benchmark::kMillisecond);

// An 8K (7680 × 4320) export of the default skirt in toon, as drapery-cli makes it: drawn,
// encoded and written. The layered OpenRaster (issue 25's bar: at most 10 s) against the flat
// PNG, in the same run. They draw with OpenGL: run drapery-bench under xvfb-run; without a
// display they are skipped.
static void exportEightK(benchmark::State& state, bool layered) {
    if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) {
        state.SkipWithError("needs a display for OpenGL (xvfb-run)");
        return;
    }
    static int argc = 1;
    static char name[] = "drapery-bench";
    static char* argv[] = {name, nullptr};
    static const std::unique_ptr<QApplication> app = [] {
        setDefaultGlFormat();
        return std::make_unique<QApplication>(argc, argv);
    }();
    const std::string out =
        QDir::temp().filePath(layered ? "drapery-bench.ora" : "drapery-bench.png").toStdString();
    std::vector<std::string> args{"drapery-cli", "render", "default",   layered ? "--layers" : "-o",
                                  out,           "--size", "7680x4320", "--style",
                                  "toon"};
    std::vector<char*> raw;
    for (std::string& a : args) raw.push_back(a.data());
    for (auto _ : state)
        if (runCli(int(raw.size()), raw.data()) != 0) state.SkipWithError("the export failed");
    state.counters["MB"] = double(std::filesystem::file_size(out)) / 1e6;
    std::filesystem::remove(out);
}
static void BM_ExportLayers8K(benchmark::State& state) {
    exportEightK(state, true);
}
static void BM_ExportFlat8K(benchmark::State& state) {
    exportEightK(state, false);
}
BENCHMARK(BM_ExportFlat8K)->Iterations(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExportLayers8K)->Iterations(2)->Unit(benchmark::kMillisecond);

static void BM_EncodeFlatPngQt(benchmark::State& state) {
    const int side = int(state.range(0));
    const LayerRenders renders = syntheticRenders(side);
    const QImage image(renders.full.data(), side, side, side * 4, QImage::Format_RGBX8888);
    size_t bytes = 0;
    for (auto _ : state) {
        QByteArray out;
        QBuffer buffer(&out);
        buffer.open(QIODevice::WriteOnly);
        image.save(&buffer, "PNG");
        bytes = size_t(out.size());
    }
    state.counters["MB"] = double(bytes) / 1e6;
}
BENCHMARK(BM_EncodeFlatPngQt)->Arg(8192)->Iterations(2)->Unit(benchmark::kMillisecond);

namespace {

// A garment-sized sheet of about 100,000 triangles (a 224 × 224 grid, 2 m across, in centimetres
// with a wave), written once as binary glTF, ASCII FBX (Z up, as Blender's or Maya's exports
// state it) and OBJ, the baseline of the same mesh.
struct SceneFiles {
    std::string glb, fbx, obj;
    size_t faces = 0;
};

const SceneFiles& sceneFiles() {
    static const SceneFiles files = [] {
        SceneFiles f;
        const std::string dir = std::filesystem::temp_directory_path().string();
        f.glb = dir + "/drapery-bench-garment.glb";
        f.fbx = dir + "/drapery-bench-garment.fbx";
        f.obj = dir + "/drapery-bench-garment.obj";
        ClothMesh m = test::makeGrid(224, 200.0 / 224);
        for (auto v : m.vertices()) m.point(v)[2] = 3 * std::sin(0.2 * m.point(v)[0]);
        f.faces = m.n_faces();
        exportMesh(m, f.glb);
        exportMesh(m, f.obj);
        test::writeFile(f.fbx, test::fbxFile({test::pieceOf(m, "garment")}, 2, 1, 1.0));
        return f;
    }();
    return files;
}

void importScene(benchmark::State& state, const std::string& path) {
    for (auto _ : state) {
        ImportReport report;
        std::string units;
        benchmark::DoNotOptimize(importAsProject(path, report, units).mesh.n_faces());
    }
    state.counters["faces"] = double(sceneFiles().faces);
}

}  // namespace

// The whole import of a 100k-face garment (the bar: at most 1 s): assimp in its own
// process, the stream, and the mesh build with its checks and repairs ...
static void BM_ImportGlb100k(benchmark::State& state) {
    importScene(state, sceneFiles().glb);
}
BENCHMARK(BM_ImportGlb100k)->Unit(benchmark::kMillisecond)->Iterations(5);

static void BM_ImportFbx100k(benchmark::State& state) {
    importScene(state, sceneFiles().fbx);
}
BENCHMARK(BM_ImportFbx100k)->Unit(benchmark::kMillisecond)->Iterations(5);

// ... against the same mesh as OBJ through Drapery's own reader, the baseline.
static void BM_ImportObj100k(benchmark::State& state) {
    importScene(state, sceneFiles().obj);
}
BENCHMARK(BM_ImportObj100k)->Unit(benchmark::kMillisecond)->Iterations(5);

namespace {

// A 1000 × 1000 grid of 2 million triangles, written once as OBJ, binary PLY and a project.
struct LargeFiles {
    std::string obj, ply, project;
    size_t faces = 0;
};

const LargeFiles& largeFiles() {
    static const LargeFiles files = [] {
        LargeFiles f;
        const std::string dir = std::filesystem::temp_directory_path().string();
        f.obj = dir + "/drapery-bench-large.obj";
        f.ply = dir + "/drapery-bench-large.ply";
        f.project = dir + "/drapery-bench-large.drapery";
        ClothMesh m = test::makeGrid(1000, 0.002);
        for (auto v : m.vertices()) m.point(v)[2] = 0.01 * std::sin(40 * m.point(v)[0]);
        f.faces = m.n_faces();
        exportMesh(m, f.obj);
        exportMesh(m, f.ply, MeshExportOptions{true});
        saveProject(f.project, m, ProjectState{});
        return f;
    }();
    return files;
}

}  // namespace

// Drapery's reader and mesh build (validation, weld, repairs) ...
static void BM_ReadLargeObj(benchmark::State& state) {
    const LargeFiles& f = largeFiles();
    for (auto _ : state) {
        ImportReport report;
        benchmark::DoNotOptimize(importMesh(f.obj, report).n_faces());
    }
    state.counters["faces"] = double(f.faces);
}
BENCHMARK(BM_ReadLargeObj)->Unit(benchmark::kMillisecond)->Iterations(3);

// ... against OpenMesh's own OBJ reader building its own mesh (no checks), the baseline.
static void BM_ReadLargeObjOpenMesh(benchmark::State& state) {
    const LargeFiles& f = largeFiles();
    for (auto _ : state) {
        TriMeshBase m;
        OpenMesh::IO::read_mesh(m, f.obj);
        benchmark::DoNotOptimize(m.n_faces());
    }
}
BENCHMARK(BM_ReadLargeObjOpenMesh)->Unit(benchmark::kMillisecond)->Iterations(3);

static void BM_ReadLargePly(benchmark::State& state) {
    const LargeFiles& f = largeFiles();
    for (auto _ : state) {
        ImportReport report;
        benchmark::DoNotOptimize(importMesh(f.ply, report).n_faces());
    }
}
BENCHMARK(BM_ReadLargePly)->Unit(benchmark::kMillisecond)->Iterations(3);

static void BM_ReadLargePlyOpenMesh(benchmark::State& state) {
    const LargeFiles& f = largeFiles();
    for (auto _ : state) {
        TriMeshBase m;
        OpenMesh::IO::read_mesh(m, f.ply);
        benchmark::DoNotOptimize(m.n_faces());
    }
}
BENCHMARK(BM_ReadLargePlyOpenMesh)->Unit(benchmark::kMillisecond)->Iterations(3);

static void BM_LoadLargeProject(benchmark::State& state) {
    const LargeFiles& f = largeFiles();
    for (auto _ : state) benchmark::DoNotOptimize(loadProject(f.project).mesh.n_faces());
}
BENCHMARK(BM_LoadLargeProject)->Unit(benchmark::kMillisecond)->Iterations(3);

// Encoding and an atomic write, as File → Save does.
static void BM_SaveLargeProject(benchmark::State& state) {
    const LargeFiles& f = largeFiles();
    const ProjectData d = loadProject(f.project);
    const std::string out = f.project + ".saved";
    for (auto _ : state) saveProject(out, d.mesh, d.state);
    state.counters["MB"] = double(std::filesystem::file_size(out)) / (1 << 20);
    std::filesystem::remove(out);
    std::filesystem::remove(out + "~");
}
BENCHMARK(BM_SaveLargeProject)->Unit(benchmark::kMillisecond)->Iterations(3);

int main(int argc, char** argv) {
    // As the editor and the CLI run (model/memory.h); DRAPERY_BENCH_DEFAULT_MALLOC=1 measures
    // with glibc's defaults instead.
    if (!std::getenv("DRAPERY_BENCH_DEFAULT_MALLOC")) keepFreedMemoryForReuse();
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
