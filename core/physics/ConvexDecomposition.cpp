// Approximate convex decomposition by recursive plane cuts, and the convex-hull tools of the
// collision model (docs/PHYSICS.md, "The collision model").
//
// The (decimated) mesh is one part. Greedily, the worst part is cut in two by the plane that
// minimises the concavity of the two halves, until the pieces' hulls hold at most
// `volumeExcess` more volume than the parts themselves and no part's surface lies deeper than
// `depth` inside its hull, or `maxPieces` is reached. This is the idea of V-HACD (Mamou et al.
// 2016: hierarchical plane cuts, concavity from hull volumes) and CoACD (Wei et al., SIGGRAPH
// 2022: cutting the mesh itself, not a voxelisation), with axis-aligned cut planes in the mesh's
// principal frame and a greedy choice instead of a tree search.
//
// A part is a closed surface: the mesh triangles clipped to it plus one planar "cap" per cut.
// A cap is kept as its boundary only (a 1-cycle of segments in its plane), never triangulated:
// its area vector (half the sum of p x q over its segments) gives its share of the volume
// (divergence theorem), and its segment endpoints are all the hull needs. Cutting a cap with a
// new plane keeps each segment's part on either side and adds, along the line where the planes
// meet, the intervals where the cap's winding number is non-zero, which close both halves of the
// old cap and become the new cap's boundary there.
#include "core/common/Error.h"
#include "internal/Collision.h"

#include <LinearMath/btConvexHullComputer.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <unordered_map>

namespace gf::collision {

Hull convexHull(const std::vector<Vec3>& points) {
    Hull h;
    if (points.size() < 4)
        return h;
    btConvexHullComputer hull;
    hull.compute(points.data()->data(), (int)sizeof(Vec3), (int)points.size(), 0.0, 0.0);
    h.vertices.reserve(hull.vertices.size());
    for (int i = 0; i < hull.vertices.size(); ++i) {
        const btVector3& v = hull.vertices[i];
        h.vertices.emplace_back(v.x(), v.y(), v.z());
    }
    for (int f = 0; f < hull.faces.size(); ++f) {
        const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
        const int v0 = first->getSourceVertex();
        // Newell's normal of the face polygon: robust for nearly collinear fan triangles.
        Vec3 n = Vec3::Zero();
        const btConvexHullComputer::Edge* e = first;
        do {
            const Vec3& a = h.vertices[e->getSourceVertex()];
            const Vec3& b = h.vertices[e->getTargetVertex()];
            n += a.cross(b);
            e = e->getNextEdgeOfFace();
        } while (e != first);
        e = first->getNextEdgeOfFace();
        while (e->getTargetVertex() != v0) {
            h.faces.push_back({v0, e->getSourceVertex(), e->getTargetVertex()});
            e = e->getNextEdgeOfFace();
        }
        const double len = n.norm();
        if (len > 0) {
            h.normals.push_back(n / len);
            h.offsets.push_back(h.normals.back().dot(h.vertices[v0]));
        }
    }
    h.volume = closedVolume(h.vertices, h.faces);
    return h;
}

double closedVolume(const std::vector<Vec3>& vertices, const std::vector<Face>& faces) {
    if (vertices.empty())
        return 0;
    const Vec3 o = vertices[0];
    double v = 0;
    for (const Face& f : faces)
        v += (vertices[f[0]] - o).dot((vertices[f[1]] - o).cross(vertices[f[2]] - o));
    return std::abs(v) / 6.0;
}

namespace {

/// Distance from p along the direction n to the boundary of the hull it lies in: the smallest
/// ray parameter over the planes the ray approaches (0 when p lies outside).
double rayToHull(const Vec3& p, const Vec3& n, const Hull& hull, std::size_t* hint = nullptr,
                 double stopBelow = -1) {
    double t = std::numeric_limits<double>::infinity();
    auto plane = [&](std::size_t f) {
        const double c = hull.normals[f].dot(n);
        if (c > 1e-12)
            t = std::min(t, (hull.offsets[f] - hull.normals[f].dot(p)) / c);
    };
    if (hint) {
        plane(*hint);
        if (t <= stopBelow)
            return t;
    }
    for (std::size_t f = 0; f < hull.normals.size(); ++f) {
        plane(f);
        if (t <= stopBelow) {
            if (hint)
                *hint = f;
            return t;
        }
    }
    return std::isfinite(t) ? std::max(0.0, t) : 0.0;
}

} // namespace

double normalDepth(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                   const std::vector<double>& areas, const Hull& hull, double share,
                   bool bothWays) {
    if (hull.normals.empty() || points.empty())
        return 0;
    double total = 0;
    for (double a : areas)
        total += a;
    const double keep = share * total;
    // The deepest points holding `keep` of the area, in a min-heap by depth: its top is the
    // answer so far, and a point whose distance to one plane is already below it cannot enter
    // (most points stop after one or two planes; the plane that stopped the last is tried first).
    using Item = std::pair<double, double>; // depth, area
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> deepest;
    double held = 0;
    std::size_t hint = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const double threshold = held >= keep && !deepest.empty() ? deepest.top().first : -1.0;
        double t = rayToHull(points[i], normals[i], hull, &hint, threshold);
        if (bothWays && t > threshold)
            t = std::min(t, rayToHull(points[i], -normals[i], hull, &hint, threshold));
        if (t <= threshold)
            continue;
        deepest.emplace(t, areas[i]);
        held += areas[i];
        while (!deepest.empty() && held - deepest.top().second >= keep) {
            held -= deepest.top().second;
            deepest.pop();
        }
    }
    return deepest.empty() ? 0.0 : std::max(0.0, deepest.top().first);
}

double surfaceConcavity(const TriMesh& mesh, const Hull& hull, std::size_t samples) {
    if (mesh.faces.empty() || hull.normals.empty() || samples == 0)
        return 0;
    // Points spread over the surface by area: sample j picks the triangle at the cumulative
    // area (j + 1/2) / samples and a point in it from a 2-D Kronecker sequence (the plastic
    // number's powers), so every sample stands for the same area and the result is the same on
    // every run.
    std::vector<double> cumulative(mesh.faces.size());
    double total = 0;
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
        const Face& t = mesh.faces[f];
        const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
        total += 0.5 * (b - a).cross(c - a).norm();
        cumulative[f] = total;
    }
    if (!(total > 0))
        return 0;
    std::vector<double> depth;
    depth.reserve(samples);
    for (std::size_t j = 0; j < samples; ++j) {
        const double at = (double(j) + 0.5) / double(samples) * total;
        const std::size_t f = std::min<std::size_t>(
            mesh.faces.size() - 1,
            std::upper_bound(cumulative.begin(), cumulative.end(), at) - cumulative.begin());
        double r1 = std::fmod(0.5 + double(j) * 0.7548776662466927, 1.0);
        double r2 = std::fmod(0.5 + double(j) * 0.5698402909980532, 1.0);
        const double sq = std::sqrt(r1);
        const Face& t = mesh.faces[f];
        const Vec3 p = (1 - sq) * mesh.vertices[t[0]] + sq * (1 - r2) * mesh.vertices[t[1]] +
                       sq * r2 * mesh.vertices[t[2]];
        const Vec3 n = (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                           .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                           .normalized();
        depth.push_back(n.allFinite() ? rayToHull(p, n, hull) : 0.0);
    }
    std::sort(depth.begin(), depth.end());
    auto quantile = [&](double q) {
        return depth[std::min(depth.size() - 1, std::size_t(q * double(depth.size())))];
    };
    return std::max(0.0, quantile(0.99) - quantile(0.5));
}

bool closeSmallHoles(TriMesh& mesh, double maxHole) {
    const std::size_t nv = mesh.vertices.size();
    // Per undirected edge: uses, and the direction of its last use (+1: low -> high index).
    std::unordered_map<std::uint64_t, std::pair<int, int>> edges;
    edges.reserve(mesh.faces.size() * 2);
    for (const Face& f : mesh.faces)
        for (int k = 0; k < 3; ++k) {
            const int a = f[k], b = f[(k + 1) % 3];
            const std::uint64_t key =
                (std::uint64_t)std::min(a, b) * nv + (std::uint64_t)std::max(a, b);
            auto& e = edges[key];
            const int dir = a < b ? 1 : -1;
            if (e.first == 1 && e.second == dir)
                return false; // two faces use the edge the same way: not consistently oriented
            ++e.first;
            e.second = dir;
        }
    std::vector<std::array<int, 2>> boundary; // directed as in their face
    for (const auto& [key, use] : edges) {
        if (use.first > 2)
            return false;
        if (use.first == 1) {
            const int lo = int(key / nv), hi = int(key % nv);
            boundary.push_back(use.second > 0 ? std::array<int, 2>{lo, hi}
                                              : std::array<int, 2>{hi, lo});
        }
    }
    if (boundary.empty())
        return true;
    std::sort(boundary.begin(), boundary.end()); // hash order is not deterministic
    std::vector<int> parent(nv);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
        while (parent[x] != x)
            x = parent[x] = parent[parent[x]];
        return x;
    };
    for (const auto& e : boundary) {
        const int x = find(e[0]), y = find(e[1]);
        if (x != y)
            parent[std::max(x, y)] = std::min(x, y);
    }
    struct Loop {
        Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
        Vec3 hi = -Vec3::Constant(std::numeric_limits<double>::infinity());
        Vec3 sum = Vec3::Zero();
        int count = 0, centre = -1;
    };
    std::unordered_map<int, Loop> loops;
    std::vector<char> seen(nv, 0);
    for (const auto& e : boundary) {
        Loop& l = loops[find(e[0])];
        for (int v : e)
            if (!seen[v]) {
                seen[v] = 1;
                l.lo = l.lo.cwiseMin(mesh.vertices[v]);
                l.hi = l.hi.cwiseMax(mesh.vertices[v]);
                l.sum += mesh.vertices[v];
                ++l.count;
            }
    }
    for (const auto& [root, l] : loops)
        if ((l.hi - l.lo).norm() > maxHole)
            return false;
    for (const auto& e : boundary) {
        Loop& l = loops[find(e[0])];
        if (l.centre < 0) {
            l.centre = (int)mesh.vertices.size();
            mesh.vertices.push_back(l.sum / l.count);
        }
        mesh.faces.push_back({e[1], e[0], l.centre});
    }
    mesh.updateDerived();
    return true;
}

double signedVolume(const TriMesh& mesh) {
    double v = 0;
    for (const Face& f : mesh.faces)
        v += mesh.vertices[f[0]].dot(mesh.vertices[f[1]].cross(mesh.vertices[f[2]]));
    return v / 6.0;
}

std::vector<Vec3> farthestPoints(const std::vector<Vec3>& v, std::size_t k) {
    if (v.size() <= k)
        return v;
    Vec3 c = Vec3::Zero();
    for (const Vec3& p : v)
        c += p / double(v.size());
    std::size_t first = 0;
    for (std::size_t i = 1; i < v.size(); ++i)
        if ((v[i] - c).squaredNorm() > (v[first] - c).squaredNorm())
            first = i;
    std::vector<double> d(v.size(), std::numeric_limits<double>::infinity());
    std::vector<Vec3> out;
    std::size_t next = first;
    while (out.size() < k) {
        out.push_back(v[next]);
        std::size_t best = 0;
        double bestD = -1;
        for (std::size_t i = 0; i < v.size(); ++i) {
            d[i] = std::min(d[i], (v[i] - v[next]).squaredNorm());
            if (d[i] > bestD) {
                bestD = d[i];
                best = i;
            }
        }
        next = best;
    }
    return out;
}

namespace {

using Seg = std::array<int, 2>;
using Tri = std::array<int, 3>;

/// A planar face of a part made by a cut: plane n.x = d with n the part's outward normal, and
/// its boundary as segments oriented counter-clockwise seen from outside (right-hand rule
/// about n).
struct Cap {
    Vec3 n = Vec3::UnitX();
    double d = 0;
    std::vector<Seg> segs;
};

struct Part {
    std::vector<Vec3> pts;
    std::vector<Tri> tris; ///< the mesh's surface inside the part (outward)
    std::vector<Cap> caps; ///< closed parts only

    // Filled by evaluate().
    double volume = 0, hullVolume = 0, excess = 0, depth = 0;
    bool splittable = true;
};

/// Signed volume of a closed part by the divergence theorem, about its first point.
double partVolume(const Part& p) {
    if (p.pts.empty())
        return 0;
    const Vec3 o = p.pts[0];
    double v6 = 0;
    for (const Tri& t : p.tris)
        v6 += (p.pts[t[0]] - o).dot((p.pts[t[1]] - o).cross(p.pts[t[2]] - o));
    double capTerm = 0;
    for (const Cap& c : p.caps) {
        Vec3 area2 = Vec3::Zero(); // twice the area vector
        for (const Seg& s : c.segs)
            area2 += (p.pts[s[0]] - o).cross(p.pts[s[1]] - o);
        capTerm += (c.d - c.n.dot(o)) * c.n.dot(area2) / 6.0;
    }
    return v6 / 6.0 + capTerm;
}

/// The part's mesh surface as points with normals and areas: its triangles' centroids.
void surfacePoints(const Part& p, std::vector<Vec3>& points, std::vector<Vec3>& normals,
                   std::vector<double>& areas, std::size_t stride) {
    points.clear();
    normals.clear();
    areas.clear();
    for (std::size_t i = 0; i < p.tris.size(); i += stride) {
        const Tri& t = p.tris[i];
        const Vec3 n = (p.pts[t[1]] - p.pts[t[0]]).cross(p.pts[t[2]] - p.pts[t[0]]);
        const double len = n.norm();
        if (!(len > 0))
            continue;
        points.push_back((p.pts[t[0]] + p.pts[t[1]] + p.pts[t[2]]) / 3.0);
        normals.push_back(n / len);
        areas.push_back(0.5 * len);
    }
}

/// A part's concavity counts the depth of its deepest 2 % of surface area (by triangle): a
/// sliver of an inner wall left over by a cut near a corner does not make its part concave.
constexpr double kDepthShare = 0.02;

/// Candidate cuts are ranked on at most this many of each half's triangles for the depth.
constexpr std::size_t kCandidateDepthSamples = 256;

/// Volume, hull and concavity of a part; the depth from every triangle, from a stride sample of
/// at most `depthSamples` of them, or (depthSamples < 0) not at all.
void evaluate(Part& p, bool closed, long depthSamples = 0) {
    const Hull h = convexHull(p.pts);
    p.hullVolume = h.volume;
    p.volume = closed ? partVolume(p) : 0.0;
    p.excess = closed ? std::max(0.0, p.hullVolume - p.volume) : 0.0;
    p.depth = 0;
    if (h.vertices.empty()) {
        p.splittable = false;
        return;
    }
    if (depthSamples < 0)
        return;
    const std::size_t stride =
        depthSamples > 0 ? std::max<std::size_t>(1, p.tris.size() / std::size_t(depthSamples)) : 1;
    std::vector<Vec3> points, normals;
    std::vector<double> areas;
    surfacePoints(p, points, normals, areas, stride);
    // Open surfaces are not consistently oriented: the nearer side of the normal line counts.
    p.depth = normalDepth(points, normals, areas, h, kDepthShare, !closed);
}

/// Cut `p` by the plane n.x = d: `a` gets the side n.x - d <= 0, `b` the rest.
void split(const Part& p, const Vec3& n, double d, bool closed, Part& a, Part& b) {
    const std::size_t np = p.pts.size();
    std::vector<double> s(np);
    std::vector<char> inA(np);
    for (std::size_t i = 0; i < np; ++i) {
        s[i] = n.dot(p.pts[i]) - d;
        inA[i] = s[i] <= 0;
    }
    std::vector<int> mapA(np, -1), mapB(np, -1);
    auto idA = [&](int i) {
        if (mapA[i] < 0) {
            mapA[i] = (int)a.pts.size();
            a.pts.push_back(p.pts[i]);
        }
        return mapA[i];
    };
    auto idB = [&](int i) {
        if (mapB[i] < 0) {
            mapB[i] = (int)b.pts.size();
            b.pts.push_back(p.pts[i]);
        }
        return mapB[i];
    };
    // One point per crossed edge, shared by both halves and by every face using the edge.
    std::unordered_map<std::uint64_t, std::pair<int, int>> crossings;
    auto cross = [&](int i, int j) {
        const int lo = std::min(i, j), hi = std::max(i, j);
        const std::uint64_t key = (std::uint64_t)lo * np + (std::uint64_t)hi;
        auto it = crossings.find(key);
        if (it != crossings.end())
            return it->second;
        const double t = s[lo] / (s[lo] - s[hi]);
        const Vec3 x = p.pts[lo] + t * (p.pts[hi] - p.pts[lo]);
        const std::pair<int, int> ids((int)a.pts.size(), (int)b.pts.size());
        a.pts.push_back(x);
        b.pts.push_back(x);
        crossings.emplace(key, ids);
        return ids;
    };

    Cap newA, newB;
    newA.n = n;
    newA.d = d;
    newB.n = -n;
    newB.d = -d;
    for (const Tri& t : p.tris) {
        const int count = inA[t[0]] + inA[t[1]] + inA[t[2]];
        if (count == 3) {
            a.tris.push_back({idA(t[0]), idA(t[1]), idA(t[2])});
            continue;
        }
        if (count == 0) {
            b.tris.push_back({idB(t[0]), idB(t[1]), idB(t[2])});
            continue;
        }
        int polyA[4], polyB[4], na = 0, nb = 0;
        std::pair<int, int> leave{-1, -1}, enter{-1, -1};
        for (int k = 0; k < 3; ++k) {
            const int u = t[k], v = t[(k + 1) % 3];
            if (inA[u])
                polyA[na++] = idA(u);
            else
                polyB[nb++] = idB(u);
            if (inA[u] != inA[v]) {
                const auto x = cross(u, v);
                polyA[na++] = x.first;
                polyB[nb++] = x.second;
                (inA[u] ? leave : enter) = x;
            }
        }
        for (int k = 1; k + 1 < na; ++k)
            a.tris.push_back({polyA[0], polyA[k], polyA[k + 1]});
        for (int k = 1; k + 1 < nb; ++k)
            b.tris.push_back({polyB[0], polyB[k], polyB[k + 1]});
        // The surface of `a` runs leave -> enter along the plane; its cap runs back.
        if (closed) {
            newA.segs.push_back({enter.first, leave.first});
            newB.segs.push_back({leave.second, enter.second});
        }
    }
    if (!closed)
        return;

    struct Event {
        double t;
        int a, b, w;
    };
    std::vector<Event> events;
    for (const Cap& c : p.caps) {
        Cap ca{c.n, c.d, {}}, cb{c.n, c.d, {}};
        events.clear();
        const Vec3 u = c.n.cross(n);
        for (const Seg& sg : c.segs) {
            const int i = sg[0], j = sg[1];
            if (inA[i] && inA[j]) {
                ca.segs.push_back({idA(i), idA(j)});
            } else if (!inA[i] && !inA[j]) {
                cb.segs.push_back({idB(i), idB(j)});
            } else {
                const auto x = cross(i, j);
                const double tx = u.dot(a.pts[x.first]);
                if (inA[i]) { // leaves the kept side: enters the cap along +u
                    ca.segs.push_back({idA(i), x.first});
                    cb.segs.push_back({x.second, idB(j)});
                    events.push_back({tx, x.first, x.second, +1});
                } else {
                    cb.segs.push_back({idB(i), x.second});
                    ca.segs.push_back({x.first, idA(j)});
                    events.push_back({tx, x.first, x.second, -1});
                }
            }
        }
        // Along the line where the planes meet (direction u), the cap covers the intervals
        // where the running winding number is non-zero: they close both halves of the old cap
        // (the half on the a side has it on its left going +u) and the new caps (reversed).
        std::sort(events.begin(), events.end(), [](const Event& x, const Event& y) {
            return x.t < y.t || (x.t == y.t && x.a < y.a);
        });
        int w = 0;
        for (std::size_t k = 0; k + 1 < events.size(); ++k) {
            w += events[k].w;
            const Event &e0 = events[k], &e1 = events[k + 1];
            for (int r = 0; r < std::abs(w); ++r) {
                if (w > 0) {
                    ca.segs.push_back({e0.a, e1.a});
                    cb.segs.push_back({e1.b, e0.b});
                    newA.segs.push_back({e1.a, e0.a});
                    newB.segs.push_back({e0.b, e1.b});
                } else {
                    ca.segs.push_back({e1.a, e0.a});
                    cb.segs.push_back({e0.b, e1.b});
                    newA.segs.push_back({e0.a, e1.a});
                    newB.segs.push_back({e1.b, e0.b});
                }
            }
        }
        if (!ca.segs.empty())
            a.caps.push_back(std::move(ca));
        if (!cb.segs.empty())
            b.caps.push_back(std::move(cb));
    }
    if (!newA.segs.empty())
        a.caps.push_back(std::move(newA));
    if (!newB.segs.empty())
        b.caps.push_back(std::move(newB));
}

/// The connected pieces of a part (shared points of triangles and cap segments). A closed part
/// stays whole when a piece would have no positive volume: a tube cut at both ends leaves its
/// inner and outer walls unconnected, and only together do they bound a solid.
std::vector<Part> components(Part p, bool closed) {
    const std::size_t np = p.pts.size();
    std::vector<int> parent(np);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
        while (parent[x] != x)
            x = parent[x] = parent[parent[x]];
        return x;
    };
    auto unite = [&](int x, int y) {
        x = find(x);
        y = find(y);
        if (x != y)
            parent[std::max(x, y)] = std::min(x, y);
    };
    for (const Tri& t : p.tris) {
        unite(t[0], t[1]);
        unite(t[0], t[2]);
    }
    for (const Cap& c : p.caps)
        for (const Seg& s : c.segs)
            unite(s[0], s[1]);
    std::vector<int> label(np, -1);
    int count = 0;
    std::vector<char> used(np, 0);
    for (const Tri& t : p.tris)
        used[t[0]] = used[t[1]] = used[t[2]] = 1;
    for (const Cap& c : p.caps)
        for (const Seg& s : c.segs)
            used[s[0]] = used[s[1]] = 1;
    for (std::size_t i = 0; i < np; ++i)
        if (used[i] && label[find((int)i)] < 0)
            label[find((int)i)] = count++;
    if (count <= 1) {
        std::vector<Part> one;
        one.push_back(std::move(p));
        return one;
    }
    std::vector<Part> out(count);
    std::vector<int> local(np, -1);
    auto id = [&](int i) {
        if (local[i] < 0) {
            Part& q = out[label[find(i)]];
            local[i] = (int)q.pts.size();
            q.pts.push_back(p.pts[i]);
        }
        return local[i];
    };
    for (const Tri& t : p.tris)
        out[label[find(t[0])]].tris.push_back({id(t[0]), id(t[1]), id(t[2])});
    for (const Cap& c : p.caps) {
        std::vector<Cap> per(count, Cap{c.n, c.d, {}});
        for (const Seg& s : c.segs)
            per[label[find(s[0])]].segs.push_back({id(s[0]), id(s[1])});
        for (int k = 0; k < count; ++k)
            if (!per[k].segs.empty())
                out[k].caps.push_back(std::move(per[k]));
    }
    if (closed)
        for (const Part& q : out)
            if (!(partVolume(q) > 0)) {
                std::vector<Part> one;
                one.push_back(std::move(p));
                return one;
            }
    return out;
}

/// Principal axes of the surface (area-weighted covariance of the triangle centroids).
std::array<Vec3, 3> principalAxes(const TriMesh& mesh) {
    Vec3 c = Vec3::Zero();
    double total = 0;
    for (const Face& f : mesh.faces) {
        const Vec3 &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &d = mesh.vertices[f[2]];
        const double w = 0.5 * (b - a).cross(d - a).norm();
        c += w * (a + b + d) / 3.0;
        total += w;
    }
    std::array<Vec3, 3> axes = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
    if (!(total > 0))
        return axes;
    c /= total;
    Mat3 cov = Mat3::Zero();
    for (const Face& f : mesh.faces) {
        const Vec3 &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &d = mesh.vertices[f[2]];
        const double w = 0.5 * (b - a).cross(d - a).norm();
        const Vec3 m = (a + b + d) / 3.0 - c;
        cov += w * m * m.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
    if (eig.info() != Eigen::Success || !eig.eigenvectors().allFinite())
        return axes;
    for (int k = 0; k < 3; ++k)
        axes[k] = eig.eigenvectors().col(2 - k).normalized(); // largest spread first
    return axes;
}

struct Candidate {
    int axis = 0;
    double offset = 0;
    double cost = std::numeric_limits<double>::infinity();
};

/// Cuts tried per axis (evenly spaced), then refinements around the best.
constexpr int kCutsPerAxis = 6;
constexpr int kRefinements = 6;
/// A best cut that removes less than this share of the part's excess volume counts as none.
constexpr double kMinGain = 0.02;

/// The best cut of `p`: the smallest summed excess volume of the halves (volume mode) or the
/// smallest deeper half (depth mode). Deterministic: candidates are evaluated independently and
/// the first of equal costs wins.
Candidate bestCut(const Part& p, const std::vector<Vec3>& dirs, bool closed, bool byVolume,
                  const Stage& stage) {
    const std::size_t nd = dirs.size();
    std::vector<double> lo(nd, std::numeric_limits<double>::infinity()), hi(nd, -lo[0]);
    for (std::size_t k = 0; k < nd; ++k)
        for (const Vec3& q : p.pts) {
            const double t = dirs[k].dot(q);
            lo[k] = std::min(lo[k], t);
            hi[k] = std::max(hi[k], t);
        }
    auto costOf = [&](int axis, double offset) {
        stage.checkCancel();
        Part a, b;
        split(p, dirs[axis], offset, closed, a, b);
        if (a.tris.empty() || b.tris.empty())
            return std::numeric_limits<double>::infinity();
        // Volume mode ranks by excess only; depth mode by the (sampled) depth.
        const long samples = byVolume ? -1 : (long)kCandidateDepthSamples;
        evaluate(a, closed, samples);
        evaluate(b, closed, samples);
        return byVolume ? a.excess + b.excess : std::max(a.depth, b.depth);
    };
    auto pickBest = [](const std::vector<Candidate>& cands) {
        Candidate best;
        for (const Candidate& c : cands)
            if (c.cost < best.cost)
                best = c;
        return best;
    };

    std::vector<Candidate> cands;
    for (std::size_t k = 0; k < nd; ++k)
        for (int i = 1; i < kCutsPerAxis; ++i)
            cands.push_back({(int)k, lo[k] + (hi[k] - lo[k]) * i / kCutsPerAxis});
    tbb::parallel_for(std::size_t(0), cands.size(), [&](std::size_t i) {
        cands[i].cost = costOf(cands[i].axis, cands[i].offset);
    });
    Candidate best = pickBest(cands);
    if (!std::isfinite(best.cost))
        return best;
    // Refine around the best offset on its axis, within one spacing either side.
    const double step = (hi[best.axis] - lo[best.axis]) / kCutsPerAxis;
    std::vector<Candidate> fine;
    for (int j = 1; j <= kRefinements / 2; ++j)
        for (int sgn : {-1, 1})
            fine.push_back({best.axis, best.offset + sgn * step * j / (kRefinements / 2 + 1)});
    tbb::parallel_for(std::size_t(0), fine.size(),
                      [&](std::size_t i) { fine[i].cost = costOf(fine[i].axis, fine[i].offset); });
    fine.insert(fine.begin(), best);
    best = pickBest(fine);
    // No cut helps at once (a ring: every single cut leaves its hole filled): halve the part
    // across its longest extent, as V-HACD does without a better choice; the halves' cuts then
    // pay (a ring's quarters no longer span its hole).
    if (byVolume && p.excess - best.cost < kMinGain * p.excess) {
        std::size_t longest = 0;
        for (std::size_t k = 1; k < nd; ++k)
            if (hi[k] - lo[k] > hi[longest] - lo[longest])
                longest = k;
        const double middle = 0.5 * (lo[longest] + hi[longest]);
        const double cost = costOf((int)longest, middle);
        if (std::isfinite(cost))
            return {(int)longest, middle, cost};
    }
    return best;
}

/// Cut directions: the principal axes and the diagonals between each two of them.
std::vector<Vec3> cutDirections(const std::array<Vec3, 3>& axes) {
    std::vector<Vec3> d(axes.begin(), axes.end());
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j) {
            d.push_back((axes[i] + axes[j]).normalized());
            d.push_back((axes[i] - axes[j]).normalized());
        }
    return d;
}

} // namespace

std::vector<std::vector<Vec3>> decompose(const TriMesh& mesh, const DecompositionSettings& s,
                                         const Stage& stage) {
    const bool closed = s.closed;
    Part whole;
    whole.pts = mesh.vertices;
    whole.tris.reserve(mesh.faces.size());
    for (const Face& f : mesh.faces)
        whole.tris.push_back({f[0], f[1], f[2]});
    const std::vector<Vec3> dirs = cutDirections(principalAxes(mesh));

    std::vector<Part> parts = components(std::move(whole), closed);
    tbb::parallel_for(std::size_t(0), parts.size(),
                      [&](std::size_t i) { evaluate(parts[i], closed); });
    stage.checkCancel();

    const int maxPieces = std::max(1, s.maxPieces);
    double firstExcess = -1;
    double reported = 0;
    while ((int)parts.size() < maxPieces) {
        stage.checkCancel();
        double excess = 0;
        for (const Part& p : parts)
            excess += p.excess;
        if (firstExcess < 0)
            firstExcess = excess;
        // Which part, and why: the largest excess volume while the total is over budget, else
        // the deepest concavity while it is over the limit.
        auto pick = [&](bool volume) {
            int best = -1;
            for (std::size_t i = 0; i < parts.size(); ++i) {
                const Part& p = parts[i];
                const double key = volume ? p.excess : p.depth;
                if (!p.splittable || !(volume ? key > 0 : key > s.depth))
                    continue;
                if (best < 0 || key > (volume ? parts[best].excess : parts[best].depth))
                    best = (int)i;
            }
            return best;
        };
        bool byVolume = closed && excess > s.volumeExcess;
        int worst = byVolume ? pick(true) : -1;
        if (worst < 0) {
            byVolume = false;
            worst = pick(false);
        }
        if (worst < 0)
            break;
        const Candidate cut = bestCut(parts[worst], dirs, closed, byVolume, stage);
        if (!std::isfinite(cut.cost)) {
            parts[worst].splittable = false;
            continue;
        }
        Part a, b;
        split(parts[worst], dirs[cut.axis], cut.offset, closed, a, b);
        std::vector<Part> next = components(a, closed);
        for (Part& q : components(b, closed))
            next.push_back(std::move(q));
        if ((int)(parts.size() - 1 + next.size()) > maxPieces) {
            // Too many disconnected bits for the budget: keep each half whole.
            next.clear();
            next.push_back(std::move(a));
            next.push_back(std::move(b));
        }
        tbb::parallel_for(std::size_t(0), next.size(),
                          [&](std::size_t i) { evaluate(next[i], closed); });
        parts.erase(parts.begin() + worst);
        parts.insert(parts.begin() + worst, std::make_move_iterator(next.begin()),
                     std::make_move_iterator(next.end()));
        // Progress: the larger of the share of the piece budget used and of the excess
        // volume removed (never going back).
        double f = double(parts.size()) / maxPieces;
        if (closed && firstExcess > s.volumeExcess) {
            double now = 0;
            for (const Part& p : parts)
                now += p.excess;
            f = std::max(f, (firstExcess - now) / (firstExcess - s.volumeExcess));
        }
        reported = std::max(reported, std::min(1.0, f));
        stage.report(reported);
    }

    std::vector<std::vector<Vec3>> out(parts.size());
    tbb::parallel_for(std::size_t(0), parts.size(),
                      [&](std::size_t i) { out[i] = convexHull(parts[i].pts).vertices; });
    out.erase(std::remove_if(out.begin(), out.end(),
                             [](const std::vector<Vec3>& v) { return v.size() < 4; }),
              out.end());
    stage.report(1.0);
    return out;
}

} // namespace gf::collision
