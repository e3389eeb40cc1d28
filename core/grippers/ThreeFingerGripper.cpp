// Three-finger candidate selection (docs/DESIGN.md 3.3; definitions in ThreeFingerGripper.h). The
// driver (seeded order, chunks, batches, early stop, cap, canonical order, ids) is the one every
// gripper shares (internal/SelectionDriver.h); this file supplies the triple generation and the
// filters.
#include "core/grippers/ThreeFingerGripper.h"

#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/grasp/Wrench.h"
#include "internal/GripperText.h"
#include "internal/SelectionDriver.h"

#include <algorithm>
#include <cmath>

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
    double fingerWidth = 0, thickness = 0, reach = 0;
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
    p.fingerWidth = g.finger_width;
    p.thickness = g.finger_thickness;
    p.reach = g.finger_reach;
    if (!(p.fingerWidth > 0) || !(p.thickness > 0))
        throw ConfigError("gripper.three_finger.finger_width and finger_thickness must be > 0");
    if (p.reach >= p.fingerLength)
        throw ConfigError("gripper.three_finger.finger_reach (" + std::to_string(p.reach) +
                          ") must be less than finger_length (" + std::to_string(p.fingerLength) +
                          ")");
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

/// The gripper frame of a triple approached along s: origin at the centroid, z = s, x towards
/// the first contact (ThreeFingerGripper::pose()).
Isometry tripleFrame(const std::array<Vec3, 3>& p, const Vec3& centroid, const Vec3& axis,
                     const Vec3& s) {
    return frameFromZ(centroid, s, fingerOutward(p[0], centroid, axis));
}

// The body approached along s (the hand moves along +s onto the object; the palm is on the -s
// side), built in the object frame and returned in the gripper frame T. Finger k is a box of
// thickness (along its closing direction -r_k, r_k the in-plane outward direction of its contact),
// finger_width and finger_length (along s), its tip finger_reach past the contact and its pad on
// the contact at the end of the stroke; it starts opened at radius max_aperture from the centroid
// and closes radially. The palm is a disk (thickness deep) behind the finger bases, wide enough
// to carry the closed fingers; the wrist a cylinder 0.04 m long behind it.
GripperBody tripleBody(const std::array<Vec3, 3>& p, const Vec3& centroid, const Vec3& axis,
                       const Vec3& s, const Isometry& T, const Params& P) {
    const Isometry inv = T.inverse();
    const double t = P.thickness, L = P.fingerLength;
    auto place = [&](BodyPart& part, const Isometry& world, const Vec3& openWorld) {
        part.pose = inv * world;
        part.open = inv.linear() * openWorld;
    };
    GripperBody b;
    double reachOut = 0;
    for (std::size_t k = 0; k < 3; ++k) {
        double len = 0;
        const Vec3 r = fingerOutward(p[k], centroid, axis, &len);
        reachOut = std::max(reachOut, len);
        BodyPart f;
        f.role = "finger" + std::to_string(k);
        f.contact = int(k);
        f.pad = inv * p[k];
        f.size = Vec3(t, P.fingerWidth, L);
        Isometry w = frameFromZ(p[k] + r * (0.5 * t) + s * (P.reach - 0.5 * L), s, -r);
        place(f, w, r * std::max(0.0, P.aperture - len));
        b.parts.push_back(f);
    }
    BodyPart palm;
    palm.role = "palm";
    palm.shape = BodyShape::Cylinder;
    palm.size = Vec3(reachOut + t, reachOut + t, t);
    place(palm, frameFromZ(centroid + s * (P.reach - L - 0.5 * t), s, T.linear().col(0)),
          Vec3::Zero());
    b.parts.push_back(palm);
    BodyPart wrist;
    wrist.role = "wrist";
    wrist.shape = BodyShape::Cylinder;
    wrist.size = Vec3(t, t, 0.04);
    place(wrist, frameFromZ(centroid + s * (P.reach - L - t - 0.02), s, T.linear().col(0)),
          Vec3::Zero());
    b.parts.push_back(wrist);
    return b;
}

// The selection's collision check keeps the finger lines (not the body()): rigid flat pads
// closing radially meet the demo cube's faces at up to 26 deg, so a swept pad's edge enters the
// face it closes on by more than clearance and the cube would have no candidates;
// a body check needs pads that turn to the surface (docs/PHYSICS.md, "The gripper's body in the
// selection and the trials").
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
                                    kConeEdges, mesh.mass.com, torqueLength(mesh), t.axis);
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
         "palm clears the mesh (Embree rays along the finger lines, not the body's boxes: rigid "
         "flat pads would need to turn to the surface)",
         0, 0, 0},
        {"force_closure",
         "Three frictional point contacts (8-edge cones at mu) in force closure: the origin "
         "strictly inside the convex hull of the contact wrenches (exact linear-program test)",
         0, 0, 0},
    };
}

/// One proposal: the sample, the plane and spread it came from (2 x plane + spread), the triple,
/// and (once approach_collision passed) its free sides.
struct TripleProposal {
    int sample = 0, plane = 0;
    Triple t;
    int freeMask = 0;
};

/// The three-finger candidate search for selection::runSelection: the triple generation
/// (filter 0, see ThreeFingerGripper.h) and the filter chain.
struct Search {
    using Proposal = TripleProposal;
    Params P;
    const selection::SampleArrays& a;
    const RayScene& scene;
    const PreparedMesh& mesh;
    double reach = 0; ///< contacts of an admissible triangle are this close
    double tnear = 0; ///< past the own face (single-precision rays)

    Search(const Params& params, const selection::SampleArrays& arrays, const RayScene& s,
           const PreparedMesh& m)
        : P(params), a(arrays), scene(s), mesh(m), reach(2.0 * params.aperture),
          tnear(1e-4 * params.aperture) {}

    bool generate(int i, std::vector<Proposal>& out) const {
        if (!a.valid[std::size_t(i)])
            return true;
        const Vec3& p1 = a.pos[std::size_t(i)];
        const Vec3 d = -a.nrm[std::size_t(i)];
        const RayHit opp = scene.intersect(p1, d, tnear, reach);
        if (!opp.hit || !(opp.normal.dot(d) > 0)) // must leave the material through a back side
            return true;
        const Vec3 c = p1 + d * (0.5 * opp.t);
        const Vec3 w0 = -d; // from c towards p1
        const Vec3 b1 = anyPerpendicular(d), b2 = d.cross(b1);
        for (int m = 0; m < P.planes; ++m) {
            const double phi = kPi * double(m) / double(P.planes);
            const Vec3 e = std::cos(phi) * b1 + std::sin(phi) * b2;
            const Vec3 ax = d.cross(e); // plane normal, unit
            const Vec3 side = ax.cross(w0);
            for (int sp = 0; sp < 2; ++sp) {
                const double cs = std::cos(kSpreads[sp]), sn = std::sin(kSpreads[sp]);
                Proposal r;
                r.sample = i;
                r.plane = 2 * m + sp;
                Triple& t = r.t;
                t.p[0] = p1;
                t.n[0] = a.nrm[std::size_t(i)];
                bool ok = true;
                for (int k = 1; k <= 2 && ok; ++k) {
                    const Vec3 w = cs * w0 + (k == 1 ? sn : -sn) * side;
                    const RayHit h = scene.intersect(c, w, 0.0, reach);
                    ok = h.hit;
                    if (ok) {
                        t.p[std::size_t(k)] = c + w * h.t;
                        t.n[std::size_t(k)] = h.normal;
                    }
                }
                if (ok)
                    out.push_back(r);
            }
        }
        return true;
    }

    bool pass(int filter, Proposal& r) const {
        switch (filter) {
        case kTriangle:
            return prepare(r.t) && passTriangle(r.t, P);
        case kInward:
            return passInward(r.t, P);
        case kApproach:
            return passApproach(r.t, P, scene, r.freeMask);
        case kForceClosure:
            return passForceClosure(r.t, P, mesh);
        default:
            return false;
        }
    }

    selection::CandidateKey key(const Proposal& r) const { return {{r.sample, -1, -1}, r.plane}; }
    Vec3 capCenter(const Proposal& r) const { return r.t.centroid; }
    Vec3 capAxis(const Proposal& r) const { return r.t.axis; }
    void fill(const Proposal& r, GraspCandidate& c) const {
        fillCandidate(r.t, r.freeMask, c);
        c.samples = {r.sample, -1, -1};
    }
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
    const Params P = makeParams(in.config);
    return selection::runSelection(*this, in, task, [&](const selection::SampleArrays& arrays) {
        return Search(P, arrays, in.scene, in.mesh);
    });
}

std::string ThreeFingerGripper::description() const {
    return "Three-finger gripper: three fingers close radially onto three contacts in their "
           "plane, the hand approaching along that plane's normal (a Robotiq 3F or Barrett hand)";
}

double ThreeFingerGripper::friction(const Config& cfg) const {
    return cfg.gripper.three_finger.friction;
}

PhysicsHand ThreeFingerGripper::physicsHand(const GraspCandidate& c, const Config& cfg) const {
    // The body's finger boxes, each closing towards the contacts' centre within the contact
    // plane.
    if (c.contacts.size() != 3 || c.normals.size() != 3)
        return PhysicsHand{{}, std::nullopt, friction(cfg)};
    return bodyHand(c, body(c, cfg), pose(c), friction(cfg));
}

GripperBody ThreeFingerGripper::body(const GraspCandidate& c, const Config& cfg) const {
    if (c.contacts.size() != 3)
        return {};
    const Params P = makeParams(cfg);
    const std::array<Vec3, 3> p = {c.contacts[0], c.contacts[1], c.contacts[2]};
    const Vec3 centroid = (p[0] + p[1] + p[2]) / 3.0;
    const Vec3 axis = c.axis.norm() > 0 ? Vec3(c.axis.normalized()) : Vec3::UnitZ();
    const Vec3 s = c.approach.norm() > 0 ? Vec3(c.approach.normalized()) : axis;
    return tripleBody(p, centroid, axis, s, tripleFrame(p, centroid, axis, s), P);
}

GripperBody ThreeFingerGripper::openBody(const Config& cfg) const {
    // An equilateral triple on a circle of half the aperture, seen in its own frame.
    const Params P = makeParams(cfg);
    const double r = 0.5 * P.aperture;
    std::array<Vec3, 3> p;
    for (int k = 0; k < 3; ++k)
        p[std::size_t(k)] = r * Vec3(std::cos(2 * kPi * k / 3.0), std::sin(2 * kPi * k / 3.0), 0.0);
    return tripleBody(p, Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitZ(), Isometry::Identity(), P);
}

Isometry ThreeFingerGripper::pose(const GraspCandidate& c) const {
    // Origin at the contacts' centroid, z along the approach, x towards the first finger.
    const Vec3 axis = c.axis.norm() > 0 ? Vec3(c.axis.normalized()) : Vec3::UnitZ();
    const Vec3 x =
        c.contacts.empty() ? anyPerpendicular(axis) : fingerOutward(c.contacts[0], c.center, axis);
    return frameFromZ(c.center, c.approach, x);
}

GripperFrameInfo ThreeFingerGripper::frame() const {
    GripperFrameInfo f;
    f.origin = "the centroid of the three contacts";
    f.x = "the in-plane unit direction from the centroid to contact 1 (finger 1 closes "
          "along -x)";
    f.y = "z x x";
    f.z = std::string(kZIsApproach) +
          "; the normal of the contact plane, +-normalize((p2 - p1) x (p3 - p1))";
    f.freeApproaches = "index 0: along +normalize((p2 - p1) x (p3 - p1)); index 1: along its "
                       "negative; the candidate's approach is the first free one";
    f.graspnet = "GraspNet-1Billion has no three-finger frame; its two-finger axes map as for "
                 "the parallel jaw (x_g = our z)";
    f.acronym = "ACRONYM has no three-finger frame; its axes follow the same rule (z "
                "approach)";
    f.body = "at a candidate with contacts q_k = T_object_gripper^-1 * contacts[k] (gripper "
             "frame) and r_k = (q_k.x, q_k.y, 0) / |(q_k.x, q_k.y)|, finger part k turns to face "
             "its contact: its box has x = -r_k (its closing direction), z = +z, y = z x x, centre "
             "q_k + r_k * size[0] / 2 + (finger_reach - finger_length / 2) * z (closed; open: "
             "farther out along r_k by max(0, max_aperture - |(q_k.x, q_k.y)|)); the palm disk's "
             "radius is max_k |(q_k.x, q_k.y)| + finger_thickness. The mesh is the open hand on an "
             "equilateral triple of contacts at max_aperture / 2";
    return f;
}

std::vector<std::pair<std::string, double>>
ThreeFingerGripper::recordParameters(const Config& cfg) const {
    const auto& g = cfg.gripper.three_finger;
    return {{"approach_count", 2},
            {"max_aperture", g.max_aperture},
            {"finger_length", g.finger_length}};
}

std::string ThreeFingerGripper::summary(const GraspCandidate& c, const Config& cfg,
                                        const RayScene*) const {
    const auto& g = cfg.gripper.three_finger;
    return "three fingers (length " + formatShort(g.finger_length) + " m, aperture " +
           formatShort(g.max_aperture) + " m), approach from the " +
           (c.approach.dot(c.axis) >= 0 ? "+" : "-") + " side of the contact plane";
}

} // namespace gf
