// The hostile-input corpus (tests/data/malformed, written by its make_corpus.py): every mesh,
// project and image in it is refused with a message that names the problem, or loaded with the
// repairs listed; a refusal leaves the open document exactly as it was; memory stays bounded.
// (How long each file takes is a benchmark figure, BM_MalformedCorpus, not an assertion.)

#include <sys/resource.h>

#include <QDir>
#include <QFileInfo>
#include <QSignalSpy>
#include <QTest>

#include "default_project.h"
#include "document.h"
#include "errors.h"
#include "sketch/sketch_image.h"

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
