#pragma once
// Cast shadows of the key light, computed on the CPU per vertex: from each receiving vertex a few
// rays go toward the light (spread over the light's apparent disc, so the penumbra widens with the
// distance to the occluder as a real soft light's does) and the fraction that reaches the light
// unblocked is the vertex's light visibility. The view interpolates it across triangles and
// darkens the lit colour by the key light's share.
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
};

// Light visibility of every point of every surface, with all casting surfaces as occluders (one
// BVH). Each surface's bias is half its mean edge length. With a soft light (softness > 0) each
// surface's values are then averaged with their neighbours twice, so a shadow edge sharper than
// the triangles (a fold's own shadow) spreads over about two of them instead of showing them as
// saw-teeth; wholly lit and wholly dark regions keep 1 and 0. Returns one array per surface.
std::vector<std::vector<float>> sceneLightVisibility(const std::vector<ShadowSurface>& surfaces,
                                                     const Vec3& toLight,
                                                     const ShadowParams& params = {});

}  // namespace drapery
