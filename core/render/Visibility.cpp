#include "core/render/Visibility.h"
#include "core/geometry/RayScene.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <optional>

namespace gf {

ContactVisibility contactVisibility(const Vec3& pWorld, const RayScene& scene,
                                    const CameraIntrinsics& K, const CameraPose& pose,
                                    const DepthImage& depth, const Config::render_t& cfg) {
    ContactVisibility vis;
    const Vec3 pc = pose.T_world_camera.inverse(Eigen::Isometry) * pWorld;
    vis.inFront = pc.z() > K.near;

    // Pixel of the contact: (floor(u), floor(v)) of its continuous projection.
    int pu = -1, pv = -1;
    if (vis.inFront) {
        const Vec2 uv = K.project(pc);
        vis.inImage = uv.x() >= 0 && uv.x() < K.width && uv.y() >= 0 && uv.y() < K.height;
        if (vis.inImage) {
            pu = int(std::floor(uv.x()));
            pv = int(std::floor(uv.y()));
        }
    }

    // Ray from the camera centre toward the contact: the first surface hit must be the contact
    // itself (within visibility_tolerance), not something in front of it. A contact on the
    // surface always produces a hit near its distance; no hit at all means it is not on the
    // mesh as seen from here, which we treat as not visible.
    const Vec3 eye = pose.T_world_camera.translation();
    const Vec3 d = pWorld - eye;
    const double dist = d.norm();
    const double tol = cfg.visibility_tolerance;
    if (dist > 0) {
        const RayHit hit = scene.intersectSeen(eye, d / dist, 0.0, dist + tol);
        vis.rayHit = hit.hit && hit.t >= dist - tol;
    }

    // The exported depth image itself must show the contact: its own pixel has a return within
    // depth_tolerance of the contact's z. A silhouette contact whose pixel-centre ray misses the
    // object (background) is not visible.
    if (vis.inImage && pu < depth.width && pv < depth.height &&
        depth.depth.size() == std::size_t(depth.width) * std::size_t(depth.height)) {
        const double zPix = depth.at(pu, pv);
        vis.onDepth = zPix > 0 && std::abs(zPix - pc.z()) <= cfg.depth_tolerance;
    }
    return vis;
}

std::vector<ViewGrasp> labelView(const std::vector<GraspCandidate>& candidates,
                                 const RayScene& scene, const CameraIntrinsics& K,
                                 const CameraPose& pose, const DepthImage& depth,
                                 const Config::render_t& cfg) {
    const Isometry T_camera_world = pose.T_world_camera.inverse(Eigen::Isometry);
    const Mat3 R = T_camera_world.linear();
    const bool requireAll = cfg.visibility == "all";

    // Per-candidate slots (parallel, no shared state), then compacted in candidate order.
    std::vector<std::optional<ViewGrasp>> slots(candidates.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates.size()), [&](const auto& r) {
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
            const GraspCandidate& g = candidates[c];
            ViewGrasp vg;
            vg.candidate = g.id;
            vg.index = int(c);
            int visibleCount = 0;
            for (const Vec3& p : g.contacts) {
                const Vec3 pc = T_camera_world * p;
                vg.contacts.push_back(pc);
                vg.pixels.push_back(K.project(pc));
                const ContactVisibility v = contactVisibility(p, scene, K, pose, depth, cfg);
                visibleCount += v.visible() ? 1 : 0;
                vg.visibility.push_back(v);
            }
            const int n = int(g.contacts.size());
            const bool keep = n > 0 && (requireAll ? visibleCount == n : visibleCount >= 1);
            if (!keep)
                continue;
            for (const Vec3& nrm : g.normals)
                vg.normals.push_back(R * nrm);
            vg.axis = R * g.axis;
            vg.approach = R * g.approach;
            vg.center = T_camera_world * g.center;
            slots[c] = std::move(vg);
        }
    });
    std::vector<ViewGrasp> out;
    for (auto& s : slots)
        if (s)
            out.push_back(std::move(*s));
    return out;
}

} // namespace gf
