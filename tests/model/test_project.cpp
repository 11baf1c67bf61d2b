// Project files: save -> load equality, corrupt and future files refused, the document untouched.

#include <zip.h>

#include <QDir>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QSignalSpy>
#include <QSysInfo>
#include <QTemporaryDir>
#include <QTest>
#include <QtConcurrent/QtConcurrentRun>
#include <filesystem>

#include "autosave.h"
#include "default_project.h"
#include "document.h"
#include "document_command.h"
#include "errors.h"
#include "folds/fold_builder.h"
#include "io/atomic_file.h"
#include "io/mesh_binary.h"
#include "io/picture_layers.h"
#include "io/project_io.h"
#include "test_meshes.h"

using namespace drapery;

namespace drapery {
// A minimal edit for tests at the model level (the command library sits above this one).
class SetPositionsCommandForTest : public DocumentCommand {
public:
    SetPositionsCommandForTest(Document* doc, std::vector<Vec3> after)
        : DocumentCommand(doc, "move"),
          m_before(positions(doc->mesh())),
          m_after(std::move(after)) {}
    void undo() override {
        setPositions(mesh(), m_before);
        notify(Document::Geometry);
    }
    void redo() override {
        setPositions(mesh(), m_after);
        notify(Document::Geometry);
    }

private:
    std::vector<Vec3> m_before, m_after;
};
}  // namespace drapery

namespace {

ProjectState richState() {
    ProjectState s;
    s.cloth.k = 1234.5;
    s.cloth.stretchRate = 1.05;
    s.cloth.compressionLimit = 0.8;
    s.cloth.windStrength = 3;
    s.cloth.windDirection = Vec3(0, 0, 1);
    s.cloth.metresPerUnit = 0.001;
    Collider sphere;
    sphere.name = "Ball";
    sphere.a = Vec3(1, 2, 3);
    sphere.radius = 0.25;
    Collider body;
    body.type = ColliderType::Mesh;
    body.name = "Body";
    body.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
    body.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    s.colliders = {sphere, body};
    Fold f;
    f.id = 4;
    f.convex = false;
    f.height = 0.02;
    f.width = 0.05;
    f.profile.preset = "round";
    f.profile.controls = {{0.9, 0.2}, {0.5, 0.8}};
    f.stroke = {Vec3(0.1, 0.2, 0.3), Vec3(0.4, 0.5, 0.6)};
    s.folds = {f};
    s.camera.valid = true;
    s.camera.position = Vec3(0, 1, 4);
    s.camera.focalPoint = Vec3(0, 1, 0);
    s.bookmarks = {{"front", s.camera}};
    s.render.style = RenderStyle::Toon;
    s.render.lightAzimuth = -20;
    s.render.wireframe = true;
    s.render.castShadows = false;
    s.render.toonBands = 6;
    s.render.toonSoftness = 0.35;
    s.render.foldLines = false;
    // A PNG header of 640 × 480 pixels is all the reader checks of the overlay.
    std::string png("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\x02\x80\0\0\x01\xe0", 24);
    s.overlay.image = std::make_shared<const std::vector<uint8_t>>(png.begin(), png.end());
    s.overlay.name = "scan.png";
    s.overlay.placement = {0.1, -0.2, 1.5, 0.35};
    s.overlay.visible = false;
    return s;
}

// Rewrites one entry of a project archive (for corrupting files in tests).
std::string replaceEntry(const std::string& archive, const char* name, const std::string& data) {
    zip_error_t err;
    zip_error_init(&err);
    std::string copy = archive;
    zip_source_t* src = zip_source_buffer_create(nullptr, 0, 0, &err);
    zip_source_keep(src);
    zip_source_begin_write(src);
    zip_source_write(src, copy.data(), copy.size());
    zip_source_commit_write(src);
    zip_t* za = zip_open_from_source(src, 0, &err);
    zip_source_t* entry = zip_source_buffer(za, data.data(), data.size(), 0);
    zip_file_add(za, name, entry, ZIP_FL_OVERWRITE);
    zip_close(za);
    zip_source_open(src);
    zip_source_seek(src, 0, SEEK_END);
    std::string out(size_t(zip_source_tell(src)), '\0');
    zip_source_seek(src, 0, SEEK_SET);
    zip_source_read(src, out.data(), out.size());
    zip_source_close(src);
    zip_source_free(src);
    return out;
}

// The archive with one byte of a stored (uncompressed) entry's data changed, in place: the
// entry's CRC no longer matches.
std::string flipStoredByte(std::string zip, const std::string& entry, size_t at) {
    const std::string signature("PK\x03\x04", 4);
    auto u16 = [&](size_t o) { return size_t(uint8_t(zip[o])) | size_t(uint8_t(zip[o + 1])) << 8; };
    for (size_t p = zip.find(signature); p != std::string::npos; p = zip.find(signature, p + 4)) {
        const size_t nameLength = u16(p + 26), extraLength = u16(p + 28);
        if (zip.compare(p + 30, nameLength, entry) != 0) continue;
        zip[p + 30 + nameLength + extraLength + at] ^= 0x20;
        return zip;
    }
    return {};
}

// Every plain occurrence of `from` (entry names in the local headers and the central directory;
// the deflated entries hide theirs) replaced by `to`, of the same length.
std::string renameEntries(std::string zip, const std::string& from, const std::string& to) {
    for (size_t p = zip.find(from); p != std::string::npos; p = zip.find(from, p + 1))
        zip.replace(p, from.size(), to);
    return zip;
}

std::string manifestWith(const std::function<void(QJsonObject&)>& edit) {
    const ProjectData d = makeDefaultProject("curtain");
    const std::string bytes = encodeProject(d.mesh, richState());
    // Re-encode the manifest through JSON so the edit is applied to the real written form.
    QJsonObject m;
    {
        zip_error_t err;
        zip_source_t* src = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &err);
        zip_t* za = zip_open_from_source(src, ZIP_RDONLY, &err);
        zip_stat_t st;
        zip_stat(za, "manifest.json", 0, &st);
        std::string json(size_t(st.size), '\0');
        zip_file_t* f = zip_fopen(za, "manifest.json", 0);
        zip_fread(f, json.data(), st.size);
        zip_fclose(f);
        zip_discard(za);
        m = QJsonDocument::fromJson(QByteArray::fromStdString(json)).object();
    }
    edit(m);
    return replaceEntry(bytes, "manifest.json", QJsonDocument(m).toJson().toStdString());
}

}  // namespace

class TestProject : public QObject {
    Q_OBJECT
private slots:
    // The layer split stacks back to the picture it was solved from, pixel by pixel: coverage
    // edges, light brighter than the flat colour, shadows, occlusion, lines, and two lines
    // crossing in one pixel.
    void pictureLayersStackExactly() {
        LayerRenders r;
        r.width = 9;
        r.height = 1;
        const auto px = [](std::initializer_list<int> v) {
            Picture out;
            for (int x : v) out.push_back(uint8_t(x));
            return out;
        };
        // Pixel by pixel: background only; cloth fully covered, dimmer than its colour; fully
        // covered and lit above its colour; half covered; shadowed; occluded; under a dark line;
        // under a dark and a red line that overlap; under a translucent body (coverage 0.6).
        r.background = px({230, 230, 228, 255, 230, 230, 228, 255, 230, 230, 228, 255,
                           230, 230, 228, 255, 230, 230, 228, 255, 230, 230, 228, 255,
                           230, 230, 228, 255, 230, 230, 228, 255, 140, 150, 160, 255});
        r.coverage = px({0,   0,   0,   255, 255, 255, 255, 255, 255, 255, 255, 255,
                         128, 128, 128, 255, 255, 255, 255, 255, 255, 255, 255, 255,
                         255, 255, 255, 255, 255, 255, 255, 255, 153, 153, 153, 255});
        r.colour = px({230, 230, 228, 255, 200, 205, 220, 255, 200, 205, 220, 255,
                       215, 218, 224, 255, 200, 205, 220, 255, 200, 205, 220, 255,
                       200, 205, 220, 255, 200, 205, 220, 255, 176, 183, 196, 255});
        r.light = px({230, 230, 228, 255, 150, 154, 165, 255, 220, 226, 242, 255,
                      190, 192, 196, 255, 150, 154, 165, 255, 150, 154, 165, 255,
                      150, 154, 165, 255, 150, 154, 165, 255, 146, 152, 160, 255});
        r.shadow = px({230, 230, 228, 255, 150, 154, 165, 255, 220, 226, 242, 255,
                       190, 192, 196, 255, 90,  92,  99,  255, 150, 154, 165, 255,
                       150, 154, 165, 255, 150, 154, 165, 255, 146, 152, 160, 255});
        r.occlusion = px({230, 230, 228, 255, 150, 154, 165, 255, 220, 226, 242, 255,
                          190, 192, 196, 255, 90,  92,  99,  255, 120, 123, 132, 255,
                          150, 154, 165, 255, 150, 154, 165, 255, 146, 152, 160, 255});
        r.full = px({230, 230, 228, 255, 152, 156, 167, 255, 235, 240, 250, 255,
                     191, 193, 197, 255, 90,  92,  99,  255, 120, 123, 132, 255,
                     150, 154, 165, 255, 150, 154, 165, 255, 146, 152, 160, 255});
        // Dark lines (30), then red lines (210, 30, 30): pixel 6 half dark; pixel 7 a sample
        // mix the single-colour model cannot give (the red took the dark line's samples).
        Picture dark = r.full, red;
        for (int c = 0; c < 3; ++c) dark[24 + c] = uint8_t((150 + 30) / 2 + (c ? 2 : 0));
        for (int c = 0; c < 3; ++c) dark[28 + c] = 30;
        red = dark;
        red[28] = 120, red[29] = 30, red[30] = 30;
        r.lines.push_back({"Silhouettes", {30, 30, 30}, dark});
        r.lines.push_back({"Sketched convex folds", {210, 30, 30}, red});
        r.linesShown = true;
        const Picture want = stackedPicture(r);
        QCOMPARE(want, red);
        const auto layers = splitIntoLayers(std::move(r));
        QCOMPARE(layers.size(), size_t(8));
        QCOMPARE(layers[2].mode, BlendMode::Multiply);
        QCOMPARE(layers[5].mode, BlendMode::Add);
        const auto stacked = compositeLayers(layers, 9, 1);
        for (size_t i = 0; i < stacked.size(); ++i)
            if (i % 4 != 3)
                QVERIFY2(
                    std::abs(int(stacked[i]) - int(want[i])) <= 1,
                    qPrintable(
                        QString("channel %1: %2, want %3").arg(i).arg(stacked[i]).arg(want[i])));
        // Over the bare background every layer above it is transparent.
        for (size_t l = 1; l < layers.size(); ++l) QCOMPARE(int(layers[l].rgba[3]), 0);
        // What each layer holds: the flat colour whole where covered, half where half covered;
        // the shading darkens; the brighter light is a highlight; the shadow and occlusion
        // layers act only where they should.
        QCOMPARE(int(layers[1].rgba[4 + 3]), 255);
        QCOMPARE(int(layers[1].rgba[12 + 3]), 128);
        QVERIFY(layers[2].rgba[4] < 200 && layers[2].rgba[4 + 3] == 255);
        QVERIFY(layers[5].rgba[8] > 10);
        QCOMPARE(int(layers[3].rgba[4 + 3]), 0);
        QVERIFY(layers[3].rgba[16 + 3] == 255 && layers[3].rgba[16] < 170);
        QCOMPARE(int(layers[4].rgba[16 + 3]), 0);
        QVERIFY(layers[4].rgba[20 + 3] == 255 && layers[4].rgba[20] < 220);
        // The dark line at half strength, in its colour.
        QVERIFY(std::abs(int(layers[6].rgba[24 + 3]) - 128) <= 3);
        QVERIFY(std::abs(int(layers[6].rgba[24]) - 30) <= 3);
        // Sizes are checked.
        LayerRenders bad;
        bad.width = 2;
        bad.height = 2;
        QVERIFY_THROWS_EXCEPTION(InvalidInputError, splitIntoLayers(std::move(bad)));
    }

    void saveLoadEquality() {
        QTemporaryDir dir;
        ClothMesh mesh = test::makeGrid(8, 0.05);
        mesh.setPinned(VertexHandle(0), true);
        mesh.setFold(VertexHandle(10), 4);
        mesh.point(VertexHandle(11))[2] = 0.0123456789012345678;
        const ProjectState state = richState();
        const std::string path = dir.filePath("p.drapery").toStdString();
        saveProject(path, mesh, state, "\x89PNG fake");
        const ProjectData back = loadProject(path);
        QVERIFY(bitIdentical(takeSnapshot(back.mesh), takeSnapshot(mesh)));
        QVERIFY(back.state == state);
    }

    void savesWriteThroughSymbolicLinks() {
        // A save to a link writes the link's target, as editors do: the link stays a link, and
        // the backup sits beside the file it backs up.
        QTemporaryDir dir;
        QVERIFY(QDir(dir.path()).mkdir("real"));
        const std::string real = dir.filePath("real/p.drapery").toStdString();
        const std::string link = dir.filePath("link.drapery").toStdString();
        const ClothMesh first = test::makeGrid(4, 0.05), second = test::makeGrid(6, 0.05);
        saveProject(real, first, ProjectState{}, "");
        std::filesystem::create_symlink("real/p.drapery", link);  // relative, as ln -s makes
        saveProject(link, second, ProjectState{}, "");
        QVERIFY(std::filesystem::is_symlink(link));
        QCOMPARE(loadProject(real).mesh.n_vertices(), second.n_vertices());
        QCOMPARE(loadProject(real + "~").mesh.n_vertices(), first.n_vertices());
        QVERIFY(!std::filesystem::exists(link + "~"));
        // A dangling link names the file to create; a loop of links is refused by name.
        const std::string dangling = dir.filePath("new.drapery").toStdString();
        std::filesystem::create_symlink("real/made.drapery", dangling);
        saveProject(dangling, first, ProjectState{}, "");
        QVERIFY(std::filesystem::is_symlink(dangling));
        QCOMPARE(loadProject(dir.filePath("real/made.drapery").toStdString()).mesh.n_vertices(),
                 first.n_vertices());
        const std::string loop = dir.filePath("loop.drapery").toStdString();
        std::filesystem::create_symlink("loop.drapery", loop);
        try {
            saveProject(loop, first, ProjectState{}, "");
            QFAIL("a loop of links was written");
        } catch (const FileWriteError& e) {
            QVERIFY2(std::string(e.what()).find("symbolic links") != std::string::npos, e.what());
        }
    }

    void editableFoldsSurviveReopen() {
        ClothMesh mesh = test::makeGrid(20, 0.05);
        ProjectState state;
        FoldParams p;
        p.height = 0.04;
        p.profile = profilePreset("round", 3);
        std::vector<Vec3> stroke;
        for (int i = 0; i < 20; ++i) stroke.push_back(Vec3(0.1 + 0.04 * i, 0.52, 0));
        buildFold(mesh, state.folds, stroke, p, 1);
        QVERIFY(state.folds[0].editable());
        const std::string bytes = encodeProject(mesh, state);
        const ProjectData back = decodeProject(bytes, "x");
        QVERIFY(back.state == state);
        QVERIFY(bitIdentical(takeSnapshot(back.mesh), takeSnapshot(mesh)));
        // Still editable: the record places the fold exactly where it is, and removal works.
        auto pos = positions(back.mesh);
        placeFold(back.state.folds[0], pos);
        const auto now = positions(back.mesh);
        QVERIFY(std::memcmp(pos.data(), now.data(), pos.size() * sizeof(Vec3)) == 0);
        ClothMesh m2 = back.mesh;
        auto folds = back.state.folds;
        removeFold(m2, folds, 1);
        for (auto v : m2.vertices()) QCOMPARE(m2.point(v)[2], 0.0);  // the sheet is flat again

        // A record that points outside the mesh is refused with its path.
        ProjectState broken = state;
        broken.folds[0].chain[0] = 100000;
        try {
            decodeProject(encodeProject(mesh, broken), "x");
            QFAIL("a fold record outside the mesh was accepted");
        } catch (const FileFormatError& e) {
            QVERIFY2(QString(e.what()).contains("folds[0].record"), e.what());
        }
    }

    void autosaveAndRecovery() {
        QTemporaryDir dir;
        Document doc;
        doc.reset(test::makeGrid(6, 0.1), ProjectState{}, "/work/cloth.drapery");
        Autosaver a(&doc, dir.path());
        Autosaver b(&doc, dir.path());  // a second editor: its own session
        QVERIFY(a.path() != b.path());
        QVERIFY(a.saveNow());
        QVERIFY(!QFileInfo::exists(a.path()));  // nothing unsaved, nothing written
        ClothMesh moved = doc.mesh();
        moved.point(VertexHandle(3))[2] = 0.25;
        doc.undoStack()->push(new SetPositionsCommandForTest(&doc, positions(moved)));
        QVERIFY(a.saveNow());
        QVERIFY(QFileInfo::exists(a.path()));
        const ProjectData saved = loadProject(a.path().toStdString());
        QVERIFY(bitIdentical(takeSnapshot(saved.mesh), takeSnapshot(doc.mesh())));
        QCOMPARE(Autosaver::originalPath(a.path()), QString("/work/cloth.drapery"));
        // In the background: what is written is the document when the write was handed out,
        // even if editing goes on meanwhile; a second request while one is pending gets none.
        {
            ClothMesh again = doc.mesh();
            again.point(VertexHandle(4))[2] = 0.5;
            doc.undoStack()->push(new SetPositionsCommandForTest(&doc, positions(again)));
            const MeshSnapshot atStart = takeSnapshot(doc.mesh());
            const std::function<QString()> write = a.backgroundWrite();
            QVERIFY(write);
            const bool second = bool(a.backgroundWrite());
            again.point(VertexHandle(5))[2] = 0.75;
            doc.undoStack()->push(new SetPositionsCommandForTest(&doc, positions(again)));
            QFuture<QString> running = QtConcurrent::run(write);
            running.waitForFinished();
            QCOMPARE(running.result(), QString());
            QVERIFY(!second);
            QVERIFY(a.backgroundWrite());  // the next one may go once it ran
            const ProjectData bg = loadProject(a.path().toStdString());
            QVERIFY(bitIdentical(takeSnapshot(bg.mesh), atStart));
            QVERIFY(!bitIdentical(takeSnapshot(bg.mesh), takeSnapshot(doc.mesh())));
            doc.undoStack()->undo();
            doc.undoStack()->undo();
            QVERIFY(a.saveNow());
        }
        // Live sessions are not orphans.
        QVERIFY(Autosaver::orphaned(dir.path()).isEmpty());
        // A session whose editor died: its lock names a process that no longer runs.
        QProcess child;
        child.start("sleep", {"0.1"});
        QVERIFY(child.waitForStarted());
        const qint64 deadPid = child.processId();
        QVERIFY(child.waitForFinished());
        const QString dead = dir.filePath("session-dead.drapery");
        QVERIFY(QFile::copy(a.path(), dead));
        {
            QFile lock(dir.filePath("session-dead.lock"));
            QVERIFY(lock.open(QIODevice::WriteOnly));
            lock.write(QByteArray::number(deadPid) + "\n" +
                       QCoreApplication::applicationName().toUtf8() + "\n" +
                       QSysInfo::machineHostName().toUtf8() + "\n");
        }
        // One that died with nothing unsaved left only its lock (they piled up, one a session).
        const QString lone = dir.filePath("session-lone.lock");
        QVERIFY(QFile::copy(dir.filePath("session-dead.lock"), lone));
        const QStringList orphans = Autosaver::orphaned(dir.path());
        QVERIFY(!QFileInfo::exists(lone));
        QCOMPARE(orphans.size(), 1);
        QCOMPARE(QFileInfo(orphans.first()).fileName(), QString("session-dead.drapery"));
        Autosaver::remove(orphans.first());
        QVERIFY(!QFileInfo::exists(dead));
        // Discarding (a normal quit or a save) removes the session's file.
        a.discard();
        QVERIFY(!QFileInfo::exists(a.path()));
        // Back at the saved state, the next autosave removes a stale one.
        QVERIFY(b.saveNow());
        QVERIFY(QFileInfo::exists(b.path()));
        doc.undoStack()->undo();
        QVERIFY(b.saveNow());
        QVERIFY(!QFileInfo::exists(b.path()));
    }

    void meshEncodingRejectsCorruption() {
        const std::string good = encodeMesh(takeSnapshot(test::makeGrid(3)));
        QVERIFY(bitIdentical(decodeMesh(good, "m"), takeSnapshot(test::makeGrid(3))));
        for (size_t cut : {size_t(0), size_t(7), size_t(31), good.size() / 2, good.size() - 1})
            QVERIFY_THROWS_EXCEPTION(FileFormatError, decodeMesh(good.substr(0, cut), "m"));
        std::string future = good;
        future[8] = 9;
        try {
            decodeMesh(future, "m");
            QFAIL("future version accepted");
        } catch (const FileFormatError& e) {
            QVERIFY(QString(e.what()).contains("newer"));
        }
        std::string badIndex = good;
        const uint32_t huge = 0x7fffffff;
        std::memcpy(badIndex.data() + badIndex.size() - 4, &huge, 4);
        QVERIFY_THROWS_EXCEPTION(FileFormatError, decodeMesh(badIndex, "m"));
        std::string nan = good;
        const double qnan = std::nan("");
        std::memcpy(nan.data() + 32, &qnan, 8);
        QVERIFY_THROWS_EXCEPTION(FileFormatError, decodeMesh(nan, "m"));
    }

    void refusesBadProjects_data() {
        QTest::addColumn<QByteArray>("bytes");
        QTest::addColumn<QString>("expected");
        const ProjectData d = makeDefaultProject("curtain");
        const std::string good = encodeProject(d.mesh, richState());
        auto qb = [](const std::string& s) { return QByteArray::fromStdString(s); };
        QTest::newRow("empty") << QByteArray() << "empty";
        QTest::newRow("garbage") << QByteArray("PK\x03\x04 not really a zip") << "zip";
        QTest::newRow("truncated half") << qb(good.substr(0, good.size() / 2)) << "";
        QTest::newRow("truncated end") << qb(good.substr(0, good.size() - 10)) << "";
        QTest::newRow("bad json") << qb(replaceEntry(good, "manifest.json", "{ not json"))
                                  << "JSON";
        QTest::newRow("future") << qb(manifestWith([](QJsonObject& m) { m["version"] = 99; }))
                                << "newer";
        QTest::newRow("wrong format")
            << qb(manifestWith([](QJsonObject& m) { m["format"] = "x"; })) << "not describe";
        QTest::newRow("mistyped k") << qb(manifestWith([](QJsonObject& m) {
            QJsonObject c = m["cloth"].toObject();
            c["k"] = "stiff";
            m["cloth"] = c;
        })) << "cloth.k";
        QTest::newRow("zero unit") << qb(manifestWith([](QJsonObject& m) {
            QJsonObject c = m["cloth"].toObject();
            c["metresPerUnit"] = 0;
            m["cloth"] = c;
        })) << "cloth.metresPerUnit";
        QTest::newRow("no mesh entry")
            << qb(manifestWith([](QJsonObject& m) { m["mesh"] = "missing.dmsh"; }))
            << "missing.dmsh";
        QTest::newRow("corrupt mesh")
            << qb(replaceEntry(good, "mesh.dmsh", "DRAPMSH1garbage")) << "mesh";
        QTest::newRow("bad style") << qb(manifestWith([](QJsonObject& m) {
            QJsonObject r = m["render"].toObject();
            r["style"] = 5;
            m["render"] = r;
        })) << "render.style";
        QTest::newRow("overlay not an image")
            << qb(replaceEntry(good, "overlay.image", "GIF89a")) << "sketch overlay";
        QTest::newRow("overlay 0x0")
            << qb(replaceEntry(
                   good, "overlay.image",
                   std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16) + std::string(8, '\0')))
            << "empty (0";
        QTest::newRow("overlay opacity") << qb(manifestWith([](QJsonObject& m) {
            QJsonObject o = m["overlay"].toObject();
            o["opacity"] = 7;
            m["overlay"] = o;
        })) << "overlay.opacity";
        // Issue 28: a changed byte in an entry was never noticed (reading exactly an entry's
        // size does not reach libzip's CRC check): a stored one (the overlay image), and a
        // deflated one (the mesh: it loaded with a vertex moved).
        // (The overlay's byte 20 is in its height: the header check alone passed 640 × 8672.)
        QTest::newRow("overlay byte changed")
            << qb(flipStoredByte(good, "overlay.image", 20)) << "'overlay.image' is damaged";
        QTest::newRow("mesh byte changed")
            << qb(flipStoredByte(good, "mesh.dmsh", 300)) << "mesh.dmsh";
        // Zip bombs: entries that would inflate to far more than their kind can be, refused
        // before inflating.
        QTest::newRow("manifest bomb")
            << qb(replaceEntry(good, "manifest.json", std::string(size_t(70) << 20, ' ') + "{}"))
            << "'manifest.json' would inflate to 73400322 bytes, but a manifest is at most 64 MB";
        // A mesh's size follows from its header's counts: 40 MB after a header of the
        // curtain's counts, and a header that claims more than the entry holds.
        const std::string meshHeader =
            encodeMesh(takeSnapshot(d.mesh)).substr(0, kEncodedMeshHeader);
        const uint64_t meshSize = encodedMeshSize(meshHeader, "m");
        QTest::newRow("mesh bomb")
            << qb(replaceEntry(good, "mesh.dmsh", meshHeader + std::string(size_t(40) << 20, '\0')))
            << QString(
                   "'mesh.dmsh' would inflate to %1 bytes, but its header's counts need "
                   "exactly %2")
                   .arg((40 << 20) + kEncodedMeshHeader)
                   .arg(meshSize);
        std::string claims = meshHeader;
        const uint64_t many = uint64_t(1) << 27;
        std::memcpy(claims.data() + 16, &many, 8);
        QTest::newRow("mesh header claims more")
            << qb(replaceEntry(good, "mesh.dmsh", claims + std::string(1000, '\0')))
            << QString(
                   "'mesh.dmsh' would inflate to %1 bytes, but its header's counts need "
                   "exactly %2")
                   .arg(1000 + kEncodedMeshHeader)
                   .arg(encodedMeshSize(claims, "m"));
        // An overlay that inflates to 40 MB of zeros from a few kilobytes: refused by its ratio
        // before inflating (it loaded before: its header is a real PNG's).
        QTest::newRow("overlay bomb")
            << qb(replaceEntry(
                   good, "overlay.image",
                   std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x10\0\0\0\x10", 24) +
                       std::string(size_t(40) << 20, '\0')))
            << "'overlay.image' would inflate";
        QTest::newRow("two entries of one name")
            << qb(renameEntries(good, "overlay.image", "manifest.json"))
            << "two entries of one name";
        // Issue 28: an unknown preset loaded, and two folds with one id showed as two list
        // entries that one Delete Fold removed together.
        QTest::newRow("unknown fold preset") << qb(manifestWith([](QJsonObject& m) {
            QJsonArray folds = m["folds"].toArray();
            QJsonObject f = folds[0].toObject();
            f["preset"] = "zigzag";
            folds[0] = f;
            m["folds"] = folds;
        })) << "folds[0].preset' must be triangle, round, slim or custom, not 'zigzag'";
        QTest::newRow("duplicate fold id") << qb(manifestWith([](QJsonObject& m) {
            QJsonArray folds = m["folds"].toArray();
            folds.append(folds[0]);
            m["folds"] = folds;
        })) << "folds[1].id' repeats the id";
        QTest::newRow("overlay entry missing") << qb(manifestWith([](QJsonObject& m) {
            QJsonObject o = m["overlay"].toObject();
            o["image"] = "elsewhere.png";
            m["overlay"] = o;
        })) << "elsewhere.png";
    }
    void refusesBadProjects() {
        QFETCH(QByteArray, bytes);
        QFETCH(QString, expected);
        QTemporaryDir dir;
        const QString path = dir.filePath("bad.drapery");
        atomicWriteFile(path.toStdString(), bytes.toStdString());
        Document doc;
        const ProjectData d = makeDefaultProject("skirt");
        doc.reset(d.mesh, d.state, "/somewhere/else.drapery");
        const MeshSnapshot before = takeSnapshot(doc.mesh());
        QSignalSpy spy(&doc, &Document::changed);
        try {
            doc.open(path);
            QFAIL("a bad project was accepted");
        } catch (const FileFormatError& e) {
            QVERIFY2(QString(e.what()).contains(expected), e.what());
        }
        QVERIFY(bitIdentical(takeSnapshot(doc.mesh()), before));
        QCOMPARE(doc.filePath(), QString("/somewhere/else.drapery"));
        QCOMPARE(spy.count(), 0);
    }

    void extraEntriesAreIgnored() {
        const std::string bytes = manifestWith([](QJsonObject& m) { m["futureThing"] = 1; });
        const ProjectData back = decodeProject(bytes, "x");
        QVERIFY(back.state == richState());
    }

    // A project written before the unit was stored is in metres.
    void projectsWithoutAUnitAreInMetres() {
        const ProjectData d = makeDefaultProject("curtain");
        const std::string bytes = manifestWith([](QJsonObject& m) {
            QJsonObject c = m["cloth"].toObject();
            QVERIFY(c.contains("metresPerUnit"));
            c.remove("metresPerUnit");
            m["cloth"] = c;
        });
        const ProjectData back = decodeProject(bytes, "old.drapery");
        QCOMPARE(back.state.cloth.metresPerUnit, 1.0);
        QCOMPARE(back.state.cloth.k, richState().cloth.k);
    }

    // An imported mesh's unit is guessed from its size: the curtain as metres, centimetres and
    // millimetres; the user is told which.
    void importGuessesTheMeshUnit_data() {
        QTest::addColumn<double>("scale");
        QTest::addColumn<double>("metres");
        QTest::addColumn<QString>("name");
        QTest::newRow("m") << 1.0 << 1.0 << "metres";
        QTest::newRow("cm") << 100.0 << 0.01 << "centimetres";
        QTest::newRow("mm") << 1000.0 << 0.001 << "millimetres";
    }
    void importGuessesTheMeshUnit() {
        QFETCH(double, scale);
        QFETCH(double, metres);
        QFETCH(QString, name);
        QTemporaryDir dir;
        ClothMesh mesh = makeDefaultProject("skirt").mesh;
        for (auto v : mesh.vertices()) mesh.set_point(v, mesh.point(v) * scale);
        const std::string path = dir.filePath("garment.obj").toStdString();
        exportMesh(mesh, path);
        Document doc;
        const auto report = doc.open(QString::fromStdString(path));
        QCOMPARE(doc.state().cloth.metresPerUnit, metres);
        QVERIFY2(QString::fromStdString(report.units).contains(name), report.units.c_str());
        QVERIFY(!doc.isModified());
        QCOMPARE(doc.undoStack()->count(), 0);
    }

    void documentSaveOpenCleanState() {
        QTemporaryDir dir;
        Document doc;
        const ProjectData d = makeDefaultProject("curtain");
        doc.reset(d.mesh, d.state, QString());
        QVERIFY(!doc.isModified());
        QCOMPARE(doc.displayName(), QString("Untitled"));
        const QString path = dir.filePath("c.drapery");
        doc.save(path);
        QCOMPARE(doc.filePath(), path);
        QCOMPARE(doc.displayName(), QString("c.drapery"));
        Document other;
        other.open(path);
        QVERIFY(bitIdentical(takeSnapshot(other.mesh()), takeSnapshot(doc.mesh())));
        QVERIFY(other.state() == doc.state());
    }
};

QTEST_GUILESS_MAIN(TestProject)
#include "test_project.moc"
