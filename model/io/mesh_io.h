#pragma once
// Mesh import (Drapery's own readers, mesh_readers.h and om_reader.h; glTF, FBX and COLLADA
// through assimp in a process of its own, scene_import.h) and export (OpenMesh IO: OBJ, PLY, OFF,
// STL ASCII/binary, OM; glTF binary and text, gltf_writer.h).
//
// A reader turns a file into the raw polygon soup it states (or throws, naming the line or byte),
// and buildClothMesh() validates and repairs that soup with every finding reported. Nothing
// half-loaded is ever returned: import either returns a complete mesh with a list of repairs, or
// throws.

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

#include "mesh/cloth_mesh.h"

namespace drapery {

// Faces as a reader found them: a polygon's corners are indices into `points`. The corners of all
// faces lie in one array (a face of its own each took a third of a large import's memory).
struct PolygonSoup {
    std::vector<Vec3> points;
    // Face i's corners are corners[faceStart[i]] up to corners[faceStart[i + 1]].
    std::vector<int64_t> corners;
    std::vector<size_t> faceStart{0};

    size_t faceCount() const { return faceStart.size() - 1; }
    std::span<const int64_t> face(size_t i) const {
        return {corners.data() + faceStart[i], faceStart[i + 1] - faceStart[i]};
    }
    void addFace(std::span<const int64_t> f) {
        corners.insert(corners.end(), f.begin(), f.end());
        faceStart.push_back(corners.size());
    }
    void addFace(std::initializer_list<int64_t> f) { addFace({f.begin(), f.size()}); }
    void reserveFaces(size_t faces, size_t cornersEach = 3) {
        faceStart.reserve(faces + 1);
        corners.reserve(faces * cornersEach);
    }
};

// The share of an import done (0..1), called from the thread it runs on every few tens of
// thousands of elements; returning false cancels it (OperationCancelled is thrown).
using ImportProgress = std::function<bool(double)>;

struct ImportReport {
    std::vector<std::string> repairs;  // human-readable, one line per kind of repair
    std::vector<std::string> notes;    // what was read and how (a scene's meshes and their roles)
};

// Validates and repairs a soup: throws FileFormatError for an empty soup, no faces, non-finite or
// absurd (> 1e15) coordinates, faces with fewer than 3 corners or indices out of range. Repairs
// (each reported): coincident vertices welded (separate panels joined at their seams; within
// 1e-5 of the bounding-box diagonal and 5% of the shortest edge), polygons triangulated,
// degenerate and duplicate faces dropped, faces inconsistently oriented re-oriented, non-manifold
// vertices split, unreferenced vertices removed, seams left open by T-junctions or a small gap
// zipped (seam_zip.h).
ClothMesh buildClothMesh(const PolygonSoup& soup, ImportReport& report,
                         const ImportProgress& progress = {});

// Mesh files of up to 2 GB are read.
inline constexpr uint64_t kMaxMeshFile = uint64_t(2) << 30;
// The size of a mesh file that can be read: throws FileFormatError naming `path` for a folder, a
// missing, unreadable or empty file, or one beyond kMaxMeshFile.
uint64_t checkedMeshFileSize(const std::string& path);

// A progress callback for the share [from, to] of a longer job's `progress` (which it refers to:
// it must outlive the share); empty when `progress` is.
ImportProgress progressShare(const ImportProgress& progress, double from, double to);

// Reads the raw soup of a file with the reader for its extension.
PolygonSoup readPolygonSoup(const std::string& path, const ImportProgress& progress = {});

// Reading takes the first 40% of the progress, building the mesh the rest.
ClothMesh importMesh(const std::string& path, ImportReport& report,
                     const ImportProgress& progress = {});

struct MeshExportOptions {
    bool binary = true;        // PLY and STL; OBJ and OFF are always ASCII, OM always binary
    double metresPerUnit = 1;  // glTF only: it is in metres (the others keep the mesh's unit)
};

// Writes atomically. Throws InvalidInputError for an unknown extension, FileWriteError on failure.
void exportMesh(const ClothMesh& mesh, const std::string& path,
                const MeshExportOptions& options = {});

// The extensions importMesh and exportMesh understand, with dot, lower case.
const std::vector<std::string>& supportedMeshExtensions();
const std::vector<std::string>& exportMeshExtensions();

}  // namespace drapery
