// libFuzzer target: the stream drapery-scene-reader hands over (io/scene_stream.h), as a reader
// gone wrong could write it. parseSceneStream must either return a scene whose every triangle
// refers to its own mesh's points, or throw FileFormatError; the scene's cloth and bodies then
// build (buildClothMesh) into triangle meshes with finite points, or are refused with a message.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "errors.h"
#include "io/scene_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    drapery::Scene scene;
    try {
        scene = drapery::parseSceneStream(bytes, "fuzz.glb");
    } catch (const drapery::FileFormatError&) {
        return 0;  // refused with a message: fine
    }
    for (const drapery::SceneMesh& m : scene.meshes) {
        for (const int64_t c : m.soup.corners)
            if (c < 0 || size_t(c) >= m.soup.points.size()) std::abort();
        if (!m.uvs.empty() && m.uvs.size() != m.soup.points.size()) std::abort();
    }
    const std::vector<drapery::MeshRole> roles = drapery::guessRoles(scene);
    if (roles.size() != scene.meshes.size()) std::abort();
    for (const drapery::MeshRole role : {drapery::MeshRole::Cloth, drapery::MeshRole::Body}) {
        const drapery::PolygonSoup soup = drapery::mergedSoup(scene, roles, role);
        if (soup.faceCount() == 0 || soup.faceCount() > 20000) continue;
        try {
            drapery::ImportReport report;
            const drapery::ClothMesh mesh = drapery::buildClothMesh(soup, report);
            for (auto f : mesh.faces())
                if (mesh.valence(f) != 3) std::abort();
            for (auto v : mesh.vertices()) {
                const auto& p = mesh.point(v);
                if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
                    std::abort();
            }
        } catch (const drapery::DraperyError&) {
        }
    }
    return 0;
}
