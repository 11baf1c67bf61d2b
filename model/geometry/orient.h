#pragma once
// Turning a document in quarter turns, and which way a garment from another tool is up.
//
// Drapery is Y up (gravity along -Y). Garments arrive Y up or Z up (and, from some tools, along
// another axis): an import names the axis the file is up along, and Mesh → Orient turns what is
// already in. Quarter turns permute and negate coordinates, so they are exact (no rounded cosine).

#include <optional>
#include <string>
#include <vector>

#include "mesh/cloth_mesh.h"
#include "project_state.h"

namespace drapery {

enum class Axis { X, Y, Z };

// v turned by quarterTurns × 90° about `axis` (right-handed; negative turns the other way).
Vec3 quarterTurn(const Vec3& v, Axis axis, int quarterTurns);

// The six directions a file may be up along: "+x", "-x", "+y", "-y", "+z", "-z".
struct UpAxis {
    Axis axis = Axis::Y;
    bool negative = false;
    std::string name() const;  // "+z"
    // The quarter turn that takes this direction to +Y: its axis and count.
    Axis turnAxis() const;
    int turns() const;
    bool operator==(const UpAxis&) const = default;
};
// Parses "+z", "z", "-Z", ...; nullopt for anything else.
std::optional<UpAxis> parseUpAxis(const std::string& text);
const std::vector<UpAxis>& allUpAxes();

// Which way a garment is up, from its openings: the largest boundary loop (a hem or a waist)
// lies across the up axis, and lies below the rest of the cloth. Nullopt when the mesh has no
// boundary or its largest opening is tilted more than 30° from every axis.
std::optional<UpAxis> guessUpAxis(const ClothMesh& mesh);

// Turns every point and rest position about the origin (an import: the file's own frame).
void turnMesh(ClothMesh& mesh, Axis axis, int quarterTurns);

// A whole document turned about the centre of the cloth's bounding box: the mesh (positions and
// rest positions), the folds' records, the bodies and the camera bookmarks. Plane bodies stay:
// they are the world's floor and walls, and gravity does not turn either.
struct OrientedDocument {
    MeshSnapshot mesh;
    std::vector<Fold> folds;
    std::vector<Collider> colliders;
    std::vector<CameraBookmark> bookmarks;
};
OrientedDocument orientDocument(const ClothMesh& mesh, const ProjectState& state, Axis axis,
                                int quarterTurns);

}  // namespace drapery
