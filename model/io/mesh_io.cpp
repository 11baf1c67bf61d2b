#include "io/mesh_io.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <tuple>

#include "errors.h"
#include "io/atomic_file.h"
#include "io/gltf_writer.h"
#include "io/mesh_readers.h"
#include "io/om_reader.h"
#include "io/scene_import.h"
#include "io/seam_zip.h"

namespace drapery {

namespace {

// What no cloth holds: coordinates beyond 1e15, and polygons of more than 4096 corners (a
// polygon becomes a fan of triangles around its first corner, and building the mesh around a
// vertex costs its valence: a million corners took 149 s).
constexpr double kMaxCoordinate = 1e15;
constexpr size_t kMaxPolygonCorners = 4096;

// OpenMesh's readers and writers chat on their log streams; Drapery reports findings itself.
void quietOpenMesh() {
    static const bool done = [] {
        omlog().disable();
        omout().disable();
        return true;
    }();
    (void)done;
}

struct DoubleTraits : OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;
    using Normal = OpenMesh::Vec3d;
};
using PolyMeshD = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;

std::string plural(size_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

// Garments from other tools often arrive as separate panels whose seam vertices coincide, or with
// vertices duplicated along texture seams; simulated as they are, the panels would fall apart.
// Vertices closer than a tolerance are welded: 1e-5 of the bounding-box diagonal (20 µm on a 2 m
// garment, above the round-off of six written decimals or of single precision), and never more
// than 5% of the shorter of the two vertices' shortest edges, so a fine mesh's real short edges
// and cloth layers lying close together stay apart (edges under 1e-9 of the diagonal do not
// count: they join duplicates within one face, left to the degenerate-face check). Returns, per
// point, the point it is welded to (the nearest earlier point that stays; itself if none), and
// how many points were welded away.
size_t weldCoincidentPoints(const PolygonSoup& soup, std::vector<int64_t>& representative) {
    const size_t n = soup.points.size();
    representative.resize(n);
    for (size_t i = 0; i < n; ++i) representative[i] = int64_t(i);
    Vec3 lo = soup.points[0], hi = soup.points[0];
    for (const auto& p : soup.points) {
        lo.minimize(p);
        hi.maximize(p);
    }
    const double tolerance = 1e-5 * (hi - lo).norm();
    if (!(tolerance > 0)) return 0;

    std::vector<double> shortest(n, std::numeric_limits<double>::infinity());
    for (size_t fi = 0; fi < soup.faceCount(); ++fi) {
        const auto f = soup.face(fi);
        for (size_t k = 0; k < f.size(); ++k) {
            const int64_t a = f[k], b = f[(k + 1) % f.size()];
            const double length = (soup.points[size_t(a)] - soup.points[size_t(b)]).norm();
            if (length < 1e-4 * tolerance) continue;
            shortest[size_t(a)] = std::min(shortest[size_t(a)], length);
            shortest[size_t(b)] = std::min(shortest[size_t(b)], length);
        }
    }

    // Each point is welded to the nearest earlier point within reach that was not itself welded,
    // found through a hashed grid of cells 2 × tolerance wide: a partner then lies in the point's
    // own cell or in the neighbour on its nearer side along each axis, 8 cells in all. Buckets
    // are chains through flat arrays; only unwelded points enter them, so a pile of coincident
    // points stays one entry, and a walk stops after kMaxChain entries, which bounds the work
    // on a hostile file that crowds many distinct points into one cell.
    constexpr int kMaxChain = 64;
    const double cell = 2 * tolerance;
    size_t buckets = 1;
    while (buckets < 2 * n) buckets *= 2;
    std::vector<int64_t> head(buckets, -1), next(n, -1);
    auto bucketOf = [&](int64_t x, int64_t y, int64_t z) {
        const uint64_t h =
            uint64_t(x) * 73856093u ^ uint64_t(y) * 19349663u ^ uint64_t(z) * 83492791u;
        return size_t(h & (buckets - 1));
    };
    size_t welded = 0;
    for (size_t i = 0; i < n; ++i) {
        const Vec3& p = soup.points[i];
        int64_t c[3], side[3];
        for (int k = 0; k < 3; ++k) {
            const double u = (p[k] - lo[k]) / cell;  // box-relative, so below 5e4 + 1
            c[k] = int64_t(std::floor(u));
            side[k] = u - double(c[k]) < 0.5 ? -1 : 1;
        }
        int64_t best = -1;
        double bestDistance = 0;
        for (int corner = 0; corner < 8; ++corner) {
            const size_t b =
                bucketOf(c[0] + ((corner & 1) ? side[0] : 0), c[1] + ((corner & 2) ? side[1] : 0),
                         c[2] + ((corner & 4) ? side[2] : 0));
            int walked = 0;
            for (int64_t j = head[b]; j >= 0 && walked < kMaxChain; j = next[size_t(j)], ++walked) {
                const double d = (soup.points[size_t(j)] - p).norm();
                const double limit =
                    std::min(tolerance, 0.05 * std::min(shortest[i], shortest[size_t(j)]));
                if (d > limit ||
                    (best >= 0 && (d > bestDistance || (d == bestDistance && j > best))))
                    continue;
                best = j;
                bestDistance = d;
            }
        }
        if (best >= 0) {
            representative[i] = best;
            ++welded;
            continue;
        }
        const size_t b = bucketOf(c[0], c[1], c[2]);
        next[i] = head[b];
        head[b] = int64_t(i);
    }
    return welded;
}

// Which triangles repeat an earlier one's three vertices (in any order). Triangles are grouped by
// their smallest vertex (a counting sort, O(n)); a group is as large as that vertex's valence, and
// is sorted by the other two vertices, so a hostile fan of a million faces costs n log n, not n².
std::vector<bool> repeatedTriangles(const std::vector<std::array<int64_t, 3>>& tris,
                                    size_t vertices) {
    std::vector<std::array<int64_t, 3>> keys(tris.size());
    std::vector<uint32_t> start(vertices + 1, 0);
    for (size_t i = 0; i < tris.size(); ++i) {
        keys[i] = tris[i];
        std::sort(keys[i].begin(), keys[i].end());
        ++start[size_t(keys[i][0]) + 1];
    }
    for (size_t v = 0; v < vertices; ++v) start[v + 1] += start[v];
    std::vector<uint32_t> order(tris.size()), fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < tris.size(); ++i) order[fill[size_t(keys[i][0])]++] = uint32_t(i);
    std::vector<bool> repeated(tris.size(), false);
    for (size_t v = 0; v < vertices; ++v) {
        const auto begin = order.begin() + start[v], end = order.begin() + start[v + 1];
        if (end - begin < 2) continue;
        // By the other two corners, then by position in the file, so the first one stays.
        std::sort(begin, end, [&](uint32_t a, uint32_t b) {
            return std::tie(keys[a][1], keys[a][2], a) < std::tie(keys[b][1], keys[b][2], b);
        });
        for (auto it = begin + 1; it != end; ++it)
            if (keys[*it][1] == keys[*(it - 1)][1] && keys[*it][2] == keys[*(it - 1)][2])
                repeated[*it] = true;
    }
    return repeated;
}

}  // namespace

const std::vector<std::string>& supportedMeshExtensions() {
    static const std::vector<std::string> exts{".obj",  ".ply", ".off", ".stl", ".om",
                                               ".gltf", ".glb", ".fbx", ".dae"};
    return exts;
}

const std::vector<std::string>& exportMeshExtensions() {
    static const std::vector<std::string> exts{".obj", ".ply", ".off", ".stl",
                                               ".om",  ".glb", ".gltf"};
    return exts;
}

uint64_t checkedMeshFileSize(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw FileFormatError(path + ": is a folder, not a mesh file");
    if (!fs::is_regular_file(path, ec)) throw FileFormatError(path + ": no such file");
    const uint64_t size = fs::file_size(path, ec);
    if (ec) throw FileFormatError(path + ": cannot read (" + ec.message() + ")");
    if (size == 0) throw FileFormatError(path + ": the file is empty");
    if (size > kMaxMeshFile)
        throw FileFormatError(path + ": the file is larger than 2 GB (" + std::to_string(size) +
                              " bytes); Drapery reads meshes of up to 2 GB");
    return size;
}

ImportProgress progressShare(const ImportProgress& progress, double from, double to) {
    if (!progress) return {};
    return [&progress, from, to](double f) { return progress(from + (to - from) * f); };
}

PolygonSoup readPolygonSoup(const std::string& path, const ImportProgress& progress) {
    quietOpenMesh();
    checkedMeshFileSize(path);
    const std::string ext = lowerExtension(path);
    const auto& exts = supportedMeshExtensions();
    if (std::find(exts.begin(), exts.end(), ext) == exts.end())
        throw FileFormatError(path + ": unknown mesh format '" + ext +
                              "' (Drapery reads .obj, .ply, .off, .stl, .om, .gltf, .glb, " +
                              ".fbx and .dae)");
    // glTF, FBX and COLLADA: assimp in its own process (scene_import.h); the open pieces of a
    // scene are the cloth (importAsProject also gives its closed meshes to the bodies).
    if (isSceneFile(path)) {
        const Scene scene = readScene(path, progress);
        return mergedSoup(scene, guessRoles(scene), MeshRole::Cloth);
    }

    // Mesh files are read whole: the readers check every element against the bytes there are.
    const std::string bytes = readWholeFile(path, kMaxMeshFile);
    if (ext == ".obj") return readObjSoup(bytes, path, progress);
    if (ext == ".off") return readOffSoup(bytes, path, progress);
    if (ext == ".ply") return readPlySoup(bytes, path, progress);
    if (ext == ".stl") return readStlSoup(bytes, path, progress);
    // Our own reader: OpenMesh's trusts the file's halfedge indices (see om_reader.h).
    return readOmSoup(bytes, path);
}

namespace {

// buildClothMesh, with the seams zipped (and the result built again) when `zip` is set.
ClothMesh buildMesh(const PolygonSoup& soup, ImportReport& report, const ImportProgress& progress,
                    bool zip) {
    if (soup.points.empty()) throw FileFormatError("the mesh has no vertices");
    if (soup.faceCount() == 0) throw FileFormatError("the mesh has no faces (a point cloud?)");
    const int64_t nv = int64_t(soup.points.size());
    for (int64_t i = 0; i < nv; ++i) {
        const auto& p = soup.points[size_t(i)];
        for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(p[c]))
                throw FileFormatError("vertex " + std::to_string(i + 1) + " has a " +
                                      (std::isnan(p[c]) ? "NaN" : "infinite") + " coordinate");
            if (std::abs(p[c]) > kMaxCoordinate)
                throw FileFormatError("vertex " + std::to_string(i + 1) +
                                      " has an absurd coordinate (" + messageNumber(p[c]) + ")");
        }
    }

    // Triangulate and validate indices.
    std::vector<std::array<int64_t, 3>> tris;
    tris.reserve(soup.corners.size() - 2 * soup.faceCount());
    size_t polygons = 0;
    for (size_t fi = 0; fi < soup.faceCount(); ++fi) {
        const auto f = soup.face(fi);
        if (f.size() < 3)
            throw FileFormatError("face " + std::to_string(fi + 1) + " has " +
                                  std::to_string(f.size()) + " corners (at least 3 needed)");
        if (f.size() > kMaxPolygonCorners)
            throw FileFormatError("face " + std::to_string(fi + 1) + " is a polygon of " +
                                  std::to_string(f.size()) + " corners; Drapery reads polygons " +
                                  "of up to " + std::to_string(kMaxPolygonCorners) +
                                  " (triangulate it in the modelling tool)");
        for (auto idx : f) {
            if (idx < 0 || idx >= nv)
                throw FileFormatError("face " + std::to_string(fi + 1) + " refers to vertex " +
                                      std::to_string(idx + 1) + ", but the mesh has " +
                                      std::to_string(nv) + " vertices (counted from 1)");
        }
        if (f.size() > 3) ++polygons;
    }
    std::vector<int64_t> weld;
    if (const size_t welded = weldCoincidentPoints(soup, weld))
        report.repairs.push_back("welded " +
                                 plural(welded, "coincident vertex", "coincident vertices") +
                                 " (pieces meeting at a seam are joined)");
    for (size_t fi = 0; fi < soup.faceCount(); ++fi) {
        const auto f = soup.face(fi);
        for (size_t k = 1; k + 1 < f.size(); ++k)
            tris.push_back({weld[size_t(f[0])], weld[size_t(f[k])], weld[size_t(f[k + 1])]});
    }
    if (polygons)
        report.repairs.push_back("triangulated " + plural(polygons, "polygon", "polygons"));

    // Drop degenerate (repeated corner or zero area) and duplicate faces: the first of each set
    // of faces on the same three vertices stays.
    size_t degenerate = 0, duplicate = 0;
    const std::vector<bool> repeated = repeatedTriangles(tris, size_t(nv));
    std::vector<std::array<int64_t, 3>> kept;
    kept.reserve(tris.size());
    for (size_t i = 0; i < tris.size(); ++i) {
        const auto& t = tris[i];
        const Vec3& a = soup.points[size_t(t[0])];
        const Vec3& b = soup.points[size_t(t[1])];
        const Vec3& c = soup.points[size_t(t[2])];
        const double area2 = ((b - a) % (c - a)).norm();
        const double scale = std::max({(b - a).sqrnorm(), (c - a).sqrnorm(), (c - b).sqrnorm()});
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || !(area2 > 1e-14 * scale)) {
            ++degenerate;
            continue;
        }
        if (repeated[i]) {
            ++duplicate;
            continue;
        }
        kept.push_back(t);
    }
    if (degenerate)
        report.repairs.push_back("removed " +
                                 plural(degenerate, "degenerate face", "degenerate faces"));
    if (duplicate)
        report.repairs.push_back("removed " +
                                 plural(duplicate, "duplicate face", "duplicate faces"));
    if (kept.empty()) throw FileFormatError("every face of the mesh is degenerate");

    ClothMesh mesh;
    // A closed surface has about 1.5 edges per face; a sheet a few more.
    mesh.reserve(size_t(nv), size_t(nv) + kept.size() + 64, kept.size());
    std::vector<VertexHandle> handle(static_cast<size_t>(nv));
    for (int64_t i = 0; i < nv; ++i)
        if (weld[size_t(i)] == i) handle[size_t(i)] = mesh.add_vertex(soup.points[size_t(i)]);

    size_t flipped = 0, split = 0;
    bool deleted = false;
    std::ostringstream sink;
    auto* old = std::cerr.rdbuf(sink.rdbuf());  // add_face complains on stderr; we report instead
    for (size_t i = 0; i < kept.size(); ++i) {
        // Adding the faces is most of the build: it reports the progress.
        if (progress && (i & 0xFFFF) == 0 && !progress(double(i) / double(kept.size()))) {
            std::cerr.rdbuf(old);
            throw OperationCancelled();
        }
        const auto& t = kept[i];
        VertexHandle a = handle[size_t(t[0])], b = handle[size_t(t[1])], c = handle[size_t(t[2])];
        if (canAddTriangle(mesh, a, b, c) && mesh.add_face(a, b, c).is_valid()) continue;
        if (canAddTriangle(mesh, a, c, b) && mesh.add_face(a, c, b).is_valid()) {
            ++flipped;
            continue;
        }
        // Split the corners that cannot be shared: try one copied corner, then two, then three.
        bool added = false;
        const std::array<VertexHandle, 3> corners{a, b, c};
        for (int mask = 1; mask < 8 && !added; ++mask) {
            std::array<VertexHandle, 3> use = corners;
            for (int k = 0; k < 3; ++k)
                if (mask & (1 << k)) {
                    // A copy: add_vertex may grow the point array under a reference (found by
                    // fuzzing).
                    const Vec3 p = mesh.point(corners[k]);
                    use[k] = mesh.add_vertex(p);
                }
            if (canAddTriangle(mesh, use[0], use[1], use[2]) &&
                mesh.add_face(use[0], use[1], use[2]).is_valid()) {
                added = true;
                split += size_t(__builtin_popcount(unsigned(mask)));
            } else {
                for (int k = 2; k >= 0; --k)
                    if (mask & (1 << k)) {
                        mesh.delete_vertex(use[k], false);
                        deleted = true;
                    }
            }
        }
        if (!added) {
            std::cerr.rdbuf(old);
            throw TopologyError("a face could not be added even with split vertices");
        }
    }
    // Faces that meet at a vertex but share no edge make a non-manifold "bowtie" vertex: give
    // every fan after the first its own copy of the vertex.
    for (int pass = 0; pass < 3; ++pass) {
        size_t splitHere = 0;
        const size_t count = mesh.n_vertices();
        for (size_t i = 0; i < count; ++i) {
            const VertexHandle v{static_cast<int>(i)};
            if (mesh.status(v).deleted() || mesh.is_manifold(v)) continue;
            std::vector<std::vector<FaceHandle>> fans(1);
            for (auto h : mesh.voh_range(v)) {
                const auto f = mesh.face_handle(h);
                if (!f.is_valid()) {
                    if (!fans.back().empty()) fans.emplace_back();
                } else {
                    fans.back().push_back(f);
                }
            }
            if (fans.back().empty()) fans.pop_back();
            for (size_t k = 1; k < fans.size(); ++k) {
                std::vector<std::array<VertexHandle, 3>> tris;
                for (auto f : fans[k]) {
                    std::array<VertexHandle, 3> t;
                    int c = 0;
                    for (auto fv : mesh.fv_range(f)) t[size_t(c++)] = fv;
                    tris.push_back(t);
                    mesh.delete_face(f, false);
                    deleted = true;
                }
                const Vec3 p = mesh.point(v);  // a copy: add_vertex may grow the point array
                const VertexHandle copy = mesh.add_vertex(p);
                for (auto& t : tris) {
                    for (auto& c : t)
                        if (c == v) c = copy;
                    if (canAddTriangle(mesh, t[0], t[1], t[2])) mesh.add_face(t[0], t[1], t[2]);
                }
                ++splitHere;
            }
        }
        split += splitHere;
        if (!splitHere) break;
    }
    std::cerr.rdbuf(old);
    if (flipped)
        report.repairs.push_back("re-oriented " + plural(flipped, "inconsistently oriented face",
                                                         "inconsistently oriented faces"));
    if (split)
        report.repairs.push_back("split non-manifold geometry by duplicating " +
                                 plural(split, "vertex", "vertices"));

    size_t isolated = 0;
    for (auto v : mesh.vertices()) {
        if (mesh.is_isolated(v)) {
            mesh.delete_vertex(v, false);
            deleted = true;
            ++isolated;
        }
    }
    if (isolated)
        report.repairs.push_back("removed " +
                                 plural(isolated, "unreferenced vertex", "unreferenced vertices"));
    if (deleted) mesh.garbage_collection();  // costs a sixth of the build on a large mesh
    if (zip) {
        if (std::optional<SeamZip> zipped = zipSeams(mesh)) {
            std::ostringstream line;
            line.precision(3);
            line << "zipped open seams: ";
            if (zipped->tJunctions)
                line << plural(zipped->tJunctions, "vertex", "vertices")
                     << " joined to the edge across (T-junctions)";
            if (zipped->tJunctions && zipped->gaps) line << " and ";
            if (zipped->gaps)
                line << plural(zipped->gaps, "vertex", "vertices") << " joined to one across a gap";
            line << " (up to " << zipped->widestGap << " units apart)";
            report.repairs.push_back(line.str());
            ImportReport again;
            ClothMesh built = buildMesh(zipped->soup, again, {}, false);
            for (const std::string& r : again.repairs)
                report.repairs.push_back("after zipping, " + r);
            return built;
        }
    }
    mesh.setRestFromCurrent();
    for (auto v : mesh.vertices()) mesh.setFold(v, kNoFold);
    mesh.update_normals();
    return mesh;
}

}  // namespace

ClothMesh buildClothMesh(const PolygonSoup& soup, ImportReport& report,
                         const ImportProgress& progress) {
    return buildMesh(soup, report, progress, true);
}

ClothMesh importMesh(const std::string& path, ImportReport& report,
                     const ImportProgress& progress) {
    try {
        return buildClothMesh(readPolygonSoup(path, progressShare(progress, 0, 0.4)), report,
                              progressShare(progress, 0.4, 1));
    } catch (const FileFormatError& e) {
        const std::string what = e.what();
        if (what.rfind(path, 0) == 0) throw;
        throw FileFormatError(path + ": " + what);
    }
}

void exportMesh(const ClothMesh& mesh, const std::string& path, const MeshExportOptions& options) {
    quietOpenMesh();
    const std::string ext = lowerExtension(path);
    const auto& exts = exportMeshExtensions();
    if (std::find(exts.begin(), exts.end(), ext) == exts.end())
        throw InvalidInputError("cannot export to '" + ext +
                                "': choose .obj, .ply, .off, .stl, .om, .glb or .gltf");
    if (mesh.n_faces() == 0) throw InvalidInputError("the mesh is empty; nothing to export");
    if (ext == ".glb" || ext == ".gltf") {
        atomicWriteFile(path, gltfFile(mesh, ext == ".glb", options.metresPerUnit));
        return;
    }
    OpenMesh::IO::Options opt;
    if (options.binary && (ext == ".ply" || ext == ".stl" || ext == ".om"))
        opt += OpenMesh::IO::Options::Binary;
    if (ext == ".om") opt += OpenMesh::IO::Options::Binary;
    std::ostringstream out(std::ios::out | std::ios::binary);
    std::string writeExt = ext;
    if (ext == ".stl") writeExt = options.binary ? ".stlb" : ".stla";
    // Plain mesh: only the geometry leaves Drapery, never its private properties.
    PolyMeshD plain;
    for (auto v : mesh.vertices()) plain.add_vertex(mesh.point(v));
    for (auto f : mesh.faces()) {
        std::vector<PolyMeshD::VertexHandle> vs;
        for (auto v : mesh.fv_range(f)) vs.emplace_back(v.idx());
        plain.add_face(vs);
    }
    if (!OpenMesh::IO::write_mesh(plain, out, writeExt, opt, 17))
        throw FileWriteError("OpenMesh could not write " + path + " as " + ext);
    atomicWriteFile(path, out.str());
}

}  // namespace drapery
