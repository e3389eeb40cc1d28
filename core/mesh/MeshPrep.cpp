// The prepare stage (DESIGN.md 3.1): scale, clean, analyse, orient, mass properties and
// per-vertex differential quantities. Everything here is sequential and index-ordered, so the
// result is bit-identical whatever the thread count.
#include "core/common/Error.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/MeshInternal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace gf {
namespace {

/// Shell thickness used for the mass and inertia of open meshes, which enclose no volume:
/// they are treated as a uniform thin shell of this thickness (mass = density * area * t).
constexpr double kShellThickness = 1e-3; // m

/// Vertices closer than this fraction of the bbox diagonal are the same vertex.
constexpr double kWeldRelTol = 1e-9;
/// A face is degenerate when |cross(e1, e2)| (twice its area) is below this fraction of
/// diagonal^2: only exactly flat faces up to round-off, never legitimate slivers.
constexpr double kDegenerateRelArea = 1e-14;

struct Bbox {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
    void add(const Vec3& p) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    double diagonal() const { return lo.allFinite() && hi.allFinite() ? (hi - lo).norm() : 0.0; }
};

struct CellKey {
    std::int64_t x, y, z;
    bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
    std::size_t operator()(const CellKey& k) const {
        std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9E3779B97F4A7C15ull;
        h ^= static_cast<std::uint64_t>(k.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
        h ^= static_cast<std::uint64_t>(k.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
        return static_cast<std::size_t>(h);
    }
};
struct TriKey {
    int a, b, c;
    bool operator==(const TriKey& o) const { return a == o.a && b == o.b && c == o.c; }
};
struct TriHash {
    std::size_t operator()(const TriKey& k) const {
        std::uint64_t h = static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.a));
        h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.b);
        h = h * 0xC2B2AE3D27D4EB4Full ^ static_cast<std::uint32_t>(k.c);
        return static_cast<std::size_t>(h ^ (h >> 29));
    }
};

/// Maps every vertex to the first earlier vertex within `tol` (or itself). A hash grid with cells
/// much larger than tol: neighbouring cells are only searched when the point lies within tol of
/// a cell face, so the common case is a single lookup.
std::vector<int> weldMap(const std::vector<Vec3>& v, const Vec3& origin, double tol, int& merged) {
    const double h = 1024.0 * tol;
    std::unordered_map<CellKey, std::vector<int>, CellHash> grid;
    grid.reserve(v.size());
    std::vector<int> map(v.size());
    merged = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
        const Vec3 q = (v[i] - origin) / h;
        std::int64_t c[3];
        int lo[3], hi[3];
        for (int d = 0; d < 3; ++d) {
            const double fl = std::floor(q[d]);
            c[d] = static_cast<std::int64_t>(fl);
            const double frac = q[d] - fl;
            lo[d] = frac * h <= tol ? -1 : 0;
            hi[d] = (1.0 - frac) * h <= tol ? 1 : 0;
        }
        int best = -1;
        for (int dx = lo[0]; dx <= hi[0]; ++dx) {
            for (int dy = lo[1]; dy <= hi[1]; ++dy) {
                for (int dz = lo[2]; dz <= hi[2]; ++dz) {
                    auto it = grid.find(CellKey{c[0] + dx, c[1] + dy, c[2] + dz});
                    if (it == grid.end()) {
                        continue;
                    }
                    for (int r : it->second) {
                        if ((best < 0 || r < best) && (v[r] - v[i]).norm() <= tol) {
                            best = r;
                        }
                    }
                }
            }
        }
        if (best >= 0) {
            map[i] = best;
            ++merged;
        } else {
            map[i] = static_cast<int>(i);
            grid[CellKey{c[0], c[1], c[2]}].push_back(static_cast<int>(i));
        }
    }
    return map;
}

struct EdgeRec {
    std::uint64_t key; ///< (min vertex << 32) | max vertex
    int face;
    int local; ///< edge local index: from faces[face][local] to faces[face][(local+1)%3]
};

struct Topology {
    std::vector<EdgeRec> edges;          ///< sorted by key, then face
    std::vector<std::size_t> groupStart; ///< start of each undirected edge group (+ end)
    std::vector<int> component;          ///< per face
    int components = 0;
    int boundaryEdges = 0;
    int nonManifoldEdges = 0;
    std::vector<char> vertexOnBorder;  ///< vertex touches a boundary/non-manifold edge
    std::vector<char> componentClosed; ///< per component
};

int findRoot(std::vector<int>& parent, int x) {
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

Topology analyseTopology(const std::vector<Face>& faces, std::size_t nVertices) {
    Topology t;
    t.edges.reserve(faces.size() * 3);
    for (std::size_t f = 0; f < faces.size(); ++f) {
        for (int e = 0; e < 3; ++e) {
            const auto a = static_cast<std::uint32_t>(faces[f][e]);
            const auto b = static_cast<std::uint32_t>(faces[f][(e + 1) % 3]);
            const std::uint64_t key =
                (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
            t.edges.push_back({key, static_cast<int>(f), e});
        }
    }
    std::sort(t.edges.begin(), t.edges.end(), [](const EdgeRec& x, const EdgeRec& y) {
        return x.key != y.key     ? x.key < y.key
               : x.face != y.face ? x.face < y.face
                                  : x.local < y.local;
    });

    std::vector<int> parent(faces.size());
    std::iota(parent.begin(), parent.end(), 0);
    t.vertexOnBorder.assign(nVertices, 0);
    std::vector<char> faceOnBorder(faces.size(), 0);
    for (std::size_t i = 0; i < t.edges.size();) {
        std::size_t j = i + 1;
        while (j < t.edges.size() && t.edges[j].key == t.edges[i].key) {
            ++j;
        }
        t.groupStart.push_back(i);
        const std::size_t n = j - i;
        if (n == 1 || n > 2) {
            (n == 1 ? t.boundaryEdges : t.nonManifoldEdges) += 1;
            t.vertexOnBorder[static_cast<std::size_t>(t.edges[i].key >> 32)] = 1;
            t.vertexOnBorder[static_cast<std::size_t>(t.edges[i].key & 0xffffffffu)] = 1;
            for (std::size_t k = i; k < j; ++k) {
                faceOnBorder[t.edges[k].face] = 1;
            }
        }
        for (std::size_t k = i + 1; k < j; ++k) {
            const int ra = findRoot(parent, t.edges[i].face);
            const int rb = findRoot(parent, t.edges[k].face);
            if (ra != rb) {
                parent[std::max(ra, rb)] = std::min(ra, rb);
            }
        }
        i = j;
    }
    t.groupStart.push_back(t.edges.size());

    // Components numbered in order of their first face (deterministic).
    t.component.assign(faces.size(), -1);
    std::vector<int> rootLabel(faces.size(), -1);
    for (std::size_t f = 0; f < faces.size(); ++f) {
        const int r = findRoot(parent, static_cast<int>(f));
        if (rootLabel[r] < 0) {
            rootLabel[r] = t.components++;
        }
        t.component[f] = rootLabel[r];
    }
    t.componentClosed.assign(static_cast<std::size_t>(t.components), 1);
    for (std::size_t f = 0; f < faces.size(); ++f) {
        if (faceOnBorder[f]) {
            t.componentClosed[t.component[f]] = 0;
        }
    }
    return t;
}

/// Number of crossings of the ray p + t d (t > 0) with the given faces (Moller-Trumbore).
/// Used only for the nesting parity of closed shells.
int rayCrossings(const std::vector<Vec3>& v, const std::vector<Face>& faces,
                 const std::vector<int>& subset, const Vec3& p, const Vec3& d) {
    int hits = 0;
    for (int f : subset) {
        const Vec3& a = v[faces[f][0]];
        const Vec3 e1 = v[faces[f][1]] - a, e2 = v[faces[f][2]] - a;
        const Vec3 pv = d.cross(e2);
        const double det = e1.dot(pv);
        if (std::abs(det) < 1e-300) {
            continue;
        }
        const double inv = 1.0 / det;
        const Vec3 tv = p - a;
        const double u = tv.dot(pv) * inv;
        if (u < 0 || u > 1) {
            continue;
        }
        const Vec3 qv = tv.cross(e1);
        const double w = d.dot(qv) * inv;
        if (w < 0 || u + w > 1) {
            continue;
        }
        if (e2.dot(qv) * inv > 0) {
            ++hits;
        }
    }
    return hits;
}

/// Orientation pass. Makes every manifold patch consistently oriented (keeping the majority
/// orientation of its faces), then flips whole components so that closed shells enclose their
/// volume (outermost shells outward, cavities inward by nesting parity) and open components
/// face away from their own surface centroid (a heuristic: right for cups and boxes with a
/// missing face, arbitrary for flat sheets). Returns true when any face was flipped.
bool orientFaces(const std::vector<Vec3>& v, std::vector<Face>& faces, const Topology& t,
                 std::vector<std::string>& warnings, const std::string& name) {
    const std::size_t nf = faces.size();
    // Face adjacency across manifold edges, with "same winding" flags.
    std::vector<std::array<int, 3>> nb(nf, {-1, -1, -1});
    std::vector<std::array<char, 3>> sameDir(nf, {0, 0, 0});
    for (std::size_t g = 0; g + 1 < t.groupStart.size(); ++g) {
        const std::size_t i = t.groupStart[g], j = t.groupStart[g + 1];
        if (j - i != 2) {
            continue;
        }
        const EdgeRec& x = t.edges[i];
        const EdgeRec& y = t.edges[i + 1];
        // Consistent neighbours traverse the shared edge in opposite directions.
        const bool same = faces[x.face][x.local] == faces[y.face][y.local];
        nb[x.face][x.local] = y.face;
        nb[y.face][y.local] = x.face;
        sameDir[x.face][x.local] = same;
        sameDir[y.face][y.local] = same;
    }
    std::vector<char> flip(nf, 0), visited(nf, 0);
    std::vector<int> patch, queue;
    bool nonOrientable = false;
    for (std::size_t seed = 0; seed < nf; ++seed) {
        if (visited[seed]) {
            continue;
        }
        patch.clear();
        queue.assign(1, static_cast<int>(seed));
        visited[seed] = 1;
        bool conflict = false;
        for (std::size_t qi = 0; qi < queue.size(); ++qi) {
            const int f = queue[qi];
            patch.push_back(f);
            for (int e = 0; e < 3; ++e) {
                const int g = nb[f][e];
                if (g < 0) {
                    continue;
                }
                const char want = static_cast<char>(flip[f] ^ sameDir[f][e]);
                if (!visited[g]) {
                    visited[g] = 1;
                    flip[g] = want;
                    queue.push_back(g);
                } else if (flip[g] != want) {
                    conflict = true;
                }
            }
        }
        std::size_t flipped = 0;
        for (int f : patch) {
            flipped += flip[f];
        }
        if (conflict) {
            nonOrientable = true; // Moebius-like: no consistent orientation exists, keep input
            for (int f : patch) {
                flip[f] = 0;
            }
        } else if (2 * flipped > patch.size()) {
            for (int f : patch) {
                flip[f] ^= 1;
            }
        }
    }
    if (nonOrientable) {
        warnings.push_back(name + ": the surface is not orientable (Moebius-like patch); "
                                  "face orientation left as loaded");
    }
    for (std::size_t f = 0; f < nf; ++f) {
        if (flip[f]) {
            std::swap(faces[f][1], faces[f][2]);
        }
    }

    // Per component: the sign its signed volume should have.
    const int nc = t.components;
    std::vector<Vec3> centroid(nc, Vec3::Zero());
    std::vector<double> carea(nc, 0.0);
    std::vector<int> firstVertex(nc, -1);
    for (std::size_t f = 0; f < nf; ++f) {
        const int c = t.component[f];
        const Vec3& a = v[faces[f][0]];
        const double ar = 0.5 * (v[faces[f][1]] - a).cross(v[faces[f][2]] - a).norm();
        centroid[c] += ar * (a + v[faces[f][1]] + v[faces[f][2]]) / 3.0;
        carea[c] += ar;
        if (firstVertex[c] < 0) {
            firstVertex[c] = faces[f][0];
        }
    }
    // Nesting parity of closed shells (a cavity inside a shell must face inward). Quadratic in
    // the number of components, so only done for a moderate count.
    constexpr int kMaxNestingComponents = 32;
    // Three generic directions (no axis or diagonal ties); majority vote on the parity makes a
    // ray grazing an edge of the other shell harmless.
    const std::array<Vec3, 3> dirs = {Vec3(0.5773, 0.5871, 0.5671).normalized(),
                                      Vec3(-0.3122, 0.8127, -0.4919).normalized(),
                                      Vec3(0.7013, -0.2231, -0.6771).normalized()};
    std::vector<std::vector<int>> compFaces;
    if (nc > 1 && nc <= kMaxNestingComponents) {
        compFaces.resize(nc);
        for (std::size_t f = 0; f < nf; ++f) {
            compFaces[t.component[f]].push_back(static_cast<int>(f));
        }
    }
    for (int c = 0; c < nc; ++c) {
        if (carea[c] > 0) {
            centroid[c] /= carea[c];
        }
    }
    // Signed volume of every component about its own surface centroid (divergence theorem;
    // independent of the reference point for closed shells, and a fair "which side" measure
    // for open ones).
    std::vector<double> cvol(nc, 0.0);
    for (std::size_t f = 0; f < nf; ++f) {
        const int c = t.component[f];
        const Vec3 a = v[faces[f][0]] - centroid[c], b = v[faces[f][1]] - centroid[c],
                   d = v[faces[f][2]] - centroid[c];
        cvol[c] += a.dot(b.cross(d)) / 6.0;
    }
    // flipComp: 1 flip, 0 keep, -1 undecided (sheet-like open component).
    std::vector<int> flipComp(nc, 0);
    double flippedArea = 0, keptArea = 0;
    for (int c = 0; c < nc; ++c) {
        if (carea[c] <= 0) {
            continue;
        }
        int wantSign = 1;
        if (t.componentClosed[c] && nc > 1 && nc <= kMaxNestingComponents) {
            int depth = 0;
            for (int o = 0; o < nc; ++o) {
                if (o == c || !t.componentClosed[o]) {
                    continue;
                }
                int votes = 0;
                for (const Vec3& d : dirs) {
                    votes += rayCrossings(v, faces, compFaces[o], v[firstVertex[c]], d) % 2;
                }
                if (votes >= 2) {
                    ++depth;
                }
            }
            wantSign = depth % 2 == 0 ? 1 : -1;
        }
        const double vol = cvol[c];
        // Open components: the enclosed-volume sign is only meaningful when clear (a cup, a box
        // with a missing side); for sheet-like patches (|V| ~ 0 relative to A^1.5) it is noise.
        const bool decisive =
            t.componentClosed[c] || std::abs(vol) > 0.01 * std::pow(carea[c], 1.5);
        if (!decisive) {
            flipComp[c] = -1;
            continue;
        }
        flipComp[c] = vol * wantSign < 0 ? 1 : 0;
        (flipComp[c] ? flippedArea : keptArea) += carea[c];
    }
    // Undecided sheets follow the file's winding convention as seen on the decisive components
    // (e.g. an exporter that writes every face clockwise).
    const int sheetFlip = flippedArea > keptArea ? 1 : 0;
    for (std::size_t f = 0; f < nf; ++f) {
        const int c = t.component[f];
        if (flipComp[c] == 1 || (flipComp[c] == -1 && sheetFlip == 1)) {
            std::swap(faces[f][1], faces[f][2]);
            flip[f] ^= 1;
        }
    }
    bool any = false;
    for (std::size_t f = 0; f < nf; ++f) {
        any = any || flip[f];
    }
    return any;
}

/// Eberly, "Polyhedral Mass Properties (Revisited)" (2002), after Mirtich (1996): integrals of
/// 1, x, y, z, x^2, y^2, z^2, xy, yz, zx over the enclosed volume from a sum over faces (the
/// divergence theorem), i.e. over signed tetrahedra (ref, v0, v1, v2).
std::array<double, 10> volumeIntegrals(const std::vector<Vec3>& vin, const std::vector<Face>& faces,
                                       const Vec3& ref) {
    auto sub = [](double w0, double w1, double w2, double& f1, double& f2, double& f3, double& g0,
                  double& g1, double& g2) {
        const double t0 = w0 + w1;
        f1 = t0 + w2;
        const double t1 = w0 * w0;
        const double t2 = t1 + w1 * t0;
        f2 = t2 + w2 * f1;
        f3 = w0 * t1 + w1 * t2 + w2 * f2;
        g0 = f2 + w0 * (f1 + w0);
        g1 = f2 + w1 * (f1 + w1);
        g2 = f2 + w2 * (f1 + w2);
    };
    std::array<double, 10> in{};
    for (const Face& fc : faces) {
        const Vec3 p0 = vin[fc[0]] - ref, p1 = vin[fc[1]] - ref, p2 = vin[fc[2]] - ref;
        const Vec3 d = (p1 - p0).cross(p2 - p0);
        double f1x, f2x, f3x, g0x, g1x, g2x, f1y, f2y, f3y, g0y, g1y, g2y, f1z, f2z, f3z, g0z, g1z,
            g2z;
        sub(p0.x(), p1.x(), p2.x(), f1x, f2x, f3x, g0x, g1x, g2x);
        sub(p0.y(), p1.y(), p2.y(), f1y, f2y, f3y, g0y, g1y, g2y);
        sub(p0.z(), p1.z(), p2.z(), f1z, f2z, f3z, g0z, g1z, g2z);
        in[0] += d.x() * f1x;
        in[1] += d.x() * f2x;
        in[2] += d.y() * f2y;
        in[3] += d.z() * f2z;
        in[4] += d.x() * f3x;
        in[5] += d.y() * f3y;
        in[6] += d.z() * f3z;
        in[7] += d.x() * (p0.y() * g0x + p1.y() * g1x + p2.y() * g2x);
        in[8] += d.y() * (p0.z() * g0y + p1.z() * g1y + p2.z() * g2y);
        in[9] += d.z() * (p0.x() * g0z + p1.x() * g1z + p2.x() * g2z);
    }
    static constexpr double mult[10] = {1.0 / 6,  1.0 / 24, 1.0 / 24,  1.0 / 24,  1.0 / 60,
                                        1.0 / 60, 1.0 / 60, 1.0 / 120, 1.0 / 120, 1.0 / 120};
    for (int i = 0; i < 10; ++i) {
        in[i] *= mult[i];
    }
    return in;
}

MassProperties volumeMass(const std::vector<Vec3>& v, const std::vector<Face>& faces,
                          const Vec3& ref, double density) {
    std::array<double, 10> in = volumeIntegrals(v, faces, ref);
    if (in[0] < 0) {
        for (double& x : in) {
            x = -x; // inward-facing shell: same body, opposite sign
        }
    }
    const double vol = in[0];
    const Vec3 c(in[1] / vol, in[2] / vol, in[3] / vol); // relative to ref
    // Second moments about the centre of mass (parallel axis theorem), then the inertia tensor.
    const double sxx = in[4] - vol * c.x() * c.x();
    const double syy = in[5] - vol * c.y() * c.y();
    const double szz = in[6] - vol * c.z() * c.z();
    const double sxy = in[7] - vol * c.x() * c.y();
    const double syz = in[8] - vol * c.y() * c.z();
    const double szx = in[9] - vol * c.z() * c.x();
    MassProperties mp;
    mp.comMethod = "volume";
    mp.com = ref + c;
    mp.mass = density * vol;
    Mat3 I;
    I << syy + szz, -sxy, -szx, -sxy, sxx + szz, -syz, -szx, -syz, sxx + syy;
    mp.inertia = density * I;
    return mp;
}

/// Thin shell of thickness kShellThickness: per triangle, the integral of p p^T over its area
/// is A/12 (sum_i v_i v_i^T + s s^T), s = v0+v1+v2 (exact for linear triangles).
MassProperties surfaceMass(const std::vector<Vec3>& v, const std::vector<Face>& faces,
                           const Vec3& ref, double density) {
    double area = 0;
    Vec3 first = Vec3::Zero();
    Mat3 second = Mat3::Zero();
    for (const Face& fc : faces) {
        const Vec3 a = v[fc[0]] - ref, b = v[fc[1]] - ref, c = v[fc[2]] - ref;
        const double ar = 0.5 * (b - a).cross(c - a).norm();
        const Vec3 s = a + b + c;
        area += ar;
        first += ar * s / 3.0;
        second += ar / 12.0 *
                  (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
    MassProperties mp;
    mp.comMethod = "surface";
    if (area <= 0) {
        mp.com = ref;
        mp.mass = 0;
        mp.inertia = Mat3::Zero();
        return mp;
    }
    const Vec3 c = first / area;
    const double sigma = density * kShellThickness; // kg / m^2
    const Mat3 C = sigma * (second - area * c * c.transpose());
    mp.com = ref + c;
    mp.mass = sigma * area;
    mp.inertia = C.trace() * Mat3::Identity() - C;
    return mp;
}

/// Meyer, Desbrun, Schroeder, Barr, "Discrete Differential-Geometry Operators for Triangulated
/// 2-Manifolds" (2003): cotangent Laplace-Beltrami for the mean curvature normal, angle deficit
/// for the Gaussian curvature, both over the mixed Voronoi area. Vertices on boundary or
/// non-manifold edges have no closed one-ring; they get the average of their interior
/// neighbours (0 when they have none).
void curvature(const std::vector<Vec3>& v, const std::vector<Face>& faces,
               const std::vector<Vec3>& normals, const std::vector<char>& border,
               std::vector<double>& H, std::vector<double>& K) {
    const std::size_t nv = v.size();
    std::vector<Vec3> lap(nv, Vec3::Zero());
    std::vector<double> amix(nv, 0.0), angleSum(nv, 0.0);
    for (const Face& fc : faces) {
        const Vec3* p[3] = {&v[fc[0]], &v[fc[1]], &v[fc[2]]};
        const double area2 = (*p[1] - *p[0]).cross(*p[2] - *p[0]).norm();
        if (area2 <= 0) {
            continue;
        }
        double cot[3], ang[3];
        for (int i = 0; i < 3; ++i) {
            const Vec3 u = *p[(i + 1) % 3] - *p[i];
            const Vec3 w = *p[(i + 2) % 3] - *p[i];
            const double cr = u.cross(w).norm();
            const double dt = u.dot(w);
            cot[i] = dt / cr;
            ang[i] = std::atan2(cr, dt);
        }
        const double area = 0.5 * area2;
        const bool obtuse = ang[0] > kPi / 2 || ang[1] > kPi / 2 || ang[2] > kPi / 2;
        for (int i = 0; i < 3; ++i) {
            const int j = (i + 1) % 3, k = (i + 2) % 3;
            const int vi = fc[i];
            // Edge (i,j) is opposite k, edge (i,k) opposite j.
            lap[vi] += cot[k] * (*p[i] - *p[j]) + cot[j] * (*p[i] - *p[k]);
            angleSum[vi] += ang[i];
            if (!obtuse) {
                amix[vi] += ((*p[i] - *p[j]).squaredNorm() * cot[k] +
                             (*p[i] - *p[k]).squaredNorm() * cot[j]) /
                            8.0;
            } else {
                amix[vi] += ang[i] > kPi / 2 ? area / 2 : area / 4;
            }
        }
    }
    H.assign(nv, 0.0);
    K.assign(nv, 0.0);
    for (std::size_t i = 0; i < nv; ++i) {
        if (border[i] || amix[i] <= 0) {
            continue;
        }
        // lap / (2 A) = 2 H n (Meyer et al. eq. 8). On a convex surface the neighbours lie below
        // the tangent plane, so the sum of cot-weighted (x_i - x_j) points along the outward
        // normal: H > 0 for a sphere with outward faces (H = 1/r).
        const Vec3 kn = lap[i] / (2.0 * amix[i]);
        const double mag = 0.5 * kn.norm();
        H[i] = kn.dot(normals[i]) >= 0 ? mag : -mag;
        K[i] = (2.0 * kPi - angleSum[i]) / amix[i];
    }
    // Border vertices: average of interior neighbours (one pass, reading interior values only).
    std::vector<double> sumH(nv, 0.0), sumK(nv, 0.0);
    std::vector<int> cnt(nv, 0);
    for (const Face& fc : faces) {
        for (int i = 0; i < 3; ++i) {
            const int a = fc[i];
            if (!border[a]) {
                continue;
            }
            for (int j = 1; j < 3; ++j) {
                const int b = fc[(i + j) % 3];
                if (!border[b] && amix[b] > 0) {
                    sumH[a] += H[b];
                    sumK[a] += K[b];
                    ++cnt[a];
                }
            }
        }
    }
    for (std::size_t i = 0; i < nv; ++i) {
        if (border[i] && cnt[i] > 0) {
            H[i] = sumH[i] / cnt[i];
            K[i] = sumK[i] / cnt[i];
        }
    }
}

std::string fmt(const char* f, double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, x);
    return buf;
}

} // namespace

PreparedMesh prepareMesh(TriMesh raw, const PrepareOptions& opts, const std::string& name) {
    auto fail = [&](const std::string& what) { throw MeshError(name + ": " + what); };
    if (!std::isfinite(opts.scale) || opts.scale <= 0) {
        fail("mesh.scale must be a positive finite number, got " + fmt("%g", opts.scale));
    }
    if (!std::isfinite(opts.density) || opts.density <= 0) {
        fail("density must be a positive finite number (kg/m^3), got " + fmt("%g", opts.density));
    }
    if (raw.faces.empty() || raw.vertices.empty()) {
        fail("the mesh has no triangles");
    }
    const auto nv0 = static_cast<long long>(raw.vertices.size());
    for (std::size_t f = 0; f < raw.faces.size(); ++f) {
        for (int idx : raw.faces[f]) {
            if (idx < 0 || idx >= nv0) {
                fail("face " + std::to_string(f) + " references vertex " + std::to_string(idx) +
                     ", but the mesh has " + std::to_string(nv0) + " vertices");
            }
        }
    }
    std::size_t nonFinite = 0;
    for (const Vec3& p : raw.vertices) {
        nonFinite += p.allFinite() ? 0 : 1;
    }
    if (nonFinite > 0) {
        fail(std::to_string(nonFinite) + " of " + std::to_string(nv0) +
             " vertices have NaN or infinite coordinates");
    }

    PreparedMesh out;
    MeshReport& rep = out.report;

    // --- scale and weld -------------------------------------------------------------------
    Bbox box;
    for (Vec3& p : raw.vertices) {
        p *= opts.scale;
        box.add(p);
    }
    const double diag0 = box.diagonal();
    if (!(diag0 > 0) || !std::isfinite(diag0)) {
        fail("no usable triangles after cleaning (all vertices coincide)");
    }
    const double tol = kWeldRelTol * diag0;
    int merged = 0;
    const std::vector<int> weld = weldMap(raw.vertices, box.lo, tol, merged);
    rep.weldedVertices = merged;

    // --- degenerate and duplicate faces ---------------------------------------------------
    const double minCross = kDegenerateRelArea * diag0 * diag0;
    std::vector<Face> faces;
    faces.reserve(raw.faces.size());
    std::unordered_set<TriKey, TriHash> seen;
    seen.reserve(raw.faces.size() * 2);
    for (const Face& f0 : raw.faces) {
        const Face f{weld[f0[0]], weld[f0[1]], weld[f0[2]]};
        if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) {
            ++rep.removedDegenerate;
            continue;
        }
        const Vec3& a = raw.vertices[f[0]];
        const double cr = (raw.vertices[f[1]] - a).cross(raw.vertices[f[2]] - a).norm();
        if (!(cr > minCross)) {
            ++rep.removedDegenerate;
            continue;
        }
        std::array<int, 3> s{f[0], f[1], f[2]};
        std::sort(s.begin(), s.end());
        if (!seen.insert(TriKey{s[0], s[1], s[2]}).second) {
            ++rep.removedDuplicate; // same vertex set, whatever the winding
            continue;
        }
        faces.push_back(f);
    }
    if (faces.empty()) {
        fail("no usable triangles after cleaning");
    }
    // Drop unreferenced vertices, keeping the original order of the survivors.
    std::vector<int> newIndex(raw.vertices.size(), -1);
    for (const Face& f : faces) {
        for (int i : f) {
            newIndex[i] = 0;
        }
    }
    TriMesh& mesh = out.mesh;
    for (std::size_t i = 0; i < raw.vertices.size(); ++i) {
        if (newIndex[i] == 0) {
            newIndex[i] = static_cast<int>(mesh.vertices.size());
            mesh.vertices.push_back(raw.vertices[i]);
        }
    }
    for (Face& f : faces) {
        for (int& i : f) {
            i = newIndex[i];
        }
    }
    mesh.faces = std::move(faces);
    raw = TriMesh(); // release memory early

    // --- topology, orientation, self-intersections ----------------------------------------
    const Topology topo = analyseTopology(mesh.faces, mesh.vertices.size());
    rep.components = topo.components;
    rep.boundaryEdges = topo.boundaryEdges;
    rep.nonManifoldEdges = topo.nonManifoldEdges;
    rep.closed = topo.boundaryEdges == 0 && topo.nonManifoldEdges == 0;
    if (opts.orient) {
        rep.reoriented = orientFaces(mesh.vertices, mesh.faces, topo, rep.warnings, name);
    }
    rep.selfIntersections = detail::countSelfIntersections(mesh.vertices, mesh.faces);

    mesh.updateDerived();
    rep.triangles = static_cast<int>(mesh.faces.size());
    rep.vertices = static_cast<int>(mesh.vertices.size());
    Bbox fbox;
    for (const Vec3& p : mesh.vertices) {
        fbox.add(p);
    }
    rep.bboxMin = fbox.lo;
    rep.bboxMax = fbox.hi;
    rep.bboxDiagonal = fbox.diagonal();
    rep.surfaceArea = 0;
    for (double a : mesh.faceAreas) {
        rep.surfaceArea += a;
    }

    // --- mass properties ------------------------------------------------------------------
    const Vec3 ref = 0.5 * (fbox.lo + fbox.hi); // limits cancellation in the integrals
    const double diag = rep.bboxDiagonal;
    bool volumetric = false;
    if (rep.closed) {
        const double vol = volumeIntegrals(mesh.vertices, mesh.faces, ref)[0];
        rep.volume = std::abs(vol);
        if (vol < 0) {
            rep.warnings.push_back(name + ": the faces point inward (negative volume); "
                                          "enable orientation to fix them");
        }
        // A closed surface enclosing (almost) nothing, e.g. a flattened shell: its surface is
        // the better mass model.
        volumetric = rep.volume > 1e-9 * diag * diag * diag;
    }
    out.mass = volumetric ? volumeMass(mesh.vertices, mesh.faces, ref, opts.density)
                          : surfaceMass(mesh.vertices, mesh.faces, ref, opts.density);
    double maxDist = 0;
    for (const Vec3& p : mesh.vertices) {
        maxDist = std::max(maxDist, (p - out.mass.com).norm());
    }
    out.mass.characteristicLength = maxDist;

    // --- normals and curvature ------------------------------------------------------------
    out.vertexNormals.assign(mesh.vertices.size(), Vec3::Zero());
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
        const Vec3 w = mesh.faceNormals[f] * mesh.faceAreas[f]; // area weighted
        for (int i : mesh.faces[f]) {
            out.vertexNormals[i] += w;
        }
    }
    for (Vec3& n : out.vertexNormals) {
        const double len = n.norm();
        // Opposite faces can cancel exactly (e.g. a folded sheet); any unit vector is better
        // than a zero one for consumers that normalise.
        n = len > 0 ? Vec3(n / len) : Vec3::UnitZ();
    }
    curvature(mesh.vertices, mesh.faces, out.vertexNormals, topo.vertexOnBorder,
              out.vertexMeanCurvature, out.vertexGaussianCurvature);

    // --- warnings -------------------------------------------------------------------------
    if (diag > 2.0) {
        rep.warnings.push_back(name + ": bounding box diagonal " + fmt("%.1f", diag) +
                               " m; is the mesh in millimetres? set mesh.scale (e.g. 0.001)");
    } else if (diag < 0.005) {
        rep.warnings.push_back(name + ": bounding box diagonal " + fmt("%.3g", diag * 1000.0) +
                               " mm; is the mesh in the wrong units? set mesh.scale");
    }
    if (!rep.closed) {
        rep.warnings.push_back(name + ": the mesh is not closed (" +
                               std::to_string(rep.boundaryEdges) + " boundary, " +
                               std::to_string(rep.nonManifoldEdges) +
                               " non-manifold edges); centre of mass from the surface");
    } else if (!volumetric) {
        rep.warnings.push_back(name + ": the closed mesh encloses no volume; centre of mass "
                                      "from the surface");
    }
    if (rep.selfIntersections > 0) {
        rep.warnings.push_back(name + ": " + std::to_string(rep.selfIntersections) +
                               " pairs of self-intersecting faces");
    } else if (rep.selfIntersections < 0) {
        rep.warnings.push_back(name + ": the self-intersection test failed");
    }
    return out;
}

} // namespace gf
