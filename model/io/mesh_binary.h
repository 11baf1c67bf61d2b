#pragma once
// Drapery's compact binary mesh encoding, used inside project files (docs/project-format.md).
// Little-endian; every size is checked against the buffer before anything is trusted.

#include <string>
#include <string_view>

#include "mesh/cloth_mesh.h"

namespace drapery {

std::string encodeMesh(const MeshSnapshot& snapshot);

// The bytes of the header at the start of an encoding, and the size of the whole encoding its
// counts call for (so a project reader bounds the mesh entry before inflating it). Throws
// FileFormatError as decodeMesh does for a bad header.
constexpr size_t kEncodedMeshHeader = 32;
uint64_t encodedMeshSize(std::string_view header, const std::string& what);
// Throws FileFormatError naming the problem (bad magic, future version, size mismatch,
// non-finite coordinate, face index out of range).
MeshSnapshot decodeMesh(std::string_view bytes, const std::string& what);

}  // namespace drapery
