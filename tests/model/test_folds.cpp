// Sketched folds (paper §3.2.2, Algorithm 2) and stroke projection: lift heights, locality,
// manifoldness, measured cross-sections of the profiles, editing, removal and hostile strokes.

#include <QTest>
#include <cmath>
#include <set>

#include "default_models.h"
#include "errors.h"
#include "folds/fold_builder.h"
#include "geometry/triangle_bvh.h"
#include "mesh/mesh_stats.h"
#include "sketch/stroke.h"
#include "test_meshes.h"

using namespace drapery;
using test::makeGrid;

namespace {

using Tri = std::array<uint32_t, 3>;

std::vector<Vec3> line(Vec3 a, Vec3 b, int n) {
    std::vector<Vec3> out;
    for (int i = 0; i < n; ++i) out.push_back(a + (b - a) * (double(i) / (n - 1)));
    return out;
}

std::set<Tri> faceSet(const ClothMesh& m) {
    std::set<Tri> s;
    for (const auto& t : takeSnapshot(m).faces) {
        Tri c = t;
        while (c[0] > c[1] || c[0] > c[2]) c = {c[1], c[2], c[0]};
        s.insert(c);
    }
    return s;
}

// Manifold, every face with a real area, and the same boundary loops (a T-junction or a gap would
// open a new one).
void checkSound(const ClothMesh& m, size_t loopsBefore) {
    for (auto v : m.vertices()) QVERIFY2(m.is_manifold(v), "non-manifold vertex");
    const auto stats = computeStats(m);
    double minArea = 1e300;
    for (auto f : m.faces()) minArea = std::min(minArea, m.calc_face_area(f));
    QVERIFY2(minArea > 1e-6 * stats.meanEdgeLength * stats.meanEdgeLength,
             "a face has (almost) no area");
    QCOMPARE(boundaryLoops(m).size(), loopsBefore);
}

size_t loopCount(const ClothMesh& m) {
    return boundaryLoops(m).size();
}

FoldParams withHeight(double h) {
    FoldParams p;
    p.height = h;
    return p;
}

std::vector<uint32_t> spokePoints(const Fold& f) {
    std::vector<uint32_t> out;
    for (const auto& s : f.spokes) out.insert(out.end(), s.points.begin(), s.points.end());
    return out;
}

// Height of the surface above (x, y), by a ray from high above.
double surfaceZ(const ClothMesh& m, double x, double y) {
    TriangleBvh bvh(m);
    const auto hit = bvh.raycast(Vec3(x, y, 100), Vec3(0, 0, -1));
    return hit.triangle >= 0 ? hit.point[2] : std::nan("");
}

}  // namespace

class TestFolds : public QObject {
    Q_OBJECT
private slots:
    void convexAndConcaveLiftByTheHeight();
    void verticesOutsideTheBandDoNotMove();
    void baseLiesEvenlyBesideTheStroke();
    void profilesGiveMeasuredCrossSections();
    void placeFoldMovesOnlyIntermediatePoints();
    void removeRestoresTheSurface();
    void removeKeepsOtherFoldsEditable();
    void strokeAcrossAFoldBakesIt();
    void closedLoopHasNoTaper();
    void strokeAlongTheBoundary();
    void hostileStrokesAreRefused();
    void widthRemeshesTheBand();
    void foldOnTheDefaultSkirt();
    void profilesParseAndValidate();
    void screenStrokesProjectThroughTheCamera();
    void rebuildKeepsIdAndPlace();
};

void TestFolds::convexAndConcaveLiftByTheHeight() {
    for (bool convex : {true, false}) {
        ClothMesh m = makeGrid(30);
        const size_t b0 = loopCount(m);
        std::vector<Fold> folds;
        FoldParams p;
        p.convex = convex;
        p.height = 2.0;
        const auto r = buildFold(m, folds, line({5, 15.3, 0}, {25, 15.3, 0}, 40), p, 1);
        QCOMPARE(folds.size(), size_t(1));
        const Fold& f = folds[0];
        QVERIFY(r.liftedVertices >= 10);
        QCOMPARE(r.addedVertices, f.spokes.size() * 2);
        size_t full = 0;
        for (size_t i = 0; i < f.chain.size(); ++i) {
            const Vec3 d = m.point(VertexHandle(int(f.chain[i]))) - f.origins[i];
            QVERIFY(std::abs(d[0]) < 1e-12 && std::abs(d[1]) < 1e-12);
            QVERIFY(d[2] * (convex ? 1 : -1) >= -1e-12);
            if (f.weights[i] == 1.0) {
                ++full;
                QVERIFY(std::abs(std::abs(d[2]) - 2.0) <= 0.05 * 2.0);
            }
        }
        QVERIFY(full >= 5);
        QVERIFY(std::abs(r.measuredHeight - 2.0) < 0.1);
        // The chain follows the stroke: every chain vertex lies on the line y = 15.3.
        for (const Vec3& o : f.origins) QVERIFY(std::abs(o[1] - 15.3) < 0.35);
        checkSound(m, b0);
    }
}

void TestFolds::verticesOutsideTheBandDoNotMove() {
    ClothMesh m = makeGrid(30);
    const auto before = positions(m);
    std::vector<Fold> folds;
    FoldParams p = withHeight(1.5);
    buildFold(m, folds, line({4, 4, 0}, {24, 20, 0}, 25), p, 3);
    const Fold& f = folds[0];
    std::set<uint32_t> band(f.chain.begin(), f.chain.end());
    band.insert(f.evened.begin(), f.evened.end());  // the base, evened (next test)
    QVERIFY(!f.evened.empty());
    const auto after = positions(m);
    QVERIFY(after.size() > before.size());
    size_t same = 0;
    for (size_t v = 0; v < before.size(); ++v) {
        if (band.count(uint32_t(v))) continue;
        QVERIFY(std::memcmp(&before[v], &after[v], sizeof(Vec3)) == 0);
        ++same;
    }
    QVERIFY(same > 900);
    // Fold ids mark exactly the chain and the new vertices.
    const std::set<uint32_t> chain(f.chain.begin(), f.chain.end());
    for (auto v : m.vertices()) {
        const bool mine = chain.count(uint32_t(v.idx())) || size_t(v.idx()) >= before.size();
        QCOMPARE(m.fold(v) == 3, mine);
    }
}

// A stroke at a slant to the grid: the chain steps from row to row, and its ring of neighbours,
// the fold's base, lay 0.3 to 1.2 cells from the stroke (the flanks changed slope at every step).
// The base is slid across the stroke to an even distance; deleting the fold puts it back.
void TestFolds::baseLiesEvenlyBesideTheStroke() {
    ClothMesh m = makeGrid(30);
    const auto before = positions(m);
    std::vector<Fold> folds;
    const Vec3 a(4, 4.3, 0), b(25, 19.1, 0);
    buildFold(m, folds, line(a, b, 40), withHeight(1.5), 1);
    const Fold& f = folds[0];
    const Vec3 along = (b - a).normalized();
    auto across = [&](const Vec3& q) { return ((q - a) - along * ((q - a) | along)).norm(); };
    std::set<uint32_t> base;
    for (const FoldSpoke& sp : f.spokes)
        if (f.weights[sp.chainIndex] == 1.0) base.insert(sp.ring);
    qInfo("%zu base vertices beside the full-height chain", base.size());
    QVERIFY(base.size() > 20);
    // The share of them within 10% of their median distance from the stroke (a few next to the
    // chain's steps lie nearly on the stroke and stay).
    auto even = [&](const std::vector<Vec3>& P) {
        std::vector<double> d;
        for (uint32_t v : base) d.push_back(across(P[v]));
        std::sort(d.begin(), d.end());
        const double median = d[d.size() / 2];
        return double(
                   std::count_if(d.begin(), d.end(),
                                 [&](double x) { return std::abs(x - median) < 0.1 * median; })) /
               double(d.size());
    };
    const double was = even(before), now = even(positions(m));
    qInfo(
        "base within 10%% of its median distance from the stroke: %.2f before evening, %.2f after",
        was, now);
    QVERIFY(was < 0.4);
    QVERIFY(now > 0.9);
    for (uint32_t v : f.evened)
        QCOMPARE(m.point(VertexHandle(int(v)))[2], 0.0);  // still on the sheet
    removeFold(m, folds, 1);
    const auto restored = positions(m);
    QCOMPARE(restored.size(), before.size());
    QVERIFY(std::memcmp(restored.data(), before.data(), before.size() * sizeof(Vec3)) == 0);
}

void TestFolds::profilesGiveMeasuredCrossSections() {
    // Same stroke, three profiles; the surface height half a cell beside the ridge orders them.
    std::map<std::string, double> z;
    for (const char* name : {"triangle", "round", "slim"}) {
        ClothMesh m = makeGrid(30);
        std::vector<Fold> folds;
        FoldParams p = withHeight(3.0);
        p.profile = profilePreset(name, 2);
        buildFold(m, folds, line({5, 15, 0}, {25, 15, 0}, 40), p, 1);
        z[name] = surfaceZ(m, 15.0, 15.5);
    }
    QVERIFY(z["triangle"] > 0.5 && z["triangle"] < 3.0);
    QVERIFY2(z["round"] > z["triangle"] + 0.2, "round lies above the triangle's straight line");
    QVERIFY2(z["slim"] < z["triangle"] - 0.2, "slim lies below it");
}

void TestFolds::placeFoldMovesOnlyIntermediatePoints() {
    ClothMesh m = makeGrid(20);
    std::vector<Fold> folds;
    FoldParams p = withHeight(1.0);
    buildFold(m, folds, line({3, 10.2, 0}, {17, 10.2, 0}, 30), p, 1);
    auto pos = positions(m);
    const auto before = pos;
    // Re-placing with the same record reproduces the mesh exactly.
    placeFold(folds[0], pos);
    QVERIFY(std::memcmp(pos.data(), before.data(), pos.size() * sizeof(Vec3)) == 0);
    Fold edited = folds[0];
    edited.profile = profilePreset("round", 2);
    placeFold(edited, pos);
    const auto moving = spokePoints(edited);
    const std::set<uint32_t> movingSet(moving.begin(), moving.end());
    size_t moved = 0;
    for (size_t v = 0; v < pos.size(); ++v) {
        const bool same = std::memcmp(&pos[v], &before[v], sizeof(Vec3)) == 0;
        if (!movingSet.count(uint32_t(v)))
            QVERIFY(same);
        else
            moved += same ? 0 : 1;
    }
    QCOMPARE(moved, moving.size());
}

void TestFolds::removeRestoresTheSurface() {
    ClothMesh m = makeGrid(20);
    const auto facesBefore = faceSet(m);
    const auto posBefore = positions(m);
    std::vector<Fold> folds;
    FoldParams p = withHeight(1.0);
    buildFold(m, folds, line({3, 3.4, 0}, {16, 15, 0}, 30), p, 7);
    QVERIFY(m.n_vertices() > posBefore.size());
    removeFold(m, folds, 7);
    QVERIFY(folds.empty());
    QCOMPARE(m.n_vertices(), posBefore.size());
    QVERIFY(faceSet(m) == facesBefore);
    const auto posAfter = positions(m);
    QVERIFY(std::memcmp(posAfter.data(), posBefore.data(), posAfter.size() * sizeof(Vec3)) == 0);
    for (auto v : m.vertices()) QCOMPARE(m.fold(v), kNoFold);
}

void TestFolds::removeKeepsOtherFoldsEditable() {
    ClothMesh m = makeGrid(30);
    std::vector<Fold> folds;
    FoldParams p = withHeight(1.0);
    buildFold(m, folds, line({3, 5.2, 0}, {27, 5.2, 0}, 30), p, 1);
    buildFold(m, folds, line({3, 22.2, 0}, {27, 22.2, 0}, 30), p, 2);
    QVERIFY(folds[0].editable() && folds[1].editable());
    removeFold(m, folds, 1);
    QCOMPARE(folds.size(), size_t(1));
    QVERIFY(folds[0].editable());
    // The remapped record still describes the mesh: re-placing it changes nothing.
    auto pos = positions(m);
    const auto before = pos;
    placeFold(folds[0], pos);
    QVERIFY(std::memcmp(pos.data(), before.data(), pos.size() * sizeof(Vec3)) == 0);
    for (uint32_t v : spokePoints(folds[0])) QCOMPARE(m.fold(VertexHandle(int(v))), 2);
    removeFold(m, folds, 2);
    QCOMPARE(m.n_vertices(), size_t(31 * 31));
}

void TestFolds::strokeAcrossAFoldBakesIt() {
    ClothMesh m = makeGrid(30);
    const size_t b0 = loopCount(m);
    std::vector<Fold> folds;
    FoldParams p = withHeight(1.0);
    buildFold(m, folds, line({3, 15.2, 0}, {27, 15.2, 0}, 30), p, 1);
    TriangleBvh bvh(m);
    std::vector<Vec3> across;
    for (const Vec3& q : line({15.3, 3, 5}, {15.3, 27, 5}, 40))
        across.push_back(bvh.raycast(q, {0, 0, -1}).point);
    const auto r = buildFold(m, folds, across, p, 2);
    QCOMPARE(folds.size(), size_t(2));
    QVERIFY(folds[0].baked && !folds[0].editable());
    QVERIFY(folds[1].editable());
    QCOMPARE(r.baked, std::vector<int32_t>{1});
    checkSound(m, b0);
}

void TestFolds::closedLoopHasNoTaper() {
    ClothMesh m = makeGrid(30);
    const size_t b0 = loopCount(m);
    std::vector<Fold> folds;
    std::vector<Vec3> circle;
    for (int i = 0; i <= 60; ++i) {
        const double a = 2 * M_PI * i / 60;
        circle.push_back(Vec3(15 + 8 * std::cos(a), 15 + 8 * std::sin(a), 0));
    }
    FoldParams p = withHeight(1.0);
    buildFold(m, folds, circle, p, 1);
    QVERIFY(folds[0].closed);
    for (double w : folds[0].weights) QCOMPARE(w, 1.0);
    checkSound(m, b0);
}

void TestFolds::strokeAlongTheBoundary() {
    ClothMesh m = makeGrid(20);
    const size_t b0 = loopCount(m);
    std::vector<Fold> folds;
    FoldParams p = withHeight(1.0);
    const auto r = buildFold(m, folds, line({2, 0, 0}, {18, 0, 0}, 30), p, 1);
    QVERIFY(r.liftedVertices >= 5);
    for (const Vec3& o : folds[0].origins) QCOMPARE(o[1], 0.0);
    checkSound(m, b0);
}

void TestFolds::hostileStrokesAreRefused() {
    ClothMesh m = makeGrid(10);
    const auto snap = takeSnapshot(m);
    std::vector<Fold> folds;
    FoldParams p;
    auto refused = [&](const std::vector<Vec3>& stroke, const FoldParams& params) {
        bool threw = false;
        try {
            buildFold(m, folds, stroke, params, 1);
        } catch (const InvalidInputError&) {
            threw = true;
        }
        return threw && bitIdentical(takeSnapshot(m), snap) && folds.empty();
    };
    QVERIFY(refused({}, p));
    QVERIFY(refused({Vec3(5, 5, 0)}, p));                   // a single sample
    QVERIFY(refused({Vec3(5, 5, 0), Vec3(5.1, 5, 0)}, p));  // shorter than the mesh spacing
    QVERIFY(refused({Vec3(1, 1, 0), Vec3(NAN, 2, 0)}, p));
    FoldParams bad = p;
    bad.height = -1;
    QVERIFY(refused(line({1, 5, 0}, {9, 5, 0}, 10), bad));
    bad = p;
    bad.profile.controls = {{0.5, 0.7}, {0.5, 0.3}};
    QVERIFY(refused(line({1, 5, 0}, {9, 5, 0}, 10), bad));
    ClothMesh empty;
    QVERIFY_THROWS_EXCEPTION(InvalidInputError,
                             buildFold(empty, folds, line({1, 5, 0}, {9, 5, 0}, 10), p, 1));
}

void TestFolds::widthRemeshesTheBand() {
    ClothMesh m = makeGrid(30);
    const size_t b0 = loopCount(m);
    std::vector<Fold> folds;
    FoldParams p = withHeight(1.0);
    p.width = 4.0;  // the grid's ring spans about 2 (1 on each side): remesh to edge length 2
    const auto r = buildFold(m, folds, line({5, 15.2, 0}, {25, 15.2, 0}, 40), p, 1);
    QVERIFY(r.remeshed);
    double sum = 0;
    for (const auto& s : folds[0].spokes)
        sum += (m.point(VertexHandle(int(s.ring))) - folds[0].origins[s.chainIndex]).norm();
    const double mean = sum / double(folds[0].spokes.size());
    QVERIFY2(mean > 0.7 * 2.0 && mean < 1.3 * 2.0, qPrintable(QString::number(mean)));
    checkSound(m, b0);
    // A width the mesh already has does not remesh.
    ClothMesh g = makeGrid(30);
    std::vector<Fold> f2;
    p.width = 2.0;
    QVERIFY(!buildFold(g, f2, line({5, 15.2, 0}, {25, 15.2, 0}, 40), p, 1).remeshed);
}

void TestFolds::foldOnTheDefaultSkirt() {
    ClothMesh m = makeDefaultSkirt().mesh;
    const size_t b0 = loopCount(m);
    TriangleBvh bvh(m);
    // A stroke down the front of the skirt, from the camera side (+z).
    std::vector<Vec3> stroke;
    for (int i = 0; i < 50; ++i) {
        const double y = 0.95 - 0.4 * i / 49.0;
        const auto hit = bvh.raycast(Vec3(0.05 * std::sin(i * 0.1), y, 3), Vec3(0, 0, -1));
        QVERIFY(hit.triangle >= 0);
        stroke.push_back(hit.point);
    }
    std::vector<Fold> folds;
    FoldParams p;
    const Vec3 viewer(0, 0.75, 3);
    const auto r = buildFold(m, folds, stroke, p, 1, &viewer);
    checkSound(m, b0);
    const Fold& f = folds[0];
    QVERIFY(r.liftedVertices >= 8);
    // Convex toward the viewer: the ridge moved toward +z.
    for (size_t i = 0; i < f.chain.size(); ++i)
        if (f.weights[i] == 1.0)
            QVERIFY(m.point(VertexHandle(int(f.chain[i])))[2] > f.origins[i][2]);
    QVERIFY(std::abs(r.measuredHeight - defaultFoldHeight(m)) < 0.05 * defaultFoldHeight(m));
}

void TestFolds::profilesParseAndValidate() {
    QCOMPARE(parseProfile("round").controls.size(), size_t(2));
    const auto c = parseProfile("0.9:0.2,0.5:0.5,0.1:0.8");
    QCOMPARE(c.preset, std::string("custom"));
    QCOMPARE(c.controls.size(), size_t(3));
    QCOMPARE(c.controls[1][0], 0.5);
    QVERIFY_THROWS_EXCEPTION(InvalidInputError, parseProfile("square"));
    QVERIFY_THROWS_EXCEPTION(InvalidInputError, parseProfile("0.5:0.5,0.6:0.4"));
    QVERIFY_THROWS_EXCEPTION(InvalidInputError, parseProfile("0.5:x"));
    QVERIFY_THROWS_EXCEPTION(InvalidInputError, profilePreset("round", 0));
    // Triangle points lie on the straight line r1 + r2 = 1; round above it, slim below.
    for (const auto& q : profilePreset("triangle", 4).controls)
        QVERIFY(std::abs(q[0] + q[1] - 1) < 1e-12);
    for (const auto& q : profilePreset("round", 4).controls) QVERIFY(q[0] + q[1] > 1);
    for (const auto& q : profilePreset("slim", 4).controls) QVERIFY(q[0] + q[1] < 1);
}

void TestFolds::screenStrokesProjectThroughTheCamera() {
    ClothMesh m = makeGrid(20);  // [0,20]^2 at z = 0
    TriangleBvh bvh(m);
    CameraState cam;
    cam.valid = true;
    cam.position = Vec3(10, 10, 20);
    cam.focalPoint = Vec3(10, 10, 0);
    cam.viewUp = Vec3(0, 1, 0);
    cam.viewAngle = 30;
    const Ray centre = cameraRay(cam, 400, 300, 200, 150);
    QVERIFY((centre.direction - Vec3(0, 0, -1)).norm() < 1e-12);
    // The top edge of the viewport is tan(15°) * 20 above the focal point.
    const auto top = bvh.raycast(cameraRay(cam, 400, 300, 200, 0).origin,
                                 cameraRay(cam, 400, 300, 200, 0).direction);
    QVERIFY(std::abs(top.point[1] - (10 + 20 * std::tan(M_PI / 12))) < 1e-9);
    // A horizontal drag across the centre that starts and ends off the grid.
    std::vector<std::array<double, 2>> screen;
    for (int x = -400; x <= 800; x += 5) screen.push_back({double(x), 150});
    const auto proj = projectScreenStroke(bvh, cam, 400, 300, screen);
    QVERIFY(proj.missed > 0);
    QVERIFY(!proj.points.empty());
    for (const Vec3& q : proj.points) {
        QVERIFY(std::abs(q[1] - 10) < 1e-9 && std::abs(q[2]) < 1e-12);
        QVERIFY(q[0] >= 0 && q[0] <= 20);
    }
    // Entirely off the cloth: nothing.
    std::vector<std::array<double, 2>> off{{-900, 0}, {-800, 5}, {-700, 10}};
    QVERIFY(projectScreenStroke(bvh, cam, 400, 300, off).points.empty());
    CameraState broken = cam;
    broken.focalPoint = broken.position;
    QVERIFY_THROWS_EXCEPTION(InvalidInputError, cameraRay(broken, 400, 300, 1, 1));
}

void TestFolds::rebuildKeepsIdAndPlace() {
    ClothMesh m = makeGrid(30);
    std::vector<Fold> folds;
    FoldParams p = withHeight(1.0);
    buildFold(m, folds, line({3, 5.2, 0}, {27, 5.2, 0}, 30), p, 1);
    buildFold(m, folds, line({3, 22.2, 0}, {27, 22.2, 0}, 30), p, 2);
    FoldParams q = p;
    q.profile = profilePreset("round", 4);
    rebuildFold(m, folds, 1, q);
    QCOMPARE(folds[0].id, 1);
    QCOMPARE(folds[1].id, 2);
    QCOMPARE(folds[0].spokes.front().points.size(), size_t(4));
    QVERIFY(folds[1].editable());
    auto pos = positions(m);
    const auto before = pos;
    placeFold(folds[1], pos);
    placeFold(folds[0], pos);
    QVERIFY(std::memcmp(pos.data(), before.data(), pos.size() * sizeof(Vec3)) == 0);
}

QTEST_GUILESS_MAIN(TestFolds)
#include "test_folds.moc"
