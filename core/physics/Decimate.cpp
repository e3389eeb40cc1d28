// Decimation of the mesh before its convex decomposition (docs/PHYSICS.md, "The collision
// model"): edge collapses ordered by the quadric error metric of Garland and Heckbert
// (SIGGRAPH 1997), each vertex carrying the summed, area-weighted squared distances to the planes
// of its original faces, and boundary edges kept in place by perpendicular planes. A 1 cm
// fingertip does not feel the detail of a 75k-triangle scan, and the decomposition's time grows
// with the triangle count.
//
// A collapse is refused when it would break the link condition (so a manifold stays manifold)
// or turn a face over; collapses never change the mesh as a 2-cycle (its edges still cancel in
// pairs), so a closed mesh stays closed and its volume stays defined.
//
// Our own implementation rather than CGAL's Surface_mesh_simplification: on the 75k-triangle
// bunny CGAL took 2.3 s (Garland-Heckbert policies) and 2.8 s (Lindstrom-Turk) of CPU time to
// reach 3000 triangles, this one about a tenth of that (docs/PHYSICS.md has the measurements).
#include "core/common/Error.h"
#include "internal/Collision.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace gf::collision {

namespace {

/// Symmetric 4x4 quadric (a, b, c, d) plane sums: q = [A b; b^T c] with A 3x3.
struct Quadric {
    double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0, b0 = 0, b1 = 0, b2 = 0, c = 0;

    void addPlane(const Vec3& n, double d, double w) {
        a00 += w * n.x() * n.x();
        a01 += w * n.x() * n.y();
        a02 += w * n.x() * n.z();
        a11 += w * n.y() * n.y();
        a12 += w * n.y() * n.z();
        a22 += w * n.z() * n.z();
        b0 += w * n.x() * d;
        b1 += w * n.y() * d;
        b2 += w * n.z() * d;
        c += w * d * d;
    }
    Quadric& operator+=(const Quadric& o) {
        a00 += o.a00;
        a01 += o.a01;
        a02 += o.a02;
        a11 += o.a11;
        a12 += o.a12;
        a22 += o.a22;
        b0 += o.b0;
        b1 += o.b1;
        b2 += o.b2;
        c += o.c;
        return *this;
    }
    /// Sum of w * (n.p + d)^2 over the planes.
    double error(const Vec3& p) const {
        const double x = p.x(), y = p.y(), z = p.z();
        return a00 * x * x + 2 * a01 * x * y + 2 * a02 * x * z + a11 * y * y + 2 * a12 * y * z +
               a22 * z * z + 2 * (b0 * x + b1 * y + b2 * z) + c;
    }
};

/// How often (in collapses) cancellation is polled: a few milliseconds of work.
constexpr int kPollEvery = 256;
/// A collapse may not turn any face's normal by more than ~84 degrees.
constexpr double kMinNormalDot = 0.1;
/// Boundary planes weigh this much more than surface planes.
constexpr double kBoundaryWeight = 100.0;

struct Decimator {
    std::vector<Vec3> pos;
    std::vector<Quadric> q;
    std::vector<Face> faces;
    std::vector<char> faceAlive;
    std::vector<std::vector<int>> vertexFaces; ///< may hold dead faces; filtered on use
    std::vector<char> alive;
    int liveFaces = 0;

    struct Entry {
        double cost;
        int u, v;
        Vec3 p;
        bool operator<(const Entry& o) const {
            if (cost != o.cost)
                return cost < o.cost;
            if (u != o.u)
                return u < o.u;
            return v < o.v;
        }
    };

    /// The alive faces around vertex `v` (compacts its list).
    const std::vector<int>& facesOf(int v) {
        auto& list = vertexFaces[v];
        list.erase(std::remove_if(list.begin(), list.end(), [&](int f) { return !faceAlive[f]; }),
                   list.end());
        return list;
    }

    std::vector<unsigned> mark; ///< per vertex, for the link condition
    unsigned generation = 0;

    /// The placement minimising the quadric (or the best of the ends and the midpoint when the
    /// quadric is singular: a flat or straight neighbourhood), and its error.
    Entry evaluate(int u, int v) const {
        if (u > v)
            std::swap(u, v);
        Quadric s = q[u];
        s += q[v];
        Mat3 a;
        a << s.a00, s.a01, s.a02, s.a01, s.a11, s.a12, s.a02, s.a12, s.a22;
        const Vec3 b(s.b0, s.b1, s.b2);
        Vec3 best = 0.5 * (pos[u] + pos[v]);
        double cost = s.error(best);
        const double scale = a.cwiseAbs().maxCoeff();
        const double det = a.determinant();
        if (scale > 0 && std::abs(det) > 1e-9 * scale * scale * scale) {
            const Vec3 p = a.inverse() * (-b);
            // Stay near the edge: an optimum far away means an ill-conditioned quadric.
            const double len = (pos[u] - pos[v]).norm();
            if (p.allFinite() && (p - 0.5 * (pos[u] + pos[v])).norm() <= 2 * len) {
                best = p;
                cost = s.error(p);
            }
        }
        for (const Vec3& p : {pos[u], pos[v]}) {
            const double e = s.error(p);
            if (e < cost) {
                cost = e;
                best = p;
            }
        }
        return {std::max(0.0, cost), u, v, best};
    }

    /// Whether collapsing u and v into p keeps the mesh manifold and no face turns over.
    bool valid(int u, int v, const Vec3& p) {
        // Link condition: the common neighbours of u and v are exactly the apexes of the faces
        // on the edge. Neighbours of u get this generation's mark; a neighbour of v so marked
        // is common and is re-marked so that it counts once.
        const unsigned ofU = ++generation, counted = ++generation;
        for (int f : facesOf(u))
            for (int k = 0; k < 3; ++k)
                if (faces[f][k] != u)
                    mark[faces[f][k]] = ofU;
        int common = 0;
        for (int f : facesOf(v))
            for (int k = 0; k < 3; ++k) {
                const int w = faces[f][k];
                if (w != v && mark[w] == ofU) {
                    mark[w] = counted;
                    ++common;
                }
            }
        int shared = 0;
        for (int f : facesOf(u)) {
            const Face& t = faces[f];
            if (t[0] == v || t[1] == v || t[2] == v)
                ++shared;
        }
        if (shared == 0 || common != shared)
            return false;
        for (int w : {u, v})
            for (int f : facesOf(w)) {
                const Face& t = faces[f];
                if ((t[0] == u || t[1] == u || t[2] == u) && (t[0] == v || t[1] == v || t[2] == v))
                    continue; // removed by the collapse
                std::array<Vec3, 3> c = {pos[t[0]], pos[t[1]], pos[t[2]]};
                const Vec3 before = (c[1] - c[0]).cross(c[2] - c[0]);
                for (int k = 0; k < 3; ++k)
                    if (t[k] == w)
                        c[k] = p;
                const Vec3 after = (c[1] - c[0]).cross(c[2] - c[0]);
                const double nb = before.norm(), na = after.norm();
                if (na == 0 || (nb > 0 && before.dot(after) < kMinNormalDot * nb * na))
                    return false;
            }
        return true;
    }

    void collapse(int u, int v, const Vec3& p) {
        for (int f : facesOf(v)) {
            Face& t = faces[f];
            if (t[0] == u || t[1] == u || t[2] == u) {
                faceAlive[f] = 0;
                --liveFaces;
                continue;
            }
            for (int k = 0; k < 3; ++k)
                if (t[k] == v)
                    t[k] = u;
            vertexFaces[u].push_back(f);
        }
        vertexFaces[v].clear();
        alive[v] = 0;
        pos[u] = p;
        q[u] += q[v];
    }
};

} // namespace

TriMesh decimate(const TriMesh& mesh, int targetFaces, const Stage& stage) {
    if (targetFaces <= 0 || (int)mesh.faces.size() <= targetFaces)
        return mesh;
    stage.checkCancel();
    const int nv = (int)mesh.vertices.size();
    Decimator d;
    d.pos = mesh.vertices;
    d.q.assign(nv, Quadric());
    d.faces = mesh.faces;
    d.faceAlive.assign(d.faces.size(), 1);
    d.vertexFaces.assign(nv, {});
    d.alive.assign(nv, 1);
    d.liveFaces = (int)d.faces.size();
    d.mark.assign(nv, 0);

    // Face planes (area-weighted) and the edges with the faces that use them.
    std::vector<std::uint64_t> edgeKeys; // one per face edge; sorted, equal keys = one edge
    edgeKeys.reserve(d.faces.size() * 3);
    auto edgeKey = [&](int a, int b) {
        return (std::uint64_t)std::min(a, b) * (std::uint64_t)nv + (std::uint64_t)std::max(a, b);
    };
    for (std::size_t f = 0; f < d.faces.size(); ++f) {
        const Face& t = d.faces[f];
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
            d.faceAlive[f] = 0;
            --d.liveFaces;
            continue;
        }
        const Vec3 n2 = (d.pos[t[1]] - d.pos[t[0]]).cross(d.pos[t[2]] - d.pos[t[0]]);
        const double area2 = n2.norm();
        for (int k = 0; k < 3; ++k) {
            d.vertexFaces[t[k]].push_back((int)f);
            edgeKeys.push_back(edgeKey(t[k], t[(k + 1) % 3]));
        }
        if (area2 > 0) {
            const Vec3 n = n2 / area2;
            for (int k = 0; k < 3; ++k)
                d.q[t[k]].addPlane(n, -n.dot(d.pos[t[0]]), 0.5 * area2);
        }
    }
    std::sort(edgeKeys.begin(), edgeKeys.end());
    auto uses = [&](std::uint64_t key) {
        const auto r = std::equal_range(edgeKeys.begin(), edgeKeys.end(), key);
        return r.second - r.first;
    };
    // Boundary edges: a plane through the edge, perpendicular to its face.
    for (std::size_t f = 0; f < d.faces.size(); ++f) {
        if (!d.faceAlive[f])
            continue;
        const Face& t = d.faces[f];
        const Vec3 n2 = (d.pos[t[1]] - d.pos[t[0]]).cross(d.pos[t[2]] - d.pos[t[0]]);
        if (!(n2.norm() > 0))
            continue;
        for (int k = 0; k < 3; ++k) {
            const int a = t[k], b = t[(k + 1) % 3];
            if (uses(edgeKey(a, b)) != 1)
                continue;
            const Vec3 e = d.pos[b] - d.pos[a];
            Vec3 m = e.cross(n2);
            const double len = m.norm();
            if (!(len > 0))
                continue;
            m /= len;
            const double w = kBoundaryWeight * e.squaredNorm();
            d.q[a].addPlane(m, -m.dot(d.pos[a]), w);
            d.q[b].addPlane(m, -m.dot(d.pos[a]), w);
        }
    }
    stage.checkCancel();
    stage.report(0.1);

    // Collapses in passes (as fast simplifiers do, e.g. meshoptimizer's): each pass ranks the
    // current edges by their error once and collapses the cheapest eighth of them in order,
    // skipping edges at a vertex that already moved in this pass (their error is stale). A
    // priority queue with an update per collapse gives the strict greedy order at about three
    // times the cost; the passes keep the order within a pass.
    const int initial = d.liveFaces;
    std::vector<char> moved(nv, 0);
    std::vector<Decimator::Entry> ranked;
    int done = 0;
    while (d.liveFaces > targetFaces) {
        // Every edge once, from its lower vertex.
        ranked.clear();
        for (int u = 0; u < nv; ++u) {
            if (!d.alive[u])
                continue;
            const unsigned seen = ++d.generation;
            for (int f : d.facesOf(u))
                for (int k = 0; k < 3; ++k) {
                    const int w = d.faces[f][k];
                    if (w > u && d.mark[w] != seen) {
                        d.mark[w] = seen;
                        ranked.push_back(d.evaluate(u, w));
                    }
                }
        }
        std::sort(ranked.begin(), ranked.end());
        std::fill(moved.begin(), moved.end(), 0);
        const std::size_t limit = std::max<std::size_t>(16, ranked.size() / 8);
        std::size_t collapsed = 0;
        for (const auto& e : ranked) {
            if (d.liveFaces <= targetFaces || collapsed >= limit)
                break;
            if (moved[e.u] || moved[e.v] || !d.valid(e.u, e.v, e.p))
                continue;
            d.collapse(e.u, e.v, e.p);
            moved[e.u] = 1;
            ++collapsed;
            if (++done % kPollEvery == 0) {
                stage.checkCancel();
                stage.report(0.1 + 0.9 * double(initial - d.liveFaces) /
                                       double(std::max(1, initial - targetFaces)));
            }
        }
        if (collapsed == 0)
            break; // no valid collapse left
        stage.checkCancel();
    }

    TriMesh out;
    std::vector<int> index(nv, -1);
    for (std::size_t f = 0; f < d.faces.size(); ++f) {
        if (!d.faceAlive[f])
            continue;
        Face t = d.faces[f];
        for (int k = 0; k < 3; ++k) {
            if (index[t[k]] < 0) {
                index[t[k]] = (int)out.vertices.size();
                out.vertices.push_back(d.pos[t[k]]);
            }
            t[k] = index[t[k]];
        }
        out.faces.push_back(t);
    }
    out.updateDerived();
    stage.report(1.0);
    return out;
}

} // namespace gf::collision
