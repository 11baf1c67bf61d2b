#pragma once
// Procedural generators of Drapery's embedded default models (resources/models/*.drapery are
// written by `drapery-cli generate`). No third-party assets: every vertex comes from here.
//
// Both models are built from rows of vertices "zipped" into near-equilateral triangle strips, at
// about the paper's size (its shirt: 6073 vertices, 11898 faces), with their supports as
// colliders and their hanging vertices pinned.

#include <string>
#include <vector>

#include "mesh/cloth_mesh.h"
#include "project_state.h"

namespace drapery {

struct DefaultModel {
    std::string name;
    ClothMesh mesh;
    std::vector<Collider> colliders;
};

// A flared skirt with a waist band, pinned at the waist, over hip and leg colliders; ground plane.
DefaultModel makeDefaultSkirt();
// A curtain hanging from a rod by rings (every sixth top vertex pinned); ground plane.
DefaultModel makeDefaultCurtain();

const std::vector<std::string>&
defaultModelNames();  // {"skirt", "curtain"}; the first is the default
// Throws InvalidInputError for an unknown name.
DefaultModel makeDefaultModel(const std::string& name);

}  // namespace drapery
