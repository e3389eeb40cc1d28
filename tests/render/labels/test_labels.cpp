// Per-view grasp labels (docs/DESIGN.md 3.5): contact visibility on a sphere seen from a known
// camera (front, far side, behind, outside, silhouette), camera-frame round trips, any/all modes.
#include "core/common/Rng.h"
#include "core/geometry/RayScene.h"
#include "core/mesh/Primitives.h"
#include "core/render/Visibility.h"

// TBB before Qt: Qt's emit macro breaks tbb/profiling.h.
#include <tbb/task_arena.h>

#include <QtTest/QtTest>

#include <chrono>
#include <cmath>

using namespace gf;

namespace {

struct Scene {
    double r = 0.05;
    TriMesh mesh = primitives::sphere(0.05, 5);
    RayScene scene{mesh};
    Config cfg;
    CameraIntrinsics K = CameraIntrinsics::fromConfig(Config{}.camera);
    CameraPose pose = lookAt(Vec3(0.4, 0, 0), Vec3::Zero(), 0.0);
    DepthImage depth = DepthRenderer(scene).render(K, pose);

    /// The mesh point seen through continuous pixel (u, v) (first hit), if any.
    bool surfaceAt(double u, double v, Vec3& p) const {
        const Vec3 eye = pose.T_world_camera.translation();
        const Vec3 d = (pose.T_world_camera.linear() * K.backproject(u, v)).normalized();
        const RayHit h = scene.intersect(eye, d);
        if (!h.hit)
            return false;
        p = eye + h.t * d;
        return true;
    }
    /// First hit of a ray from `from` toward the origin: a surface point facing `from`.
    Vec3 surfaceFacing(const Vec3& from) const {
        const Vec3 d = (-from).normalized();
        const RayHit h = scene.intersect(from, d);
        return from + h.t * d;
    }
};

GraspCandidate candidate(int id, const std::vector<Vec3>& contacts) {
    GraspCandidate g;
    g.id = id;
    g.contacts = contacts;
    for (const Vec3& p : contacts) {
        g.normals.push_back(p.normalized());
        g.samples.push_back(-1);
    }
    g.center = Vec3::Zero();
    for (const Vec3& p : contacts)
        g.center += p / double(contacts.size());
    if (contacts.size() >= 2)
        g.axis = (contacts[1] - contacts[0]).normalized();
    g.approach = anyPerpendicular(g.axis);
    g.width = contacts.size() >= 2 ? (contacts[1] - contacts[0]).norm() : 0;
    return g;
}

} // namespace

class TestLabels : public QObject {
    Q_OBJECT

private slots:
    void frontContactVisible();
    void farSideInvisible();
    void behindCameraAndOutsideImage();
    void silhouetteContactNotOnDepth();
    void depthTolerance();
    void occludedByAnotherPart();
    void cameraFrameRoundTrip();
    void visibilityModes();
    void labellingTimingAndDeterminism();
};

void TestLabels::frontContactVisible() {
    Scene s;
    const Vec3 p = s.surfaceFacing(Vec3(0.4, 0, 0));
    QVERIFY(std::abs(p.x() - s.r) < 2e-5); // the front pole of the sphere
    const ContactVisibility v = contactVisibility(p, s.scene, s.K, s.pose, s.depth, s.cfg.render);
    QVERIFY(v.inFront);
    QVERIFY(v.inImage);
    QVERIFY(v.rayHit);
    QVERIFY(v.onDepth);
    QVERIFY(v.visible());
    // Several points across the visible cap, found through arbitrary sub-pixel positions.
    int visible = 0, total = 0;
    for (double u = 290.3; u < 350; u += 7.7)
        for (double vv = 210.6; vv < 270; vv += 6.9) {
            Vec3 q;
            QVERIFY(s.surfaceAt(u, vv, q));
            ++total;
            visible += contactVisibility(q, s.scene, s.K, s.pose, s.depth, s.cfg.render).visible();
        }
    QCOMPARE(total, 72);
    QCOMPARE(visible, total);
}

void TestLabels::farSideInvisible() {
    Scene s;
    const Vec3 p = s.surfaceFacing(Vec3(-0.4, 0, 0)); // the back pole, x ~ -r
    QVERIFY(std::abs(p.x() + s.r) < 2e-5);
    const ContactVisibility v = contactVisibility(p, s.scene, s.K, s.pose, s.depth, s.cfg.render);
    QVERIFY(v.inFront);
    QVERIFY(v.inImage);  // projects onto the sphere's image, behind the front surface
    QVERIFY(!v.rayHit);  // the front of the sphere is hit first, 2r before it
    QVERIFY(!v.onDepth); // the depth there is the front surface, 0.1 m nearer
    QVERIFY(!v.visible());
    // Points on the far hemisphere are never visible (the camera sees less than a hemisphere).
    for (const Vec3& from : {Vec3(-0.4, 0.1, 0.05), Vec3(-0.3, -0.2, 0.1), Vec3(-0.1, 0, -0.4)}) {
        const Vec3 q = s.surfaceFacing(from);
        QVERIFY(q.x() < 0);
        QVERIFY(!contactVisibility(q, s.scene, s.K, s.pose, s.depth, s.cfg.render).visible());
    }
}

void TestLabels::behindCameraAndOutsideImage() {
    Scene s;
    // Behind the camera (the eye is at x = 0.4, looking toward -x).
    ContactVisibility v =
        contactVisibility(Vec3(0.6, 0, 0), s.scene, s.K, s.pose, s.depth, s.cfg.render);
    QVERIFY(!v.inFront);
    QVERIFY(!v.inImage);
    QVERIFY(!v.onDepth);
    QVERIFY(!v.visible());
    // Nearer than `near` (5 cm) but in front: not inFront either.
    v = contactVisibility(Vec3(0.37, 0, 0), s.scene, s.K, s.pose, s.depth, s.cfg.render);
    QVERIFY(!v.inFront);
    // In front but far off to the side: outside the image.
    v = contactVisibility(Vec3(0.2, 0.5, 0), s.scene, s.K, s.pose, s.depth, s.cfg.render);
    QVERIFY(v.inFront);
    QVERIFY(!v.inImage);
    QVERIFY(!v.onDepth);
    QVERIFY(!v.visible());
    // Image bounds are half-open: u in [0, W), v in [0, H).
    const Isometry T = s.pose.T_world_camera;
    const double z = 0.3;
    auto at = [&](double u, double vv) { return T * (z * s.K.backproject(u, vv)); };
    QVERIFY(contactVisibility(at(0.0, 0.0), s.scene, s.K, s.pose, s.depth, s.cfg.render).inImage);
    QVERIFY(contactVisibility(at(639.999, 479.999), s.scene, s.K, s.pose, s.depth, s.cfg.render)
                .inImage);
    QVERIFY(
        !contactVisibility(at(640.001, 100), s.scene, s.K, s.pose, s.depth, s.cfg.render).inImage);
    QVERIFY(
        !contactVisibility(at(100, -0.001), s.scene, s.K, s.pose, s.depth, s.cfg.render).inImage);
}

void TestLabels::silhouetteContactNotOnDepth() {
    Scene s;
    // Find background pixels next to the sphere whose square still contains a sub-pixel ray
    // that hits the mesh: the contact there is seen by its own ray but the exported depth shows
    // background at its pixel.
    int found = 0, checked = 0;
    for (int j = 1; j < s.K.height - 1 && found < 20; ++j)
        for (int i = 1; i < s.K.width - 1 && found < 20; ++i) {
            if (s.depth.at(i, j) != 0)
                continue;
            if (s.depth.at(i - 1, j) == 0 && s.depth.at(i + 1, j) == 0 &&
                s.depth.at(i, j - 1) == 0 && s.depth.at(i, j + 1) == 0)
                continue;
            ++checked;
            bool hitHere = false;
            Vec3 p;
            for (int a = 0; a < 10 && !hitHere; ++a)
                for (int b = 0; b < 10 && !hitHere; ++b)
                    hitHere = s.surfaceAt(i + 0.05 + 0.1 * a, j + 0.05 + 0.1 * b, p);
            if (!hitHere)
                continue;
            ++found;
            const ContactVisibility v =
                contactVisibility(p, s.scene, s.K, s.pose, s.depth, s.cfg.render);
            QVERIFY(v.inFront);
            QVERIFY(v.inImage);
            QVERIFY(v.rayHit); // the camera does see it...
            const Vec2 uv = s.K.project(s.pose.T_world_camera.inverse() * p);
            QCOMPARE(int(std::floor(uv.x())), i);
            QCOMPARE(int(std::floor(uv.y())), j);
            QVERIFY(!v.onDepth); // ...but its pixel in the depth image is background
            QVERIFY(!v.visible());
        }
    QVERIFY2(found >= 5, qPrintable(QString("%1 of %2").arg(found).arg(checked)));
}

void TestLabels::depthTolerance() {
    Scene s;
    const Vec3 p = s.surfaceFacing(Vec3(0.4, 0, 0));
    const Vec3 pc = s.pose.T_world_camera.inverse() * p;
    const Vec2 uv = s.K.project(pc);
    const int i = int(std::floor(uv.x())), j = int(std::floor(uv.y()));
    DepthImage d = s.depth;
    const std::size_t k = std::size_t(j) * std::size_t(d.width) + std::size_t(i);
    const double tol = s.cfg.render.depth_tolerance;
    d.depth[k] = float(pc.z() + 0.5 * tol);
    QVERIFY(contactVisibility(p, s.scene, s.K, s.pose, d, s.cfg.render).onDepth);
    d.depth[k] = float(pc.z() - 0.9 * tol);
    QVERIFY(contactVisibility(p, s.scene, s.K, s.pose, d, s.cfg.render).onDepth);
    d.depth[k] = float(pc.z() + 1.5 * tol);
    QVERIFY(!contactVisibility(p, s.scene, s.K, s.pose, d, s.cfg.render).onDepth);
    d.depth[k] = 0.f; // a dropout (noise) at the contact's pixel
    const ContactVisibility v = contactVisibility(p, s.scene, s.K, s.pose, d, s.cfg.render);
    QVERIFY(!v.onDepth && v.rayHit && !v.visible());
}

void TestLabels::occludedByAnotherPart() {
    // Two spheres on the optical axis: the far one's front pole is hidden by the near one.
    TriMesh a = primitives::sphere(0.03, 4), b = primitives::sphere(0.03, 4);
    TriMesh m;
    for (auto& v : a.vertices)
        m.vertices.push_back(v + Vec3(0.1, 0, 0));
    for (const auto& f : a.faces)
        m.faces.push_back(f);
    const int off = int(m.vertices.size());
    for (auto& v : b.vertices)
        m.vertices.push_back(v - Vec3(0.1, 0, 0));
    for (const auto& f : b.faces)
        m.faces.push_back({f[0] + off, f[1] + off, f[2] + off});
    m.updateDerived();
    const RayScene scene(m);
    const Config cfg;
    const CameraIntrinsics K = CameraIntrinsics::fromConfig(cfg.camera);
    const CameraPose pose = lookAt(Vec3(0.5, 0, 0), Vec3::Zero(), 0.0);
    const DepthImage depth = DepthRenderer(scene).render(K, pose);
    // Front pole of the far sphere (on the surface up to the tessellation gap, < 0.1 mm).
    const Vec3 hidden = Vec3(-0.1 + 0.03, 0, 0);
    const ContactVisibility v = contactVisibility(hidden, scene, K, pose, depth, cfg.render);
    QVERIFY(v.inFront && v.inImage);
    QVERIFY(!v.rayHit);
    QVERIFY(!v.onDepth);
    const Vec3 front = Vec3(0.1 + 0.03, 0, 0); // front pole of the near sphere
    const ContactVisibility w = contactVisibility(front, scene, K, pose, depth, cfg.render);
    QVERIFY(w.rayHit && w.onDepth && w.visible());
}

void TestLabels::cameraFrameRoundTrip() {
    Scene s;
    // Off-axis camera with roll so that every rotation component matters.
    s.pose = lookAt(Vec3(0.25, 0.2, 0.15), Vec3(0.003, -0.002, 0.001), 0.7);
    s.depth = DepthRenderer(s.scene).render(s.K, s.pose);
    const Vec3 eye = s.pose.T_world_camera.translation();
    const Vec3 p1 = s.surfaceFacing(eye);
    const Vec3 p2 = s.surfaceFacing(-eye); // far side
    GraspCandidate g = candidate(7, {p1, p2});
    g.approach = g.axis.cross(Vec3(0, 0, 1)).normalized();
    g.metrics["ferrari_canny"] = 0.25;
    const auto out = labelView({g}, s.scene, s.K, s.pose, s.depth, s.cfg.render);
    QCOMPARE(int(out.size()), 1);
    const ViewGrasp& vg = out[0];
    QCOMPARE(vg.candidate, 7);
    QCOMPARE(int(vg.contacts.size()), 2);
    QCOMPARE(int(vg.normals.size()), 2);
    QCOMPARE(int(vg.pixels.size()), 2);
    QCOMPARE(int(vg.visibility.size()), 2);
    QVERIFY(vg.visibility[0].visible());
    QVERIFY(!vg.visibility[1].visible());
    const Isometry& T = s.pose.T_world_camera;
    const Mat3 K = s.K.K();
    for (int c = 0; c < 2; ++c) {
        // Projecting the camera-frame contact with K gives the stored pixel exactly.
        const Vec2 uv = s.K.project(vg.contacts[std::size_t(c)]);
        QCOMPARE(uv.x(), vg.pixels[std::size_t(c)].x());
        QCOMPARE(uv.y(), vg.pixels[std::size_t(c)].y());
        const Vec3 h = K * vg.contacts[std::size_t(c)];
        QVERIFY(std::abs(h.x() / h.z() - uv.x()) < 1e-9 && std::abs(h.y() / h.z() - uv.y()) < 1e-9);
        // Back to the world frame.
        QVERIFY((T * vg.contacts[std::size_t(c)] - g.contacts[std::size_t(c)]).norm() < 1e-12);
        QVERIFY((T.linear() * vg.normals[std::size_t(c)] - g.normals[std::size_t(c)]).norm() <
                1e-12);
        QVERIFY(std::abs(vg.normals[std::size_t(c)].norm() - 1.0) < 1e-12);
        // The per-contact flags equal the standalone query.
        const ContactVisibility v = contactVisibility(g.contacts[std::size_t(c)], s.scene, s.K,
                                                      s.pose, s.depth, s.cfg.render);
        QCOMPARE(vg.visibility[std::size_t(c)].rayHit, v.rayHit);
        QCOMPARE(vg.visibility[std::size_t(c)].onDepth, v.onDepth);
    }
    QVERIFY((T.linear() * vg.axis - g.axis).norm() < 1e-12);
    QVERIFY((T.linear() * vg.approach - g.approach).norm() < 1e-12);
    QVERIFY((T * vg.center - g.center).norm() < 1e-12);
    // The visible front contact has camera-frame z equal to the depth at its pixel.
    const Vec2 px = vg.pixels[0];
    QVERIFY(std::abs(s.depth.at(int(px.x()), int(px.y())) - vg.contacts[0].z()) < 1e-3);
}

void TestLabels::visibilityModes() {
    Scene s;
    const Vec3 f1 = s.surfaceFacing(Vec3(0.4, 0.01, 0.0));
    const Vec3 f2 = s.surfaceFacing(Vec3(0.4, -0.01, 0.02));
    const Vec3 b1 = s.surfaceFacing(Vec3(-0.4, 0.0, 0.01));
    const Vec3 b2 = s.surfaceFacing(Vec3(-0.4, 0.02, -0.01));
    const std::vector<GraspCandidate> cands = {candidate(0, {f1, b1}), candidate(1, {b1, b2}),
                                               candidate(2, {f1, f2}), candidate(3, {b2, f2}),
                                               candidate(4, {f2})};
    Config::render_t cfg = s.cfg.render;
    cfg.visibility = "any";
    auto any = labelView(cands, s.scene, s.K, s.pose, s.depth, cfg);
    QCOMPARE(int(any.size()), 4);
    QCOMPARE(any[0].candidate, 0);
    QCOMPARE(any[1].candidate, 2);
    QCOMPARE(any[2].candidate, 3);
    QCOMPARE(any[3].candidate, 4);
    // Per-contact flags are kept for the invisible contact too.
    QVERIFY(any[0].visibility[0].visible() && !any[0].visibility[1].visible());
    QVERIFY(!any[2].visibility[0].visible() && any[2].visibility[1].visible());
    cfg.visibility = "all";
    auto all = labelView(cands, s.scene, s.K, s.pose, s.depth, cfg);
    QCOMPARE(int(all.size()), 2);
    QCOMPARE(all[0].candidate, 2);
    QCOMPARE(all[1].candidate, 4);
    QVERIFY(labelView({}, s.scene, s.K, s.pose, s.depth, cfg).empty());
}

void TestLabels::labellingTimingAndDeterminism() {
    Scene s;
    // 2000 two-contact candidates from random surface points (rays toward the centre).
    Rng rng(5);
    std::vector<GraspCandidate> cands;
    for (int c = 0; c < 2000; ++c) {
        std::vector<Vec3> contacts;
        for (int k = 0; k < 2; ++k) {
            const double z = rng.uniform(-1, 1), az = rng.uniform(0, 2 * kPi);
            const double rr = std::sqrt(1 - z * z);
            contacts.push_back(
                s.surfaceFacing(0.3 * Vec3(rr * std::cos(az), rr * std::sin(az), z)));
        }
        cands.push_back(candidate(c, contacts));
    }
    const auto poses = sampleCameraPoses(Vec3::Zero(), s.cfg.render, 3);
    std::vector<DepthImage> depths;
    for (const auto& p : poses)
        depths.push_back(DepthRenderer(s.scene).render(s.K, p));
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t kept = 0;
    std::vector<std::vector<ViewGrasp>> labels;
    for (std::size_t v = 0; v < poses.size(); ++v) {
        labels.push_back(labelView(cands, s.scene, s.K, poses[v], depths[v], s.cfg.render));
        kept += labels.back().size();
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    qInfo("labelling: %.2f ms for %zu candidates x %zu views (%zu view-grasps kept)", ms,
          cands.size(), poses.size(), kept);
    // A sphere seen from outside shows about half of its surface minus the grazing rim: with
    // "any", a random pair is kept when either contact is visible (~ 1 - 0.55^2).
    QVERIFY(kept > poses.size() * cands.size() / 2);
    QVERIFY(kept < poses.size() * cands.size());
    std::vector<ViewGrasp> one, two;
    tbb::task_arena(1).execute(
        [&] { one = labelView(cands, s.scene, s.K, poses[2], depths[2], s.cfg.render); });
    tbb::task_arena(2).execute(
        [&] { two = labelView(cands, s.scene, s.K, poses[2], depths[2], s.cfg.render); });
    QCOMPARE(one.size(), two.size());
    QCOMPARE(one.size(), labels[2].size());
    for (std::size_t k = 0; k < one.size(); ++k) {
        QCOMPARE(one[k].candidate, two[k].candidate);
        QVERIFY(one[k].contacts == two[k].contacts);
        QVERIFY(one[k].pixels == two[k].pixels);
        for (std::size_t c = 0; c < one[k].visibility.size(); ++c)
            QCOMPARE(one[k].visibility[c].visible(), two[k].visibility[c].visible());
    }
}

QTEST_APPLESS_MAIN(TestLabels)
#include "test_labels.moc"
