#pragma once
// Plain parameter and state structs shared by the panels, the commands, the project file, the CLI
// and the tests (STYLE.md rule 4). Defaults live on the fields. No Qt here.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "mesh/cloth_mesh.h"

namespace drapery {

using Color = std::array<double, 3>;

// Provot mass-spring cloth parameters (paper §3.1). Units: metres, seconds, newtons per metre for
// the stiffnesses (the mesh's own unit is converted through metresPerUnit).
struct ClothParams {
    double k = 400.0;           // structural spring stiffness ("k-value")
    double stretchRate = 1.10;  // Provot limit: springs never longer than stretchRate * rest
    // The same correction the other way: springs never shorter than compressionLimit * rest (0:
    // off). Woven cloth buckles out of its plane long before it shrinks in it; without this a
    // soft k lets the cloth shrink where it gathers instead of folding (docs/NOTES.md).
    double compressionLimit = 0.95;
    double bend = 40.0;     // bending spring stiffness
    double damping = 0.02;  // velocity damping per step, 0..1
    double friction = 0.4;  // Coulomb-like friction against colliders, 0..1
    Vec3 gravity{0.0, -9.81, 0.0};
    Vec3 windDirection{1.0, 0.0, 0.0};
    double windStrength = 0.0;  // m/s
    double turbulence = 0.0;    // 0..1, relative gust amplitude
    // The cloth's thickness in model units: the least distance the cloth keeps from itself and
    // from the bodies (0: a quarter of the mesh's mean edge length).
    double thickness = 0.0;
    bool selfCollision = true;  // the cloth never passes through itself (solver: SelfCollision)
    bool restFromStoredMesh = false;  // rest lengths from the stored rest mesh, not the current one
    // The model's length unit in metres (0.01: the mesh is in centimetres, 0.001: millimetres).
    // The physics runs in metres whatever the mesh's unit; an import guesses it from the size.
    double metresPerUnit = 1.0;
    int steps = 600;  // steps of one run (CLI and "Run" until stopped)
    bool operator==(const ClothParams&) const = default;
};

enum class ColliderType { Plane, Sphere, Capsule, Mesh };

struct Collider {
    ColliderType type = ColliderType::Sphere;
    std::string name;
    bool enabled = true;
    Vec3 a{0, 0, 0};      // plane: a point on it; sphere: centre; capsule: first end
    Vec3 b{0, 1, 0};      // plane: normal; capsule: second end
    double radius = 0.1;  // sphere and capsule
    // Mesh bodies only: a closed triangle mesh.
    std::vector<Vec3> points;
    std::vector<std::array<uint32_t, 3>> faces;
    bool operator==(const Collider&) const = default;
};

// Cross-section of a fold (paper §3.2.2, Fig. 7 and Algorithm 2): each control point (r1, r2)
// says the fold stands r1 times its height at r2 of the way from its ridge to its base. The
// cross-section is the smooth curve through (0, 1), the control points and (1, 0)
// (profileHeight in folds/fold_builder.h).
struct FoldProfile {
    std::string preset = "triangle";
    std::vector<std::array<double, 2>> controls{{2.0 / 3.0, 1.0 / 3.0}, {1.0 / 3.0, 2.0 / 3.0}};
    bool operator==(const FoldProfile&) const = default;
};

inline constexpr double kDefaultFoldTaper = 0.2;

struct Fold {
    int32_t id = 0;
    bool convex = true;
    double height = 0.0;  // model units, along the lift direction
    double width = 0.0;   // across the fold, from base to base (model units)
    // Each open end rises to the full height and width over this share of the stroke's length
    // (0: the paper's blunt ends, at most 0.5).
    double taper = kDefaultFoldTaper;
    FoldProfile profile;
    std::vector<Vec3> stroke;  // surface points the user drew, world space
    // Pen pressure per stroke point, in (0, 1]: it scales the height (and the width when
    // pressureWidth). Empty: constant, as a mouse draws.
    std::vector<double> strokePressure;
    bool pressureWidth = false;
    bool baked = false;       // true once another operation moved or rebuilt its vertices
    std::string bakedBy;      // what baked it, for the Folds list ("a remesh", ...)
    bool flipNormal = false;  // lift against the surface normal (the user drew on the back side)
    bool closed = false;      // the ridge is a loop

    // Construction record, kept while the fold is editable (cleared when baked). Indices are mesh
    // vertex indices; commands that renumber vertices remap them. Every vertex the fold moves is
    // placed from its origin along its normal by the profile at its distance from the ridge line
    // (placeFold), so height, profile, taper and polarity change without new topology.
    std::vector<uint32_t> chain;   // the ridge: vertices on the stroke, in stroke order
    double length = 0.0;           // the ridge line's length
    std::vector<uint32_t> band;    // every vertex the fold moves (the chain among them)
    std::vector<Vec3> origins;     // where each band vertex is on the cloth without the fold
    std::vector<Vec3> normals;     // unit lift direction of each band vertex (for a convex fold)
    std::vector<double> along;     // arc length of its nearest ridge-line point from the start
    std::vector<double> across;    // its distance from the ridge line
    std::vector<Vec3> sides;       // unit direction away from the ridge line, in the cloth
    std::vector<double> pressure;  // the pen's pressure there (empty: no pen)

    bool editable() const { return !baked && !band.empty(); }
    bool operator==(const Fold&) const = default;
};

struct CameraState {
    bool valid = false;  // false: fit the view to the mesh
    Vec3 position{0, 0, 1};
    Vec3 focalPoint{0, 0, 0};
    Vec3 viewUp{0, 1, 0};
    double viewAngle = 30.0;
    bool operator==(const CameraState&) const = default;
};

struct CameraBookmark {
    std::string name;
    CameraState camera;
    bool operator==(const CameraBookmark&) const = default;
};

enum class RenderStyle { Shaded, Flat, Toon, LineArt };

struct RenderSettings {
    RenderStyle style = RenderStyle::Shaded;
    Color background{0.93, 0.93, 0.91};
    bool transparentBackground = false;
    Color clothFront{0.78, 0.80, 0.86};
    Color clothBack{0.86, 0.66, 0.52};
    double lightAzimuth = 35.0;    // degrees around the view axis
    double lightElevation = 40.0;  // degrees above the horizon
    double lightIntensity = 1.0;
    bool wireframe = false;
    bool ambientOcclusion = true;  // shaded and toon: ambient occlusion darkens the folds' insides
    bool foldLines = true;         // line art: sketched fold ridges in their polarity's colour
    bool drapeLines = true;        // line art: the ridges and valleys of the cloth's own shape
    int toonBands = 4;             // toon: number of shading bands (2..8)
    double toonSoftness = 0.0;     // toon: width of a band edge, in bands (0: crisp, 1: smooth)
    bool castShadows =
        true;  // shaded, flat and toon: the key light's shadows on cloth, bodies and ground
    bool operator==(const RenderSettings&) const = default;
};

// Where a scanned drawing lies over the view: the image is fitted to the viewport's height (VTK's
// view angle is vertical, so a drawing made over an exported render of this camera lines up at
// any window aspect), centred, then scaled by `scale` and shifted by (offsetX, offsetY) viewport
// heights. See sketch/sketch_image.h for the mapping.
struct OverlayPlacement {
    double offsetX = 0, offsetY = 0;
    double scale = 1;
    double opacity = 0.5;
    bool operator==(const OverlayPlacement&) const = default;
};

// The drawing shown over the view while its strokes are imported as folds.
struct SketchOverlay {
    // The image file's bytes as imported (PNG, JPEG, ...); shared so undo steps copy a pointer.
    std::shared_ptr<const std::vector<uint8_t>> image;
    std::string name;  // the file it came from, for display
    OverlayPlacement placement;
    bool visible = true;
    bool empty() const { return !image || image->empty(); }
    bool operator==(const SketchOverlay& o) const {
        const bool sameImage =
            empty() == o.empty() && (empty() || image == o.image || *image == *o.image);
        return sameImage && name == o.name && placement == o.placement && visible == o.visible;
    }
};

struct ProjectState {
    ClothParams cloth;
    std::vector<Collider> colliders;
    std::vector<Fold> folds;
    CameraState camera;
    std::vector<CameraBookmark> bookmarks;
    RenderSettings render;
    SketchOverlay overlay;
    // The axis the mesh file was up along when it was imported ("+y": Drapery's own; the mesh
    // was turned to +Y on import). Recorded for the user; nothing reads it back.
    std::string importedUp = "+y";
    bool operator==(const ProjectState&) const = default;
};

}  // namespace drapery
