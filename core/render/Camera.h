// Pinhole cameras in the OpenCV convention (x right, y down, z forward) and randomized poses on
// a spherical shell around the object (docs/DESIGN.md 3.5).
#pragma once

#include "core/common/Types.h"
#include "core/options/Config.h"

#include <cstdint>
#include <vector>

namespace gf {

struct CameraIntrinsics {
    int width = 640, height = 480;
    double fx = 615, fy = 615, cx = 320, cy = 240;
    double near = 0.05, far = 3.0;

    /// cx/cy of -1 in the config mean the image centre (width/2, height/2).
    static CameraIntrinsics fromConfig(const Config::camera_t& c);
    Mat3 K() const;
    /// Continuous pixel coordinates (u, v) of a camera-frame point; pixel (i, j) covers
    /// [i, i+1) x [j, j+1), so its centre is (i + 0.5, j + 0.5) and floor(u) is its column.
    Vec2 project(const Vec3& pCamera) const {
        return {fx * pCamera.x() / pCamera.z() + cx, fy * pCamera.y() / pCamera.z() + cy};
    }
    /// Unit-z ray direction (camera frame, z = 1) through continuous pixel coordinates.
    Vec3 backproject(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy, 1.0}; }
};

struct CameraPose {
    int index = 0;
    Isometry T_world_camera = Isometry::Identity(); ///< camera frame -> world (object) frame
    Vec3 target = Vec3::Zero();                     ///< the look-at point
};

/// Camera whose optical axis (+z) points from `eye` to `target`, with `roll` (rad) about it.
CameraPose lookAt(const Vec3& eye, const Vec3& target, double roll);

/// `cfg.views` poses, area-uniform on the shell [radius_min, radius_max] around `center`,
/// elevation >= min_elevation, looking at center + jitter, random roll. Deterministic in `seed`.
std::vector<CameraPose> sampleCameraPoses(const Vec3& center, const Config::render_t& cfg,
                                          std::uint64_t seed);

} // namespace gf
