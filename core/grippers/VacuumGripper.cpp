// Vacuum candidate selection (docs/DESIGN.md 3.3). One candidate per sample: the work is O(N) rays
// (ring_samples + 1 for the ring and the centre, as many again for the approach), visited in a
// seeded order in chunks with the deterministic early stop of SelectionDriver.h.
#include "core/grippers/VacuumGripper.h"

#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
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

struct ChunkOut {
    selection::ChunkFunnel funnel{kFilterCount};
    std::vector<int> survivors; ///< sample indices
};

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
    using selection::Clock;
    using selection::since;
    const auto tStart = Clock::now();
    const Params P = makeParams(in.config);
    SelectionResult res;
    res.gripper = name();
    res.funnel = filters();

    const std::size_t N = in.samples.samples.size();
    const selection::SampleArrays arrays = selection::sampleArrays(in.samples);
    const auto& pos = arrays.pos;
    const auto& nrm = arrays.nrm;
    const auto& valid = arrays.valid;
    const std::vector<int> order = selection::seededOrder(N, in.seed, "vacuum.order");

    // Each chunk runs the filters stage by stage over its remaining samples, so the funnel
    // reports per-filter times; the per-sample analyses live only for the chunk.
    auto processChunk = [&](std::size_t b, std::size_t e, ChunkOut& co) {
        selection::ChunkFunnel& f = co.funnel;
        std::vector<int> idx;
        std::vector<CupAnalysis> an;
        auto t0 = Clock::now();
        f.in[kRing] += (long long)(e - b);
        for (std::size_t k = b; k < e; ++k) {
            const int i = order[k];
            CupAnalysis A;
            if (valid[std::size_t(i)] &&
                ringStage(pos[std::size_t(i)], nrm[std::size_t(i)], P, in.scene, A, false)) {
                idx.push_back(i);
                an.push_back(std::move(A));
            } else {
                f.reject(in.keepRejected, kRing, i);
            }
        }
        f.out[kRing] += (long long)idx.size();
        f.sec[kRing] += since(t0);
        auto run = [&](int filter, auto&& pass) {
            const auto t = Clock::now();
            f.in[std::size_t(filter)] += (long long)idx.size();
            std::size_t keep = 0;
            for (std::size_t k = 0; k < idx.size(); ++k) {
                if (pass(idx[k], an[k])) {
                    idx[keep] = idx[k];
                    if (keep != k)
                        an[keep] = std::move(an[k]);
                    ++keep;
                } else {
                    f.reject(in.keepRejected, filter, idx[k]);
                }
            }
            idx.resize(keep);
            an.resize(keep);
            f.out[std::size_t(filter)] += (long long)keep;
            f.sec[std::size_t(filter)] += since(t);
        };
        run(kPlane, [&](int i, CupAnalysis& A) {
            fitPlane(nrm[std::size_t(i)], A);
            return planeStage(P, A);
        });
        run(kNormalAngle,
            [&](int i, CupAnalysis& A) { return angleStage(nrm[std::size_t(i)], P, A); });
        run(kApproach, [&](int i, CupAnalysis& A) {
            return approachStage(nrm[std::size_t(i)], P, in.scene, A);
        });
        co.survivors = std::move(idx);
    };

    const auto survivors = selection::collectSurvivors<ChunkOut>(
        N, in.config, task, res,
        [&](std::size_t b, std::size_t e, ChunkOut& co) { processChunk(b, e, co); });

    std::vector<Vec3> centers(survivors.size()), axes(survivors.size());
    for (std::size_t k = 0; k < survivors.size(); ++k) {
        centers[k] = pos[std::size_t(survivors[k])];
        axes[k] = nrm[std::size_t(survivors[k])];
    }
    std::vector<int> keep =
        selection::capSurvivors(centers, axes, in.config.selection.max_candidates, in.mesh);
    std::sort(keep.begin(), keep.end(),
              [&](int a, int b) { return survivors[std::size_t(a)] < survivors[std::size_t(b)]; });
    res.candidates.resize(keep.size());
    for (std::size_t k = 0; k < keep.size(); ++k) {
        const int i = survivors[std::size_t(keep[k])];
        GraspCandidate& c = res.candidates[k];
        fillCandidate(pos[std::size_t(i)], nrm[std::size_t(i)], c);
        c.samples = {i};
        c.id = int(k);
    }
    task.progress(1.0);
    res.seconds = since(tStart);
    return res;
}

} // namespace gf
