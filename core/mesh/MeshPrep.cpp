// The prepare stage (docs/DESIGN.md 3.1): scale, clean, analyse, orient, mass properties and
// per-vertex differential quantities. Everything here is sequential and index-ordered, so the
// result is bit-identical whatever the thread count.
#include "core/common/Error.h"
#include "core/mesh/Mesh.h"
#include "internal/MeshInternal.h"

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
using namespace detail;
namespace {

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
    const SelfIntersections sx = detail::countSelfIntersections(mesh.vertices, mesh.faces);
    rep.selfIntersections = sx.pairs;
    rep.selfIntersectionsSampled = sx.fraction < 1.0 ? sx.fraction : 0.0;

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
        if (rep.selfIntersectionsSampled > 0)
            rep.warnings.push_back(name + ": about " + std::to_string(rep.selfIntersections) +
                                   " pairs of self-intersecting faces (estimated from " +
                                   fmt("%.0f", 100.0 * rep.selfIntersectionsSampled) +
                                   " % of the faces)");
        else
            rep.warnings.push_back(name + ": " + std::to_string(rep.selfIntersections) +
                                   " pairs of self-intersecting faces");
    } else if (rep.selfIntersections < 0) {
        rep.warnings.push_back(name + ": the self-intersection test failed");
    }
    return out;
}

} // namespace gf
