// Sketched folds (paper §3.2.2, Algorithm 2, built at their own resolution): the ridge on the
// stroke whatever the mesh, cross-sections that match the profile, tapered ends, locality,
// manifoldness, editing, removal, pen pressure and hostile strokes. Measured on a regular grid, on
// an irregular (remeshed) one and on a coarse one.

#include <QTest>
#include <cmath>
#include <set>

#include "default_models.h"
#include "errors.h"
#include "folds/fold_builder.h"
#include "geometry/mesh_quality.h"
#include "geometry/remeshing.h"
#include "geometry/triangle_bvh.h"
#include "mesh/mesh_stats.h"
#include "self_intersections.h"
#include "sketch/stroke.h"
#include "test_meshes.h"

using namespace drapery;
using test::makeGrid;

namespace {

std::vector<Vec3> line(Vec3 a, Vec3 b, int n) {
    std::vector<Vec3> out;
    for (int i = 0; i < n; ++i) out.push_back(a + (b - a) * (double(i) / (n - 1)));
    return out;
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

FoldParams params(double height, double width, const char* profile = "triangle") {
    FoldParams p;
    p.height = height;
    p.width = width;
    p.profile = profilePreset(profile, 2);
    return p;
}

// The three sheets every shape test runs on, 30 x 30 in the xy plane: a regular grid (edges 1
// and 1.41), the same remeshed isotropically (irregular, edges about 1.1) and a coarse grid
// (edges 3 and 4.2).
struct Sheet {
    const char* name;
    ClothMesh mesh;
};

std::vector<Sheet> sheets() {
    std::vector<Sheet> out;
    out.push_back({"regular", makeGrid(30)});
    ClothMesh irregular = makeGrid(30);
    RemeshParams rp;
    rp.edgeLength = 1.1;
    remeshIsotropic(irregular, rp);
    out.push_back({"irregular", std::move(irregular)});
    out.push_back({"coarse", makeGrid(10, 3.0)});
    return out;
}

// The surface's height above (x, y) on a sheet in the plane z = 0 (a ray from above; NaN off it).
double heightAt(const TriangleBvh& bvh, double x, double y) {
    const auto hit = bvh.raycast(Vec3(x, y, 100), Vec3(0, 0, -1));
    return hit.triangle >= 0 ? hit.point[2] : std::nan("");
}

// A straight stroke through the sheet's centre at `degrees` to its rows, 18 long.
std::vector<Vec3> slantedStroke(double degrees, Vec3* dir = nullptr) {
    const double a = degrees * M_PI / 180;
    const Vec3 d(std::cos(a), std::sin(a), 0), c(15.1, 14.9, 0);
    if (dir) *dir = d;
    return line(c - 9 * d, c + 9 * d, 60);
}

// Cross-sections perpendicular to a straight stroke over its middle half: the RMS of the surface
// height against `expected` (a function of the signed offset), over the height.
template <typename F>
double crossSectionRms(const ClothMesh& m, const Vec3& a, const Vec3& b, double width, double h,
                       F expected) {
    const TriangleBvh bvh(m);
    const Vec3 d = (b - a).normalized(), n(-d[1], d[0], 0);
    double sum = 0;
    int count = 0;
    for (int s = 0; s <= 10; ++s) {
        const Vec3 c = a + (b - a) * (0.25 + 0.05 * s);
        for (int k = -30; k <= 30; ++k) {
            const double u = 0.6 * width * k / 30.0;
            const Vec3 q = c + n * u;
            const double z = heightAt(bvh, q[0], q[1]);
            if (!std::isfinite(z)) continue;
            sum += (z - expected(u)) * (z - expected(u));
            ++count;
        }
    }
    return std::sqrt(sum / std::max(count, 1)) / h;
}

}  // namespace

class TestFolds : public QObject {
    Q_OBJECT
private slots:
    // Issue 28: a stroke of a million points (a file's, or a fast pen's) is thinned along its
    // length before anything else (it took 15 s and 700 MB), and makes the fold its 50 points
    // make; pressure values are thinned with their points.
    void longStrokeIsThinnedFirst() {
        const DefaultModel skirt = makeDefaultSkirt();
        const TriangleBvh bvh(skirt.mesh);
        std::vector<Vec3> coarse;
        for (int i = 0; i < 50; ++i)
            coarse.push_back(
                bvh.raycast(Vec3(0.02, 0.97 - 0.4 * i / 49.0, 3), Vec3(0, 0, -1)).point);
        std::vector<Vec3> dense;
        std::vector<double> pressure;
        const size_t perSegment = 1000000 / 49;
        for (size_t i = 0; i + 1 < coarse.size(); ++i)
            for (size_t k = 0; k < perSegment; ++k) {
                dense.push_back(coarse[i] + (coarse[i + 1] - coarse[i]) * (double(k) / perSegment));
                pressure.push_back(1.0);
            }
        dense.push_back(coarse.back());
        pressure.push_back(0.5);
        QVERIFY(dense.size() > 999000);
        FoldParams fp;
        fp.height = defaultFoldHeight(skirt.mesh);
        fp.width = defaultFoldWidth(skirt.mesh);
        const Vec3 viewer(0, 0.75, 3);
        ClothMesh a = skirt.mesh, b = skirt.mesh;
        std::vector<Fold> fa, fb;
        const FoldReport ra = buildFold(a, fa, coarse, fp, 1, &viewer);
        fp.pressure = pressure;
        const FoldReport rb = buildFold(b, fb, dense, fp, 1, &viewer);
        QVERIFY2(fb[0].stroke.size() <= 5001 && fb[0].stroke.size() > 4000,
                 qPrintable(QString::number(fb[0].stroke.size())));
        QCOMPARE(fb[0].strokePressure.size(), fb[0].stroke.size());
        QCOMPARE(fb[0].strokePressure.back(), 0.5);  // the last point is kept, with its value
        QCOMPARE(fb[0].stroke.back(), coarse.back());
        QVERIFY2(std::abs(double(rb.bandVertices) - double(ra.bandVertices)) <
                     0.1 * double(ra.bandVertices),
                 qPrintable(QString("%1 vs %2").arg(rb.bandVertices).arg(ra.bandVertices)));
        QVERIFY(std::abs(rb.measuredHeight - ra.measuredHeight) < 0.1 * ra.measuredHeight);
    }

    // Issue 24 part 4: a fold whose lift would take it through another layer of cloth close
    // behind is lowered until it does not (no new intersecting pair, by CGAL's count), and the
    // report says what was asked; with room for its height (rising toward the viewer) it rises
    // in full; an edit asking for more is lowered the same way.
    void foldIsLoweredRatherThanPassThroughALayer() {
        const double h = 0.02, gap = 0.012;
        const ClothMesh layers = test::twoLayers(30, 30, h, gap, false);
        const size_t pairsBefore = test::selfIntersectingPairs(layers);
        std::vector<Vec3> stroke;  // down the middle of the front layer (z = +gap / 2)
        for (int i = 0; i <= 40; ++i)
            stroke.push_back(Vec3(15 * h, -(5 + 20.0 * i / 40) * h, gap / 2));
        const Vec3 viewer(15 * h, -15 * h, 3);
        FoldParams fp;
        fp.height = 3 * gap;
        fp.width = 6 * h;
        fp.taper = 0;
        for (const bool convex : {false, true}) {
            fp.convex = convex;
            ClothMesh m = layers;
            std::vector<Fold> folds;
            const FoldReport r = buildFold(m, folds, stroke, fp, 1, &viewer);
            QCOMPARE(test::selfIntersectingPairs(m), pairsBefore);
            if (convex) {
                // Away from the other layer: the whole height.
                QCOMPARE(r.requestedHeight, 0.0);
                QCOMPARE(folds[0].height, 3 * gap);
                QVERIFY(r.measuredHeight > 2.9 * gap);
                continue;
            }
            // Into the layer behind: lowered to just under the gap.
            QCOMPARE(r.requestedHeight, 3 * gap);
            QVERIFY2(folds[0].height < gap && folds[0].height > 0.8 * gap,
                     qPrintable(QString::number(folds[0].height / gap)));
            QVERIFY(r.measuredHeight > 0.8 * gap);
            // An edit to twice the height is lowered the same way.
            Fold higher = folds[0];
            higher.height = 2 * gap;
            const std::vector<Vec3> before = positions(m);
            std::vector<Vec3> was = before, after;
            placeFold(folds[0], was);
            const double share = placeWithoutCrossing(m, higher, before, was, after);
            QVERIFY(share < 0.5 && higher.height < gap);
            ClothMesh edited = m;
            setPositions(edited, after);
            QCOMPARE(test::selfIntersectingPairs(edited), pairsBefore);
        }
        // Without room for even a twentieth of its height, the fold is refused, the mesh as it was.
        ClothMesh m = test::twoLayers(30, 30, h, 0.0004, false);
        const MeshSnapshot snapshot = takeSnapshot(m);
        std::vector<Fold> folds;
        fp.convex = false;
        fp.height = 0.02;
        std::vector<Vec3> near = stroke;
        for (Vec3& q : near) q[2] = 0.0002;
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, buildFold(m, folds, near, fp, 1, &viewer));
        QVERIFY(bitIdentical(takeSnapshot(m), snapshot));
        QVERIFY(folds.empty());
    }

    void ridgeFollowsTheStrokeWhateverTheMesh();
    void crossSectionsMatchTheProfile();
    void presetsDifferFromEachOther();
    void endsTaperSmoothly();
    void flanksBlendIntoTheCloth();
    void convexAndConcaveLiftByTheHeight();
    void verticesOutsideTheBandDoNotMove();
    void editsArePlacementsOnly();
    void removeRestoresTheSurface();
    void removeKeepsOtherFoldsEditable();
    void strokeAcrossAFoldBakesIt();
    void closedLoopHasNoTaper();
    void strokeAlongTheBoundary();
    void penPressureScalesTheFold();
    void hostileStrokesAreRefused();
    void fineMeshIsNotRefined();
    void foldOnTheDefaultSkirt();
    void profileCurveThroughTheControls();
    void profilesParseAndValidate();
    void screenStrokesProjectThroughTheCamera();
    void rebuildKeepsIdAndPlace();
};

// The ridge (the fold's chain) lies on the stroke, not on the mesh's rows: within 5% of the width
// of it, turning less than 10° from segment to segment, at 0°, 17° and 45° to the rows, and on
// an irregular and a coarse mesh.
void TestFolds::ridgeFollowsTheStrokeWhateverTheMesh() {
    for (Sheet& sheet : sheets()) {
        for (double degrees : {0.0, 17.0, 45.0}) {
            ClothMesh m = sheet.mesh;
            const size_t loops = loopCount(m);
            std::vector<Fold> folds;
            Vec3 d;
            const auto stroke = slantedStroke(degrees, &d);
            const double width = 3.0;
            const auto r = buildFold(m, folds, stroke, params(1.2, width), 1);
            const Fold& f = folds[0];
            const Vec3 a = stroke.front();
            double worstOff = 0, worstTurn = 0;
            std::vector<Vec3> ridge;
            for (uint32_t v : f.chain) {
                const Vec3 q = m.point(VertexHandle(int(v)));
                const Vec3 flat(q[0], q[1], 0);
                worstOff = std::max(worstOff, ((flat - a) - d * ((flat - a) | d)).norm());
                ridge.push_back(flat);
            }
            for (size_t i = 1; i + 1 < ridge.size(); ++i) {
                const Vec3 u = (ridge[i] - ridge[i - 1]).normalized(),
                           w = (ridge[i + 1] - ridge[i]).normalized();
                worstTurn =
                    std::max(worstTurn, std::acos(std::clamp(u | w, -1.0, 1.0)) * 180 / M_PI);
            }
            const QString what = QString(
                                     "%1 mesh at %2°: ridge %3 of the width off the stroke, "
                                     "turns up to %4°, %5 ridge vertices, refined %6")
                                     .arg(sheet.name)
                                     .arg(degrees)
                                     .arg(worstOff / width, 0, 'f', 4)
                                     .arg(worstTurn, 0, 'f', 2)
                                     .arg(f.chain.size())
                                     .arg(r.refined);
            qInfo("%s", qPrintable(what));
            QVERIFY2(worstOff <= 0.05 * width, qPrintable(what));
            QVERIFY2(worstTurn < 10, qPrintable(what));
            QVERIFY2(f.chain.size() > 30, qPrintable(what));
            checkSound(m, loops);
        }
    }
}

// Sampled perpendicular to the stroke over its middle half, the surface follows the requested
// profile curve within 8% of the height (RMS), on every sheet, for each preset.
void TestFolds::crossSectionsMatchTheProfile() {
    for (Sheet& sheet : sheets()) {
        for (const char* name : {"triangle", "round", "slim"}) {
            ClothMesh m = sheet.mesh;
            std::vector<Fold> folds;
            const auto stroke = slantedStroke(17);
            const double width = 3.0, h = 1.2;
            buildFold(m, folds, stroke, params(h, width, name), 1);
            const ProfileCurve curve(profilePreset(name, 2));
            const double rms =
                crossSectionRms(m, stroke.front(), stroke.back(), width, h,
                                [&](double u) { return h * curve(std::abs(u) / (0.5 * width)); });
            qInfo("%s mesh, %s: cross-section RMS %.3f of the height", sheet.name, name, rms);
            QVERIFY2(rms < 0.08, qPrintable(QString("%1 %2: %3").arg(sheet.name, name).arg(rms)));
        }
    }
}

// At the default height and width on the default skirt's scale (a sheet of the same edge
// length), the three presets' cross-sections differ pairwise by at least 15% of the height.
void TestFolds::presetsDifferFromEachOther() {
    const ClothMesh skirt = makeDefaultSkirt().mesh;
    const double L = computeStats(skirt).meanEdgeLength;
    const double h = defaultFoldHeight(skirt), width = defaultFoldWidth(skirt);
    // A flat sheet with the skirt's edge length, so heights can be read by rays from above.
    const int n = int(std::ceil(0.4 / L));
    const ClothMesh sheet = makeGrid(n, 0.4 / n);
    const Vec3 a(0.05, 0.2, 0), b(0.35, 0.23, 0);
    std::map<std::string, std::vector<double>> sections;
    for (const char* name : {"triangle", "round", "slim"}) {
        ClothMesh m = sheet;
        std::vector<Fold> folds;
        buildFold(m, folds, line(a, b, 40), params(h, width, name), 1);
        const TriangleBvh bvh(m);
        const Vec3 d = (b - a).normalized(), nrm(-d[1], d[0], 0);
        for (int s = 0; s <= 10; ++s)
            for (int k = -20; k <= 20; ++k) {
                const Vec3 q = a + (b - a) * (0.25 + 0.05 * s) + nrm * (0.5 * width * k / 20.0);
                sections[name].push_back(heightAt(bvh, q[0], q[1]));
            }
    }
    auto rms = [&](const std::string& x, const std::string& y) {
        double sum = 0;
        for (size_t i = 0; i < sections[x].size(); ++i)
            sum += std::pow(sections[x][i] - sections[y][i], 2);
        return std::sqrt(sum / double(sections[x].size())) / h;
    };
    for (const auto& [x, y] : {std::pair<std::string, std::string>{"triangle", "round"},
                               {"triangle", "slim"},
                               {"round", "slim"}}) {
        qInfo("%s vs %s: %.3f of the height", x.c_str(), y.c_str(), rms(x, y));
        QVERIFY2(rms(x, y) >= 0.15, qPrintable(QString::fromStdString(x + " vs " + y)));
    }
}

// Along the ridge the height rises from zero over the taper length with a continuous slope (no
// plateau, no notch), stays full in between, and falls the same way; taper 0 gives blunt ends.
void TestFolds::endsTaperSmoothly() {
    for (double taper : {0.2, 0.0}) {
        ClothMesh m = makeGrid(30);
        std::vector<Fold> folds;
        FoldParams p = params(1.2, 3.0, "round");
        p.taper = taper;
        const auto stroke = line({5, 15.2, 0}, {25, 15.2, 0}, 60);
        buildFold(m, folds, stroke, p, 1);
        const TriangleBvh bvh(m);
        // The ridge height every 0.25 along the stroke.
        std::vector<double> z;
        for (double x = 5; x <= 25 + 1e-9; x += 0.25) z.push_back(heightAt(bvh, x, 15.2));
        const double S = 20, full = 1.2;
        if (taper > 0) {
            for (size_t i = 0; i < z.size(); ++i) {
                const double s = 0.25 * double(i);
                const double e = std::min(s, S - s) / (taper * S);
                const double want = full * (e >= 1 ? 1 : e * e * (3 - 2 * e));
                QVERIFY2(std::abs(z[i] - want) < 0.06 * full,
                         qPrintable(QString("s %1: %2, want %3").arg(s).arg(z[i]).arg(want)));
            }
            // Continuous slope: the second difference stays small everywhere (a notch or a kink
            // at the end of the taper would show as a spike).
            double worst = 0;
            for (size_t i = 1; i + 1 < z.size(); ++i)
                worst = std::max(worst, std::abs(z[i + 1] - 2 * z[i] + z[i - 1]));
            const double smooth = 6 * full / std::pow(taper * S / 0.25, 2);  // smoothstep's
            QVERIFY2(worst < 2.5 * smooth, qPrintable(QString("%1 vs %2").arg(worst).arg(smooth)));
        } else {
            // Blunt: full height right to the ends of the stroke.
            QVERIFY(std::abs(z[1] - full) < 0.06 * full);
            QVERIFY(std::abs(z[z.size() - 2] - full) < 0.06 * full);
        }
    }
}

// Round and slim meet the cloth with a continuous slope: the mean curvature across the base is
// below the ridge's, and no face inside the fold is thinner than 20°.
void TestFolds::flanksBlendIntoTheCloth() {
    for (const char* name : {"round", "slim"}) {
        ClothMesh m = makeGrid(30);
        std::vector<Fold> folds;
        const double width = 3.0, h = 1.2;
        const auto stroke = line({5, 15.2, 0}, {25, 15.2, 0}, 60);
        buildFold(m, folds, stroke, params(h, width, name), 1);
        const TriangleBvh bvh(m);
        // Curvature across the fold by second differences of the height, at the ridge and at
        // the base, averaged along the middle half.
        auto curvature = [&](double v) {
            const double e = 0.1;
            double sum = 0;
            int n = 0;
            for (double x = 10; x <= 20; x += 0.5) {
                const double z0 = heightAt(bvh, x, 15.2 + v - e), z1 = heightAt(bvh, x, 15.2 + v),
                             z2 = heightAt(bvh, x, 15.2 + v + e);
                sum += std::abs(z0 - 2 * z1 + z2) / (e * e);
                ++n;
            }
            return sum / n;
        };
        const double ridge = std::max(curvature(0.0), curvature(0.15)),
                     base = curvature(0.5 * width);
        qInfo("%s: curvature across the ridge %.3f, at the base %.3f", name, ridge, base);
        QVERIFY2(base < ridge, name);
        double worst = 90, was = 90;
        const Fold& f = folds[0];
        std::map<uint32_t, Vec3> origin;
        for (size_t i = 0; i < f.band.size(); ++i) origin[f.band[i]] = f.origins[i];
        const std::set<uint32_t> band(f.band.begin(), f.band.end());
        for (auto fh : m.faces()) {
            std::array<Vec3, 3> c, o;
            int k = 0, inside = 0;
            for (auto v : m.fv_range(fh)) {
                o[size_t(k)] =
                    band.count(uint32_t(v.idx())) ? origin[uint32_t(v.idx())] : m.point(v);
                c[size_t(k++)] = m.point(v);
                inside += band.count(uint32_t(v.idx())) ? 1 : 0;
            }
            if (inside < 3) continue;
            worst = std::min(
                worst, std::asin(std::sqrt(smallestAngleSin2(c[0], c[1], c[2]))) * 180 / M_PI);
            was = std::min(was,
                           std::asin(std::sqrt(smallestAngleSin2(o[0], o[1], o[2]))) * 180 / M_PI);
        }
        qInfo("%s: smallest angle in the fold %.1f° (%.1f° before it rose)", name, worst, was);
        QVERIFY2(worst >= 20, qPrintable(QString("%1: %2°").arg(name).arg(worst)));
    }
}

void TestFolds::convexAndConcaveLiftByTheHeight() {
    for (bool convex : {true, false}) {
        ClothMesh m = makeGrid(30);
        const size_t b0 = loopCount(m);
        std::vector<Fold> folds;
        FoldParams p = params(2.0, 3.0);
        p.convex = convex;
        const auto r = buildFold(m, folds, line({5, 15.3, 0}, {25, 15.3, 0}, 40), p, 1);
        QCOMPARE(folds.size(), size_t(1));
        const Fold& f = folds[0];
        QVERIFY(r.bandVertices > 100);
        for (size_t i = 0; i < f.band.size(); ++i) {
            const Vec3 d = m.point(VertexHandle(int(f.band[i]))) - f.origins[i];
            // Up (or down), and gathered across the stroke only, never past the ridge or out
            // of the band.
            const Vec3 flat(d[0], d[1], 0);
            const double x = f.across[i] + (flat | f.sides[i]);
            QVERIFY(x >= -1e-12 && x <= 1.5 + 1e-12);
            QVERIFY((flat - f.sides[i] * (flat | f.sides[i])).norm() < 1e-9);
            QVERIFY(d[2] * (convex ? 1 : -1) >= -1e-12);
            QVERIFY(std::abs(d[2]) <= 2.0 + 1e-9);
        }
        QVERIFY(std::abs(r.measuredHeight - 2.0) < 0.02);
        checkSound(m, b0);
    }
}

void TestFolds::verticesOutsideTheBandDoNotMove() {
    ClothMesh m = makeGrid(30);
    std::vector<Fold> folds;
    // Already fine enough for this width (no refinement): every vertex keeps its index.
    const auto r = buildFold(m, folds, line({4, 4, 0}, {24, 20, 0}, 25), params(1.5, 8.0), 3);
    QVERIFY(!r.refined);
    const auto before = positions(makeGrid(30));
    const Fold& f = folds[0];
    const std::set<uint32_t> band(f.band.begin(), f.band.end());
    const auto after = positions(m);
    QCOMPARE(after.size(), before.size());
    size_t same = 0;
    for (size_t v = 0; v < before.size(); ++v) {
        if (band.count(uint32_t(v))) continue;
        // Off the band only the chain's slide onto the stroke may have moved a vertex, within
        // the sheet.
        QCOMPARE(after[v][2], 0.0);
        same += std::memcmp(&before[v], &after[v], sizeof(Vec3)) == 0 ? 1 : 0;
    }
    QVERIFY2(same > 500, qPrintable(QString::number(same)));
    // Every band vertex is within half the width of the stroke, and every vertex nearer than
    // that is in the band.
    const Vec3 a(4, 4, 0), d = Vec3(20, 16, 0).normalized();
    for (auto v : m.vertices()) {
        const Vec3 o =
            band.count(uint32_t(v.idx()))
                ? f.origins[size_t(std::find(f.band.begin(), f.band.end(), uint32_t(v.idx())) -
                                   f.band.begin())]
                : m.point(v);
        const double t = (o - a) | d;
        if (t < 0 || t > Vec3(20, 16, 0).norm()) continue;
        const double off = ((o - a) - d * t).norm();
        if (off < 3.9) QVERIFY2(band.count(uint32_t(v.idx())), "a vertex near the stroke left out");
        if (band.count(uint32_t(v.idx()))) QVERIFY(off < 4.0 + 1e-9);
        QCOMPARE(m.fold(v) == 3, band.count(uint32_t(v.idx())) > 0);
    }
}

// Height, profile (points and their number), polarity and taper re-place the band; nothing else
// moves, and placing the same record again reproduces the mesh bit for bit.
void TestFolds::editsArePlacementsOnly() {
    ClothMesh m = makeGrid(20);
    std::vector<Fold> folds;
    buildFold(m, folds, line({3, 10.2, 0}, {17, 10.2, 0}, 30), params(1.0, 3.0), 1);
    auto pos = positions(m);
    const auto before = pos;
    placeFold(folds[0], pos);
    QVERIFY(std::memcmp(pos.data(), before.data(), pos.size() * sizeof(Vec3)) == 0);
    const std::set<uint32_t> band(folds[0].band.begin(), folds[0].band.end());
    Fold edited = folds[0];
    edited.profile = profilePreset("round", 5);
    edited.height = 2.0;
    edited.taper = 0.4;
    edited.convex = false;
    placeFold(edited, pos);
    size_t moved = 0;
    for (size_t v = 0; v < pos.size(); ++v) {
        const bool same = std::memcmp(&pos[v], &before[v], sizeof(Vec3)) == 0;
        if (!band.count(uint32_t(v))) QVERIFY(same);
        moved += same ? 0 : 1;
    }
    QVERIFY(moved > band.size() / 2);
    QVERIFY(std::abs(measuredFoldHeight(edited, pos) - 2.0) < 0.02);
}

void TestFolds::removeRestoresTheSurface() {
    for (Sheet& sheet : sheets()) {
        ClothMesh m = sheet.mesh;
        std::vector<Fold> folds;
        buildFold(m, folds, line({3, 3.4, 0}, {16, 15, 0}, 30), params(1.0, 3.0), 7);
        const size_t refined = m.n_vertices();
        removeFold(m, folds, 7);
        QVERIFY(folds.empty());
        // The refined triangles stay, every vertex back on the sheet, no fold marks left.
        QCOMPARE(m.n_vertices(), refined);
        for (auto v : m.vertices()) {
            QCOMPARE(m.point(v)[2], 0.0);
            QCOMPARE(m.fold(v), kNoFold);
        }
    }
}

void TestFolds::removeKeepsOtherFoldsEditable() {
    ClothMesh m = makeGrid(30);
    std::vector<Fold> folds;
    buildFold(m, folds, line({3, 5.2, 0}, {27, 5.2, 0}, 30), params(1.0, 3.0), 1);
    buildFold(m, folds, line({3, 22.2, 0}, {27, 22.2, 0}, 30), params(1.0, 3.0), 2);
    QVERIFY(folds[0].editable() && folds[1].editable());
    removeFold(m, folds, 1);
    QCOMPARE(folds.size(), size_t(1));
    QVERIFY(folds[0].editable());
    // The remapped record still describes the mesh: re-placing it changes nothing.
    auto pos = positions(m);
    const auto before = pos;
    placeFold(folds[0], pos);
    QVERIFY(std::memcmp(pos.data(), before.data(), pos.size() * sizeof(Vec3)) == 0);
    for (uint32_t v : folds[0].band) QCOMPARE(m.fold(VertexHandle(int(v))), 2);
}

// A stroke across an editable fold refines the cloth there (on the first fold's surface) and
// bakes the first fold, saying so.
void TestFolds::strokeAcrossAFoldBakesIt() {
    ClothMesh m = makeGrid(30);
    const size_t b0 = loopCount(m);
    std::vector<Fold> folds;
    buildFold(m, folds, line({3, 15.2, 0}, {27, 15.2, 0}, 30), params(1.0, 3.0), 1);
    TriangleBvh bvh(m);
    std::vector<Vec3> across;
    for (const Vec3& q : line({15.3, 3, 5}, {15.3, 27, 5}, 40))
        across.push_back(bvh.raycast(q, {0, 0, -1}).point);
    const auto r = buildFold(m, folds, across, params(1.0, 3.0), 2);
    QCOMPARE(folds.size(), size_t(2));
    QVERIFY(folds[0].baked && !folds[0].editable());
    QVERIFY(QString::fromStdString(folds[0].bakedBy).contains("fold 2"));
    QVERIFY(folds[1].editable());
    QCOMPARE(r.baked, std::vector<int32_t>{1});
    checkSound(m, b0);
    // Where they cross the surface stands about both heights above the sheet.
    const TriangleBvh after(m);
    const double z = heightAt(after, 15.3, 15.2);
    QVERIFY2(z > 1.6 && z < 2.2, qPrintable(QString::number(z)));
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
    buildFold(m, folds, circle, params(1.0, 3.0), 1);
    QVERIFY(folds[0].closed);
    for (double s : folds[0].along) QCOMPARE(foldTaper(folds[0], s), 1.0);
    // Full height all the way round.
    const TriangleBvh bvh(m);
    for (int i = 0; i < 24; ++i) {
        const double a = 2 * M_PI * i / 24;
        const double z = heightAt(bvh, 15 + 8 * std::cos(a), 15 + 8 * std::sin(a));
        QVERIFY2(std::abs(z - 1.0) < 0.1, qPrintable(QString("%1 at %2").arg(z).arg(i)));
    }
    checkSound(m, b0);
}

void TestFolds::strokeAlongTheBoundary() {
    ClothMesh m = makeGrid(20);
    const size_t b0 = loopCount(m);
    std::vector<Fold> folds;
    const auto r = buildFold(m, folds, line({2, 0, 0}, {18, 0, 0}, 30), params(1.0, 3.0), 1);
    QVERIFY(r.bandVertices >= 20);
    for (uint32_t v : folds[0].chain) QCOMPARE(m.point(VertexHandle(int(v)))[1], 0.0);
    checkSound(m, b0);
}

// A pen's pressure scales the height along the stroke (and the width when asked); it is kept per
// stroke point for a rebuild.
void TestFolds::penPressureScalesTheFold() {
    for (bool width : {false, true}) {
        ClothMesh m = makeGrid(30);
        std::vector<Fold> folds;
        FoldParams p = params(1.0, 3.0, "round");
        p.taper = 0;
        p.pressureWidth = width;
        const auto stroke = line({5, 15.2, 0}, {25, 15.2, 0}, 41);
        for (int i = 0; i < 41; ++i) p.pressure.push_back(0.25 + 0.75 * i / 40.0);
        buildFold(m, folds, stroke, p, 1);
        QCOMPARE(folds[0].strokePressure.size(), stroke.size());
        const TriangleBvh bvh(m);
        for (double x : {8.0, 15.0, 22.0}) {
            const double pressure = 0.25 + 0.75 * (x - 5) / 20;
            const double z = heightAt(bvh, x, 15.2);
            QVERIFY2(std::abs(z - pressure) < 0.05,
                     qPrintable(QString("x %1: %2 for pressure %3").arg(x).arg(z).arg(pressure)));
            // Half a half-width aside the round profile stands at 1 - 0.25 of the ridge with
            // the full width, lower when the width follows the pressure.
            const double aside = heightAt(bvh, x, 15.2 + 0.75) / z;
            if (!width || pressure > 0.95)
                QVERIFY2(std::abs(aside - 0.75) < 0.1, qPrintable(QString::number(aside)));
            else
                QVERIFY2(aside < 0.7, qPrintable(QString::number(aside)));
        }
    }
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
    bad = p;
    bad.taper = 0.7;
    QVERIFY(refused(line({1, 5, 0}, {9, 5, 0}, 10), bad));
    bad = p;
    bad.pressure = {0.5, 0.5};  // not one per point
    QVERIFY(refused(line({1, 5, 0}, {9, 5, 0}, 10), bad));
    bad.pressure.assign(10, 0.0);  // out of (0, 1]
    QVERIFY(refused(line({1, 5, 0}, {9, 5, 0}, 10), bad));
    ClothMesh empty;
    QVERIFY_THROWS_EXCEPTION(InvalidInputError,
                             buildFold(empty, folds, line({1, 5, 0}, {9, 5, 0}, 10), p, 1));
}

// A mesh already fine enough for the fold (eight edges across or more) is not remeshed; a coarser
// one is refined to about width / 8 under the fold and left as it was far from it.
void TestFolds::fineMeshIsNotRefined() {
    ClothMesh g = makeGrid(30);
    std::vector<Fold> f1;
    QVERIFY(!buildFold(g, f1, line({5, 15.2, 0}, {25, 15.2, 0}, 40), params(1, 10.0), 1).refined);
    ClothMesh c = makeGrid(30);
    std::vector<Fold> f2;
    const auto r = buildFold(c, f2, line({5, 15.2, 0}, {25, 15.2, 0}, 40), params(1, 3.0), 1);
    QVERIFY(r.refined);
    QVERIFY2(r.edgeLength < 1.3 * 3.0 / kFoldEdgesAcross,
             qPrintable(QString::number(r.edgeLength)));
    // Far from the stroke the grid is untouched: its corner cells keep their two triangles.
    const TriangleBvh bvh(c);
    for (const Vec3& q : {Vec3(0.5, 0.3, 0), Vec3(29.5, 29.7, 0)})
        QVERIFY(bvh.closest(q).triangle >= 0 && c.n_faces() > 1800);
    size_t unit = 0;
    for (auto e : c.edges())
        if (std::abs(c.calc_edge_length(e) - 1.0) < 1e-12) ++unit;
    QVERIFY2(unit > 1000, qPrintable(QString::number(unit)));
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
    p.width = defaultFoldWidth(m);
    const Vec3 viewer(0, 0.75, 3);
    const auto r = buildFold(m, folds, stroke, p, 1, &viewer);
    checkSound(m, b0);
    const Fold& f = folds[0];
    QVERIFY(r.refined);
    QVERIFY(r.bandVertices > 500);
    // Convex toward the viewer: the ridge moved toward +z.
    for (size_t i = 0; i < f.band.size(); ++i)
        if (f.across[i] == 0 && foldTaper(f, f.along[i]) == 1)
            QVERIFY(m.point(VertexHandle(int(f.band[i])))[2] > f.origins[i][2]);
    QVERIFY(std::abs(r.measuredHeight - defaultFoldHeight(m)) < 0.02 * defaultFoldHeight(m));
}

// The profile curve passes through its control points, (0, 1) and (1, 0); the triangle's is a
// straight line; it is flat at the base and never overshoots between points.
void TestFolds::profileCurveThroughTheControls() {
    for (const char* name : {"triangle", "round", "slim"})
        for (int n : {1, 2, 5}) {
            const FoldProfile p = profilePreset(name, n);
            const ProfileCurve c(p);
            QCOMPARE(c(0), 1.0);
            QCOMPARE(c(1), 0.0);
            QCOMPARE(c(1.5), 0.0);
            for (const auto& q : p.controls) QVERIFY(std::abs(c(q[1]) - q[0]) < 1e-12);
            for (double t = 0; t < 1; t += 0.01) QVERIFY(c(t) >= -1e-12 && c(t) <= 1 + 1e-12);
            QVERIFY(std::abs(c(0.999) - c(0.998)) < 1e-4);  // flat at the base
        }
    const ProfileCurve tri(profilePreset("triangle", 2));
    for (double t = 0; t < 0.66; t += 0.01) QVERIFY(std::abs(tri(t) - (1 - t)) < 1e-12);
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
    QCOMPARE(proj.source.size(), proj.points.size());
    for (size_t i = 0; i < proj.points.size(); ++i) {
        const Vec3& q = proj.points[i];
        QVERIFY(std::abs(q[1] - 10) < 1e-9 && std::abs(q[2]) < 1e-12);
        QVERIFY(q[0] >= 0 && q[0] <= 20);
        // Each point is where its own sample's ray meets the sheet.
        const auto& px = screen[proj.source[i]];
        const Ray r = cameraRay(cam, 400, 300, px[0], px[1]);
        QVERIFY((bvh.raycast(r.origin, r.direction).point - q).norm() < 1e-9);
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
    buildFold(m, folds, line({3, 5.2, 0}, {27, 5.2, 0}, 30), params(1.0, 3.0), 1);
    buildFold(m, folds, line({3, 22.2, 0}, {27, 22.2, 0}, 30), params(1.0, 3.0), 2);
    rebuildFold(m, folds, 1, params(1.0, 2.0, "round"));
    QCOMPARE(folds[0].id, 1);
    QCOMPARE(folds[1].id, 2);
    QCOMPARE(folds[0].width, 2.0);
    QVERIFY(folds[1].editable());
    auto pos = positions(m);
    const auto before = pos;
    placeFold(folds[1], pos);
    placeFold(folds[0], pos);
    QVERIFY(std::memcmp(pos.data(), before.data(), pos.size() * sizeof(Vec3)) == 0);
}

QTEST_GUILESS_MAIN(TestFolds)
#include "test_folds.moc"
