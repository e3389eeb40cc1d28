// Vacuum gripper (docs/DESIGN.md 3.3) and its metrics (3.4) on shapes with known answers: a large
// box face seals everywhere at least one cup radius from its edges and nowhere closer; on a sphere
// the plane deviation is the sagitta R - sqrt(R^2 - r^2) ~ r^2/2R and crosses max_plane_deviation
// at r = sqrt(2 R d - d^2); a cup over a hole fails the ring; a shelf above a plate blocks the
// approach; seal_quality, wrench_resistance and com_distance against hand-computed values;
// determinism across thread counts; an end-to-end export with one contact per grasp.
#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/grippers/Gripper.h"
#include "core/grippers/VacuumGripper.h"
#include "core/grippers/internal/SelectionDriver.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"
#include "core/metrics/Metric.h"
#include "core/metrics/VacuumMetrics.h"
#include "core/pipeline/BatchExporter.h"
#include "core/sampling/Sampler.h"

// TBB before Qt: Qt's `emit` macro breaks tbb/profiling.h.
#include <tbb/task_arena.h>

#include <nlohmann/json.hpp>

#include <QTemporaryDir>
#include <QtTest>

#include "support/CandidateIds.h"
#include "support/DatasetReader.h"
#include "support/Fixtures.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <set>

using namespace gf;

namespace {

using gftest::makeObject;
using gftest::Object;

Config vacuumConfig() {
    Config cfg;
    cfg.gripper.type = "vacuum";
    cfg.metrics.enabled = {"seal_quality", "wrench_resistance", "com_distance"};
    return cfg;
}

SelectionResult runSelect(const Object& o, const Config& cfg, std::uint64_t seed = 5,
                          bool keepRejected = false) {
    const VacuumGripper g;
    const SelectionInput in{*o.mesh, *o.scene, o.samples, cfg, seed, keepRejected};
    return g.select(in, noTask());
}

TriMesh translated(TriMesh m, const Vec3& t) {
    for (Vec3& v : m.vertices)
        v += t;
    return m;
}

TriMesh merged(const TriMesh& a, const TriMesh& b) {
    TriMesh m = a;
    const int off = int(a.vertices.size());
    m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
    for (Face f : b.faces) {
        for (int& k : f)
            k += off;
        m.faces.push_back(f);
    }
    m.updateDerived();
    return m;
}

/// Distance of a point on an axis-aligned box face (half extents h) to that face's boundary.
double edgeDistance(const Vec3& p, const Vec3& n, const Vec3& h) {
    double d = 1e9;
    for (int a = 0; a < 3; ++a)
        if (std::abs(n[a]) < 0.5)
            d = std::min(d, h[a] - std::abs(p[a]));
    return d;
}

void checkFunnel(const SelectionResult& r) {
    QCOMPARE(int(r.funnel.size()), 4);
    for (int k = 0; k + 1 < 4; ++k)
        QCOMPARE(r.funnel[std::size_t(k)].out, r.funnel[std::size_t(k) + 1].in);
    QCOMPARE(r.funnel[3].out, r.survivedBeforeCap);
    gftest::checkIdsAndOrder(r);
    for (const GraspCandidate& c : r.candidates)
        QCOMPARE(c.id, selection::candidateId("vacuum", {{c.samples[0], -1, -1}, 0}));
}

} // namespace

class TestVacuum : public QObject {
    Q_OBJECT

private slots:
    void registryAndFilters() {
        const auto g = makeGripper("vacuum");
        QVERIFY(g);
        QCOMPARE(g->name(), std::string("vacuum"));
        QCOMPARE(g->contactCount(), 1);
        const auto f = g->filters();
        QCOMPARE(int(f.size()), 4);
        QCOMPARE(f[0].name, std::string("contact_ring"));
        QCOMPARE(f[1].name, std::string("plane_fit"));
        QCOMPARE(f[2].name, std::string("normal_angle"));
        QCOMPARE(f[3].name, std::string("approach_collision"));
        const auto types = gripperTypes();
        QVERIFY(std::find(types.begin(), types.end(), "vacuum") != types.end());
        for (const char* m : {"seal_quality", "wrench_resistance", "com_distance"}) {
            const Metric* metric = findMetric(m);
            QVERIFY(metric);
            const auto gr = metric->info().grippers;
            QVERIFY(std::find(gr.begin(), gr.end(), "vacuum") != gr.end());
        }
        // Friction metrics do not apply to a cup.
        for (const char* m : {"force_closure", "min_friction", "epsilon", "robust_force_closure"}) {
            const auto gr = findMetric(m)->info().grippers;
            QVERIFY(std::find(gr.begin(), gr.end(), "vacuum") == gr.end());
        }
    }

    void badConfigIsAnError() {
        const Object o = makeObject(primitives::box(0.1, 0.1, 0.1), 50);
        Config cfg = vacuumConfig();
        cfg.gripper.vacuum.cup_radius = 0;
        QVERIFY_THROWS_EXCEPTION(ConfigError, runSelect(o, cfg));
        cfg = vacuumConfig();
        cfg.gripper.vacuum.ring_samples = 2;
        QVERIFY_THROWS_EXCEPTION(ConfigError, runSelect(o, cfg));
        cfg = vacuumConfig();
        cfg.gripper.vacuum.compliance = 0;
        QVERIFY_THROWS_EXCEPTION(ConfigError, runSelect(o, cfg));
    }

    // Box 0.2 x 0.2 x 0.06: a sample at least one cup radius (plus a hair) from its face's edges
    // seals, and its cup sits exactly `compliance` below every lifted ring point (seal_quality
    // 1); a sample closer than the ring's reach r cos(pi/K) fails the contact ring.
    void flatFaceSealsAwayFromEdges() {
        const Vec3 h(0.1, 0.1, 0.03);
        const Object o =
            makeObject(primitives::box(2 * h.x(), 2 * h.y(), 2 * h.z(), 4), 3000, 1, 10.0);
        Config cfg = vacuumConfig();
        cfg.selection.max_candidates = 0;
        cfg.selection.early_stop = 0;
        const double r = cfg.gripper.vacuum.cup_radius;
        const double reach = r * std::cos(kPi / cfg.gripper.vacuum.ring_samples);
        const SelectionResult res = runSelect(o, cfg, 5, true);
        checkFunnel(res);
        QCOMPARE(res.funnel[0].in, (long long)o.samples.samples.size());
        QVERIFY(!res.earlyStopped);
        std::vector<int> kept(o.samples.samples.size(), 0);
        for (const GraspCandidate& c : res.candidates)
            kept[std::size_t(c.samples[0])] = 1;
        std::vector<int> filter(o.samples.samples.size(), -1);
        for (const Rejection& rj : res.rejected)
            filter[std::size_t(rj.samples[0])] = rj.filter;
        int inner = 0, near = 0;
        for (std::size_t i = 0; i < o.samples.samples.size(); ++i) {
            const SurfaceSample& s = o.samples.samples[i];
            const double d = edgeDistance(s.position, s.normal, h);
            if (d > r + 1e-6) {
                QVERIFY2(kept[i],
                         qPrintable(QString("sample %1 at %2 from the edge").arg(i).arg(d)));
                ++inner;
            } else if (d < reach - 1e-6) {
                QVERIFY(!kept[i]);
                QCOMPARE(filter[i], 0); // contact_ring
                ++near;
            }
        }
        QVERIFY(inner > 1000 && near > 500);
        QCOMPARE(res.funnel[1].in, res.funnel[3].out); // flat: nothing fails after the ring

        // Metrics on the kept candidates, against hand-computed values.
        std::vector<GraspCandidate> cands = res.candidates;
        evaluateMetrics(cands, "vacuum", MetricContext{*o.mesh, *o.scene, cfg, 3});
        const double m = o.mesh->mass.mass; // 10 kg/m^3 x 0.2 x 0.2 x 0.06 = 0.024 kg
        QVERIFY(std::abs(m - 0.024) < 1e-9);
        const Vec3 com = o.mesh->mass.com;
        QVERIFY(com.norm() < 1e-9);
        const double limit = cfg.gripper.vacuum.suction_force * r;
        double minW = 1;
        for (const GraspCandidate& c : cands) {
            QCOMPARE(c.metrics.size(), std::size_t(3));
            // Embree's rays are single precision: 1 up to float round-off.
            QVERIFY(std::abs(c.metrics.at("seal_quality") - 1.0) < 1e-4);
            const Vec3 p = c.contacts[0], n = c.normals[0];
            const double w = 1 - std::min(1.0, m * 9.81 * (p - com).norm() / limit);
            QVERIFY(std::abs(c.metrics.at("wrench_resistance") - w) < 1e-12);
            minW = std::min(minW, w);
            // Cup axis = the normal line through p: distance of the COM from it.
            const Vec3 d = com - p;
            QVERIFY(std::abs(c.metrics.at("com_distance") - (d - n * n.dot(d)).norm()) < 1e-12);
            QVERIFY(std::abs(c.approach.dot(n) + 1) < 1e-12 && (c.axis - n).norm() < 1e-12);
            QVERIFY(c.mode.empty() && c.freeApproaches == std::vector<int>{0});
        }
        QVERIFY(minW > 0 && minW < 0.9); // a real range, not saturated
    }

    // Sphere R = 0.05 (20480 triangles), cup along the exact radial direction: the ring hits lie
    // on a circle the sagitta s(r) = R - sqrt(R^2 - r^2) below the surface point under the cup
    // centre, so the plane deviation is s(r); it reaches d = max_plane_deviation = 2 mm at
    // r* = sqrt(2 R d - d^2) = 0.014 m (the small-angle form r^2/2R gives 0.01414).
    void sphereDeviationIsTheSagitta() {
        const double R = 0.05;
        const Object o = makeObject(primitives::sphere(R, 5), 0);
        Config cfg = vacuumConfig();
        const double dmax = cfg.gripper.vacuum.max_plane_deviation, c = 0.005;
        cfg.gripper.vacuum.compliance = c;
        const Vec3 u = Vec3(0.3, -0.5, 0.8).normalized();
        const RayHit hit = o.scene->intersect(Vec3::Zero(), u);
        QVERIFY(hit.hit);
        const Vec3 p = hit.t * u;
        double prev = 0;
        for (double r : {0.004, 0.008, 0.012, 0.016, 0.02}) {
            cfg.gripper.vacuum.cup_radius = r;
            const CupAnalysis A = VacuumGripper::analyzeCup(p, u, *o.scene, cfg, true);
            const double s = R - std::sqrt(R * R - r * r);
            QVERIFY2(std::abs(A.maxDeviation - s) < 3e-5,
                     qPrintable(QString("r %1: deviation %2, sagitta %3 (~r^2/2R %4)")
                                    .arg(r)
                                    .arg(A.maxDeviation)
                                    .arg(s)
                                    .arg(r * r / (2 * R))));
            QVERIFY(A.maxDeviation > prev);
            prev = A.maxDeviation;
            QVERIFY(A.normalAngle < 0.5);
            // Coplanar ring: residual ~0; the lip compresses by s everywhere: seal = 1 - s/c.
            QVERIFY(A.meanSquaredResidual < 1e-9);
            GraspCandidate cand;
            cand.contacts = {p};
            cand.normals = {u};
            cand.center = p;
            cand.axis = u;
            const double seal = findMetric("seal_quality")
                                    ->evaluate(cand, MetricContext{*o.mesh, *o.scene, cfg, 1});
            QVERIFY2(std::abs(seal - (1 - s / c)) < 0.01,
                     qPrintable(QString("seal %1 vs %2").arg(seal).arg(1 - s / c)));
        }
        const double rStar = std::sqrt(2 * R * dmax - dmax * dmax);
        QVERIFY(std::abs(rStar - 0.014) < 1e-12);
        const VacuumGripper g;
        cfg.gripper.vacuum.cup_radius = 0.97 * rStar;
        GraspCandidate out;
        QCOMPARE(g.classifyContact(p, u, *o.scene, cfg, &out), -1);
        QCOMPARE(int(out.contacts.size()), 1);
        cfg.gripper.vacuum.cup_radius = 1.03 * rStar;
        QCOMPARE(g.classifyContact(p, u, *o.scene, cfg, nullptr), 1); // plane_fit
        // A sagitta beyond the compliance (s(0.03) = 0.01 > c): the ring rays miss.
        cfg.gripper.vacuum.cup_radius = 0.03;
        QCOMPARE(g.classifyContact(p, u, *o.scene, cfg, nullptr), 0);
        // A looser deviation limit lets the 1.03 r* cup pass again.
        cfg.gripper.vacuum.cup_radius = 1.03 * rStar;
        cfg.gripper.vacuum.max_plane_deviation = 0.0025;
        QCOMPARE(g.classifyContact(p, u, *o.scene, cfg, nullptr), -1);
        // A tilted cup axis (25 deg off the normal) fails normal_angle (20 deg).
        cfg.gripper.vacuum.cup_radius = 0.005;
        const Vec3 t = u.cross(Vec3::UnitZ()).normalized();
        const Vec3 tilted = (std::cos(degToRad(25)) * u + std::sin(degToRad(25)) * t).normalized();
        QCOMPARE(g.classifyContact(p, tilted, *o.scene, cfg, nullptr), 2);
    }

    // Frame 0.1 x 0.1 x 0.01 with a 0.02 square hole: cups whose ring overlaps the hole fail the
    // contact ring; the selection keeps only cups at least one radius from the hole and the rim.
    void cupOverAHoleFails() {
        const double side = 0.1, hole = 0.02, th = 0.01;
        const Object o = makeObject(primitives::plateWithHole(side, th, hole), 2000);
        Config cfg = vacuumConfig();
        const double r = cfg.gripper.vacuum.cup_radius;
        const VacuumGripper g;
        const Vec3 up(0, 0, 1);
        QCOMPARE(g.classifyContact(Vec3(0.015, 0, th / 2), up, *o.scene, cfg, nullptr), 0);
        QCOMPARE(g.classifyContact(Vec3(0.0, -0.014, -th / 2), -up, *o.scene, cfg, nullptr), 0);
        QCOMPARE(g.classifyContact(Vec3(0, 0, th / 2), up, *o.scene, cfg, nullptr), 0);
        QCOMPARE(g.classifyContact(Vec3(0.033, 0.0, th / 2), up, *o.scene, cfg, nullptr), -1);
        cfg.selection.max_candidates = 0;
        cfg.selection.early_stop = 0;
        const SelectionResult res = runSelect(o, cfg);
        checkFunnel(res);
        QVERIFY(res.candidates.size() > 100);
        for (const GraspCandidate& c : res.candidates) {
            const Vec3& p = c.contacts[0];
            QVERIFY(std::abs(std::abs(c.normals[0].z()) - 1) < 1e-9); // top or bottom face
            // Euclidean distance to the hole square, Chebyshev distance to the rim; the discrete
            // ring reaches r cos(pi / K) between its points.
            const double dx = std::max(std::abs(p.x()) - hole / 2, 0.0);
            const double dy = std::max(std::abs(p.y()) - hole / 2, 0.0);
            const double cheb = std::max(std::abs(p.x()), std::abs(p.y()));
            // Facing a side of the hole the ring's reach is r cos(pi/K); a 90-degree corner of
            // the hole can poke up to ~ pi r / K between two ring points unseen.
            const double bound = (dx == 0 || dy == 0) ? r * std::cos(kPi / 32) : r * (1 - kPi / 32);
            QVERIFY2(std::hypot(dx, dy) >= bound - 1e-6,
                     qPrintable(QString("%1 %2 %3").arg(p.x()).arg(p.y()).arg(p.z())));
            QVERIFY(side / 2 - cheb >= r * std::cos(kPi / 32) - 1e-6);
        }
    }

    // A plate with a shelf 4 cm above it: cups under the shelf are blocked on their way in, cups
    // in the open are not; a shorter approach_length slips under the shelf.
    void shelfBlocksTheApproach() {
        const TriMesh base = primitives::box(0.2, 0.2, 0.02); // top at z = 0.01
        const TriMesh shelf = translated(primitives::box(0.08, 0.08, 0.01), Vec3(0, 0, 0.055));
        const Object o = makeObject(merged(base, shelf), 0);
        Config cfg = vacuumConfig();
        const VacuumGripper g;
        const Vec3 up(0, 0, 1);
        QCOMPARE(g.classifyContact(Vec3(0.0, 0.0, 0.01), up, *o.scene, cfg, nullptr), 3);
        // The ring alone reaches under the shelf's edge (at x = 0.04): still blocked.
        QCOMPARE(g.classifyContact(Vec3(0.048, 0.0, 0.01), up, *o.scene, cfg, nullptr), 3);
        QCOMPARE(g.classifyContact(Vec3(0.052, 0.0, 0.01), up, *o.scene, cfg, nullptr), -1);
        cfg.gripper.vacuum.approach_length = 0.03; // shelf bottom at z = 0.05: 4 cm above
        QCOMPARE(g.classifyContact(Vec3(0.0, 0.0, 0.01), up, *o.scene, cfg, nullptr), -1);
    }

    void deterministicAcrossThreadCounts() {
        const Object o = makeObject(primitives::sphere(0.03, 3), 2000);
        Config cfg = vacuumConfig();
        cfg.selection.max_candidates = 100;
        auto run = [&](int threads) {
            SelectionResult r;
            tbb::task_arena arena(threads);
            arena.execute([&] {
                r = runSelect(o, cfg, 11);
                evaluateMetrics(r.candidates, "vacuum", MetricContext{*o.mesh, *o.scene, cfg, 12});
            });
            return r;
        };
        const SelectionResult a = run(1), b = run(2);
        QVERIFY(a.earlyStopped);
        QCOMPARE(int(a.candidates.size()), 100);
        QVERIFY(a.survivedBeforeCap >= 400);
        checkFunnel(a);
        QCOMPARE(a.survivedBeforeCap, b.survivedBeforeCap);
        QCOMPARE(a.candidates.size(), b.candidates.size());
        for (std::size_t i = 0; i < a.candidates.size(); ++i) {
            QVERIFY(a.candidates[i].samples == b.candidates[i].samples);
            QVERIFY(a.candidates[i].metrics == b.candidates[i].metrics);
            QCOMPARE(a.candidates[i].metrics.size(), std::size_t(3));
        }
        for (std::size_t k = 0; k < a.funnel.size(); ++k)
            QCOMPARE(a.funnel[k].out, b.funnel[k].out);
        // With the default metric list a cup gets exactly its own three metrics; the friction
        // metrics of the finger grippers are skipped silently.
        Config def;
        def.gripper.type = "vacuum";
        std::vector<GraspCandidate> c = a.candidates;
        for (auto& x : c)
            x.metrics.clear();
        evaluateMetrics(c, "vacuum", MetricContext{*o.mesh, *o.scene, def, 12});
        QCOMPARE(c[0].metrics.size(), std::size_t(3));
        QVERIFY(c[0].metrics.count("com_distance") && c[0].metrics.count("seal_quality") &&
                c[0].metrics.count("wrench_resistance"));
        QVERIFY(!c[0].metrics.count("epsilon"));
    }

    // Headless export of the demo shapes with the vacuum gripper: one contact per candidate and
    // per image grasp, one pixel and one visibility flag (visible: policy any = that contact),
    // the catalogue lists only the metrics that apply, no width or mode.
    void endToEndExport() {
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        Config cfg = vacuumConfig();
        cfg.metrics.enabled = {"force_closure", "epsilon", "com_distance", "seal_quality",
                               "wrench_resistance"};
        cfg.sampling.count = 400;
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
        QVERIFY((names ==
                 std::vector<std::string>{"com_distance", "seal_quality", "wrench_resistance"}));
        QCOMPARE(doc["config"]["gripper"]["type"].get<std::string>(), std::string("vacuum"));
        long long grasps = 0;
        for (const auto& o : doc["objects"]) {
            const gftest::Labels L = gftest::readLabelFile(
                dir.filePath(QString::fromStdString(o["labels"]["path"])).toStdString());
            QCOMPARE(L.gripper, std::string("vacuum"));
            QCOMPARE(int(L.object["funnel"].size()), 4);
            QVERIFY(!L.candidates.empty());
            std::set<long long> ids;
            for (const auto& c : L.candidates) {
                QVERIFY(c.id >= 0 && c.id <= kMaxCandidateId); // 53-bit, content-derived
                QVERIFY(ids.insert(c.id).second);
                QCOMPARE(int(c.contacts.size()), 1);
                QCOMPARE(int(c.normals.size()), 1);
                QVERIFY(!c.hasWidth && c.mode.empty());
                QCOMPARE(int(c.metrics.size()), 3);
                QVERIFY(c.metrics.at("seal_quality") > 0);
            }
            for (const auto& v : L.views) {
                QVERIFY(QFile::exists(dir.filePath(QString::fromStdString(v.png))));
                for (const auto& g : v.grasps) {
                    QCOMPARE(int(g.pixels.size()), 1);
                    QCOMPARE(int(g.visible.size()), 1);
                    QVERIFY(g.visible[0]);
                    QVERIFY(g.candidate >= 0 && std::size_t(g.candidate) < L.candidates.size());
                    ++grasps;
                }
            }
        }
        QCOMPARE(grasps, sum.grasps);
    }
};

QTEST_APPLESS_MAIN(TestVacuum)
#include "test_vacuum.moc"
