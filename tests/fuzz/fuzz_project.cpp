// libFuzzer target: project load. A project is a zip whose entries are checksummed and deflated,
// so mutating whole files mostly exercises the zip reader; the first byte therefore picks what
// the rest of the input is:
//   0: a whole project file;
//   1: manifest.json, zipped with a valid mesh;
//   2: mesh.dmsh (Drapery's binary mesh), zipped with a minimal manifest.
// Loading must either return a project that saves and loads back to the same state, or throw a
// DraperyError.

#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "errors.h"
#include "io/mesh_binary.h"
#include "io/project_io.h"
#include "mesh/cloth_mesh.h"

namespace {

// A 3 × 3-vertex sheet: enough for fold records and pins to refer to real vertices.
std::string validMesh() {
    drapery::MeshSnapshot s;
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) s.points.push_back(drapery::Vec3(i, j, 0));
    for (uint32_t j = 0; j < 2; ++j)
        for (uint32_t i = 0; i < 2; ++i) {
            const uint32_t a = j * 3 + i;
            s.faces.push_back({a, a + 1, a + 4});
            s.faces.push_back({a, a + 4, a + 3});
        }
    s.rest = s.points;
    s.pinned.assign(s.points.size(), 0);
    s.fold.assign(s.points.size(), drapery::kNoFold);
    return drapery::encodeMesh(s);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    static const std::string mesh = validMesh();
    static const std::string minimalManifest =
        R"({"format": "drapery-project", "version": 1, "mesh": "mesh.dmsh"})";
    const std::string rest(reinterpret_cast<const char*>(data + 1), size - 1);
    try {
        std::string file;
        switch (data[0] % 3) {
            case 0:
                file = rest;
                break;
            case 1:
                file =
                    drapery::encodeProjectArchive({{"manifest.json", rest}, {"mesh.dmsh", mesh}});
                break;
            default:
                file = drapery::encodeProjectArchive(
                    {{"manifest.json", minimalManifest}, {"mesh.dmsh", rest}});
                break;
        }
        const drapery::ProjectData p = drapery::decodeProject(file, "fuzz input");
        // What loads must save and load back unchanged.
        const drapery::ProjectData q =
            drapery::decodeProject(drapery::encodeProject(p.mesh, p.state), "re-encoded");
        if (!(q.state == p.state) || q.mesh.n_vertices() != p.mesh.n_vertices() ||
            q.mesh.n_faces() != p.mesh.n_faces())
            std::abort();
    } catch (const drapery::DraperyError&) {
    }
    return 0;
}
