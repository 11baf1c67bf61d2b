#pragma once
// What the solver's exact contacts share: the proximity geometry of points, segments and
// triangles on the solver's flat arrays (4 doubles a vertex), and the response that parts a
// contact. Used by self-collision (cloth against cloth) and by body contacts (cloth against a
// body mesh's triangles).

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace drapery::contact {

struct P3 {
    double x, y, z;
};
inline P3 at(const double* p, uint32_t v) {
    return {p[4 * size_t(v)], p[4 * size_t(v) + 1], p[4 * size_t(v) + 2]};
}
inline P3 operator-(P3 a, P3 b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline P3 operator+(P3 a, P3 b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline P3 operator*(double s, P3 a) {
    return {s * a.x, s * a.y, s * a.z};
}
inline double dot(P3 a, P3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline P3 cross(P3 a, P3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline void add(double* p, uint32_t v, double s, P3 d) {
    p[4 * size_t(v)] += s * d.x;
    p[4 * size_t(v) + 1] += s * d.y;
    p[4 * size_t(v) + 2] += s * d.z;
}
// From `from` to `to` by tau.
inline P3 lerp(P3 from, P3 to, double tau) {
    return from + tau * (to - from);
}

// Barycentric weights of p's projection onto the plane of triangle (a, b, c); false for a
// degenerate triangle.
bool barycentric(P3 p, P3 a, P3 b, P3 c, double w[3]);

// Closest points of segments p0p1 and q0q1: parameters s, t in [0, 1]; false when parallel.
bool closestOnSegments(P3 p0, P3 p1, P3 q0, P3 q1, double& s, double& t);

// Squared distance from p to triangle abc.
double pointTriangleDistance2(P3 p, P3 a, P3 b, P3 c);

// Squared distance between segments p0p1 and q0q1.
double segmentDistance2(P3 p0, P3 p1, P3 q0, P3 q1);

// Whether segment pq passes through the inside of triangle abc (touching does not count).
bool segmentCrossesTriangle(P3 p, P3 q, P3 a, P3 b, P3 c);

// A vertex counts as over a triangle when its barycentric weights are all above -kInside.
inline constexpr double kInside = 1e-3;
// A contact parted to within this share of the thickness counts as met: one parted to it exactly
// would, by rounding, act again on every pass and keep the passes from ending.
inline constexpr double kSlack = 1e-3;

// The response to one contact, on positions x and the Verlet history prev (velocity = x - prev).
// Points ids[k] with weights g[k] (the first group on the +dir side, the other negated; a point
// of a body is left out, as its inverse mass is 0) are parted by pen along dir. What the
// interval's motion brought in (pen - old) is undone as velocity, its parting speed spread over
// the interval's sub-steps (x moves, the history keeps: an undamped push of a whole interval's
// approach within one sub-step makes the cloth jitter, and a push of the positions and the
// history alike pumps energy in against the springs); an overlap already there at the
// interval's start (old) is moved out without a kick. The tangential motion is cut by Coulomb
// friction mu. Returns false when nothing there can move.
struct Response {
    double* x;
    double* prev;
    const double* invMass;
    double mu;
    double spread;  // 1 / the interval's sub-steps

    bool operator()(const uint32_t* ids, const double* g, int count, P3 dir, double pen,
                    double old) const;
};

}  // namespace drapery::contact
