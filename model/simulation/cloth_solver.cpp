#include "simulation/cloth_solver.h"

#include <algorithm>

#include "errors.h"
#include "mesh/mesh_stats.h"
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <cmath>
#include <deque>
#include <limits>
#include <queue>
#include <sstream>

namespace drapery {

namespace {

// No draping cloth moves this fast (m/s); a vertex that does is an unstable integration.
constexpr double kRunawaySpeed = 500.0;
// The cloth's areal density (kg/m²) and the wind's drag rate (1/s). Only their ratio to k matters
// for the shape; 10 kg/m² makes the default k = 400 stretch a hanging skirt by about 14%
// elastically — Provot's regime: springs soft enough for few sub-steps a frame, the correction
// holding the stretch at s — and a 5 m/s wind push about half as hard as gravity.
constexpr double kArealDensity = 10.0;
constexpr int kSubstepSweeps = 1;
// A sub-step in which gravity alone moves a free vertex by more than this share of the mean rest
// edge length (g h² / L̄) is too long for Provot's few sweeps per sub-step to hold the limit (see
// chooseSubsteps). The default skirt's stability bound gives 1.93e-4.
constexpr double kMaxSagPerSubstep = 2e-4;
// The sweeps per sub-step adapt between kSubstepSweeps and this from frame to frame, rising while
// frames end with springs beyond kStretchToAdapt · s (see frame()).
constexpr int kMaxSubstepSweeps = 8;
constexpr double kStretchToAdapt = 1.005;
// Within a sub-step, sweeps go on past the planned count while the last one met a spring more
// than 0.5% beyond its limit (kStretchToAdapt, squared against the tested limit², which carries a
// 1e-3 tolerance), up to kMaxSweepsInASubstep: the frame-to-frame count lags a swinging or
// landing cloth, and the issue asks for the limit after every step, not only at frame ends
// (the default skirt swinging free reached 1.0115 s in a sub-step of frame 47 without this).
constexpr double kBeyondFactor = kStretchToAdapt * kStretchToAdapt / 1.001;
// (40, not 16: most of those sweeps take only the levels near the springs beyond their limits,
// and the curtain needed more than 16 in a few sub-steps, reaching 1.015 s.)
constexpr int kMaxSweepsInASubstep = 40;
constexpr size_t kLevelsPast = 2;
constexpr double kWindRate = 1.0;
// Sub-steps between self-collision checks, about (the frame's last always checks), and frames
// between searches for intersections while none is found.
constexpr int kSubstepsPerCheck = 16;
constexpr double kCheckMotion = 0.5;
constexpr int kIntersectionSearchEvery = 4;

void require(bool ok, const std::string& what) {
    if (!ok) throw InvalidInputError(what);
}

// Wind gusts: a few sine waves travelling along the wind, with incommensurate frequencies, so
// the force varies smoothly and without a visible period. Values in about [-1, 1].
double gust(const Vec3& p, double t, int k) {
    static const double freq[3][4] = {
        {1.3, 2.1, 0.7, 0.0}, {0.9, 1.7, 2.9, 1.1}, {2.3, 0.5, 1.9, 2.2}};
    const double* f = freq[k % 3];
    return 0.5 * std::sin(f[0] * 3.1 * t + f[1] * 2.0 * p[0] + f[2] * 1.3 * p[1] + f[3]) +
           0.3 * std::sin(f[1] * 5.3 * t - f[2] * 3.7 * p[2] + f[0] * 2.9 * p[1] + 1.7 * k) +
           0.2 * std::sin(f[2] * 8.9 * t + f[0] * 6.1 * (p[0] + p[2]) + 0.4 * k);
}

// ---- The hot loops, as plain C++ and as AVX ---------------------------------------------------
// Vertex arrays hold 4 doubles per vertex (x, y, z, 0). The AVX versions do exactly the plain
// versions' arithmetic, operation for operation and in the same order, and nothing is fused (the
// "avx" target has no FMA, and this file is built with -ffp-contract=off so a -march build cannot
// contract the plain loops either), so both give bit-identical results and a run does not depend
// on which one the processor picks.

// d = x[b] - x[a] on the x, y, z lanes (a and b are offsets of vertices); returns |d|².
inline double difference(const double* x, size_t a, size_t b, double& dx, double& dy, double& dz) {
    dx = x[b] - x[a];
    dy = x[b + 1] - x[a + 1];
    dz = x[b + 2] - x[a + 2];
    return dx * dx + dy * dy + dz * dz;
}

// p[a] += ea d, p[b] -= eb d on the x, y, z lanes.
inline void moveEnds(double* p, size_t a, size_t b, double ea, double eb, double dx, double dy,
                     double dz) {
    p[a] += ea * dx;
    p[a + 1] += ea * dy;
    p[a + 2] += ea * dz;
    p[b] -= eb * dx;
    p[b + 1] -= eb * dy;
    p[b + 2] -= eb * dz;
}

// Structural or bending spring forces of springs [first, last): f[a] += c d, f[b] -= c d with
// d = x[b] - x[a] and c = k (1 - L0 / |d|), in spring order.
void springForcesPlain(const double* x, double* f, const uint32_t* A, const uint32_t* B,
                       const double* L, size_t first, size_t last, double k) {
    for (size_t s = first; s < last; ++s) {
        const size_t a = A[s], b = B[s];
        double dx, dy, dz;
        const double len2 = difference(x, a, b, dx, dy, dz);
        if (len2 <= 0) continue;
        const double c = k * (1.0 - L[s] / std::sqrt(len2));
        moveEnds(f, a, b, c, c, dx, dy, dz);
    }
}

// Position Verlet with damping for the free vertices: x' = x + keep (x - x_prev) + f h² / m.
void verletPlain(double* x, double* xp, const double* f, const double* inv, const uint8_t* pinned,
                 size_t n, double h2, double keep) {
    for (size_t i = 0; i < n; ++i) {
        if (pinned[i]) continue;
        const double s = h2 * inv[i];
        for (size_t k = 4 * i; k < 4 * i + 3; ++k) {
            const double next = x[k] + keep * (x[k] - xp[k]) + f[k] * s;
            xp[k] = x[k];
            x[k] = next;
        }
    }
}

// Tethers: vertex i is pulled back onto the sphere of radius s L_i around its anchor (its nearest
// pin) when outside it. Each test reads only pinned anchors and writes only vertex i, so the
// order does not matter and four can be tested at once.
struct Tethers {
    double* x;
    const uint32_t* anchor;
    const double* limit2;  // (s L_i)²; +inf for a vertex without a tether
    const double* length;  // L_i
    double stretchRate;
};

__attribute__((always_inline)) inline void tetherVertex(const Tethers& t, size_t i) {
    double* __restrict x = t.x;
    const size_t a = t.anchor[i], b = 4 * i;
    double dx, dy, dz;
    const double len2 = difference(x, a, b, dx, dy, dz);
    if (len2 <= t.limit2[i]) return;
    const double limit = t.stretchRate * t.length[i];
    const double scale = limit / std::sqrt(len2);
    x[b] = x[a] + dx * scale;
    x[b + 1] = x[a + 1] + dy * scale;
    x[b + 2] = x[a + 2] + dz * scale;
}

void tethersPlain(const Tethers& t, size_t n) {
    for (size_t i = 0; i < n; ++i) tetherVertex(t, i);
}

// What one Provot sweep reads and writes: the structural springs in sweep order (ends, squared
// limits with the tolerance, their exact inverses, rest lengths) and the pins.
struct ProvotSweep {
    double* x;
    const uint32_t* a;
    const uint32_t* b;
    const double* limit2;
    const double* invLimit2;  // 1 / (s L0)², without the tolerance
    const double* rest;
    const uint8_t* pinned;
    double stretchRate;
    double compression;  // compressionLimit: the shortest a spring may be, over its rest length
    double floorFactor;  // a spring's tested squared floor over its tested squared limit
};

// A spring over its limit by u = |d|² / (s L0)² ≤ kNearLimit has limit / |d| = u^(-1/2) taken
// from its Taylor polynomial at 1, 1 - (u-1)/2 + 3/8 (u-1)², whose error 5/16 (u-1)³ leaves the
// corrected spring at most 4e-5 over its limit (10 times inside the sweeps' tolerance) and saves
// the square root and the division, which lie on the sweep's dependency chain from spring to
// spring. On a hanging cloth nearly every correction is of a spring just over its limit.
constexpr double kNearLimit = 1.05;

// Spring i over its limit is shortened to it: both ends half each, only the free end next to a
// pin (Provot's rule).
__attribute__((always_inline)) inline void provotCorrect(const ProvotSweep& p, size_t i, double dx,
                                                         double dy, double dz, double len2) {
    double* __restrict x = p.x;
    const size_t a = p.a[i], b = p.b[i];
    const bool pa = p.pinned[a / 4], pb = p.pinned[b / 4];
    const double wa = pa ? 0.0 : (pb ? 1.0 : 0.5), wb = pb ? 0.0 : (pa ? 1.0 : 0.5);
    const double u = len2 * p.invLimit2[i];
    const double ratio = u <= kNearLimit ? (0.375 * u - 1.25) * u + 1.875
                                         : p.stretchRate * p.rest[i] / std::sqrt(len2);
    const double excess = 1.0 - ratio;
    moveEnds(x, a, b, wa * excess, wb * excess, dx, dy, dz);
}

// What a sweep found: every spring within its limit, some over it, or some well beyond it (more
// than kStretchToAdapt times the limit).
enum SweepResult : int { kWithin = 0, kOver = 1, kBeyond = 2 };

// Spring i shorter than its floor is lengthened to it, the same way, with an exact square root
// (few springs on the default cloth; a soft one keeps many at the floor). A spring of length zero
// has no direction to grow in and is left.
__attribute__((noinline)) void provotLengthen(const ProvotSweep& p, size_t i, double dx, double dy,
                                              double dz, double len2) {
    if (len2 == 0) return;
    double* __restrict x = p.x;
    const size_t a = p.a[i], b = p.b[i];
    const bool pa = p.pinned[a / 4], pb = p.pinned[b / 4];
    const double wa = pa ? 0.0 : (pb ? 1.0 : 0.5), wb = pb ? 0.0 : (pa ? 1.0 : 0.5);
    const double excess =
        1.0 - p.compression * p.rest[i] / std::sqrt(len2);  // negative: the ends part
    moveEnds(x, a, b, wa * excess, wb * excess, dx, dy, dz);
}

// Checks spring i against its limit (and its floor, with Floor) and corrects it; returns what it
// found. Only a stretched spring counts as beyond (the extra sweeps are for the stretch limit).
template <bool Floor>
__attribute__((always_inline)) inline int provotSpring(const ProvotSweep& p, size_t i) {
    const double* x = p.x;
    const size_t a = p.a[i], b = p.b[i];
    double dx, dy, dz;
    const double len2 = difference(x, a, b, dx, dy, dz);
    const double limit2 = p.limit2[i];
    if (len2 <= limit2) {
        if (!Floor || len2 >= limit2 * p.floorFactor) return kWithin;
        provotLengthen(p, i, dx, dy, dz, len2);
        return len2 > 0 ? kOver : kWithin;
    }
    provotCorrect(p, i, dx, dy, dz, len2);
    return len2 > limit2 * kBeyondFactor ? kBeyond : kOver;
}

// What a sweep found: the worst SweepResult of its springs, and the end of the springs it found
// well beyond their limits (one past the highest such index; 0 if none).
struct SweepFound {
    int worst = kWithin;
    size_t end = 0;
    void add(int result, size_t i) {
        worst = std::max(worst, result);
        if (result == kBeyond) end = std::max(end, i + 1);
    }
};

// One Gauss-Seidel sweep over springs [first, last), forwards or backwards.
template <bool Floor>
SweepFound provotSweepPlain(const ProvotSweep& p, size_t first, size_t last, bool backwards) {
    SweepFound found;
    if (backwards) {
        for (size_t i = last; i-- > first;) found.add(provotSpring<Floor>(p, i), i);
    } else {
        for (size_t i = first; i < last; ++i) found.add(provotSpring<Floor>(p, i), i);
    }
    return found;
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define DRAPERY_HAVE_AVX_PATH 1

// |d_i|² of four differences d_i = (x, y, z, 0), as the plain loops compute it,
// (dx² + dy²) + dz²: (x0 x1 z0 z1), (y0 y1 0 0), (x2 x3 z2 z3), (y2 y3 0 0) -> the x, y and z of
// the four.
__attribute__((target("avx"), always_inline)) inline __m256d squaredLengths4(__m256d d0, __m256d d1,
                                                                             __m256d d2,
                                                                             __m256d d3) {
    const __m256d t0 = _mm256_unpacklo_pd(d0, d1), t1 = _mm256_unpackhi_pd(d0, d1);
    const __m256d t2 = _mm256_unpacklo_pd(d2, d3), t3 = _mm256_unpackhi_pd(d2, d3);
    const __m256d dx = _mm256_permute2f128_pd(t0, t2, 0x20),
                  dz = _mm256_permute2f128_pd(t0, t2, 0x31);
    const __m256d dy = _mm256_permute2f128_pd(t1, t3, 0x20);
    return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                         _mm256_mul_pd(dz, dz));
}

// Four springs at a time: the eight ends are loaded as whole vertices, the four differences
// transposed into x, y and z lanes, the four lengths and coefficients computed at once; the
// forces are then added back spring by spring in the plain loop's order.
__attribute__((target("avx"))) void springForcesAvx(const double* x, double* f, const uint32_t* A,
                                                    const uint32_t* B, const double* L,
                                                    size_t first, size_t last, double k) {
    const __m256d kk = _mm256_set1_pd(k), one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
    size_t s = first;
    for (; s + 4 <= last; s += 4) {
        const size_t a0 = A[s], a1 = A[s + 1], a2 = A[s + 2], a3 = A[s + 3];
        const size_t b0 = B[s], b1 = B[s + 1], b2 = B[s + 2], b3 = B[s + 3];
        const __m256d d0 = _mm256_sub_pd(_mm256_load_pd(x + b0), _mm256_load_pd(x + a0));
        const __m256d d1 = _mm256_sub_pd(_mm256_load_pd(x + b1), _mm256_load_pd(x + a1));
        const __m256d d2 = _mm256_sub_pd(_mm256_load_pd(x + b2), _mm256_load_pd(x + a2));
        const __m256d d3 = _mm256_sub_pd(_mm256_load_pd(x + b3), _mm256_load_pd(x + a3));
        const __m256d len2 = squaredLengths4(d0, d1, d2, d3);
        const __m256d ratio = _mm256_div_pd(_mm256_loadu_pd(L + s), _mm256_sqrt_pd(len2));
        // A zero-length spring exerts nothing (the plain loop skips it).
        const __m256d c = _mm256_and_pd(_mm256_cmp_pd(len2, zero, _CMP_GT_OQ),
                                        _mm256_mul_pd(kk, _mm256_sub_pd(one, ratio)));
        const __m256d lo = _mm256_permute2f128_pd(c, c, 0x00),
                      hi = _mm256_permute2f128_pd(c, c, 0x11);
        const __m256d c0 = _mm256_permute_pd(lo, 0x0), c1 = _mm256_permute_pd(lo, 0xF);
        const __m256d c2 = _mm256_permute_pd(hi, 0x0), c3 = _mm256_permute_pd(hi, 0xF);
        const __m256d f0 = _mm256_mul_pd(c0, d0), f1 = _mm256_mul_pd(c1, d1);
        const __m256d f2 = _mm256_mul_pd(c2, d2), f3 = _mm256_mul_pd(c3, d3);
        _mm256_store_pd(f + a0, _mm256_add_pd(_mm256_load_pd(f + a0), f0));
        _mm256_store_pd(f + b0, _mm256_sub_pd(_mm256_load_pd(f + b0), f0));
        _mm256_store_pd(f + a1, _mm256_add_pd(_mm256_load_pd(f + a1), f1));
        _mm256_store_pd(f + b1, _mm256_sub_pd(_mm256_load_pd(f + b1), f1));
        _mm256_store_pd(f + a2, _mm256_add_pd(_mm256_load_pd(f + a2), f2));
        _mm256_store_pd(f + b2, _mm256_sub_pd(_mm256_load_pd(f + b2), f2));
        _mm256_store_pd(f + a3, _mm256_add_pd(_mm256_load_pd(f + a3), f3));
        _mm256_store_pd(f + b3, _mm256_sub_pd(_mm256_load_pd(f + b3), f3));
    }
    springForcesPlain(x, f, A, B, L, s, last, k);
}

// Tests springs s0..s3 (in sweep order) against their squared limits (and floors, with Floor);
// returns the first one outside them, or 4.
template <bool Floor>
__attribute__((target("avx"), always_inline)) inline int provotTest4Avx(const ProvotSweep& p,
                                                                        size_t s0, size_t s1,
                                                                        size_t s2, size_t s3,
                                                                        __m256d limit2,
                                                                        __m256d floorFactor) {
    const double* x = p.x;
    const __m256d d0 = _mm256_sub_pd(_mm256_load_pd(x + p.b[s0]), _mm256_load_pd(x + p.a[s0]));
    const __m256d d1 = _mm256_sub_pd(_mm256_load_pd(x + p.b[s1]), _mm256_load_pd(x + p.a[s1]));
    const __m256d d2 = _mm256_sub_pd(_mm256_load_pd(x + p.b[s2]), _mm256_load_pd(x + p.a[s2]));
    const __m256d d3 = _mm256_sub_pd(_mm256_load_pd(x + p.b[s3]), _mm256_load_pd(x + p.a[s3]));
    const __m256d len2 = squaredLengths4(d0, d1, d2, d3);
    __m256d outside = _mm256_cmp_pd(len2, limit2, _CMP_GT_OQ);
    if (Floor)
        outside = _mm256_or_pd(outside,
                               _mm256_cmp_pd(len2, _mm256_mul_pd(limit2, floorFactor), _CMP_LT_OQ));
    const int over = _mm256_movemask_pd(outside);
    return over ? __builtin_ctz(unsigned(over)) : 4;
}

// Four springs are tested at once (most are within their limit: a sub-step's first sweep finds
// about 2% over on the hanging skirt); from the first one over its limit, in sweep order, the rest
// of the four are taken one by one as the plain sweep takes them, so every test sees the
// corrections before it and the result is the plain sweep's, bit for bit.
template <bool Floor>
__attribute__((target("avx"))) SweepFound provotSweepAvx(const ProvotSweep& p, size_t first,
                                                         size_t last, bool backwards) {
    SweepFound found;
    // In a register for the whole sweep (read through p, it is reloaded after every store to x).
    const __m256d floorFactor = _mm256_set1_pd(p.floorFactor);
    if (!backwards) {
        size_t i = first;
        for (; i + 4 <= last; i += 4) {
            const int lane = provotTest4Avx<Floor>(p, i, i + 1, i + 2, i + 3,
                                                   _mm256_loadu_pd(p.limit2 + i), floorFactor);
            if (lane == 4) continue;
            for (size_t j = i + size_t(lane); j < i + 4; ++j)
                found.add(provotSpring<Floor>(p, j), j);
        }
        for (; i < last; ++i) found.add(provotSpring<Floor>(p, i), i);
    } else {
        size_t i = last;
        for (; i >= first + 4; i -= 4) {
            // Springs i-1, i-2, i-3, i-4 in this order.
            const __m256d forwards = _mm256_loadu_pd(p.limit2 + i - 4);
            const __m256d limits =
                _mm256_permute_pd(_mm256_permute2f128_pd(forwards, forwards, 0x01), 0x5);
            const int lane =
                provotTest4Avx<Floor>(p, i - 1, i - 2, i - 3, i - 4, limits, floorFactor);
            if (lane == 4) continue;
            for (size_t j = i - 1 - size_t(lane); j + 4 >= i; --j) {
                found.add(provotSpring<Floor>(p, j), j);
                if (j == i - 4) break;
            }
        }
        while (i-- > first) found.add(provotSpring<Floor>(p, i), i);
    }
    return found;
}

__attribute__((target("avx"))) void verletAvx(double* x, double* xp, const double* f,
                                              const double* inv, const uint8_t* pinned, size_t n,
                                              double h2, double keep) {
    const __m256d k = _mm256_set1_pd(keep);
    for (size_t i = 0; i < n; ++i) {
        if (pinned[i]) continue;
        const __m256d s = _mm256_set1_pd(h2 * inv[i]);
        const __m256d xi = _mm256_load_pd(x + 4 * i), pi = _mm256_load_pd(xp + 4 * i),
                      fi = _mm256_load_pd(f + 4 * i);
        _mm256_store_pd(xp + 4 * i, xi);
        _mm256_store_pd(x + 4 * i,
                        _mm256_add_pd(_mm256_add_pd(xi, _mm256_mul_pd(k, _mm256_sub_pd(xi, pi))),
                                      _mm256_mul_pd(fi, s)));
    }
}

__attribute__((target("avx"))) void tethersAvx(const Tethers& t, size_t n) {
    const double* x = t.x;
    size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        const __m256d d0 =
            _mm256_sub_pd(_mm256_load_pd(x + 4 * i), _mm256_load_pd(x + t.anchor[i]));
        const __m256d d1 =
            _mm256_sub_pd(_mm256_load_pd(x + 4 * i + 4), _mm256_load_pd(x + t.anchor[i + 1]));
        const __m256d d2 =
            _mm256_sub_pd(_mm256_load_pd(x + 4 * i + 8), _mm256_load_pd(x + t.anchor[i + 2]));
        const __m256d d3 =
            _mm256_sub_pd(_mm256_load_pd(x + 4 * i + 12), _mm256_load_pd(x + t.anchor[i + 3]));
        const __m256d len2 = squaredLengths4(d0, d1, d2, d3);
        int over =
            _mm256_movemask_pd(_mm256_cmp_pd(len2, _mm256_loadu_pd(t.limit2 + i), _CMP_GT_OQ));
        for (; over; over &= over - 1) tetherVertex(t, i + size_t(__builtin_ctz(unsigned(over))));
    }
    for (; i < n; ++i) tetherVertex(t, i);
}

bool haveAvx() {
    static const bool yes = __builtin_cpu_supports("avx");
    return yes;
}
#endif

void springForces(bool simd, const double* x, double* f, const uint32_t* A, const uint32_t* B,
                  const double* L, size_t first, size_t last, double k) {
#ifdef DRAPERY_HAVE_AVX_PATH
    if (simd && haveAvx()) return springForcesAvx(x, f, A, B, L, first, last, k);
#endif
    springForcesPlain(x, f, A, B, L, first, last, k);
}

void verlet(bool simd, double* x, double* xp, const double* f, const double* inv,
            const uint8_t* pinned, size_t n, double h2, double keep) {
#ifdef DRAPERY_HAVE_AVX_PATH
    if (simd && haveAvx()) return verletAvx(x, xp, f, inv, pinned, n, h2, keep);
#endif
    verletPlain(x, xp, f, inv, pinned, n, h2, keep);
}

void tethers(bool simd, const Tethers& t, size_t n) {
#ifdef DRAPERY_HAVE_AVX_PATH
    if (simd && haveAvx()) return tethersAvx(t, n);
#endif
    tethersPlain(t, n);
}

// floor: test the compression limit too (the planned, whole sweeps; the extra ones, local to the
// stretched springs, do not, as the floor's test costs a quarter of a sweep).
SweepFound provotSweep(bool simd, bool floor, const ProvotSweep& p, size_t first, size_t last,
                       bool backwards) {
#ifdef DRAPERY_HAVE_AVX_PATH
    if (simd && haveAvx())
        return floor ? provotSweepAvx<true>(p, first, last, backwards)
                     : provotSweepAvx<false>(p, first, last, backwards);
#endif
    return floor ? provotSweepPlain<true>(p, first, last, backwards)
                 : provotSweepPlain<false>(p, first, last, backwards);
}

// Orders springs [begin, end) by a greedy edge colouring (in their order, each takes the
// smallest colour neither end has yet; stable within a colour), so that springs sharing a vertex
// are apart. taken: a zero per vertex (scratch, left zero).
void orderByColour(std::vector<uint32_t>& A, std::vector<uint32_t>& B, std::vector<double>& rest,
                   size_t begin, size_t end, std::vector<uint64_t>& taken) {
    std::vector<std::pair<int, size_t>> order;
    order.reserve(end - begin);
    for (size_t i = begin; i < end; ++i) {
        uint64_t& ta = taken[A[i]];
        uint64_t& tb = taken[B[i]];  // (a and b differ: no spring joins a vertex to itself)
        const uint64_t both = ta | tb;
        const int colour =
            ~both ? __builtin_ctzll(~both) : 63;  // a vertex of valence > 63 shares colour 63
        ta |= uint64_t(1) << colour;
        tb |= uint64_t(1) << colour;
        order.emplace_back(colour, i);
    }
    std::stable_sort(order.begin(), order.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<uint32_t> a(end - begin), b(end - begin);
    std::vector<double> r(end - begin);
    for (size_t k = 0; k < order.size(); ++k) {
        a[k] = A[order[k].second];
        b[k] = B[order[k].second];
        r[k] = rest[order[k].second];
    }
    for (size_t i = begin; i < end; ++i) taken[A[i]] = taken[B[i]] = 0;
    std::copy(a.begin(), a.end(), A.begin() + long(begin));
    std::copy(b.begin(), b.end(), B.begin() + long(begin));
    std::copy(r.begin(), r.end(), rest.begin() + long(begin));
}

}  // namespace

bool clothSolverHasSimd() {
#ifdef DRAPERY_HAVE_AVX_PATH
    return haveAvx();
#else
    return false;
#endif
}

ClothSolver::ClothSolver(const ClothMesh& mesh, const ClothParams& params,
                         const std::vector<Collider>& colliders, const SolverOptions& options)
    : m_params(params), m_options(options), m_colliders(colliders) {
    validateClothParams(params);
    m_unit = params.metresPerUnit;
    m_density = kArealDensity * m_unit * m_unit;
    require(mesh.n_vertices() > 0 && mesh.n_faces() > 0, "the mesh is empty");
    m_n = mesh.n_vertices();
    require(m_n < (size_t(1) << 30), "the mesh has too many vertices to simulate (at most 2^30)");
    m_x.assign(4 * m_n, 0.0);
    m_pinned.resize(m_n);
    for (auto v : mesh.vertices()) {
        const Vec3& p = mesh.point(v);
        require(finite(p), "vertex " + std::to_string(v.idx()) + " has a non-finite position");
        for (int k = 0; k < 3; ++k) m_x[4 * size_t(v.idx()) + size_t(k)] = p[k];
        m_pinned[size_t(v.idx())] = mesh.pinned(v) ? 1 : 0;
    }
    m_prev = m_x;
    m_f.assign(4 * m_n, 0.0);

    auto restPoint = [&](VertexHandle v) {
        return params.restFromStoredMesh ? mesh.rest(v) : mesh.point(v);
    };
    // Structural springs in breadth-first order from the pins, so Provot's sweeps carry a
    // correction from a pin down the cloth in one pass.
    std::vector<int> depth(m_n, -1);
    std::deque<int> queue;
    for (size_t i = 0; i < m_n; ++i)
        if (m_pinned[i]) {
            depth[i] = 0;
            queue.push_back(int(i));
        }
    for (size_t seed = 0; seed < m_n; ++seed) {
        if (depth[seed] >= 0) continue;
        if (queue.empty()) {
            depth[seed] = 0;
            queue.push_back(int(seed));
        }
        while (!queue.empty()) {
            const int v = queue.front();
            queue.pop_front();
            for (auto w : mesh.vv_range(VertexHandle(v)))
                if (depth[size_t(w.idx())] < 0) {
                    depth[size_t(w.idx())] = depth[size_t(v)] + 1;
                    queue.push_back(w.idx());
                }
        }
    }
    std::vector<std::pair<int, EdgeHandle>> edges;
    for (auto e : mesh.edges()) {
        const auto h = mesh.halfedge_handle(e, 0);
        const int a = mesh.from_vertex_handle(h).idx(), b = mesh.to_vertex_handle(h).idx();
        edges.emplace_back(std::min(depth[size_t(a)], depth[size_t(b)]), e);
    }
    std::stable_sort(edges.begin(), edges.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    m_valenceStructural.assign(m_n, 0);
    m_valenceBending.assign(m_n, 0);
    for (const auto& [d, e] : edges) {
        const auto h = mesh.halfedge_handle(e, 0);
        const auto a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
        m_a.push_back(uint32_t(a.idx()));
        m_b.push_back(uint32_t(b.idx()));
        m_rest.push_back((restPoint(a) - restPoint(b)).norm());
        m_valenceStructural[size_t(a.idx())] += 1;
        m_valenceStructural[size_t(b.idx())] += 1;
    }
    m_structural = m_a.size();
    for (size_t i = 0; i < m_structural; ++i) m_meanRest += m_rest[i];
    m_meanRest /= double(std::max<size_t>(m_structural, 1));
    for (auto e : mesh.edges()) {
        if (mesh.is_boundary(e)) continue;
        const auto h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
        const auto c = mesh.to_vertex_handle(mesh.next_halfedge_handle(h0));
        const auto d = mesh.to_vertex_handle(mesh.next_halfedge_handle(h1));
        if (c == d) continue;
        m_a.push_back(uint32_t(c.idx()));
        m_b.push_back(uint32_t(d.idx()));
        m_rest.push_back((restPoint(c) - restPoint(d)).norm());
        m_valenceBending[size_t(c.idx())] += 1;
        m_valenceBending[size_t(d.idx())] += 1;
    }
    // Within each level (levels keep their order, so a sweep still carries a correction from the
    // pins down the cloth), structural springs that share no vertex follow one another. Where
    // consecutive springs share a vertex, one correction's moved end is the next one's input and
    // the processor waits for it; a sweep of the hanging skirt corrects several hundred springs.
    // (Ordering the bending springs so for the force loop measured no gain.)
    {
        std::vector<uint64_t> taken(m_n, 0);
        for (size_t begin = 0; begin < m_structural;) {
            size_t end = begin;
            while (end < m_structural && edges[end].first == edges[begin].first) ++end;
            orderByColour(m_a, m_b, m_rest, begin, end, taken);
            m_levelEnd.push_back(uint32_t(end));
            begin = end;
        }
    }
    // Tethers (long-range attachments, Kim, Chentanez and Müller 2012): every free vertex may be
    // at most s times its rest geodesic distance from its nearest pin. A chain of springs each
    // within s · L0 satisfies this already, so it never over-constrains; it removes the stretch a
    // hanging cloth accumulates from row to row, which Provot's local sweeps shorten only slowly.
    m_tetherPin.assign(m_n, -1);
    m_tetherLength.assign(m_n, std::numeric_limits<double>::infinity());
    {
        using Item = std::pair<double, uint32_t>;
        std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
        for (size_t i = 0; i < m_n; ++i)
            if (m_pinned[i]) {
                m_tetherPin[i] = int(i);
                m_tetherLength[i] = 0;
                q.push({0.0, uint32_t(i)});
            }
        std::vector<std::vector<std::pair<uint32_t, double>>> adj(m_n);
        for (size_t sIdx = 0; sIdx < m_structural; ++sIdx) {
            adj[m_a[sIdx]].push_back({m_b[sIdx], m_rest[sIdx]});
            adj[m_b[sIdx]].push_back({m_a[sIdx], m_rest[sIdx]});
        }
        while (!q.empty()) {
            const auto [d, v] = q.top();
            q.pop();
            if (d > m_tetherLength[v]) continue;
            for (const auto& [w, len] : adj[v])
                if (d + len < m_tetherLength[w]) {
                    m_tetherLength[w] = d + len;
                    m_tetherPin[w] = m_tetherPin[v];
                    q.push({d + len, w});
                }
        }
    }
    // From here on the springs' ends are offsets into the vertex arrays (4 doubles a vertex), so
    // the hot loops address a vertex without scaling its index.
    for (uint32_t& end : m_a) end *= 4;
    for (uint32_t& end : m_b) end *= 4;

    double area = 0;
    for (auto f : mesh.faces()) {
        for (auto v : mesh.fv_range(f)) m_tris.push_back(uint32_t(v.idx()));
        area += mesh.calc_face_area(f);
    }
    m_meanArea = std::max(area / double(mesh.n_faces()), 1e-300);
    // Lumped masses: a third of each incident triangle's area times the areal density, no less
    // than a fifth of the mean (a sliver must not force a tiny time step on the whole cloth).
    m_mass.assign(m_n, 0.0);
    for (auto f : mesh.faces()) {
        const double share = m_density * mesh.calc_face_area(f) / 3.0;
        for (auto v : mesh.fv_range(f)) m_mass[size_t(v.idx())] += share;
    }
    double meanMass = 0;
    for (double mass : m_mass) meanMass += mass;
    meanMass /= double(m_n);
    m_invMass.resize(m_n);
    for (size_t i = 0; i < m_n; ++i) {
        m_mass[i] = std::max(m_mass[i], 0.2 * meanMass);
        m_invMass[i] = 1.0 / m_mass[i];
    }
    m_autoThickness = 0.25 * computeStats(mesh).meanEdgeLength;
    m_thickness = params.thickness > 0 ? params.thickness : m_autoThickness;
    m_stats.thickness = m_thickness;
    m_self = SelfCollision(mesh, m_thickness);
    m_threads = options.threads;
    if (params.selfCollision) ensureLanes();
    m_bodies = BodyContacts(mesh, colliders, m_colliders, m_thickness);
    chooseSubsteps();
    prepareProvot();
    m_stats.substepSweeps = m_substepSweeps;
}

void ClothSolver::ensureLanes() {
    if (m_lanes) return;
    m_lanes = std::make_unique<Lanes>(m_threads);
    m_self.setLanes(m_lanes.get());
}

void ClothSolver::setParams(const ClothParams& params) {
    validateClothParams(params);
    const bool rest = m_params.restFromStoredMesh;
    const double unit = m_params.metresPerUnit;
    // Turned on mid-run: the first interval starts now.
    if (params.selfCollision && !m_params.selfCollision) {
        ensureLanes();
        m_self.restart(m_x.data());
        m_substepsSinceCheck = 0;
    }
    m_params = params;
    m_params.restFromStoredMesh = rest;
    m_params.metresPerUnit = unit;
    const double thickness = params.thickness > 0 ? params.thickness : m_autoThickness;
    if (thickness != m_thickness) {
        m_thickness = thickness;
        m_stats.thickness = thickness;
        m_self.setThickness(thickness);
        m_bodies.setThickness(thickness);
        m_bodies.restart(m_x.data());  // faces it now tests start their interval here
    }
    chooseSubsteps();
    prepareProvot();
}

void ClothSolver::chooseSubsteps() {
    // Gershgorin bound on the stiffest vertex: omega^2 <= sum of 2k / m over its springs.
    double stiffest = 0;
    for (size_t i = 0; i < m_n; ++i)
        stiffest = std::max(
            stiffest,
            2 * (m_params.k * m_valenceStructural[i] + m_params.bend * m_valenceBending[i]) *
                m_invMass[i]);
    const double hMax = stiffest > 0 ? 0.8 * 2.0 / std::sqrt(stiffest) : m_options.frameTime;
    double h = m_options.substepOverride > 0 ? m_options.substepOverride : hMax;
    int n = int(std::ceil(m_options.frameTime / h - 1e-9));
    // Provot's correction needs the cloth to move little between sweeps. A soft cloth's stability
    // bound allows long sub-steps, in which gravity drags every vertex further than the sweeps can
    // pull back: the skirt at k 40 ran 11 sub-steps a frame and ended its frames with springs at
    // 1.057 s (s 1.3) and 1.077 s (s 1.1). Bounding the fall per sub-step holds it.
    const double g = m_params.gravity.norm() / m_unit;  // model units / s²
    if (g > 0 && m_meanRest > 0)
        n = std::max(
            n, int(std::ceil(m_options.frameTime / std::sqrt(kMaxSagPerSubstep * m_meanRest / g) -
                             1e-9)));
    n = std::clamp(n, 1, m_options.maxSubsteps);
    m_stats.substeps = n;
    m_stats.dt = m_options.frameTime / n;
    if (m_options.substepOverride > 0) {
        m_stats.substeps =
            std::max(1, int(std::lround(m_options.frameTime / m_options.substepOverride)));
        m_stats.dt = m_options.substepOverride;
    }
}

void ClothSolver::accumulateForces(double h) {
    double* f = m_f.data();
    const double* x = m_x.data();
    // Everything runs in model units: gravity in units / s², masses in kg from the area in m².
    const double gx = m_params.gravity[0] / m_unit, gy = m_params.gravity[1] / m_unit,
                 gz = m_params.gravity[2] / m_unit;
    const double* mass = m_mass.data();
    for (size_t i = 0; i < m_n; ++i) {
        f[4 * i] = gx * mass[i];
        f[4 * i + 1] = gy * mass[i];
        f[4 * i + 2] = gz * mass[i];
    }
    const bool simd = m_options.simd;
    springForces(simd, x, f, m_a.data(), m_b.data(), m_rest.data(), 0, m_structural, m_params.k);
    if (m_params.bend > 0)
        springForces(simd, x, f, m_a.data(), m_b.data(), m_rest.data(), m_structural, m_a.size(),
                     m_params.bend);
    if (m_params.windStrength > 0) {
        // Linear drag on the normal component: density * area * relative normal speed * rate,
        // shared by the three corners. Scalar code: this loop runs every sub-step.
        const double* xp = m_prev.data();
        const double inv = 1.0 / (3.0 * h);
        const double scale = kWindRate * m_density * 0.5 / 3.0;  // area = |cross| / 2
        const size_t nt = m_tris.size() / 3;
        const uint32_t* tri = m_tris.data();
        const Vec3* wind = m_wind.data();
        for (size_t t = 0; t < nt; ++t) {
            const size_t i0 = 4 * size_t(tri[3 * t]), i1 = 4 * size_t(tri[3 * t + 1]),
                         i2 = 4 * size_t(tri[3 * t + 2]);
            const double ax = x[i1] - x[i0], ay = x[i1 + 1] - x[i0 + 1], az = x[i1 + 2] - x[i0 + 2];
            const double bx = x[i2] - x[i0], by = x[i2 + 1] - x[i0 + 1], bz = x[i2 + 2] - x[i0 + 2];
            const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
            const double twice = std::sqrt(cx * cx + cy * cy + cz * cz);
            if (twice <= 0) continue;
            // The triangle's velocity from the Verlet history.
            const double vx = (x[i0] - xp[i0] + x[i1] - xp[i1] + x[i2] - xp[i2]) * inv;
            const double vy =
                (x[i0 + 1] - xp[i0 + 1] + x[i1 + 1] - xp[i1 + 1] + x[i2 + 1] - xp[i2 + 1]) * inv;
            const double vz =
                (x[i0 + 2] - xp[i0 + 2] + x[i1 + 2] - xp[i1 + 2] + x[i2 + 2] - xp[i2 + 2]) * inv;
            const Vec3& w = wind[t];
            // (w - v) . n * area, with n = c / twice and area = twice / 2: the twice cancels.
            const double g =
                scale * ((w[0] - vx) * cx + (w[1] - vy) * cy + (w[2] - vz) * cz) / twice;
            const double fx = g * cx, fy = g * cy, fz = g * cz;
            f[i0] += fx, f[i0 + 1] += fy, f[i0 + 2] += fz;
            f[i1] += fx, f[i1 + 1] += fy, f[i1 + 2] += fz;
            f[i2] += fx, f[i2 + 1] += fy, f[i2 + 2] += fz;
        }
    }
}

void ClothSolver::prepareProvot() {
    // Tethers: a vertex without a pin in reach, and a pinned one, is its own anchor at distance 0,
    // so its test never fails (0 <= limit²).
    m_tetherAnchor.resize(m_n);
    m_tetherLimit2.resize(m_n);
    for (size_t i = 0; i < m_n; ++i) {
        const bool free = m_tetherPin[i] >= 0 && !m_pinned[i];
        m_tetherAnchor[i] = 4 * (free ? uint32_t(m_tetherPin[i]) : uint32_t(i));
        const double limit = m_params.stretchRate * m_tetherLength[i];
        m_tetherLimit2[i] = free ? limit * limit : std::numeric_limits<double>::infinity();
    }
    m_limit2.resize(m_structural);
    m_invLimit2.resize(m_structural);
    for (size_t i = 0; i < m_structural; ++i) {
        const double limit = m_params.stretchRate * m_rest[i];
        m_limit2[i] = limit * limit * (1 + 1e-3);  // within 0.05% of the limit counts as held
        m_invLimit2[i] = 1.0 / (limit * limit);  // +inf for a zero-length spring: corrected exactly
    }
    // The floor, (c L0)² less the same tolerance, is tested as limit2 times one factor (provot()),
    // so the sweeps load nothing more for it.
}

int ClothSolver::provot(int maxSweeps) {
    double* __restrict x = m_x.data();
    const uint8_t* pinned = m_pinned.data();
    // Tethers first (see the header).
    const double s = m_params.stretchRate;
    tethers(m_options.simd,
            {x, m_tetherAnchor.data(), m_tetherLimit2.data(), m_tetherLength.data(), s}, m_n);
    // Sweeps in breadth-first order from the pins, alternating direction (symmetric
    // Gauss-Seidel), until no spring is over its limit.
    const double c = m_params.compressionLimit;
    const double floorFactor = (c / s) * (c / s) * (1 - 1e-3) / (1 + 1e-3);  // see prepareProvot
    const ProvotSweep sweepArgs{
        x,      m_a.data(), m_b.data(), m_limit2.data(), m_invLimit2.data(), m_rest.data(),
        pinned, s,          c,          floorFactor};
    const size_t ns = m_structural;
    // The planned sweeps take every spring; the ones after them, which run while a sweep found a
    // spring well beyond its limit, take only the levels up to kLevelsPast past the deepest such
    // spring. On a hanging cloth those few springs lie near the pins, which carry the weight (at
    // s 1.065 the first 15% of the springs hold all of them), while springs just over their
    // limits are everywhere: the next sub-step's sweeps correct those. A correction in level d
    // moves vertices at depths d and d + 1, whose springs lie in levels d - 1 to d + 1.
    size_t end = ns;  // where the next extra sweep stops
    auto sweepOnce = [&](int sweep, bool extra) {
        ++m_stats.sweepsRun;
        const bool floor = !extra && c > 0;
        const SweepFound found =
            provotSweep(m_options.simd, floor, sweepArgs, 0, extra ? end : ns, sweep % 2 == 1);
        if (found.end > 0) {
            const auto level =
                std::upper_bound(m_levelEnd.begin(), m_levelEnd.end(), found.end - 1) -
                m_levelEnd.begin();
            end = m_levelEnd[std::min(size_t(level) + kLevelsPast, m_levelEnd.size() - 1)];
        }
        return found.worst;
    };
    int sweep = 0;
    int found = kWithin;
    for (; sweep < std::min(maxSweeps, m_substepSweeps); ++sweep)
        if ((found = sweepOnce(sweep, false)) == kWithin) return sweep;
    // More sweeps while the last one met a spring well beyond its limit (see kBeyondFactor): the
    // limit holds after every sub-step, not only at the frame's end.
    for (; found == kBeyond && sweep < kMaxSweepsInASubstep; ++sweep)
        if ((found = sweepOnce(sweep, true)) == kWithin) return sweep;
    if (found != kBeyond || sweep >= maxSweeps) return sweep;
    // The frame's last sub-step may go on, up to maxSweeps, so that every frame ends within
    // kStretchToAdapt of the limit. Those extra sweeps are a projection of the positions only:
    // the previous positions move with them, so they add no velocity. (Taken as velocity, as the
    // regular sweeps' corrections are, a soft cloth's large end-of-frame correction kicked it
    // once a frame and it never came to rest: at k 40 and s 1.3 the skirt kept 1 J of kinetic
    // energy after 8 s, stretched to 1.38 s.) Frames used to end converged to the sweeps'
    // tolerance (0.05%), which took up to 60 sweeps of slow Gauss-Seidel convergence — 40% of
    // all sweeps on the default skirt — for a stretch no one sees.
    m_scratch.assign(x, x + 4 * m_n);
    for (; found == kBeyond && sweep < maxSweeps; ++sweep) found = sweepOnce(sweep, true);
    double* xp = m_prev.data();
    for (size_t k = 0; k < 4 * m_n; ++k) xp[k] += x[k] - m_scratch[k];
    return sweep;
}

void ClothSolver::settleStretch(int maxSweeps) {
    double* __restrict x = m_x.data();
    const double s = m_params.stretchRate;
    const double c = m_params.compressionLimit;
    const double floorFactor = (c / s) * (c / s) * (1 - 1e-3) / (1 + 1e-3);
    const ProvotSweep sweepArgs{x,
                                m_a.data(),
                                m_b.data(),
                                m_limit2.data(),
                                m_invLimit2.data(),
                                m_rest.data(),
                                m_pinned.data(),
                                s,
                                c,
                                floorFactor};
    m_scratch.assign(x, x + 4 * m_n);
    for (int sweep = 0; sweep < maxSweeps; ++sweep) {
        ++m_stats.sweepsRun;
        if (provotSweep(m_options.simd, false, sweepArgs, 0, m_structural, sweep % 2 == 1).worst !=
            kBeyond)
            break;
    }
    double* xp = m_prev.data();
    for (size_t k = 0; k < 4 * m_n; ++k) xp[k] += x[k] - m_scratch[k];
}

void ClothSolver::collide() {
    if (m_colliders.empty()) return;
    const double mu = m_params.friction;
    for (size_t i = 0; i < m_n; ++i) {
        if (m_pinned[i]) continue;
        Vec3 p(m_x[4 * i], m_x[4 * i + 1], m_x[4 * i + 2]);
        Vec3 n;
        double depth;
        if (!m_colliders.resolve(p, m_thickness, n, depth)) continue;
        p += n * depth;
        // Inelastic contact: the normal motion stops, the tangential motion keeps (1 - mu).
        const Vec3 prev(m_prev[4 * i], m_prev[4 * i + 1], m_prev[4 * i + 2]);
        const Vec3 v = p - prev;
        const Vec3 vt = v - n * (v | n);
        const Vec3 newPrev = p - vt * (1.0 - mu);
        for (int k = 0; k < 3; ++k) {
            m_x[4 * i + size_t(k)] = p[k];
            m_prev[4 * i + size_t(k)] = newPrev[k];
        }
    }
}

void ClothSolver::substep(double h, double damping, int provotSweeps, bool selfCheck) {
    accumulateForces(h);
    const double h2 = h * h, keep = 1.0 - damping;
    double* x = m_x.data();
    double* xp = m_prev.data();
    const double* f = m_f.data();
    const double* inv = m_invMass.data();
    verlet(m_options.simd, x, xp, f, inv, m_pinned.data(), m_n, h2, keep);
    if (m_options.provot) m_stats.provotSweeps = provot(provotSweeps);
    // Contacts after Provot's sweeps: before them, the sweeps took every push back as velocity
    // and a resting pile of cloth gathered energy (a sheet piled on a ball kept 0.5-1 J instead
    // of 0.1 J).
    ++m_substepsSinceCheck;
    if (selfCheck && (m_params.selfCollision || !m_bodies.empty())) {
        size_t acted = 0;
        if (m_params.selfCollision)
            acted += m_self.solve(m_x.data(), m_prev.data(), m_invMass.data(), m_params.friction,
                                  m_substepsSinceCheck);
        // Body meshes' thin features and corners, at the same checks (body_contacts.h).
        if (!m_bodies.empty())
            acted += m_bodies.solve(m_x.data(), m_prev.data(), m_invMass.data(), m_thickness,
                                    m_params.friction, m_substepsSinceCheck);
        // The stretch the pushes left is taken up as a projection (no velocity): left to the
        // next sub-step's sweeps, it came back as velocity and a pile of cloth gathered energy
        // until it passed through itself; and the frame still ends within Provot's limit.
        if (acted > 0 && m_options.provot) {
            settleStretch(m_options.maxProvotSweeps);
            // A body's corner or edge holds the cloth up against those sweeps: they pulled it
            // back through the corner.
            if (!m_bodies.empty())
                m_bodies.enforce(m_x.data(), m_prev.data(), m_invMass.data(), m_thickness,
                                 m_params.friction, m_substepsSinceCheck);
        }
        m_bodies.restart(m_x.data());
        m_substepsSinceCheck = 0;
    } else if (!m_bodies.empty()) {
        m_bodies.enforce(m_x.data(), m_prev.data(), m_invMass.data(), m_thickness,
                         m_params.friction, m_substepsSinceCheck);
    }
    collide();
    m_time += h;
    if (m_options.afterSubstep) m_options.afterSubstep(*this);
}

void ClothSolver::measure(double h) {
    double energy = 0, stretch = 1, penetration = 0, speed2 = 0;
    for (size_t i = 0; i < m_n; ++i) {
        const double vx = m_x[4 * i] - m_prev[4 * i], vy = m_x[4 * i + 1] - m_prev[4 * i + 1],
                     vz = m_x[4 * i + 2] - m_prev[4 * i + 2];
        speed2 = std::max(speed2, (vx * vx + vy * vy + vz * vz) / (h * h));
    }
    for (size_t j = 0; j < 3 * m_n; ++j) {
        const size_t k = 4 * (j / 3) + j % 3;
        if (!std::isfinite(m_x[k])) {
            std::ostringstream os;
            os << "the simulation diverged at frame " << m_stats.frames + 1
               << " (a vertex position became infinite or NaN); lower k or the bending stiffness, "
                  "or raise damping";
            throw SimulationDiverged(os.str());
        }
        const double v = (m_x[k] - m_prev[k]) / h;
        energy += 0.5 * m_mass[j / 3] * v * v * m_unit * m_unit;  // joules
    }
    for (size_t i = 0; i < m_structural; ++i) {
        const size_t a = m_a[i], b = m_b[i];
        const double dx = m_x[b] - m_x[a], dy = m_x[b + 1] - m_x[a + 1],
                     dz = m_x[b + 2] - m_x[a + 2];
        if (m_rest[i] > 0)
            stretch = std::max(stretch, std::sqrt(dx * dx + dy * dy + dz * dz) / m_rest[i]);
    }
    if (!m_colliders.empty())
        for (size_t i = 0; i < m_n; ++i) {
            const double d = m_colliders.distance(Vec3(m_x[4 * i], m_x[4 * i + 1], m_x[4 * i + 2]));
            penetration = std::max(penetration, -d);
        }
    // Runaway: the integration is unstable when vertices race (Provot keeps the lengths bounded,
    // so an unstable run shows as speed, not as stretch).
    const double speed = std::sqrt(speed2) * m_unit;  // m/s
    if (!std::isfinite(energy) || speed > kRunawaySpeed ||
        stretch > 4 * m_params.stretchRate + 10) {
        std::ostringstream os;
        os << "the simulation diverged at frame " << m_stats.frames + 1 << " (";
        if (!(speed <= kRunawaySpeed))
            os << "vertices moved at " << speed << " m/s";
        else
            os << "springs stretched to " << stretch << " times their rest length";
        os << "); lower k or the bending stiffness, or raise damping";
        throw SimulationDiverged(os.str());
    }
    m_stats.kineticEnergy = energy;
    m_stats.maxStretch = stretch;
    m_stats.maxPenetration = penetration;
    m_stats.maxSpeed = speed;
}

void ClothSolver::updateWind() {
    // The wind field is sampled once a frame at the triangle centroids: gusts change over tenths
    // of a second, so per-sub-step samples would cost (three sines per axis and triangle) without
    // changing the motion.
    const size_t nt = m_tris.size() / 3;
    m_wind.resize(nt);
    if (m_params.windStrength <= 0) return;
    const Vec3 dir = m_params.windDirection.normalized();
    const Vec3 side = std::abs(dir[1]) < 0.9 ? (dir % Vec3(0, 1, 0)).normalized()
                                             : (dir % Vec3(1, 0, 0)).normalized();
    const Vec3 up = side % dir;
    const double S = m_params.windStrength / m_unit, T = m_params.turbulence;  // units / s
    for (size_t t = 0; t < nt; ++t) {
        Vec3 w = dir * S;
        if (T > 0) {
            Vec3 c(0, 0, 0);
            for (int k = 0; k < 3; ++k) {
                const size_t i = 4 * size_t(m_tris[3 * t + size_t(k)]);
                c += Vec3(m_x[i], m_x[i + 1], m_x[i + 2]);
            }
            c *= m_unit / 3.0;  // the gusts' waves are metres long whatever the model's unit
            w += S * T *
                 (dir * gust(c, m_time, 0) + side * 0.5 * gust(c, m_time, 1) +
                  up * 0.3 * gust(c, m_time, 2));
        }
        m_wind[t] = w;
    }
}

void ClothSolver::frame() {
    updateWind();
    if (m_params.selfCollision) m_frameStart.assign(m_x.begin(), m_x.end());
    // The search for intersections (untangling) runs every kIntersectionSearchEvery frames, and
    // every frame while the last one found some.
    if (m_params.selfCollision &&
        (m_stats.selfIntersecting > 0 || m_stats.frames % kIntersectionSearchEvery == 0))
        m_self.findIntersections(m_x.data());
    const int n = m_stats.substeps;
    const double h = m_stats.dt;
    // The user's damping is per frame; spread it over the sub-steps.
    const double damping = 1.0 - std::pow(1.0 - m_params.damping, 1.0 / n);
    // Intermediate sub-steps get a few sweeps (what they leave, the next ones take up); the last
    // one runs them to convergence, so every frame ends within the limit.
    // Self-collision is checked about every kSubstepsPerCheck sub-steps, evenly spaced, the last
    // on the frame's last sub-step (see self_collision.h: an interval moves the cloth by a small
    // share of an edge).
    // More checks while the cloth moves fast against itself: the interval's motion relative to
    // the cloth's mean stays within kCheckMotion mean edges (taken from the last frame's).
    const int checks =
        std::clamp(std::max(int(std::lround(double(n) / kSubstepsPerCheck)),
                            int(std::ceil(m_relativeMotion / (kCheckMotion * m_meanRest)))),
                   1, n);
    for (int i = 0, next = 1; i < n; ++i) {
        const bool check = i + 1 == (next * n) / checks;
        if (check) ++next;
        substep(h, damping,
                i + 1 == n ? m_options.maxProvotSweeps
                           : std::min(m_options.maxProvotSweeps, m_substepSweeps),
                check);
    }
    const double energyBefore = m_stats.kineticEnergy;
    measure(h);
    m_stats.selfCandidates = m_self.stats().vertexTriangle + m_self.stats().edgeEdge;
    m_stats.selfContacts = m_self.stats().contacts;
    if (m_params.selfCollision) {
        // The largest motion over the frame relative to the mean motion (a cloth falling as a
        // whole moves nothing against itself).
        double mean[3] = {0, 0, 0};
        for (size_t i = 0; i < m_n; ++i)
            for (int k = 0; k < 3; ++k)
                mean[k] += m_x[4 * i + size_t(k)] - m_frameStart[4 * i + size_t(k)];
        for (double& c : mean) c /= double(m_n);
        double worst = 0;
        for (size_t i = 0; i < m_n; ++i) {
            double d2 = 0;
            for (int k = 0; k < 3; ++k) {
                const double d = m_x[4 * i + size_t(k)] - m_frameStart[4 * i + size_t(k)] - mean[k];
                d2 += d * d;
            }
            worst = std::max(worst, d2);
        }
        m_relativeMotion = std::sqrt(worst);
    }
    m_stats.selfChecks = m_self.stats().checks;
    m_stats.selfIntersecting = m_self.stats().intersecting;
    m_stats.bodyContacts = m_bodies.stats().contacts;
    m_stats.bodyCandidates = m_bodies.stats().candidates;
    ++m_stats.frames;
    // The sub-steps' sweeps adapt to the state: one more for the next frame when this one's last
    // sub-step could not bring every spring within kStretchToAdapt · s, one fewer when it
    // converged and the cloth is not gaining energy (a cloth still falling freely needs few
    // corrections now and many when it lands). The limit then holds within 1% of s at any k and s:
    // two sweeps left the default skirt falling without its bodies at 1.0106 s, and k 400, s 1.02
    // at 1.019 s.
    const bool converged = m_stats.provotSweeps < m_options.maxProvotSweeps;
    if (!converged && m_stats.maxStretch > kStretchToAdapt * m_params.stretchRate)
        m_substepSweeps = std::min(m_substepSweeps + 1, kMaxSubstepSweeps);
    else if (converged && m_stats.kineticEnergy <= energyBefore)
        m_substepSweeps = std::max(m_substepSweeps - 1, kSubstepSweeps);
    m_stats.substepSweeps = m_substepSweeps;
}

std::vector<Vec3> ClothSolver::positions() const {
    std::vector<Vec3> out;
    positions(out);
    return out;
}

void ClothSolver::positions(std::vector<Vec3>& out) const {
    out.resize(m_n);
    for (size_t i = 0; i < m_n; ++i) out[i] = Vec3(m_x[4 * i], m_x[4 * i + 1], m_x[4 * i + 2]);
}

std::vector<Vec3> simulateCloth(const ClothMesh& mesh, const ClothParams& params,
                                const std::vector<Collider>& colliders, int frames,
                                SimulationStats* stats, const SolverOptions& options,
                                const std::function<bool(int)>& progress) {
    ClothSolver solver(mesh, params, colliders, options);
    for (int i = 0; i < frames; ++i) {
        solver.frame();
        if (progress && !progress(i + 1)) break;
    }
    if (stats) *stats = solver.stats();
    return solver.positions();
}

}  // namespace drapery
