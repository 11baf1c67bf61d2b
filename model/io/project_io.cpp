#include "io/project_io.h"

#include <zip.h>

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "cloth_param_table.h"
#include "errors.h"
#include "folds/fold_builder.h"
#include "geometry/orient.h"
#include "io/atomic_file.h"
#include "io/mesh_binary.h"
#include "io/scene_import.h"
#include "io/zip_archive.h"
#include "mesh/mesh_stats.h"
#include "simulation/colliders.h"
#include "sketch/sketch_image.h"

namespace drapery {

namespace {

constexpr size_t kMaxEntryBytes = size_t(2) << 30;  // 2 GiB uncompressed per entry
// The manifest (JSON: settings and fold records) is at most this; entries over kInflationFloor
// may inflate at most kMaxInflation times (a mesh of doubles deflates 2-5 times, JSON 5-20).
constexpr zip_uint64_t kMaxManifestBytes = zip_uint64_t(64) << 20;  // the message says 64 MB
constexpr zip_uint64_t kInflationFloor = zip_uint64_t(1) << 20;
constexpr zip_uint64_t kMaxInflation = 200;
constexpr size_t kMaxProjectBytes = size_t(4) << 30;

// ---- JSON writing ---------------------------------------------------------------------------

QJsonArray vec(const Vec3& v) {
    return QJsonArray{v[0], v[1], v[2]};
}
QJsonArray color(const Color& c) {
    return QJsonArray{c[0], c[1], c[2]};
}

const char* colliderTypeName(ColliderType t) {
    switch (t) {
        case ColliderType::Plane:
            return "plane";
        case ColliderType::Sphere:
            return "sphere";
        case ColliderType::Capsule:
            return "capsule";
        case ColliderType::Mesh:
            return "mesh";
    }
    return "sphere";
}

const char* styleName(RenderStyle s) {
    switch (s) {
        case RenderStyle::Shaded:
            return "shaded";
        case RenderStyle::Flat:
            return "flat";
        case RenderStyle::Toon:
            return "toon";
        case RenderStyle::LineArt:
            return "lineart";
    }
    return "shaded";
}

QJsonObject cameraObject(const CameraState& c) {
    return QJsonObject{{"valid", c.valid},
                       {"position", vec(c.position)},
                       {"focalPoint", vec(c.focalPoint)},
                       {"viewUp", vec(c.viewUp)},
                       {"viewAngle", c.viewAngle}};
}

// The construction record of an editable fold (see Fold in project_state.h). Format 2: a band of
// vertices placed by the profile (projects before it had spokes of Algorithm 2's intermediate
// vertices; their folds load baked).
QJsonObject foldRecordObject(const Fold& f) {
    QJsonArray chain, band, origins, normals, along, across, sides, pressure;
    for (uint32_t v : f.chain) chain.append(qint64(v));
    for (size_t i = 0; i < f.band.size(); ++i) {
        band.append(qint64(f.band[i]));
        origins.append(vec(f.origins[i]));
        normals.append(vec(f.normals[i]));
        along.append(f.along[i]);
        across.append(f.across[i]);
        sides.append(vec(f.sides[i]));
    }
    for (double v : f.pressure) pressure.append(v);
    return QJsonObject{{"format", 2},         {"chain", chain},     {"length", f.length},
                       {"band", band},        {"origins", origins}, {"normals", normals},
                       {"along", along},      {"across", across},   {"sides", sides},
                       {"pressure", pressure}};
}

QJsonObject manifest(const ProjectState& s, bool hasThumbnail) {
    const ClothParams& p = s.cloth;
    QJsonObject cloth{{"k", p.k},
                      {"stretchRate", p.stretchRate},
                      {"compressionLimit", p.compressionLimit},
                      {"bend", p.bend},
                      {"damping", p.damping},
                      {"friction", p.friction},
                      {"gravity", vec(p.gravity)},
                      {"windDirection", vec(p.windDirection)},
                      {"windStrength", p.windStrength},
                      {"turbulence", p.turbulence},
                      {"thickness", p.thickness},
                      {"selfCollision", p.selfCollision},
                      {"restFromStoredMesh", p.restFromStoredMesh},
                      {"metresPerUnit", p.metresPerUnit},
                      {"steps", p.steps}};
    QJsonArray colliders;
    for (size_t i = 0; i < s.colliders.size(); ++i) {
        const Collider& c = s.colliders[i];
        QJsonObject o{{"type", colliderTypeName(c.type)},
                      {"name", QString::fromStdString(c.name)},
                      {"enabled", c.enabled},
                      {"a", vec(c.a)},
                      {"b", vec(c.b)},
                      {"radius", c.radius}};
        if (c.type == ColliderType::Mesh) o["body"] = QString("bodies/%1.dmsh").arg(i);
        colliders.append(o);
    }
    QJsonArray folds;
    for (const Fold& f : s.folds) {
        QJsonArray controls, stroke;
        for (const auto& c : f.profile.controls) controls.append(QJsonArray{c[0], c[1]});
        for (const auto& p3 : f.stroke) stroke.append(vec(p3));
        QJsonObject o{{"id", f.id},
                      {"convex", f.convex},
                      {"height", f.height},
                      {"width", f.width},
                      {"preset", QString::fromStdString(f.profile.preset)},
                      {"controls", controls},
                      {"stroke", stroke},
                      {"taper", f.taper},
                      {"baked", f.baked},
                      {"bakedBy", QString::fromStdString(f.bakedBy)},
                      {"pressureWidth", f.pressureWidth},
                      {"flipNormal", f.flipNormal},
                      {"closed", f.closed}};
        if (!f.strokePressure.empty()) {
            QJsonArray pressure;
            for (double v : f.strokePressure) pressure.append(v);
            o["pressure"] = pressure;
        }
        if (f.editable()) o["record"] = foldRecordObject(f);
        folds.append(o);
    }
    QJsonArray bookmarks;
    for (const auto& b : s.bookmarks)
        bookmarks.append(QJsonObject{{"name", QString::fromStdString(b.name)},
                                     {"camera", cameraObject(b.camera)}});
    const RenderSettings& r = s.render;
    QJsonObject render{{"style", styleName(r.style)},
                       {"background", color(r.background)},
                       {"transparentBackground", r.transparentBackground},
                       {"clothFront", color(r.clothFront)},
                       {"clothBack", color(r.clothBack)},
                       {"lightAzimuth", r.lightAzimuth},
                       {"lightElevation", r.lightElevation},
                       {"lightIntensity", r.lightIntensity},
                       {"wireframe", r.wireframe},
                       {"ambientOcclusion", r.ambientOcclusion},
                       {"foldLines", r.foldLines},
                       {"drapeLines", r.drapeLines},
                       {"toonBands", r.toonBands},
                       {"toonSoftness", r.toonSoftness},
                       {"castShadows", r.castShadows}};
    QJsonObject m{{"format", "drapery-project"},
                  {"version", kProjectFormatVersion},
                  {"generator", "Drapery " DRAPERY_VERSION},
                  {"mesh", "mesh.dmsh"},
                  {"cloth", cloth},
                  {"colliders", colliders},
                  {"folds", folds},
                  {"camera", cameraObject(s.camera)},
                  {"bookmarks", bookmarks},
                  {"render", render}};
    if (s.importedUp != "+y") m["importedUp"] = QString::fromStdString(s.importedUp);
    if (hasThumbnail) m["thumbnail"] = "thumbnail.png";
    if (!s.overlay.empty()) {
        const OverlayPlacement& p = s.overlay.placement;
        m["overlay"] = QJsonObject{{"image", "overlay.image"},
                                   {"name", QString::fromStdString(s.overlay.name)},
                                   {"offsetX", p.offsetX},
                                   {"offsetY", p.offsetY},
                                   {"scale", p.scale},
                                   {"opacity", p.opacity},
                                   {"visible", s.overlay.visible}};
    }
    return m;
}

// ---- JSON reading: every value is type-checked, with its path in the message ----------------

class Reader {
public:
    explicit Reader(std::string what) : m_what(std::move(what)) {}

    [[noreturn]] void fail(const QString& path, const std::string& why) const {
        throw FileFormatError(m_what + ": '" + path.toStdString() + "' " + why);
    }
    double number(const QJsonObject& o, const char* key, const QString& path, double def,
                  double lo = -1e12, double hi = 1e12) const {
        if (!o.contains(key)) return def;
        const QJsonValue v = o.value(key);
        if (!v.isDouble()) fail(path + "." + key, "must be a number");
        const double d = v.toDouble();
        if (!std::isfinite(d) || d < lo || d > hi)
            fail(path + "." + key, "is out of range (" + messageNumber(d) + ", not in [" +
                                       messageNumber(lo) + ", " + messageNumber(hi) + "])");
        return d;
    }
    bool boolean(const QJsonObject& o, const char* key, const QString& path, bool def) const {
        if (!o.contains(key)) return def;
        if (!o.value(key).isBool()) fail(path + "." + key, "must be true or false");
        return o.value(key).toBool();
    }
    std::string string(const QJsonObject& o, const char* key, const QString& path,
                       const std::string& def) const {
        if (!o.contains(key)) return def;
        if (!o.value(key).isString()) fail(path + "." + key, "must be a string");
        return o.value(key).toString().toStdString();
    }
    QJsonObject object(const QJsonObject& o, const char* key, const QString& path) const {
        if (!o.contains(key)) return {};
        if (!o.value(key).isObject()) fail(path + "." + key, "must be an object");
        return o.value(key).toObject();
    }
    QJsonArray array(const QJsonObject& o, const char* key, const QString& path) const {
        if (!o.contains(key)) return {};
        if (!o.value(key).isArray()) fail(path + "." + key, "must be an array");
        return o.value(key).toArray();
    }
    std::array<double, 3> triple(const QJsonValue& v, const QString& path) const {
        if (!v.isArray() || v.toArray().size() != 3) fail(path, "must be an array of 3 numbers");
        std::array<double, 3> out{};
        for (int i = 0; i < 3; ++i) {
            const QJsonValue e = v.toArray().at(i);
            if (!e.isDouble() || !std::isfinite(e.toDouble()) || std::abs(e.toDouble()) > 1e12)
                fail(path, "must hold finite numbers");
            out[i] = e.toDouble();
        }
        return out;
    }
    Vec3 vec3(const QJsonObject& o, const char* key, const QString& path, const Vec3& def) const {
        if (!o.contains(key)) return def;
        auto t = triple(o.value(key), path + "." + key);
        return Vec3(t[0], t[1], t[2]);
    }
    Color color(const QJsonObject& o, const char* key, const QString& path,
                const Color& def) const {
        if (!o.contains(key)) return def;
        auto t = triple(o.value(key), path + "." + key);
        for (double c : t)
            if (c < 0 || c > 1) fail(path + "." + key, "colour components must lie in [0, 1]");
        return t;
    }

private:
    std::string m_what;
};

CameraState readCamera(const Reader& r, const QJsonObject& o, const QString& path) {
    CameraState c;
    c.valid = r.boolean(o, "valid", path, false);
    c.position = r.vec3(o, "position", path, c.position);
    c.focalPoint = r.vec3(o, "focalPoint", path, c.focalPoint);
    c.viewUp = r.vec3(o, "viewUp", path, c.viewUp);
    c.viewAngle = r.number(o, "viewAngle", path, c.viewAngle, 1.0, 170.0);
    if (c.valid && ((c.position - c.focalPoint).norm() <= 0 || c.viewUp.norm() <= 0))
        r.fail(path, "is degenerate (position equals focal point, or no up vector)");
    return c;
}

uint32_t readIndex(const Reader& r, const QJsonValue& v, const QString& path) {
    const double d = v.toDouble(-1);
    if (!v.isDouble() || d < 0 || d > 4e9 || d != std::floor(d))
        r.fail(path, "must be a vertex index");
    return uint32_t(d);
}

// False for a record of the earlier format (the fold then loads baked).
bool readFoldRecord(const Reader& r, const QJsonObject& o, const QString& path, Fold& f) {
    if (!o.contains("format")) return false;
    if (r.number(o, "format", path, 2, 2, 2) != 2) return false;
    const QJsonArray chain = r.array(o, "chain", path), band = r.array(o, "band", path),
                     origins = r.array(o, "origins", path), normals = r.array(o, "normals", path),
                     along = r.array(o, "along", path), across = r.array(o, "across", path),
                     sides = r.array(o, "sides", path), pressure = r.array(o, "pressure", path);
    if (origins.size() != band.size() || normals.size() != band.size() ||
        along.size() != band.size() || across.size() != band.size() ||
        sides.size() != band.size() || (!pressure.isEmpty() && pressure.size() != band.size()))
        r.fail(path, "has band arrays of different lengths");
    f.length = r.number(o, "length", path, 0, 0, 1e9);
    auto vec3At = [&](const QJsonArray& a, int i, const char* name) {
        const auto t = r.triple(a[i], QString("%1.%2[%3]").arg(path, name).arg(i));
        return Vec3(t[0], t[1], t[2]);
    };
    auto numberAt = [&](const QJsonArray& a, int i, const char* name, double lo, double hi) {
        const double v = a[i].toDouble(std::nan(""));
        if (!a[i].isDouble() || !(v >= lo && v <= hi))
            r.fail(QString("%1.%2[%3]").arg(path, name).arg(i),
                   "must be a number in [" + messageNumber(lo) + ", " + messageNumber(hi) + "]");
        return v;
    };
    for (int i = 0; i < chain.size(); ++i)
        f.chain.push_back(readIndex(r, chain[i], QString("%1.chain[%2]").arg(path).arg(i)));
    for (int i = 0; i < band.size(); ++i) {
        f.band.push_back(readIndex(r, band[i], QString("%1.band[%2]").arg(path).arg(i)));
        f.origins.push_back(vec3At(origins, i, "origins"));
        const Vec3 n = vec3At(normals, i, "normals");
        if (std::abs(n.norm() - 1) > 1e-3)
            r.fail(QString("%1.normals[%2]").arg(path).arg(i), "must be a unit vector");
        f.normals.push_back(n);
        f.along.push_back(numberAt(along, i, "along", 0, f.length * (1 + 1e-9)));
        f.across.push_back(numberAt(across, i, "across", 0, 1e9));
        const Vec3 side = vec3At(sides, i, "sides");
        if (side.norm() > 1 + 1e-3)
            r.fail(QString("%1.sides[%2]").arg(path).arg(i), "must be a unit vector or zero");
        f.sides.push_back(side);
        if (!pressure.isEmpty()) f.pressure.push_back(numberAt(pressure, i, "pressure", 1e-9, 1));
    }
    if (f.band.empty()) r.fail(path, "has an empty band");
    return true;
}

// A record must fit the mesh it was saved with; the profile must be one the builder accepts.
void checkFoldRecord(const Reader& r, const Fold& f, size_t vertices, const QString& path) {
    if (!f.editable()) return;
    try {
        validateProfile(f.profile);
    } catch (const InvalidInputError& e) {
        r.fail(path, e.what());
    }
    auto in = [&](uint32_t v) { return v < vertices; };
    const bool ok = std::all_of(f.chain.begin(), f.chain.end(), in) &&
                    std::all_of(f.band.begin(), f.band.end(), in);
    if (!ok) r.fail(path, "refers to vertices the mesh does not have");
}

// ---- zip helpers ----------------------------------------------------------------------------

struct ZipCloser {
    void operator()(zip_t* z) const { zip_discard(z); }
};

// What an entry may inflate to, known before it is inflated: at most `bytes` (exactly, for an
// entry whose size its own header states), and why, for the message.
struct EntryBound {
    zip_uint64_t bytes = kMaxEntryBytes;
    std::string reason = "an entry is at most 2 GB";
    bool exact = false;
};

zip_int64_t locateEntry(zip_t* za, const char* name, const std::string& what, bool required,
                        zip_stat_t& st) {
    const zip_int64_t idx = zip_name_locate(za, name, 0);
    if (idx < 0) {
        if (required) throw FileFormatError(what + ": the project has no '" + name + "' entry");
        return idx;
    }
    zip_stat_init(&st);
    if (zip_stat_index(za, zip_uint64_t(idx), 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE))
        throw FileFormatError(what + ": cannot read the size of '" + name + "'");
    return idx;
}

// The first bytes of an entry (its header), inflated alone; the CRC is checked by readEntry.
std::string readEntryHead(zip_t* za, const char* name, const std::string& what, size_t n) {
    zip_stat_t st;
    const zip_int64_t idx = locateEntry(za, name, what, true, st);
    zip_file_t* zf = zip_fopen_index(za, zip_uint64_t(idx), 0);
    if (!zf)
        throw FileFormatError(what + ": cannot open '" + name + "' (" + zip_strerror(za) + ")");
    std::string head(std::min<zip_uint64_t>(n, st.size), '\0');
    const zip_int64_t got = head.empty() ? 0 : zip_fread(zf, head.data(), head.size());
    zip_fclose(zf);
    if (got < 0 || size_t(got) != head.size())
        throw FileFormatError(what + ": '" + name + "' is truncated or corrupt");
    return head;
}

std::string readEntry(zip_t* za, const char* name, const std::string& what, bool required,
                      const EntryBound& bound = {}) {
    zip_stat_t st;
    const zip_int64_t idx = locateEntry(za, name, what, required, st);
    if (idx < 0) return {};
    // Before inflating: no entry is larger than its kind can be, and none inflates more than
    // kMaxInflation times (deflate's own limit is about 1030; a bomb of 2 MB that inflates to
    // gigabytes took 40 s and 4 GB).
    if (st.size > bound.bytes || (bound.exact && st.size != bound.bytes))
        throw FileFormatError(what + ": '" + name + "' would inflate to " +
                              std::to_string(st.size) + " bytes, but " + bound.reason +
                              " (damaged, or a zip bomb)");
    if ((st.valid & ZIP_STAT_COMP_SIZE) && st.size > kInflationFloor &&
        st.size / std::max<zip_uint64_t>(st.comp_size, 1) > kMaxInflation)
        throw FileFormatError(what + ": entry '" + name + "' would inflate " +
                              std::to_string(st.size / std::max<zip_uint64_t>(st.comp_size, 1)) +
                              " times, to " + std::to_string(st.size >> 20) +
                              " MB (a zip bomb, or damaged)");
    zip_file_t* zf = zip_fopen_index(za, zip_uint64_t(idx), 0);
    if (!zf)
        throw FileFormatError(what + ": cannot open '" + name + "' (" + zip_strerror(za) + ")");
    std::string data(size_t(st.size), '\0');
    zip_int64_t got = st.size ? zip_fread(zf, data.data(), st.size) : 0;
    // libzip checks an entry's CRC when a read reaches its end, which reading exactly its size
    // never does: one more byte must find the end, checked.
    char past = 0;
    const zip_int64_t end = got >= 0 ? zip_fread(zf, &past, 1) : 0;
    const std::string why = end < 0 ? zip_file_strerror(zf) : "";
    zip_fclose(zf);
    if (got < 0 || zip_uint64_t(got) != st.size)
        throw FileFormatError(what + ": '" + name + "' is truncated or corrupt");
    if (end != 0)
        throw FileFormatError(what + ": '" + name + "' is damaged (" +
                              (end < 0 ? why : std::string("longer than its size")) +
                              "): its checksum does not match what was saved");
    return data;
}

// A mesh entry is exactly as large as its header's counts say: checked on the header alone,
// before the rest is inflated.
MeshSnapshot readMeshEntry(zip_t* za, const std::string& entry, const std::string& what) {
    const std::string name = what + ": " + entry;
    const uint64_t size =
        encodedMeshSize(readEntryHead(za, entry.c_str(), what, kEncodedMeshHeader), name);
    return decodeMesh(
        readEntry(za, entry.c_str(), what, true,
                  {size, "its header's counts need exactly " + std::to_string(size), true}),
        name);
}

}  // namespace

std::string encodeProjectArchive(const std::vector<std::pair<std::string, std::string>>& entries) {
    // Images are compressed already. The rest is deflated at zlib's fastest level: on a
    // 2-million-face mesh the default level took 8.4 s of a 12.6 s conversion to a project, for
    // a file 6% smaller (docs/RELIABILITY.md).
    std::vector<ZipEntry> zip;
    for (const auto& [name, data] : entries)
        zip.push_back({name, data, name != "thumbnail.png" && name != "overlay.image"});
    return encodeZip(zip);
}

std::string encodeProject(const ClothMesh& mesh, const ProjectState& state,
                          const std::string& thumbnailPng) {
    // Every buffer handed to libzip must outlive zip_close.
    std::vector<std::pair<std::string, std::string>> entries;
    entries.emplace_back(
        "manifest.json",
        QJsonDocument(manifest(state, !thumbnailPng.empty())).toJson().toStdString());
    entries.emplace_back("mesh.dmsh", encodeMesh(takeSnapshot(mesh)));
    for (size_t i = 0; i < state.colliders.size(); ++i) {
        const Collider& c = state.colliders[i];
        if (c.type != ColliderType::Mesh) continue;
        MeshSnapshot body;
        body.points = c.points;
        body.faces = c.faces;
        entries.emplace_back("bodies/" + std::to_string(i) + ".dmsh", encodeMesh(body));
    }
    if (!thumbnailPng.empty()) entries.emplace_back("thumbnail.png", thumbnailPng);
    if (!state.overlay.empty())
        entries.emplace_back("overlay.image",
                             std::string(state.overlay.image->begin(), state.overlay.image->end()));

    return encodeProjectArchive(entries);
}

ProjectData decodeProject(std::string_view bytes, const std::string& what,
                          const ImportProgress& progress) {
    // Coarse steps: the mesh entry and its restoring are nearly all of the work.
    const auto step = [&progress](double f) {
        if (progress && !progress(f)) throw OperationCancelled();
    };
    if (bytes.empty()) throw FileFormatError(what + ": the file is empty");
    zip_error_t err;
    zip_error_init(&err);
    zip_source_t* src = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &err);
    if (!src) throw FileFormatError(what + ": cannot read the file");
    zip_t* raw = zip_open_from_source(src, ZIP_RDONLY | ZIP_CHECKCONS, &err);
    if (!raw) {
        zip_source_free(src);
        if (zip_error_code_zip(&err) == ZIP_ER_EXISTS)
            throw FileFormatError(what +
                                  ": the project holds two entries of one name (damaged, or put "
                                  "together by hand)");
        throw FileFormatError(what + ": not a Drapery project (not a valid zip container: " +
                              zip_error_strerror(&err) + ")");
    }
    std::unique_ptr<zip_t, ZipCloser> za(raw);

    const QJsonObject m =
        parseJsonObject(readEntry(za.get(), "manifest.json", what, true,
                                  {kMaxManifestBytes, "a manifest is at most 64 MB"}),
                        what + ": manifest.json");
    Reader r(what);
    if (m.value("format").toString() != "drapery-project")
        throw FileFormatError(what + ": manifest.json does not describe a Drapery project");
    if (!m.value("version").isDouble()) r.fail("version", "must be a number");
    const int version = m.value("version").toInt();
    if (version > kProjectFormatVersion)
        throw FileFormatError(what + ": the project was saved by a newer Drapery (format " +
                              std::to_string(version) + "; this version reads up to " +
                              std::to_string(kProjectFormatVersion) + ")");
    if (version < 1) r.fail("version", "is invalid");

    ProjectData out;
    ProjectState& s = out.state;
    s.importedUp = r.string(m, "importedUp", "", "+y");
    if (!parseUpAxis(s.importedUp))
        r.fail("importedUp", "must be one of +x, -x, +y, -y, +z, -z, not '" + s.importedUp + "'");
    s.importedUp = parseUpAxis(s.importedUp)->name();
    const QJsonObject cloth = r.object(m, "cloth", "");
    ClothParams& p = s.cloth;
    const QString cp = "cloth";
    // The scalars by the parameter table (projects from before a parameter existed take its
    // default); the same limits and words as the solver, the panel and the CLI.
    for (const ClothParamSpec& spec : clothParamTable()) {
        const double v = r.number(cloth, spec.key, cp, spec.get(p));
        if (!spec.accepts(v)) r.fail(cp + "." + spec.key, "is refused: " + spec.refusal());
        spec.set(p, v);
    }
    p.gravity = r.vec3(cloth, "gravity", cp, p.gravity);
    p.windDirection = r.vec3(cloth, "windDirection", cp, p.windDirection);
    p.restFromStoredMesh = r.boolean(cloth, "restFromStoredMesh", cp, p.restFromStoredMesh);
    p.selfCollision = r.boolean(cloth, "selfCollision", cp, p.selfCollision);
    try {
        validateClothParams(p);
    } catch (const InvalidInputError& e) {
        r.fail(cp, std::string("is refused: ") + e.what());
    }

    const QJsonArray colliders = r.array(m, "colliders", "");
    for (int i = 0; i < colliders.size(); ++i) {
        const QString path = QString("colliders[%1]").arg(i);
        if (!colliders[i].isObject()) r.fail(path, "must be an object");
        const QJsonObject o = colliders[i].toObject();
        Collider c;
        const std::string type = r.string(o, "type", path, "");
        if (type == "plane")
            c.type = ColliderType::Plane;
        else if (type == "sphere")
            c.type = ColliderType::Sphere;
        else if (type == "capsule")
            c.type = ColliderType::Capsule;
        else if (type == "mesh")
            c.type = ColliderType::Mesh;
        else
            r.fail(path + ".type", "must be plane, sphere, capsule or mesh");
        c.name = r.string(o, "name", path, "");
        c.enabled = r.boolean(o, "enabled", path, true);
        c.a = r.vec3(o, "a", path, c.a);
        c.b = r.vec3(o, "b", path, c.b);
        c.radius = r.number(o, "radius", path, c.radius, 0.0, 1e6);
        if (c.type == ColliderType::Mesh) {
            const std::string entry = r.string(o, "body", path, "");
            if (entry.empty()) r.fail(path + ".body", "is missing");
            MeshSnapshot body = readMeshEntry(za.get(), entry, what);
            c.points = std::move(body.points);
            c.faces = std::move(body.faces);
        }
        s.colliders.push_back(std::move(c));
    }

    const QJsonArray folds = r.array(m, "folds", "");
    for (int i = 0; i < folds.size(); ++i) {
        const QString path = QString("folds[%1]").arg(i);
        if (!folds[i].isObject()) r.fail(path, "must be an object");
        const QJsonObject o = folds[i].toObject();
        Fold f;
        f.id = int32_t(r.number(o, "id", path, 0, 0, 2e9));
        f.convex = r.boolean(o, "convex", path, true);
        f.height = r.number(o, "height", path, 0, 0, 1e6);
        f.width = r.number(o, "width", path, 0, 0, 1e6);
        f.profile.preset = r.string(o, "preset", path, f.profile.preset);
        if (f.profile.preset != "triangle" && f.profile.preset != "round" &&
            f.profile.preset != "slim" && f.profile.preset != "custom")
            r.fail(path + ".preset", "must be triangle, round, slim or custom, not '" +
                                         f.profile.preset.substr(0, 40) + "'");
        // One Delete Fold removed every list entry with the id.
        for (const Fold& earlier : s.folds)
            if (earlier.id == f.id)
                r.fail(path + ".id", "repeats the id " + std::to_string(f.id) +
                                         " of an earlier fold (each fold has its own)");
        const QJsonArray controls = r.array(o, "controls", path);
        if (o.contains("controls")) {
            f.profile.controls.clear();
            for (int k = 0; k < controls.size(); ++k) {
                const QJsonArray pair = controls[k].toArray();
                if (!controls[k].isArray() || pair.size() != 2 || !pair[0].isDouble() ||
                    !pair[1].isDouble())
                    r.fail(QString("%1.controls[%2]").arg(path).arg(k), "must be [r1, r2]");
                f.profile.controls.push_back({pair[0].toDouble(), pair[1].toDouble()});
            }
        }
        const QJsonArray stroke = r.array(o, "stroke", path);
        for (int k = 0; k < stroke.size(); ++k) {
            auto t = r.triple(stroke[k], QString("%1.stroke[%2]").arg(path).arg(k));
            f.stroke.emplace_back(t[0], t[1], t[2]);
        }
        f.taper = r.number(o, "taper", path, kDefaultFoldTaper, 0, 0.5);
        f.pressureWidth = r.boolean(o, "pressureWidth", path, false);
        const QJsonArray pressure = r.array(o, "pressure", path);
        for (int k = 0; k < pressure.size(); ++k) {
            const double v = pressure[k].toDouble(-1);
            if (!pressure[k].isDouble() || !(v > 0 && v <= 1))
                r.fail(QString("%1.pressure[%2]").arg(path).arg(k), "must lie in (0, 1]");
            f.strokePressure.push_back(v);
        }
        if (!f.strokePressure.empty() && f.strokePressure.size() != f.stroke.size())
            r.fail(path + ".pressure", "must have one value per stroke point");
        f.baked = r.boolean(o, "baked", path, false);
        f.bakedBy = r.string(o, "bakedBy", path, "");
        f.flipNormal = r.boolean(o, "flipNormal", path, false);
        f.closed = r.boolean(o, "closed", path, false);
        if (o.contains("record") && !f.baked &&
            !readFoldRecord(r, r.object(o, "record", path), path + ".record", f))
            bakeFold(f, "it was made by an earlier Drapery, whose folds this one cannot edit");
        s.folds.push_back(std::move(f));
    }

    s.camera = readCamera(r, r.object(m, "camera", ""), "camera");
    const QJsonArray bookmarks = r.array(m, "bookmarks", "");
    for (int i = 0; i < bookmarks.size(); ++i) {
        const QString path = QString("bookmarks[%1]").arg(i);
        if (!bookmarks[i].isObject()) r.fail(path, "must be an object");
        const QJsonObject o = bookmarks[i].toObject();
        s.bookmarks.push_back({r.string(o, "name", path, ""),
                               readCamera(r, r.object(o, "camera", path), path + ".camera")});
    }
    const QJsonObject render = r.object(m, "render", "");
    RenderSettings& rs = s.render;
    const QString rp = "render";
    const std::string style = r.string(render, "style", rp, "shaded");
    if (style == "shaded")
        rs.style = RenderStyle::Shaded;
    else if (style == "flat")
        rs.style = RenderStyle::Flat;
    else if (style == "toon")
        rs.style = RenderStyle::Toon;
    else if (style == "lineart")
        rs.style = RenderStyle::LineArt;
    else
        r.fail("render.style", "must be shaded, flat, toon or lineart");
    rs.background = r.color(render, "background", rp, rs.background);
    rs.transparentBackground = r.boolean(render, "transparentBackground", rp, false);
    rs.clothFront = r.color(render, "clothFront", rp, rs.clothFront);
    rs.clothBack = r.color(render, "clothBack", rp, rs.clothBack);
    rs.lightAzimuth = r.number(render, "lightAzimuth", rp, rs.lightAzimuth, -360, 360);
    rs.lightElevation = r.number(render, "lightElevation", rp, rs.lightElevation, -90, 90);
    rs.lightIntensity = r.number(render, "lightIntensity", rp, rs.lightIntensity, 0, 10);
    rs.wireframe = r.boolean(render, "wireframe", rp, false);
    rs.ambientOcclusion = r.boolean(render, "ambientOcclusion", rp, rs.ambientOcclusion);
    rs.foldLines = r.boolean(render, "foldLines", rp, rs.foldLines);
    rs.drapeLines = r.boolean(render, "drapeLines", rp, rs.drapeLines);
    rs.toonBands = int(r.number(render, "toonBands", rp, rs.toonBands, 2, 8));
    rs.toonSoftness = r.number(render, "toonSoftness", rp, rs.toonSoftness, 0, 1);
    rs.castShadows = r.boolean(render, "castShadows", rp, rs.castShadows);

    if (m.contains("overlay")) {
        const QJsonObject o = r.object(m, "overlay", "");
        const QString op = "overlay";
        const std::string entry = r.string(o, "image", op, "");
        if (entry.empty()) r.fail("overlay.image", "is missing");
        const std::string bytes =
            readEntry(za.get(), entry.c_str(), what, true,
                      {kMaxSketchImageBytes, "a sketch image is at most 512 MB"});
        auto image = std::make_shared<std::vector<uint8_t>>(bytes.begin(), bytes.end());
        try {
            checkSketchImageHeader(*image);
        } catch (const FileFormatError& e) {
            throw FileFormatError(what + ": the sketch overlay '" + entry + "' is unusable (" +
                                  e.what() + ")");
        }
        s.overlay.image = std::move(image);
        s.overlay.name = r.string(o, "name", op, "");
        OverlayPlacement& pl = s.overlay.placement;
        pl.offsetX = r.number(o, "offsetX", op, 0, -100, 100);
        pl.offsetY = r.number(o, "offsetY", op, 0, -100, 100);
        pl.scale = r.number(o, "scale", op, 1, 1e-3, 1e3);
        pl.opacity = r.number(o, "opacity", op, 0.5, 0, 1);
        s.overlay.visible = r.boolean(o, "visible", op, true);
    }

    const std::string meshEntry = r.string(m, "mesh", "", "mesh.dmsh");
    step(0.1);
    MeshSnapshot snap = readMeshEntry(za.get(), meshEntry, what);
    step(0.6);
    if (snap.faces.empty()) throw FileFormatError(what + ": the project's mesh has no faces");
    for (size_t i = 0; i < s.folds.size(); ++i)
        checkFoldRecord(r, s.folds[i], snap.points.size(), QString("folds[%1].record").arg(i));
    try {
        restoreSnapshot(out.mesh, snap);
    } catch (const TopologyError& e) {
        throw FileFormatError(what + ": the project's mesh is corrupt (" + e.what() + ")");
    }
    step(1);
    return out;
}

void saveProject(const std::string& path, const ClothMesh& mesh, const ProjectState& state,
                 const std::string& thumbnailPng) {
    atomicWriteFile(path, encodeProject(mesh, state, thumbnailPng), AtomicWriteOptions{true});
}

bool isProjectPath(const std::string& path) {
    const std::string ext = lowerExtension(path);
    return ext == ".drapery" || ext == ".drapery~";
}

ProjectData loadProject(const std::string& path, const ImportProgress& progress) {
    const std::string bytes = readWholeFile(path, kMaxProjectBytes);
    if (!progress) return decodeProject(bytes, path);
    if (!progress(0.15)) throw OperationCancelled();
    return decodeProject(bytes, path, [&progress](double f) { return progress(0.15 + 0.85 * f); });
}

void turnImport(ProjectData& data, const UpAxis& up) {
    data.state.importedUp = up.name();
    if (up.turns() == 0) return;
    turnMesh(data.mesh, up.turnAxis(), up.turns());
    for (Collider& c : data.state.colliders) {
        if (c.type == ColliderType::Plane) continue;
        c.a = quarterTurn(c.a, up.turnAxis(), up.turns());
        c.b = quarterTurn(c.b, up.turnAxis(), up.turns());
        for (Vec3& p : c.points) p = quarterTurn(p, up.turnAxis(), up.turns());
    }
}

namespace {

// The unit of a new import: the one the file states, else the guess from its size.
void setImportUnit(ProjectData& data, double statedMetres, const std::string& format,
                   std::string& units) {
    std::ostringstream note;
    note.precision(4);
    if (statedMetres > 0) {
        data.state.cloth.metresPerUnit = statedMetres;
        if (const LengthUnit* u = findLengthUnit(statedMetres))
            note << "read in " << u->name;
        else
            note << "read in units of " << statedMetres << " m";
        note << " (the " << format << " file says so)";
        units = note.str();
        return;
    }
    // Garment tools export in millimetres or centimetres as often as in metres; simulated as
    // metres, a 1700 mm dress would be a 1.7 km one falling in slow motion.
    const MeshStats stats = computeStats(data.mesh);
    const LengthUnit& unit = guessLengthUnit(stats);
    data.state.cloth.metresPerUnit = unit.metres;
    const Vec3 size = stats.bboxMax - stats.bboxMin;
    note << "read in " << unit.name << " (the mesh is " << std::max({size[0], size[1], size[2]})
         << " units across)";
    units = note.str();
}

}  // namespace

ProjectData importAsProject(const std::string& path, ImportReport& report, std::string& units,
                            const ImportProgress& progress, const std::optional<UpAxis>& up) {
    if (isSceneFile(path)) {
        const Scene scene = readScene(path, progressShare(progress, 0, 0.4));
        return sceneAsProject(scene, guessRoles(scene), path, report, units,
                              progressShare(progress, 0.4, 1), up);
    }
    ProjectData data{importMesh(path, report, progress), {}};
    turnImport(data, up.value_or(UpAxis{}));
    setImportUnit(data, 0, {}, units);
    return data;
}

ProjectData sceneAsProject(const Scene& scene, const std::vector<MeshRole>& roles,
                           const std::string& path, ImportReport& report, std::string& units,
                           const ImportProgress& progress, const std::optional<UpAxis>& up) {
    if (scene.meshes.empty())
        throw FileFormatError(path + ": the " + scene.format + " file holds no triangle mesh");
    if (roles.size() != scene.meshes.size())
        throw InvalidInputError("a role is needed for each of the file's " +
                                std::to_string(scene.meshes.size()) + " meshes");
    std::vector<std::string> cloth, bodies;
    for (size_t i = 0; i < roles.size(); ++i) {
        if (roles[i] == MeshRole::Cloth) cloth.push_back("'" + scene.meshes[i].name + "'");
        if (roles[i] == MeshRole::Body) bodies.push_back("'" + scene.meshes[i].name + "'");
    }
    if (cloth.empty()) throw InvalidInputError("choose at least one of the file's meshes as cloth");
    ProjectData data;
    try {
        data.mesh = buildClothMesh(mergedSoup(scene, roles, MeshRole::Cloth), report, progress);
    } catch (const FileFormatError& e) {
        throw FileFormatError(path + ": " + e.what());
    }
    for (size_t i = 0; i < roles.size(); ++i) {
        if (roles[i] != MeshRole::Body) continue;
        const SceneMesh& m = scene.meshes[i];
        Collider c;
        c.type = ColliderType::Mesh;
        c.name = m.name;
        try {
            ImportReport bodyReport;
            std::vector<MeshRole> only(roles.size(), MeshRole::Ignore);
            only[i] = MeshRole::Body;
            const MeshSnapshot s =
                takeSnapshot(buildClothMesh(mergedSoup(scene, only, MeshRole::Body), bodyReport));
            c.points = s.points;
            c.faces = s.faces;
            ColliderSet check({c});  // a body the solver could not use is refused now
        } catch (const DraperyError& e) {
            report.notes.push_back("left out the body '" + m.name + "': " + e.what());
            continue;
        }
        data.state.colliders.push_back(std::move(c));
    }
    if (scene.meshes.size() > 1) {
        auto list = [](const std::vector<std::string>& names) {
            std::string out;
            for (size_t i = 0; i < names.size(); ++i)
                out += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
            return out;
        };
        std::string note = std::to_string(scene.meshes.size()) + " meshes: " + list(cloth) +
                           (cloth.size() > 1 ? " merged into the cloth" : " as the cloth");
        if (!bodies.empty())
            note += ", " + list(bodies) + (bodies.size() > 1 ? " as bodies" : " as a body");
        const size_t left = scene.meshes.size() - cloth.size() - bodies.size();
        if (left) note += ", " + std::to_string(left) + " left out";
        report.notes.push_back(note);
    }
    const std::optional<UpAxis> stated = parseUpAxis(scene.up);
    turnImport(data, up ? *up : stated.value_or(UpAxis{}));
    setImportUnit(data, scene.metresPerUnit, scene.format, units);
    return data;
}

QJsonObject parseJsonObject(const std::string& json, const std::string& what) {
    QJsonParseError perr;
    const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(json), &perr);
    if (perr.error != QJsonParseError::NoError)
        throw FileFormatError(what + ": not valid JSON (" + perr.errorString().toStdString() +
                              " at byte " + std::to_string(perr.offset) + ")");
    if (!doc.isObject())
        throw FileFormatError(what + ": holds a JSON " + (doc.isArray() ? "array" : "value") +
                              " where an object ({...}) belongs");
    return doc.object();
}

std::string cameraToJson(const CameraState& camera) {
    return QJsonDocument(cameraObject(camera)).toJson().toStdString();
}

CameraState cameraFromJson(const std::string& json, const std::string& what) {
    Reader r(what);
    QJsonObject o = parseJsonObject(json, what);
    if (o.contains("camera") && o.value("camera").isObject()) o = o.value("camera").toObject();
    CameraState c = readCamera(r, o, "camera");
    if (!o.contains("valid")) c.valid = true;
    return c;
}

}  // namespace drapery
