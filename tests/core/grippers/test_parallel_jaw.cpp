// Parallel-jaw selection (docs/DESIGN.md 3.3) on shapes with known answers: spheres (axes through
// the centre), cubes (face-to-face pairs only), cylinders (width limit), thin plates and L-shapes
// (jaw-depth collisions), a frame with a hole (expand mode); funnel bookkeeping, determinism
// across thread counts, early stop and the diverse cap.
#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/grippers/Gripper.h"
#include "core/grippers/ParallelJawGripper.h"
#include "core/grippers/internal/CandidateCap.h"
#include "core/grippers/internal/SelectionDriver.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"
#include "core/metrics/Metric.h"
#include "core/sampling/Sampler.h"

// TBB before Qt: Qt's `emit` macro breaks tbb/profiling.h.
#include <tbb/task_arena.h>

#include <QtTest>

#include "support/CandidateIds.h"
#include "support/Fixtures.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>

using namespace gf;

namespace {

using gftest::makeObject;
using gftest::Object;

SelectionResult runSelect(const Object& o, const Config& cfg, std::uint64_t seed = 5,
                          bool keepRejected = false) {
    const ParallelJawGripper g;
    const SelectionInput in{*o.mesh, *o.scene, o.samples, cfg, seed, keepRejected};
    return g.select(in, noTask());
}

/// The surface point and face normal where the ray from `from` along `dir` first hits.
std::pair<Vec3, Vec3> hitPoint(const RayScene& scene, const Vec3& from, const Vec3& dir) {
    const RayHit h = scene.intersect(from, dir.normalized());
    return {from + h.t * dir.normalized(), h.normal};
}

Vec3 approachVec(const Vec3& axis, int k, int K) {
    const Vec3 e1 = anyPerpendicular(axis), e2 = axis.cross(e1);
    const double t = 2 * kPi * k / K;
    return std::cos(t) * e1 + std::sin(t) * e2;
}

double lineDistance(const Vec3& p, const Vec3& c, const Vec3& axis) {
    const Vec3 d = p - c;
    return (d - axis * axis.dot(d)).norm();
}

void checkFunnel(const SelectionResult& r, long long samples, bool allSamples) {
    QCOMPARE(int(r.funnel.size()), 5);
    if (allSamples)
        QCOMPARE(r.funnel[0].in, samples);
    else
        QVERIFY(r.funnel[0].in < samples);
    for (int k = 0; k + 1 < 5; ++k)
        QCOMPARE(r.funnel[std::size_t(k)].out, r.funnel[std::size_t(k) + 1].in);
    for (const auto& f : r.funnel)
        QVERIFY(f.out <= f.in || &f == &r.funnel[0]);
    QCOMPARE(r.funnel[4].out, r.survivedBeforeCap);
    QVERIFY((long long)r.candidates.size() <= r.survivedBeforeCap);
    gftest::checkIdsAndOrder(r);
    // The id names the pair and its mode, whatever its position.
    for (const GraspCandidate& c : r.candidates)
        QCOMPARE(c.id, selection::candidateId("parallel_jaw", {{c.samples[0], c.samples[1], -1},
                                                               c.mode == "expand" ? 1 : 0}));
}

/// Every kept candidate is self-consistent with the samples it was built from.
void checkCandidates(const SelectionResult& r, const Object& o, const Config& cfg) {
    const auto& pj = cfg.gripper.parallel_jaw;
    for (const GraspCandidate& c : r.candidates) {
        QCOMPARE(int(c.contacts.size()), 2);
        QCOMPARE(int(c.samples.size()), 2);
        QVERIFY(c.samples[0] < c.samples[1]);
        for (int k = 0; k < 2; ++k) {
            const SurfaceSample& s = o.samples.samples[std::size_t(c.samples[std::size_t(k)])];
            QVERIFY((s.position - c.contacts[std::size_t(k)]).norm() == 0);
            QVERIFY((s.normal - c.normals[std::size_t(k)]).norm() < 1e-12);
        }
        QVERIFY(std::abs(c.width - (c.contacts[1] - c.contacts[0]).norm()) < 1e-12);
        QVERIFY(c.width <= pj.max_width && c.width >= pj.min_width);
        QVERIFY((c.axis - (c.contacts[1] - c.contacts[0]).normalized()).norm() < 1e-12);
        QVERIFY((c.center - 0.5 * (c.contacts[0] + c.contacts[1])).norm() < 1e-12);
        QVERIFY(std::abs(c.approach.norm() - 1) < 1e-9 && std::abs(c.approach.dot(c.axis)) < 1e-9);
        QVERIFY(!c.freeApproaches.empty());
        bool repFree = false;
        for (int k : c.freeApproaches) {
            QVERIFY(k >= 0 && k < pj.approach_count);
            repFree =
                repFree || (approachVec(c.axis, k, pj.approach_count) - c.approach).norm() < 1e-9;
        }
        QVERIFY(repFree);
        QCOMPARE(c.mode, std::string("squeeze"));
        const double cosN = std::cos(degToRad(pj.max_normal_angle));
        QVERIFY(-c.normals[0].dot(c.normals[1]) >= cosN - 1e-12);
    }
}

bool sameCandidates(const SelectionResult& a, const SelectionResult& b) {
    if (a.candidates.size() != b.candidates.size() || a.survivedBeforeCap != b.survivedBeforeCap ||
        a.earlyStopped != b.earlyStopped)
        return false;
    for (std::size_t k = 0; k < a.funnel.size(); ++k)
        if (a.funnel[k].in != b.funnel[k].in || a.funnel[k].out != b.funnel[k].out)
            return false;
    for (std::size_t i = 0; i < a.candidates.size(); ++i) {
        const auto &x = a.candidates[i], &y = b.candidates[i];
        if (x.id != y.id || x.samples != y.samples || x.contacts != y.contacts ||
            x.freeApproaches != y.freeApproaches || x.approach != y.approach ||
            x.metrics != y.metrics)
            return false;
    }
    return true;
}

/// Smallest pairwise cap distance |c_i - c_j| + L (1 - |a_i . a_j|) among a set of candidates.
double minCapDistance(const std::vector<GraspCandidate>& c, const std::vector<int>& idx, double L) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < idx.size(); ++a)
        for (std::size_t b = a + 1; b < idx.size(); ++b) {
            const auto &x = c[std::size_t(idx[a])], &y = c[std::size_t(idx[b])];
            best = std::min(best,
                            (x.center - y.center).norm() + L * (1 - std::abs(x.axis.dot(y.axis))));
        }
    return best;
}

} // namespace

class TestParallelJaw : public QObject {
    Q_OBJECT

private slots:
    void registryAndFilters() {
        const auto g = makeGripper("parallel_jaw");
        QVERIFY(g);
        QCOMPARE(g->name(), std::string("parallel_jaw"));
        QCOMPARE(g->contactCount(), 2);
        QVERIFY(!makeGripper("no_such_gripper"));
        QCOMPARE(gripperTypes(),
                 (std::vector<std::string>{"parallel_jaw", "vacuum", "three_finger"}));
        const auto f = g->filters();
        const std::vector<std::string> names = {"pair_search", "width", "normal_opposition",
                                                "force_closure", "approach_collision"};
        QCOMPARE(f.size(), names.size());
        for (std::size_t i = 0; i < names.size(); ++i) {
            QCOMPARE(f[i].name, names[i]);
            QVERIFY(!f[i].description.empty());
        }
    }

    void badConfigIsAnError() {
        const Object o = makeObject(primitives::box(0.05, 0.05, 0.05), 50);
        Config cfg;
        cfg.gripper.parallel_jaw.min_width = 0.08;
        QVERIFY_THROWS_EXCEPTION(ConfigError, runSelect(o, cfg));
        Config none;
        none.gripper.parallel_jaw.modes = {};
        QVERIFY_THROWS_EXCEPTION(ConfigError, runSelect(o, none));
        Config wrong;
        wrong.gripper.parallel_jaw.modes = {"pinch"};
        try {
            runSelect(o, wrong);
            QFAIL("no error");
        } catch (const ConfigError& e) {
            QVERIFY(QString(e.what()).contains("pinch"));
        }
        // No samples: an empty, consistent result.
        Object empty = makeObject(primitives::box(0.05, 0.05, 0.05), 0);
        const SelectionResult r = runSelect(empty, Config{});
        QVERIFY(r.candidates.empty());
        QCOMPARE(r.funnel[0].in, 0LL);
    }

    void sphereAxesPassThroughTheCentre() {
        const double r = 0.03;
        const Object o = makeObject(primitives::sphere(r, 4), 1200);
        Config cfg;
        cfg.selection.early_stop = 0; // evaluate every pair
        const SelectionResult res = runSelect(o, cfg, 5, true);
        QCOMPARE(res.gripper, std::string("parallel_jaw"));
        checkFunnel(res, 1200, true);
        QVERIFY(!res.earlyStopped);
        QVERIFY2(res.survivedBeforeCap > 1000, qPrintable(QString::number(res.survivedBeforeCap)));
        QCOMPARE(int(res.candidates.size()), 1000); // the default cap
        checkCandidates(res, o, cfg);
        // Axis angles <= 15 deg from the face normals, which deviate from the radial direction by
        // at most ~2 deg on this tessellation: the centre lies within r sin(17 deg) of every axis.
        for (const GraspCandidate& c : res.candidates)
            QVERIFY(lineDistance(Vec3::Zero(), c.center, c.axis) <= r * std::sin(degToRad(17)));
        // Every kept candidate is in force closure (15 deg < atan 0.5).
        std::vector<GraspCandidate> cands = res.candidates;
        evaluateMetrics(cands, "parallel_jaw", MetricContext{*o.mesh, *o.scene, cfg, 3});
        for (const GraspCandidate& c : cands)
            QCOMPARE(c.metrics.at("force_closure"), 1.0);
        // The sphere never blocks a finger (jaw_depth 5 cm > r): nothing fails the collision
        // filter, and the rejections add up to the funnel.
        QCOMPARE(res.funnel[4].in, res.funnel[4].out);
        long long rejected = 0;
        for (int k = 1; k < 5; ++k)
            rejected += res.funnel[std::size_t(k)].in - res.funnel[std::size_t(k)].out;
        QCOMPARE((long long)res.rejected.size(), rejected);
        for (const Rejection& rj : res.rejected)
            QVERIFY(rj.filter >= 1 && rj.filter <= 4 && rj.samples[0] < rj.samples[1]);

        // An exact diameter: every approach direction is free.
        const ParallelJawGripper g;
        for (const Vec3& d : {Vec3(1, 0.3, 0.2), Vec3(0, 0, 1), Vec3(-0.4, 1, 0.7)}) {
            const auto [p1, n1] = hitPoint(*o.scene, Vec3::Zero(), -d);
            const auto [p2, n2] = hitPoint(*o.scene, Vec3::Zero(), d);
            GraspCandidate c;
            QCOMPARE(g.classifyPair(p1, n1, p2, n2, *o.scene, cfg, &c), -1);
            QCOMPARE(int(c.freeApproaches.size()), 16);
            QVERIFY(std::abs(c.width - (p2 - p1).norm()) < 1e-12);
            QCOMPARE(c.samples, (std::vector<int>{-1, -1}));
            QVERIFY((c.approach - approachVec(c.axis, 0, 16)).norm() < 1e-12); // all free: 0
        }
    }

    void cubeFaceToFace() {
        const double s = 0.05, h = s / 2;
        const Object o = makeObject(primitives::box(s, s, s, 4), 1000);
        const ParallelJawGripper g;
        Config cfg;
        GraspCandidate c;
        QCOMPARE(g.classifyPair(Vec3(-h, 0, 0), Vec3(-1, 0, 0), Vec3(h, 0, 0), Vec3(1, 0, 0),
                                *o.scene, cfg, &c),
                 -1);
        QVERIFY(std::abs(c.width - s) < 1e-12);
        QCOMPARE(int(c.freeApproaches.size()), 16);
        QCOMPARE(c.mode, std::string("squeeze"));
        QVERIFY((c.axis - Vec3::UnitX()).norm() < 1e-12);
        // Across an edge: top face near the +x edge and the +x face near the same edge.
        QCOMPARE(g.classifyPair(Vec3(h - 0.004, 0, h), Vec3(0, 0, 1), Vec3(h, 0, h - 0.004),
                                Vec3(1, 0, 0), *o.scene, cfg, nullptr),
                 2);
        // Same face: normals parallel, not opposed.
        QCOMPARE(g.classifyPair(Vec3(h, -0.01, 0), Vec3(1, 0, 0), Vec3(h, 0.01, 0), Vec3(1, 0, 0),
                                *o.scene, cfg, nullptr),
                 2);
        // Coincident or too far: the pair search.
        QCOMPARE(g.classifyPair(Vec3(h, 0, 0), Vec3(1, 0, 0), Vec3(h, 0, 0), Vec3(-1, 0, 0),
                                *o.scene, cfg, nullptr),
                 0);
        // Axis 19.8 deg off the normals: fails the axis alignment (opposition), and with a 25
        // deg axis threshold it passes opposition but fails force closure at mu = 0.3 (16.7 deg).
        QCOMPARE(g.classifyPair(Vec3(-h, 0, 0), Vec3(-1, 0, 0), Vec3(h, 0.018, 0), Vec3(1, 0, 0),
                                *o.scene, cfg, nullptr),
                 2);
        Config loose;
        loose.gripper.parallel_jaw.max_axis_angle = 25;
        loose.gripper.parallel_jaw.friction = 0.3;
        QCOMPARE(g.classifyPair(Vec3(-h, 0, 0), Vec3(-1, 0, 0), Vec3(h, 0.018, 0), Vec3(1, 0, 0),
                                *o.scene, loose, nullptr),
                 3);

        Config sel;
        sel.selection.early_stop = 0;
        const SelectionResult res = runSelect(o, sel, 9, true);
        checkFunnel(res, 1000, true);
        checkCandidates(res, o, sel);
        QVERIFY(!res.candidates.empty());
        int axisCount[3] = {0, 0, 0};
        for (const GraspCandidate& k : res.candidates) {
            QVERIFY(k.normals[0].dot(k.normals[1]) < -1 + 1e-9); // exactly opposite faces
            int dom = 0;
            k.axis.cwiseAbs().maxCoeff(&dom);
            QVERIFY(std::abs(k.axis[dom]) >= std::cos(degToRad(15)) - 1e-9);
            QVERIFY(std::abs(k.normals[0][dom]) > 1 - 1e-9);
            QVERIFY(k.width >= s - 1e-9 && k.width <= s / std::cos(degToRad(15)) + 1e-9);
            ++axisCount[dom];
        }
        for (int a = 0; a < 3; ++a)
            QVERIFY(axisCount[a] > 0); // all three face pairs are found
        // Every recorded rejection and every survivor re-classifies the same way one by one.
        int checked = 0;
        for (std::size_t k = 0; k < res.rejected.size(); k += 37, ++checked) {
            const Rejection& rj = res.rejected[k];
            const auto& a = o.samples.samples[std::size_t(rj.samples[0])];
            const auto& b = o.samples.samples[std::size_t(rj.samples[1])];
            QCOMPARE(
                g.classifyPair(a.position, a.normal, b.position, b.normal, *o.scene, sel, nullptr),
                rj.filter);
        }
        QVERIFY(checked > 10);
        for (std::size_t k = 0; k < res.candidates.size(); k += 11) {
            const GraspCandidate& kc = res.candidates[k];
            GraspCandidate again;
            QCOMPARE(g.classifyPair(kc.contacts[0], kc.normals[0], kc.contacts[1], kc.normals[1],
                                    *o.scene, sel, &again),
                     -1);
            QCOMPARE(again.freeApproaches, kc.freeApproaches);
        }
    }

    void cylinderWidthLimit() {
        // 10.4 cm tall, not 10: a vertical approach puts the palm (jaw_depth = 5 cm behind the
        // mid-height contacts) 2 mm inside the caps instead of exactly in their plane, where a
        // coplanar ray's hit is a matter of rounding (watertight ray tests call it a miss).
        const double r = 0.025, hgt = 0.104;
        const Object o = makeObject(primitives::cylinder(r, hgt, 64), 1000);
        const ParallelJawGripper g;
        Config cfg;
        // Radial pair through the axis at mid-height, at face centres (normals exactly radial).
        const Vec3 d(std::cos(kPi / 64), std::sin(kPi / 64), 0);
        const auto [p1, n1] = hitPoint(*o.scene, Vec3::Zero(), -d);
        const auto [p2, n2] = hitPoint(*o.scene, Vec3::Zero(), d);
        GraspCandidate c;
        QCOMPARE(g.classifyPair(p1, n1, p2, n2, *o.scene, cfg, &c), -1);
        QVERIFY(std::abs(c.width - 2 * r * std::cos(kPi / 64)) < 1e-6);
        // The palm (5 cm behind the contacts) clears the side wall iff its offset 0.05 |a_h|
        // from the cylinder axis exceeds r, i.e. |a_z| < cos 30 deg; near-vertical approaches put
        // the palm across the cylinder (5 cm from mid-height is inside the 10.4 cm height).
        for (int k = 0; k < 16; ++k) {
            const bool expectFree = std::abs(approachVec(c.axis, k, 16).z()) < std::cos(kPi / 6);
            QCOMPARE(bool(std::count(c.freeApproaches.begin(), c.freeApproaches.end(), k)),
                     expectFree);
        }
        QVERIFY(std::abs(c.approach.z()) < 1e-9); // middle of a free arc: horizontal
        // Cap to cap, 10.4 cm apart: the pair search reaches it (1.5 x 7 cm) and the width filter
        // rejects it ...
        const Vec3 b(0.005, 0.002, -hgt / 2), t(0.005, 0.002, hgt / 2);
        QCOMPARE(g.classifyPair(b, -Vec3::UnitZ(), t, Vec3::UnitZ(), *o.scene, cfg, nullptr), 1);
        // ... while with a 6 cm jaw it is beyond the search radius (9 cm).
        Config small;
        small.gripper.parallel_jaw.max_width = 0.06;
        QCOMPARE(g.classifyPair(b, -Vec3::UnitZ(), t, Vec3::UnitZ(), *o.scene, small, nullptr), 0);
        // min_width rejects the radial pair too.
        Config narrow;
        narrow.gripper.parallel_jaw.min_width = 0.06;
        QCOMPARE(g.classifyPair(p1, n1, p2, n2, *o.scene, narrow, nullptr), 1);

        Config sel;
        sel.selection.early_stop = 0;
        const SelectionResult res = runSelect(o, sel);
        checkFunnel(res, 1000, true);
        checkCandidates(res, o, sel);
        QVERIFY(!res.candidates.empty());
        QVERIFY(res.funnel[1].in > res.funnel[1].out); // pairs just over 7 cm reach the filter
        for (const GraspCandidate& k : res.candidates) {
            QVERIFY(k.width <= 0.07);
            // Radial grasps only: axis horizontal, close to the cylinder axis.
            QVERIFY(std::abs(k.axis.z()) < std::sin(degToRad(16)));
            QVERIFY(lineDistance(Vec3(0, 0, k.center.z()), k.center, k.axis) <= r * 0.35);
        }
    }

    void thinPlatePalmCollision() {
        // A 20 x 20 cm plate 1 cm thick (|z| <= 5 mm), gripped across its thickness (axis z), so
        // the 16 approaches lie in the plate's plane. The finger boxes sit outside the plate (pads
        // on its faces, open beyond them), so only the palm and the wrist can hit it. The palm
        // (body(): max_width + 2 finger_thickness = 9 cm along the axis, finger_width = 2 cm
        // across, finger_thickness deep) has its leading face jaw_depth - finger_reach = 4.5 cm
        // behind the contacts; the approach sweep casts rays from that face (inset by clearance:
        // s0 = 4.55 cm back, |y| <= 9.5 mm across) backwards without end, and its 9 cm span cuts
        // the plate's 1 cm. The wrist (1.5 cm square, 5.5 cm back) is narrower and farther back,
        // so the palm decides.
        const Object o = makeObject(primitives::plate(0.2, 0.2, 0.01), 0);
        const ParallelJawGripper g;
        Config cfg;
        const auto& pj = cfg.gripper.parallel_jaw;
        const Vec3 up = Vec3::UnitZ();
        // Centre of the big faces: the palm's sweep runs through the plate in every direction.
        QCOMPARE(
            g.classifyPair(Vec3(0, 0, -0.005), -up, Vec3(0, 0, 0.005), up, *o.scene, cfg, nullptr),
            4);
        // 1 cm from the +x edge (contacts at x = 0.09): the palm's swept strip clears the plate
        // only when it starts beyond the edge and leaves it, i.e. for approaches a at angle theta
        // to -x with the strip's nearer corner outside: 0.09 - s0 a_x - 9.5 mm |a_y| > 0.1, i.e.
        // 0.0455 cos(theta) - 0.0095 sin(theta) > 0.01, theta < 65.8 deg. Of the 16 approaches
        // (22.5 deg apart) that leaves theta = 0, +-22.5, +-45 deg: 5 (margins 28 mm to 2.5 mm at
        // 45 deg; at 67.5 deg the corner stays 1.4 mm inside). The 2 mm-wide line palm of the
        // former check (0.09 - 0.05 a_x > 0.1) also let theta = +-67.5 deg through.
        const double s0 = pj.jaw_depth - pj.finger_reach + pj.clearance;
        const double half = 0.5 * pj.finger_width - pj.clearance;
        auto palmClears = [&](const Vec3& a) {
            return 0.09 - s0 * a.x() - half * std::abs(a.y()) > 0.1;
        };
        GraspCandidate c;
        QCOMPARE(
            g.classifyPair(Vec3(0.09, 0, -0.005), -up, Vec3(0.09, 0, 0.005), up, *o.scene, cfg, &c),
            -1);
        QCOMPARE(int(c.freeApproaches.size()), 5);
        for (int k = 0; k < 16; ++k) {
            const Vec3 a = approachVec(c.axis, k, 16);
            const bool isFree =
                std::count(c.freeApproaches.begin(), c.freeApproaches.end(), k) != 0;
            QVERIFY2(isFree == palmClears(a), qPrintable(QString("approach %1").arg(k)));
            if (isFree)
                QVERIFY(a.x() < -0.7); // within 45 deg of -x
        }
        // The representative approach is the middle of the free arc: straight in from the edge.
        QVERIFY(c.approach.dot(-Vec3::UnitX()) > 0.99);
        // The palm's breadth is what closes the 67.5 deg approaches: with 1 mm fingers (and so a
        // 1 mm palm, its rays on the centre line) the condition is 0.0455 cos(theta) > 0.01
        // (theta < 77.3 deg): 7 free approaches, as for the line palm.
        Config thin = cfg;
        thin.gripper.parallel_jaw.finger_width = 0.001;
        GraspCandidate t;
        QCOMPARE(g.classifyPair(Vec3(0.09, 0, -0.005), -up, Vec3(0.09, 0, 0.005), up, *o.scene,
                                thin, &t),
                 -1);
        QCOMPARE(int(t.freeApproaches.size()), 7);
        // A short jaw cannot reach past the edge at all: its palm's leading face is 4 mm behind
        // the contacts, and 0.0045 cos(theta) < 0.01 for every theta.
        Config shortJaw;
        shortJaw.gripper.parallel_jaw.jaw_depth = 0.005;
        shortJaw.gripper.parallel_jaw.finger_reach = 0.001;
        QCOMPARE(g.classifyPair(Vec3(0.09, 0, -0.005), -up, Vec3(0.09, 0, 0.005), up, *o.scene,
                                shortJaw, nullptr),
                 4);
    }

    void lShapeFingersAndPalm() {
        // Legs along +x and +y, 2 cm thick, 5 cm deep (z in [0, 0.05]).
        const Object o = makeObject(primitives::lShape(0.1, 0.02, 0.05), 0);
        const ParallelJawGripper g;
        Config cfg;
        const Vec3 ny = Vec3::UnitY();
        auto freeSet = [&](double x) {
            GraspCandidate c;
            const int r =
                g.classifyPair(Vec3(x, 0, 0.025), -ny, Vec3(x, 0.02, 0.025), ny, *o.scene, cfg, &c);
            return std::make_pair(r, c);
        };
        auto isFree = [](const GraspCandidate& c, const Vec3& a) {
            for (int k : c.freeApproaches)
                if ((approachVec(c.axis, k, 16) - a).norm() < 1e-9)
                    return true;
            return false;
        };
        // Near the tip of the x leg: from the tip (a = -x) and from above/below (+-z) is free;
        // from the corner side (a = +x) the palm would sit inside the leg.
        const auto [rt, tip] = freeSet(0.09);
        QCOMPARE(rt, -1);
        QVERIFY(isFree(tip, -Vec3::UnitX()));
        QVERIFY(isFree(tip, Vec3::UnitZ()) && isFree(tip, -Vec3::UnitZ()));
        QVERIFY(!isFree(tip, Vec3::UnitX()));
        // Near the inner corner: a = -x puts the palm inside the leg, a = +x drives the finger
        // on the +y side through the other leg; only approaches out of the xy plane remain.
        const auto [rc, corner] = freeSet(0.03);
        QCOMPARE(rc, -1);
        QVERIFY(!isFree(corner, Vec3::UnitX()) && !isFree(corner, -Vec3::UnitX()));
        QVERIFY(isFree(corner, Vec3::UnitZ()) && isFree(corner, -Vec3::UnitZ()));
        for (int k : corner.freeApproaches)
            QVERIFY(std::abs(approachVec(corner.axis, k, 16).x()) < 0.9);
    }

    void expandModeInsideAHole() {
        // 10 cm frame, 1 cm thick, 4 cm hole: contacts on opposite hole walls whose outward
        // normals point into the hole, towards each other.
        const Object o = makeObject(primitives::plateWithHole(0.1, 0.01, 0.04), 0);
        const ParallelJawGripper g;
        const Vec3 p1(-0.02, 0, 0), n1(1, 0, 0), p2(0.02, 0, 0), n2(-1, 0, 0);
        Config squeeze;
        QCOMPARE(g.classifyPair(p1, n1, p2, n2, *o.scene, squeeze, nullptr), 2);
        Config expand;
        expand.gripper.parallel_jaw.modes = {"expand"};
        GraspCandidate c;
        QCOMPARE(g.classifyPair(p1, n1, p2, n2, *o.scene, expand, &c), -1);
        QCOMPARE(c.mode, std::string("expand"));
        // Along the hole axis (+-z) the fingers enter the hole; in the plate's plane the palm
        // hits the frame.
        auto isFree = [&](const Vec3& a) {
            for (int k : c.freeApproaches)
                if ((approachVec(c.axis, k, 16) - a).norm() < 1e-9)
                    return true;
            return false;
        };
        QVERIFY(isFree(Vec3::UnitZ()) && isFree(-Vec3::UnitZ()));
        QVERIFY(!isFree(Vec3::UnitY()) && !isFree(-Vec3::UnitY()));
        QVERIFY(std::abs(c.approach.z()) > 0.9);
        // A selection in expand mode on the frame finds hole grasps only.
        Object sampled = makeObject(primitives::plateWithHole(0.1, 0.01, 0.04), 1500);
        Config sel = expand;
        sel.selection.early_stop = 0;
        const SelectionResult res = runSelect(sampled, sel);
        QVERIFY(!res.candidates.empty());
        for (const GraspCandidate& k : res.candidates) {
            QCOMPARE(k.mode, std::string("expand"));
            QVERIFY(k.width <= 0.04 / std::cos(degToRad(15)) + 1e-9);
            QVERIFY(std::abs(k.center.x()) < 0.02 && std::abs(k.center.y()) < 0.02);
            QVERIFY(k.normals[0].dot(k.axis) > 0);
        }
    }

    void deterministicAcrossThreadCounts() {
        const Object o = makeObject(primitives::sphere(0.03, 3), 1500);
        Config cfg;
        cfg.selection.max_candidates = 200;
        auto run = [&](int threads) {
            SelectionResult r;
            tbb::task_arena arena(threads);
            arena.execute([&] {
                r = runSelect(o, cfg, 11);
                evaluateMetrics(r.candidates, "parallel_jaw",
                                MetricContext{*o.mesh, *o.scene, cfg, 12});
            });
            return r;
        };
        const SelectionResult a = run(1), b = run(2), c = run(2);
        QVERIFY(!a.candidates.empty());
        QVERIFY(sameCandidates(a, b));
        QVERIFY(sameCandidates(b, c));
        QCOMPARE(a.candidates[0].metrics.size(), std::size_t(5));
        // Another seed visits the samples in another order: with early stopping that changes
        // which pairs are found.
        const SelectionResult d = runSelect(o, cfg, 12);
        QVERIFY(!sameCandidates(a, d));
    }

    void earlyStopAndDiverseCap() {
        const Object o = makeObject(primitives::sphere(0.03, 3), 4000);
        Config cfg;
        cfg.selection.max_candidates = 50;
        cfg.selection.early_stop = 4;
        const SelectionResult res = runSelect(o, cfg);
        QVERIFY(res.earlyStopped);
        QCOMPARE(int(res.candidates.size()), 50);
        QVERIFY(res.survivedBeforeCap >= 200);
        checkFunnel(res, 4000, false);
        checkCandidates(res, o, cfg);

        // No cap, no early stop on fewer samples: compare the cap's spacing with naive subsets.
        const Object small = makeObject(primitives::sphere(0.03, 3), 600);
        Config all;
        all.selection.max_candidates = 0;
        const SelectionResult full = runSelect(small, all);
        QVERIFY(!full.earlyStopped);
        QCOMPARE((long long)full.candidates.size(), full.survivedBeforeCap);
        QVERIFY(full.candidates.size() > 500);
        const double L = small.mesh->mass.characteristicLength;
        const std::vector<int> fps = farthestPointSubset(full.candidates, 50, L);
        QCOMPARE(int(fps.size()), 50);
        std::vector<int> first(50);
        for (int i = 0; i < 50; ++i)
            first[std::size_t(i)] = i;
        const double dFps = minCapDistance(full.candidates, fps, L);
        QVERIFY2(dFps > 2 * minCapDistance(full.candidates, first, L),
                 qPrintable(
                     QString("%1 vs %2").arg(dFps).arg(minCapDistance(full.candidates, first, L))));
        // The capped selection of the same samples keeps a subset spread as well as FPS's.
        Config capped;
        capped.selection.max_candidates = 50;
        capped.selection.early_stop = 0;
        const SelectionResult cap = runSelect(small, capped);
        QCOMPARE(int(cap.candidates.size()), 50);
        QCOMPARE(cap.survivedBeforeCap, full.survivedBeforeCap);
        std::vector<int> idx(50);
        for (int i = 0; i < 50; ++i)
            idx[std::size_t(i)] = i;
        QVERIFY(std::abs(minCapDistance(cap.candidates, idx, L) - dFps) < 1e-12);
    }

    void progressAndCancel() {
        const Object o = makeObject(primitives::box(0.05, 0.05, 0.05, 4), 500);
        const ParallelJawGripper g;
        const Config cfg;
        const SelectionInput in{*o.mesh, *o.scene, o.samples, cfg, 1, false};
        std::atomic<bool> flag{true};
        TaskContext cancelled;
        cancelled.cancelFlag = &flag;
        QVERIFY_THROWS_EXCEPTION(Cancelled, g.select(in, cancelled));
        std::mutex m;
        std::vector<double> seen;
        TaskContext progress;
        progress.onProgress = [&](double f) {
            std::lock_guard<std::mutex> lock(m);
            seen.push_back(f);
        };
        const SelectionResult r = g.select(in, progress);
        QVERIFY(!seen.empty());
        QCOMPARE(seen.back(), 1.0);
        QVERIFY(std::is_sorted(seen.begin(), seen.end()));
        QVERIFY(r.seconds > 0);
    }

    void farthestPointSubsetOnALine() {
        std::vector<Vec3> c, a;
        for (int i = 0; i < 10; ++i) {
            c.emplace_back(double(i), 0, 0);
            a.push_back(Vec3::UnitZ());
        }
        // Centroid 4.5: index 4 (tie with 5, smaller index), then the farthest (9), then 0.
        QCOMPARE(farthestPointSubset(c, a, 3, 1.0), (std::vector<int>{4, 9, 0}));
        QCOMPARE(int(farthestPointSubset(c, a, 20, 1.0).size()), 10);
        QVERIFY(farthestPointSubset(c, a, 0, 1.0).empty());
        // The axis term: same centre, perpendicular axes are far apart, opposite axes equal.
        std::vector<Vec3> c2(3, Vec3::Zero()), a2 = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY()};
        QCOMPARE(farthestPointSubset(c2, a2, 2, 1.0), (std::vector<int>{0, 2}));
    }
};

QTEST_APPLESS_MAIN(TestParallelJaw)
#include "test_parallel_jaw.moc"
