#pragma once
// Cast shadows of the key light and ambient occlusion, computed on the CPU per vertex: from each
// receiving vertex a few rays go toward the light (spread over the light's apparent disc, so the
// penumbra widens with the distance to the occluder as a real soft light's does) and the fraction
// that reaches the light unblocked is the vertex's light visibility. The view interpolates it
// across triangles and darkens the lit colour by the key light's share.
//
// Why not shadow maps: VTK's shadow-map passes draw only opaque geometry (the bodies are
// translucent), make every light cast, and change the look of the whole picture; per-vertex
// visibility is deterministic, needs no OpenGL (tests and the CLI compute the same values) and is
// exactly as fine as the cloth the illustrator is looking at.
//
// Cost: O(V · S · log F) for V receivers, S samples and F occluding triangles.

#include <vector>

#include "geometry/triangle_bvh.h"
#include "project_state.h"

namespace drapery {

struct ShadowParams {
    double softness = 4.0;  // degrees: the light's apparent radius (0: a point light, hard edges)
    int samples = 8;        // rays per vertex (1: hard shadow)
    int threads = 0;        // worker threads (0: one per core)
    bool operator==(const ShadowParams&) const = default;
};

// Unit world direction toward the view's key light: a camera light at `azimuth` degrees around
// the view axis and `elevation` degrees above it (RenderSettings::lightAzimuth/lightElevation).
// \pre camera.valid
Vec3 keyLightDirection(const CameraState& camera, double azimuthDeg, double elevationDeg);

// For each point, the fraction in [0, 1] of rays toward the light (unit `toLight`) that meet no
// occluder. Rays start `bias` along their direction, so a receiver that is also an occluder does
// not shadow itself through its own neighbouring triangles; pass about a quarter of its edge
// length. Deterministic: the same input gives the same values.
std::vector<float> lightVisibility(const TriangleBvh& occluders, const std::vector<Vec3>& points,
                                   const Vec3& toLight, double bias,
                                   const ShadowParams& params = {});

// One surface of a scene: its points and triangles (indices into its points); a surface that does
// not cast (a ground plane below everything) only receives.
struct ShadowSurface {
    const std::vector<Vec3>* points = nullptr;
    const std::vector<std::array<uint32_t, 3>>* triangles = nullptr;
    bool casts = true;
    bool twoSided = false;  // cloth: both sides are seen; a closed body only from outside
};

// Light visibility of every point of every surface, with all casting surfaces as occluders (one
// BVH). Each surface's bias is half its mean edge length. With several samples, a vertex's rays
// start over its patch of surface (the vertex and points toward its triangles' centroids), so its
// value is the lit share of the patch. With a soft light (softness > 0) each surface's values
// are then averaged with their neighbours, twice (six times on a two-sided surface: cloth): a
// shadow edge sharper than the triangles (a fold's own shadow, cast by a ridge that is itself a
// chain of triangle edges) spreads over a few of them instead of showing them as saw-teeth,
// which toon bands would cut into a zig-zag; wholly lit and wholly dark regions keep 1 and 0.
// Returns one array per surface.
std::vector<std::vector<float>> sceneLightVisibility(const std::vector<ShadowSurface>& surfaces,
                                                     const Vec3& toLight,
                                                     const ShadowParams& params = {});

// Ambient occlusion: how open the space above a point is. From each vertex, on each side of the
// surface that is seen, `samples` rays leave over the hemisphere around the vertex normal
// (cosine-weighted: a Vogel spiral on the unit disc lifted onto the hemisphere, the same pattern
// at every vertex, so there is no noise to blur away); a ray that meets a surface within `radius`
// closes its share by 1 - t / radius. The openness in [0, 1] (1: nothing near) is then averaged
// with the neighbours twice, as the shadows are. It does not depend on the camera or the lights,
// so it is computed once per shape.
//
// Why not screen-space occlusion (VTK's SSAO pass): it speckles (a few random samples per pixel),
// its cost grows with the pixels (an 8K export spent most of its 20 s in it), and its result
// changes as the camera moves; per-vertex occlusion has none of these and is the same in every view
// and in every layer of an export.
//
// Cost: O(V · S · log F) for V vertex sides, S samples and F triangles.
struct OcclusionParams {
    double radius = 0.0;  // reach of the occlusion; 0: 4% of the diagonal of the cloth (surface 0)
    int samples = 32;     // rays per vertex side
    int threads = 0;      // worker threads (0: one per core)
    bool operator==(const OcclusionParams&) const = default;
};

struct SurfaceOcclusion {
    std::vector<float> front;  // the side the vertex normal (from the triangles' winding) points to
    std::vector<float> back;   // the other side; equal to front on a one-sided surface
};

// Openness of every point of every surface, with every casting surface as an occluder.
std::vector<SurfaceOcclusion> sceneAmbientOcclusion(const std::vector<ShadowSurface>& surfaces,
                                                    const OcclusionParams& params = {});

}  // namespace drapery
