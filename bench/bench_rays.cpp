// bench_rays: primary-ray throughput of Embree's APIs against the depth renderer, on the views
// the exporter renders (paper camera 640x480, 10 views of a scan fitted to 0.1 m).
//   build/bench/bench_rays [--reps N] [--threads T] [FILE ...]
// For each view, the pixels the renderer traces (the projection of the mesh's bounding box) are
// cast with rtcIntersect1, rtcIntersect4/8/16 (packets of neighbouring pixels of one row),
// rtcIntersect1M (a row at a time) and rtcIntersect8/16 over 4x2 and 4x4 pixel tiles, into the
// same robust MEDIUM-quality scene the renderer builds, and then rendered by
// DepthRenderer::render (4x4 tiles, plus the ray set-up in double, the back-face check and the
// writes of three whole images). The ways are timed round-robin; prints million rays per second
// (median of N rounds) per way and the renderer's share of the best row API and of the best of
// all. Never a pass/fail test: results go to docs/PERFORMANCE.md by hand.
#include "BenchUtil.h"
#include "core/mesh/Mesh.h"
#include "core/options/Options.h"
#include "core/pipeline/ObjectSession.h"
#include "core/render/DepthRenderer.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <malloc.h>
#include <memory>
#include <string>
#include <vector>

using namespace gf;
namespace fs = std::filesystem;
using gf::bench::median;
using gf::bench::seconds;

namespace {

/// The pixel rectangle DepthRenderer traces for `pose` (the projected bounding box, one pixel
/// wider), recomputed here because the renderer does not expose it.
struct Rect {
    int i0 = 0, i1 = 0, j0 = 0, j1 = 0;
    long long pixels() const { return (long long)(i1 - i0) * (j1 - j0); }
};

Rect tracedRect(const CameraIntrinsics& K, const CameraPose& pose, const Vec3& lo, const Vec3& hi) {
    const Isometry Tcw = pose.T_world_camera.inverse(Eigen::Isometry);
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    for (int c = 0; c < 8; ++c) {
        const Vec3 pc = Tcw * Vec3((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(),
                                   (c & 4) ? hi.z() : lo.z());
        if (pc.z() <= 1e-9)
            return {0, K.width, 0, K.height};
        const Vec2 uv = K.project(pc);
        umin = std::min(umin, uv.x());
        umax = std::max(umax, uv.x());
        vmin = std::min(vmin, uv.y());
        vmax = std::max(vmax, uv.y());
    }
    auto clampTo = [](double v, int n) { return int(std::clamp(v, 0.0, double(n))); };
    return {clampTo(std::floor(umin - 0.5) - 1.0, K.width),
            clampTo(std::ceil(umax - 0.5) + 2.0, K.width),
            clampTo(std::floor(vmin - 0.5) - 1.0, K.height),
            clampTo(std::ceil(vmax - 0.5) + 2.0, K.height)};
}

/// The renderer's scene settings (core/geometry/RayScene.cpp): robust, medium quality.
RTCScene buildScene(RTCDevice dev, const TriMesh& m) {
    RTCScene scene = rtcNewScene(dev);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.vertices.size()));
    auto* f = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.faces.size()));
    for (std::size_t i = 0; i < m.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k)
            v[3 * i + std::size_t(k)] = float(m.vertices[i][k]);
    for (std::size_t i = 0; i < m.faces.size(); ++i)
        for (int k = 0; k < 3; ++k)
            f[3 * i + std::size_t(k)] = unsigned(m.faces[i][std::size_t(k)]);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
    return scene;
}

/// One view's primary rays, unit directions in the world frame, row-major over the rectangle.
struct Rays {
    Rect r;
    Vec3 eye;
    std::vector<float> dx, dy, dz;
};

Rays primaryRays(const CameraIntrinsics& K, const CameraPose& pose, const Rect& r) {
    Rays out{r, pose.T_world_camera.translation(), {}, {}, {}};
    const Mat3 R = pose.T_world_camera.linear();
    for (int j = r.j0; j < r.j1; ++j)
        for (int i = r.i0; i < r.i1; ++i) {
            const Vec3 c = K.backproject(double(i) + 0.5, double(j) + 0.5);
            const Vec3 d = R * c.normalized();
            out.dx.push_back(float(d.x()));
            out.dy.push_back(float(d.y()));
            out.dz.push_back(float(d.z()));
        }
    return out;
}

void setRay(RTCRay& r, const Rays& rays, std::size_t k) {
    r.org_x = float(rays.eye.x());
    r.org_y = float(rays.eye.y());
    r.org_z = float(rays.eye.z());
    r.dir_x = rays.dx[k];
    r.dir_y = rays.dy[k];
    r.dir_z = rays.dz[k];
    r.tnear = 0.f;
    r.tfar = std::numeric_limits<float>::infinity();
    r.time = 0.f;
    r.mask = 0xFFFFFFFFu;
    r.id = unsigned(k);
    r.flags = 0;
}

/// Cast every ray of one view with rtcIntersect1, rows in parallel. Returns the number of hits
/// (kept so that the compiler cannot drop the work).
long long castSingle(RTCScene scene, const Rays& rays) {
    const int w = rays.r.i1 - rays.r.i0, h = rays.r.j1 - rays.r.j0;
    std::atomic<long long> hits{0};
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        long long local = 0;
        for (int j = rows.begin(); j != rows.end(); ++j)
            for (int i = 0; i < w; ++i) {
                RTCRayHit rh;
                setRay(rh.ray, rays, std::size_t(j) * std::size_t(w) + std::size_t(i));
                rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                rtcIntersect1(scene, &ctx, &rh);
                local += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
            }
        hits += local;
    });
    return hits.load();
}

/// Packets of N = TW x TH neighbouring pixels (tiles of TH rows of TW; TH = 1: N pixels of one
/// row), bands of TH rows in parallel. Returns the number of hits.
template <int TW, int TH> long long castTiles(RTCScene scene, const Rays& rays) {
    constexpr int N = TW * TH;
    using Packet =
        std::conditional_t<N == 4, RTCRayHit4, std::conditional_t<N == 8, RTCRayHit8, RTCRayHit16>>;
    const int w = rays.r.i1 - rays.r.i0, h = rays.r.j1 - rays.r.j0;
    std::atomic<long long> hits{0};
    tbb::parallel_for(
        tbb::blocked_range<int>(0, (h + TH - 1) / TH), [&](const tbb::blocked_range<int>& bands) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
            long long local = 0;
            for (int band = bands.begin(); band != bands.end(); ++band)
                for (int base = 0; base < w; base += TW) {
                    alignas(64) Packet p;
                    alignas(64) int valid[N];
                    for (int k = 0; k < N; ++k) {
                        const int ii = base + k % TW, jj = band * TH + k / TW;
                        valid[k] = ii < w && jj < h ? -1 : 0;
                        RTCRay r;
                        setRay(r, rays,
                               std::size_t(std::min(jj, h - 1)) * std::size_t(w) +
                                   std::size_t(std::min(ii, w - 1)));
                        p.ray.org_x[k] = r.org_x;
                        p.ray.org_y[k] = r.org_y;
                        p.ray.org_z[k] = r.org_z;
                        p.ray.dir_x[k] = r.dir_x;
                        p.ray.dir_y[k] = r.dir_y;
                        p.ray.dir_z[k] = r.dir_z;
                        p.ray.tnear[k] = r.tnear;
                        p.ray.tfar[k] = r.tfar;
                        p.ray.time[k] = 0.f;
                        p.ray.mask[k] = r.mask;
                        p.ray.id[k] = r.id;
                        p.ray.flags[k] = 0;
                        p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
                    }
                    if constexpr (N == 4)
                        rtcIntersect4(valid, scene, &ctx, &p);
                    else if constexpr (N == 8)
                        rtcIntersect8(valid, scene, &ctx, &p);
                    else
                        rtcIntersect16(valid, scene, &ctx, &p);
                    for (int k = 0; k < N; ++k)
                        local += valid[k] && p.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
                }
            hits += local;
        });
    return hits.load();
}

/// rtcIntersect1M: one stream call per row of the rectangle.
long long castStream(RTCScene scene, const Rays& rays) {
    const int w = rays.r.i1 - rays.r.i0, h = rays.r.j1 - rays.r.j0;
    std::atomic<long long> hits{0};
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        std::vector<RTCRayHit> rh(static_cast<std::size_t>(w));
        long long local = 0;
        for (int j = rows.begin(); j != rows.end(); ++j) {
            const std::size_t row = std::size_t(j) * std::size_t(w);
            for (int i = 0; i < w; ++i) {
                setRay(rh[std::size_t(i)].ray, rays, row + std::size_t(i));
                rh[std::size_t(i)].hit.geomID = RTC_INVALID_GEOMETRY_ID;
            }
            rtcIntersect1M(scene, &ctx, rh.data(), unsigned(w), sizeof(RTCRayHit));
            for (const auto& x : rh)
                local += x.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
        hits += local;
    });
    return hits.load();
}

} // namespace

int main(int argc, char** argv) {
    mallopt(M_MMAP_THRESHOLD, 64 << 20); // as graspforge's main(): see app/main.cpp
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
    int reps = 7, threads = 0;
    std::vector<fs::path> files;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--reps" && i + 1 < argc)
            reps = std::max(1, std::atoi(argv[++i]));
        else if (a == "--threads" && i + 1 < argc)
            threads = std::max(1, std::atoi(argv[++i]));
        else if (!a.empty() && a[0] != '-')
            files.push_back(a);
        else {
            std::cerr << "usage: bench_rays [--reps N] [--threads T] [FILE ...]\n";
            return 2;
        }
    }
    if (files.empty())
        for (const char* name : {"ChineseDragon-10kv.off", "bunny00.off"})
            if (const fs::path f = gf::bench::cgalMesh(name); !f.empty())
                files.push_back(f);
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0)
        limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      std::size_t(threads));
    RTCDevice dev = rtcNewDevice(nullptr);
    std::printf(
        "Embree %s, native packets: 4 %s, 8 %s, 16 %s; %d TBB threads; median of %d\n\n",
        RTC_VERSION_STRING,
        rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED) ? "yes" : "no",
        rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED) ? "yes" : "no",
        rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) ? "yes" : "no",
        int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)), reps);
    std::printf("%-20s %6s %7s | %6s %6s %6s %6s %6s %6s %6s | %8s %6s %6s\n", "object", "tris",
                "rays", "1", "4", "8", "16", "1M", "8t", "16t", "renderer", "/rows", "/best");
    Config cfg; // the paper settings
    cfg.mesh.fit_size = 0.1;
    const CameraIntrinsics K = CameraIntrinsics::fromConfig(cfg.camera);
    for (const fs::path& file : files) {
        ObjectSession s({file.stem().string(), file, ""});
        auto obj = s.prepared(cfg);
        const auto poses = s.cameraPoses(cfg);
        RTCScene scene = buildScene(dev, obj->mesh.mesh);
        const DepthRenderer renderer(*obj->scene);
        std::vector<Rays> views;
        long long rays = 0;
        for (const CameraPose& p : poses) {
            views.push_back(primaryRays(
                K, p, tracedRect(K, p, obj->scene->boundsMin(), obj->scene->boundsMax())));
            rays += views.back().r.pixels();
        }
        auto all = [&](auto cast) {
            return std::function<void()>([&, cast] {
                for (const Rays& v : views)
                    cast(scene, v);
            });
        };
        // The eight ways to cast the same rays, timed round-robin (one pass of each per round,
        // median over `reps` rounds) so that a change in the machine's load during the run
        // affects every column alike and the ratios stay meaningful.
        const std::vector<std::function<void()>> ways = {all(castSingle),
                                                         all(castTiles<4, 1>),
                                                         all(castTiles<8, 1>),
                                                         all(castTiles<16, 1>),
                                                         all(castStream),
                                                         all(castTiles<4, 2>),
                                                         all(castTiles<4, 4>),
                                                         [&] {
                                                             for (const CameraPose& p : poses)
                                                                 renderer.render(K, p);
                                                         }};
        std::vector<std::vector<double>> times(ways.size());
        for (const auto& w : ways)
            w(); // warm up (page faults, BVH in cache)
        for (int r = 0; r < reps; ++r)
            for (std::size_t w = 0; w < ways.size(); ++w)
                times[w].push_back(seconds(ways[w]));
        std::vector<double> mrays; // million rays per second, median of the rounds
        for (auto& t : times)
            mrays.push_back(double(rays) / median(t) / 1e6);
        const double rr = mrays.back();
        const double rowBest = *std::max_element(mrays.begin(), mrays.begin() + 5);
        const double best = *std::max_element(mrays.begin(), mrays.end() - 1);
        std::printf("%-20s %6d %7lld |", (file.stem().string()).c_str(), obj->mesh.report.triangles,
                    rays);
        for (std::size_t w = 0; w + 1 < mrays.size(); ++w)
            std::printf(" %6.2f", mrays[w]);
        std::printf(" | %8.2f %5.0f%% %5.0f%%\n", rr, 100.0 * rr / rowBest, 100.0 * rr / best);
        std::fflush(stdout);
        rtcReleaseScene(scene);
    }
    std::printf("\nmillion primary rays per second (the pixels inside each view's projected "
                "bounding box, 640x480 camera); 1-16: packets of pixels of one row, 1M: a row per "
                "stream call, 8t/16t: packets of 4x2/4x4 pixel tiles; renderer = "
                "DepthRenderer::render, whole images; /rows: its share of the best row API, "
                "/best: of the best of all\n");
    rtcReleaseDevice(dev);
    return 0;
}
