#pragma once
// Drapery's own reader for OpenMesh's binary .om format (what OpenMesh and Drapery write).
// OpenMesh's reader trusts the file: chunk headers it does not expect trip assertions, and halfedge
// indices go straight into the mesh kernel, so a corrupt file can abort the editor. This one walks
// every chunk with bounds checks and builds a polygon soup, or throws FileFormatError naming the
// problem.
//
// Read: the header (mesh kind, version, counts), vertex positions (float or double), faces from
// vertex indices (format < 2.0) or from halfedge topology (2.0 and later: next halfedge, target
// vertex and face per halfedge, one halfedge per face). Skipped by their declared sizes: normals,
// colours, texture coordinates, status flags, custom properties, vertex topology.
//
// Cost: O(file size).

#include <string>
#include <string_view>

#include "io/mesh_io.h"

namespace drapery {

// `what` names the file in messages.
PolygonSoup readOmSoup(std::string_view bytes, const std::string& what);

}  // namespace drapery
