// One grasp trial in Bullet (docs/DESIGN.md 3.4, simulated_success). The world is the object frame
// at the start; the object is a free dynamic body; the gripper holds still in the world. The hand
// comes from the gripper as plain data (PhysicsHand, core/grasp/Hand.h): this file knows no
// gripper by name.
//
// Fingertips are small dynamic cubes, each on a slider that lets it move only along its closing
// axis, driven by a velocity motor whose force is bounded by physics.grip_force: they close at
// close_speed and then squeeze with grip_force. During the settle phase there is no gravity. Then
// the first fingertip is locked where it is (the hand holds its position, as a real gripper's
// non-backdrivable finger does) while the others keep squeezing, and gravity pulls along the trial
// direction for hold_time. The trial fails as soon as the object moved or turned more than the
// tolerances from where the grip left it.
//
// With physics.shake_time > 0 a held grasp is then shaken (as ACRONYM's evaluation does): the
// sliders and the cup hang from a kinematic palm instead of the static world, and the palm
// oscillates along the approach and about the grasp axis through the grasp centre while gravity
// keeps pulling (see shakePose()). The object's pose is then judged relative to the palm. Without
// a shake the palm is the static world, so the gravity-only trial is the paper's, bit for bit.
//
// Point contacts cannot resist twisting about their normal, so each fingertip gets Bullet's
// torsional ("spinning") friction mu x pad_radius: the soft-finger model of the epsilon metric.
//
// A suction cup is a fixed attachment at the contact that breaks when the pull along the cup axis
// exceeds its force, the shear exceeds mu x force, or the torque about the contact exceeds its
// torque limit; the object then falls.
//
// A trial runs in steps: world set-up (solver and object), hand set-up (fingertips on sliders, or
// the cup), then either the settle phase (shared by every gravity direction of a candidate, see
// Settled) or, from a settled state, the hold phase and its outcome.
#include "core/common/Error.h"
#include "core/grippers/Gripper.h"
#include "internal/PhysicsInternal.h"

#include <BulletCollision/CollisionShapes/btEmptyShape.h>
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
    /// The shake's moving palm (kinematic, colliding with nothing); absent without a shake.
    btEmptyShape palmShape;
    btDefaultMotionState palmMotion;
    std::unique_ptr<btRigidBody> palm;
    std::vector<std::unique_ptr<btCollisionShape>> shapes;
    std::vector<std::unique_ptr<btRigidBody>> bodies;
    std::vector<std::unique_ptr<btTypedConstraint>> constraints;

    ~World() {
        for (auto& c : constraints)
            world.removeConstraint(c.get());
        for (auto& b : bodies)
            world.removeRigidBody(b.get());
        if (palm)
            world.removeRigidBody(palm.get());
    }
    /// What the hand hangs from: the shake's palm, else the static world.
    btRigidBody& anchor() { return palm ? *palm : ground; }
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

double rotationDeg(const btTransform& a, const btTransform& b) {
    const btQuaternion q = a.getRotation() * b.getRotation().inverse();
    const double w = std::min(1.0, std::abs((double)q.getW()));
    return 2.0 * std::acos(w) * 180.0 / kPi;
}

/// The axes of the shake (world = object frame at the start): it translates along `linear` and
/// turns about `angular` through `centre`.
struct ShakeAxes {
    Vec3 centre = Vec3::Zero();
    Vec3 linear = Vec3::UnitZ();
    Vec3 angular = Vec3::UnitX();
};

/// The approach (linear) and the grasp axis (angular) of a hand, through its grasp centre: the
/// fingertips' centroid and the first fingertip's closing direction, or the cup's contact and its
/// frame's y axis (perpendicular to the cup axis).
ShakeAxes shakeAxes(const GraspCandidate& c, const PhysicsHand& hand) {
    ShakeAxes a;
    a.linear = c.approach.norm() > 0 ? Vec3(c.approach.normalized()) : Vec3::UnitZ();
    if (hand.cup) {
        a.centre = hand.cup->contact;
        a.angular = hand.cup->attach.linear().col(1);
        return a;
    }
    for (const PhysicsFingertip& f : hand.fingers)
        a.centre += f.start.translation();
    a.centre /= double(std::max<std::size_t>(1, hand.fingers.size()));
    a.angular = hand.fingers.empty() ? Vec3::UnitX() : hand.fingers[0].closing();
    return a;
}

/// The palm's pose at time t of the shake: x(t) = A e(t) sin(2 pi f t) along the linear axis and
/// theta(t) = R e(t) sin(2 pi f t) about the angular axis through the centre, e(t) = min(1, f t)
/// (one period of linear ramp, so the palm starts at rest and the first jolt is bounded).
Isometry shakePose(const ShakeAxes& a, const Config::physics_t& P, double t) {
    const double e = std::min(1.0, P.shake_frequency * t);
    const double s = e * std::sin(2.0 * kPi * P.shake_frequency * t);
    const Eigen::AngleAxisd turn(degToRad(P.shake_rotation) * s, a.angular);
    Isometry pose = Isometry::Identity();
    pose.linear() = turn.toRotationMatrix();
    pose.translation() = a.centre - pose.linear() * a.centre + a.linear * (P.shake_translation * s);
    return pose;
}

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

/// One trial world and its clock: the object, the hand, the recorded frames.
class Trial {
public:
    /// World set-up: the solver and the object (a free body in its principal frame, without
    /// gravity until the hold).
    Trial(const CollisionModel& model, const Config& cfg, TrialRun& run, int recordEvery,
          const TaskContext& task)
        : P_(cfg.physics), run_(run), task_(task), recordEvery_(recordEvery),
          bodyToObject_(model.bodyFrame().inverse()) {
        w_.world.setGravity(btVector3(0, 0, 0));
        btContactSolverInfo& si = w_.world.getSolverInfo();
        si.m_numIterations = P_.solver_iterations;
        si.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
        btRigidBody::btRigidBodyConstructionInfo ci(model.mass(), nullptr, model.impl().shape.get(),
                                                    toBt(model.principalInertia()));
        // Bullet combines friction as f0 f1 and torsional/rolling friction as s0 f1 + s1 f0:
        // with friction 1 and no torsion of its own, the object leaves both to the fingertip.
        ci.m_friction = 1.0;
        ci.m_rollingFriction = 0.0;
        ci.m_spinningFriction = 0.0;
        ci.m_restitution = 0.0;
        ci.m_startWorldTransform = toBt(model.bodyFrame());
        w_.bodies.push_back(std::make_unique<btRigidBody>(ci));
        obj_ = w_.bodies.back().get();
        obj_->setActivationState(DISABLE_DEACTIVATION);
        w_.world.addRigidBody(obj_);
        if (P_.shake_time > 0) {
            btRigidBody::btRigidBodyConstructionInfo pci(0, &w_.palmMotion, &w_.palmShape);
            w_.palm = std::make_unique<btRigidBody>(pci);
            w_.palm->setCollisionFlags(w_.palm->getCollisionFlags() |
                                       btCollisionObject::CF_KINEMATIC_OBJECT |
                                       btCollisionObject::CF_NO_CONTACT_RESPONSE);
            w_.palm->setActivationState(DISABLE_DEACTIVATION);
            // Mask 0: the palm takes part in no collision pair; it only carries the constraints.
            w_.world.addRigidBody(w_.palm.get(), btBroadphaseProxy::KinematicFilter, 0);
        }
    }

    /// Hand set-up: the cup's attachment, or every fingertip on its slider.
    void setUpHand(const PhysicsHand& hand, double mu) {
        if (hand.cup)
            addCup(*hand.cup);
        else
            for (const PhysicsFingertip& tip : hand.fingers)
                addFingertip(tip, mu);
    }

    /// Start from a settled state (fingertips restored, its frames kept) or from the set-up
    /// (frame 0 recorded).
    void startFrom(const Settled* from) {
        if (from) {
            step_ = from->step;
            time_ = from->time;
        }
        if (from && !fingers_.empty()) {
            restore(*obj_, from->object);
            for (std::size_t i = 0; i < fingers_.size(); ++i)
                restore(*fingers_[i].body, from->fingers[i]);
            updateFingerPoses();
            run_.frames = from->frames;
        } else {
            record(0, false);
        }
    }

    /// Settle: close and squeeze without gravity until the grip is calm (or settle_time ends);
    /// stores the end state (and "missed" / "escaped" when a fingertip does not touch).
    void settle(Settled& out);
    /// The hand holds the first fingertip where the grip left it; the others keep squeezing.
    void lockFirstFinger(double lock) {
        if (fingers_.empty())
            return;
        Finger& f0 = fingers_[0];
        f0.slider->setPoweredLinMotor(false);
        f0.slider->setLowerLinLimit(lock);
        f0.slider->setUpperLinLimit(lock);
    }
    /// Hold: gravity along `gravity` (unit) for hold_time; decides run.outcome.
    void hold(const Vec3& gravity, double mu);
    /// Shake a held grasp for shake_time (gravity stays on): "shaken" when the object moves or
    /// turns beyond the tolerances relative to the palm.
    void shake(const ShakeAxes& axes, double mu);

private:
    void addCup(const PhysicsCup& cup);
    void addFingertip(const PhysicsFingertip& tip, double mu);
    void advance(bool gravityOn) {
        w_.world.stepSimulation(P_.time_step, 0, P_.time_step);
        ++step_;
        if (step_ % 256 == 0)
            task_.checkCancel();
        time_ += P_.time_step;
        updateFingerPoses();
        record(step_, gravityOn);
    }
    void updateFingerPoses() {
        for (std::size_t i = 0; i < fingers_.size(); ++i)
            fingerPoses_[i] = fromBt(fingers_[i].body->getWorldTransform());
    }
    /// The object's pose relative to the palm (the world without a shake).
    btTransform objectInHand() const {
        return w_.palm ? w_.palm->getWorldTransform().inverse() * obj_->getWorldTransform()
                       : obj_->getWorldTransform();
    }
    /// Tracks the object against the tolerances from `ref` (relative to the palm); decides
    /// `failure` once they are exceeded. Returns the displacement (m, deg).
    std::pair<double, double> track(const btTransform& ref) {
        const btTransform now = objectInHand();
        const double dT = (now.getOrigin() - ref.getOrigin()).length();
        const double dR = rotationDeg(now, ref);
        TrialOutcome& out = run_.outcome;
        out.translation = std::max(out.translation, dT);
        out.rotation = std::max(out.rotation, dR);
        return {dT, dR};
    }
    void record(int step, bool gravityOn) {
        if (recordEvery_ <= 0 || step % recordEvery_ != 0)
            return;
        TrialFrame f;
        f.time = time_;
        f.object = fromBt(obj_->getWorldTransform()) * bodyToObject_;
        f.fingers = fingerPoses_;
        f.gravityOn = gravityOn;
        run_.frames.push_back(std::move(f));
    }
    /// One step with gravity on; a cup still `attached` that breaks in it is released (true).
    bool stepWithGravity(double mu, bool& attached) {
        if (cup_)
            cupFeedback_ = btJointFeedback();
        advance(true);
        if (!attached || !cupBreaks(mu))
            return false;
        w_.world.removeConstraint(cup_);
        attached = false;
        return true;
    }
    /// Per fingertip: it touches the object now (a contact closer than 1 mm).
    std::vector<bool> touching() const;
    /// The cup breaks: the wrench it exerted on the object in the last step exceeds its limits.
    bool cupBreaks(double mu) const;

    const Config::physics_t& P_;
    TrialRun& run_;
    const TaskContext& task_;
    int recordEvery_ = 0;
    Isometry bodyToObject_;
    World w_;
    btRigidBody* obj_ = nullptr;
    std::vector<Finger> fingers_;
    std::vector<Isometry> fingerPoses_; ///< fingertip poses, or the cup's attachment
    btFixedConstraint* cup_ = nullptr;
    btJointFeedback cupFeedback_;
    PhysicsCup cupSpec_;
    int step_ = 0;
    double time_ = 0;
};

void Trial::addCup(const PhysicsCup& cup) {
    // The attachment, at the contact, in the object's body frame and in the world.
    cupSpec_ = cup;
    const btTransform inObj = toBt(bodyToObject_ * cup.attach);
    auto fixed = std::make_unique<btFixedConstraint>(*obj_, w_.anchor(), inObj, toBt(cup.attach));
    fixed->setJointFeedback(&cupFeedback_);
    cup_ = fixed.get();
    w_.world.addConstraint(cup_, true);
    w_.constraints.push_back(std::move(fixed));
    fingerPoses_.push_back(cup.attach);
}

void Trial::addFingertip(const PhysicsFingertip& tip, double mu) {
    // The fingertip's box: the finger box of the gripper's body (Gripper::body()), or a cube of
    // physics.finger_size for a gripper without a body.
    const Vec3 half = 0.5 * tip.extent;
    const double h = half.minCoeff();
    Finger f;
    f.dir = tip.closing();
    f.start = tip.start.translation();
    Isometry pose = tip.start;
    auto box = std::make_unique<btBoxShape>(btVector3(half.x(), half.y(), half.z()));
    // Walk outward along the closing line while the fingertip would overlap the collision model:
    // a decomposition's pieces bulge past the mesh (up to hacd_concavity), and a fingertip
    // started inside one is shot out.
    {
        btCollisionObject probe;
        probe.setCollisionShape(box.get());
        for (int k = 0; k < 60; ++k) {
            pose.translation() = f.start;
            probe.setWorldTransform(toBt(pose));
            OverlapTest overlap;
            w_.world.contactPairTest(&probe, obj_, overlap);
            if (!overlap.hit)
                break;
            f.start -= f.dir * 0.0005;
        }
    }
    pose.translation() = f.start;
    box->setMargin(std::min(0.0005, 0.2 * h));
    box->initializePolyhedralFeatures();
    btVector3 inertia;
    box->calculateLocalInertia(P_.finger_mass, inertia);
    btRigidBody::btRigidBodyConstructionInfo ci(P_.finger_mass, nullptr, box.get(), inertia);
    ci.m_friction = mu;
    ci.m_spinningFriction = mu * P_.pad_radius;
    // Bullet applies torsional friction only when rolling friction is on; a negligible rolling
    // resistance switches it on.
    ci.m_rollingFriction = 1e-9;
    ci.m_restitution = 0.0;
    ci.m_startWorldTransform = toBt(pose);
    w_.shapes.push_back(std::move(box));
    w_.bodies.push_back(std::make_unique<btRigidBody>(ci));
    f.body = w_.bodies.back().get();
    f.body->setFlags(f.body->getFlags() | BT_DISABLE_WORLD_GRAVITY);
    // Friction anchors: a sticking contact keeps its points on both bodies and the solver
    // corrects their drift, so static friction does not creep under a load.
    f.body->setCollisionFlags(f.body->getCollisionFlags() |
                              btCollisionObject::CF_HAS_FRICTION_ANCHOR);
    f.body->setActivationState(DISABLE_DEACTIVATION);
    w_.world.addRigidBody(f.body);
    // Slider along the fingertip's x axis (= closing direction), no rotation.
    auto slider = std::make_unique<btSliderConstraint>(w_.anchor(), *f.body, toBt(pose),
                                                       btTransform::getIdentity(), true);
    slider->setLowerAngLimit(0);
    slider->setUpperAngLimit(0);
    slider->setLowerLinLimit(-0.01);
    slider->setUpperLinLimit(tip.travel);
    slider->setRestitutionLimLin(0);
    slider->setPoweredLinMotor(true);
    slider->setTargetLinMotorVelocity(P_.close_speed);
    slider->setMaxLinMotorForce(P_.grip_force);
    f.slider = slider.get();
    w_.world.addConstraint(f.slider, true);
    w_.constraints.push_back(std::move(slider));
    fingers_.push_back(f);
    fingerPoses_.push_back(pose);
}

std::vector<bool> Trial::touching() const {
    std::vector<bool> touching(fingers_.size(), false);
    const int nm = w_.dispatcher.getNumManifolds();
    for (int m = 0; m < nm; ++m) {
        const btPersistentManifold* man = w_.dispatcher.getManifoldByIndexInternal(m);
        for (std::size_t i = 0; i < fingers_.size(); ++i) {
            const bool pair = (man->getBody0() == obj_ && man->getBody1() == fingers_[i].body) ||
                              (man->getBody1() == obj_ && man->getBody0() == fingers_[i].body);
            if (!pair)
                continue;
            for (int k = 0; k < man->getNumContacts(); ++k)
                if (man->getContactPoint(k).getDistance() < 0.001)
                    touching[i] = true;
        }
    }
    return touching;
}

void Trial::settle(Settled& out) {
    std::vector<bool> everTouched(fingers_.size(), false);
    const double dt = P_.time_step;
    const int settleSteps = (int)std::ceil(P_.settle_time / dt - 1e-9);
    // The grip has settled once every fingertip touches and nothing has moved faster than
    // 1 mm/s (or 1 deg/s) for 20 ms; the rest of settle_time is then skipped.
    const int calmNeeded = std::max(5, (int)std::ceil(0.02 / dt));
    int calm = 0;
    for (int i = 0; i < settleSteps; ++i) {
        advance(false);
        const std::vector<bool> t = touching();
        bool all = true;
        for (std::size_t k = 0; k < t.size(); ++k) {
            everTouched[k] = everTouched[k] || t[k];
            all = all && t[k];
        }
        bool still = all && obj_->getLinearVelocity().length() < 1e-3 &&
                     obj_->getAngularVelocity().length() < 1.0 * kPi / 180.0;
        for (const Finger& f : fingers_)
            still = still && f.body->getLinearVelocity().length() < 1e-3;
        calm = still ? calm + 1 : 0;
        if (calm >= calmNeeded)
            break;
    }
    // Every fingertip must touch the object when the grip has settled: one that never did
    // missed it; otherwise the squeeze pushed the object out of the grip.
    const std::vector<bool> now = touching();
    if (std::find(now.begin(), now.end(), false) != now.end()) {
        const bool missed =
            std::find(everTouched.begin(), everTouched.end(), false) != everTouched.end();
        out.ok = false;
        out.failure.success = false;
        out.failure.result = missed ? "missed" : "escaped";
    }
    out.object = stateOf(*obj_);
    for (const Finger& f : fingers_)
        out.fingers.push_back(stateOf(*f.body));
    out.lock = (fromBt(fingers_[0].body->getWorldTransform().getOrigin()) - fingers_[0].start)
                   .dot(fingers_[0].dir);
    out.step = step_;
    out.time = time_;
    out.frames = std::move(run_.frames);
}

bool Trial::cupBreaks(double mu) const {
    // The wrench the cup exerts on the object, about the contact point.
    const Vec3 f = fromBt(cupFeedback_.m_appliedForceBodyA);
    const Vec3 comWorld = fromBt(obj_->getWorldTransform().getOrigin());
    // The cup's contact and axis move with the palm during a shake.
    const Isometry palm =
        w_.palm ? fromBt(w_.palm->getWorldTransform()) : Isometry(Isometry::Identity());
    const Vec3 tau =
        fromBt(cupFeedback_.m_appliedTorqueBodyA) + (comWorld - palm * cupSpec_.contact).cross(f);
    const Vec3 n = palm.linear() * cupSpec_.normal;
    const double pull = f.dot(n);
    const double shear = (f - pull * n).norm();
    const double suction = cupSpec_.cup.force;
    return pull > suction || shear > mu * suction || tau.norm() > cupSpec_.cup.torqueLimit();
}

void Trial::hold(const Vec3& gravity, double mu) {
    const double dt = P_.time_step;
    const btTransform ref = objectInHand();
    obj_->setGravity(toBt(Vec3(gravity * P_.gravity)));
    const int holdSteps = (int)std::ceil(P_.hold_time / dt - 1e-9);
    const double maxT = P_.max_translation, maxR = P_.max_rotation;
    int restSteps = 0;
    const int restNeeded = std::max(10, (int)std::ceil(0.05 / dt));
    // Speeds (m/s, deg/s) of the last restNeeded steps, a ring: the acceleration over the window.
    std::vector<std::pair<double, double>> speeds(std::size_t(restNeeded), {0.0, 0.0});
    // Once the outcome is decided it is frozen; a recorded trial keeps simulating for the
    // replay (the object falling, or holding to the end) without changing it.
    TrialOutcome& out = run_.outcome;
    bool decided = false, attached = cup_ != nullptr;
    out.success = true;
    out.result = "held";
    auto decide = [&](bool success, const char* result) {
        out.success = success;
        out.result = result;
        decided = true;
    };
    for (int i = 0; i < holdSteps; ++i) {
        if (stepWithGravity(mu, attached) && !decided)
            decide(false, "released");
        const btTransform now = objectInHand();
        const double dT = (now.getOrigin() - ref.getOrigin()).length();
        const double dR = rotationDeg(now, ref);
        if (!decided) {
            track(ref);
            if (dT > maxT || dR > maxR)
                decide(false, dT > maxT ? "slipped" : "rotated");
        }
        if (!decided) {
            // At rest with room to spare: even moving with the current speed and acceleration
            // (measured over the rest window) for the rest of the hold, the object would stay
            // within half the remaining tolerance, so the grasp holds. The acceleration term
            // keeps a slowly starting, unresisted spin from being called held.
            const double remaining = (holdSteps - i - 1) * dt;
            const double v = obj_->getLinearVelocity().length();
            const double wdeg = obj_->getAngularVelocity().length() * 180.0 / kPi;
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
        // A held grasp goes on to the shake at once, recorded or not, so that a recorded trial
        // (the replay) shakes from the same state and ends as the unrecorded one.
        if (decided && (recordEvery_ <= 0 || (out.success && w_.palm)))
            break;
        if (decided && !out.success && dT > 5.0 * std::max(maxT, 0.01))
            break; // the replay has shown the fall
    }
}

void Trial::shake(const ShakeAxes& axes, double mu) {
    TrialOutcome& out = run_.outcome;
    if (!w_.palm || !out.success)
        return;
    const double dt = P_.time_step;
    // Whole periods, so that the shake ends where it began.
    const double period = 1.0 / P_.shake_frequency;
    const int periods = std::max(1, (int)std::ceil(P_.shake_time / period - 1e-9));
    const int steps = (int)std::ceil(periods * period / dt - 1e-9);
    const btTransform ref = objectInHand();
    bool attached = cup_ != nullptr, decided = false;
    for (int i = 0; i < steps; ++i) {
        // The kinematic palm's next pose; Bullet derives its velocity from the motion state.
        w_.palmMotion.setWorldTransform(toBt(shakePose(axes, P_, double(i + 1) * dt)));
        stepWithGravity(mu, attached);
        if (!decided) {
            const auto [dT, dR] = track(ref);
            if (!attached && cup_ != nullptr) {
                out.success = false;
                out.result = "released";
                decided = true;
            } else if (dT > P_.max_translation || dR > P_.max_rotation) {
                out.success = false;
                out.result = "shaken";
                decided = true;
            }
        }
        if (decided && recordEvery_ <= 0)
            break;
        if (decided && (fromBt(obj_->getWorldTransform().getOrigin()) -
                        fromBt(w_.palm->getWorldTransform().getOrigin()))
                               .norm() > 0.5)
            break; // the replay has shown the fall
    }
}

/// The friction coefficient of a trial with `hand`.
double handFriction(const Config& cfg, const PhysicsHand& hand) {
    return cfg.physics.friction >= 0 ? cfg.physics.friction : hand.friction;
}

/// One trial world. With `capture`, only the settle phase runs and its end state is stored;
/// with `from`, the world starts in that state and only the hold phase runs.
TrialRun simulate(const GraspCandidate& c, const PhysicsHand& hand, const Vec3& gravityDir,
                  const CollisionModel& model, const Config& cfg, int recordEvery,
                  const TaskContext& task, Settled* capture, const Settled* from) {
    if (hand.empty())
        throw Error("physics: candidate " + std::to_string(c.id) + " has no contacts");
    const double mu = handFriction(cfg, hand);
    TrialRun run;
    run.outcome.gravity = gravityDir.normalized();
    Trial trial(model, cfg, run, recordEvery, task);
    trial.setUpHand(hand, mu);
    trial.startFrom(from);
    if (capture) {
        trial.settle(*capture);
        return run;
    }
    if (from)
        trial.lockFirstFinger(from->lock);
    trial.hold(run.outcome.gravity, mu);
    trial.shake(shakeAxes(c, hand), mu);
    return run;
}

/// The settle phase of `c` (nothing for a cup: it attaches at once).
Settled settle(const GraspCandidate& c, const PhysicsHand& hand, const CollisionModel& model,
               const Config& cfg, int recordEvery, const TaskContext& task) {
    Settled s;
    if (!hand.cup)
        simulate(c, hand, Vec3::UnitZ(), model, cfg, recordEvery, task, &s, nullptr);
    return s;
}

TrialRun hold(const GraspCandidate& c, const PhysicsHand& hand, const Vec3& gravity,
              const CollisionModel& model, const Config& cfg, int recordEvery,
              const TaskContext& task, const Settled& settled) {
    if (!settled.ok) {
        TrialRun r;
        r.outcome = settled.failure;
        r.outcome.gravity = gravity.normalized();
        r.frames = settled.frames;
        return r;
    }
    return simulate(c, hand, gravity, model, cfg, recordEvery, task, nullptr, &settled);
}

/// The hand of the registered gripper `gripper` at `c`.
PhysicsHand handOf(const GraspCandidate& c, const Config& cfg, const std::string& gripper) {
    const Gripper* g = findGripper(gripper);
    if (!g)
        throw ConfigError("physics: unknown gripper \"" + gripper + "\"");
    return g->physicsHand(c, cfg);
}

} // namespace

double trialFriction(const Config& cfg, const std::string& gripper) {
    if (cfg.physics.friction >= 0)
        return cfg.physics.friction;
    const Gripper* g = findGripper(gripper);
    if (!g)
        throw ConfigError("physics: unknown gripper \"" + gripper + "\"");
    return g->friction(cfg);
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

TrialRun runTrial(const GraspCandidate& c, const PhysicsHand& hand, const Vec3& gravity,
                  const CollisionModel& model, const Config& cfg, int recordEvery,
                  const TaskContext& task) {
    const Settled s = settle(c, hand, model, cfg, recordEvery, task);
    return hold(c, hand, gravity, model, cfg, recordEvery, task, s);
}

std::vector<TrialRun> runTrials(const GraspCandidate& c, const PhysicsHand& hand,
                                const CollisionModel& model, const Config& cfg, int recordEvery,
                                const TaskContext& task) {
    std::vector<TrialRun> runs;
    const Settled s = settle(c, hand, model, cfg, recordEvery, task);
    const std::vector<Vec3> dirs = gravityDirections(cfg);
    for (std::size_t i = 0; i < dirs.size(); ++i) {
        task.checkCancel();
        runs.push_back(hold(c, hand, dirs[i], model, cfg, recordEvery, task, s));
        task.progress(double(i + 1) / double(dirs.size()));
    }
    return runs;
}

TrialRun runTrial(const GraspCandidate& c, const Vec3& gravity, const CollisionModel& model,
                  const Config& cfg, const std::string& gripper, int recordEvery,
                  const TaskContext& task) {
    return runTrial(c, handOf(c, cfg, gripper), gravity, model, cfg, recordEvery, task);
}

std::vector<TrialRun> runTrials(const GraspCandidate& c, const CollisionModel& model,
                                const Config& cfg, const std::string& gripper, int recordEvery,
                                const TaskContext& task) {
    return runTrials(c, handOf(c, cfg, gripper), model, cfg, recordEvery, task);
}

} // namespace gf
