// Building blocks of the collision model (core/physics only): convex hulls, the convexity
// measures, decimation, the plane-split convex decomposition and the on-disk cache. Bullet and
// CGAL stay in the .cpp files; this header speaks our types.
#pragma once

#include "core/common/Task.h"
#include "core/mesh/Mesh.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gf::collision {

/// A slice [from, to] of the caller's progress range.
struct Stage {
    const TaskContext* task = nullptr;
    double from = 0, to = 1;
    void report(double fraction) const {
        task->progress(from + (to - from) * std::min(1.0, std::max(0.0, fraction)));
    }
    void checkCancel() const { task->checkCancel(); }
};

/// A convex hull: its vertices, triangles (outward, fan-triangulated faces) and face planes
/// n.x = d (unit outward n).
struct Hull {
    std::vector<Vec3> vertices;
    std::vector<Face> faces;
    std::vector<Vec3> normals;
    std::vector<double> offsets;
    double volume = 0;
};

/// Convex hull of a point set (Bullet's btConvexHullComputer). Empty when fewer than 4 points or
/// flat.
Hull convexHull(const std::vector<Vec3>& points);

/// Volume of a closed triangulated surface (vertices, faces), absolute value.
double closedVolume(const std::vector<Vec3>& vertices, const std::vector<Face>& faces);

/// The concavity of a surface against its hull, after HACD's measure: for each point (standing
/// for `areas[i]` of the surface), the distance from it along its outward normal to the hull's
/// boundary (0 on the hull); the result is the depth exceeded by at most `share` of the area
/// (0: the largest). With `bothWays` (surfaces of unknown orientation) the nearer of the two
/// directions counts.
double normalDepth(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                   const std::vector<double>& areas, const Hull& hull, double share,
                   bool bothWays = false);

/// How far a mesh's surface departs from its hull beyond scan noise: over `samples` points
/// spread evenly over the surface by area, the 99th percentile of the distance along the
/// surface normal to the hull's boundary, minus its median (noise lifts the whole hull off the
/// surface by a few sigma; a real concavity only part of it).
double surfaceConcavity(const TriMesh& mesh, const Hull& hull, std::size_t samples = 4096);

/// Close the holes of an almost closed mesh: each boundary loop (a connected set of edges used by
/// one face) whose bounding-box diagonal is at most `maxHole` gets a fan of triangles to its
/// centroid (oriented to cancel the boundary). True when the mesh is then closed; false (mesh
/// untouched) when it has non-manifold or inconsistently oriented edges or a larger hole.
bool closeSmallHoles(TriMesh& mesh, double maxHole);

/// Signed volume of a closed, outward-oriented surface (divergence theorem).
double signedVolume(const TriMesh& mesh);

/// Farthest-point subset of `v` with at most `k` points, starting from the point farthest from
/// the centroid (deterministic).
std::vector<Vec3> farthestPoints(const std::vector<Vec3>& v, std::size_t k);

/// Quadric-error edge collapses (Garland-Heckbert) down to at most `targetFaces` triangles
/// (fewer collapses when no valid one is left); meshes with that few are returned unchanged.
/// Polls `stage` (throws Cancelled).
TriMesh decimate(const TriMesh& mesh, int targetFaces, const Stage& stage);

struct DecompositionSettings {
    bool closed = true;      ///< volumes are defined (closed surface); else depth only
    int maxPieces = 32;      ///< hard bound on the number of pieces
    double volumeExcess = 0; ///< split while sum(hull volume - part volume) > this (m^3)
    double depth = 0;        ///< split while a part's normalDepth exceeds this (m)
};

/// Approximate convex decomposition of `mesh` by recursive plane cuts (docs/PHYSICS.md, "The
/// collision model"): the point sets of the pieces (each piece = their convex hull). Pure
/// function of its inputs, whatever the thread count. Polls `stage` (throws Cancelled).
std::vector<std::vector<Vec3>> decompose(const TriMesh& mesh, const DecompositionSettings& s,
                                         const Stage& stage);

/// One cached decomposition: the kind ("decomposition" or "hacd") and each piece's hull.
struct CachedModel {
    std::string kind;
    std::vector<std::vector<Vec3>> vertices;
    std::vector<std::vector<Face>> faces;
};

/// The cache folder: $GRASPFORGE_CACHE_DIR/collision, else $XDG_CACHE_HOME/graspforge/collision,
/// else $HOME/.cache/graspforge/collision; empty when none can be determined.
std::filesystem::path cacheFolder();
/// Hex SHA-256 of the mesh's vertices and faces (their exact bits).
std::string meshHash(const TriMesh& mesh);
/// Read an entry; nullopt when absent, unreadable, truncated, corrupt, of another format version
/// or of another key (never throws).
std::optional<CachedModel> loadCached(const std::filesystem::path& folder, const std::string& key);
/// Write an entry atomically; returns an empty string, or why it was not written (never throws).
std::string storeCached(const std::filesystem::path& folder, const std::string& key,
                        const CachedModel& model);
/// The file of an entry (for tests).
std::filesystem::path cacheFile(const std::filesystem::path& folder, const std::string& key);

} // namespace gf::collision
