#pragma once
// glTF 2.0 (.gltf, .glb), FBX and COLLADA (.dae) import through assimp, run in a process of its
// own (drapery-scene-reader, app/scene_reader_main.cpp) on a size-checked file, with limits on its
// memory and CPU time. Whatever assimp does with a hostile file (it has crashed, looped and run
// out of memory on many), Drapery gets a message: the reader's refusal, or what ended it. Its
// output is checked here element by element (io/scene_stream.h) before anything is built, and
// the meshes then go through the same validation and repairs as every other format
// (buildClothMesh).
//
// A scene may hold several meshes: garment pieces, a body, props. Each gets a role: pieces of
// cloth are merged into one cloth (their seams welded by buildClothMesh), bodies become mesh
// colliders, the rest is left out.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "io/mesh_io.h"

namespace drapery {

struct SceneMesh {
    std::string name;
    PolygonSoup soup;                       // triangles, every node transform applied
    std::vector<std::array<float, 2>> uvs;  // per point; empty when the mesh has none
    bool closed = false;  // encloses a volume: every edge (by position) has exactly two faces
};

struct Scene {
    std::string format;        // "glTF 2.0", "FBX", "COLLADA"
    std::string up;            // the up axis the file states ("+y", "+z", ...); empty: none
    double metresPerUnit = 0;  // the unit the file states; 0: none
    std::vector<SceneMesh> meshes;
    size_t triangleCount() const;
};

enum class MeshRole { Cloth, Body, Ignore };

// Extensions read through assimp (with dot, lower case).
const std::vector<std::string>& sceneExtensions();
bool isSceneFile(const std::string& path);

// Runs the reader on `path`. Throws FileFormatError naming the file for what the reader refused
// or what ended it (a crash, the memory or CPU limit), DraperyError when the reader is not
// installed, OperationCancelled when progress returns false (the reader is then stopped).
Scene readScene(const std::string& path, const ImportProgress& progress = {});

// The reader's stream as a Scene, every count and index checked against the bytes there are
// (exposed for the fuzzer). `path` names the file in messages.
Scene parseSceneStream(std::string_view bytes, const std::string& path);

// Where drapery-scene-reader is: $DRAPERY_SCENE_READER, else next to the running executable,
// else in ../libexec/drapery from it. Empty when it is in none of them.
std::string sceneReaderPath();

// Open meshes are cloth and closed ones bodies; when that leaves no cloth, every mesh is cloth
// (a closed garment, or a body imported to be draped as cloth).
std::vector<MeshRole> guessRoles(const Scene& scene);

// The soup of the meshes with `role`, merged into one (indices offset).
PolygonSoup mergedSoup(const Scene& scene, const std::vector<MeshRole>& roles, MeshRole role);

}  // namespace drapery
