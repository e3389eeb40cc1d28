// Depth images by Embree ray casting, one ray per pixel centre, TBB-parallel over rows: no
// display, no OpenGL (docs/DESIGN.md 3.5). Noise models for domain randomization.
#pragma once

#include "core/options/Config.h"
#include "core/render/Camera.h"

#include <cstdint>
#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace gf {

class RayScene;

/// std::allocator, except that a value-less construct() leaves a trivial T uninitialized: a
/// vector resized with it is not zero-filled first. The renderer writes every pixel of its
/// images anyway, on all threads, instead of paying for a serial fill before it.
template <class T> struct PixelAllocator : std::allocator<T> {
    template <class U> struct rebind { using other = PixelAllocator<U>; };
    PixelAllocator() = default;
    template <class U> PixelAllocator(const PixelAllocator<U>&) noexcept {}
    template <class U> void construct(U* p) noexcept { ::new (static_cast<void*>(p)) U; }
    template <class U, class... A> void construct(U* p, A&&... a) {
        ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
    }
};
template <class T> using PixelVector = std::vector<T, PixelAllocator<T>>;

struct DepthImage {
    int width = 0, height = 0;
    PixelVector<float> depth;        ///< z-depth in metres, row-major; 0 = no return
    PixelVector<float> cosIncidence; ///< |cos| between pixel ray and surface normal (0 = none)
    PixelVector<int> face;           ///< triangle hit per pixel, -1 = none

    float at(int u, int v) const {
        return depth[std::size_t(v) * std::size_t(width) + std::size_t(u)];
    }
};

class DepthRenderer {
public:
    explicit DepthRenderer(const RayScene& scene) : scene_(scene) {}
    /// Clean depth; returns within [near, far] only (0 elsewhere).
    DepthImage render(const CameraIntrinsics& K, const CameraPose& pose) const;

private:
    const RayScene& scene_;
};

/// Apply render.noise to a clean image (none: copy). Deterministic in `seed`, independent of
/// thread count. gaussian: additive N(0, sigma). kinect: depth-dependent axial noise
/// sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 (Nguyen et al. 2012), a random sub-pixel shift,
/// disparity quantization d = fx b / z in steps of disparity_step, dropout at grazing angles and
/// (with probability edge_dropout) on depth edges.
DepthImage applyNoise(const DepthImage& clean, const Config::render_t& cfg,
                      const CameraIntrinsics& K, std::uint64_t seed);

/// Organized point cloud H x W x 3 (camera frame, float32, row-major; zeros where no return).
std::vector<float> organizedPointCloud(const DepthImage& depth, const CameraIntrinsics& K);

} // namespace gf
