// simulated_success (docs/DESIGN.md 3.4) on shapes whose answer is known: a sphere squeezed through
// its centre and a box gripped at two opposite face centres hold in every direction; a long heavy
// bar gripped far from its centre of mass fails exactly the directions whose gravity torque about
// the grasp axis exceeds what the pads' friction can hold; with friction 0 the grasp fails whenever
// gravity lies in the contact plane; a fingertip that misses fails; a suction cup on a box face
// holds and one at the end of a heavy bar is torn off; results are identical with 1 and 2
// threads; concave meshes get a convex decomposition (or HACD's, on request) with the mesh's mass.
// The shake phase: a box whose friction holds its weight fails ("shaken") once the shake's peak
// acceleration along the approach needs more friction than the grip has, and holds below it; a
// firm grip turned 30 degrees by the shake holds (the object is judged relative to the hand);
// a shake of zero amplitude changes no outcome.
#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"
#include "core/metrics/Metric.h"
#include "core/physics/Physics.h"

// TBB before Qt: Qt's `emit` macro breaks tbb/profiling.h.
#include <tbb/global_control.h>

#include <QtTest>

#include <cmath>
#include <memory>

using namespace gf;

namespace {

struct Object {
    std::unique_ptr<PreparedMesh> mesh;
    std::unique_ptr<RayScene> scene;
    std::shared_ptr<const CollisionModel> model;
};

Object makeObject(TriMesh m, const Config& cfg) {
    Object o;
    PrepareOptions po;
    po.density = cfg.physics.density;
    o.mesh = std::make_unique<PreparedMesh>(prepareMesh(std::move(m), po, "test"));
    o.scene = std::make_unique<RayScene>(o.mesh->mesh);
    o.model = CollisionModel::build(*o.mesh, cfg);
    return o;
}

/// A parallel-jaw squeeze grasp with contacts p1, p2 and outward normals n1, n2.
GraspCandidate jawGrasp(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2,
                        const Vec3& approach) {
    GraspCandidate c;
    c.id = 0;
    c.contacts = {p1, p2};
    c.normals = {n1, n2};
    c.samples = {-1, -1};
    c.center = 0.5 * (p1 + p2);
    c.axis = (p2 - p1).normalized();
    c.approach = approach;
    c.width = (p2 - p1).norm();
    c.mode = "squeeze";
    return c;
}

/// The paper's trial (preset paper): 20 N, gravity only. The analytic answers below are its.
Config paperTrial() {
    Config c;
    c.physics.grip_force = 20.0;
    c.physics.shake_time = 0.0;
    return c;
}

std::vector<TrialRun> trials(const GraspCandidate& c, const Object& o, const Config& cfg) {
    return runTrials(c, *o.model, cfg, cfg.gripper.type);
}

QString describe(const std::vector<TrialRun>& runs) {
    QStringList s;
    for (const TrialRun& r : runs)
        s << QString("g=(%1,%2,%3) %4 t=%5mm r=%6deg")
                 .arg(r.outcome.gravity.x())
                 .arg(r.outcome.gravity.y())
                 .arg(r.outcome.gravity.z())
                 .arg(QString::fromStdString(r.outcome.result))
                 .arg(r.outcome.translation * 1000, 0, 'f', 3)
                 .arg(r.outcome.rotation, 0, 'f', 3);
    return s.join("; ");
}

int held(const std::vector<TrialRun>& runs) {
    int n = 0;
    for (const TrialRun& r : runs)
        n += r.outcome.success ? 1 : 0;
    return n;
}

} // namespace

class TestPhysics : public QObject {
    Q_OBJECT
private slots:
    void gravityDirections();
    void sphereThroughCentreHoldsEverywhere();
    void boxFaceCentresHoldEverywhere();
    void longBarFailsWhereTorqueExceedsFriction();
    void frictionlessFailsInContactPlane();
    void missingFingertipFails();
    void suctionCupHoldsOnBoxAndTearsOffBar();
    void threeFingersOnSphereHold();
    void sameResultsWithOneAndTwoThreads();
    void concaveMeshGetsDecomposition();
    void flatMeshIsRejectedClearly();
    void shakeBeyondFrictionFails();
    void shakeJudgesRelativeToTheHand();
    void shakeOfZeroAmplitudeChangesNoOutcome();
};

void TestPhysics::gravityDirections() {
    Config cfg = paperTrial();
    const auto axes = gf::gravityDirections(cfg);
    QCOMPARE(int(axes.size()), 6);
    Vec3 sum = Vec3::Zero();
    for (const Vec3& d : axes) {
        QCOMPARE(d.norm(), 1.0);
        sum += d;
    }
    QVERIFY(sum.norm() < 1e-12);
    cfg.physics.gravity_directions = "fibonacci";
    cfg.physics.direction_count = 50;
    const auto fib = gf::gravityDirections(cfg);
    QCOMPARE(int(fib.size()), 50);
    // Evenly spread: the mean direction is near zero and no two directions coincide.
    Vec3 mean = Vec3::Zero();
    double closest = 2;
    for (std::size_t i = 0; i < fib.size(); ++i) {
        QVERIFY(std::abs(fib[i].norm() - 1) < 1e-12);
        mean += fib[i] / 50.0;
        for (std::size_t j = 0; j < i; ++j)
            closest = std::min(closest, (fib[i] - fib[j]).norm());
    }
    QVERIFY2(mean.norm() < 0.02, qPrintable(QString::number(mean.norm())));
    QVERIFY(closest > 0.3); // ~ sqrt(4 pi / 50) = 0.5 for a perfectly even spread
}

void TestPhysics::sphereThroughCentreHoldsEverywhere() {
    Config cfg = paperTrial();
    const double r = 0.03;
    const Object o = makeObject(primitives::sphere(r, 4), cfg);
    QCOMPARE(o.model->kind(), std::string("hull"));
    QVERIFY(o.model->convex());
    const GraspCandidate c =
        jawGrasp(Vec3(-r, 0, 0), -Vec3::UnitX(), Vec3(r, 0, 0), Vec3::UnitX(), Vec3::UnitZ());
    const auto runs = trials(c, o, cfg);
    qInfo().noquote() << describe(runs);
    QCOMPARE(int(runs.size()), 6);
    QCOMPARE(held(runs), 6);
    for (const TrialRun& t : runs) {
        QVERIFY(t.outcome.translation < cfg.physics.max_translation);
        QVERIFY(t.outcome.rotation < cfg.physics.max_rotation);
    }
}

void TestPhysics::boxFaceCentresHoldEverywhere() {
    Config cfg = paperTrial();
    const double a = 0.05;
    const Object o = makeObject(primitives::box(a, a, a), cfg);
    QCOMPARE(o.model->kind(), std::string("hull"));
    const GraspCandidate c = jawGrasp(Vec3(0, -a / 2, 0), -Vec3::UnitY(), Vec3(0, a / 2, 0),
                                      Vec3::UnitY(), Vec3::UnitZ());
    const auto runs = trials(c, o, cfg);
    qInfo().noquote() << describe(runs);
    QCOMPARE(held(runs), 6);
}

void TestPhysics::longBarFailsWhereTorqueExceedsFriction() {
    // Bar along x (0.4 x 0.02 x 0.02 m at 2000 kg/m^3: 0.32 kg), jaws on the +-y faces at
    // x = 0.18 m. Gravity across the bar acts on a lever of 0.18 m: torque m g x = 0.57 N m.
    // Along z it twists the bar about the grasp axis: the pads resist at most
    // 2 mu F (pad_radius + half the fingertip face's diagonal) = 0.24 N m. Along y (the grasp
    // axis) it tilts the bar in the jaws' plane: at most the friction couple mu F s plus each
    // pad's pressure moment F h, 0.2 + 0.2 = 0.4 N m. Both are exceeded: those four directions
    // fail. Along the bar the lever is zero and friction holds m g = 3.1 N < 2 mu F = 20 N.
    Config cfg = paperTrial();
    cfg.physics.density = 2000;
    // The jaws' finger boxes as cubes of finger_size centred on the contacts (the limits below
    // are those of a cube pad).
    auto& pj = cfg.gripper.parallel_jaw;
    pj.finger_width = pj.finger_thickness = pj.jaw_depth = cfg.physics.finger_size;
    pj.finger_reach = 0.5 * cfg.physics.finger_size;
    const double L = 0.4, s = 0.02, x = 0.18;
    const Object o = makeObject(primitives::box(L, s, s), cfg);
    const GraspCandidate c = jawGrasp(Vec3(x, -s / 2, 0), -Vec3::UnitY(), Vec3(x, s / 2, 0),
                                      Vec3::UnitY(), Vec3::UnitZ());
    const double mass = o.model->mass();
    QVERIFY(std::abs(mass - L * s * s * 2000) < 1e-6);
    const double mu = 0.5, F = cfg.physics.grip_force, h = 0.5 * cfg.physics.finger_size;
    const double twistLimit = 2 * mu * F * (cfg.physics.pad_radius + std::sqrt(2.0) * h);
    const double tiltLimit = mu * F * s + 2 * F * h;
    const double torque = mass * cfg.physics.gravity * x;
    QVERIFY(torque > twistLimit && torque > tiltLimit);
    const auto runs = trials(c, o, cfg);
    qInfo().noquote() << describe(runs);
    for (const TrialRun& t : runs) {
        const bool alongBar = std::abs(t.outcome.gravity.x()) > 0.5;
        QVERIFY2(t.outcome.success == alongBar, qPrintable(describe(runs)));
        if (!alongBar)
            QVERIFY(t.outcome.result == "rotated" || t.outcome.result == "slipped");
    }
    // Gripped at x = 0.03 m the torque is 0.094 N m, below both limits: every direction holds.
    const double xNear = 0.03;
    QVERIFY(mass * cfg.physics.gravity * xNear < 0.5 * std::min(twistLimit, tiltLimit));
    const GraspCandidate near = jawGrasp(Vec3(xNear, -s / 2, 0), -Vec3::UnitY(),
                                         Vec3(xNear, s / 2, 0), Vec3::UnitY(), Vec3::UnitZ());
    const auto close = trials(near, o, cfg);
    qInfo().noquote() << describe(close);
    QCOMPARE(held(close), 6);
}

void TestPhysics::frictionlessFailsInContactPlane() {
    // A box gripped on two opposite faces with friction 0: only the normal forces act, so
    // gravity anywhere in the contact plane pulls it out of the jaws. (Along the axis the
    // frictionless grip is only neutrally stable, nothing keeps the box from drifting sideways,
    // so those two directions are not asserted.)
    Config cfg = paperTrial();
    cfg.physics.friction = 0;
    const double a = 0.05;
    const Object o = makeObject(primitives::box(a, a, a), cfg);
    const GraspCandidate c = jawGrasp(Vec3(-a / 2, 0, 0), -Vec3::UnitX(), Vec3(a / 2, 0, 0),
                                      Vec3::UnitX(), Vec3::UnitZ());
    const auto runs = trials(c, o, cfg);
    qInfo().noquote() << describe(runs);
    for (const TrialRun& t : runs) {
        if (std::abs(t.outcome.gravity.x()) > 0.5)
            continue;
        QVERIFY2(!t.outcome.success, qPrintable(describe(runs)));
        QCOMPARE(t.outcome.result, std::string("slipped"));
    }
    // The same grasp with the default friction holds in every direction.
    Config withFriction = paperTrial();
    QCOMPARE(held(trials(c, o, withFriction)), 6);
    // A sphere squeezed through its centre without friction: the same, gravity anywhere in
    // the contact plane pulls it out.
    const Object s = makeObject(primitives::sphere(0.03, 4), cfg);
    const GraspCandidate cs =
        jawGrasp(Vec3(-0.03, 0, 0), -Vec3::UnitX(), Vec3(0.03, 0, 0), Vec3::UnitX(), Vec3::UnitZ());
    const auto sr = trials(cs, s, cfg);
    qInfo().noquote() << describe(sr);
    for (const TrialRun& t : sr)
        if (std::abs(t.outcome.gravity.x()) < 0.5)
            QVERIFY2(!t.outcome.success, qPrintable(describe(sr)));
}

void TestPhysics::missingFingertipFails() {
    // The second jaw closes along a line 5 cm beside the sphere: it never touches.
    Config cfg = paperTrial();
    const double r = 0.03;
    const Object o = makeObject(primitives::sphere(r, 4), cfg);
    GraspCandidate c =
        jawGrasp(Vec3(-r, 0, 0), -Vec3::UnitX(), Vec3(r, 0, 0), Vec3::UnitX(), Vec3::UnitZ());
    c.contacts[1] = Vec3(r, 0.05, 0);
    const auto runs = trials(c, o, cfg);
    QCOMPARE(held(runs), 0);
    for (const TrialRun& t : runs)
        QCOMPARE(t.outcome.result, std::string("missed"));
}

void TestPhysics::suctionCupHoldsOnBoxAndTearsOffBar() {
    Config cfg = paperTrial();
    cfg.gripper.type = "vacuum";
    {
        const double a = 0.05; // 0.0625 kg: 0.6 N, far below the 20 N cup
        const Object o = makeObject(primitives::box(a, a, a), cfg);
        GraspCandidate c;
        c.id = 0;
        c.contacts = {Vec3(0, 0, a / 2)};
        c.normals = {Vec3::UnitZ()};
        c.center = c.contacts[0];
        c.axis = -Vec3::UnitZ();
        c.approach = -Vec3::UnitZ();
        const auto runs = trials(c, o, cfg);
        qInfo().noquote() << describe(runs);
        QCOMPARE(held(runs), 6);
    }
    {
        // The cup near the end of a 0.4 m bar (0.32 kg, 3.1 N): gravity along y or z acts on a
        // lever of 0.19 m from the cup, 0.6 N m against the cup's 20 N x 0.01 m = 0.2 N m, and
        // tears it off; gravity along the bar (x) has a lever of 0.01 m (0.03 N m) and a shear
        // of 3.1 N < mu x 20 N: it holds.
        cfg.physics.density = 2000;
        const double L = 0.4, s = 0.02;
        const Object o = makeObject(primitives::box(L, s, s), cfg);
        GraspCandidate c;
        c.id = 0;
        c.contacts = {Vec3(L / 2 - 0.01, 0, s / 2)};
        c.normals = {Vec3::UnitZ()};
        c.center = c.contacts[0];
        c.axis = -Vec3::UnitZ();
        c.approach = -Vec3::UnitZ();
        const auto runs = trials(c, o, cfg);
        qInfo().noquote() << describe(runs);
        for (const TrialRun& t : runs) {
            const bool alongBar = std::abs(t.outcome.gravity.x()) > 0.5;
            QVERIFY2(t.outcome.success == alongBar, qPrintable(describe(runs)));
            if (!alongBar)
                QCOMPARE(t.outcome.result, std::string("released"));
        }
    }
}

void TestPhysics::threeFingersOnSphereHold() {
    Config cfg = paperTrial();
    cfg.gripper.type = "three_finger";
    const double r = 0.03;
    const Object o = makeObject(primitives::sphere(r, 4), cfg);
    GraspCandidate c;
    c.id = 0;
    for (int k = 0; k < 3; ++k) {
        const double a = 2 * kPi * k / 3;
        const Vec3 n(std::cos(a), std::sin(a), 0);
        c.contacts.push_back(r * n);
        c.normals.push_back(n);
        c.samples.push_back(-1);
    }
    c.center = Vec3::Zero();
    c.axis = Vec3::UnitZ();
    c.approach = -Vec3::UnitZ();
    const auto runs = trials(c, o, cfg);
    qInfo().noquote() << describe(runs);
    QCOMPARE(held(runs), 6);
}

void TestPhysics::sameResultsWithOneAndTwoThreads() {
    Config cfg = paperTrial();
    cfg.metrics.enabled = {"simulated_success"};
    cfg.physics.gravity_directions = "fibonacci";
    cfg.physics.direction_count = 5;
    const double r = 0.03;
    const Object o = makeObject(primitives::sphere(r, 3), cfg);
    std::vector<GraspCandidate> cands;
    for (int k = 0; k < 8; ++k) {
        const double a = 0.4 * k;
        const Vec3 n(std::cos(a), std::sin(a), 0.2 * std::sin(3.0 * k));
        GraspCandidate c =
            jawGrasp(-r * n.normalized(), -n.normalized(), r * n.normalized(), n.normalized(),
                     n.normalized().cross(Vec3::UnitX()).normalized());
        c.id = k;
        cands.push_back(c);
    }
    cands[3].contacts[1] += Vec3(0, 0, 0.02); // off-centre: a different outcome
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        std::vector<GraspCandidate> cs = cands;
        MetricContext ctx{*o.mesh, *o.scene, cfg, 7};
        ctx.physics = o.model.get();
        evaluateMetrics(cs, "parallel_jaw", ctx);
        return cs;
    };
    const auto one = run(1), two = run(2);
    // Recording a trial (the GUI replay) or running one direction alone decides the same.
    const auto recorded = runTrials(cands[3], *o.model, cfg, "parallel_jaw", 5);
    const auto dirs = gf::gravityDirections(cfg);
    for (std::size_t k = 0; k < recorded.size(); ++k) {
        QVERIFY(!recorded[k].frames.empty());
        QCOMPARE(recorded[k].outcome.result, one[3].trials[k].result);
        QCOMPARE(recorded[k].outcome.translation, one[3].trials[k].translation);
        const TrialRun single = runTrial(cands[3], dirs[k], *o.model, cfg, "parallel_jaw");
        QCOMPARE(single.outcome.rotation, one[3].trials[k].rotation);
        QVERIFY(single.frames.empty());
    }
    for (std::size_t i = 0; i < one.size(); ++i) {
        QCOMPARE(one[i].metrics.at("simulated_success"), two[i].metrics.at("simulated_success"));
        QCOMPARE(one[i].trials.size(), std::size_t(5));
        for (std::size_t k = 0; k < one[i].trials.size(); ++k) {
            QCOMPARE(one[i].trials[k].translation, two[i].trials[k].translation);
            QCOMPARE(one[i].trials[k].rotation, two[i].trials[k].rotation);
            QCOMPARE(one[i].trials[k].result, two[i].trials[k].result);
        }
    }
}

void TestPhysics::concaveMeshGetsDecomposition() {
    Config cfg = paperTrial();

    const Object o = makeObject(primitives::lShape(0.08, 0.02, 0.03), cfg);
    QVERIFY(!o.model->convex());
    QVERIFY(o.model->volumeRatio() < 0.9);
    QCOMPARE(o.model->kind(), std::string("decomposition"));
    QVERIFY2(o.model->pieces().size() >= 2, qPrintable(QString::number(o.model->pieces().size())));
    QCOMPARE(o.model->mass(), o.mesh->mass.mass);
    // Bullet's HACD stays available; a finer concavity cuts a torus into more pieces.
    cfg.physics.collision = "hacd";
    cfg.physics.hacd_concavity = 0.1;
    const std::size_t coarse =
        makeObject(primitives::torus(0.04, 0.01, 48, 24), cfg).model->pieces().size();
    cfg.physics.hacd_concavity = 0.01;
    const auto fine = makeObject(primitives::torus(0.04, 0.01, 48, 24), cfg).model;
    QCOMPARE(fine->kind(), std::string("hacd"));
    QVERIFY2(coarse >= 4 && fine->pieces().size() > coarse,
             qPrintable(QString("%1 %2").arg(coarse).arg(fine->pieces().size())));
    cfg.physics.collision = "hull";
    const Object h = makeObject(primitives::lShape(0.08, 0.02, 0.03), cfg);
    QCOMPARE(h.model->kind(), std::string("hull"));
    QCOMPARE(int(h.model->pieces().size()), 1);
}

void TestPhysics::flatMeshIsRejectedClearly() {
    Config cfg = paperTrial();
    TriMesh quad;
    quad.vertices = {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0.1, 0.1, 0), Vec3(0, 0.1, 0)};
    quad.faces = {{0, 1, 2}, {0, 2, 3}};
    PreparedMesh pm = prepareMesh(quad, PrepareOptions{}, "quad");
    try {
        CollisionModel::build(pm, cfg);
        QFAIL("a flat mesh must be refused");
    } catch (const Error& e) {
        QVERIFY2(QString(e.what()).contains("flat") || QString(e.what()).contains("mass"),
                 e.what());
    }
}

namespace {

/// A shake phase (physics.shake_*); the frequency defaults to the option's default.
struct Shake {
    double time = 0.0, frequency = Config().physics.shake_frequency, translation = 0.0,
           rotation = 0.0;
};

/// The shake tests' set-up: a box of `size` (at `density`) gripped by the parallel jaw across y at
/// x = gripX (the two face centres' line moved along x), approach +z, in the paper's trial at
/// `gripForce` with `shake`.
struct ShakeSetup {
    Config cfg;
    Object object;
    GraspCandidate grasp;
};

ShakeSetup shakeSetup(const Vec3& size, double gripX, double gripForce, const Shake& shake,
                      double density = Config().physics.density) {
    ShakeSetup s;
    s.cfg = paperTrial();
    s.cfg.physics.density = density;
    s.cfg.physics.grip_force = gripForce;
    s.cfg.physics.shake_time = shake.time;
    s.cfg.physics.shake_frequency = shake.frequency;
    s.cfg.physics.shake_translation = shake.translation;
    s.cfg.physics.shake_rotation = shake.rotation;
    s.object = makeObject(primitives::box(size.x(), size.y(), size.z()), s.cfg);
    const double h = size.y() / 2;
    s.grasp = jawGrasp(Vec3(gripX, -h, 0), -Vec3::UnitY(), Vec3(gripX, h, 0), Vec3::UnitY(),
                       Vec3::UnitZ());
    return s;
}

/// A 5 cm box (0.0625 kg at 500 kg/m^3) gripped at two opposite face centres.
constexpr double kBox = 0.05;

} // namespace

void TestPhysics::shakeBeyondFrictionFails() {
    // Friction holds at most 2 mu F = 2 N against the box's weight m g = 0.61 N. The shake along
    // the approach adds m A (2 pi f)^2: at f = 5 Hz, A = 5 mm the peak load is at most
    // m (g + 4.9) = 0.92 N (every direction holds); at A = 10 cm it is m x 99 = 6.2 N from the
    // shake alone, three times what the friction can give in any direction: the box slides
    // through most of the 10 cm stroke relative to the hand ("shaken").
    ShakeSetup s = shakeSetup(Vec3::Constant(kBox), 0.0, 2.0, {0.4, 5.0, 0.005, 0.0});
    Config& cfg = s.cfg;
    const Object& o = s.object;
    const double m = o.model->mass(), mu = 0.5, F = cfg.physics.grip_force;
    const double w = 2 * kPi * cfg.physics.shake_frequency;
    QVERIFY(m * cfg.physics.gravity < 0.5 * 2 * mu * F);

    QVERIFY(m * (cfg.physics.gravity + 0.005 * w * w) < 0.5 * 2 * mu * F);
    const auto gentle = trials(s.grasp, o, cfg);
    qInfo().noquote() << "gentle:" << describe(gentle);
    QCOMPARE(held(gentle), 6);

    cfg.physics.shake_translation = 0.1;
    QVERIFY(m * 0.1 * w * w > 3 * 2 * mu * F);
    const auto hard = trials(s.grasp, o, cfg);
    qInfo().noquote() << "hard:" << describe(hard);
    QCOMPARE(held(hard), 0);
    for (const TrialRun& t : hard)
        QCOMPARE(t.outcome.result, std::string("shaken"));

    // The same hard shake on a cup (20 N against m x 99 = 6.2 N): the seal holds.
    Config cup = cfg;
    cup.gripper.type = "vacuum";
    GraspCandidate c;
    c.id = 0;
    c.contacts = {Vec3(0, 0, kBox / 2)};
    c.normals = {Vec3::UnitZ()};
    c.center = c.contacts[0];
    c.axis = -Vec3::UnitZ();
    c.approach = -Vec3::UnitZ();
    const auto sucked = trials(c, o, cup);
    qInfo().noquote() << "cup:" << describe(sucked);
    QCOMPARE(held(sucked), 6);
}

void TestPhysics::shakeJudgesRelativeToTheHand() {
    // A firm grip (200 N) on the box, turned +-30 degrees about the grasp axis: the object turns
    // with the hand by about 30 degrees in the world, far beyond max_rotation (10), and holds,
    // since the trial measures it relative to the hand.
    const ShakeSetup s = shakeSetup(Vec3::Constant(kBox), 0.0, 200.0, {1.0, 2.0, 0.0, 30.0});
    const Config& cfg = s.cfg;
    const auto runs = trials(s.grasp, s.object, cfg);
    qInfo().noquote() << describe(runs);
    QCOMPARE(held(runs), 6);
    const TrialRun rec =
        runTrial(s.grasp, -Vec3::UnitZ(), *s.object.model, cfg, cfg.gripper.type, 10);
    QVERIFY(rec.outcome.success);
    double worldTurn = 0;
    for (const TrialFrame& f : rec.frames)
        worldTurn = std::max(worldTurn, Eigen::AngleAxisd(f.object.linear()).angle());
    QVERIFY2(worldTurn > degToRad(25.0) && worldTurn < degToRad(35.0),
             qPrintable(QString::number(worldTurn * 180 / kPi)));
    QVERIFY(rec.outcome.rotation < cfg.physics.max_rotation);
    // The recorded fingertips moved with the hand: the first one turned as far as the object.
    double fingerTurn = 0;
    for (const TrialFrame& f : rec.frames)
        fingerTurn =
            std::max(fingerTurn, Eigen::AngleAxisd(f.fingers[0].linear() *
                                                   rec.frames[0].fingers[0].linear().transpose())
                                     .angle());
    QVERIFY(std::abs(fingerTurn - worldTurn) < degToRad(3.0));
}

void TestPhysics::shakeOfZeroAmplitudeChangesNoOutcome() {
    // The bar of longBarFailsWhereTorqueExceedsFriction (40 x 2 x 2 cm at 2000 kg/m^3, gripped
    // 18 cm from its centre): the hand hangs from the shake's still palm instead of the world;
    // every direction's verdict is the same.
    const ShakeSetup s = shakeSetup(Vec3(0.4, 0.02, 0.02), 0.18, 20.0, {0.5}, 2000.0);
    Config still = s.cfg;
    still.physics.shake_time = 0.0;
    const auto before = trials(s.grasp, s.object, still);
    const auto zero = trials(s.grasp, s.object, s.cfg);
    qInfo().noquote() << describe(before) << "|" << describe(zero);
    QCOMPARE(zero.size(), before.size());
    for (std::size_t i = 0; i < before.size(); ++i) {
        QCOMPARE(zero[i].outcome.success, before[i].outcome.success);
        QCOMPARE(zero[i].outcome.result, before[i].outcome.result);
    }
}

QTEST_GUILESS_MAIN(TestPhysics)
#include "test_physics.moc"
