#include "simulation/contact.h"

namespace drapery::contact {

bool barycentric(P3 p, P3 a, P3 b, P3 c, double w[3]) {
    const P3 e0 = b - a, e1 = c - a, vp = p - a;
    const double d00 = dot(e0, e0), d01 = dot(e0, e1), d11 = dot(e1, e1);
    const double d20 = dot(vp, e0), d21 = dot(vp, e1);
    const double den = d00 * d11 - d01 * d01;
    if (!(den > 1e-30 * d00 * d11)) return false;
    w[1] = (d11 * d20 - d01 * d21) / den;
    w[2] = (d00 * d21 - d01 * d20) / den;
    w[0] = 1.0 - w[1] - w[2];
    return true;
}

bool closestOnSegments(P3 p0, P3 p1, P3 q0, P3 q1, double& s, double& t) {
    const P3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
    const double a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r);
    const double c = dot(d1, r), b = dot(d1, d2);
    const double den = a * e - b * b;
    if (!(den > 1e-12 * a * e)) return false;
    s = std::clamp((b * f - c * e) / den, 0.0, 1.0);
    t = (b * s + f) / e;
    if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
    } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
    }
    return true;
}

// Squared distance from p to triangle abc (Ericson, "Real-Time Collision Detection", 5.1.5: the
// closest point by the Voronoi region of p).
double pointTriangleDistance2(P3 p, P3 a, P3 b, P3 c) {
    const P3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    auto dist2 = [&](P3 q) { return dot(p - q, p - q); };
    if (d1 <= 0 && d2 <= 0) return dist2(a);
    const P3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return dist2(b);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return dist2(a + (d1 / (d1 - d3)) * ab);
    const P3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return dist2(c);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return dist2(a + (d2 / (d2 - d6)) * ac);
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
        return dist2(b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b));
    const double den = 1.0 / (va + vb + vc);
    return dist2(a + (vb * den) * ab + (vc * den) * ac);
}

double segmentDistance2(P3 p0, P3 p1, P3 q0, P3 q1) {
    double s, t;
    if (!closestOnSegments(p0, p1, q0, q1, s, t)) {
        // Parallel: the least of the four end-to-segment distances.
        auto toSegment = [](P3 p, P3 a, P3 b) {
            const P3 ab = b - a;
            const double l = dot(ab, ab);
            const double u = l > 0 ? std::clamp(dot(p - a, ab) / l, 0.0, 1.0) : 0.0;
            const P3 d = p - (a + u * ab);
            return dot(d, d);
        };
        return std::min({toSegment(p0, q0, q1), toSegment(p1, q0, q1), toSegment(q0, p0, p1),
                         toSegment(q1, p0, p1)});
    }
    const P3 d = ((1 - s) * p0 + s * p1) - ((1 - t) * q0 + t * q1);
    return dot(d, d);
}

bool segmentCrossesTriangle(P3 p, P3 q, P3 a, P3 b, P3 c) {
    const P3 n = cross(b - a, c - a);
    const double dp = dot(p - a, n), dq = dot(q - a, n);
    if (!(dp * dq < 0)) return false;
    const P3 x = p + (dp / (dp - dq)) * (q - p);
    return dot(cross(b - a, x - a), n) > 0 && dot(cross(c - b, x - b), n) > 0 &&
           dot(cross(a - c, x - c), n) > 0;
}

bool Response::operator()(const uint32_t* ids, const double* g, int count, P3 dir, double pen,
                          double old) const {
    double den = 0;
    for (int k = 0; k < count; ++k) den += g[k] * g[k] * invMass[ids[k]];
    if (!(den > 0)) return false;
    old = std::clamp(old, 0.0, pen);
    P3 vel{0, 0, 0};
    for (int k = 0; k < count; ++k) {
        const double wk = g[k] * invMass[ids[k]] / den;
        add(x, ids[k], wk * pen, dir);
        add(prev, ids[k], wk * old, dir);
        vel = vel + g[k] * (at(x, ids[k]) - at(prev, ids[k]));
    }
    const double vn = dot(vel, dir);
    const double limit = (pen - old) * spread;
    const double change = vn > limit ? limit - vn : (vn < 0 ? -vn : 0.0);
    P3 vt = vel - vn * dir;
    const double vtl = std::sqrt(dot(vt, vt));
    const double cut = vtl > 0 ? std::min(mu * (pen - old), vtl) / vtl : 0.0;
    for (int k = 0; k < count; ++k) {
        const double wk = g[k] * invMass[ids[k]] / den;
        // prev -= w change dir changes the normal velocity by change; prev += w cut vt lowers
        // the tangential one.
        add(prev, ids[k], -wk * change, dir);
        add(prev, ids[k], wk * cut, vt);
    }
    return true;
}

}  // namespace drapery::contact
