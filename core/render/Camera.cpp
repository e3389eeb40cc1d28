#include "core/render/Camera.h"
#include "core/common/Rng.h"

#include <algorithm>
#include <cmath>

namespace gf {

CameraIntrinsics CameraIntrinsics::fromConfig(const Config::camera_t& c) {
    CameraIntrinsics k;
    k.width = c.width;
    k.height = c.height;
    k.fx = c.fx;
    k.fy = c.fy;
    // -1 (the default) means the image centre. Pixel (i, j) covers [i, i+1) x [j, j+1), so the
    // geometric centre of a W-pixel row is at W/2.
    k.cx = c.cx < 0 ? 0.5 * c.width : c.cx;
    k.cy = c.cy < 0 ? 0.5 * c.height : c.cy;
    k.near = c.near;
    k.far = c.far;
    return k;
}

Mat3 CameraIntrinsics::K() const {
    Mat3 k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
}

CameraPose lookAt(const Vec3& eye, const Vec3& target, double roll) {
    // OpenCV camera: z forward, x right, y down, right-handed (x cross y = z).
    Vec3 z = target - eye;
    const double n = z.norm();
    z = n > 0 ? Vec3(z / n) : Vec3(Vec3::UnitZ());
    // Image "down" should follow world down (-z): y ~ -up, hence x = y cross z = z cross up.
    // When looking (almost) straight up or down the world z axis gives no horizon; use +y.
    Vec3 up = Vec3::UnitZ();
    if (std::abs(z.dot(up)) > 0.999)
        up = Vec3::UnitY();
    const Vec3 x0 = z.cross(up).normalized();
    const Vec3 y0 = z.cross(x0); // unit since z and x0 are orthonormal
    // Roll: rotate the image axes about the optical axis by `roll`.
    const double c = std::cos(roll), s = std::sin(roll);
    const Vec3 x = c * x0 + s * y0;
    const Vec3 y = -s * x0 + c * y0;

    CameraPose pose;
    Mat3 R;
    R.col(0) = x;
    R.col(1) = y;
    R.col(2) = z;
    pose.T_world_camera = Isometry::Identity();
    pose.T_world_camera.linear() = R;
    pose.T_world_camera.translation() = eye;
    pose.target = target;
    return pose;
}

std::vector<CameraPose> sampleCameraPoses(const Vec3& center, const Config::render_t& cfg,
                                          std::uint64_t seed) {
    const int views = std::max(0, cfg.views);
    std::vector<CameraPose> poses;
    poses.reserve(std::size_t(views));
    const double rmin = std::min(cfg.radius_min, cfg.radius_max);
    const double rmax = std::max(cfg.radius_min, cfg.radius_max);
    const double zmin = std::sin(degToRad(std::clamp(cfg.min_elevation, -90.0, 90.0)));
    const double maxRoll = degToRad(std::abs(cfg.max_roll));
    for (int i = 0; i < views; ++i) {
        // One generator per view: adding views never changes the earlier ones.
        Rng rng(deriveSeed(seed, std::uint64_t(i)));
        // Archimedes: on the unit sphere, z = sin(elevation) uniform in [zmin, 1] together with a
        // uniform azimuth is area-uniform on the spherical cap/zone above min_elevation.
        const double zc = rng.uniform(zmin, 1.0);
        const double az = rng.uniform(0.0, 2.0 * kPi);
        const double rxy = std::sqrt(std::max(0.0, 1.0 - zc * zc));
        const Vec3 dir(rxy * std::cos(az), rxy * std::sin(az), zc);
        // Radius: uniform in the volume of the shell [rmin, rmax] (density ~ r^2, inverse CDF
        // r = cbrt(U(rmin^3, rmax^3))). Together with the area-uniform direction the camera
        // positions are uniform over the (restricted) shell.
        const double r = std::cbrt(rng.uniform(rmin * rmin * rmin, rmax * rmax * rmax));
        const Vec3 jitter(rng.normal(0.0, cfg.lookat_jitter), rng.normal(0.0, cfg.lookat_jitter),
                          rng.normal(0.0, cfg.lookat_jitter));
        const double roll = rng.uniform(-maxRoll, maxRoll);
        CameraPose pose = lookAt(center + r * dir, center + jitter, roll);
        pose.index = i;
        poses.push_back(pose);
    }
    return poses;
}

} // namespace gf
