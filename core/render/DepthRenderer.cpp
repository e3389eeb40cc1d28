#include "core/render/DepthRenderer.h"
#include "core/geometry/RayScene.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

namespace gf {

namespace {

/// World-frame unit rays: for camera-frame rays c = (x[s], y[s], 1), the floats of
/// R * (c / |c|) and the camera-z component 1 / |c|. The same operations in the same order as
/// with Eigen (`R * (c / c.norm())`), written over plain arrays so that the square roots and
/// divisions vectorise; compiled for AVX-512 and AVX2 as well, picked at run time. Every lane
/// does the same IEEE operations (no contraction into fused multiply-adds: this file is
/// compiled with -ffp-contract=off), so the floats are the same whichever runs.
__attribute__((target_clones("avx512f", "avx2", "default"))) void
unitRays(const double* x, const double* y, std::size_t n, const std::array<double, 9>& R, float* dx,
         float* dy, float* dz, float* dzCam) {
    const double r00 = R[0], r01 = R[1], r02 = R[2], r10 = R[3], r11 = R[4], r12 = R[5], r20 = R[6],
                 r21 = R[7], r22 = R[8];
    for (std::size_t s = 0; s < n; ++s) {
        const double len = std::sqrt(x[s] * x[s] + y[s] * y[s] + 1.0 * 1.0);
        const double ux = x[s] / len, uy = y[s] / len, uz = 1.0 / len;
        dx[s] = float(r00 * ux + r01 * uy + r02 * uz);
        dy[s] = float(r10 * ux + r11 * uy + r12 * uz);
        dz[s] = float(r20 * ux + r21 * uy + r22 * uz);
        dzCam[s] = float(uz);
    }
}

} // namespace

DepthImage DepthRenderer::render(const CameraIntrinsics& K, const CameraPose& pose) const {
    DepthImage img;
    img.width = std::max(0, K.width);
    img.height = std::max(0, K.height);
    const std::size_t W = std::size_t(img.width), H = std::size_t(img.height);
    // Uninitialized (PixelAllocator): every pixel is written below, by the thread that owns its
    // row, rather than zero-filled on this thread first.
    img.depth.resize(W * H);
    img.cosIncidence.resize(W * H);
    img.face.resize(W * H);
    // Pixels [a, b) of row j see nothing.
    auto clear = [&](std::size_t j, std::size_t a, std::size_t b) {
        std::fill(img.depth.begin() + std::ptrdiff_t(j * W + a),
                  img.depth.begin() + std::ptrdiff_t(j * W + b), 0.f);
        std::fill(img.cosIncidence.begin() + std::ptrdiff_t(j * W + a),
                  img.cosIncidence.begin() + std::ptrdiff_t(j * W + b), 0.f);
        std::fill(img.face.begin() + std::ptrdiff_t(j * W + a),
                  img.face.begin() + std::ptrdiff_t(j * W + b), -1);
    };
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
        i0 = i1 = j0 = j1 = 0; // nothing to trace: every row is cleared
    const std::size_t span = i1 - i0;
    // The camera-frame ray of pixel (i, j) is ((i + 0.5 - cx) / fx, (j + 0.5 - cy) / fy, 1)
    // (CameraIntrinsics::backproject); its x depends on the column only.
    std::vector<double> camX(span);
    for (std::size_t i = i0; i < i1; ++i)
        camX[i - i0] = (double(i) + 0.5 - K.cx) / K.fx;
    const std::array<double, 9> Rm = {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1),
                                      R(1, 2), R(2, 0), R(2, 1), R(2, 2)};

    // Rows outside the traced rectangle see nothing.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, H), [&](const auto& rows) {
        for (std::size_t j = rows.begin(); j != rows.end(); ++j)
            if (j < j0 || j >= j1)
                clear(j, 0, W);
    });
    if (span == 0)
        return img;

    // The rectangle is traced in bands of 4 rows, each band as 4 x 4 pixel tiles, one tile per
    // packet of 16 rays (RayScene::intersect16): rays close together in both directions keep
    // a packet's traversal coherent, well ahead of 16 pixels of one row. The last band and the
    // last tile of a band may stick out of the rectangle: their extra lanes repeat the band's
    // last row or column and are not written back.
    constexpr std::size_t T = 4;
    const std::size_t tiles = (span + T - 1) / T, lanes = tiles * T * T;
    const std::size_t bands = (j1 - j0 + T - 1) / T;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, bands), [&](const auto& range) {
        // Per-chunk scratch for one band, two allocations: camera-frame x and y, origins, world
        // directions, camera-z components, hit distances and normals; faces.
        const auto dbl = std::make_unique_for_overwrite<double[]>(2 * lanes);
        double *cx = dbl.get(), *cy = dbl.get() + lanes;
        const auto flt = std::make_unique_for_overwrite<float[]>(11 * lanes);
        float* const b = flt.get();
        float *ox = b, *oy = b + lanes, *oz = b + 2 * lanes, *dx = b + 3 * lanes,
              *dy = b + 4 * lanes, *dz = b + 5 * lanes, *dzCam = b + 6 * lanes, *t = b + 7 * lanes,
              *nx = b + 8 * lanes, *ny = b + 9 * lanes, *nz = b + 10 * lanes;
        std::fill(ox, ox + lanes, float(eye.x()));
        std::fill(oy, oy + lanes, float(eye.y()));
        std::fill(oz, oz + lanes, float(eye.z()));
        const auto faces = std::make_unique_for_overwrite<int[]>(lanes);
        int* const face = faces.get();
        // Lane q of the band: tile q / 16, within it row (q / 4) % 4 and column q % 4.
        for (std::size_t q = 0; q < lanes; ++q)
            cx[q] = camX[std::min((q / (T * T)) * T + q % T, span - 1)];
        for (std::size_t band = range.begin(); band != range.end(); ++band) {
            const std::size_t top = j0 + band * T, rows = std::min(T, j1 - top);
            double y[T];
            for (std::size_t r = 0; r < T; ++r)
                y[r] = (double(top + std::min(r, rows - 1)) + 0.5 - K.cy) / K.fy;
            for (std::size_t q = 0; q < lanes; ++q)
                cy[q] = y[(q / T) % T];
            for (std::size_t r = 0; r < rows; ++r) {
                clear(top + r, 0, i0);
                clear(top + r, i1, W);
            }
            unitRays(cx, cy, lanes, Rm, dx, dy, dz, dzCam);
            scene_.intersect16(ox, oy, oz, dx, dy, dz, int(lanes), 0.f, tfar, t, face, nx, ny, nz);
            for (std::size_t q = 0; q < lanes; ++q) {
                const std::size_t col = (q / (T * T)) * T + q % T, r = (q / T) % T;
                if (col >= span || r >= rows)
                    continue; // a repeated lane
                const std::size_t k = (top + r) * W + i0 + col;
                // z-depth = distance along the unit ray x its camera-z component.
                const double z = double(t[q]) * double(dzCam[q]);
                // A surface nearer than `near` still blocks what is behind it (a real sensor
                // sees nothing there), so clip after the first hit rather than skip past it.
                if (face[q] < 0 || !(z >= K.near && z <= K.far)) {
                    img.depth[k] = 0.f;
                    img.cosIncidence[k] = 0.f;
                    img.face[k] = -1;
                    continue;
                }
                img.depth[k] = float(z);
                img.face[k] = face[q];
                img.cosIncidence[k] = std::abs(dx[q] * nx[q] + dy[q] * ny[q] + dz[q] * nz[q]);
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
