#include "core/geometry/RayScene.h"
#include "core/common/Error.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

namespace gf {
namespace {

// Embree reports errors through a callback (and an error code that only keeps the first one).
// The callback records the message for the thread that made the failing call; the caller turns
// it into an Error after the call (a C callback must not throw).
thread_local std::string tLastEmbreeError;

void onEmbreeError(void*, RTCError code, const char* message) {
    tLastEmbreeError = "Embree error " + std::to_string(int(code)) + ": " +
                       (message && *message ? message : "(no message)");
}

/// Throws Error when an Embree call on this thread reported an error since the last check.
void checkEmbree(RTCDevice device, const char* what) {
    const RTCError code = rtcGetDeviceError(device);
    if (code == RTC_ERROR_NONE && tLastEmbreeError.empty())
        return;
    std::string msg =
        tLastEmbreeError.empty() ? "Embree error " + std::to_string(int(code)) : tLastEmbreeError;
    tLastEmbreeError.clear();
    throw Error(std::string("cannot ") + what + " (" + msg + ")");
}

/// The one Embree device of the process (creating a device spins up its thread-local state and
/// is far more expensive than a scene), with the error callback. Released at exit.
class Device {
public:
    Device() : device_(rtcNewDevice(nullptr)) {
        if (!device_)
            throw Error("Embree: cannot create a device (error " +
                        std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
        rtcSetDeviceErrorFunction(device_, onEmbreeError, nullptr);
    }
    ~Device() { rtcReleaseDevice(device_); }
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;
    RTCDevice get() const { return device_; }

private:
    RTCDevice device_;
};

RTCDevice sharedDevice() {
    static const Device device;
    return device.get();
}

/// Owns one Embree handle (scene or geometry) and releases it, also when a constructor throws.
template <class Handle, void (*Release)(Handle)> class EmbreeRef {
public:
    explicit EmbreeRef(Handle h = nullptr) : h_(h) {}
    ~EmbreeRef() {
        if (h_)
            Release(h_);
    }
    EmbreeRef(const EmbreeRef&) = delete;
    EmbreeRef& operator=(const EmbreeRef&) = delete;
    Handle get() const { return h_; }

private:
    Handle h_;
};
using SceneRef = EmbreeRef<RTCScene, rtcReleaseScene>;
using GeometryRef = EmbreeRef<RTCGeometry, rtcReleaseGeometry>;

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
    explicit Impl(RTCScene s) : scene(s) {}
    SceneRef scene;
    std::size_t vertexCount = 0, faceCount = 0;
    std::once_flag boxOnce;
    std::unique_ptr<TriangleBoxIndex> boxes; ///< overlapsBox's, built on its first call
};

RayScene::RayScene(const TriMesh& mesh) {
    RTCDevice device = sharedDevice();
    const std::size_t nf = mesh.faces.size();
    // The hit normals: the mesh's face normals (its orientation), computed here when the mesh
    // has none yet.
    if (mesh.faceNormals.size() == nf) {
        faceNormals_ = mesh.faceNormals;
    } else {
        faceNormals_.resize(nf);
        for (std::size_t i = 0; i < nf; ++i) {
            const Face& fc = mesh.faces[i];
            const Vec3 n =
                (mesh.vertices[std::size_t(fc[1])] - mesh.vertices[std::size_t(fc[0])])
                    .cross(mesh.vertices[std::size_t(fc[2])] - mesh.vertices[std::size_t(fc[0])]);
            const double len = n.norm();
            faceNormals_[i] = len > 0 ? Vec3(n / len) : Vec3::Zero();
        }
    }
    faceNormalsF_.resize(nf);
    double largest = 0;
    for (std::size_t i = 0; i < nf; ++i) {
        const Vec3& n = faceNormals_[i];
        faceNormalsF_[i] = {float(n.x()), float(n.y()), float(n.z())};
        largest = std::max(largest, n.cwiseAbs().maxCoeff());
    }
    facingGuard_ = 1e-6 * largest;
    empty_ = mesh.vertices.empty();
    if (!empty_) {
        lo_ = mesh.bboxMin();
        hi_ = mesh.bboxMax();
    }
    impl_ = std::make_unique<Impl>(rtcNewScene(device));
    checkEmbree(device, "create the ray scene");
    // Medium (Embree's default) builds a 20k-triangle scene in a few ms; HIGH took ~45 ms here
    // for queries only a few percent faster, a bad trade for ~100k rays per object.
    rtcSetSceneBuildQuality(impl_->scene.get(), RTC_BUILD_QUALITY_MEDIUM);
    // Watertight triangle tests: a ray through an edge or vertex shared by several triangles
    // hits one of them. Without it a ray can slip through a shared edge and report the far side
    // of a closed mesh seen from outside (depth spikes of centimetres; tests/render/edges).
    rtcSetSceneFlags(impl_->scene.get(), RTC_SCENE_FLAG_ROBUST);
    const GeometryRef geom(rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE));
    checkEmbree(device, "create the ray scene's triangles");
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          mesh.vertices.size()));
    auto* f = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nf));
    checkEmbree(device, "allocate the ray scene's buffers");
    if (!v || !f)
        throw Error("cannot allocate the ray scene's buffers");
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k)
            v[3 * i + std::size_t(k)] = float(mesh.vertices[i][k]);
    for (std::size_t i = 0; i < nf; ++i)
        for (int k = 0; k < 3; ++k)
            f[3 * i + std::size_t(k)] = unsigned(mesh.faces[i][std::size_t(k)]);
    impl_->vertexCount = mesh.vertices.size();
    impl_->faceCount = nf;
    rtcCommitGeometry(geom.get());
    rtcAttachGeometry(impl_->scene.get(), geom.get());
    rtcCommitScene(impl_->scene.get());
    checkEmbree(device, "build the ray scene");
}

RayScene::~RayScene() = default;

RayHit RayScene::intersectSeen(const Vec3& origin, const Vec3& dir, double tnear,
                               double tfar) const {
    RayHit out = intersect(origin, dir, tnear, tfar);
    seenFromOutside(origin, dir, tnear, tfar, out);
    return out;
}

void RayScene::seenFromOutside(const Vec3& origin, const Vec3& dir, double tnear, double tfar,
                               RayHit& hit) const {
    if (hit.hit && hit.normal.dot(dir) > 0) // a back face first: maybe a leak
        resolveBackFace(origin, dir, tnear, tfar, hit);
}

// Embree's robust mode is watertight almost everywhere, but not exactly: about one in a few
// hundred rays aimed exactly at a shared edge or vertex of a closed mesh still slips through and
// reports the far side (tests/render/edges). Such a leak always shows as a back-facing first hit
// (the surface behind an outward surface faces away). So a back-facing hit is checked with two
// rays offset sideways by a few hundred float ulps: a real back face (an open mesh seen from its
// inside) is seen by them as a back face too and the hit is kept unchanged, while a leak is not
// repeated a hair's width away: the offset ray's nearer front-facing hit replaces it.
// Deterministic (the offsets depend on the ray only); costs two rays per back-facing hit only.
void RayScene::resolveBackFace(const Vec3& origin, const Vec3& dir, double tnear, double tfar,
                               RayHit& hit) const {
    const double len = dir.norm();
    if (!(len > 0))
        return;
    const Vec3 d = dir / len;
    const Vec3 u = anyPerpendicular(d);
    const Vec3 v = d.cross(u);
    const double scale = std::max(
        {origin.cwiseAbs().maxCoeff(), lo_.cwiseAbs().maxCoeff(), hi_.cwiseAbs().maxCoeff(), 1e-3});
    const double delta = 1e-5 * scale; // ~200 float ulps of the coordinates involved
    for (const Vec3& side : {Vec3(delta * u), Vec3(delta * v)}) {
        const RayHit h = intersect(origin + side, dir, tnear, tfar);
        if (h.hit && h.t < hit.t && h.normal.dot(d) <= 0)
            hit = h;
    }
}

RayHit RayScene::intersect(const Vec3& origin, const Vec3& dir, double tnear, double tfar) const {
    RTCRayHit rh;
    initRay(rh.ray, origin, dir, tnear, tfar);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1(impl_->scene.get(), &ctx, &rh);
    RayHit out;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return out;
    out.hit = true;
    out.t = rh.ray.tfar;
    out.face = int(rh.hit.primID);
    out.u = rh.hit.u;
    out.v = rh.hit.v;
    out.normal = faceNormals_[std::size_t(out.face)];
    return out;
}

bool RayScene::occluded(const Vec3& origin, const Vec3& dir, double tnear, double tfar) const {
    RTCRay r;
    initRay(r, origin, dir, tnear, tfar);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded1(impl_->scene.get(), &ctx, &r);
    return r.tfar < 0; // Embree sets tfar to -inf when occluded
}

bool RayScene::overlapsBox(const OrientedBox& b) const {
    std::call_once(impl_->boxOnce, [this] {
        RTCGeometry geom = rtcGetGeometry(impl_->scene.get(), 0);
        std::vector<Vec3> vertices;
        std::vector<Face> faces;
        if (geom) {
            const auto* v = static_cast<const float*>(
                rtcGetGeometryBufferData(geom, RTC_BUFFER_TYPE_VERTEX, 0));
            const auto* f = static_cast<const unsigned*>(
                rtcGetGeometryBufferData(geom, RTC_BUFFER_TYPE_INDEX, 0));
            vertices.resize(impl_->vertexCount);
            faces.resize(impl_->faceCount);
            for (std::size_t i = 0; i < vertices.size(); ++i)
                vertices[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
            for (std::size_t i = 0; i < faces.size(); ++i)
                faces[i] = {int(f[3 * i]), int(f[3 * i + 1]), int(f[3 * i + 2])};
        }
        impl_->boxes = std::make_unique<TriangleBoxIndex>(vertices, faces);
    });
    return impl_->boxes->overlaps(b);
}

void RayScene::intersect16(const float* ox, const float* oy, const float* oz, const float* dx,
                           const float* dy, const float* dz, int n, float tnear, float tfar,
                           float* t, int* face, float* nx, float* ny, float* nz) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    // One packet per 16 consecutive rays (the caller orders them: the depth renderer passes 4 x 4
    // pixel tiles, the most coherent packets for camera rays, docs/PERFORMANCE.md "Depth"); the
    // hits do not depend on how rays are grouped. Embree reads but never writes a ray's origin,
    // direction, tnear, time, mask, id and flags, so those that do not change are set once and
    // only what it writes (tfar and the hit) and what changes (origin, direction) per packet.
    constexpr int P = 16;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[P];
    for (int k = 0; k < P; ++k) {
        rh.ray.tnear[k] = tnear;
        rh.ray.time[k] = 0;
        rh.ray.mask[k] = 0xFFFFFFFFu;
        rh.ray.id[k] = unsigned(k);
        rh.ray.flags[k] = 0;
    }
    for (int base = 0; base < n; base += P) {
        const int m = std::min(P, n - base);
        for (int k = 0; k < P; ++k) {
            const int i = base + std::min(k, m - 1);
            valid[k] = k < m ? -1 : 0;
            rh.ray.org_x[k] = ox[i];
            rh.ray.org_y[k] = oy[i];
            rh.ray.org_z[k] = oz[i];
            rh.ray.dir_x[k] = dx[i];
            rh.ray.dir_y[k] = dy[i];
            rh.ray.dir_z[k] = dz[i];
            rh.ray.tfar[k] = tfar;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, impl_->scene.get(), &ctx, &rh);
        // The same test as seenFromOutside, written out so that the normal loads of the
        // lanes overlap (a call per lane would serialise them); only a back-facing first hit,
        // rare on closed meshes, pays for the out-of-line re-cast.
        for (int k = 0; k < m; ++k) {
            const int i = base + k;
            const unsigned prim = rh.hit.primID[k];
            if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
                t[i] = std::numeric_limits<float>::infinity();
                face[i] = -1;
                if (nx)
                    nx[i] = ny[i] = nz[i] = 0.f;
                continue;
            }
            // Back-facing is n . d > 0 with the double normal n (as Vec3::dot: ((x + y) + z)).
            // The float normal decides it whenever its dot is farther from 0 than the rounding
            // of n to float can move it; only inside that band is the double normal read.
            const std::array<float, 3>& nf = faceNormalsF_[prim];
            const double ddx = dx[i], ddy = dy[i], ddz = dz[i];
            const double approx = double(nf[0]) * ddx + double(nf[1]) * ddy + double(nf[2]) * ddz;
            const double band = facingGuard_ * (std::abs(ddx) + std::abs(ddy) + std::abs(ddz));
            bool backFacing = approx > band;
            if (!(std::abs(approx) > band)) {
                const Vec3& n = faceNormals_[prim];
                backFacing = n.x() * ddx + n.y() * ddy + n.z() * ddz > 0;
            }
            if (backFacing) {
                RayHit h;
                h.hit = true;
                h.t = rh.ray.tfar[k];
                h.face = int(prim);
                h.normal = faceNormals_[prim];
                resolveBackFace(Vec3(ox[i], oy[i], oz[i]), Vec3(dx[i], dy[i], dz[i]), tnear, tfar,
                                h);
                t[i] = float(h.t);
                face[i] = h.face;
                if (nx) {
                    nx[i] = float(h.normal.x());
                    ny[i] = float(h.normal.y());
                    nz[i] = float(h.normal.z());
                }
                continue;
            }
            t[i] = rh.ray.tfar[k];
            face[i] = int(prim);
            if (nx) {
                nx[i] = nf[0];
                ny[i] = nf[1];
                nz[i] = nf[2];
            }
        }
    }
}

} // namespace gf
