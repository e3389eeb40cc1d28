// Per-view grasp labels (docs/DESIGN.md 3.5): which contacts a camera sees, and the grasp
// transformed to the camera frame with its pixels.
#pragma once

#include "core/grasp/Candidate.h"
#include "core/options/Config.h"
#include "core/render/Camera.h"
#include "core/render/DepthRenderer.h"

#include <vector>

namespace gf {

class RayScene;

struct ContactVisibility {
    bool inFront = false; ///< z > near
    bool inImage = false; ///< projects inside the image
    bool rayHit = false;  ///< the camera ray first hits the mesh within visibility_tolerance
    bool onDepth = false; ///< the depth image has a return within depth_tolerance at its pixel
    bool visible() const { return inFront && inImage && rayHit && onDepth; }
};

struct ViewGrasp {
    CandidateId candidate = -1;   ///< GraspCandidate::id
    int index = -1;               ///< position of the candidate in the list labelView was given
    std::vector<Vec3> contacts;   ///< camera frame
    std::vector<Vec3> normals;    ///< camera frame
    Vec3 axis = Vec3::Zero();     ///< camera frame
    Vec3 approach = Vec3::Zero(); ///< camera frame
    Vec3 center = Vec3::Zero();   ///< camera frame
    std::vector<Vec2> pixels;     ///< continuous (u, v) of each contact
    std::vector<ContactVisibility> visibility;
};

ContactVisibility contactVisibility(const Vec3& pWorld, const RayScene& scene,
                                    const CameraIntrinsics& K, const CameraPose& pose,
                                    const DepthImage& depth, const Config::render_t& cfg);

/// Visible grasps of one view under render.visibility (any / all), in candidate order.
std::vector<ViewGrasp> labelView(const std::vector<GraspCandidate>& candidates,
                                 const RayScene& scene, const CameraIntrinsics& K,
                                 const CameraPose& pose, const DepthImage& depth,
                                 const Config::render_t& cfg);

} // namespace gf
