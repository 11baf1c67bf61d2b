#pragma once
// Drapery's compact binary mesh encoding, used inside project files (docs/project-format.md).
// Little-endian; every size is checked against the buffer before anything is trusted.

#include <string>
#include <string_view>

#include "mesh/cloth_mesh.h"

namespace drapery {

std::string encodeMesh(const MeshSnapshot& snapshot);
// Throws FileFormatError naming the problem (bad magic, future version, size mismatch,
// non-finite coordinate, face index out of range).
MeshSnapshot decodeMesh(std::string_view bytes, const std::string& what);

}  // namespace drapery
