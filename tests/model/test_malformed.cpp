// The hostile-input corpus (tests/data/malformed, written by its make_corpus.py): every mesh,
// project and image in it is refused with a message that names the problem, or loaded with the
// repairs listed; a refusal leaves the open document exactly as it was; memory stays bounded.
// (How long each file takes is a benchmark figure, BM_MalformedCorpus, not an assertion.)

#include <sys/resource.h>

#include <QDir>
#include <QFileInfo>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>
#include <random>

#include "default_project.h"
#include "document.h"
#include "errors.h"
#include "io/atomic_file.h"
#include "io/mesh_io.h"
#include "scene_files.h"
#include "sketch/sketch_image.h"
#include "test_meshes.h"

using namespace drapery;

namespace {

// Files a careful reader may load, listing what it repaired (the name says what is wrong).
// (obj_fuzz_split_corner.obj loaded once, its face "f 1 1 0" dropped as degenerate; a vertex
// index 0 is no OBJ index, so it is refused now, as obj_index_zero.obj is.)
const char* kRepairable[] = {"obj_duplicate_faces.obj", "obj_non_manifold_fan.obj"};

double peakMegabytes() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss / 1024.0;
}

}  // namespace

class TestMalformed : public QObject {
    Q_OBJECT
private slots:
    // assimp on mutated glTF, FBX and COLLADA files, through the whole import (the reader's
    // process, its stream, the repairs): each either opens as a complete mesh or is refused with
    // the file named; a crash of assimp is one such refusal. Fixed seed: repeatable.
    void mutatedScenesAreOpenedOrRefused() {
        QTemporaryDir dir;
        const ClothMesh grid = test::makeGrid(6, 0.1);
        const std::vector<test::ScenePiece> pieces{
            test::pieceOf(grid, "panel"), test::boxPiece("body", {0, 0, -1}, {1, 1, -0.5})};
        const std::string glb = dir.filePath("base.glb").toStdString();
        exportMesh(grid, glb);
        const std::vector<std::pair<std::string, std::string>> bases{
            {".glb", readWholeFile(glb, 1 << 20)},
            {".gltf", test::gltfFile(pieces)},
            {".fbx", test::fbxFile(pieces, 2, 1, 1.0)},
            {".dae", test::colladaFile(pieces, "Z_UP", 0.01)}};
        std::mt19937 rng(27);
        int opened = 0, refused = 0;
        for (const auto& [ext, base] : bases) {
            for (int round = 0; round < 30; ++round) {
                std::string bytes = base;
                switch (rng() % 3) {
                    case 0:  // a few bytes changed
                        for (int k = 0, n = 1 + int(rng() % 8); k < n; ++k)
                            bytes[rng() % bytes.size()] = char(rng());
                        break;
                    case 1:  // cut short
                        bytes.resize(rng() % bytes.size());
                        break;
                    default: {  // a stretch repeated
                        const size_t at = rng() % bytes.size();
                        const size_t n = std::min<size_t>(1 + rng() % 64, bytes.size() - at);
                        bytes.insert(at, bytes.substr(at, n));
                    }
                }
                const QString path =
                    dir.filePath(QString("mutant%1%2").arg(round).arg(ext.c_str()));
                test::writeFile(path.toStdString(), bytes);
                Document doc;
                try {
                    doc.open(path);
                    QVERIFY(doc.mesh().n_faces() > 0);
                    for (auto v : doc.mesh().vertices())
                        for (int k = 0; k < 3; ++k) QVERIFY(std::isfinite(doc.mesh().point(v)[k]));
                    ++opened;
                } catch (const FileFormatError& e) {
                    QVERIFY2(std::string(e.what()).find(QFileInfo(path).fileName().toStdString()) !=
                                 std::string::npos,
                             e.what());
                    ++refused;
                }
            }
        }
        // Both outcomes occur: the mutations are neither all harmless nor all fatal.
        QVERIFY2(opened > 0 && refused > 0,
                 qPrintable(QString("%1 opened, %2 refused").arg(opened).arg(refused)));
    }

    void corpusIsRefusedOrRepaired_data() {
        QTest::addColumn<QString>("path");
        const QDir dir(QStringLiteral(DRAPERY_TEST_DATA "/malformed"));
        const QStringList files = dir.entryList(QDir::Files, QDir::Name);
        int count = 0;
        for (const QString& f : files) {
            if (f.endsWith(".py")) continue;
            QTest::newRow(qPrintable(f)) << dir.filePath(f);
            ++count;
        }
        QVERIFY2(count >= 60, qPrintable(QString("only %1 files in the corpus").arg(count)));
    }

    void corpusIsRefusedOrRepaired() {
        QFETCH(QString, path);
        const QString name = QFileInfo(path).fileName();
        const QString ext = QFileInfo(path).suffix().toLower();
        const bool image = ext == "png" || ext == "jpg" || ext == "bmp" || ext == "webp";
        bool repairable = false;
        for (const char* r : kRepairable) repairable = repairable || name == r;

        if (image) {
            try {
                loadSketchImage(path.toStdString());
                QFAIL("a hostile image was decoded");
            } catch (const FileFormatError& e) {
                QVERIFY2(std::string(e.what()).size() > 20, e.what());
            }
            return;
        }
        Document doc;
        const ProjectData start = makeDefaultProject("curtain");
        doc.reset(start.mesh, start.state, "/somewhere/kept.drapery");
        const MeshSnapshot before = takeSnapshot(doc.mesh());
        const ProjectState stateBefore = doc.state();
        QSignalSpy changed(&doc, &Document::changed);
        const double memoryBefore = peakMegabytes();
        try {
            const auto repairs = doc.open(path).repairs;
            QVERIFY2(repairable, "a hostile file was accepted");
            QVERIFY2(!repairs.empty(), "loaded without saying what was repaired");
            QVERIFY(doc.mesh().n_faces() > 0);
        } catch (const FileFormatError& e) {
            QVERIFY2(!repairable, e.what());
            const std::string what = e.what();
            // The message names the file and says more than "error".
            QVERIFY2(what.find(name.toStdString()) != std::string::npos &&
                         what.size() > size_t(name.size()) + 12,
                     e.what());
            QVERIFY(bitIdentical(takeSnapshot(doc.mesh()), before));
            QVERIFY(doc.state() == stateBefore);
            QCOMPARE(doc.filePath(), QString("/somewhere/kept.drapery"));
            QCOMPARE(changed.count(), 0);
        }
        // Headers that claim 10^9 elements must not be believed.
        QVERIFY2(
            peakMegabytes() - memoryBefore < 1024,
            qPrintable(QString("peak memory grew by %1 MB").arg(peakMegabytes() - memoryBefore)));
    }
};

QTEST_GUILESS_MAIN(TestMalformed)
#include "test_malformed.moc"
