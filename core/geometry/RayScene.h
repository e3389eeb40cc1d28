// All ray queries of the engine go through Embree (docs/DESIGN.md 3.3, 3.5): depth images, jaw
// and cup collision rays, visibility. Queries are thread-safe once the scene is built; the Embree
// types stay in RayScene.cpp. A scene owns everything it answers from (Embree's copy of the
// triangles and its own copy of the face normals), so it never depends on the mesh it was built
// from staying alive.
#pragma once

#include "core/geometry/BoxQuery.h"
#include "core/mesh/Mesh.h"

#include <array>
#include <memory>
#include <vector>

namespace gf {

struct RayHit {
    bool hit = false;
    double t = 0;               ///< distance along the (unit) direction
    int face = -1;              ///< triangle index into the mesh
    Vec3 normal = Vec3::Zero(); ///< unit geometric normal of the face hit (mesh orientation)
    double u = 0, v = 0;        ///< barycentric coordinates within the face (Embree convention)
};

class RayScene {
public:
    /// Builds the scene; throws Error with Embree's message when Embree refuses (out of memory,
    /// invalid data). Nothing leaks when it throws.
    explicit RayScene(const TriMesh& mesh);
    ~RayScene();
    RayScene(const RayScene&) = delete;
    RayScene& operator=(const RayScene&) = delete;

    /// First hit of the ray origin + t dir, t in [tnear, tfar]. dir need not be unit; t is in
    /// units of |dir| (pass unit directions to get metres). Rays from inside (the grippers'
    /// through-object queries) use this one: their first hits face away by nature.
    RayHit intersect(const Vec3& origin, const Vec3& dir, double tnear = 0,
                     double tfar = 1e30) const;
    /// The first hit as a camera sees it from outside: like intersect, but a back-facing first
    /// hit is checked for a ray that slipped through a shared edge or vertex (resolveBackFace in
    /// the .cpp), so the far side of a closed mesh never shows through. intersect16 does the same.
    RayHit intersectSeen(const Vec3& origin, const Vec3& dir, double tnear = 0,
                         double tfar = 1e30) const;
    /// True when anything is hit in [tnear, tfar] (faster than intersect).
    bool occluded(const Vec3& origin, const Vec3& dir, double tnear = 0, double tfar = 1e30) const;

    /// True when a triangle of the mesh meets the closed box `b` (exact separating-axis test,
    /// core/geometry/BoxQuery.h): the grippers' body sweeps. A box wholly inside a closed mesh
    /// meets no triangle. The triangle index is built on the first call (thread-safe) from the
    /// scene's own single-precision triangles, so scenes never asked pay nothing.
    bool overlapsBox(const OrientedBox& b) const;
    /// Batch of rays in single precision (origins and directions, n each), results into `t`
    /// (infinity for a miss), `face` (-1 for a miss) and, when non-null, `normal` (unit).
    /// Traced as packets of 16 consecutive rays (so order them coherently: e.g. 4 x 4 pixel
    /// tiles); the results do not depend on the grouping. Runs on the calling thread; callers
    /// parallelise over batches.
    void intersect16(const float* ox, const float* oy, const float* oz, const float* dx,
                     const float* dy, const float* dz, int n, float tnear, float tfar, float* t,
                     int* face, float* nx = nullptr, float* ny = nullptr,
                     float* nz = nullptr) const;

    /// Bounding box of the mesh's vertices (as TriMesh::bboxMin/bboxMax); empty() when the mesh
    /// had no vertices.
    bool empty() const { return empty_; }
    const Vec3& boundsMin() const { return lo_; }
    const Vec3& boundsMax() const { return hi_; }

private:
    /// What a camera sees of `hit`, the first hit of the ray (origin, dir): a back-facing hit is
    /// re-cast (resolveBackFace), any other returned as it is. intersectSeen and intersect16 both
    /// end with it.
    void seenFromOutside(const Vec3& origin, const Vec3& dir, double tnear, double tfar,
                         RayHit& hit) const;
    void resolveBackFace(const Vec3& origin, const Vec3& dir, double tnear, double tfar,
                         RayHit& hit) const;
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::vector<Vec3> faceNormals_; ///< unit, per face (the hit normals)
    /// faceNormals_ rounded to float, 12 bytes a face instead of 24: what intersect16 reads per
    /// hit (its returned normals are these floats anyway), so that the random per-pixel lookups
    /// stay in cache; the exact double normal is read only when the float one cannot decide the
    /// facing (facingGuard_).
    std::vector<std::array<float, 3>> faceNormalsF_;
    /// Bound on |n_float . d - n . d| per unit of |d|_1: 2^-24 relative rounding per component
    /// of the largest normal, with a wide margin (1e-6 x its largest component).
    double facingGuard_ = 0;
    Vec3 lo_ = Vec3::Zero(), hi_ = Vec3::Zero();
    bool empty_ = true;
};

} // namespace gf
