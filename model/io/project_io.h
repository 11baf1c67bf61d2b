#pragma once
// Project files (.drapery): a zip container (libzip) holding a versioned JSON manifest, the
// current mesh in Drapery's binary mesh encoding, collider bodies and an optional thumbnail.
// The format is described in docs/project-format.md.

#include <QJsonObject>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/orient.h"
#include "io/mesh_io.h"
#include "io/scene_import.h"
#include "mesh/cloth_mesh.h"
#include "project_state.h"

namespace drapery {

inline constexpr int kProjectFormatVersion = 1;

struct ProjectData {
    ClothMesh mesh;
    ProjectState state;
};

// Encodes a whole project in memory (what saveProject writes).
std::string encodeProject(const ClothMesh& mesh, const ProjectState& state,
                          const std::string& thumbnailPng = {});
// The zip container alone: these (name, bytes) entries, images stored, the rest deflated. For
// encodeProject, and for tests and fuzzers that assemble projects from parts.
std::string encodeProjectArchive(const std::vector<std::pair<std::string, std::string>>& entries);
// Throws FileFormatError naming the problem; never returns a partial project.
ProjectData decodeProject(std::string_view bytes, const std::string& what,
                          const ImportProgress& progress = {});

// Atomic save with a backup of the previous version ("<path>~").
void saveProject(const std::string& path, const ClothMesh& mesh, const ProjectState& state,
                 const std::string& thumbnailPng = {});
ProjectData loadProject(const std::string& path, const ImportProgress& progress = {});
// Whether a path names a project: "NAME.drapery", or its backup "NAME.drapery~" (which a save
// keeps of the version it replaces).
bool isProjectPath(const std::string& path);

// A mesh file imported as a new project: the mesh (importMesh, repairs in `report`) and a default
// project state whose mesh unit is guessed from the size (guessLengthUnit); `units` says which
// unit and why, for the user. A file up along `up` is turned so that it is up along +Y.
// Turns the cloth and the bodies (not planes) of a new import from `up` to +Y about the file's
// origin, and records `up` as the axis it was imported along.
void turnImport(ProjectData& data, const UpAxis& up);

// glTF, FBX and COLLADA files: their meshes' roles are guessed (guessRoles), the unit the file
// states wins over the guess, and with no `up` given the file is turned from the axis it states.
ProjectData importAsProject(const std::string& path, ImportReport& report, std::string& units,
                            const ImportProgress& progress = {},
                            const std::optional<UpAxis>& up = std::nullopt);
// A scene read from `path` as a new project, its meshes in the given roles: the cloth merged
// (seams welded), each body a mesh collider (one the solver cannot use is left out, with a note).
// Throws InvalidInputError when no mesh is cloth.
ProjectData sceneAsProject(const Scene& scene, const std::vector<MeshRole>& roles,
                           const std::string& path, ImportReport& report, std::string& units,
                           const ImportProgress& progress = {},
                           const std::optional<UpAxis>& up = std::nullopt);

// The JSON halves, exposed for the CLI's camera files and for tests.
// The JSON object `json` holds; throws FileFormatError naming `what` and either where the JSON
// breaks or what it holds instead of an object.
QJsonObject parseJsonObject(const std::string& json, const std::string& what);

std::string cameraToJson(const CameraState& camera);
CameraState cameraFromJson(const std::string& json, const std::string& what);

}  // namespace drapery
