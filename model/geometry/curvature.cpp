#include "geometry/curvature.h"

#include <array>
#include <cmath>
#include <unordered_map>

namespace drapery {

namespace {

// A symmetric 3 × 3 tensor: xx, xy, xz, yy, yz, zz.
using Tensor = std::array<double, 6>;

Vec3 unit(const Vec3& v) {
    const double l = v.norm();
    return l > 0 ? v / l : Vec3(0, 0, 0);
}

// Two unit tangents completing n to a right-handed frame.
void tangentFrame(const Vec3& n, Vec3& u, Vec3& w) {
    const Vec3 a = std::abs(n[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    u = unit(a - (a | n) * n);
    w = n % u;
}

// s (a bᵀ + b aᵀ) / 2 added to t.
void addSymmetric(Tensor& t, const Vec3& a, const Vec3& b, double s) {
    t[0] += s * a[0] * b[0];
    t[1] += s * 0.5 * (a[0] * b[1] + a[1] * b[0]);
    t[2] += s * 0.5 * (a[0] * b[2] + a[2] * b[0]);
    t[3] += s * a[1] * b[1];
    t[4] += s * 0.5 * (a[1] * b[2] + a[2] * b[1]);
    t[5] += s * a[2] * b[2];
}

// xᵀ T y.
double form(const Tensor& t, const Vec3& x, const Vec3& y) {
    const Vec3 ty(t[0] * y[0] + t[1] * y[1] + t[2] * y[2], t[1] * y[0] + t[3] * y[1] + t[4] * y[2],
                  t[2] * y[0] + t[4] * y[1] + t[5] * y[2]);
    return x | ty;
}

std::vector<Vec3> vertexNormals(const ClothMesh& mesh) {
    std::vector<Vec3> n(mesh.n_vertices(), Vec3(0, 0, 0));
    for (auto f : mesh.faces()) {
        auto it = mesh.cfv_iter(f);
        const VertexHandle a = *it, b = *++it, c = *++it;
        const Vec3 fn = (mesh.point(b) - mesh.point(a)) % (mesh.point(c) - mesh.point(a));
        for (VertexHandle v : {a, b, c}) n[size_t(v.idx())] += fn;
    }
    for (Vec3& v : n) v = unit(v);
    return n;
}

double meanEdgeLength(const ClothMesh& mesh) {
    double sum = 0;
    for (auto e : mesh.edges()) sum += mesh.calc_edge_length(e);
    return mesh.n_edges() ? sum / double(mesh.n_edges()) : 0;
}

}  // namespace

std::vector<PrincipalCurvature> principalCurvatures(const ClothMesh& mesh, int smoothing) {
    const size_t nv = mesh.n_vertices();
    const std::vector<Vec3> normal = vertexNormals(mesh);
    std::vector<Tensor> tensor(nv, Tensor{});
    std::vector<double> weight(nv, 0);
    for (auto f : mesh.faces()) {
        auto it = mesh.cfv_iter(f);
        const VertexHandle v[3] = {*it, *++it, *++it};
        Vec3 p[3], n[3];
        for (int i = 0; i < 3; ++i) {
            p[i] = mesh.point(v[i]);
            n[i] = normal[size_t(v[i].idx())];
        }
        const Vec3 e[3] = {p[2] - p[1], p[0] - p[2], p[1] - p[0]};
        const Vec3 dn[3] = {n[2] - n[1], n[0] - n[2], n[1] - n[0]};
        const Vec3 cross = e[0] % e[1];
        const double area = 0.5 * cross.norm();
        if (!(area > 0)) continue;
        const Vec3 u = unit(e[0]), w = unit(cross) % u;
        // Least squares for II = [[a, b], [b, c]] in the face's frame: II (e·u, e·w) = (dn·u,
        // dn·w) along each edge.
        double m[3][3] = {}, r[3] = {};
        for (int i = 0; i < 3; ++i) {
            const double eu = e[i] | u, ew = e[i] | w, nu = dn[i] | u, nw = dn[i] | w;
            const double rows[2][3] = {{eu, ew, 0}, {0, eu, ew}};
            const double rhs[2] = {nu, nw};
            for (int k = 0; k < 2; ++k)
                for (int a = 0; a < 3; ++a) {
                    r[a] += rows[k][a] * rhs[k];
                    for (int b = 0; b < 3; ++b) m[a][b] += rows[k][a] * rows[k][b];
                }
        }
        const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        if (!(std::abs(det) > 1e-300)) continue;
        double x[3];
        for (int c = 0; c < 3; ++c) {  // Cramer's rule
            double mc[3][3];
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) mc[a][b] = b == c ? r[a] : m[a][b];
            x[c] = (mc[0][0] * (mc[1][1] * mc[2][2] - mc[1][2] * mc[2][1]) -
                    mc[0][1] * (mc[1][0] * mc[2][2] - mc[1][2] * mc[2][0]) +
                    mc[0][2] * (mc[1][0] * mc[2][1] - mc[1][1] * mc[2][0])) /
                   det;
        }
        Tensor t{};
        addSymmetric(t, u, u, x[0]);
        addSymmetric(t, u, w, 2 * x[1]);
        addSymmetric(t, w, w, x[2]);
        for (const VertexHandle c : v) {
            Tensor& acc = tensor[size_t(c.idx())];
            for (int k = 0; k < 6; ++k) acc[size_t(k)] += t[size_t(k)] * area / 3;
            weight[size_t(c.idx())] += area / 3;
        }
    }
    for (size_t i = 0; i < nv; ++i)
        if (weight[i] > 0)
            for (double& c : tensor[i]) c /= weight[i];
    for (int pass = 0; pass < smoothing; ++pass) {
        std::vector<Tensor> next = tensor;
        for (auto v : mesh.vertices()) {
            Tensor& s = next[size_t(v.idx())];
            int count = 1;
            for (auto u : mesh.vv_range(v)) {
                for (int k = 0; k < 6; ++k) s[size_t(k)] += tensor[size_t(u.idx())][size_t(k)];
                ++count;
            }
            for (double& c : s) c /= count;
        }
        tensor.swap(next);
    }
    std::vector<PrincipalCurvature> out(nv);
    for (size_t i = 0; i < nv; ++i) {
        Vec3 u, w;
        tangentFrame(normal[i], u, w);
        const double a = form(tensor[i], u, u), b = form(tensor[i], u, w),
                     c = form(tensor[i], w, w);
        const double mean = 0.5 * (a + c), radius = std::hypot(0.5 * (a - c), b);
        const double theta = 0.5 * std::atan2(2 * b, a - c);
        PrincipalCurvature& pc = out[i];
        pc.k1 = mean + radius;
        pc.k2 = mean - radius;
        pc.d1 = std::cos(theta) * u + std::sin(theta) * w;
        pc.d2 = normal[i] % pc.d1;
    }
    return out;
}

std::vector<CrestLine> crestLines(const ClothMesh& mesh, const CrestParams& params) {
    std::vector<CrestLine> out;
    if (mesh.n_faces() == 0) return out;
    const double edge = meanEdgeLength(mesh);
    if (!(edge > 0)) return out;
    const std::vector<PrincipalCurvature> pc = principalCurvatures(mesh, params.smoothing);
    const std::vector<Vec3> normal = vertexNormals(mesh);
    const double kMin = params.minCurvature / edge;
    const size_t nv = mesh.n_vertices();

    for (const bool ridge : {true, false}) {
        // The curvature followed, its direction, and where it is strong enough to count.
        std::vector<double> k(nv), e(nv, 0);
        std::vector<char> strong(nv, 0);
        for (size_t i = 0; i < nv; ++i) {
            k[i] = ridge ? pc[i].k1 : pc[i].k2;
            // Strong, dominant, and of a direction: where the two curvatures are alike (a
            // sphere's cap, an umbilic), the direction is noise and so would its crests be.
            const double k1 = pc[i].k1, k2 = pc[i].k2;
            strong[i] = ridge ? (k1 > kMin && k1 > -k2 && k2 < 0.5 * k1)
                              : (k2 < -kMin && -k2 > k1 && k1 > 0.5 * k2);
        }
        auto dir = [&](size_t i) -> const Vec3& { return ridge ? pc[i].d1 : pc[i].d2; };
        // e = ∇k · d, the gradient a least-squares fit over the one-ring in the tangent plane.
        for (auto v : mesh.vertices()) {
            const size_t i = size_t(v.idx());
            if (!strong[i]) continue;
            Vec3 u, w;
            tangentFrame(normal[i], u, w);
            double sxx = 0, sxy = 0, syy = 0, bx = 0, by = 0;
            for (auto nb : mesh.vv_range(v)) {
                const Vec3 d = mesh.point(nb) - mesh.point(v);
                const double x = d | u, y = d | w, dk = k[size_t(nb.idx())] - k[i];
                sxx += x * x;
                sxy += x * y;
                syy += y * y;
                bx += x * dk;
                by += y * dk;
            }
            const double det = sxx * syy - sxy * sxy;
            if (!(std::abs(det) > 1e-300)) continue;
            const double gx = (syy * bx - sxy * by) / det, gy = (sxx * by - sxy * bx) / det;
            e[i] = (gx * u + gy * w) | dir(i);
        }
        // Zero crossings of e on edges between strong vertices.
        std::vector<Vec3> points;
        std::vector<double> pointK;
        std::unordered_map<int, int> crossing;  // edge → point
        for (auto ed : mesh.edges()) {
            const auto h = mesh.halfedge_handle(ed, 0);
            const size_t a = size_t(mesh.from_vertex_handle(h).idx());
            const size_t b = size_t(mesh.to_vertex_handle(h).idx());
            if (!strong[a] || !strong[b]) continue;
            const double align = dir(a) | dir(b);
            if (align == 0) continue;
            const double ea = e[a], eb = align > 0 ? e[b] : -e[b];
            if (!(ea * eb < 0)) continue;
            const double t = ea / (ea - eb);
            crossing[ed.idx()] = int(points.size());
            points.push_back(
                mesh.point(VertexHandle(int(a))) +
                t * (mesh.point(VertexHandle(int(b))) - mesh.point(VertexHandle(int(a)))));
            pointK.push_back(std::abs((1 - t) * k[a] + t * k[b]));
        }
        // Segments across faces where k is extremal the right way: e falls along d over the face
        // for a ridge (a maximum of k1) and rises for a valley (a minimum of k2). The slope is the
        // face's own: the gradient of e interpolated linearly over it, with every corner's d
        // oriented like the first. (An edge's own slope would not do: along the edges that run
        // with the crest, as on a sketched fold's chain, its sign is noise.) Two crossings are
        // joined. Of three, the two whose segment runs most nearly across the principal direction
        // (as a crest does) are; joining all three at the centre would cut the line into pieces
        // at every such face.
        std::vector<std::vector<int>> next(points.size());
        for (auto f : mesh.faces()) {
            int found[3], count = 0;
            for (auto fe : mesh.fe_range(f)) {
                const auto it = crossing.find(fe.idx());
                if (it != crossing.end()) found[count++] = it->second;
            }
            if (count < 2) continue;
            auto corner = mesh.cfv_iter(f);
            const size_t c[3] = {size_t(corner->idx()), size_t((++corner)->idx()),
                                 size_t((++corner)->idx())};
            const Vec3 d = dir(c[0]);
            Vec3 p[3], gradient(0, 0, 0);
            for (int i = 0; i < 3; ++i) p[i] = mesh.point(VertexHandle(int(c[i])));
            const Vec3 n = (p[1] - p[0]) % (p[2] - p[0]);
            for (int i = 0; i < 3; ++i) {
                const double ei = (dir(c[i]) | d) >= 0 ? e[c[i]] : -e[c[i]];
                gradient += ei * (n % (p[(i + 2) % 3] - p[(i + 1) % 3]));
            }
            const double slope = gradient | d;  // (in units of twice the area, sign alone counts)
            if (ridge ? slope >= 0 : slope <= 0) continue;
            int x = found[0], y = found[1];
            if (count == 3) {
                double best = 2;
                for (int i = 0; i < 3; ++i) {
                    const int a = found[i], b = found[(i + 1) % 3];
                    const Vec3 s = points[size_t(b)] - points[size_t(a)];
                    const double l = s.norm();
                    const double along = l > 0 ? std::abs((s | d) / l) : 2;
                    if (along < best) {
                        best = along;
                        x = a;
                        y = b;
                    }
                }
            }
            next[size_t(x)].push_back(y);
            next[size_t(y)].push_back(x);
        }
        // Polylines: from each end or junction along points of two neighbours, then the loops;
        // each segment walked once.
        std::unordered_map<uint64_t, char> walked;
        auto segment = [](int x, int y) {
            return uint64_t(std::min(x, y)) << 32 | uint64_t(std::max(x, y));
        };
        auto walk = [&](int start, int first) {
            CrestLine line;
            line.ridge = ridge;
            line.points.push_back(points[size_t(start)]);
            line.curvature.push_back(pointK[size_t(start)]);
            int prev = start, cur = first;
            while (true) {
                walked[segment(prev, cur)] = 1;
                line.points.push_back(points[size_t(cur)]);
                line.curvature.push_back(pointK[size_t(cur)]);
                if (cur == start || next[size_t(cur)].size() != 2) break;
                const auto& nb = next[size_t(cur)];
                const int to = nb[0] == prev ? nb[1] : nb[0];
                if (walked.count(segment(cur, to))) break;
                prev = cur;
                cur = to;
            }
            line.closed = line.points.size() > 3 && cur == start;
            return line;
        };
        std::vector<CrestLine> lines;
        for (size_t s = 0; s < points.size(); ++s) {
            if (next[s].size() == 2) continue;
            for (const int first : next[s])
                if (!walked.count(segment(int(s), first))) lines.push_back(walk(int(s), first));
        }
        for (size_t s = 0; s < points.size(); ++s)
            if (next[s].size() == 2 && !walked.count(segment(int(s), next[s][0])))
                lines.push_back(walk(int(s), next[s][0]));
        for (CrestLine& line : lines) {
            double length = 0, strength = 0;
            for (size_t i = 1; i < line.points.size(); ++i) {
                const double l = (line.points[i] - line.points[i - 1]).norm();
                length += l;
                strength += 0.5 * (line.curvature[i] + line.curvature[i - 1]) * l;
            }
            line.strength = strength;
            if (length < params.minLength * edge || strength < params.minStrength) continue;
            // Smoothed along the line (the ends stay, unless it is a loop).
            for (int pass = 0; pass < params.smoothPasses; ++pass) {
                std::vector<Vec3> p = line.points;
                const size_t n = p.size();
                for (size_t i = 0; i < n; ++i) {
                    const bool end = i == 0 || i + 1 == n;
                    if (end && !line.closed) continue;
                    const Vec3& a = p[i == 0 ? n - 2 : i - 1];
                    const Vec3& b = p[i + 1 == n ? 1 : i + 1];
                    line.points[i] = 0.5 * p[i] + 0.25 * (a + b);
                }
            }
            out.push_back(std::move(line));
        }
    }
    return out;
}

}  // namespace drapery
