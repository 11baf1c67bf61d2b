// ClothMesh snapshots, default models, mesh statistics, and mesh import/export through OpenMesh
// IO with every validation finding.

#include <QTemporaryDir>
#include <QTest>
#include <algorithm>
#include <fstream>
#include <sstream>

#include "default_models.h"
#include "errors.h"
#include "io/atomic_file.h"
#include "io/mesh_io.h"
#include "mesh/mesh_stats.h"
#include "test_meshes.h"

using namespace drapery;

namespace {

std::string writeText(const QTemporaryDir& dir, const char* name, const std::string& text) {
    const std::string path = dir.filePath(name).toStdString();
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

bool allManifold(const ClothMesh& m) {
    for (auto v : m.vertices())
        if (!m.is_manifold(v)) return false;
    return true;
}

}  // namespace

class TestMesh : public QObject {
    Q_OBJECT
private slots:
    void snapshotRoundTripIsBitExact() {
        ClothMesh m = test::makeGrid(6, 0.1);
        m.setPinned(VertexHandle(3), true);
        m.setFold(VertexHandle(5), 7);
        m.rest(VertexHandle(2)) = Vec3(9, 9, 9);
        const MeshSnapshot s = takeSnapshot(m);
        ClothMesh r;
        restoreSnapshot(r, s);
        QVERIFY(bitIdentical(takeSnapshot(r), s));
        QCOMPARE(r.n_faces(), size_t(72));
        QVERIFY(r.pinned(VertexHandle(3)));
        QCOMPARE(r.fold(VertexHandle(5)), 7);
        QCOMPARE(r.rest(VertexHandle(2)), Vec3(9, 9, 9));
        // A changed position is detected.
        r.point(VertexHandle(1))[0] += 1e-15;
        QVERIFY(!bitIdentical(takeSnapshot(r), s));
    }

    // restoreSnapshot builds the halfedge structure directly; it must equal what face-by-face
    // add_face builds: the same edges in the same order and orientation, the same faces, next
    // links and boundary, and boundary vertices pointing at their boundary halfedge.
    void directRestoreMatchesFaceByFaceConstruction() {
        std::vector<ClothMesh> meshes;
        for (const auto& name : defaultModelNames()) meshes.push_back(makeDefaultModel(name).mesh);
        {
            // A grid with a hole in the middle, an isolated vertex and faces listed out of order.
            ClothMesh g = test::makeGrid(8, 0.1);
            MeshSnapshot s = takeSnapshot(g);
            std::vector<char> drop(s.points.size(), 0);
            drop[40] = 1;  // an interior vertex: its six faces go, leaving a hole
            std::vector<int> oldToNew;
            MeshSnapshot kept = keepVertices(s, drop, oldToNew);
            for (const auto& t : s.faces)
                if (oldToNew[t[0]] >= 0 && oldToNew[t[1]] >= 0 && oldToNew[t[2]] >= 0)
                    kept.faces.push_back({uint32_t(oldToNew[t[0]]), uint32_t(oldToNew[t[1]]),
                                          uint32_t(oldToNew[t[2]])});
            QCOMPARE(kept.faces.size(), s.faces.size() - 6);
            s = kept;
            std::reverse(s.faces.begin(), s.faces.end());
            s.points.push_back(Vec3(5, 5, 5));
            s.rest.push_back(Vec3(5, 5, 5));
            s.pinned.push_back(0);
            s.fold.push_back(kNoFold);
            ClothMesh h;
            restoreSnapshot(h, s);
            meshes.push_back(h);
        }
        for (const ClothMesh& m : meshes) {
            const MeshSnapshot s = takeSnapshot(m);
            ClothMesh direct;
            restoreSnapshot(direct, s);
            ClothMesh reference;
            for (const Vec3& p : s.points) reference.add_vertex(p);
            for (const auto& t : s.faces)
                QVERIFY(reference
                            .add_face(VertexHandle(int(t[0])), VertexHandle(int(t[1])),
                                      VertexHandle(int(t[2])))
                            .is_valid());
            QVERIFY(bitIdentical(takeSnapshot(direct), s));
            QCOMPARE(direct.n_edges(), reference.n_edges());
            QCOMPARE(direct.n_faces(), reference.n_faces());
            for (size_t i = 0; i < direct.n_halfedges(); ++i) {
                const HalfedgeHandle h{int(i)};
                QCOMPARE(direct.to_vertex_handle(h), reference.to_vertex_handle(h));
                QCOMPARE(direct.face_handle(h), reference.face_handle(h));
                QCOMPARE(direct.next_halfedge_handle(h), reference.next_halfedge_handle(h));
                QCOMPARE(direct.prev_halfedge_handle(h), reference.prev_halfedge_handle(h));
            }
            for (auto f : direct.faces())
                QCOMPARE(direct.halfedge_handle(f), reference.halfedge_handle(f));
            size_t isolated = 0;
            for (auto v : direct.vertices()) {
                QCOMPARE(direct.is_boundary(v), reference.is_boundary(v));
                QCOMPARE(direct.valence(v), reference.valence(v));
                if (direct.is_isolated(v))
                    ++isolated;
                else if (direct.is_boundary(v))
                    QCOMPARE(direct.halfedge_handle(v), reference.halfedge_handle(v));
                else
                    QCOMPARE(direct.from_vertex_handle(direct.halfedge_handle(v)),
                             v);  // where circulation starts may differ
            }
            QCOMPARE(isolated, size_t(&m == &meshes.back() ? 1 : 0));
            QCOMPARE(computeStats(direct).boundaryLoops, computeStats(reference).boundaryLoops);
        }
        QCOMPARE(computeStats(meshes.back()).boundaryLoops, size_t(2));  // the rim and the hole
    }

    // Faces that are not a manifold, consistently oriented list still go through the checked
    // path, which names the face.
    void restoreNamesTheFaceOfANonManifoldSnapshot() {
        MeshSnapshot s = takeSnapshot(test::makeGrid(2));
        s.faces.push_back(s.faces[0]);  // the same face twice: every directed edge repeated
        ClothMesh r;
        try {
            restoreSnapshot(r, s);
            QFAIL("a repeated face was accepted");
        } catch (const TopologyError& e) {
            QVERIFY(QString(e.what()).contains("face " + QString::number(s.faces.size() - 1)));
        }
        MeshSnapshot flipped = takeSnapshot(test::makeGrid(2));
        std::swap(flipped.faces[1][0], flipped.faces[1][1]);  // one face against its neighbours
        QVERIFY_THROWS_EXCEPTION(TopologyError, restoreSnapshot(r, flipped));
    }

    void restoreRejectsCorruptSnapshot() {
        MeshSnapshot s = takeSnapshot(test::makeGrid(2));
        s.faces[0][1] = 999;
        ClothMesh r = test::makeGrid(1);
        const MeshSnapshot untouched = takeSnapshot(r);
        QVERIFY_THROWS_EXCEPTION(TopologyError, restoreSnapshot(r, s));
        QVERIFY(bitIdentical(takeSnapshot(r), untouched));
    }

    void statsOfGrid() {
        const MeshStats s = computeStats(test::makeGrid(4, 0.5));
        QCOMPARE(s.vertices, size_t(25));
        QCOMPARE(s.faces, size_t(32));
        QCOMPARE(s.boundaryLoops, size_t(1));
        QCOMPARE(s.nonManifoldVertices, size_t(0));
        QCOMPARE(s.bboxMax, Vec3(2, 2, 0));
        QCOMPARE(s.minEdgeLength, 0.5);
        QVERIFY(std::abs(s.maxEdgeLength - 0.5 * std::sqrt(2.0)) < 1e-12);
    }

    void defaultSkirt() {
        const DefaultModel m = makeDefaultSkirt();
        const MeshStats s = computeStats(m.mesh);
        // About the paper's shirt: 6073 vertices, 11898 faces.
        QVERIFY2(s.vertices > 5000 && s.vertices < 8000, qPrintable(QString::number(s.vertices)));
        QVERIFY(s.faces > 10000 && s.faces < 16000);
        QCOMPARE(s.boundaryLoops, size_t(2));  // waist and hem
        QCOMPARE(s.nonManifoldVertices, size_t(0));
        QCOMPARE(s.pinned, size_t(120));  // the waist ring
        QCOMPARE(m.colliders.size(), size_t(3));
        // Faces point outward (away from the axis), and triangles are well shaped.
        double minAngle = 180;
        for (auto f : m.mesh.faces()) {
            const Vec3 c = m.mesh.calc_face_centroid(f);
            const Vec3 radial(c[0], 0, c[2]);
            QVERIFY((m.mesh.calc_face_normal(f) | radial) > 0);
            for (auto h : m.mesh.fh_range(f))
                minAngle = std::min(minAngle, m.mesh.calc_sector_angle(h) * 180 / M_PI);
        }
        QVERIFY2(minAngle > 35, qPrintable(QString::number(minAngle)));
        // Deterministic: two runs give the same mesh.
        QVERIFY(bitIdentical(takeSnapshot(m.mesh), takeSnapshot(makeDefaultSkirt().mesh)));
    }

    void defaultCurtain() {
        const DefaultModel m = makeDefaultCurtain();
        const MeshStats s = computeStats(m.mesh);
        QVERIFY(s.vertices > 5000 && s.vertices < 8000);
        QCOMPARE(s.boundaryLoops, size_t(1));
        QCOMPARE(s.nonManifoldVertices, size_t(0));
        QVERIFY(s.pinned >= 10);
        for (auto f : m.mesh.faces()) QVERIFY(m.mesh.calc_face_normal(f)[2] > 0.99);
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, makeDefaultModel("tablecloth"));
    }

    void exportImportRoundTrips_data() {
        QTest::addColumn<QString>("name");
        QTest::addColumn<bool>("binary");
        QTest::newRow("obj") << "m.obj" << false;
        QTest::newRow("ply ascii") << "m.ply" << false;
        QTest::newRow("ply binary") << "m.ply" << true;
        QTest::newRow("off") << "m.off" << false;
        QTest::newRow("stl ascii") << "m.stl" << false;
        QTest::newRow("stl binary") << "m.stl" << true;
        QTest::newRow("om") << "m.om" << true;
    }
    void exportImportRoundTrips() {
        QFETCH(QString, name);
        QFETCH(bool, binary);
        QTemporaryDir dir;
        const ClothMesh original = makeDefaultCurtain().mesh;
        const std::string path = dir.filePath(name).toStdString();
        exportMesh(original, path, MeshExportOptions{binary});
        ImportReport report;
        const ClothMesh back = importMesh(path, report);
        QVERIFY2(report.repairs.empty(), report.repairs.empty() ? "" : report.repairs[0].c_str());
        QCOMPARE(back.n_vertices(), original.n_vertices());
        QCOMPARE(back.n_faces(), original.n_faces());
        const MeshStats a = computeStats(original), b = computeStats(back);
        QCOMPARE(b.boundaryLoops, a.boundaryLoops);
        QVERIFY((a.bboxMin - b.bboxMin).norm() < 1e-6 && (a.bboxMax - b.bboxMax).norm() < 1e-6);
        QVERIFY(std::abs(a.meanEdgeLength - b.meanEdgeLength) < 1e-6);
        // STL merges vertices by position, so only formats with indices keep the order.
        if (!name.endsWith(".stl")) {
            for (auto v : original.vertices())
                QVERIFY((original.point(v) - back.point(v)).norm() < 1e-6);
        }
    }

    void rejectsBadInput_data() {
        QTest::addColumn<QString>("name");
        QTest::addColumn<QByteArray>("content");
        QTest::addColumn<QString>("expected");
        QTest::newRow("empty") << "e.obj" << QByteArray() << "empty";
        QTest::newRow("no faces") << "p.obj" << QByteArray("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
                                  << "no faces";
        QTest::newRow("nan") << "n.obj" << QByteArray("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
                             << "NaN";
        QTest::newRow("inf") << "i.off"
                             << QByteArray("OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n")
                             << "infinite";
        QTest::newRow("index past end")
            << "x.off" << QByteArray("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
            << "refers to vertex";
        QTest::newRow("huge header")
            << "h.off" << QByteArray("OFF\n1000000000 1000000000 0\n0 0 0\n") << "";
        QTest::newRow("garbage ply") << "g.ply" << QByteArray("\x01\x02garbage\xff\xfe", 12) << "";
        QTest::newRow("unknown ext") << "m.xyz" << QByteArray("1 2 3") << "unknown mesh format";
        // A header line of 4 MB: read no further than the 64 KB the header may take.
        QTest::newRow("endless ply header line")
            << "l.ply"
            << (QByteArray("ply\nformat binary_little_endian 1.0\ncomment ") +
                QByteArray(4 << 20, 'a'))
            << "runs past 64 KB";
        QTest::newRow("all degenerate")
            << "d.obj" << QByteArray("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n") << "degenerate";
        // Issue 28: lines OpenMesh drops without a word, shifting every later index, and
        // indices it wraps or drops, each among valid lines; a facet of four in an ASCII STL.
        const QByteArray quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";
        QTest::newRow("vertex of words")
            << "w.obj" << QByteArray("v a b c\n") + quad << "line 1 has a vertex coordinate 'a'";
        QTest::newRow("vertex beyond a double") << "b.obj" << quad + "v 1e400 0 0\n"
                                                << "line 7 has a vertex coordinate '1e400'";
        QTest::newRow("index 2^31") << "t.obj" << quad + "f 1 2 2147483648\n"
                                    << "line 7 has a face corner '2147483648'";
        QTest::newRow("index 2^32 + 1") << "u.obj" << quad + "f 4294967297 1 2\n"
                                        << "whose vertex index is beyond";
        QTest::newRow("negative index before the start") << "m.obj" << quad + "f -1 -2 -5\n"
                                                         << "beyond the 4 vertices before it";
        QTest::newRow("index past the vertices") << "p2.obj" << quad + "f 1 2 5\n"
                                                 << "line 7 refers to vertex 5, but the file has 4";
        QTest::newRow("four-vertex STL facet")
            << "q.stl"
            << QByteArray(
                   "solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                   "vertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid q\n")
            << "a facet of 4 vertices";
    }

    // A UTF-8 byte-order mark before the first line (some editors write one): the file loads as
    // it says, its first vertex included (OpenMesh alone dropped it and every index pointed one
    // vertex on).
    void byteOrderMarkIsSkipped() {
        QTemporaryDir dir;
        const std::string path = writeText(
            dir, "bom.obj",
            "\xEF\xBB\xBFv 0.5 0 0\r\nv 1 0 0\r\nv 1 1 0\r\nv 0 1 0\r\nf 1 2 3\r\nf 1 3 4\r\n");
        ImportReport report;
        const ClothMesh m = importMesh(path, report);
        QCOMPARE(int(m.n_vertices()), 4);
        QCOMPARE(int(m.n_faces()), 2);
        QCOMPARE(m.point(VertexHandle(0)), Vec3(0.5, 0, 0));
        QCOMPARE(m.point(VertexHandle(3)), Vec3(0, 1, 0));
    }
    void rejectsBadInput() {
        QFETCH(QString, name);
        QFETCH(QByteArray, content);
        QFETCH(QString, expected);
        QTemporaryDir dir;
        const std::string path = writeText(dir, qPrintable(name), content.toStdString());
        ImportReport report;
        try {
            importMesh(path, report);
            QFAIL("the bad file was accepted");
        } catch (const DraperyError& e) {
            QVERIFY2(QString(e.what()).contains(expected), e.what());
            QVERIFY(QString(e.what()).contains(name));  // the message names the file
        }
    }

    void repairsAreReported() {
        QTemporaryDir dir;
        // A quad (triangulated), a duplicate triangle, a degenerate one, an unused vertex, and a
        // fin: three triangles on one edge (non-manifold, split).
        const std::string path =
            writeText(dir, "r.obj",
                      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\nv 0.5 0.5 -1\n"
                      "v 0.5 -1 0\nv 9 9 9\nv 2 0 0\n"
                      "f 1 2 3 4\nf 1 2 7\nf 2 1 7\nf 1 2 9\n"
                      "f 1 3 5\nf 3 1 6\n");
        ImportReport report;
        const ClothMesh m = importMesh(path, report);
        QString all;
        for (const auto& r : report.repairs) all += QString::fromStdString(r) + "\n";
        QVERIFY2(all.contains("triangulated 1 polygon"), qPrintable(all));
        QVERIFY2(all.contains("duplicate"), qPrintable(all));
        QVERIFY2(all.contains("degenerate"), qPrintable(all));
        QVERIFY2(all.contains("unreferenced"), qPrintable(all));
        QVERIFY2(all.contains("non-manifold"), qPrintable(all));
        QVERIFY(allManifold(m));
        for (auto v : m.vertices()) QVERIFY(!m.is_isolated(v));
    }

    // Two panels of a garment exported separately: their seam vertices coincide up to the
    // writer's round-off. Import joins them into one piece with one boundary loop; a pair of
    // tiny panels whose seam gap is small against the whole but not against their own edges
    // stays apart, and so does a slit.
    void coincidentSeamVerticesAreWelded() {
        auto panels = [](double originX, double edge, double gap) {
            std::ostringstream obj;
            obj.precision(17);
            // Left panel: columns 0..4, right panel: columns 4..8 (column 4 written twice).
            for (int panel = 0; panel < 2; ++panel)
                for (int j = 0; j <= 4; ++j)
                    for (int i = 0; i <= 4; ++i)
                        obj << "v "
                            << originX + edge * (4 * panel + i) + (panel && i == 0 ? gap : 0.0)
                            << ' ' << edge * j << " 0\n";
            return obj.str();
        };
        auto faces = [](int base) {
            std::ostringstream obj;
            for (int panel = 0; panel < 2; ++panel)
                for (int j = 0; j < 4; ++j)
                    for (int i = 0; i < 4; ++i) {
                        const int a = base + panel * 25 + j * 5 + i + 1;
                        obj << "f " << a << ' ' << a + 1 << ' ' << a + 6 << ' ' << a + 5 << '\n';
                    }
            return obj.str();
        };
        auto components = [](const ClothMesh& m) {
            std::vector<int> label(m.n_vertices(), -1);
            int count = 0;
            for (auto v : m.vertices()) {
                if (label[size_t(v.idx())] >= 0) continue;
                std::vector<VertexHandle> stack{v};
                label[size_t(v.idx())] = count;
                while (!stack.empty()) {
                    const auto u = stack.back();
                    stack.pop_back();
                    for (auto w : m.vv_range(u))
                        if (label[size_t(w.idx())] < 0) {
                            label[size_t(w.idx())] = count;
                            stack.push_back(w);
                        }
                }
                ++count;
            }
            return count;
        };
        QTemporaryDir dir;
        {
            // Seam off by 1e-9 (round-off): welded.
            const std::string path = writeText(dir, "seam.obj", panels(0, 0.1, 1e-9) + faces(0));
            ImportReport report;
            const ClothMesh m = importMesh(path, report);
            QString all;
            for (const auto& r : report.repairs) all += QString::fromStdString(r) + "\n";
            QVERIFY2(all.contains("welded 5 coincident vertices"), qPrintable(all));
            QCOMPARE(int(m.n_vertices()), 45);
            QCOMPARE(int(m.n_faces()), 64);
            QCOMPARE(components(m), 1);
            QCOMPARE(computeStats(m).boundaryLoops, 1);
            QVERIFY(allManifold(m));
        }
        {
            // A gap of 0.3% of the edge (above 1e-5 of the diagonal): a real slit, kept.
            const std::string path = writeText(dir, "slit.obj", panels(0, 0.1, 3e-4) + faces(0));
            ImportReport report;
            const ClothMesh m = importMesh(path, report);
            for (const auto& r : report.repairs)
                QVERIFY2(r.find("welded") == std::string::npos, r.c_str());
            QCOMPARE(int(m.n_vertices()), 50);
            QCOMPARE(components(m), 2);
        }
        {
            // A large triangle (diagonal ~14) and tiny panels (edge 1e-4) whose seam gap of 1e-5
            // is under 1e-5 of the diagonal but 10% of their edge: kept apart.
            std::string text = panels(0, 1e-4, 1e-5) + "v 1 1 0\nv 10 1 0\nv 10 10 0\n";
            text += faces(0) + "f 51 52 53\n";
            const std::string path = writeText(dir, "tiny.obj", text);
            ImportReport report;
            const ClothMesh m = importMesh(path, report);
            for (const auto& r : report.repairs)
                QVERIFY2(r.find("welded") == std::string::npos, r.c_str());
            QCOMPARE(int(m.n_vertices()), 53);
            QCOMPARE(components(m), 3);
        }
    }

    void exportRefusesEmptyAndUnknown() {
        QTemporaryDir dir;
        ClothMesh empty;
        QVERIFY_THROWS_EXCEPTION(InvalidInputError,
                                 exportMesh(empty, dir.filePath("a.obj").toStdString()));
        QVERIFY_THROWS_EXCEPTION(
            InvalidInputError, exportMesh(test::makeGrid(2), dir.filePath("a.dae").toStdString()));
        QVERIFY(!QFile::exists(dir.filePath("a.obj")));
    }

    void atomicWriteKeepsBackupAndFailsCleanly() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("f.txt").toStdString();
        atomicWriteFile(path, "one");
        atomicWriteFile(path, "two", AtomicWriteOptions{true});
        QCOMPARE(readWholeFile(path, 100), std::string("two"));
        QCOMPARE(readWholeFile(path + "~", 100), std::string("one"));
        QVERIFY_THROWS_EXCEPTION(FileWriteError, atomicWriteFile("/proc/drapery/x", "y"));
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden).size(),
                 2);  // no temp files
    }
};

QTEST_GUILESS_MAIN(TestMesh)
#include "test_mesh.moc"
