// libFuzzer target: mesh import. The first byte picks the format (OBJ, PLY, OFF, STL, OM), the
// rest is the file. OpenMesh reads files by name, so the input goes to a per-process file in a
// RAM-backed directory first. Import must either return a valid mesh or throw a DraperyError.

#include "errors.h"
#include "io/mesh_io.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

const char* const kExtensions[] = {".obj", ".ply", ".off", ".stl", ".om"};

std::string scratchPath(const char* ext) {
    const char* dir = std::getenv("DRAPERY_FUZZ_SCRATCH");
    std::string base = dir && *dir ? dir : (access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
    return base + "/drapery-fuzz-mesh-" + std::to_string(getpid()) + ext;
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
    } catch (const drapery::DraperyError&) {
        // Refused with a message: fine.
    }
    std::remove(path.c_str());
    return 0;
}
