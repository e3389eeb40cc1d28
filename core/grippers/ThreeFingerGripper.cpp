// Three-finger candidate selection (docs/DESIGN.md 3.3; definitions in ThreeFingerGripper.h). The
// search driver (seeded order, chunks, batches, early stop, cap) is SelectionDriver.h's, as for
// the parallel jaw, so the result is identical for any thread count.
#include "core/grippers/ThreeFingerGripper.h"

#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/grasp/Wrench.h"
#include "internal/SelectionDriver.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace gf {
namespace {

enum Filter { kSearch = 0, kTriangle = 1, kInward = 2, kApproach = 3, kForceClosure = 4 };
constexpr int kFilterCount = 5;
/// Friction-cone edges of the force-closure filter (docs/DESIGN.md 3.4's linearization). Fixed
/// here, not metrics.epsilon.cone_edges: selection must not depend on metrics.* options.
constexpr int kConeEdges = 8;
/// Angles of p2 and p3 from p1 seen from the grasp centre guess, one triple each: 120 deg (a
/// regular three-finger hand: round objects) and 90 deg (a "T": boxes, whose faces turn the
/// contacts' normals away from a 120-degree triangle's centroid beyond the friction cone).
constexpr double kSpreads[2] = {2.0 * kPi / 3.0, kPi / 2.0};

struct Params {
    double aperture = 0, cosFriction = 1, sinPlane = 1, minAngle = 0, fingerLength = 0;
    double clearance = 0, mu = 0;
    int planes = 1;
    std::vector<double> depths; ///< finger ray depths, deepest first
};

Params makeParams(const Config& cfg) {
    const auto& g = cfg.gripper.three_finger;
    if (!(g.max_aperture > 0))
        throw ConfigError("gripper.three_finger.max_aperture must be > 0 (got " +
                          std::to_string(g.max_aperture) + ")");
    if (g.plane_count < 1)
        throw ConfigError("gripper.three_finger.plane_count must be >= 1 (got " +
                          std::to_string(g.plane_count) + ")");
    if (g.finger_rays < 1)
        throw ConfigError("gripper.three_finger.finger_rays must be >= 1 (got " +
                          std::to_string(g.finger_rays) + ")");
    if (g.friction < 0)
        throw ConfigError("gripper.three_finger.friction must be >= 0");
    Params p;
    p.aperture = g.max_aperture;
    p.mu = g.friction;
    p.cosFriction = 1.0 / std::sqrt(1.0 + g.friction * g.friction); // cos(atan mu)
    p.sinPlane = std::sin(degToRad(g.max_normal_plane_angle));
    p.minAngle = degToRad(g.min_contact_angle);
    p.fingerLength = g.finger_length;
    p.clearance = g.clearance;
    p.planes = g.plane_count;
    for (int r = g.finger_rays - 1; r >= 0; --r)
        p.depths.push_back(
            g.finger_rays == 1 ? 0.0 : p.fingerLength * double(r) / double(g.finger_rays - 1));
    return p;
}

/// One triple with unit outward normals, and what the filters derive from it.
struct Triple {
    std::array<Vec3, 3> p, n;
    Vec3 centroid = Vec3::Zero(), axis = Vec3::UnitZ();
};

/// Centroid and the unit plane normal; false for a degenerate (collinear) triple.
bool prepare(Triple& t) {
    t.centroid = (t.p[0] + t.p[1] + t.p[2]) / 3.0;
    const Vec3 a = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]);
    const double len = a.norm();
    if (!(len > 0) || !a.allFinite())
        return false;
    t.axis = a / len;
    return true;
}

// Circumradius R = abc / (4 area) (area = |cross| / 2) and the smallest angle (the one opposite
// the shortest side, from the law of cosines via atan2 for accuracy).
bool passTriangle(const Triple& t, const Params& P) {
    const double a = (t.p[1] - t.p[2]).norm(), b = (t.p[0] - t.p[2]).norm(),
                 c = (t.p[0] - t.p[1]).norm();
    const double cross = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).norm();
    if (!(cross > 0))
        return false;
    if (a * b * c / (2.0 * cross) > P.aperture)
        return false;
    double smallest = kPi;
    for (int k = 0; k < 3; ++k) {
        const Vec3 u = t.p[std::size_t((k + 1) % 3)] - t.p[std::size_t(k)];
        const Vec3 v = t.p[std::size_t((k + 2) % 3)] - t.p[std::size_t(k)];
        smallest = std::min(smallest, std::atan2(u.cross(v).norm(), u.dot(v)));
    }
    return smallest >= P.minAngle;
}

bool passInward(const Triple& t, const Params& P) {
    for (std::size_t k = 0; k < 3; ++k) {
        const Vec3 in = -t.n[k];
        const Vec3 toC = t.centroid - t.p[k];
        const double len = toC.norm();
        if (!(len > 0))
            return false;
        if (in.dot(toC / len) < P.cosFriction)
            return false;
        if (std::abs(in.dot(t.axis)) > P.sinPlane)
            return false;
    }
    return true;
}

// Approach along s (the hand moves along +s onto the object; the palm is on the -s side).
// Finger k is the segment {p_k - s u : u in [0, finger_length]}. It starts opened at radius
// max_aperture from the centroid along r_k (the in-plane outward direction of its contact) and
// closes radially onto the contact. Rays (cheap and most often blocked first):
//   palm  - from the palm centre (centroid - s finger_length) to each open finger base;
//   tips  - from each open fingertip back along -s (the path the finger came in on);
//   sweep - finger_rays points along each finger, cast along its closing motion, stopping
//           `clearance` short of the contact so the surface it closes on does not block it.
bool sideFree(const Triple& t, const Vec3& s, const Params& P, const RayScene& scene) {
    const Vec3 palm = t.centroid - s * P.fingerLength;
    std::array<Vec3, 3> r;
    std::array<double, 3> travel;
    for (std::size_t k = 0; k < 3; ++k) {
        double len = 0;
        r[k] = fingerOutward(t.p[k], t.centroid, t.axis, &len);
        travel[k] = std::max(0.0, P.aperture - len);
        if (scene.occluded(palm, r[k], 0.0, P.aperture))
            return false;
    }
    for (std::size_t k = 0; k < 3; ++k)
        if (scene.occluded(t.p[k] + r[k] * std::max(travel[k], P.clearance), -s))
            return false;
    for (double u : P.depths)
        for (std::size_t k = 0; k < 3; ++k) {
            const double len = travel[k] - P.clearance;
            if (len <= 0)
                continue;
            if (scene.occluded(t.p[k] + r[k] * travel[k] - s * u, -r[k], 0.0, len))
                return false;
        }
    return true;
}

/// Free approach indices: 0 = along +axis, 1 = along -axis.
bool passApproach(const Triple& t, const Params& P, const RayScene& scene, int& freeMask) {
    freeMask = 0;
    if (sideFree(t, t.axis, P, scene))
        freeMask |= 1;
    if (sideFree(t, -t.axis, P, scene))
        freeMask |= 2;
    return freeMask != 0;
}

bool passForceClosure(const Triple& t, const Params& P, const PreparedMesh& mesh) {
    return pointContactForceClosure({t.p[0], t.p[1], t.p[2]}, {-t.n[0], -t.n[1], -t.n[2]}, P.mu,
                                    kConeEdges, mesh.mass.com, torqueLength(mesh));
}

void fillCandidate(const Triple& t, int freeMask, GraspCandidate& c) {
    c.contacts = {t.p[0], t.p[1], t.p[2]};
    c.normals = {t.n[0], t.n[1], t.n[2]};
    c.center = t.centroid;
    c.axis = t.axis;
    c.freeApproaches.clear();
    if (freeMask & 1)
        c.freeApproaches.push_back(0);
    if (freeMask & 2)
        c.freeApproaches.push_back(1);
    c.approach = (freeMask & 1) ? t.axis : Vec3(-t.axis);
    c.width = 0;
    c.mode.clear();
}

std::vector<FilterStats> filterList() {
    return {
        {"triple_search",
         "Per sample: one ray along the inward normal finds the opposite side; in plane_count "
         "planes through that line, rays from the midpoint at +-120 deg give the other two "
         "contacts (at most plane_count triples per sample, never all N^3)",
         0, 0, 0},
        {"triangle_geometry",
         "Circumradius of the contact triangle <= max_aperture and its smallest angle >= "
         "min_contact_angle",
         0, 0, 0},
        {"inward_normals",
         "Each inward normal lies within the friction cone (atan mu) of the in-plane direction "
         "from its contact to the centroid, and within max_normal_plane_angle of the contact "
         "plane",
         0, 0, 0},
        {"approach_collision",
         "From at least one side of the contact plane, the three fingers (finger_length, opened "
         "to max_aperture) come in along the plane normal and close onto the contacts, and the "
         "palm clears the mesh (Embree rays)",
         0, 0, 0},
        {"force_closure",
         "Three frictional point contacts (8-edge cones at mu) in force closure: the origin "
         "strictly inside the convex hull of the contact wrenches (exact linear-program test)",
         0, 0, 0},
    };
}

struct Survivor {
    int sample, plane, freeMask;
    Triple t;
};

struct ChunkOut {
    selection::ChunkFunnel funnel{kFilterCount};
    std::vector<Survivor> survivors;
};

} // namespace

std::vector<FilterStats> ThreeFingerGripper::filters() const {
    return filterList();
}

int ThreeFingerGripper::classifyTriple(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& n,
                                       const RayScene& scene, const PreparedMesh& mesh,
                                       const Config& cfg, GraspCandidate* out) const {
    const Params P = makeParams(cfg);
    Triple t;
    for (std::size_t k = 0; k < 3; ++k) {
        if (!p[k].allFinite() || !n[k].allFinite() || !(n[k].norm() > 0))
            return kSearch;
        t.p[k] = p[k];
        t.n[k] = n[k].normalized();
    }
    if (!prepare(t) || !passTriangle(t, P))
        return kTriangle;
    if (!passInward(t, P))
        return kInward;
    int freeMask = 0;
    if (!passApproach(t, P, scene, freeMask))
        return kApproach;
    if (!passForceClosure(t, P, mesh))
        return kForceClosure;
    if (out) {
        fillCandidate(t, freeMask, *out);
        out->samples = {-1, -1, -1};
    }
    return -1;
}

SelectionResult ThreeFingerGripper::select(const SelectionInput& in,
                                           const TaskContext& task) const {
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
    const std::vector<int> order = selection::seededOrder(N, in.seed, "three_finger.order");
    const double reach = 2.0 * P.aperture;  // contacts of an admissible triangle are this close
    const double tnear = 1e-4 * P.aperture; // past the own face (single-precision rays)

    // Triples of sample i (the generation step): see ThreeFingerGripper.h.
    auto triplesOf = [&](int i, std::vector<std::pair<int, Triple>>& out) {
        const Vec3& p1 = pos[std::size_t(i)];
        const Vec3 d = -nrm[std::size_t(i)];
        const RayHit opp = in.scene.intersect(p1, d, tnear, reach);
        if (!opp.hit || !(opp.normal.dot(d) > 0)) // must leave the material through a back side
            return;
        const Vec3 c = p1 + d * (0.5 * opp.t);
        const Vec3 w0 = -d; // from c towards p1
        const Vec3 b1 = anyPerpendicular(d), b2 = d.cross(b1);
        for (int m = 0; m < P.planes; ++m) {
            const double phi = kPi * double(m) / double(P.planes);
            const Vec3 e = std::cos(phi) * b1 + std::sin(phi) * b2;
            const Vec3 a = d.cross(e); // plane normal, unit
            const Vec3 side = a.cross(w0);
            for (int sp = 0; sp < 2; ++sp) {
                const double cs = std::cos(kSpreads[sp]), sn = std::sin(kSpreads[sp]);
                Triple t;
                t.p[0] = p1;
                t.n[0] = nrm[std::size_t(i)];
                bool ok = true;
                for (int k = 1; k <= 2 && ok; ++k) {
                    const Vec3 w = cs * w0 + (k == 1 ? sn : -sn) * side;
                    const RayHit h = in.scene.intersect(c, w, 0.0, reach);
                    ok = h.hit;
                    if (ok) {
                        t.p[std::size_t(k)] = c + w * h.t;
                        t.n[std::size_t(k)] = h.normal;
                    }
                }
                if (ok)
                    out.push_back({2 * m + sp, t});
            }
        }
    };

    auto processChunk = [&](std::size_t b, std::size_t e, ChunkOut& co) {
        selection::ChunkFunnel& f = co.funnel;
        struct Rec {
            int sample, plane;
            Triple t;
            int freeMask;
        };
        std::vector<Rec> recs;
        auto t0 = Clock::now();
        std::vector<std::pair<int, Triple>> tmp;
        f.in[kSearch] += (long long)(e - b);
        for (std::size_t k = b; k < e; ++k) {
            const int i = order[k];
            if (!valid[std::size_t(i)])
                continue;
            tmp.clear();
            triplesOf(i, tmp);
            for (auto& [m, t] : tmp)
                recs.push_back({i, m, t, 0});
        }
        f.out[kSearch] += (long long)recs.size();
        f.sec[kSearch] += since(t0);
        auto run = [&](int filter, auto&& pass) {
            const auto t = Clock::now();
            f.in[std::size_t(filter)] += (long long)recs.size();
            std::size_t keep = 0;
            for (Rec& r : recs) {
                if (pass(r))
                    recs[keep++] = r;
                else
                    f.reject(in.keepRejected, filter, r.sample);
            }
            recs.resize(keep);
            f.out[std::size_t(filter)] += (long long)keep;
            f.sec[std::size_t(filter)] += since(t);
        };
        run(kTriangle, [&](Rec& r) { return prepare(r.t) && passTriangle(r.t, P); });
        run(kInward, [&](Rec& r) { return passInward(r.t, P); });
        run(kApproach, [&](Rec& r) { return passApproach(r.t, P, in.scene, r.freeMask); });
        run(kForceClosure, [&](Rec& r) { return passForceClosure(r.t, P, in.mesh); });
        for (const Rec& r : recs)
            co.survivors.push_back({r.sample, r.plane, r.freeMask, r.t});
    };

    const auto survivors = selection::collectSurvivors<ChunkOut>(
        N, in.config, task, res,
        [&](std::size_t b, std::size_t e, ChunkOut& co) { processChunk(b, e, co); });

    std::vector<Vec3> centers(survivors.size()), axes(survivors.size());
    for (std::size_t k = 0; k < survivors.size(); ++k) {
        centers[k] = survivors[k].t.centroid;
        axes[k] = survivors[k].t.axis;
    }
    std::vector<int> keep =
        selection::capSurvivors(centers, axes, in.config.selection.max_candidates, in.mesh);
    std::sort(keep.begin(), keep.end(), [&](int a, int b) {
        const Survivor& x = survivors[std::size_t(a)];
        const Survivor& y = survivors[std::size_t(b)];
        return std::tie(x.sample, x.plane) < std::tie(y.sample, y.plane);
    });
    res.candidates.resize(keep.size());
    for (std::size_t k = 0; k < keep.size(); ++k) {
        const Survivor& s = survivors[std::size_t(keep[k])];
        GraspCandidate& c = res.candidates[k];
        fillCandidate(s.t, s.freeMask, c);
        c.samples = {s.sample, -1, -1};
        c.id = int(k);
    }
    task.progress(1.0);
    res.seconds = since(tStart);
    return res;
}

} // namespace gf
