// Vacuum candidate selection (docs/DESIGN.md 3.3). One candidate per sample: the work is O(N) rays
// (ring_samples + 1 for the ring and the centre, as many again for the approach), visited by the
// driver every gripper shares (internal/SelectionDriver.h: seeded order, chunks, deterministic
// early stop, cap, canonical order, ids); this file supplies the cup's filters.
#include "core/grippers/VacuumGripper.h"

#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "internal/GripperText.h"
#include "internal/SelectionDriver.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gf {
namespace {

enum Filter { kRing = 0, kPlane = 1, kNormalAngle = 2, kApproach = 3 };
constexpr int kFilterCount = 4;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Params {
    double radius = 0, compliance = 0, maxDeviation = 0, cosNormal = 1, approachLength = 0;
    double clearance = 0;
    int ringSamples = 3;
    std::vector<double> cosK, sinK; ///< ring angle table, theta_k = 2 pi k / K
};

Params makeParams(const Config& cfg) {
    const auto& g = cfg.gripper.vacuum;
    if (!(g.cup_radius > 0))
        throw ConfigError("gripper.vacuum.cup_radius must be > 0 (got " +
                          std::to_string(g.cup_radius) + ")");
    if (g.ring_samples < 3)
        throw ConfigError("gripper.vacuum.ring_samples must be >= 3 (got " +
                          std::to_string(g.ring_samples) + ")");
    if (!(g.compliance > 0))
        throw ConfigError("gripper.vacuum.compliance must be > 0 (got " +
                          std::to_string(g.compliance) + ")");
    Params p;
    p.radius = g.cup_radius;
    p.compliance = g.compliance;
    p.maxDeviation = g.max_plane_deviation;
    p.cosNormal = std::cos(degToRad(g.max_normal_angle));
    p.approachLength = g.approach_length;
    p.clearance = g.clearance;
    p.ringSamples = g.ring_samples;
    for (int k = 0; k < p.ringSamples; ++k) {
        const double t = 2.0 * kPi * double(k) / double(p.ringSamples);
        p.cosK.push_back(std::cos(t));
        p.sinK.push_back(std::sin(t));
    }
    return p;
}

// A hit counts only on a face oriented like the contact normal: a back face means the lifted
// ring point started inside material (a wall next to the cup), which is no seal either.
bool surfaceHit(const RayScene& scene, const Vec3& origin, const Vec3& n, double tfar, double& t) {
    const RayHit h = scene.intersect(origin, -n, 0.0, tfar);
    if (!h.hit || !(h.normal.dot(n) > 0))
        return false;
    t = h.t;
    return true;
}

// Contact ring: lifted ring points, rays along -n, each must hit within 2 x compliance (on a
// flat face at exactly `compliance`).
bool ringStage(const Vec3& p, const Vec3& n, const Params& P, const RayScene& scene, CupAnalysis& A,
               bool full) {
    const Vec3 t1 = anyPerpendicular(n);
    const Vec3 t2 = n.cross(t1);
    const std::size_t K = std::size_t(P.ringSamples);
    A.ringStart.resize(K);
    A.ringHits.resize(K);
    A.ringHit.assign(K, 0);
    A.ringDistance.assign(K, kInf);
    A.ringMisses = 0;
    const double tfar = 2.0 * P.compliance;
    for (std::size_t k = 0; k < K; ++k) {
        const Vec3 o = p + P.radius * (P.cosK[k] * t1 + P.sinK[k] * t2) + P.compliance * n;
        A.ringStart[k] = o;
        double t = 0;
        if (surfaceHit(scene, o, n, tfar, t)) {
            A.ringHit[k] = 1;
            A.ringDistance[k] = t;
            A.ringHits[k] = o - t * n;
        } else {
            A.ringHits[k] = o - tfar * n;
            ++A.ringMisses;
            if (!full)
                return false;
        }
    }
    double t = 0;
    A.centerHit = surfaceHit(scene, p + P.compliance * n, n, tfar, t)
                      ? Vec3(p + P.compliance * n - t * n)
                      : p;
    return A.ringMisses == 0;
}

// Least-squares plane through the ring hits (the eigenvector of the smallest eigenvalue of their
// scatter matrix), its largest deviation over the ring hits and the centre, and its tilt.
void fitPlane(const Vec3& n, CupAnalysis& A) {
    std::vector<Vec3> pts;
    for (std::size_t k = 0; k < A.ringHits.size(); ++k)
        if (A.ringHit[k])
            pts.push_back(A.ringHits[k]);
    if (pts.size() < 3)
        return;
    Vec3 m = Vec3::Zero();
    for (const Vec3& x : pts)
        m += x;
    m /= double(pts.size());
    Mat3 C = Mat3::Zero();
    for (const Vec3& x : pts)
        C += (x - m) * (x - m).transpose();
    const Eigen::SelfAdjointEigenSolver<Mat3> es(C);
    Vec3 pn = es.eigenvectors().col(0).normalized(); // eigenvalues ascending
    if (pn.dot(n) < 0)
        pn = -pn;
    A.planePoint = m;
    A.planeNormal = pn;
    double maxDev = std::abs((A.centerHit - m).dot(pn)), sq = 0;
    for (const Vec3& x : pts) {
        const double d = (x - m).dot(pn);
        maxDev = std::max(maxDev, std::abs(d));
        sq += d * d;
    }
    A.maxDeviation = maxDev;
    A.meanSquaredResidual = sq / double(pts.size());
    A.normalAngle = radToDeg(std::acos(std::clamp(pn.dot(n), -1.0, 1.0)));
    A.fitted = true;
}

bool planeStage(const Params& P, const CupAnalysis& A) {
    return A.fitted && A.maxDeviation <= P.maxDeviation;
}

bool angleStage(const Vec3& n, const Params& P, const CupAnalysis& A) {
    return A.fitted && A.planeNormal.dot(n) >= P.cosNormal;
}

// The cup cylinder along +n: rays from every ring hit and from the centre hit.
bool approachStage(const Vec3& n, const Params& P, const RayScene& scene, const CupAnalysis& A) {
    if (!(P.approachLength > 0))
        return true;
    const Vec3 lift = P.clearance * n;
    if (scene.occluded(A.centerHit + lift, n, 0.0, P.approachLength))
        return false;
    for (const Vec3& h : A.ringHits)
        if (scene.occluded(h + lift, n, 0.0, P.approachLength))
            return false;
    return true;
}

CupAnalysis analyze(const Vec3& p, const Vec3& n, const RayScene& scene, const Params& P,
                    bool full) {
    CupAnalysis A;
    const bool ring = ringStage(p, n, P, scene, A, full);
    if (!ring)
        A.failedFilter = kRing;
    if (!ring && !full)
        return A;
    fitPlane(n, A);
    if (A.failedFilter < 0 && !planeStage(P, A))
        A.failedFilter = kPlane;
    if (A.failedFilter < 0 && !angleStage(n, P, A))
        A.failedFilter = kNormalAngle;
    if (A.failedFilter >= 0 && !full)
        return A;
    if (A.ringMisses == 0 && !approachStage(n, P, scene, A) && A.failedFilter < 0)
        A.failedFilter = kApproach;
    return A;
}

void fillCandidate(const Vec3& p, const Vec3& n, GraspCandidate& c) {
    c.contacts = {p};
    c.normals = {n};
    c.center = p;
    c.axis = n;
    c.approach = -n;
    c.width = 0;
    c.mode.clear();
    c.freeApproaches = {0};
}

std::vector<FilterStats> filterList() {
    return {
        {"contact_ring",
         "ring_samples rays from the cup's lip (cup_radius around the contact, lifted by "
         "compliance along the normal) cast along -n all hit the surface within 2 x compliance "
         "(a miss = a hole or an edge under the lip: no seal)",
         0, 0, 0},
        {"plane_fit",
         "Every ring hit and the surface under the cup centre lie within max_plane_deviation of "
         "the least-squares plane through the ring hits",
         0, 0, 0},
        {"normal_angle", "angle(fitted plane normal, contact normal) <= max_normal_angle", 0, 0, 0},
        {"approach_collision",
         "The cup cylinder (cup_radius) along the normal for approach_length is free of the mesh "
         "(rays along +n from every ring hit and the centre)",
         0, 0, 0},
    };
}

/// One proposal: a sample whose ring passed, with what the filters measured on it.
struct CupProposal {
    int sample = 0;
    CupAnalysis A;
};

/// The vacuum candidate search for selection::runSelection: one cup per sample; the contact ring
/// is filter 0 (it rejects samples), then the plane fit, the tilt and the approach.
struct Search {
    using Proposal = CupProposal;
    Params P;
    const selection::SampleArrays& a;
    const RayScene& scene;

    bool generate(int i, std::vector<Proposal>& out) const {
        Proposal r;
        r.sample = i;
        if (!a.valid[std::size_t(i)] ||
            !ringStage(a.pos[std::size_t(i)], a.nrm[std::size_t(i)], P, scene, r.A, false))
            return false;
        out.push_back(std::move(r));
        return true;
    }

    bool pass(int filter, Proposal& r) const {
        const Vec3& n = a.nrm[std::size_t(r.sample)];
        switch (filter) {
        case kPlane:
            fitPlane(n, r.A);
            return planeStage(P, r.A);
        case kNormalAngle:
            return angleStage(n, P, r.A);
        case kApproach:
            return approachStage(n, P, scene, r.A);
        default:
            return false;
        }
    }

    /// A kept cup needs only its sample: the ring analysis of every survivor would otherwise
    /// live until the cap.
    void shrink(Proposal& r) const { r.A = CupAnalysis(); }

    selection::CandidateKey key(const Proposal& r) const { return {{r.sample, -1, -1}, 0}; }
    Vec3 capCenter(const Proposal& r) const { return a.pos[std::size_t(r.sample)]; }
    Vec3 capAxis(const Proposal& r) const { return a.nrm[std::size_t(r.sample)]; }
    void fill(const Proposal& r, GraspCandidate& c) const {
        fillCandidate(a.pos[std::size_t(r.sample)], a.nrm[std::size_t(r.sample)], c);
        c.samples = {r.sample};
    }
};

/// Friction of the cup's lip against the surface: it bounds the shear the seal holds in the
/// physics trial (mu x suction_force) unless physics.friction is set.
constexpr double kLipFriction = 0.5;

} // namespace

std::vector<FilterStats> VacuumGripper::filters() const {
    return filterList();
}

CupAnalysis VacuumGripper::analyzeCup(const Vec3& p, const Vec3& n, const RayScene& scene,
                                      const Config& cfg, bool full) {
    const Params P = makeParams(cfg);
    if (!p.allFinite() || !n.allFinite() || !(n.norm() > 0)) {
        CupAnalysis A;
        A.failedFilter = kRing;
        return A;
    }
    return analyze(p, n.normalized(), scene, P, full);
}

CupPose VacuumGripper::cupPose(const GraspCandidate& c, const RayScene& scene, const Config& cfg) {
    CupPose pose;
    pose.lipRadius = cfg.gripper.vacuum.cup_radius;
    pose.shaftLength = cfg.gripper.vacuum.approach_length;
    if (c.contacts.empty() || c.normals.empty()) {
        (void)makeParams(cfg); // the same parameter checks as a real cup
        pose.analysis.failedFilter = kRing;
        return pose;
    }
    const Vec3& p = c.contacts[0];
    const Vec3& n = c.normals[0];
    pose.analysis = analyzeCup(p, n, scene, cfg, true);
    pose.contact = p;
    pose.axis = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::UnitZ();
    pose.lipCenter = p;
    const CupAnalysis& A = pose.analysis;
    const double cosTilt = pose.axis.dot(A.planeNormal);
    if (A.fitted && std::abs(cosTilt) > 1e-6)
        pose.lipCenter = p + pose.axis * ((A.planePoint - p).dot(A.planeNormal) / cosTilt);
    return pose;
}

int VacuumGripper::classifyContact(const Vec3& p, const Vec3& n, const RayScene& scene,
                                   const Config& cfg, GraspCandidate* out) const {
    const CupAnalysis A = analyzeCup(p, n, scene, cfg, false);
    if (A.failedFilter >= 0)
        return A.failedFilter;
    if (out) {
        fillCandidate(p, n.normalized(), *out);
        out->samples = {-1};
    }
    return -1;
}

SelectionResult VacuumGripper::select(const SelectionInput& in, const TaskContext& task) const {
    const Params P = makeParams(in.config);
    return selection::runSelection(*this, in, task, [&](const selection::SampleArrays& arrays) {
        return Search{P, arrays, in.scene};
    });
}

std::string VacuumGripper::description() const {
    return "Vacuum gripper: a suction cup seals on a ring around one contact, coming in along "
           "the contact normal, and holds by suction";
}

double VacuumGripper::friction(const Config&) const {
    return kLipFriction;
}

std::optional<SuctionCup> VacuumGripper::suctionCup(const Config& cfg) const {
    return SuctionCup{cfg.gripper.vacuum.cup_radius, cfg.gripper.vacuum.suction_force};
}

std::optional<SealMeasurement> VacuumGripper::seal(const GraspCandidate& c, const RayScene& scene,
                                                   const Config& cfg) const {
    SealMeasurement m;
    m.compliance = cfg.gripper.vacuum.compliance;
    m.maxPlaneDeviation = cfg.gripper.vacuum.max_plane_deviation;
    if (c.contacts.empty() || c.normals.empty())
        return m;
    const CupAnalysis A = analyzeCup(c.contacts[0], c.normals[0], scene, cfg, true);
    m.sealed = A.ringMisses == 0 && A.fitted;
    m.ringDistance = A.ringDistance;
    m.meanSquaredResidual = A.meanSquaredResidual;
    return m;
}

PhysicsHand VacuumGripper::physicsHand(const GraspCandidate& c, const Config& cfg) const {
    return suctionHand(c, *suctionCup(cfg), friction(cfg));
}

GripperBody VacuumGripper::body(const GraspCandidate&, const Config& cfg) const {
    return openBody(cfg);
}

GripperBody VacuumGripper::openBody(const Config& cfg) const {
    // The cup's bellows, lip radius, 0.8 x radius tall from the lip back, then the shaft (0.3 x
    // radius) up to approach_length: both lie inside the cylinder of cup_radius and
    // approach_length whose ring and centre rays the approach filter casts.
    const auto& g = cfg.gripper.vacuum;
    const double r = g.cup_radius, neck = 0.8 * r;
    GripperBody b;
    BodyPart lip;
    lip.role = "cup_lip";
    lip.shape = BodyShape::Cylinder;
    lip.size = Vec3(r, r, neck);
    lip.pose.translation() = Vec3(0, 0, -0.5 * neck);
    b.parts.push_back(lip);
    if (g.approach_length > neck) {
        BodyPart shaft;
        shaft.role = "shaft";
        shaft.shape = BodyShape::Cylinder;
        shaft.size = Vec3(0.3 * r, 0.3 * r, g.approach_length - neck);
        shaft.pose.translation() = Vec3(0, 0, -0.5 * (g.approach_length + neck));
        b.parts.push_back(shaft);
    }
    return b;
}

Isometry VacuumGripper::pose(const GraspCandidate& c) const {
    // Origin at the contact, z along the approach (into the surface), x any perpendicular.
    const Vec3 z = c.approach.norm() > 0 ? Vec3(c.approach.normalized()) : Vec3::UnitZ();
    const Vec3 origin = c.contacts.empty() ? c.center : c.contacts[0];
    return frameFromZ(origin, z, anyPerpendicular(z));
}

GripperFrameInfo VacuumGripper::frame() const {
    GripperFrameInfo f;
    f.origin = "the contact: the centre of the cup's lip on the surface";
    f.x = "anyPerpendicular(z) = normalize(z x r), r the first of the object-frame axes x, y, "
          "z whose component |z_i| < 0.57 (the cup is round: any x is as good)";
    f.y = "z x x";
    f.z = std::string(kZIsApproach) + "; equals -n, the inward surface normal at the contact";
    f.freeApproaches = "index 0 only: the approach itself";
    f.graspnet = "GraspNet-1Billion has no suction frame; SuctionNet-1Billion's suction "
                 "direction is our -z (the outward normal) at the same point";
    f.acronym = "ACRONYM has no suction frame";
    f.body = "the cup's lip and shaft are fixed to the gripper frame: place the mesh by "
             "T_object_gripper";
    return f;
}

std::vector<std::pair<std::string, double>>
VacuumGripper::recordParameters(const Config& cfg) const {
    return {{"approach_count", 1}, {"cup_radius", cfg.gripper.vacuum.cup_radius}};
}

std::string VacuumGripper::summary(const GraspCandidate& c, const Config& cfg,
                                   const RayScene* scene) const {
    std::string s = "cup radius " + formatShort(cfg.gripper.vacuum.cup_radius) + " m";
    if (!scene)
        return s;
    const CupAnalysis& a = cupPose(c, *scene, cfg).analysis;
    return s + ", " + std::to_string(int(a.ringHit.size()) - a.ringMisses) + " of " +
           std::to_string(a.ringHit.size()) + " ring rays hit, plane deviation " +
           formatFixed(1000 * a.maxDeviation, 3) + " mm, tilt " + formatFixed(a.normalAngle, 2) +
           " deg";
}

} // namespace gf
