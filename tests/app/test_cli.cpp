// drapery-cli: verbs, JSON, exit statuses, and no partial outputs.

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QTest>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "cli.h"
#include "cloth_param_table.h"
#include "default_models.h"
#include "default_project.h"
#include "io/mesh_io.h"
#include "io/project_io.h"
#include "mesh/mesh_stats.h"
#include "scene_files.h"
#include "sketch_drawing.h"

using namespace drapery;

namespace {

struct Run {
    int status;
    std::string out, err;
};

Run cli(std::vector<std::string> args) {
    args.insert(args.begin(), "drapery-cli");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    std::ostringstream out, err;
    auto* oldOut = std::cout.rdbuf(out.rdbuf());
    auto* oldErr = std::cerr.rdbuf(err.rdbuf());
    std::fflush(stdout);
    const int status = runCli(int(argv.size()), argv.data());
    std::cout.rdbuf(oldOut);
    std::cerr.rdbuf(oldErr);
    return {status, out.str(), err.str()};
}

// Writes text to a file in dir and returns its path.
std::string writeText(const QTemporaryDir& dir, const char* name, const std::string& text) {
    const std::string path = dir.filePath(name).toStdString();
    std::ofstream(path) << text;
    return path;
}

QJsonObject json(const std::string& s) {
    return QJsonDocument::fromJson(QByteArray::fromStdString(s)).object();
}

}  // namespace

class TestCli : public QObject {
    Q_OBJECT
private slots:
    void simulationFlagsFollowTheParameterTable() {
        // Every flag of the parameter table takes its closed limits and refuses a value beyond
        // them with the table's words (usage error, exit 2), on a two-triangle sheet.
        QTemporaryDir dir;
        const std::string sheet =
            writeText(dir, "sheet.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n");
        const std::string out = dir.filePath("out.obj").toStdString();
        int refused = 0;
        for (const ClothParamSpec& spec : clothParamTable()) {
            if (!spec.flag) continue;
            const double span = spec.max - spec.min;
            for (const double beyond : {spec.min - 0.01 * span, spec.max + 0.01 * span}) {
                const Run r = cli({"simulate", sheet, "-o", out, "--steps", "1", spec.flag,
                                   QString::number(beyond, 'g', 12).toStdString()});
                QCOMPARE(r.status, 2);
                QVERIFY2(r.err.find(spec.refusal()) != std::string::npos, r.err.c_str());
                ++refused;
            }
            if (std::string_view(spec.flag) == "--steps") continue;  // 1e7 frames is a long run
            for (const auto& [limit, open] :
                 {std::pair{spec.min, spec.minOpen}, std::pair{spec.max, spec.maxOpen}}) {
                if (open) continue;
                const Run r = cli({"simulate", sheet, "-o", out, "--steps", "1", spec.flag,
                                   QString::number(limit, 'g', 12).toStdString()});
                QVERIFY2(r.status == 0, (std::string(spec.flag) + ": " + r.err).c_str());
            }
        }
        QCOMPARE(refused, 18);  // nine flags, both sides
        // --self-collision takes on or off, and says so.
        const Run self =
            cli({"simulate", sheet, "-o", out, "--steps", "1", "--self-collision", "maybe"});
        QCOMPARE(self.status, 2);
        QVERIFY2(self.err.find("--self-collision must be on or off") != std::string::npos,
                 self.err.c_str());
        const Run off = cli(
            {"simulate", sheet, "-o", out, "--steps", "1", "--self-collision", "off", "--json"});
        QCOMPARE(off.status, 0);
        QVERIFY2(off.out.find("\"selfCollision\": false") != std::string::npos, off.out.c_str());
        // The wind's speed (--wind x,y,z) is checked against the same table.
        const Run wind = cli({"simulate", sheet, "-o", out, "--steps", "1", "--wind", "0,0,150"});
        QCOMPARE(wind.status, 2);
        QVERIFY(wind.err.find(clothParam("windStrength").refusal()) != std::string::npos);
    }

    void killedSavesLeaveAValidFile() {
        // kill -9 at random moments of a save: the target is always absent, the old project or the
        // new one, complete (atomic replace); never a partial file.
        QTemporaryDir dir;
        const std::string big = dir.filePath("big.drapery").toStdString();
        QCOMPARE(cli({"remesh", "default:skirt", "--target-faces", "60000", "-o", big}).status, 0);
        const QString out = dir.filePath("out.drapery");
        // How long one whole run takes here, so the kills fall across all of it.
        QElapsedTimer clock;
        clock.start();
        QCOMPARE(QProcess::execute(QStringLiteral(DRAPERY_CLI_PATH),
                                   {"convert", QString::fromStdString(big), "-o",
                                    dir.filePath("timing.drapery")}),
                 0);
        // A loaded machine (CI beside other jobs) makes later runs slower than the timed one, and
        // then every kill could land before the first save completes: a run that is killed
        // stretches the range of delays, one that finishes sets it to at least its own time.
        int runtime = std::max(50, int(clock.elapsed()));
        std::mt19937 rng(3);
        int killed = 0, loaded = 0;
        bool hadBackup = false;
        for (int i = 0; i < 24 || (i < 96 && (killed < 5 || loaded < 5)); ++i) {
            QProcess p;
            QElapsedTimer run;
            run.start();
            p.start(QStringLiteral(DRAPERY_CLI_PATH),
                    {"convert", QString::fromStdString(big), "-o", out});
            QVERIFY(p.waitForStarted());
            const int delay = int(rng() % unsigned(runtime * 13 / 10));
            if (!p.waitForFinished(delay)) {
                p.kill();  // SIGKILL
                p.waitForFinished();
                ++killed;
                runtime = std::max(runtime, delay + delay / 4);
            } else {
                runtime = std::max(runtime, int(run.elapsed()));
            }
            if (QFileInfo::exists(out)) {
                const ProjectData back = loadProject(out.toStdString());  // throws if partial
                QVERIFY(back.mesh.n_faces() > 50000);
                ++loaded;
            }
            // Once a backup exists, one exists at every instant (the old one is replaced by a
            // rename, never removed first).
            const QString backup = out + "~";
            QVERIFY(!hadBackup || QFileInfo::exists(backup));
            if (QFileInfo::exists(backup)) {
                QVERIFY(loadProject(backup.toStdString()).mesh.n_faces() > 50000);
                hadBackup = true;
            }
        }
        QVERIFY(hadBackup);
        QVERIFY2(killed >= 5 && loaded >= 5,
                 qPrintable(QString("%1 killed, %2 loaded").arg(killed).arg(loaded)));

        // Killed at each marked stage of a save (the crash hook dies like kill -9 does): the
        // target is the old project or the new one; the next save sweeps up what the dead one left.
        auto strays = [&] {
            return QDir(dir.path())
                .entryList({".out.drapery.*"}, QDir::Files | QDir::Hidden)
                .size();
        };
        for (const char* stage :
             {"opened", "half-written", "written", "backup-linked", "renamed"}) {
            QProcess p;
            QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
            env.insert("DRAPERY_SAVE_CRASH_AT", stage);
            p.setProcessEnvironment(env);
            p.start(QStringLiteral(DRAPERY_CLI_PATH),
                    {"convert", QString::fromStdString(big), "-o", out});
            QVERIFY(p.waitForFinished(60000));
            QCOMPARE(p.exitCode(), 137);
            QVERIFY(loadProject(out.toStdString()).mesh.n_faces() > 50000);
            QVERIFY(loadProject((out + "~").toStdString()).mesh.n_faces() > 50000);
            // A stage before the rename leaves its own temporary file (the earlier ones are gone).
            QCOMPARE(strays(), std::strcmp(stage, "renamed") == 0 ? 0 : 1);
            if (std::strcmp(stage, "written") == 0) {
                QCOMPARE(QProcess::execute(QStringLiteral(DRAPERY_CLI_PATH),
                                           {"convert", QString::fromStdString(big), "-o", out}),
                         0);
                QCOMPARE(strays(), 0);
            }
        }
    }

    void renderSvgWithoutADisplay() {
        // The fold lines as SVG need no OpenGL: this test runs without a display.
        QTemporaryDir dir;
        const std::string stroke = dir.filePath("s.json").toStdString();
        std::ofstream(stroke)
            << R"({"points": [[-0.2, 0.75, 0.33], [0.0, 0.73, 0.36], [0.2, 0.75, 0.33]]})";
        const std::string folded = dir.filePath("f.drapery").toStdString();
        QCOMPARE(cli({"fold", "default", "-o", folded, "--stroke", stroke}).status, 0);
        const std::string svg = dir.filePath("lines.svg").toStdString();
        const Run r = cli({"render", folded, "-o", svg, "--size", "600x500", "--view", "front"});
        QVERIFY2(r.status == 0, r.err.c_str());
        std::ifstream in(svg);
        const std::string text((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
        QVERIFY(text.find("<svg") != std::string::npos &&
                text.find("width=\"600\"") != std::string::npos);
        const size_t convex = text.find("id=\"convex-folds\""), next = text.find("</g>", convex);
        QVERIFY(convex != std::string::npos);
        QVERIFY2(text.find("<polyline", convex) < next, "no convex fold line");
        QVERIFY(text.find("<polyline", text.find("id=\"silhouettes\"")) <
                text.find("id=\"borders\""));
    }

    void importSketch() {
        // A drawing over the front view at the image's size: three folds, polarity from the ink,
        // the image kept in the project as the overlay.
        QTemporaryDir dir;
        const CameraState camera = fitCamera(makeDefaultSkirt().mesh);
        const int w = 1000, h = 750;
        test::ClothDrawing drawing = test::strokesOverCloth(makeDefaultSkirt().mesh, camera, w, h);
        cv::Mat img = test::drawLines(w, h, drawing.lines);
        test::degrade(img, drawing.lines, {1.0, 6, 10, 0.35, 35, 0}, 4);
        const std::string page = dir.filePath("page.jpg").toStdString();
        QVERIFY(cv::imwrite(page, img));
        const std::string out = dir.filePath("out.drapery").toStdString();
        const Run r = cli(
            {"import-sketch", "default", "--image", page, "--view", "front", "-o", out, "--json"});
        QVERIFY2(r.status == 0, r.err.c_str());
        const QJsonObject o = json(r.out);
        QCOMPARE(o["strokes"].toArray().size(), 3);
        QCOMPARE(o["folds"].toArray().size(), 3);
        QCOMPARE(o["problems"].toArray().size(), 0);
        int concave = 0;
        for (const auto& f : o["folds"].toArray())
            concave += f.toObject()["convex"].toBool() ? 0 : 1;
        QCOMPARE(concave, 1);
        const ProjectData back = loadProject(out);
        QCOMPARE(back.state.folds.size(), size_t(3));
        QVERIFY(!back.state.overlay.empty());
        QCOMPARE(back.state.overlay.name, std::string("page.jpg"));
        QCOMPARE(back.state.overlay.image->size(),
                 size_t(QFileInfo(QString::fromStdString(page)).size()));

        // --strokes-only: the strokes in image pixels, no mesh needed.
        const Run s = cli({"import-sketch", "--image", page, "--strokes-only"});
        QVERIFY2(s.status == 0, s.err.c_str());
        const QJsonArray strokes = json(s.out)["strokes"].toArray();
        QCOMPARE(strokes.size(), 3);
        QCOMPARE(json(s.out)["image"].toObject()["width"].toInt(), w);
        QVERIFY(strokes[0].toObject()["points"].toArray().size() >= 2);

        // Refusals leave no output.
        const std::string none = dir.filePath("none.drapery").toStdString();
        const std::string text = dir.filePath("notes.png").toStdString();
        std::ofstream(text) << "not an image";
        const Run bad = cli({"import-sketch", "default", "--image", text, "-o", none});
        QCOMPARE(bad.status, 3);
        QVERIFY2(bad.err.find("not an image") != std::string::npos, bad.err.c_str());
        const std::string blank = dir.filePath("blank.png").toStdString();
        QVERIFY(cv::imwrite(blank, cv::Mat(300, 400, CV_8UC3, cv::Scalar::all(250))));
        const Run empty = cli({"import-sketch", "default", "--image", blank, "-o", none});
        QCOMPARE(empty.status, 3);
        QVERIFY2(empty.err.find("no strokes found") != std::string::npos, empty.err.c_str());
        QVERIFY(!QFileInfo::exists(QString::fromStdString(none)));
        QCOMPARE(cli({"import-sketch", "default", "-o", none}).status, 2);  // no --image
    }

    void infoJsonOnDefault() {
        const Run r = cli({"info", "default", "--json"});
        QCOMPARE(r.status, 0);
        const QJsonObject o = json(r.out);
        QVERIFY(o["vertices"].toInt() > 5000);
        QCOMPARE(o["boundaryLoops"].toInt(), 2);
        QCOMPARE(o["pins"].toInt(), 120);
        QCOMPARE(o["nonManifoldVertices"].toInt(), 0);
        QCOMPARE(o["colliders"].toInt(), 3);
        QVERIFY(o["meanEdgeLength"].toDouble() > 0);
        QCOMPARE(json(cli({"info", "default:curtain", "--json"}).out)["boundaryLoops"].toInt(), 1);
    }

    void upAxisTurnsAnImportedMesh() {
        // A skirt exported Z up (as many tools write garments) comes back Y up with --up +z,
        // the axis recorded in the project; a bad axis, or --up on a project, is a usage error.
        QTemporaryDir dir;
        const ClothMesh skirt = makeDefaultSkirt().mesh;
        ClothMesh lying = skirt;
        turnMesh(lying, Axis::X, 1);  // +Y to +Z
        const std::string obj = dir.filePath("zup.obj").toStdString();
        exportMesh(lying, obj);
        const std::string proj = dir.filePath("back.drapery").toStdString();
        const Run r = cli({"convert", obj, "--up", "+z", "-o", proj});
        QVERIFY2(r.status == 0, r.err.c_str());
        const ProjectData back = loadProject(proj);
        QCOMPARE(back.state.importedUp, std::string("+z"));
        const MeshStats a = computeStats(skirt), b = computeStats(back.mesh);
        // (within the OBJ writer's rounding)
        QVERIFY((a.bboxMin - b.bboxMin).norm() < 1e-6 && (a.bboxMax - b.bboxMax).norm() < 1e-6);
        const Run bad = cli({"info", obj, "--up", "w"});
        QCOMPARE(bad.status, 2);
        QVERIFY2(
            bad.err.find("--up must be +x, -x, +y, -y, +z or -z (got 'w')") != std::string::npos,
            bad.err.c_str());
        QCOMPARE(cli({"info", proj, "--up", "z"}).status, 2);
        // Every verb that reads a mesh takes it.
        const std::string remeshed = dir.filePath("r.drapery").toStdString();
        const Run remesh =
            cli({"remesh", obj, "--up", "+z", "--target-faces", "3000", "-o", remeshed});
        QVERIFY2(remesh.status == 0, remesh.err.c_str());
        QCOMPARE(loadProject(remeshed).state.importedUp, std::string("+z"));
    }

    void sceneFilesInAndOut() {
        // A COLLADA outfit (two panels, a closed avatar) becomes a project with the panels as
        // the cloth and the avatar as a body; the project goes out as glTF; an FBX stating Z up
        // is turned without --up, and --up overrides what it states.
        QTemporaryDir dir;
        const std::string dae = dir.filePath("outfit.dae").toStdString();
        const test::ScenePiece panel{"panel",
                                     {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                                     {{0, 1, 2}, {0, 2, 3}},
                                     {0, 0, 0}};
        test::ScenePiece other = panel;
        other.name = "other panel";
        other.offset = {1, 0, 0};
        test::writeFile(
            dae, test::colladaFile(
                     {panel, other, test::boxPiece("avatar", {0.2, 0.2, -1}, {1.8, 0.8, -0.1})},
                     "Y_UP", 1));
        const std::string proj = dir.filePath("outfit.drapery").toStdString();
        const Run in = cli({"convert", dae, "-o", proj});
        QVERIFY2(in.status == 0, in.err.c_str());
        QVERIFY2(in.err.find("3 meshes: 'panel' and 'other panel' merged into the cloth, "
                             "'avatar' as a body") != std::string::npos,
                 in.err.c_str());
        const ProjectData data = loadProject(proj);
        QCOMPARE(data.mesh.n_vertices(), size_t(6));  // welded along the shared edge
        QCOMPARE(data.state.colliders.size(), size_t(1));

        const std::string glb = dir.filePath("outfit.glb").toStdString();
        QVERIFY2(cli({"convert", proj, "-o", glb}).status == 0, "export to glTF");
        const Run info = cli({"info", glb, "--json"});
        QVERIFY2(info.status == 0, info.err.c_str());
        QCOMPARE(json(info.out)["faces"].toInt(), 4);

        const std::string fbx = dir.filePath("zup.fbx").toStdString();
        test::writeFile(fbx, test::fbxFile({panel}, 2, 1, 100));
        const Run turned = cli({"convert", fbx, "-o", proj});
        QVERIFY2(turned.status == 0, turned.err.c_str());
        QVERIFY2(turned.err.find("turned from +z up to +Y") != std::string::npos,
                 turned.err.c_str());
        QCOMPARE(loadProject(proj).state.importedUp, std::string("+z"));
        QVERIFY2(cli({"convert", fbx, "--up", "+y", "-o", proj}).status == 0, "--up +y");
        QCOMPARE(loadProject(proj).state.importedUp, std::string("+y"));

        const Run refused =
            cli({"info", std::string(DRAPERY_TEST_DATA) + "/malformed/glb_truncated.glb"});
        QCOMPARE(refused.status, 3);
        QVERIFY2(refused.err.find("glb_truncated.glb: the binary glTF header states 648 bytes, but "
                                  "the file holds 150") != std::string::npos,
                 refused.err.c_str());
    }

    void aDamagedProjectNamesItsBackup() {
        // The second save keeps the first as c.drapery~; with c.drapery cut short, the CLI
        // names the backup and opens it as INPUT.
        QTemporaryDir dir;
        const std::string proj = dir.filePath("c.drapery").toStdString();
        QCOMPARE(cli({"convert", "default:curtain", "-o", proj}).status, 0);
        QCOMPARE(cli({"convert", "default:skirt", "-o", proj}).status, 0);
        QVERIFY(QFile::resize(QString::fromStdString(proj),
                              QFileInfo(QString::fromStdString(proj)).size() / 2));
        const Run bad = cli({"info", proj});
        QCOMPARE(bad.status, 3);
        QVERIFY2(bad.err.find("its backup " + proj + "~ holds the version saved before") !=
                     std::string::npos,
                 bad.err.c_str());
        const Run backup = cli({"info", proj + "~", "--json"});
        QVERIFY2(backup.status == 0, backup.err.c_str());
        QCOMPARE(json(backup.out)["boundaryLoops"].toInt(), 1);  // the curtain
    }

    void convertChain() {
        QTemporaryDir dir;
        const std::string obj = dir.filePath("c.obj").toStdString();
        const std::string proj = dir.filePath("c.drapery").toStdString();
        const std::string stl = dir.filePath("c.stl").toStdString();
        QCOMPARE(cli({"convert", "default:curtain", "-o", obj}).status, 0);
        QCOMPARE(cli({"convert", obj, "-o", proj}).status, 0);
        QCOMPARE(cli({"convert", proj, "-o", stl, "--ascii"}).status, 0);
        const QJsonObject a = json(cli({"info", "default:curtain", "--json"}).out);
        const QJsonObject b = json(cli({"info", stl, "--json"}).out);
        QCOMPARE(b["vertices"].toInt(), a["vertices"].toInt());
        QCOMPARE(b["faces"].toInt(), a["faces"].toInt());
        std::ifstream in(stl);
        std::string first;
        in >> first;
        QCOMPARE(first, std::string("solid"));
    }

    void usageAndInvalidInput() {
        QTemporaryDir dir;
        QCOMPARE(cli({}).status, 2);
        QCOMPARE(cli({"frobnicate", "default"}).status, 2);
        QCOMPARE(cli({"info", "default", "--bogus"}).status, 2);
        QCOMPARE(cli({"convert", "default"}).status, 2);  // no -o
        const std::string bad = dir.filePath("bad.obj").toStdString();
        std::ofstream(bad) << "v 0 0 0\nf 1 2 3\n";
        const std::string out = dir.filePath("out.ply").toStdString();
        const Run r = cli({"convert", bad, "-o", out});
        QCOMPARE(r.status, 3);
        QVERIFY2(QString::fromStdString(r.err).contains("refers to vertex"), r.err.c_str());
        QVERIFY(!QFile::exists(QString::fromStdString(out)));
        QCOMPARE(cli({"convert", "default", "-o", dir.filePath("x.fbx").toStdString()}).status, 3);
        QCOMPARE(cli({"info", "default:tablecloth"}).status, 3);
    }

    void remeshAndSmooth() {
        QTemporaryDir dir;
        const std::string out = dir.filePath("r.drapery").toStdString();
        const Run r =
            cli({"remesh", "default:curtain", "-o", out, "--edge-length", "0.03", "--json"});
        QCOMPARE(r.status, 0);
        const QJsonObject o = json(r.out);
        QCOMPARE(o["targetEdgeLength"].toDouble(), 0.03);
        QVERIFY(o["shareInRange"].toDouble() > 0.9);
        QVERIFY(o["hausdorff"].toDouble() < 0.2 * 0.03);
        QVERIFY(o["shareMinAngleAbove20"].toDouble() > 0.99);
        QCOMPARE(qint64(loadProject(out).mesh.n_faces()), qint64(o["faces"].toInt()));
        QCOMPARE(loadProject(out).state.colliders.size(), size_t(2));  // the project survives
        const Run s = cli({"smooth", out, "-o", dir.filePath("s.obj").toStdString(), "--iterations",
                           "3", "--json"});
        QCOMPARE(s.status, 0);
        QVERIFY(json(s.out)["hausdorff"].toDouble() < 1e-3);
        // Curvature-adapted: the face count asked for, and the skirt's shape kept closer than
        // by one length (the same comparison in test_geometry, measured here by the CLI's JSON).
        double hausdorff[2];
        for (const bool adaptive : {false, true}) {
            std::vector<std::string> args{"remesh",         "default:skirt", "-o",    out,
                                          "--target-faces", "4000",          "--json"};
            if (adaptive) args.push_back("--adaptive");
            const Run a = cli(args);
            QCOMPARE(a.status, 0);
            QVERIFY(std::abs(json(a.out)["faces"].toInt() / 4000.0 - 1) <= 0.03);
            hausdorff[adaptive] = json(a.out)["hausdorff"].toDouble();
        }
        QVERIFY2(hausdorff[1] < 0.8 * hausdorff[0],
                 qPrintable(QString("%1 against %2").arg(hausdorff[1]).arg(hausdorff[0])));
        QCOMPARE(cli({"remesh", "default", "-o", out, "--edge-length", "abc"}).status, 2);
        QCOMPARE(cli({"remesh", "default", "-o", out, "--edge-length", "1", "--target-faces", "9"})
                     .status,
                 2);
        QCOMPARE(cli({"smooth", "default", "-o", out, "--mu", "0.2"}).status, 3);
        QCOMPARE(cli({"remesh", "default", "-o", out, "--edge-length", "0.00000001"}).status, 3);
        // The skirt's waistband crease is kept by default, cut with --crease-angle 180.
        const std::string ply = dir.filePath("c.ply").toStdString();
        const Run kept = cli({"remesh", "default", "-o", ply, "--edge-length", "0.014", "--json"});
        const Run cut = cli({"remesh", "default", "-o", ply, "--edge-length", "0.014",
                             "--crease-angle", "180", "--json"});
        QCOMPARE(kept.status, 0);
        QCOMPARE(cut.status, 0);
        QVERIFY(json(cut.out)["hausdorff"].toDouble() > 2 * json(kept.out)["hausdorff"].toDouble());
        QCOMPARE(cli({"remesh", "default", "-o", ply, "--crease-angle", "200"}).status, 2);
    }

    void foldFromWorldAndScreenStrokes() {
        QTemporaryDir dir;
        auto write = [&](const char* name, const std::string& text) {
            return writeText(dir, name, text);
        };
        // World points near the front of the skirt; each moves to the closest surface point.
        const std::string world =
            write("w.json", R"({"points": [[0, 0.95, 0.5], [0.02, 0.8, 0.5], [0, 0.6, 0.5]]})");
        const std::string out = dir.filePath("f.drapery").toStdString();
        Run r = cli({"fold", "default", "-o", out, "--stroke", world, "--height", "0.02",
                     "--profile", "round", "--json"});
        QCOMPARE(r.status, 0);
        QJsonObject o = json(r.out);
        QVERIFY(o["bandVertices"].toInt() > 100);
        QVERIFY(o["refined"].toBool());
        QVERIFY(o["addedVertices"].toInt() > 0);
        QVERIFY(std::abs(o["measuredHeight"].toDouble() - 0.02) < 0.001);
        const ProjectData back = loadProject(out);
        QCOMPARE(back.state.folds.size(), size_t(1));
        QVERIFY(back.state.folds[0].editable());
        QCOMPARE(back.state.folds[0].profile.preset, std::string("round"));
        QCOMPARE(qint64(back.mesh.n_vertices()), qint64(o["vertices"].toInt()));

        // A camera and screen samples (the camera in the project file's format); concave.
        const std::string screen =
            write("s.json", R"({"camera": {"position": [0, 0.74, 3.2], "focalPoint": [0, 0.74, 0],
            "viewUp": [0, 1, 0], "viewAngle": 30}, "viewport": [1000, 800],
            "screen": [[480, 300], [490, 360], [500, 420], [505, 480], [2000, 490]]})");
        r = cli({"fold", out, "-o", dir.filePath("g.drapery").toStdString(), "--stroke", screen,
                 "--concave", "--json"});
        QCOMPARE(r.status, 0);
        o = json(r.out);
        QCOMPARE(o["missedSamples"].toInt(), 1);
        QCOMPARE(o["id"].toInt(), 2);
        const ProjectData two = loadProject(dir.filePath("g.drapery").toStdString());
        QCOMPARE(two.state.folds.size(), size_t(2));
        QVERIFY(!two.state.folds[1].convex);

        // Off the cloth, a bad profile, a broken file: refused, nothing written.
        const std::string off =
            write("o.json", R"({"camera": {"position": [0, 0.74, 3.2], "focalPoint": [0, 0.74, 0],
            "viewUp": [0, 1, 0], "viewAngle": 30}, "viewport": [1000, 800],
            "screen": [[5, 5], [20, 8]]})");
        const std::string none = dir.filePath("none.drapery").toStdString();
        r = cli({"fold", "default", "-o", none, "--stroke", off});
        QCOMPARE(r.status, 3);
        QVERIFY(QString::fromStdString(r.err).contains("misses the cloth"));
        QCOMPARE(
            cli({"fold", "default", "-o", none, "--stroke", world, "--profile", "square"}).status,
            3);
        QCOMPARE(cli({"fold", "default", "-o", none, "--stroke",
                      write("b.json", "{\"points\": [[1, 2]]}")})
                     .status,
                 3);
        QCOMPARE(cli({"fold", "default", "-o", none}).status, 2);
        QVERIFY(!QFileInfo::exists(QString::fromStdString(none)));
    }

    void simulateReportsAndWrites() {
        QTemporaryDir dir;
        const std::string out = dir.filePath("s.drapery").toStdString();
        Run r = cli({"simulate", "default:curtain", "-o", out, "--steps", "20", "--k", "800",
                     "--stretch", "1.05", "--compression", "0.9", "--wind", "0,0,4", "--turbulence",
                     "0.3", "--ground", "0.2", "--json"});
        QCOMPARE(r.status, 0);
        const QJsonObject o = json(r.out);
        QCOMPARE(o["steps"].toInt(), 20);
        QVERIFY(o["maxStretch"].toDouble() <= 1.05 * 1.01);
        QVERIFY(o["kineticEnergy"].toDouble() > 0);
        QVERIFY(o["penetration"].toDouble() < 0.01);
        QVERIFY(o["seconds"].toDouble() > 0);
        const ProjectData back = loadProject(out);
        QCOMPARE(back.state.cloth.k, 800.0);
        QCOMPARE(back.state.cloth.compressionLimit, 0.9);
        QCOMPARE(back.state.cloth.windStrength, 4.0);
        // The curtain moved; its pins did not.
        const ProjectData start = makeDefaultProject("curtain");
        double moved = 0;
        for (auto v : start.mesh.vertices()) {
            const Vec3 a = start.mesh.point(v), b = back.mesh.point(v);
            if (start.mesh.pinned(v))
                QVERIFY(std::memcmp(&a, &b, sizeof(Vec3)) == 0);
            else
                moved = std::max(moved, (a - b).norm());
        }
        QVERIFY(moved > 1e-3);

        // A body mesh from a file, and bad values.
        const std::string body = dir.filePath("b.obj").toStdString();
        std::ofstream(body)
            << "v -1 0 -1\nv 1 0 -1\nv 0 0 1\nv 0 0.3 0\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
        QCOMPARE(
            cli({"simulate", "default:curtain", "-o", out, "--steps", "2", "--body", body}).status,
            0);
        QCOMPARE(loadProject(out).state.colliders.back().type, ColliderType::Mesh);
        QCOMPARE(cli({"simulate", "default", "-o", out, "--k", "-3"}).status, 2);
        QCOMPARE(cli({"simulate", "default", "-o", out, "--gravity", "0,x,0"}).status, 2);
        // Beyond the parameter table's limits is a usage error, like any option out of range.
        const Run heavy = cli({"simulate", "default", "-o", out, "--gravity", "0,-900,0"});
        QCOMPARE(heavy.status, 2);
        QVERIFY(heavy.err.find("gravity must be a finite vector") != std::string::npos);

        // A mesh in millimetres is read as millimetres (and says so): it falls as the metre one
        // does; --units m overrides the guess, an unknown unit is refused.
        ClothMesh curtain = makeDefaultProject("curtain").mesh;
        const std::string inMetres = dir.filePath("m.obj").toStdString();
        exportMesh(curtain, inMetres);
        for (auto v : curtain.vertices()) curtain.set_point(v, curtain.point(v) * 1000.0);
        const std::string inMillimetres = dir.filePath("mm.obj").toStdString();
        exportMesh(curtain, inMillimetres);
        const std::string outM = dir.filePath("m.drapery").toStdString(),
                          outMm = dir.filePath("mm.drapery").toStdString();
        QCOMPARE(cli({"simulate", inMetres, "-o", outM, "--steps", "10"}).status, 0);
        r = cli({"simulate", inMillimetres, "-o", outMm, "--steps", "10"});
        QCOMPARE(r.status, 0);
        QVERIFY2(QString::fromStdString(r.err).contains("millimetres"), r.err.c_str());
        auto farthest = [&](const std::string& a, const std::string& b) {
            const ClothMesh ma = loadProject(a).mesh, mb = loadProject(b).mesh;
            double worst = 0;
            for (auto v : ma.vertices())
                worst = std::max(worst, (ma.point(v) - mb.point(v) / 1000.0).norm());
            return worst;
        };
        QVERIFY(farthest(outM, outMm) < 1e-5);  // OBJ is read in single precision
        QCOMPARE(loadProject(outMm).state.cloth.metresPerUnit, 0.001);
        QCOMPARE(
            cli({"simulate", inMillimetres, "-o", outMm, "--steps", "10", "--units", "m"}).status,
            0);
        QVERIFY(farthest(outM, outMm) > 0.01);
        QCOMPARE(cli({"simulate", inMillimetres, "-o", outMm, "--units", "ft"}).status, 2);
    }

    void eraseBySphereFacesAndLasso() {
        QTemporaryDir dir;
        auto write = [&](const char* name, const std::string& text) {
            return writeText(dir, name, text);
        };
        const std::string folded = dir.filePath("f.drapery").toStdString();
        const std::string stroke =
            write("w.json", R"({"points": [[0, 0.95, 0.5], [0.02, 0.8, 0.5], [0, 0.6, 0.5]]})");
        QCOMPARE(cli({"fold", "default", "-o", folded, "--stroke", stroke}).status, 0);
        const std::string out = dir.filePath("e.drapery").toStdString();
        Run r = cli({"erase", folded, "-o", out, "--sphere", "0,0.78,0.3,0.25", "--json"});
        QCOMPARE(r.status, 0);
        QJsonObject o = json(r.out);
        QCOMPARE(o["holesFilled"].toInt(), 1);
        QVERIFY(o["facesRemoved"].toInt() > 100);
        QVERIFY(o["facesAdded"].toInt() > 50);
        QVERIFY(o["minAngle"].toDouble() >= 15);
        QCOMPARE(o["foldsRemoved"].toArray().size(), 1);
        const ProjectData back = loadProject(out);
        QVERIFY(back.state.folds.empty());
        QCOMPARE(computeStats(back.mesh).boundaryLoops, size_t(2));
        // Faces by index, and a lasso through the front camera.
        QCOMPARE(cli({"erase", "default", "-o", out, "--faces",
                      write("f.json", R"({"faces": [10, 11, 12]})")})
                     .status,
                 0);
        const std::string lasso =
            write("l.json", R"({"camera": {"position": [0, 0.74, 3.2], "focalPoint": [0, 0.74, 0],
            "viewUp": [0, 1, 0], "viewAngle": 30}, "viewport": [1000, 800],
            "polygon": [[470, 380], [530, 380], [530, 440], [470, 440]]})");
        r = cli({"erase", "default", "-o", out, "--lasso", lasso, "--json"});
        QCOMPARE(r.status, 0);
        QVERIFY(json(r.out)["facesRemoved"].toInt() > 10);
        // Refusals: nothing selected, a bad index, two selections.
        QCOMPARE(cli({"erase", "default", "-o", out, "--sphere", "5,5,5,0.1"}).status, 3);
        QCOMPARE(cli({"erase", "default", "-o", out, "--faces",
                      write("g.json", R"({"faces": [99999999]})")})
                     .status,
                 3);
        QCOMPARE(cli({"erase", "default", "-o", out, "--sphere", "0,0,0,1", "--faces", "x"}).status,
                 2);
    }

    void renderWithoutADisplaySaysSo() {
        // This test runs without a GUI application (as drapery-cli does with no display).
        QTemporaryDir dir;
        const Run r = cli({"render", "default", "-o", dir.filePath("a.png").toStdString()});
        QCOMPARE(r.status, 3);
        QVERIFY(QString::fromStdString(r.err).contains("xvfb-run"));
        QVERIFY(!QFileInfo::exists(dir.filePath("a.png")));
    }

    void generateMatchesEmbedded() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("s.drapery").toStdString();
        QCOMPARE(cli({"generate", "skirt", "-o", path}).status, 0);
        const ProjectData gen = loadProject(path);
        const QJsonObject embedded = json(cli({"info", "default", "--json"}).out);
        QCOMPARE(qint64(gen.mesh.n_vertices()), qint64(embedded["vertices"].toInt()));
        QCOMPARE(gen.state.colliders.size(), size_t(3));
    }
};

QTEST_GUILESS_MAIN(TestCli)
#include "test_cli.moc"
