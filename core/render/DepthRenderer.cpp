#include "core/render/DepthRenderer.h"
#include "core/geometry/RayScene.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gf {

DepthImage DepthRenderer::render(const CameraIntrinsics& K, const CameraPose& pose) const {
    DepthImage img;
    img.width = std::max(0, K.width);
    img.height = std::max(0, K.height);
    const std::size_t W = std::size_t(img.width), H = std::size_t(img.height);
    img.depth.assign(W * H, 0.f);
    img.cosIncidence.assign(W * H, 0.f);
    img.face.assign(W * H, -1);
    if (W == 0 || H == 0)
        return img;

    const Mat3 R = pose.T_world_camera.linear();
    const Vec3 eye = pose.T_world_camera.translation();
    // The farthest z-depth we return is `far`; along a ray of camera-z component dz (unit
    // direction) that is t = far / dz. The image corners have the smallest dz, so this bound
    // is safe for every pixel and lets Embree cull the rest of the scene.
    double maxLen = 1.0;
    for (double u : {0.0, double(img.width)})
        for (double v : {0.0, double(img.height)})
            maxLen = std::max(maxLen, K.backproject(u, v).norm());
    const float tfar =
        float(std::min(K.far * maxLen * 1.001 + 1e-6, double(std::numeric_limits<float>::max())));

    // Only pixels inside the projection of the mesh's bounding box can see the mesh: when the
    // whole box is in front of the camera, its projection lies in the 2D bounding rectangle of
    // its 8 projected corners (a convex set projects into the hull of its projected corners).
    // Objects usually cover a small part of the image, so this skips most rays. Expanded by a
    // pixel to stay conservative under float rounding.
    std::size_t i0 = 0, i1 = W, j0 = 0, j1 = H; // half-open pixel ranges to trace
    if (!scene_.empty()) {
        const Vec3& lo = scene_.boundsMin();
        const Vec3& hi = scene_.boundsMax();
        const Isometry T_camera_world = pose.T_world_camera.inverse(Eigen::Isometry);
        bool allInFront = true;
        double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
        for (int c = 0; c < 8; ++c) {
            const Vec3 pw((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(),
                          (c & 4) ? hi.z() : lo.z());
            const Vec3 pc = T_camera_world * pw;
            if (pc.z() <= 1e-9) {
                allInFront = false;
                break;
            }
            const Vec2 uv = K.project(pc);
            umin = std::min(umin, uv.x());
            umax = std::max(umax, uv.x());
            vmin = std::min(vmin, uv.y());
            vmax = std::max(vmax, uv.y());
        }
        if (allInFront) {
            // Pixel i's centre i + 0.5 lies in [umin, umax] for i in [umin - 0.5, umax - 0.5].
            auto clampRange = [](double a, double b, std::size_t n, std::size_t& r0,
                                 std::size_t& r1) {
                const double lo0 = std::floor(a - 0.5) - 1.0, hi0 = std::ceil(b - 0.5) + 2.0;
                r0 = std::size_t(std::clamp(lo0, 0.0, double(n)));
                r1 = std::size_t(std::clamp(hi0, 0.0, double(n)));
            };
            clampRange(umin, umax, W, i0, i1);
            clampRange(vmin, vmax, H, j0, j1);
        }
    }
    if (i0 >= i1 || j0 >= j1)
        return img;
    const std::size_t span = i1 - i0;

    tbb::parallel_for(tbb::blocked_range<std::size_t>(j0, j1), [&](const auto& rows) {
        // Per-chunk scratch: origins, directions (world), results for one row segment.
        std::vector<float> ox(span, float(eye.x())), oy(span, float(eye.y())),
            oz(span, float(eye.z()));
        std::vector<float> dx(span), dy(span), dz(span), dzCam(span), t(span), nx(span), ny(span),
            nz(span);
        std::vector<int> face(span); // scratch index s = column - i0
        for (std::size_t j = rows.begin(); j != rows.end(); ++j) {
            for (std::size_t i = i0; i < i1; ++i) {
                // Pixel centre (i + 0.5, j + 0.5); unit ray in the camera frame, then world.
                const Vec3 c = K.backproject(double(i) + 0.5, double(j) + 0.5);
                const double len = c.norm();
                const Vec3 d = R * (c / len);
                dx[i - i0] = float(d.x());
                dy[i - i0] = float(d.y());
                dz[i - i0] = float(d.z());
                dzCam[i - i0] = float(1.0 / len); // camera-z component of the unit direction
            }
            // Rows are coherent: packets of 16 neighbouring pixels (intersect16 splits).
            scene_.intersect16(ox.data(), oy.data(), oz.data(), dx.data(), dy.data(), dz.data(),
                               int(span), 0.f, tfar, t.data(), face.data(), nx.data(), ny.data(),
                               nz.data());
            const std::size_t row = j * W;
            for (std::size_t i = i0; i < i1; ++i) {
                const std::size_t s = i - i0;
                if (face[s] < 0)
                    continue;
                // z-depth = distance along the unit ray x its camera-z component.
                const double z = double(t[s]) * double(dzCam[s]);
                // A surface nearer than `near` still blocks what is behind it (a real sensor
                // sees nothing there), so clip after the first hit rather than skip past it.
                if (!(z >= K.near && z <= K.far))
                    continue;
                img.depth[row + i] = float(z);
                img.face[row + i] = face[s];
                img.cosIncidence[row + i] = std::abs(dx[s] * nx[s] + dy[s] * ny[s] + dz[s] * nz[s]);
            }
        }
    });
    return img;
}

std::vector<float> organizedPointCloud(const DepthImage& depth, const CameraIntrinsics& K) {
    const std::size_t W = std::size_t(std::max(0, depth.width));
    const std::size_t H = std::size_t(std::max(0, depth.height));
    std::vector<float> pts(W * H * 3, 0.f);
    if (depth.depth.size() < W * H)
        return pts;
    for (std::size_t j = 0; j < H; ++j)
        for (std::size_t i = 0; i < W; ++i) {
            const double z = depth.depth[j * W + i];
            if (!(z > 0))
                continue;
            // Back-project the pixel centre: X = (u + 0.5 - cx) z / fx, Y likewise.
            float* p = &pts[3 * (j * W + i)];
            p[0] = float((double(i) + 0.5 - K.cx) * z / K.fx);
            p[1] = float((double(j) + 0.5 - K.cy) * z / K.fy);
            p[2] = float(z);
        }
    return pts;
}

} // namespace gf
