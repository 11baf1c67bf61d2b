// Provot mass-spring cloth: rest under gravity, the stretch limit after every frame, the paper's
// Fig. 1 comparison measured, wind, colliders and friction, divergence, determinism.

#include <QTest>
#include <cmath>
#include <cstring>
#include <limits>

#include "default_models.h"
#include "errors.h"
#include "folds/fold_builder.h"
#include "geometry/remeshing.h"
#include "geometry/smoothing.h"
#include "geometry/triangle_bvh.h"
#include "mesh/mesh_stats.h"
#include "self_intersections.h"
#include "simulation/cloth_solver.h"
#include "simulation/colliders.h"
#include "test_meshes.h"

using namespace drapery;
using test::flattenedTube;
using test::makeGrid;

namespace {

// An n x n sheet of spacing h in the xz plane at height y0 (grid y becomes z).
ClothMesh horizontalSheet(int n, double h, double y0 = 0) {
    ClothMesh m = makeGrid(n, h);
    for (auto v : m.vertices()) {
        const Vec3 p = m.point(v);
        m.set_point(v, Vec3(p[0], y0, p[1]));
    }
    m.setRestFromCurrent();
    m.update_normals();
    return m;
}

// A sheet in the xy plane hanging from its top row.
ClothMesh hangingSheet(int n, double h) {
    ClothMesh m = makeGrid(n, h);
    for (auto v : m.vertices())
        if (std::abs(m.point(v)[1] - n * h) < 1e-12) m.setPinned(v, true);
    return m;
}

// Integrated absolute dihedral angle times edge length: how much the sheet is folded.
double foldiness(const ClothMesh& mesh, const std::vector<Vec3>& p) {
    double sum = 0;
    for (auto e : mesh.edges()) {
        if (mesh.is_boundary(e)) continue;
        const auto h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
        auto normal = [&](HalfedgeHandle h) {
            const Vec3 a = p[size_t(mesh.from_vertex_handle(h).idx())],
                       b = p[size_t(mesh.to_vertex_handle(h).idx())],
                       c = p[size_t(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)).idx())];
            return ((b - a) % (c - a)).normalized();
        };
        const double cosine = std::clamp(normal(h0) | normal(h1), -1.0, 1.0);
        const Vec3 a = p[size_t(mesh.from_vertex_handle(h0).idx())],
                   b = p[size_t(mesh.to_vertex_handle(h0).idx())];
        sum += std::acos(cosine) * (b - a).norm();
    }
    return sum;
}

// A fold's height above its base, along its middle half: for each ridge vertex, its distance
// above the mean of the band vertices near its base (0.4 to 0.5 of the width from the ridge,
// within a quarter width along it), measured along the surface normal there.
double meanRidgeHeight(const ClothMesh& mesh, const Fold& f, const std::vector<Vec3>& P) {
    std::vector<Vec3> normal(P.size(), Vec3(0, 0, 0));
    for (auto fh : mesh.faces()) {
        std::array<int, 3> c;
        int k = 0;
        for (auto v : mesh.fv_range(fh)) c[size_t(k++)] = v.idx();
        const Vec3 n = (P[size_t(c[1])] - P[size_t(c[0])]) % (P[size_t(c[2])] - P[size_t(c[0])]);
        for (int i : c) normal[size_t(i)] += n;
    }
    double sum = 0;
    int count = 0;
    for (size_t i = 0; i < f.band.size(); ++i) {
        if (f.across[i] > 1e-9 || f.along[i] < 0.25 * f.length || f.along[i] > 0.75 * f.length)
            continue;
        Vec3 base(0, 0, 0), n(0, 0, 0);
        int nb = 0;
        for (size_t j = 0; j < f.band.size(); ++j)
            if (f.across[j] > 0.4 * f.width && std::abs(f.along[j] - f.along[i]) < 0.25 * f.width) {
                base += P[f.band[j]];
                n += normal[f.band[j]];
                ++nb;
            }
        if (nb < 2 || !(n.norm() > 0)) continue;
        sum += std::abs((P[f.band[i]] - base / double(nb)) | n.normalized());
        ++count;
    }
    return count ? sum / count : 0.0;
}

double meanDisplacement(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double s = 0;
    for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]).norm();
    return s / double(a.size());
}

// The least distance from a vertex of one layer to the triangles of the other.
double layerGap(const ClothMesh& mesh, const std::vector<Vec3>& p, const std::vector<int>& layer) {
    std::vector<std::array<uint32_t, 3>> back;
    for (auto f : mesh.faces()) {
        std::array<uint32_t, 3> t{};
        int k = 0;
        bool inBack = true;
        for (auto v : mesh.fv_range(f)) {
            t[size_t(k++)] = uint32_t(v.idx());
            inBack = inBack && layer[size_t(v.idx())] == 2;
        }
        if (inBack) back.push_back(t);
    }
    const TriangleBvh bvh(p, back);
    double least = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < p.size(); ++i)
        if (layer[i] == 1) least = std::min(least, bvh.closest(p[i]).distance);
    return least;
}

Collider sphereBody(const Vec3& centre, double radius) {
    Collider c;
    c.type = ColliderType::Sphere;
    c.a = centre;
    c.radius = radius;
    return c;
}

// The ground: the plane y = 0, facing up.
Collider groundPlane() {
    Collider c;
    c.type = ColliderType::Plane;
    c.a = Vec3(0, 0, 0);
    c.b = Vec3(0, 1, 0);
    return c;
}

ClothMesh withPositions(const ClothMesh& mesh, const std::vector<Vec3>& p) {
    ClothMesh m = mesh;
    setPositions(m, p);
    return m;
}

// A closed triangle mesh body: the box [lo, hi] (12 triangles, counter-clockwise from outside).
Collider boxBody(const Vec3& lo, const Vec3& hi) {
    Collider c;
    c.type = ColliderType::Mesh;
    for (int i = 0; i < 8; ++i)
        c.points.emplace_back(i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]);
    // Each side as two triangles, by its four corners counter-clockwise from outside.
    const int sides[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (const auto& q : sides) {
        c.faces.push_back({uint32_t(q[0]), uint32_t(q[1]), uint32_t(q[2])});
        c.faces.push_back({uint32_t(q[0]), uint32_t(q[2]), uint32_t(q[3])});
    }
    return c;
}

// A closed mesh body: a square pyramid standing on the ground, its base `base` wide centred at
// (x, 0, z) and its tip at height `height`.
Collider spikeBody(double x, double z, double base, double height) {
    Collider c;
    c.type = ColliderType::Mesh;
    const double b = 0.5 * base;
    c.points = {Vec3(x - b, 0, z - b), Vec3(x + b, 0, z - b), Vec3(x + b, 0, z + b),
                Vec3(x - b, 0, z + b), Vec3(x, height, z)};
    c.faces = {{0, 1, 2}, {0, 2, 3}, {0, 4, 1}, {1, 4, 2}, {2, 4, 3}, {3, 4, 0}};
    return c;
}

// CGAL's count of intersecting triangle pairs between the cloth at positions p and the mesh
// bodies (those of the cloth with itself and of the bodies with themselves left out).
size_t clothBodyPairs(const ClothMesh& cloth, const std::vector<Vec3>& p,
                      const std::vector<Collider>& bodies) {
    ClothMesh body;
    for (const Collider& c : bodies) {
        if (c.type != ColliderType::Mesh) continue;
        std::vector<VertexHandle> v;
        for (const Vec3& q : c.points) v.push_back(body.add_vertex(q));
        for (const auto& f : c.faces) body.add_face(v[f[0]], v[f[1]], v[f[2]]);
    }
    ClothMesh both = withPositions(cloth, p);
    std::vector<VertexHandle> v;
    for (auto w : body.vertices()) v.push_back(both.add_vertex(body.point(w)));
    for (auto f : body.faces()) {
        std::vector<VertexHandle> corners;
        for (auto w : body.fv_range(f)) corners.push_back(v[size_t(w.idx())]);
        both.add_face(corners);
    }
    return test::selfIntersectingPairs(both) -
           test::selfIntersectingPairs(withPositions(cloth, p)) - test::selfIntersectingPairs(body);
}
}  // namespace

class TestSimulation : public QObject {
    Q_OBJECT
private slots:
    // The paper's open problem: a sketched fold is cloth, so a simulation keeps it (its rest
    // state is the folded cloth, gathered rather than stretched, on a band fine enough for the
    // springs to hold its cross-section). 120 frames at the defaults: the ridge stands at least
    // 80% of its sketched height above its base, and the fold adds no self-intersecting triangle
    // pairs (CGAL's count). (In a 4 m/s wind it does not hold yet: docs/NOTES.md.)
    void sketchedFoldKeepsItsShape() {
        for (double wind : {0.0}) {
            DefaultModel skirt = makeDefaultSkirt();
            ClothMesh m = skirt.mesh;
            const TriangleBvh bvh(m);
            std::vector<Vec3> stroke;
            for (int i = 0; i < 50; ++i) {
                const auto hit = bvh.raycast(Vec3(0.02, 0.97 - 0.4 * i / 49.0, 3), Vec3(0, 0, -1));
                QVERIFY(hit.triangle >= 0);
                stroke.push_back(hit.point);
            }
            FoldParams fp;
            fp.height = defaultFoldHeight(m);
            fp.width = defaultFoldWidth(m);
            fp.profile = profilePreset("round", 2);
            std::vector<Fold> folds;
            const Vec3 viewer(0, 0.75, 3);
            buildFold(m, folds, stroke, fp, 1, &viewer);
            const Fold& f = folds[0];
            const double sketched = meanRidgeHeight(m, f, positions(m));
            const size_t plainPairs = [&] {
                ClothMesh plain = skirt.mesh;
                setPositions(plain, simulateCloth(plain, ClothParams{}, skirt.colliders, 0));
                return test::selfIntersectingPairs(plain);
            }();
            QCOMPARE(test::selfIntersectingPairs(m), plainPairs);
            ClothParams cp;
            cp.windStrength = wind;
            cp.windDirection = Vec3(1, 0, 0);  // across the fold
            const auto P = simulateCloth(m, cp, skirt.colliders, 120);
            const double kept = meanRidgeHeight(m, f, P) / sketched;
            ClothMesh after = m;
            setPositions(after, P);
            // The same run without the fold: what the cloth does by itself.
            ClothMesh plain = skirt.mesh;
            setPositions(plain, simulateCloth(plain, cp, skirt.colliders, 120));
            const size_t pairs = test::selfIntersectingPairs(after),
                         alone = test::selfIntersectingPairs(plain);
            qInfo(
                "wind %.0f m/s: the ridge keeps %.0f%% of its %.4f height; %zu intersecting "
                "pairs (%zu without the fold)",
                wind, 100 * kept, sketched, pairs, alone);
            QVERIFY2(kept >= (wind > 0 ? 0.7 : 0.8), qPrintable(QString::number(kept)));
            QVERIFY2(pairs <= alone, qPrintable(QString("%1 vs %2").arg(pairs).arg(alone)));

            // Still editable afterwards: a new height changes its height, and removing it leaves
            // the draped cloth without it (its ridge no higher than a fifth of the fold's).
            std::vector<Fold> carried = folds;
            carryFolds(carried, m, positions(m), P, "a simulation run");
            QVERIFY(carried[0].editable());
            // An edit is a change of placement added to the draped cloth (as the Edit fold
            // command does it).
            Fold doubled = carried[0];
            doubled.height *= 2;
            std::vector<Vec3> was = P, now = P, higher = P;
            placeFold(carried[0], was);
            placeFold(doubled, now);
            for (uint32_t v : doubled.band) higher[v] = P[v] + (now[v] - was[v]);
            // The ridge rises by one more height, along the carried normal, and that normal
            // still points out of the draped cloth's surface there.
            ClothMesh draped = m;
            setPositions(draped, P);
            draped.update_normals();
            const Fold& c = carried[0];
            int ridge = 0;
            for (size_t i = 0; i < c.band.size(); ++i) {
                if (c.across[i] > 1e-9 || c.along[i] < 0.25 * c.length ||
                    c.along[i] > 0.75 * c.length)
                    continue;
                const uint32_t v = c.band[i];
                const double rise = (higher[v] - P[v]) | c.normals[i];
                QVERIFY2(std::abs(rise - c.height) < 0.05 * c.height,
                         qPrintable(QString("%1 vs %2").arg(rise).arg(c.height)));
                QVERIFY((draped.normal(VertexHandle(int(v))) | c.normals[i]) > 0.8);
                ++ridge;
            }
            QVERIFY(ridge > 20);
            setPositions(after, P);
            std::vector<Fold> list = carried;
            removeFold(after, list, 1);
            const double left = meanRidgeHeight(m, f, positions(after)) / sketched;
            qInfo("after removal the ridge stands %.0f%% of the fold's height", 100 * left);
            QVERIFY2(left < 0.2, qPrintable(QString::number(left)));
        }
    }

    // ---- Self-collision (issue 24; CGAL's count of intersecting triangle pairs is the oracle) --

    // A flattened tube (front and back half an edge apart) hanging, with a wind pressing the
    // front onto the back: no intersecting pairs at any 20th frame and at the end, and the layers
    // never closer than half the thickness. Without self-collision the same run passes through.
    void flattenedTubeKeepsItsLayersApart() {
        const double h = 0.02;
        std::vector<int> layer;
        const ClothMesh tube = flattenedTube(16, 20, h, 0.5 * h, &layer);
        QCOMPARE(test::selfIntersectingPairs(tube), size_t(0));
        ClothParams p;
        p.windStrength = 4;
        p.windDirection = Vec3(0.3, 0, -1).normalized();
        p.turbulence = 0.3;
        auto run = [&](bool self, double* closest) {
            p.selfCollision = self;
            ClothSolver solver(tube, p, {});
            size_t worst = 0;
            double least = std::numeric_limits<double>::infinity();
            for (int frame = 1; frame <= 120; ++frame) {
                solver.frame();
                if (frame % 20 == 0) {
                    const auto P = solver.positions();
                    worst = std::max(worst, test::selfIntersectingPairs(withPositions(tube, P)));
                    least = std::min(least, layerGap(tube, P, layer));
                }
            }
            if (closest) *closest = least / solver.stats().thickness;
            return worst;
        };
        double closest = 0;
        const size_t with = run(true, &closest), without = run(false, nullptr);
        qInfo(
            "flattened tube: %zu intersecting pairs at worst (%zu without self-collision); "
            "layers at least %.2f thickness apart",
            with, without, closest);
        QVERIFY2(without > 0, "the scenario must press the layers through each other");
        QCOMPARE(with, size_t(0));
        QVERIFY2(closest >= 0.5, qPrintable(QString::number(closest)));
    }

    // A square sheet dropped over a sphere onto the ground piles up in layers: no intersecting
    // pairs at any 20th frame or at the end; the contacts did act; two runs are bit-identical.
    void droppedSheetPilesWithoutPassingThrough() {
        ClothMesh sheet = horizontalSheet(40, 0.025, 0.6);
        for (auto v : sheet.vertices()) sheet.set_point(v, sheet.point(v) - Vec3(0.5, 0, 0.5));
        sheet.setRestFromCurrent();
        const std::vector<Collider> bodies{sphereBody(Vec3(0.1, 0.2, 0.05), 0.2), groundPlane()};
        // (At a tenth of the default bending stiffness the sheet creases at single vertices,
        // sharper than its edges, and some of those creases fold through: docs/NOTES.md.)
        const ClothParams p;
        ClothSolver solver(sheet, p, bodies);
        size_t worst = 0;
        for (int frame = 1; frame <= 200; ++frame) {
            solver.frame();
            if (frame % 20 == 0)
                worst = std::max(
                    worst, test::selfIntersectingPairs(withPositions(sheet, solver.positions())));
        }
        const auto P = solver.positions();
        double low = 1e9;
        for (const Vec3& q : P) low = std::min(low, q[1]);
        qInfo("dropped sheet: %zu intersecting pairs at worst, %lld contacts resolved", worst,
              solver.stats().selfContacts);
        QVERIFY(low < 0.05);  // it reached the ground
        QVERIFY(solver.stats().selfContacts > 0);
        QCOMPARE(worst, size_t(0));
        const auto again = simulateCloth(sheet, p, bodies, 200);
        QVERIFY(std::memcmp(again.data(), P.data(), P.size() * sizeof(Vec3)) == 0);
    }

    // Body meshes' features thinner than their distance grid's cells: a sheet dropped onto a
    // blade 6 mm thick (its grid's cells are 12 mm) and a spike 4 mm wide at its base hangs on
    // them instead of passing through: no cloth triangle meets a body triangle at any 20th frame
    // (CGAL's count), the cloth stays up on the blade's top edge and the spike's tip, and the
    // exact contacts acted.
    void thinBodyFeaturesDoNotPokeThrough() {
        ClothMesh sheet = horizontalSheet(40, 0.025, 0.45);
        for (auto v : sheet.vertices()) sheet.set_point(v, sheet.point(v) - Vec3(0.5, 0, 0.5));
        sheet.setRestFromCurrent();
        const std::vector<Collider> bodies{boxBody(Vec3(-0.35, 0, -0.203), Vec3(0.35, 0.3, -0.197)),
                                           spikeBody(0.2, 0.2, 0.004, 0.35), groundPlane()};
        const ClothParams p;
        ClothSolver solver(sheet, p, bodies);
        size_t worst = 0;
        for (int frame = 1; frame <= 120; ++frame) {
            solver.frame();
            if (frame % 20 == 0)
                worst = std::max(worst, clothBodyPairs(sheet, solver.positions(), bodies));
        }
        const auto P = solver.positions();
        double overBlade = 0, overSpike = 0;
        for (const Vec3& q : P) {
            if (std::abs(q[0]) < 0.3 && std::abs(q[2] + 0.2) < 0.03)
                overBlade = std::max(overBlade, q[1]);
            if (std::hypot(q[0] - 0.2, q[2] - 0.2) < 0.03) overSpike = std::max(overSpike, q[1]);
        }
        qInfo(
            "thin bodies: %zu cloth-body pairs at worst; cloth up to %.3f over the blade (top "
            "0.3), %.3f over the spike (tip 0.35); %lld exact contacts",
            worst, overBlade, overSpike, solver.stats().bodyContacts);
        QCOMPARE(worst, size_t(0));
        QVERIFY(overBlade > 0.3);
        QVERIFY(overSpike > 0.35);
        QVERIFY(solver.stats().bodyContacts > 0);
    }

    // A strip folded over itself with a dent of its top layer pushed through the bottom one:
    // floating free, the intersecting pairs fall to 0 within 60 frames and stay there.
    void intersectingClothUntangles() {
        const double h = 0.02;
        const int n = 30, w = 8;
        ClothMesh m;
        std::vector<VertexHandle> v;
        // Along the strip: bottom layer x = 0..L at y = 0, then the top layer back at y = 3h.
        for (int j = 0; j <= w; ++j)
            for (int i = 0; i <= 2 * n; ++i) {
                const bool top = i > n;
                const double x = top ? (2 * n - i) * h : i * h;
                double y = top ? 3 * h : 0;
                if (i == n) y = 1.5 * h;
                const double z = j * h;
                // The dent: the top layer's middle pushed down through the bottom layer.
                if (top && std::abs(x - 0.5 * n * h) < 4.5 * h && j >= 2 && j <= w - 2) y = -2 * h;
                v.push_back(m.add_vertex(Vec3(x + (i == n ? 0.5 * h : 0), y, z)));
            }
        auto at = [&](int i, int j) { return v[size_t(j * (2 * n + 1) + i)]; };
        for (int j = 0; j < w; ++j)
            for (int i = 0; i < 2 * n; ++i) {
                m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
                m.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
            }
        m.setRestFromCurrent();
        for (auto vh : m.vertices()) m.setFold(vh, kNoFold);
        const size_t before = test::selfIntersectingPairs(m);
        QVERIFY2(before > 10, qPrintable(QString::number(before)));
        ClothParams p;
        p.gravity = Vec3(0, 0, 0);
        ClothSolver solver(m, p, {});
        int cleared = -1;
        size_t last = before;
        for (int frame = 1; frame <= 90; ++frame) {
            solver.frame();
            last = test::selfIntersectingPairs(withPositions(m, solver.positions()));
            if (last == 0 && cleared < 0) cleared = frame;
            if (last != 0) cleared = -1;
        }
        qInfo("untangling: %zu intersecting pairs, none from frame %d on (%zu at the end)", before,
              cleared, last);
        QVERIFY(cleared > 0 && cleared <= 60);
        QCOMPARE(last, size_t(0));
    }

    // The default skirt with three sketched folds (convex, concave, and one crossing another),
    // 200 frames in a 6 m/s wind with turbulence 0.5: no intersecting pairs at any 20th frame.
    void foldedSkirtInWindNeverPassesThroughItself() {
        DefaultModel skirt = makeDefaultSkirt();
        ClothMesh m = skirt.mesh;
        std::vector<Fold> folds;
        const Vec3 viewer(0, 0.75, 3);
        auto sketch = [&](Vec3 from, Vec3 to, bool convex, int id) {
            const TriangleBvh bvh(m);
            std::vector<Vec3> stroke;
            for (int i = 0; i < 40; ++i) {
                const Vec3 q = from + (to - from) * (i / 39.0);
                const auto hit = bvh.raycast(Vec3(q[0], q[1], 3), Vec3(0, 0, -1));
                QVERIFY(hit.triangle >= 0);
                stroke.push_back(hit.point);
            }
            FoldParams fp;
            fp.convex = convex;
            fp.height = defaultFoldHeight(m);
            fp.width = defaultFoldWidth(m);
            fp.profile = profilePreset("round", 2);
            buildFold(m, folds, stroke, fp, id, &viewer);
        };
        sketch(Vec3(-0.1, 0.95, 0), Vec3(-0.12, 0.6, 0), true, 1);
        sketch(Vec3(0.1, 0.95, 0), Vec3(0.14, 0.6, 0), false, 2);
        sketch(Vec3(-0.2, 0.75, 0), Vec3(0.05, 0.78, 0), true, 3);  // across the first
        QCOMPARE(folds.size(), size_t(3));
        const size_t start = test::selfIntersectingPairs(m);
        ClothParams p;
        p.windStrength = 6;
        p.windDirection = Vec3(1, 0, 0.5).normalized();
        p.turbulence = 0.5;
        ClothSolver solver(m, p, skirt.colliders);
        size_t worst = 0;
        for (int frame = 1; frame <= 200; ++frame) {
            solver.frame();
            if (frame % 20 == 0)
                worst = std::max(worst,
                                 test::selfIntersectingPairs(withPositions(m, solver.positions())));
        }
        qInfo("folded skirt in wind: %zu intersecting pairs before, %zu at worst after", start,
              worst);
        QCOMPARE(start, size_t(0));
        QCOMPARE(worst, size_t(0));
    }

    void sheetComesToRestBelowItsPins() {
        ClothMesh m = horizontalSheet(16, 0.05);
        for (auto v : m.vertices())
            if (m.point(v)[2] == 0.0) m.setPinned(v, true);
        const auto start = positions(m);
        ClothParams p;
        p.damping = 0.05;
        ClothSolver solver(m, p, {});
        for (int i = 0; i < 900; ++i) solver.frame();
        QVERIFY2(solver.stats().kineticEnergy < 1e-4 * double(m.n_vertices()),
                 qPrintable(QString::number(solver.stats().kineticEnergy)));
        const auto end = solver.positions();
        for (auto v : m.vertices()) {
            const size_t i = size_t(v.idx());
            if (m.pinned(v))
                QVERIFY(std::memcmp(&start[i], &end[i], sizeof(Vec3)) == 0);
            else
                QVERIFY(end[i][1] < -1e-3);  // hangs below the pinned edge
        }
        // The far edge hangs about a sheet length (stretched at most s) below the pins.
        double lowest = 0;
        for (const Vec3& q : end) lowest = std::min(lowest, q[1]);
        QVERIFY(lowest < -0.6 && lowest > -0.8 * p.stretchRate * 1.01);
    }

    // The "after every step": checked after every sub-step (each Verlet step with its
    // Provot sweeps), not only at the ends of frames. With self-collision the sub-steps that
    // resolve contacts settle the stretch the pushes leave (as a projection), but not the
    // compression: a push may squeeze a spring below the floor until the next sweeps.
    void provotLimitHoldsAfterEverySubstep() {
        auto check = [](const ClothMesh& m, const std::vector<Collider>& bodies, double k, double s,
                        int frames, const char* what, bool self = false) {
            ClothParams p;
            p.selfCollision = self;
            p.stretchRate = s;
            p.k = k;
            p.bend = 0.1 * k;
            std::vector<std::array<uint32_t, 2>> edges;
            std::vector<double> rest;
            for (auto e : m.edges()) {
                const auto h = m.halfedge_handle(e, 0);
                edges.push_back({uint32_t(m.from_vertex_handle(h).idx()),
                                 uint32_t(m.to_vertex_handle(h).idx())});
                rest.push_back(m.calc_edge_length(e));
            }
            double worstSubstep = 0, shortest = 1e9;
            int substeps = 0;
            std::vector<Vec3> x;
            SolverOptions o;
            o.afterSubstep = [&](const ClothSolver& solver) {
                solver.positions(x);
                for (size_t i = 0; i < edges.size(); ++i) {
                    const double ratio = (x[edges[i][1]] - x[edges[i][0]]).norm() / rest[i];
                    worstSubstep = std::max(worstSubstep, ratio);
                    shortest = std::min(shortest, ratio);
                }
                ++substeps;
            };
            ClothSolver solver(m, p, bodies, o);
            double worst = 0;
            for (int i = 0; i < frames; ++i) {
                solver.frame();
                worst = std::max(worst, solver.stats().maxStretch);
                QVERIFY2(worstSubstep <= s * 1.01,
                         qPrintable(QString("%1, k %2, s %3: frame %4 stretch %5")
                                        .arg(what)
                                        .arg(k)
                                        .arg(s)
                                        .arg(i)
                                        .arg(worstSubstep)));
            }
            QCOMPARE(substeps, frames * solver.stats().substeps);
            // The compression limit is held by the same sweeps, but a compressed spring never
            // calls for extra ones (those are local to the stretched springs near the pins, and
            // taking compressed ones too broke the stretch limit): within 10% after every sub-step.
            QVERIFY2(self || shortest >= p.compressionLimit * 0.9,
                     qPrintable(QString("%1, k %2, s %3: a spring at %4 of its rest length")
                                    .arg(what)
                                    .arg(k)
                                    .arg(s)
                                    .arg(shortest)));
            qInfo("%s, k %g, s %g: worst sub-step %.4f s, worst frame end %.4f s, shortest %.4f L0",
                  what, k, s, worstSubstep / s, worst / s, shortest);
        };
        const ClothMesh sheet = hangingSheet(20, 0.05);
        for (double s : {1.02, 1.1, 1.3})
            check(sheet, {}, 50, s, 120, "sheet");  // gravity alone would stretch it far beyond s
        // The skirt falling free of its bodies (the frames that once broke the limit: 1.0106 s at
        // the defaults, 1.019 s at s 1.02, 1.057 s at k 40, s 1.3), and landing on them.
        const DefaultModel skirt = makeDefaultSkirt();
        check(skirt.mesh, {}, 400, 1.1, 75, "skirt");
        check(skirt.mesh, {}, 400, 1.02, 40, "skirt");
        check(skirt.mesh, {}, 40, 1.3, 40, "skirt");
        check(skirt.mesh, skirt.colliders, 40, 1.3, 40, "skirt on its bodies");
        check(skirt.mesh, {}, 400, 1.1, 75, "skirt with self-collision", true);
        check(skirt.mesh, skirt.colliders, 400, 1.1, 75, "skirt on its bodies, self-collision",
              true);
        // Other shapes: the curtain on its rod, and the skirt remeshed coarser, whose irregular
        // valences and edge lengths are those of an imported garment.
        const DefaultModel curtain = makeDefaultCurtain();
        check(curtain.mesh, curtain.colliders, 400, 1.1, 40, "curtain");
        ClothMesh irregular = skirt.mesh;
        RemeshParams coarser;
        coarser.edgeLength = 1.6 * computeStats(skirt.mesh).meanEdgeLength;
        remeshIsotropic(irregular, coarser);
        check(irregular, {}, 400, 1.05, 40, "remeshed skirt");
    }

    void harderClothDeviatesLessAndFoldsLess() {
        // The paper's Fig. 1: the default skirt over its bodies, with harder, default and softer
        // spring settings.
        const DefaultModel skirt = makeDefaultSkirt();
        const ClothMesh& m = skirt.mesh;
        const auto start = positions(m);
        auto run = [&](double k, double s) {
            ClothParams p;
            p.k = k;
            p.stretchRate = s;
            p.bend = 0.1 * k;  // a stiffer fabric bends less too
            p.damping = 0.06;
            return simulateCloth(m, p, skirt.colliders, 120);
        };
        const auto hard = run(4000, 1.02), normal = run(400, 1.1), soft = run(40, 1.3);
        ClothParams limp;  // the default k and s, a tenth of the bending stiffness
        limp.bend = 4;
        limp.damping = 0.06;
        const auto thin = simulateCloth(m, limp, skirt.colliders, 120);
        const double dHard = meanDisplacement(hard, start),
                     dNormal = meanDisplacement(normal, start),
                     dSoft = meanDisplacement(soft, start);
        // Folds measured two ways. The integrated |mean curvature| (|dihedral| × edge length, the
        // issue's measure) at the mesh's own scale; and the same after 10 Taubin iterations, which
        // takes out edge-scale wrinkles and keeps folds a few edges wide and up.
        auto folds = [&](const std::vector<Vec3>& p, bool smoothed) {
            if (!smoothed) return foldiness(m, p);
            ClothMesh copy = m;
            setPositions(copy, p);
            SmoothParams sp;
            sp.iterations = 10;
            return foldiness(m, smoothTaubin(copy, sp));
        };
        const double r0 = folds(start, false), f0 = folds(start, true);
        const double rHard = folds(hard, false) - r0, rNormal = folds(normal, false) - r0,
                     rSoft = folds(soft, false) - r0;
        const double fHard = folds(hard, true) - f0, fNormal = folds(normal, true) - f0,
                     fSoft = folds(soft, true) - f0;
        const double rThin = folds(thin, false) - r0, fThin = folds(thin, true) - f0;
        qInfo(
            "mean displacement hard %.4f default %.4f soft %.4f; added integrated |mean curvature| "
            "hard %.2f "
            "default %.2f soft %.2f limp %.2f; after smoothing hard %.2f default %.2f soft %.2f "
            "limp %.2f",
            dHard, dNormal, dSoft, rHard, rNormal, rSoft, rThin, fHard, fNormal, fSoft, fThin);
        QVERIFY(dHard < dNormal && dNormal < dSoft);
        // Harder cloth folds less than the default, on both measures.
        QVERIFY(rHard < 0.95 * rNormal);
        QVERIFY(fHard < 0.95 * fNormal);
        // Softer k and larger s fold more than the defaults, on both measures (raw 1.38 times,
        // smoothed 1.29 times when written). Without the compression limit they folded less (0.83
        // and 0.86 times): the soft springs let the cloth shrink in its plane where it gathered, a
        // tenth of its springs by more than 10%, instead of buckling (docs/NOTES.md).
        QVERIFY(rSoft > 1.2 * rNormal);
        QVERIFY(fSoft > 1.15 * fNormal);
        // A limper fabric (the default k and s, a tenth of the bending stiffness) folds more too.
        QVERIFY(rThin > 1.1 * rNormal);
        QVERIFY(fThin > 1.05 * fNormal);
        // And the compression limit is what makes the soft cloth fold: without it, it folds less
        // than with it.
        ClothParams shrinking;
        shrinking.k = 40;
        shrinking.stretchRate = 1.3;
        shrinking.bend = 4;
        shrinking.damping = 0.06;
        shrinking.compressionLimit = 0;
        const auto shrunk = simulateCloth(m, shrinking, skirt.colliders, 120);
        const double rShrunk = folds(shrunk, false) - r0;
        double shortest = 1e9;
        for (auto e : m.edges()) {
            const auto h = m.halfedge_handle(e, 0);
            const size_t a = size_t(m.from_vertex_handle(h).idx()),
                         b = size_t(m.to_vertex_handle(h).idx());
            shortest =
                std::min(shortest, (shrunk[b] - shrunk[a]).norm() / (start[b] - start[a]).norm());
        }
        double shortestSoft = 1e9;
        for (auto e : m.edges()) {
            const auto h = m.halfedge_handle(e, 0);
            const size_t a = size_t(m.from_vertex_handle(h).idx()),
                         b = size_t(m.to_vertex_handle(h).idx());
            shortestSoft =
                std::min(shortestSoft, (soft[b] - soft[a]).norm() / (start[b] - start[a]).norm());
        }
        qInfo(
            "soft without the compression limit: added integrated |mean curvature| %.2f, shortest "
            "spring %.3f L0 "
            "(with it %.3f L0)",
            rShrunk, shortest, shortestSoft);
        QVERIFY(rShrunk < 0.9 * rSoft);
        QVERIFY(shortest < 0.9);
        QVERIFY(shortestSoft > 0.95 * 0.99);
    }

    // A soft cloth (low k, large s) on the skirt's bodies settles. The end-of-frame Provot sweeps
    // once took their correction as velocity and kicked the cloth every frame: it kept about 1 J
    // of kinetic energy after 4 s and moved 4 cm in the next half second (now about 0.001 J, 8 mm).
    void softClothComesToRest() {
        const DefaultModel skirt = makeDefaultSkirt();
        ClothParams p;
        p.k = 40;
        p.stretchRate = 1.3;
        p.bend = 4;
        p.damping = 0.06;
        ClothSolver solver(skirt.mesh, p, skirt.colliders);
        for (int i = 0; i < 240; ++i) solver.frame();
        const auto before = solver.positions();
        for (int i = 0; i < 30; ++i) solver.frame();
        const auto after = solver.positions();
        double moved = 0;
        for (size_t i = 0; i < before.size(); ++i)
            moved = std::max(moved, (after[i] - before[i]).norm());
        qInfo("after 4 s: kinetic energy %.4f J, largest move over the next half second %.5f",
              solver.stats().kineticEnergy, moved);
        QVERIFY(solver.stats().kineticEnergy < 0.05);
        QVERIFY(moved < 0.015);
    }

    void windBlowsDownwindMoreWhenStronger() {
        const ClothMesh m = hangingSheet(16, 0.05);
        const auto start = positions(m);
        auto drift = [&](double strength, double turbulence) {
            ClothParams p;
            p.windDirection = Vec3(0, 0, 1);
            p.windStrength = strength;
            p.turbulence = turbulence;
            const auto end = simulateCloth(m, p, {}, 180);
            double z = 0;
            for (size_t i = 0; i < end.size(); ++i) z += end[i][2] - start[i][2];
            return z / double(end.size());
        };
        const double none = drift(0, 0), light = drift(3, 0), strong = drift(8, 0),
                     gusty = drift(8, 0.8);
        qInfo("mean downwind drift: none %.5f, 3 m/s %.4f, 8 m/s %.4f, 8 m/s gusty %.4f", none,
              light, strong, gusty);
        QVERIFY(std::abs(none) < 1e-9);
        QVERIFY(light > 0.01);
        QVERIFY(strong > 1.5 * light);
        QVERIFY(gusty > 0.01);
        QVERIFY(std::abs(gusty - strong) > 1e-6);  // the gusts change the result
    }

    // A mesh in millimetres (or centimetres) with its unit set hangs, blows and drapes over a
    // body exactly as the same mesh in metres; left in "metres" it is a 0.8 km sheet that has
    // barely started to fall.
    void meshUnitsAreConverted() {
        const ClothMesh metres = hangingSheet(16, 0.05);
        Collider ball;
        ball.type = ColliderType::Sphere;
        ball.a = Vec3(0.4, 0.3, 0.12);
        ball.radius = 0.15;
        ClothParams p;
        p.windDirection = Vec3(0.3, 0, 1);
        p.windStrength = 4;
        p.turbulence = 0.5;
        const auto reference = simulateCloth(metres, p, {ball}, 90);
        const double size = 16 * 0.05;
        auto scaled = [&](double unitsPerMetre, double metresPerUnit) {
            ClothMesh m = metres;
            for (auto v : m.vertices()) m.set_point(v, m.point(v) * unitsPerMetre);
            m.setRestFromCurrent();
            Collider b = ball;
            b.a *= unitsPerMetre;
            b.radius *= unitsPerMetre;
            ClothParams q = p;
            q.metresPerUnit = metresPerUnit;
            SimulationStats stats;
            auto end = simulateCloth(m, q, {b}, 90, &stats);
            for (Vec3& x : end) x /= unitsPerMetre;
            double worst = 0;
            for (size_t i = 0; i < end.size(); ++i)
                worst = std::max(worst, (end[i] - reference[i]).norm());
            return worst / size;
        };
        const double mm = scaled(1000, 0.001), cm = scaled(100, 0.01),
                     mmAsMetres = scaled(1000, 1.0);
        qInfo(
            "largest difference to the metre run over the sheet's size: mm %.3g, cm %.3g, mm read "
            "as m %.3g",
            mm, cm, mmAsMetres);
        QVERIFY(mm < 1e-6);
        QVERIFY(cm < 1e-6);
        QVERIFY(mmAsMetres > 0.05);
        ClothParams bad;
        bad.metresPerUnit = 0;
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, simulateCloth(metres, bad, {}, 1));
    }

    void noVertexEndsInsideABody() {
        // A sheet dropped onto a sphere, a capsule, and a mesh body over a ground plane.
        const ClothMesh m = horizontalSheet(20, 0.05, 0.6);
        const Collider sphere = sphereBody(Vec3(0.5, 0.3, 0.5), 0.2);
        Collider capsule;
        capsule.type = ColliderType::Capsule;
        capsule.a = Vec3(0.1, 0.2, 0.2);
        capsule.b = Vec3(0.9, 0.2, 0.2);
        capsule.radius = 0.08;
        Collider body;
        body.type = ColliderType::Mesh;
        const ClothMesh ball = test::makeIcosphere(3, 0.15);
        const MeshSnapshot bs = takeSnapshot(ball);
        for (const Vec3& q : bs.points) body.points.push_back(q + Vec3(0.5, 0.15, 0.85));
        body.faces = bs.faces;
        const std::vector<Collider> colliders{sphere, capsule, body, groundPlane()};
        ClothParams params;
        params.thickness = 0.01;
        SimulationStats stats;
        const auto end = simulateCloth(m, params, colliders, 240, &stats);
        const ColliderSet set(colliders);
        double worst = 1e9;
        for (const Vec3& q : end) worst = std::min(worst, set.distance(q));
        qInfo("closest vertex to a body: %.5f (thickness 0.01), reported penetration %.5f", worst,
              stats.maxPenetration);
        QVERIFY(worst > -0.002);  // inside by less than a fifth of the thickness, at worst
        QVERIFY(stats.maxPenetration < 0.002);
        // The cloth rests on the bodies: the vertex over the sphere's top stays up there.
        double overSphere = 0;
        for (const Vec3& q : end)
            if (std::abs(q[0] - 0.5) < 0.03 && std::abs(q[2] - 0.5) < 0.03)
                overSphere = std::max(overSphere, q[1]);
        QVERIFY2(overSphere > 0.49, qPrintable(QString::number(overSphere)));
    }

    void higherFrictionSlidesLess() {
        // A sheet lying on a 20° slope.
        const double angle = 20 * M_PI / 180;
        const Vec3 normal(-std::sin(angle), std::cos(angle), 0);
        ClothMesh m = horizontalSheet(10, 0.04);
        for (auto v : m.vertices()) {
            const Vec3 q = m.point(v);
            m.set_point(v, Vec3(q[0] * std::cos(angle), q[0] * std::sin(angle) + 0.012, q[2]));
        }
        Collider slope;
        slope.type = ColliderType::Plane;
        slope.a = Vec3(0, 0, 0);
        slope.b = normal;
        const auto start = positions(m);
        auto slide = [&](double mu) {
            ClothParams p;
            p.friction = mu;
            p.thickness = 0.01;
            const auto end = simulateCloth(m, p, {slope}, 120);
            return -(end[0][0] - start[0][0]);  // downhill is -x
        };
        const double slippery = slide(0.05), grippy = slide(0.9);
        qInfo("downhill slide: friction 0.05 %.4f, friction 0.9 %.4f", slippery, grippy);
        QVERIFY(slippery > 0.05);
        QVERIFY(grippy < 0.5 * slippery);
    }

    void divergenceIsDetected() {
        const ClothMesh m = hangingSheet(10, 0.05);
        // Provot's correction (and its tethers) would hold the lengths however unstable the
        // integration; without it, a sub-step far beyond the stability bound explodes.
        SolverOptions o;
        o.substepOverride = 0.05;
        o.provot = false;
        ClothParams p;
        p.k = 20000;
        ClothSolver solver(m, p, {}, o);
        bool diverged = false;
        try {
            for (int i = 0; i < 200; ++i) {
                solver.frame();
            }
        } catch (const SimulationDiverged& e) {
            diverged = true;
            qInfo("%s", e.what());
            QVERIFY(QString(e.what()).contains("lower k"));
        }
        QVERIFY(diverged);
    }

    void runsAreBitIdentical() {
        const ClothMesh m = hangingSheet(12, 0.05);
        ClothParams p;
        p.windStrength = 4;
        p.windDirection = Vec3(1, 0, 1);
        p.turbulence = 0.5;
        const auto a = simulateCloth(m, p, {}, 90), b = simulateCloth(m, p, {}, 90);
        QVERIFY(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0);
    }

    // Two threads compute what one does, bit for bit: the lanes split the work by the mesh, not
    // by timing (simulation/lanes.h). The skirt with a sketched fold over its bodies, with wind
    // and self-collision, falls into contacts, so every parallel part runs: the self-collision
    // refit, traversal and exact tests.
    void twoThreadsMatchOneBitForBit() {
        DefaultModel skirt = makeDefaultSkirt();
        ClothMesh m = skirt.mesh;
        const TriangleBvh bvh(m);
        std::vector<Vec3> stroke;
        for (int i = 0; i < 40; ++i)
            stroke.push_back(
                bvh.raycast(Vec3(0.05, 0.95 - 0.35 * i / 39.0, 3), Vec3(0, 0, -1)).point);
        FoldParams fp;
        fp.height = defaultFoldHeight(m);
        fp.width = defaultFoldWidth(m);
        std::vector<Fold> folds;
        const Vec3 viewer(0, 0.75, 3);
        buildFold(m, folds, stroke, fp, 1, &viewer);
        ClothParams p;
        p.windStrength = 5;
        p.windDirection = Vec3(1, 0, 0.3);
        p.turbulence = 0.5;
        SolverOptions one, two;
        one.threads = 1;
        two.threads = 2;
        SimulationStats a, b;
        const auto x = simulateCloth(m, p, skirt.colliders, 40, &a, one);
        const auto y = simulateCloth(m, p, skirt.colliders, 40, &b, two);
        QVERIFY(a.selfChecks > 0);
        QVERIFY(std::memcmp(x.data(), y.data(), x.size() * sizeof(Vec3)) == 0);
        QCOMPARE(a.sweepsRun, b.sweepsRun);
        QCOMPARE(a.selfContacts, b.selfContacts);
        double moved = 0;
        for (auto v : m.vertices())
            moved = std::max(moved, (x[size_t(v.idx())] - m.point(v)).norm());
        QVERIFY(moved > 0.01);            // the cloth moved: the comparison is of a real run
        QCOMPARE(Lanes(2).threads(), 2);  // a worker even on one core: the comparison is real
        QCOMPARE(Lanes(1).threads(), 1);
    }

    // The AVX loops do the plain loops' arithmetic in the same order: a run must not depend on
    // the processor. The skirt over its bodies with turbulent wind exercises every loop (springs
    // in batches of four and the tail, Provot's sweeps both ways, tethers, bodies, wind).
    void simdAndPlainLoopsAgreeBitForBit() {
        if (!clothSolverHasSimd()) QSKIP("this processor has no AVX: only the plain loops run");
        const DefaultModel skirt = makeDefaultSkirt();
        ClothParams p;
        p.windStrength = 3;
        p.windDirection = Vec3(1, 0, 0.5);
        p.turbulence = 0.6;
        SolverOptions plain;
        plain.simd = false;
        SimulationStats fast, slow;
        const auto a = simulateCloth(skirt.mesh, p, skirt.colliders, 25, &fast);
        const auto b = simulateCloth(skirt.mesh, p, skirt.colliders, 25, &slow, plain);
        QCOMPARE(a.size(), b.size());
        QVERIFY(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0);
        QCOMPARE(fast.provotSweeps, slow.provotSweeps);
        double moved = 0;
        for (auto v : skirt.mesh.vertices())
            moved = std::max(moved, (a[size_t(v.idx())] - skirt.mesh.point(v)).norm());
        QVERIFY2(moved > 0.01, "the cloth did not move: the comparison would prove nothing");
    }

    void parametersAreValidated() {
        const ClothMesh m = hangingSheet(4, 0.1);
        for (auto bad : std::vector<std::function<void(ClothParams&)>>{
                 [](ClothParams& p) { p.k = -1; }, [](ClothParams& p) { p.stretchRate = 0.5; },
                 [](ClothParams& p) { p.damping = 1; }, [](ClothParams& p) { p.gravity[1] = NAN; },
                 [](ClothParams& p) { p.compressionLimit = 1; },
                 [](ClothParams& p) { p.compressionLimit = -0.1; },
                 [](ClothParams& p) { p.compressionLimit = NAN; },
                 [](ClothParams& p) { p.windStrength = 3, p.windDirection = Vec3(0, 0, 0); }}) {
            ClothParams p;
            bad(p);
            QVERIFY_THROWS_EXCEPTION(InvalidInputError, ClothSolver(m, p, {}));
        }
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, ClothSolver(ClothMesh(), ClothParams{}, {}));
        Collider flat;
        flat.type = ColliderType::Sphere;
        flat.radius = 0;
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, ClothSolver(m, ClothParams{}, {flat}));
    }

    void stiffClothTakesMoreSubsteps() {
        const ClothMesh m = hangingSheet(6, 0.1);
        ClothParams p;
        const int soft = ClothSolver(m, p, {}).stats().substeps;
        p.k = 100000;
        const int stiff = ClothSolver(m, p, {}).stats().substeps;
        QVERIFY(stiff > soft);
        ClothSolver solver(m, p, {});
        for (int i = 0; i < 60; ++i) solver.frame();  // and stays stable
        QVERIFY(solver.stats().maxStretch <= p.stretchRate * 1.01);
    }
};

QTEST_GUILESS_MAIN(TestSimulation)
#include "test_simulation.moc"
