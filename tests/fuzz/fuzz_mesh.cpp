// libFuzzer target: mesh import, then remeshing what imports. The first byte picks the format
// (its value mod 5: OBJ, PLY, OFF, STL, OM) and the remesh's crease angle (its value / 5 mod 4:
// 15°, 45°, 90°, none); the rest is the file. OpenMesh reads files by name, so the input goes to
// a per-process file in a RAM-backed directory first. Import must either return a valid mesh or
// throw a DraperyError; so must the remesh, and what it returns must be a manifold triangle mesh
// with finite points and as many boundary loops.

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "errors.h"
#include "geometry/remeshing.h"
#include "io/mesh_io.h"
#include "mesh/mesh_stats.h"

namespace {

const char* const kExtensions[] = {".obj", ".ply", ".off", ".stl", ".om"};

std::string scratchPath(const char* ext) {
    const char* dir = std::getenv("DRAPERY_FUZZ_SCRATCH");
    std::string base = dir && *dir ? dir : (access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
    return base + "/drapery-fuzz-mesh-" + std::to_string(getpid()) + ext;
}

// Remeshes small meshes at their mean edge length (larger ones, or ones whose area at that length
// would make many more faces, cost the fuzzer too much time per input).
void remesh(const drapery::ClothMesh& input, int creaseChoice) {
    if (input.n_faces() > 2000) return;
    const drapery::MeshStats stats = drapery::computeStats(input);
    double area = 0;
    for (auto f : input.faces()) area += input.calc_face_area(f);
    const double L = stats.meanEdgeLength;
    if (!(L > 0) || area / (0.433 * L * L) > 8000) return;
    drapery::ClothMesh m = input;
    drapery::RemeshParams p;
    static const double kCreaseAngles[] = {15.0, 45.0, 90.0, 180.0};
    p.creaseAngle = kCreaseAngles[creaseChoice];
    p.iterations = 3;
    try {
        drapery::remeshIsotropic(m, p);
    } catch (const drapery::DraperyError&) {
        return;  // refused with a message; the mesh is untouched (not checked here)
    }
    for (auto f : m.faces())
        if (m.valence(f) != 3) std::abort();
    for (auto v : m.vertices()) {
        if (!m.is_manifold(v)) std::abort();
        const auto& q = m.point(v);
        if (!std::isfinite(q[0]) || !std::isfinite(q[1]) || !std::isfinite(q[2])) std::abort();
    }
    if (drapery::computeStats(m).boundaryLoops != stats.boundaryLoops) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const char* ext = kExtensions[data[0] % 5];
    const std::string path = scratchPath(ext);
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    }
    try {
        drapery::ImportReport report;
        const drapery::ClothMesh mesh = drapery::importMesh(path, report);
        // A returned mesh is complete: triangles only, every face's corners in range.
        for (auto f : mesh.faces())
            if (mesh.valence(f) != 3) std::abort();
        if (mesh.n_faces() == 0) std::abort();
        remesh(mesh, data[0] / 5 % 4);
    } catch (const drapery::DraperyError&) {
        // Refused with a message: fine.
    }
    std::remove(path.c_str());
    return 0;
}
