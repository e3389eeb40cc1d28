// VacuumGripper::cupPose, the cup the inspector draws: on a box face every ring ray hits, the
// hits lie on the lip circle in one plane (deviation ~0) and the seated lip centre is the
// contact; near an edge exactly the ring points beyond the edge miss and contact_ring fails; for
// every kept and every rejected sample of a real selection the drawn cup reports the filter
// verdict of the selection (one code path); one cup costs far less than a millisecond.
#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/grippers/VacuumGripper.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"
#include "core/sampling/Sampler.h"

#include <QtTest>

#include "support/Fixtures.h"

#include <chrono>
#include <cmath>
#include <memory>

using namespace gf;

namespace {

using gftest::Object;
Object makeObject(TriMesh m, int count) {
    return gftest::makeObject(std::move(m), count, 3);
}

Config vacuumConfig() {
    Config cfg;
    cfg.gripper.type = "vacuum";
    return cfg;
}

GraspCandidate cupAt(const Vec3& p, const Vec3& n) {
    GraspCandidate c;
    c.contacts = {p};
    c.normals = {n};
    c.center = p;
    c.axis = n;
    c.approach = -n;
    return c;
}

} // namespace

class TestVacuumProbe : public QObject {
    Q_OBJECT

private slots:
    // Top face of a 0.2 x 0.2 x 0.06 box (z = 0.03), far from its edges.
    void flatFaceAllHitsCoplanar() {
        const Object o = makeObject(primitives::box(0.2, 0.2, 0.06, 4), 0);
        const Config cfg = vacuumConfig();
        const auto& g = cfg.gripper.vacuum;
        const Vec3 p(0.01, -0.02, 0.03), n(0, 0, 1);
        const CupPose cup = VacuumGripper::cupPose(cupAt(p, n), *o.scene, cfg);
        const CupAnalysis& A = cup.analysis;
        QCOMPARE(A.failedFilter, -1);
        QCOMPARE(int(A.ringHits.size()), g.ring_samples);
        QCOMPARE(int(A.ringStart.size()), g.ring_samples);
        QCOMPARE(A.ringMisses, 0);
        QVERIFY(A.fitted);
        QCOMPARE(cup.lipRadius, g.cup_radius);
        QCOMPARE(cup.shaftLength, g.approach_length);
        QVERIFY((cup.axis - n).norm() < 1e-12 && (cup.contact - p).norm() < 1e-12);
        for (std::size_t k = 0; k < A.ringHits.size(); ++k) {
            QVERIFY(A.ringHit[k]);
            const Vec3& h = A.ringHits[k];
            // On the face, on the lip circle, `compliance` below the lifted ray origin.
            QVERIFY2(std::abs(h.z() - 0.03) < 1e-6, qPrintable(QString::number(h.z(), 'g', 10)));
            QVERIFY(std::abs((h - p).norm() - g.cup_radius) < 1e-6);
            QVERIFY(std::abs(A.ringDistance[k] - g.compliance) < 1e-6);
            QVERIFY((A.ringStart[k] - g.compliance * n - h).norm() < 1e-6);
        }
        // Single-precision rays: coplanar up to float round-off.
        QVERIFY2(A.maxDeviation < 1e-6, qPrintable(QString::number(A.maxDeviation)));
        QVERIFY(A.planeNormal.dot(n) > 1 - 1e-9);
        QVERIFY(std::abs((A.planePoint - p).dot(n)) < 1e-6);
        QVERIFY(A.normalAngle < 0.01);
        // The seated lip sits on the face around the contact.
        QVERIFY((cup.lipCenter - p).norm() < 1e-6);
    }

    // The contact half a cup radius from the edge x = 0.1: the ring points beyond the edge find
    // no surface (misses), those over the face hit it; the cup fails contact_ring, as in the
    // filter.
    void nearAnEdgeSomeMiss() {
        const Object o = makeObject(primitives::box(0.2, 0.2, 0.06, 4), 0);
        const Config cfg = vacuumConfig();
        const auto& g = cfg.gripper.vacuum;
        const Vec3 n(0, 0, 1);
        const Vec3 p(0.1 - 0.5 * g.cup_radius, 0.0, 0.03);
        const CupPose cup = VacuumGripper::cupPose(cupAt(p, n), *o.scene, cfg);
        const CupAnalysis& A = cup.analysis;
        QCOMPARE(A.failedFilter, 0); // contact_ring
        QCOMPARE(int(A.ringHits.size()), g.ring_samples);
        int misses = 0, checked = 0;
        for (std::size_t k = 0; k < A.ringHits.size(); ++k) {
            const double x = A.ringStart[k].x();
            if (std::abs(x - 0.1) < 1e-6)
                continue; // on the edge itself
            ++checked;
            QCOMPARE(bool(A.ringHit[k]), x < 0.1);
            if (!A.ringHit[k]) {
                ++misses;
                // A miss is drawn at the ray's far end, 2 x compliance below its origin.
                QVERIFY((A.ringHits[k] - (A.ringStart[k] - 2 * g.compliance * n)).norm() < 1e-12);
                QVERIFY(std::isinf(A.ringDistance[k]));
            }
        }
        QVERIFY(checked >= g.ring_samples - 2);
        QCOMPARE(A.ringMisses, misses);
        QVERIFY(misses > 0 && misses < g.ring_samples);
        // 60 degrees of the ring either side of +x lie beyond the edge: a third of the ring.
        QVERIFY(std::abs(misses - g.ring_samples / 3.0) <= 2);
        const VacuumGripper vg;
        QCOMPARE(vg.classifyContact(p, n, *o.scene, cfg, nullptr), 0);
        // Far enough inside, the same cup seals.
        const Vec3 inside(0.1 - 1.5 * g.cup_radius, 0.0, 0.03);
        QCOMPARE(VacuumGripper::cupPose(cupAt(inside, n), *o.scene, cfg).analysis.ringMisses, 0);
    }

    void noContactIsNoCup() {
        const Object o = makeObject(primitives::box(0.1, 0.1, 0.1), 0);
        const CupPose cup = VacuumGripper::cupPose(GraspCandidate{}, *o.scene, vacuumConfig());
        QCOMPARE(cup.analysis.failedFilter, 0);
        QVERIFY(cup.analysis.ringHits.empty());
        Config bad = vacuumConfig();
        bad.gripper.vacuum.ring_samples = 2;
        QVERIFY_THROWS_EXCEPTION(
            ConfigError,
            VacuumGripper::cupPose(cupAt(Vec3(0, 0, 0.05), Vec3::UnitZ()), *o.scene, bad));
    }

    // A selection on a cylinder with a shelf-free top, flat caps, a curved side and edges: the
    // drawn cup of every kept candidate passes every filter; every recorded rejection is the
    // first failing filter the cup analysis reports for that sample.
    void agreesWithTheSelection() {
        const Object o = makeObject(primitives::cylinder(0.025, 0.1, 96, 8), 3000);
        Config cfg = vacuumConfig();
        cfg.selection.max_candidates = 0;
        cfg.selection.early_stop = 0;
        const VacuumGripper g;
        const SelectionInput in{*o.mesh, *o.scene, o.samples, cfg, 7, true};
        const SelectionResult res = g.select(in, noTask());
        QVERIFY(res.candidates.size() > 500);
        QVERIFY(res.rejected.size() > 200);
        double total = 0;
        for (const GraspCandidate& c : res.candidates) {
            const auto t0 = std::chrono::steady_clock::now();
            const CupPose cup = VacuumGripper::cupPose(c, *o.scene, cfg);
            total +=
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
            QCOMPARE(cup.analysis.failedFilter, -1);
            QCOMPARE(cup.analysis.ringMisses, 0);
            QVERIFY(cup.analysis.fitted);
            QVERIFY(cup.analysis.maxDeviation <= cfg.gripper.vacuum.max_plane_deviation);
        }
        const double perCup = total / double(res.candidates.size());
        qInfo("cupPose: %.4f ms per cup (%d ring samples)", perCup,
              cfg.gripper.vacuum.ring_samples);
        QVERIFY2(perCup < 1.0, qPrintable(QString::number(perCup)));
        std::vector<int> counts(res.funnel.size(), 0);
        for (const Rejection& r : res.rejected) {
            const SurfaceSample& s = o.samples.samples[std::size_t(r.samples[0])];
            QCOMPARE(r.samples[1], -1);
            const CupPose cup = VacuumGripper::cupPose(cupAt(s.position, s.normal), *o.scene, cfg);
            QCOMPARE(cup.analysis.failedFilter, r.filter);
            QCOMPARE(VacuumGripper::analyzeCup(s.position, s.normal, *o.scene, cfg).failedFilter,
                     r.filter);
            ++counts[std::size_t(r.filter)];
        }
        QVERIFY(counts[0] > 0); // the rims fail the contact ring
    }
};

QTEST_APPLESS_MAIN(TestVacuumProbe)
#include "test_vacuum_probe.moc"
