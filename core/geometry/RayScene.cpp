#include "core/geometry/RayScene.h"
#include "core/common/Error.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <mutex>

namespace gf {
namespace {

// One Embree device for the process: creating a device spins up its thread-local state and is
// far more expensive than a scene.
RTCDevice sharedDevice() {
    static RTCDevice device = [] {
        RTCDevice d = rtcNewDevice(nullptr);
        if (!d)
            throw Error("Embree: cannot create a device (error " +
                        std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
        return d;
    }();
    return device;
}

void initRay(RTCRay& r, const Vec3& o, const Vec3& d, double tnear, double tfar) {
    r.org_x = float(o.x());
    r.org_y = float(o.y());
    r.org_z = float(o.z());
    r.dir_x = float(d.x());
    r.dir_y = float(d.y());
    r.dir_z = float(d.z());
    r.tnear = float(tnear);
    r.tfar = float(std::min(tfar, double(std::numeric_limits<float>::max())));
    r.time = 0;
    r.mask = 0xFFFFFFFFu; // Debian's Embree has ray masks on: mask 0 hits nothing
    r.id = 0;
    r.flags = 0;
}

} // namespace

struct RayScene::Impl {
    RTCScene scene = nullptr;
};

RayScene::RayScene(const TriMesh& mesh) : impl_(std::make_unique<Impl>()), mesh_(mesh) {
    RTCDevice device = sharedDevice();
    impl_->scene = rtcNewScene(device);
    // Medium (Embree's default) builds a 20k-triangle scene in a few ms; HIGH took ~45 ms here
    // for queries only a few percent faster, a bad trade for ~100k rays per object.
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          mesh.vertices.size()));
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k)
            v[3 * i + std::size_t(k)] = float(mesh.vertices[i][k]);
    auto* f = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.faces.size()));
    for (std::size_t i = 0; i < mesh.faces.size(); ++i)
        for (int k = 0; k < 3; ++k)
            f[3 * i + std::size_t(k)] = unsigned(mesh.faces[i][std::size_t(k)]);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(impl_->scene);
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE)
        throw Error("Embree: cannot build the ray scene");
}

RayScene::~RayScene() {
    if (impl_->scene)
        rtcReleaseScene(impl_->scene);
}

RayHit RayScene::intersect(const Vec3& origin, const Vec3& dir, double tnear, double tfar) const {
    RTCRayHit rh;
    initRay(rh.ray, origin, dir, tnear, tfar);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1(impl_->scene, &ctx, &rh);
    RayHit out;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return out;
    out.hit = true;
    out.t = rh.ray.tfar;
    out.face = int(rh.hit.primID);
    out.u = rh.hit.u;
    out.v = rh.hit.v;
    out.normal = mesh_.faceNormals.empty()
                     ? Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized()
                     : mesh_.faceNormals[std::size_t(out.face)];
    return out;
}

bool RayScene::occluded(const Vec3& origin, const Vec3& dir, double tnear, double tfar) const {
    RTCRay r;
    initRay(r, origin, dir, tnear, tfar);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded1(impl_->scene, &ctx, &r);
    return r.tfar < 0; // Embree sets tfar to -inf when occluded
}

void RayScene::intersect16(const float* ox, const float* oy, const float* oz, const float* dx,
                           const float* dy, const float* dz, int n, float tnear, float tfar,
                           float* t, int* face, float* nx, float* ny, float* nz) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (int base = 0; base < n; base += 16) {
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        const int m = std::min(16, n - base);
        for (int k = 0; k < 16; ++k) {
            const int i = base + std::min(k, m - 1);
            valid[k] = k < m ? -1 : 0;
            rh.ray.org_x[k] = ox[i];
            rh.ray.org_y[k] = oy[i];
            rh.ray.org_z[k] = oz[i];
            rh.ray.dir_x[k] = dx[i];
            rh.ray.dir_y[k] = dy[i];
            rh.ray.dir_z[k] = dz[i];
            rh.ray.tnear[k] = tnear;
            rh.ray.tfar[k] = tfar;
            rh.ray.time[k] = 0;
            rh.ray.mask[k] = 0xFFFFFFFFu;
            rh.ray.id[k] = unsigned(k);
            rh.ray.flags[k] = 0;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, impl_->scene, &ctx, &rh);
        for (int k = 0; k < m; ++k) {
            const int i = base + k;
            const bool hit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
            t[i] = hit ? rh.ray.tfar[k] : std::numeric_limits<float>::infinity();
            face[i] = hit ? int(rh.hit.primID[k]) : -1;
            if (nx && hit) {
                const Vec3& fn = mesh_.faceNormals[std::size_t(face[i])];
                nx[i] = float(fn.x());
                ny[i] = float(fn.y());
                nz[i] = float(fn.z());
            } else if (nx) {
                nx[i] = ny[i] = nz[i] = 0.f;
            }
        }
    }
}

} // namespace gf
