#pragma once
// Provot mass-spring cloth (X. Provot, "Deformation Constraints in a Mass-Spring Model to Describe
// Rigid Cloth Behavior", Graphics Interface 1995; the paper's §3.1 and reference [4]) integrated
// with position Verlet.
//
// Springs: structural along every edge, bending across every interior edge (joining the two
// vertices opposite it). Lumped masses from the triangle areas. Each frame (1/60 s of simulated
// time) runs as many sub-steps as the stiffest vertex needs for explicit stability
// (dt < 2 / sqrt(sum 2k / m), taken with a 0.8 margin), and no fewer than it takes to keep
// gravity's pull within one sub-step small against the edges (g dt² <= 2e-4 of the mean edge: this
// bounds a soft cloth's sub-step), so no user ever picks a dt. After each sub-step Provot's
// correction shortens every structural spring longer than s · L0 back to s · L0 — both ends
// half each, only the free end next to a pin — sweeping the springs in breadth-first order from
// the pins until the limit holds (alternating the sweep direction). Before the sweeps, tethers keep
// each vertex within s times its rest geodesic distance of its nearest pin (Kim et al., "Long
// Range Attachments", SCA 2012), which removes the stretch a hanging cloth accumulates row by row.
// Intermediate sub-steps get one to eight sweeps (more while frames end beyond the limit, fewer
// once they converge), and up to 40 while a sweep still meets a spring 0.5% beyond its limit —
// those sweeps only over the levels near such springs — so the limit holds after every sub-step
// (within 1%); the frame's last one may go on up to maxProvotSweeps, and its sweeps beyond those
// move the previous positions too, so that projection adds no velocity (otherwise it kicks a soft
// cloth once a frame). Within a level the springs are ordered so that consecutive ones seldom
// share a vertex, and a spring just over its limit is corrected with a polynomial for
// limit / length instead of a square root and a division. The same sweeps lengthen a spring
// shorter than compressionLimit · L0 back to that (not in Provot's paper: a soft k otherwise let
// the cloth shrink in its plane where it gathered instead of folding); a compressed spring never
// asks for extra sweeps (only the planned ones test it), so that floor holds only within a few
// percent after a sub-step (the curtain: 0.86 L0 at a 0.95 floor). Then colliders push vertices out
// (with Coulomb-like friction on the tangential motion), and the cloth is kept a thickness away
// from itself and pulled apart where it already passes through itself (simulation/self_collision.h;
// ClothParams::selfCollision) and off the triangles of body meshes where their distance grids are
// too coarse (simulation/body_contacts.h), before the bodies push out. Wind is a per-triangle force
// along the triangle normal, proportional to the normal component of the wind velocity relative to
// the triangle and to its area (so the same wind moves a fine and a coarse mesh alike); turbulence
// adds gusts that vary smoothly in time and space (a few travelling sine waves, no fluid).
//
// The mesh may be in any length unit (ClothParams::metresPerUnit): the solver keeps positions in
// model units and converts gravity, wind and the areal density, so the motion is the metre
// mesh's, scaled.
//
// Hot loops run on flat arrays. Self-collision's refit, traversal and exact tests run in two lanes
// (simulation/lanes.h) on this machine's two cores, split so that the result is the same at any
// thread count; the springs, Verlet steps and Provot's sweeps run in one thread (docs/NOTES.md
// says why). The same input gives the bit-identical result.
// Cost per sub-step: O(V + E) plus the Provot sweeps, O(E) each.

#include <cstdint>
#include <functional>
#include <memory>
#include <new>
#include <vector>

#include "cloth_param_table.h"
#include "project_state.h"
#include "simulation/body_contacts.h"
#include "simulation/colliders.h"
#include "simulation/lanes.h"
#include "simulation/self_collision.h"

namespace drapery {

// An allocator for 32-byte aligned arrays (the solver's vertex arrays).
template <class T>
struct Aligned32Allocator {
    using value_type = T;
    Aligned32Allocator() = default;
    template <class U>
    Aligned32Allocator(const Aligned32Allocator<U>&) {}
    T* allocate(size_t n) {
        return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(32)));
    }
    void deallocate(T* p, size_t) noexcept { ::operator delete(p, std::align_val_t(32)); }
    template <class U>
    bool operator==(const Aligned32Allocator<U>&) const {
        return true;
    }
    template <class U>
    bool operator!=(const Aligned32Allocator<U>&) const {
        return false;
    }
};
using AlignedDoubles = std::vector<double, Aligned32Allocator<double>>;

class ClothSolver;

struct SolverOptions {
    double frameTime = 1.0 / 60.0;
    int maxSubsteps = 400;
    int maxProvotSweeps = 60;
    bool provot = true;          // false: springs only (tests of divergence detection, benchmarks)
    double substepOverride = 0;  // > 0: force this sub-step (for tests of divergence detection)
    bool simd = true;            // false: the plain loops even where AVX runs (the results are
                                 // bit-identical either way; tests compare them)
    // Threads working on a frame: 1, 2, or 0 for this machine's cores (at most 2). The result
    // does not depend on it.
    int threads = 0;
    // Called after every sub-step with the solver (tests check invariants at that grain).
    std::function<void(const ClothSolver&)> afterSubstep;
};

// Whether this processor runs the solver's AVX loops (SolverOptions::simd).
bool clothSolverHasSimd();

struct SimulationStats {
    int frames = 0;
    int substeps = 0;           // per frame
    double dt = 0;              // sub-step
    double kineticEnergy = 0;   // sum of 1/2 m v^2 (J), end of the last frame
    double maxStretch = 1;      // largest structural length / rest length
    double maxPenetration = 0;  // deepest vertex inside a body (after the push-out), model units
    int provotSweeps = 0;       // in the last sub-step
    long long sweepsRun = 0;    // Provot sweeps since the start (a measure of the work)
    int substepSweeps = 1;  // Provot sweeps planned on each other sub-step, next frame (adaptive)
    double maxSpeed = 0;    // fastest vertex, m/s
    double thickness = 0;   // the cloth thickness in use, model units
    // Self-collision: candidate pairs now, contacts resolved since the start, and triangle pairs
    // found intersecting at the start of the last frame (what untangling works on).
    size_t selfCandidates = 0;
    long long selfContacts = 0;
    long long selfChecks = 0;  // self-collision checks since the start
    size_t selfIntersecting = 0;
    long long bodyContacts = 0;  // exact contacts with body meshes since the start
    size_t bodyCandidates = 0;   // pairs with body meshes' triangles at the last check
};

class ClothSolver {
public:
    // Rest lengths from the mesh's current positions, or from its rest positions when
    // params.restFromStoredMesh. Throws InvalidInputError for an empty mesh, non-finite
    // positions or parameters out of range, and for degenerate colliders.
    ClothSolver(const ClothMesh& mesh, const ClothParams& params,
                const std::vector<Collider>& colliders, const SolverOptions& options = {});

    // New parameters for the next frames (a live slider). Rest lengths and the rest-shape choice
    // stay as they were at construction.
    void setParams(const ClothParams& params);
    const ClothParams& params() const { return m_params; }

    // Advances one frame. Throws SimulationDiverged (NaN/Inf, runaway energy or stretch), after
    // which the solver must not be stepped again.
    void frame();

    std::vector<Vec3> positions() const;
    void positions(std::vector<Vec3>& out) const;
    const SimulationStats& stats() const { return m_stats; }
    size_t springCount() const { return m_a.size(); }
    size_t structuralCount() const { return m_structural; }

private:
    void chooseSubsteps();
    void updateWind();
    void substep(double h, double damping, int provotSweeps, bool selfCheck);
    void accumulateForces(double h);
    int provot(int maxSweeps);
    void prepareProvot();
    // Provot's sweeps as a projection (the history moves too), until no spring is well beyond
    // its limit: after the last sub-step's contacts.
    void settleStretch(int maxSweeps);
    void collide();
    void measure(double h);

    ClothParams m_params;
    SolverOptions m_options;
    ColliderSet m_colliders;
    size_t m_n = 0;
    // Positions, previous positions and forces: 4 doubles per vertex (x, y, z and a zero), aligned
    // to 32 bytes, so a vertex is one AVX load and store in the hot loops.
    AlignedDoubles m_x, m_prev, m_f;
    std::vector<double> m_scratch;  // positions before the end-of-frame Provot sweeps
    std::vector<uint8_t> m_pinned;
    std::vector<double> m_mass, m_invMass;
    std::vector<int> m_tetherPin;  // nearest pin by rest geodesic distance, or -1
    std::vector<double> m_tetherLength;
    std::vector<uint32_t>
        m_tetherAnchor;  // the pin, or the vertex itself without a tether (offset 4 i)
    std::vector<double> m_tetherLimit2;  // (s · length)², +inf without a tether
    // Springs, structural first, then bending: their ends as offsets 4 i into the vertex arrays
    // (vertex indices while the constructor builds the tethers).
    std::vector<uint32_t> m_a, m_b;
    std::vector<double> m_rest;
    // (s L0)² per structural spring, with the tolerance: what Provot's sweeps test against.
    std::vector<double> m_limit2;
    std::vector<double> m_invLimit2;  // 1 / (s L0)², for the correction's polynomial
    size_t m_structural = 0;
    // Where each breadth-first level of the structural springs ends (increasing; the last is
    // m_structural): Provot's extra sweeps stop two levels past the deepest spring found beyond
    // its limit.
    std::vector<uint32_t> m_levelEnd;
    double m_meanRest = 0;  // mean structural rest length
    // Provot sweeps on the sub-steps before a frame's last (adaptive: see frame()). A run starts at
    // the most, as a cloth set free has its fall ahead of it.
    int m_substepSweeps = 8;
    std::vector<uint32_t> m_tris;  // 3 per triangle, for the wind
    std::vector<Vec3> m_wind;      // wind velocity per triangle, this frame
    double m_meanArea = 1;
    double m_thickness = 0;
    double m_autoThickness = 0;  // a quarter of the mean edge: the thickness when params give 0
    // The second thread, made when self-collision (all that runs in it) is first on.
    std::unique_ptr<Lanes> m_lanes;
    int m_threads = 0;
    void ensureLanes();
    SelfCollision m_self;
    BodyContacts m_bodies;
    std::vector<double> m_frameStart;  // positions at the frame's start (self-collision)
    double m_relativeMotion = 0;       // the last frame's, for the number of checks
    int m_substepsSinceCheck = 0;
    // The model's unit in metres, and the areal density in kg per square model unit: the solver
    // works in model units with gravity and wind converted, so a mesh in millimetres hangs as
    // the same cloth in metres would (fixed at construction, like the rest-shape choice).
    double m_unit = 1;
    double m_density = 0;
    double m_time = 0;
    std::vector<double> m_valenceStructural,
        m_valenceBending;  // per vertex, for the stability bound
    SimulationStats m_stats;
};

// Runs `frames` frames from the mesh and returns the final positions (pinned vertices exactly as
// they were). progress(frame) is called after each frame; returning false stops early.
std::vector<Vec3> simulateCloth(const ClothMesh& mesh, const ClothParams& params,
                                const std::vector<Collider>& colliders, int frames,
                                SimulationStats* stats = nullptr, const SolverOptions& options = {},
                                const std::function<bool(int)>& progress = {});

}  // namespace drapery
