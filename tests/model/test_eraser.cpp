// The fold eraser (paper §3.2.1, Algorithm 1): a sketched fold's area erased comes back close to
// the pre-fold surface with sound triangles; outside the patch nothing moves; odd selections are
// handled or refused with the mesh untouched.

#include <QTest>
#include <cmath>
#include <cstring>
#include <set>

#include "default_models.h"
#include "errors.h"
#include "folds/eraser.h"
#include "folds/fold_builder.h"
#include "geometry/mesh_quality.h"
#include "geometry/triangle_bvh.h"
#include "mesh/mesh_stats.h"
#include "simulation/cloth_solver.h"
#include "test_meshes.h"

using namespace drapery;
using test::makeGrid;

namespace {

// Faces within distance r of the polyline through the fold's chain.
std::vector<int> facesNear(const ClothMesh& m, const std::vector<Vec3>& line, double r) {
    std::vector<int> out;
    for (auto f : m.faces()) {
        const Vec3 c = m.calc_face_centroid(f);
        double best = 1e300;
        for (size_t i = 0; i + 1 < line.size(); ++i) {
            const Vec3 a = line[i], d = line[i + 1] - a;
            const double t =
                d.sqrnorm() > 0 ? std::clamp(((c - a) | d) / d.sqrnorm(), 0.0, 1.0) : 0.0;
            best = std::min(best, (a + t * d - c).norm());
        }
        if (best <= r) out.push_back(f.idx());
    }
    return out;
}

void checkSound(const ClothMesh& m, size_t loops) {
    for (auto v : m.vertices()) QVERIFY2(m.is_manifold(v), "non-manifold vertex");
    QCOMPARE(boundaryLoops(m).size(), loops);
    for (auto f : m.faces()) QVERIFY2(m.calc_face_area(f) > 1e-12, "a degenerate face");
}

// Largest distance from the vertices of `m` not in `reference`'s vertex set to reference's surface.
double maxDistanceTo(const ClothMesh& m, const ClothMesh& reference) {
    const TriangleBvh bvh(reference);
    double d = 0;
    for (auto v : m.vertices()) d = std::max(d, bvh.closest(m.point(v)).distance);
    return d;
}

std::vector<Vec3> line(Vec3 a, Vec3 b, int n) {
    std::vector<Vec3> out;
    for (int i = 0; i < n; ++i) out.push_back(a + (b - a) * (double(i) / (n - 1)));
    return out;
}

}  // namespace

class TestEraser : public QObject {
    Q_OBJECT
private slots:
    // Erases all over the draped skirt, as a user would make them: 60 spots spread over it, balls
    // of 0.03, 0.06 and 0.1. Before this test, 22 of these 180 failed on this drape (6 with a
    // non-manifold fill, 16 with a front that never closed).
    void erasesAllOverTheDrapedSkirt() {
        const DefaultModel skirt = makeDefaultSkirt();
        ClothMesh draped = skirt.mesh;
        setPositions(draped, simulateCloth(draped, ClothParams{}, skirt.colliders, 120));
        draped.update_normals();
        const TriangleBvh bvh(draped);
        int erased = 0, refused = 0, below20 = 0;
        double worst = 90;
        for (int i = 0; i < 60; ++i) {
            const double a = i * 2.399, y = 0.35 + 0.6 * ((i * 37) % 60) / 60.0;
            const Vec3 on = bvh.closest(Vec3(0.5 * std::cos(a), y, 0.5 * std::sin(a))).point;
            for (double radius : {0.03, 0.06, 0.1}) {
                ClothMesh work = draped;
                std::vector<Fold> folds;
                try {
                    const EraseReport r = eraseFaces(work, folds, facesInSphere(work, on, radius));
                    ++erased;
                    worst = std::min(worst, r.minAngle);
                    below20 += r.minAngle < 20 ? 1 : 0;
                    for (auto v : work.vertices()) QVERIFY(work.is_manifold(v));
                } catch (const InvalidInputError&) {
                    ++refused;
                    QVERIFY(bitIdentical(takeSnapshot(work), takeSnapshot(draped)));
                }
            }
        }
        qInfo("draped skirt: %d erased (%d with a triangle under 20°, worst %.1f°), %d refused",
              erased, below20, worst, refused);
        QVERIFY(erased >= 175);
        // Large patches over folds once had triangles down to 3° (22 under 20°), before the
        // faired fill was remeshed once more and flipped for larger angles.
        QVERIFY(below20 <= 3);
        QVERIFY(worst > 12);
    }

    // Erases over a coarse sheet with folds sketched across it, every vertex a centre, balls of
    // one to two cells: the filled holes' borders have long edges and meet the folds' sheared
    // triangles. The local remesh once left needles there (a split beside a fixed border edge, or
    // relaxation bringing two free vertices in line with a fixed one): 39% of the command
    // property test's sequences made a face under 0.3°, down to 0.0004°.
    void erasesOverACoarseFoldedSheet() {
        ClothMesh sheet = makeGrid(8, 0.05);
        std::vector<Fold> folds;
        FoldParams convex, concave;
        concave.convex = false;
        std::vector<Vec3> first, second;
        for (int k = 0; k <= 12; ++k) {
            first.push_back(Vec3(0.03 + 0.3 * k / 12, 0.17 + 0.02 * std::sin(k), 0));
            second.push_back(Vec3(0.12 + 0.02 * std::cos(k), 0.05 + 0.3 * k / 12, 0));
        }
        buildFold(sheet, folds, first, convex, 1);
        buildFold(sheet, folds, second, concave, 2);
        auto smallestAngle = [](const ClothMesh& m) { return measureQuality(m, 1.0).minAngle; };
        const double before = smallestAngle(sheet);
        int erased = 0, refused = 0;
        double worstPatch = 90, worstMesh = 90;
        for (auto centre : sheet.vertices())
            for (double radius : {0.04, 0.06, 0.09}) {
                ClothMesh work = sheet;
                std::vector<Fold> kept = folds;
                try {
                    const EraseReport r =
                        eraseFaces(work, kept, facesInSphere(work, sheet.point(centre), radius));
                    ++erased;
                    worstPatch = std::min(worstPatch, r.minAngle);
                    worstMesh = std::min(worstMesh, smallestAngle(work));
                    checkSound(work, 1);
                } catch (const InvalidInputError&) {
                    ++refused;
                }
            }
        qInfo(
            "coarse folded sheet (smallest angle %.2f°): %d erased, %d refused, patches' smallest "
            "angle %.2f°, "
            "meshes' %.2f°",
            before, erased, refused, worstPatch, worstMesh);
        QVERIFY(erased >= 600);
        // The folds' thinnest face is 15° (5.5° before folds were built on a refined band). No
        // erase leaves a face under 1.5° (2.3° is the worst over the graded band: a fill's thin
        // corner that the remesh does not widen; 0.00° before the remesh's guards, 0.28° while a
        // hem vertex the patch slid went back to its old place).
        QVERIFY(before >= 12.0);
        QVERIFY2(worstPatch >= 1.5 && worstMesh >= 1.5,
                 qPrintable(QString("%1 %2").arg(worstPatch).arg(worstMesh)));
    }

    // Areas selected across a sharp fold: a grid folded back on itself (a hairpin of radius r),
    // erased in balls of several sizes around the bend. Seen from any side, most such outlines
    // cross themselves; others are concave or have a kept edge across them. Each erase either
    // leaves a sound mesh or refuses with a message and leaves the mesh as it was. (The fill once
    // closed a corner onto a kept triangle — a non-manifold patch, thrown as a TopologyError —
    // and on a crossing outline grew without end: 19 GB and 100 s for one erase.)
    void eraseAcrossASharpFold() {
        int erased = 0, refused = 0;
        for (double r : {0.8, 1.2, 1.6, 2.0, 2.5, 3.0})
            for (double radius : {2.0, 2.5, 3.0, 3.5, 4.0, 5.0})
                for (double dx : {-1.0, 0.0, 1.0, 2.0})
                    for (double y : {7.3, 15.0}) {
                        ClothMesh m = makeGrid(30);
                        const double x0 = 12;
                        for (auto v : m.vertices()) {
                            Vec3 p = m.point(v);
                            const double t = (p[0] - x0) / r;
                            if (t > M_PI)
                                p = Vec3(x0 - (p[0] - x0 - M_PI * r), p[1], 2 * r);
                            else if (t > 0)
                                p = Vec3(x0 + r * std::sin(t), p[1], r * (1 - std::cos(t)));
                            m.set_point(v, p);
                        }
                        m.update_normals();
                        const Vec3 centre(x0 + dx, y, r);
                        std::vector<int> selection;
                        for (auto f : m.faces())
                            if ((m.calc_face_centroid(f) - centre).norm() < radius)
                                selection.push_back(f.idx());
                        if (selection.empty()) continue;
                        const MeshSnapshot before = takeSnapshot(m);
                        std::vector<Fold> folds;
                        try {
                            eraseFaces(m, folds, selection);
                        } catch (const InvalidInputError&) {
                            ++refused;
                            QVERIFY(bitIdentical(takeSnapshot(m), before));
                            continue;
                        }
                        ++erased;
                        for (auto v : m.vertices()) QVERIFY(m.is_manifold(v));
                        for (auto f : m.faces()) QVERIFY(m.calc_face_area(f) > 1e-9);
                        QVERIFY(m.n_faces() > 0);
                    }
        qInfo("across a hairpin fold: %d erased, %d refused with a message", erased, refused);
        QVERIFY(erased >= 100);
        QVERIFY(refused >= 100);
    }

    void erasingASketchedFoldRestoresTheSurface() {
        ClothMesh flat = makeGrid(30);
        ClothMesh m = flat;
        std::vector<Fold> folds;
        FoldParams p;
        p.height = 2.0;
        const auto stroke = line({6, 15.2, 0}, {24, 15.2, 0}, 40);
        buildFold(m, folds, stroke, p, 1);
        const MeshSnapshot before = takeSnapshot(m);
        const auto selection = facesNear(m, stroke, 2.0);
        const auto r = eraseFaces(m, folds, selection);
        qInfo("erase: %zu faces out, %zu in, min angle %.1f°, deviation %.3f", r.facesRemoved,
              r.facesAdded, r.minAngle, r.deviation);
        QCOMPARE(r.holes, size_t(1));
        QVERIFY(folds.empty());
        QCOMPARE(r.foldsRemoved, std::vector<int32_t>{1});
        checkSound(m, 1);
        // Back near the pre-fold surface (the plane z = 0): within 15% of the fold height.
        double worst = 0;
        for (auto v : m.vertices()) worst = std::max(worst, std::abs(m.point(v)[2]));
        QVERIFY2(worst <= 0.15 * 2.0, qPrintable(QString::number(worst)));
        QVERIFY(maxDistanceTo(m, flat) <= 0.3);
        QVERIFY2(r.minAngle >= 15, qPrintable(QString::number(r.minAngle)));
        // Far from the patch nothing moved: every vertex more than 4 cells away is where it was.
        size_t same = 0;
        std::set<std::array<double, 3>> was;
        for (const Vec3& q : before.points) was.insert({q[0], q[1], q[2]});
        for (auto v : m.vertices()) {
            const Vec3 q = m.point(v);
            if (std::abs(q[1] - 15.2) < 4.5 && q[0] > 1.5 && q[0] < 28.5) continue;
            QVERIFY(was.count({q[0], q[1], q[2]}));
            ++same;
        }
        QVERIFY(same > 500);
    }

    void fairFillFollowsACurvedSurface() {
        // A fold on a cylinder-shaped sheet: the paper's fill spans the hole's plane, the faired
        // fill continues the cylinder.
        const ClothMesh curved = test::makeCurvedSheet(40, 1.0);
        double deviation[2];
        double minAngle[2];
        for (int fair = 0; fair < 2; ++fair) {
            ClothMesh m = curved;
            std::vector<Fold> folds;
            FoldParams p;
            p.height = 0.06;
            const TriangleBvh onto(m);
            std::vector<Vec3> stroke;
            for (int i = 0; i <= 20; ++i) {
                const double a = (0.2 + 0.6 * i / 20.0) * M_PI / 2;
                stroke.push_back(onto.closest(Vec3(std::sin(a), 0.5, std::cos(a))).point);
            }
            buildFold(m, folds, stroke, p, 1);
            EraseParams ep;
            ep.fair = fair == 1;  // 0: the paper's fill (remesh, Taubin)
            const auto r = eraseFaces(m, folds, facesNear(m, stroke, 0.12), ep);
            deviation[fair] = maxDistanceTo(m, curved);
            minAngle[fair] = r.minAngle;
            checkSound(m, 1);
        }
        qInfo(
            "max distance to the pre-fold cylinder: paper fill %.5f, faired %.5f (fold height "
            "0.06); "
            "min angle %.1f° / %.1f°",
            deviation[0], deviation[1], minAngle[0], minAngle[1]);
        // The bar: within 15% of the fold height of the pre-fold surface. Only the faired
        // fill meets it on a curved surface, which is why it is the default.
        QVERIFY(deviation[1] <= 0.15 * 0.06);
        QVERIFY(deviation[1] < 0.5 * deviation[0]);
        QVERIFY(minAngle[0] >= 15 && minAngle[1] >= 15);
    }

    void outsideThePatchAndItsRingNothingChanges() {
        ClothMesh m = makeGrid(30);
        std::vector<Fold> folds;
        const MeshSnapshot before = takeSnapshot(m);
        const auto selection = facesInSphere(m, Vec3(15, 15, 0), 4.0);
        std::set<uint32_t> ringOrInside;
        for (int f : selection)
            for (auto v : m.fv_range(FaceHandle(f))) ringOrInside.insert(uint32_t(v.idx()));
        // Faces outside the selection as vertex-position triples, before and after.
        auto faceKeys = [](const ClothMesh& mesh, const std::set<uint32_t>* skip) {
            std::set<std::array<double, 9>> keys;
            for (auto f : mesh.faces()) {
                std::array<double, 9> k{};
                int i = 0;
                bool skipped = false;
                for (auto v : mesh.fv_range(f)) {
                    if (skip && skip->count(uint32_t(v.idx()))) skipped = true;
                    for (int d = 0; d < 3; ++d) k[size_t(i++)] = mesh.point(v)[d];
                }
                if (!skipped) keys.insert(k);
            }
            return keys;
        };
        const auto outside = faceKeys(m, &ringOrInside);
        eraseFaces(m, folds, selection);
        const auto after = faceKeys(m, nullptr);
        for (const auto& k : outside) QVERIFY(after.count(k));  // bit-identical faces and vertices
        QVERIFY(outside.size() > 1000);
        (void)before;
    }

    void selectionOnTheHemKeepsTheOpening() {
        ClothMesh m = makeGrid(20);
        std::vector<Fold> folds;
        const auto selection = facesInSphere(m, Vec3(10, 0, 0), 3.0);  // bites into the y = 0 edge
        QVERIFY(!selection.empty());
        const auto r = eraseFaces(m, folds, selection);
        checkSound(m, 1);  // the sheet's one boundary, not closed, no new hole
        QVERIFY(r.minAngle >= 15);
        // The hem is straight again: every boundary vertex near x = 10 lies on y = 0.
        for (const auto& loop : boundaryLoops(m))
            for (auto v : loop) {
                const Vec3 q = m.point(v);
                if (q[0] > 7 && q[0] < 13 && q[1] < 5)
                    QVERIFY2(std::abs(q[1]) < 1e-9, qPrintable(QString::number(q[1])));
            }
    }

    void severalAreasIslandsAndOddSelections() {
        ClothMesh m = makeGrid(24);
        std::vector<Fold> folds;
        // Two disjoint areas at once.
        auto two = facesInSphere(m, Vec3(6, 6, 0), 2.5);
        const auto other = facesInSphere(m, Vec3(18, 18, 0), 2.5);
        two.insert(two.end(), other.begin(), other.end());
        ClothMesh a = m;
        auto r = eraseFaces(a, folds, two);
        QCOMPARE(r.holes, size_t(2));
        checkSound(a, 1);
        // A ring-shaped selection leaves an island in the middle: it is erased with it.
        std::vector<int> ring;
        for (auto f : m.faces()) {
            const double d = (m.calc_face_centroid(f) - Vec3(12, 12, 0)).norm();
            if (d > 2 && d < 5) ring.push_back(f.idx());
        }
        ClothMesh b = m;
        r = eraseFaces(b, folds, ring);
        QCOMPARE(r.islandsErased, size_t(1));
        checkSound(b, 1);
        // One face.
        ClothMesh c = m;
        r = eraseFaces(c, folds, {100});
        checkSound(c, 1);
        QCOMPARE(r.holes, size_t(1));
        // Refusals leave the mesh exactly as it was.
        const MeshSnapshot snap = takeSnapshot(m);
        std::vector<int> all;
        for (auto f : m.faces()) all.push_back(f.idx());
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, eraseFaces(m, folds, all));
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, eraseFaces(m, folds, {}));
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, eraseFaces(m, folds, {int(m.n_faces())}));
        QVERIFY(bitIdentical(takeSnapshot(m), snap));
    }

    void almostTheWholeCloth() {
        ClothMesh m = makeGrid(16);
        std::vector<Fold> folds;
        std::vector<int> most;
        for (auto f : m.faces()) {
            const Vec3 c = m.calc_face_centroid(f);
            if (c[0] > 1 || c[1] > 1) most.push_back(f.idx());
        }
        const auto r = eraseFaces(m, folds, most);
        checkSound(m, 1);
        QVERIFY(r.facesAdded > 0);
    }

    void pinsAndFoldsInsideAreDropped() {
        ClothMesh m = makeGrid(20);
        m.setPinned(VertexHandle(10 * 21 + 10), true);
        std::vector<Fold> folds;
        FoldParams p;
        p.height = 1.0;
        buildFold(m, folds, line({3, 10.2, 0}, {17, 10.2, 0}, 30), p, 1);
        buildFold(m, folds, line({3, 3.2, 0}, {17, 3.2, 0}, 30), p, 2);
        const auto r = eraseFaces(m, folds, facesInSphere(m, Vec3(10, 10, 0), 1.6));
        QCOMPARE(r.pinsDropped, size_t(1));
        // The middle of fold 1 is erased: what is left of it stays, editable; fold 2 is
        // untouched.
        QVERIFY(r.foldsRemoved.empty());
        QCOMPARE(r.foldsShortened, std::vector<int32_t>{1});
        QCOMPARE(folds.size(), size_t(2));
        QVERIFY(folds[0].editable() && folds[1].editable());
        auto pos = positions(m);
        const auto now = pos;
        placeFold(folds[0], pos);
        placeFold(folds[1], pos);
        QVERIFY(std::memcmp(pos.data(), now.data(), pos.size() * sizeof(Vec3)) == 0);
        // No vertex the record still moves lies in the erased area, and a new height moves
        // only the ridge that is left.
        for (uint32_t v : folds[0].band)
            QVERIFY((m.point(VertexHandle(int(v))) - Vec3(10, 10.2, 0)).norm() > 1.0);
        Fold higher = folds[0];
        higher.height = 2.0;
        placeFold(higher, pos);
        QVERIFY(std::abs(measuredFoldHeight(higher, pos) - 2.0) < 0.05);
        checkSound(m, 1);
    }

    // Erasing one end of a fold leaves a shorter fold: its ridge ends at the area, its record
    // places it exactly, and Delete lays the rest of it flat.
    void erasingPartOfAFoldKeepsTheRest() {
        ClothMesh m = makeGrid(30);
        std::vector<Fold> folds;
        FoldParams p;
        p.height = 1.5;
        p.width = 3.0;
        buildFold(m, folds, line({4, 15.2, 0}, {26, 15.2, 0}, 40), p, 1);
        const size_t ridge = folds[0].chain.size();
        const auto r = eraseFaces(m, folds, facesInSphere(m, Vec3(24.5, 15.2, 0), 4.0));
        QCOMPARE(r.foldsShortened, std::vector<int32_t>{1});
        QCOMPARE(folds.size(), size_t(1));
        const Fold& f = folds[0];
        QVERIFY(f.editable());
        QVERIFY(f.chain.size() < ridge && f.chain.size() > ridge / 2);
        double far = 0;
        for (uint32_t v : f.chain) far = std::max(far, m.point(VertexHandle(int(v)))[0]);
        QVERIFY2(far < 21.0, qPrintable(QString::number(far)));  // on the outline at most
        // The stroke is cut too: it reaches at most a width past the ridge that is left.
        QVERIFY(f.stroke.size() < 40);
        for (const Vec3& q : f.stroke) QVERIFY(q[0] < far + 3.0);
        auto pos = positions(m);
        const auto now = pos;
        placeFold(f, pos);
        QVERIFY(std::memcmp(pos.data(), now.data(), pos.size() * sizeof(Vec3)) == 0);
        // Delete lays what is left of it flat (the fill of the erased end was built against the
        // fold's cut and keeps that shape: docs/NOTES.md).
        const std::vector<uint32_t> band = f.band;
        removeFold(m, folds, 1);
        for (uint32_t v : band) QCOMPARE(m.point(VertexHandle(int(v)))[2], 0.0);
        checkSound(m, 1);
    }

    void eraseOnTheCurtainAtItsHem() {
        ClothMesh m = makeDefaultCurtain().mesh;
        const size_t loops = boundaryLoops(m).size();
        std::vector<Fold> folds;
        // A bite out of the bottom edge (y = 0.1) and a patch in the middle.
        for (const Vec3& c : {Vec3(0.1, 0.12, 0), Vec3(-0.3, 0.9, 0)}) {
            ClothMesh work = m;
            const auto r = eraseFaces(work, folds, facesInSphere(work, c, 0.1));
            checkSound(work, loops);
            QVERIFY(r.minAngle >= 15);
            QVERIFY(maxDistanceTo(work, m) <
                    1e-6);  // the curtain is flat: the patch stays in its plane
        }
    }

    void eraseOnTheSimulatedSkirt() {
        const DefaultModel skirt = makeDefaultSkirt();
        ClothMesh m = skirt.mesh;
        ClothParams cp;
        setPositions(m, simulateCloth(m, cp, skirt.colliders, 60));
        m.update_normals();
        const ClothMesh draped = m;
        std::vector<Fold> folds;
        // A patch on the front, near the hem, and one that takes a piece of the hem.
        for (const Vec3& centre : {Vec3(0, 0.7, 0.25), Vec3(0.0, 0.47, 0.33)}) {
            ClothMesh work = draped;
            const TriangleBvh bvh(work);
            const Vec3 on = bvh.closest(centre).point;
            const auto r = eraseFaces(work, folds, facesInSphere(work, on, 0.05));
            const double away = maxDistanceTo(work, draped);
            qInfo(
                "skirt erase at (%.2f, %.2f, %.2f): %zu out, %zu in, min angle %.1f°, %.4f from "
                "the draped surface",
                on[0], on[1], on[2], r.facesRemoved, r.facesAdded, r.minAngle, away);
            checkSound(work, 2);
            QVERIFY(r.minAngle >= 15);
            // The patch spans the hole instead of following the folds it replaced, but stays
            // within the selected ball's size of the draped cloth.
            QVERIFY(away < 0.05);
        }
    }
};

QTEST_GUILESS_MAIN(TestEraser)
#include "test_eraser.moc"
