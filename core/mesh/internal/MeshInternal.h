// Private helpers of the mesh stage (not part of the public API; include only from core/mesh as
// "internal/MeshInternal.h"). prepareMesh() (MeshPrep.cpp) runs them in order: clean and weld,
// analyse the topology and orient (MeshTopology.cpp), self-intersections
// (MeshSelfIntersect.cpp), mass properties (MeshMass.cpp), curvature (MeshCurvature.cpp).
#pragma once

#include "core/common/Types.h"
#include "core/mesh/Mesh.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace gf::detail {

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

/// Edges grouped by vertex pair, connected components of faces, boundary and non-manifold edges,
/// and which components are closed.
Topology analyseTopology(const std::vector<Face>& faces, std::size_t nVertices);

/// Orientation pass. Makes every manifold patch consistently oriented (keeping the majority
/// orientation of its faces), then flips whole components so that closed shells enclose their
/// volume (outermost shells outward, cavities inward by nesting parity) and open components
/// face away from their own surface centroid (a heuristic: right for cups and boxes with a
/// missing face, arbitrary for flat sheets). Returns true when any face was flipped.
bool orientFaces(const std::vector<Vec3>& v, std::vector<Face>& faces, const Topology& t,
                 std::vector<std::string>& warnings, const std::string& name);

/// Integrals of 1, x, y, z, x^2, y^2, z^2, xy, yz, zx over the enclosed volume, about `ref`.
std::array<double, 10> volumeIntegrals(const std::vector<Vec3>& vin, const std::vector<Face>& faces,
                                       const Vec3& ref);
/// Mass properties of the solid a closed mesh encloses, at uniform density.
MassProperties volumeMass(const std::vector<Vec3>& v, const std::vector<Face>& faces,
                          const Vec3& ref, double density);
/// Mass properties of an open mesh as a thin shell, at uniform density.
MassProperties surfaceMass(const std::vector<Vec3>& v, const std::vector<Face>& faces,
                           const Vec3& ref, double density);

/// Mean (H, signed) and Gaussian (K) curvature per vertex; `border` marks vertices on boundary
/// or non-manifold edges.
void curvature(const std::vector<Vec3>& v, const std::vector<Face>& faces,
               const std::vector<Vec3>& normals, const std::vector<char>& border,
               std::vector<double>& H, std::vector<double>& K);

/// Meshes up to this many faces get the exact self-intersection count; larger ones an estimate
/// from the pairs of a fixed pseudo-random sample of grid cells holding about this many faces
/// (MeshSelfIntersect.cpp), so the test costs about what it costs on a mesh of this size
/// (docs/PERFORMANCE.md, "Prepare"). The sample depends on the mesh only: the same mesh gives
/// the same estimate on every run.
constexpr int kSelfIntersectionExactFaces = 10000;

struct SelfIntersections {
    int pairs = 0;       ///< pairs of intersecting faces, estimated when fraction < 1; -1: failed
    double fraction = 1; ///< fraction of the faces whose pairs were tested (1: exact count)
};

/// Pairs of faces that intersect other than along their shared vertices or edge (CGAL exact
/// predicates on a triangle soup, so non-manifold input is fine): exact up to
/// kSelfIntersectionExactFaces faces, estimated from a sample above. pairs is -1 when the test
/// could not be run (e.g. CGAL threw). Faces must reference valid vertices and be
/// non-degenerate after welding.
SelfIntersections countSelfIntersections(const std::vector<Vec3>& vertices,
                                         const std::vector<Face>& faces);

} // namespace gf::detail
