#pragma once
// Collision bodies for the cloth solver: ground planes, spheres, capsules and closed triangle
// meshes. A mesh body is sampled once into a signed-distance grid (distance through a TriangleBvh,
// sign from the normal of the closest face), then queried by trilinear interpolation, so a
// per-vertex query costs the same for any body size. Distances are positive outside.
//
// Cost: building a mesh body O(G^3 log F) for a G^3 grid; every query O(1).

#include <array>
#include <vector>

#include "project_state.h"

namespace drapery {

// A collider's surface as triangles, for drawing it and for casting shadows on and from it.
struct ColliderSurface {
    std::vector<Vec3> points;
    std::vector<Vec3> normals;                       // unit, per point, outward
    std::vector<std::array<uint32_t, 3>> triangles;  // counter-clockwise seen from outside
};

// Spheres and capsules tessellated (48 segments around), a plane as a square grid of 128 × 128
// cells (fine enough to carry a soft shadow) and half-size `planeHalfSize` centred on its point, a
// mesh body as it is (normals area-weighted). Degenerate input gives what it can (a zero-length
// capsule is a sphere; a zero plane normal is taken as +y).
ColliderSurface colliderSurface(const Collider& collider, double planeHalfSize);

class ColliderSet {
public:
    ColliderSet() = default;
    // Only enabled colliders take part. Throws InvalidInputError for a degenerate body (zero
    // radius, zero normal, a mesh body with no faces or non-finite points).
    explicit ColliderSet(const std::vector<Collider>& colliders, int gridResolution = 64);

    bool empty() const { return m_bodies.empty(); }
    // The deepest penetration of point p (thickness included): returns false when p is clear of
    // every body, else the outward normal and the depth to push it out by.
    bool resolve(const Vec3& p, double thickness, Vec3& normal, double& depth) const;
    // Signed distance to the nearest body (positive outside); +inf with no bodies.
    double distance(const Vec3& p) const;
    // The distance grid of the i-th enabled mesh body (in the colliders' order) at p, as the
    // push-out sees it (+inf outside its grid); where it differs from the true distance, the
    // grid is too coarse for the body there (simulation/body_contacts.h).
    double meshGridDistance(size_t i, const Vec3& p) const;

private:
    struct Body {
        ColliderType type;
        Vec3 a, b;
        double radius = 0;
        bool bounded = false;  // all but planes: lo/hi bound the body
        Vec3 lo, hi;
        // Mesh bodies: a distance grid.
        Vec3 origin;
        double cell = 0;
        int n[3] = {0, 0, 0};
        std::vector<float> sdf;
    };
    static double bodyDistance(const Body& body, const Vec3& p, Vec3* gradient);
    static double gridDistance(const Body& body, const Vec3& p, Vec3* gradient);

    std::vector<Body> m_bodies;
};

}  // namespace drapery
