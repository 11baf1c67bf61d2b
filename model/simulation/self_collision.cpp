#include "simulation/self_collision.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <iterator>
#include <limits>
#include <tuple>

#include "mesh/mesh_stats.h"
#include "simulation/contact.h"

namespace drapery {

using namespace contact;

namespace {

// Passes over the candidates per sub-step at most (they end early once none acts): a vertex held
// by two contacts at once needs a few Gauss-Seidel rounds to satisfy both.
constexpr int kPasses = 8;
// Triangles per leaf of the hierarchy.
constexpr uint32_t kLeafSize = 8;
// A node counts as flat when its normals lie within acos(kFlatCos) (a little under 90°) of one
// direction.
constexpr double kFlatCos = 0.02;
// Neighbouring triangles keep this share of the thickness (see solve).
constexpr double kNearThickness = 0.5;
// An untangling push moves a vertex at most this share of the mean edge per sub-step.
constexpr double kUntangleStep = 0.25;
// The traversal is cut into jobs for the lanes this many levels below the root (up to 2^4 jobs
// of a node against itself and as many of two siblings).
constexpr int kJobDepth = 4;

}  // namespace

SelfCollision::SelfCollision(const ClothMesh& mesh, double thickness)
    : m_n(mesh.n_vertices()), m_thickness(thickness) {
    m_meanEdge = computeStats(mesh).meanEdgeLength;
    for (auto e : mesh.edges()) {
        const auto h = mesh.halfedge_handle(e, 0);
        m_edges.push_back(uint32_t(mesh.from_vertex_handle(h).idx()));
        m_edges.push_back(uint32_t(mesh.to_vertex_handle(h).idx()));
    }
    for (auto f : mesh.faces()) {
        for (auto v : mesh.fv_range(f)) m_tris.push_back(uint32_t(v.idx()));
        for (auto e : mesh.fe_range(f)) m_triEdges.push_back(uint32_t(e.idx()));
    }
    // Where the mesh is finer than its mean (a fold built at its own resolution), the
    // thickness shrinks with it: a contact thicker than the triangles would round off what they
    // were made fine to show.
    {
        std::vector<double> sum(m_n, 0.0);
        std::vector<int> count(m_n, 0);
        const size_t ne = m_edges.size() / 2;
        for (size_t e = 0; e < ne; ++e) {
            const uint32_t a = m_edges[2 * e], b = m_edges[2 * e + 1];
            const double l =
                (mesh.point(VertexHandle(int(a))) - mesh.point(VertexHandle(int(b)))).norm();
            sum[a] += l, sum[b] += l;
            ++count[a], ++count[b];
        }
        m_scale.assign(m_n, 1.0);
        for (size_t i = 0; i < m_n; ++i)
            if (count[i] > 0 && m_meanEdge > 0)
                m_scale[i] = std::clamp(sum[i] / count[i] / m_meanEdge, 0.05, 1.0);
    }
    m_tangled.assign(m_n, 0);
    m_start.assign(4 * m_n, 0.0);
    for (auto v : mesh.vertices())
        for (int k = 0; k < 3; ++k) m_start[4 * size_t(v.idx()) + size_t(k)] = mesh.point(v)[k];
    // Vertex to edge adjacency and the connected pieces (untangling's flood fills, the
    // hierarchy's "same piece").
    m_adjacencyStart.assign(m_n + 1, 0);
    const size_t ne = m_edges.size() / 2;
    for (size_t e = 0; e < ne; ++e) {
        ++m_adjacencyStart[m_edges[2 * e] + 1];
        ++m_adjacencyStart[m_edges[2 * e + 1] + 1];
    }
    for (size_t i = 0; i < m_n; ++i) m_adjacencyStart[i + 1] += m_adjacencyStart[i];
    m_adjacency.resize(2 * ne);
    {
        std::vector<uint32_t> fill(m_adjacencyStart.begin(), m_adjacencyStart.end() - 1);
        for (size_t e = 0; e < ne; ++e) {
            m_adjacency[fill[m_edges[2 * e]]++] = uint32_t(e);
            m_adjacency[fill[m_edges[2 * e + 1]]++] = uint32_t(e);
        }
    }
    m_piece.assign(m_n, -1);
    std::deque<uint32_t> queue;
    for (size_t seed = 0; seed < m_n; ++seed) {
        if (m_piece[seed] >= 0) continue;
        m_piece[seed] = m_pieceCount;
        queue.push_back(uint32_t(seed));
        while (!queue.empty()) {
            const uint32_t v = queue.front();
            queue.pop_front();
            for (uint32_t k = m_adjacencyStart[v]; k < m_adjacencyStart[v + 1]; ++k) {
                const uint32_t e = m_adjacency[k];
                const uint32_t w = m_edges[2 * size_t(e)] ^ m_edges[2 * size_t(e) + 1] ^ v;
                if (m_piece[w] < 0) {
                    m_piece[w] = m_pieceCount;
                    queue.push_back(w);
                }
            }
        }
        ++m_pieceCount;
    }
    const size_t nt = m_tris.size() / 3;
    if (nt == 0) return;
    std::vector<Vec3> centroid(nt);
    for (size_t t = 0; t < nt; ++t)
        centroid[t] = (mesh.point(VertexHandle(int(m_tris[3 * t]))) +
                       mesh.point(VertexHandle(int(m_tris[3 * t + 1]))) +
                       mesh.point(VertexHandle(int(m_tris[3 * t + 2])))) /
                      3.0;
    m_order.resize(nt);
    for (size_t t = 0; t < nt; ++t) m_order[t] = uint32_t(t);
    m_nodes.reserve(2 * nt / kLeafSize + 2);
    m_triBox.resize(nt);
    m_triNormal.resize(6 * nt);
    build(0, uint32_t(nt), centroid);
    // The triangles are renumbered in the hierarchy's order, so a refit and a leaf read them
    // in sequence (m_order is then the identity).
    {
        std::vector<uint32_t> tris(m_tris.size()), triEdges(m_triEdges.size());
        for (size_t j = 0; j < nt; ++j)
            for (size_t c = 0; c < 3; ++c) {
                tris[3 * j + c] = m_tris[3 * size_t(m_order[j]) + c];
                triEdges[3 * j + c] = m_triEdges[3 * size_t(m_order[j]) + c];
            }
        m_tris.swap(tris);
        m_triEdges.swap(triEdges);
        for (size_t j = 0; j < nt; ++j) m_order[j] = uint32_t(j);
    }
    // Rest boxes, connectivity and whether the children touch, from the leaves up (children
    // come after their parent).
    std::vector<uint32_t> stamp(m_n, UINT32_MAX), owner(m_n, 0);
    std::vector<uint32_t> parent;
    for (size_t i = m_nodes.size(); i-- > 0;) {
        Node& node = m_nodes[i];
        // The rest box.
        for (int k = 0; k < 3; ++k) {
            node.rest.lo[k] = std::numeric_limits<double>::infinity();
            node.rest.hi[k] = -std::numeric_limits<double>::infinity();
        }
        for (uint32_t j = node.first; j < node.first + node.count; ++j)
            for (int c = 0; c < 3; ++c) {
                const Vec3& p =
                    mesh.point(VertexHandle(int(m_tris[3 * size_t(m_order[j]) + size_t(c)])));
                for (int k = 0; k < 3; ++k) {
                    node.rest.lo[k] = std::min(node.rest.lo[k], p[k]);
                    node.rest.hi[k] = std::max(node.rest.hi[k], p[k]);
                }
            }
        // Connected: a union-find over the node's triangles joined through shared vertices.
        parent.resize(node.count);
        for (uint32_t j = 0; j < node.count; ++j) parent[j] = j;
        auto find = [&](uint32_t a) {
            while (parent[a] != a) a = parent[a] = parent[parent[a]];
            return a;
        };
        size_t groups = node.count;
        for (uint32_t j = 0; j < node.count; ++j)
            for (int c = 0; c < 3; ++c) {
                const uint32_t v = m_tris[3 * size_t(m_order[node.first + j]) + size_t(c)];
                if (stamp[v] != uint32_t(i)) {
                    stamp[v] = uint32_t(i);
                    owner[v] = j;
                    continue;
                }
                const uint32_t a = find(j), b = find(owner[v]);
                if (a != b) {
                    parent[a] = b;
                    --groups;
                }
            }
        node.connected = groups == 1;
        if (node.left >= 0) {
            // The children touch when a vertex of the right one is a vertex of the left one.
            const Node& l = m_nodes[size_t(node.left)];
            const Node& r = m_nodes[size_t(node.right)];
            const uint32_t mark = uint32_t(m_nodes.size() + i);
            for (uint32_t j = l.first; j < l.first + l.count; ++j)
                for (int c = 0; c < 3; ++c)
                    stamp[m_tris[3 * size_t(m_order[j]) + size_t(c)]] = mark;
            for (uint32_t j = r.first; j < r.first + r.count && !node.childrenTouch; ++j)
                for (int c = 0; c < 3; ++c)
                    node.childrenTouch = node.childrenTouch ||
                                         stamp[m_tris[3 * size_t(m_order[j]) + size_t(c)]] == mark;
        }
    }
}

int SelfCollision::build(uint32_t first, uint32_t count, const std::vector<Vec3>& centroid) {
    const int index = int(m_nodes.size());
    m_nodes.push_back({});
    m_nodes.back().first = first;
    m_nodes.back().count = count;
    if (count <= kLeafSize) return index;
    // Median split on the longest axis of the centroids' box.
    Vec3 lo = centroid[m_order[first]], hi = lo;
    for (uint32_t j = first; j < first + count; ++j) {
        lo.minimize(centroid[m_order[j]]);
        hi.maximize(centroid[m_order[j]]);
    }
    const Vec3 extent = hi - lo;
    const int axis = extent[0] >= extent[1] && extent[0] >= extent[2] ? 0
                     : extent[1] >= extent[2]                         ? 1
                                                                      : 2;
    const uint32_t half = count / 2;
    std::nth_element(m_order.begin() + first, m_order.begin() + first + half,
                     m_order.begin() + first + count, [&](uint32_t a, uint32_t b) {
                         return centroid[a][axis] != centroid[b][axis]
                                    ? centroid[a][axis] < centroid[b][axis]
                                    : a < b;
                     });
    const int left = build(first, half, centroid);
    const int right = build(first + half, count - half, centroid);
    m_nodes[size_t(index)].left = left;
    m_nodes[size_t(index)].right = right;
    return index;
}

void SelfCollision::refit(const double* x, const double* start, double grow) {
    const double half = 0.5 * grow;
    // Each triangle's box over the interval (its corners at x and at start) grown by half the
    // reach, and its normal at x.
    const size_t nt = m_tris.size() / 3;
    runLanes(m_lanes, [&](int lane) {
        refitTriangles(x, start, half, lane == 0 ? 0 : nt / 2, lane == 0 ? nt / 2 : nt);
    });
    // The nodes from the leaves up (children come after their parent): the root's two subtrees
    // in the two lanes (preorder: the left one is [1, right), the right one [right, end)), then
    // the root.
    if (m_nodes.size() == 1) return refitNodes(0, 1);
    const size_t right = size_t(m_nodes[0].right);
    runLanes(m_lanes, [&](int lane) {
        refitNodes(lane == 0 ? 1 : right, lane == 0 ? right : m_nodes.size());
    });
    refitNodes(0, 1);
}

void SelfCollision::refitTriangles(const double* x, const double* start, double half, size_t first,
                                   size_t last) {
    for (size_t t = first; t < last; ++t) {
        const uint32_t* v = m_tris.data() + 3 * t;
        const double* p0 = x + 4 * size_t(v[0]);
        const double* p1 = x + 4 * size_t(v[1]);
        const double* p2 = x + 4 * size_t(v[2]);
        const double* q0 = start + 4 * size_t(v[0]);
        const double* q1 = start + 4 * size_t(v[1]);
        const double* q2 = start + 4 * size_t(v[2]);
        Box& b = m_triBox[t];
        for (int k = 0; k < 3; ++k) {
            const double lo = std::min(std::min(std::min(p0[k], p1[k]), std::min(p2[k], q0[k])),
                                       std::min(q1[k], q2[k]));
            const double hi = std::max(std::max(std::max(p0[k], p1[k]), std::max(p2[k], q0[k])),
                                       std::max(q1[k], q2[k]));
            b.lo[k] = lo - half;
            b.hi[k] = hi + half;
        }
        const double ax = p1[0] - p0[0], ay = p1[1] - p0[1], az = p1[2] - p0[2];
        const double bx = p2[0] - p0[0], by = p2[1] - p0[1], bz = p2[2] - p0[2];
        const double nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
        const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
        const double inv = len > 0 ? 1.0 / len : 0.0;
        double* out = m_triNormal.data() + 6 * t;  // area-weighted, then unit
        out[0] = nx, out[1] = ny, out[2] = nz;
        out[3] = nx * inv, out[4] = ny * inv, out[5] = nz * inv;
    }
}

void SelfCollision::refitNodes(size_t first, size_t last) {
    auto unite = [](Box& into, const Box& b) {
        for (int k = 0; k < 3; ++k) {
            into.lo[k] = std::min(into.lo[k], b.lo[k]);
            into.hi[k] = std::max(into.hi[k], b.hi[k]);
        }
    };
    auto setAxis = [](Node& node, P3 sum) {
        node.axis[0] = sum.x, node.axis[1] = sum.y, node.axis[2] = sum.z;
        const double len = std::sqrt(dot(sum, sum));
        const double inv = len > 0 ? 1.0 / len : 0.0;
        node.unit[0] = sum.x * inv, node.unit[1] = sum.y * inv, node.unit[2] = sum.z * inv;
        return len > 0;
    };
    for (size_t i = last; i-- > first;) {
        Node& node = m_nodes[i];
        if (node.left < 0) {
            node.box = m_triBox[m_order[node.first]];
            P3 sum{0, 0, 0};
            for (uint32_t j = node.first; j < node.first + node.count; ++j) {
                const uint32_t t = m_order[j];
                unite(node.box, m_triBox[t]);
                const double* n = m_triNormal.data() + 6 * size_t(t);
                sum = sum + P3{n[0], n[1], n[2]};
            }
            double worst = setAxis(node, sum) ? 1.0 : -1.0;
            const P3 u{node.unit[0], node.unit[1], node.unit[2]};
            for (uint32_t j = node.first; j < node.first + node.count; ++j) {
                const double* n = m_triNormal.data() + 6 * size_t(m_order[j]) + 3;
                if (n[0] != 0 || n[1] != 0 || n[2] != 0)
                    worst = std::min(worst, dot(P3{n[0], n[1], n[2]}, u));
            }
            node.cosHalf = worst;
            node.sinHalf = std::sqrt(std::max(0.0, 1 - worst * worst));
            continue;
        }
        const Node& l = m_nodes[size_t(node.left)];
        const Node& r = m_nodes[size_t(node.right)];
        node.box = l.box;
        unite(node.box, r.box);
        const bool axis =
            setAxis(node, P3{l.axis[0] + r.axis[0], l.axis[1] + r.axis[1], l.axis[2] + r.axis[2]});
        node.cosHalf = -1;
        node.sinHalf = 0;
        if (!axis || l.cosHalf <= kFlatCos || r.cosHalf <= kFlatCos) continue;
        coneOver(node, l, r);
    }
}

// The cone about node's axis that holds both children's cones: the largest (angle between the
// axes + the child's half-angle), by the cosine of a sum. Not flat when either child is not.
void SelfCollision::coneOver(Node& node, const Node& l, const Node& r) {
    double worst = 1, worstSin = 0;
    for (const Node* c : {&l, &r}) {
        const double d = std::clamp(
            c->unit[0] * node.unit[0] + c->unit[1] * node.unit[1] + c->unit[2] * node.unit[2], -1.0,
            1.0);
        const double e = std::sqrt(std::max(0.0, 1 - d * d));
        const double cosTotal = d * c->cosHalf - e * c->sinHalf;
        if (d <= 0 || c->cosHalf <= kFlatCos) {
            worst = -1;
            break;
        }
        if (cosTotal < worst) {
            worst = cosTotal;
            worstSin = e * c->cosHalf + d * c->sinHalf;
        }
    }
    node.cosHalf = worst;
    node.sinHalf = worstSin;
}

bool SelfCollision::flat(const Node& n) const {
    return n.connected && n.cosHalf > kFlatCos;
}

bool SelfCollision::flatTogether(const Node& a, const Node& b) const {
    if (!flat(a) || !flat(b)) return false;
    Node both;
    const P3 sum{a.axis[0] + b.axis[0], a.axis[1] + b.axis[1], a.axis[2] + b.axis[2]};
    const double len = std::sqrt(dot(sum, sum));
    if (!(len > 0)) return false;
    both.unit[0] = sum.x / len, both.unit[1] = sum.y / len, both.unit[2] = sum.z / len;
    coneOver(both, a, b);
    return both.cosHalf > kFlatCos;
}

namespace {
bool overlapping(const double alo[3], const double ahi[3], const double blo[3],
                 const double bhi[3]) {
    return alo[0] <= bhi[0] && blo[0] <= ahi[0] && alo[1] <= bhi[1] && blo[1] <= ahi[1] &&
           alo[2] <= bhi[2] && blo[2] <= ahi[2];
}
}  // namespace

void SelfCollision::leafPairs(const Node& a, const Node& b, Pairs& out) const {
    const bool same = &a == &b;
    for (uint32_t i = a.first; i < a.first + a.count; ++i) {
        const uint32_t ti = m_order[i];
        for (uint32_t j = same ? i + 1 : b.first; j < b.first + b.count; ++j) {
            const uint32_t tj = m_order[j];
            const Box& bi = m_triBox[ti];
            const Box& bj = m_triBox[tj];
            if (!overlapping(bi.lo, bi.hi, bj.lo, bj.hi)) continue;
            // Neighbours too: a crease folded flat or past it brings them through each other
            // (the contacts below leave out the vertices and edges they share).
            out.emplace_back(std::min(ti, tj), std::max(ti, tj));
        }
    }
}

void SelfCollision::selfPairs(int index, Pairs& out) const {
    const Node& n = m_nodes[size_t(index)];
    if (flat(n)) return;  // a connected patch within a 90° cone cannot touch itself
    if (n.left < 0) return leafPairs(n, n, out);
    selfPairs(n.left, out);
    selfPairs(n.right, out);
    pairPairs(n.left, n.right, n.childrenTouch, out);
}

void SelfCollision::traversalJobs(int index, int depth) {
    const Node& n = m_nodes[size_t(index)];
    if (flat(n)) return;
    if (n.left < 0 || depth == 0) {
        m_jobs.push_back({index, index, true, false});
        return;
    }
    traversalJobs(n.left, depth - 1);
    traversalJobs(n.right, depth - 1);
    m_jobs.push_back({n.left, n.right, false, n.childrenTouch});
}

void SelfCollision::boxPairs() {
    // The traversal's top levels cut into jobs, which the two lanes take in turn as they finish
    // (their costs differ by orders of magnitude: a fold's subtree against a smooth one's). Which
    // lane found a pair does not matter: every list made from the pairs is sorted.
    m_jobs.clear();
    if (!m_nodes.empty()) traversalJobs(0, kJobDepth);
    std::atomic<size_t> next{0};
    runLanes(m_lanes, [&](int lane) {
        Pairs& out = m_lanePairs[lane];
        out.clear();
        for (size_t j; (j = next.fetch_add(1, std::memory_order_relaxed)) < m_jobs.size();) {
            const Job& job = m_jobs[j];
            if (job.self)
                selfPairs(job.a, out);
            else
                pairPairs(job.a, job.b, job.touching, out);
        }
    });
    m_pairs.assign(m_lanePairs[0].begin(), m_lanePairs[0].end());
    m_pairs.insert(m_pairs.end(), m_lanePairs[1].begin(), m_lanePairs[1].end());
}

void SelfCollision::pairPairs(int ia, int ib, bool touching, Pairs& out) const {
    const Node& a = m_nodes[size_t(ia)];
    const Node& b = m_nodes[size_t(ib)];
    if (!overlapping(a.box.lo, a.box.hi, b.box.lo, b.box.hi)) return;
    // Two connected flat patches that share a vertex form one flat patch. Beyond siblings (whose
    // sharing is known), patches whose rest boxes touch stand in for patches that share one.
    if (!touching) {
        const bool near = overlapping(a.rest.lo, a.rest.hi, b.rest.lo, b.rest.hi);
        touching = near && m_piece[m_tris[3 * size_t(m_order[a.first])]] ==
                               m_piece[m_tris[3 * size_t(m_order[b.first])]];
    }
    if (touching && flatTogether(a, b)) return;
    if (a.left < 0 && b.left < 0) return leafPairs(a, b, out);
    if (b.left < 0 || (a.left >= 0 && a.count >= b.count)) {
        pairPairs(a.left, ib, false, out);
        pairPairs(a.right, ib, false, out);
    } else {
        pairPairs(ia, b.left, false, out);
        pairPairs(ia, b.right, false, out);
    }
}

void SelfCollision::candidates(const double* x, const double* start, double reach) {
    ++m_stats.checks;
    // How far each vertex moved over the interval: a pair further apart at its end than the
    // reach and their motion was never within the reach.
    m_motion.resize(m_n);
    runLanes(m_lanes, [&](int lane) {
        for (size_t i = lane == 0 ? 0 : m_n / 2; i < (lane == 0 ? m_n / 2 : m_n); ++i) {
            const P3 d = at(x, uint32_t(i)) - at(start, uint32_t(i));
            m_motion[i] = std::sqrt(dot(d, d));
        }
    });
    refit(x, start, reach);
    boxPairs();
    // The exact tests on the two halves of the pairs in the two lanes, each list sorted and
    // each pair once in its lane, then the lanes' lists merged.
    const size_t np = m_pairs.size();
    runLanes(m_lanes, [&](int lane) {
        LaneContacts& out = m_laneContacts[lane];
        for (Pairs* list : {&out.vt, &out.ee, &out.vtNear, &out.eeNear}) list->clear();
        closePairs(x, start, reach, lane == 0 ? 0 : np / 2, lane == 0 ? np / 2 : np, out);
        for (Pairs* list : {&out.vt, &out.ee, &out.vtNear, &out.eeNear}) {
            std::sort(list->begin(), list->end());
            list->erase(std::unique(list->begin(), list->end()), list->end());
        }
    });
    const LaneContacts& l0 = m_laneContacts[0];
    const LaneContacts& l1 = m_laneContacts[1];
    // A pair found both ways (from neighbouring triangles and from others) counts as near.
    auto merge = [this](Pairs& far, Pairs& near, const Pairs& far0, const Pairs& far1,
                        const Pairs& near0, const Pairs& near1) {
        for (auto [into, a, b] :
             {std::tuple{&near, &near0, &near1}, {&m_scratchPairs, &far0, &far1}}) {
            into->clear();
            std::merge(a->begin(), a->end(), b->begin(), b->end(), std::back_inserter(*into));
            into->erase(std::unique(into->begin(), into->end()), into->end());
        }
        far.clear();
        std::set_difference(m_scratchPairs.begin(), m_scratchPairs.end(), near.begin(), near.end(),
                            std::back_inserter(far));
    };
    merge(m_vt, m_vtNear, l0.vt, l1.vt, l0.vtNear, l1.vtNear);
    merge(m_ee, m_eeNear, l0.ee, l1.ee, l0.eeNear, l1.eeNear);
    m_stats.vertexTriangle = m_vt.size() + m_vtNear.size();
    m_stats.edgeEdge = m_ee.size() + m_eeNear.size();
}

void SelfCollision::closePairs(const double* x, const double* start, double reach, size_t first,
                               size_t last, LaneContacts& out) const {
    const std::vector<double>& motion = m_motion;
    // A vertex's box over the interval grown by half the reach, as the triangles' (refit): a
    // cheap test before the exact distances.
    const double half = 0.5 * reach;
    auto sweptBox = [&](uint32_t v) {
        Box b;
        for (int k = 0; k < 3; ++k) {
            const double p = x[4 * size_t(v) + size_t(k)], q = start[4 * size_t(v) + size_t(k)];
            b.lo[k] = std::min(p, q) - half;
            b.hi[k] = std::max(p, q) + half;
        }
        return b;
    };
    auto edgeBox = [&](const uint32_t* e) {
        Box b = sweptBox(e[0]);
        const Box c = sweptBox(e[1]);
        for (int k = 0; k < 3; ++k) {
            b.lo[k] = std::min(b.lo[k], c.lo[k]);
            b.hi[k] = std::max(b.hi[k], c.hi[k]);
        }
        return b;
    };
    for (size_t k = first; k < last; ++k) {
        const auto [t1, t2] = m_pairs[k];
        const uint32_t* u1 = m_tris.data() + 3 * size_t(t1);
        const uint32_t* u2 = m_tris.data() + 3 * size_t(t2);
        bool near = false;
        for (int p = 0; p < 3; ++p)
            for (int q = 0; q < 3; ++q) near = near || u1[p] == u2[q];
        Pairs& vt = near ? out.vtNear : out.vt;
        Pairs& ee = near ? out.eeNear : out.ee;
        const double base = near ? kNearThickness * reach : reach;
        for (int side = 0; side < 2; ++side) {
            const uint32_t a = side ? t2 : t1, b = side ? t1 : t2;
            const uint32_t* tb = m_tris.data() + 3 * size_t(b);
            const double triMotion = std::max({motion[tb[0]], motion[tb[1]], motion[tb[2]]});
            for (int c = 0; c < 3; ++c) {
                const uint32_t v = m_tris[3 * size_t(a) + size_t(c)];
                if (v == tb[0] || v == tb[1] || v == tb[2]) continue;
                const Box vb = sweptBox(v);
                if (!overlapping(vb.lo, vb.hi, m_triBox[b].lo, m_triBox[b].hi)) continue;
                const double r = base + motion[v] + triMotion;
                if (pointTriangleDistance2(at(x, v), at(x, tb[0]), at(x, tb[1]), at(x, tb[2])) <
                    r * r)
                    vt.emplace_back(v, b);
            }
        }
        for (int c = 0; c < 3; ++c) {
            const uint32_t e1 = m_triEdges[3 * size_t(t1) + size_t(c)];
            const uint32_t* i = m_edges.data() + 2 * size_t(e1);
            for (int d = 0; d < 3; ++d) {
                const uint32_t e2 = m_triEdges[3 * size_t(t2) + size_t(d)];
                const uint32_t* j = m_edges.data() + 2 * size_t(e2);
                if (i[0] == j[0] || i[0] == j[1] || i[1] == j[0] || i[1] == j[1]) continue;
                const Box bi = edgeBox(i), bj = edgeBox(j);
                if (!overlapping(bi.lo, bi.hi, bj.lo, bj.hi)) continue;
                const double r = base + std::max(motion[i[0]], motion[i[1]]) +
                                 std::max(motion[j[0]], motion[j[1]]);
                if (segmentDistance2(at(x, i[0]), at(x, i[1]), at(x, j[0]), at(x, j[1])) < r * r)
                    ee.emplace_back(std::min(e1, e2), std::max(e1, e2));
            }
        }
    }
}

void SelfCollision::restart(const double* x) {
    std::copy(x, x + 4 * m_n, m_start.begin());
}

size_t SelfCollision::solve(double* x, double* prev, const double* invMass, double mu,
                            int substeps) {
    if (empty()) return 0;
    const double h = m_thickness;
    const double* start = m_start.data();
    candidates(x, start, h);
    const uint8_t* tangled = m_tangled.data();
    size_t acted = 0;
    // Untangling first (see the header): each crossing edge's mover is drawn through the
    // triangle it pierces, to the side of the edge's other end, a bounded step per check, as a
    // projection (the history moves too: no velocity from it).
    for (const Crossing& c : m_crossings) {
        const uint32_t* t = m_tris.data() + 3 * size_t(c.triangle);
        const P3 a = at(x, t[0]), b = at(x, t[1]), cc = at(x, t[2]);
        P3 n = cross(b - a, cc - a);
        const double len = std::sqrt(dot(n, n));
        if (!(len > 0)) continue;
        n = (1.0 / len) * n;
        const double dm = dot(at(x, c.mover) - a, n), dk = dot(at(x, c.keeper) - a, n);
        const double side = dk >= 0 ? 1.0 : -1.0;
        const double want = std::min(h - side * dm, kUntangleStep * m_meanEdge);
        if (want <= 0) continue;
        const double wm = invMass[c.mover];
        double wt = 0;
        for (int k = 0; k < 3; ++k) wt += invMass[t[k]] / 9.0;
        if (wm + wt <= 0) continue;
        const double lambda = want / (wm + wt);
        for (double* p : {x, prev}) {
            add(p, c.mover, side * wm * lambda, n);
            for (int k = 0; k < 3; ++k) add(p, t[k], -side * invMass[t[k]] / 3.0 * lambda, n);
        }
        ++acted;
    }
    const Response resolve{x, prev, invMass, mu, 1.0 / std::max(1, substeps)};
    // The contacts of one list at thickness h.
    const double* scale = m_scale.data();
    auto vertexTriangles = [&](const std::vector<std::pair<uint32_t, uint32_t>>& list,
                               double base) {
        size_t now = 0;
        for (const auto& [v, tri] : list) {
            const uint32_t* t = m_tris.data() + 3 * size_t(tri);
            const double h = base * std::min(std::min(scale[v], scale[t[0]]),
                                             std::min(scale[t[1]], scale[t[2]]));
            if (m_anyTangled && (tangled[v] | tangled[t[0]] | tangled[t[1]] | tangled[t[2]]))
                continue;
            const P3 p = at(x, v), a = at(x, t[0]), b = at(x, t[1]), c = at(x, t[2]);
            P3 n = cross(b - a, c - a);
            const double len = std::sqrt(dot(n, n));
            if (!(len > 0)) continue;
            n = (1.0 / len) * n;
            const double d = dot(p - a, n);
            const P3 p0 = at(start, v), a0 = at(start, t[0]), b0 = at(start, t[1]),
                     c0 = at(start, t[2]);
            P3 m0 = cross(b0 - a0, c0 - a0);
            const double len0 = std::sqrt(dot(m0, m0));
            const double d0 = len0 > 0 ? dot(p0 - a0, m0) / len0 : 0.0;
            // Crossed within the interval: the signed distance changed sign, and where it was
            // zero (taking the motion as linear) the vertex was over the triangle's inside.
            double w[3];
            bool crossed = false;
            if (d0 * d < 0) {
                const double tau = d0 / (d0 - d);
                auto mid = [tau](P3 from, P3 to) { return from + tau * (to - from); };
                crossed = barycentric(mid(p0, p), mid(a0, a), mid(b0, b), mid(c0, c), w) &&
                          w[0] >= -kInside && w[1] >= -kInside && w[2] >= -kInside;
            }
            if (!crossed) {
                if (std::abs(d) >= h) continue;
                if (!barycentric(p, a, b, c, w)) continue;
                if (w[0] < -kInside || w[1] < -kInside || w[2] < -kInside) continue;
            }
            // Crossed: back to the side it started on; else out on the side it is on.
            const double side = crossed ? (d0 > 0 ? 1.0 : -1.0)
                                        : (d != 0 ? (d > 0 ? 1.0 : -1.0) : (d0 >= 0 ? 1.0 : -1.0));
            const double pen = h - side * d;
            if (pen <= kSlack * h) continue;
            const uint32_t ids[4] = {v, t[0], t[1], t[2]};
            const double g[4] = {1.0, -std::clamp(w[0], 0.0, 1.0), -std::clamp(w[1], 0.0, 1.0),
                                 -std::clamp(w[2], 0.0, 1.0)};
            now += resolve(ids, g, 4, side * n, pen, h - side * d0) ? 1 : 0;
        }
        return now;
    };
    auto edgeEdges = [&](const std::vector<std::pair<uint32_t, uint32_t>>& list, double base) {
        size_t now = 0;
        for (const auto& [e1, e2] : list) {
            const uint32_t i0 = m_edges[2 * size_t(e1)], i1 = m_edges[2 * size_t(e1) + 1];
            const uint32_t j0 = m_edges[2 * size_t(e2)], j1 = m_edges[2 * size_t(e2) + 1];
            const double h =
                base * std::min(std::min(scale[i0], scale[i1]), std::min(scale[j0], scale[j1]));
            if (m_anyTangled && (tangled[i0] | tangled[i1] | tangled[j0] | tangled[j1])) continue;
            const P3 p0 = at(x, i0), p1 = at(x, i1), q0 = at(x, j0), q1 = at(x, j1);
            const P3 s0 = at(start, i0), s1 = at(start, i1), r0 = at(start, j0), r1 = at(start, j1);
            P3 n = cross(p1 - p0, q1 - q0);
            const double nl = std::sqrt(dot(n, n));
            if (!(nl > 0)) continue;
            n = (1.0 / nl) * n;
            P3 n0 = cross(s1 - s0, r1 - r0);
            const double nl0 = std::sqrt(dot(n0, n0));
            if (!(nl0 > 0)) continue;
            n0 = (1.0 / nl0) * n0;
            // Signed distances between the two lines along their common normal (the normal's
            // sign kept from the start when the edges turned past parallel).
            const double flip = dot(n0, n) < 0 ? -1.0 : 1.0;
            const double v0 = dot(n0, s0 - r0), v1 = flip * dot(n, p0 - q0);
            // Crossed within the interval: the lines passed through each other, and where they
            // did (motion taken as linear) the edges' closest points were inside both and
            // within the thickness.
            bool crossed = false;
            if (v0 * v1 < 0) {
                const double tau = v0 / (v0 - v1);
                auto mid = [tau](P3 from, P3 to) { return from + tau * (to - from); };
                const P3 a0 = mid(s0, p0), a1 = mid(s1, p1), b0 = mid(r0, q0), b1 = mid(r1, q1);
                double s, u;
                if (closestOnSegments(a0, a1, b0, b1, s, u) && s > 0 && s < 1 && u > 0 && u < 1) {
                    const P3 g = ((1 - s) * a0 + s * a1) - ((1 - u) * b0 + u * b1);
                    crossed = dot(g, g) < m_thickness * m_thickness;
                }
            }
            double s, u;
            if (!closestOnSegments(p0, p1, q0, q1, s, u)) continue;
            if (s <= 0 || s >= 1 || u <= 0 || u >= 1) continue;  // an end: vertex–triangle's
            const P3 gap = ((1 - s) * p0 + s * p1) - ((1 - u) * q0 + u * q1);
            const double gl = std::sqrt(dot(gap, gap));
            if (!crossed && gl >= h) continue;
            P3 dir;
            double pen;
            double old;  // what of it was there at the interval's start
            if (crossed) {
                // Back to the side they started on, along the common normal.
                dir = (v0 > 0 ? flip : -flip) * n;
                pen = h - dot(gap, dir);
                old = h - std::abs(v0);
            } else {
                if (!(gl > 1e-12 * h)) continue;
                dir = (1.0 / gl) * gap;
                pen = h - gl;
                const P3 g0 = ((1 - s) * s0 + s * s1) - ((1 - u) * r0 + u * r1);
                old = h - std::sqrt(dot(g0, g0));
            }
            if (pen <= kSlack * h) continue;
            const uint32_t ids[4] = {i0, i1, j0, j1};
            const double g[4] = {1 - s, s, -(1 - u), -u};
            now += resolve(ids, g, 4, dir, pen, old) ? 1 : 0;
        }
        return now;
    };
    // Neighbouring triangles (sharing a corner) keep only half the thickness: a crease may close
    // up to it (a fold's ridge is sharper than the thickness), not through it.
    const double hNear = kNearThickness * h;
    for (int pass = 0; pass < kPasses; ++pass) {
        const size_t now = vertexTriangles(m_vt, h) + vertexTriangles(m_vtNear, hNear) +
                           edgeEdges(m_ee, h) + edgeEdges(m_eeNear, hNear);
        acted += now;
        if (now == 0) break;
    }
    m_stats.contacts += (long long)acted;
    restart(x);
    return acted;
}

size_t SelfCollision::findIntersections(const double* x) {
    if (empty()) return 0;
    refit(x, x, 0.0);
    boxPairs();
    // Crossing edges: an edge of one triangle of a candidate pair through the other.
    struct Hit {
        uint32_t edge, triangle;
    };
    std::vector<Hit> hits;
    size_t intersecting = 0;
    for (const auto& [t1, t2] : m_pairs) {
        bool any = false;
        for (int side = 0; side < 2; ++side) {
            const uint32_t a = side ? t2 : t1, b = side ? t1 : t2;
            const uint32_t* tb = m_tris.data() + 3 * size_t(b);
            const P3 A = at(x, tb[0]), B = at(x, tb[1]), C = at(x, tb[2]);
            for (int c = 0; c < 3; ++c) {
                const uint32_t e = m_triEdges[3 * size_t(a) + size_t(c)];
                const uint32_t e0 = m_edges[2 * size_t(e)], e1 = m_edges[2 * size_t(e) + 1];
                // An edge from a corner of the triangle lies in its plane at that end: it
                // cannot pass through the inside (and rounding would say it does).
                if (e0 == tb[0] || e0 == tb[1] || e0 == tb[2] || e1 == tb[0] || e1 == tb[1] ||
                    e1 == tb[2])
                    continue;
                if (segmentCrossesTriangle(at(x, e0), at(x, e1), A, B, C)) {
                    hits.push_back({e, b});
                    any = true;
                }
            }
        }
        intersecting += any ? 1 : 0;
    }
    m_stats.intersecting = intersecting;
    std::fill(m_tangled.begin(), m_tangled.end(), uint8_t(0));
    m_crossings.clear();
    m_anyTangled = !hits.empty();
    if (hits.empty()) return 0;
    std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
        return a.edge != b.edge ? a.edge < b.edge : a.triangle < b.triangle;
    });
    hits.erase(std::unique(hits.begin(), hits.end(),
                           [](const Hit& a, const Hit& b) {
                               return a.edge == b.edge && a.triangle == b.triangle;
                           }),
               hits.end());
    // The regions the crossing edges cut the surface into: the largest of each connected piece
    // stays, the others are the parts that passed through and are drawn back.
    std::vector<uint8_t> cut(m_edges.size() / 2, 0);
    for (const Hit& h : hits) cut[h.edge] = 1;
    std::vector<int> region(m_n, -1);
    std::vector<size_t> regionSize;
    std::vector<int> regionPiece;
    std::deque<uint32_t> queue;
    for (size_t seed = 0; seed < m_n; ++seed) {
        if (region[seed] >= 0) continue;
        const int r = int(regionSize.size());
        regionSize.push_back(0);
        regionPiece.push_back(m_piece[seed]);
        region[seed] = r;
        queue.push_back(uint32_t(seed));
        while (!queue.empty()) {
            const uint32_t v = queue.front();
            queue.pop_front();
            ++regionSize[size_t(r)];
            for (uint32_t k = m_adjacencyStart[v]; k < m_adjacencyStart[v + 1]; ++k) {
                const uint32_t e = m_adjacency[k];
                if (cut[e]) continue;
                const uint32_t w = m_edges[2 * size_t(e)] ^ m_edges[2 * size_t(e) + 1] ^ v;
                if (region[w] < 0) {
                    region[w] = r;
                    queue.push_back(w);
                }
            }
        }
    }
    std::vector<int> largest(size_t(m_pieceCount), -1);
    for (size_t r = 0; r < regionSize.size(); ++r) {
        int& best = largest[size_t(regionPiece[r])];
        if (best < 0 || regionSize[r] > regionSize[size_t(best)]) best = int(r);
    }
    for (size_t i = 0; i < m_n; ++i)
        if (region[i] != largest[size_t(m_piece[i])]) m_tangled[i] = 1;
    for (const Hit& h : hits) {
        const uint32_t a = m_edges[2 * size_t(h.edge)], b = m_edges[2 * size_t(h.edge) + 1];
        const uint32_t* t = m_tris.data() + 3 * size_t(h.triangle);
        uint32_t mover = a, keeper = b;
        if (m_tangled[a] == m_tangled[b]) {
            // The contour does not cut a region off here: the end nearer the triangle's plane
            // goes through.
            const P3 A = at(x, t[0]);
            const P3 n = cross(at(x, t[1]) - A, at(x, t[2]) - A);
            if (std::abs(dot(at(x, b) - A, n)) < std::abs(dot(at(x, a) - A, n)))
                std::swap(mover, keeper);
        } else if (m_tangled[b]) {
            std::swap(mover, keeper);
        }
        m_crossings.push_back({mover, keeper, h.triangle});
    }
    for (const Hit& h : hits) {
        m_tangled[m_edges[2 * size_t(h.edge)]] = 1;
        m_tangled[m_edges[2 * size_t(h.edge) + 1]] = 1;
        for (int k = 0; k < 3; ++k) m_tangled[m_tris[3 * size_t(h.triangle) + size_t(k)]] = 1;
    }
    return intersecting;
}

}  // namespace drapery
