#pragma once
// glTF 2.0 export of the cloth (Khronos glTF 2.0 specification): one node, one mesh of one
// triangle primitive with positions, normals and 32-bit indices, in metres and Y up as glTF
// requires. Binary (.glb: a JSON chunk and a BIN chunk) or text (.gltf, the buffer embedded as a
// base64 data URI, so the file stands alone). Blender, game engines and assimp read either.

#include <string>

#include "mesh/cloth_mesh.h"

namespace drapery {

// The file's bytes. `metresPerUnit` scales the mesh's unit to glTF's metres.
std::string gltfFile(const ClothMesh& mesh, bool binary, double metresPerUnit = 1);

}  // namespace drapery
