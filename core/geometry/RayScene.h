// All ray queries of the engine go through Embree (DESIGN.md 3.3, 3.5): depth images, jaw and
// cup collision rays, visibility. Queries are thread-safe once the scene is built; the Embree
// types stay in RayScene.cpp.
#pragma once

#include "core/mesh/Mesh.h"

#include <memory>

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
    explicit RayScene(const TriMesh& mesh);
    ~RayScene();
    RayScene(const RayScene&) = delete;
    RayScene& operator=(const RayScene&) = delete;

    /// First hit of the ray origin + t dir, t in [tnear, tfar]. dir need not be unit; t is in
    /// units of |dir| (pass unit directions to get metres).
    RayHit intersect(const Vec3& origin, const Vec3& dir, double tnear = 0,
                     double tfar = 1e30) const;
    /// True when anything is hit in [tnear, tfar] (faster than intersect).
    bool occluded(const Vec3& origin, const Vec3& dir, double tnear = 0, double tfar = 1e30) const;

    /// Batch of rays in single precision (origins and directions, n each), results into `t`
    /// (infinity for a miss), `face` (-1 for a miss) and, when non-null, `normal` (unit).
    /// Runs on the calling thread; callers parallelise over batches.
    void intersect16(const float* ox, const float* oy, const float* oz, const float* dx,
                     const float* dy, const float* dz, int n, float tnear, float tfar, float* t,
                     int* face, float* nx = nullptr, float* ny = nullptr,
                     float* nz = nullptr) const;

    const TriMesh& mesh() const { return mesh_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    const TriMesh& mesh_;
};

} // namespace gf
