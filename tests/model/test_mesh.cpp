// ClothMesh snapshots, default models, mesh statistics, and mesh import/export through OpenMesh
// IO with every validation finding.

#include <QDir>
#include <QElapsedTimer>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QTest>
#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "default_models.h"
#include "errors.h"
#include "io/atomic_file.h"
#include "io/mesh_io.h"
#include "io/project_io.h"
#include "io/scene_import.h"
#include "mesh/mesh_stats.h"
#include "scene_files.h"
#include "self_intersections.h"
#include "test_meshes.h"

using namespace drapery;

namespace {

std::string writeText(const QTemporaryDir& dir, const char* name, const std::string& text) {
    const std::string path = dir.filePath(name).toStdString();
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

// A square of two triangles, as every dialect below writes it.
const std::vector<Vec3> kSquare{{0, 0, 0}, {2, 0, 0}, {2, 3, 0}, {0, 3, 0}};
const std::vector<std::vector<int64_t>> kSquareFaces{{0, 1, 2}, {0, 2, 3}};

// Bytes of a value in either byte order.
template <typename T>
std::string bytesOf(T value, bool bigEndian) {
    std::string b(sizeof(T), '\0');
    std::memcpy(b.data(), &value, sizeof(T));
    if (bigEndian) std::reverse(b.begin(), b.end());
    return b;
}

// UTF-16 with a byte-order mark, from ASCII.
std::string utf16(const std::string& ascii, bool bigEndian) {
    std::string out = bigEndian ? "\xFE\xFF" : "\xFF\xFE";
    for (char c : ascii) out += bigEndian ? std::string{'\0', c} : std::string{c, '\0'};
    return out;
}

const std::string kSquareObj = "v 0 0 0\nv 2 0 0\nv 2 3 0\nv 0 3 0\nf 1 2 3\nf 1 3 4\n";

std::string squareStlAscii() {
    std::string t;
    for (const auto& f : kSquareFaces) {
        t += " facet normal 0 0 1\n  outer loop\n";
        for (int64_t v : f)
            t += "   vertex " + std::to_string(kSquare[size_t(v)][0]) + " " +
                 std::to_string(kSquare[size_t(v)][1]) + " 0\n";
        t += "  endloop\n endfacet\n";
    }
    return t;
}

// What a mesh file states about itself, counted without the readers: the vertex and face counts
// of its header, or its vertex and face lines (OBJ), or its facets (STL; vertices -1: STL
// states none). False for a file that states nothing countable.
bool statedCounts(const std::string& path, int64_t& vertices, int64_t& faces) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string ext = lowerExtension(path);
    if (ext != ".stl" && bytes.rfind("\xFF\xFE", 0) == 0) {  // UTF-16 LE of ASCII
        std::string ascii;
        for (size_t i = 2; i < bytes.size(); i += 2) ascii += bytes[i];
        bytes = ascii;
    }
    vertices = faces = 0;
    if (ext == ".obj") {
        std::istringstream lines(bytes);
        for (std::string line; std::getline(lines, line);) {
            if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
            vertices += line.rfind("v ", 0) == 0;
            faces += line.rfind("f ", 0) == 0;
        }
        return true;
    }
    if (ext == ".off") {
        std::istringstream words(bytes);
        std::string magic;
        words >> magic >> vertices >> faces;
        return bool(words);
    }
    if (ext == ".ply") {
        std::istringstream lines(bytes);
        for (std::string line; std::getline(lines, line) && line.rfind("end_header", 0) != 0;) {
            std::istringstream w(line);
            std::string key, name;
            int64_t n = 0;
            if (w >> key >> name >> n && key == "element")
                (name == "vertex" ? vertices : name == "face" ? faces : n) = n;
        }
        return true;
    }
    if (ext == ".stl") {
        vertices = -1;
        if (bytes.rfind("solid", 0) == 0 && bytes.find("facet") != std::string::npos) {
            for (size_t at = 0; (at = bytes.find("endfacet", at)) != std::string::npos; ++at)
                ++faces;
        } else {
            uint32_t n = 0;
            std::memcpy(&n, bytes.data() + 80, 4);
            faces = n;
        }
        return true;
    }
    if (ext == ".om") {
        uint32_t n[2];
        std::memcpy(n, bytes.data() + 4, 8);
        vertices = n[0];
        faces = n[1];
        return true;
    }
    return false;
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

    // Files other tools write that OpenMesh's readers refused or misread: each loads as exactly
    // the vertices and faces it states, in its own order, with no repair.
    void validDialectsLoadAsTheySay_data() {
        QTest::addColumn<QString>("name");
        QTest::addColumn<QByteArray>("content");
        const auto row = [](const char* label, const char* name, const std::string& bytes) {
            QTest::newRow(label) << name << QByteArray::fromStdString(bytes);
        };
        row("obj, UTF-8 mark, CR LF", "a.obj",
            "\xEF\xBB\xBF" +
                QByteArray::fromStdString(kSquareObj).replace("\n", "\r\n").toStdString());
        row("obj, UTF-16 LE", "b.obj", utf16(kSquareObj, false));
        row("obj, UTF-16 BE", "c.obj", utf16("# made elsewhere\r\n" + kSquareObj, true));
        row("obj, colours, relative indices, corners with vt and vn, continued line", "d.obj",
            "mtllib m.mtl\no sheet\nv 0 0 0 1 0 0\nv 2 0 0 0.5 0.5 0.5\nv +2 3 0\nv 0 3e0 -0\n"
            "vt 0 0\nvn 0 0 1\ng g1\nusemtl cloth\ns off\nf -4/1/1 -3/1/1 -2//1\nf 1/1 3 \\\n 4\n");
        row("off, counts on the header line", "e.off",
            "OFF 4 2 0\n0 0 0\n2 0 0\n2 3 0\n0 3 0\n3 0 1 2\n3 0 2 3\n");
        row("off, comments and colours", "f.off",
            "# header\nCOFF\n# counts\n4 2 5\n0 0 0 1 0 0 1\n2 0 0 1 0 0 1\n\n2 3 0 1 0 0 1\n"
            "0 3 0 1 0 0 1\n3 0 1 2 255 0 0\n3 0 2 3  # last\n");
        row("off, homogeneous", "g.off",
            "4OFF\n4 2 0\n0 0 0 2\n4 0 0 2\n4 6 0 2\n0 6 0 2\n3 0 1 2\n3 0 2 3\n");
        {
            std::string b = "OFF BINARY\n" + bytesOf<int32_t>(4, true) + bytesOf<int32_t>(2, true) +
                            bytesOf<int32_t>(0, true);
            for (const Vec3& p : kSquare)
                for (int c = 0; c < 3; ++c) b += bytesOf<float>(float(p[c]), true);
            for (const auto& f : kSquareFaces) {
                b += bytesOf<int32_t>(3, true);
                for (int64_t v : f) b += bytesOf<int32_t>(int32_t(v), true);
                b += bytesOf<int32_t>(0, true);
            }
            row("off, binary", "h.off", b);
        }
        const std::string plyFaces = "element face 2\nproperty list uchar int vertex_indices\n";
        row("ply ascii, faces first, integer coordinates", "i.ply",
            "ply\nformat ascii 1.0\ncomment faces come first\n" + plyFaces +
                "element vertex 4\nproperty int x\nproperty int y\nproperty int z\n"
                "end_header\n3 0 1 2\n3 0 2 3\n0 0 0\n2 0 0\n2 3 0\n0 3 0\n");
        for (const bool big : {false, true}) {
            // char coordinates with a normal and a colour, the faces first, a list that is not
            // the corners (texture coordinates), and an element Drapery does not read.
            std::string b = std::string("ply\r\nformat ") +
                            (big ? "binary_big_endian" : "binary_little_endian") +
                            " 1.0\r\nelement face 2\r\nproperty list uchar float texcoord\r\n"
                            "property list int uint vertex_index\r\nelement vertex 4\r\n"
                            "property char x\r\nproperty uchar y\r\nproperty short z\r\n"
                            "property float nx\r\nproperty uchar red\r\nelement edge 1\r\n"
                            "property int a\r\ncomment last\r\nend_header\r\n";
            for (const auto& f : kSquareFaces) {
                b += bytesOf<uint8_t>(2, big) + bytesOf<float>(0.5f, big) + bytesOf<float>(1, big);
                b += bytesOf<int32_t>(3, big);
                for (int64_t v : f) b += bytesOf<uint32_t>(uint32_t(v), big);
            }
            for (const Vec3& p : kSquare)
                b += bytesOf<int8_t>(int8_t(p[0]), big) + bytesOf<uint8_t>(uint8_t(p[1]), big) +
                     bytesOf<int16_t>(int16_t(p[2]), big) + bytesOf<float>(1, big) +
                     bytesOf<uint8_t>(200, big);
            b += bytesOf<int32_t>(7, big);
            row(big ? "ply binary big-endian, char coordinates, faces first"
                    : "ply binary little-endian, char coordinates, faces first",
                big ? "j.ply" : "k.ply", b);
        }
        row("stl ascii, UTF-8 mark, two solids", "l.stl",
            "\xEF\xBB\xBFsolid one\n" + squareStlAscii() + "endsolid one\nsolid two\nendsolid\n");
        {
            // A binary STL whose header starts with "solid", as several exporters write it.
            std::string b = "solid binary, really";
            b.resize(80, ' ');
            b += bytesOf<uint32_t>(2, false);
            for (const auto& f : kSquareFaces) {
                for (int k = 0; k < 3; ++k) b += bytesOf<float>(k == 2 ? 1.f : 0.f, false);
                for (int64_t v : f)
                    for (int c = 0; c < 3; ++c)
                        b += bytesOf<float>(float(kSquare[size_t(v)][c]), false);
                b += std::string(2, '\0');
            }
            row("stl binary, header starting with solid", "m.stl", b);
        }
    }
    void validDialectsLoadAsTheySay() {
        QFETCH(QString, name);
        QFETCH(QByteArray, content);
        QTemporaryDir dir;
        const std::string path = writeText(dir, qPrintable(name), content.toStdString());
        const PolygonSoup soup = readPolygonSoup(path);
        QCOMPARE(soup.points.size(), kSquare.size());
        QCOMPARE(soup.faceCount(), kSquareFaces.size());
        for (size_t i = 0; i < kSquareFaces.size(); ++i)
            QVERIFY(std::equal(kSquareFaces[i].begin(), kSquareFaces[i].end(), soup.face(i).begin(),
                               soup.face(i).end()));
        for (size_t i = 0; i < kSquare.size(); ++i)
            QVERIFY2(soup.points[i] == kSquare[i], qPrintable(QString("vertex %1").arg(i)));
        ImportReport report;
        const ClothMesh m = importMesh(path, report);
        QVERIFY2(report.repairs.empty(), report.repairs.empty() ? "" : report.repairs[0].c_str());
        QCOMPARE(m.n_vertices(), size_t(4));
        QCOMPARE(m.n_faces(), size_t(2));
    }

    // No reader returns fewer or other vertices or faces than the file states; an import that
    // changes the counts says what it repaired. Over the fuzz seeds (valid files of every
    // format and dialect) and the curtain exported in every format.
    void readersYieldWhatTheFileStates() {
        QTemporaryDir dir;
        QStringList files;
        const QDir seeds(QStringLiteral(DRAPERY_TEST_DATA "/fuzz-seeds"));
        for (const QString& f : seeds.entryList(QDir::Files)) files << seeds.filePath(f);
        const ClothMesh curtain = makeDefaultCurtain().mesh;
        for (const char* name :
             {"c.obj", "c.off", "c.om", "ca.ply", "cb.ply", "ca.stl", "cb.stl"}) {
            const QString path = dir.filePath(name);
            exportMesh(curtain, path.toStdString(), MeshExportOptions{name[1] == 'b'});
            files << path;
        }
        int checked = 0;
        for (const QString& file : files) {
            const std::string path = file.toStdString();
            int64_t vertices = 0, faces = 0;
            if (!statedCounts(path, vertices, faces)) continue;
            const PolygonSoup soup = readPolygonSoup(path);
            if (vertices >= 0) QCOMPARE(int64_t(soup.points.size()), vertices);
            QCOMPARE(int64_t(soup.faceCount()), faces);
            size_t triangles = 0;
            for (size_t i = 0; i < soup.faceCount(); ++i) triangles += soup.face(i).size() - 2;
            ImportReport report;
            const ClothMesh m = importMesh(path, report);
            if (m.n_vertices() != soup.points.size() || m.n_faces() != triangles)
                QVERIFY2(!report.repairs.empty(), qPrintable(file + ": counts changed silently"));
            ++checked;
        }
        QVERIFY2(checked >= 15, qPrintable(QString("only %1 files").arg(checked)));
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
            // A gap of 0.3% of the edge (above 1e-5 of the diagonal): not welded, but zipped as
            // an open seam (seamsWithTJunctionsAndGapsAreZipped).
            const std::string path = writeText(dir, "gap.obj", panels(0, 0.1, 3e-4) + faces(0));
            ImportReport report;
            const ClothMesh m = importMesh(path, report);
            QString all;
            for (const auto& r : report.repairs) all += QString::fromStdString(r) + "\n";
            QVERIFY2(!all.contains("welded"), qPrintable(all));
            QVERIFY2(all.contains("5 vertices joined to one across a gap"), qPrintable(all));
            QCOMPARE(int(m.n_vertices()), 45);
            QCOMPARE(components(m), 1);
        }
        {
            // A gap of 15% of the edge: beyond a zip's reach, a slit, kept.
            const std::string path = writeText(dir, "slit.obj", panels(0, 0.1, 0.015) + faces(0));
            ImportReport report;
            const ClothMesh m = importMesh(path, report);
            for (const auto& r : report.repairs)
                QVERIFY2(
                    r.find("zipped") == std::string::npos && r.find("welded") == std::string::npos,
                    r.c_str());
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

    // Panels sewn with different vertex counts on the two sides of a seam (T-junctions), or a
    // small gap between them, are zipped into one piece; layers close together are not.
    void seamsWithTJunctionsAndGapsAreZipped() {
        // A 1 × 1 panel of 8 × 8 cells beside one of 4 × 4, meeting along x = 1 (+ gap).
        auto outfit = [](double gap, double z) {
            PolygonSoup soup;
            auto grid = [&](double x0, int cells, double zz) {
                const int64_t base = int64_t(soup.points.size());
                for (int j = 0; j <= cells; ++j)
                    for (int i = 0; i <= cells; ++i)
                        soup.points.push_back(Vec3(x0 + double(i) / cells, double(j) / cells, zz));
                for (int j = 0; j < cells; ++j)
                    for (int i = 0; i < cells; ++i) {
                        const int64_t a = base + j * (cells + 1) + i;
                        soup.addFace({a, a + 1, a + cells + 2});
                        soup.addFace({a, a + cells + 2, a + cells + 1});
                    }
            };
            grid(0, 8, 0);
            grid(1 + gap, 4, z);
            return soup;
        };
        auto area = [](const ClothMesh& m) {
            double a = 0;
            for (auto f : m.faces()) a += m.calc_face_area(f);
            return a;
        };
        {
            ImportReport report;
            const ClothMesh m = buildClothMesh(outfit(0, 0), report);
            QString all;
            for (const auto& r : report.repairs) all += QString::fromStdString(r) + "\n";
            QVERIFY2(all.contains("welded 5 coincident vertices"), qPrintable(all));
            QVERIFY2(all.contains("zipped open seams: 4 vertices joined to the edge across "
                                  "(T-junctions)"),
                     qPrintable(all));
            QCOMPARE(m.n_vertices(), size_t(81 + 25 - 5));
            QCOMPARE(m.n_faces(), size_t(128 + 32 + 4));
            QCOMPARE(computeStats(m).boundaryLoops, size_t(1));
            QVERIFY(allManifold(m));
            QVERIFY(std::abs(area(m) - 2) < 1e-12);
            QCOMPARE(test::selfIntersectingPairs(m), size_t(0));
        }
        {
            // A gap of 8% of the finer side's edge: closed from both sides.
            ImportReport report;
            const ClothMesh m = buildClothMesh(outfit(0.01, 0), report);
            QString all;
            for (const auto& r : report.repairs) all += QString::fromStdString(r) + "\n";
            QVERIFY2(all.contains("zipped open seams: 4 vertices joined to the edge across "
                                  "(T-junctions) and 5 vertices joined to one across a gap "
                                  "(up to 0.01 units apart)"),
                     qPrintable(all));
            QCOMPARE(m.n_vertices(), size_t(81 + 25 - 5));
            QCOMPARE(computeStats(m).boundaryLoops, size_t(1));
            QVERIFY(allManifold(m));
            QVERIFY(std::abs(area(m) - 2.01) < 0.01);
            QCOMPARE(test::selfIntersectingPairs(m), size_t(0));
        }
        for (const auto& [gap, z] : {std::pair{0.05, 0.0}, std::pair{0.0, 0.04}}) {
            // 40% of the edge apart, side by side or as layers: left as they are.
            ImportReport report;
            const ClothMesh m = buildClothMesh(outfit(gap, z), report);
            for (const auto& r : report.repairs)
                QVERIFY2(r.find("zipped") == std::string::npos, r.c_str());
            QCOMPARE(m.n_vertices(), size_t(81 + 25));
            QCOMPARE(computeStats(m).boundaryLoops, size_t(2));
        }
        {
            // An exploded sheet: every triangle its own piece, shrunk by 2% about its centre
            // (a triangle soup written by a tool that drops the indices). Zipped into one.
            const ClothMesh grid = test::makeGrid(6, 0.1);
            PolygonSoup soup;
            for (auto f : grid.faces()) {
                Vec3 c(0, 0, 0);
                for (auto v : grid.fv_range(f)) c += grid.point(v) / 3;
                const int64_t base = int64_t(soup.points.size());
                for (auto v : grid.fv_range(f))
                    soup.points.push_back(c + 0.98 * (grid.point(v) - c));
                soup.addFace({base, base + 1, base + 2});
            }
            ImportReport report;
            const ClothMesh m = buildClothMesh(soup, report);
            QCOMPARE(m.n_vertices(), grid.n_vertices());
            QCOMPARE(m.n_faces(), grid.n_faces());
            QCOMPARE(computeStats(m).boundaryLoops, size_t(1));
            QVERIFY(allManifold(m));
            QCOMPARE(test::selfIntersectingPairs(m), size_t(0));
        }
    }

    // The glTF writer's output, read back by assimp (an independent reader): the same vertices,
    // in metres, and the same triangles; the files are well formed as the specification asks.
    void gltfExportRoundTripsThroughAssimp() {
        QTemporaryDir dir;
        const ClothMesh skirt = makeDefaultModel("skirt").mesh;
        for (const char* name : {"skirt.glb", "skirt.gltf"}) {
            for (const double metres : {1.0, 0.01}) {
                const std::string path = dir.filePath(name).toStdString();
                MeshExportOptions options;
                options.metresPerUnit = metres;
                exportMesh(skirt, path, options);
                const std::string bytes = readWholeFile(path, 1 << 26);
                if (lowerExtension(path) == ".glb") {
                    uint32_t head[5];
                    std::memcpy(head, bytes.data(), sizeof head);
                    QCOMPARE(head[0], 0x46546C67u);  // "glTF"
                    QCOMPARE(head[1], 2u);
                    QCOMPARE(size_t(head[2]), bytes.size());
                    QCOMPARE(head[4], 0x4E4F534Au);  // the JSON chunk first
                    QCOMPARE(head[3] % 4, 0u);
                } else {
                    const QJsonObject o =
                        QJsonDocument::fromJson(QByteArray::fromStdString(bytes)).object();
                    const QString uri = o["buffers"][0]["uri"].toString();
                    QVERIFY(uri.startsWith("data:application/octet-stream;base64,"));
                    const QByteArray bin =
                        QByteArray::fromBase64(uri.mid(uri.indexOf(',') + 1).toLatin1());
                    QCOMPARE(bin.size(), o["buffers"][0]["byteLength"].toInt());
                    // The position accessor's bounds are the mesh's box, in metres.
                    const MeshStats stats = computeStats(skirt);
                    for (int k = 0; k < 3; ++k) {
                        QCOMPARE(float(o["accessors"][0]["min"][k].toDouble()),
                                 float(stats.bboxMin[k] * metres));
                        QCOMPARE(float(o["accessors"][0]["max"][k].toDouble()),
                                 float(stats.bboxMax[k] * metres));
                    }
                }
                ImportReport report;
                const ClothMesh back = importMesh(path, report);
                QCOMPARE(back.n_vertices(), skirt.n_vertices());
                QCOMPARE(back.n_faces(), skirt.n_faces());
                // Vertices matched by position (float precision), then every triangle found.
                std::map<std::array<float, 3>, VertexHandle> at;
                for (auto v : back.vertices())
                    at[{float(back.point(v)[0]), float(back.point(v)[1]),
                        float(back.point(v)[2])}] = v;
                QCOMPARE(at.size(), back.n_vertices());
                auto twin = [&](VertexHandle v) {
                    const Vec3 p = skirt.point(v) * metres;
                    const auto it = at.find({float(p[0]), float(p[1]), float(p[2])});
                    return it == at.end() ? VertexHandle() : it->second;
                };
                size_t found = 0;
                for (auto f : skirt.faces()) {
                    std::vector<VertexHandle> c;
                    for (auto v : skirt.fv_range(f)) c.push_back(twin(v));
                    if (c[0].is_valid() && c[1].is_valid() && c[2].is_valid() &&
                        back.find_halfedge(c[0], c[1]).is_valid() &&
                        back.find_halfedge(c[1], c[2]).is_valid() &&
                        back.find_halfedge(c[2], c[0]).is_valid())
                        ++found;
                }
                QCOMPARE(found, skirt.n_faces());
            }
        }
    }

    // A COLLADA file from a Z-up tool in centimetres: two panels sewn along a seam and a closed
    // body. assimp turns COLLADA to Y up and metres itself; the panels are the cloth, welded
    // along the seam, and the box becomes a body.
    void colladaSceneRolesSeamsAndFrame() {
        QTemporaryDir dir;
        // A 100 cm square sheet lying in z = 0 (Z up: a floor sheet), cut along x = 50.
        const ClothMesh grid = test::makeGrid(10, 10.0);  // 10 × 10 cells of 10 cm
        test::ScenePiece left{"left panel", {}, {}, {0, 0, 80}},
            right{"right panel", {}, {}, {0, 0, 80}};
        for (auto& piece : {&left, &right}) {
            const bool isLeft = piece == &left;
            std::map<int, uint32_t> index;
            for (auto f : grid.faces()) {
                Vec3 centre(0, 0, 0);
                for (auto v : grid.fv_range(f)) centre += grid.point(v) / 3;
                if ((centre[0] < 50) != isLeft) continue;
                std::array<uint32_t, 3> t{};
                int k = 0;
                for (auto v : grid.fv_range(f)) {
                    if (!index.count(v.idx())) {
                        index[v.idx()] = uint32_t(piece->points.size());
                        piece->points.push_back(grid.point(v));
                    }
                    t[size_t(k++)] = index[v.idx()];
                }
                piece->triangles.push_back(t);
            }
        }
        const std::string path = dir.filePath("outfit.dae").toStdString();
        test::writeFile(
            path,
            test::colladaFile({left, right, test::boxPiece("avatar", {20, 20, 0}, {80, 80, 60})},
                              "Z_UP", 0.01));
        const Scene scene = readScene(path);
        QCOMPARE(scene.format, std::string("COLLADA"));
        QCOMPARE(scene.meshes.size(), size_t(3));
        QCOMPARE(scene.meshes[0].name, std::string("left panel"));
        QCOMPARE(scene.meshes[2].name, std::string("avatar"));
        QVERIFY(!scene.meshes[0].closed && !scene.meshes[1].closed && scene.meshes[2].closed);
        QVERIFY(guessRoles(scene) ==
                (std::vector<MeshRole>{MeshRole::Cloth, MeshRole::Cloth, MeshRole::Body}));

        ImportReport report;
        std::string units;
        const ProjectData data = importAsProject(path, report, units);
        // The seam's 11 vertices are shared again: the sheet is whole.
        QCOMPARE(data.mesh.n_vertices(), grid.n_vertices());
        QCOMPARE(data.mesh.n_faces(), grid.n_faces());
        QCOMPARE(computeStats(data.mesh).boundaryLoops, size_t(1));
        QCOMPARE(data.state.colliders.size(), size_t(1));
        QCOMPARE(data.state.colliders[0].name, std::string("avatar"));
        QCOMPARE(data.state.colliders[0].points.size(), size_t(8));
        QVERIFY2(!report.notes.empty() &&
                     report.notes[0].find("'avatar' as a body") != std::string::npos,
                 report.notes.empty() ? "no note" : report.notes[0].c_str());
        // Metres, Y up: the sheet lies flat at 0.8 m, above the 0.6 m avatar.
        const MeshStats stats = computeStats(data.mesh);
        QVERIFY(std::abs(stats.bboxMin[1] - 0.8) < 1e-6 && std::abs(stats.bboxMax[1] - 0.8) < 1e-6);
        QVERIFY(std::abs(stats.bboxMax[0] - stats.bboxMin[0] - 1.0) < 1e-6);
        double top = -1e9;
        for (const Vec3& p : data.state.colliders[0].points) top = std::max(top, p[1]);
        QVERIFY(std::abs(top - 0.6) < 1e-6);
        QCOMPARE(data.state.cloth.metresPerUnit, 1.0);

        // The roles are the user's to change: the avatar as cloth too, or left out.
        ImportReport again;
        const ProjectData none = sceneAsProject(
            scene, {MeshRole::Cloth, MeshRole::Ignore, MeshRole::Ignore}, path, again, units);
        QVERIFY(none.state.colliders.empty());
        QVERIFY(none.mesh.n_faces() < grid.n_faces());
        QVERIFY_THROWS_EXCEPTION(
            InvalidInputError,
            sceneAsProject(scene, {MeshRole::Body, MeshRole::Ignore, MeshRole::Body}, path, again,
                           units));
    }

    // FBX states its axes and unit in its global settings; assimp passes them on unapplied.
    void fbxStatesItsAxesAndUnit() {
        QTemporaryDir dir;
        test::ScenePiece panel{"panel",
                               {{0, 0, 0}, {100, 0, 0}, {100, 0, 150}, {0, 0, 150}},
                               {{0, 1, 2}, {0, 2, 3}},
                               {10, 0, 0}};
        const std::string path = dir.filePath("zup.fbx").toStdString();
        test::writeFile(path, test::fbxFile({panel}, 2, 1, 1.0));  // Z up, centimetres
        const Scene scene = readScene(path);
        QCOMPARE(scene.format, std::string("FBX"));
        QCOMPARE(scene.up, std::string("+z"));
        QCOMPARE(scene.metresPerUnit, 0.01);
        QCOMPARE(scene.meshes.size(), size_t(1));
        QCOMPARE(scene.meshes[0].name, std::string("panel"));

        ImportReport report;
        std::string units;
        // Turned from the axis the file states: the panel's 150 cm height is along +Y.
        const ProjectData turned = importAsProject(path, report, units);
        MeshStats s = computeStats(turned.mesh);
        QVERIFY2(std::abs(s.bboxMax[1] - 150) < 1e-9 && std::abs(s.bboxMin[1]) < 1e-9,
                 qPrintable(QString("y %1..%2").arg(s.bboxMin[1]).arg(s.bboxMax[1])));
        QVERIFY(std::abs(s.bboxMin[0] - 10) < 1e-9);  // the node's translation applied
        QCOMPARE(turned.state.importedUp, std::string("+z"));
        QCOMPARE(turned.state.cloth.metresPerUnit, 0.01);
        QVERIFY2(units.find("the FBX file says so") != std::string::npos, units.c_str());
        // An explicit axis wins.
        const ProjectData asIs = importAsProject(path, report, units, {}, UpAxis{});
        s = computeStats(asIs.mesh);
        QVERIFY(std::abs(s.bboxMax[2] - 150) < 1e-9);

        // Y up in metres (UnitScaleFactor 100 cm per unit), as Blender writes.
        test::writeFile(path, test::fbxFile({panel}, 1, 1, 100.0));
        const Scene yUp = readScene(path);
        QCOMPARE(yUp.up, std::string("+y"));
        QCOMPARE(yUp.metresPerUnit, 1.0);
    }

    // glTF: several meshes with their node translations; the open one is the cloth.
    void gltfSceneOfSeveralMeshes() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("scene.gltf").toStdString();
        test::writeFile(
            path, test::gltfFile({test::pieceOf(test::makeGrid(4, 0.1), "dress", {0, 1, 0}),
                                  test::boxPiece("body", {0.1, 0.1, -0.2}, {0.3, 0.9, 0.2})}));
        const Scene scene = readScene(path);
        QCOMPARE(scene.format, std::string("glTF 2.0"));
        QCOMPARE(scene.up, std::string("+y"));
        QCOMPARE(scene.metresPerUnit, 1.0);
        QCOMPARE(scene.meshes.size(), size_t(2));
        QCOMPARE(scene.meshes[0].name, std::string("dress"));
        QCOMPARE(scene.meshes[0].soup.faceCount(), size_t(32));
        ImportReport report;
        std::string units;
        const ProjectData data = importAsProject(path, report, units);
        QCOMPARE(data.mesh.n_faces(), size_t(32));
        const MeshStats s = computeStats(data.mesh);
        QVERIFY(std::abs(s.bboxMin[1] - 1.0) < 1e-6);  // translated by its node
        QCOMPARE(data.state.colliders.size(), size_t(1));
        QCOMPARE(data.state.colliders[0].faces.size(), size_t(12));
    }

    // The reader's stream is checked before anything is built: every truncation, every lying
    // count and index is refused with the file named.
    void sceneStreamIsCheckedElementByElement() {
        auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
        auto f64 = [](double v) { return std::string(reinterpret_cast<const char*>(&v), 8); };
        auto str = [&](const std::string& t) { return u32(uint32_t(t.size())) + t; };
        auto stream = [&](uint32_t meshes, uint32_t vertices, uint32_t index,
                          const std::string& tail) {
            std::string s =
                std::string("DRSCENE1") + str("glTF 2.0") + str("+y") + f64(1) + u32(meshes);
            for (uint32_t m = 0; m < 1; ++m) {
                s += str("piece") + u32(vertices) + u32(1) + std::string(1, '\0');
                for (uint32_t i = 0; i < 3 * 3; ++i) s += f64(double(i));
                s += u32(0) + u32(1) + u32(index);
            }
            return s + tail;
        };
        const Scene ok = parseSceneStream(stream(1, 3, 2, "END!"), "f.glb");
        QCOMPARE(ok.meshes.size(), size_t(1));
        QCOMPARE(ok.meshes[0].soup.faceCount(), size_t(1));
        QVERIFY(!ok.meshes[0].closed);
        const std::string good = stream(1, 3, 2, "END!");
        for (size_t cut = 0; cut < good.size(); ++cut)
            QVERIFY_THROWS_EXCEPTION(FileFormatError,
                                     parseSceneStream(good.substr(0, cut), "f.glb"));
        const std::string lies[] = {
            stream(1, 3, 3, "END!"),           // an index past the vertices
            stream(1, 2000000000, 2, "END!"),  // more vertices than bytes
            stream(700000000, 3, 2, "END!"),   // more meshes than bytes
            stream(1, 3, 2, "END!x"),          // bytes after the end
            stream(1, 3, 2, "DONE"),           // no end mark
            "DRSCENE2" + good.substr(8),       // another stream
        };
        for (const std::string& bytes : lies) {
            try {
                parseSceneStream(bytes, "f.glb");
                QFAIL("a lying stream was read");
            } catch (const FileFormatError& e) {
                QVERIFY2(std::string(e.what()).find("f.glb") != std::string::npos, e.what());
            }
        }
    }

    // Whatever ends the reader becomes a message: a crash, a refusal, garbage, no reader at all.
    void sceneReaderFailuresAreMessages() {
        QTemporaryDir dir;
        const std::string scene = dir.filePath("some.glb").toStdString();
        test::writeFile(scene, "glTF and more");
        auto script = [&](const char* name, const std::string& body) {
            const QString path = dir.filePath(name);
            test::writeFile(path.toStdString(), "#!/bin/sh\n" + body + "\n");
            QFile::setPermissions(path, QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
            return path.toStdString();
        };
        struct Case {
            std::string reader;
            std::string says;
        };
        const Case cases[] = {
            {script("crash.sh", "kill -SEGV $$"), "crashed on it (a segmentation fault)"},
            {script("refuse.sh",
                    "echo 'progress 0.5' >&2; echo 'error the buffer is upside down' >&2; exit 2"),
             "some.glb: the buffer is upside down"},
            {script("garbage.sh", "echo 'hello, this is not what Drapery asked for'"),
             "not a scene stream"},
            {script("status.sh", "exit 7"), "ended with status 7"},
        };
        for (const Case& c : cases) {
            qputenv("DRAPERY_SCENE_READER", QByteArray::fromStdString(c.reader));
            try {
                readScene(scene);
                QFAIL("a failed reader's output was taken");
            } catch (const FileFormatError& e) {
                QVERIFY2(std::string(e.what()).find(c.says) != std::string::npos, e.what());
            }
        }
        qputenv("DRAPERY_SCENE_READER",
                QByteArray::fromStdString(dir.filePath("none").toStdString()));
        try {
            readScene(scene);
            QFAIL("a missing reader was not noticed");
        } catch (const FileFormatError&) {
            QFAIL("a missing reader is not the file's fault");
        } catch (const DraperyError& e) {
            QVERIFY2(std::string(e.what()).find("scene reader") != std::string::npos, e.what());
        }
        // Cancelling stops the reader.
        qputenv("DRAPERY_SCENE_READER", QByteArray::fromStdString(script("slow.sh", "sleep 30")));
        QElapsedTimer clock;
        clock.start();
        QVERIFY_THROWS_EXCEPTION(OperationCancelled,
                                 readScene(scene, [](double) { return false; }));
        QVERIFY2(clock.elapsed() < 20000, "the reader was left running");
        qunsetenv("DRAPERY_SCENE_READER");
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
