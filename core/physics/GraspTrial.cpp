// One grasp trial in Bullet (docs/DESIGN.md 3.4, simulated_success). The world is the object frame
// at the start; the object is a free dynamic body; the gripper holds still in the world.
//
// Fingers (parallel jaw: 2, three finger: 3) are small dynamic cubes, each on a slider that lets
// it move only along its closing axis, driven by a velocity motor whose force is bounded by
// physics.grip_force: they close at close_speed and then squeeze with grip_force. During the
// settle phase there is no gravity. Then the first finger is locked where it is (the hand holds
// its position, as a real gripper's non-backdrivable finger does) while the others keep
// squeezing, and gravity pulls along the trial direction for hold_time. The trial fails as soon
// as the object moved or turned more than the tolerances from where the grip left it.
//
// Point contacts cannot resist twisting about their normal, so each fingertip gets Bullet's
// torsional ("spinning") friction mu x pad_radius: the soft-finger model of the epsilon metric.
//
// Vacuum: the cup is a fixed attachment at the contact that breaks when the pull along the cup
// axis exceeds suction_force, the shear exceeds mu x suction_force, or the torque about the
// contact exceeds suction_force x cup_radius; the object then falls.
#include "core/common/Error.h"
#include "core/grippers/ThreeFingerGripper.h"
#include "internal/PhysicsInternal.h"

#include <BulletDynamics/ConstraintSolver/btFixedConstraint.h>
#include <BulletDynamics/ConstraintSolver/btSliderConstraint.h>

#include <algorithm>
#include <cmath>

namespace gf {

namespace {

/// Everything one trial owns. Small pools: a trial has at most four bodies.
struct World {
    btDefaultCollisionConstructionInfo info = [] {
        btDefaultCollisionConstructionInfo i;
        i.m_defaultMaxPersistentManifoldPoolSize = 64;
        i.m_defaultMaxCollisionAlgorithmPoolSize = 64;
        return i;
    }();
    btDefaultCollisionConfiguration config{info};
    btCollisionDispatcher dispatcher{&config};
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
    btRigidBody ground{btRigidBody::btRigidBodyConstructionInfo(0, nullptr, nullptr)};
    std::vector<std::unique_ptr<btCollisionShape>> shapes;
    std::vector<std::unique_ptr<btRigidBody>> bodies;
    std::vector<std::unique_ptr<btTypedConstraint>> constraints;

    ~World() {
        for (auto& c : constraints)
            world.removeConstraint(c.get());
        for (auto& b : bodies)
            world.removeRigidBody(b.get());
    }
};

/// Whether two objects overlap (penetrate by more than 0.05 mm).
struct OverlapTest : btCollisionWorld::ContactResultCallback {
    bool hit = false;
    btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                             const btCollisionObjectWrapper*, int, int) override {
        if (cp.getDistance() < -0.00005)
            hit = true;
        return 0;
    }
};

struct Finger {
    btRigidBody* body = nullptr;
    btSliderConstraint* slider = nullptr;
    Vec3 dir;   ///< closing direction (unit, world)
    Vec3 start; ///< initial centre
};

Isometry frameWithX(const Vec3& x, const Vec3& hint, const Vec3& origin) {
    Vec3 z = hint - hint.dot(x) * x;
    if (z.norm() < 1e-6)
        z = anyPerpendicular(x);
    z.normalize();
    Isometry t = Isometry::Identity();
    t.linear().col(0) = x;
    t.linear().col(1) = z.cross(x);
    t.linear().col(2) = z;
    t.translation() = origin;
    return t;
}

double rotationDeg(const btTransform& a, const btTransform& b) {
    const btQuaternion q = a.getRotation() * b.getRotation().inverse();
    const double w = std::min(1.0, std::abs((double)q.getW()));
    return 2.0 * std::acos(w) * 180.0 / kPi;
}

/// Closing direction of each finger: along the grasp axis for the parallel jaw (toward the
/// other contact in squeeze mode, away from it in expand mode), toward the contacts' centre in
/// the grasp plane for three fingers.
std::vector<Vec3> closingDirections(const GraspCandidate& c, const std::string& gripper) {
    std::vector<Vec3> d;
    if (gripper == "parallel_jaw") {
        const Vec3 a = c.axis.normalized();
        for (std::size_t i = 0; i < c.contacts.size(); ++i)
            d.push_back(c.normals[i].dot(a) > 0 ? Vec3(-a) : a);
    } else {
        const Vec3 axis = c.axis.norm() > 0 ? Vec3(c.axis.normalized()) : Vec3::UnitZ();
        for (const Vec3& p : c.contacts)
            d.push_back(-fingerOutward(p, c.center, axis));
    }
    return d;
}

struct Recorder {
    int every = 0;
    std::vector<TrialFrame>* frames = nullptr;
    Isometry bodyToObject;
    void operator()(int step, double time, const btRigidBody& obj,
                    const std::vector<Isometry>& fingers, bool gravityOn) const {
        if (every <= 0 || step % every != 0)
            return;
        TrialFrame f;
        f.time = time;
        f.object = fromBt(obj.getWorldTransform()) * bodyToObject;
        f.fingers = fingers;
        f.gravityOn = gravityOn;
        frames->push_back(std::move(f));
    }
};

} // namespace

double trialFriction(const Config& cfg, const std::string& gripper) {
    if (cfg.physics.friction >= 0)
        return cfg.physics.friction;
    if (gripper == "three_finger")
        return cfg.gripper.three_finger.friction;
    if (gripper == "parallel_jaw")
        return cfg.gripper.parallel_jaw.friction;
    return 0.5; // vacuum: the cup lip's friction for shear
}

std::vector<Vec3> gravityDirections(const Config& cfg) {
    std::vector<Vec3> d;
    if (cfg.physics.gravity_directions == "axes") {
        for (int axis = 0; axis < 3; ++axis)
            for (double s : {1.0, -1.0}) {
                Vec3 v = Vec3::Zero();
                v[axis] = s;
                d.push_back(v);
            }
        return d;
    }
    const int n = cfg.physics.direction_count;
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / n;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        d.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
    }
    return d;
}

namespace {

/// The state of a trial world when the grip has settled: every direction's hold starts from it
/// in a fresh world (the settle phase has no gravity, so it is the same for all directions).
struct Settled {
    bool ok = true;
    TrialOutcome failure; ///< when !ok: "missed" or "escaped"
    struct Body {
        btTransform pose;
        btVector3 v, w;
    };
    Body object;
    std::vector<Body> fingers;
    double lock = 0; ///< slider position of the first finger
    int step = 0;
    double time = 0;
    std::vector<TrialFrame> frames;
};

Settled::Body stateOf(const btRigidBody& b) {
    return {b.getWorldTransform(), b.getLinearVelocity(), b.getAngularVelocity()};
}
void restore(btRigidBody& b, const Settled::Body& s) {
    b.setWorldTransform(s.pose);
    b.setInterpolationWorldTransform(s.pose);
    b.setLinearVelocity(s.v);
    b.setAngularVelocity(s.w);
    b.setInterpolationLinearVelocity(s.v);
    b.setInterpolationAngularVelocity(s.w);
}

/// One trial world. With `capture`, only the settle phase runs and its end state is stored;
/// with `from`, the world starts in that state and only the hold phase runs.
TrialRun simulate(const GraspCandidate& c, const Vec3& gravityDir, const CollisionModel& model,
                  const Config& cfg, const std::string& gripper, int recordEvery,
                  const TaskContext& task, Settled* capture, const Settled* from) {
    const auto& P = cfg.physics;
    const double dt = P.time_step;
    const double mu = trialFriction(cfg, gripper);
    const bool vacuum = gripper == "vacuum";
    if (c.contacts.empty() || c.contacts.size() != c.normals.size())
        throw Error("physics: candidate " + std::to_string(c.id) + " has no contacts");

    TrialRun run;
    run.outcome.gravity = gravityDir.normalized();
    World w;
    w.world.setGravity(btVector3(0, 0, 0));
    btContactSolverInfo& si = w.world.getSolverInfo();
    si.m_numIterations = P.solver_iterations;
    si.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;

    // The object.
    const Isometry bodyFrame = model.bodyFrame();
    {
        btRigidBody::btRigidBodyConstructionInfo ci(model.mass(), nullptr, model.impl().shape.get(),
                                                    toBt(model.principalInertia()));
        // Bullet combines friction as f0 f1 and torsional/rolling friction as s0 f1 + s1 f0:
        // with friction 1 and no torsion of its own, the object leaves both to the fingertip.
        ci.m_friction = 1.0;
        ci.m_rollingFriction = 0.0;
        ci.m_spinningFriction = 0.0;
        ci.m_restitution = 0.0;
        ci.m_startWorldTransform = toBt(bodyFrame);
        w.bodies.push_back(std::make_unique<btRigidBody>(ci));
    }
    btRigidBody& obj = *w.bodies.back();
    obj.setActivationState(DISABLE_DEACTIVATION);
    w.world.addRigidBody(&obj);

    Recorder rec{recordEvery, &run.frames, bodyFrame.inverse()};
    std::vector<Isometry> fingerPoses;
    std::vector<Finger> fingers;
    const double h = 0.5 * P.finger_size;
    const double gap = 0.001;

    btFixedConstraint* cup = nullptr;
    btJointFeedback cupFeedback;
    Vec3 cupNormal = Vec3::UnitZ();
    if (vacuum) {
        // The attachment, at the contact, in the object's body frame and in the world.
        cupNormal = c.normals[0].normalized();
        const Isometry cupPose = frameWithX(-cupNormal, c.approach, c.contacts[0]);
        const btTransform inObj = toBt(bodyFrame.inverse() * cupPose);
        auto fixed = std::make_unique<btFixedConstraint>(obj, w.ground, inObj, toBt(cupPose));
        fixed->setJointFeedback(&cupFeedback);
        cup = fixed.get();
        w.world.addConstraint(cup, true);
        w.constraints.push_back(std::move(fixed));
        fingerPoses.push_back(cupPose);
    } else {
        const std::vector<Vec3> dirs = closingDirections(c, gripper);
        double span = 0;
        for (const Vec3& p : c.contacts)
            span = std::max(span, (p - c.center).norm());
        for (std::size_t i = 0; i < c.contacts.size(); ++i) {
            const Vec3 p = c.contacts[i], d = dirs[i];
            Finger f;
            f.dir = d;
            auto box = std::make_unique<btBoxShape>(btVector3(h, h, h));
            // Start a gap outside the contact, walking outward along the closing line while the
            // fingertip would overlap the collision model: a decomposition's pieces bulge past
            // the mesh (up to hacd_concavity), and a fingertip started inside one is shot out.
            f.start = p - d * (h + gap);
            {
                btCollisionObject probe;
                probe.setCollisionShape(box.get());
                for (int k = 0; k < 60; ++k) {
                    probe.setWorldTransform(toBt(frameWithX(d, c.approach, f.start)));
                    OverlapTest overlap;
                    w.world.contactPairTest(&probe, &obj, overlap);
                    if (!overlap.hit)
                        break;
                    f.start -= d * 0.0005;
                }
            }
            box->setMargin(std::min(0.0005, 0.2 * h));
            box->initializePolyhedralFeatures();
            btVector3 inertia;
            box->calculateLocalInertia(P.finger_mass, inertia);
            btRigidBody::btRigidBodyConstructionInfo ci(P.finger_mass, nullptr, box.get(), inertia);
            ci.m_friction = mu;
            ci.m_spinningFriction = mu * P.pad_radius;
            // Bullet applies torsional friction only when rolling friction is on; a negligible
            // rolling resistance switches it on.
            ci.m_rollingFriction = 1e-9;
            ci.m_restitution = 0.0;
            const Isometry pose = frameWithX(d, c.approach, f.start);
            ci.m_startWorldTransform = toBt(pose);
            w.shapes.push_back(std::move(box));
            w.bodies.push_back(std::make_unique<btRigidBody>(ci));
            f.body = w.bodies.back().get();
            f.body->setFlags(f.body->getFlags() | BT_DISABLE_WORLD_GRAVITY);
            // Friction anchors: a sticking contact keeps its points on both bodies and the
            // solver corrects their drift, so static friction does not creep under a load.
            f.body->setCollisionFlags(f.body->getCollisionFlags() |
                                      btCollisionObject::CF_HAS_FRICTION_ANCHOR);
            f.body->setActivationState(DISABLE_DEACTIVATION);
            w.world.addRigidBody(f.body);
            // Slider along the finger's x axis (= closing direction), no rotation.
            auto slider = std::make_unique<btSliderConstraint>(w.ground, *f.body, toBt(pose),
                                                               btTransform::getIdentity(), true);
            slider->setLowerAngLimit(0);
            slider->setUpperAngLimit(0);
            slider->setLowerLinLimit(-0.01);
            slider->setUpperLinLimit(gap + 2.0 * span + 2.0 * h);
            slider->setRestitutionLimLin(0);
            slider->setPoweredLinMotor(true);
            slider->setTargetLinMotorVelocity(P.close_speed);
            slider->setMaxLinMotorForce(P.grip_force);
            f.slider = slider.get();
            w.world.addConstraint(f.slider, true);
            w.constraints.push_back(std::move(slider));
            fingers.push_back(f);
            fingerPoses.push_back(pose);
        }
    }
    auto updateFingerPoses = [&] {
        for (std::size_t i = 0; i < fingers.size(); ++i)
            fingerPoses[i] = fromBt(fingers[i].body->getWorldTransform());
    };

    int step = from ? from->step : 0;
    double time = from ? from->time : 0.0;
    auto advance = [&](bool gravityOn) {
        w.world.stepSimulation(dt, 0, dt);
        ++step;
        if (step % 256 == 0)
            task.checkCancel();
        time += dt;
        updateFingerPoses();
        rec(step, time, obj, fingerPoses, gravityOn);
    };
    if (from && !vacuum) {
        restore(obj, from->object);
        for (std::size_t i = 0; i < fingers.size(); ++i)
            restore(*fingers[i].body, from->fingers[i]);
        updateFingerPoses();
        run.frames = from->frames;
    } else {
        rec(0, 0.0, obj, fingerPoses, false);
    }

    // Settle: close and squeeze without gravity.
    if (!vacuum && !from) {
        auto touchingNow = [&] {
            std::vector<bool> touching(fingers.size(), false);
            const int nm = w.dispatcher.getNumManifolds();
            for (int m = 0; m < nm; ++m) {
                const btPersistentManifold* man = w.dispatcher.getManifoldByIndexInternal(m);
                for (std::size_t i = 0; i < fingers.size(); ++i) {
                    const bool pair =
                        (man->getBody0() == &obj && man->getBody1() == fingers[i].body) ||
                        (man->getBody1() == &obj && man->getBody0() == fingers[i].body);
                    if (!pair)
                        continue;
                    for (int k = 0; k < man->getNumContacts(); ++k)
                        if (man->getContactPoint(k).getDistance() < 0.001)
                            touching[i] = true;
                }
            }
            return touching;
        };
        std::vector<bool> everTouched(fingers.size(), false);
        const int settleSteps = (int)std::ceil(P.settle_time / dt - 1e-9);
        // The grip has settled once every fingertip touches and nothing has moved faster than
        // 1 mm/s (or 1 deg/s) for 20 ms; the rest of settle_time is then skipped.
        const int calmNeeded = std::max(5, (int)std::ceil(0.02 / dt));
        int calm = 0;
        for (int i = 0; i < settleSteps; ++i) {
            advance(false);
            const std::vector<bool> t = touchingNow();
            bool all = true;
            for (std::size_t k = 0; k < t.size(); ++k) {
                everTouched[k] = everTouched[k] || t[k];
                all = all && t[k];
            }
            bool still = all && obj.getLinearVelocity().length() < 1e-3 &&
                         obj.getAngularVelocity().length() < 1.0 * kPi / 180.0;
            for (const Finger& f : fingers)
                still = still && f.body->getLinearVelocity().length() < 1e-3;
            calm = still ? calm + 1 : 0;
            if (calm >= calmNeeded)
                break;
        }
        // Every fingertip must touch the object when the grip has settled: one that never did
        // missed it; otherwise the squeeze pushed the object out of the grip.
        const std::vector<bool> touching = touchingNow();
        Settled& out = *capture;
        if (std::find(touching.begin(), touching.end(), false) != touching.end()) {
            const bool missed =
                std::find(everTouched.begin(), everTouched.end(), false) != everTouched.end();
            out.ok = false;
            out.failure.success = false;
            out.failure.result = missed ? "missed" : "escaped";
        }
        out.object = stateOf(obj);
        for (const Finger& f : fingers)
            out.fingers.push_back(stateOf(*f.body));
        out.lock = (fromBt(fingers[0].body->getWorldTransform().getOrigin()) - fingers[0].start)
                       .dot(fingers[0].dir);
        out.step = step;
        out.time = time;
        out.frames = std::move(run.frames);
        return run;
    }
    if (!vacuum) {
        // The hand holds the first finger where the grip left it; the others keep squeezing.
        Finger& f0 = fingers[0];
        f0.slider->setPoweredLinMotor(false);
        f0.slider->setLowerLinLimit(from->lock);
        f0.slider->setUpperLinLimit(from->lock);
    }

    // Hold: gravity along the trial direction.
    const btTransform ref = obj.getWorldTransform();
    const Vec3 g = run.outcome.gravity * P.gravity;
    obj.setGravity(toBt(g));
    const int holdSteps = (int)std::ceil(P.hold_time / dt - 1e-9);
    const double maxT = P.max_translation, maxR = P.max_rotation;
    const double suction = cfg.gripper.vacuum.suction_force;
    const double torqueLimit = suction * cfg.gripper.vacuum.cup_radius;
    int restSteps = 0;
    const int restNeeded = std::max(10, (int)std::ceil(0.05 / dt));
    // Speeds (m/s, deg/s) of the last restNeeded steps, a ring: the acceleration over the window.
    std::vector<std::pair<double, double>> speeds(std::size_t(restNeeded), {0.0, 0.0});
    // Once the outcome is decided it is frozen; a recorded trial keeps simulating for the
    // replay (the object falling, or holding to the end) without changing it.
    bool decided = false, attached = cup != nullptr;
    run.outcome.success = true;
    run.outcome.result = "held";
    auto decide = [&](bool success, const char* result) {
        run.outcome.success = success;
        run.outcome.result = result;
        decided = true;
    };
    for (int i = 0; i < holdSteps; ++i) {
        if (cup)
            cupFeedback = btJointFeedback();
        advance(true);
        if (attached) {
            // The wrench the cup exerts on the object, about the contact point.
            const Vec3 f = fromBt(cupFeedback.m_appliedForceBodyA);
            const Vec3 comWorld = fromBt(obj.getWorldTransform().getOrigin());
            const Vec3 tau =
                fromBt(cupFeedback.m_appliedTorqueBodyA) + (comWorld - c.contacts[0]).cross(f);
            const double pull = f.dot(cupNormal);
            const double shear = (f - pull * cupNormal).norm();
            if (pull > suction || shear > mu * suction || tau.norm() > torqueLimit) {
                w.world.removeConstraint(cup);
                attached = false;
                if (!decided)
                    decide(false, "released");
            }
        }
        const btTransform& now = obj.getWorldTransform();
        const double dT = (now.getOrigin() - ref.getOrigin()).length();
        const double dR = rotationDeg(now, ref);
        if (!decided) {
            run.outcome.translation = std::max(run.outcome.translation, dT);
            run.outcome.rotation = std::max(run.outcome.rotation, dR);
            if (dT > maxT || dR > maxR)
                decide(false, dT > maxT ? "slipped" : "rotated");
        }
        if (!decided) {
            // At rest with room to spare: even moving with the current speed and acceleration
            // (measured over the rest window) for the rest of the hold, the object would stay
            // within half the remaining tolerance, so the grasp holds. The acceleration term
            // keeps a slowly starting, unresisted spin from being called held.
            const double remaining = (holdSteps - i - 1) * dt;
            const double v = obj.getLinearVelocity().length();
            const double wdeg = obj.getAngularVelocity().length() * 180.0 / kPi;
            const std::size_t slot = std::size_t(i) % speeds.size();
            const bool full = i >= (int)speeds.size();
            const double window = double(speeds.size()) * dt;
            const double a = full ? std::max(0.0, (v - speeds[slot].first) / window) : 0.0;
            const double alpha = full ? std::max(0.0, (wdeg - speeds[slot].second) / window) : 0.0;
            speeds[slot] = {v, wdeg};
            const double driftT = v * remaining + 0.5 * a * remaining * remaining;
            const double driftR = wdeg * remaining + 0.5 * alpha * remaining * remaining;
            const bool resting = full && driftT < 0.5 * (maxT - dT) && driftR < 0.5 * (maxR - dR);
            restSteps = resting ? restSteps + 1 : 0;
            if (restSteps >= restNeeded)
                decide(true, "held");
        }
        if (decided && recordEvery <= 0)
            break;
        if (decided && !run.outcome.success && dT > 5.0 * std::max(maxT, 0.01))
            break; // the replay has shown the fall
    }
    return run;
}

/// The settle phase of `c` (nothing for vacuum: the cup attaches at once).
Settled settle(const GraspCandidate& c, const CollisionModel& model, const Config& cfg,
               const std::string& gripper, int recordEvery, const TaskContext& task) {
    Settled s;
    if (gripper != "vacuum") // the cup attaches at once: nothing to settle
        simulate(c, Vec3::UnitZ(), model, cfg, gripper, recordEvery, task, &s, nullptr);
    return s;
}

TrialRun hold(const GraspCandidate& c, const Vec3& gravity, const CollisionModel& model,
              const Config& cfg, const std::string& gripper, int recordEvery,
              const TaskContext& task, const Settled& settled) {
    if (!settled.ok) {
        TrialRun r;
        r.outcome = settled.failure;
        r.outcome.gravity = gravity.normalized();
        r.frames = settled.frames;
        return r;
    }
    return simulate(c, gravity, model, cfg, gripper, recordEvery, task, nullptr, &settled);
}

} // namespace

TrialRun runTrial(const GraspCandidate& c, const Vec3& gravity, const CollisionModel& model,
                  const Config& cfg, const std::string& gripper, int recordEvery,
                  const TaskContext& task) {
    const Settled s = settle(c, model, cfg, gripper, recordEvery, task);
    return hold(c, gravity, model, cfg, gripper, recordEvery, task, s);
}

std::vector<TrialRun> runTrials(const GraspCandidate& c, const CollisionModel& model,
                                const Config& cfg, const std::string& gripper, int recordEvery,
                                const TaskContext& task) {
    std::vector<TrialRun> runs;
    const Settled s = settle(c, model, cfg, gripper, recordEvery, task);
    const std::vector<Vec3> dirs = gravityDirections(cfg);
    for (std::size_t i = 0; i < dirs.size(); ++i) {
        task.checkCancel();
        runs.push_back(hold(c, dirs[i], model, cfg, gripper, recordEvery, task, s));
        task.progress(double(i + 1) / double(dirs.size()));
    }
    return runs;
}

} // namespace gf
