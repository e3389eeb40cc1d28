// Cameras, depth rendering and noise models (docs/DESIGN.md 3.5) against analytic answers:
// ray-plane and ray-sphere intersections, brute-force ray-triangle intersections, disparity grids.
#include "core/common/Error.h"
#include "core/common/Rng.h"
#include "core/geometry/RayScene.h"
#include "core/mesh/Primitives.h"
#include "core/render/Camera.h"
#include "core/render/DepthRenderer.h"

// TBB before Qt: Qt's emit macro breaks tbb/profiling.h.
#include <tbb/task_arena.h>

#include <QtTest/QtTest>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

using namespace gf;

namespace {

CameraIntrinsics defaultIntrinsics() {
    return CameraIntrinsics::fromConfig(Config{}.camera);
}

/// World direction (not normalised, camera z = 1) of the ray through continuous pixel (u, v).
Vec3 worldRay(const CameraIntrinsics& K, const CameraPose& pose, double u, double v) {
    return pose.T_world_camera.linear() * K.backproject(u, v);
}

/// Möller-Trumbore in double; returns the ray parameter t (in units of |d|) of the nearest hit.
std::optional<double> bruteForceHit(const TriMesh& m, const Vec3& o, const Vec3& d) {
    std::optional<double> best;
    for (const Face& f : m.faces) {
        const Vec3& a = m.vertices[std::size_t(f[0])];
        const Vec3 e1 = m.vertices[std::size_t(f[1])] - a, e2 = m.vertices[std::size_t(f[2])] - a;
        const Vec3 p = d.cross(e2);
        const double det = e1.dot(p);
        if (std::abs(det) < 1e-18)
            continue;
        const double inv = 1.0 / det;
        const Vec3 s = o - a;
        const double u = s.dot(p) * inv;
        if (u < 0 || u > 1)
            continue;
        const Vec3 q = s.cross(e1);
        const double v = d.dot(q) * inv;
        if (v < 0 || u + v > 1)
            continue;
        const double t = e2.dot(q) * inv;
        if (t > 0 && (!best || t < *best))
            best = t;
    }
    return best;
}

double rollOf(const CameraPose& pose) {
    // Angle of the camera x axis from the zero-roll x axis (z cross world up) about z.
    const Mat3 R = pose.T_world_camera.linear();
    const Vec3 z = R.col(2);
    Vec3 up = Vec3::UnitZ();
    if (std::abs(z.dot(up)) > 0.999)
        up = Vec3::UnitY();
    const Vec3 x0 = z.cross(up).normalized(), y0 = z.cross(x0);
    return std::atan2(R.col(0).dot(y0), R.col(0).dot(x0));
}

} // namespace

class TestDepth : public QObject {
    Q_OBJECT

private slots:
    void intrinsicsFromConfig();
    void lookAtConvention();
    void sampleCameraPosesProperties();
    void planeDepthExact();
    void nearFarClipping();
    void sphereDepth();
    void renderDeterministicAcrossThreads();
    void renderMatchesSingleRays();
    void organizedPointCloudOnPlane();
    void noiseNone();
    void noiseGaussianStatistics();
    void noiseKinectGrazingAndEdges();
    void noiseKinectQuantizationAndShift();
    void noiseKinectDeterminism();
    void noiseUnknownModelThrows();
};

void TestDepth::intrinsicsFromConfig() {
    Config cfg;
    CameraIntrinsics k = CameraIntrinsics::fromConfig(cfg.camera);
    QCOMPARE(k.width, 640);
    QCOMPARE(k.height, 480);
    QCOMPARE(k.cx, 320.0);
    QCOMPARE(k.cy, 240.0);
    QCOMPARE(k.fx, 615.0);
    QCOMPARE(k.near, 0.05);
    QCOMPARE(k.far, 3.0);
    cfg.camera.cx = 300.5;
    cfg.camera.cy = 200.25;
    cfg.camera.width = 101;
    k = CameraIntrinsics::fromConfig(cfg.camera);
    QCOMPARE(k.cx, 300.5);
    QCOMPARE(k.cy, 200.25);
    cfg.camera.cx = -1;
    QCOMPARE(CameraIntrinsics::fromConfig(cfg.camera).cx, 50.5);
    const Mat3 K = k.K();
    QCOMPARE(K(0, 0), k.fx);
    QCOMPARE(K(1, 1), k.fy);
    QCOMPARE(K(0, 2), k.cx);
    QCOMPARE(K(1, 2), k.cy);
    QCOMPARE(K(2, 2), 1.0);
    QCOMPARE(K(1, 0), 0.0);
    // project and backproject are inverse (K applied to the z = 1 ray gives the pixel).
    const Vec3 ray = k.backproject(12.25, 99.5);
    const Vec2 uv = k.project(3.0 * ray);
    QVERIFY(std::abs(uv.x() - 12.25) < 1e-12 && std::abs(uv.y() - 99.5) < 1e-12);
    const Vec3 h = K * ray;
    QVERIFY(std::abs(h.x() / h.z() - 12.25) < 1e-12);
}

void TestDepth::lookAtConvention() {
    const CameraIntrinsics K = defaultIntrinsics();
    const Vec3 eye(0.3, -0.2, 0.25), target(0.01, 0.02, -0.03);
    for (double roll : {0.0, 0.4, -2.5}) {
        const CameraPose pose = lookAt(eye, target, roll);
        const Mat3 R = pose.T_world_camera.linear();
        QVERIFY((R.transpose() * R - Mat3::Identity()).norm() < 1e-12);
        QVERIFY(std::abs(R.determinant() - 1.0) < 1e-12);
        QVERIFY((R.col(2) - (target - eye).normalized()).norm() < 1e-12);
        QVERIFY((pose.T_world_camera.translation() - eye).norm() < 1e-15);
        QVERIFY((pose.target - target).norm() < 1e-15);
        // The target projects to the principal point.
        const Vec3 tc = pose.T_world_camera.inverse() * target;
        const Vec2 uv = K.project(tc);
        QVERIFY(std::abs(uv.x() - K.cx) < 1e-9 && std::abs(uv.y() - K.cy) < 1e-9);
        // Roll 0: world up appears up in the image (smaller v); with roll the image "up"
        // direction turns by the roll angle: the image direction of world-up is
        // (-sin(roll), -cos(roll)) in (u, v) up to scale (x' = c x0 + s y0).
        const Vec2 above = K.project(pose.T_world_camera.inverse() * (target + Vec3(0, 0, 0.01)));
        const Vec2 dir = (above - uv).normalized();
        QVERIFY(std::abs(dir.x() - (-std::sin(roll))) < 1e-3);
        QVERIFY(std::abs(dir.y() - (-std::cos(roll))) < 1e-3);
        QVERIFY(std::abs(rollOf(pose) - roll) < 1e-9);
    }
    // Looking straight down the world z axis falls back to +y as up: still a proper rotation.
    const CameraPose down = lookAt(Vec3(0, 0, 0.5), Vec3::Zero(), 0.0);
    const Mat3 R = down.T_world_camera.linear();
    QVERIFY(R.allFinite());
    QVERIFY((R.transpose() * R - Mat3::Identity()).norm() < 1e-12);
    QVERIFY((R.col(2) - Vec3(0, 0, -1)).norm() < 1e-12);
    // Camera looking along +x with up z: x right = -y world, y down = -z world.
    const Mat3 Rx = lookAt(Vec3(-1, 0, 0), Vec3::Zero(), 0.0).T_world_camera.linear();
    QVERIFY((Rx.col(0) - Vec3(0, -1, 0)).norm() < 1e-12);
    QVERIFY((Rx.col(1) - Vec3(0, 0, -1)).norm() < 1e-12);
}

void TestDepth::sampleCameraPosesProperties() {
    Config cfg;
    cfg.render.views = 400;
    cfg.render.radius_min = 0.35;
    cfg.render.radius_max = 0.6;
    cfg.render.min_elevation = 20.0;
    cfg.render.lookat_jitter = 0.01;
    cfg.render.max_roll = 180.0;
    const Vec3 center(0.1, -0.05, 0.02);
    const auto poses = sampleCameraPoses(center, cfg.render, 42);
    QCOMPARE(int(poses.size()), 400);
    const auto again = sampleCameraPoses(center, cfg.render, 42);
    const auto other = sampleCameraPoses(center, cfg.render, 43);
    double minRoll = 10, maxRoll = -10;
    int differ = 0;
    for (std::size_t i = 0; i < poses.size(); ++i) {
        const CameraPose& p = poses[i];
        QCOMPARE(p.index, int(i));
        QVERIFY(p.T_world_camera.matrix() == again[i].T_world_camera.matrix());
        differ += (p.T_world_camera.matrix() - other[i].T_world_camera.matrix()).norm() > 1e-6;
        const Vec3 eye = p.T_world_camera.translation();
        const double r = (eye - center).norm();
        QVERIFY(r >= 0.35 - 1e-12 && r <= 0.6 + 1e-12);
        const double elevation = radToDeg(std::asin((eye - center).z() / r));
        QVERIFY(elevation >= 20.0 - 1e-9);
        // The optical axis passes through the look-at point and within the jitter of the centre.
        const Vec3 z = p.T_world_camera.linear().col(2);
        const Vec3 toTarget = p.target - eye;
        QVERIFY((toTarget - toTarget.dot(z) * z).norm() < 1e-12);
        const Vec3 toCenter = center - eye;
        const double miss = (toCenter - toCenter.dot(z) * z).norm();
        QVERIFY2(miss < 6 * 0.01, qPrintable(QString::number(miss)));
        QVERIFY((p.target - center).norm() < 6 * 0.01);
        const double roll = rollOf(p);
        minRoll = std::min(minRoll, roll);
        maxRoll = std::max(maxRoll, roll);
    }
    QVERIFY(differ > 390);
    QVERIFY(minRoll < degToRad(-150) && maxRoll > degToRad(150));

    // Adding views does not change the earlier ones.
    cfg.render.views = 5;
    const auto fewer = sampleCameraPoses(center, cfg.render, 42);
    for (int i = 0; i < 5; ++i)
        QVERIFY(fewer[std::size_t(i)].T_world_camera.matrix() ==
                poses[std::size_t(i)].T_world_camera.matrix());

    // Roll bounded by max_roll; whole sphere: area-uniform directions (z uniform in [-1, 1]).
    cfg.render.views = 4000;
    cfg.render.max_roll = 30.0;
    cfg.render.min_elevation = -90.0;
    cfg.render.lookat_jitter = 0.0;
    const auto sphere = sampleCameraPoses(Vec3::Zero(), cfg.render, 7);
    double meanZ = 0;
    int upperQuarter = 0;
    double meanR3 = 0;
    for (const auto& p : sphere) {
        QVERIFY(std::abs(rollOf(p)) <= degToRad(30.0) + 1e-9);
        const Vec3 eye = p.T_world_camera.translation();
        const double r = eye.norm();
        meanZ += eye.z() / r;
        upperQuarter += eye.z() / r > 0.5;
        meanR3 += r * r * r;
        QVERIFY(p.target.norm() < 1e-15); // zero jitter: looks exactly at the centre
    }
    const double n = double(sphere.size());
    meanZ /= n;
    meanR3 /= n;
    QVERIFY(std::abs(meanZ) < 0.05);                    // E[z] = 0, sd 0.58/sqrt(4000) = 0.009
    QVERIFY(std::abs(upperQuarter / n - 0.25) < 0.025); // cap z > 0.5 holds a quarter of the area
    // Volume-uniform radius: r^3 uniform in [rmin^3, rmax^3].
    const double expR3 = 0.5 * (std::pow(0.35, 3) + std::pow(0.6, 3));
    QVERIFY(std::abs(meanR3 - expR3) < 0.05 * expR3);
}

void TestDepth::planeDepthExact() {
    // A 0.4 x 0.4 x 0.01 box: its top face is the plane z = 0.005 within |x|, |y| <= 0.2.
    const TriMesh box = primitives::box(0.4, 0.4, 0.01);
    const RayScene scene(box);
    const CameraIntrinsics K = defaultIntrinsics();
    const CameraPose pose = lookAt(Vec3(0.25, -0.35, 0.45), Vec3(0.05, 0.03, 0.005), 0.3);
    const DepthImage img = DepthRenderer(scene).render(K, pose);
    QCOMPARE(img.width, 640);
    QCOMPARE(img.height, 480);
    QCOMPARE(img.depth.size(), std::size_t(640 * 480));
    const Vec3 eye = pose.T_world_camera.translation();
    const double h = 0.005, margin = 1e-3;
    int onTop = 0, outside = 0;
    double maxErr = 0;
    for (int j = 0; j < K.height; ++j)
        for (int i = 0; i < K.width; ++i) {
            const std::size_t k = std::size_t(j) * 640 + std::size_t(i);
            const Vec3 d = worldRay(K, pose, i + 0.5, j + 0.5); // camera z component 1
            // Slab test against the box enlarged by the margin: a clear miss must read 0.
            double t0 = 0, t1 = 1e30;
            const Vec3 lo(-0.2 - margin, -0.2 - margin, -h - margin), hi(-lo);
            for (int a = 0; a < 3; ++a) {
                const double ta = (lo[a] - eye[a]) / d[a], tb = (hi[a] - eye[a]) / d[a];
                t0 = std::max(t0, std::min(ta, tb));
                t1 = std::min(t1, std::max(ta, tb));
            }
            if (t0 > t1) {
                ++outside;
                QCOMPARE(img.depth[k], 0.f);
                QCOMPARE(img.face[k], -1);
                QCOMPARE(img.cosIncidence[k], 0.f);
                continue;
            }
            // Analytic ray-plane intersection: z-depth equals the ray parameter since the
            // camera-frame direction has z = 1.
            const double s = (h - eye.z()) / d.z();
            const Vec3 p = eye + s * d;
            if (s > 0 && std::abs(p.x()) < 0.2 - margin && std::abs(p.y()) < 0.2 - margin) {
                ++onTop;
                const double err = std::abs(double(img.depth[k]) - s);
                maxErr = std::max(maxErr, err);
                QVERIFY2(err <= 1e-5,
                         qPrintable(QString("pixel %1 %2 err %3").arg(i).arg(j).arg(err)));
                QVERIFY(img.face[k] >= 0);
                QVERIFY(box.faceNormals[std::size_t(img.face[k])].z() > 0.999);
                // |cos| between the unit ray and the face normal (0, 0, 1).
                QVERIFY(std::abs(img.cosIncidence[k] - std::abs(d.normalized().z())) < 1e-5);
            }
        }
    qInfo("plane: %d pixels on the top face (max error %.2g m), %d clear misses", onTop, maxErr,
          outside);
    QVERIFY(onTop > 20000);
    QVERIFY(outside > 20000);
}

void TestDepth::nearFarClipping() {
    const TriMesh box = primitives::box(0.4, 0.4, 0.01);
    const RayScene scene(box);
    CameraIntrinsics K = defaultIntrinsics();
    const CameraPose pose = lookAt(Vec3(0.25, -0.35, 0.45), Vec3(0.05, 0.03, 0.005), 0.3);
    const DepthImage full = DepthRenderer(scene).render(K, pose);
    std::vector<float> valid;
    for (float z : full.depth)
        if (z > 0)
            valid.push_back(z);
    std::sort(valid.begin(), valid.end());
    QVERIFY(valid.size() > 1000);
    const double mid = valid[valid.size() / 2];
    K.far = mid;
    const DepthImage clipFar = DepthRenderer(scene).render(K, pose);
    K.far = 3.0;
    K.near = mid;
    const DepthImage clipNear = DepthRenderer(scene).render(K, pose);
    int keptFar = 0, keptNear = 0;
    for (std::size_t k = 0; k < full.depth.size(); ++k) {
        const double z = full.depth[k];
        if (z > 0 && z <= mid - 1e-6) {
            QCOMPARE(clipFar.depth[k], full.depth[k]);
            QCOMPARE(clipNear.depth[k], 0.f);
            QCOMPARE(clipNear.face[k], -1);
            ++keptFar;
        } else if (z > mid + 1e-6) {
            QCOMPARE(clipFar.depth[k], 0.f);
            QCOMPARE(clipFar.face[k], -1);
            QCOMPARE(clipNear.depth[k], full.depth[k]);
            ++keptNear;
        } else if (z == 0) {
            QCOMPARE(clipFar.depth[k], 0.f);
            QCOMPARE(clipNear.depth[k], 0.f);
        }
    }
    QVERIFY(keptFar > 1000 && keptNear > 1000);
    // Everything beyond far: an empty image.
    K.near = 0.05;
    K.far = 0.1;
    const DepthImage none = DepthRenderer(scene).render(K, pose);
    QVERIFY(std::all_of(none.depth.begin(), none.depth.end(), [](float z) { return z == 0; }));
}

void TestDepth::sphereDepth() {
    const double r = 0.05;
    const TriMesh mesh = primitives::sphere(r, 5);
    QCOMPARE(int(mesh.faces.size()), 20480);
    // The polyhedron lies inside the sphere; its largest gap to the sphere is at the foot of a
    // face plane's normal: r - (distance of the plane from the centre). This bounds the depth
    // difference along near-normal rays (divided by the incidence cosine).
    double gap = 0, edgeAngle = 0;
    for (const Face& f : mesh.faces) {
        const Vec3& a = mesh.vertices[std::size_t(f[0])];
        const Vec3& b = mesh.vertices[std::size_t(f[1])];
        const Vec3& c = mesh.vertices[std::size_t(f[2])];
        const Vec3 n = (b - a).cross(c - a).normalized();
        gap = std::max(gap, r - std::abs(n.dot(a)));
        edgeAngle = std::max(edgeAngle, std::acos(std::clamp(a.dot(b) / (r * r), -1.0, 1.0)));
    }
    const double sagitta = r * (1 - std::cos(edgeAngle / 2));
    qInfo("icosphere(5): edge-midpoint sagitta %.3g m, max face gap %.3g m", sagitta, gap);
    QVERIFY(gap >= sagitta && gap < 1e-4);

    const RayScene scene(mesh);
    const CameraIntrinsics K = defaultIntrinsics();
    const double D = 0.4;
    const CameraPose pose = lookAt(Vec3(D, 0, 0), Vec3::Zero(), 0.0);
    const DepthImage img = DepthRenderer(scene).render(K, pose);
    const Vec3 eye = pose.T_world_camera.translation();
    int hits = 0, checkedExact = 0;
    double maxExact = 0;
    for (int j = 0; j < K.height; ++j)
        for (int i = 0; i < K.width; ++i) {
            const std::size_t k = std::size_t(j) * 640 + std::size_t(i);
            const Vec3 d = worldRay(K, pose, i + 0.5, j + 0.5); // camera z = 1
            // Analytic ray-sphere: |eye + s d|^2 = r^2.
            const double A = d.squaredNorm(), B = 2 * eye.dot(d), C = eye.squaredNorm() - r * r;
            const double disc = B * B - 4 * A * C;
            if (disc < 0) {
                QCOMPARE(img.depth[k], 0.f); // misses the sphere, hence the polyhedron inside
                continue;
            }
            const double s = (-B - std::sqrt(disc)) / (2 * A);
            const Vec3 p = eye + s * d;
            const double cosInc = std::abs(d.normalized().dot(p.normalized()));
            if (cosInc > 0.5) {
                ++hits;
                QVERIFY(img.depth[k] > 0);
                const double diff = img.depth[k] - s; // polyhedron is behind the sphere surface
                QVERIFY2(diff >= -1e-6 && diff <= gap / cosInc + 1e-6,
                         qPrintable(QString("pixel %1 %2 diff %3").arg(i).arg(j).arg(diff)));
            }
            // Exact: brute-force ray-triangle intersection on a sample of pixels (any hit).
            if (i % 6 == 0 && j % 6 == 0) {
                const auto t = bruteForceHit(mesh, eye, d);
                if (t) {
                    ++checkedExact;
                    const double err = std::abs(img.depth[k] - *t);
                    maxExact = std::max(maxExact, err);
                    QVERIFY2(err <= 1e-5,
                             qPrintable(QString("pixel %1 %2 err %3").arg(i).arg(j).arg(err)));
                } else {
                    QCOMPARE(img.depth[k], 0.f);
                }
            }
        }
    qInfo("sphere: %d near-normal pixels within the tessellation gap; %d brute-force pixels, max "
          "error %.2g m",
          hits, checkedExact, maxExact);
    QVERIFY(hits > 10000);
    QVERIFY(checkedExact > 400);
}

void TestDepth::renderDeterministicAcrossThreads() {
    const TriMesh mesh = primitives::sphere(0.05, 4);
    const RayScene scene(mesh);
    const CameraIntrinsics K = defaultIntrinsics();
    const CameraPose pose = lookAt(Vec3(0.2, 0.25, 0.3), Vec3(0.01, 0, 0), 1.0);
    DepthImage a, b;
    tbb::task_arena(1).execute([&] { a = DepthRenderer(scene).render(K, pose); });
    tbb::task_arena(2).execute([&] { b = DepthRenderer(scene).render(K, pose); });
    QVERIFY(a.depth == b.depth);
    QVERIFY(a.face == b.face);
    QVERIFY(a.cosIncidence == b.cosIncidence);
}

void TestDepth::renderMatchesSingleRays() {
    // The renderer (packets of rays, vectorised ray set-up, float normals deciding the facing)
    // must give, pixel for pixel and bit for bit, what one ray per pixel through intersectSeen
    // gives with the plain Eigen set-up: the pinhole ray of the pixel centre, normalised,
    // rotated to the world, z = t times its camera-z component, clipped to [near, far], and
    // |cos| from the float normal. Images are rendered one after the other so that each one's
    // buffers are the freed memory of the one before (the renderer does not zero-fill them):
    // a pixel it forgot to write would show the old image's values.
    const TriMesh mesh = primitives::torus(0.05, 0.018, 48, 24); // closed, curved, 2304 faces
    const RayScene scene(mesh);
    const DepthRenderer renderer(scene);
    Config cfg;
    cfg.render.radius_min = 0.12; // close: the torus fills much of some views
    cfg.render.radius_max = 0.5;
    cfg.render.views = 24;
    const auto poses = sampleCameraPoses(Vec3::Zero(), cfg.render, 5);
    CameraIntrinsics K = defaultIntrinsics();
    long long hits = 0, clipped = 0, edgeTies = 0, exactDepth = 0;
    for (std::size_t v = 0; v < poses.size(); ++v) {
        const CameraPose& pose = poses[v];
        K.near = v % 3 == 0 ? 0.2 : 0.05; // some views clip the nearest surface
        const DepthImage img = renderer.render(K, pose);
        QCOMPARE(img.depth.size(), std::size_t(K.width * K.height));
        const Mat3 R = pose.T_world_camera.linear();
        const Vec3 eye = pose.T_world_camera.translation();
        for (int j = 0; j < K.height; ++j)
            for (int i = 0; i < K.width; ++i) {
                const std::size_t k = std::size_t(j) * std::size_t(K.width) + std::size_t(i);
                const Vec3 c = K.backproject(i + 0.5, j + 0.5);
                const double len = c.norm();
                const Vec3 d = R * (c / len);
                const Vec3 df = d.cast<float>().cast<double>();
                const RayHit h = scene.intersectSeen(eye.cast<float>().cast<double>(), df);
                float depth = 0.f, cosi = 0.f;
                int face = -1;
                if (h.hit) {
                    const double z = double(float(h.t)) * double(float(1.0 / len));
                    if (z >= K.near && z <= K.far) {
                        depth = float(z);
                        face = h.face;
                        const Eigen::Vector3f n = h.normal.cast<float>();
                        cosi = std::abs(float(df.x()) * n.x() + float(df.y()) * n.y() +
                                        float(df.z()) * n.z());
                    } else {
                        ++clipped;
                    }
                }
                if (face < 0 || img.face[k] < 0) {
                    // Nothing seen (or clipped) by one of the two: the other must agree unless
                    // the ray grazes a triangle's edge, where the single-ray and packet kernels
                    // may round differently.
                    if (img.face[k] != face || img.depth[k] != depth || img.cosIncidence[k] != cosi)
                        ++edgeTies;
                    QCOMPARE(img.depth[k] == 0.f, img.face[k] < 0);
                    QCOMPARE(img.cosIncidence[k] == 0.f, img.face[k] < 0);
                } else if (img.face[k] != face) {
                    ++edgeTies; // the two kernels picked neighbouring triangles at their edge
                    QVERIFY(std::abs(img.depth[k] - depth) < 1e-4f);
                } else {
                    // The same triangle: the same float normal and ray, so the same |cos|; the
                    // distance may differ by the kernels' rounding only (a few ulps).
                    if (img.cosIncidence[k] != cosi ||
                        std::abs(img.depth[k] - depth) > 1e-6f * depth)
                        QFAIL(qPrintable(QString("view %1 pixel (%2, %3): rendered z %4 cos %5, "
                                                 "single ray z %6 cos %7 (face %8)")
                                             .arg(v)
                                             .arg(i)
                                             .arg(j)
                                             .arg(double(img.depth[k]), 0, 'g', 9)
                                             .arg(double(img.cosIncidence[k]), 0, 'g', 9)
                                             .arg(double(depth), 0, 'g', 9)
                                             .arg(double(cosi), 0, 'g', 9)
                                             .arg(face)));
                    exactDepth += img.depth[k] == depth;
                }
                hits += face >= 0;
            }
    }
    qInfo("%zu views: %lld pixels see the torus (%lld with the very same float depth as the "
          "single ray), %lld hits clipped by near/far, %lld edge ties",
          poses.size(), hits, exactDepth, clipped, edgeTies);
    QVERIFY(hits > 100000);
    QVERIFY(clipped > 1000);
    QVERIFY(edgeTies * 10000 < hits); // ties are rare: at most 1 pixel in 10 000
}

void TestDepth::organizedPointCloudOnPlane() {
    const TriMesh box = primitives::box(0.4, 0.4, 0.01);
    const RayScene scene(box);
    const CameraIntrinsics K = defaultIntrinsics();
    const CameraPose pose = lookAt(Vec3(0.25, -0.35, 0.45), Vec3(0.05, 0.03, 0.005), 0.3);
    const DepthImage img = DepthRenderer(scene).render(K, pose);
    const std::vector<float> pts = organizedPointCloud(img, K);
    QCOMPARE(pts.size(), std::size_t(640 * 480 * 3));
    int onPlane = 0;
    for (int j = 0; j < 480; ++j)
        for (int i = 0; i < 640; ++i) {
            const std::size_t k = std::size_t(j) * 640 + std::size_t(i);
            const Vec3 p(pts[3 * k], pts[3 * k + 1], pts[3 * k + 2]);
            if (img.depth[k] == 0) {
                QVERIFY(p == Vec3::Zero());
                continue;
            }
            const double z = img.depth[k];
            QCOMPARE(pts[3 * k + 2], img.depth[k]);
            QVERIFY(std::abs(p.x() - (i + 0.5 - K.cx) * z / K.fx) < 1e-6);
            QVERIFY(std::abs(p.y() - (j + 0.5 - K.cy) * z / K.fy) < 1e-6);
            const Vec3 w = pose.T_world_camera * p;
            if (box.faceNormals[std::size_t(img.face[k])].z() > 0.999) {
                QVERIFY2(std::abs(w.z() - 0.005) < 1e-5, qPrintable(QString::number(w.z())));
                ++onPlane;
            }
        }
    QVERIFY(onPlane > 20000);
}

namespace {

struct PlaneScene {
    TriMesh mesh = primitives::box(2.0, 2.0, 0.01);
    RayScene scene{mesh};
    CameraIntrinsics K = CameraIntrinsics::fromConfig(Config{}.camera);
    // Straight down from 0.6 m: the plane z = 0.005 fills the image at depth 0.595 m.
    CameraPose pose = lookAt(Vec3(0, 0, 0.6), Vec3::Zero(), 0.0);
    DepthImage clean = DepthRenderer(scene).render(K, pose);
};

struct SphereScene {
    TriMesh mesh = primitives::sphere(0.05, 5);
    RayScene scene{mesh};
    CameraIntrinsics K = CameraIntrinsics::fromConfig(Config{}.camera);
    CameraPose pose = lookAt(Vec3(0.4, 0, 0), Vec3::Zero(), 0.0);
    DepthImage clean = DepthRenderer(scene).render(K, pose);
};

void checkAligned(const DepthImage& img) {
    for (std::size_t k = 0; k < img.depth.size(); ++k) {
        if (img.depth[k] == 0) {
            QCOMPARE(img.face[k], -1);
            QCOMPARE(img.cosIncidence[k], 0.f);
        } else {
            QVERIFY(img.face[k] >= 0);
        }
    }
}

} // namespace

void TestDepth::noiseNone() {
    SphereScene s;
    Config cfg;
    cfg.render.noise = "none";
    const DepthImage out = applyNoise(s.clean, cfg.render, s.K, 5);
    QVERIFY(out.depth == s.clean.depth);
    QVERIFY(out.face == s.clean.face);
    QVERIFY(out.cosIncidence == s.clean.cosIncidence);
    QCOMPARE(out.width, s.clean.width);
}

void TestDepth::noiseGaussianStatistics() {
    PlaneScene s;
    QVERIFY(std::all_of(s.clean.depth.begin(), s.clean.depth.end(),
                        [](float z) { return std::abs(z - 0.595f) < 1e-5f; }));
    Config cfg;
    cfg.render.noise = "gaussian";
    cfg.render.gaussian_sigma = 0.002;
    const DepthImage out = applyNoise(s.clean, cfg.render, s.K, 11);
    double sum = 0, sum2 = 0;
    const double n = double(out.depth.size());
    for (std::size_t k = 0; k < out.depth.size(); ++k) {
        QVERIFY(out.depth[k] > 0);
        const double e = double(out.depth[k]) - double(s.clean.depth[k]);
        sum += e;
        sum2 += e * e;
    }
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    qInfo("gaussian: mean %.3g m, sd %.5f m (sigma 0.002)", mean, sd);
    QVERIFY(std::abs(mean) < 0.05 * 0.002);
    QVERIFY(std::abs(sd - 0.002) < 0.05 * 0.002);
    QVERIFY(out.face == s.clean.face);
    // Pixels with no return stay empty.
    SphereScene sp;
    const DepthImage o2 = applyNoise(sp.clean, cfg.render, sp.K, 11);
    for (std::size_t k = 0; k < o2.depth.size(); ++k)
        if (sp.clean.depth[k] == 0)
            QCOMPARE(o2.depth[k], 0.f);
    checkAligned(o2);
}

void TestDepth::noiseKinectGrazingAndEdges() {
    SphereScene s;
    Config cfg;
    cfg.render.noise = "kinect";
    cfg.render.kinect.shift_sigma = 0.0;
    cfg.render.kinect.edge_dropout = 0.0;
    cfg.render.kinect.grazing_angle = 70.0;
    const double cosG = std::cos(degToRad(70.0));
    DepthImage out = applyNoise(s.clean, cfg.render, s.K, 3);
    int grazing = 0, kept = 0, frontal = 0;
    for (std::size_t k = 0; k < out.depth.size(); ++k) {
        if (s.clean.depth[k] == 0) {
            QCOMPARE(out.depth[k], 0.f);
            continue;
        }
        if (s.clean.cosIncidence[k] < cosG) {
            ++grazing;
            QCOMPARE(out.depth[k], 0.f); // the rim drops out
        } else {
            ++frontal;
            kept += out.depth[k] > 0;
            // Axial noise at 0.35 m: sigma ~ 1.2 mm; quantization step ~0.33 mm.
            QVERIFY(std::abs(out.depth[k] - s.clean.depth[k]) < 0.01);
        }
    }
    QVERIFY(grazing > 100);
    QCOMPARE(kept, frontal); // no edge dropout, nothing else drops in range
    checkAligned(out);

    // Edge dropout 1: every return next to the background (a depth edge) drops.
    cfg.render.kinect.grazing_angle = 90.0;
    cfg.render.kinect.edge_dropout = 1.0;
    out = applyNoise(s.clean, cfg.render, s.K, 3);
    int edges = 0;
    const int W = s.clean.width, H = s.clean.height;
    for (int j = 1; j < H - 1; ++j)
        for (int i = 1; i < W - 1; ++i) {
            const std::size_t k = std::size_t(j) * std::size_t(W) + std::size_t(i);
            if (s.clean.depth[k] == 0)
                continue;
            const bool edge = s.clean.at(i - 1, j) == 0 || s.clean.at(i + 1, j) == 0 ||
                              s.clean.at(i, j - 1) == 0 || s.clean.at(i, j + 1) == 0;
            if (edge) {
                ++edges;
                QCOMPARE(out.depth[k], 0.f);
            } else {
                QVERIFY(out.depth[k] > 0);
            }
        }
    QVERIFY(edges > 100);
    // Edge dropout 0.5: about half of the edge pixels drop.
    cfg.render.kinect.edge_dropout = 0.5;
    out = applyNoise(s.clean, cfg.render, s.K, 3);
    int dropped = 0;
    for (int j = 1; j < H - 1; ++j)
        for (int i = 1; i < W - 1; ++i) {
            const std::size_t k = std::size_t(j) * std::size_t(W) + std::size_t(i);
            if (s.clean.depth[k] > 0 && out.depth[k] == 0)
                ++dropped;
        }
    QVERIFY2(std::abs(dropped - 0.5 * edges) < 0.15 * edges,
             qPrintable(QString("%1 of %2").arg(dropped).arg(edges)));
}

void TestDepth::noiseKinectQuantizationAndShift() {
    SphereScene s;
    Config cfg;
    cfg.render.noise = "kinect";
    cfg.render.kinect.grazing_angle = 90.0;
    cfg.render.kinect.edge_dropout = 0.0;
    cfg.render.kinect.shift_sigma = 0.0;
    const double fb = s.K.fx * cfg.render.kinect.baseline, step = cfg.render.kinect.disparity_step;
    DepthImage out = applyNoise(s.clean, cfg.render, s.K, 9);
    int n = 0;
    std::set<long> levels;
    for (std::size_t k = 0; k < out.depth.size(); ++k) {
        if (out.depth[k] == 0)
            continue;
        ++n;
        // z = fx b / (m step) for an integer m: the values cluster on the disparity grid.
        const double m = fb / double(out.depth[k]) / step;
        QVERIFY2(std::abs(m - std::round(m)) < 1e-3, qPrintable(QString::number(m)));
        levels.insert(std::lround(m));
    }
    QVERIFY(n > 10000);
    // The sphere spans ~5 cm of depth (about 40 disparity levels at 0.35-0.4 m) plus noise.
    QVERIFY(levels.size() > 20 && levels.size() < 200);

    // No quantization: depths leave the grid.
    cfg.render.kinect.disparity_step = 0.0;
    out = applyNoise(s.clean, cfg.render, s.K, 9);
    int offGrid = 0;
    for (float z : out.depth) {
        if (z == 0)
            continue;
        const double m = fb / double(z) / step;
        offGrid += std::abs(m - std::round(m)) > 0.01;
    }
    QVERIFY(offGrid > n / 2);

    // A sub-pixel shift moves the image by an integer nearest-pixel offset.
    cfg.render.kinect.shift_sigma = 3.0;
    int shifted = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        out = applyNoise(s.clean, cfg.render, s.K, seed);
        bool found = false;
        for (int oy = -15; oy <= 15 && !found; ++oy)
            for (int ox = -15; ox <= 15 && !found; ++ox) {
                bool match = true;
                for (int j = 20; j < 460 && match; ++j)
                    for (int i = 20; i < 620 && match; ++i) {
                        const std::size_t k = std::size_t(j) * 640 + std::size_t(i);
                        const std::size_t src = std::size_t(j + oy) * 640 + std::size_t(i + ox);
                        match = out.face[k] == s.clean.face[src];
                    }
                if (match) {
                    found = true;
                    shifted += ox != 0 || oy != 0;
                }
            }
        QVERIFY(found);
        checkAligned(out);
    }
    QVERIFY(shifted >= 2); // sigma 3 px: a zero offset in both axes is rare
}

void TestDepth::noiseKinectDeterminism() {
    SphereScene s;
    Config cfg;
    cfg.render.noise = "kinect";
    const DepthImage a = applyNoise(s.clean, cfg.render, s.K, 21);
    const DepthImage b = applyNoise(s.clean, cfg.render, s.K, 21);
    const DepthImage c = applyNoise(s.clean, cfg.render, s.K, 22);
    QVERIFY(a.depth == b.depth && a.face == b.face && a.cosIncidence == b.cosIncidence);
    QVERIFY(a.depth != c.depth);
    DepthImage one, two;
    tbb::task_arena(1).execute([&] { one = applyNoise(s.clean, cfg.render, s.K, 21); });
    tbb::task_arena(2).execute([&] { two = applyNoise(s.clean, cfg.render, s.K, 21); });
    QVERIFY(one.depth == a.depth && two.depth == a.depth);
    QVERIFY(one.face == two.face);
    cfg.render.noise = "gaussian";
    tbb::task_arena(1).execute([&] { one = applyNoise(s.clean, cfg.render, s.K, 21); });
    tbb::task_arena(2).execute([&] { two = applyNoise(s.clean, cfg.render, s.K, 21); });
    QVERIFY(one.depth == two.depth);
    checkAligned(a);
}

void TestDepth::noiseUnknownModelThrows() {
    SphereScene s;
    Config cfg;
    cfg.render.noise = "perlin";
    QVERIFY_THROWS_EXCEPTION(ConfigError, applyNoise(s.clean, cfg.render, s.K, 1));
    DepthImage broken = s.clean;
    broken.depth.pop_back();
    cfg.render.noise = "none";
    QVERIFY_THROWS_EXCEPTION(Error, applyNoise(broken, cfg.render, s.K, 1));
}

QTEST_APPLESS_MAIN(TestDepth)
#include "test_depth.moc"
