#include "cli.h"

#include <QApplication>
#include <QBuffer>
#include <QCoreApplication>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "cloth_param_table.h"
#include "cloth_view.h"
#include "default_project.h"
#include "document.h"
#include "embedded_models.h"
#include "errors.h"
#include "fold_commands.h"
#include "geometry/intersections.h"
#include "geometry/line_art.h"
#include "geometry/mesh_quality.h"
#include "geometry/remeshing.h"
#include "geometry/smoothing.h"
#include "geometry_commands.h"
#include "io/atomic_file.h"
#include "io/mesh_io.h"
#include "io/open_raster.h"
#include "io/project_io.h"
#include "io/stroke_file.h"
#include "mesh/mesh_stats.h"
#include "settings_commands.h"
#include "simulation_commands.h"
#include "sketch/sketch_image.h"
#include "sketch/stroke.h"

namespace drapery {

namespace {

constexpr int kUsage = 2;
constexpr int kInvalid = 3;

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

const char* kUsageText =
    "usage: drapery-cli VERB INPUT [-o OUTPUT] [options] [--json]\n"
    "\n"
    "INPUT is a mesh (.obj .ply .off .stl .om .gltf .glb .fbx .dae), a .drapery project, or\n"
    "default[:skirt|curtain]. A glTF, FBX or COLLADA file's open meshes are the cloth, its\n"
    "closed ones bodies.\n"
    "Any verb: --up +x|-x|+y|-y|+z|-z names the axis a mesh file is up along (default +y; it is\n"
    "turned to +Y, Drapery's up).\n"
    "\n"
    "verbs:\n"
    "  info INPUT [--json]                 counts, boundary loops, bounding box, edge lengths\n"
    "  convert INPUT -o OUTPUT [--ascii]   mesh/project to mesh/project, by OUTPUT's extension\n"
    "  generate NAME -o OUTPUT.drapery     write an embedded default model from its generator\n"
    "  remesh INPUT -o OUTPUT [--edge-length L | --target-faces N] [--iterations N]\n"
    "         [--crease-angle DEG (default 15; 180 keeps no creases)] [--adaptive] [--json]\n"
    "         (--adaptive: shorter edges where the surface curves more, longer where it is\n"
    "         flat, 0.3 to 2.5 times the length, at the same face count)\n"
    "  smooth INPUT -o OUTPUT [--iterations N] [--lambda l] [--mu m] [--cotangent] [--json]\n"
    "  fold INPUT -o OUTPUT --stroke STROKE.json [--concave] [--height H] [--width W] [--taper T]\n"
    "       [--profile triangle|round|slim|r1:r2,r1:r2,...] [--pressure-width] [--json]\n"
    "       (--taper: share of the stroke each end rises over, 0..0.5, default 0.2)\n"
    "       STROKE.json: {\"points\": [[x,y,z],...]} or\n"
    "       {\"camera\": {...}, \"viewport\": [w,h], \"screen\": [[u,v],...]} (pixels),\n"
    "       either with \"pressure\": [p,...] (a pen's, 0..1, per sample: scales the height,\n"
    "       and the width with --pressure-width)\n"
    "  simulate INPUT -o OUTPUT [--steps N] [--k K] [--stretch S] [--compression C] [--bend B]\n"
    "       [--damping D] [--friction F] [--gravity x,y,z] [--wind x,y,z] [--turbulence T]\n"
    "       [--body MESH] [--ground Y] [--units m|cm|mm|in] [--thickness T]\n"
    "       [--self-collision on|off] [--json]   (--compression: no spring shorter than C\n"
    "       times its rest length, 0 off; --wind: direction times strength in m/s; --units:\n"
    "       the mesh's unit, guessed from its size when a mesh is imported; --thickness: the\n"
    "       least distance the cloth keeps from itself and the bodies, in the mesh's units,\n"
    "       0: a quarter of the mean edge; --self-collision: on by default)\n"
    "  erase INPUT -o OUTPUT (--faces FILE.json | --sphere x,y,z,r | --lasso LASSO.json)\n"
    "       [--paper-fill] [--json]   (--paper-fill: no fairing, Algorithm 1 as published)\n"
    "  render INPUT [-o IMAGE.png|.jpg|.svg] [--layers OUT.ora|FOLDER] [--size WxH]\n"
    "       [--style shaded|flat|toon|lineart]\n"
    "       [--camera CAMERA.json |\n"
    "       --view front|back|left|right] [--transparent] [--light azimuth,elevation] "
    "[--no-shadows]\n"
    "       (needs a display for OpenGL: xvfb-run -a drapery-cli render ...; --layers: the\n"
    "       picture's layers for painting programs, as OpenRaster or as PNG files in a folder)\n"
    "       FILE.json: {\"faces\": [i, ...]}; LASSO.json: {\"camera\": {...}, \"viewport\": "
    "[w,h],\n"
    "       \"polygon\": [[u,v], ...]} (pixels; the visible faces inside are erased)\n"
    "  import-sketch INPUT --image SCAN.png -o OUTPUT [--camera CAMERA.json | --view front|back|\n"
    "       left|right] [--viewport WxH] [--threshold T] [--min-length L] [--height H]\n"
    "       [--profile ...] [--json]   strokes of a drawing made over a render of that camera\n"
    "       (default: the project's camera, else the front view; viewport: the image's size)\n"
    "  import-sketch --image SCAN.png --strokes-only   the strokes found, as JSON, no mesh\n";

struct Args {
    std::string verb;
    std::string input;
    std::string output;
    std::map<std::string, std::string> values;
    std::set<std::string> flags;

    bool flag(const std::string& f) const { return flags.count(f) > 0; }
};

// Options that take a value; everything else starting with "--" is a flag.
const std::set<std::string> kValueOptions = {"-o",
                                             "--output",
                                             "--edge-length",
                                             "--target-faces",
                                             "--iterations",
                                             "--crease-angle",
                                             "--lambda",
                                             "--mu",
                                             "--stroke",
                                             "--height",
                                             "--width",
                                             "--profile",
                                             "--steps",
                                             "--k",
                                             "--stretch",
                                             "--compression",
                                             "--bend",
                                             "--damping",
                                             "--friction",
                                             "--gravity",
                                             "--wind",
                                             "--turbulence",
                                             "--body",
                                             "--ground",
                                             "--faces",
                                             "--sphere",
                                             "--lasso",
                                             "--size",
                                             "--style",
                                             "--camera",
                                             "--view",
                                             "--light",
                                             "--layers",
                                             "--image",
                                             "--viewport",
                                             "--threshold",
                                             "--min-length",
                                             "--units",
                                             "--thickness",
                                             "--self-collision",
                                             "--up"};

Args parseArgs(int argc, char** argv) {
    Args a;
    std::vector<std::string> positional;
    for (int i = 1; i < argc; ++i) {
        std::string s = argv[i];
        if (s == "-h" || s == "--help") {
            a.verb = "help";
            return a;
        }
        if (kValueOptions.count(s)) {
            if (i + 1 >= argc) throw UsageError(s + " needs a value");
            const std::string v = argv[++i];
            if (s == "-o" || s == "--output")
                a.output = v;
            else
                a.values[s] = v;
        } else if (s.rfind("--", 0) == 0 && s.size() > 2) {
            a.flags.insert(s);
        } else {
            positional.push_back(s);
        }
    }
    if (positional.empty()) throw UsageError("no verb given");
    a.verb = positional[0];
    if (positional.size() > 1) a.input = positional[1];
    if (positional.size() > 2) throw UsageError("unexpected argument '" + positional[2] + "'");
    return a;
}

void checkFlags(const Args& a, std::initializer_list<const char*> allowed) {
    std::set<std::string> ok(allowed.begin(), allowed.end());
    for (const auto& f : a.flags)
        if (!ok.count(f)) throw UsageError("unknown option " + f + " for '" + a.verb + "'");
}

// INPUT as a document; --up names the axis an imported mesh is up along (turned to +Y).
ProjectData loadInput(const Args& a) {
    const std::string& input = a.input;
    if (input.empty()) throw UsageError("no INPUT given");
    UpAxis up;
    const bool upGiven = a.values.count("--up") > 0;
    if (upGiven) {
        const auto parsed = parseUpAxis(a.values.at("--up"));
        if (!parsed)
            throw UsageError("--up must be +x, -x, +y, -y, +z or -z (got '" + a.values.at("--up") +
                             "')");
        if (input.rfind("default", 0) == 0 || isProjectPath(input))
            throw UsageError("--up turns an imported mesh; " + input +
                             " is a project, already up along +Y");
        up = *parsed;
    }
    if (input == "default" || input.rfind("default:", 0) == 0) {
        const std::string name = input == "default" ? "skirt" : input.substr(8);
        return loadEmbeddedModel(QString::fromStdString(name));
    }
    if (isProjectPath(input)) {
        try {
            return loadProject(input);
        } catch (const FileFormatError& e) {
            std::error_code ec;
            if (lowerExtension(input) != ".drapery" ||
                !std::filesystem::is_regular_file(input + "~", ec))
                throw;
            throw FileFormatError(std::string(e.what()) + "\n(its backup " + input +
                                  "~ holds the version saved before; drapery-cli opens it as " +
                                  "INPUT, and `convert " + input + "~ -o " + input +
                                  "` restores it)");
        }
    }
    ImportReport report;
    std::string units;
    // Without --up, a glTF, FBX or COLLADA file is turned from the axis it states.
    ProjectData data = importAsProject(input, report, units, {},
                                       upGiven ? std::optional<UpAxis>(up) : std::nullopt);
    for (const auto& n : report.notes) std::cerr << "drapery-cli: " << n << "\n";
    for (const auto& r : report.repairs) std::cerr << "drapery-cli: repaired: " << r << "\n";
    if (data.state.cloth.metresPerUnit != 1.0)
        std::cerr << "drapery-cli: " << units << " (--units changes it)\n";
    if (data.state.importedUp != "+y")
        std::cerr << "drapery-cli: turned from " << data.state.importedUp
                  << " up to +Y (--up changes it)\n";
    return data;
}

void writeOutput(const std::string& path, const ProjectData& data, bool ascii) {
    if (path.empty()) throw UsageError("no output given (-o OUTPUT)");
    if (lowerExtension(path) == ".drapery")
        saveProject(path, data.mesh, data.state);
    else
        exportMesh(data.mesh, path, MeshExportOptions{!ascii, data.state.cloth.metresPerUnit});
}

QJsonArray jsonVec(const Vec3& v) {
    return QJsonArray{v[0], v[1], v[2]};
}

// A number in the shortest form that reads back as the same value ("0.999", "1e+07").
// The option's text as a finite number; nullopt when it is missing.
std::optional<double> parsedNumber(const Args& a, const std::string& name,
                                   const std::string& needs) {
    auto it = a.values.find(name);
    if (it == a.values.end()) return std::nullopt;
    size_t used = 0;
    double v = 0;
    try {
        v = std::stod(it->second, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != it->second.size() || !std::isfinite(v))
        throw UsageError(name + " needs " + needs + ", not '" + it->second + "'");
    return v;
}

double numberOption(const Args& a, const char* name, double def, double lo, double hi) {
    const std::string needs = "a number in [" + messageNumber(lo) + ", " + messageNumber(hi) + "]";
    const auto v = parsedNumber(a, name, needs);
    if (!v) return def;
    if (*v < lo || *v > hi)
        throw UsageError(std::string(name) + " needs " + needs + ", not '" + a.values.at(name) +
                         "'");
    return *v;
}

// A simulation parameter, with the limits and words of the parameter table.
double paramOption(const Args& a, const ClothParamSpec& spec, double def) {
    const auto v = parsedNumber(a, spec.flag, spec.refusal());
    if (!v) return def;
    if (!spec.accepts(*v))
        throw UsageError(std::string(spec.flag) + ": " + spec.refusal() + ", not '" +
                         a.values.at(spec.flag) + "'");
    return *v;
}

// Every verb that reads an INPUT takes --up (loadInput) besides its own options.
void checkValues(const Args& a, std::initializer_list<const char*> allowed) {
    std::set<std::string> ok(allowed.begin(), allowed.end());
    ok.insert("--up");
    for (const auto& [k, v] : a.values)
        if (!ok.count(k)) throw UsageError("unknown option " + k + " for '" + a.verb + "'");
}

// Edge-length, angle, valence and surface-distance figures of a result against its input.
QJsonObject qualityJson(const ClothMesh& result, const ClothMesh& input, double L) {
    const MeshQuality q = measureQuality(result, L);
    const double h = hausdorffTo(result, TriangleBvh(input));
    return QJsonObject{{"vertices", qint64(result.n_vertices())},
                       {"faces", qint64(result.n_faces())},
                       {"targetEdgeLength", L},
                       {"meanEdgeLength", q.meanEdge},
                       {"minEdgeLength", q.minEdge},
                       {"maxEdgeLength", q.maxEdge},
                       {"shareInRange", q.shareInRange},
                       {"minAngle", q.minAngle},
                       {"shareMinAngleAbove20", q.shareAngleAbove20},
                       {"valence6Share", q.valence6Share},
                       {"hausdorff", h}};
}

// The mesh counts every editing verb reports last.
QJsonObject withCounts(QJsonObject o, const ClothMesh& mesh) {
    o["vertices"] = qint64(mesh.n_vertices());
    o["faces"] = qint64(mesh.n_faces());
    return o;
}

void printJson(const QJsonObject& o) {
    std::cout << QJsonDocument(o).toJson(QJsonDocument::Indented).toStdString();
}

int cmdInfo(const Args& a) {
    checkFlags(a, {"--json"});
    const ProjectData data = loadInput(a);
    const MeshStats s = computeStats(data.mesh);
    if (a.flag("--json")) {
        printJson(QJsonObject{{"vertices", qint64(s.vertices)},
                              {"faces", qint64(s.faces)},
                              {"edges", qint64(s.edges)},
                              {"boundaryLoops", qint64(s.boundaryLoops)},
                              {"nonManifoldVertices", qint64(s.nonManifoldVertices)},
                              {"bboxMin", jsonVec(s.bboxMin)},
                              {"bboxMax", jsonVec(s.bboxMax)},
                              {"meanEdgeLength", s.meanEdgeLength},
                              {"minEdgeLength", s.minEdgeLength},
                              {"maxEdgeLength", s.maxEdgeLength},
                              {"folds", qint64(data.state.folds.size())},
                              {"pins", qint64(s.pinned)},
                              {"colliders", qint64(data.state.colliders.size())}});
    } else {
        std::printf("vertices        %zu\nfaces           %zu\nedges           %zu\n", s.vertices,
                    s.faces, s.edges);
        std::printf("boundary loops  %zu\nnon-manifold    %zu vertices\n", s.boundaryLoops,
                    s.nonManifoldVertices);
        // (+ 0.0: a quarter turn leaves negative zeros, printed "-0".)
        std::printf("bounding box    (%g, %g, %g) - (%g, %g, %g)\n", s.bboxMin[0] + 0.0,
                    s.bboxMin[1] + 0.0, s.bboxMin[2] + 0.0, s.bboxMax[0] + 0.0, s.bboxMax[1] + 0.0,
                    s.bboxMax[2] + 0.0);
        std::printf("edge length     mean %g, min %g, max %g\n", s.meanEdgeLength, s.minEdgeLength,
                    s.maxEdgeLength);
        std::printf("folds           %zu\npins            %zu\ncolliders       %zu\n",
                    data.state.folds.size(), s.pinned, data.state.colliders.size());
    }
    return 0;
}

int cmdConvert(const Args& a) {
    checkFlags(a, {"--ascii", "--json"});
    const ProjectData data = loadInput(a);
    writeOutput(a.output, data, a.flag("--ascii"));
    if (a.flag("--json"))
        printJson(QJsonObject{{"output", QString::fromStdString(a.output)},
                              {"vertices", qint64(data.mesh.n_vertices())},
                              {"faces", qint64(data.mesh.n_faces())}});
    return 0;
}

int cmdGenerate(const Args& a) {
    checkFlags(a, {});
    if (a.input.empty()) throw UsageError("generate needs a model name (skirt or curtain)");
    const ProjectData data = makeDefaultProject(a.input);
    if (lowerExtension(a.output) != ".drapery")
        throw UsageError("generate writes a .drapery project");
    writeOutput(a.output, data, false);
    return 0;
}

int cmdRemesh(const Args& a) {
    checkFlags(a, {"--json", "--ascii", "--adaptive"});
    checkValues(a, {"--edge-length", "--target-faces", "--iterations", "--crease-angle"});
    if (a.values.count("--edge-length") && a.values.count("--target-faces"))
        throw UsageError("give --edge-length or --target-faces, not both");
    if (a.output.empty()) throw UsageError("no output given (-o OUTPUT)");
    ProjectData data = loadInput(a);
    RemeshParams p;
    p.edgeLength = numberOption(a, "--edge-length", 0, 1e-12, 1e12);
    p.targetFaces = size_t(numberOption(a, "--target-faces", 0, 1, 2e7));
    p.iterations = int(numberOption(a, "--iterations", 5, 0, 100));
    p.creaseAngle = numberOption(a, "--crease-angle", p.creaseAngle, 0, 180);
    p.adaptive = a.flag("--adaptive");
    // The editor's path: the remesh job on a document, its command pushed (folds baked).
    Document doc;
    doc.reset(std::move(data.mesh), std::move(data.state), QString());
    const ClothMesh input = doc.mesh();
    RemeshReport r;
    Job job = makeRemeshJob(&doc, p, &r);
    doc.undoStack()->push(runJobNow(job).command.release());
    writeOutput(a.output, ProjectData{doc.mesh(), doc.state()}, a.flag("--ascii"));
    if (a.flag("--json")) {
        QJsonObject o = qualityJson(doc.mesh(), input, r.edgeLength);
        o["splits"] = qint64(r.splits);
        o["collapses"] = qint64(r.collapses);
        o["flips"] = qint64(r.flips);
        printJson(o);
    }
    return 0;
}

int cmdSmooth(const Args& a) {
    checkFlags(a, {"--json", "--ascii", "--cotangent"});
    checkValues(a, {"--iterations", "--lambda", "--mu"});
    if (a.output.empty()) throw UsageError("no output given (-o OUTPUT)");
    ProjectData data = loadInput(a);
    SmoothParams p;
    p.iterations = int(numberOption(a, "--iterations", p.iterations, 0, 10000));
    p.lambda = numberOption(a, "--lambda", p.lambda, -10, 10);
    p.mu = numberOption(a, "--mu", p.mu, -10, 10);
    if (a.flag("--cotangent")) p.weights = SmoothParams::Weights::Cotangent;
    const ClothMesh input = data.mesh;
    std::vector<Vec3> after = smoothTaubin(data.mesh, p);
    keepFromCrossing(data.mesh, after);  // no new intersection (issue 24)
    setPositions(data.mesh, after);
    writeOutput(a.output, data, a.flag("--ascii"));
    if (a.flag("--json"))
        printJson(qualityJson(data.mesh, input, computeStats(input).meanEdgeLength));
    return 0;
}

int cmdFold(const Args& a) {
    checkFlags(a, {"--json", "--ascii", "--concave", "--pressure-width"});
    checkValues(a, {"--stroke", "--height", "--width", "--profile", "--taper"});
    if (a.output.empty()) throw UsageError("no output given (-o OUTPUT)");
    if (!a.values.count("--stroke")) throw UsageError("fold needs --stroke STROKE.json");
    ProjectData data = loadInput(a);
    const StrokeFile strokeFile = readStrokeFile(a.values.at("--stroke"));
    FoldParams p;
    p.convex = !a.flag("--concave");
    p.height = numberOption(a, "--height", 0, 1e-12, 1e12);
    p.width = numberOption(a, "--width", 0, 0, 1e12);
    p.taper = numberOption(a, "--taper", kDefaultFoldTaper, 0, 0.5);
    p.pressureWidth = a.flag("--pressure-width");
    if (a.values.count("--profile")) p.profile = parseProfile(a.values.at("--profile"));

    Document doc;
    doc.reset(std::move(data.mesh), std::move(data.state), QString());
    Vec3 viewer;
    const TriangleBvh bvh(doc.mesh());
    const StrokeProjection proj = projectStrokeFile(strokeFile, bvh, &viewer);
    if (proj.points.empty())
        throw InvalidInputError("the stroke misses the cloth: none of its " +
                                std::to_string(strokeFile.screen ? strokeFile.screenPoints.size()
                                                                 : strokeFile.points.size()) +
                                " samples lies on the surface");
    if (!strokeFile.pressure.empty())
        for (size_t i : proj.source) p.pressure.push_back(strokeFile.pressure[i]);
    FoldReport r;
    doc.undoStack()->push(
        makeSketchFoldCommand(&doc, proj.points, p, strokeFile.screen ? &viewer : nullptr, &r, &bvh)
            .release());
    writeOutput(a.output, ProjectData{doc.mesh(), doc.state()}, a.flag("--ascii"));
    if (a.flag("--json")) {
        QJsonArray baked;
        for (int32_t id : r.baked) baked.append(id);
        printJson(withCounts(QJsonObject{{"id", r.id},
                                         {"chainVertices", qint64(r.chainVertices)},
                                         {"bandVertices", qint64(r.bandVertices)},
                                         {"addedVertices", qint64(r.addedVertices)},
                                         {"height", doc.state().folds.back().height},
                                         {"width", doc.state().folds.back().width},
                                         {"measuredHeight", r.measuredHeight},
                                         {"requestedHeight", r.requestedHeight},
                                         {"refined", r.refined},
                                         {"edgeLength", r.edgeLength},
                                         {"missedSamples", qint64(proj.missed)},
                                         {"discardedSamples", qint64(proj.discarded)},
                                         {"bakedFolds", baked}},
                             doc.mesh()));
    }
    return 0;
}

const char* inkName(InkColour ink) {
    return ink == InkColour::Red ? "red" : ink == InkColour::Blue ? "blue" : "dark";
}

// "WxH" with both in [1, largest].
std::pair<int, int> sizeOption(const Args& a, const char* name, std::pair<int, int> def,
                               int largest = 16384) {
    auto it = a.values.find(name);
    if (it == a.values.end()) return def;
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(it->second.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 ||
        (x != 'x' && x != 'X') || w < 1 || h < 1 || w > largest || h > largest)
        throw UsageError(std::string(name) + " needs WIDTHxHEIGHT in pixels, each from 1 to " +
                         std::to_string(largest) + ", not '" + it->second + "'");
    return {w, h};
}

Vec3 viewDirection(const std::string& v) {
    if (v == "front") return Vec3(0, 0, 1);
    if (v == "back") return Vec3(0, 0, -1);
    if (v == "left") return Vec3(-1, 0, 0);
    if (v == "right") return Vec3(1, 0, 0);
    throw UsageError("--view is front, back, left or right");
}

// The strokes found in a drawing and the figures of the search, as drapery-cli reports them.
QJsonObject extractionJson(const SketchExtraction& ex, QJsonArray& strokes) {
    for (const SketchStroke& st : ex.strokes) {
        QJsonArray pts;
        for (const auto& q : st.points) pts.append(QJsonArray{q[0], q[1]});
        strokes.append(QJsonObject{{"points", pts},
                                   {"polarity", st.convex ? "convex" : "concave"},
                                   {"ink", inkName(st.ink)},
                                   {"length", st.length},
                                   {"lineWidth", st.lineWidth}});
    }
    return QJsonObject{{"width", ex.width},
                       {"height", ex.height},
                       {"workingScale", ex.workingScale},
                       {"specksRemoved", qint64(ex.specksRemoved)},
                       {"shortDropped", qint64(ex.shortDropped)},
                       {"gapsBridged", qint64(ex.gapsBridged)}};
}

int cmdImportSketch(const Args& a) {
    checkFlags(a, {"--json", "--ascii", "--strokes-only"});
    checkValues(a, {"--image", "--camera", "--view", "--viewport", "--threshold", "--min-length",
                    "--height", "--width", "--profile"});
    if (!a.values.count("--image")) throw UsageError("import-sketch needs --image SCAN.png");
    SketchExtractParams sp;
    sp.threshold = numberOption(a, "--threshold", sp.threshold, 0.01, 0.95);
    sp.minStrokeLength = numberOption(a, "--min-length", sp.minStrokeLength, 0, 0.9);
    const std::string imagePath = a.values.at("--image");
    const std::vector<uint8_t> bytes = readImageFile(imagePath);
    const DecodedSketch decoded = [&] {
        try {
            return decodeSketchImage(bytes, sp.maxWorkingSide);
        } catch (const FileFormatError& e) {
            throw FileFormatError(imagePath + ": " + e.what());
        }
    }();
    const SketchExtraction ex =
        extractSketchStrokes(decoded.image, sp, decoded.originalWidth, decoded.originalHeight);
    QJsonArray strokes;
    const QJsonObject image = extractionJson(ex, strokes);
    if (a.flag("--strokes-only")) {
        if (!a.output.empty()) throw UsageError("--strokes-only writes no OUTPUT");
        if (ex.strokes.empty())
            std::cerr << "drapery-cli: no strokes found in " << imagePath << "\n";
        printJson(QJsonObject{{"image", image}, {"strokes", strokes}});
        return 0;
    }
    if (a.output.empty()) throw UsageError("no output given (-o OUTPUT)");
    if (ex.strokes.empty())
        throw InvalidInputError(
            imagePath +
            ": no strokes found (an empty page, or ink too faint: try a lower --threshold)");
    if (a.values.count("--camera") && a.values.count("--view"))
        throw UsageError("give --camera or --view, not both");

    ProjectData data = loadInput(a);
    const auto [vw, vh] = sizeOption(a, "--viewport", {ex.width, ex.height});
    const double aspect = double(vw) / vh;
    CameraState camera;
    if (a.values.count("--camera"))
        camera = cameraFromJson(readWholeFile(a.values.at("--camera"), 1u << 20),
                                a.values.at("--camera"));
    else if (a.values.count("--view"))
        camera =
            fitCamera(data.mesh, viewDirection(a.values.at("--view")), Vec3(0, 1, 0), 30, aspect);
    else if (data.state.camera.valid)
        camera = data.state.camera;
    else
        camera = fitCamera(data.mesh, Vec3(0, 0, 1), Vec3(0, 1, 0), 30, aspect);

    FoldParams fp;
    fp.height = numberOption(a, "--height", 0, 1e-12, 1e12);
    fp.width = numberOption(a, "--width", 0, 0, 1e12);
    if (a.values.count("--profile")) fp.profile = parseProfile(a.values.at("--profile"));
    // The drawing covers the viewport as a render of this camera at the image's size would.
    std::vector<ImportStroke> input;
    for (const SketchStroke& st : ex.strokes) {
        ImportStroke is;
        is.convex = st.convex;
        for (const auto& q : st.points)
            is.screen.push_back(imageToViewport({}, ex.width, ex.height, vw, vh, q));
        input.push_back(std::move(is));
    }
    Document doc;
    doc.reset(std::move(data.mesh), std::move(data.state), QString());
    ImportSketchReport report;
    doc.undoStack()->push(
        makeImportSketchCommand(&doc, input, camera, vw, vh, fp, &report).release());
    SketchOverlay overlay;
    overlay.image = std::make_shared<const std::vector<uint8_t>>(bytes);
    overlay.name = QFileInfo(QString::fromStdString(imagePath)).fileName().toStdString();
    doc.undoStack()->push(
        new ReplaceOverlayCommand(&doc, QObject::tr("Import sketch image"), overlay));
    writeOutput(a.output, ProjectData{doc.mesh(), doc.state()}, a.flag("--ascii"));
    for (const std::string& p : report.problems) std::cerr << "drapery-cli: " << p << "\n";
    if (a.flag("--json")) {
        QJsonArray folds, problems;
        for (size_t i = 0; i < report.foldIds.size(); ++i)
            folds.append(
                QJsonObject{{"id", report.foldIds[i]},
                            {"stroke", report.builtStrokes[i]},
                            {"convex", ex.strokes[size_t(report.builtStrokes[i])].convex}});
        for (const std::string& p : report.problems) problems.append(QString::fromStdString(p));
        printJson(withCounts(
            QJsonObject{
                {"image", image}, {"strokes", strokes}, {"folds", folds}, {"problems", problems}},
            doc.mesh()));
    }
    return 0;
}

Vec3 vectorOption(const Args& a, const char* name, const Vec3& def) {
    auto it = a.values.find(name);
    if (it == a.values.end()) return def;
    Vec3 v;
    std::stringstream ss(it->second);
    std::string part;
    int k = 0;
    while (std::getline(ss, part, ',')) {
        size_t used = 0;
        double d = 0;
        try {
            d = std::stod(part, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (k >= 3 || used != part.size() || !std::isfinite(d))
            throw UsageError(std::string(name) + " needs x,y,z, not '" + it->second + "'");
        v[k++] = d;
    }
    if (k != 3) throw UsageError(std::string(name) + " needs x,y,z, not '" + it->second + "'");
    return v;
}

int cmdSimulate(const Args& a) {
    checkFlags(a, {"--json", "--ascii"});
    checkValues(a, {"--steps", "--k", "--stretch", "--compression", "--bend", "--damping",
                    "--friction", "--gravity", "--wind", "--turbulence", "--body", "--ground",
                    "--units", "--thickness", "--self-collision"});
    if (a.output.empty()) throw UsageError("no output given (-o OUTPUT)");
    ProjectData data = loadInput(a);
    ClothParams& p = data.state.cloth;
    const int steps = int(paramOption(a, clothParam("steps"), p.steps));
    for (const ClothParamSpec& spec : clothParamTable())
        if (spec.flag && std::string_view(spec.flag) != "--steps")
            spec.set(p, paramOption(a, spec, spec.get(p)));
    p.gravity = vectorOption(a, "--gravity", p.gravity);
    if (a.values.count("--self-collision")) {
        const std::string& want = a.values.at("--self-collision");
        if (want != "on" && want != "off")
            throw UsageError("--self-collision must be on or off (got '" + want + "')");
        p.selfCollision = want == "on";
    }
    if (a.values.count("--units")) {
        const std::string& want = a.values.at("--units");
        const auto& units = lengthUnits();
        const auto it = std::find_if(units.begin(), units.end(),
                                     [&](const LengthUnit& u) { return want == u.symbol; });
        if (it == units.end())
            throw UsageError("--units must be m, cm, mm or in (got '" + want + "')");
        p.metresPerUnit = it->metres;
    }
    if (a.values.count("--wind")) {
        const Vec3 w = vectorOption(a, "--wind", Vec3(0, 0, 0));
        p.windStrength = w.norm();
        if (p.windStrength > 0) p.windDirection = w / p.windStrength;
    }
    try {
        validateClothParams(p);  // what the flags cannot say alone: the wind's speed, gravity
    } catch (const InvalidInputError& e) {
        throw UsageError(e.what());
    }
    if (a.values.count("--body")) {
        ImportReport report;
        const ClothMesh body = importMesh(a.values.at("--body"), report);
        const MeshSnapshot s = takeSnapshot(body);
        Collider c;
        c.type = ColliderType::Mesh;
        c.name = QFileInfo(QString::fromStdString(a.values.at("--body"))).baseName().toStdString();
        c.points = s.points;
        c.faces = s.faces;
        data.state.colliders.push_back(std::move(c));
    }
    if (a.values.count("--ground")) {
        const double y = numberOption(a, "--ground", 0, -1e6, 1e6);
        std::erase_if(data.state.colliders,
                      [](const Collider& c) { return c.type == ColliderType::Plane; });
        Collider g;
        g.type = ColliderType::Plane;
        g.name = "Ground";
        g.a = Vec3(0, y, 0);
        g.b = Vec3(0, 1, 0);
        data.state.colliders.push_back(g);
    }
    Document doc;
    doc.reset(std::move(data.mesh), std::move(data.state), QString());
    SimulationStats stats;
    QElapsedTimer timer;
    timer.start();
    doc.undoStack()->push(runSimulation(&doc, steps, &stats).release());
    const double seconds = double(timer.nsecsElapsed()) * 1e-9;
    writeOutput(a.output, ProjectData{doc.mesh(), doc.state()}, a.flag("--ascii"));
    if (a.flag("--json"))
        printJson(QJsonObject{{"steps", stats.frames},
                              {"substepsPerStep", stats.substeps},
                              {"kineticEnergy", stats.kineticEnergy},
                              {"maxStretch", stats.maxStretch},
                              {"penetration", stats.maxPenetration},
                              {"thickness", stats.thickness},
                              {"selfCollision", doc.state().cloth.selfCollision},
                              {"selfContacts", double(stats.selfContacts)},
                              {"selfIntersecting", double(stats.selfIntersecting)},
                              {"bodyContacts", double(stats.bodyContacts)},
                              {"seconds", seconds}});
    return 0;
}

QJsonObject readJsonObject(const std::string& path) {
    return parseJsonObject(readWholeFile(path, 64u << 20), path);
}

int cmdErase(const Args& a) {
    checkFlags(a, {"--json", "--ascii", "--paper-fill"});
    checkValues(a, {"--faces", "--sphere", "--lasso"});
    if (a.output.empty()) throw UsageError("no output given (-o OUTPUT)");
    if (a.values.count("--faces") + a.values.count("--sphere") + a.values.count("--lasso") != 1)
        throw UsageError("erase needs exactly one of --faces, --sphere or --lasso");
    ProjectData data = loadInput(a);
    std::vector<int> faces;
    if (a.values.count("--faces")) {
        const std::string path = a.values.at("--faces");
        const QJsonValue list = readJsonObject(path).value("faces");
        if (!list.isArray())
            throw FileFormatError(path + ": 'faces' must be an array of face indices");
        for (const QJsonValue& v : list.toArray()) {
            const double d = v.toDouble(-1);
            if (!v.isDouble() || d < 0 || d != std::floor(d) || d > 2e9)
                throw FileFormatError(path + ": 'faces' must hold face indices");
            faces.push_back(int(d));
        }
    } else if (a.values.count("--sphere")) {
        std::stringstream ss(a.values.at("--sphere"));
        std::vector<double> v;
        std::string part;
        while (std::getline(ss, part, ',')) {
            size_t used = 0;
            double d = 0;
            try {
                d = std::stod(part, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used != part.size() || !std::isfinite(d))
                throw UsageError("--sphere needs x,y,z,r");
            v.push_back(d);
        }
        if (v.size() != 4 || v[3] <= 0) throw UsageError("--sphere needs x,y,z,r with r > 0");
        faces = facesInSphere(data.mesh, Vec3(v[0], v[1], v[2]), v[3]);
    } else {
        const std::string path = a.values.at("--lasso");
        const QJsonObject o = readJsonObject(path);
        if (!o.value("camera").isObject())
            throw FileFormatError(path + ": a lasso needs a 'camera' object");
        const CameraState camera = cameraFromJson(
            QJsonDocument(o.value("camera").toObject()).toJson().toStdString(), path);
        const QJsonArray vp = o.value("viewport").toArray();
        if (vp.size() != 2 || !vp[0].isDouble() || !vp[1].isDouble() || vp[0].toDouble() < 1 ||
            vp[1].toDouble() < 1)
            throw FileFormatError(path + ": 'viewport' must be [width, height] in pixels");
        std::vector<std::array<double, 2>> polygon;
        for (const QJsonValue& p : o.value("polygon").toArray()) {
            const QJsonArray xy = p.toArray();
            if (xy.size() != 2 || !xy[0].isDouble() || !xy[1].isDouble())
                throw FileFormatError(path + ": 'polygon' must hold [u, v] pixel pairs");
            polygon.push_back({xy[0].toDouble(), xy[1].toDouble()});
        }
        faces = facesInLasso(data.mesh, camera, vp[0].toDouble(), vp[1].toDouble(), polygon);
    }
    if (faces.empty()) throw InvalidInputError("the selection contains no faces of the cloth");
    Document doc;
    doc.reset(std::move(data.mesh), std::move(data.state), QString());
    EraseReport r;
    EraseParams params;
    params.fair = !a.flag("--paper-fill");
    doc.undoStack()->push(makeEraseCommand(&doc, faces, params, &r).release());
    writeOutput(a.output, ProjectData{doc.mesh(), doc.state()}, a.flag("--ascii"));
    if (a.flag("--json")) {
        QJsonArray removed, shortened;
        for (int32_t id : r.foldsRemoved) removed.append(id);
        for (int32_t id : r.foldsShortened) shortened.append(id);
        printJson(withCounts(QJsonObject{{"holesFilled", qint64(r.holes)},
                                         {"facesRemoved", qint64(r.facesRemoved)},
                                         {"facesAdded", qint64(r.facesAdded)},
                                         {"minAngle", r.minAngle},
                                         {"deviation", r.deviation},
                                         {"pinsDropped", qint64(r.pinsDropped)},
                                         {"islandsErased", qint64(r.islandsErased)},
                                         {"foldsRemoved", removed},
                                         {"foldsShortened", shortened}},
                             doc.mesh()));
    }
    return 0;
}

int cmdRender(const Args& a) {
    checkFlags(a, {"--transparent", "--no-shadows"});
    checkValues(a, {"--size", "--style", "--camera", "--view", "--light", "--layers"});
    const std::string layers = a.values.count("--layers") ? a.values.at("--layers") : "";
    if (a.output.empty() && layers.empty())
        throw UsageError("no output given (-o IMAGE.png, or --layers OUT.ora)");
    const std::string ext = a.output.empty() ? "" : lowerExtension(a.output);
    if (!a.output.empty() && ext != ".png" && ext != ".jpg" && ext != ".jpeg" && ext != ".svg")
        throw UsageError("render writes .png, .jpg or .svg");
    if (a.values.count("--camera") && a.values.count("--view"))
        throw UsageError("give --camera or --view, not both");
    const bool svg = ext == ".svg";
    if ((!svg || !layers.empty()) && !qobject_cast<QApplication*>(QCoreApplication::instance()))
        throw InvalidInputError("render needs a display for OpenGL; run it under xvfb-run");
    const auto [width, height] = sizeOption(a, "--size", {1600, 1200}, 8192);
    ProjectData data = loadInput(a);
    RenderSettings& r = data.state.render;
    if (a.values.count("--style")) {
        const std::string style = a.values.at("--style");
        if (style == "shaded")
            r.style = RenderStyle::Shaded;
        else if (style == "flat")
            r.style = RenderStyle::Flat;
        else if (style == "toon")
            r.style = RenderStyle::Toon;
        else if (style == "lineart")
            r.style = RenderStyle::LineArt;
        else
            throw UsageError("--style is shaded, flat, toon or lineart");
    }
    if (a.flag("--no-shadows")) r.castShadows = false;
    if (a.values.count("--light")) {
        const std::string l = a.values.at("--light");
        const size_t c = l.find(',');
        try {
            if (c == std::string::npos) throw std::invalid_argument("no comma");
            r.lightAzimuth = std::stod(l.substr(0, c));
            r.lightElevation = std::stod(l.substr(c + 1));
        } catch (const std::logic_error&) {
            throw UsageError("--light needs azimuth,elevation in degrees");
        }
        if (!std::isfinite(r.lightAzimuth) || !std::isfinite(r.lightElevation) ||
            std::abs(r.lightElevation) > 90)
            throw UsageError("--light needs a finite azimuth and an elevation in [-90, 90]");
    }
    if (svg) {
        // The line-art layer needs no OpenGL: hidden lines are removed by ray casting.
        CameraState camera;
        if (a.values.count("--camera"))
            camera = cameraFromJson(readWholeFile(a.values.at("--camera"), 1u << 20),
                                    a.values.at("--camera"));
        else if (a.values.count("--view"))
            camera = fitCamera(data.mesh, viewDirection(a.values.at("--view")), Vec3(0, 1, 0), 30,
                               double(width) / height);
        else
            camera = data.state.camera.valid ? data.state.camera
                                             : fitCamera(data.mesh, Vec3(0, 0, 1), Vec3(0, 1, 0),
                                                         30, double(width) / height);
        const LineArtParams params = lineArtParams(r);
        const auto paths =
            visibleLineArt(data.mesh, data.state.folds, camera, width, height, params);
        atomicWriteFile(a.output, lineArtSvg(paths, width, height));
        if (layers.empty()) return 0;
    }
    Document doc;
    doc.reset(std::move(data.mesh), std::move(data.state), QString());
    ClothView view;
    view.setAttribute(Qt::WA_DontShowOnScreen);
    // The view's proportions are the image's, so the framing is the one the image gets.
    const double scale = std::min(1.0, 1024.0 / std::max(width, height));
    view.resize(std::max(16, int(width * scale)), std::max(16, int(height * scale)));
    view.setDocument(&doc);
    view.show();
    for (int i = 0; i < 200 && !view.isValid(); ++i)
        QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
    if (a.values.count("--camera")) {
        view.setCamera(cameraFromJson(readWholeFile(a.values.at("--camera"), 1u << 20),
                                      a.values.at("--camera")));
    } else if (a.values.count("--view")) {
        view.setCamera(fitCamera(doc.mesh(), viewDirection(a.values.at("--view")), Vec3(0, 1, 0),
                                 30, double(width) / height));
    }
    if (!a.output.empty() && !svg) {
        const QImage image =
            view.renderImage(QSize(width, height), a.flag("--transparent") && ext == ".png");
        QByteArray bytes;
        QBuffer buffer(&bytes);
        buffer.open(QIODevice::WriteOnly);
        if (!image.save(&buffer, ext == ".png" ? "PNG" : "JPEG", ext == ".png" ? -1 : 92))
            throw FileWriteError("the image could not be encoded");
        atomicWriteFile(a.output, bytes.toStdString());
    }
    if (!layers.empty()) {
        // OUT.ora, or any other name: a folder of PNG files.
        const bool ora = lowerExtension(layers) == ".ora";
        writeLayers(view.renderLayerPictures(QSize(width, height)), ora ? layers : "",
                    ora ? "" : layers);
    }
    return 0;
}

}  // namespace

int runCli(int argc, char** argv) {
    std::unique_ptr<QCoreApplication> app;
    if (!QCoreApplication::instance()) app = std::make_unique<QCoreApplication>(argc, argv);
    const std::map<std::string, std::function<int(const Args&)>> verbs = {
        {"info", cmdInfo},         {"convert", cmdConvert},
        {"generate", cmdGenerate}, {"remesh", cmdRemesh},
        {"smooth", cmdSmooth},     {"fold", cmdFold},
        {"simulate", cmdSimulate}, {"erase", cmdErase},
        {"render", cmdRender},     {"import-sketch", cmdImportSketch}};
    try {
        const Args args = parseArgs(argc, argv);
        if (args.verb == "help") {
            std::cout << kUsageText;
            return 0;
        }
        auto it = verbs.find(args.verb);
        if (it == verbs.end()) throw UsageError("unknown verb '" + args.verb + "'");
        return it->second(args);
    } catch (const UsageError& e) {
        std::cerr << "drapery-cli: " << e.what() << "\n\n" << kUsageText;
        return kUsage;
    } catch (const std::exception& e) {
        std::cerr << "drapery-cli: " << e.what() << "\n";
        return kInvalid;
    }
}

}  // namespace drapery
