// Three-finger gripper (docs/DESIGN.md 3.3) and the finger metrics on it (3.4): contacts on a great
// circle of a sphere at 120 deg are force closure, with the Ferrari-Canny epsilon checked against
// an independent facet enumeration and a hand-derived bound; three contacts on one box face are
// not; a cylinder gripped around its side is, from the sides the palm allows; the force-closure
// filter (an LP) decides like Qhull's hull; bounded generation, the cap, determinism across
// thread counts, and an end-to-end export with three contacts per grasp.
#include "core/common/Error.h"
#include "core/common/Rng.h"
#include "core/geometry/RayScene.h"
#include "core/grasp/Wrench.h"
#include "core/grippers/Gripper.h"
#include "core/grippers/ThreeFingerGripper.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"
#include "core/metrics/AnalyticMetrics.h"
#include "core/metrics/Metric.h"
#include "core/pipeline/BatchExporter.h"
#include "core/sampling/Sampler.h"

// TBB before Qt: Qt's `emit` macro breaks tbb/profiling.h.
#include <tbb/task_arena.h>

#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include <QTemporaryDir>
#include <QtTest>

#include "support/CandidateIds.h"
#include "support/DatasetReader.h"
#include "support/Fixtures.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>

using namespace gf;

namespace {

using gftest::makeObject;
using gftest::Object;

Config fingerConfig() {
    Config cfg;
    cfg.gripper.type = "three_finger";
    return cfg;
}

SelectionResult runSelect(const Object& o, const Config& cfg, std::uint64_t seed = 5) {
    const ThreeFingerGripper g;
    const SelectionInput in{*o.mesh, *o.scene, o.samples, cfg, seed, false};
    return g.select(in, noTask());
}

// Independent inradius of conv(points) around the origin (as in test_metrics.cpp): every facet
// hyperplane h.x = 1 is spanned by 6 independent points with all others on the inner side.
double bruteForceInradius(const std::vector<Wrench>& u) {
    const int n = int(u.size());
    double best = std::numeric_limits<double>::infinity();
    int idx[6];
    std::function<void(int, int)> rec = [&](int start, int depth) {
        if (depth == 6) {
            Eigen::Matrix<double, 6, 6> M;
            for (int r = 0; r < 6; ++r)
                M.row(r) = u[std::size_t(idx[r])].transpose();
            Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(M);
            lu.setThreshold(1e-10);
            if (lu.rank() < 6)
                return;
            const Wrench h = lu.solve(Wrench::Ones());
            for (const Wrench& p : u)
                if (p.dot(h) > 1 + 1e-9)
                    return;
            best = std::min(best, 1.0 / h.norm());
            return;
        }
        for (int i = start; i <= n - (6 - depth); ++i) {
            idx[depth] = i;
            rec(i + 1, depth + 1);
        }
    };
    rec(0, 0);
    return std::isfinite(best) ? best : 0.0;
}

GraspCandidate tripleCandidate(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& n) {
    GraspCandidate c;
    c.id = 0;
    c.contacts = {p[0], p[1], p[2]};
    c.normals = {n[0], n[1], n[2]};
    c.samples = {-1, -1, -1};
    c.center = (p[0] + p[1] + p[2]) / 3.0;
    c.axis = (p[1] - p[0]).cross(p[2] - p[0]).normalized();
    return c;
}

double circumradius(const GraspCandidate& c) {
    const Vec3 &p = c.contacts[0], &q = c.contacts[1], &r = c.contacts[2];
    return (q - r).norm() * (p - r).norm() * (p - q).norm() / (2 * (q - p).cross(r - p).norm());
}

} // namespace

class TestThreeFinger : public QObject {
    Q_OBJECT

private slots:
    void registryAndFilters() {
        const auto g = makeGripper("three_finger");
        QVERIFY(g);
        QCOMPARE(g->contactCount(), 3);
        const auto f = g->filters();
        const std::vector<std::string> names = {"triple_search", "triangle_geometry",
                                                "inward_normals", "approach_collision",
                                                "force_closure"};
        QCOMPARE(f.size(), names.size());
        for (std::size_t k = 0; k < names.size(); ++k)
            QCOMPARE(f[k].name, names[k]);
        for (const char* m : {"force_closure", "epsilon", "robust_force_closure", "com_distance"}) {
            const auto gr = findMetric(m)->info().grippers;
            QVERIFY(std::find(gr.begin(), gr.end(), "three_finger") != gr.end());
        }
        for (const char* m : {"min_friction", "seal_quality", "wrench_resistance"}) {
            const auto gr = findMetric(m)->info().grippers;
            QVERIFY(std::find(gr.begin(), gr.end(), "three_finger") == gr.end());
        }
        Config cfg = fingerConfig();
        cfg.gripper.three_finger.friction = 0.8;
        QCOMPARE(gripperFriction(cfg), 0.8);
    }

    void badConfigIsAnError() {
        const Object o = makeObject(primitives::sphere(0.03, 2), 50);
        Config cfg = fingerConfig();
        cfg.gripper.three_finger.max_aperture = 0;
        QVERIFY_THROWS_EXCEPTION(ConfigError, runSelect(o, cfg));
        cfg = fingerConfig();
        cfg.gripper.three_finger.plane_count = 0;
        QVERIFY_THROWS_EXCEPTION(ConfigError, runSelect(o, cfg));
    }

    // Sphere R = 0.03 centred at the COM, contacts R u_k on the equator at 0, 120, 240 deg with
    // radial normals; characteristic length L = R, so torques are (u x f). With point contacts
    // (pad_radius 0) and the exact circular cone (c = 1/sqrt(1+mu^2)), the support of the
    // wrench set in the unit direction d = (-e ex, b ex) (force along -x, torque about x,
    // e^2 + b^2 = 1) is max(c e, -c e / 2 + (sqrt3/2) c mu) [contact 0: normal part c e, no
    // tangential part; contacts 1, 2: normal part -c e / 2, tangential projection of norm
    // sqrt3/2]; at e = mu / sqrt3 both equal c mu / sqrt3 = 0.2582 (mu 0.5), an upper bound of
    // epsilon for any linearization (the m-edge cones lie inside the circular ones). The exact
    // 8-edge value comes from an independent facet enumeration; finer cones approach the bound
    // (32 edges: within 1%).
    void sphereGreatCircleIsForceClosure() {
        const double R = 0.03, mu = 0.5;
        const Object o = makeObject(primitives::sphere(R, 4), 0);
        Config cfg = fingerConfig();
        cfg.metrics.epsilon.pad_radius = 0;
        std::array<Vec3, 3> p, n;
        for (int k = 0; k < 3; ++k) {
            const double a = 2 * kPi * k / 3;
            const Vec3 u(std::cos(a), std::sin(a), 0);
            p[std::size_t(k)] = R * u;
            n[std::size_t(k)] = u;
        }
        const ThreeFingerGripper g;
        GraspCandidate out;
        QCOMPARE(g.classifyTriple(p, n, *o.scene, *o.mesh, cfg, &out), -1);
        QCOMPARE(int(out.contacts.size()), 3);
        QVERIFY((out.axis - Vec3::UnitZ()).norm() < 1e-12);
        QVERIFY(out.freeApproaches == (std::vector<int>{0, 1}));
        QVERIFY((out.approach - Vec3::UnitZ()).norm() < 1e-12);
        QVERIFY(out.center.norm() < 1e-12);

        QVERIFY(std::abs(o.mesh->mass.characteristicLength - R) < 1e-12);
        QVERIFY(o.mesh->mass.com.norm() < 1e-12);
        std::vector<GraspCandidate> cands = {out};
        evaluateMetrics(cands, "three_finger", MetricContext{*o.mesh, *o.scene, cfg, 7});
        const auto& m = cands[0].metrics;
        QCOMPARE(m.size(), std::size_t(4));
        QCOMPARE(m.at("force_closure"), 1.0);
        QVERIFY(m.at("com_distance") < 1e-12);
        QVERIFY(m.at("robust_force_closure") >= 0.8);
        const double c = 1 / std::sqrt(1 + mu * mu), bound = c * mu / std::sqrt(3.0);
        const double eps = m.at("epsilon");
        const std::vector<Vec3> inward = {-n[0], -n[1], -n[2]};
        const double brute =
            bruteForceInradius(contactWrenches({p[0], p[1], p[2]}, inward, mu, 8, Vec3::Zero(), R));
        QVERIFY2(std::abs(eps - brute) < 1e-9,
                 qPrintable(QString("epsilon %1 brute %2").arg(eps).arg(brute)));
        QVERIFY2(eps <= bound + 1e-12 && eps >= 0.9 * bound,
                 qPrintable(QString("eps %1, bound %2").arg(eps).arg(bound)));
        // Finer cones approach the circular-cone value from below.
        const double eps32 =
            epsilonQuality(contactWrenches({p[0], p[1], p[2]}, inward, mu, 32, Vec3::Zero(), R));
        QVERIFY2(eps32 > eps && eps32 <= bound + 1e-12 && eps32 >= 0.99 * bound,
                 qPrintable(QString("eps32 %1 eps %2 bound %3").arg(eps32).arg(eps).arg(bound)));
        // Frictionless fingers cannot hold anything.
        QVERIFY(!pointContactForceClosure({p[0], p[1], p[2]}, inward, 0.0, 8, Vec3::Zero(), R));
    }

    // The force_closure filter (the LP test) decides like Qhull's hull. Contacts at 120 deg on a
    // great circle of the sphere (in a random plane) with the normals tilted, all in the same
    // sense, by up to atan mu, between two cone edges: they pass inward_normals, and force closure
    // then decides, because the 8-edge cones (inscribed in the circular ones) reach atan mu only
    // along their edges. The filter's verdict (-1: passed, 4: rejected by force_closure) must
    // equal "epsilonQualityHull > 0" for the hard-finger wrenches, except in the tolerance band
    // (epsilon within (0, 2e-9 s]); and every candidate of a whole selection must be in force
    // closure by Qhull too.
    void forceClosureFilterAgreesWithHull() {
        const double R = 0.03;
        const Object o = makeObject(primitives::sphere(R, 4), 0);
        const ThreeFingerGripper g;
        Rng rng(4242);
        int passed = 0, rejected = 0, band = 0;
        for (int trial = 0; trial < 300; ++trial) {
            const double mu = trial % 3 == 0 ? 0.2 : trial % 3 == 1 ? 0.5 : 1.0;
            Config cfg = fingerConfig();
            cfg.gripper.three_finger.friction = mu;
            const Vec3 axis = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
            const Vec3 e1 = anyPerpendicular(axis), e2 = axis.cross(e1);
            const double tilt = std::atan(mu) * rng.uniform(0.7, 1.0) * (1 - 1e-9);
            // The cones' first edge points along the plane's normal (docs/METRICS.md), so an
            // in-plane tilt meets an edge exactly; tilting between two edges (by phi towards the
            // normal) is where the linearisation decides.
            const double phi = kPi / 8 * rng.uniform(0.5, 1.0);
            std::array<Vec3, 3> p, n;
            std::vector<Vec3> inward;
            for (int k = 0; k < 3; ++k) {
                const double a = 2 * kPi * k / 3;
                const Vec3 u = std::cos(a) * e1 + std::sin(a) * e2, t = axis.cross(u);
                p[std::size_t(k)] = R * u;
                const Vec3 d = std::cos(phi) * t + std::sin(phi) * axis;
                inward.push_back(-u * std::cos(tilt) + d * std::sin(tilt));
                n[std::size_t(k)] = -inward.back();
            }
            const int verdict = g.classifyTriple(p, n, *o.scene, *o.mesh, cfg, nullptr);
            QVERIFY2(verdict == -1 || verdict == 4, qPrintable(QString::number(verdict)));
            // The filter orients the cones by the contact plane's normal (docs/METRICS.md).
            const auto w = contactWrenches({p[0], p[1], p[2]}, inward, mu, 8, o.mesh->mass.com,
                                           torqueLength(*o.mesh), axis);
            const double eps = epsilonQualityHull(w);
            double s = 0;
            for (const Wrench& x : w)
                s = std::max(s, x.norm());
            if (eps > 0 && eps <= 2 * kForceClosureTolerance * s) {
                ++band; // either answer is right in the tolerance band
                continue;
            }
            QVERIFY2(
                (verdict == -1) == (eps > 0),
                qPrintable(
                    QString("trial %1: filter %2, qhull eps %3").arg(trial).arg(verdict).arg(eps)));
            (verdict == -1 ? passed : rejected)++;
        }
        qInfo("force closure passed %d, rejected %d, in the band %d", passed, rejected, band);
        QVERIFY2(passed > 20 && rejected > 20 && band <= 3,
                 qPrintable(
                     QString("passed %1 rejected %2 band %3").arg(passed).arg(rejected).arg(band)));

        for (TriMesh m :
             {primitives::box(0.05, 0.05, 0.05), primitives::cylinder(0.025, 0.1, 64)}) {
            const Object obj = makeObject(std::move(m), 400);
            Config cfg = fingerConfig();
            cfg.selection.max_candidates = 0;
            const SelectionResult res = runSelect(obj, cfg);
            QVERIFY(!res.candidates.empty());
            for (const GraspCandidate& c : res.candidates) {
                std::vector<Vec3> inward;
                for (const Vec3& x : c.normals)
                    inward.push_back(-x);
                QVERIFY(epsilonQualityHull(
                            contactWrenches(c.contacts, inward, cfg.gripper.three_finger.friction,
                                            8, obj.mesh->mass.com, torqueLength(*obj.mesh))) > 0);
            }
        }
    }

    // Three contacts on the top face of a box push in the same direction: the inward normals
    // are perpendicular to the directions to the centroid, and the wrenches lie in a half-space.
    void threeContactsOnOneFaceAreNot() {
        const Object o = makeObject(primitives::box(0.1, 0.1, 0.1), 0);
        Config cfg = fingerConfig();
        std::array<Vec3, 3> p, n;
        for (int k = 0; k < 3; ++k) {
            const double a = 2 * kPi * k / 3;
            p[std::size_t(k)] = Vec3(0.02 * std::cos(a), 0.02 * std::sin(a), 0.05);
            n[std::size_t(k)] = Vec3::UnitZ();
        }
        const ThreeFingerGripper g;
        QCOMPARE(g.classifyTriple(p, n, *o.scene, *o.mesh, cfg, nullptr), 2); // inward_normals
        std::vector<GraspCandidate> cands = {tripleCandidate(p, n)};
        evaluateMetrics(cands, "three_finger", MetricContext{*o.mesh, *o.scene, cfg, 7});
        QCOMPARE(cands[0].metrics.at("force_closure"), 0.0);
        QCOMPARE(cands[0].metrics.at("epsilon"), 0.0);
        QCOMPARE(cands[0].metrics.at("robust_force_closure"), 0.0);
        // Collinear contacts fail the triangle filter; a triangle wider than the aperture too.
        const std::array<Vec3, 3> line = {Vec3(-0.05, 0, 0), Vec3(0, 0, 0), Vec3(0.05, 0, 0)};
        QCOMPARE(g.classifyTriple(line, n, *o.scene, *o.mesh, cfg, nullptr), 1);
        std::array<Vec3, 3> wide = p;
        for (Vec3& x : wide)
            x *= 4;
        QCOMPARE(g.classifyTriple(wide, n, *o.scene, *o.mesh, cfg, nullptr), 1);
    }

    // Cylinder r 0.025, h 0.1 (caps at z = +-0.05), contacts around the side at 120 deg. At
    // mid-height the palm (finger_length 0.06 behind the contact plane) clears the caps from
    // both sides; at z = 0.03 only the approach from above (along -z, palm at z = 0.09) is free.
    void cylinderGrippedAroundItsSide() {
        const double r = 0.025;
        const Object o = makeObject(primitives::cylinder(r, 0.1, 64), 0);
        Config cfg = fingerConfig();
        const ThreeFingerGripper g;
        for (double z : {0.0, 0.03}) {
            std::array<Vec3, 3> p, n;
            for (int k = 0; k < 3; ++k) {
                const double a = 2 * kPi * k / 3 + 0.1;
                const Vec3 u(std::cos(a), std::sin(a), 0);
                const RayHit h = o.scene->intersect(Vec3(0, 0, z), u);
                QVERIFY(h.hit && std::abs(h.t - r) < 1e-3);
                p[std::size_t(k)] = Vec3(0, 0, z) + h.t * u;
                n[std::size_t(k)] = h.normal;
            }
            GraspCandidate out;
            QCOMPARE(g.classifyTriple(p, n, *o.scene, *o.mesh, cfg, &out), -1);
            QVERIFY((out.axis - Vec3::UnitZ()).norm() < 1e-9);
            if (z == 0.0) {
                QVERIFY(out.freeApproaches == (std::vector<int>{0, 1}));
            } else {
                QVERIFY(out.freeApproaches == std::vector<int>{1});
                QVERIFY((out.approach + Vec3::UnitZ()).norm() < 1e-12);
            }
            std::vector<GraspCandidate> cands = {out};
            evaluateMetrics(cands, "three_finger", MetricContext{*o.mesh, *o.scene, cfg, 7});
            QCOMPARE(cands[0].metrics.at("force_closure"), 1.0);
            QVERIFY(cands[0].metrics.at("epsilon") > 0.01);
            // The approach axis (z through the centroid (0, 0, z)) passes through the COM.
            QVERIFY(cands[0].metrics.at("com_distance") < 1e-3);
        }
        // Fingers too short for the palm to clear the top cap from above at z = 0.03 either
        // way: both sides blocked when the palm must sit inside the cylinder.
        cfg.gripper.three_finger.finger_length = 0.01;
        std::array<Vec3, 3> p, n;
        for (int k = 0; k < 3; ++k) {
            const double a = 2 * kPi * k / 3 + 0.1;
            const Vec3 u(std::cos(a), std::sin(a), 0);
            const RayHit h = o.scene->intersect(Vec3::Zero(), u);
            p[std::size_t(k)] = h.t * u;
            n[std::size_t(k)] = h.normal;
        }
        QCOMPARE(g.classifyTriple(p, n, *o.scene, *o.mesh, cfg, nullptr), 3);
    }

    // Selection on a sphere: every candidate is a valid triple; generation is bounded by
    // 2 x plane_count triples per sample; the cap and the early stop bound the output.
    void selectionIsBoundedAndConsistent() {
        const Object o = makeObject(primitives::sphere(0.03, 3), 1000);
        Config cfg = fingerConfig();
        cfg.selection.max_candidates = 50;
        const SelectionResult res = runSelect(o, cfg);
        const auto& tf = cfg.gripper.three_finger;
        QCOMPARE(int(res.funnel.size()), 5);
        for (int k = 0; k + 1 < 5; ++k)
            QCOMPARE(res.funnel[std::size_t(k)].out, res.funnel[std::size_t(k) + 1].in);
        QVERIFY(res.funnel[0].out <= 2LL * tf.plane_count * res.funnel[0].in);
        QCOMPARE(res.funnel[4].out, res.survivedBeforeCap);
        QVERIFY(res.earlyStopped);
        QVERIFY(res.funnel[0].in < 1000);
        QVERIFY(res.survivedBeforeCap >= 200);
        QCOMPARE(int(res.candidates.size()), 50);
        gftest::checkIdsAndOrder(res);
        const double cosMu = 1 / std::sqrt(1 + tf.friction * tf.friction);
        for (std::size_t i = 0; i < res.candidates.size(); ++i) {
            const GraspCandidate& c = res.candidates[i];
            QCOMPARE(int(c.contacts.size()), 3);
            QCOMPARE(int(c.samples.size()), 3);
            const SurfaceSample& s = o.samples.samples[std::size_t(c.samples[0])];
            QVERIFY((s.position - c.contacts[0]).norm() == 0);
            QVERIFY(circumradius(c) <= tf.max_aperture);
            for (int k = 0; k < 3; ++k) {
                const Vec3 toC = (c.center - c.contacts[std::size_t(k)]).normalized();
                QVERIFY(-c.normals[std::size_t(k)].dot(toC) >= cosMu - 1e-12);
                QVERIFY(std::abs(c.contacts[std::size_t(k)].norm() - 0.03) < 1e-3);
            }
            QVERIFY(!c.freeApproaches.empty());
            QVERIFY(std::abs(std::abs(c.approach.dot(c.axis)) - 1) < 1e-12);
        }
        // No cap: every survivor is kept.
        Config all = cfg;
        all.selection.max_candidates = 0;
        const Object small = makeObject(primitives::sphere(0.03, 3), 100);
        const SelectionResult full = runSelect(small, all);
        QVERIFY(!full.earlyStopped);
        QCOMPARE((long long)full.candidates.size(), full.survivedBeforeCap);
        QVERIFY(full.funnel[0].out <= 2LL * tf.plane_count * 100);
    }

    void deterministicAcrossThreadCounts() {
        const Object o = makeObject(primitives::cylinder(0.025, 0.1, 64), 1000);
        Config cfg = fingerConfig();
        cfg.selection.max_candidates = 60;
        cfg.metrics.robust_force_closure.samples = 10;
        auto run = [&](int threads) {
            SelectionResult r;
            tbb::task_arena arena(threads);
            arena.execute([&] {
                r = runSelect(o, cfg, 11);
                evaluateMetrics(r.candidates, "three_finger",
                                MetricContext{*o.mesh, *o.scene, cfg, 12});
            });
            return r;
        };
        const SelectionResult a = run(1), b = run(2);
        QVERIFY(!a.candidates.empty());
        QCOMPARE(a.survivedBeforeCap, b.survivedBeforeCap);
        QCOMPARE(a.candidates.size(), b.candidates.size());
        for (std::size_t i = 0; i < a.candidates.size(); ++i) {
            QVERIFY(a.candidates[i].contacts == b.candidates[i].contacts);
            QVERIFY(a.candidates[i].freeApproaches == b.candidates[i].freeApproaches);
            QVERIFY(a.candidates[i].metrics == b.candidates[i].metrics);
            QCOMPARE(a.candidates[i].metrics.size(), std::size_t(4));
        }
        for (std::size_t k = 0; k < a.funnel.size(); ++k)
            QCOMPARE(a.funnel[k].out, b.funnel[k].out);
    }

    // Headless export of the demo shapes: three contacts per candidate and per image grasp,
    // three pixels and flags, at least one visible (policy any), only finger metrics listed.
    void endToEndExport() {
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        Config cfg = fingerConfig();
        cfg.sampling.count = 300;
        cfg.selection.max_candidates = 100;
        cfg.metrics.robust_force_closure.samples = 5;
        cfg.render.views = 2;
        cfg.camera.width = 160;
        cfg.camera.height = 120;
        cfg.camera.fx = cfg.camera.fy = 150;
        ExportOptions opts;
        opts.output = dir.path().toStdString();
        opts.jobs = 2;
        const ExportSummary sum = runExport(cfg, demoObjects(), opts);
        QCOMPARE(sum.failed, 0);
        QCOMPARE(sum.done, 3);
        QVERIFY(sum.grasps > 0);
        std::ifstream f(sum.dataset);
        const nlohmann::json doc = nlohmann::json::parse(f);
        std::vector<std::string> names;
        for (const auto& m : doc["metrics"])
            names.push_back(m["name"]);
        QVERIFY((names == std::vector<std::string>{"force_closure", "epsilon",
                                                   "robust_force_closure", "com_distance"}));
        long long grasps = 0;
        for (const auto& o : doc["objects"]) {
            const gftest::Labels L = gftest::readLabelFile(
                dir.filePath(QString::fromStdString(o["labels"]["path"])).toStdString());
            QCOMPARE(L.gripper, std::string("three_finger"));
            QVERIFY(!L.candidates.empty());
            for (const auto& c : L.candidates) {
                QCOMPARE(int(c.contacts.size()), 3);
                QCOMPARE(int(c.normals.size()), 3);
                QVERIFY(!c.hasWidth && c.mode.empty());
                QCOMPARE(c.metrics.at("force_closure"), 1.0);
            }
            for (const auto& v : L.views) {
                QVERIFY(QFile::exists(dir.filePath(QString::fromStdString(v.png))));
                for (const auto& g : v.grasps) {
                    QCOMPARE(int(g.pixels.size()), 3);
                    QCOMPARE(int(g.visible.size()), 3);
                    bool any = false;
                    for (bool b : g.visible)
                        any = any || b;
                    QVERIFY(any);
                    ++grasps;
                }
            }
        }
        QCOMPARE(grasps, sum.grasps);
    }
};

QTEST_APPLESS_MAIN(TestThreeFinger)
#include "test_three_finger.moc"
