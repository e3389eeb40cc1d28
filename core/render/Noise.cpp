// Depth noise models (docs/DESIGN.md 3.5, domain randomization). Every random value is a stateless
// hash of (stream seed, pixel index), so the result does not depend on how TBB splits the rows.
#include "core/common/Error.h"
#include "core/common/Rng.h"
#include "core/render/DepthRenderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace gf {
namespace {

// Counter-based randomness: deriveSeed is two SplitMix64 rounds of seed ^ f(index), a few ns.
inline std::uint64_t pixelHash(std::uint64_t seed, std::size_t index) {
    return deriveSeed(seed, std::uint64_t(index));
}
inline double hashUniform(std::uint64_t h) {
    return double(h >> 11) * 0x1.0p-53;
}
// Box-Muller from the two 32-bit halves of one hash (u1 in (0, 1), never 0).
inline double hashNormal(std::uint64_t h) {
    const double u1 = (double(h >> 32) + 0.5) * 0x1.0p-32;
    const double u2 = double(h & 0xFFFFFFFFull) * 0x1.0p-32;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

void drop(DepthImage& img, std::size_t k) {
    img.depth[k] = 0.f;
    img.cosIncidence[k] = 0.f;
    img.face[k] = -1;
}

void checkImage(const DepthImage& img) {
    const std::size_t n =
        std::size_t(std::max(0, img.width)) * std::size_t(std::max(0, img.height));
    if (img.depth.size() != n || img.cosIncidence.size() != n || img.face.size() != n)
        throw Error("applyNoise: depth image arrays do not match its size " +
                    std::to_string(img.width) + "x" + std::to_string(img.height));
}

template <class F> void forRows(int height, F&& f) {
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& r) {
        for (int j = r.begin(); j != r.end(); ++j)
            f(j);
    });
}

DepthImage gaussianNoise(const DepthImage& clean, const Config::render_t& cfg,
                         const CameraIntrinsics& K, std::uint64_t seed) {
    DepthImage out = clean;
    const std::uint64_t s = deriveSeed(seed, "noise.gaussian");
    const std::size_t W = std::size_t(out.width);
    forRows(out.height, [&](int j) {
        for (std::size_t i = 0; i < W; ++i) {
            const std::size_t k = std::size_t(j) * W + i;
            if (!(out.depth[k] > 0))
                continue;
            const double z = out.depth[k] + cfg.gaussian_sigma * hashNormal(pixelHash(s, k));
            // The sensor returns only within [near, far].
            if (z < K.near || z > K.far)
                drop(out, k);
            else
                out.depth[k] = float(z);
        }
    });
    return out;
}

DepthImage kinectNoise(const DepthImage& clean, const Config::render_t& cfg,
                       const CameraIntrinsics& K, std::uint64_t seed) {
    const auto& kc = cfg.kinect;
    const int W = clean.width, H = clean.height;
    const std::size_t N = std::size_t(W) * std::size_t(H);

    // (1) Global sub-pixel shift of the whole image (projector/camera misregistration), applied
    // as a nearest-pixel lookup at (u + dx, v + dy): edges stay sharp as on real sensors. The
    // nearest source of pixel i is floor(i + 0.5 + dx) = i + floor(0.5 + dx), an integer offset
    // common to all pixels, so the shifted image is read straight from the clean one (no copy).
    Rng shiftRng(deriveSeed(seed, "noise.kinect.shift"));
    const double sx = shiftRng.normal(0.0, kc.shift_sigma);
    const double sy = shiftRng.normal(0.0, kc.shift_sigma);
    const int ox = int(std::floor(0.5 + sx)), oy = int(std::floor(0.5 + sy));
    // Index into `clean` of the shifted image's pixel (i, j), or -1 when it comes from outside.
    auto source = [&](int i, int j) -> std::ptrdiff_t {
        const int si = i + ox, sj = j + oy;
        if (si < 0 || si >= W || sj < 0 || sj >= H)
            return -1;
        return std::ptrdiff_t(sj) * W + si;
    };
    auto shiftedDepth = [&](int i, int j) -> double {
        const std::ptrdiff_t k = source(i, j);
        return k < 0 ? 0.0 : double(clean.depth[std::size_t(k)]);
    };

    DepthImage out;
    out.width = W;
    out.height = H;
    out.depth.assign(N, 0.f);
    out.cosIncidence.assign(N, 0.f);
    out.face.assign(N, -1);
    const double cosGrazing = std::cos(degToRad(kc.grazing_angle));
    const double fb = K.fx * kc.baseline; // disparity (px) x depth (m)
    const std::uint64_t edgeSeed = deriveSeed(seed, "noise.kinect.edge");
    const std::uint64_t axialSeed = deriveSeed(seed, "noise.kinect.axial");
    forRows(H, [&](int j) {
        for (int i = 0; i < W; ++i) {
            const std::ptrdiff_t src = source(i, j);
            if (src < 0)
                continue;
            const double z0 = clean.depth[std::size_t(src)];
            if (!(z0 > 0))
                continue;
            const std::size_t k = std::size_t(j) * std::size_t(W) + std::size_t(i);
            // (2) Structured light fails when the surface is seen too obliquely.
            const float cosInc = clean.cosIncidence[std::size_t(src)];
            if (cosInc < cosGrazing)
                continue; // dropped: stays 0 / -1
            // (3) Depth edges (detected on the noise-free shifted image): a 4-neighbour inside
            // the image with no return or a depth jump larger than edge_threshold; such pixels
            // drop with probability edge_dropout.
            bool edge = false;
            const int ni[4] = {i - 1, i + 1, i, i};
            const int nj[4] = {j, j, j - 1, j + 1};
            for (int n = 0; n < 4 && !edge; ++n) {
                if (ni[n] < 0 || ni[n] >= W || nj[n] < 0 || nj[n] >= H)
                    continue;
                const double zn = shiftedDepth(ni[n], nj[n]);
                edge = !(zn > 0) || std::abs(zn - z0) > kc.edge_threshold;
            }
            if (edge && hashUniform(pixelHash(edgeSeed, k)) < kc.edge_dropout)
                continue;
            // (4) Axial noise, sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 m (Nguyen, Izadi, Lovell
            // 2012, Kinect v1).
            const double sigma = 0.0012 + 0.0019 * (z0 - 0.4) * (z0 - 0.4);
            double z = z0 + sigma * hashNormal(pixelHash(axialSeed, k));
            // (5) Disparity quantization: the sensor measures disparity d = fx b / z in steps of
            // disparity_step px, so depth takes values fx b / (n step).
            if (kc.disparity_step > 0 && z > 0) {
                const double d = fb / z;
                const double dq = std::round(d / kc.disparity_step) * kc.disparity_step;
                z = dq > 0 ? fb / dq : 0.0;
            }
            if (!(z > 0) || z < K.near || z > K.far)
                continue;
            out.depth[k] = float(z);
            out.cosIncidence[k] = cosInc;
            out.face[k] = clean.face[std::size_t(src)];
        }
    });
    return out;
}

} // namespace

DepthImage applyNoise(const DepthImage& clean, const Config::render_t& cfg,
                      const CameraIntrinsics& K, std::uint64_t seed) {
    checkImage(clean);
    if (cfg.noise == "none")
        return clean;
    if (cfg.noise == "gaussian")
        return gaussianNoise(clean, cfg, K, seed);
    if (cfg.noise == "kinect")
        return kinectNoise(clean, cfg, K, seed);
    throw ConfigError("render.noise: unknown noise model '" + cfg.noise +
                      "' (expected none, gaussian or kinect)");
}

} // namespace gf
